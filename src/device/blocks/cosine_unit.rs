//! The cosine argument unit: `t = 1 - d`, the quadratic's argument in cosine mode. No
//! arccos and no square root: one subtractor and a rounding.
//!
//! ```text
//!   d (sQ1.fd) --clamp[.,1]--> 1 - d (0 if d <= 0)  uQ0.fd --[requantize `x`]--> t  uQ0.w_x
//! ```
//!
//! As in the angle unit, `d > 1` is clamped to 1 (and flagged) and `d <= 0` is flagged as
//! back-facing.

use crate::cost;
use crate::hw::fixed_point::{Format, Overflow, Requant, Rounding};
use crate::hw::lane::Lane;

/// The unit, compiled for its formats: `d` in, `t` in `x` out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CosineUnit {
    /// 1.0 in `d`'s format.
    one: i64,
    /// The point `x`: from `fd` fraction bits to `x`.
    rq: Requant,
    /// What the unit was compiled for (its cost reads them).
    d: Format,
    x: Format,
    rounding: Rounding,
    overflow: Overflow,
}

/// What the unit hands on: the argument and the two flags.
#[derive(Clone, Copy, Debug)]
pub struct CosineOut<L: Lane> {
    pub t: L,
    /// `d <= 0`.
    pub back: L::Mask,
    /// `d > 1` was clamped.
    pub clamped: L::Mask,
}

impl CosineUnit {
    pub fn new(d: Format, x: Format, rounding: Rounding, overflow: Overflow) -> CosineUnit {
        CosineUnit {
            one: 1i64 << d.frac_bits,
            rq: Requant::new(d.frac_bits, x, rounding, overflow),
            d,
            x,
            rounding,
            overflow,
        }
    }

    /// The unit's area and delay, from the formats it was compiled for ([`logic`]).
    pub fn cost(&self) -> cost::Block {
        logic(self.d, self.x, self.rounding, self.overflow)
    }

    /// `t = 1 - clamp(d, 0, 1)`, with the back-facing and clamp flags.
    #[inline(always)]
    pub fn eval<L: Lane>(&self, d: L, ev: &mut L) -> CosineOut<L> {
        let one = L::splat(self.one);
        let back = d.le(L::splat(0));
        let clamped = d.gt(one);
        // Back-facing samples are killed at the output; feeding 0 instead of 1 - d keeps the
        // rounding from saturating on them (a saturation there would be counted, yet harmless).
        let u = L::select(back, L::splat(0), one - d.vmin(one));
        CosineOut {
            t: self.rq.apply(u, ev),
            back,
            clamped,
        }
    }
}

/// The unit's area and delay (`rtl_model/brdf_cosine_unit.v`): the back-facing and `d > 1`
/// tests, `1 - d` with its mux, and the requantisation point `x`.
fn logic(d_fmt: Format, x_fmt: Format, rounding: Rounding, overflow: Overflow) -> cost::Block {
    let uw = d_fmt.frac_bits + 2;
    let tests = cost::cmp_const(d_fmt.width())
        .beside(cost::logic((d_fmt.width() as f64 / 3.0).ceil(), 1.0));
    let u = cost::sub(uw).beside(tests).then(cost::mux(uw, 2));
    u.then(cost::requantize(
        uw,
        d_fmt.frac_bits as i32 - x_fmt.frac_bits as i32,
        x_fmt,
        rounding,
        overflow == Overflow::Saturate,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_gives_zero_and_above_one_is_clamped() {
        let d = Format::signed(1, 20);
        let x = Format::unsigned(0, 16);
        let unit = |r| CosineUnit::new(d, x, r, Overflow::Saturate);
        let run = |r, v: i64| {
            let o = unit(r).eval(v, &mut 0);
            (o.t, o.back, o.clamped)
        };
        assert_eq!(run(Rounding::HalfUp, 1 << 20).0, 0);
        assert_eq!(run(Rounding::HalfUp, (1 << 20) + 5), (0, false, true));
        assert!(run(Rounding::HalfUp, -3).1);
        // t = 0.25 exactly
        assert_eq!(run(Rounding::Trunc, 3 << 18).0, 1 << 14);
    }
}
