//! The paper's 3-node Chebyshev fit on `[0, b]` (formulas in the parent module's docs), the
//! measures of its relative and absolute error (a grid refined by golden-section search,
//! discounting `f64` rounding), and the search for the interval end `b(n)`.

use std::f64::consts::PI;

use super::{Quadratic, Variable, target};
use crate::{Error, Result};

/// The three Chebyshev nodes `xi_k = cos(pi (k - 1/2) / 3) Tm + Tp`, `k = 1, 2, 3`, on `[0, b]`
/// (`Tp = Tm = b / 2`), in decreasing order.
pub fn chebyshev_nodes(b: f64) -> [f64; 3] {
    let half = 0.5 * b;
    std::array::from_fn(|i| (PI * (i as f64 + 0.5) / 3.0).cos() * half + half)
}

/// The paper's 3-node Chebyshev interpolant of `g` on `[0, b]`, expanded into powers of `x`
/// (the parent module's docs for the formulas).
///
/// For `b <= 0` the interval is degenerate; the result is the limit of the interpolant as
/// `b -> 0`, the second-order Taylor polynomial of `g` at 0: `1 - n x^2 / 2` (angle),
/// `1 - n t + n (n - 1) t^2 / 2` (cosine).
pub fn chebyshev_fit(var: Variable, n: u32, b: f64) -> Quadratic {
    if b <= 0.0 {
        let nf = f64::from(n);
        return match var {
            Variable::Angle => Quadratic {
                a: -0.5 * nf,
                b: 0.0,
                c: 1.0,
            },
            Variable::Cosine => Quadratic {
                a: 0.5 * nf * (nf - 1.0),
                b: -nf,
                c: 1.0,
            },
        };
    }
    if var == Variable::Cosine && n <= 2 {
        // (1 - t)^n is itself a polynomial of degree <= 2 = Na - 1, so the interpolant is that
        // polynomial on any interval; give its exact coefficients rather than the formulas'
        // rounding (which would show as noise where g -> 0 at t = 1).
        let (a, b) = match n {
            0 => (0.0, 0.0),
            1 => (0.0, -1.0),
            _ => (1.0, -2.0),
        };
        return Quadratic { a, b, c: 1.0 };
    }
    const NA: usize = 3;
    let tp = 0.5 * b;
    let tm = 0.5 * b;
    let nodes = chebyshev_nodes(b);
    let gk = nodes.map(|x| target(var, n, x));
    let mut cj = [0.0; NA];
    for (j, cjj) in cj.iter_mut().enumerate() {
        let s: f64 = (0..NA)
            .map(|k| gk[k] * (PI * j as f64 * (k as f64 + 0.5) / NA as f64).cos())
            .sum();
        *cjj = 2.0 / NA as f64 * s;
    }
    let [c0, c1, c2] = cj;
    let tm2 = tm * tm;
    Quadratic {
        a: 2.0 * c2 / tm2,
        b: (c1 * tm - 4.0 * c2 * tp) / tm2,
        c: (2.0 * c2 * tp * tp - c1 * tp * tm) / tm2 + 0.5 * c0 - c2,
    }
}

/// Points of the uniform grid used to locate the worst error; the worst grid points are then
/// refined by golden-section search, so the grid only has to separate the local maxima.
const GRID: usize = 256;
/// Golden-section iterations per refined local maximum: the bracket shrinks to `0.618^24 ~ 1e-5`
/// of two grid cells, so a smooth maximum's value is found to far better than `1e-6` relative.
const GOLDEN_ITERS: usize = 24;
/// How many of the largest grid local maxima get refined (the grid winner may not be the true
/// winner when two peaks are close in height).
const REFINED_PEAKS: usize = 3;

/// The part of `|g(x) - q(x)|` that exceeds the rounding error of computing both in `f64`:
/// `4 eps (|a| x^2 + |b| x + |c|)` for the Horner evaluation of `q` and `(n + 4) eps g` for
/// `cos` and `powi`. Without it the relative error near a zero of `g` (cosine variable at
/// `t -> 1`, where an exact fit exists for `n <= 2`) would be rounding noise divided by a tiny
/// `g`; elsewhere the slack is far below anything that matters (`g >= 0.2` at `x_end`).
fn excess_err(var: Variable, n: u32, q: &Quadratic, x: f64) -> (f64, f64) {
    let g = target(var, n, x);
    let scale = q.a.abs() * x * x + q.b.abs() * x + q.c.abs();
    let slack = f64::EPSILON * (4.0 * scale + (f64::from(n.min(1 << 20)) + 4.0) * g);
    (((g - q.eval(x)).abs() - slack).max(0.0), g)
}

