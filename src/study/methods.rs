//! The comparison methods of SPEC section 9: other ways to compute or approximate `cos^n`,
//! each as a float model beside the device, with the operators a datapath for it needs.
//!
//! Every method is a function of `c = cos gamma` (or of the angle `x = gamma`) and the
//! exponent `n`, giving a value in `[0, 1]`; `c <= 0` gives 0 for all of them. The float
//! models are not quantised (except where the method *is* a quantisation: the tables store
//! rounded entries), so their error is the approximation error alone; a hardware version
//! adds up to half an LSB of output rounding. The device itself is a [`Device`]: the
//! bit-true model of a [`Design`], whose error includes every quantisation.
//!
//! | method | formula |
//! |---|---|
//! | `pow` | `c^n` in f64 (the reference itself) |
//! | `exp2-log2` | `exp2(n log2 c)` in f32, as a GPU special-function unit does it |
//! | `schlick` | `c / (n - n c + c)` (Schlick 1994) |
//! | `lyon-k` | `max(0, 1 - (n / 2^k) (1 - c))^(2^k)`, k squarings (Lyon 1993) |
//! | `kuijk-blake` | `1 - x^2 / (a b)` for `x < a`, `(x - b)^2 / (b (b - a))` for `a <= x < b`, 0 beyond |
//! | `table-M` | `cos^n` tabulated per n at M points of `t = 1 - c`, nearest cell |
//! | `table-M-lerp` | the same with linear interpolation between M + 1 points |
//! | `minimax-quad` | the best single quadratic in `x` per n (minimax absolute error, clamped) |
//! | `piecewise-S` | S quadratics in `x` per n on equal segments, each minimax |
//!
//! Fitting. The piecewise segments are fitted by the Remez exchange ([`remez_quadratic`]) on a
//! grid of [`REMEZ_GRID`] points per segment, which for a smooth function and a degree-2
//! polynomial converges to the minimax fit in a few iterations. The single quadratic is not a
//! linear problem: its output is clamped to `[0, 1]` and cut to 0 past its first root, and
//! the best fit uses both (it overshoots 1 near the centre, where the clamp makes it exact,
//! and it is cut where `cos^n` is still well above 0). [`minimax_clamped`] minimises the true
//! objective `max_x |clamp(q(x)) - cos^n x|` by Nelder-Mead in the scaled variable
//! `u = x sqrt(n)` (where `cos^n` is close to `exp(-u^2 / 2)` for every n), started from Remez
//! fits on several intervals and restarted until it stops improving: the result is a
//! feasible quadratic, so its error is an upper bound of the true minimax, and tight in
//! practice (restarts move it by well under 1e-4).
//!
//! Operators. [`Ops`] lists the arithmetic units of a datapath for each method at the
//! nominal widths of the device's defaults (16-bit argument and coefficients, 8-bit output,
//! n up to 1000). The N . H dot product in front, which every method needs, is not counted in
//! any row. Where a method needs the angle it uses the device's angle unit (one square root
//! and three multipliers, `angle_unit`).

use crate::cost;
use crate::device::coeffs::{self, Quadratic, Variable};
use crate::device::config::ArgMode;
use crate::device::design::Design;
use crate::inputs::workload::Sample;
use crate::models::ideal::cos_gamma;
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::sync::OnceLock;

/// The largest exponent the methods are built for (the paper's range).
pub const N_MAX: u32 = 1000;
/// The output width the methods are judged at (SPEC section 8: a display's 8 bits).
pub const W_OUT: u32 = 8;
/// Full scale of the output code, `2^W_OUT - 1`.
pub const FULL: f64 = ((1u32 << W_OUT) - 1) as f64;
/// Nominal datapath width of the methods' operators (the device's default `w_x`, `w_coef`).
pub const W_NOM: u32 = 16;
/// Width of the `n` port for `N_MAX`.
pub const W_N: u32 = 10;
/// Bits of a table entry without interpolation: the output code itself.
pub const W_ENTRY: u32 = W_OUT;
/// Bits of a table entry with interpolation: two guard bits below the output's LSB.
pub const W_ENTRY_LERP: u32 = W_OUT + 2;
/// Grid points per interval of the Remez exchange.
pub const REMEZ_GRID: usize = 512;

/// Where the argument-side span of a method ends: the angle past which `cos^n` is below half
/// an LSB of the 8-bit output, so that outputting 0 there costs at most half an LSB.
pub fn half_lsb_angle(n: u32) -> f64 {
    half_lsb_cos(n).acos()
}

