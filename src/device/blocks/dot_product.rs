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
    cost::StageLogic::path(vec![
        cost::Seg::new(products, cut_bits),
        cost::Seg::new(sum.then(req), d_fmt.width()),
    ])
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
    cost::Block {
        // Written out as partial products, not a `$mul`: Yosys maps the squares to LUTs on
        // every part, DSPs or not (the UP5K's 6 SB_MAC16 of a distance-form unit are all
        // outside the dot product; costing two as DSPs took their trees off the path, which
        // put the stage at 25.3 MHz where it placed at 13.1).
        cost: ((diff.cost + abs.cost) * 3.0 + m.cost * (3.0 * 1.12 * share)).in_luts_only(),
        delay_ns: diff.delay_ns + abs.delay_ns + m.delay_ns,
    }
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
        assert_eq!(Part::Up5k.path_ns(&distance), distance.delay_ns);
    }
}