/// The relative error at one point, discounting rounding ([`excess_err`]). Where `g` is 0
/// (the end of the domain, or underflow) it is 0 if `q` is 0 to rounding level, else infinite
/// (the true ratio blows up there).
fn rel_err_at(var: Variable, n: u32, q: &Quadratic, x: f64) -> f64 {
    let (e, g) = excess_err(var, n, q, x);
    if e == 0.0 {
        0.0
    } else if g > 0.0 {
        e / g
    } else {
        f64::INFINITY
    }
}

/// `max_{x in [lo, hi]} f(x)` for a function whose maxima are separated by a uniform grid of
/// [`GRID`] cells: grid scan (both ends included), then golden-section refinement of the
/// [`REFINED_PEAKS`] largest grid local maxima within their two neighbouring cells.
fn max_on(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    max_on_until(lo, hi, f64::INFINITY, f)
}

/// [`max_on`], except that it returns the first value above `stop` as soon as it sees one:
/// the maximum is then above `stop` too, which is all a caller asking `max <= stop` needs
/// (the search for `b(n)`: most of its rejected intervals show the excess at the first
/// point). Every point's value is the same whatever the order, so the grid is scanned
/// from `hi` down, where the relative error of a fit on `[0, b]` is largest (`g` smallest);
/// the maximum of the values is order-independent (`f64::max` skips NaN either way). With
/// `stop = inf` (never exceeded) it computes exactly what [`max_on`] always did.
fn max_on_until(lo: f64, hi: f64, stop: f64, f: impl Fn(f64) -> f64) -> f64 {
    let h = (hi - lo) / GRID as f64;
    let x_at = |i: usize| if i == GRID { hi } else { lo + h * i as f64 };
    let mut v = [0.0; GRID + 1];
    for i in (0..=GRID).rev() {
        v[i] = f(x_at(i));
        if v[i] > stop {
            return v[i];
        }
    }
    let mut best = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !best.is_finite() || hi <= lo {
        return best;
    }
    // Grid local maxima, largest first (ties by index, to stay deterministic).
    let mut peaks: Vec<usize> = (0..=GRID)
        .filter(|&i| (i == 0 || v[i] >= v[i - 1]) && (i == GRID || v[i] >= v[i + 1]))
        .collect();
    peaks.sort_by(|&i, &j| v[j].total_cmp(&v[i]).then(i.cmp(&j)));
    for &i in peaks.iter().take(REFINED_PEAKS) {
        let l = x_at(i.saturating_sub(1));
        let r = x_at((i + 1).min(GRID));
        best = best.max(golden_max(l, r, stop, &f));
        if best > stop {
            return best;
        }
    }
    best
}

/// Golden-section search for the maximum of a unimodal `f` on `[l, r]`; returns the largest
/// value seen, or the first one above `stop` (as [`max_on_until`]).
fn golden_max(l: f64, r: f64, stop: f64, f: &impl Fn(f64) -> f64) -> f64 {
    crate::hw::search::maximum_until(l, r, GOLDEN_ITERS, stop, f)
}

/// `max_{x in [0, b]} |g(x) - q(x)| / g(x)`: a [`GRID`]-cell grid including both ends, then a
/// golden-section refinement of the largest grid peaks (accurate to well under `1e-6`
/// relative). Differences within the rounding error of evaluating `g` and `q` in `f64` are not
/// counted; where `g = 0` the error is 0 if `q` is 0 to rounding level, else infinite.
pub fn max_rel_err(var: Variable, n: u32, q: &Quadratic, b: f64) -> f64 {
    max_rel_err_until(var, n, q, b, f64::INFINITY)
}

/// [`max_rel_err`], or the first value above `stop` it meets ([`max_on_until`]): the same
/// verdict on `max_rel_err <= stop`, sooner when it is false.
fn max_rel_err_until(var: Variable, n: u32, q: &Quadratic, b: f64, stop: f64) -> f64 {
    if b <= 0.0 {
        return rel_err_at(var, n, q, 0.0);
    }
    max_on_until(0.0, b, stop, |x| rel_err_at(var, n, q, x))
}

/// The absolute error of the device output (the quadratic clamped to `[0, 1]`) against `g`.
pub(super) fn abs_err_at(var: Variable, n: u32, q: &Quadratic, x: f64) -> f64 {
    (q.eval(x).clamp(0.0, 1.0) - target(var, n, x)).abs()
}

