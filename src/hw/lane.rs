//! Lanes: the integer type a block's arithmetic is written over, so that each block exists
//! once and runs on one sample (`i64`, the reference and scalar models) or on [`LANES`]
//! samples side by side (the batch path).
//!
//! ```text
//!   block code (generic over L: Lane)
//!     |-- L = i64          one sample; a mask is a bool
//!     |-- L = avx512::V    LANES samples in one AVX-512 register; a mask is a k-register
//!     |                    byte (the batch path of `models::fast` where the CPU has it)
//!     |-- L = Wide         LANES samples as plain arrays: the portable form of the same,
//!                          which any CPU runs. No batch path dispatches to it yet: on
//!                          AVX-512 it ran at a third of `avx512::V`, and whether it beats
//!                          one sample at a time on AVX2 or ARM is still to be measured
//!                          (issue 13). The tests run the whole path through it to hold the
//!                          `Lane` contract against `i64`, lane for lane.
//! ```
//!
//! Everything a block needs is here and branch-free: the four arithmetic operators and
//! shifts (as Rust operators), `vmin`/`vmax`, comparisons into a [`Lane::Mask`], a select, a
//! variable left shift (the per-n scale), a table read (the ROM) and the integer square
//! root. Nothing here knows about BRDFs.

use std::ops::{Add, BitAnd, BitOr, Mul, Shl, Shr, Sub};

/// Samples per batch lane value: one AVX-512 register of `i64`.
pub const LANES: usize = 8;

/// A lane-wise boolean.
pub trait Mask:
    Copy + Default + std::fmt::Debug + PartialEq + Eq + BitOr<Output = Self> + BitAnd<Output = Self>
{
}

impl Mask for bool {}

/// One sample or several, as `i64` lanes. Operators act lane by lane; shifts by a `u32`
/// shift every lane by the same count (the formats are the same in every lane).
pub trait Lane:
    Copy
    + Default
    + std::fmt::Debug
    + PartialEq
    + Eq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + Shl<u32, Output = Self>
    + Shr<u32, Output = Self>
{
    type Mask: Mask;
    fn splat(v: i64) -> Self;
    /// Lane-wise minimum (named apart from `Ord::min`, which `i64` also has).
    fn vmin(self, o: Self) -> Self;
    /// Lane-wise maximum.
    fn vmax(self, o: Self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn ne(self, o: Self) -> Self::Mask;
    /// `m ? a : b`, lane by lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `self << by`, each lane by its own count (`0 <= by < 64`).
    fn shlv(self, by: Self) -> Self;
    /// Logical right shift (zero fill).
    fn shr_logical(self, s: u32) -> Self;
    /// `table[i]` for each lane's index `i`, without a bounds check (the batch path's
    /// gather instruction has none).
    ///
    /// # Safety
    ///
    /// Every lane's index must lie in `0..table.len()` (checked in debug builds).
    unsafe fn gather(table: &[i64], i: Self) -> Self;
    /// `floor(sqrt(v))` of `0 <= v < 2^52`.
    ///
    /// Through the f64 square root: below `2^52` an integer and its correctly rounded square
    /// root are exact in f64, and the root never rounds up to the next integer (the distance
    /// from `sqrt(v)` to the next integer `k` is at least `1/(2k) > 2^-27`, more than half an
    /// ulp of a value below `2^26`), so truncating it is the integer square root.
    fn isqrt(self) -> Self;
    /// `1` where `m`, else `0`.
    #[inline(always)]
    fn ones(m: Self::Mask) -> Self {
        Self::select(m, Self::splat(1), Self::splat(0))
    }
}

impl Lane for i64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: i64) -> i64 {
        v
    }
    #[inline(always)]
    fn vmin(self, o: i64) -> i64 {
        Ord::min(self, o)
    }
    #[inline(always)]
    fn vmax(self, o: i64) -> i64 {
        Ord::max(self, o)
    }
    #[inline(always)]
    fn lt(self, o: i64) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: i64) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: i64) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: i64) -> bool {
        self >= o
    }
    #[inline(always)]
    fn ne(self, o: i64) -> bool {
        self != o
    }
    #[inline(always)]
    fn select(m: bool, a: i64, b: i64) -> i64 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn shlv(self, by: i64) -> i64 {
        self << by
    }
    #[inline(always)]
    fn shr_logical(self, s: u32) -> i64 {
        ((self as u64) >> s) as i64
    }
    #[inline(always)]
    unsafe fn gather(table: &[i64], i: i64) -> i64 {
        debug_assert!((i as usize) < table.len());
        // SAFETY: the caller's contract.
        unsafe { *table.get_unchecked(i as usize) }
    }
    #[inline(always)]
    fn isqrt(self) -> i64 {
        debug_assert!((0..1 << 52).contains(&self));
        (self as f64).sqrt() as i64
    }
}

