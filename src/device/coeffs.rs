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

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;
use std::str::FromStr;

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
    base.max(0.0).powi(n.min(i32::MAX as u32) as i32)
}

/// The three Chebyshev nodes `xi_k = cos(pi (k - 1/2) / 3) Tm + Tp`, `k = 1, 2, 3`, on `[0, b]`
/// (`Tp = Tm = b / 2`), in decreasing order.
pub fn chebyshev_nodes(b: f64) -> [f64; 3] {
    let half = 0.5 * b;
    std::array::from_fn(|i| (PI * (i as f64 + 0.5) / 3.0).cos() * half + half)
}

/// The paper's 3-node Chebyshev interpolant of `g` on `[0, b]`, expanded into powers of `x`
/// (module docs for the formulas).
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
    let h = (hi - lo) / GRID as f64;
    let x_at = |i: usize| if i == GRID { hi } else { lo + h * i as f64 };
    let mut v = [0.0; GRID + 1];
    for (i, vi) in v.iter_mut().enumerate() {
        *vi = f(x_at(i));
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
        best = best.max(golden_max(l, r, &f));
    }
    best
}

/// Golden-section search for the maximum of a unimodal `f` on `[l, r]`; returns the largest
/// value seen.
fn golden_max(mut l: f64, mut r: f64, f: &impl Fn(f64) -> f64) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let mut x1 = r - INV_PHI * (r - l);
    let mut x2 = l + INV_PHI * (r - l);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    let mut best = f1.max(f2);
    for _ in 0..GOLDEN_ITERS {
        if f1 >= f2 {
            r = x2;
            x2 = x1;
            f2 = f1;
            x1 = r - INV_PHI * (r - l);
            f1 = f(x1);
            best = best.max(f1);
        } else {
            l = x1;
            x1 = x2;
            f1 = f2;
            x2 = l + INV_PHI * (r - l);
            f2 = f(x2);
            best = best.max(f2);
        }
    }
    best
}

/// `max_{x in [0, b]} |g(x) - q(x)| / g(x)`: a [`GRID`]-cell grid including both ends, then a
/// golden-section refinement of the largest grid peaks (accurate to well under `1e-6`
/// relative). Differences within the rounding error of evaluating `g` and `q` in `f64` are not
/// counted; where `g = 0` the error is 0 if `q` is 0 to rounding level, else infinite.
pub fn max_rel_err(var: Variable, n: u32, q: &Quadratic, b: f64) -> f64 {
    if b <= 0.0 {
        return rel_err_at(var, n, q, 0.0);
    }
    max_on(0.0, b, |x| rel_err_at(var, n, q, x))
}

