//! The true minimax clamped quadratic per n (`minimax-quad`, and `minimax-quad-concave` with
//! `A <= 0`): a family of small linear programs, one per candidate cut, solved exactly on a
//! grid, then checked on a grid ten times denser.
//!
//! The device-style output of a quadratic `q` is `clamp(q, 0, 1)` up to its first positive
//! root `R` and 0 from there on, so the error is not linear in `q`'s coefficients. It becomes
//! linear once `R` is fixed: write `q(u) = (R - u)(p + s u)` (in the scaled variable
//! `u = x sqrt(n)`, where `cos^n` is close to `exp(-u^2 / 2)` for every n). Then, with
//! `g = cos^n`:
//!
//! * past `R` the output is 0 and the error is at most `g(R)` (g falls): `t >= g(R)`;
//! * before `R`, `q - g >= -t` (the clamp at 1 cannot help a value below `g`);
//! * before `R`, `q - g <= t`, but only where `g < 1 - t`: elsewhere the clamp at 1 keeps
//!   the output within `1 - g <= t` whatever `q` is. Which points those are depends on `t`;
//!   with the first `k` grid points left out of this side, the error is
//!   `max(phi(k), 1 - g(u_(k-1)))`, `phi` the LP's optimum, falling in `k` while the second
//!   term rises: a binary search finds the best `k`.
//!
//! Each LP (variables `p`, `s`, `t`; minimise `t`) is solved by a cutting-plane exchange:
//! the optimum of a small working set of constraints is a vertex, found by trying every
//! triple of them; the most violated grid constraint joins the set until none is violated.
//! That gives the optimum for the grid exactly (to rounding). The outer search over `R` is a
//! scan and a golden-section refinement around its best point. A root found earlier than `R`
//! (a convex `q` dipping below 0) is harmless: the lower constraints force `g <= t` there.
//! `A <= 0` is the extra row `s >= 0` (`A = -s`).
//!
//! Either sign of `A` is allowed by default: at small n the best quadratic is convex. The
//! concave one is what the angle datapath's monotone output rounding assumes.

use crate::device::coeffs::Quadratic;
use std::f64::consts::FRAC_PI_2;

/// Grid points in `u` over `[0, u_max]` on which the LPs are solved.
pub const MINIMAX_GRID: usize = 2000;
/// Points over `[0, pi/2]` in `x` (and as many over the highlight) of the dense check.
pub const MINIMAX_CHECK: usize = 20_000;

/// One fit: the quadratic in `x`, its cut, its max error on the LP grid and on the dense
/// check grid (both as fractions of full scale).
#[derive(Clone, Copy, Debug)]
pub struct MinimaxFit {
    pub q: Quadratic,
    pub cut: f64,
    pub grid_err: f64,
    pub dense_err: f64,
}

/// A constraint `a p + b s + tau t >= gamma`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Row {
    a: f64,
    b: f64,
    tau: f64,
    gamma: f64,
}

impl Row {
    fn slack(&self, z: [f64; 3]) -> f64 {
        self.a * z[0] + self.b * z[1] + self.tau * z[2] - self.gamma
    }
}

/// The 3x3 system of three rows held with equality, by Cramer's rule; `None` if singular.
fn vertex(r: [&Row; 3]) -> Option<[f64; 3]> {
    let m = r.map(|x| [x.a, x.b, x.tau]);
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(m);
    let scale: f64 = m.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if d.abs() <= 1e-13 * scale.powi(3) {
        return None;
    }
    let g = r.map(|x| x.gamma);
    Some(std::array::from_fn(|col| {
        let mut mc = m;
        for (row, gv) in mc.iter_mut().zip(g) {
            row[col] = gv;
        }
        det3(mc) / d
    }))
}

