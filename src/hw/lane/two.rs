//! The paired lane type (`Two<L>`: two lane values of `L` side by side, `2 LANES` samples):
//! every operation is `L`'s on each half, written next to each other, so that a path run on
//! `Two<L>` is two independent chains of the same block code interleaved instruction by
//! instruction. Why: the explog unit's path is one long dependency chain (a shift, a
//! compare or a multiply waits for the one before it), and the core's out-of-order window
//! holds little more than one batch of it; two chains side by side give it independent work
//! at every step, and each test of a design constant (a requantiser's shift, a table's
//! length) is made once for both halves.
//!
//! No arithmetic of its own: whatever `L` computes for one half, `Two<L>` computes for each
//! (the lane tests hold it against `L` on both halves). A `Two` of a vector lane type can be
//! made only where that type can (the contract on `avx512` and `avx2` in `lane.rs`), so
//! the module is `pub(crate)` like theirs.

use super::{Lane, Mask};
use std::ops::{Add, BitAnd, BitOr, Mul, Shl, Shr, Sub};

/// Two lane values (or two masks) of one type: the first half's samples, then the second's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Two<T>(pub T, pub T);

macro_rules! pairwise {
    ($tr:ident, $f:ident) => {
        impl<T: $tr<Output = T>> $tr for Two<T> {
            type Output = Two<T>;
            #[inline(always)]
            fn $f(self, o: Two<T>) -> Two<T> {
                Two(self.0.$f(o.0), self.1.$f(o.1))
            }
        }
    };
}
pairwise!(Add, add);
pairwise!(Sub, sub);
pairwise!(Mul, mul);
pairwise!(BitAnd, bitand);
pairwise!(BitOr, bitor);

impl<T: Shl<u32, Output = T>> Shl<u32> for Two<T> {
    type Output = Two<T>;
    #[inline(always)]
    fn shl(self, s: u32) -> Two<T> {
        Two(self.0 << s, self.1 << s)
    }
}

impl<T: Shr<u32, Output = T>> Shr<u32> for Two<T> {
    type Output = Two<T>;
    #[inline(always)]
    fn shr(self, s: u32) -> Two<T> {
        Two(self.0 >> s, self.1 >> s)
    }
}

impl<M: Mask> Mask for Two<M> {}

macro_rules! cmp {
    ($f:ident) => {
        #[inline(always)]
        fn $f(self, o: Two<L>) -> Two<L::Mask> {
            Two(self.0.$f(o.0), self.1.$f(o.1))
        }
    };
}

