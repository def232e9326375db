//! Runtime fixed-point formats and the one operation that drops precision: `requantize`.
//!
//! A value is an integer `raw` and a number of fraction bits `f`: it stands for
//! `raw * 2^-f`. Products and sums are formed at full width by the caller (plain integer
//! arithmetic, the fraction bits adding under multiplication); precision and range are lost
//! only at a named requantisation point, which applies a [`Rounding`] and an [`Overflow`] mode
//! and reports what happened as an [`Event`] so that no saturation or wrap goes uncounted.
//!
//! Nothing here knows about BRDFs. Raw values are `i64`; the configuration keeps every
//! intermediate within 53 bits (so that the float golden model is exact), which leaves
//! ample headroom for the shifts below.
//!
//! The folder: this file holds the formats, the modes, the events and the scalar
//! [`requantize`] (the definition the tests hold against the `fixed` crate);
//! `requant.rs` holds [`Requant`], the same point compiled once for its formats and run on
//! lanes, which every model calls; `quantize.rs` the quantisation of reals into a format
//! ([`quantize_f64`], [`SatQuantizer`]), for constants, ROM words and the input ports.

mod quantize;
mod requant;
pub use quantize::{SatQuantizer, quantize_f64};
pub use requant::Requant;

use serde::{Deserialize, Serialize};
use std::fmt;

/// A fixed-point format `sQi.f` or `uQi.f`: width = sign + `int_bits` + `frac_bits`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Format {
    pub signed: bool,
    pub int_bits: u32,
    pub frac_bits: u32,
}

impl Format {
    /// `sQi.f`.
    pub const fn signed(int_bits: u32, frac_bits: u32) -> Self {
        Format {
            signed: true,
            int_bits,
            frac_bits,
        }
    }

    /// `uQi.f`.
    pub const fn unsigned(int_bits: u32, frac_bits: u32) -> Self {
        Format {
            signed: false,
            int_bits,
            frac_bits,
        }
    }

    /// Total width in bits.
    pub const fn width(&self) -> u32 {
        self.signed as u32 + self.int_bits + self.frac_bits
    }

    /// Smallest raw value: `-2^(i+f)` signed, 0 unsigned.
    pub const fn min_raw(&self) -> i64 {
        if self.signed {
            -(1i64 << (self.int_bits + self.frac_bits))
        } else {
            0
        }
    }

    /// Largest raw value: `2^(i+f) - 1`.
    pub const fn max_raw(&self) -> i64 {
        (1i64 << (self.int_bits + self.frac_bits)) - 1
    }

    /// The real value of a raw code.
    pub fn to_f64(&self, raw: i64) -> f64 {
        raw as f64 * (-(self.frac_bits as f64)).exp2()
    }

    /// The value of one LSB.
    pub fn lsb(&self) -> f64 {
        (-(self.frac_bits as f64)).exp2()
    }

    /// Whether `raw` lies in the format's range.
    pub const fn contains(&self, raw: i64) -> bool {
        raw >= self.min_raw() && raw <= self.max_raw()
    }

    /// Reinterprets a raw value as the format's bit pattern (two's complement, `width` bits),
    /// the form in which it travels on a wire or sits in a vector file.
    pub const fn to_bits(&self, raw: i64) -> u64 {
        let w = self.width();
        if w >= 64 {
            raw as u64
        } else {
            (raw as u64) & ((1u64 << w) - 1)
        }
    }

    /// The inverse of [`Format::to_bits`]: takes the low `width` bits of `bits` and
    /// sign-extends them (signed formats) or zero-extends them (unsigned).
    pub const fn from_bits(&self, bits: u64) -> i64 {
        let w = self.width();
        if w >= 64 {
            return bits as i64;
        }
        let shift = 64 - w;
        if self.signed {
            ((bits << shift) as i64) >> shift
        } else {
            ((bits << shift) >> shift) as i64
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = if self.signed { 's' } else { 'u' };
        write!(f, "{s}Q{}.{}", self.int_bits, self.frac_bits)
    }
}

/// How dropped fraction bits are rounded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Rounding {
    /// Toward minus infinity: the dropped bits are discarded (an arithmetic shift).
    Trunc,
    /// To nearest, ties toward plus infinity: add half an LSB, then truncate.
    #[default]
    HalfUp,
    /// To nearest, ties to the even neighbour (unbiased).
    HalfEven,
}