/// A lane type of [`LANES`] samples, to and from arrays (the batch paths' loads and stores).
pub trait Batch: Lane {
    fn from_array(a: [i64; LANES]) -> Self;
    fn to_array(self) -> [i64; LANES];

    /// `base[j * stride]` for lane `j`: one field of [`LANES`] consecutive records of
    /// `stride` `i64`s (the input ports of a batch).
    ///
    /// # Safety
    ///
    /// `base.add(j * stride)` must be readable for every `j < LANES`.
    #[inline(always)]
    unsafe fn load_strided(base: *const i64, stride: usize) -> Self {
        let mut a = [0i64; LANES];
        for (j, v) in a.iter_mut().enumerate() {
            // SAFETY: the caller's contract.
            *v = unsafe { *base.add(j * stride) };
        }
        Self::from_array(a)
    }
}

impl Batch for Wide {
    #[inline(always)]
    fn from_array(a: [i64; LANES]) -> Wide {
        Wide(a)
    }
    #[inline(always)]
    fn to_array(self) -> [i64; LANES] {
        self.0
    }
}

/// [`LANES`] samples side by side. Plain arrays, so that the same code runs on every CPU
/// (the compiler may turn the lane loops into vector instructions where the caller is
/// compiled for a vector unit; measured on AVX-512 it runs at about a third of
/// [`avx512::V`], hence not dispatched to there).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(64))]
pub struct Wide(pub [i64; LANES]);

/// One bool per lane of a [`Wide`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WideMask(pub [bool; LANES]);

#[inline(always)]
fn lanes<U: Copy + Default>(f: impl Fn(usize) -> U) -> [U; LANES] {
    let mut r = [U::default(); LANES];
    for (i, v) in r.iter_mut().enumerate() {
        *v = f(i);
    }
    r
}