/// `cos` of [`half_lsb_angle`]: `(0.5 / FULL)^(1/n)`.
pub fn half_lsb_cos(n: u32) -> f64 {
    (0.5 / FULL).powf(1.0 / f64::from(n))
}

/// One comparison method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    Pow,
    Exp2Log2,
    Schlick,
    /// Lyon with `k` squarings.
    Lyon(u32),
    KuijkBlake,
    /// A table of `entries` cells per n in `t = 1 - c`, with or without interpolation.
    Table {
        entries: u32,
        lerp: bool,
    },
    /// The best single clamped quadratic in the angle.
    MinimaxQuad,
    /// `segments` minimax quadratics in the angle.
    Piecewise(u32),
}

impl Kind {
    /// The methods of the report, in its order.
    pub const ALL: [Kind; 14] = [
        Kind::Pow,
        Kind::Exp2Log2,
        Kind::Schlick,
        Kind::Lyon(2),
        Kind::Lyon(3),
        Kind::Lyon(4),
        Kind::KuijkBlake,
        Kind::Table {
            entries: 256,
            lerp: false,
        },
        Kind::Table {
            entries: 32,
            lerp: true,
        },
        Kind::Table {
            entries: 128,
            lerp: true,
        },
        Kind::MinimaxQuad,
        Kind::Piecewise(2),
        Kind::Piecewise(4),
        Kind::Piecewise(8),
    ];

    /// Whether the method works on the angle (and so needs an angle unit).
    pub fn needs_angle(&self) -> bool {
        matches!(
            self,
            Kind::KuijkBlake | Kind::MinimaxQuad | Kind::Piecewise(_)
        )
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Kind::Pow => f.write_str("pow"),
            Kind::Exp2Log2 => f.write_str("exp2-log2"),
            Kind::Schlick => f.write_str("schlick"),
            Kind::Lyon(k) => write!(f, "lyon-{k}"),
            Kind::KuijkBlake => f.write_str("kuijk-blake"),
            Kind::Table {
                entries,
                lerp: false,
            } => write!(f, "table-{entries}"),
            Kind::Table {
                entries,
                lerp: true,
            } => write!(f, "table-{entries}-lerp"),
            Kind::MinimaxQuad => f.write_str("minimax-quad"),
            Kind::Piecewise(s) => write!(f, "piecewise-{s}"),
        }
    }
}

/// What a method keeps per exponent (fitted once, on first use).
#[derive(Clone, Debug)]
enum PerN {
    None,
    /// Kuijk-Blake's `a`, `b`, `1 / (a b)`, `1 / (b (b - a))`.
    KuijkBlake {
        a: f64,
        b: f64,
        ka: f64,
        kb: f64,
    },
    /// A table: `span` of `t` covered (a power of two), and the stored (rounded) values.
    Table {
        span: f64,
        values: Vec<f64>,
    },
    /// A clamped quadratic in `x`, 0 from `cut` on.
    Quad {
        q: Quadratic,
        cut: f64,
    },
    /// Segments `[bounds[k], bounds[k+1])`, each a quadratic in `x - bounds[k]`; 0 past the
    /// last bound.
    Pieces {
        bounds: Vec<f64>,
        quads: Vec<Quadratic>,
    },
}

/// A method with its per-n data, fitted lazily (and thread-safely) for each `n` used.
pub struct Method {
    pub kind: Kind,
    per_n: Vec<OnceLock<PerN>>,
}

impl Method {
    pub fn new(kind: Kind) -> Method {
        Method {
            kind,
            per_n: (0..N_MAX).map(|_| OnceLock::new()).collect(),
        }
    }

    /// All methods of [`Kind::ALL`].
    pub fn all() -> Vec<Method> {
        Kind::ALL.into_iter().map(Method::new).collect()
    }

    pub fn name(&self) -> String {
        self.kind.to_string()
    }

    /// Fits the per-n data of `n` now (the report does it in parallel before timing).
    pub fn prepare(&self, n: u32) {
        let _ = self.data(n);
    }

    fn data(&self, n: u32) -> &PerN {
        assert!((1..=N_MAX).contains(&n), "n = {n} outside 1..={N_MAX}");
        self.per_n[n as usize - 1].get_or_init(|| fit(self.kind, n))
    }

