//! A segment table and its Horner evaluator: the explog unit's log2 and exp2 blocks are each
//! one of these behind their own address logic. The table holds, per segment, the three
//! coefficients of a quadratic in the segment's local variable `r` (the low bits of the
//! address word); the evaluator is the paper's Horner form, `y = (a r + b) r + c`, with the
//! same requantiser after each step.
//!
//! ```text
//!   index --[table: a | b | c]--> a, b, c              (read in the stage before step 1)
//!   step 1:  a --*--(+)--[requantize to t]--> t         t = a r + b     sQ(it).ft
//!            r --/   |                                  (ft >= fc: see SegTable::build)
//!            b -<<fr-+
//!   step 2:  t --*--(+)--[requantize to y]--> y         y = t r + c     the table's y format
//!            r --/   |
//!            c -<<(fr + ft - fc)-+
//! ```
//!
//! Building a table: the float fit (`coeffs::segments`, Chebyshev nodes on each segment) is
//! rounded to the coefficient grid (`fc` fraction bits), and then repaired so that the
//! function the datapath computes is non-decreasing over every code: each segment's last
//! value must not exceed the next segment's first (and the last segment's, a bound the
//! caller sets from the first: `2^f` wraps to twice itself, `log2 m` to itself plus one).
//! Where it would, the earlier segment's `c` is lowered one grid step at a time. The repair
//! and the check both run the block's own arithmetic on every `r` code.

use crate::cost;
use crate::device::blocks::horner;
use crate::device::coeffs::segments;
use crate::hw::fixed_point::{Format, Overflow, Requant, Rounding, bits_of, quantize_f64};
use crate::hw::lane::Lane;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Mutex;

/// One segment's coefficients, in lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Seg<L: Lane> {
    pub a: L,
    pub b: L,
    pub c: L,
}

/// The layout of a table's words and the formats of its steps (for docs, export, cost).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegLayout {
    /// `log2` of the segment count: the index is that many top bits of the address word.
    pub seg_bits: u32,
    /// Fraction bits of the local variable `r`.
    pub fr: u32,
    /// The coefficients' grid (fraction bits of a, b, c).
    pub fc: u32,
    /// Stored widths of `a`, `b`, `c` (two's complement, just wide enough for the table's
    /// codes: the small `a` of a fine table takes few bits).
    pub w_a: u32,
    pub w_b: u32,
    pub w_c: u32,
    /// Horner's first step, on a grid at least as fine as the coefficients': fine enough
    /// that its rounding step, times `r < 1`, stays below what one `r` code adds to `y`
    /// (else `y` can fall by a code where `t` rounds down: see [`SegTable::build`]).
    pub t: Format,
    /// Horner's second step, the table's output.
    pub y: Format,
}

impl SegLayout {
    /// Bits of one word, `a | b | c`.
    pub fn word_bits(&self) -> u32 {
        self.w_a + self.w_b + self.w_c
    }
}

/// What the caller knows about the function beyond the last segment, for the monotone
/// repair.
#[derive(Clone, Copy, Debug)]
pub enum Wrap {
    /// `log2 m`: the next octave starts at the first value plus `one` (1.0 on the y grid);
    /// the first value must not exceed `0` (so that `log2 1 <= 0`).
    PlusOne { one: i64 },
    /// `2^f`: the next integer starts at twice the first value.
    Double,
}

/// A quantised segment table and its two Horner steps.
#[derive(Clone, Debug)]
pub struct SegTable {
    pub layout: SegLayout,
    /// Word `i` is `[a, b, c]` of segment `i`, as codes on the `fc` grid.
    pub words: Vec<[i64; 3]>,
    /// The float fit the words were rounded from.
    pub fit: Vec<[f64; 3]>,
    /// The words field by field, what the read port gathers from.
    columns: [Vec<i64>; 3],
    t: Requant,
    y: Requant,
    /// The steps' rounding and overflow modes (the cost reads them).
    rounding: Rounding,
    ovf: Overflow,
}

