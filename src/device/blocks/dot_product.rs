//! The dot-product unit: three multipliers and an adder tree, one requantisation.
//!
//! ```text
//!   a0 --*--+
//!   b0 -/   |
//!   a1 --*--+--(+)-- full sQ4.(2 f_in) --[requantize `dot`]--> d  sQ1.(w_d-2)
//!   b1 -/   |
//!   a2 --*--+
//!   b2 -/
//! ```
//!
//! The products and their sum are exact (`2 w_in + 1` bits); only the result is rounded.
//! Non-unit inputs can push `|d|` past the format's range of [-2, 2): it then saturates (or
//! wraps), and the event is counted.
//!
//! The distance form (`dot_form = distance`, blinn) computes `1 - |a - b|^2 / 2` instead:
//! three exact differences (`w_in + 1` bits), their squares and sum exact, `1` minus half
//! the sum at `2 f_in + 1` fraction bits (`2 w_in + 4` bits), then `dot`. For unit vectors it
//! is `a . b`; for the rounded ones its error against the exact cosine is `O(h |N - H|)`
//! (runs/certify/front.rs), and a square costs about half a product.

use crate::cost;
use crate::device::config::DotForm;
use crate::hw::fixed_point::{Format, Overflow, Requant, Rounding};
use crate::hw::lane::Lane;

/// The unit, compiled for its formats: `d = a . b`, `a`, `b` in `vin`, `d` in `d`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DotProduct {
    /// The point `dot`: from `2 f_in` fraction bits to `d`.
    rq: Requant,
    /// What the unit was compiled for (its cost reads them).
    vin: Format,
    d: Format,
    rounding: Rounding,
    overflow: Overflow,
    form: DotForm,
}

impl DotProduct {
    pub fn new(vin: Format, d: Format, rounding: Rounding, overflow: Overflow) -> DotProduct {
        DotProduct::with_form(vin, d, rounding, overflow, DotForm::Product)
    }

    /// The unit in the given form (the distance form's sum has one more fraction bit).
    pub fn with_form(
        vin: Format,
        d: Format,
        rounding: Rounding,
        overflow: Overflow,
        form: DotForm,
    ) -> DotProduct {
        let frac = 2 * vin.frac_bits + u32::from(form == DotForm::Distance);
        DotProduct {
            rq: Requant::new(frac, d, rounding, overflow),
            vin,
            d,
            rounding,
            overflow,
            form,
        }
    }

    pub fn form(&self) -> DotForm {
        self.form
    }

    /// The unit's area and delay, from the formats it was compiled for ([`logic`]).
    pub fn cost(&self) -> cost::StageLogic {
        logic(self.vin, self.d, self.rounding, self.overflow, self.form)
    }

    /// `a . b` (or `1 - |a - b|^2 / 2`), rounded once; overflow events are added to `ev`.
    #[inline(always)]
    pub fn eval<L: Lane>(&self, a: &[L; 3], b: &[L; 3], ev: &mut L) -> L {
        let full = match self.form {
            // frac 2 f_in, at most 2 w_in + 1 bits
            DotForm::Product => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
            // frac 2 f_in + 1: 2 - |a - b|^2 at frac 2 f_in, at most 2 w_in + 4 bits
            DotForm::Distance => {
                let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
                L::splat(1i64 << (2 * self.vin.frac_bits + 1)) - (x * x + y * y + z * z)
            }
        };
        self.rq.apply(full, ev)
    }
}

/// Width of the full-precision sum (the product form's), for the mantissa check and the
/// cost model.
pub const fn full_width(vin: Format) -> u32 {
    2 * vin.width() + 1
}

/// Width of the full-precision value of `form`.
pub const fn form_width(vin: Format, form: DotForm) -> u32 {
    match form {
        DotForm::Product => full_width(vin),
        DotForm::Distance => 2 * vin.width() + 4,
    }
}

