//! Fast evaluators compiled from a [`Design`]: the design's own blocks, scheduled for
//! speed. They exist for the exhaustive checks (`verify --exhaustive`), `sim` and the bench;
//! the reference models (`Design::eval`, `clock::Pipeline<&Design>`) stay the specification,
//! and `tests/fast.rs` checks these against them bit for bit. They hold no arithmetic of
//! their own: every value comes from the blocks of `device::blocks`, through the same
//! requantisers compiled in `Design::new`.
//!
//! ```text
//!   Design --Fast::new--> one monomorphised path per (front end, argument mode),
//!                         the stage list fixed at compile time (`design::stage_list`)
//!
//!   bit-true:        Input --[dot|dot_ln,reflect,dot_vr]--> d --[angle|cosine|port]--> x
//!                          --[ROM, horner1, horner2, clamp]--> out (+ events, flags)
//!                    (explog: d --[log_norm .. exp_y]--> out): Stage::eval per stage
//!                    on one sample (L = i64) or on LANES samples at once (the kernel:
//!                    L = the AVX-512 lanes, or the AVX2 lanes)
//!   cycle-accurate:  FastPipe: the stage boundaries of `Design::stages`, a compact
//!                    register per stage, valid bits in one mask, `ce`, reset, `in_ready`.
//!                    TimingPipe: the same ports, each register only the code its token
//!                    will leave with (computed beforehand in batches by the kernel).
//! ```
//!
//! What is scheduled differently, and why it is still the same model:
//!
//! * The whole path is one function: each stage's own description (`device::stage::Stage::eval`,
//!   which the reference runs on its token) in the order of the stage list, fixed at
//!   compile time per path, on signals that are local lane values ([`Wires`]: no
//!   registers, each flag a mask), so that the stages compile to their blocks' code back
//!   to back; the events kept in lanes. The entry points that run part of the datapath
//!   (`horner`, `argument`, `explog_from_d`) run the same stages, a subset of a path's.
//! * The batch entry points (`eval_codes`, `explog_codes`) run the path on [`LANES`](crate::hw::lane::LANES)
//!   samples at a time on the kernel ([`Kernel`]): AVX-512 lanes (`hw::lane::avx512`)
//!   compiled with F, DQ, VL, BW, or AVX2 lanes (`hw::lane::avx2`) compiled with AVX2,
//!   chosen at run time (`--kernel` forces one; the one-sample path otherwise).
//!   tests/fast.rs checks each kernel the CPU has against the one-sample path and the
//!   reference.
//! * `FastPipe` keeps per register only what the stages after it read (see [`Reg`]).

use crate::device::config::{ArgMode, FrontEnd, Unit};
use crate::device::datapath::{Input, MAX_DEPTH, Owner, StageKind, flag, stage_list};
use crate::device::design::Design;
use crate::device::stage::{Signals, Stage};
use crate::device::units::{Back, with_stage};
use crate::hw::fixed_point::Events;
use crate::hw::lane::Lane;

/// What the fast bit-true model returns: the output code, the overflow events and the flags
/// (`datapath::flag`), as `Design::eval`'s token has them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FastOut {
    pub out: i64,
    pub events: Events,
    pub flags: u8,
}

/// Which monomorphised path a design runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    BlinnAngle,
    BlinnCosine,
    PhongAngle,
    PhongCosine,
    Core,
    BlinnExplog,
    PhongExplog,
}

// Const-generic codes of the front end and argument mode (enums cannot be const parameters
// on stable Rust).
const FE_BLINN: u8 = 1;
const FE_PHONG: u8 = 2;
const ARG_ANGLE: u8 = 0;
const ARG_COSINE: u8 = 1;
const ARG_CORE: u8 = 2;
/// The explog unit, in the slot of the argument mode (it replaces everything after `d`).
const ARG_EXPLOG: u8 = 3;

// The codes back to the configuration. Only ever evaluated at compile time (in the `const`
// blocks of the paths, on their const parameters): a code without its arm below is a
// compile error there, not a path taken by default.
const fn front_end(fe: u8) -> FrontEnd {
    match fe {
        FE_BLINN => FrontEnd::Blinn,
        FE_PHONG => FrontEnd::Phong,
        _ => panic!("an FE_ code without its front end"),
    }
}

const fn arg_mode(arg: u8) -> ArgMode {
    match arg {
        ARG_ANGLE | ARG_EXPLOG => ArgMode::Angle,
        ARG_COSINE => ArgMode::Cosine,
        ARG_CORE => ArgMode::Core,
        _ => panic!("an ARG_ code without its argument mode"),
    }
}

