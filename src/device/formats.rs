//! The format of every signal of the datapath, derived once from the configuration and the
//! coefficient ROM (docs/design.md, "Signal formats"). Blocks hold none of these: they are
//! compiled from them in `design` (their requantisers) and borrow them for their cost.
//!
//! ```text
//!   Config --check--> Widths --Formats::new--> vin, d, out           (every unit)
//!
//!   paper:   Widths --PaperFormats::argument--> u, s, k, q, x, xs
//!                                               |
//!           coefficient table --Rom::build(x)--> ab, c, e (the ROM's word layout)
//!                                               |
//!             ranges of t, y over every word --> t, y      = PaperFormats::new
//!   explog:  Widths, the two tables --> units::explog::ExplogFormats
//! ```

use crate::Result;
use crate::device::blocks::coeff_rom::Rom;
use crate::device::config::{ArgMode, Widths, check_mantissa};
use crate::hw::fixed_point::{Format, bits_of, int_bits_for};
use serde::{Deserialize, Serialize};

/// The formats every unit shares: the input vectors, the front end's dot products and the
/// output code (docs/design.md, "Signal formats").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Formats {
    /// Vector components N, H, L, V and the mirror vector R.
    pub vin: Format,
    /// The dot products `d` and `L . N`.
    pub d: Format,
    /// The output code.
    pub out: Format,
}

impl Formats {
    pub fn new(w: &Widths) -> Formats {
        Formats {
            vin: Format::signed(1, w.w_in - 2),
            d: Format::signed(1, w.w_d - 2),
            out: Format::unsigned(0, w.w_out),
        }
    }

    /// The output's full scale, `2^w_out - 1`: the code of 1.0 (UNORM).
    pub fn full_scale(&self) -> f64 {
        self.out.max_raw() as f64
    }
}

/// The paper unit's signals beyond the shared [`Formats`] (docs/design.md, "Signal
/// formats").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PaperFormats {
    /// Angle unit: `u = 1 - d` after the clamp to [0, 1] (1.0 only when back-facing).
    pub u: Format,
    /// Angle unit: the chord length `s = sqrt(2 u)`.
    pub s: Format,
    /// Angle unit: the constants k1, k2 and `p = k1 + k2 s^2`.
    pub k: Format,
    /// Angle unit: `q = p s^2`, so that `x = s (1 + q)`.
    pub q: Format,
    /// The argument `x` (or `t` in cosine mode).
    pub x: Format,
    /// The scaled argument `x' = x * 2^e`.
    pub xs: Format,
    /// ROM fields A and B (scaled by the per-n exponent).
    pub ab: Format,
    /// ROM field C.
    pub c: Format,
    /// ROM field e (the per-n exponent).
    pub e: Format,
    /// Horner's first step `t = A x' + B`.
    pub t: Format,
    /// Horner's second step, before the clamp: `y = t x' + C` with `w_out` fraction bits.
    pub y: Format,
}

impl PaperFormats {
    /// The formats that do not depend on the coefficients: the argument's and the angle
    /// unit's. The ROM fields and Horner's `t`, `y` are left as `uQ0.0` until
    /// [`PaperFormats::new`] fills them.
    ///
    /// The angle unit's: `u` has one integer bit (1.0 when back-facing); `k` keeps three
    /// more fraction bits than `s` (the constants' error, times `s^3 <= 2.8`, stays below an
    /// LSB of x); `q` keeps one more (its rounding error, times `s <= 1.42`, stays below half
    /// an LSB of x).
    pub fn argument(arg: ArgMode, w: &Widths) -> PaperFormats {
        let d = Format::signed(1, w.w_d - 2);
        let x = match arg {
            ArgMode::Cosine => Format::unsigned(0, w.w_x),
            ArgMode::Angle | ArgMode::Core => Format::unsigned(1, w.w_x - 1),
        };
        // The angle unit works in radians, uQ1.(w_x-1), whatever the argument mode.
        let fs = w.w_x - 1;
        let none = Format::unsigned(0, 0);
        PaperFormats {
            u: Format::unsigned(1, d.frac_bits),
            s: Format::unsigned(1, fs),
            k: Format::unsigned(0, fs + 3),
            q: Format::unsigned(0, fs + 1),
            x,
            xs: Format::unsigned(2, x.frac_bits),
            ab: none,
            c: none,
            e: none,
            t: none,
            y: none,
        }
    }

    /// Every format: [`PaperFormats::argument`], the ROM's fields, and `t`, `y` wide enough
    /// for the range of the two Horner steps over every word short of its cut. Also checks
    /// that the two full-width Horner sums fit the f64 mantissa (from the words' actual
    /// magnitudes, tighter than adding the operand widths).
    pub fn new(arg: ArgMode, w: &Widths, rom: &Rom) -> Result<PaperFormats> {
        let mut f = PaperFormats::argument(arg, w);
        let (x, xs) = (f.x, f.xs);
        let (mut t_max, mut y_max) = (0f64, 0f64);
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
        check_mantissa("Horner A x' + B", bits_of(h1_raw))?;
        check_mantissa("Horner t x' + C", bits_of(h2_raw))?;
        let fc = rom.ab.frac_bits;
        f.ab = rom.ab;
        f.c = rom.c;
        f.e = rom.e;
        f.t = Format::signed(int_bits_for(t_max + 2.0 * (-(fc as f64)).exp2()), fc);
        f.y = Format::signed(
            int_bits_for(y_max + 2.0 * (-(w.w_out as f64)).exp2()),
            w.w_out,
        );
        Ok(f)
    }
}
