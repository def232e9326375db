//! The paper unit (Romanyuk et al.): the argument unit (angle or cosine, none in core mode),
//! the coefficient ROM read with the argument and the two Horner steps.
//!
//! ```text
//!   d --[angle_root]--|r|--[angle_x + ROM]--|r|--+
//!   d --[cosine_t + ROM]--|r|-------------------+  x, word(n)
//!   x port --[fetch + ROM]--|r|-----------------+
//!                                               +--[horner1]--|r|--[horner2, clamp]--|r|--> out
//! ```
//!
//! Each stage is one `device::stage::Stage` (a unit struct named as its `StageKind`) at the
//! end of the file: its evaluation, cost, register bits and waveform fields.

use crate::Result;
use crate::cost::{Block, StageLogic};
use crate::device::blocks::angle_unit::AngleUnit;
use crate::device::blocks::clamp::{self, clamp};
use crate::device::blocks::coeff_rom::Rom;
use crate::device::blocks::cosine_unit::CosineUnit;
use crate::device::blocks::horner::Horner;
use crate::device::coeffs;
use crate::device::config::{ArgMode, Config, Widths, check_mantissa};
use crate::device::datapath::{StageKind, Token, flag};
use crate::device::formats::{Formats, PaperFormats};
use crate::device::stage::{Signals, Stage};
use crate::hw::fixed_point::bits_of;

/// How the argument is formed: each mode builds only its own block.
// A unit holds one `Argument`: the size difference costs nothing (as for `units::Back`).
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Argument {
    /// `x = arccos d` (the paper).
    Angle(AngleUnit),
    /// `t = 1 - d`.
    Cosine(CosineUnit),
    /// `x` is the input port.
    Core,
}

/// The paper unit's formats, ROM and blocks.
#[derive(Clone, Debug)]
pub struct Paper {
    pub fmt: PaperFormats,
    pub rom: Rom,
    pub arg: Argument,
    pub horner: Horner,
    /// The shared formats (`d` feeds the argument unit, `out` the clamp).
    shared: Formats,
    /// Width of the `n` port.
    w_n: u32,
}

impl Paper {
    /// Builds the ROM (the full table, or the words of `n_set` in index order), derives the
    /// formats and compiles the blocks.
    pub fn new(cfg: &Config, w: &Widths, shared: &Formats) -> Result<Paper> {
        let table = coeffs::table(cfg.arg.variable(), cfg.coef, 1, cfg.n_max, cfg.tol)?;
        let reflected = cfg.arg == ArgMode::Cosine;
        let x = PaperFormats::argument(cfg.arg, w).x;
        let rom = match &cfg.n_set {
            // The set's words are the full table's, in the order of their index.
            Some(set) => {
                let t: Vec<_> = set.iter().map(|&n| table[n as usize - 1]).collect();
                Rom::build(&t, x, w.w_coef, w.w_out, reflected)?.indexed()
            }
            None => Rom::build(&table, x, w.w_coef, w.w_out, reflected)?,
        };
        let fmt = PaperFormats::new(cfg.arg, w, &rom)?;
        let (r, ovf) = (&cfg.rounding, cfg.overflow);
        let arg = match cfg.arg {
            ArgMode::Angle => Argument::Angle(AngleUnit::new(shared.d, &fmt, r, ovf)),
            ArgMode::Cosine => Argument::Cosine(CosineUnit::new(shared.d, fmt.x, r.x, ovf)),
            ArgMode::Core => Argument::Core,
        };
        Ok(Paper {
            horner: Horner::new(&fmt, reflected, cfg.micro, r, ovf),
            fmt,
            rom,
            arg,
            shared: *shared,
            w_n: w.w_n,
        })
    }

    /// The angle unit's full-width sums fit the f64 mantissa (the golden model is then
    /// exact).
    pub fn check_intermediates(&self) -> Result<()> {
        if let Argument::Angle(a) = &self.arg {
            let f = &self.fmt;
            check_mantissa("square-root radicand", 2 * f.s.frac_bits + 2)?;
            // From the constants' actual codes (k2 is small): p's and q's full-width sums.
            let u_max = (1i64 << f.u.frac_bits) as f64; // u <= 1
            let p_full = (a.k1 << (f.u.frac_bits - 1)) as f64 + a.k2 as f64 * u_max;
            let p_max = a.k1 as f64 + 2.0 * a.k2 as f64 + 1.0; // p = k1 + k2 s^2, s^2 <= 2
            check_mantissa("angle polynomial k1 + k2 s^2", bits_of(p_full))?;
            check_mantissa("angle polynomial p s^2", bits_of(p_max * u_max))?;
            check_mantissa("angle s (1 + q)", f.s.width() + f.q.width() + 1)?;
        }
        Ok(())
    }