const fn unit(arg: u8) -> Unit {
    match arg {
        ARG_ANGLE | ARG_COSINE | ARG_CORE => Unit::Paper,
        ARG_EXPLOG => Unit::Explog,
        _ => panic!("an ARG_ code without its unit"),
    }
}

/// Runs `$body` with `$fe`, `$arg` bound to the consts of the design's path.
macro_rules! dispatch {
    ($fast:expr, |$fe:ident, $arg:ident| $body:expr) => {
        dispatch!(@arms $fast, $fe, $arg, $body,
            BlinnAngle: FE_BLINN ARG_ANGLE, BlinnCosine: FE_BLINN ARG_COSINE,
            PhongAngle: FE_PHONG ARG_ANGLE, PhongCosine: FE_PHONG ARG_COSINE,
            Core: FE_BLINN ARG_CORE,
            BlinnExplog: FE_BLINN ARG_EXPLOG, PhongExplog: FE_PHONG ARG_EXPLOG)
    };
    (@arms $fast:expr, $fe:ident, $arg:ident, $body:expr, $($k:ident: $f:ident $a:ident),+) => {
        match $fast.kind {
            $($crate::models::fast::Kind::$k => {
                const $fe: u8 = $crate::models::fast::$f;
                const $arg: u8 = $crate::models::fast::$a;
                $body
            })+
        }
    };
}

/// The input ports in lanes.
#[derive(Clone, Copy, Debug, Default)]
struct Ports<L: Lane> {
    v: [[L; 3]; 3],
    x: L,
    n: L,
}

impl<L: Lane> Ports<L> {
    /// Ports `x` and `n`, the vectors zero (the entry points that start after the front
    /// end). Not `Default`: a derived one was not inlined into the kernels.
    #[inline(always)]
    fn x_n(x: L, n: L) -> Ports<L> {
        let z = L::splat(0);
        Ports {
            v: [[z; 3]; 3],
            x,
            n,
        }
    }
}

impl Ports<i64> {
    #[inline(always)]
    fn one(i: &Input) -> Ports<i64> {
        Ports {
            v: i.v,
            x: i.x,
            n: i.n as i64,
        }
    }
}

/// The fast bit-true model of one design.
#[derive(Clone, Debug)]
pub struct Fast {
    d: Design,
    kind: Kind,
    /// The batch paths' kernel: concrete (never `Auto`), and one this CPU has.
    kernel: Kernel,
    /// Every multiply's operands lie in the `i32` range (`kernel::products_fit_i32`): the
    /// vector kernels then run on the lanes that multiply 32 x 32 -> 64 (`V<true>`).
    narrow: bool,
}

impl Fast {
    /// Compiles `d` into the fast model, with the widest kernel this CPU has.
    pub fn new(d: &Design) -> Fast {
        let kind = match d.back {
            Back::Paper(_) => match (d.cfg.arg, d.cfg.model) {
                (ArgMode::Core, _) => Kind::Core,
                (ArgMode::Angle, FrontEnd::Blinn) => Kind::BlinnAngle,
                (ArgMode::Cosine, FrontEnd::Blinn) => Kind::BlinnCosine,
                (ArgMode::Angle, FrontEnd::Phong) => Kind::PhongAngle,
                (ArgMode::Cosine, FrontEnd::Phong) => Kind::PhongCosine,
            },
            Back::Explog(_) => match d.cfg.model {
                FrontEnd::Blinn => Kind::BlinnExplog,
                FrontEnd::Phong => Kind::PhongExplog,
            },
        };
        Fast {
            d: d.clone(),
            kind,
            kernel: Kernel::detect(),
            narrow: kernel::products_fit_i32(d),
        }
    }

    /// The same model on kernel `k` (`Auto`: the widest this CPU has); an error line where
    /// the CPU lacks it.
    pub fn with_kernel(mut self, k: Kernel) -> Result<Fast, String> {
        self.kernel = k.resolve()?;
        Ok(self)
    }

    /// The same model without lanes (one sample at a time everywhere), to compare.
    pub fn scalar_only(mut self) -> Fast {
        self.kernel = Kernel::Scalar;
        self
    }

    /// Whether the batch paths run in lanes (a vector kernel) on this CPU.
    pub fn uses_lanes(&self) -> bool {
        self.kernel != Kernel::Scalar
    }

    /// The kernel the batch paths run.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Number of ROM words (`n_max`).
    pub fn n_max(&self) -> u32 {
        self.d.cfg.n_max
    }

