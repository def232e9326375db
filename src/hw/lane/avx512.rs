//! The AVX-512 lane type (`V`, eight `i64` in one zmm register; its mask a k-register
//! byte). The contract and the reason are on the `pub mod avx512` declaration in `lane.rs`;
//! apart from it because the intrinsics are a file of their own.

use super::{Batch, LANES, Lane, Mask, shift_count};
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
    /// Scalar loads into the lanes, not a gather: on this crate's Zen 5 machine one
    /// `vpgatherqq zmm` takes about 17 cycles of throughput (a loop of independent gathers),
    /// eight loads and four inserts about 8; with ten gathered fields and five ROM columns
    /// a batch, the gathers alone bounded the kernel near 130 M samples/s (see `gather`).
    #[inline(always)]
    unsafe fn load_strided(base: *const i64, stride: usize) -> V<N> {
        // SAFETY: the caller's contract; lane j reads `base[j * stride]`.
        unsafe { V::<N>(join(|j| *base.add(j * stride))) }
    }
    /// Each record's two fields as one 16-byte load, records `j, j + 2, j + 4, j + 6` in
    /// one register and the odd ones in another, then interleaved apart: per 128-bit lane,
    /// `[a_j b_j]` and `[a_j+1 b_j+1]` give `[a_j a_j+1]` (unpack low) and `[b_j b_j+1]`
    /// (unpack high), the lanes in order. Ten instructions for eight lanes of two fields.
    #[inline(always)]
    unsafe fn load_pair_strided(base: *const i64, stride: usize) -> (V<N>, V<N>) {
        // SAFETY: the caller's contract; record j's pair is the 16 bytes at
        // `base + j * stride` (unaligned loads).
        unsafe {
            let pair = |j: usize| _mm_loadu_si128(base.add(j * stride).cast::<__m128i>());
            let four = |j: usize| {
                let x = _mm512_castsi128_si512(pair(j));
                let x = _mm512_inserti64x2::<1>(x, pair(j + 2));
                let x = _mm512_inserti64x2::<2>(x, pair(j + 4));
                _mm512_inserti64x2::<3>(x, pair(j + 6))
            };
            let (x, y) = (four(0), four(1));
            (
                V::<N>(_mm512_unpacklo_epi64(x, y)),
                V::<N>(_mm512_unpackhi_epi64(x, y)),
            )
        }
    }
}

/// Eight `i64` from eight scalar reads, lane `j` from `at(j)`: two halves of four, joined.
#[inline(always)]
fn join(at: impl Fn(usize) -> i64) -> __m512i {
    // SAFETY: AVX-512 F, the module's contract.
    unsafe {
        let lo = _mm256_setr_epi64x(at(0), at(1), at(2), at(3));
        let hi = _mm256_setr_epi64x(at(4), at(5), at(6), at(7));
        _mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi)
    }
}

impl<const N: bool> PartialEq for V<N> {
    fn eq(&self, o: &V<N>) -> bool {
        self.to_array() == o.to_array()
    }
}
impl<const N: bool> Eq for V<N> {}

// SAFETY (every `unsafe` below): the intrinsics need AVX-512 F/DQ/VL/BW, which the
// module's contract guarantees wherever a `V` exists.
macro_rules! op {
    ($tr:ident, $f:ident, $intr:ident) => {
        vector_op!($tr, $f, |a, b| unsafe { $intr(a, b) });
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
        V::<N>(unsafe { _mm512_sll_epi64(self.0, shift_count(s)) })
    }
}

