//! Reals into fixed-point codes, outside the datapath: [`quantize_f64`] (ROM words and
//! constants, `None` where the value does not fit) and [`SatQuantizer`] (the input ports'
//! codes, saturated, with the format's constants computed once). The tests in `mod.rs` hold
//! the second against the first and the first against the library's `round_ties_even`.

use super::{Format, Rounding};

/// Quantises a real value into `to` (used to build ROM words and constants, never inside the
/// datapath). Returns `None` when the value is not finite or does not fit.
pub fn quantize_f64(v: f64, to: Format, rounding: Rounding) -> Option<i64> {
    if !v.is_finite() {
        return None;
    }
    // 2^frac_bits from its bits (what `exp2` returns for an integer, without the call: the
    // export quantises every component of every sample through here).
    let scale = if to.frac_bits <= 1000 {
        f64::from_bits((1023 + to.frac_bits as u64) << 52)
    } else {
        (to.frac_bits as f64).exp2()
    };
    let scaled = v * scale;
    // Below 2^51, adding and taking away 1.5 * 2^52 rounds to the nearest integer, ties to
    // even (the FPU's default rounding), as `round_ties_even` does, which is a library call
    // on the baseline x86_64 target.
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    let r = match rounding {
        Rounding::Trunc => scaled.floor(),
        Rounding::HalfUp => (scaled + 0.5).floor(),
        Rounding::HalfEven if scaled.abs() < 2_251_799_813_685_248.0 => (scaled + MAGIC) - MAGIC,
        Rounding::HalfEven => scaled.round_ties_even(),
    };
    if r.abs() > 4_611_686_018_427_387_904.0 {
        // 2^62 (`powi` is a library call, even on a constant).
        return None;
    }
    let raw = r as i64;
    to.contains(raw).then_some(raw)
}

/// `quantize_f64(v, to, HalfEven)`, saturated where that is `None`: a value past the
/// format (or infinite) to the end its sign points to, NaN to the lowest code. What the
/// input ports receive (`Design::quantize_input`: the export's every component), with the
/// format's constants computed once and one clamp of the saturating cast in place of the
/// checks of `quantize_f64` (472 -> 211 instructions a sample, callgrind); the same codes,
/// tested against it in `mod.rs`.
#[derive(Clone, Copy, Debug)]
pub struct SatQuantizer {
    scale: f64,
    lo: i64,
    hi: i64,
}

impl SatQuantizer {
    pub fn new(to: Format) -> SatQuantizer {
        SatQuantizer {
            scale: if to.frac_bits <= 1000 {
                f64::from_bits((1023 + to.frac_bits as u64) << 52)
            } else {
                (to.frac_bits as f64).exp2()
            },
            lo: to.min_raw(),
            hi: to.max_raw(),
        }
    }

    #[inline(always)]
    pub fn apply(&self, v: f64) -> i64 {
        if v.is_nan() {
            return self.lo;
        }
        let scaled = v * self.scale;
        const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52, as in `quantize_f64`
        let r = if scaled.abs() < 2_251_799_813_685_248.0 {
            (scaled + MAGIC) - MAGIC
        } else {
            scaled.round_ties_even()
        };
        // `as` saturates (infinities to the i64 ends), so one clamp gives every end.
        (r as i64).clamp(self.lo, self.hi)
    }

    /// The three components of a vector (written out: through `map` or a closure the
    /// calls were not inlined).
    #[inline(always)]
    pub fn apply3(&self, a: &[f64; 3]) -> [i64; 3] {
        [self.apply(a[0]), self.apply(a[1]), self.apply(a[2])]
    }
}