    fn events(&self, ev: i64) -> Events {
        Events::of(ev as u32, self.d.wraps())
    }

    /// The whole path, each stage's `Stage::eval` in the order of the stage list, on the
    /// ports `p`: `(code, events, flags)`.
    #[inline(always)]
    fn path<L: Lane, const FE: u8, const ARG: u8>(&self, p: &Ports<L>) -> (L, L, L) {
        let mut s = Wires::new(p);
        let mut ev = L::splat(0);
        self.run::<L, FE, ARG>(&mut s, |_| true, &mut ev);
        (s.out(), ev, s.flags())
    }

    /// The stages of path `(FE, ARG)` (its `datapath::stage_list`, fixed at compile time)
    /// for which `take` holds, in order, each its `Stage::eval` on `s`; the overflow events
    /// added to `ev`. Unrolled by the macro: each position's kind is then a constant, the
    /// `with_stage!` match folds to the stage, and `take` (inlined) to a constant.
    #[inline(always)]
    fn run<L: Lane, const FE: u8, const ARG: u8>(
        &self,
        s: &mut Wires<L>,
        take: impl Fn(StageKind) -> bool,
        ev: &mut L,
    ) {
        let (stages, depth) = const { stage_list(unit(ARG), front_end(FE), arg_mode(ARG)) };
        let d = &self.d;
        macro_rules! positions {
            ($($i:literal)+) => {$(
                if $i < depth && take(stages[$i]) {
                    with_stage!(stages[$i], &d.front, &d.back, |T, p| T::eval(p, s, ev));
                }
            )+};
        }
        const _: () = assert!(MAX_DEPTH == 9, "positions! lists 0..MAX_DEPTH");
        positions!(0 1 2 3 4 5 6 7 8);
    }

    /// The paper unit's ROM read, Horner stages and clamp from argument code `x` at
    /// exponent `n`: core mode's stages (`fetch`, `horner1`, `horner2`), whatever the
    /// design's mode. `(code, flags)`.
    #[inline(always)]
    fn tail(&self, x: i64, n: i64, ev: &mut i64) -> (i64, i64) {
        let mut s = Wires::new(&Ports::x_n(x, n));
        self.run::<i64, FE_BLINN, ARG_CORE>(&mut s, |_| true, ev);
        (s.out(), s.flags())
    }

    /// The explog unit's stages from `d` on, in lanes: `(code, flags)`.
    #[inline(always)]
    fn explog<L: Lane>(&self, d: L, n: L, ev: &mut L) -> (L, L) {
        let mut s = Wires::new(&Ports::x_n(L::splat(0), n));
        s.set_d(d);
        self.run::<L, FE_BLINN, ARG_EXPLOG>(&mut s, |k| k.owner() == Owner::Explog, ev);
        (s.out(), s.flags())
    }

    /// Checks that the design has the unit whose entry point runs (the entry points below
    /// that run one unit's stages alone).
    ///
    /// # Panics
    ///
    /// On a design of the other unit.
    fn only(&self, unit: Unit) {
        if self.d.cfg.unit != unit {
            panic!(
                "a {unit} entry point of the fast model on a {} design",
                self.d.cfg.unit
            );
        }
    }

    /// The explog unit from the dot product's output `d` on: what `verify --exhaustive`
    /// runs over every `d` code.
    pub fn explog_from_d(&self, d: i64, n: u32) -> FastOut {
        self.only(Unit::Explog);
        self.one_out(|ev| self.explog(d, n as i64, ev))
    }

    /// `L = log2 c` of `d` code `d`: the explog unit's log stages alone (`log_norm`,
    /// `log_t`, `log_l`), what `verify` walks over every `d` code.
    pub fn explog_l(&self, d: i64) -> i64 {
        self.only(Unit::Explog);
        let mut s = Wires::new(&Ports::x_n(0, 0));
        s.set_d(d);
        let log = |k| matches!(k, StageKind::LogNorm | StageKind::LogT | StageKind::LogL);
        self.run::<i64, FE_BLINN, ARG_EXPLOG>(&mut s, log, &mut 0);
        s.l()
    }

    /// A [`FastOut`] from a `(code, flags)` path, its events counted.
    #[inline(always)]
    fn one_out(&self, path: impl FnOnce(&mut i64) -> (i64, i64)) -> FastOut {
        let mut ev = 0;
        let (out, flags) = path(&mut ev);
        FastOut {
            out,
            events: self.events(ev),
            flags: flags as u8,
        }
    }

