//! The device's datapath: the blocks in pipeline order, each stage a pure function of the
//! token in the register before it. The bit-true model runs the stages back to back; the
//! cycle-accurate model (`cycle`) runs the same stages through the clocking machinery.
//!
//! ```text
//!  blinn:  N,H,n --[dot]--|r|--+
//!  phong:  N,L,V,n --[dot_ln]--|r|--[reflect]--|r|--[dot_vr]--|r|--+
//!                                                                  |  d
//!  angle:   +--[angle_root]--|r|--[angle_x + ROM read]--|r|--+
//!  cosine:  +--[cosine_t + ROM read]--|r|-------------------+  x, word(n)
//!  core:    x,n --[fetch + ROM read]--|r|-------------------+
//!                                                            |
//!           +--[horner1: cut, x' = x 2^e, t = A x' + B]--|r|--[horner2: y = t x' + C, clamp]--|r|--> out
//! ```
//!
//! Latency = number of stages: blinn/angle 5, phong/angle 7, blinn/cosine 4, phong/cosine 6,
//! core 3, in both micro-architectures; the interval is 1 (`parallel`) or 2 (`shared`).
//! With `target_mhz`, a stage's block may be cut into several registers (`cost::cuts`):
//! the latency is then the number of registers, the interval does not change.

use crate::device::blocks::angle_unit::Root;
use crate::device::blocks::clamp::clamp;
use crate::device::blocks::coeff_rom::Word;
use crate::device::blocks::exp2_unit::Split;
use crate::device::blocks::horner::Step1;
use crate::device::blocks::log2_unit::Norm;
use crate::device::config::{ArgMode, FrontEnd};
use crate::device::design::{Design, StageKind};
use crate::hw::clock::Kernel;
use crate::hw::fixed_point::{Events, Overflow};

/// The input port values, as codes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Input {
    /// Blinn: `[N, H, 0]`; phong: `[N, L, V]`; core: unused. Format `vin`.
    pub v: [[i64; 3]; 3],
    /// Core mode's argument port, format `x`.
    pub x: i64,
    /// The specular exponent.
    pub n: u32,
}

/// Flags a token collects on its way (reported, never silent).
pub mod flag {
    /// `d <= 0`: back-facing, output 0.
    pub const BACK: u8 = 1;
    /// `d > 1` (a not-quite-unit vector) was clamped to 1.
    pub const D_CLAMPED: u8 = 2;
    /// `n = 0` or `n > n_max`: the ROM read the zero word, output 0.
    pub const N_BAD: u8 = 4;
    /// The argument lies at or past the cut point: output 0.
    pub const BEYOND: u8 = 8;

    /// `bit` in the lanes where `m` is set, 0 elsewhere (flags kept in lanes).
    #[inline(always)]
    pub fn lanes<L: crate::hw::lane::Lane>(m: L::Mask, bit: u8) -> L {
        L::select(m, L::splat(bit as i64), L::splat(0))
    }

    /// `bit` where `m`, for one sample.
    #[inline(always)]
    pub fn one(m: bool, bit: u8) -> u8 {
        lanes::<i64>(m, bit) as u8
    }
}

/// What a pipeline register holds: the inputs and every signal computed so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Token {
    pub input: Input,
    /// Phong: `L . N`.
    pub ln: i64,
    /// Phong: the mirror vector.
    pub r: [i64; 3],
    /// The cosine of the angle from the dot-product unit.
    pub d: i64,
    /// Angle unit stage 1 outputs.
    pub root: Root<i64>,
    /// The argument (angle or t).
    pub x: i64,
    /// The ROM word of `n`.
    pub rom: Word<i64>,
    /// Horner stage 1 outputs.
    pub step1: Step1<i64>,
    /// Horner stage 2 output, before the clamp.
    pub y: i64,
    /// The output code.
    pub out: i64,
    pub flags: u8,
    pub events: Events,
    /// The explog unit's signals.
    pub xl: ExplogSignals,
}

/// What the explog unit's registers hold beside the front end's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExplogSignals {
    /// Stage log_norm's outputs.
    pub norm: Norm<i64>,
    /// The log table's Horner step 1.
    pub lt: i64,
    /// `L = log2 c`.
    pub l: i64,
    /// `P = n L`.
    pub p: i64,
    /// Stage exp_t's split of `P`.
    pub split: Split<i64>,
    /// The exp table's Horner step 1.
    pub et: i64,
}

impl Design {
    /// One stage's logic, on one sample: the blocks of `device::blocks`, compiled in
    /// `Design::new`, with the flags and events the token collects.
    #[inline]
    pub fn eval_stage(&self, kind: StageKind, t: &Token) -> Token {
        let mut o = *t;
        self.run_stage(kind, &mut o);
        o
    }

