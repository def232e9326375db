//! How Yosys 0.23 maps a multiplier to DSP blocks: `techmap -map +/mul2dsp.v` splits a
//! `$mul` wider than the block into slices of the block's width (a cascade of shifted
//! partial products summed by adders), and each slice that is at least `min_a` x `min_b`
//! with a product of at least `min_y` bits becomes one DSP; the smaller ones stay soft
//! multipliers (LUTs). [`slices`] follows `mul2dsp.v` step by step, so that the count is
//! Yosys's, not a rounded `ceil(a / 16) ceil(b / 16)`: a 18x18 signed product takes three
//! SB_MAC16 (16x16, 16x2, 2x16 and a 2x2 in LUTs), a 24x24 four, a 20x20 three.
//!
//! Yosys does not know how many DSPs the part has: every product that fits the rule
//! becomes DSPs, and the netlist does not place when they are more than the part's.
//!
//! The operands are those of the RTL after `wreduce`: an unsigned operand of a signed
//! product is zero-extended by one bit (`{1'b0, x}`, as `rtl_model/` writes it), so it is
//! a signed operand one bit wider ([`rtl_operands`]).

use super::Operand;

/// iCEcube2's SB_MAC16 delays (UP5K ns), from Project IceStorm's `icefuzz/timings_up5k.txt`
/// read as nextpnr reads its `LogicCell40` rows (the worst of each min:typ:max triple, the
/// larger of rise and fall); nextpnr-ice40 0.4 has none of them (docs/calibration.md,
/// "SB_MAC16 timing"). The multiplier's `A/B -> O`, all registers bypassed
/// (`SB_MAC16_MUL_S_16X16_BYPASS`, the larger of 8.88 and 9.05).
pub const T_MAC16_MUL_NS: f64 = 9.05;
/// The block's adder, `B -> O` of `SB_MAC16_ADS_U_32P32_BYPASS`: added to the multiplier's
/// where Yosys put a product's addend into the block (iCEcube2 has no figure for a
/// multiply-add with its output unregistered, so the two arcs are summed).
pub const T_MAC16_ADD_NS: f64 = 5.26;
/// `CLK -> O` of a block with registered outputs (`SB_MAC16_MUL_S_16X16_ALL_PIPELINE`,
/// `_IM_BYPASS`).
pub const T_MAC16_CO_NS: f64 = 2.01;
/// The largest setup of a registered input (`D`; `A` and `B` 0.01 ns).
pub const T_MAC16_SU_NS: f64 = 0.29;
/// The nets into and out of a DSP (UP5K ns; the blocks sit in the die's side columns),
/// against the one ordinary net the register's delay already counts: 9.8 as nextpnr routed
/// the teapot back end alone (seed 1: 5.7 ns to an operand, 4.1 ns from an output), 12.45
/// as `synth --part up5k` measures whole units cut for 34-40 MHz (its timing copy moves
/// each register Yosys packed into a block out beside it: one more net): fitted on the
/// longest placed path through one block alone between registers in `tests/calibration.rs`'s
/// `PLACED_UP5K`, the teapot unit's mul_n slice at 40 MHz's cuts, 24.54 ns (24.56
/// estimated). Fitted, not a bound.
pub const T_MAC16_NETS_NS: f64 = 12.45;

/// The slices' sum where the RTL registers a split product's slices apart
/// ([`CUT_SLICES_BIT`]), at the head of the segment after the register (HX8K ns): fitted on
/// the teapot's unit placed at 30 MHz's cuts (`synth --part up5k`, seed 1; its SDF read
/// register to register), log_l's sub-stage after the cut, 22.8 UP5K ns against 5.3 HX8K
/// ns estimated for what follows the sum. Yosys folds the sum into the adder behind it (a
/// three-operand `$macc`), so this is less than the bits' carry chain (4.2 there).
/// Fitted, not a bound.
pub const T_SLICES_SUM_NS: f64 = 2.4;

/// The delay (HX8K ns, the estimate's unit: UP5K ns / 2.55) of a path through one
/// SB_MAC16: the multiplier ([`T_MAC16_MUL_NS`]) and the nets to and from the block
/// ([`T_MAC16_NETS_NS`]). Where a product is split, the caller (`primitives::dsp_alt`)
/// adds the LUT carry chain that sums the slices, with the fabric's delays it owns.
pub fn mac16_path_ns() -> f64 {
    (T_MAC16_MUL_NS + T_MAC16_NETS_NS) / super::Part::Up5k.timing_scale()
}

