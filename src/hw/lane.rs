//! Lanes: the integer type a block's arithmetic is written over, so that each block exists
//! once and runs on one sample (`i64`, the reference and scalar models) or on [`LANES`]
//! samples side by side (the batch path).
//!
//! ```text
//!   block code (generic over L: Lane)
//!     |-- L = i64          one sample; a mask is a bool
//!     |-- L = avx512::V    LANES samples in one AVX-512 register; a mask is a k-register
//!     |                    byte (the AVX-512 kernel of `models::fast`)
//!     |-- L = avx2::V      LANES samples in two AVX2 registers; a mask is all-ones lanes
//!     |                    (the AVX2 kernel: the 64-bit operations AVX2 lacks built up)
//!     |-- L = Wide         LANES samples as plain arrays: the portable form of the same,
//!                          which any CPU runs. No kernel dispatches to it: on AVX-512 it
//!                          ran at a third of `avx512::V`; compiled for AVX2 it ran about
//!                          as fast as `avx2::V` (92 against 87 M samples/s on CPU time in
//!                          one run, issue 13), which is kept for its explicit, reviewable
//!                          instruction choice. The tests run the whole path through it
//!                          to hold the `Lane` contract against `i64`, lane for lane.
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
            use avx2::V;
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
            }
            let m = (va * vb).to_array();
            let sel = V::select(va.le(vb), va, vb).to_array();
            let (mn, mx) = (va.vmin(vb).to_array(), va.vmax(vb).to_array());
            let ones = (V::ones(va.ne(vb)) + V::ones(va.ge(vb))).to_array();
            let q = V::from_array(a.map(|x| x & ((1 << 52) - 1)))
                .isqrt()
                .to_array();
            let idx = V::from_array(b.map(|x| x.rem_euclid(8)));
            let table: Vec<i64> = (0..8).map(|k| 100 - k).collect();
            // SAFETY: every index lies in 0..8.
            let g = unsafe { V::gather(&table, idx) }.to_array();
            for i in 0..LANES {
                let (x, y) = (a[i], b[i]);
                assert_eq!(m[i], x.wrapping_mul(y), "{x} * {y}");
                assert_eq!((sel[i], mn[i], mx[i]), (x.min(y), x.min(y), x.max(y)));
                assert_eq!(ones[i], (x != y) as i64 + (x >= y) as i64);
                let v = x & ((1 << 52) - 1);
                assert_eq!(q[i] as u64, (v as u64).isqrt(), "isqrt {v}");
                assert_eq!(g[i], 100 - y.rem_euclid(8));
            }
        }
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

