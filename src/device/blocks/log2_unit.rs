//! The explog unit's log2 block: `L = log2 c` for the clamped cosine `c` in `(0, 1]`.
//! Normalise `c = m 2^-k` with `m` in `[1, 2)` (a leading-zero count and a shift, done as a
//! logarithmic shifter), then `log2 m` from a segment table addressed by the top bits of
//! `m`'s fraction, evaluated in Horner form on the low bits (`seg_table`), and `L = log2 m - k`.
//!
//! ```text
//!   stage log_norm                       stage log_t          stage log_l
//!   d sQ1.fd --clamp[1 LSB, 1]--> c --[shift by 16,8,4,2,1 while below 2^fd]--> m uQ1.fd, k
//!                  d <= 0 --> back     m = 1.| seg (S bits) | r (fd - S bits) |
//!                  d > 1  --> clamped        |              '--> r ----+----------+
//!                                            '--[table]--> a, b, c     |          |
//!                                                 a,b --[t = a r + b]--+--> t --[l = t r + c]--> l sQ1.fl
//!                                                                           k --<<fl--(-)--> L sQ(ik).fl
//! ```
//!
//! Why this shape: the error that matters is absolute in `L` (the output moves by
//! `y ln2 n dL`, up to `n_max dL` near the peak), so `log2 m` is tabled on the uniform grid
//! of `m`, where a quadratic per segment of width `h` errs by at most `h^3 / (96 ln 2)`.
//! The table is repaired to be monotone across segments and octaves (`seg_table`), so `L`
//! is non-decreasing in `d`; `L <= 0` because `log2 1` is held at or below 0.

use crate::Result;
use crate::cost;
use crate::device::blocks::seg_table::{Seg, SegTable, Wrap};
use crate::hw::fixed_point::{Format, Overflow, Rounding};
use crate::hw::lane::Lane;

/// The block, compiled for its formats.
#[derive(Clone, Debug)]
pub struct Log2Unit {
    /// Fraction bits of `d` (and of `m`).
    fd: u32,
    /// 1.0 in `d`'s format.
    one: i64,
    /// Fraction bits of `r`: `fd - seg_bits`.
    fr: u32,
    /// Fraction bits of `l` and `L`.
    fl: u32,
    /// The normaliser's shifts, largest first (powers of two up to `fd`, then zeros).
    steps: [u32; 5],
    /// The shifts add up to at least `fd` (`fd < 32`), so that they normalise every `c`.
    whole: bool,
    pub table: SegTable,
}

/// What stage log_norm hands on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Norm<L: Lane> {
    /// The normalising shift: `c = m 2^-k`.
    pub k: L,
    /// The low bits of `m`: the Horner variable.
    pub r: L,
    /// The segment's coefficients.
    pub seg: Seg<L>,
    /// The segment index (the FastPipe register keeps it instead of the word).
    pub idx: L,
    /// `d <= 0`.
    pub back: L::Mask,
    /// `d > 1` was clamped to 1.
    pub clamped: L::Mask,
}

impl Log2Unit {
    /// `d` has `fd` fraction bits; `2^seg_bits` segments; `L` gets `fl` fraction bits (the
    /// table's grid two more). Both Horner steps round by `rounding`.
    pub fn new(
        fd: u32,
        seg_bits: u32,
        fl: u32,
        rounding: Rounding,
        ovf: Overflow,
    ) -> Result<Log2Unit> {
        let fr = fd - seg_bits;
        let table = SegTable::build(
            "log2",
            f64::log2,
            (1.0, 2.0),
            seg_bits,
            fr,
            fl + 2,
            Format::signed(1, fl),
            Wrap::PlusOne { one: 1 << fl },
            rounding,
            ovf,
        )?;
        let mut steps = [0; 5];
        let mut s = 16;
        let mut i = 0;
        while s > 0 {
            if s <= fd {
                steps[i] = s;
                i += 1;
            }
            s /= 2;
        }
        Ok(Log2Unit {
            fd,
            one: 1 << fd,
            fr,
            fl,
            steps,
            whole: steps.iter().sum::<u32>() >= fd,
            table,
        })
    }

    /// The format of `L`: enough integer bits for `-fd` (the smallest `c`, one LSB).
    pub fn l_format(fd: u32, fl: u32) -> Format {
        Format::signed(crate::device::config::bits_for(fd as u64), fl)
    }