    /// Fills `out` with `code(i)` for each slot `i`; returns the events met.
    #[inline(always)]
    fn run_codes(&self, out: &mut [u16], code: impl Fn(i64, &mut i64) -> i64) -> Events {
        let mut ev = 0;
        for (i, o) in out.iter_mut().enumerate() {
            *o = code(i as i64, &mut ev) as u16;
        }
        self.events(ev)
    }

    // ---- entry points ---------------------------------------------------------------

    /// One input through the whole datapath: `Design::eval(input)`'s `out`, `events`, `flags`.
    pub fn eval(&self, inp: &Input) -> FastOut {
        let (out, ev, flags) =
            dispatch!(self, |FE, ARG| self.path::<i64, FE, ARG>(&Ports::one(inp)));
        FastOut {
            out,
            events: self.events(ev),
            flags: flags as u8,
        }
    }

    /// Codes, events and flags of a batch.
    pub fn eval_batch(&self, inputs: &[Input], out: &mut [FastOut]) {
        assert_eq!(inputs.len(), out.len());
        dispatch!(self, |FE, ARG| {
            for (i, o) in inputs.iter().zip(out.iter_mut()) {
                let (code, ev, flags) = self.path::<i64, FE, ARG>(&Ports::one(i));
                *o = FastOut {
                    out: code,
                    events: self.events(ev),
                    flags: flags as u8,
                };
            }
        })
    }

    /// The Horner stages and the clamp alone, for argument code `x` (what `core` mode's port
    /// feeds them; in the vector modes, what the argument unit feeds them):
    /// `verify::horner_out(design, x, n)`.
    pub fn horner(&self, x: i64, n: u32) -> FastOut {
        self.only(Unit::Paper);
        self.one_out(|ev| self.tail(x, n as i64, ev))
    }

    /// Output codes for the argument codes `x0, x0 + 1, ...` (one per slot of `out`) at
    /// exponent `n`; returns the overflow events met.
    pub fn horner_codes(&self, n: u32, x0: i64, out: &mut [u16]) -> Events {
        self.only(Unit::Paper);
        self.run_codes(out, |i, ev| self.tail(x0 + i, n as i64, ev).0)
    }

    /// The argument unit alone (angle or cosine mode): `d` code in, `(x code, flags)` out.
    /// In core mode the argument is the port itself and `d` is returned unchanged.
    pub fn argument(&self, d: i64) -> (i64, u8) {
        self.only(Unit::Paper);
        if self.d.cfg.arg == ArgMode::Core {
            return (d, 0);
        }
        let mut s = Wires::new(&Ports::x_n(0, 0));
        s.set_d(d);
        let arg = |k| {
            matches!(
                k,
                StageKind::AngleRoot | StageKind::AngleX | StageKind::CosineT
            )
        };
        dispatch!(self, |FE, ARG| self
            .run::<i64, FE, ARG>(&mut s, arg, &mut 0));
        (s.x(), s.flags() as u8 & (flag::BACK | flag::D_CLAMPED))
    }
}

// The bit-true paths' signal layout: `wires.rs`.
mod wires;
use wires::Wires;

// The batch entry points on the vector kernels: `batch.rs`.
mod batch;

// The fast cycle-accurate model: `pipe.rs`.
mod pipe;
pub use crate::models::traffic::DriveStats;
pub use pipe::{FastPipe, PipeOut, Reg};

// The batch path on rows of port codes (the bindings' arrays): `rows.rs`.
mod rows;

// The kernels and their run-time choice: `kernel.rs`.
mod kernel;
pub use kernel::Kernel;

