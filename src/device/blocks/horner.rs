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

use crate::cost;
use crate::device::blocks::coeff_rom::Word;
use crate::device::config::{Micro, RoundingPoints};
use crate::device::formats::PaperFormats;
use crate::hw::fixed_point::{Overflow, Requant};
use crate::hw::lane::Lane;

/// The two steps compiled for their formats (`PaperFormats`: `x`, `ab`, `t`, `y`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Horner {
    /// Fraction bits of `x` (and `x'`): `B_m`, `C_m` are aligned to the products by this.
    fx: u32,
    /// Evaluate in `u = x_cut - x` (see `coeff_rom::Rom::reflected`).
    pub reflected: bool,
    /// The points `t` and `out`: from `fc + fx` fraction bits to `t`, `y`.
    t: Requant,
    y: Requant,
    /// What the steps were compiled for (their cost reads them).
    fmt: PaperFormats,
    micro: Micro,
    rounding: RoundingPoints,
    ovf: Overflow,
}

/// What stage horner1 hands to horner2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Step1<L: Lane> {
    pub xs: L,
    pub t: L,
    pub beyond: L::Mask,
}

impl Horner {
    pub fn new(
        f: &PaperFormats,
        reflected: bool,
        micro: Micro,
        r: &RoundingPoints,
        ovf: Overflow,
    ) -> Horner {
        let from = f.ab.frac_bits + f.x.frac_bits;
        Horner {
            fx: f.x.frac_bits,
            reflected,
            t: Requant::new(from, f.t, r.t, ovf),
            y: Requant::new(from, f.y, r.out, ovf),
            fmt: *f,
            micro,
            rounding: *r,
            ovf,
        }
    }

    /// Stage 1: compare, scale, `t = A_m x' + B_m`.
    #[inline(always)]
    pub fn step1<L: Lane>(&self, x: L, w: &Word<L>, ev: &mut L) -> Step1<L> {
        let beyond = x.ge(w.x_cut);
        // The Horner variable: x, or x_cut - x in the reflected (cosine) form.
        let u = if self.reflected { w.x_cut - x } else { x };
        let xs = L::select(beyond, L::splat(0), u.shlv(w.e));
        let t = mac(&self.t, w.a, xs, w.b, self.fx, ev);
        Step1 { xs, t, beyond }
    }

    /// Stage 2: `y = t x' + C_m`, rounded to the output's fraction bits.
    #[inline(always)]
    pub fn step2<L: Lane>(&self, s: &Step1<L>, c: L, ev: &mut L) -> L {
        mac(&self.y, s.t, s.xs, c, self.fx, ev)
    }
}

/// One Horner step, `m x + k`, rounded by `rq`: `k` is on `m`'s grid and `x` has `fx`
/// fraction bits, so `k` is aligned to the product by `fx` (the product keeps every bit until
/// the requantiser). The paper unit's two steps and the explog unit's segment tables
/// (`seg_table`) all run this.
#[inline(always)]
pub fn mac<L: Lane>(rq: &Requant, m: L, x: L, k: L, fx: u32, ev: &mut L) -> L {
    rq.apply(m * x + (k << fx), ev)
}

impl Horner {
    /// The area and delay of the two Horner stages, `(horner1, horner2)`, as
    /// `rtl_model/brdf_horner.v` builds them: stage 1 the cut comparator, the reflection
    /// subtractor (cosine), the shifter `u << e` (`e` up to `max_e`) and `A x' + B` with
    /// `t`; stage 2 `t x' + C` with `out`. `parallel` gives each stage a multiplier (the
    /// addend folded into its tree); `shared` has one, with operand muxes in front, and
    /// two carry-chain adders behind it. The shared multiplier's area is booked to stage 1.
    pub fn cost(&self, max_e: u32) -> (cost::StageLogic, cost::StageLogic) {
        use cost::{Seg, StageLogic};
        let (f, micro, r, ovf) = (&self.fmt, self.micro, &self.rounding, self.ovf);
        let sat = ovf == Overflow::Saturate;
        let (wx, wxs) = (f.x.width(), f.xs.width());
        let mw = f.ab.width().max(f.t.width());
        let pw = mw + wxs + 2;
        let mut arg = cost::cmp(wx);
        if self.reflected {
            arg = arg.beside(cost::sub(wx));
        }
        let arg = arg.then(cost::barrel_shift(wx, max_e, wxs));
        let fx = f.x.frac_bits as i32;
        let req_t = cost::requantize(pw, fx, f.t, r.t, sat);
        let shift_y = f.ab.frac_bits as i32 + fx - f.y.frac_bits as i32;
        let req_y = cost::requantize(pw, shift_y, f.y, r.out, sat);
        let xs_op = cost::Operand::unsigned(wxs);
        match micro {
            // The cuts of `CUT_HORNER1` (after x', after the product) and `CUT_HORNER2`
            // (after the product); B, C and x' travel to where they are added or used.
            Micro::Parallel => {
                let (p1, a1) = cost::macc_split(f.ab.into(), xs_op, 1, pw);
                let (p2, a2) = cost::macc_split(f.t.into(), xs_op, 1, pw);
                let (wab, wc) = (f.ab.width(), f.c.width());
                let s1 = StageLogic::path(vec![
                    Seg::new(arg, wxs + 1 + 2 * wab),
                    Seg::new(p1, pw + wab + wxs + 1),
                    Seg::new(a1.then(req_t), f.t.width() + wxs + 1),
                ]);
                let s2 = StageLogic::path(vec![
                    Seg::new(p2, pw + wc),
                    Seg::new(a2.then(req_y), f.y.width()),
                ]);
                (s1, s2)
            }
            Micro::Shared => {
                // The operand muxes, with the select's fan-out to every operand bit: the
                // shared configurations of the calibration place 4-5 ns slower than a mux
                // level predicts (docs/calibration.md), hence the extra 3.5 ns.
                let mut muxes = cost::mux(mw + wxs, 2);
                muxes.delay_ns += 3.5;
                // Yosys keeps the muxed signed operand at the full `pw` bits (the mux
                // hides its sign extension from `wreduce`): that is what it slices into DSPs.
                let m = cost::mul_rtl(cost::Operand::signed(mw), xs_op, pw, wxs + 1, pw);
                // The addend `B << fx` (`C << fx`) has fx zero low bits: the adder starts
                // above them.
                let add = cost::add(pw - f.x.frac_bits);
                let s1 = arg.then(muxes).then(m).then(add).then(req_t);
                // Stage 2 runs through the same muxes and multiplier (booked above).
                let path2 = muxes.then(m).then(add).then(req_y);
                let mut s2 = cost::Block {
                    cost: add.cost + req_y.cost,
                    delay_ns: path2.delay_ns,
                };
                // On a part with DSPs the shared multiplier is off this path too.
                s2.cost.dsp16.ns_saved = m.cost.dsp16.ns_saved;
                s2.cost.dsp16.ns_taken = m.cost.dsp16.ns_taken;
                // Never cut: the one multiplier serves the two steps in adjacent cycles.
                (StageLogic::whole(s1), StageLogic::whole(s2))
            }
        }
    }
}