    /// Stage log_norm: clamp, normalise, read the segment.
    #[inline(always)]
    pub fn norm<L: Lane>(&self, d: L) -> Norm<L> {
        let one = L::splat(self.one);
        let back = d.le(L::splat(0));
        let clamped = d.gt(one);
        // A back-facing d reads as one LSB: its output is killed, and the normaliser then
        // sees a value it handles like any other.
        let mut m = d.vmax(L::splat(1)).vmin(one);
        let mut k = L::splat(0);
        if self.whole {
            // The shifter's steps, taken largest first where `m` is still below `2^fd` by
            // at least the step, are the binary digits of `m`'s deficit `fd - floor(log2 m)`
            // (at most `fd`, which they cover): together one shift by that count, the
            // leading-zero count of the RTL's shifter computed at once (`Lane::floor_log2`:
            // in vector lanes three instructions where the steps took fifteen and a chain
            // of five compares). `tests::one_shift_is_the_shifter` holds it to the steps.
            k = L::splat(self.fd as i64) - m.floor_log2();
            m = m.shlv(k);
        } else {
            for &s in &self.steps {
                let small = m.lt(L::splat(1i64 << (self.fd + 1 - s)));
                m = L::select(small, m << s, m);
                k = k + L::select(small, L::splat(s as i64), L::splat(0));
            }
        }
        let seg_mask = (1i64 << self.table.layout.seg_bits) - 1;
        let idx = (m >> self.fr) & L::splat(seg_mask);
        Norm {
            k,
            r: m & L::splat((1i64 << self.fr) - 1),
            seg: self.table.read(idx),
            idx,
            back,
            clamped,
        }
    }

    /// The [`Norm`] of a register that kept `k`, `r` and the segment index (the flags are
    /// not needed after log_norm).
    #[inline(always)]
    pub fn reread<L: Lane>(&self, k: L, r: L, idx: L) -> Norm<L> {
        Norm {
            k,
            r,
            seg: self.table.read(idx),
            idx,
            ..Norm::default()
        }
    }

    /// Stage log_t: `t = a r + b`.
    #[inline(always)]
    pub fn step1<L: Lane>(&self, n: &Norm<L>, ev: &mut L) -> L {
        self.table.step1(&n.seg, n.r, ev)
    }

    /// Stage log_l: `l = t r + c`, `L = l - k`.
    #[inline(always)]
    pub fn step2<L: Lane>(&self, t: L, r: L, c: L, k: L, ev: &mut L) -> L {
        self.table.step2(t, r, c, ev) - (k << self.fl)
    }