/// The unit's area and delay (`rtl_model/brdf_dot_product.v`): three `vin x vin` products
/// summed in one compression tree (Yosys folds the two additions into the multipliers'
/// trees: 12 % more LUTs than three products alone, and about 5 ns), then `dot`.
///
/// Two segments (a pipeline cut, `CUT_DOT`, goes between them): the three products (or
/// squares), then their sum and the requantisation.
fn logic(
    vin: Format,
    d_fmt: Format,
    rounding: Rounding,
    overflow: Overflow,
    form: DotForm,
) -> cost::StageLogic {
    let products = match form {
        DotForm::Product => {
            let m = cost::mul(vin.into(), vin.into());
            cost::Block {
                // Three multipliers' DSP blocks (the 12 % are LUTs of the tree).
                cost: (m.cost * (3.0 * 1.12)).with_dsp_blocks_of(m.cost, 3.0),
                delay_ns: m.delay_ns,
            }
        }
        DotForm::Distance => distance_squares(vin),
    };
    // The adder tree's 5 ns, and the merge `then` takes off at the products' boundary.
    let sum = cost::Block {
        cost: cost::Cost::ZERO,
        delay_ns: 5.0 + cost::T_MERGE_NS,
    };
    let shift =
        (2 * vin.frac_bits + u32::from(form == DotForm::Distance)) as i32 - d_fmt.frac_bits as i32;
    let req = cost::requantize(
        form_width(vin, form),
        shift,
        d_fmt,
        rounding,
        overflow == Overflow::Saturate,
    );
    // The cut registers the three products (2 w_in - 1 bits each), or the three squares
    // of w_in-bit magnitudes (2 w_in each), as `rtl_model/brdf_dot_product.v` does.
    let cut_bits = match form {
        DotForm::Product => 3 * (2 * vin.width() - 1),
        DotForm::Distance => 3 * (2 * vin.width()),
    };
    let coarse = cost::StageLogic::path(vec![
        cost::Seg::new(products, cut_bits),
        cost::Seg::new(sum.then(req), d_fmt.width()),
    ]);
    match form {
        DotForm::Product => coarse,
        DotForm::Distance => coarse.with_fine(distance_fine(vin, d_fmt, rounding, overflow)),
    }
}

/// Rows of a square's partial products per group of `CUT_DOT` bit 2
/// (`rtl_model/brdf_dot_product.v`'s Q).
const ROWS_PER_GROUP: u32 = 3;

/// The distance form in the six segments of `rtl_model/brdf_dot_product.v`'s cuts, for
/// clocks its two coarse ones cannot meet (the UP5K's):
///
/// ```text
///   |a - b| --(bit 1)-- row groups --(bit 2)-- squares --(bit 0)-- sum's compressors
///     --(bit 4)-- sum's carry chain --(bit 3)-- requant
/// ```
///
/// Delays fitted on nextpnr-ice40 --up5k (each segment alone between registers, at w_in 17
/// and 21; docs/calibration.md "distance form's cuts"), in HX8K ns: the magnitudes a
/// subtractor and a negation, a LUT between; a group of 3 rows one compressor level and
/// its carry chain (as wide as the square: Yosys does not narrow it); the squares a tree
/// of the groups (its levels of 3:2 compressors) and a carry chain; the sum of three and
/// the constant two levels and the chain. With bit 3 the rounding's half is added in the
/// sum (the RTL folds it into the constant), so the last segment truncates.
///
/// Bit 4 (the newest) parts the sum's two compressor levels from its chain: not fitted
/// apart, so the two are the sum's fitted figure split so that they chain to it exactly
/// (the chain alone gets back the level `then` merges: its input LUTs are its own once
/// the compressors are registered). Placed whole (the teapot unit at 40 MHz's cuts,
/// UP5K) the sum was the unit's critical path, 24.2-25.7 ns of 25 (the chain carries
/// `cost::T_DOT_SUM_PLACED_UP5K_NS` for it); with bit 4 forced it placed at 41.5 and
/// 42.2 MHz (seeds 1, 3).
fn distance_fine(
    vin: Format,
    d_fmt: Format,
    rounding: Rounding,
    overflow: Overflow,
) -> Vec<cost::Seg> {
    let w = vin.width();
    let groups = w.div_ceil(ROWS_PER_GROUP);
    let lut = cost::T_LUT_NS;
    let (diff, abs) = (cost::sub(w + 1), cost::add(w));
    let mags = cost::Block {
        cost: ((diff.cost + abs.cost) * 3.0).in_luts_only(),
        delay_ns: diff.delay_ns + abs.delay_ns + lut,
    };
    let square_chain = cost::add(2 * w);
    // The partial products' LUTs (the coarse squares' trees).
    let trees = cost::Block {
        cost: square_trees(w).0.in_luts_only(),
        delay_ns: 2.0 * lut + square_chain.delay_ns,
    };
    // The groups' sums: a carry-chain adder more per square than one tree has.
    let squares = cost::placed_on_up5k(
        cost::Block {
            cost: (square_chain.cost * 3.0).in_luts_only(),
            delay_ns: csa_levels(groups) * lut + square_chain.delay_ns - 0.5,
        },
        cost::T_SQUARES_PLACED_UP5K_NS,
    );
    let fw = form_width(vin, DotForm::Distance);
    let compress = cost::Block {
        cost: cost::Cost::ZERO,
        delay_ns: 2.0 * lut,
    };
    let chain = cost::placed_on_up5k(
        cost::Block {
            cost: cost::Cost::ZERO,
            delay_ns: cost::add(fw).delay_ns - 0.5 + cost::T_MERGE_NS,
        },
        cost::T_DOT_SUM_PLACED_UP5K_NS,
    );
    let folded = match rounding {
        Rounding::HalfUp => Rounding::Trunc,
        r => r,
    };
    let shift = (2 * vin.frac_bits + 1) as i32 - d_fmt.frac_bits as i32;
    let req = cost::requantize(fw, shift, d_fmt, folded, overflow == Overflow::Saturate);
    vec![
        cost::Seg::with_rtl_bit(mags, 3 * w, 1),
        cost::Seg::with_rtl_bit(trees, 3 * group_bits(w), 2),
        cost::Seg::with_rtl_bit(squares, 3 * (2 * w), 0),
        cost::Seg::with_rtl_bit(compress, 2 * fw, 4),
        cost::Seg::with_rtl_bit(chain, fw, 3),
        cost::Seg::new(req, d_fmt.width()),
    ]
}