    /// The method's value for `c = cos gamma` and exponent `n`, in `[0, 1]`.
    ///
    /// # Panics
    /// If `n` is outside `1..=N_MAX`.
    pub fn eval(&self, c: f64, n: u32) -> f64 {
        if c <= 0.0 {
            return 0.0;
        }
        let c = c.min(1.0);
        let nf = f64::from(n);
        match (self.kind, self.data(n)) {
            (Kind::Pow, _) => c.powi(n as i32),
            (Kind::Exp2Log2, _) => {
                let (cf, nf) = (c as f32, n as f32);
                f64::from((nf * cf.log2()).exp2())
            }
            (Kind::Schlick, _) => c / (nf - nf * c + c),
            (Kind::Lyon(k), _) => {
                let mut y = (1.0 - nf / f64::from(1u32 << k) * (1.0 - c)).max(0.0);
                for _ in 0..k {
                    y *= y;
                }
                y
            }
            (Kind::Table { lerp, .. }, PerN::Table { span, values }) => {
                table_lookup(values, *span, 1.0 - c, lerp)
            }
            _ => self.eval_x(c.acos(), n),
        }
    }

    /// The method's value for the angle `x = gamma` in radians; angle-based methods are
    /// evaluated directly, the others at `cos x`.
    pub fn eval_x(&self, x: f64, n: u32) -> f64 {
        if x >= FRAC_PI_2 {
            return 0.0;
        }
        match self.data(n) {
            PerN::KuijkBlake { a, b, ka, kb } => {
                if x < *a {
                    1.0 - x * x * ka
                } else if x < *b {
                    (x - b) * (x - b) * kb
                } else {
                    0.0
                }
            }
            PerN::Quad { q, cut } => {
                if x >= *cut {
                    0.0
                } else {
                    q.eval(x).clamp(0.0, 1.0)
                }
            }
            PerN::Pieces { bounds, quads } => {
                // The comparators: the segment is the number of bounds at or below x.
                let k = bounds[1..].iter().take_while(|&&b| x >= b).count();
                if k >= quads.len() {
                    0.0
                } else {
                    quads[k].eval(x - bounds[k]).clamp(0.0, 1.0)
                }
            }
            PerN::None | PerN::Table { .. } => self.eval(x.cos(), n),
        }
    }

    /// The method's value for a float sample (its `cos gamma` from the float vectors).
    pub fn eval_sample(&self, s: &Sample) -> f64 {
        match (s, cos_gamma(s)) {
            (Sample::Core { x, exp }, _) => self.eval_x(*x, *exp),
            (_, Some(c)) => self.eval(c, s.exp()),
            (_, None) => 0.0,
        }
    }

    /// The datapath the method needs.
    pub fn ops(&self) -> Ops {
        ops_of(self.kind)
    }

    /// The quadratic coefficients of `n` for the quadratic methods (for reports and tests).
    pub fn quadratics(&self, n: u32) -> Vec<Quadratic> {
        match self.data(n) {
            PerN::Quad { q, .. } => vec![*q],
            PerN::Pieces { quads, .. } => quads.clone(),
            _ => Vec::new(),
        }
    }

    /// The table's span of `t` for `n`, for table methods.
    pub fn table_span(&self, n: u32) -> Option<f64> {
        match self.data(n) {
            PerN::Table { span, .. } => Some(*span),
            _ => None,
        }
    }
}

/// Kuijk and Blake's constants for `n` (SPEC section 9).
pub fn kuijk_blake_ab(n: u32) -> (f64, f64) {
    let nf = f64::from(n);
    (
        (nf + 5.6) / (nf * (0.09 * nf + 5.2)),
        (nf + 65.0) / (5.0 * nf + 31.7),
    )
}

fn fit(kind: Kind, n: u32) -> PerN {
    match kind {
        Kind::Pow | Kind::Exp2Log2 | Kind::Schlick | Kind::Lyon(_) => PerN::None,
        Kind::KuijkBlake => {
            let (a, b) = kuijk_blake_ab(n);
            PerN::KuijkBlake {
                a,
                b,
                ka: 1.0 / (a * b),
                kb: 1.0 / (b * (b - a)),
            }
        }
        Kind::Table { entries, lerp } => build_table(n, entries, lerp),
        Kind::MinimaxQuad => {
            let (q, cut) = minimax_clamped(n);
            PerN::Quad { q, cut }
        }
        Kind::Piecewise(s) => {
            let end = half_lsb_angle(n);
            let bounds: Vec<f64> = (0..=s).map(|k| end * f64::from(k) / f64::from(s)).collect();
            let g = |x: f64| coeffs::target(Variable::Angle, n, x);
            let quads = bounds
                .windows(2)
                .map(|w| {
                    let (lo, hi) = (w[0], w[1]);
                    remez_quadratic(&|u| g(lo + u), 0.0, hi - lo).0
                })
                .collect();
            PerN::Pieces { bounds, quads }
        }
    }
}

