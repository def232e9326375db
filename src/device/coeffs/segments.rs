//! Piecewise quadratics for the explog unit's two tables: a function on `[lo, hi)` cut into
//! equal segments, and on each segment the 3-node Chebyshev interpolant (the paper's own
//! fit, [`chebyshev_nodes`] on the segment) in the segment's local variable `r` in `[0, 1)`:
//!
//! ```text
//!   segment i covers [lo + i h, lo + (i + 1) h),  h = (hi - lo) / segments
//!   p_i(r) = a_i r^2 + b_i r + c_i  ~=  g(lo + (i + r) h),   r in [0, 1)
//! ```
//!
//! The local variable keeps every coefficient of order `h^k g^(k)` and the Horner operand the
//! segment's low address bits, as in the hardware. Plain `f64` and deterministic; the
//! quantisation and the monotone repair are the table block's (`blocks::seg_table`), which
//! evaluates the words with the datapath's own arithmetic.

use super::chebyshev_nodes;

/// The float coefficients `[a, b, c]` of each segment, in order.
pub fn fit(g: impl Fn(f64) -> f64, lo: f64, hi: f64, segments: u32) -> Vec<[f64; 3]> {
    let h = (hi - lo) / segments as f64;
    let nodes = chebyshev_nodes(1.0);
    (0..segments)
        .map(|i| {
            let y = nodes.map(|r| g(lo + (i as f64 + r) * h));
            interpolate(nodes, y)
        })
        .collect()
}

/// The quadratic `[a, b, c]` through the three points `(x_k, y_k)` (Lagrange, expanded).
pub fn interpolate(x: [f64; 3], y: [f64; 3]) -> [f64; 3] {
    let mut q = [0.0; 3];
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let w = y[k] / ((x[k] - x[i]) * (x[k] - x[j]));
        // w (r - x_i)(r - x_j) = w r^2 - w (x_i + x_j) r + w x_i x_j
        q[0] += w;
        q[1] -= w * (x[i] + x[j]);
        q[2] += w * x[i] * x[j];
    }
    q
}

/// The value of `[a, b, c]` at `r`.
pub fn eval(q: &[f64; 3], r: f64) -> f64 {
    (q[0] * r + q[1]) * r + q[2]
}

/// The largest `|g - p|` over a fine grid of every segment (an estimate: the grid has 64
/// points per segment, and the Chebyshev error curve has three humps).
pub fn max_err(g: impl Fn(f64) -> f64, lo: f64, hi: f64, q: &[[f64; 3]]) -> f64 {
    let h = (hi - lo) / q.len() as f64;
    let mut worst = 0f64;
    for (i, s) in q.iter().enumerate() {
        for k in 0..=64 {
            let r = k as f64 / 64.0;
            worst = worst.max((g(lo + (i as f64 + r) * h) - eval(s, r)).abs());
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_passes_through_its_points() {
        let x = [0.9, 0.5, 0.1];
        let y = [2.0, -1.0, 0.5];
        let q = interpolate(x, y);
        for k in 0..3 {
            assert!((eval(&q, x[k]) - y[k]).abs() < 1e-12);
        }
        // A quadratic is reproduced exactly.
        let g = |r: f64| 3.0 * r * r - 2.0 * r + 0.25;
        let q = interpolate(x, x.map(g));
        assert!((q[0] - 3.0).abs() < 1e-12 && (q[1] + 2.0).abs() < 1e-12);
    }

    /// The error of a Chebyshev quadratic falls like `h^3 |g'''| / 192` (the bound of the
    /// 3-node interpolant); for log2 on [1, 2), `|g'''| <= 2 / ln 2`.
    #[test]
    fn log2_error_follows_the_chebyshev_bound() {
        let g = |m: f64| m.log2();
        for segs in [8u32, 32, 64] {
            let q = fit(g, 1.0, 2.0, segs);
            let h = 1.0 / segs as f64;
            let bound = h.powi(3) * (2.0 / std::f64::consts::LN_2) / 192.0;
            let e = max_err(g, 1.0, 2.0, &q);
            assert!(e <= bound * 1.01, "{segs}: {e} > {bound}");
            assert!(e >= bound * 0.2, "{segs}: {e} suspiciously small");
        }
    }
}