/// Levels of 3:2 compressors that bring `n` operands to two.
fn csa_levels(n: u32) -> f64 {
    let (mut n, mut levels) = (n, 0.0);
    while n > 2 {
        n -= n / 3;
        levels += 1.0;
    }
    levels
}

/// The register bits of one square's row groups: group g holds its rows' sum, bits
/// 2 Q g (its lowest row's first) up to w + 1 + Q (g + 1) (its rows' sum's bound), within
/// the square's 2 w (Yosys drops the constant bits of the RTL's 2 w-bit registers).
fn group_bits(w: u32) -> u32 {
    let q = ROWS_PER_GROUP;
    (0..w.div_ceil(q))
        .map(|g| (w + 1 + q * (g + 1)).min(2 * w) - 2 * q * g)
        .sum()
}

/// The distance form's first segment: three differences and their magnitudes (`w_in + 1`
/// bits, a carry chain each), and three squares of `w_in` unsigned bits in one compression
/// tree (`rtl_model/brdf_dot_product.v` writes out the `w (w + 1) / 2` partial products of
/// a square, about half a product's; the tree's LUTs as the product form's, per partial
/// product). The 1 minus half the sum folds into the tree.
fn distance_squares(vin: Format) -> cost::Block {
    let w = vin.width();
    let diff = cost::sub(w + 1);
    let abs = cost::add(w);
    let (trees, m_delay) = square_trees(w);
    cost::Block {
        // Written out as partial products, not a `$mul`: Yosys maps the squares to LUTs on
        // every part, DSPs or not (the UP5K's 6 SB_MAC16 of a distance-form unit are all
        // outside the dot product; costing two as DSPs took their trees off the path, which
        // put the stage at 25.3 MHz where it placed at 13.1).
        cost: ((diff.cost + abs.cost) * 3.0 + trees).in_luts_only(),
        delay_ns: diff.delay_ns + abs.delay_ns + m_delay,
    }
}

