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
//!     |-- L = two::Two<L>  two lane values of any of these side by side (2 LANES samples,
//!     |                    two chains interleaved: the explog unit's batch path)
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
//!
//! The vector lane types are the crate's own (their operators run instructions the CPU
//! may lack, so only code that checked the CPU may make them); from outside they do not
//! exist:
//!
//! ```compile_fail
//! let v = <chebrdf::hw::lane::avx2::V as chebrdf::hw::lane::Lane>::splat(1);
//! ```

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
    /// `(self + c) >> s`, the add wrapping, the shift arithmetic: a rounding requantiser's
    /// bias and shift, which a lane type may do in fewer instructions together.
    #[inline(always)]
    fn add_shr(self, c: i64, s: u32) -> Self {
        (self + Self::splat(c)) >> s
    }
    /// `table[i]` for each lane's index `i`, without a bounds check (the vector lanes read
    /// by register permutes or unchecked loads, whichever is faster for the table's length).
    ///
    /// # Safety
    ///
    /// Every lane's index must lie in `0..table.len()` (checked in debug builds).
    unsafe fn gather(table: &[i64], i: Self) -> Self;
    /// [`Lane::gather`] of two index values from one table (the two halves of a
    /// [`two::Two`]), which a lane type may do with the table's registers loaded once.
    ///
    /// # Safety
    ///
    /// As [`Lane::gather`]'s, for both.
    #[inline(always)]
    unsafe fn gather2(table: &[i64], i: Self, j: Self) -> (Self, Self) {
        // SAFETY: the caller's contract.
        unsafe { (Self::gather(table, i), Self::gather(table, j)) }
    }
    /// Row `i` of a table of records for each lane's index `i`, field by field: element
    /// `k` holds `rows[i][k]` in every lane (a ROM word, a segment's coefficients), without a
    /// bounds check. One read of the whole record: the vector lanes load each lane's row
    /// and transpose the rows into fields in registers, where a read field by field would
    /// repeat the index extraction and the loads once per field (`K <= 8`).
    ///
    /// # Safety
    ///
    /// Every lane's index must lie in `0..rows.len()` (checked in debug builds).
    unsafe fn gather_rows<const K: usize>(rows: &[[i64; K]], i: Self) -> [Self; K];
    /// `floor(sqrt(v))` of `0 <= v < 2^52`.
    ///
    /// Through the f64 square root: below `2^52` an integer and its correctly rounded square
    /// root are exact in f64, and the root never rounds up to the next integer (the distance
    /// from `sqrt(v)` to the next integer `k` is at least `1/(2k) > 2^-27`, more than half an
    /// ulp of a value below `2^26`), so truncating it is the integer square root.
    fn isqrt(self) -> Self;
    /// `floor(log2(v))` of `1 <= v < 2^52`: the position of the leading one (a normaliser's
    /// leading-zero count, `63 - lzcnt`).
    ///
    /// The vector lanes read it from the exponent of `v` as an f64, exact below `2^53` (no
    /// rounding can carry into the next power of two).
    fn floor_log2(self) -> Self;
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
    unsafe fn gather_rows<const K: usize>(rows: &[[i64; K]], i: i64) -> [i64; K] {
        debug_assert!((i as usize) < rows.len());
        // SAFETY: the caller's contract.
        unsafe { *rows.get_unchecked(i as usize) }
    }
    #[inline(always)]
    fn isqrt(self) -> i64 {
        debug_assert!((0..1 << 52).contains(&self));
        (self as f64).sqrt() as i64
    }
    #[inline(always)]
    fn floor_log2(self) -> i64 {
        debug_assert!((1..1 << 52).contains(&self));
        63 - self.leading_zeros() as i64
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

    /// Two neighbouring fields at once: `(base[j * stride], base[j * stride + 1])` for lane
    /// `j`, which a lane type may load as pairs and split (fewer instructions than two
    /// fields apart).
    ///
    /// # Safety
    ///
    /// `base.add(j * stride)` and the `i64` after it must be readable for every `j < LANES`.
    #[inline(always)]
    unsafe fn load_pair_strided(base: *const i64, stride: usize) -> (Self, Self) {
        // SAFETY: the caller's contract.
        unsafe {
            (
                Self::load_strided(base, stride),
                Self::load_strided(base.add(1), stride),
            )
        }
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
    unsafe fn gather_rows<const K: usize>(rows: &[[i64; K]], idx: Wide) -> [Wide; K] {
        let mut out = [Wide::default(); K];
        for (j, &i) in idx.0.iter().enumerate() {
            // SAFETY: the caller's contract, lane by lane.
            let row = unsafe { i64::gather_rows(rows, i) };
            for (o, v) in out.iter_mut().zip(row) {
                o.0[j] = v;
            }
        }
        out
    }
    #[inline(always)]
    fn isqrt(self) -> Wide {
        Wide(lanes::<i64>(|i| (self.0[i] as f64).sqrt() as i64))
    }
    #[inline(always)]
    fn floor_log2(self) -> Wide {
        Wide(lanes::<i64>(|i| self.0[i].floor_log2()))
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

    /// `gather_rows` on every lane type the CPU has, rows of 1 to 8 words, the table's first
    /// and last rows among those read, against indexing.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn row_reads_match_indexing() {
        #[inline(always)]
        fn check<L: Batch, const K: usize>() {
            let rows: Vec<[i64; K]> = (0..37i64)
                .map(|r| std::array::from_fn(|k| r * 1000 + k as i64 - (r << 40)))
                .collect();
            for s in 0..37 {
                let idx: [i64; LANES] =
                    std::array::from_fn(|j| [0, 36, s, (s * 7 + j as i64) % 37][j % 4]);
                // SAFETY: every index lies in 0..37.
                let got = unsafe { L::gather_rows(&rows, L::from_array(idx)) };
                for (k, f) in got.iter().enumerate() {
                    for (j, v) in f.to_array().into_iter().enumerate() {
                        assert_eq!(v, rows[idx[j] as usize][k], "K {K} field {k} lane {j}");
                    }
                }
            }
        }
        #[inline(always)]
        fn all<L: Batch>() {
            check::<L, 1>();
            check::<L, 2>();
            check::<L, 3>();
            check::<L, 4>();
            check::<L, 5>();
            check::<L, 7>();
            check::<L, 8>();
        }
        #[target_feature(enable = "avx2")]
        fn on_avx2() {
            all::<avx2::V<false>>();
        }
        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
        fn on_avx512() {
            all::<avx512::V<true>>();
        }
        all::<Wide>();
        use std::arch::is_x86_feature_detected as has;
        if has!("avx2") {
            // SAFETY: the CPU has AVX2.
            unsafe { on_avx2() };
        }
        if has!("avx512f") && has!("avx512dq") && has!("avx512vl") && has!("avx512bw") {
            // SAFETY: the CPU has AVX-512 F, DQ, VL and BW.
            unsafe { on_avx512() };
        }
    }
}

/// The count operand of the vector lanes' shifts of every lane by one count (`vpsllq`,
/// `vpsrlq`, `vpsraq` with an xmm count).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn shift_count(s: u32) -> std::arch::x86_64::__m128i {
    // SAFETY: SSE2, part of x86_64.
    unsafe { std::arch::x86_64::_mm_set_epi64x(0, s as i64) }
}

