//! [`Requant`]: a requantisation point compiled once for its formats, rounding and
//! overflow mode, branch-free in the rounding, generic over the lane type, so that the
//! reference, scalar and vector models all run the same code. Apart from `mod.rs` (the
//! scalar definition, [`requantize`](super::requantize)) because that one is the
//! specification this one is tested against.

use super::{Events, Format, Overflow, Rounding};
use crate::hw::lane::Lane;

/// A requantisation point compiled once for its formats, rounding and overflow: the form in
/// which every model runs [`requantize`](super::requantize), on one sample or on many
/// lanes ([`Lane`]).
///
/// `((raw << l) + bias + ((raw >> s) & odd)) >> s`, then the range fit: truncation is
/// `bias = 0`, half-up `bias = 2^(s-1)`, half-even `bias = 2^(s-1) - 1` plus the kept LSB
/// (`odd = 1`), which rounds up exactly when the dropped part exceeds a half, or equals it
/// with an odd quotient. No branch on the rounding mode; the overflow mode is one uniform
/// branch. The test below holds it against [`requantize`](super::requantize), which
/// `mod.rs`'s tests hold against `fixed`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Requant {
    l: u32,
    s: u32,
    bias: i64,
    odd: i64,
    min: i64,
    max: i64,
    /// `64 - width`: the wrap keeps the low `width` bits by shifting them up and back.
    ws: u32,
    signed: bool,
    wrap: bool,
}

impl Requant {
    /// The point that brings a value with `from_frac` fraction bits into `to`. `to` is at
    /// least one bit wide (every signal of the datapath is): the wrap's shift by
    /// `64 - width` must stay below 64.
    pub fn new(from_frac: u32, to: Format, rounding: Rounding, overflow: Overflow) -> Requant {
        assert!(
            to.width() >= 1,
            "a requantisation point into a zero-width format"
        );
        let (l, s) = if from_frac >= to.frac_bits {
            (0, from_frac - to.frac_bits)
        } else {
            (to.frac_bits - from_frac, 0)
        };
        let (bias, odd) = match (s, rounding) {
            (0, _) | (_, Rounding::Trunc) => (0, 0),
            (_, Rounding::HalfUp) => (1i64 << (s - 1), 0),
            (_, Rounding::HalfEven) => ((1i64 << (s - 1)) - 1, 1),
        };
        Requant {
            l,
            s,
            bias,
            odd,
            min: to.min_raw(),
            max: to.max_raw(),
            ws: 64 - to.width().min(64),
            signed: to.signed,
            wrap: overflow == Overflow::Wrap,
        }
    }

    /// Rounds, then fits the range by the overflow mode; adds 1 to `events` in each lane
    /// where the value did not fit (a saturation or a wrap, by the mode).
    #[inline(always)]
    pub fn apply<L: Lane>(&self, raw: L, events: &mut L) -> L {
        // The branches test constants of the design (the same in every call of a batch, so
        // predicted): a point that drops bits has `l = 0`, one that rounds by truncation no
        // bias. The half-even correction needs bit `s` of `raw` alone, which a logical shift
        // gives as well as an arithmetic one (cheaper on 64-bit lanes without AVX-512).
        // The bias and the shift are one `add_shr` (fewer instructions on AVX2's lanes),
        // unconditional: a point that shifts nothing has no bias, and every lane's
        // `add_shr(0, 0)` is the identity (on one i64 a shift by 0 is; a branch there cost
        // the scalar models a test and a conditional move per point).
        let mut v = if self.l != 0 { raw << self.l } else { raw };
        if self.odd != 0 {
            v = v + (raw.shr_logical(self.s) & L::splat(self.odd));
        }
        debug_assert!(self.s != 0 || self.bias == 0);
        let v = v.add_shr(self.bias, self.s);
        let w = if !self.wrap {
            v.vmax(L::splat(self.min)).vmin(L::splat(self.max))
        } else if self.signed {
            (v << self.ws) >> self.ws
        } else {
            (v << self.ws).shr_logical(self.ws)
        };
        *events = *events + L::ones(w.ne(v));
        w
    }

    /// [`Requant::apply`] on one value, with its event.
    #[inline]
    pub fn one(&self, raw: i64) -> (i64, Events) {
        let mut ev = 0;
        let v = self.apply(raw, &mut ev);
        (v, Events::of(ev as u32, self.wrap))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::fixed_point::requantize;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn compiled_requant_matches_requantize(
            raw in -(1i64 << 32)..(1i64 << 32),
            from_frac in 0u32..30,
            int_bits in 0u32..20,
            frac_bits in 0u32..30,
            signed in any::<bool>(),
            r in 0usize..3,
            wrap in any::<bool>(),
        ) {
            let to = Format { signed, int_bits, frac_bits };
            prop_assume!(to.width() >= 1);
            let o = if wrap { Overflow::Wrap } else { Overflow::Saturate };
            let want = requantize(raw, from_frac, to, Rounding::ALL[r], o);
            prop_assert_eq!(Requant::new(from_frac, to, Rounding::ALL[r], o).one(raw), want);
        }
    }
}
