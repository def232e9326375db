//! The AVX2 lane type (`V`, eight `i64` in two ymm registers) and the 64-bit operations
//! AVX2 lacks, built from the ones it has (formulas on the `pub mod avx2` declaration in
//! `lane.rs`); apart from it because the intrinsics are a file of their own.

use super::{Batch, LANES, Lane, Mask, shift_count};
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Mul, Shl, Shr, Sub};

/// Eight `i64` lanes, four per register.
#[derive(Clone, Copy, Debug)]
pub struct V<const NARROW: bool = false>([__m256i; 2]);

/// Eight lane masks (all ones where set).
#[derive(Clone, Copy, Debug)]
pub struct M([__m256i; 2]);

/// The bits of the f64 `2^52`: below it an integer `v` is the f64 with these bits or `v`,
/// minus `2^52`.
const TWO52_BITS: i64 = 0x4330_0000_0000_0000;

// SAFETY (every `unsafe` below): the intrinsics need AVX2 (and the AVX it implies),
// which the module's contract guarantees wherever a `V` or an `M` exists.
macro_rules! both {
    ($a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
        let (a, b) = ($a, $b);
        [
            {
                let ($x, $y) = (a[0], b[0]);
                unsafe { $e }
            },
            {
                let ($x, $y) = (a[1], b[1]);
                unsafe { $e }
            },
        ]
    }};
}

macro_rules! each {
    ($a:expr, |$x:ident| $e:expr) => {{
        let a = $a;
        [
            {
                let $x = a[0];
                unsafe { $e }
            },
            {
                let $x = a[1];
                unsafe { $e }
            },
        ]
    }};
}

impl<const N: bool> Default for V<N> {
    #[inline(always)]
    fn default() -> V<N> {
        V::<N>::splat(0)
    }
}

impl Default for M {
    #[inline(always)]
    fn default() -> M {
        M(unsafe { [_mm256_setzero_si256(); 2] })
    }
}

/// The 64 bytes of two registers as eight `i64`.
#[inline(always)]
fn array(r: [__m256i; 2]) -> [i64; LANES] {
    // SAFETY: a plain reinterpretation of 64 bytes.
    unsafe { std::mem::transmute::<[__m256i; 2], [i64; LANES]>(r) }
}

impl<const N: bool> PartialEq for V<N> {
    fn eq(&self, o: &V<N>) -> bool {
        array(self.0) == array(o.0)
    }
}
impl<const N: bool> Eq for V<N> {}

impl PartialEq for M {
    fn eq(&self, o: &M) -> bool {
        array(self.0) == array(o.0)
    }
}
impl Eq for M {}

impl<const N: bool> Batch for V<N> {
    #[inline(always)]
    fn to_array(self) -> [i64; LANES] {
        array(self.0)
    }
    #[inline(always)]
    fn from_array(a: [i64; LANES]) -> V<N> {
        // SAFETY: a plain reinterpretation of 64 bytes.
        V::<N>(unsafe { std::mem::transmute::<[i64; LANES], [__m256i; 2]>(a) })
    }
    #[inline(always)]
    unsafe fn load_strided(base: *const i64, stride: usize) -> V<N> {
        // Scalar loads into the lanes rather than AVX2 gathers: with twenty gathers per
        // batch (ten fields, two registers) the full path ran at 86-87 M samples/s on
        // CPU time, with these loads at 90-97 (issue 13, a loaded machine).
        // SAFETY: the caller's contract; lane j reads `base[j * stride]`.
        unsafe {
            let l = |j: usize| *base.add(j * stride);
            V::<N>([
                _mm256_setr_epi64x(l(0), l(1), l(2), l(3)),
                _mm256_setr_epi64x(l(4), l(5), l(6), l(7)),
            ])
        }
    }
    /// Each record's two fields as one 16-byte load, records `j` and `j + 2` in one
    /// register, then interleaved apart: `[a0 b0 | a2 b2]` and `[a1 b1 | a3 b3]` give
    /// `[a0 a1 | a2 a3]` (unpack low) and `[b0 b1 | b2 b3]` (unpack high). Six instructions
    /// for four lanes of two fields, against seven for four lanes of one.
    #[inline(always)]
    unsafe fn load_pair_strided(base: *const i64, stride: usize) -> (V<N>, V<N>) {
        // SAFETY: the caller's contract; record j's pair is the 16 bytes at
        // `base + j * stride` (unaligned loads).
        unsafe {
            let pair = |j: usize| _mm_loadu_si128(base.add(j * stride).cast::<__m128i>());
            let two = |j: usize, k: usize| {
                _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(pair(j)), pair(k))
            };
            let half = |j: usize| {
                let (x, y) = (two(j, j + 2), two(j + 1, j + 3));
                (_mm256_unpacklo_epi64(x, y), _mm256_unpackhi_epi64(x, y))
            };
            let ((a0, b0), (a1, b1)) = (half(0), half(4));
            (V::<N>([a0, a1]), V::<N>([b0, b1]))
        }
    }
}

