//! The explog unit's multiplier by the exponent: `P = n L`, the exp2 unit's argument. No
//! per-n table: `n` is a multiplier operand. `P` is clamped from below at `-(i_max + 1)`,
//! where the output is 0 whatever the fraction (the smallest visible value is about
//! `2^-(w_out + 1)`), so that the requantiser to `P`'s narrow format never overflows.
//!
//! ```text
//!   L sQ(ik).fl --*--|0|--[slices' sum]--|2|--[max(., -(i_max + 1))]--|1|--[requantize `p`]--> P sQ(ip).fp
//!   n uQ(w_n).0 --/
//!   n = 0 or n > n_max --> n_bad (output 0, as the paper unit's zero ROM word gives)
//! ```
//!
//! The cuts `|0|`, `|2|`, `|1|` are `CUT_MUL_N`'s bits (`rtl_model/brdf_mul_n.v`); the
//! slices' sum exists where the UP5K takes a product of two SB_MAC16 apart (bit 8), and
//! bit 2 between it and the clamp is the newest cut (the UP5K at 40 MHz needs it). With
//! bit 2 set, the RTL's bit-1 register holds the compare's outcome beside the product and
//! the clamp's mux follows it; the segments keep the mux in the clamp's (where its select
//! fan-out was fitted): placed so (UP5K, the teapot unit at 40 MHz, seeds 1 and 3) neither
//! cycle was the unit's critical path.

use crate::cost;
use crate::hw::fixed_point::{Format, Overflow, Requant, Rounding};
use crate::hw::lane::Lane;

/// The block, compiled for its formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MulN {
    n_max: i64,
    /// `-(i_max + 1)` on `L`'s grid.
    lo: i64,
    p: Requant,
    /// What the block was compiled for (its cost reads them).
    l_fmt: Format,
    w_n: u32,
    p_fmt: Format,
    rounding: Rounding,
    ovf: Overflow,
}

/// What [`MulN::new`] is compiled for: `L`'s and `P`'s formats, the `n` port's width.
#[derive(Clone, Copy, Debug)]
pub struct MulNFormats {
    pub l: Format,
    pub w_n: u32,
    pub p: Format,
}

impl MulN {
    /// `L` times the `w_n`-bit `n` into `P`; `i_max` the largest visible integer part.
    pub fn new(f: MulNFormats, i_max: u32, n_max: u32, r: Rounding, ovf: Overflow) -> MulN {
        let fl = f.l.frac_bits;
        MulN {
            n_max: n_max as i64,
            lo: -((i_max as i64 + 1) << fl),
            p: Requant::new(fl, f.p, r, ovf),
            l_fmt: f.l,
            w_n: f.w_n,
            p_fmt: f.p,
            rounding: r,
            ovf,
        }
    }

    /// `(P, n_bad)`.
    #[inline(always)]
    pub fn eval<L: Lane>(&self, l: L, n: L, ev: &mut L) -> (L, L::Mask) {
        let bad = n.lt(L::splat(1)) | n.gt(L::splat(self.n_max));
        let full = (l * n).vmax(L::splat(self.lo));
        (self.p.apply(full, ev), bad)
    }