/// The absolute error of the device output (the quadratic clamped to `[0, 1]`) against `g`.
fn abs_err_at(var: Variable, n: u32, q: &Quadratic, x: f64) -> f64 {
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

/// Growth factor of the upward scan in [`interval_end`]: small enough not to jump over a short
/// excursion above the tolerance, large enough to keep the scan to ~20 steps.
const SCAN_FACTOR: f64 = 1.2;
/// Relative width at which the bisection stops.
const BISECT_REL: f64 = 1e-10;

/// The interval end `b(n)`: the largest `b` for which the [`chebyshev_fit`] on `[0, b]` keeps
/// [`max_rel_err`] `<= tol` on `[0, b]`.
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
/// Errors: `n = 0`, `tol` not finite or not in `(0, 1)`, or no `b >= 1e-12` meets `tol`.
pub fn interval_end(var: Variable, n: u32, tol: f64) -> Result<f64> {
    check_args(n, tol)?;
    let bound = var.upper_bound();
    if var == Variable::Cosine && n <= 2 {
        return Ok(bound);
    }
    let ok = |b: f64| max_rel_err(var, n, &chebyshev_fit(var, n, b), b) <= tol;
    let scale = match var {
        Variable::Angle => 1.0 / f64::from(n).sqrt(),
        Variable::Cosine => 1.0 / f64::from(n),
    };
    let mut lo = (0.05 * scale).min(0.5 * bound);
    while !ok(lo) {
        lo *= 0.5;
        if lo < 1e-12 {
            return Err(Error::Coeffs {
                n,
                msg: format!(
                    "no interval [0, b] with b >= 1e-12 keeps the relative error within {tol} \
                     ({var} variable)"
                ),
            });
        }
    }
    let mut hi;
    loop {
        hi = lo * SCAN_FACTOR;
        if hi >= bound {
            if ok(bound) {
                return Ok(bound);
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
    Ok(lo)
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
/// is reported. About 0.25 ms per `n` in a release build (0.25 s for `1..=1000`).
pub fn table(var: Variable, source: Source, lo: u32, hi: u32, tol: f64) -> Result<Vec<Entry>> {
    (lo..=hi).map(|n| entry(var, source, n, tol)).collect()
}

/// Candidates of the cosine cut-point grid search.
const CUT_CANDIDATES: usize = 400;
/// Extra samples between consecutive candidates for the running maximum of the error.
const CUT_SUBSAMPLES: usize = 4;

/// The cut point `x_cut`: beyond it the device outputs 0, which keeps the output monotone in
/// the periphery.
///
/// * Angle: the quadratic is decreasing (`a < 0`, `b < 0`), so `x_cut` is its first positive
///   root, where it reaches 0 anyway; capped at `pi/2` (also when there is no root below it).
/// * Cosine: the fit is convex (`a > 0`) and turns back up after its vertex
///   `x_v = -b / (2 a)`, so it must be cut no later than `x_v`. For a cut `c` in
///   `[x_end, min(x_v, 1)]` the device's worst absolute error is
///
///   ```text
///   cost(c) = max( max_{x in [0, c]} |clamp(q(x), 0, 1) - g(x)|,  g(c) )
///   ```
///
///   (before the cut the quadratic's error, as the device clamps it to `[0, 1]`; after it `g`
///   itself, which is largest just past the cut since `g` decreases). `x_cut` minimises it:
///   the first term grows with `c` and the second falls, so the cost is unimodal; a grid of
///   [`CUT_CANDIDATES`] candidates finds the best cell and a golden-section search refines it.
///   If `min(x_v, 1) <= x_end` the cut is `min(x_v, 1)` (the last point where `q` still
///   decreases). If the quadratic is not convex (`a <= 0`) the angle rule applies, capped at 1.
pub fn cut_point(var: Variable, n: u32, q: &Quadratic, x_end: f64) -> f64 {
    let cap = var.upper_bound();
    if var == Variable::Angle || q.a <= 0.0 {
        return q.first_positive_root(cap);
    }
    let vertex = -q.b / (2.0 * q.a);
    let lo = x_end.max(0.0);
    let hi = vertex.min(cap);
    if hi.is_nan() || hi <= lo {
        return hi.max(0.0);
    }
    let err = |x: f64| abs_err_at(Variable::Cosine, n, q, x);
    let g = |x: f64| target(Variable::Cosine, n, x);
    // Running maximum of the error from 0, sampled at the candidates c_i.
    let step = (hi - lo) / CUT_CANDIDATES as f64;
    let cand = |i: usize| {
        if i == CUT_CANDIDATES {
            hi
        } else {
            lo + step * i as f64
        }
    };
    let mut run = [0.0; CUT_CANDIDATES + 1];
    run[0] = max_abs_err(Variable::Cosine, n, q, 0.0, lo);
    for i in 1..=CUT_CANDIDATES {
        let (a, b) = (cand(i - 1), cand(i));
        let sub = (1..CUT_SUBSAMPLES)
            .map(|k| err(a + (b - a) * k as f64 / CUT_SUBSAMPLES as f64))
            .fold(err(b), f64::max);
        run[i] = run[i - 1].max(sub);
    }
    let cost_at = |i: usize| run[i].max(g(cand(i)));
    let best = (0..=CUT_CANDIDATES)
        .min_by(|&i, &j| cost_at(i).total_cmp(&cost_at(j)).then(i.cmp(&j)))
        .unwrap_or(0);
    if best == 0 && g(lo) <= run[0] {
        // The error before x_end already exceeds g(x_end): cutting any later only adds error.
        return lo;
    }
    // Refine in the two cells around the best candidate, on the exact (sampled) cost.
    let l0 = cand(best.saturating_sub(1));
    let r0 = cand((best + 1).min(CUT_CANDIDATES));
    let base = run[best.saturating_sub(1)];
    let cost = |c: f64| {
        let tail = (1..=16)
            .map(|k| err(l0 + (c - l0) * k as f64 / 16.0))
            .fold(base, f64::max);
        tail.max(g(c))
    };
    let (mut l, mut r) = (l0, r0);
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let mut x1 = r - INV_PHI * (r - l);
    let mut x2 = l + INV_PHI * (r - l);
    let (mut f1, mut f2) = (cost(x1), cost(x2));
    for _ in 0..40 {
        if f1 <= f2 {
            r = x2;
            x2 = x1;
            f2 = f1;
            x1 = r - INV_PHI * (r - l);
            f1 = cost(x1);
        } else {
            l = x1;
            x1 = x2;
            f1 = f2;
            x2 = l + INV_PHI * (r - l);
            f2 = cost(x2);
        }
    }
    let refined = 0.5 * (l + r);
    if cost(refined) <= cost_at(best) {
        refined
    } else {
        cand(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    const TOL: f64 = 0.02;

    /// The Cheb tables for n = 1..=1000, computed once for all tests.
    fn cheb_table(var: Variable) -> &'static [Entry] {
        static ANGLE: OnceLock<Vec<Entry>> = OnceLock::new();
        static COSINE: OnceLock<Vec<Entry>> = OnceLock::new();
        let cell = match var {
            Variable::Angle => &ANGLE,
            Variable::Cosine => &COSINE,
        };
        cell.get_or_init(|| table(var, Source::Cheb, 1, 1000, TOL).unwrap())
    }

    fn rel_dev_from_law(e: &Entry) -> f64 {
        (e.a / law(e.n).a - 1.0).abs()
    }

    #[test]
    fn angle_a_follows_the_paper_law() {
        let t = cheb_table(Variable::Angle);
        // SPEC: within about 1 % of -0.272 n - 0.16 for n >= 10. It holds from n = 19 on; for
        // n = 10..=18 the exact method lands 1.0-1.9 % off (A is less negative than the law),
        // and the gap shrinks monotonically with n. This records that finding exactly.
        for e in &t[18..] {
            assert!(
                rel_dev_from_law(e) < 0.01,
                "n = {}: A = {}, law {}",
                e.n,
                e.a,
                law(e.n).a
            );
        }
        let small = &t[9..18];
        for w in small.windows(2) {
            assert!(rel_dev_from_law(&w[1]) < rel_dev_from_law(&w[0]));
        }
        for e in small {
            let d = rel_dev_from_law(e);
            assert!((0.01..0.02).contains(&d), "n = {}: deviation {d}", e.n);
            assert!(e.a > law(e.n).a, "n = {}", e.n);
        }
        // Slope: the law's -0.272 per unit n, to 0.2 %.
        let slope = (t[999].a - t[99].a) / 900.0;
        assert!((slope / -0.272 - 1.0).abs() < 0.002, "slope {slope}");
    }

    #[test]
    fn angle_c_is_a_little_above_one() {
        for e in cheb_table(Variable::Angle) {
            assert!(e.c > 1.0 && e.c < 1.02, "n = {}: C = {}", e.n, e.c);
            // The relative error at x = 0 is C - 1, so it is bounded by the tolerance.
            assert!(e.c - 1.0 <= TOL);
        }
    }

    #[test]
    fn angle_b_is_near_the_paper_law_for_large_n() {
        // Not claimed by the SPEC, but a sanity check of the B expansion: within 10 % of the
        // law from n = 64 on.
        for e in &cheb_table(Variable::Angle)[63..] {
            let d = (e.b / law(e.n).b - 1.0).abs();
            assert!(d < 0.1, "n = {}: B = {}, law {}", e.n, e.b, law(e.n).b);
        }
    }

    #[test]
    fn x_end_is_the_largest_interval_within_tolerance() {
        for var in Variable::ALL {
            for n in [1, 2, 3, 5, 10, 31, 32, 100, 256, 999, 1000] {
                let b = interval_end(var, n, TOL).unwrap();
                let q = chebyshev_fit(var, n, b);
                let err = max_rel_err(var, n, &q, b);
                assert!(err <= TOL + 1e-12, "{var} n = {n}: err {err} at b = {b}");
                if b < var.upper_bound() {
                    // Tight: the error at x_end is the tolerance, not far below it.
                    assert!(err > TOL * (1.0 - 1e-6), "{var} n = {n}: err {err}");
                    let b2 = 1.01 * b;
                    let err2 = max_rel_err(var, n, &chebyshev_fit(var, n, b2), b2);
                    assert!(err2 > TOL, "{var} n = {n}: refit at 1.01 b gives {err2}");
                } else {
                    assert!(
                        var == Variable::Cosine && n <= 2,
                        "{var} n = {n} hit the bound"
                    );
                }
            }
        }
    }

    #[test]
    fn x_end_depends_on_the_tolerance() {
        let tight = interval_end(Variable::Angle, 100, 0.001).unwrap();
        let loose = interval_end(Variable::Angle, 100, 0.05).unwrap();
        let default = interval_end(Variable::Angle, 100, TOL).unwrap();
        assert!(tight < default && default < loose);
        let q = chebyshev_fit(Variable::Angle, 100, tight);
        assert!(max_rel_err(Variable::Angle, 100, &q, tight) <= 0.001 + 1e-12);
    }

    #[test]
    fn max_rel_err_matches_a_brute_force_grid() {
        // Includes quadratics whose worst point is interior (the law, C forced to 1).
        for (var, n, q, b) in [
            (Variable::Angle, 10, law(10), 0.36),
            (Variable::Angle, 1000, law(1000), 0.0365),
            (
                Variable::Angle,
                50,
                chebyshev_fit(Variable::Angle, 50, 0.2),
                0.2,
            ),
            (
                Variable::Angle,
                50,
                chebyshev_fit(Variable::Angle, 50, 0.2),
                0.1,
            ),
            (
                Variable::Cosine,
                7,
                chebyshev_fit(Variable::Cosine, 7, 0.15),
                0.15,
            ),
            (
                Variable::Cosine,
                7,
                Quadratic {
                    c: 1.0,
                    ..chebyshev_fit(Variable::Cosine, 7, 0.15)
                },
                0.15,
            ),
        ] {
            let m = 200_000;
            let brute = (0..=m)
                .map(|i| {
                    let x = b * i as f64 / m as f64;
                    let g = target(var, n, x);
                    (g - q.eval(x)).abs() / g
                })
                .fold(0.0, f64::max);
            let fast = max_rel_err(var, n, &q, b);
            assert!(
                fast >= brute * (1.0 - 1e-9),
                "{var} n = {n}: {fast} < {brute}"
            );
            assert!(
                (fast / brute - 1.0).abs() < 1e-6,
                "{var} n = {n}: {fast} vs {brute}"
            );
        }
    }

    #[test]
    fn law_reproduces_the_formulas_at_the_piece_boundaries() {
        let expect = [
            (1, -0.432, -0.176),
            (31, -8.592, -0.716),
            (32, -8.864, -0.700),
            (63, -17.296, -1.010),
            (64, -17.568, -1.020),
            (255, -69.520, -1.975),
            (256, -69.792, -1.968),
            (1000, -272.160, -4.200),
            (2000, -544.160, -7.200),
        ];
        for (n, a, b) in expect {
            let q = law(n);
            assert!((q.a - a).abs() < 1e-12, "A({n}) = {}", q.a);
            assert!((q.b - b).abs() < 1e-12, "B({n}) = {}", q.b);
            assert_eq!(q.c, 1.0);
        }
    }

    #[test]
    fn fit_interpolates_g_at_the_chebyshev_nodes() {
        for var in Variable::ALL {
            for n in [1, 2, 3, 10, 100, 1000] {
                for b in [1e-3, 0.01, 0.1, 0.5, interval_end(var, n, TOL).unwrap()] {
                    let q = chebyshev_fit(var, n, b);
                    for (k, xi) in chebyshev_nodes(b).into_iter().enumerate() {
                        let d = (q.eval(xi) - target(var, n, xi)).abs();
                        assert!(d < 1e-12, "{var} n = {n} b = {b} node {k}: {d}");
                    }
                }
            }
        }
        // Nodes are the cos(pi (k - 1/2) / 3) points mapped to [0, b].
        let nodes = chebyshev_nodes(2.0);
        let s3 = 3f64.sqrt() / 2.0;
        for (x, want) in nodes.into_iter().zip([1.0 + s3, 1.0, 1.0 - s3]) {
            assert!((x - want).abs() < 1e-15);
        }
    }

    #[test]
    fn fit_tends_to_the_taylor_polynomial_for_small_b() {
        for var in Variable::ALL {
            let n = 7;
            let small = chebyshev_fit(var, n, 1e-4);
            let limit = chebyshev_fit(var, n, 0.0);
            assert!(
                (small.a - limit.a).abs() < 1e-3 * limit.a.abs(),
                "{var}: {small:?} {limit:?}"
            );
            assert!(
                (small.b - limit.b).abs() < 1e-3,
                "{var}: {small:?} {limit:?}"
            );
            assert!(
                (small.c - limit.c).abs() < 1e-9,
                "{var}: {small:?} {limit:?}"
            );
        }
    }

    #[test]
    fn cosine_fit_is_convex_with_a_tiny_interval_at_large_n() {
        let t = cheb_table(Variable::Cosine);
        for e in &t[1..] {
            assert!(e.a > 0.0, "n = {}: a = {}", e.n, e.a);
        }
        assert!(t[999].x_end < 0.01, "x_end(1000) = {}", t[999].x_end);
        for e in t {
            let q = e.quadratic();
            let vertex = if q.a > 0.0 {
                -q.b / (2.0 * q.a)
            } else {
                f64::INFINITY
            };
            assert!(e.x_cut >= e.x_end && e.x_cut <= vertex.min(1.0), "{e:?}");
            assert!(e.max_rel_err <= TOL + 1e-12, "{e:?}");
        }
        // n <= 2: the target is a quadratic, fitted exactly on the whole domain.
        assert_eq!((t[1].a, t[1].b, t[1].c, t[1].x_end), (1.0, -2.0, 1.0, 1.0));
        assert_eq!(t[1].max_rel_err, 0.0);
    }

    #[test]
    fn cosine_cut_minimises_the_cost() {
        // Brute-force cost on a fine grid of cuts; the chosen cut must be as good, to 1e-6.
        for n in [3, 10, 100, 1000] {
            let e = entry(Variable::Cosine, Source::Cheb, n, TOL).unwrap();
            let q = e.quadratic();
            let cost = |c: f64| {
                max_abs_err(Variable::Cosine, n, &q, 0.0, c).max(target(Variable::Cosine, n, c))
            };
            let hi = (-q.b / (2.0 * q.a)).min(1.0);
            let best = (0..=2000)
                .map(|i| cost(e.x_end + (hi - e.x_end) * i as f64 / 2000.0))
                .fold(f64::INFINITY, f64::min);
            assert!(
                cost(e.x_cut) <= best * (1.0 + 1e-6),
                "n = {n}: {} > {best}",
                cost(e.x_cut)
            );
        }
    }

    #[test]
    fn angle_cut_is_the_first_root() {
        for n in [1, 10, 1000] {
            let e = entry(Variable::Angle, Source::Cheb, n, TOL).unwrap();
            let q = e.quadratic();
            assert!(
                q.eval(e.x_cut).abs() < 1e-9,
                "n = {n}: q(x_cut) = {}",
                q.eval(e.x_cut)
            );
            assert!(e.x_cut > e.x_end && e.x_cut < FRAC_PI_2);
            // Decreasing and positive on [0, x_cut).
            for i in 0..1000 {
                let x = e.x_cut * i as f64 / 1000.0;
                assert!(q.eval(x) > 0.0);
                assert!(2.0 * q.a * x + q.b <= 0.0);
            }
        }
        // No positive root below the cap: the cap.
        let flat = Quadratic {
            a: 0.0,
            b: -0.1,
            c: 1.0,
        };
        assert_eq!(cut_point(Variable::Angle, 1, &flat, 1.0), FRAC_PI_2);
        // A non-convex quadratic in the cosine variable falls back to the root rule, cap 1.
        let concave = Quadratic {
            a: -1.0,
            b: -1.0,
            c: 1.0,
        };
        let r = cut_point(Variable::Cosine, 3, &concave, 0.1);
        assert!((r - (5f64.sqrt() - 1.0) / 2.0).abs() < 1e-15);
    }

    #[test]
    fn law_with_cosine_is_an_error() {
        let err = entry(Variable::Cosine, Source::Law, 10, TOL).unwrap_err();
        match &err {
            Error::Coeffs { n, msg } => {
                assert_eq!(*n, 10);
                assert!(msg.contains("angle"), "{msg}");
            }
            other => panic!("wrong error {other:?}"),
        }
        assert!(table(Variable::Cosine, Source::Law, 1, 3, TOL).is_err());
        assert!(entry(Variable::Angle, Source::Law, 10, TOL).is_ok());
    }

    #[test]
    fn entries_of_each_source() {
        let cheb = entry(Variable::Angle, Source::Cheb, 100, TOL).unwrap();
        let c1 = entry(Variable::Angle, Source::ChebC1, 100, TOL).unwrap();
        let lw = entry(Variable::Angle, Source::Law, 100, TOL).unwrap();
        assert_eq!((c1.a, c1.b, c1.c), (cheb.a, cheb.b, 1.0));
        assert_eq!((lw.a, lw.b, lw.c), (law(100).a, law(100).b, 1.0));
        assert_eq!(c1.x_end, cheb.x_end);
        assert_eq!(lw.x_end, cheb.x_end);
        // Forcing C = 1 moves the fit off its equioscillation, so its error is larger.
        assert!(c1.max_rel_err > cheb.max_rel_err);
        assert!(c1.x_cut < cheb.x_cut);
    }

    #[test]
    fn bad_arguments_are_errors() {
        for tol in [0.0, -0.1, 1.0, 2.0, f64::NAN, f64::INFINITY] {
            assert!(interval_end(Variable::Angle, 10, tol).is_err(), "tol {tol}");
        }
        assert!(matches!(
            interval_end(Variable::Angle, 0, TOL),
            Err(Error::Coeffs { n: 0, .. })
        ));
        assert!(entry(Variable::Cosine, Source::Cheb, 0, TOL).is_err());
        assert!(table(Variable::Angle, Source::Cheb, 0, 2, TOL).is_err());
        assert!(
            table(Variable::Angle, Source::Cheb, 5, 4, TOL)
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn table_rows_match_entries() {
        let t = table(Variable::Angle, Source::ChebC1, 40, 45, TOL).unwrap();
        let ns: Vec<u32> = t.iter().map(|e| e.n).collect();
        assert_eq!(ns, (40..=45).collect::<Vec<_>>());
        assert_eq!(
            t[2],
            entry(Variable::Angle, Source::ChebC1, 42, TOL).unwrap()
        );
    }

    #[test]
    fn angle_x_end_decreases_with_n() {
        let t = cheb_table(Variable::Angle);
        for w in t.windows(2) {
            assert!(
                w[1].x_end < w[0].x_end,
                "x_end({}) >= x_end({})",
                w[1].n,
                w[0].n
            );
        }
        let c = cheb_table(Variable::Cosine);
        for w in c[1..].windows(2) {
            assert!(
                w[1].x_end < w[0].x_end,
                "cosine x_end({}) >= x_end({})",
                w[1].n,
                w[0].n
            );
        }
    }

    #[test]
    fn names_round_trip() {
        for v in Variable::ALL {
            assert_eq!(v.to_string().parse::<Variable>().unwrap(), v);
            assert_eq!(serde_json::to_string(&v).unwrap(), format!("\"{v}\""));
            assert_eq!(
                serde_json::from_str::<Variable>(&format!("\"{v}\"")).unwrap(),
                v
            );
        }
        for s in Source::ALL {
            assert_eq!(s.to_string().parse::<Source>().unwrap(), s);
            assert_eq!(serde_json::to_string(&s).unwrap(), format!("\"{s}\""));
            assert_eq!(
                serde_json::from_str::<Source>(&format!("\"{s}\"")).unwrap(),
                s
            );
        }
        assert_eq!(Source::ChebC1.to_string(), "cheb-c1");
        let e = "cheb_c1".parse::<Source>().unwrap_err();
        assert!(e.contains("cheb, cheb-c1, law"), "{e}");
        let e = "gamma".parse::<Variable>().unwrap_err();
        assert!(e.contains("angle, cosine"), "{e}");
    }
}
