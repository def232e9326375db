//! The cut point `x_cut` past which the device outputs 0: the first root for the angle, a
//! minimum-cost search for the convex cosine fit.

use super::chebyshev::{abs_err_at, max_abs_err};
use super::{Quadratic, Variable, target};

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
    let b = crate::hw::search::minimise(l0, r0, 40, 0.0, crate::hw::search::Ties::Left, &cost);
    let refined = 0.5 * (b.l + b.r);
    if cost(refined) <= cost_at(best) {
        refined
    } else {
        cand(best)
    }
}