    /// Area and delay: the product, the clamp (a compare and a mux), the requantiser and the
    /// `n` range check beside them. The clamp compares the product's integer bits (`w - fl`
    /// of them: `floor(l n 2^-fl) < -(i_max + 1)`, `rtl_model/brdf_mul_n.v`) against the
    /// constant on a carry chain that starts when the product's last carry is out, and its
    /// select fans out to every bit of the mux: placed (nextpnr, docs/calibration.md rows
    /// c17, c18) this stage was 9 ns slower than a LUT-tree compare predicts, as the shared
    /// Horner muxes were (the same 3.5 ns of fan-out, `horner::Horner::cost`).
    ///
    /// Three segments, a cut (`CUT_MUL_N` bit `i`) possible after each but the last: the
    /// product (and the range check of n beside it), the clamp, the requantiser. The
    /// product and the requantiser carry what they took placed in the unit beyond their
    /// primitives (measured alone between registers): [`T_PRODUCT_PLACED_NS`],
    /// [`T_REQUANT_PLACED_NS`].
    ///
    /// Where the product is two SB_MAC16 slices summed after a cut (UP5K, operand widths
    /// of `cost::slices_apart`), fine segments too ([`cost::StageLogic::fine`]): the
    /// second segment split into the slices' sum | the clamp, `CUT_MUL_N` bit 2 between
    /// them (`cost::Seg::rtl_bit`). Placed on the UP5K (main d06299d, the teapot unit at
    /// 40 MHz's cuts, seed 1) the sum and the clamp took 28.96 ns in one cycle, the
    /// critical path. Taken only for a clock the three segments cannot meet, so every
    /// configuration that met its clock keeps its cuts.
    pub fn cost(&self) -> cost::StageLogic {
        let (l, w_n, p, r) = (self.l_fmt, self.w_n, self.p_fmt, self.rounding);
        let sat = self.ovf == Overflow::Saturate;
        let w = l.width() + w_n;
        let mut m = cost::mul(l.into(), cost::Operand::unsigned(w_n));
        // On the UP5K a cut after a product of two SB_MAC16 holds the slices apart
        // (`brdf_mul_n`'s CUT bit 8): their sum starts the clamp's segment.
        // The select's fan-out stays behind the slices' register: placed on the UP5K (the
        // teapot unit at 30 MHz's cuts, seed 1) the sum and the clamp took 31.3 ns register
        // to register, the select reaching the register's reset through a global buffer.
        let sum = cost::slices_apart(&mut m, l.width(), w_n + 1);
        // The excess is the LUT array's: a product in SB_MAC16 (UP5K) takes it off too.
        m.delay_ns += T_PRODUCT_PLACED_NS;
        if m.cost.dsp16.ns_saved > 0.0 {
            m.cost.dsp16.ns_saved = m.delay_ns;
        }
        let mut rq = cost::requantize(w, shift_of(l, p), p, r, sat);
        rq.delay_ns += T_REQUANT_PLACED_NS;
        let mut select = cost::mux(p.width() + 2, 2);
        select.delay_ns += T_SELECT_FANOUT_NS;
        let clampb = cost::cmp(w - l.frac_bits).then(select);
        let bad = cost::cmp_const(w_n).beside(cost::cmp_const(w_n));
        let product = cost::Seg::new(m.beside(bad), w + 1 + 1);
        let requant = cost::Seg::new(rq, p.width() + 1);
        let coarse = cost::StageLogic::path(vec![
            product,
            cost::Seg::new(sum.then(clampb), w + 1 + 1),
            requant,
        ]);
        if sum == cost::Block::NONE {
            return coarse;
        }
        // Bit 2's register holds the summed product (w + 1 bits) and n.
        coarse.with_fine(vec![
            product,
            cost::Seg::with_rtl_bit(sum, w + 1 + w_n, 2),
            cost::Seg::with_rtl_bit(clampb, w + 1 + 1, 1),
            requant,
        ])
    }
}

/// The requantiser's right shift, `L`'s grid to `P`'s.
fn shift_of(l: Format, p: Format) -> i32 {
    l.frac_bits as i32 - p.frac_bits as i32
}

/// The clamp's select fanning out to every bit of its mux: placed (HX8K, rows c17, c18)
/// 3.5 ns beyond a mux level, as the shared Horner muxes (`horner::Horner::cost`).
pub const T_SELECT_FANOUT_NS: f64 = 3.5;

