//! The fits of the quadratic methods: the Remez exchange for the minimax quadratic on an
//! interval ([`remez_quadratic`], used per segment by `piecewise-S`) and the best single
//! clamped quadratic ([`minimax_clamped`], `minimax-quad`) by Nelder-Mead from Remez starts.

use super::REMEZ_GRID;
use crate::device::coeffs::{self, Quadratic, Variable};
use std::f64::consts::FRAC_PI_2;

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

/// Points of the grid in `u = x sqrt(n)` on which [`minimax_clamped`] measures the error,
/// over `[0, min(8, sqrt(n) pi/2)]` (`cos^n` is below 1e-13 past `u = 8`), plus
/// [`MINIMAX_TAIL`] points over the rest of `[0, pi/2]`.
pub const MINIMAX_GRID: usize = 800;
pub const MINIMAX_TAIL: usize = 64;

/// The device-style output of a quadratic: clamped to `[0, 1]`, 0 from its first positive
/// root on.
fn clamped_cut(q: &Quadratic, cut: f64, x: f64) -> f64 {
    if x >= cut {
        0.0
    } else {
        q.eval(x).clamp(0.0, 1.0)
    }
}

/// The best single quadratic for `n` in the angle: minimises
/// `max_{x in [0, pi/2]} |clamp(q(x), 0, 1) - cos^n x|` (q cut to 0 from its first positive
/// root), see the module docs. Returns the quadratic in `x` and its cut point.
pub fn minimax_clamped(n: u32) -> (Quadratic, f64) {
    let sn = f64::from(n).sqrt();
    let u_top = FRAC_PI_2 * sn;
    let u_end = u_top.min(8.0);
    let mut us: Vec<f64> = (0..=MINIMAX_GRID)
        .map(|i| u_end * i as f64 / MINIMAX_GRID as f64)
        .collect();
    if u_top > u_end {
        us.extend(
            (1..=MINIMAX_TAIL).map(|i| u_end + (u_top - u_end) * i as f64 / MINIMAX_TAIL as f64),
        );
    }
    let gs: Vec<f64> = us
        .iter()
        .map(|&u| coeffs::target(Variable::Angle, n, u / sn))
        .collect();
    // The objective in u-space parameters (a, b, c): q(u) = (a u + b) u + c.
    let objective = |p: &[f64; 3]| -> f64 {
        let q = Quadratic {
            a: p[0],
            b: p[1],
            c: p[2],
        };
        let cut = q.first_positive_root(u_top);
        us.iter().zip(&gs).fold(0.0f64, |m, (&u, &g)| {
            m.max((clamped_cut(&q, cut, u) - g).abs())
        })
    };
    // Starts: Remez fits of the Gaussian-like target on [0, Z] for several Z, and the
    // paper's Chebyshev fit.
    let g_u = |u: f64| coeffs::target(Variable::Angle, n, u / sn);
    let mut starts: Vec<[f64; 3]> = [1.5, 2.0, 2.5, 3.0, 3.5]
        .iter()
        .map(|&z: &f64| {
            let q = remez_quadratic(&g_u, 0.0, z.min(u_top)).0;
            [q.a, q.b, q.c]
        })
        .collect();
    if let Ok(e) = coeffs::entry(Variable::Angle, coeffs::Source::Cheb, n, 0.02) {
        starts.push([e.a / f64::from(n), e.b / sn, e.c]);
    }
    let mut best = starts
        .iter()
        .copied()
        .min_by(|p, q| objective(p).total_cmp(&objective(q)))
        .expect("non-empty starts");
    let mut best_v = objective(&best);
    for _ in 0..8 {
        let (p, v) = nelder_mead(&objective, best, 0.05, 400);
        let gain = best_v - v;
        if v < best_v {
            best = p;
            best_v = v;
        }
        if gain < 1e-7 {
            break;
        }
    }
    // Back to x: u = x sqrt(n).
    let nf = f64::from(n);
    let q = Quadratic {
        a: best[0] * nf,
        b: best[1] * sn,
        c: best[2],
    };
    (q, q.first_positive_root(FRAC_PI_2))
}

/// Nelder-Mead minimisation of `f` from `x0` with initial steps `step (|x0_i| + 0.1)`
/// (standard coefficients 1, 2, 0.5, 0.5); returns the best point and value.
fn nelder_mead(
    f: &dyn Fn(&[f64; 3]) -> f64,
    x0: [f64; 3],
    step: f64,
    iters: usize,
) -> ([f64; 3], f64) {
    let mut pts: Vec<([f64; 3], f64)> = (0..4)
        .map(|i| {
            let mut p = x0;
            if i > 0 {
                p[i - 1] += step * (x0[i - 1].abs() + 0.1);
            }
            (p, f(&p))
        })
        .collect();
    for _ in 0..iters {
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let centroid: [f64; 3] =
            std::array::from_fn(|k| pts[..3].iter().map(|p| p.0[k]).sum::<f64>() / 3.0);
        let along = |t: f64| -> [f64; 3] {
            std::array::from_fn(|k| centroid[k] + t * (pts[3].0[k] - centroid[k]))
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < pts[0].1 {
            let xe = along(-2.0);
            let fe = f(&xe);
            pts[3] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < pts[2].1 {
            pts[3] = (xr, fr);
        } else {
            let xc = if fr < pts[3].1 {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&xc);
            if fc < pts[3].1.min(fr) {
                pts[3] = (xc, fc);
            } else {
                let x_best = pts[0].0;
                for p in pts.iter_mut().skip(1) {
                    p.0 = std::array::from_fn(|k| x_best[k] + 0.5 * (p.0[k] - x_best[k]));
                    p.1 = f(&p.0);
                }
            }
        }
        let spread = pts.iter().map(|p| p.1).fold(f64::MIN, f64::max)
            - pts.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        if spread < 1e-12 {
            break;
        }
    }
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    pts[0]
}

#[cfg(test)]
mod tests {
    use super::*;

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