macro_rules! op {
    ($tr:ident, $f:ident, $intr:ident) => {
        vector_op!($tr, $f, |a, b| both!(a, b, |x, y| $intr(x, y)));
    };
}
op!(Add, add, _mm256_add_epi64);
op!(Sub, sub, _mm256_sub_epi64);
op!(BitAnd, bitand, _mm256_and_si256);
op!(BitOr, bitor, _mm256_or_si256);

impl<const N: bool> Mul for V<N> {
    type Output = V<N>;
    /// The low 64 bits of the product, from three 32 x 32 -> 64 multiplies (AVX2 has
    /// no 64-bit multiply): `hi(a) hi(b)` only reaches the bits above 64. `V<true>`: every
    /// operand is known to lie in the `i32` range, so one signed 32 x 32 -> 64 multiply of
    /// the low halves is the product.
    #[inline(always)]
    fn mul(self, o: V<N>) -> V<N> {
        if N {
            return V::<N>(both!(self.0, o.0, |a, b| _mm256_mul_epi32(a, b)));
        }
        V::<N>(both!(self.0, o.0, |a, b| {
            let lo = _mm256_mul_epu32(a, b);
            let cross = _mm256_add_epi64(
                _mm256_mul_epu32(_mm256_srli_epi64::<32>(a), b),
                _mm256_mul_epu32(a, _mm256_srli_epi64::<32>(b)),
            );
            _mm256_add_epi64(lo, _mm256_slli_epi64::<32>(cross))
        }))
    }
}

impl<const N: bool> Shl<u32> for V<N> {
    type Output = V<N>;
    #[inline(always)]
    fn shl(self, s: u32) -> V<N> {
        let c = shift_count(s);
        V::<N>(each!(self.0, |x| _mm256_sll_epi64(x, c)))
    }
}

impl<const N: bool> Shr<u32> for V<N> {
    type Output = V<N>;
    /// Arithmetic: AVX2 shifts 64-bit lanes only logically, so the value is biased by
    /// `2^63` into the unsigned order, shifted, and the shifted bias taken off (three
    /// instructions; the sign folded in and out with an xor took four).
    #[inline(always)]
    fn shr(self, s: u32) -> V<N> {
        self.add_shr(0, s)
    }
}

impl BitOr for M {
    type Output = M;
    #[inline(always)]
    fn bitor(self, o: M) -> M {
        M(both!(self.0, o.0, |x, y| _mm256_or_si256(x, y)))
    }
}

impl BitAnd for M {
    type Output = M;
    #[inline(always)]
    fn bitand(self, o: M) -> M {
        M(both!(self.0, o.0, |x, y| _mm256_and_si256(x, y)))
    }
}

impl Mask for M {}

/// Four rows of four `i64` as four fields: `[a0 b0 c0 d0] .. [a3 b3 c3 d3]` to
/// `[a0 a1 a2 a3] .. [d0 d1 d2 d3]`.
#[inline(always)]
unsafe fn transpose4(r: &[__m256i; 4]) -> [__m256i; 4] {
    // SAFETY: AVX2, the module's contract.
    unsafe {
        let (t0, t1) = (
            _mm256_unpacklo_epi64(r[0], r[1]),
            _mm256_unpackhi_epi64(r[0], r[1]),
        );
        let (t2, t3) = (
            _mm256_unpacklo_epi64(r[2], r[3]),
            _mm256_unpackhi_epi64(r[2], r[3]),
        );
        [
            _mm256_permute2x128_si256::<0x20>(t0, t2),
            _mm256_permute2x128_si256::<0x20>(t1, t3),
            _mm256_permute2x128_si256::<0x31>(t0, t2),
            _mm256_permute2x128_si256::<0x31>(t1, t3),
        ]
    }
}