/// The optimum (least `t`) of the working set: the best vertex feasible for all its rows.
fn solve_small(w: &[Row]) -> Option<[f64; 3]> {
    let mut best: Option<[f64; 3]> = None;
    for i in 0..w.len() {
        for j in i + 1..w.len() {
            for k in j + 1..w.len() {
                let Some(z) = vertex([&w[i], &w[j], &w[k]]) else {
                    continue;
                };
                if best.is_some_and(|b| z[2] >= b[2]) {
                    continue;
                }
                if w.iter()
                    .all(|r| r.slack(z) >= -1e-12 * (1.0 + r.gamma.abs()))
                {
                    best = Some(z);
                }
            }
        }
    }
    best
}

/// Minimises `t` over all `rows` by the cutting-plane exchange from the working set `init`
/// (indices into `rows`, with the `fixed` rows always in the set; together they must bound
/// the problem: `fixed` holds `t >= g(R)`). Returns the optimum and the rows tight there,
/// which start the next, nearby problem (the next cut or clamp split) close to its answer.
fn solve_lp(rows: &[Row], fixed: &[Row], init: &[usize]) -> Option<([f64; 3], Vec<usize>)> {
    let mut idx: Vec<usize> = init.iter().copied().filter(|&i| i < rows.len()).collect();
    let set = |idx: &[usize]| -> Vec<Row> {
        fixed
            .iter()
            .copied()
            .chain(idx.iter().map(|&i| rows[i]))
            .collect()
    };
    let mut z = solve_small(&set(&idx))?;
    for _ in 0..150 {
        let (worst, v) = rows
            .iter()
            .enumerate()
            .map(|(i, r)| (i, -r.slack(z)))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        if v <= 1e-13 {
            idx.retain(|&i| rows[i].slack(z).abs() <= 1e-9);
            return Some((z, idx));
        }
        // Keep the set small: the rows tight at the optimum, then the new one; and never
        // more than 24 (the newest), which bounds the vertex search (C(26, 3) triples) where
        // many rows are tight at once.
        if idx.len() > 20 {
            idx.retain(|&i| rows[i].slack(z).abs() <= 1e-10);
        }
        if idx.len() > 24 {
            idx.drain(..idx.len() - 24);
        }
        idx.push(worst);
        z = solve_small(&set(&idx))?;
    }
    Some((z, idx))
}

/// The target and the grid for one n, in `u = x sqrt(n)`.
struct Problem {
    sn: f64,
    /// `u` past which there is no cut within `[0, pi/2]`.
    u_top: f64,
    us: Vec<f64>,
    gs: Vec<f64>,
    concave: bool,
}

impl Problem {
    fn new(n: u32, concave: bool) -> Problem {
        let sn = f64::from(n).sqrt();
        let u_top = FRAC_PI_2 * sn;
        let u_max = u_top.min(5.0);
        let us: Vec<f64> = (0..=MINIMAX_GRID)
            .map(|i| u_max * i as f64 / MINIMAX_GRID as f64)
            .collect();
        let gs = us.iter().map(|&u| g_of(n, u / sn)).collect();
        Problem {
            sn,
            u_top,
            us,
            gs,
            concave,
        }
    }

    fn g_at(&self, u: f64) -> f64 {
        if u >= self.u_top {
            0.0
        } else {
            (u / self.sn).cos().powf(self.sn * self.sn)
        }
    }

