//! Coefficients of the quadratic `f(x) = A x^2 + B x + C` that replaces the specular factor
//! `g(x)`, computed by the paper's method: a 3-node (`Na = 3`) Chebyshev interpolant of `g` on
//! `[0, b(n)]`, expanded into powers of `x`.
//!
//! Two argument variables are supported:
//!
//! * [`Variable::Angle`] (the paper): `g(x) = cos^n(x)`, `x = gamma` in `[0, pi/2]`;
//! * [`Variable::Cosine`] (our extension): `g(t) = (1 - t)^n`, `t = 1 - cos gamma` in `[0, 1]`.
//!
//! For an interval `[0, b]` (`Tp = Tm = b / 2`) the nodes and coefficients are
//!
//! ```text
//! xi_k = cos(pi (k - 1/2) / 3) Tm + Tp                            k = 1, 2, 3
//! c_j  = (2 / 3) sum_k g(xi_k) cos(pi j (k - 1/2) / 3)            j = 0, 1, 2
//! f(x) = c_0 / 2 + c_1 y + c_2 (2 y^2 - 1),      y = (x - Tp) / Tm
//! ```
//!
//! and expanding `y` gives
//!
//! ```text
//! A = 2 c_2 / Tm^2
//! B = (c_1 Tm - 4 c_2 Tp) / Tm^2
//! C = (2 c_2 Tp^2 - c_1 Tp Tm) / Tm^2 + c_0 / 2 - c_2
//! ```
//!
//! The interval end `b(n)` ([`interval_end`]) is the largest `b` for which the relative error
//! `max_{x in [0, b]} |g(x) - f(x)| / g(x)` of the fit *on that same interval* stays within a
//! tolerance (2 % in the paper): a geometric scan upward from a small `b` finds the first
//! crossing, and bisection pins it to about `1e-10` relative. Beyond `b(n)` the parabola keeps
//! falling (angle) or turns back up (cosine); [`cut_point`] says where the device forces its
//! output to 0 so that it stays monotone in the periphery. The paper's fitted linear laws for
//! `A`, `B` and `C = 1` are in [`law`]; [`entry`] and [`table`] assemble one ROM row per `n`
//! from any of the three coefficient [`Source`]s.
//!
//! Everything here is plain `f64` and deterministic (fixed grids, fixed iteration counts).
//!
//! The files: this one holds the types ([`Variable`], [`Source`], [`Quadratic`]), the target
//! `g`, the paper's laws and the table rows ([`Entry`], [`entry`], [`table`]); `chebyshev`
//! the fit, its error measures and the search for `b(n)`; `built` the ends of the default
//! tolerance, searched at build time (build.rs compiles this folder on its own, so it
//! uses nothing of the crate but `crate::{Error, Result}` and the golden-section search
//! `crate::hw::search`, which build.rs compiles beside it); `cut` the cut point. The unit
//! tests are in `tests.rs` (they share one cached table of `n = 1..=1000`).

pub mod built;
mod chebyshev;
mod cut;
pub mod segments;
#[cfg(test)]
mod tests;

pub use built::interval_end;
pub use chebyshev::{chebyshev_fit, chebyshev_nodes, max_abs_err, max_rel_err};
pub use cut::cut_point;

use std::collections::HashMap;
use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::str::FromStr;
use std::sync::{Arc, Mutex, OnceLock};

use crate::{Error, Result};

/// The variable the quadratic takes as its argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variable {
    /// `x = gamma` in `[0, pi/2]`, target `g(x) = cos^n(x)` (the paper's variable).
    Angle,
    /// `t = 1 - cos gamma` in `[0, 1]`, target `g(t) = (1 - t)^n` (no arccos needed).
    Cosine,
}

impl Variable {
    /// Both variables, in a fixed order.
    pub const ALL: [Variable; 2] = [Variable::Angle, Variable::Cosine];