impl Rounding {
    pub const ALL: [Rounding; 3] = [Rounding::Trunc, Rounding::HalfUp, Rounding::HalfEven];

    pub const fn name(&self) -> &'static str {
        match self {
            Rounding::Trunc => "trunc",
            Rounding::HalfUp => "half-up",
            Rounding::HalfEven => "half-even",
        }
    }

    /// Whether this is the default mode (serde leaves such a field out).
    pub fn is_half_up(&self) -> bool {
        *self == Rounding::HalfUp
    }

    /// The code the RTL uses for this mode (`params.vh`).
    pub const fn code(&self) -> u32 {
        match self {
            Rounding::Trunc => 0,
            Rounding::HalfUp => 1,
            Rounding::HalfEven => 2,
        }
    }
}

impl fmt::Display for Rounding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Rounding {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Rounding::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| {
                format!("unknown rounding mode `{s}` (expected trunc, half-up or half-even)")
            })
    }
}

/// What happens to a value outside the target range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Overflow {
    /// Clamp to the nearest representable value.
    #[default]
    Saturate,
    /// Keep the low `width` bits (two's complement wrap-around).
    Wrap,
}

impl Overflow {
    pub const fn name(&self) -> &'static str {
        match self {
            Overflow::Saturate => "saturate",
            Overflow::Wrap => "wrap",
        }
    }
}

impl fmt::Display for Overflow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Overflow {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "saturate" => Ok(Overflow::Saturate),
            "wrap" => Ok(Overflow::Wrap),
            _ => Err(format!(
                "unknown overflow mode `{s}` (expected saturate or wrap)"
            )),
        }
    }
}

/// The overflow events of one requantisation (or, summed, of one sample).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Events {
    pub saturations: u32,
    pub wraps: u32,
}

impl Events {
    pub const NONE: Events = Events {
        saturations: 0,
        wraps: 0,
    };

    pub fn add(&mut self, other: Events) {
        self.saturations += other.saturations;
        self.wraps += other.wraps;
    }

    pub const fn any(&self) -> bool {
        self.saturations + self.wraps > 0
    }

    /// `count` events of the kind an overflow mode makes (a design has one mode).
    pub const fn of(count: u32, wrap: bool) -> Events {
        if wrap {
            Events {
                saturations: 0,
                wraps: count,
            }
        } else {
            Events {
                saturations: count,
                wraps: 0,
            }
        }
    }
}

/// Shifts `raw` (with `from_frac` fraction bits) right by `shift` bits with `rounding`.
/// The result is exact integer arithmetic, `floor`, or round-to-nearest.
#[inline]
pub fn shift_right_round(raw: i64, shift: u32, rounding: Rounding) -> i64 {
    if shift == 0 {
        return raw;
    }
    let half = 1i64 << (shift - 1);
    match rounding {
        Rounding::Trunc => raw >> shift,
        Rounding::HalfUp => (raw + half) >> shift,
        Rounding::HalfEven => {
            let q = raw >> shift;
            let rem = raw - (q << shift);
            if rem > half || (rem == half && (q & 1) == 1) {
                q + 1
            } else {
                q
            }
        }
    }
}

/// Brings `raw` (a value with `from_frac` fraction bits) into `to`: rounds the dropped
/// fraction bits, then handles a value outside the range by `overflow`, reporting the event.
///
/// Gaining fraction bits is an exact left shift. This is the only place in the datapath
/// where precision or range is lost.
#[inline]
pub fn requantize(
    raw: i64,
    from_frac: u32,
    to: Format,
    rounding: Rounding,
    overflow: Overflow,
) -> (i64, Events) {
    let v = if from_frac >= to.frac_bits {
        shift_right_round(raw, from_frac - to.frac_bits, rounding)
    } else {
        raw << (to.frac_bits - from_frac)
    };
    fit(v, to, overflow)
}

/// Handles a value already at the target's fraction bits that may lie outside its range.
#[inline]
pub fn fit(v: i64, to: Format, overflow: Overflow) -> (i64, Events) {
    if to.contains(v) {
        return (v, Events::NONE);
    }
    match overflow {
        Overflow::Saturate => {
            let s = if v < to.min_raw() {
                to.min_raw()
            } else {
                to.max_raw()
            };
            (
                s,
                Events {
                    saturations: 1,
                    wraps: 0,
                },
            )
        }
        Overflow::Wrap => (
            to.from_bits(to.to_bits(v)),
            Events {
                saturations: 0,
                wraps: 1,
            },
        ),
    }
}