impl<L: Lane> Lane for Two<L> {
    type Mask = Two<L::Mask>;
    #[inline(always)]
    fn splat(v: i64) -> Two<L> {
        let s = L::splat(v);
        Two(s, s)
    }
    #[inline(always)]
    fn vmin(self, o: Two<L>) -> Two<L> {
        Two(self.0.vmin(o.0), self.1.vmin(o.1))
    }
    #[inline(always)]
    fn vmax(self, o: Two<L>) -> Two<L> {
        Two(self.0.vmax(o.0), self.1.vmax(o.1))
    }
    cmp!(lt);
    cmp!(le);
    cmp!(gt);
    cmp!(ge);
    cmp!(ne);
    #[inline(always)]
    fn select(m: Two<L::Mask>, a: Two<L>, b: Two<L>) -> Two<L> {
        Two(L::select(m.0, a.0, b.0), L::select(m.1, a.1, b.1))
    }
    #[inline(always)]
    fn shlv(self, by: Two<L>) -> Two<L> {
        Two(self.0.shlv(by.0), self.1.shlv(by.1))
    }
    #[inline(always)]
    fn shr_logical(self, s: u32) -> Two<L> {
        Two(self.0.shr_logical(s), self.1.shr_logical(s))
    }
    #[inline(always)]
    fn add_shr(self, c: i64, s: u32) -> Two<L> {
        Two(self.0.add_shr(c, s), self.1.add_shr(c, s))
    }
    /// Both halves' reads through [`Lane::gather2`]: the table's registers loaded once.
    #[inline(always)]
    unsafe fn gather(table: &[i64], i: Two<L>) -> Two<L> {
        // SAFETY: the caller's contract, for both halves.
        let (a, b) = unsafe { L::gather2(table, i.0, i.1) };
        Two(a, b)
    }
    #[inline(always)]
    unsafe fn gather_rows<const K: usize>(rows: &[[i64; K]], i: Two<L>) -> [Two<L>; K] {
        // SAFETY: the caller's contract, for both halves.
        let (a, b) = unsafe { (L::gather_rows(rows, i.0), L::gather_rows(rows, i.1)) };
        let mut out = [Two::default(); K];
        for (k, o) in out.iter_mut().enumerate() {
            *o = Two(a[k], b[k]);
        }
        out
    }
    #[inline(always)]
    fn isqrt(self) -> Two<L> {
        Two(self.0.isqrt(), self.1.isqrt())
    }
    #[inline(always)]
    fn floor_log2(self) -> Two<L> {
        Two(self.0.floor_log2(), self.1.floor_log2())
    }
    #[inline(always)]
    fn ones(m: Two<L::Mask>) -> Two<L> {
        Two(L::ones(m.0), L::ones(m.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::lane::{Batch, LANES, Wide};

    /// Every operation of `Two<L>` against `i64`, lane by lane on both halves, on edge
    /// values (both ends of `i64`, `i32`'s, zero, small shifts; `floor_log2` about powers
    /// of two up to `2^52`), and the table reads
    /// (`gather` through `gather2`) on every length about the permutes' edges and a ROM's.
    #[inline(always)]
    fn check<L: Batch>() {
        let edge = [
            0,
            1,
            -1,
            7,
            -9,
            i32::MAX as i64,
            i32::MIN as i64,
            1 << 40,
            -(1 << 40) - 3,
            i64::MAX,
            i64::MIN,
            (1 << 52) - 1,
            12345,
            -54321,
            2,
            63,
        ];
        let other: [i64; 2 * LANES] = std::array::from_fn(|k| edge[(k * 5 + 3) % edge.len()]);
        let two = |a: &[i64; 2 * LANES]| {
            let (lo, hi) = a.split_at(LANES);
            Two(
                L::from_array(lo.try_into().unwrap()),
                L::from_array(hi.try_into().unwrap()),
            )
        };
        let lanes = |t: Two<L>| -> Vec<i64> {
            let mut v = t.0.to_array().to_vec();
            v.extend(t.1.to_array());
            v
        };
        let (a, b) = (two(&edge), two(&other));
        let small = two(&other.map(|x| x.rem_euclid(64)));
        let s = 13;
        type Case<L> = (&'static str, Two<L>, fn(i64, i64) -> i64);
        let cases: [Case<L>; 15] = [
            ("+", a + b, i64::wrapping_add),
            ("-", a - b, i64::wrapping_sub),
            ("*", a * b, i64::wrapping_mul),
            ("&", a & b, |x, y| x & y),
            ("|", a | b, |x, y| x | y),
            ("<<", a << s, |x, _| x << 13),
            (">>", a >> s, |x, _| x >> 13),
            ("shr_logical", a.shr_logical(s), |x, _| {
                ((x as u64) >> 13) as i64
            }),
            ("add_shr", a.add_shr(-77, s), |x, _| {
                x.wrapping_add(-77) >> 13
            }),
            ("vmin", a.vmin(b), i64::min),
            ("vmax", a.vmax(b), i64::max),
            ("lt", Two::ones(a.lt(b)), |x, y| (x < y) as i64),
            ("le/ge", Two::ones(a.le(b)) + Two::ones(a.ge(b)), |x, y| {
                (x <= y) as i64 + (x >= y) as i64
            }),
            ("gt/ne", Two::select(a.gt(b) | a.ne(b), a, b), |x, y| {
                if x > y || x != y { x } else { y }
            }),
            ("select &", Two::select(a.gt(b) & a.ne(b), a, b), i64::max),
        ];
        for (name, got, f) in cases {
            for (k, g) in lanes(got).into_iter().enumerate() {
                assert_eq!(g, f(edge[k], other[k]), "{name} lane {k}");
            }
        }
        for (k, g) in lanes(b.shlv(small)).into_iter().enumerate() {
            assert_eq!(g, other[k] << other[k].rem_euclid(64), "shlv lane {k}");
        }
        let roots = two(&edge.map(|x| x & ((1 << 52) - 1))).isqrt();
        for (k, g) in lanes(roots).into_iter().enumerate() {
            assert_eq!(g as u64, ((edge[k] & ((1 << 52) - 1)) as u64).isqrt());
        }
        // floor_log2 on 1..2^52: powers of two, one either side of them, both ends.
        let logs: [i64; 2 * LANES] = [
            1,
            2,
            3,
            4,
            7,
            8,
            12345,
            (1 << 22) - 1,
            1 << 22,
            (1 << 31) - 1,
            1 << 31,
            (1 << 31) + 1,
            (1 << 51) - 1,
            1 << 51,
            (1 << 52) - 1,
            5,
        ];
        for (k, g) in lanes(two(&logs).floor_log2()).into_iter().enumerate() {
            assert_eq!(
                g,
                63 - logs[k].leading_zeros() as i64,
                "floor_log2 {}",
                logs[k]
            );
        }
        for len in (1..=40).chain([64, 65, 1002]) {
            let table: Vec<i64> = (0..len as i64).map(|k| k * -7919 + (k << 40)).collect();
            let idx: [i64; 2 * LANES] =
                std::array::from_fn(|j| [0, len - 1, (j * 7) % len][j % 3] as i64);
            // SAFETY: every index lies in 0..len.
            let g = unsafe { Two::<L>::gather(&table, two(&idx)) };
            for (k, g) in lanes(g).into_iter().enumerate() {
                assert_eq!(g, table[idx[k] as usize], "len {len} lane {k}");
            }
            let rows: Vec<[i64; 3]> = table.iter().map(|&w| [w, -w, w ^ 5]).collect();
            // SAFETY: as above.
            let r = unsafe { Two::<L>::gather_rows(&rows, two(&idx)) };
            for (f, field) in r.into_iter().enumerate() {
                for (k, g) in lanes(field).into_iter().enumerate() {
                    assert_eq!(g, rows[idx[k] as usize][f], "rows len {len} lane {k}");
                }
            }
        }
    }

    #[test]
    fn pairs_of_every_lane_type_match_scalar_lanes() {
        // `Wide` adds as `i64` does, which panics past either end in a debug build (the
        // vector lanes wrap, as the release build's `i64` does).
        if !cfg!(debug_assertions) {
            check::<Wide>();
        }
        #[cfg(target_arch = "x86_64")]
        {
            use crate::hw::lane::{avx2, avx512};
            use std::arch::is_x86_feature_detected as has;
            #[target_feature(enable = "avx2")]
            fn on_avx2() {
                check::<avx2::V<false>>();
            }
            #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
            fn on_avx512() {
                check::<avx512::V<false>>();
            }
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
}