    /// The kebab-case name used by serde, `Display` and `FromStr`.
    pub fn name(self) -> &'static str {
        match self {
            Variable::Angle => "angle",
            Variable::Cosine => "cosine",
        }
    }

    /// The end of the variable's domain, where `g` reaches 0: `pi/2` (angle) or `1` (cosine).
    /// It is also the upper bound of the [`interval_end`] search.
    pub fn upper_bound(self) -> f64 {
        match self {
            Variable::Angle => FRAC_PI_2,
            Variable::Cosine => 1.0,
        }
    }
}

impl fmt::Display for Variable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Variable {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Variable::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| format!("unknown variable `{s}` (valid: angle, cosine)"))
    }
}

/// Where the coefficients come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Source {
    /// The exact Chebyshev fit per `n`: `A`, `B`, `C` all from [`chebyshev_fit`] on `[0, b(n)]`.
    Cheb,
    /// The exact Chebyshev `A`, `B` with `C` forced to 1 (the paper's choice: exact peak).
    ChebC1,
    /// The paper's fitted linear laws ([`law`]), `C = 1`. Defined for the angle variable only.
    Law,
}

impl Source {
    /// All sources, in a fixed order.
    pub const ALL: [Source; 3] = [Source::Cheb, Source::ChebC1, Source::Law];

    /// The kebab-case name used by serde, `Display` and `FromStr`.
    pub fn name(self) -> &'static str {
        match self {
            Source::Cheb => "cheb",
            Source::ChebC1 => "cheb-c1",
            Source::Law => "law",
        }
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Source {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Source::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| format!("unknown coefficient source `{s}` (valid: cheb, cheb-c1, law)"))
    }
}

/// The quadratic `a x^2 + b x + c`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Quadratic {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Quadratic {
    /// `(a x + b) x + c`, the Horner form the hardware uses.
    pub fn eval(&self, x: f64) -> f64 {
        (self.a * x + self.b) * x + self.c
    }

    /// The smallest root in `(0, cap)`, or `cap` if there is none there.
    ///
    /// The roots are computed the cancellation-free way (`q = -(b + sign(b) sqrt(disc)) / 2`,
    /// roots `q / a` and `c / q`) and polished with one Newton step, so `|self.eval(root)|` is at
    /// rounding level even when `|a|` is in the hundreds.
    pub fn first_positive_root(&self, cap: f64) -> f64 {
        let Quadratic { a, b, c } = *self;
        let mut roots = [f64::NAN; 2];
        if a == 0.0 {
            if b != 0.0 {
                roots[0] = -c / b;
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                if q != 0.0 {
                    roots = [q / a, c / q];
                } else {
                    // b = 0 and c = 0: double root at 0, not positive.
                    roots = [0.0, 0.0];
                }
            }
        }
        let mut best = cap;
        for r in roots {
            if r.is_finite() && r > 0.0 && r < best {
                best = r;
            }
        }
        if best < cap {
            // One Newton step: the formula above is accurate, this only removes the last ulps.
            let d = 2.0 * a * best + b;
            if d != 0.0 {
                let polished = best - self.eval(best) / d;
                if polished > 0.0
                    && polished < cap
                    && self.eval(polished).abs() <= self.eval(best).abs()
                {
                    best = polished;
                }
            }
        }
        best
    }
}

/// The target `g(x)`: `cos^n(x)` for [`Variable::Angle`], `(1 - x)^n` for [`Variable::Cosine`].
///
/// The base is clamped at 0 (`max(0, cos x)^n`, `max(0, 1 - t)^n`): past the end of the domain
/// the specular term is 0, as the device's ideal model says. `n` beyond `i32::MAX` saturates.
pub fn target(var: Variable, n: u32, x: f64) -> f64 {
    let base = match var {
        Variable::Angle => x.cos(),
        Variable::Cosine => 1.0 - x,
    };
    pow_n(base.max(0.0), n.min(i32::MAX as u32))
}