/// `impl $tr for V<N>` of a vector lane type (`avx512`, `avx2`): the operator `$f` as `$e`
/// over the two operands' registers `$a`, `$b`.
#[cfg(target_arch = "x86_64")]
macro_rules! vector_op {
    ($tr:ident, $f:ident, |$a:ident, $b:ident| $e:expr) => {
        impl<const N: bool> $tr for V<N> {
            type Output = V<N>;
            #[inline(always)]
            fn $f(self, o: V<N>) -> V<N> {
                let ($a, $b) = (self.0, o.0);
                V::<N>($e)
            }
        }
    };
}

/// [`LANES`] samples in one AVX-512 register: the lane type of the batch path on CPUs with
/// AVX-512 F, DQ, VL and BW. The block code is the same; only the instructions differ.
///
/// Safety contract: a value of this type may be made only inside a function compiled with
/// those features (`#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]`)
/// that runs only on a CPU that has them (`models::fast` checks at run time). Its methods
/// are `#[inline(always)]`, so that they become part of such a function.
///
/// The contract cannot be written in the types (`Lane`'s operators are safe trait methods),
/// so the module is `pub(crate)` and its types' fields are private: no code outside the
/// crate can make a value of them, and inside it only `models::fast`'s
/// `#[target_feature]` functions do, behind the run-time check of `models::fast::Kernel`.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;

/// [`LANES`] samples in two AVX2 registers (lanes 0-3 and 4-7): the lane type of the AVX2
/// kernel. AVX2 lacks several of the 64-bit operations AVX-512 has; each is built from
/// AVX2 ones, exact on the whole `i64` range the blocks use:
///
/// ```text
///   a * b          lo(a) lo(b) + (hi(a) lo(b) + lo(a) hi(b)) << 32   (mod 2^64, as i64 *)
///   a >> s         ((a + 2^63) >>logical s) - 2^(63-s)   (arithmetic: the sign bit flipped
///                  makes the order unsigned; the bias shifts out exactly, 2^s divides 2^63)
///   (a + c) >> s   the same with the two adds one: (a + (c + 2^63)) >>logical s - 2^(63-s)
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
/// `#[inline(always)]`, so that they become part of such a function. `pub(crate)`, its
/// fields private, for the reason given on `avx512`.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;

/// Two lane values side by side (`Two<L>`), two chains of the same block code interleaved.
pub(crate) mod two;
