//! The paper unit (Romanyuk et al.): the argument unit (angle or cosine, none in core mode),
//! the coefficient ROM read with the argument and the two Horner steps.
//!
//! ```text
//!   d --[angle_root]--|r|--[angle_x + ROM]--|r|--+
//!   d --[cosine_t + ROM]--|r|-------------------+  x, word(n)
//!   x port --[fetch + ROM]--|r|-----------------+
//!                                               +--[horner1]--|r|--[horner2, clamp]--|r|--> out
//! ```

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

    /// One of the unit's stages on token `o` (see `Design::run_stage`).
    #[inline(always)]
    pub fn run_stage(&self, kind: StageKind, o: &mut Token, ev: &mut i64) {
        match (kind, &self.arg) {
            (StageKind::AngleRoot, Argument::Angle(a)) => {
                o.root = a.root(o.d, ev);
                o.flags |=
                    flag::one(o.root.back, flag::BACK) | flag::one(o.root.clamped, flag::D_CLAMPED);
            }
            (StageKind::AngleX, Argument::Angle(a)) => {
                o.x = a.angle(o.root.s, o.root.q, ev);
                self.read_rom(o);
            }
            (StageKind::CosineT, Argument::Cosine(c)) => {
                let c = c.eval(o.d, ev);
                o.x = c.t;
                o.flags |= flag::one(c.back, flag::BACK) | flag::one(c.clamped, flag::D_CLAMPED);
                self.read_rom(o);
            }
            (StageKind::Fetch, Argument::Core) => {
                o.x = o.input.x;
                self.read_rom(o);
            }
            (StageKind::Horner1, _) => {
                o.step1 = self.horner.step1(o.x, &o.rom, ev);
                o.flags |= flag::one(o.step1.beyond, flag::BEYOND);
            }
            (StageKind::Horner2, _) => {
                o.y = self.horner.step2(&o.step1, o.rom.c, ev);
                let kill = o.flags & (flag::BACK | flag::BEYOND) != 0;
                o.out = clamp(o.y, kill, self.shared.out.width());
            }
            (k, _) => unreachable!("stage {} is not one of this paper unit's", k.name()),
        }
    }

    fn read_rom(&self, o: &mut Token) {
        let (word, bad) = self.rom.read_lanes(o.input.n as i64);
        o.rom = word;
        o.flags |= flag::one(bad, flag::N_BAD);
    }
}

/// What each of the unit's stages is for the cost model, the cut chooser and the VCD.
impl Paper {
    /// The stage's logic as cost segments (the ROM's read delay on horner1's first, the
    /// clamp on horner2's last).
    pub fn logic(&self, kind: StageKind) -> StageLogic {
        let f = &self.fmt;
        match (kind, &self.arg) {
            (StageKind::AngleRoot, Argument::Angle(a)) => a.cost().0,
            (StageKind::AngleX, Argument::Angle(a)) => a.cost().1,
            (StageKind::CosineT, Argument::Cosine(c)) => StageLogic::whole(c.cost()),
            (StageKind::Fetch, _) => StageLogic::whole(Block::NONE),
            (StageKind::Horner1 | StageKind::Horner2, _) => {
                let max_e = self.rom.words.iter().map(|w| w.e).max().unwrap_or(0);
                let (h1, h2) = self.horner.cost(max_e);
                if kind == StageKind::Horner1 {
                    // The ROM's output register starts horner1's path.
                    let mut h1 = h1;
                    h1.paths[0][0].block.delay_ns += self.rom.cost(self.w_n).1.delay_ns;
                    h1
                } else {
                    h2.then(clamp::cost(f.y.width(), self.shared.out.width()))
                }
            }
            (k, _) => unreachable!("stage {} is not one of this paper unit's", k.name()),
        }
    }

    /// Bits of the register that ends the stage beside its valid bit (brdf_unit.v's
    /// `<stage>_*` registers; horner1 carries C's live bits to horner2).
    pub fn register_bits(&self, kind: StageKind) -> u32 {
        let f = &self.fmt;
        match kind {
            StageKind::AngleRoot => f.s.width() + f.q.width() + 1 + self.w_n,
            StageKind::AngleX | StageKind::CosineT => f.x.width() + 1,
            StageKind::Fetch => f.x.width(),
            // xs, t, beyond, back (constant in core mode), C.
            StageKind::Horner1 => {
                f.xs.width() + f.t.width() + 1 + (self.arg != Argument::Core) as u32 + self.c_bits()
            }
            _ => self.shared.out.width(),
        }
    }

    /// C's register: its live bits, and one for a constant-one bit masked by `bad`.
    pub fn c_bits(&self) -> u32 {
        let live = self.rom.live_bits()[2];
        live + (live < self.fmt.c.width()) as u32
    }

    /// The fields that pass through the stage untouched (brdf_unit.v's side registers).
    pub fn through_bits(&self, kind: StageKind) -> u32 {
        match kind {
            StageKind::AngleRoot | StageKind::AngleX => self.w_n + 1,
            StageKind::Horner1 => 1 + self.fmt.c.width(),
            StageKind::Horner2 => 2,
            _ => 0,
        }
    }

    /// The data fields of the stage's register, with their widths (the VCD's names).
    pub fn fields(&self, kind: StageKind) -> Vec<(&'static str, u32)> {
        let f = &self.fmt;
        match kind {
            StageKind::AngleRoot => vec![("s", f.s.width()), ("q", f.q.width()), ("back", 1)],
            StageKind::AngleX | StageKind::CosineT | StageKind::Fetch => vec![("x", f.x.width())],
            StageKind::Horner1 => vec![("xs", f.xs.width()), ("t", f.t.width()), ("beyond", 1)],
            _ => vec![("out", self.shared.out.width())],
        }
    }

    /// The values of [`Paper::fields`] in token `t`, as bits.
    pub fn values(&self, kind: StageKind, t: &Token, v: &mut Vec<u64>) {
        match kind {
            StageKind::AngleRoot => {
                v.extend([t.root.s as u64, t.root.q as u64, t.root.back as u64])
            }
            StageKind::AngleX | StageKind::CosineT | StageKind::Fetch => v.push(t.x as u64),
            StageKind::Horner1 => v.extend([
                t.step1.xs as u64,
                self.fmt.t.to_bits(t.step1.t),
                t.step1.beyond as u64,
            ]),
            _ => v.push(t.out as u64),
        }
    }
}
