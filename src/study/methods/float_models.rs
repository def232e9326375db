//! The float model of each method: [`Method`] evaluates a [`Kind`] for `c = cos gamma` or the
//! angle, with what it keeps per exponent (Kuijk-Blake's constants, the tables, the fitted
//! quadratics) fitted lazily on first use.

use super::fitting::{minimax_clamped, remez_quadratic};
use super::op_costs::{Ops, ops_of};
use super::{Kind, N_MAX, W_ENTRY, W_ENTRY_LERP, half_lsb_angle, half_lsb_cos};
use crate::device::coeffs::{self, Quadratic, Variable};
use crate::inputs::workload::Sample;
use crate::models::ideal::cos_gamma;
use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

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
        Kind::MinimaxQuadConcave => {
            let f = super::minimax::minimax_fit(n, true);
            PerN::Quad { q: f.q, cut: f.cut }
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

#[cfg(test)]
mod tests {
    use super::super::FULL;
    use super::*;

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