/// `x^n` by binary powering, in the order of products of the runtime's `__powidf2`
/// (compiler-builtins and libgcc alike: `y = x` if `n` is odd else 1, then square `x` and
/// multiply it in per set bit), written out because `f64::powi` is documented as
/// non-deterministic: where inlining makes `n` a constant, LLVM expands it into a chain of
/// products of its own, and the table's last bits then depended on the caller (an
/// `entry(.., 42, ..)` in a test differed from the same row of `table`). Written out, the
/// products are these everywhere: in the library, in its tests and in build.rs.
fn pow_n(mut x: f64, mut n: u32) -> f64 {
    let mut y = if n & 1 == 1 { x } else { 1.0 };
    n >>= 1;
    while n != 0 {
        x *= x;
        if n & 1 == 1 {
            y *= x;
        }
        n >>= 1;
    }
    y
}

/// The paper's fitted laws (its Figures 3-5), exact, no fitting:
///
/// ```text
/// A(n) = -0.272 n - 0.16
/// B(n) = -0.018 n - 0.158     for    1 <= n <= 31
///        -0.010 n - 0.380     for   32 <= n <= 63
///        -0.005 n - 0.700     for   64 <= n <= 255
///        -0.003 n - 1.200     for  256 <= n          (the paper stops at 1000)
/// C(n) = 1
/// ```
///
/// `n = 0` uses the first piece. The laws belong to the angle variable.
pub fn law(n: u32) -> Quadratic {
    let nf = f64::from(n);
    let b = match n {
        0..=31 => -0.018 * nf - 0.158,
        32..=63 => -0.010 * nf - 0.380,
        64..=255 => -0.005 * nf - 0.700,
        _ => -0.003 * nf - 1.200,
    };
    Quadratic {
        a: -0.272 * nf - 0.16,
        b,
        c: 1.0,
    }
}

/// One row of the coefficient table.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Entry {
    pub n: u32,
    /// Coefficients of the chosen source.
    pub a: f64,
    pub b: f64,
    pub c: f64,
    /// The interval end `b(n)` of the exact Chebyshev fit, whatever the source.
    pub x_end: f64,
    /// Max relative error of the chosen source's quadratic on `[0, x_end]`.
    pub max_rel_err: f64,
    /// Beyond this argument the device outputs 0 ([`cut_point`]).
    pub x_cut: f64,
}

impl Entry {
    /// The entry's coefficients as a [`Quadratic`].
    pub fn quadratic(&self) -> Quadratic {
        Quadratic {
            a: self.a,
            b: self.b,
            c: self.c,
        }
    }
}

/// Coefficients for one `n`.
///
/// * `Cheb`: the exact fit on `[0, x_end]`;
/// * `ChebC1`: the same `a`, `b` with `c` forced to 1;
/// * `Law`: [`law`]`(n)` (`x_end` is still the Chebyshev one); angle variable only.
///
/// `max_rel_err` and `x_cut` are those of the chosen source's quadratic.
pub fn entry(var: Variable, source: Source, n: u32, tol: f64) -> Result<Entry> {
    if source == Source::Law && var != Variable::Angle {
        return Err(Error::Coeffs {
            n,
            msg: format!(
                "the `law` source is not available for the {var} variable: the paper's fitted \
                 laws exist only for the angle variable"
            ),
        });
    }
    let x_end = interval_end(var, n, tol)?;
    let fit = chebyshev_fit(var, n, x_end);
    let q = match source {
        Source::Cheb => fit,
        Source::ChebC1 => Quadratic { c: 1.0, ..fit },
        Source::Law => law(n),
    };
    Ok(Entry {
        n,
        a: q.a,
        b: q.b,
        c: q.c,
        x_end,
        max_rel_err: max_rel_err(var, n, &q, x_end),
        x_cut: cut_point(var, n, &q, x_end),
    })
}

