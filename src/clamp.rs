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

/// The output code.
#[inline]
pub fn clamp(y: i64, kill: bool, w_out: u32) -> i64 {
    if kill {
        0
    } else {
        y.clamp(0, (1i64 << w_out) - 1)
    }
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
        assert_eq!(clamp(-5, false, 8), 0);
        assert_eq!(clamp(300, false, 8), 255);
        assert_eq!(clamp(100, false, 8), 100);
        assert_eq!(clamp(100, true, 8), 0);
    }
}
