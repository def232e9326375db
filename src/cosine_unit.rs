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
use crate::fixed_point::{Events, Format, Overflow, Rounding, requantize};

/// `t = 1 - clamp(d, 0, 1)`, with the back-facing and clamp flags.
#[inline]
pub fn cosine_arg(
    d: i64,
    d_fmt: Format,
    x_fmt: Format,
    rounding: Rounding,
    overflow: Overflow,
) -> (i64, bool, bool, Events) {
    let one = 1i64 << d_fmt.frac_bits;
    let back = d <= 0;
    let clamped = d > one;
    // Back-facing samples are killed at the output; feeding 0 instead of 1 - d keeps the
    // rounding from saturating on them (a saturation there would be counted, yet harmless).
    let u = if back { 0 } else { one - d.min(one) };
    let (t, ev) = requantize(u, d_fmt.frac_bits, x_fmt, rounding, overflow);
    (t, back, clamped, ev)
}

/// The unit's area and delay (`rtl_model/brdf_cosine_unit.v`): the back-facing and `d > 1`
/// tests, `1 - d` with its mux, and the requantisation point `x`.
pub fn cost(d_fmt: Format, x_fmt: Format, rounding: Rounding, overflow: Overflow) -> cost::Block {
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
        assert_eq!(
            cosine_arg(1 << 20, d, x, Rounding::HalfUp, Overflow::Saturate).0,
            0
        );
        let (t, back, clamped, _) =
            cosine_arg((1 << 20) + 5, d, x, Rounding::HalfUp, Overflow::Saturate);
        assert_eq!((t, back, clamped), (0, false, true));
        let (_, back, _, _) = cosine_arg(-3, d, x, Rounding::HalfUp, Overflow::Saturate);
        assert!(back);
        // t = 0.25 exactly
        assert_eq!(
            cosine_arg(3 << 18, d, x, Rounding::Trunc, Overflow::Saturate).0,
            1 << 14
        );
    }
}
