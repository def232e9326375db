//! The resolved device: a validated configuration with the format of every signal, the
//! quantised coefficient ROM, the angle unit's constants and the list of pipeline stages.
//! Every model (bit-true, cycle-accurate, float golden, exporters, cost) works from a
//! `Design`, so they cannot disagree about a format.

use crate::angle_unit::AngleUnit;
use crate::coeff_rom::Rom;
use crate::coeffs;
use crate::config::{ArgMode, Config, Formats, FrontEnd, Micro, Widths, check_mantissa};
use crate::fixed_point::Format;
use crate::horner::Horner;
use crate::{Result, dot_product, reflect};
use serde::Serialize;

/// One pipeline stage: a block of combinational logic followed by its register.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StageKind {
    /// Blinn: `d = N . H`.
    Dot,
    /// Phong: `ln = L . N`.
    DotLn,
    /// Phong: `R = 2 ln N - L`.
    Reflect,
    /// Phong: `d = V . R`.
    DotVr,
    /// Angle unit stage 1: clamp, square root, correction polynomial.
    AngleRoot,
    /// Angle unit stage 2: `x = s (1 + q)`, and the ROM read.
    AngleX,
    /// Cosine unit: `t = 1 - d`, and the ROM read.
    CosineT,
    /// Core mode: registers the `x` port, and the ROM read.
    Fetch,
    /// Horner step 1: cut comparator, scale, `t = A x' + B`.
    Horner1,
    /// Horner step 2: `y = t x' + C`, output rounding and clamp.
    Horner2,
}

impl StageKind {
    pub const fn name(&self) -> &'static str {
        match self {
            StageKind::Dot => "dot",
            StageKind::DotLn => "dot_ln",
            StageKind::Reflect => "reflect",
            StageKind::DotVr => "dot_vr",
            StageKind::AngleRoot => "angle_root",
            StageKind::AngleX => "angle_x",
            StageKind::CosineT => "cosine_t",
            StageKind::Fetch => "fetch",
            StageKind::Horner1 => "horner1",
            StageKind::Horner2 => "horner2",
        }
    }
}

/// A validated, resolved configuration.
#[derive(Clone, Debug)]
pub struct Design {
    pub cfg: Config,
    pub w: Widths,
    pub fmt: Formats,
    pub rom: Rom,
    pub angle: AngleUnit,
    pub horner: Horner,
    pub stages: Vec<StageKind>,
}

impl Design {
    /// Validates `cfg`, builds the ROM and derives every format. Fails with a message that
    /// names the parameter at fault.
    pub fn new(cfg: &Config) -> Result<Design> {
        let w = cfg.check()?;
        let vin = Format::signed(1, w.w_in - 2);
        let d = Format::signed(1, w.w_d - 2);
        let x = match cfg.arg {
            ArgMode::Cosine => Format::unsigned(0, w.w_x),
            ArgMode::Angle | ArgMode::Core => Format::unsigned(1, w.w_x - 1),
        };
        let angle = AngleUnit::new(d, Format::unsigned(1, w.w_x - 1));
        let xs = Format::unsigned(2, x.frac_bits);
        let table = coeffs::table(cfg.arg.variable(), cfg.coef, 1, cfg.n_max, cfg.tol)?;
        let reflected = cfg.arg == ArgMode::Cosine;
        let rom = Rom::build(&table, x, w.w_coef, w.w_out, reflected)?;

        // Ranges of t and y over every argument short of the cut, from the quantised words.
        let (mut t_max, mut y_max) = (0f64, 0f64);
        // Largest magnitudes of the two full-width Horner sums' terms, in raw units, for the
        // mantissa check (tighter than adding the operand widths).
        let (mut h1_raw, mut h2_raw) = (0f64, 0f64);
        for wd in &rom.words {
            let a = rom.ab.to_f64(wd.a);
            let b = rom.ab.to_f64(wd.b);
            let c = rom.c.to_f64(wd.c);
            let xs_hi = xs.to_f64(rom.u_max(wd) << wd.e);
            let t_at = |v: f64| a * v + b;
            t_max = t_max.max(t_at(0.0).abs()).max(t_at(xs_hi).abs());
            let y_at = |v: f64| (a * v + b) * v + c;
            let mut y_abs = y_at(0.0).abs().max(y_at(xs_hi).abs());
            if a != 0.0 {
                let v = -b / (2.0 * a);
                if (0.0..=xs_hi).contains(&v) {
                    y_abs = y_abs.max(y_at(v).abs());
                }
            }
            y_max = y_max.max(y_abs);
            let xs_raw = (rom.u_max(wd) << wd.e) as f64;
            let fx = (x.frac_bits as f64).exp2();
            h1_raw = h1_raw.max(wd.a.abs() as f64 * xs_raw + wd.b.abs() as f64 * fx);
            h2_raw = h2_raw.max(
                (t_at(0.0).abs().max(t_at(xs_hi).abs()) * (rom.ab.frac_bits as f64).exp2() + 2.0)
                    * xs_raw
                    + wd.c.abs() as f64 * fx,
            );
        }
        let fc = rom.ab.frac_bits;
        let t = Format::signed(int_bits_for(t_max + 2.0 * (-(fc as f64)).exp2()), fc);
        let y = Format::signed(
            int_bits_for(y_max + 2.0 * (-(w.w_out as f64)).exp2()),
            w.w_out,
        );
        let fmt = Formats {
            vin,
            d,
            u: angle.u,
            s: angle.s,
            k: angle.k,
            q: angle.q,
            x,
            xs,
            ab: rom.ab,
            c: rom.c,
            e: rom.e,
            t,
            y,
            out: Format::unsigned(0, w.w_out),
        };

        let mut stages = Vec::new();
        if cfg.arg != ArgMode::Core {
            match cfg.model {
                FrontEnd::Blinn => stages.push(StageKind::Dot),
                FrontEnd::Phong => {
                    stages.extend([StageKind::DotLn, StageKind::Reflect, StageKind::DotVr])
                }
            }
        }
        match cfg.arg {
            ArgMode::Angle => stages.extend([StageKind::AngleRoot, StageKind::AngleX]),
            ArgMode::Cosine => stages.push(StageKind::CosineT),
            ArgMode::Core => stages.push(StageKind::Fetch),
        }
        stages.extend([StageKind::Horner1, StageKind::Horner2]);

        check_mantissa("Horner A x' + B", bits_of(h1_raw))?;
        check_mantissa("Horner t x' + C", bits_of(h2_raw))?;
        let design = Design {
            cfg: cfg.clone(),
            w,
            fmt,
            rom,
            angle,
            horner: Horner {
                x,
                xs,
                ab: fmt.ab,
                t,
                y,
                reflected,
            },
            stages,
        };
        design.check_intermediates()?;
        Ok(design)
    }