/// The table's span: the smallest power of two at or above the `t = 1 - c` at which `cos^n`
/// falls below half an LSB, so the index is `t` shifted by a per-n amount (no multiplier).
pub fn table_span(n: u32) -> f64 {
    let t_end = 1.0 - half_lsb_cos(n);
    t_end.log2().ceil().exp2().min(1.0)
}

/// Rounds `v` in `[0, 1]` to a `w`-bit UNORM code and back.
fn unorm(v: f64, w: u32) -> f64 {
    let full = f64::from((1u32 << w) - 1);
    (v * full).round() / full
}

fn build_table(n: u32, entries: u32, lerp: bool) -> PerN {
    let span = table_span(n);
    let g = |t: f64| coeffs::target(Variable::Cosine, n, t);
    let m = f64::from(entries);
    let values = if lerp {
        (0..=entries)
            .map(|j| unorm(g(span * f64::from(j) / m), W_ENTRY_LERP))
            .collect()
    } else {
        // The best constant on a cell of a monotone function is the mean of its ends.
        (0..entries)
            .map(|j| {
                let (t0, t1) = (span * f64::from(j) / m, span * f64::from(j + 1) / m);
                unorm(0.5 * (g(t0) + g(t1)), W_ENTRY)
            })
            .collect()
    };
    PerN::Table { span, values }
}

fn table_lookup(values: &[f64], span: f64, t: f64, lerp: bool) -> f64 {
    let cells = if lerp { values.len() - 1 } else { values.len() };
    let pos = t.max(0.0) / span * cells as f64;
    let j = pos.floor() as usize;
    if j >= cells {
        return 0.0;
    }
    if lerp {
        let f = pos - j as f64;
        values[j] + f * (values[j + 1] - values[j])
    } else {
        values[j]
    }
}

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

/// One arithmetic unit of a method's datapath, at its operand widths; it costs itself with
/// the cost model's primitives ([`crate::cost`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "unit")]
pub enum Unit {
    /// An `a` x `b` multiplier (a squarer when both operands are one signal), full width.
    Mul { a: u32, b: u32, signed: bool },
    /// An adder or subtractor with a `w`-bit result.
    Add { w: u32 },
    /// A `w`-bit magnitude comparator (counted with the adders).
    Cmp { w: u32 },
    /// A restoring array divider: `n`-bit quotient, `d`-bit divisor.
    Div { n: u32, d: u32 },
    /// A restoring square root of a `radicand`-bit integer, rounded.
    Sqrt { radicand: u32 },
    /// A barrel shifter of a `w`-bit value by up to `max_shift`, kept to `w_out` bits.
    Shift { w: u32, max_shift: u32, w_out: u32 },
    /// A synchronous ROM of `words` words of `width` bits.
    Rom { words: u32, width: u32 },
}

impl Unit {
    /// Area and delay from the cost model.
    pub fn block(&self) -> cost::Block {
        use cost::Operand;
        let op = |w: u32, s: bool| {
            if s {
                Operand::signed(w)
            } else {
                Operand::unsigned(w)
            }
        };
        match *self {
            Unit::Mul { a, b, signed } => cost::mul(op(a, signed), op(b, signed)),
            Unit::Add { w } => cost::add(w),
            Unit::Cmp { w } => cost::cmp(w),
            Unit::Div { n, d } => cost::div(n, d),
            Unit::Sqrt { radicand } => cost::isqrt(radicand, true),
            Unit::Shift {
                w,
                max_shift,
                w_out,
            } => cost::barrel_shift(w, max_shift, w_out),
            Unit::Rom { words, width } => cost::rom(u64::from(words), width).1,
        }
    }
}

/// One pipeline stage: steps in series, each a set of units side by side, then a register
/// of `reg_bits`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Stage {
    pub name: &'static str,
    pub steps: Vec<Vec<Unit>>,
    pub reg_bits: u32,
}

impl Stage {
    fn new(name: &'static str, steps: Vec<Vec<Unit>>, reg_bits: u32) -> Stage {
        Stage {
            name,
            steps,
            reg_bits,
        }
    }