    /// The three stages' area and delay: `(log_norm, log_t, log_l)`. log_norm is one path
    /// of segments, a cut (`CUT_LOG_NORM` bit `i`, `rtl_model/brdf_log2.v`) possible after
    /// each: the clamp (zero tests of `d`'s fraction and integer bits, a 3-way mux over
    /// `fd + 1` bits; its register holds `c` and `back`), each normaliser step largest
    /// first (a zero test of `m`'s top bits, a 2-way mux, `k + s`: `m`, `k`, `back`; its
    /// delay the placed one, `cost::T_NORM_STEP_NS`), and the table read. `L = l - k` is an
    /// adder on the integer bits.
    pub fn cost(&self) -> (cost::StageLogic, cost::StageLogic, cost::StageLogic) {
        let w = self.fd + 1;
        let k_bits = crate::device::config::bits_for(self.fd as u64);
        let clamp = cost::cmp_const(w)
            .beside(cost::cmp_const(w))
            .then(cost::mux(w, 3));
        // Each segment with its whole-unit correction on the UP5K (none elsewhere).
        let up5k = |b| cost::placed_on_up5k(b, cost::T_NORM_PLACED_UP5K_NS);
        let mut norm = vec![cost::Seg::new(up5k(clamp), w + 1)];
        for &s in self.steps.iter().filter(|s| **s > 0) {
            let logic = cost::cmp_const(s.min(w))
                .then(cost::mux(w, 2))
                .beside(cost::add(k_bits));
            let step = cost::Block {
                delay_ns: cost::T_NORM_STEP_NS,
                ..logic
            };
            norm.push(cost::Seg::new(up5k(step), w + k_bits + 1));
        }
        let (read, s1, s2) = self.table.cost();
        norm.push(cost::Seg::new(up5k(read), 0));
        let sub = cost::add(k_bits + 2);
        (
            cost::StageLogic::path(norm),
            cost::StageLogic::path(s1.to_vec()),
            cost::StageLogic::path(s2.to_vec()).then(sub),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The normaliser as one shift by the leading-zero count equals the RTL's shifter, step
    /// by step, on every `c` code of every `fd` up to 20 (and both ends of wider ones).
    #[test]
    fn one_shift_is_the_shifter() {
        let base = Log2Unit::new(14, 4, 16, Rounding::HalfUp, Overflow::Saturate).unwrap();
        for fd in 1..=31 {
            // The normaliser alone at this `fd` (the table's widths do not enter it).
            let mut u = base.clone();
            u.fd = fd;
            u.one = 1 << fd;
            u.fr = fd.min(u.fr);
            u.steps = [16, 8, 4, 2, 1].map(|s| if s <= fd { s } else { 0 });
            u.steps.sort_unstable_by(|a, b| b.cmp(a));
            u.whole = u.steps.iter().sum::<u32>() >= fd;
            assert!(u.whole, "fd {fd}: the steps cover it");
            let codes: Vec<i64> = if fd <= 20 {
                (-3..=(1i64 << fd) + 3).collect()
            } else {
                (1..64)
                    .chain((1i64 << fd) - 64..=(1i64 << fd) + 3)
                    .collect()
            };
            for d in codes {
                let got = u.norm(d);
                u.whole = false;
                let want = u.norm(d);
                u.whole = true;
                assert_eq!(
                    (got.k, got.r, got.idx),
                    (want.k, want.r, want.idx),
                    "fd {fd} d {d}"
                );
            }
        }
    }

    /// log_norm's segments are the RTL's CUT_LOG_NORM places (the clamp, each normaliser
    /// step, the read), and its estimate is the placed one: the teapot unit's (fd 19)
    /// placed alone between registers (nextpnr-ice40 0.4, seed 1, rtl_model of this
    /// change) reached 63.9 MHz on the HX8K and 22.1 MHz on the UP5K uncut, and 30.9 MHz
    /// on the UP5K with its five steps one sub-stage (docs/calibration.md, "log_norm").
    /// At 40 MHz on the UP5K it is cut, every sub-stage within the period.
    #[test]
    fn log_norm_segments_and_its_placed_delay() {
        use crate::cost::{Part, cuts};
        let u = Log2Unit::new(19, 4, 18, Rounding::Trunc, Overflow::Saturate).unwrap();
        let (norm, _, _) = u.cost();
        assert_eq!(norm.paths.len(), 1);
        assert_eq!(norm.paths[0].len(), 1 + 5 + 1, "clamp, 5 steps, read");
        let within = |est: f64, placed: f64| (est / placed - 1.0).abs() < 0.1;
        let whole = norm.block();
        assert!(within(Part::Hx8k.fmax_mhz(whole.delay_ns), 63.9));
        assert!(within(Part::Up5k.fmax_mhz(whole.delay_ns), 22.1));
        let steps = cost::chain(&norm.paths[0][1..6]);
        assert!(within(Part::Up5k.fmax_mhz(steps.delay_ns), 30.9));
        let st = [cuts::Stage {
            name: "log_norm",
            logic: norm.clone(),
            uncut: None,
        }];
        let cut = &cuts::choose(&st, 40.0, Part::Up5k).unwrap()[0];
        assert!(cut.depth >= 3, "{cut:?}");
        assert!(cut.masks[0] < 1 << 6, "no bit after the read");
        for p in cuts::sub_paths(&norm, cut, Part::Up5k) {
            assert!(p <= cuts::budget_ns(40.0, Part::Up5k));
        }
    }

    /// Against the f64 logarithm on every d code of a small format, and non-decreasing.
    #[test]
    fn close_to_log2_and_monotone_over_every_code() {
        let (fd, fl) = (14, 16);
        let u = Log2Unit::new(fd, 4, fl, Rounding::HalfUp, Overflow::Saturate).unwrap();
        let mut prev = i64::MIN;
        let mut worst = 0f64;
        for d in 1..=(1i64 << fd) {
            let n = u.norm(d);
            let mut ev = 0;
            let t = u.step1(&n, &mut ev);
            let l = u.step2(t, n.r, n.seg.c, n.k, &mut ev);
            assert_eq!(ev, 0, "no overflow at d = {d}");
            assert!(l >= prev, "falls at d = {d}");
            assert!(l <= 0);
            prev = l;
            let want = (d as f64 / (1i64 << fd) as f64).log2();
            worst = worst.max((l as f64 / (1i64 << fl) as f64 - want).abs());
        }
        // 16 segments: h^3 / (96 ln 2) = 3.67e-6, and about one LSB of rounding.
        assert!(worst < 3.67e-6 + 2.0 * (-(fl as f64)).exp2(), "{worst}");
        assert_eq!(u.norm(1i64 << fd).k, 0);
        assert!(u.norm(0i64).back && u.norm(-5i64).back);
        assert!(u.norm((1i64 << fd) + 1).clamped);
    }
}
