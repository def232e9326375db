//! The two accuracy references, in f64 from the float inputs:
//!
//! * **ideal**: `cos^n(gamma)` itself, `gamma` the true angle between the (normalised)
//!   vectors, 0 when `cos gamma <= 0` or a vector is zero, and in Phong 0 when the light is
//!   behind the surface (`L . N <= 0`, as renderers and the device decide it);
//! * **algorithm**: the device's approximation without quantisation: the float quadratic
//!   `A x^2 + B x + C` with unquantised coefficients, exact `arccos` (or exact `t = 1 - cos`),
//!   the device's cut point and the clamp to [0, 1]. `|algorithm - ideal|` is the
//!   approximation error; `|device - algorithm|` the quantisation error.
//!
//! The cut point is the ROM's `x_cut` code read as a real, not the float cut it was rounded
//! from: where the output drops to 0 is a decision of the design, made once on the argument's
//! grid (in cosine mode one code short of the float vertex, so that the reflected Horner form
//! stays monotone). Cutting the algorithm at the float point instead would put the whole
//! step of the cut, about 0.18 of full scale, into the "quantisation" figure of the one code
//! between the two, whatever the widths.

use crate::device::coeffs::Entry;
use crate::device::config::ArgMode;
use crate::device::design::Design;
use crate::device::units::{Back, Explog};
use crate::inputs::workload::Sample;

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn unit(v: &[f64; 3]) -> Option<[f64; 3]> {
    let l = norm(v);
    (l > 0.0 && l.is_finite()).then(|| v.map(|c| c / l))
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `cos gamma` of a vector sample, the cosine the specular term is raised from (None for a
/// zero vector). Phong: `V . R`, and 0 when the light is behind the surface or grazing it
/// (`L . N <= 0`: back-facing, no highlight whatever `V . R` is).
pub fn cos_gamma(s: &Sample) -> Option<f64> {
    match s {
        Sample::Phong { n, l, .. } if light_behind(n, l) == Some(true) => Some(0.0),
        _ => geometric_cos_gamma(s),
    }
}

/// `cos gamma` without the light's side: Phong's `V . R` even for a light behind the
/// surface (the certificate's front-end test compares the dot product's code with it).
pub fn geometric_cos_gamma(s: &Sample) -> Option<f64> {
    match s {
        Sample::Blinn { n, h, .. } => Some(dot(&unit(n)?, &unit(h)?).clamp(-1.0, 1.0)),
        Sample::Phong { n, l, v, .. } => {
            let (n, l, v) = (unit(n)?, unit(l)?, unit(v)?);
            let ln = dot(&l, &n);
            let r = [0, 1, 2].map(|i| 2.0 * ln * n[i] - l[i]);
            Some(dot(&v, &unit(&r)?).clamp(-1.0, 1.0))
        }
        Sample::Core { x, .. } => Some(x.cos()),
    }
}

/// `L . N` of the normalised vectors (None for a zero vector).
pub fn light_cos(n: &[f64; 3], l: &[f64; 3]) -> Option<f64> {
    Some(dot(&unit(l)?, &unit(n)?))
}

/// Whether the light is behind the surface or grazing it, `L . N <= 0` (None for a zero
/// vector).
pub fn light_behind(n: &[f64; 3], l: &[f64; 3]) -> Option<bool> {
    light_cos(n, l).map(|c| c <= 0.0)
}

/// The ideal specular factor in [0, 1].
pub fn ideal(s: &Sample) -> f64 {
    match cos_gamma(s) {
        Some(c) if c > 0.0 => c.powi(s.exp() as i32),
        _ => 0.0,
    }
}

/// The algorithm-level model of `design` (no quantisation), in [0, 1].
pub fn algorithm(design: &Design, s: &Sample) -> f64 {
    algorithm_at_cut(design, s).0
}

/// [`algorithm`], and where the exact argument lies against the cut: `Some(true)` at or past
/// it (the output is 0 by the cut), `Some(false)` short of it, `None` when there is no
/// argument to place (back-facing, a zero vector, `n` outside the ROM) or no cut (the explog
/// unit).
pub fn algorithm_at_cut(design: &Design, s: &Sample) -> (f64, Option<bool>) {
    let n = s.exp();
    let Some(i) = design.word_index(n) else {
        return (0.0, None);
    };
    let p = match &design.back {
        Back::Explog(xl) => {
            return match cos_gamma(s) {
                // No cut to place the argument against: the explog unit has none.
                Some(c) if c > 0.0 => (explog_algorithm(xl, c, n), None),
                _ => (0.0, None),
            };
        }
        Back::Paper(p) => p,
    };
    let e: &Entry = &p.rom.entries[i];
    let cut = p.fmt.x.to_f64(p.rom.words[i].x_cut);
    let x = match (design.cfg.arg, s) {
        (ArgMode::Core, Sample::Core { x, .. }) => *x,
        (arg, _) => match cos_gamma(s) {
            Some(c) if c > 0.0 => match arg {
                ArgMode::Cosine => 1.0 - c,
                _ => c.acos(),
            },
            _ => return (0.0, None),
        },
    };
    if x >= cut {
        return (0.0, Some(true));
    }
    (((e.a * x + e.b) * x + e.c).clamp(0.0, 1.0), Some(false))
}

/// The explog unit's algorithm: `2^(n log2 c)` with the two tables' float fits in place of
/// `log2` and `exp2`, in real arithmetic (no rounding anywhere), in [0, 1]. Its error against
/// [`ideal`] is the fits' alone.
fn explog_algorithm(xl: &Explog, c: f64, n: u32) -> f64 {
    use crate::device::coeffs::segments::eval;
    let fit = |t: &crate::device::blocks::seg_table::SegTable, v: f64| {
        let scaled = v * t.fit.len() as f64;
        let i = (scaled.floor() as usize).min(t.fit.len() - 1);
        eval(&t.fit[i], scaled - i as f64)
    };
    // c = m 2^-k, m in [1, 2), as the normaliser forms it.
    let (mut m, mut k) = (c, 0.0);
    while m < 1.0 {
        m *= 2.0;
        k += 1.0;
    }
    let p = n as f64 * (fit(&xl.log.table, m - 1.0) - k);
    let i = -p.floor();
    let w_out = xl.fmt.out.frac_bits;
    let scale = ((1u64 << w_out) - 1) as f64 / (1u64 << w_out) as f64;
    (fit(&xl.exp.table, p + i) / scale * (-i).exp2()).clamp(0.0, 1.0)
}
