//! The comparison methods of SPEC section 9: other ways to compute or approximate `cos^n`,
//! each as a float model beside the device, with the operators a datapath for it needs.
//!
//! Every method is a function of `c = cos gamma` (or of the angle `x = gamma`) and the
//! exponent `n`, giving a value in `[0, 1]`; `c <= 0` gives 0 for all of them. The float
//! models are not quantised (except where the method *is* a quantisation: the tables store
//! rounded entries), so their error is the approximation error alone; a hardware version
//! adds up to half an LSB of output rounding. The device itself is a [`Device`]: the
//! bit-true model of a [`Design`](crate::device::design::Design), whose error includes every quantisation.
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
//! | `minimax-quad-concave` | the same with `A <= 0` |
//! | `piecewise-S` | S quadratics in `x` per n on equal segments, each minimax |
//!
//! Fitting. The piecewise segments are fitted by the Remez exchange ([`remez_quadratic`]) on a
//! grid of [`REMEZ_GRID`] points per segment, which for a smooth function and a degree-2
//! polynomial converges to the minimax fit in a few iterations. The single quadratic is not a
//! linear problem: its output is clamped to `[0, 1]` and cut to 0 past its first root, and
//! the best fit uses both (it overshoots 1 near the centre, where the clamp makes it exact,
//! and it is cut where `cos^n` is still well above 0). With the cut fixed it is a linear
//! program; [`minimax_fit`] solves one per candidate cut exactly on a grid of [`MINIMAX_GRID`]
//! points and searches the cut, then checks the result on a grid of [`MINIMAX_CHECK`] points
//! (module `minimax`). Either sign of `A`: at small n the best quadratic is convex. (The
//! earlier Nelder-Mead search from concave Remez starts stopped in a local optimum several
//! LSB worse, issue 14.)
//!
//! Operators. [`Ops`] lists the arithmetic units of a datapath for each method at the
//! nominal widths of the device's defaults (16-bit argument and coefficients, 8-bit output,
//! n up to 1000). The N . H dot product in front, which every method needs, is not counted in
//! any row. Where a method needs the angle it uses the device's angle unit (one square root
//! and three multipliers, `angle_unit`).
//!
//! The files: this one holds the nominal widths and the list of methods ([`Kind`]);
//! `float_models` the float model of each method ([`Method`], its per-n tables and fits);
//! `fitting` the Remez exchange; `minimax` the clamped minimax fit; `op_costs` the
//! operators of each method's datapath and their cost ([`Ops`]); `device` the device itself
//! as a method ([`Device`]).

mod device;
mod fitting;
mod float_models;
mod minimax;
mod op_costs;

pub use device::Device;
pub use fitting::{minimax_clamped, remez_quadratic};
pub use float_models::{Method, kuijk_blake_ab, table_span};
pub use minimax::{MINIMAX_CHECK, MINIMAX_GRID, MinimaxFit, dense_error, minimax_fit};
pub use op_costs::{Estimate, Ops, Stage, Unit};

use serde::Serialize;
use std::fmt;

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
    /// The best one with `A <= 0` (what the angle datapath's monotone rounding assumes).
    MinimaxQuadConcave,
    /// `segments` minimax quadratics in the angle.
    Piecewise(u32),
}

impl Kind {
    /// The methods of the report, in its order.
    pub const ALL: [Kind; 15] = [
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
        Kind::MinimaxQuadConcave,
        Kind::Piecewise(2),
        Kind::Piecewise(4),
        Kind::Piecewise(8),
    ];

    /// Whether the method works on the angle (and so needs an angle unit).
    pub fn needs_angle(&self) -> bool {
        matches!(
            self,
            Kind::KuijkBlake | Kind::MinimaxQuad | Kind::MinimaxQuadConcave | Kind::Piecewise(_)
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
            Kind::MinimaxQuadConcave => f.write_str("minimax-quad-concave"),
            Kind::Piecewise(s) => write!(f, "piecewise-{s}"),
        }
    }
}