/// The bit of a `CUT_*` mask (`CUT_LOG_T`, `CUT_LOG_L`, `CUT_MUL_N`, ..., with bit 0, set
/// only for the UP5K: `Design::new`) that makes `rtl_model/brdf_seg_step.v` and
/// `brdf_mul_n.v` register a split product's two SB_MAC16 slices apart and sum them after
/// the register; bit `CUT_SLICES_BIT + i` stands for the register after segment `i` (only
/// segment 0, the product, has one). Not a register of its own: the latency and every
/// value are those of bit 0 alone.
pub const CUT_SLICES_BIT: u32 = 8;

/// Whether the RTL takes an `a` x `b` product (RTL widths, as [`rtl_operands`] gives
/// them: `b` an unsigned operand with its sign bit) apart into two slices under
/// [`CUT_SLICES_BIT`]: `a` wider than one block, at most 32 bits (its low 16 bits,
/// unsigned, times `b`'s unsigned bits, and its high bits, signed, times `b`), `b` within
/// one block. The RTL's `generate` condition, the same numbers; the slices take the blocks
/// `mul2dsp` gives the whole product (`products_taken_apart_take_yosys_blocks`).
pub fn slices_apart(a: u32, b: u32) -> bool {
    (17..=32).contains(&a) && b <= 16
}

/// A DSP family as `mul2dsp.v` is parameterised for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DspRule {
    pub max_a: u32,
    pub max_b: u32,
    pub min_a: u32,
    pub min_b: u32,
    pub min_y: u32,
}

/// iCE40 UP5K SB_MAC16 (`synth_ice40 -dsp`): 16x16, at least 2x2 and an 11-bit product.
pub const MAC16: DspRule = DspRule {
    max_a: 16,
    max_b: 16,
    min_a: 2,
    min_b: 2,
    min_y: 11,
};

/// ECP5 MULT18X18D (`synth_ecp5`): 18x18, at least 2x2, no product minimum.
pub const MULT18: DspRule = DspRule {
    max_a: 18,
    max_b: 18,
    min_a: 2,
    min_b: 2,
    min_y: 0,
};

/// One slice of a split product: its operand widths and whether it became a DSP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slice {
    pub a: u32,
    pub b: u32,
    pub dsp: bool,
}

/// The slices `mul2dsp.v` cuts an `a` x `b` product of `y` result bits into. `top`: the
/// cell is the original `$mul` (only it is swapped so that `a >= b`; the slices are
/// `$__mul` cells, mapped again by the same rules).
fn split(rule: &DspRule, a: u32, b: u32, y: u32, top: bool, out: &mut Vec<Slice>) {
    if a < rule.min_a || b < rule.min_b || y < rule.min_y {
        out.push(Slice { a, b, dsp: false });
    } else if top && a < b {
        split(rule, b, a, y, false, out);
    } else if a > rule.max_a {
        split_wide(rule, a, b, y, false, out);
    } else if b > rule.max_b {
        split_wide(rule, b, a, y, true, out);
    } else {
        out.push(Slice { a, b, dsp: true });
    }
}

/// `mul2dsp.v`'s cut of an operand wider than the rule allows: `n` slices of the limit's
/// width and the rest, each times the other operand `other`, mapped again. `is_b`: the wide
/// operand is `b` (each slice keeps the operands in their order).
fn split_wide(rule: &DspRule, wide: u32, other: u32, y: u32, is_b: bool, out: &mut Vec<Slice>) {
    let p = if is_b { rule.max_b } else { rule.max_a };
    // mul2dsp.v: (A_WIDTH - MAXWIDTH + PARTIAL - 1) / PARTIAL.
    let n = (wide - p).div_ceil(p);
    let mut part = |w: u32, y: u32| {
        let (a, b) = if is_b { (other, w) } else { (w, other) };
        split(rule, a, b, y, false, out);
    };
    for _ in 0..n {
        part(p, y.min(other + p));
    }
    let last = wide - n * p;
    part(last, other + last);
}

/// The slices of a full-width `a` x `b` product (widths as Yosys sees them).
pub fn slices(rule: &DspRule, a: u32, b: u32) -> Vec<Slice> {
    slices_y(rule, a, b, a + b)
}

/// The slices of an `a` x `b` product kept to `y` result bits.
pub fn slices_y(rule: &DspRule, a: u32, b: u32, y: u32) -> Vec<Slice> {
    let mut v = Vec::new();
    split(rule, a, b, y, true, &mut v);
    v
}

