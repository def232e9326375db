//! The output clamp: forces 0 for back-facing samples and arguments beyond the cut, and
//! clamps the rounded quadratic to the code range `[0, 2^w_out - 1]`.
//!
//! ```text
//!   y sQ(iy).w_out --clamp[0, 2^w_out - 1]--+
//!   back | beyond ---------------------------[mux 0]--> out uQ0.w_out
//! ```
//!
//! The clamp is part of the design, not an overflow: a parabola past its zero crossing is
//! negative by construction, so it is not counted as a saturation.

use crate::hw::lane::Lane;

/// The output code: `y` clamped to `[0, 2^w_out - 1]`, or 0 where `kill`.
#[inline(always)]
pub fn clamp<L: Lane>(y: L, kill: L::Mask, w_out: u32) -> L {
    let code = y.vmax(L::splat(0)).vmin(L::splat((1i64 << w_out) - 1));
    L::select(kill, L::splat(0), code)
}

/// The clamp's area and delay (`rtl_model/brdf_clamp.v`): the sign and the bits above the
/// code range reduced, and a mux per output bit.
pub fn cost(w_y: u32, w_out: u32) -> crate::cost::Block {
    let high = w_y.saturating_sub(w_out) as f64;
    crate::cost::logic(w_out as f64 + (high / 3.0).ceil(), 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_is_zero_large_is_full_scale_and_kill_wins() {
        assert_eq!(clamp(-5i64, false, 8), 0);
        assert_eq!(clamp(300i64, false, 8), 255);
        assert_eq!(clamp(100i64, false, 8), 100);
        assert_eq!(clamp(100i64, true, 8), 0);
    }
}