// The port-level cycle-accurate model over precomputed codes: `timing.rs`.
mod timing;
pub use timing::TimingPipe;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::config::{Config, Micro};
    use crate::hw::fixed_point::Overflow;
    use crate::hw::lane::{Batch, LANES, Wide};
    use rand::{Rng, SeedableRng};

    /// `LANES * 64` inputs of raw codes over the whole port range (non-unit vectors, any
    /// `x`), `n` below `n_end` (past the design's `n_max`: out-of-range exponents too).
    fn random_inputs(d: &Design, rng: &mut impl Rng, n_end: u64) -> Vec<Input> {
        let (vin, x) = (d.fmt.vin, d.x_port().unwrap_or(d.fmt.vin));
        (0..LANES * 64)
            .map(|_| Input {
                v: std::array::from_fn(|_| std::array::from_fn(|_| vin.from_bits(rng.next_u64()))),
                x: x.from_bits(rng.next_u64()),
                n: (rng.next_u64() % n_end) as u32,
            })
            .collect()
    }

    /// Both AVX2 lane types (`V<false>`: the full 64-bit multiply; `V<true>`: the
    /// 32 x 32 -> 64 one that `products_fit_i32` allows) run the path as one sample at a
    /// time does, where the CPU has AVX2, on the default units and on the narrowest and
    /// widest accepted widths.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn both_avx2_lane_types_equal_one_sample_at_a_time() {
        if !kernel::has_avx2() {
            return;
        }
        use crate::hw::lane::avx2::V;
        #[target_feature(enable = "avx2")]
        fn run<const N: bool>(fast: &Fast, ins: &[Input]) {
            dispatch!(fast, |FE, ARG| {
                for chunk in ins.chunks_exact(LANES) {
                    let (code, ev, flags) = fast.path::<V<N>, FE, ARG>(&Ports::batch(chunk));
                    let (code, ev, flags) = (code.to_array(), ev.to_array(), flags.to_array());
                    for (j, inp) in chunk.iter().enumerate() {
                        let one = fast.path::<i64, FE, ARG>(&Ports::one(inp));
                        assert_eq!((code[j], ev[j], flags[j]), one, "{inp:?}");
                    }
                }
            });
        }
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        for (unit, model, arg, w) in [
            (Unit::Paper, FrontEnd::Blinn, ArgMode::Angle, None),
            (Unit::Paper, FrontEnd::Phong, ArgMode::Cosine, Some(26)),
            (Unit::Paper, FrontEnd::Blinn, ArgMode::Angle, Some(26)),
            (Unit::Paper, FrontEnd::Phong, ArgMode::Angle, Some(6)),
            (Unit::Explog, FrontEnd::Blinn, ArgMode::Angle, None),
            (Unit::Explog, FrontEnd::Phong, ArgMode::Angle, Some(26)),
        ] {
            let wx = match unit {
                Unit::Paper => w,
                Unit::Explog => None,
            };
            let d = Design::new(&Config {
                unit,
                model,
                arg,
                w_in: w,
                w_d: w,
                w_x: wx,
                w_coef: wx,
                n_max: 300,
                ..Config::default()
            })
            .unwrap();
            let fast = Fast::new(&d);
            assert!(
                fast.narrow,
                "{unit:?} {w:?}: every product fits i32 at these widths"
            );
            let ins = random_inputs(&d, &mut rng, 320);
            // SAFETY: the CPU has AVX2 (checked above).
            unsafe {
                run::<false>(&fast, &ins);
                run::<true>(&fast, &ins);
            }
        }
    }

    /// The portable lane type runs the same path as one sample at a time, lane for lane, on
    /// codes drawn over the whole port range (out-of-range `n`, non-unit vectors, wraps).
    #[test]
    fn portable_lanes_equal_one_sample_at_a_time() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        use Unit::{Explog, Paper};
        for (unit, model, arg, overflow) in [
            (Paper, FrontEnd::Blinn, ArgMode::Angle, Overflow::Saturate),
            (Paper, FrontEnd::Phong, ArgMode::Angle, Overflow::Wrap),
            (Paper, FrontEnd::Blinn, ArgMode::Cosine, Overflow::Wrap),
            (Paper, FrontEnd::Phong, ArgMode::Cosine, Overflow::Saturate),
            (Paper, FrontEnd::Blinn, ArgMode::Core, Overflow::Saturate),
            (Explog, FrontEnd::Blinn, ArgMode::Angle, Overflow::Saturate),
            (Explog, FrontEnd::Phong, ArgMode::Angle, Overflow::Wrap),
        ] {
            let d = Design::new(&Config {
                unit,
                model,
                arg,
                overflow,
                micro: Micro::Parallel,
                n_max: 200,
                ..Config::default()
            })
            .unwrap();
            let fast = Fast::new(&d);
            let ins = random_inputs(&d, &mut rng, 260);
            dispatch!(fast, |FE, ARG| {
                for chunk in ins.chunks_exact(LANES) {
                    let (code, ev, flags) = fast.path::<Wide, FE, ARG>(&Ports::batch(chunk));
                    for (j, inp) in chunk.iter().enumerate() {
                        let one = fast.path::<i64, FE, ARG>(&Ports::one(inp));
                        assert_eq!((code.0[j], ev.0[j], flags.0[j]), one, "{inp:?}");
                        assert_eq!(one.0, d.eval(inp).out);
                    }
                }
            });
        }
    }
}