/// DSP blocks of a full-width `a` x `b` product.
pub fn blocks(rule: &DspRule, a: u32, b: u32) -> u32 {
    slices(rule, a, b).iter().filter(|s| s.dsp).count() as u32
}

/// The operand widths of `a * b` in the RTL: in a product with a signed operand, an
/// unsigned one carries a zero sign bit.
pub fn rtl_operands(a: Operand, b: Operand) -> (u32, u32) {
    if a.signed || b.signed {
        (a.width + !a.signed as u32, b.width + !b.signed as u32)
    } else {
        (a.width, b.width)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What Yosys 0.23 made of one registered signed `a * b` (full width), measured with
    /// `synth_ice40 -dsp` (SB_MAC16) and `synth_ecp5` (MULT18X18D).
    const MEASURED: &[(u32, u32, u32, u32)] = &[
        // a, b, SB_MAC16, MULT18X18D
        (8, 8, 1, 1),
        (16, 16, 1, 1),
        (17, 17, 1, 1),
        (18, 18, 3, 1),
        (20, 16, 2, 2),
        (20, 20, 3, 4),
        (24, 24, 4, 4),
        (32, 32, 4, 4),
    ];

    #[test]
    fn the_rule_counts_what_yosys_mapped() {
        for &(a, b, mac, m18) in MEASURED {
            assert_eq!(blocks(&MAC16, a, b), mac, "{a}x{b} SB_MAC16");
            assert_eq!(blocks(&MULT18, a, b), m18, "{a}x{b} MULT18X18D");
        }
    }

    #[test]
    fn the_slices_cover_the_product() {
        // Brute force over widths: the slices' areas add up to the product's, none is
        // wider than the block, and a product that fits is one DSP.
        for rule in [MAC16, MULT18] {
            for a in 1..=40 {
                for b in 1..=40 {
                    let s = slices(&rule, a, b);
                    let area: u32 = s.iter().map(|s| s.a * s.b).sum();
                    assert_eq!(area, a * b, "{a}x{b}");
                    assert!(s.iter().all(|s| !s.dsp || (s.a.max(s.b) <= rule.max_a)));
                    let fits =
                        a.max(b) <= rule.max_a && a.min(b) >= rule.min_a && a + b >= rule.min_y;
                    assert_eq!(fits, s.len() == 1 && s[0].dsp, "{a}x{b}");
                    // Never more DSPs than the slices of a grid of full blocks and edges.
                    let grid = a.div_ceil(rule.max_a) * b.div_ceil(rule.max_b);
                    assert!(blocks(&rule, a, b) <= grid, "{a}x{b}");
                }
            }
        }
    }

    #[test]
    fn the_shared_horner_multiplier_is_split_as_yosys_splits_it() {
        // brdf_horner.v, MICRO = 1, default widths: `wreduce` leaves the muxed signed
        // operand at PW = 35 bits and the other at 18, the product at 35: Yosys 0.23 maps it
        // to 5 SB_MAC16 (and 2 with --w-x 10 --w-coef 10: 23 x 12 -> 23 bits).
        let n = |a, b, y| slices_y(&MAC16, a, b, y).iter().filter(|s| s.dsp).count();
        assert_eq!(n(35, 18, 35), 5);
        assert_eq!(n(23, 12, 23), 2);
    }

    #[test]
    fn products_taken_apart_take_yosys_blocks() {
        // The RTL's two slices (16 x (b - 1) unsigned, (a - 16) x b signed) are mapped by
        // the same rule to as many SB_MAC16 as mul2dsp's cut of the whole a x b product.
        for a in 1..=40 {
            for b in 3..=20 {
                if slices_apart(a, b) {
                    let apart = blocks(&MAC16, 16, b - 1) + blocks(&MAC16, a - 16, b);
                    assert_eq!(apart, blocks(&MAC16, a, b), "{a}x{b}");
                    assert!(slices(&MAC16, a, b).len() > 1, "{a}x{b}");
                }
            }
        }
        assert!(slices_apart(21, 16) && slices_apart(24, 11) && slices_apart(17, 11));
        assert!(!slices_apart(16, 16) && !slices_apart(21, 17) && !slices_apart(33, 8));
    }

    #[test]
    fn an_unsigned_operand_of_a_signed_product_has_a_sign_bit() {
        assert_eq!(
            rtl_operands(Operand::signed(16), Operand::unsigned(17)),
            (16, 18)
        );
        assert_eq!(
            rtl_operands(Operand::unsigned(8), Operand::unsigned(9)),
            (8, 9)
        );
    }
}