    /// The angle unit, in angle mode.
    pub fn angle(&self) -> Option<&AngleUnit> {
        match &self.arg {
            Argument::Angle(a) => Some(a),
            _ => None,
        }
    }

    /// C's register: its live bits, and one for a constant-one bit masked by `bad`.
    pub fn c_bits(&self) -> u32 {
        let live = self.rom.live_bits()[2];
        live + (live < self.fmt.c.width()) as u32
    }

    /// The angle unit, in angle mode.
    #[inline(always)]
    fn angle_unit(&self) -> &AngleUnit {
        match &self.arg {
            Argument::Angle(a) => a,
            _ => unreachable!("an angle stage in a design without the angle unit"),
        }
    }
}

/// Angle unit stage 1: clamp, square root, correction polynomial.
pub struct AngleRoot;
/// Angle unit stage 2: `x = s (1 + q)`, and the ROM read.
pub struct AngleX;
/// Cosine unit: `t = 1 - d`, and the ROM read.
pub struct CosineT;
/// Core mode: registers the `x` port, and the ROM read.
pub struct Fetch;
/// Horner step 1: cut comparator, scale, `t = A x' + B`.
pub struct Horner1;
/// Horner step 2: `y = t x' + C`, and the clamp.
pub struct Horner2;

// The registers are brdf_unit.v's `<stage>_*`; its side registers carry `n` and `back`
// to the ROM read, C and the flags to horner2.

/// The register that ends the argument's stages (angle_x, cosine_t, fetch: one per mode):
/// `x`, and the `back` flag where the mode has one (a constant 0 in core mode, as in
/// horner1's register). One spelling for the three, so that the modes' waveforms and
/// register counts cannot drift apart.
macro_rules! x_register {
    () => {
        fn register_bits(p: &Paper) -> u32 {
            p.fmt.x.width() + (p.arg != Argument::Core) as u32
        }
        fn fields(p: &Paper) -> Vec<(&'static str, u32)> {
            vec![("x", p.fmt.x.width())]
        }
        fn values(_: &Paper, t: &Token, v: &mut Vec<u64>) {
            v.push(t.x as u64)
        }
    };
}

impl Stage for AngleRoot {
    const KIND: StageKind = StageKind::AngleRoot;
    type Part = Paper;
    #[inline(always)]
    fn eval<S: Signals>(p: &Paper, s: &mut S, ev: &mut S::L) {
        let root = p.angle_unit().root(s.d(), ev);
        s.set_root(&root);
        s.set_flag(flag::BACK, root.back);
        s.set_flag(flag::D_CLAMPED, root.clamped);
    }
    fn logic(p: &Paper) -> StageLogic {
        p.angle_unit().cost().0
    }
    fn register_bits(p: &Paper) -> u32 {
        p.fmt.s.width() + p.fmt.q.width() + 1 + p.w_n
    }
    fn through_bits(p: &Paper) -> u32 {
        p.w_n + 1
    }
    fn fields(p: &Paper) -> Vec<(&'static str, u32)> {
        vec![("s", p.fmt.s.width()), ("q", p.fmt.q.width()), ("back", 1)]
    }
    fn values(_: &Paper, t: &Token, v: &mut Vec<u64>) {
        v.extend([t.root.s as u64, t.root.q as u64, t.root.back as u64])
    }
}

impl Stage for AngleX {
    const KIND: StageKind = StageKind::AngleX;
    type Part = Paper;
    #[inline(always)]
    fn eval<S: Signals>(p: &Paper, s: &mut S, ev: &mut S::L) {
        let r = s.root();
        s.set_x(p.angle_unit().angle(r.s, r.q, ev));
        s.load_rom(&p.rom);
    }
    fn logic(p: &Paper) -> StageLogic {
        p.angle_unit().cost().1
    }
    fn through_bits(p: &Paper) -> u32 {
        p.w_n + 1
    }
    x_register!();
}