impl<const N: bool> Shr<u32> for V<N> {
    type Output = V<N>;
    #[inline(always)]
    fn shr(self, s: u32) -> V<N> {
        V::<N>(unsafe { _mm512_sra_epi64(self.0, shift_count(s)) })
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

/// Eight rows of eight `i64` as eight fields (row `j`'s word `k` to field `k`'s lane `j`).
///
/// ```text
///   t[2p], t[2p+1] = unpack lo, hi (row 2p, row 2p+1)   [a0 a1 | c0 c1 | e0 e1 | g0 g1], [b.. d.. f.. h..]
///   u: 128-bit pieces of t[q], t[q+2] interleaved       [a0 a1 a2 a3 | e0 e1 e2 e3] (rows 0-3), ...
///   field: 256-bit halves of u (rows 0-3), u (rows 4-7) [a0 .. a3 a4 .. a7]
/// ```
#[inline(always)]
unsafe fn transpose8(r: &[__m512i; 8]) -> [__m512i; 8] {
    // SAFETY: AVX-512 F, the module's contract.
    unsafe {
        let mut t = [_mm512_setzero_si512(); 8];
        for p in 0..4 {
            t[2 * p] = _mm512_unpacklo_epi64(r[2 * p], r[2 * p + 1]);
            t[2 * p + 1] = _mm512_unpackhi_epi64(r[2 * p], r[2 * p + 1]);
        }
        // Pieces 0 and 2 (lo) or 1 and 3 (hi) of each 256-bit half, from two sources.
        let lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
        let hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
        let mut u = [_mm512_setzero_si512(); 8];
        for q in [0, 4] {
            u[q] = _mm512_permutex2var_epi64(t[q], lo, t[q + 2]); // a | e
            u[q + 1] = _mm512_permutex2var_epi64(t[q], hi, t[q + 2]); // c | g
            u[q + 2] = _mm512_permutex2var_epi64(t[q + 1], lo, t[q + 3]); // b | f
            u[q + 3] = _mm512_permutex2var_epi64(t[q + 1], hi, t[q + 3]); // d | h
        }
        let low = |a: __m512i, b: __m512i| _mm512_shuffle_i64x2::<0x44>(a, b);
        let high = |a: __m512i, b: __m512i| _mm512_shuffle_i64x2::<0xEE>(a, b);
        [
            low(u[0], u[4]),
            low(u[2], u[6]),
            low(u[1], u[5]),
            low(u[3], u[7]),
            high(u[0], u[4]),
            high(u[2], u[6]),
            high(u[1], u[5]),
            high(u[3], u[7]),
        ]
    }
}

/// `table[i]` for each lane of each of the `K` index vectors (`Lane::gather`'s read): up to
/// 32 words by register permutes (the table's words loaded once for all `K`), longer by
/// scalar loads.
///
/// # Safety
///
/// Every lane's index must lie in `0..table.len()` (checked in debug builds).
#[inline(always)]
unsafe fn read_table<const K: usize>(table: &[i64], idx: [__m512i; K]) -> [__m512i; K] {
    let (len, t) = (table.len(), table.as_ptr());
    // SAFETY: AVX-512 F (the module's contract). The masked loads read only words
    // `< len` (a masked-off word is not accessed); the permutes then pick, per lane,
    // word `i` of those, which the caller's contract puts below `len`.
    unsafe {
        debug_assert!(
            idx.iter()
                .all(|&i| V::<false>(i).to_array().iter().all(|&k| (k as usize) < len))
        );
        // Words `8k..8k + 8` of the table, zero past its end.
        let part = |k: usize| {
            let words = len.saturating_sub(8 * k).min(8);
            _mm512_maskz_loadu_epi64(((1u16 << words) - 1) as u8, t.wrapping_add(8 * k))
        };
        // Loops over the index vectors, not `map`: a closure handed to a library function
        // may be compiled without the module's target features.
        let mut out = idx;
        match len {
            0..=16 => {
                let (p0, p1) = (part(0), part(1));
                for (o, &i) in out.iter_mut().zip(&idx) {
                    *o = _mm512_permutex2var_epi64(p0, i, p1);
                }
            }
            17..=32 => {
                let (p0, p1, p2, p3) = (part(0), part(1), part(2), part(3));
                let bit4 = _mm512_set1_epi64(16);
                for (o, &i) in out.iter_mut().zip(&idx) {
                    let lo = _mm512_permutex2var_epi64(p0, i, p1);
                    let hi = _mm512_permutex2var_epi64(p2, i, p3);
                    *o = _mm512_mask_blend_epi64(_mm512_test_epi64_mask(i, bit4), lo, hi);
                }
            }
            _ => {
                for (o, &i) in out.iter_mut().zip(&idx) {
                    let idx = V::<false>(i).to_array();
                    *o = join(|j| *table.get_unchecked(idx[j] as usize));
                }
            }
        }
        out
    }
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
        V::<N>(unsafe { _mm512_srl_epi64(self.0, shift_count(s)) })
    }
    /// A table of up to 32 words (the explog unit's segment tables) is read from registers
    /// by two-source permutes, `vpermt2q` (16 words in two registers, picked by the index's
    /// low four bits; 17-32 words: two of them and a blend on bit 4); a longer one (the
    /// paper unit's ROM) by eight scalar loads. Never `vpgatherqq`: about 17 cycles of
    /// throughput each on this crate's Zen 5 machine (`load_strided`).
    #[inline(always)]
    unsafe fn gather(table: &[i64], i: V<N>) -> V<N> {
        // SAFETY: the caller's contract.
        let [r] = unsafe { read_table(table, [i.0]) };
        V::<N>(r)
    }
    /// As `gather`, the table's registers loaded (and its length tested) once for both.
    #[inline(always)]
    unsafe fn gather2(table: &[i64], i: V<N>, j: V<N>) -> (V<N>, V<N>) {
        // SAFETY: the caller's contract.
        let [a, b] = unsafe { read_table(table, [i.0, j.0]) };
        (V::<N>(a), V::<N>(b))
    }
    /// Each lane's row as one masked 64-byte load (its `K` words), then an 8 x 8
    /// transpose in three rounds of shuffles (unpack low and high of row pairs, a
    /// two-source permute of 128-bit pieces, a shuffle of 256-bit halves); LLVM drops the
    /// shuffles of the fields past `K`. Not `vpgatherqq` per field: about 17 cycles of
    /// throughput each on this crate's Zen 5 machine (`load_strided`).
    #[inline(always)]
    unsafe fn gather_rows<const K: usize>(rows: &[[i64; K]], i: V<N>) -> [V<N>; K] {
        const { assert!(K <= 8, "a row of more than eight words") };
        debug_assert!(i.to_array().iter().all(|&k| (k as usize) < rows.len()));
        let idx = i.to_array();
        let mask = ((1u16 << K) - 1) as u8;
        let mut r = [V::<N>::default().0; LANES];
        for (r, &k) in r.iter_mut().zip(&idx) {
            // SAFETY: the caller's contract puts row `k` inside `rows`; the masked load reads
            // only its `K` words (a masked-off word is not accessed).
            *r = unsafe { _mm512_maskz_loadu_epi64(mask, rows.as_ptr().add(k as usize).cast()) };
        }
        // SAFETY: AVX-512 F, the module's contract.
        let f = unsafe { transpose8(&r) };
        let mut out = [V::<N>::default(); K];
        for (o, f) in out.iter_mut().zip(f) {
            o.0 = f;
        }
        out
    }
    #[inline(always)]
    fn isqrt(self) -> V<N> {
        // The f64 route of `Lane::isqrt`, exact below 2^52.
        V::<N>(unsafe { _mm512_cvttpd_epi64(_mm512_sqrt_pd(_mm512_cvtepi64_pd(self.0))) })
    }
    /// The biased exponent of `v` as an f64 (`vcvtqq2pd`, exact below `2^53`), less the bias.
    #[inline(always)]
    fn floor_log2(self) -> V<N> {
        V::<N>(unsafe {
            let bits = _mm512_castpd_si512(_mm512_cvtepi64_pd(self.0));
            _mm512_sub_epi64(_mm512_srli_epi64::<52>(bits), _mm512_set1_epi64(1023))
        })
    }
    #[inline(always)]
    fn ones(m: M) -> V<N> {
        V::<N>(unsafe { _mm512_maskz_set1_epi64(m.0, 1) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table reads (register permutes up to 32 words, scalar loads past that) and the
    /// strided loads against plain indexing, where the CPU has AVX-512 (the row reads:
    /// `lane.rs`'s tests, beside the AVX2 ones).
    #[test]
    fn table_reads_and_loads_match_indexing() {
        use std::arch::is_x86_feature_detected as has;
        if !(has!("avx512f") && has!("avx512dq") && has!("avx512vl") && has!("avx512bw")) {
            return;
        }
        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
        fn check() {
            // Every table length about the permutes' edges (8, 16, 32 words) and a ROM's.
            for len in (1..=40).chain([63, 64, 65, 1002]) {
                let table: Vec<i64> = (0..len as i64).map(|k| k * -7919 + (k << 40)).collect();
                for pick in 0..len.min(24) {
                    // Lanes spread over the whole table, its first and last word included.
                    let idx: [i64; LANES] = std::array::from_fn(|j| {
                        [0, len - 1, pick, (pick * 5 + j) % len][j % 4] as i64
                    });
                    // SAFETY: every index lies in 0..len.
                    let g = unsafe { V::<false>::gather(&table, V::from_array(idx)) }.to_array();
                    for j in 0..LANES {
                        assert_eq!(g[j], table[idx[j] as usize], "len {len}, lane {j}");
                    }
                }
            }
            let recs: Vec<i64> = (0..11 * LANES as i64).map(|k| k * 7919 - 3).collect();
            for off in [0usize, 3, 9] {
                // SAFETY: record j's fields `off`, `off + 1` lie inside `recs`.
                let (x, y) = unsafe { V::<true>::load_pair_strided(recs[off..].as_ptr(), 11) };
                // SAFETY: as above.
                let z = unsafe { V::<true>::load_strided(recs[off..].as_ptr(), 11) };
                for j in 0..LANES {
                    assert_eq!(x.to_array()[j], recs[11 * j + off]);
                    assert_eq!(y.to_array()[j], recs[11 * j + off + 1]);
                    assert_eq!(z.to_array()[j], recs[11 * j + off]);
                }
            }
        }
        // SAFETY: the CPU has AVX-512 F, DQ, VL and BW (checked above).
        unsafe { check() };
    }
}
