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

use crate::angle_unit::Root;
use crate::clamp::clamp;
use crate::clock::Kernel;
use crate::coeff_rom::RomWord;
use crate::config::{ArgMode, FrontEnd};
use crate::cosine_unit::cosine_arg;
use crate::design::{Design, StageKind};
use crate::dot_product::dot;
use crate::fixed_point::{Events, Rounding, quantize_f64};
use crate::horner::Step1;
use crate::reflect::reflect;
use crate::workload::Sample;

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
    pub root: Root,
    /// The argument (angle or t).
    pub x: i64,
    /// The ROM word of `n`.
    pub rom: RomWord,
    /// Horner stage 1 outputs.
    pub step1: Step1,
    /// Horner stage 2 output, before the clamp.
    pub y: i64,
    /// The output code.
    pub out: i64,
    pub flags: u8,
    pub events: Events,
}

impl Design {
    /// The input port codes for a float sample: components rounded to nearest (ties to
    /// even) and saturated to the input format, as the scene's vertex hardware would deliver
    /// them. The argument port in core mode likewise.
    pub fn quantize_input(&self, s: &Sample) -> Input {
        let q = |v: f64, f| {
            quantize_f64(v, f, Rounding::HalfEven).unwrap_or(if v > 0.0 {
                crate::fixed_point::Format::max_raw(&f)
            } else {
                f.min_raw()
            })
        };
        let vin = self.fmt.vin;
        let qv = |a: &[f64; 3]| [q(a[0], vin), q(a[1], vin), q(a[2], vin)];
        match s {
            Sample::Blinn { n, h, exp } => Input {
                v: [qv(n), qv(h), [0; 3]],
                x: 0,
                n: *exp,
            },
            Sample::Phong { n, l, v, exp } => Input {
                v: [qv(n), qv(l), qv(v)],
                x: 0,
                n: *exp,
            },
            Sample::Core { x, exp } => Input {
                v: [[0; 3]; 3],
                x: q(*x, self.fmt.x),
                n: *exp,
            },
        }
    }

    /// One stage's logic.
    #[inline]
    pub fn eval_stage(&self, kind: StageKind, t: &Token) -> Token {
        let c = &self.cfg;
        let r = &c.rounding;
        let ovf = c.overflow;
        let f = &self.fmt;
        let mut o = *t;
        match kind {
            StageKind::Dot => {
                let (d, ev) = dot(&t.input.v[0], &t.input.v[1], f.vin, f.d, r.dot, ovf);
                o.d = d;
                o.events.add(ev);
            }
            StageKind::DotLn => {
                let (ln, ev) = dot(&t.input.v[1], &t.input.v[0], f.vin, f.d, r.dot, ovf);
                o.ln = ln;
                o.events.add(ev);
            }
            StageKind::Reflect => {
                let (rv, ev) = reflect(
                    t.ln,
                    &t.input.v[0],
                    &t.input.v[1],
                    f.d,
                    f.vin,
                    r.reflect,
                    ovf,
                );
                o.r = rv;
                o.events.add(ev);
            }
            StageKind::DotVr => {
                let (d, ev) = dot(&t.input.v[2], &t.r, f.vin, f.d, r.dot, ovf);
                o.d = d;
                o.events.add(ev);
            }
            StageKind::AngleRoot => {
                let (root, ev) = self.angle.root(t.d, r.sqrt, r.poly, ovf);
                o.root = root;
                o.flags |= flag_bits(root.back, root.clamped);
                o.events.add(ev);
            }
            StageKind::AngleX => {
                let (x, ev) = self.angle.angle(&t.root, r.x, ovf);
                o.x = x;
                o.events.add(ev);
                self.read_rom(&mut o);
            }
            StageKind::CosineT => {
                let (x, back, clamped, ev) = cosine_arg(t.d, f.d, f.x, r.x, ovf);
                o.x = x;
                o.flags |= flag_bits(back, clamped);
                o.events.add(ev);
                self.read_rom(&mut o);
            }
            StageKind::Fetch => {
                o.x = t.input.x;
                self.read_rom(&mut o);
            }
            StageKind::Horner1 => {
                let (s1, ev) = self.horner.step1(t.x, &t.rom, r.t, ovf);
                o.step1 = s1;
                if s1.beyond {
                    o.flags |= flag::BEYOND;
                }
                o.events.add(ev);
            }
            StageKind::Horner2 => {
                let (y, ev) = self.horner.step2(&t.step1, t.rom.c, r.out, ovf);
                o.y = y;
                o.events.add(ev);
                let kill = t.flags & (flag::BACK | flag::BEYOND) != 0;
                o.out = clamp(y, kill, self.w.w_out);
            }
        }
        o
    }

    fn read_rom(&self, o: &mut Token) {
        o.rom = self.rom.read(o.input.n);
        if o.input.n == 0 || o.input.n > self.cfg.n_max {
            o.flags |= flag::N_BAD;
        }
    }

    /// The bit-true model: every stage in order, no timing.
    pub fn eval(&self, input: &Input) -> Token {
        let mut t = Token {
            input: *input,
            ..Token::default()
        };
        for &k in &self.stages {
            t = self.eval_stage(k, &t);
        }
        t
    }

    /// Whether the front end is used (not in core mode).
    pub fn has_vectors(&self) -> bool {
        self.cfg.arg != ArgMode::Core
    }

    /// Number of input vectors on the port (0 in core mode).
    pub fn input_vectors(&self) -> usize {
        match (self.cfg.arg, self.cfg.model) {
            (ArgMode::Core, _) => 0,
            (_, FrontEnd::Blinn) => 2,
            (_, FrontEnd::Phong) => 3,
        }
    }
}

fn flag_bits(back: bool, clamped: bool) -> u8 {
    (if back { flag::BACK } else { 0 }) | (if clamped { flag::D_CLAMPED } else { 0 })
}

impl Kernel for &Design {
    type Token = Token;
    fn depth(&self) -> usize {
        self.stages.len()
    }
    #[inline]
    fn eval(&self, stage: usize, input: &Token) -> Token {
        self.eval_stage(self.stages[stage], input)
    }
    fn resource(&self, stage: usize) -> Option<&'static str> {
        Design::resource(self, stage)
    }
}