    /// The combinational logic of the stage (steps chained, units beside each other).
    pub fn block(&self) -> cost::Block {
        self.steps.iter().fold(cost::Block::NONE, |acc, step| {
            acc.then(
                step.iter()
                    .fold(cost::Block::NONE, |s, u| s.beside(u.block())),
            )
        })
    }
}

/// A method's datapath.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Ops {
    pub stages: Vec<Stage>,
    /// What the counts leave out, for the reader.
    pub note: &'static str,
}

/// A datapath's cost at a clock period.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// Logic, ROMs and pipeline registers.
    pub cost: cost::Cost,
    pub latency_cycles: usize,
    pub fmax_mhz: f64,
}

impl Ops {
    pub fn units(&self) -> impl Iterator<Item = &Unit> {
        self.stages.iter().flat_map(|s| s.steps.iter().flatten())
    }
    pub fn multipliers(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Mul { .. }))
            .count()
    }
    /// Adders, subtractors and comparators.
    pub fn adders(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Add { .. } | Unit::Cmp { .. }))
            .count()
    }
    pub fn dividers(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Div { .. }))
            .count()
    }
    pub fn square_roots(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Sqrt { .. }))
            .count()
    }
    pub fn rom_bits(&self) -> u64 {
        self.units()
            .map(|u| match u {
                Unit::Rom { words, width } => u64::from(*words) * u64::from(*width),
                _ => 0,
            })
            .sum()
    }
    /// Whether there is a datapath at all (`pow` is the software reference).
    pub fn is_hardware(&self) -> bool {
        !self.stages.is_empty()
    }

    /// The longest stage's combinational delay, ns.
    pub fn critical_ns(&self) -> f64 {
        self.stages
            .iter()
            .map(|s| s.block().delay_ns)
            .fold(0.0, f64::max)
    }

    /// Area, latency and clock rate when every stage is cut into as many cycles as it needs
    /// to fit `period_ns` of combinational delay (ideal retiming; each extra cut costs the
    /// stage's register again). `None` for a method without a datapath.
    pub fn estimate(&self, period_ns: f64, part: cost::Part) -> Option<Estimate> {
        if !self.is_hardware() {
            return None;
        }
        let (mut c, mut cycles, mut worst) = (cost::Cost::ZERO, 0usize, 0f64);
        for s in &self.stages {
            let b = s.block();
            let k = (b.delay_ns / period_ns).ceil().max(1.0);
            c += b.cost + cost::reg(s.reg_bits) * k;
            cycles += k as usize;
            worst = worst.max(b.delay_ns / k);
        }
        Some(Estimate {
            cost: c,
            latency_cycles: cycles,
            fmax_mhz: part.fmax_mhz(worst),
        })
    }
}

/// The angle unit at the nominal widths, as the device builds it (`angle_unit`): stage 1
/// `u = 1 - d`, `s = sqrt(2u)` beside `p = k1 + k2 (2u)`, `q = p (2u)`; stage 2
/// `x = s (1 + q)`, with `extra` units (a ROM read) beside.
fn angle_unit_stages(extra: Vec<Unit>) -> Vec<Stage> {
    let w = W_NOM;
    let (fd, fk) = (w + 6, w + 3);
    let mut last = vec![Unit::Add { w: w + 2 }];
    last.extend(extra);
    vec![
        Stage::new(
            "angle_root",
            vec![
                vec![Unit::Add { w: fd }],
                vec![
                    Unit::Sqrt { radicand: 2 * w },
                    Unit::Mul {
                        a: fk,
                        b: fd + 1,
                        signed: false,
                    },
                ],
                vec![Unit::Add { w: fk }],
                vec![Unit::Mul {
                    a: fk,
                    b: fd + 1,
                    signed: false,
                }],
            ],
            w + 1 + w + 1 + W_N + 1,
        ),
        Stage::new(
            "angle_x",
            vec![
                last,
                vec![Unit::Mul {
                    a: w + 1,
                    b: w + 2,
                    signed: false,
                }],
            ],
            w + W_N + 1,
        ),
    ]
}

