//! The interval ends `b(n)` of the default tolerance, found when the crate is built.
//!
//! The search for `b(n)` (`chebyshev::search_interval_end`) evaluates the fit's error at about 17 000
//! points per `n`, so the default paper design (`n = 1..=1000`) spent 0.35 s in it on every
//! start. The ends of the default tolerance are therefore searched once, at build time:
//! `build.rs` compiles this module tree (`src/device/coeffs/`, unchanged) and runs
//! [`source`], which calls the same search, and the library includes what it wrote
//! (`$OUT_DIR/interval_ends.rs`, compiled in under `cfg(chebrdf_built_ends)`).
//!
//! ```text
//!   build.rs ── coeffs::built::source() ── search_interval_end(var, n, TOL) ──┐
//!                                                                             v
//!   lib: interval_end(var, n, tol) ── tol = TOL, n <= N_MAX? ── yes: ENDS[var][n - 1]
//!                                                 └──────────── no: search_interval_end
//! ```
//!
//! It cannot go stale: cargo re-runs `build.rs` whenever it or any file under
//! `src/device/coeffs/` changes, and the lookup is keyed by every input of the search (the
//! variable, `n`, and the tolerance's exact bits); anything else is searched at run time.
//! Only the search's result is stored: the fit, its error and the cut are still computed
//! from it at run time. A cross build (host differs from target, whose `cos` may round
//! differently) stores nothing. The unit tests check the stored ends against the search,
//! bit for bit.
//!
//! This file is also where [`interval_end`], the one entry point, chooses between the
//! stored end and the search, so that `chebyshev.rs` (the search) does not reach back
//! into the table built from it.

use super::Variable;
use super::chebyshev::search_interval_end;

/// The tolerance whose ends are stored: the configuration's default (a test checks it).
pub const TOL: f64 = 0.02;
/// The stored exponents are `1..=N_MAX`: the default `n_max`.
pub const N_MAX: u32 = 1000;

#[cfg(chebrdf_built_ends)]
mod ends {
    // `ANGLE` and `COSINE`: `[u64; N_MAX]`, the bits of b(n) for n = 1..=N_MAX.
    include!(concat!(env!("OUT_DIR"), "/interval_ends.rs"));
}

/// The interval end `b(n)`: the largest `b` for which the Chebyshev fit on `[0, b]` keeps
/// the relative error `<= tol` on `[0, b]`. The ends of the default tolerance ([`TOL`]) for
/// `n = 1..=N_MAX` are read from the stored table; any other is searched
/// (`chebyshev::search_interval_end`, whose documentation says how), and so is every
/// request of a cross build.
///
/// Errors: `n = 0`, `tol` not finite or not in `(0, 1)`, or no `b >= 1e-12` meets `tol`.
pub fn interval_end(var: Variable, n: u32, tol: f64) -> crate::Result<f64> {
    match stored_end(var, n, tol) {
        Some(b) => Ok(b),
        None => search_interval_end(var, n, tol),
    }
}

/// The stored end for `(var, n, tol)`, if it is stored.
pub(super) fn stored_end(var: Variable, n: u32, tol: f64) -> Option<f64> {
    #[cfg(chebrdf_built_ends)]
    if tol.to_bits() == TOL.to_bits() && (1..=N_MAX).contains(&n) {
        let t = match var {
            Variable::Angle => &ends::ANGLE,
            Variable::Cosine => &ends::COSINE,
        };
        return Some(f64::from_bits(t[n as usize - 1]));
    }
    let _ = (var, n, tol);
    None
}

/// Whether this build has the stored ends (not a cross build).
pub fn stored() -> bool {
    cfg!(chebrdf_built_ends)
}

/// The ends of `var` for `n = 1..=N_MAX` at [`TOL`], searched (in parallel over `n`).
pub(super) fn search_all(var: Variable) -> crate::Result<Vec<f64>> {
    super::map_parallel(1, N_MAX, |n| search_interval_end(var, n, TOL))
        .into_iter()
        .collect()
}

/// The Rust source of the stored table: `ANGLE` and `COSINE`, the bits of each end (bits,
/// not decimals, so that nothing depends on float printing and parsing).
pub fn source() -> crate::Result<String> {
    use std::fmt::Write;
    let mut s =
        format!("// Written by build.rs (src/device/coeffs/built.rs): b(n) at tol = {TOL}.\n");
    for (name, var) in [("ANGLE", Variable::Angle), ("COSINE", Variable::Cosine)] {
        let _ = writeln!(s, "pub const {name}: [u64; {N_MAX}] = [");
        for b in search_all(var)? {
            let _ = writeln!(s, "    {:#018x},", b.to_bits());
        }
        s.push_str("];\n");
    }
    Ok(s)
}