/// Bits (with a sign bit) of a signed integer of magnitude up to `v`.
pub fn bits_of(v: f64) -> u32 {
    int_bits_for(v) + 1
}

/// Integer bits (beside a sign bit) to hold magnitudes up to `v`.
pub fn int_bits_for(v: f64) -> u32 {
    let mut i = 0;
    while (i as f64).exp2() <= v {
        i += 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `SatQuantizer` is `quantize_f64(.., HalfEven)` saturated by the sign, on ties,
    /// the ends of several formats, huge, infinite and NaN values and random ones.
    #[test]
    fn sat_quantizer_is_quantize_f64_saturated() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for f in [
            Format::signed(1, 18),
            Format::signed(0, 7),
            Format::unsigned(1, 16),
            Format::signed(2, 30),
            Format::signed(8, 54),
        ] {
            let want = |v: f64| {
                quantize_f64(v, f, Rounding::HalfEven).unwrap_or(if v > 0.0 {
                    f.max_raw()
                } else {
                    f.min_raw()
                })
            };
            let lsb = (-(f.frac_bits as f64)).exp2();
            let mut vals = vec![
                0.0,
                -0.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e300,
                -1e300,
                f64::MIN_POSITIVE,
                f.to_f64(f.max_raw()),
                f.to_f64(f.min_raw()),
                f.to_f64(f.max_raw()) + 0.5 * lsb,
                f.to_f64(f.min_raw()) - 0.5 * lsb,
            ];
            for k in -6..6 {
                vals.push((k as f64 + 0.5) * lsb);
                vals.push(k as f64 * lsb * 1e6 + 0.5 * lsb);
            }
            for _ in 0..100_000 {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let v = f64::from_bits(x);
                vals.push(v);
                vals.push((x as i64 as f64) * 2f64.powi(-62) * 4.5);
            }
            for v in vals {
                assert_eq!(SatQuantizer::new(f).apply(v), want(v), "{v:e} into {f}");
            }
        }
    }
    use fixed::types::extra::{U4, U8, U12};
    use fixed::{FixedI16, FixedI32, FixedI64, FixedU16};
    use proptest::prelude::*;

    // The `fixed` crate is an independent oracle: its fixed-to-fixed conversion discards
    // extra fraction bits (toward minus infinity), its float-to-fixed conversion rounds to
    // nearest with ties to even, and its `saturating_`/`wrapping_` forms give the two
    // overflow modes. Each test fixes the compile-time source and target formats.

    proptest! {
        #[test]
        fn trunc_saturate_matches_fixed_i32_u12_to_i16_u4(bits in any::<i32>()) {
            let src = FixedI32::<U12>::from_bits(bits);
            let want = FixedI16::<U4>::saturating_from_num(src).to_bits() as i64;
            let (got, ev) = requantize(bits as i64, 12, Format::signed(11, 4), Rounding::Trunc, Overflow::Saturate);
            prop_assert_eq!(got, want);
            prop_assert_eq!(ev.saturations == 1, FixedI16::<U4>::checked_from_num(src).is_none());
        }

        #[test]
        fn trunc_wrap_matches_fixed_i32_u12_to_i16_u4(bits in any::<i32>()) {
            let src = FixedI32::<U12>::from_bits(bits);
            let want = FixedI16::<U4>::wrapping_from_num(src).to_bits() as i64;
            let (got, ev) = requantize(bits as i64, 12, Format::signed(11, 4), Rounding::Trunc, Overflow::Wrap);
            prop_assert_eq!(got, want);
            prop_assert_eq!(ev.wraps == 1, FixedI16::<U4>::checked_from_num(src).is_none());
        }

        #[test]
        fn half_even_matches_fixed_float_conversion(bits in any::<i32>()) {
            // f64 holds an i32 with 12 fraction bits exactly; fixed rounds ties to even.
            let v = FixedI32::<U12>::from_bits(bits).to_num::<f64>();
            let want = FixedI32::<U4>::saturating_from_num(v).to_bits() as i64;
            let (got, _) = requantize(bits as i64, 12, Format::signed(27, 4), Rounding::HalfEven, Overflow::Saturate);
            prop_assert_eq!(got, want);
        }

        #[test]
        fn half_up_matches_fixed_add_half_then_floor(bits in -(1i64 << 40)..(1i64 << 40)) {
            // Half-up = add half an LSB of the target in the wide type, then discard.
            let src = FixedI64::<U12>::from_bits(bits);
            let half = FixedI64::<U12>::from_bits(1 << 7);
            let want = FixedI64::<U4>::wrapping_from_num(src + half).to_bits();
            let (got, _) = requantize(bits, 12, Format::signed(58, 4), Rounding::HalfUp, Overflow::Saturate);
            prop_assert_eq!(got, want);
        }

        #[test]
        fn unsigned_saturates_negatives_to_zero(bits in any::<i16>()) {
            let src = FixedI16::<U8>::from_bits(bits);
            let want = FixedU16::<U8>::saturating_from_num(src).to_bits() as i64;
            let (got, ev) = requantize(bits as i64, 8, Format::unsigned(8, 8), Rounding::Trunc, Overflow::Saturate);
            prop_assert_eq!(got, want);
            prop_assert_eq!(ev.saturations == 1, bits < 0);
        }

        #[test]
        fn bits_round_trip(raw in -(1i64 << 20)..(1i64 << 20), frac in 0u32..10, signed in any::<bool>()) {
            let f = Format { signed, int_bits: 20 - frac.min(20), frac_bits: frac };
            let (v, _) = fit(raw, f, Overflow::Saturate);
            prop_assert_eq!(f.from_bits(f.to_bits(v)), v);
        }

        #[test]
        fn any_bit_pattern_reads_as_a_value_of_the_format(bits in any::<u64>(), w in 1u32..40, signed in any::<bool>()) {
            let f = Format { signed, int_bits: w - signed as u32, frac_bits: 0 };
            prop_assert!(f.contains(f.from_bits(bits)));
        }
    }

    proptest! {
        #[test]
        fn quantize_rounds_half_even_as_the_library_does(v in -1e16f64..1e16, frac in 0u32..40) {
            // The 1.5 * 2^52 route of `quantize_f64` against `round_ties_even`, on either
            // side of 2^51 and at ties.
            let f = Format::signed(62 - frac.min(61), frac);
            for x in [v, v.trunc() + 0.5, -(v.trunc() + 0.5), v / 1e6] {
                let want = (x * (frac as f64).exp2()).round_ties_even();
                let want = (want.abs() <= 2f64.powi(62)).then_some(want as i64).filter(|&r| f.contains(r));
                prop_assert_eq!(quantize_f64(x, f, Rounding::HalfEven), want, "{} at {}", x, frac);
            }
        }
    }

    #[test]
    fn ties_follow_each_mode() {
        // 2.5, 3.5, -2.5 with one fraction bit dropped.
        let f = Format::signed(8, 0);
        let r = |raw, m| requantize(raw, 1, f, m, Overflow::Saturate).0;
        assert_eq!(
            [
                r(5, Rounding::Trunc),
                r(7, Rounding::Trunc),
                r(-5, Rounding::Trunc)
            ],
            [2, 3, -3]
        );
        assert_eq!(
            [
                r(5, Rounding::HalfUp),
                r(7, Rounding::HalfUp),
                r(-5, Rounding::HalfUp)
            ],
            [3, 4, -2]
        );
        assert_eq!(
            [
                r(5, Rounding::HalfEven),
                r(7, Rounding::HalfEven),
                r(-5, Rounding::HalfEven)
            ],
            [2, 4, -2]
        );
    }

    #[test]
    fn formats_print_as_q_notation() {
        assert_eq!(Format::signed(1, 14).to_string(), "sQ1.14");
        assert_eq!(Format::unsigned(0, 8).to_string(), "uQ0.8");
        assert_eq!(Format::signed(1, 14).width(), 16);
    }

    #[test]
    fn quantize_rejects_out_of_range_and_nan() {
        let f = Format::unsigned(0, 8);
        assert_eq!(quantize_f64(0.5, f, Rounding::HalfEven), Some(128));
        assert_eq!(quantize_f64(1.0, f, Rounding::HalfEven), None);
        assert_eq!(quantize_f64(f64::NAN, f, Rounding::HalfEven), None);
        assert_eq!(quantize_f64(-0.001, f, Rounding::Trunc), None);
    }
}