impl SegTable {
    /// Fits `g` on `[lo, hi)` with `2^seg_bits` segments, rounds to `fc` fraction bits and
    /// repairs the table to be monotone (see the module docs); `name` names it in errors.
    ///
    /// `t` keeps `max(fc, fr + seg_bits + 1)` fraction bits. Step 2 is `t r + c` with `t`
    /// falling in `r` (a concave table) or rising, and `t`'s rounding moves `t r` by up to
    /// one `t` grid step while one `r` code moves the exact value by `g' h 2^-fr`; both tables
    /// have `g' h >= 2^-(seg_bits + 1)` over the unit interval (`log2` on `[1, 2)`: `h / (2 ln
    /// 2)`; `2^f`: `h ln 2`), so a `t` grid below `2^-(fr + seg_bits + 1)` keeps every step
    /// non-decreasing. Seen without it: log_frac 20 fell by one code inside a segment.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        name: &str,
        g: impl Fn(f64) -> f64,
        (lo, hi): (f64, f64),
        seg_bits: u32,
        fr: u32,
        fc: u32,
        y: Format,
        wrap: Wrap,
        rounding: Rounding,
        ovf: Overflow,
    ) -> Result<SegTable> {
        let fit = segments::fit(&g, lo, hi, 1 << seg_bits);
        let grid = Format::signed(12, fc);
        let mut words = Vec::with_capacity(fit.len());
        for q in &fit {
            let w = q.map(|v| quantize_f64(v, grid, Rounding::HalfEven));
            match w {
                [Some(a), Some(b), Some(c)] => words.push([a, b, c]),
                _ => {
                    return Err(Error::Config(format!(
                        "the {name} table's coefficients do not fit a 12-integer-bit grid"
                    )));
                }
            }
        }
        // `t = a r + b` over r in [0, 1): between b and a + b.
        let t_max = words
            .iter()
            .map(|w| (w[1].abs()).max((w[0] + w[1]).abs()) as f64)
            .fold(0.0, f64::max)
            * (-(fc as f64)).exp2();
        let ft = fc.max(fr + seg_bits + 1);
        let t = Format::signed(bits_of(t_max + 2.0 * (-(fc as f64)).exp2()) - 1, ft);
        let mut table = SegTable {
            layout: SegLayout {
                seg_bits,
                fr,
                fc,
                w_a: 0,
                w_b: 0,
                w_c: 0,
                t,
                y,
            },
            words,
            fit,
            columns: Default::default(),
            t: Requant::new(fc + fr, t, rounding, ovf),
            y: Requant::new(ft + fr, y, rounding, ovf),
            rounding,
            ovf,
        };
        table.repair(name, wrap)?;
        table.check_monotone(name)?;
        table.finish();
        Ok(table)
    }

    /// Sets the stored widths and the read port's columns from the final words.
    fn finish(&mut self) {
        let width = |k: usize| {
            self.words
                .iter()
                .map(|w| bits_of(w[k].abs() as f64))
                .max()
                .unwrap_or(1)
        };
        self.layout.w_a = width(0);
        self.layout.w_b = width(1);
        self.layout.w_c = width(2);
        self.columns = std::array::from_fn(|k| self.words.iter().map(|w| w[k]).collect());
    }

    /// The largest `r` code.
    fn r_max(&self) -> i64 {
        (1i64 << self.layout.fr) - 1
    }

    /// Segment `i` at local code `r`, through both Horner steps.
    pub fn value(&self, i: usize, r: i64) -> i64 {
        let [a, b, c] = self.words[i];
        let s = Seg { a, b, c };
        let mut ev = 0;
        let t = self.step1(&s, r, &mut ev);
        self.step2(t, r, c, &mut ev)
    }

    fn repair(&mut self, name: &str, wrap: Wrap) -> Result<()> {
        let last = self.words.len() - 1;
        let r_max = self.r_max();
        for _ in 0..64 {
            let mut changed = false;
            if let Wrap::PlusOne { .. } = wrap {
                while self.value(0, 0) > 0 {
                    self.words[0][2] -= 1;
                    changed = true;
                }
            }
            for i in (0..=last).rev() {
                let limit = if i == last {
                    match wrap {
                        Wrap::PlusOne { one } => self.value(0, 0) + one,
                        Wrap::Double => 2 * self.value(0, 0),
                    }
                } else {
                    self.value(i + 1, 0)
                };
                let mut steps = 0;
                while self.value(i, r_max) > limit {
                    self.words[i][2] -= 1;
                    changed = true;
                    steps += 1;
                    if steps > 1 << 16 {
                        return Err(Error::Config(format!(
                            "the {name} table cannot be made monotone at segment {i}: widen its fraction bits"
                        )));
                    }
                }
            }
            if !changed {
                return Ok(());
            }
        }
        Err(Error::Config(format!(
            "the {name} table's monotone repair did not settle: widen its fraction bits"
        )))
    }

    /// Every segment non-decreasing over every `r` code (the boundaries were repaired).
    /// The walk is `2^fr` codes a segment (millions at a wide `d`), and a search builds the
    /// same table for many points (`chebrdf design` moves one axis at a time; the log table
    /// does not depend on the exp table's widths, nor either on the front end's): so the
    /// verdict is kept per table, keyed by everything `value` reads (the words, the layout,
    /// both requantisers, written out exactly by `Debug`) and the name its error carries.
    fn check_monotone(&self, name: &str) -> Result<()> {
        type Seen = Mutex<Option<HashMap<String, std::result::Result<(), String>>>>;
        /// Entries kept before the memo starts over (each a table's words as text).
        const KEEP: usize = 4096;
        static SEEN: Seen = Mutex::new(None);
        let key = format!(
            "{name} {:?} {:?} {:?} {:?}",
            self.words, self.layout, self.t, self.y
        );
        if let Some(v) = SEEN
            .lock()
            .expect("not poisoned")
            .as_ref()
            .and_then(|h| h.get(&key))
        {
            return v.clone().map_err(Error::Config);
        }
        let v = self.walk_monotone(name);
        let mut m = SEEN.lock().expect("not poisoned");
        let h = m.get_or_insert_with(HashMap::new);
        if h.len() >= KEEP {
            h.clear();
        }
        h.insert(key, v.clone());
        v.map_err(Error::Config)
    }

    /// [`Self::check_monotone`]'s walk: every segment, every `r` code; the error's text.
    fn walk_monotone(&self, name: &str) -> std::result::Result<(), String> {
        for i in 0..self.words.len() {
            let mut prev = self.value(i, 0);
            for r in 1..=self.r_max() {
                let v = self.value(i, r);
                if v < prev {
                    return Err(format!(
                        "the {name} table falls inside segment {i} (at r code {r}): its quadratic is not monotone at these widths; widen its fraction bits"
                    ));
                }
                prev = v;
            }
        }
        Ok(())
    }

    /// The coefficients of segment `idx`, lane by lane (`0 <= idx < segments`). Field by
    /// field (`Lane::gather`), not a row at a time (`Lane::gather_rows`, the ROM's read): the
    /// index comes out of the long chain of arithmetic before it and the product after it
    /// waits for the read, so its latency counts; a small table is read by register
    /// permutes in AVX-512 lanes, a few cycles, where loading and transposing rows took
    /// about 20 (the explog kernel ran at two thirds of its speed that way).
    #[inline(always)]
    pub fn read<L: Lane>(&self, idx: L) -> Seg<L> {
        // SAFETY: the callers form `idx` from `seg_bits` bits, so it lies in 0..segments.
        unsafe {
            Seg {
                a: L::gather(&self.columns[0], idx),
                b: L::gather(&self.columns[1], idx),
                c: L::gather(&self.columns[2], idx),
            }
        }
    }

    /// Step 1: `t = a r + b`.
    #[inline(always)]
    pub fn step1<L: Lane>(&self, s: &Seg<L>, r: L, ev: &mut L) -> L {
        horner::mac(&self.t, s.a, r, s.b, self.layout.fr, ev)
    }

    /// Step 2: `y = t r + c` (`c` brought to `t`'s grid).
    #[inline(always)]
    pub fn step2<L: Lane>(&self, t: L, r: L, c: L, ev: &mut L) -> L {
        let l = &self.layout;
        horner::mac(&self.y, t, r, c << (l.t.frac_bits - l.fc), l.fr, ev)
    }

    /// The table's read port (a registered ROM: LUTs up to 64 words, as Yosys places it)
    /// and the two Horner steps, `(read, step1, step2)`.
    ///
    /// Each step is two segments (a cut, `CUT_LOG_T` and the like, goes between them): the
    /// product, then the addend and the requantisation.
    pub fn cost(&self) -> (cost::Block, [cost::Seg; 2], [cost::Seg; 2]) {
        use cost::Seg;
        let (sat, r) = (self.ovf == Overflow::Saturate, self.rounding);
        let l = &self.layout;
        let read = cost::rom(self.words.len() as u64, l.word_bits()).1;
        let wr = cost::Operand::unsigned(l.fr);
        let p1 = l.w_a + l.fr + 1;
        let (mut m1, a1) = cost::macc_split(
            cost::Operand::signed(l.w_a),
            wr,
            1,
            p1.max(l.w_b + l.fr) + 1,
        );
        // On the UP5K a cut after a product of two SB_MAC16 holds the slices apart
        // (`brdf_seg_step`'s CUT bit 8): their sum starts the next segment.
        let sum1 = cost::slices_apart(&mut m1, l.w_a, l.fr + 1);
        let s1 = [
            Seg::new(m1, p1 + l.w_b),
            Seg::new(
                sum1.then(a1)
                    .then(cost::requantize(p1 + 1, l.fr as i32, l.t, r, sat)),
                l.t.width(),
            ),
        ];
        let p2 = l.t.width() + l.fr + 1;
        let shift2 = (l.t.frac_bits + l.fr) as i32 - l.y.frac_bits as i32;
        let (mut m2, a2) = cost::macc_split(l.t.into(), wr, 1, p2.max(l.w_c + l.fr) + 1);
        let sum2 = cost::slices_apart(&mut m2, l.t.width(), l.fr + 1);
        let s2 = [
            Seg::new(m2, p2 + l.w_c),
            Seg::new(
                sum2.then(a2)
                    .then(cost::requantize(p2 + 1, shift2, l.y, r, sat)),
                l.y.width(),
            ),
        ];
        (read, s1, s2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The log2 table of a 14-bit `d`, 16 segments, 12 fraction bits.
    fn table() -> SegTable {
        SegTable::build(
            "log2",
            f64::log2,
            (1.0, 2.0),
            4,
            10,
            14,
            Format::signed(1, 12),
            Wrap::PlusOne { one: 1 << 12 },
            Rounding::HalfUp,
            Overflow::Saturate,
        )
        .unwrap()
    }

    /// The kept verdict is the walk's, and a table that differs from a kept one in a word or
    /// in a requantiser is walked again: one made to fall is refused after its monotone
    /// original was kept.
    #[test]
    fn the_kept_monotone_verdict_is_the_walks_and_follows_every_word() {
        let t = table();
        assert_eq!(t.walk_monotone("log2"), Ok(()));
        assert!(t.check_monotone("log2").is_ok());
        assert!(t.check_monotone("log2").is_ok());
        // Segment 3 made to fall inside: its slope negative.
        let mut bad = t.clone();
        bad.words[3][1] = -bad.words[3][1].abs() - 4096;
        let walked = bad.walk_monotone("log2").unwrap_err();
        assert!(walked.contains("segment 3"), "{walked}");
        for _ in 0..2 {
            match bad.check_monotone("log2") {
                Err(Error::Config(m)) => assert_eq!(m, walked),
                other => panic!("{other:?}"),
            }
        }
        // The same words with step 2 truncating instead: a different requantiser, walked.
        let mut trunc = t.clone();
        trunc.y = Requant::new(
            t.layout.t.frac_bits + t.layout.fr,
            t.layout.y,
            Rounding::Trunc,
            Overflow::Saturate,
        );
        assert_eq!(
            trunc.check_monotone("log2").is_ok(),
            trunc.walk_monotone("log2").is_ok()
        );
    }
}