/// `!m` lane by lane.
#[inline(always)]
fn not(m: [__m256i; 2]) -> [__m256i; 2] {
    each!(m, |x| _mm256_xor_si256(x, _mm256_set1_epi64x(-1)))
}

impl<const N: bool> Lane for V<N> {
    type Mask = M;
    #[inline(always)]
    fn splat(v: i64) -> V<N> {
        V::<N>(unsafe { [_mm256_set1_epi64x(v); 2] })
    }
    #[inline(always)]
    fn vmin(self, o: V<N>) -> V<N> {
        V::<N>(both!(self.0, o.0, |a, b| _mm256_blendv_epi8(
            a,
            b,
            _mm256_cmpgt_epi64(a, b)
        )))
    }
    #[inline(always)]
    fn vmax(self, o: V<N>) -> V<N> {
        V::<N>(both!(self.0, o.0, |a, b| _mm256_blendv_epi8(
            b,
            a,
            _mm256_cmpgt_epi64(a, b)
        )))
    }
    #[inline(always)]
    fn lt(self, o: V<N>) -> M {
        M(both!(self.0, o.0, |a, b| _mm256_cmpgt_epi64(b, a)))
    }
    #[inline(always)]
    fn le(self, o: V<N>) -> M {
        M(not(self.gt(o).0))
    }
    #[inline(always)]
    fn gt(self, o: V<N>) -> M {
        M(both!(self.0, o.0, |a, b| _mm256_cmpgt_epi64(a, b)))
    }
    #[inline(always)]
    fn ge(self, o: V<N>) -> M {
        M(not(self.lt(o).0))
    }
    #[inline(always)]
    fn ne(self, o: V<N>) -> M {
        M(not(both!(self.0, o.0, |a, b| _mm256_cmpeq_epi64(a, b))))
    }
    #[inline(always)]
    fn select(m: M, a: V<N>, b: V<N>) -> V<N> {
        // SAFETY: as above.
        unsafe {
            V::<N>([
                _mm256_blendv_epi8(b.0[0], a.0[0], m.0[0]),
                _mm256_blendv_epi8(b.0[1], a.0[1], m.0[1]),
            ])
        }
    }
    #[inline(always)]
    fn shlv(self, by: V<N>) -> V<N> {
        V::<N>(both!(self.0, by.0, |x, y| _mm256_sllv_epi64(x, y)))
    }
    #[inline(always)]
    fn shr_logical(self, s: u32) -> V<N> {
        let c = shift_count(s);
        V::<N>(each!(self.0, |x| _mm256_srl_epi64(x, c)))
    }
    /// `(x + c + 2^63) >>logical s - 2^(63-s)`: `x + c` in the unsigned order (its sign bit
    /// flipped by the one add), shifted, the bias's share taken off; `2^s` divides `2^63`,
    /// so the bias leaves no remainder and this is the arithmetic shift of `x + c`.
    #[inline(always)]
    fn add_shr(self, c: i64, s: u32) -> V<N> {
        debug_assert!(s < 64, "a shift of an i64 by {s}");
        let sh = shift_count(s);
        let (add, bias) = (c.wrapping_add(i64::MIN), ((1u64 << 63) >> s) as i64);
        V::<N>(each!(self.0, |x| _mm256_sub_epi64(
            _mm256_srl_epi64(_mm256_add_epi64(x, _mm256_set1_epi64x(add)), sh),
            _mm256_set1_epi64x(bias)
        )))
    }
    /// Scalar loads, not `vpgatherqq`: on this crate's Zen 5 machine a gather of four
    /// lanes takes 4-7 cycles of throughput, and a batch of the paper unit reads five ROM
    /// columns (ten gathers), the explog unit six segment-table columns (twelve).
    #[inline(always)]
    unsafe fn gather(table: &[i64], i: V<N>) -> V<N> {
        debug_assert!(i.to_array().iter().all(|&k| (k as usize) < table.len()));
        let idx = array(i.0);
        // SAFETY: every index lies in the table (the caller's contract).
        unsafe {
            let g = |j: usize| *table.get_unchecked(idx[j] as usize);
            V::<N>([
                _mm256_setr_epi64x(g(0), g(1), g(2), g(3)),
                _mm256_setr_epi64x(g(4), g(5), g(6), g(7)),
            ])
        }
    }
    /// Each lane's row as one or two 32-byte loads (masked past `K` words), then per half
    /// (four lanes) a 4 x 4 transpose of every four fields: unpack low and high of rows
    /// `0, 1` and `2, 3`, then their 128-bit halves crossed. Not `vpgatherqq`: on this
    /// crate's Zen 5 machine a gather of four lanes takes 4-7 cycles of throughput, and
    /// the paper unit's ROM word is five fields; field by field, scalar loads repeated the
    /// index extraction per field.
    #[inline(always)]
    unsafe fn gather_rows<const K: usize>(rows: &[[i64; K]], i: V<N>) -> [V<N>; K] {
        const { assert!(K <= 8, "a row of more than eight words") };
        debug_assert!(i.to_array().iter().all(|&k| (k as usize) < rows.len()));
        let idx = array(i.0);
        // Lanes `[-1; w]` then zeros: the words `< w` of a masked load.
        let words = |w: usize| {
            let m = |k: usize| if k < w { -1 } else { 0 };
            // SAFETY: AVX, the module's contract.
            unsafe { _mm256_setr_epi64x(m(0), m(1), m(2), m(3)) }
        };
        let (lo_mask, hi_mask) = (words(K.min(4)), words(K.saturating_sub(4)));
        let mut out = [V::<N>::default(); K];
        for h in 0..2 {
            let mut lo = [unsafe { _mm256_setzero_si256() }; 4];
            let mut hi = lo;
            for j in 0..4 {
                // SAFETY: the caller's contract puts the row inside `rows`; the masked loads
                // read only its `K` words (a masked-off word is not accessed).
                unsafe {
                    let row = rows.as_ptr().add(idx[4 * h + j] as usize).cast::<i64>();
                    lo[j] = _mm256_maskload_epi64(row, lo_mask);
                    if K > 4 {
                        hi[j] = _mm256_maskload_epi64(row.add(4), hi_mask);
                    }
                }
            }
            for (g, r) in [lo, hi].iter().enumerate().take(K.div_ceil(4)) {
                // SAFETY: AVX2, the module's contract.
                let f = unsafe { transpose4(r) };
                for (k, v) in f.into_iter().enumerate() {
                    if 4 * g + k < K {
                        out[4 * g + k].0[h] = v;
                    }
                }
            }
        }
        out
    }
    #[inline(always)]
    fn isqrt(self) -> V<N> {
        // The f64 route of `Lane::isqrt`, exact below 2^52, with the conversions done
        // through the bits of 2^52 (AVX2 has no 64-bit integer <-> f64 conversion).
        V::<N>(each!(self.0, |x| {
            let magic = _mm256_set1_epi64x(TWO52_BITS);
            let two52 = _mm256_castsi256_pd(magic);
            let f = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(x, magic)), two52);
            let r =
                _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(_mm256_sqrt_pd(f));
            _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(r, two52)), magic)
        }))
    }
    /// The biased exponent of `v` as an f64 less the bias: `v` made an f64 through the bits
    /// of `2^52` (`isqrt`'s conversion, exact below `2^52`).
    #[inline(always)]
    fn floor_log2(self) -> V<N> {
        V::<N>(each!(self.0, |x| {
            let magic = _mm256_set1_epi64x(TWO52_BITS);
            let f = _mm256_sub_pd(
                _mm256_castsi256_pd(_mm256_or_si256(x, magic)),
                _mm256_castsi256_pd(magic),
            );
            _mm256_sub_epi64(
                _mm256_srli_epi64::<52>(_mm256_castpd_si256(f)),
                _mm256_set1_epi64x(1023),
            )
        }))
    }
    #[inline(always)]
    fn ones(m: M) -> V<N> {
        V::<N>(each!(m.0, |x| _mm256_srli_epi64::<63>(x)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 lanes' built-up operations (multiply, arithmetic shift, min/max, the square
    /// root through the bits of 2^52) against `i64`, lane for lane, where the CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_match_scalar_lanes() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        #[target_feature(enable = "avx2")]
        fn check(a: [i64; LANES], b: [i64; LANES]) {
            type V = super::V<false>;
            let (va, vb) = (V::from_array(a), V::from_array(b));
            for s in [0u32, 1, 7, 31, 32, 63] {
                let (l, r, sh) = (
                    (va >> s).to_array(),
                    (va << s).to_array(),
                    va.shr_logical(s),
                );
                for i in 0..LANES {
                    assert_eq!(l[i], a[i] >> s);
                    assert_eq!(r[i], a[i] << s);
                    assert_eq!(sh.to_array()[i], ((a[i] as u64) >> s) as i64);
                }
                // The add wraps as the scalar one does, past either end too.
                for c in [0, 1, (1 << 62) - 1, -(1 << 20), i64::MAX, i64::MIN] {
                    let f = va.add_shr(c, s).to_array();
                    for i in 0..LANES {
                        assert_eq!(f[i], a[i].wrapping_add(c) >> s, "({} + {c}) >> {s}", a[i]);
                    }
                }
            }
            let m = (va * vb).to_array();
            let sel = V::select(va.le(vb), va, vb).to_array();
            let (mn, mx) = (va.vmin(vb).to_array(), va.vmax(vb).to_array());
            let ones = (V::ones(va.ne(vb)) + V::ones(va.ge(vb))).to_array();
            let q = V::from_array(a.map(|x| x & ((1 << 52) - 1)))
                .isqrt()
                .to_array();
            let idx = V::from_array(b.map(|x| x.rem_euclid(8)));
            let rows: Vec<[i64; 5]> = (0..8).map(|k| [100 - k, k, -k, k << 40, 7]).collect();
            // SAFETY: every index lies in 0..8.
            let g = unsafe { V::gather_rows(&rows, idx) }.map(|f| f.to_array());
            for i in 0..LANES {
                let (x, y) = (a[i], b[i]);
                assert_eq!(m[i], x.wrapping_mul(y), "{x} * {y}");
                assert_eq!((sel[i], mn[i], mx[i]), (x.min(y), x.min(y), x.max(y)));
                assert_eq!(ones[i], (x != y) as i64 + (x >= y) as i64);
                let v = x & ((1 << 52) - 1);
                assert_eq!(q[i] as u64, (v as u64).isqrt(), "isqrt {v}");
                for (k, f) in g.iter().enumerate() {
                    assert_eq!(f[i], rows[y.rem_euclid(8) as usize][k]);
                }
            }
        }
        /// `V<true>`'s multiply on operands in the `i32` range, the extremes included.
        #[target_feature(enable = "avx2")]
        fn check_narrow(a: [i64; LANES], b: [i64; LANES]) {
            let m = (V::<true>::from_array(a) * V::<true>::from_array(b)).to_array();
            for i in 0..LANES {
                assert_eq!(m[i], a[i] * b[i], "{} * {}", a[i], b[i]);
            }
        }
        let lo = i32::MIN as i64;
        let hi = i32::MAX as i64;
        // SAFETY: the CPU has AVX2 (checked above).
        unsafe {
            check_narrow(
                [lo, lo, hi, hi, -1, 0, 12345, -(1 << 20)],
                [lo, hi, hi, -7, lo, hi, -54321, 1 << 30],
            );
        }
        /// `load_pair_strided` against the fields it reads, on records of 11 `i64`s.
        #[target_feature(enable = "avx2")]
        fn check_pairs() {
            let recs: Vec<i64> = (0..11 * LANES as i64).map(|k| k * 7919 - 3).collect();
            for off in [0usize, 3, 9] {
                // SAFETY: record j's fields `off`, `off + 1` lie inside `recs`.
                let (x, y) = unsafe { V::<false>::load_pair_strided(recs[off..].as_ptr(), 11) };
                for j in 0..LANES {
                    assert_eq!(x.to_array()[j], recs[11 * j + off]);
                    assert_eq!(y.to_array()[j], recs[11 * j + off + 1]);
                }
            }
        }
        // SAFETY: the CPU has AVX2 (checked above).
        unsafe { check_pairs() };
        let a = [-9, -1, 0, 1, (1 << 52) - 1, 7, 1 << 40, -(1 << 40) - 3];
        let b = [3, 3, -2, 1, 9, -7, 5 << 30, i64::MIN + 5];
        // SAFETY: the CPU has AVX2 (checked above).
        unsafe {
            check(a, b);
            check(b, a);
            check(
                [(1 << 26) * (1 << 26) - 1, 4, 15, 16, 17, 1 << 51, 3, 99],
                a,
            );
        }
    }
}