/// The three squares' partial-product trees of `w`-bit magnitudes: their area (a share of
/// three `w x w` products' trees) and one tree's delay.
fn square_trees(w: u32) -> (cost::Cost, f64) {
    let m = cost::mul(
        cost::Operand {
            width: w,
            signed: false,
        },
        cost::Operand {
            width: w,
            signed: false,
        },
    );
    let share = (w + 1) as f64 / (2 * w) as f64;
    (m.cost * (3.0 * 1.12 * share), m.delay_ns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_axis_vectors_give_exactly_one() {
        let vin = Format::signed(1, 14);
        let d = Format::signed(1, 20);
        let one = 1 << 14;
        let mut ev = 0;
        let v = DotProduct::new(vin, d, Rounding::HalfUp, Overflow::Saturate).eval(
            &[0, 0, one],
            &[0, 0, one],
            &mut ev,
        );
        assert_eq!(v, 1 << 20);
        assert_eq!(ev, 0);
    }

    #[test]
    fn overlong_vectors_saturate_and_count() {
        let vin = Format::signed(1, 6);
        let d = Format::signed(1, 6);
        let big = (1 << 7) - 1; // just under 2.0
        let mut ev = 0;
        let v = DotProduct::new(vin, d, Rounding::Trunc, Overflow::Saturate)
            .eval(&[big; 3], &[big; 3], &mut ev);
        assert_eq!((v, ev), (d.max_raw(), 1));
        let mut ev = 0;
        let v = DotProduct::new(vin, d, Rounding::Trunc, Overflow::Wrap)
            .eval(&[big; 3], &[big; 3], &mut ev);
        // 3 (2 - 2^-6)^2 = 11.64...: the low bits of sQ1.6 are those of 11.64 - 12 = -0.36
        assert_eq!(ev, 1);
        assert!(v < 0);
    }

    #[test]
    fn the_distance_forms_squares_take_no_dsp() {
        // On the UP5K the product form's products go to SB_MAC16 (and off the path); the
        // distance form's squares are partial products Yosys leaves in LUTs, so its cells
        // and its path are the HX8K's.
        use crate::cost::Part;
        let vin = Format::signed(1, 15);
        let d = Format::signed(1, 19);
        let unit = |form| {
            DotProduct::with_form(vin, d, Rounding::Trunc, Overflow::Saturate, form)
                .cost()
                .block()
        };
        let product = unit(DotForm::Product);
        assert!(Part::Up5k.cells(&product.cost).dsp > 0);
        assert!(Part::Up5k.path_ns(&product) < product.delay_ns);
        let distance = unit(DotForm::Distance);
        assert_eq!(Part::Up5k.cells(&distance.cost).dsp, 0);
        assert_eq!(Part::Ecp5.cells(&distance.cost).dsp, 0);
        assert_eq!(
            Part::Up5k.cells(&distance.cost).lut4,
            Part::Hx8k.cells(&distance.cost).lut4
        );
        // No DSP delay taken off: the fabric's, with the UP5K's whole-unit factor.
        assert_eq!(
            Part::Up5k.path_ns(&distance),
            cost::UP5K_UNIT_ROUTING * distance.delay_ns
        );
    }

    fn distance(w: u32) -> cost::StageLogic {
        DotProduct::with_form(
            Format::signed(1, w - 2),
            Format::signed(1, w + 2),
            Rounding::HalfUp,
            Overflow::Saturate,
            DotForm::Distance,
        )
        .cost()
    }

    fn cut_at(w: u32, mhz: f64, part: crate::cost::Part) -> crate::cost::cuts::Cut {
        let st = crate::cost::cuts::Stage {
            name: "dot",
            logic: distance(w),
            uncut: None,
        };
        crate::cost::cuts::choose(&[st], mhz, part)
            .unwrap()
            .remove(0)
    }

    #[test]
    fn the_fine_segments_are_used_only_where_the_coarse_fail() {
        use crate::cost::Part;
        // HX8K 40 MHz and UP5K 16 MHz met with the coarse cut (CUT_DOT bit 0), as before
        // (18 MHz on the UP5K before its whole-unit factor, `cost::UP5K_UNIT_ROUTING`).
        for (mhz, part) in [(40.0, Part::Hx8k), (16.0, Part::Up5k)] {
            let c = cut_at(17, mhz, part);
            assert_eq!((c.masks[0], c.depth, c.fine), (1, 2, false), "{mhz} {part}");
        }
        // UP5K 40 MHz at w_in 17: every fine cut (the sum's compressors apart from its
        // chain too: `cost::T_DOT_SUM_PLACED_UP5K_NS`), each sub-stage in the period.
        let c = cut_at(17, 40.0, Part::Up5k);
        assert_eq!((c.masks[0], c.depth, c.fine), (0b11111, 6, true));
        let subs = crate::cost::cuts::sub_paths(&distance(17), &c, Part::Up5k);
        let budget = crate::cost::cuts::budget_ns(40.0, Part::Up5k);
        assert!(subs.iter().all(|s| *s <= budget), "{subs:?} > {budget}");
        // The register bits: magnitudes, groups, squares, the compressors' two words, sum
        // (and d's side bits).
        let bits = crate::cost::cuts::added_register_bits(&distance(17), &c, 0);
        assert_eq!(bits, 3 * 17 + 3 * group_bits(17) + 3 * 34 + 2 * 38 + 38 + 5);
        // One bit wider and the squares' tree of 6 groups (w_in 18) is past the period.
        let st = crate::cost::cuts::Stage {
            name: "dot",
            logic: distance(18),
            uncut: None,
        };
        assert!(crate::cost::cuts::choose(&[st], 40.0, Part::Up5k).is_err());
    }

    /// CUT_DOT bit 4 parts the sum's compressors from its carry chain: chained, the two
    /// are the sum's one fitted segment (so every cut chosen before keeps its bits), and
    /// the chain alone is longer than the compressors.
    #[test]
    fn the_sums_compressors_and_chain_chain_to_the_sum() {
        for w in [10, 17, 21] {
            let fine = distance(w).fine.unwrap().remove(0);
            let bits: Vec<u32> = (0..5).map(|i| cost::Seg::mask_bit(&fine, i)).collect();
            assert_eq!(bits, [1, 2, 0, 4, 3]);
            let fw = form_width(Format::signed(1, w - 2), DotForm::Distance);
            let sum = 2.0 * cost::T_LUT_NS + cost::add(fw).delay_ns - 0.5;
            let (compress, chain) = (fine[3].block, fine[4].block);
            assert!((compress.then(chain).delay_ns - sum).abs() < 1e-9, "{w}");
            assert!(chain.delay_ns > compress.delay_ns);
        }
    }

    /// The fine segments' delays against their nextpnr-ice40 --up5k placements (each alone
    /// between registers, seed 1, HX8K ns = placed / 2.55 - T_REG; docs/calibration.md):
    /// within 0.5 ns (the requantiser within 1 ns, over).
    #[test]
    fn fine_segments_match_their_up5k_placements() {
        let placed: [(u32, [f64; 5]); 2] = [
            (17, [22.8, 22.9, 23.2, 23.3, 10.8]),
            (21, [25.7, 26.2, 30.4, 27.6, 11.6]),
        ];
        for (w, ns) in placed {
            let fine = distance(w).fine.unwrap().remove(0);
            assert_eq!(fine.len(), 6);
            // The sum was placed whole: its compressors and its chain (bit 4 between).
            let sum = fine[3].block.then(fine[4].block);
            let placed_segs = [
                fine[0].block,
                fine[1].block,
                fine[2].block,
                sum,
                fine[5].block,
            ];
            for (i, (seg, up5k)) in placed_segs.iter().zip(ns).enumerate() {
                let measured = up5k / 2.55 - cost::T_REG_NS;
                let est = seg.delay_ns;
                // The last is the shared requantiser's figure (not fitted here): up to 1 ns
                // over, never under.
                let ok = if i < 4 {
                    (est - measured).abs() <= 0.5
                } else {
                    est >= measured && est - measured <= 1.0
                };
                assert!(
                    ok,
                    "w_in {w} segment {i}: {est:.2} against {measured:.2} placed"
                );
            }
        }
    }

    #[test]
    fn group_bits_bound_each_groups_sum() {
        // Every group's sum of rows fits its bits, exhaustively for a 9-bit magnitude.
        let w = 9u32;
        let q = ROWS_PER_GROUP;
        for m in 0u64..1 << w {
            for g in 0..w.div_ceil(q) {
                let rows: u64 = (q * g..(q * (g + 1)).min(w))
                    .filter(|i| m >> i & 1 == 1)
                    .map(|i| (1u64 << (2 * i)) + ((m >> (i + 1)) << (2 * i + 2)))
                    .sum();
                let hi = (w + 1 + q * (g + 1)).min(2 * w);
                assert!(
                    rows < 1 << hi && rows.is_multiple_of(1 << (2 * q * g)),
                    "m {m} g {g}"
                );
            }
        }
    }
}
