//! The explog unit's exp2 block: `y = 2^P` for `P <= 0`. Split `P = -I + f` with `f` in
//! `[0, 1)` (the integer bits and the fraction bits of `P` as they stand), `2^f` from a
//! segment table addressed by the top bits of `f` and evaluated in Horner form on the low
//! bits (`seg_table`), then the right shift by `I` and the output rounding. The table holds
//! `2^f (2^w_out - 1) / 2^w_out`: the UNORM output scale folded in, as in the paper unit's
//! ROM, so that the last rounding gives `round(c^n (2^w_out - 1))`.
//!
//! ```text
//!   stage exp_t                                      stage exp_y
//!   P sQ(ip).fp = | -I | seg (E bits) | r (fp - E bits) |
//!                   |        '--[table]--> a, b, c
//!                   |      a, b, r --[t = a r + b]--> t --[e = t r + c]--> e sQ1.fe
//!                   '--> I > i_max --> beyond (0)           |
//!                        I ------------------------------[<< (i_max - I)]--[requantize `out`]--> y sQ1.w_out --[clamp]--> out
//! ```
//!
//! The shift is done as a left shift by `i_max - I` into `fe + i_max` fraction bits (exact)
//! and one fixed requantiser, so each rounding mode needs no variable-position logic.
//! Monotone: the table is non-decreasing in `f` and its last value at most twice its first
//! (`seg_table`), so `y` is non-decreasing in `P`.

use crate::Result;
use crate::cost;
use crate::device::blocks::seg_table::{Seg, SegTable, Wrap};
use crate::hw::fixed_point::{Format, Overflow, Requant, Rounding};
use crate::hw::lane::Lane;

/// The block, compiled for its formats.
#[derive(Clone, Debug)]
pub struct Exp2Unit {
    /// Fraction bits of `P`.
    fp: u32,
    /// Fraction bits of `r`: `fp - seg_bits`.
    fr: u32,
    /// The largest integer part with a visible output: `w_out + 1`.
    pub i_max: u32,
    pub table: SegTable,
    /// The point `out`: from `fe + i_max` fraction bits to `y`.
    out: Requant,
    /// What the unit was compiled for (its cost reads them).
    y: Format,
    r_out: Rounding,
    ovf: Overflow,
}

/// What stage exp_t hands on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Split<L: Lane> {
    /// `I = -floor(P)`.
    pub i: L,
    pub r: L,
    pub seg: Seg<L>,
    /// The segment index (the FastPipe register keeps it instead of the word).
    pub idx: L,
    /// `I > i_max`: the output is 0.
    pub beyond: L::Mask,
}

