//! The AVX-512 lane type (`V`, eight `i64` in one zmm register; its mask a k-register
//! byte). The contract and the reason are on the `pub mod avx512` declaration in `lane.rs`;
//! apart from it because the intrinsics are a file of their own.

use super::{Batch, LANES, Lane, Mask};
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Mul, Shl, Shr, Sub};

/// Eight `i64` lanes.
#[derive(Clone, Copy, Debug)]
pub struct V<const NARROW: bool = false>(__m512i);

/// Eight lane bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct M(u8);

impl<const N: bool> Default for V<N> {
    #[inline(always)]
    fn default() -> V<N> {
        V::<N>::splat(0)
    }
}

impl<const N: bool> Batch for V<N> {
    #[inline(always)]
    fn to_array(self) -> [i64; LANES] {
        // SAFETY: a plain reinterpretation of 64 bytes.
        unsafe { std::mem::transmute::<__m512i, [i64; LANES]>(self.0) }
    }
    #[inline(always)]
    fn from_array(a: [i64; LANES]) -> V<N> {
        // SAFETY: a plain reinterpretation of 64 bytes.
        V::<N>(unsafe { std::mem::transmute::<[i64; LANES], __m512i>(a) })
    }
    #[inline(always)]
    unsafe fn load_strided(base: *const i64, stride: usize) -> V<N> {
        let s = stride as i64;
        // SAFETY: the caller's contract; lane j reads `base[j * stride]`.
        unsafe {
            let idx = _mm512_setr_epi64(0, s, 2 * s, 3 * s, 4 * s, 5 * s, 6 * s, 7 * s);
            V::<N>(_mm512_i64gather_epi64::<8>(idx, base))
        }
    }
}

impl<const N: bool> PartialEq for V<N> {
    fn eq(&self, o: &V<N>) -> bool {
        self.to_array() == o.to_array()
    }
}
impl<const N: bool> Eq for V<N> {}

#[inline(always)]
fn count(s: u32) -> __m128i {
    // SAFETY: SSE2, part of x86_64.
    unsafe { _mm_set_epi64x(0, s as i64) }
}

// SAFETY (every `unsafe` below): the intrinsics need AVX-512 F/DQ/VL/BW, which the
// module's contract guarantees wherever a `V` exists.
macro_rules! op {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl<const N: bool> $tr for V<N> {
            type Output = V<N>;
            #[inline(always)]
            fn $f(self, o: V<N>) -> V<N> {
                V::<N>(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
op!(Add, add, _mm512_add_epi64);
op!(Sub, sub, _mm512_sub_epi64);

impl<const N: bool> Mul for V<N> {
    type Output = V<N>;
    /// The low 64 bits of the product; `V<true>` (every operand known to lie in the `i32`
    /// range) by the one-uop `vpmuldq` on the low halves instead of `vpmullq` (three uops).
    #[inline(always)]
    fn mul(self, o: V<N>) -> V<N> {
        V::<N>(unsafe {
            if N {
                _mm512_mul_epi32(self.0, o.0)
            } else {
                _mm512_mullo_epi64(self.0, o.0)
            }
        })
    }
}
op!(BitAnd, bitand, _mm512_and_si512);
op!(BitOr, bitor, _mm512_or_si512);

impl<const N: bool> Shl<u32> for V<N> {
    type Output = V<N>;
    #[inline(always)]
    fn shl(self, s: u32) -> V<N> {
        V::<N>(unsafe { _mm512_sll_epi64(self.0, count(s)) })
    }
}

impl<const N: bool> Shr<u32> for V<N> {
    type Output = V<N>;
    #[inline(always)]
    fn shr(self, s: u32) -> V<N> {
        V::<N>(unsafe { _mm512_sra_epi64(self.0, count(s)) })
    }
}

impl BitOr for M {
    type Output = M;
    #[inline(always)]
    fn bitor(self, o: M) -> M {
        M(self.0 | o.0)
    }
}

impl BitAnd for M {
    type Output = M;
    #[inline(always)]
    fn bitand(self, o: M) -> M {
        M(self.0 & o.0)
    }
}

impl Mask for M {}

macro_rules! cmp {
    ($f:ident, $intr:ident) => {
        #[inline(always)]
        fn $f(self, o: V<N>) -> M {
            M(unsafe { $intr(self.0, o.0) })
        }
    };
}

impl<const N: bool> Lane for V<N> {
    type Mask = M;
    #[inline(always)]
    fn splat(v: i64) -> V<N> {
        V::<N>(unsafe { _mm512_set1_epi64(v) })
    }
    #[inline(always)]
    fn vmin(self, o: V<N>) -> V<N> {
        V::<N>(unsafe { _mm512_min_epi64(self.0, o.0) })
    }
    #[inline(always)]
    fn vmax(self, o: V<N>) -> V<N> {
        V::<N>(unsafe { _mm512_max_epi64(self.0, o.0) })
    }
    cmp!(lt, _mm512_cmplt_epi64_mask);
    cmp!(le, _mm512_cmple_epi64_mask);
    cmp!(gt, _mm512_cmpgt_epi64_mask);
    cmp!(ge, _mm512_cmpge_epi64_mask);
    cmp!(ne, _mm512_cmpneq_epi64_mask);
    #[inline(always)]
    fn select(m: M, a: V<N>, b: V<N>) -> V<N> {
        V::<N>(unsafe { _mm512_mask_blend_epi64(m.0, b.0, a.0) })
    }
    #[inline(always)]
    fn shlv(self, by: V<N>) -> V<N> {
        V::<N>(unsafe { _mm512_sllv_epi64(self.0, by.0) })
    }
    #[inline(always)]
    fn shr_logical(self, s: u32) -> V<N> {
        V::<N>(unsafe { _mm512_srl_epi64(self.0, count(s)) })
    }
    #[inline(always)]
    unsafe fn gather(table: &[i64], i: V<N>) -> V<N> {
        debug_assert!(i.to_array().iter().all(|&k| (k as usize) < table.len()));
        // SAFETY: every index lies in the table (the caller's contract).
        V::<N>(unsafe { _mm512_i64gather_epi64::<8>(i.0, table.as_ptr()) })
    }
    #[inline(always)]
    fn isqrt(self) -> V<N> {
        // The f64 route of `Lane::isqrt`, exact below 2^52.
        V::<N>(unsafe { _mm512_cvttpd_epi64(_mm512_sqrt_pd(_mm512_cvtepi64_pd(self.0))) })
    }
    #[inline(always)]
    fn ones(m: M) -> V<N> {
        V::<N>(unsafe { _mm512_maskz_set1_epi64(m.0, 1) })
    }
}
