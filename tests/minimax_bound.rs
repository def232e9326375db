//! The minimax clamped quadratic (`minimax-quad`) against an independent lower bound on the
//! best error any quadratic can reach, so the fit is judged by a certificate and not by its
//! own search.
//!
//! The bound. Let `q` have device-style error at most `t` (output `clamp(q, 0, 1)` up to
//! its first positive root, 0 from there on). Where `t < cos^n x < 1 - t` the output is
//! above 0 (so before the cut, and equal to `min(q, 1)`) and below 1, so it is `q` itself and
//! `|q - cos^n| <= t` there: a plain linear minimax problem on the interval
//! `S(t) = {x : t < cos^n x < 1 - t}`. For any four points of `S(t0)`, the quadratic with
//! equal alternating errors `h` on them (de la Vallee Poussin) shows that no quadratic is
//! within `|h|` on all four; so if `|h| > t0`, no quadratic has error `t <= t0`
//! (`S(t0)` lies inside `S(t)`): the optimum is above `t0`. A bisection on `t0` gives the
//! largest such certified `t0`. Nothing here uses the crate's fitting code.

use chebrdf::study::methods::{FULL, Kind, Method, minimax_fit};
use std::f64::consts::FRAC_PI_2;

/// The levelled error `h` of the quadratic through four points with alternating errors.
fn levelled(g: &dyn Fn(f64) -> f64, xs: [f64; 4]) -> Option<f64> {
    // Unknowns c0, c1, c2, h: c0 + c1 x + c2 x^2 + (-1)^i h = g(x_i); Gaussian elimination.
    let mut m: Vec<[f64; 5]> = xs
        .iter()
        .enumerate()
        .map(|(i, &x)| [1.0, x, x * x, if i % 2 == 0 { 1.0 } else { -1.0 }, g(x)])
        .collect();
    for c in 0..4 {
        let p = (c..4).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[p][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, p);
        for r in 0..4 {
            if r != c {
                let f = m[r][c] / m[c][c];
                let pivot = m[c];
                for (v, pv) in m[r].iter_mut().zip(pivot) {
                    *v -= f * pv;
                }
            }
        }
    }
    Some((m[3][4] / m[3][3]).abs())
}

/// Whether some four points of `S(t0)` certify that the optimum is above `t0`.
fn certified_above(n: u32, t0: f64) -> bool {
    let g = |x: f64| x.cos().powi(n as i32);
    let inv = |v: f64| v.powf(1.0 / f64::from(n)).acos();
    let (lo, hi) = (inv(1.0 - t0), inv(t0).min(FRAC_PI_2));
    if hi <= lo {
        return false;
    }
    // The two ends of the interval and the best interior pair of a fine grid.
    let k = 160;
    let x = |i: usize| lo + (hi - lo) * i as f64 / k as f64;
    (1..k).any(|i| (i + 1..k).any(|j| levelled(&g, [lo, x(i), x(j), hi]).is_some_and(|h| h > t0)))
}

/// The largest certified lower bound, by bisection.
fn lower_bound(n: u32) -> f64 {
    let (mut lo, mut hi) = (0.0, 0.1);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if certified_above(n, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The device-style error of a method's quadratic, measured here on a dense grid (its cut
/// found here by scanning for the first non-positive value).
fn measured(m: &Method, n: u32) -> f64 {
    let q = m.quadratics(n)[0];
    let pts = 400_000;
    let mut cut = false;
    let mut worst = 0f64;
    for i in 0..=pts {
        let x = FRAC_PI_2 * i as f64 / pts as f64;
        let v = (q.a * x + q.b) * x + q.c;
        cut |= v <= 0.0;
        let out = if cut { 0.0 } else { v.min(1.0) };
        worst = worst.max((out - x.cos().powi(n as i32)).abs());
    }
    worst
}

#[test]
fn minimax_quad_is_within_a_fifth_of_an_lsb_of_the_bound() {
    let m = Method::new(Kind::MinimaxQuad);
    let c = Method::new(Kind::MinimaxQuadConcave);
    for n in [1u32, 2, 4, 7, 16, 100, 1000] {
        let lb = lower_bound(n) * FULL;
        let ub = measured(&m, n) * FULL;
        eprintln!("n = {n}: bound {lb:.3} LSB, minimax-quad {ub:.3} LSB");
        assert!(ub >= lb - 1e-6, "n = {n}: {ub} below the bound {lb}?");
        assert!(ub - lb <= 0.2, "n = {n}: {ub} LSB vs bound {lb} LSB");
        // The constrained fit: A <= 0, and no better than the unconstrained one.
        let fc = minimax_fit(n, true);
        assert!(fc.q.a <= 1e-12, "n = {n}: A = {}", fc.q.a);
        assert!(measured(&c, n) * FULL >= lb - 1e-6);
    }
}
