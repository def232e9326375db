//! The fits of the quadratic methods: the Remez exchange for the minimax quadratic on an
//! interval ([`remez_quadratic`], used per segment by `piecewise-S`) and the best single
//! clamped quadratic ([`minimax_clamped`], `minimax-quad`), which the exact search of
//! `minimax` finds.

use super::REMEZ_GRID;
use crate::device::coeffs::Quadratic;

/// Solves the 4x4 system `m z = r` by Gaussian elimination with partial pivoting.
fn solve4(mut m: [[f64; 4]; 4], mut r: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let p = (col..4).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[p][col] == 0.0 {
            return None;
        }
        m.swap(col, p);
        r.swap(col, p);
        let pivot = m[col];
        for row in col + 1..4 {
            let f = m[row][col] / pivot[col];
            for (v, p) in m[row].iter_mut().zip(pivot).skip(col) {
                *v -= f * p;
            }
            r[row] -= f * r[col];
        }
    }
    let mut z = [0.0; 4];
    for row in (0..4).rev() {
        let s: f64 = (row + 1..4).map(|k| m[row][k] * z[k]).sum();
        z[row] = (r[row] - s) / m[row][row];
    }
    Some(z)
}

/// The minimax quadratic of `f` on `[lo, hi]` (absolute error) by the Remez exchange on a
/// uniform grid of [`REMEZ_GRID`] + 1 points; returns the quadratic (in `x`) and its max error
/// on the grid.
///
/// Each iteration solves `p(u_i) + (-1)^i E = f(u_i)` on a reference of 4 points (in the
/// variable `u = (x - lo) / (hi - lo)`, for conditioning), then takes as the new reference the
/// largest-error point of each run of equal error sign, keeping the 4 consecutive ones that
/// include the global maximum. It stops when the reference no longer changes or the levelled
/// error `|E|` is within 1e-9 of the maximum (at most 40 iterations).
pub fn remez_quadratic(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> (Quadratic, f64) {
    let h = hi - lo;
    let grid: Vec<f64> = (0..=REMEZ_GRID)
        .map(|i| i as f64 / REMEZ_GRID as f64)
        .collect();
    let fv: Vec<f64> = grid.iter().map(|&u| f(lo + h * u)).collect();
    let mut refs: [usize; 4] = std::array::from_fn(|i| {
        let u = 0.5 * (1.0 - (std::f64::consts::PI * i as f64 / 3.0).cos());
        (u * REMEZ_GRID as f64).round() as usize
    });
    let mut p = [fv[0], 0.0, 0.0];
    let mut max_err = f64::INFINITY;
    for _ in 0..40 {
        let mut m = [[0.0; 4]; 4];
        let mut r = [0.0; 4];
        for (i, &k) in refs.iter().enumerate() {
            let u = grid[k];
            m[i] = [1.0, u, u * u, if i % 2 == 0 { 1.0 } else { -1.0 }];
            r[i] = fv[k];
        }
        let Some(z) = solve4(m, r) else { break };
        p = [z[0], z[1], z[2]];
        let lev = z[3].abs();
        let err: Vec<f64> = grid
            .iter()
            .zip(&fv)
            .map(|(&u, &fu)| fu - (p[0] + (p[1] + p[2] * u) * u))
            .collect();
        max_err = err.iter().fold(0.0f64, |a, e| a.max(e.abs()));
        // Extremum of each run of one sign.
        let mut ext: Vec<usize> = Vec::new();
        for (k, &e) in err.iter().enumerate() {
            match ext.last() {
                Some(&j) if (err[j] >= 0.0) == (e >= 0.0) => {
                    if e.abs() > err[j].abs() {
                        *ext.last_mut().expect("non-empty") = k;
                    }
                }
                _ => ext.push(k),
            }
        }
        if ext.len() < 4 || max_err - lev <= 1e-9 * max_err.max(1e-300) {
            break;
        }
        let gmax = (0..ext.len())
            .max_by(|&i, &j| err[ext[i]].abs().total_cmp(&err[ext[j]].abs()))
            .expect("non-empty");
        let start = (gmax.saturating_sub(3)..=gmax.min(ext.len() - 4))
            .max_by(|&i, &j| {
                let lo_of = |s: usize| {
                    (s..s + 4)
                        .map(|k| err[ext[k]].abs())
                        .fold(f64::MAX, f64::min)
                };
                lo_of(i).total_cmp(&lo_of(j))
            })
            .expect("non-empty window");
        let new = [ext[start], ext[start + 1], ext[start + 2], ext[start + 3]];
        if new == refs {
            break;
        }
        refs = new;
    }
    // Back from u to x: u = (x - lo) / h.
    let (p0, p1, p2) = (p[0], p[1] / h, p[2] / (h * h));
    let q = Quadratic {
        a: p2,
        b: p1 - 2.0 * p2 * lo,
        c: p0 - p1 * lo + p2 * lo * lo,
    };
    (q, max_err)
}

/// The best single clamped quadratic for `n` in the angle: minimises
/// `max_{x in [0, pi/2]} |clamp(q(x), 0, 1) - cos^n x|` (q cut to 0 from its first positive
/// root) over every quadratic, either sign of `A` ([`super::minimax::minimax_fit`]). Returns
/// the quadratic in `x` and its cut point.
pub fn minimax_clamped(n: u32) -> (Quadratic, f64) {
    let f = super::minimax::minimax_fit(n, false);
    (f.q, f.cut)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::coeffs::{self, Variable};

    #[test]
    fn remez_reproduces_a_quadratic_and_levels_a_cubic() {
        let (q, e) = remez_quadratic(&|x| 2.0 * x * x - 3.0 * x + 1.0, 0.5, 2.0);
        assert!(e < 1e-12, "{e}");
        assert!((q.a - 2.0).abs() < 1e-9 && (q.b + 3.0).abs() < 1e-9 && (q.c - 1.0).abs() < 1e-9);
        // x^3 on [-1, 1]: the minimax quadratic is x^3 - T3(x)/4 = (3/4) x, error 1/4.
        let (q, e) = remez_quadratic(&|x| x * x * x, -1.0, 1.0);
        assert!((e - 0.25).abs() < 1e-4, "{e}");
        assert!((q.b - 0.75).abs() < 1e-3 && q.a.abs() < 1e-6, "{q:?}");
    }

    #[test]
    fn minimax_beats_the_chebyshev_fit_over_the_whole_range() {
        for n in [1, 8, 100, 1000] {
            let (q, cut) = minimax_clamped(n);
            let mm = coeffs::max_abs_err(Variable::Angle, n, &q, 0.0, cut).max(coeffs::target(
                Variable::Angle,
                n,
                cut,
            ));
            let e = coeffs::entry(Variable::Angle, coeffs::Source::Cheb, n, 0.02).unwrap();
            let ch = coeffs::max_abs_err(Variable::Angle, n, &e.quadratic(), 0.0, e.x_cut)
                .max(coeffs::target(Variable::Angle, n, e.x_cut));
            assert!(mm < ch, "n = {n}: minimax {mm} vs chebyshev {ch}");
        }
    }
}