macro_rules! wide_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Wide {
            type Output = Wide;
            #[inline(always)]
            fn $f(self, o: Wide) -> Wide {
                Wide(lanes::<i64>(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
wide_op!(Add, add, +);
wide_op!(Sub, sub, -);
wide_op!(Mul, mul, *);
wide_op!(BitAnd, bitand, &);
wide_op!(BitOr, bitor, |);

impl Shl<u32> for Wide {
    type Output = Wide;
    #[inline(always)]
    fn shl(self, s: u32) -> Wide {
        Wide(lanes::<i64>(|i| self.0[i] << s))
    }
}

impl Shr<u32> for Wide {
    type Output = Wide;
    #[inline(always)]
    fn shr(self, s: u32) -> Wide {
        Wide(lanes::<i64>(|i| self.0[i] >> s))
    }
}

impl BitOr for WideMask {
    type Output = WideMask;
    #[inline(always)]
    fn bitor(self, o: WideMask) -> WideMask {
        WideMask(lanes::<bool>(|i| self.0[i] | o.0[i]))
    }
}

impl BitAnd for WideMask {
    type Output = WideMask;
    #[inline(always)]
    fn bitand(self, o: WideMask) -> WideMask {
        WideMask(lanes::<bool>(|i| self.0[i] & o.0[i]))
    }
}

impl Mask for WideMask {}

macro_rules! wide_cmp {
    ($f:ident, $op:tt) => {
        #[inline(always)]
        fn $f(self, o: Wide) -> WideMask {
            WideMask(lanes::<bool>(|i| self.0[i] $op o.0[i]))
        }
    };
}

impl Lane for Wide {
    type Mask = WideMask;
    #[inline(always)]
    fn splat(v: i64) -> Wide {
        Wide([v; LANES])
    }
    #[inline(always)]
    fn vmin(self, o: Wide) -> Wide {
        Wide(lanes::<i64>(|i| Ord::min(self.0[i], o.0[i])))
    }
    #[inline(always)]
    fn vmax(self, o: Wide) -> Wide {
        Wide(lanes::<i64>(|i| Ord::max(self.0[i], o.0[i])))
    }
    wide_cmp!(lt, <);
    wide_cmp!(le, <=);
    wide_cmp!(gt, >);
    wide_cmp!(ge, >=);
    wide_cmp!(ne, !=);
    #[inline(always)]
    fn select(m: WideMask, a: Wide, b: Wide) -> Wide {
        Wide(lanes::<i64>(|i| if m.0[i] { a.0[i] } else { b.0[i] }))
    }
    #[inline(always)]
    fn shlv(self, by: Wide) -> Wide {
        Wide(lanes::<i64>(|i| self.0[i] << (by.0[i] & 63)))
    }
    #[inline(always)]
    fn shr_logical(self, s: u32) -> Wide {
        Wide(lanes::<i64>(|i| ((self.0[i] as u64) >> s) as i64))
    }
    #[inline(always)]
    unsafe fn gather(table: &[i64], idx: Wide) -> Wide {
        // SAFETY: the caller's contract, lane by lane.
        Wide(lanes::<i64>(|i| unsafe { i64::gather(table, idx.0[i]) }))
    }
    #[inline(always)]
    fn isqrt(self) -> Wide {
        Wide(lanes::<i64>(|i| (self.0[i] as f64).sqrt() as i64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isqrt_through_f64_is_the_integer_square_root_up_to_2_pow_52() {
        // The boundary cases of the argument in `Lane::isqrt`: squares and one below them,
        // near the top of the range, against the exact integer square root.
        for k in [1u64, 2, 3, 1 << 13, (1 << 26) - 2, (1 << 26) - 1] {
            for v in [k * k - 1, k * k, k * k + 1, (k + 1) * (k + 1) - 1] {
                if v < 1 << 52 {
                    assert_eq!(Lane::isqrt(v as i64) as u64, v.isqrt(), "v = {v}");
                    assert_eq!(Wide::splat(v as i64).isqrt().0[3] as u64, v.isqrt());
                }
            }
        }
        assert_eq!(
            Lane::isqrt((1i64 << 52) - 1),
            (((1u64 << 52) - 1).isqrt()) as i64
        );
    }

    #[test]
    fn wide_lanes_match_scalar_lanes() {
        let a = Wide([-9, -1, 0, 1, 2, 7, 1 << 40, -(1 << 40)]);
        let b = Wide([3, 3, -2, 1, 9, -7, 5, 6]);
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            assert_eq!((a * b + a - b).0[i], x * y + x - y);
            assert_eq!((a >> 2).0[i], x >> 2);
            assert_eq!(a.shr_logical(60).0[i], ((x as u64) >> 60) as i64);
            assert_eq!(a.vmin(b).0[i], x.min(y));
            assert_eq!(a.le(b).0[i], x <= y);
            assert_eq!(Wide::select(a.gt(b), a, b).0[i], x.max(y));
            assert_eq!(b.shlv(Wide::splat(3)).0[i], y << 3);
        }
        assert_eq!(a.lt(b).0.iter().filter(|&&m| m).count(), 4);
    }
}

/// [`LANES`] samples in one AVX-512 register: the lane type of the batch path on CPUs with
/// AVX-512 F, DQ, VL and BW. The block code is the same; only the instructions differ.
///
/// Safety contract: a value of this type may be made only inside a function compiled with
/// those features (`#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]`)
/// that runs only on a CPU that has them (`models::fast` checks at run time). Its methods
/// are `#[inline(always)]`, so that they become part of such a function.
#[cfg(target_arch = "x86_64")]
pub mod avx512 {
    use super::{Batch, LANES, Lane, Mask};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Mul, Shl, Shr, Sub};

    /// Eight `i64` lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct V(pub __m512i);

    /// Eight lane bits.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub struct M(pub u8);

    impl Default for V {
        #[inline(always)]
        fn default() -> V {
            V::splat(0)
        }
    }

    impl Batch for V {
        #[inline(always)]
        fn to_array(self) -> [i64; LANES] {
            // SAFETY: a plain reinterpretation of 64 bytes.
            unsafe { std::mem::transmute::<__m512i, [i64; LANES]>(self.0) }
        }
        #[inline(always)]
        fn from_array(a: [i64; LANES]) -> V {
            // SAFETY: a plain reinterpretation of 64 bytes.
            V(unsafe { std::mem::transmute::<[i64; LANES], __m512i>(a) })
        }
        #[inline(always)]
        unsafe fn load_strided(base: *const i64, stride: usize) -> V {
            let s = stride as i64;
            // SAFETY: the caller's contract; lane j reads `base[j * stride]`.
            unsafe {
                let idx = _mm512_setr_epi64(0, s, 2 * s, 3 * s, 4 * s, 5 * s, 6 * s, 7 * s);
                V(_mm512_i64gather_epi64::<8>(idx, base))
            }
        }
    }

    impl PartialEq for V {
        fn eq(&self, o: &V) -> bool {
            self.to_array() == o.to_array()
        }
    }
    impl Eq for V {}

    #[inline(always)]
    fn count(s: u32) -> __m128i {
        // SAFETY: SSE2, part of x86_64.
        unsafe { _mm_set_epi64x(0, s as i64) }
    }

    // SAFETY (every `unsafe` below): the intrinsics need AVX-512 F/DQ/VL/BW, which the
    // module's contract guarantees wherever a `V` exists.
    macro_rules! op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for V {
                type Output = V;
                #[inline(always)]
                fn $f(self, o: V) -> V {
                    V(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    op!(Add, add, _mm512_add_epi64);
    op!(Sub, sub, _mm512_sub_epi64);
    op!(Mul, mul, _mm512_mullo_epi64);
    op!(BitAnd, bitand, _mm512_and_si512);
    op!(BitOr, bitor, _mm512_or_si512);

    impl Shl<u32> for V {
        type Output = V;
        #[inline(always)]
        fn shl(self, s: u32) -> V {
            V(unsafe { _mm512_sll_epi64(self.0, count(s)) })
        }
    }

    impl Shr<u32> for V {
        type Output = V;
        #[inline(always)]
        fn shr(self, s: u32) -> V {
            V(unsafe { _mm512_sra_epi64(self.0, count(s)) })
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
            fn $f(self, o: V) -> M {
                M(unsafe { $intr(self.0, o.0) })
            }
        };
    }

    impl Lane for V {
        type Mask = M;
        #[inline(always)]
        fn splat(v: i64) -> V {
            V(unsafe { _mm512_set1_epi64(v) })
        }
        #[inline(always)]
        fn vmin(self, o: V) -> V {
            V(unsafe { _mm512_min_epi64(self.0, o.0) })
        }
        #[inline(always)]
        fn vmax(self, o: V) -> V {
            V(unsafe { _mm512_max_epi64(self.0, o.0) })
        }
        cmp!(lt, _mm512_cmplt_epi64_mask);
        cmp!(le, _mm512_cmple_epi64_mask);
        cmp!(gt, _mm512_cmpgt_epi64_mask);
        cmp!(ge, _mm512_cmpge_epi64_mask);
        cmp!(ne, _mm512_cmpneq_epi64_mask);
        #[inline(always)]
        fn select(m: M, a: V, b: V) -> V {
            V(unsafe { _mm512_mask_blend_epi64(m.0, b.0, a.0) })
        }
        #[inline(always)]
        fn shlv(self, by: V) -> V {
            V(unsafe { _mm512_sllv_epi64(self.0, by.0) })
        }
        #[inline(always)]
        fn shr_logical(self, s: u32) -> V {
            V(unsafe { _mm512_srl_epi64(self.0, count(s)) })
        }
        #[inline(always)]
        unsafe fn gather(table: &[i64], i: V) -> V {
            debug_assert!(i.to_array().iter().all(|&k| (k as usize) < table.len()));
            // SAFETY: every index lies in the table (the caller's contract).
            V(unsafe { _mm512_i64gather_epi64::<8>(i.0, table.as_ptr()) })
        }
        #[inline(always)]
        fn isqrt(self) -> V {
            // The f64 route of `Lane::isqrt`, exact below 2^52.
            V(unsafe { _mm512_cvttpd_epi64(_mm512_sqrt_pd(_mm512_cvtepi64_pd(self.0))) })
        }
        #[inline(always)]
        fn ones(m: M) -> V {
            V(unsafe { _mm512_maskz_set1_epi64(m.0, 1) })
        }
    }
}