/// Horner's two steps `t = A x' + B`, `y = t x' + C` with the cut comparator and the per-n
/// shift, at the nominal widths; `pre` units (a subtraction `x - x_k`) ahead of the shift.
fn horner_stages(pre: Vec<Unit>) -> Vec<Stage> {
    let w = W_NOM;
    let mut first: Vec<Vec<Unit>> = Vec::new();
    if !pre.is_empty() {
        first.push(pre);
    }
    first.push(vec![
        Unit::Cmp { w },
        Unit::Shift {
            w,
            max_shift: 8,
            w_out: w + 2,
        },
    ]);
    first.push(vec![Unit::Mul {
        a: w,
        b: w + 2,
        signed: true,
    }]);
    first.push(vec![Unit::Add { w: w + 4 }]);
    vec![
        Stage::new("horner1", first, w + 4 + w + 2 + w + 1),
        Stage::new(
            "horner2",
            vec![
                vec![Unit::Mul {
                    a: w + 4,
                    b: w + 2,
                    signed: true,
                }],
                vec![Unit::Add { w: w + 4 }],
            ],
            W_OUT,
        ),
    ]
}

fn ops_of(kind: Kind) -> Ops {
    let w = W_NOM;
    let mul = |a, b| Unit::Mul {
        a,
        b,
        signed: false,
    };
    match kind {
        Kind::Pow => Ops {
            stages: Vec::new(),
            note: "the f64 reference; not a datapath",
        },
        Kind::Exp2Log2 => {
            // One f32 special-function unit op: a 64-entry table of (26 + 16 + 10)-bit
            // quadratic coefficients indexed by the top mantissa bits, then c0 + c1 dx + c2 dx^2.
            let sfu = |table: &'static str, poly: &'static str| {
                vec![
                    Stage::new(
                        table,
                        vec![vec![Unit::Rom {
                            words: 64,
                            width: 52,
                        }]],
                        52 + 17,
                    ),
                    Stage::new(
                        poly,
                        vec![
                            vec![mul(17, 17), mul(16, 17)],
                            vec![Unit::Add { w: 26 }],
                            vec![Unit::Add { w: 26 }],
                        ],
                        26,
                    ),
                ]
            };
            // The fixed-point cosine to float: a leading-zero count and a normalising shift.
            let mut stages = vec![Stage::new(
                "to_float",
                vec![
                    vec![Unit::Cmp { w: w + 8 }],
                    vec![Unit::Shift {
                        w: w + 8,
                        max_shift: w + 7,
                        w_out: 24,
                    }],
                ],
                24 + 5 + W_N,
            )];
            stages.extend(sfu("log2_table", "log2_poly"));
            stages.push(Stage::new("times_n", vec![vec![mul(26, W_N)]], 32));
            stages.extend(sfu("exp2_table", "exp2_poly"));
            stages.push(Stage::new(
                "to_fixed",
                vec![vec![Unit::Shift {
                    w: 24,
                    max_shift: 31,
                    w_out: W_OUT + 1,
                }]],
                W_OUT,
            ));
            Ops {
                stages,
                note: "fixed to float, two f32 special-function ops (log2, exp2), n times the logarithm, float to fixed",
            }
        }
        Kind::Schlick => Ops {
            stages: vec![
                Stage::new(
                    "denominator",
                    vec![
                        vec![Unit::Add { w }],
                        vec![mul(W_N, w)],
                        vec![Unit::Add { w: w + W_N }],
                    ],
                    w + W_N + w,
                ),
                Stage::new(
                    "divide",
                    vec![vec![Unit::Div {
                        n: W_OUT + 2,
                        d: w + 4,
                    }]],
                    W_OUT + 2,
                ),
            ],
            note: "c / (n (1 - c) + c): a 10-bit quotient",
        },
        Kind::Lyon(k) => {
            let mut stages = vec![Stage::new(
                "scale",
                vec![
                    vec![Unit::Add { w }],
                    vec![mul(W_N, w)],
                    vec![Unit::Add { w }],
                ],
                w,
            )];
            for _ in 0..k {
                stages.push(Stage::new("square", vec![vec![mul(w, w)]], w));
            }
            Ops {
                stages,
                note: "n / 2^k is a shift; one squarer per doubling",
            }
        }
        Kind::KuijkBlake => {
            let mut stages = angle_unit_stages(vec![Unit::Rom {
                words: N_MAX,
                width: 4 * w,
            }]);
            stages.push(Stage::new(
                "select",
                vec![vec![Unit::Cmp { w }, Unit::Cmp { w }, Unit::Add { w }]],
                w + 2 * w + 2,
            ));
            stages.push(Stage::new("square", vec![vec![mul(w, w)]], w + 2 * w + 2));
            stages.push(Stage::new(
                "scale",
                vec![vec![mul(w, w)], vec![Unit::Add { w }]],
                W_OUT,
            ));
            Ops {
                stages,
                note: "the device's angle unit; a ROM of a, b, 1/(ab), 1/(b(b-a)) per n",
            }
        }
        Kind::Table { entries, lerp } => {
            let bits = if lerp { W_ENTRY_LERP } else { W_ENTRY };
            let index_bits = 32 - (entries - 1).leading_zeros();
            let index = Stage::new(
                "index",
                vec![
                    vec![
                        Unit::Add { w },
                        Unit::Rom {
                            words: N_MAX,
                            width: 4,
                        },
                    ],
                    vec![Unit::Shift {
                        w,
                        max_shift: 15,
                        w_out: index_bits + 8,
                    }],
                ],
                index_bits + 8 + W_N,
            );
            // With interpolation each word holds an entry and its difference to the next,
            // so one read gives both.
            let width = if lerp { 2 * bits } else { bits };
            let mut stages = vec![
                index,
                Stage::new(
                    "read",
                    vec![vec![Unit::Rom {
                        words: N_MAX * entries,
                        width,
                    }]],
                    width + 8,
                ),
            ];
            if lerp {
                stages.push(Stage::new(
                    "lerp",
                    vec![vec![mul(8, bits)], vec![Unit::Add { w: bits + 1 }]],
                    W_OUT,
                ));
            }
            Ops {
                stages,
                note: if lerp {
                    "t = 1 - c shifted by a per-n exponent; each word holds y_j and y_(j+1) - y_j"
                } else {
                    "t = 1 - c shifted by a per-n exponent"
                },
            }
        }
        Kind::MinimaxQuad => {
            let mut stages = angle_unit_stages(vec![Unit::Rom {
                words: N_MAX,
                width: 3 * w + 4 + w,
            }]);
            stages.extend(horner_stages(Vec::new()));
            Ops {
                stages,
                note: "the device's datapath (angle mode) with other coefficients",
            }
        }
        Kind::Piecewise(s) => {
            let mut stages = angle_unit_stages(vec![Unit::Rom {
                words: N_MAX,
                width: (s - 1) * w,
            }]);
            stages.push(Stage::new(
                "select",
                vec![(1..s).map(|_| Unit::Cmp { w }).collect()],
                w + W_N + 3,
            ));
            stages.push(Stage::new(
                "rom",
                vec![vec![Unit::Rom {
                    words: N_MAX * s,
                    width: 4 * w + 4,
                }]],
                w + 4 * w + 4,
            ));
            stages.extend(horner_stages(vec![Unit::Add { w }]));
            Ops {
                stages,
                note: "comparators against per-n breakpoints pick the segment; Horner in x - x_k",
            }
        }
    }
}