impl Stage for CosineT {
    const KIND: StageKind = StageKind::CosineT;
    type Part = Paper;
    #[inline(always)]
    fn eval<S: Signals>(p: &Paper, s: &mut S, ev: &mut S::L) {
        let Argument::Cosine(u) = &p.arg else {
            unreachable!("a cosine stage in a design without the cosine unit")
        };
        let c = u.eval(s.d(), ev);
        s.set_x(c.t);
        s.set_flag(flag::BACK, c.back);
        s.set_flag(flag::D_CLAMPED, c.clamped);
        s.load_rom(&p.rom);
    }
    fn logic(p: &Paper) -> StageLogic {
        match &p.arg {
            Argument::Cosine(c) => StageLogic::whole(c.cost()),
            _ => unreachable!("a cosine stage in a design without the cosine unit"),
        }
    }
    fn through_bits(_: &Paper) -> u32 {
        0
    }
    x_register!();
}

impl Stage for Fetch {
    const KIND: StageKind = StageKind::Fetch;
    type Part = Paper;
    #[inline(always)]
    fn eval<S: Signals>(p: &Paper, s: &mut S, _: &mut S::L) {
        let x = s.x_port();
        s.set_x(x);
        s.load_rom(&p.rom);
    }
    fn logic(_: &Paper) -> StageLogic {
        StageLogic::whole(Block::NONE)
    }
    fn through_bits(_: &Paper) -> u32 {
        0
    }
    x_register!();
}

impl Stage for Horner1 {
    const KIND: StageKind = StageKind::Horner1;
    type Part = Paper;
    #[inline(always)]
    fn eval<S: Signals>(p: &Paper, s: &mut S, ev: &mut S::L) {
        let w = s.rom(&p.rom);
        let s1 = p.horner.step1(s.x(), &w, ev);
        s.set_step1(&s1);
        s.set_flag(flag::BEYOND, s1.beyond);
    }
    fn logic(p: &Paper) -> StageLogic {
        // The ROM's output register starts horner1's path.
        let mut h1 = p.horner_cost().0;
        h1.paths[0][0].block.delay_ns += p.rom.cost(p.w_n).1.delay_ns;
        h1
    }
    fn register_bits(p: &Paper) -> u32 {
        // xs, t, beyond, back (constant in core mode), C.
        let f = &p.fmt;
        f.xs.width() + f.t.width() + 1 + (p.arg != Argument::Core) as u32 + p.c_bits()
    }
    fn through_bits(p: &Paper) -> u32 {
        1 + p.fmt.c.width()
    }
    fn fields(p: &Paper) -> Vec<(&'static str, u32)> {
        let f = &p.fmt;
        vec![("xs", f.xs.width()), ("t", f.t.width()), ("beyond", 1)]
    }
    fn values(p: &Paper, t: &Token, v: &mut Vec<u64>) {
        v.extend([
            t.step1.xs as u64,
            p.fmt.t.to_bits(t.step1.t),
            t.step1.beyond as u64,
        ])
    }
}

impl Stage for Horner2 {
    const KIND: StageKind = StageKind::Horner2;
    type Part = Paper;
    #[inline(always)]
    fn eval<S: Signals>(p: &Paper, s: &mut S, ev: &mut S::L) {
        let c = s.rom(&p.rom).c;
        let y = p.horner.step2(&s.step1(), c, ev);
        let kill = s.any(flag::BACK | flag::BEYOND);
        s.set_y(y);
        s.set_out(clamp(y, kill, p.shared.out.width()));
    }
    fn logic(p: &Paper) -> StageLogic {
        let h2 = p.horner_cost().1;
        h2.then(clamp::cost(p.fmt.y.width(), p.shared.out.width()))
    }
    fn register_bits(p: &Paper) -> u32 {
        p.shared.out.width()
    }
    fn through_bits(_: &Paper) -> u32 {
        2
    }
    fn fields(p: &Paper) -> Vec<(&'static str, u32)> {
        vec![("out", p.shared.out.width())]
    }
    fn values(_: &Paper, t: &Token, v: &mut Vec<u64>) {
        v.push(t.out as u64)
    }
}

impl Paper {
    /// The two Horner stages' logic (the largest exponent shift the ROM holds).
    fn horner_cost(&self) -> (StageLogic, StageLogic) {
        let max_e = self.rom.words.iter().map(|w| w.e).max().unwrap_or(0);
        self.horner.cost(max_e)
    }
}