/// What the product `l n` took placed in the unit beyond [`cost::mul`] (fitted on
/// multipliers alone between registers): calibration row c18 (`sQ4.12` by 10 bits; HX8K,
/// nextpnr-ice40 0.4, seed 1), whose placed critical path is mul_n, ran from `L`'s register
/// through the LUT array and its final carry chain in 13.4 ns against 11.0 estimated
/// (docs/calibration.md, "mul_n placed"). The LUT array's excess: none on a DSP.
pub const T_PRODUCT_PLACED_NS: f64 = 2.5;

/// What the requantiser to `P` and its saturation took placed beyond
/// [`cost::requantize`]: 6.3 ns on c18's path against 4.5 (net of the merged level).
pub const T_REQUANT_PLACED_NS: f64 = 1.5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_clamp_and_range() {
        let p = Format::signed(4, 6);
        let l = Format::signed(4, 8);
        let f = MulNFormats { l, w_n: 10, p };
        let m = MulN::new(f, 9, 1000, Rounding::HalfUp, Overflow::Saturate);
        let mut ev = 0;
        // L = -0.5, n = 3: P = -1.5.
        assert_eq!(m.eval(-128i64, 3, &mut ev), (-96, false));
        // Far below the visible range: clamped to -10, no overflow counted.
        assert_eq!(m.eval(-(20i64 << 8), 1000, &mut ev), (-640, false));
        assert_eq!(ev, 0);
        assert!(m.eval(-1i64, 0, &mut ev).1 && m.eval(-1i64, 1001, &mut ev).1);
    }

    /// Three coarse segments (CUT_MUL_N bits 0 and 1 between them), chained to the uncut stage,
    /// and the clamp's compare on the product's integer bits only: shorter than one over
    /// the whole product.
    #[test]
    fn three_segments_and_an_integer_compare() {
        let f = MulNFormats {
            l: Format::signed(5, 23),
            w_n: 10,
            p: Format::signed(5, 15),
        };
        let m = MulN::new(f, 9, 1000, Rounding::HalfUp, Overflow::Saturate);
        let c = m.cost();
        assert_eq!(c.paths[0].len(), 3);
        assert_eq!(c.block().delay_ns, cost::chain(&c.paths[0]).delay_ns);
        let whole = cost::cmp(f.l.width() + f.w_n).delay_ns;
        assert!(c.paths[0][1].block.delay_ns < whole + 3.5 + 1.0);
        assert!(cost::cmp(15).delay_ns < whole);
    }

    /// On the UP5K a product of two SB_MAC16 (the teapot's 24 x 11) costs the DSPs'
    /// path alone before a cut after it, and its slices' sum joins the clamp's segment
    /// (`brdf_mul_n`'s CUT bit 8); uncut the stage's path is the product's with the sum,
    /// and the HX8K's segments are the LUT array's, whatever the DSPs do.
    #[test]
    fn a_split_product_sums_its_slices_after_the_cut() {
        use cost::Part;
        let f = MulNFormats {
            l: Format::signed(5, 18),
            w_n: 10,
            p: Format::signed(5, 9),
        };
        let m = MulN::new(f, 9, 512, Rounding::Trunc, Overflow::Saturate);
        let c = m.cost();
        let (s0, s1) = (c.paths[0][0].block, c.paths[0][1].block);
        let dsp = cost::dsp::mac16_path_ns();
        assert!((Part::Up5k.path_ns(&s0) - dsp).abs() < 1e-9);
        // After the cut: the slices' sum and the whole clamp.
        let sum = cost::dsp::T_SLICES_SUM_NS;
        // (The fabric's delays with the UP5K's whole-unit factor, `cost::UP5K_UNIT_ROUTING`.)
        let k = cost::UP5K_UNIT_ROUTING;
        assert!((Part::Up5k.path_ns(&s1) - (k * s1.delay_ns + sum)).abs() < 1e-9);
        // Uncut: the DSPs, the sum and the clamp, less the level the two share.
        let uncut = s0.then(s1);
        let want = dsp + sum + k * (s1.delay_ns - cost::T_MERGE_NS);
        assert!((Part::Up5k.path_ns(&uncut) - want).abs() < 1e-9);
        assert_eq!(Part::Hx8k.path_ns(&s1), s1.delay_ns);
        assert_eq!(s1.cost.dsp16.blocks, 0.0);
    }

    /// A product of two SB_MAC16 (the teapot's 24 x 11) has fine segments too: product |
    /// slices' sum (`CUT_MUL_N` bit 2) | clamp (bit 1) | requantiser, the coarse three's
    /// logic; at 40 MHz on the UP5K the coarse ones fail (the sum with the clamp) and the
    /// chooser sets all three bits; at 30 MHz, and on the HX8K, the coarse cuts stay. A
    /// product of one block has no fine segments.
    #[test]
    fn a_split_products_sum_and_clamp_may_take_a_cycle_each() {
        use cost::Part;
        use cost::cuts::{Stage, choose};
        let f = MulNFormats {
            l: Format::signed(5, 18),
            w_n: 10,
            p: Format::signed(5, 9),
        };
        let c = MulN::new(f, 9, 512, Rounding::Trunc, Overflow::Saturate).cost();
        let fine = &c.fine.as_ref().expect("a split product has fine segments")[0];
        assert_eq!(fine.len(), 4);
        let bits: Vec<u32> = (0..4).map(|i| cost::Seg::mask_bit(fine, i)).collect();
        assert_eq!(bits, [0, 2, 1, 3]);
        let (coarse, all) = (&c.paths[0], cost::chain(fine));
        assert_eq!((fine[0], fine[3]), (coarse[0], coarse[2]));
        assert_eq!(fine[1].block.then(fine[2].block), coarse[1].block);
        assert!((c.block().cost.ge - all.cost.ge).abs() < 1e-9);
        let cut = |logic: cost::StageLogic, mhz: f64, part: Part| {
            let st = Stage {
                name: "mul_n",
                logic,
                uncut: None,
            };
            choose(&[st], mhz, part).map(|mut v| v.remove(0))
        };
        let up40 = cut(c.clone(), 40.0, Part::Up5k).unwrap();
        assert_eq!((up40.masks[0], up40.depth, up40.fine), (7, 4, true));
        let coarse_only = cost::StageLogic::path(coarse.clone());
        assert!(cut(coarse_only, 40.0, Part::Up5k).is_err());
        let up30 = cut(c.clone(), 30.0, Part::Up5k).unwrap();
        assert!(!up30.fine && up30.masks[0] & !3 == 0, "{up30:?}");
        for mhz in [35.0, 40.0, 50.0] {
            assert!(!cut(c.clone(), mhz, Part::Hx8k).unwrap().fine, "{mhz}");
        }
        let one = MulNFormats {
            l: Format::signed(4, 10),
            ..f
        };
        let n = MulN::new(one, 9, 512, Rounding::Trunc, Overflow::Saturate).cost();
        assert!(n.fine.is_none());
    }

    /// The stage's estimate against its placed path in calibration row c18 (HX8K,
    /// nextpnr-ice40 0.4, seed 1, two RTL revisions: 27.1 ns with main a2e2b05's rtl_model,
    /// where mul_n is the critical path at 36.9 MHz, and 28.4 ns to mul_n's register with
    /// the exp2 table read in brdf_explog), within 10 %.
    #[test]
    fn c18_mul_n_is_its_placed_path() {
        let f = MulNFormats {
            l: Format::signed(4, 12),
            w_n: 10,
            p: Format::signed(4, 10),
        };
        let m = MulN::new(f, 7, 1000, Rounding::HalfUp, Overflow::Saturate);
        let est = m.cost().block().delay_ns + cost::T_REG_NS;
        for placed in [27.1, 28.4] {
            assert!(
                (est / placed - 1.0).abs() < 0.1,
                "{est} ns against {placed}"
            );
        }
    }
}