    /// [`Design::eval_stage`] in place: a stage writes only its own outputs (and ORs its
    /// flags), so the token it reads and the one it writes can be the same.
    #[inline]
    fn run_stage(&self, kind: StageKind, o: &mut Token) {
        let mut ev = 0i64;
        let v = &o.input.v;
        match kind {
            StageKind::Dot => o.d = self.dot.eval(&v[0], &v[1], &mut ev),
            StageKind::DotLn => o.ln = self.dot.eval(&v[1], &v[0], &mut ev),
            StageKind::Reflect => o.r = self.reflect.eval(o.ln, &v[0], &v[1], &mut ev),
            StageKind::DotVr => o.d = self.dot.eval(&v[2], &o.r, &mut ev),
            StageKind::AngleRoot => {
                o.root = self.angle.root(o.d, &mut ev);
                o.flags |=
                    flag::one(o.root.back, flag::BACK) | flag::one(o.root.clamped, flag::D_CLAMPED);
            }
            StageKind::AngleX => {
                o.x = self.angle.angle(o.root.s, o.root.q, &mut ev);
                self.read_rom(o);
            }
            StageKind::CosineT => {
                let c = self.cosine.eval(o.d, &mut ev);
                o.x = c.t;
                o.flags |= flag::one(c.back, flag::BACK) | flag::one(c.clamped, flag::D_CLAMPED);
                self.read_rom(o);
            }
            StageKind::Fetch => {
                o.x = o.input.x;
                self.read_rom(o);
            }
            StageKind::Horner1 => {
                o.step1 = self.horner.step1(o.x, &o.rom, &mut ev);
                o.flags |= flag::one(o.step1.beyond, flag::BEYOND);
            }
            StageKind::Horner2 => {
                o.y = self.horner.step2(&o.step1, o.rom.c, &mut ev);
                let kill = o.flags & (flag::BACK | flag::BEYOND) != 0;
                o.out = clamp(o.y, kill, self.w.w_out);
            }
            StageKind::LogNorm => {
                let n = self.xl().log.norm(o.d);
                o.flags |= flag::one(n.back, flag::BACK) | flag::one(n.clamped, flag::D_CLAMPED);
                o.xl.norm = n;
            }
            StageKind::LogT => o.xl.lt = self.xl().log.step1(&o.xl.norm, &mut ev),
            StageKind::LogL => {
                let n = &o.xl.norm;
                o.xl.l = self.xl().log.step2(o.xl.lt, n.r, n.seg.c, n.k, &mut ev);
            }
            StageKind::MulN => {
                let (p, bad) = self.xl().mul.eval(o.xl.l, o.input.n as i64, &mut ev);
                o.xl.p = p;
                o.flags |= flag::one(bad, flag::N_BAD);
            }
            StageKind::ExpT => {
                let s = self.xl().exp.split(o.xl.p);
                o.xl.et = self.xl().exp.step1(&s, &mut ev);
                o.flags |= flag::one(s.beyond, flag::BEYOND);
                o.xl.split = s;
            }
            StageKind::ExpY => {
                let s = &o.xl.split;
                o.y = self.xl().exp.step2(o.xl.et, s.r, s.seg.c, s.i, &mut ev);
                let kill = o.flags & (flag::BACK | flag::BEYOND | flag::N_BAD) != 0;
                o.out = clamp(o.y, kill, self.w.w_out);
            }
        }
        o.events.add(Events::of(ev as u32, self.wraps()));
    }

    /// Whether the design's requantisation points wrap (else they saturate).
    pub fn wraps(&self) -> bool {
        self.cfg.overflow == Overflow::Wrap
    }

    fn read_rom(&self, o: &mut Token) {
        let (word, bad) = self.rom.read_lanes(o.input.n as i64);
        o.rom = word;
        o.flags |= flag::one(bad, flag::N_BAD);
    }

    /// The bit-true model: every stage in order, no timing.
    pub fn eval(&self, input: &Input) -> Token {
        let mut t = Token {
            input: *input,
            ..Token::default()
        };
        for &k in &self.stages {
            self.run_stage(k, &mut t);
        }
        t
    }

    /// Whether the front end is used (not in the paper unit's core mode).
    pub fn has_vectors(&self) -> bool {
        self.explog.is_some() || self.cfg.arg != ArgMode::Core
    }

    /// Number of input vectors on the port (0 in core mode).
    pub fn input_vectors(&self) -> usize {
        match (self.cfg.arg, self.cfg.model) {
            (ArgMode::Core, _) if self.explog.is_none() => 0,
            (_, FrontEnd::Blinn) => 2,
            (_, FrontEnd::Phong) => 3,
        }
    }
}

/// The clocked datapath: one register per entry of `Design::registers`. A cut stage's
/// registers before its last carry the token along (the RTL's hold the block's partial
/// results there, which no port shows); its last computes the stage, so that every value
/// a port or a stage register shows appears on the cycle the RTL's does.
impl Kernel for &Design {
    type Token = Token;
    fn depth(&self) -> usize {
        self.registers.len()
    }
    #[inline]
    fn eval(&self, reg: usize, input: &Token) -> Token {
        let mut o = *input;
        self.eval_into(reg, input, &mut o);
        o
    }
    #[inline]
    fn eval_into(&self, reg: usize, input: &Token, out: &mut Token) {
        *out = *input;
        let (stage, last) = self.registers[reg];
        if last {
            self.run_stage(self.stages[stage], out);
        }
    }
    fn resource(&self, stage: usize) -> Option<&'static str> {
        Design::resource(self, stage)
    }
}