impl Exp2Unit {
    /// `P` has `fp` fraction bits; `2^seg_bits` segments; `2^f` gets `fe` fraction bits (the
    /// table's grid two more); `y` is the output before the clamp, `w_out` fraction bits.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        fp: u32,
        seg_bits: u32,
        fe: u32,
        y: Format,
        r_exp: Rounding,
        r_out: Rounding,
        ovf: Overflow,
    ) -> Result<Exp2Unit> {
        let w_out = y.frac_bits;
        let scale = ((1u64 << w_out) - 1) as f64 / (1u64 << w_out) as f64;
        let fr = fp - seg_bits;
        let table = SegTable::build(
            "exp2",
            |f| scale * f.exp2(),
            (0.0, 1.0),
            seg_bits,
            fr,
            fe + 2,
            Format::signed(1, fe),
            Wrap::Double,
            r_exp,
            ovf,
        )?;
        let i_max = w_out + 1;
        Ok(Exp2Unit {
            fp,
            fr,
            i_max,
            table,
            out: Requant::new(fe + i_max, y, r_out, ovf),
            y,
            r_out,
            ovf,
        })
    }

    /// The format of `P`: integer bits for `-(i_max + 1)`.
    pub fn p_format(w_out: u32, fp: u32) -> Format {
        Format::signed(crate::device::config::bits_for(w_out as u64 + 2), fp)
    }

    /// Stage exp_t, first half: split `P`, read the segment.
    #[inline(always)]
    pub fn split<L: Lane>(&self, p: L) -> Split<L> {
        let i = L::splat(0) - (p >> self.fp);
        let f = p & L::splat((1i64 << self.fp) - 1);
        let seg_mask = (1i64 << self.table.layout.seg_bits) - 1;
        let idx = (f >> self.fr) & L::splat(seg_mask);
        Split {
            beyond: i.gt(L::splat(self.i_max as i64)),
            r: f & L::splat((1i64 << self.fr) - 1),
            seg: self.table.read(idx),
            idx,
            i,
        }
    }

    /// Stage exp_t, second half: `t = a r + b`.
    #[inline(always)]
    pub fn step1<L: Lane>(&self, s: &Split<L>, ev: &mut L) -> L {
        self.table.step1(&s.seg, s.r, ev)
    }

    /// Stage exp_y: `2^f = t r + c`, shifted right by `I` and rounded to the output's
    /// fraction bits (before the clamp).
    #[inline(always)]
    pub fn step2<L: Lane>(&self, t: L, r: L, c: L, i: L, ev: &mut L) -> L {
        let e = self.table.step2(t, r, c, ev);
        let i_max = L::splat(self.i_max as i64);
        self.out.apply(e.shlv(i_max - i.vmin(i_max)), ev)
    }

    /// The two stages' area and delay, `(exp_t, exp_y)`: the table read (LUTs) and step 1;
    /// step 2, the shifter over `i_max + 1` positions, the requantiser `out`.
    pub fn cost(&self) -> (cost::StageLogic, cost::StageLogic) {
        let (y, r_out) = (self.y, self.r_out);
        let sat = self.ovf == Overflow::Saturate;
        let (read, mut s1, s2) = self.table.cost();
        let l = &self.table.layout;
        let cmp = cost::cmp_const(crate::device::config::bits_for(self.i_max as u64 + 2));
        let we = l.y.width();
        let shift = cost::barrel_shift(we, self.i_max, we + self.i_max);
        let req = cost::requantize(
            we + self.i_max,
            (l.y.frac_bits + self.i_max) as i32 - y.frac_bits as i32,
            y,
            r_out,
            sat,
        );
        s1[0].block = read.beside(cmp).then(s1[0].block);
        let exp_y = cost::StageLogic::path(s2.to_vec()).then(shift).then(req);
        // exp_y's fine segments, the RTL's CUT_EXP_Y bits 1 (2^f registered before the
        // shift) and 2 (the shifted value before the output's requantiser) in brdf_exp2:
        //   t r --(0)-- + c, 2^f's requantiser --(1)-- shift by I --(2)-- requantiser, clamp
        // The UP5K's model from the start: there the coarse path, whose shift is two mux
        // stages a LUT level, is about half what places (docs/calibration.md "exp_y").
        let fine = vec![
            s2[0],
            s2[1],
            cost::Seg::new(placed_shift(shift, self.i_max), we + self.i_max),
            cost::Seg::new(req, y.width()),
        ];
        (
            cost::StageLogic::path(s1.to_vec()),
            exp_y.with_fine_first_on(fine, cost::Part::Up5k),
        )
    }
}

/// One LUT level of the shift by `I` as the UP5K places it, in HX8K ns (nextpnr-ice40
/// --up5k, seed 1, teapot widths: `I_MAX` 9, four stages): `I`'s cap and `I_MAX - I` one
/// level, then one per 2:1 mux stage (a LUT4 holds one mux bit with its select), five in
/// all. Fitted on the whole teapot unit: + c, 2^f's requantiser and the shift 25.6 ns
/// between the product's register and the shifted value's, of which the estimate gives
/// the first two 4.0 HX8K ns (merged); alone between registers the shift takes 17.1 ns
/// (5.5 HX8K ns), 0.8 under this.
const T_SHIFT_LEVEL_NS: f64 = 1.26;

/// The shift by `I` (`shift`'s area) with [`T_SHIFT_LEVEL_NS`] a level.
fn placed_shift(shift: cost::Block, i_max: u32) -> cost::Block {
    let stages = 32 - i_max.leading_zeros();
    cost::Block {
        cost: shift.cost,
        delay_ns: T_SHIFT_LEVEL_NS * (stages + 1) as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against `2^P` over every P code of the visible range, and non-decreasing.
    #[test]
    fn close_to_exp2_and_monotone_over_every_code() {
        let (fp, w_out) = (12, 8);
        let y = Format::signed(1, w_out);
        let u = Exp2Unit::new(
            fp,
            3,
            12,
            y,
            Rounding::HalfUp,
            Rounding::HalfUp,
            Overflow::Saturate,
        )
        .unwrap();
        let full = 255.0;
        let lo = -((u.i_max as i64 + 1) << fp);
        let mut prev = -1;
        for p in lo..=0 {
            let s = u.split(p);
            let mut ev = 0;
            let t = u.step1(&s, &mut ev);
            let code = u.step2(t, s.r, s.seg.c, s.i, &mut ev);
            let code = if s.beyond { 0 } else { code.clamp(0, 255) };
            assert!(code >= prev, "falls at P code {p}");
            prev = code;
            let want = ((p as f64) / (1i64 << fp) as f64).exp2() * full;
            assert!(
                (code as f64 - want).abs() <= 0.52,
                "P code {p}: {code} vs {want}"
            );
        }
        assert_eq!(prev, 255, "2^0 is full scale");
    }
}