/// The device as a comparison method: the bit-true model of a [`Design`].
pub struct Device {
    pub design: Design,
}

impl Device {
    pub fn new(design: Design) -> Device {
        Device { design }
    }

    /// `device-<arg>-<coef>`.
    pub fn name(&self) -> String {
        format!("device-{}-{}", self.design.cfg.arg, self.design.cfg.coef)
    }

    /// The output code for a float sample (quantised to the input ports as `sim` does).
    pub fn eval_code(&self, s: &Sample) -> i64 {
        self.design.eval(&self.design.quantize_input(s)).out
    }

    /// The device's area, latency and clock from the design-level estimate
    /// ([`crate::cost::estimate`]), the front end's stages left out (as for every method), each
    /// stage cut into as many cycles of `period_ns` as its path needs (as
    /// [`Ops::estimate`] does).
    pub fn estimate(&self, period_ns: f64, part: cost::Part) -> Estimate {
        let e = crate::cost::estimate::estimate(&self.design, part);
        let (mut c, mut cycles, mut worst) = (cost::Cost::ZERO, 0usize, 0f64);
        for s in e
            .stages
            .iter()
            .filter(|s| !matches!(s.stage, "dot" | "dot_ln" | "reflect" | "dot_vr"))
        {
            let k = (s.path_ns / period_ns).ceil().max(1.0);
            c += cost::Cost {
                ge: s.ge,
                lut4: s.ice40.lut4 as f64,
                carry: s.ice40.carry as f64,
                dff: s.ice40.dff as f64,
                bram: s.ice40.bram as f64,
            } + cost::reg(s.register_bits) * (k - 1.0);
            cycles += k as usize;
            worst = worst.max(s.path_ns / k);
        }
        Estimate {
            cost: c,
            latency_cycles: cycles,
            fmax_mhz: part.fmax_mhz(worst),
        }
    }