    /// The best error and `(p, s)` for the root `r`; `warm` holds the grid points (as
    /// `(upper side, index)`) tight at the previous optimum and is updated.
    fn at_root(&self, r: f64, warm: &mut Vec<(bool, usize)>) -> Option<(f64, [f64; 2])> {
        let m = self.us.partition_point(|&u| u < r);
        if m < 3 {
            return None;
        }
        let row = |upper: bool, i: usize| {
            let (u, d) = (self.us[i], r - self.us[i]);
            let sg = if upper { -1.0 } else { 1.0 };
            Row {
                a: sg * d,
                b: sg * d * u,
                tau: 1.0,
                gamma: sg * self.gs[i],
            }
        };
        let mut fixed = vec![Row {
            a: 0.0,
            b: 0.0,
            tau: 1.0,
            gamma: self.g_at(r),
        }];
        if self.concave {
            fixed.push(Row {
                a: 0.0,
                b: 1.0,
                tau: 0.0,
                gamma: 0.0,
            });
        }
        // phi(k): the upper side left out on the first k points. Rows: the lower side on
        // every point, then the upper side on points k..m.
        let mut phi = |k: usize| -> Option<(f64, [f64; 2])> {
            let rows: Vec<Row> = (0..m)
                .map(|i| row(false, i))
                .chain((k..m).map(|i| row(true, i)))
                .collect();
            let to_idx = |(up, i): (bool, usize)| match up {
                false if i < m => Some(i),
                true if i >= k && i < m => Some(m + i - k),
                _ => None,
            };
            let mut init: Vec<usize> = warm.iter().filter_map(|&w| to_idx(w)).collect();
            if init.len() < 3 {
                for f in [0.0, 0.3, 0.6, 0.9] {
                    let i = ((m - 1) as f64 * f) as usize;
                    init.extend(to_idx((false, i)));
                    init.extend(to_idx((true, i)));
                }
            }
            let (z, tight) = solve_lp(&rows, &fixed, &init)?;
            *warm = tight
                .into_iter()
                .map(|j| if j < m { (false, j) } else { (true, j - m + k) })
                .collect();
            let clamp_side = if k == 0 { 0.0 } else { 1.0 - self.gs[k - 1] };
            Some((z[2].max(clamp_side), [z[0], z[1]]))
        };
        // Only points with g >= 0.85 can usefully be left out (no fit is 38 LSB off).
        let k_hi = self.gs[..m].partition_point(|&g| g >= 0.85);
        let (mut lo, mut hi) = (0usize, k_hi);
        let mut best = phi(0)?;
        // max(phi(k), clamp(k)): phi falls, clamp rises; binary search for the crossing,
        // keeping the best value seen.
        while lo < hi {
            let mid = (lo + hi).div_ceil(2);
            let v = phi(mid)?;
            let clamp_side = 1.0 - self.gs[mid - 1];
            if v.0 < best.0 {
                best = v;
            }
            if clamp_side >= v.0 {
                hi = mid - 1;
            } else {
                lo = mid;
            }
        }
        Some(best)
    }
}

fn g_of(n: u32, x: f64) -> f64 {
    crate::device::coeffs::target(crate::device::coeffs::Variable::Angle, n, x)
}

/// The device-style clamped error of `q` (in `x`) on a dense grid: `MINIMAX_CHECK` points
/// over `[0, pi/2]` and as many over the highlight `[0, min(pi/2, 6 / sqrt(n))]`, with the
/// cut's step itself (the value just past the cut).
pub fn dense_error(n: u32, q: &Quadratic) -> f64 {
    let cut = q.first_positive_root(FRAC_PI_2);
    let top = FRAC_PI_2.min(6.0 / f64::from(n).sqrt());
    let out = |x: f64| {
        if x >= cut {
            0.0
        } else {
            q.eval(x).clamp(0.0, 1.0)
        }
    };
    let grid = (0..=MINIMAX_CHECK).flat_map(|i| {
        let f = i as f64 / MINIMAX_CHECK as f64;
        [FRAC_PI_2 * f, top * f]
    });
    grid.chain(std::iter::once(cut))
        .map(|x| (out(x) - g_of(n, x)).abs())
        .fold(0.0, f64::max)
}

/// The minimax clamped quadratic for `n` (module docs), `A <= 0` if `concave`.
///
/// The unconstrained fit is the better (on the dense check) of its own search and the
/// concave one, which is feasible for it: at n = 1 the exchange without the `s >= 0` row can
/// stall above the optimum (tests/minimax_bound.rs holds the result against a lower bound).
pub fn minimax_fit(n: u32, concave: bool) -> MinimaxFit {
    let f = search(n, concave);
    if concave {
        return f;
    }
    let c = search(n, true);
    if c.dense_err < f.dense_err { c } else { f }
}