/// `max_{x in [lo, hi]} |clamp(q(x), 0, 1) - g(x)|`, the absolute error of the device output
/// before any cut (same grid and refinement as [`max_rel_err`]).
pub fn max_abs_err(var: Variable, n: u32, q: &Quadratic, lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        return abs_err_at(var, n, q, lo);
    }
    max_on(lo, hi, |x| abs_err_at(var, n, q, x))
}

/// Checks `n >= 1` (and small enough for `powi`) and `tol` finite in `(0, 1)`.
fn check_args(n: u32, tol: f64) -> Result<()> {
    if n == 0 || n > i32::MAX as u32 {
        return Err(Error::Coeffs {
            n,
            msg: format!("the exponent n must be in 1..={}", i32::MAX),
        });
    }
    if !(tol.is_finite() && tol > 0.0 && tol < 1.0) {
        return Err(Error::Coeffs {
            n,
            msg: format!("the tolerance must be a finite number in (0, 1), got {tol}"),
        });
    }
    Ok(())
}

/// Growth factor of the upward scan in [`search_interval_end`]: small enough not to jump over a short
/// excursion above the tolerance, large enough to keep the scan to ~20 steps.
const SCAN_FACTOR: f64 = 1.2;
/// Relative width at which the bisection stops.
const BISECT_REL: f64 = 1e-10;

/// The search for the interval end `b(n)`: the largest `b` for which the [`chebyshev_fit`]
/// on `[0, b]` keeps [`max_rel_err`] `<= tol` on `[0, b]`.
///
/// The scan starts at `0.05 s`, with `s` the width over which `g` falls (`g ~ exp(-n x^2 / 2)`
/// gives `s = 1/sqrt(n)` for the angle, `g ~ exp(-n t)` gives `s = 1/n` for the cosine), so
/// every `n` needs about the same number of steps; it is halved first if the error is already
/// above `tol` there. It grows by [`SCAN_FACTOR`] until the first `b` where the error exceeds
/// `tol`, then bisects to `1e-10` relative and returns the last good `b`. The search stops at
/// [`Variable::upper_bound`], which is returned if the tolerance is never exceeded (the cosine
/// target for `n <= 2` is itself a polynomial of degree `<= 2`, reproduced exactly, so it
/// returns 1 without a search: only rounding noise, amplified by `1/g` near `t = 1`, could
/// make the error exceed a tiny `tol` there).
///
/// Callers go through [`super::interval_end`] (`built.rs`), which reads the ends of the
/// default tolerance from the table build.rs made with this same search and calls it for
/// any other; the tests check that table against it.
///
/// Errors: `n = 0`, `tol` not finite or not in `(0, 1)`, or no `b >= 1e-12` meets `tol`.
pub(super) fn search_interval_end(var: Variable, n: u32, tol: f64) -> Result<f64> {
    check_args(n, tol)?;
    let ok = |b: f64| max_rel_err_until(var, n, &chebyshev_fit(var, n, b), b, tol) <= tol;
    search_end(var, n, ok).ok_or_else(|| Error::Coeffs {
        n,
        msg: format!(
            "no interval [0, b] with b >= 1e-12 keeps the relative error within {tol} \
             ({var} variable)"
        ),
    })
}

/// The scan and bisection of [`search_interval_end`] over any acceptance test `ok(b)`
/// (the tests run it on the full error measure, to show that the early stop changes no
/// end); `None` when no `b >= 1e-12` passes.
pub(super) fn search_end(var: Variable, n: u32, ok: impl Fn(f64) -> bool) -> Option<f64> {
    let bound = var.upper_bound();
    if var == Variable::Cosine && n <= 2 {
        return Some(bound);
    }
    let scale = match var {
        Variable::Angle => 1.0 / f64::from(n).sqrt(),
        Variable::Cosine => 1.0 / f64::from(n),
    };
    let mut lo = (0.05 * scale).min(0.5 * bound);
    while !ok(lo) {
        lo *= 0.5;
        if lo < 1e-12 {
            return None;
        }
    }
    let mut hi;
    loop {
        hi = lo * SCAN_FACTOR;
        if hi >= bound {
            if ok(bound) {
                return Some(bound);
            }
            hi = bound;
            break;
        }
        if !ok(hi) {
            break;
        }
        lo = hi;
    }
    while hi - lo > BISECT_REL * hi {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}