/// Entries for `n` in `lo..=hi` (empty if `lo > hi`), in order of `n`; the first failing `n`
/// is reported. The `n` are fitted in parallel ([`map_parallel`]). Where the interval end is
/// stored ([`built`]: the default tolerance, `n <= 1000`) an entry takes about 15 us in a
/// release build; where it must be searched, about 0.35 ms.
///
/// Each distinct table is built once per process and then copied from a cache: a sweep
/// builds a `Design` per point, and the points of a width sweep all want the same table
/// (rebuilding it dominated a 300-point sweep). The table is a pure function of its
/// arguments (fixed grids and iteration counts, above), so a cached one is the same bits.
/// Concurrent callers of one key wait for the first to build it rather than each
/// building their own.
pub fn table(var: Variable, source: Source, lo: u32, hi: u32, tol: f64) -> Result<Vec<Entry>> {
    type Key = (Variable, Source, u32, u32, u64);
    type Cell = Arc<OnceLock<Option<Arc<Vec<Entry>>>>>;
    static TABLES: OnceLock<Mutex<HashMap<Key, Cell>>> = OnceLock::new();
    // A bound on what the cache keeps (a table of n = 1..=1000 is 56 KB): a sweep over
    // n_max or tol has one table per value, and a long-lived caller must not grow forever.
    const KEPT: usize = 64;
    let key = (var, source, lo, hi, tol.to_bits());
    let cell = {
        let mut m = TABLES
            .get_or_init(Default::default)
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if m.len() >= KEPT && !m.contains_key(&key) {
            m.clear();
        }
        Arc::clone(m.entry(key).or_default())
    };
    let mut failed = None;
    let built = cell.get_or_init(|| match build_table(var, source, lo, hi, tol) {
        Ok(t) => Some(Arc::new(t)),
        Err(e) => {
            failed = Some(e);
            None
        }
    });
    match (built, failed) {
        (_, Some(e)) => Err(e),
        (Some(t), None) => Ok(t.as_ref().clone()),
        // Another caller built this key and it failed: build again for the error itself
        // (errors are not cached as values: `Error` is not `Clone`).
        (None, None) => build_table(var, source, lo, hi, tol),
    }
}

/// [`table`] without the cache.
fn build_table(var: Variable, source: Source, lo: u32, hi: u32, tol: f64) -> Result<Vec<Entry>> {
    map_parallel(lo, hi, |n| entry(var, source, n, tol))
        .into_iter()
        .collect()
}

/// `f(n)` for `n` in `lo..=hi` (empty if `lo > hi`), in order of `n`, computed on one
/// scoped thread per core, each taking every `threads`-th `n` (neighbouring `n` cost about
/// the same). Plain threads rather than rayon: [`table`] runs this inside its cache's
/// `OnceLock` initialiser, and a rayon worker waiting there could steal a job that asks
/// for the same table and re-enter that initialiser (a deadlock); scoped threads steal
/// nothing. The result is the same whatever the thread count (each `f(n)` is independent).
fn map_parallel<T: Send>(lo: u32, hi: u32, f: impl Fn(u32) -> T + Sync) -> Vec<T> {
    if lo > hi {
        return Vec::new();
    }
    let len = (hi - lo) as usize + 1;
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .min(len.div_ceil(64));
    if threads <= 1 {
        return (lo..=hi).map(f).collect();
    }
    let f = &f;
    let parts: Vec<Vec<T>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                s.spawn(move || {
                    (lo as usize + t..=hi as usize)
                        .step_by(threads)
                        .map(|n| f(n as u32))
                        .collect()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    // Interleave back into order of n: thread t holds lo + t, lo + t + threads, ...
    let mut iters: Vec<_> = parts.into_iter().map(Vec::into_iter).collect();
    (0..len)
        .map(|i| {
            iters[i % threads]
                .next()
                .expect("each thread returns its share")
        })
        .collect()
}
