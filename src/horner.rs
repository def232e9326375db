//! Horner evaluation of the quadratic, `y = (A x' + B) x' + C`, in the per-n scaled argument
//! `x' = u 2^e`, preceded by the cut comparator. The Horner variable `u` is the argument `x`
//! itself (angle, core), or its distance to the cut `u = x_cut - x` (cosine: the form that
//! keeps a convex fit monotone, see `coeff_rom::Rom::reflected`).
//!
//! ```text
//!   stage horner1                                         stage horner2
//!   x --(x_cut - x if reflected)--<< e--[mux: beyond ? 0]--> x' uQ2.fx ---------+
//!   x_cut --(x >= x_cut)--> beyond ------------------------------> beyond |
//!   A_m --*--(+)--[requantize `t`]--> t  sQ(it).fc ------------*--(+)--[requantize `out`]--> y sQ(iy).w_out
//!   x' ---/   |                                      x' -------/   |
//!   B_m -<<fx-+                                      C_m ---<<fx---+
//! ```
//!
//! In the `parallel` micro-architecture each stage has its own multiplier; in `shared` both
//! stages use one multiplier (the pipeline then accepts an input every second clock, so the
//! two stages never need it in the same cycle). The arithmetic is the same.
//!
//! An argument beyond the cut feeds `x' = 0` to the multipliers: the output is forced to 0
//! anyway, and zero keeps their values (and the overflow counts) meaningful.

use crate::coeff_rom::RomWord;
use crate::cost;
use crate::fixed_point::{Events, Format, Overflow, Rounding, requantize};

/// The formats Horner works in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Horner {
    pub x: Format,
    pub xs: Format,
    pub ab: Format,
    pub t: Format,
    pub y: Format,
    /// Evaluate in `u = x_cut - x` (see `coeff_rom::Rom::reflected`).
    pub reflected: bool,
}

/// What stage horner1 hands to horner2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Step1 {
    pub xs: i64,
    pub t: i64,
    pub beyond: bool,
}

impl Horner {
    /// Stage 1: scale, compare, `t = A_m x' + B_m`.
    #[inline]
    pub fn step1(&self, x: i64, w: &RomWord, rounding: Rounding, ovf: Overflow) -> (Step1, Events) {
        let beyond = x >= w.x_cut;
        // The Horner variable: x, or x_cut - x in the reflected (cosine) form.
        let u = if self.reflected { w.x_cut - x } else { x };
        let xs = if beyond { 0 } else { u << w.e };
        let fx = self.x.frac_bits;
        // frac fc + fx
        let full = w.a * xs + (w.b << fx);
        let (t, ev) = requantize(full, self.ab.frac_bits + fx, self.t, rounding, ovf);
        (Step1 { xs, t, beyond }, ev)
    }

    /// Stage 2: `y = t x' + C_m`, rounded to the output's fraction bits.
    #[inline]
    pub fn step2(&self, s: &Step1, c: i64, rounding: Rounding, ovf: Overflow) -> (i64, Events) {
        let fx = self.x.frac_bits;
        let full = s.t * s.xs + (c << fx); // frac fc + fx
        requantize(full, self.ab.frac_bits + fx, self.y, rounding, ovf)
    }
}

impl Horner {
    /// The area and delay of the two Horner stages, `(horner1, horner2)`, as
    /// `rtl_model/brdf_horner.v` builds them: stage 1 the cut comparator, the reflection
    /// subtractor (cosine), the shifter `u << e` (`e` up to `max_e`) and `A x' + B` with
    /// `t`; stage 2 `t x' + C` with `out`. `parallel` gives each stage a multiplier (the
    /// addend folded into its tree); `shared` has one, with operand muxes in front, and
    /// two carry-chain adders behind it. The shared multiplier's area is booked to stage 1.
    pub fn cost(
        &self,
        micro: crate::config::Micro,
        max_e: u32,
        r: &crate::config::RoundingPoints,
        ovf: Overflow,
    ) -> (cost::Block, cost::Block) {
        let sat = ovf == Overflow::Saturate;
        let (wx, wxs) = (self.x.width(), self.xs.width());
        let mw = self.ab.width().max(self.t.width());
        let pw = mw + wxs + 2;
        let mut arg = cost::cmp(wx);
        if self.reflected {
            arg = arg.beside(cost::sub(wx));
        }
        let arg = arg.then(cost::barrel_shift(wx, max_e, wxs));
        let fx = self.x.frac_bits as i32;
        let req_t = cost::requantize(pw, fx, self.t, r.t, sat);
        let shift_y = self.ab.frac_bits as i32 + fx - self.y.frac_bits as i32;
        let req_y = cost::requantize(pw, shift_y, self.y, r.out, sat);
        let xs_op = cost::Operand::unsigned(wxs);
        match micro {
            crate::config::Micro::Parallel => {
                let s1 = arg
                    .then(cost::macc(self.ab.into(), xs_op, 1, pw))
                    .then(req_t);
                let s2 = cost::macc(self.t.into(), xs_op, 1, pw).then(req_y);
                (s1, s2)
            }
            crate::config::Micro::Shared => {
                // The operand muxes, with the select's fan-out to every operand bit: the
                // shared configurations of the calibration place 4-5 ns slower than a mux
                // level predicts (docs/calibration.md), hence the extra 3.5 ns.
                let mut muxes = cost::mux(mw + wxs, 2);
                muxes.delay_ns += 3.5;
                let m = cost::mul(cost::Operand::signed(mw), xs_op);
                // The addend `B << fx` (`C << fx`) has fx zero low bits: the adder starts
                // above them.
                let add = cost::add(pw - self.x.frac_bits);
                let s1 = arg.then(muxes).then(m).then(add).then(req_t);
                // Stage 2 runs through the same muxes and multiplier (booked above).
                let path2 = muxes.then(m).then(add).then(req_y);
                let s2 = cost::Block {
                    cost: add.cost + req_y.cost,
                    delay_ns: path2.delay_ns,
                };
                (s1, s2)
            }
        }
    }
}