    /// The datapath's operators from the design's formats, the front end's dot product left
    /// out (as for every method).
    pub fn ops(&self) -> Ops {
        let d = &self.design;
        let f = &d.fmt;
        let (wx, wc) = (f.x.width(), f.ab.width());
        let rom = Unit::Rom {
            words: d.rom.n_max(),
            width: d.rom.word_bits(),
        };
        let mut stages = match d.cfg.arg {
            ArgMode::Angle => vec![
                Stage::new(
                    "angle_root",
                    vec![
                        vec![Unit::Add { w: f.u.width() }],
                        vec![
                            Unit::Sqrt {
                                radicand: 2 * f.s.frac_bits + 2,
                            },
                            Unit::Mul {
                                a: f.k.width(),
                                b: f.u.width() + 1,
                                signed: false,
                            },
                        ],
                        vec![Unit::Add { w: f.k.width() }],
                        vec![Unit::Mul {
                            a: f.k.width(),
                            b: f.u.width() + 1,
                            signed: false,
                        }],
                    ],
                    f.s.width() + f.q.width() + d.w_n() + 1,
                ),
                Stage::new(
                    "angle_x",
                    vec![
                        vec![Unit::Add { w: f.q.width() + 1 }, rom],
                        vec![Unit::Mul {
                            a: f.s.width(),
                            b: f.q.width() + 1,
                            signed: false,
                        }],
                    ],
                    wx + 1,
                ),
            ],
            ArgMode::Cosine => vec![Stage::new(
                "cosine_t",
                vec![vec![Unit::Add { w: wx }, rom]],
                wx + 1,
            )],
            ArgMode::Core => vec![Stage::new("fetch", vec![vec![rom]], wx + 1)],
        };
        let mut pre = Vec::new();
        if d.rom.reflected {
            pre.push(Unit::Add { w: wx });
        }
        let mut h1 = Vec::new();
        if !pre.is_empty() {
            h1.push(pre);
        }
        h1.push(vec![
            Unit::Cmp { w: wx },
            Unit::Shift {
                w: wx,
                max_shift: (1u32 << f.e.width()) - 1,
                w_out: f.xs.width(),
            },
        ]);
        h1.push(vec![Unit::Mul {
            a: wc,
            b: f.xs.width(),
            signed: true,
        }]);
        h1.push(vec![Unit::Add { w: f.t.width() }]);
        stages.push(Stage::new(
            "horner1",
            h1,
            f.t.width() + f.xs.width() + f.c.width() + 1,
        ));
        stages.push(Stage::new(
            "horner2",
            vec![
                vec![Unit::Mul {
                    a: f.t.width(),
                    b: f.xs.width(),
                    signed: true,
                }],
                vec![Unit::Add { w: f.y.width() }],
            ],
            f.out.width(),
        ));
        Ops {
            stages,
            note: "from the design's formats",
        }
    }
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
    fn closed_forms() {
        let s = Method::new(Kind::Schlick);
        assert_eq!(s.eval(1.0, 50), 1.0);
        assert!((s.eval(0.9, 10) - 0.9 / (10.0 - 9.0 + 0.9)).abs() < 1e-15);
        let l = Method::new(Kind::Lyon(2));
        let want = (1.0f64 - 10.0 / 4.0 * 0.1).powi(4);
        assert!((l.eval(0.9, 10) - want).abs() < 1e-15);
        assert_eq!(l.eval(0.1, 10), 0.0);
        for m in Method::all() {
            assert_eq!(m.eval(0.0, 8), 0.0, "{}", m.name());
            assert_eq!(m.eval(-0.5, 8), 0.0, "{}", m.name());
            // The nearest-cell table holds the mean of its first cell: a few LSB below 1.
            assert!((m.eval(1.0, 8) - 1.0).abs() < 0.03, "{} at c = 1", m.name());
        }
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

    #[test]
    fn piecewise_improves_with_segments() {
        let n = 64;
        let errs: Vec<f64> = [2, 4, 8]
            .iter()
            .map(|&s| {
                let m = Method::new(Kind::Piecewise(s));
                (0..=4000)
                    .map(|i| {
                        let x = FRAC_PI_2 * i as f64 / 4000.0;
                        (m.eval_x(x, n) - x.cos().powi(n as i32)).abs()
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        assert!(errs[0] > errs[1] && errs[1] > errs[2], "{errs:?}");
        assert!(errs[2] * FULL < 1.0, "8 segments: {} LSB", errs[2] * FULL);
    }
}