/// [`LANES`] samples in two AVX2 registers (lanes 0-3 and 4-7): the lane type of the AVX2
/// kernel. AVX2 lacks several of the 64-bit operations AVX-512 has; each is built from
/// AVX2 ones, exact on the whole `i64` range the blocks use:
///
/// ```text
///   a * b          lo(a) lo(b) + (hi(a) lo(b) + lo(a) hi(b)) << 32   (mod 2^64, as i64 *)
///   a >> s         ((a ^ m) >>logical s) ^ m, m = the sign of a      (arithmetic)
///   min, max       compare + blend
///   isqrt          v | 2^52's bits - 2^52 -> f64 (exact below 2^52), sqrt, truncate,
///                  + 2^52 -> its low bits are the integer
/// ```
///
/// A mask is one all-ones or all-zeros `i64` per lane, as the AVX2 compares give it.
///
/// Safety contract: as `avx512`'s, with AVX2: a value of this type may be made only inside
/// a function compiled with `#[target_feature(enable = "avx2")]` that runs only on a CPU
/// with AVX2 (`models::fast::Kernel` checks at run time). The methods are
/// `#[inline(always)]`, so that they become part of such a function.
#[cfg(target_arch = "x86_64")]
pub mod avx2 {
    use super::{Batch, LANES, Lane, Mask};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Mul, Shl, Shr, Sub};

    /// Eight `i64` lanes, four per register.
    #[derive(Clone, Copy, Debug)]
    pub struct V(pub [__m256i; 2]);

    /// Eight lane masks (all ones where set).
    #[derive(Clone, Copy, Debug)]
    pub struct M(pub [__m256i; 2]);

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

    impl Default for V {
        #[inline(always)]
        fn default() -> V {
            V::splat(0)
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

    impl PartialEq for V {
        fn eq(&self, o: &V) -> bool {
            array(self.0) == array(o.0)
        }
    }
    impl Eq for V {}

    impl PartialEq for M {
        fn eq(&self, o: &M) -> bool {
            array(self.0) == array(o.0)
        }
    }
    impl Eq for M {}

    impl Batch for V {
        #[inline(always)]
        fn to_array(self) -> [i64; LANES] {
            array(self.0)
        }
        #[inline(always)]
        fn from_array(a: [i64; LANES]) -> V {
            // SAFETY: a plain reinterpretation of 64 bytes.
            V(unsafe { std::mem::transmute::<[i64; LANES], [__m256i; 2]>(a) })
        }
        #[inline(always)]
        unsafe fn load_strided(base: *const i64, stride: usize) -> V {
            // Scalar loads into the lanes rather than AVX2 gathers: with twenty gathers per
            // batch (ten fields, two registers) the full path ran at 86-87 M samples/s on
            // CPU time, with these loads at 90-97 (issue 13, a loaded machine).
            // SAFETY: the caller's contract; lane j reads `base[j * stride]`.
            unsafe {
                let l = |j: usize| *base.add(j * stride);
                V([
                    _mm256_setr_epi64x(l(0), l(1), l(2), l(3)),
                    _mm256_setr_epi64x(l(4), l(5), l(6), l(7)),
                ])
            }
        }
    }

    #[inline(always)]
    fn count(s: u32) -> __m128i {
        // SAFETY: SSE2, part of x86_64.
        unsafe { _mm_set_epi64x(0, s as i64) }
    }

    macro_rules! op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for V {
                type Output = V;
                #[inline(always)]
                fn $f(self, o: V) -> V {
                    V(both!(self.0, o.0, |x, y| $intr(x, y)))
                }
            }
        };
    }
    op!(Add, add, _mm256_add_epi64);
    op!(Sub, sub, _mm256_sub_epi64);
    op!(BitAnd, bitand, _mm256_and_si256);
    op!(BitOr, bitor, _mm256_or_si256);

    impl Mul for V {
        type Output = V;
        /// The low 64 bits of the product, from three 32 x 32 -> 64 multiplies (AVX2 has
        /// no 64-bit multiply): `hi(a) hi(b)` only reaches the bits above 64.
        #[inline(always)]
        fn mul(self, o: V) -> V {
            V(both!(self.0, o.0, |a, b| {
                let lo = _mm256_mul_epu32(a, b);
                let cross = _mm256_add_epi64(
                    _mm256_mul_epu32(_mm256_srli_epi64::<32>(a), b),
                    _mm256_mul_epu32(a, _mm256_srli_epi64::<32>(b)),
                );
                _mm256_add_epi64(lo, _mm256_slli_epi64::<32>(cross))
            }))
        }
    }

    impl Shl<u32> for V {
        type Output = V;
        #[inline(always)]
        fn shl(self, s: u32) -> V {
            let c = count(s);
            V(each!(self.0, |x| _mm256_sll_epi64(x, c)))
        }
    }

    impl Shr<u32> for V {
        type Output = V;
        /// Arithmetic: AVX2 shifts 64-bit lanes only logically, so the sign is folded in
        /// and out with an xor (`!x >> s` logical is `!(x >> s)` arithmetic for `x < 0`).
        #[inline(always)]
        fn shr(self, s: u32) -> V {
            let c = count(s);
            V(each!(self.0, |x| {
                let m = _mm256_cmpgt_epi64(_mm256_setzero_si256(), x);
                _mm256_xor_si256(_mm256_srl_epi64(_mm256_xor_si256(x, m), c), m)
            }))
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

    /// `!m` lane by lane.
    #[inline(always)]
    fn not(m: [__m256i; 2]) -> [__m256i; 2] {
        each!(m, |x| _mm256_xor_si256(x, _mm256_set1_epi64x(-1)))
    }

    impl Lane for V {
        type Mask = M;
        #[inline(always)]
        fn splat(v: i64) -> V {
            V(unsafe { [_mm256_set1_epi64x(v); 2] })
        }
        #[inline(always)]
        fn vmin(self, o: V) -> V {
            V(both!(self.0, o.0, |a, b| _mm256_blendv_epi8(
                a,
                b,
                _mm256_cmpgt_epi64(a, b)
            )))
        }
        #[inline(always)]
        fn vmax(self, o: V) -> V {
            V(both!(self.0, o.0, |a, b| _mm256_blendv_epi8(
                b,
                a,
                _mm256_cmpgt_epi64(a, b)
            )))
        }
        #[inline(always)]
        fn lt(self, o: V) -> M {
            M(both!(self.0, o.0, |a, b| _mm256_cmpgt_epi64(b, a)))
        }
        #[inline(always)]
        fn le(self, o: V) -> M {
            M(not(self.gt(o).0))
        }
        #[inline(always)]
        fn gt(self, o: V) -> M {
            M(both!(self.0, o.0, |a, b| _mm256_cmpgt_epi64(a, b)))
        }
        #[inline(always)]
        fn ge(self, o: V) -> M {
            M(not(self.lt(o).0))
        }
        #[inline(always)]
        fn ne(self, o: V) -> M {
            M(not(both!(self.0, o.0, |a, b| _mm256_cmpeq_epi64(a, b))))
        }
        #[inline(always)]
        fn select(m: M, a: V, b: V) -> V {
            // SAFETY: as above.
            unsafe {
                V([
                    _mm256_blendv_epi8(b.0[0], a.0[0], m.0[0]),
                    _mm256_blendv_epi8(b.0[1], a.0[1], m.0[1]),
                ])
            }
        }
        #[inline(always)]
        fn shlv(self, by: V) -> V {
            V(both!(self.0, by.0, |x, y| _mm256_sllv_epi64(x, y)))
        }
        #[inline(always)]
        fn shr_logical(self, s: u32) -> V {
            let c = count(s);
            V(each!(self.0, |x| _mm256_srl_epi64(x, c)))
        }
        #[inline(always)]
        unsafe fn gather(table: &[i64], i: V) -> V {
            debug_assert!(i.to_array().iter().all(|&k| (k as usize) < table.len()));
            // SAFETY: every index lies in the table (the caller's contract).
            V(each!(i.0, |x| _mm256_i64gather_epi64::<8>(
                table.as_ptr(),
                x
            )))
        }
        #[inline(always)]
        fn isqrt(self) -> V {
            // The f64 route of `Lane::isqrt`, exact below 2^52, with the conversions done
            // through the bits of 2^52 (AVX2 has no 64-bit integer <-> f64 conversion).
            V(each!(self.0, |x| {
                let magic = _mm256_set1_epi64x(TWO52_BITS);
                let two52 = _mm256_castsi256_pd(magic);
                let f = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(x, magic)), two52);
                let r = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(
                    _mm256_sqrt_pd(f),
                );
                _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(r, two52)), magic)
            }))
        }
        #[inline(always)]
        fn ones(m: M) -> V {
            V(each!(m.0, |x| _mm256_srli_epi64::<63>(x)))
        }
    }
}