fn search(n: u32, concave: bool) -> MinimaxFit {
    let p = Problem::new(n, concave);
    // Roots from where cos^n is 0.1 (no fit is 25 LSB off) to well past the highlight
    // (or past pi/2 at small n, where the best quadratic need not reach 0 in range).
    let u_of = |g: f64| (g.powf(1.0 / (p.sn * p.sn))).acos() * p.sn;
    let r_lo = u_of(0.1);
    let r_hi = if p.u_top < 5.0 {
        2.0 * p.u_top
    } else {
        u_of(1e-4)
    };
    let mut warm = Vec::new();
    let mut eval = |r: f64| p.at_root(r, &mut warm).map_or(f64::INFINITY, |v| v.0);
    const SCAN: usize = 24;
    let rs: Vec<f64> = (0..=SCAN)
        .map(|i| r_lo + (r_hi - r_lo) * i as f64 / SCAN as f64)
        .collect();
    let vs: Vec<f64> = rs.iter().map(|&r| eval(r)).collect();
    let kb = (0..vs.len())
        .min_by(|&i, &j| vs[i].total_cmp(&vs[j]))
        .expect("non-empty scan");
    // Golden section between the best point's neighbours.
    let g = crate::hw::search::minimise(
        rs[kb.saturating_sub(1)],
        rs[(kb + 1).min(SCAN)],
        30,
        1e-7,
        crate::hw::search::Ties::Right,
        &mut eval,
    );
    let mut cands = [(rs[kb], vs[kb]), (g.x1, g.f1), (g.x2, g.f2)];
    cands.sort_by(|x, y| x.1.total_cmp(&y.1));
    let r = cands[0].0;
    let (grid_err, [pp, s]) = p
        .at_root(r, &mut Vec::new())
        .expect("the best root was evaluated");
    // q(u) = (r - u)(pp + s u) = -s u^2 + (s r - pp) u + pp r; back to x: u = x sqrt(n).
    let nf = f64::from(n);
    let q = Quadratic {
        a: -s * nf,
        b: (s * r - pp) * p.sn,
        c: pp * r,
    };
    MinimaxFit {
        q,
        cut: q.first_positive_root(FRAC_PI_2),
        grid_err,
        dense_err: dense_error(n, &q),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_lp_finds_the_chebyshev_line() {
        // min t s.t. |p + s u - u^2| <= t on u in {0, 0.5, 1}: the line u - 1/8, t = 1/8.
        let pts: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        let mut rows = Vec::new();
        for &u in &pts {
            rows.push(Row {
                a: 1.0,
                b: u,
                tau: 1.0,
                gamma: u * u,
            });
            rows.push(Row {
                a: -1.0,
                b: -u,
                tau: 1.0,
                gamma: -u * u,
            });
        }
        let fixed = [Row {
            a: 0.0,
            b: 0.0,
            tau: 1.0,
            gamma: 0.0,
        }];
        let (z, _) = solve_lp(&rows, &fixed, &[0, 201, 101]).unwrap();
        assert!((z[2] - 0.125).abs() < 1e-12, "{z:?}");
        assert!(
            (z[1] - 1.0).abs() < 1e-9 && (z[0] + 0.125).abs() < 1e-9,
            "{z:?}"
        );
    }

    /// The grid optimum is below the true one (fewer constraints), the dense check above it
    /// (a feasible fit measured finely): their gap bounds how far off the fit is. It is up to
    /// about 0.1 LSB where the error curve turns between grid points (the clamp at 1).
    #[test]
    fn dense_check_agrees_with_the_grid() {
        for n in [1, 4, 40, 600] {
            for concave in [false, true] {
                let f = minimax_fit(n, concave);
                assert!(
                    f.dense_err >= f.grid_err - 1e-9 && f.dense_err - f.grid_err < 0.15 / 255.0,
                    "n = {n}: {f:?}"
                );
            }
        }
    }
}