    /// Every full-width intermediate must fit the f64 mantissa (the golden model is then
    /// exact); the widest ones are named here.
    fn check_intermediates(&self) -> Result<()> {
        let f = &self.fmt;
        if self.cfg.arg != ArgMode::Core {
            check_mantissa("dot-product sum", dot_product::full_width(f.vin))?;
            if self.cfg.model == FrontEnd::Phong {
                check_mantissa("reflect 2 (L.N) N - L", reflect::full_width(f.d, f.vin))?;
            }
        }
        if self.cfg.arg == ArgMode::Angle {
            check_mantissa("square-root radicand", 2 * f.s.frac_bits + 2)?;
            // From the constants' actual codes (k2 is small): p's and q's full-width sums.
            let a = &self.angle;
            let u_max = (1i64 << f.u.frac_bits) as f64; // u <= 1
            let p_full = (a.k1 << (f.u.frac_bits - 1)) as f64 + a.k2 as f64 * u_max;
            let p_max = a.k1 as f64 + 2.0 * a.k2 as f64 + 1.0; // p = k1 + k2 s^2, s^2 <= 2
            check_mantissa("angle polynomial k1 + k2 s^2", bits_of(p_full))?;
            check_mantissa("angle polynomial p s^2", bits_of(p_max * u_max))?;
            check_mantissa("angle s (1 + q)", f.s.width() + f.q.width() + 1)?;
        }
        Ok(())
    }

    /// Pipeline depth: one register per stage, so the latency in cycles.
    pub fn latency(&self) -> usize {
        self.stages.len()
    }

    /// Which shared resource a stage uses, if any. In `shared`, both Horner stages use the
    /// one multiplier; the initiation interval follows from this (see `clock`).
    pub fn resource(&self, stage: usize) -> Option<&'static str> {
        match (self.cfg.micro, self.stages[stage]) {
            (Micro::Shared, StageKind::Horner1 | StageKind::Horner2) => Some("horner_mul"),
            _ => None,
        }
    }

    /// Width of the `n` port.
    pub fn w_n(&self) -> u32 {
        self.w.w_n
    }
}

/// Bits (with a sign bit) of a signed integer of magnitude up to `v`.
fn bits_of(v: f64) -> u32 {
    int_bits_for(v) + 1
}

/// Integer bits (beside a sign bit) to hold magnitudes up to `v`.
fn int_bits_for(v: f64) -> u32 {
    let mut i = 0;
    while (i as f64).exp2() <= v {
        i += 1;
    }
    i
}
