//! The traffic a port-level model is driven with, written once: the pattern ([`Traffic`]:
//! bubbles, stalls, the reset schedule, the seed of its own random stream and the
//! [`Order`] of drawing from it), the source of the samples ([`Source`]: each sample with
//! its expected code, and what the data ports carry without one), the check of the outputs
//! ([`Checker`]: every output taken compared, in order, with the expected code of the token
//! accepted, through a FIFO that a reset flushes) and the one driver ([`Drive`]: a clock of
//! any port model, given as its step; [`drive`] runs it for a number of clocks).
//!
//! ```text
//!   Traffic --stream, Order--> (offer, ce) a cycle --> Source: holds a sample until taken --> model
//!                                                        |accepted: expected code              |
//!                                                        v                                     v
//!                                                    Checker (FIFO, flushed by reset) <-- out_valid & ce
//! ```
//!
//! Two orders of drawing from the stream exist, and both stay, as a property of the traffic
//! ([`Order`]): `Vectors` (a draw for the offer when the source has none pending, one for
//! `ce`, then the random codes of a bubble cycle's data ports from the same stream), which
//! defines the bytes of every exported vector file, and `Packed` (`ce` and the offer from
//! one 64-bit draw a cycle, the bubble codes apart), which the bench's Verilator harness's
//! C++ reproduces and which lets `TimingPipe::drive` draw 64 cycles ahead. One order for both
//! would change either every exported file's bubble codes or the bench's harness. Any model
//! runs in either order through [`Drive`] (`cycle::Driver` on the reference pipeline, on
//! `FastPipe` or on the export's `TimingPipe`; `FastPipe::drive`, `TimingPipe::drive` and the
//! harness's stream file through [`drive`]); `TimingPipe::drive`'s block loops are the packed
//! order's machine written on masks (tests/fast.rs holds them equal to [`drive`]'s).

use crate::device::datapath::Input;
use crate::hw::clock::{Inputs, Outputs};
use rand::{Rng, RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

mod checker;
pub use checker::{Checker, DriveStats};

/// What the fast models' drivers (`FastPipe::drive`, `TimingPipe::drive`) feed a model
/// from memory: the samples the source offers in order, round and round; the output code
/// expected of each; and the codes the data ports carry while `in_valid` is low (one a
/// cycle, round and round), so that a model which let invalid data through would show it.
#[derive(Clone, Copy, Debug)]
pub struct Feed<'a> {
    samples: &'a [Input],
    expected: &'a [u16],
    garbage: &'a [Input],
}

impl<'a> Feed<'a> {
    /// Panics unless there are samples, one expected code each, and garbage codes.
    pub fn new(samples: &'a [Input], expected: &'a [u16], garbage: &'a [Input]) -> Self {
        let f = Feed {
            samples,
            expected,
            garbage,
        };
        f.parts();
        f
    }

    /// `(samples, expected, garbage)`, the lengths checked again where a drive starts
    /// (`FastPipe::drive` before its dispatch): inlined there, the check tells the
    /// optimiser that the loop's `% garbage.len()` and its indices need no checks of their
    /// own (with no check there, or with it inside each monomorphised loop, `FastPipe::drive`
    /// ran 4-7 % more instructions, callgrind).
    #[inline(always)]
    pub(crate) fn parts(&self) -> (&'a [Input], &'a [u16], &'a [Input]) {
        let (s, e, g) = (self.samples, self.expected, self.garbage);
        assert!(!s.is_empty() && s.len() == e.len() && !g.is_empty());
        (s, e, g)
    }
}

/// How a driver shapes the traffic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Traffic {
    /// Probability that `ce` is high in a cycle.
    pub p_ce: f64,
    /// Probability that the source offers its next input in a cycle when it has none pending.
    pub p_valid: f64,
    /// Cycles of reset at the start.
    pub reset_cycles: u64,
    /// A reset pulse of two cycles starting at this cycle, if any (mid-run reset).
    pub mid_reset_at: Option<u64>,
    pub seed: u64,
    /// The order of drawing from the stream.
    pub order: Order,
}

/// The order in which a [`Traffic`] draws from its random stream (see the module for why
/// both stay).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// The exported vector files': a Bernoulli draw for the offer where the source has
    /// none pending (and has not run out), one for `ce`, then, on a cycle without a valid
    /// sample, the data ports' random codes ([`Source::bubble`]) from the same stream.
    Vectors,
    /// The bench's: one 64-bit draw a cycle, its high half against the offer's threshold,
    /// its low half against `ce`'s ([`Packed`]); the bubble codes from a stream of their
    /// own (the bench's sources take them from a list and draw none).
    Packed,
}

impl Traffic {
    /// Mixed into the seed of every traffic stream (`cycle::Driver`'s, the packed loops'
    /// and the bench's Verilator harness's), so that they never share a stream with a
    /// workload.
    pub const SALT: u64 = 0x7261_6666_6963;

    /// Mixed into the seed of the packed order's stream of bubble codes.
    const BUBBLE_SALT: u64 = 0x6275_6262_6c65;

    /// The default pattern: 10 % stalls, 20 % bubbles, two reset cycles at the start, in
    /// the exported files' order.
    pub fn random(seed: u64) -> Traffic {
        Traffic {
            p_ce: 0.9,
            p_valid: 0.8,
            reset_cycles: 2,
            mid_reset_at: None,
            seed,
            order: Order::Vectors,
        }
    }

    /// The same pattern drawn in another order.
    pub fn in_order(self, order: Order) -> Traffic {
        Traffic { order, ..self }
    }

    /// The pattern's random stream.
    pub fn stream(&self) -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(self.seed ^ Self::SALT)
    }

    /// The pattern's reset schedule.
    pub fn resets(&self) -> Resets {
        let (mid, end) = self
            .mid_reset_at
            .map_or((u64::MAX, u64::MAX), |m| (m, m + 2));
        Resets {
            first: self.reset_cycles,
            mid,
            end,
        }
    }

    /// The vectors order's probabilities.
    pub fn bernoulli(&self) -> Bernoulli {
        Bernoulli {
            p_valid: self.p_valid,
            p_ce: self.p_ce,
        }
    }

    /// The packed order's thresholds.
    pub fn packed(&self) -> Packed {
        let thr = |p: f64| (p.clamp(0.0, 1.0) * 4_294_967_296.0) as u64;
        Packed {
            ce: thr(self.p_ce),
            valid: thr(self.p_valid),
        }
    }
}

/// When `rst` is high: the first cycles, and the mid-run pulse `[mid, end)` (empty at
/// `u64::MAX` without one). Worked out once per run, as the clock loops test it every cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Resets {
    first: u64,
    mid: u64,
    end: u64,
}

impl Resets {
    /// Whether `rst` is high in cycle `c`.
    #[inline(always)]
    pub fn at(&self, c: u64) -> bool {
        c < self.first || (c >= self.mid && c < self.end)
    }

    /// The first reset cycle from `c` on (`u64::MAX` if none).
    #[inline(always)]
    pub fn next(&self, c: u64) -> u64 {
        if c < self.first {
            c
        } else if c < self.end {
            self.mid.max(c)
        } else {
            u64::MAX
        }
    }
}

/// The packed order of drawing: one 64-bit number a cycle, its high half against the
/// offer's threshold, its low half against `ce`'s.
#[derive(Clone, Copy, Debug)]
pub struct Packed {
    ce: u64,
    valid: u64,
}

impl Packed {
    /// `(offer, ce)` of a cycle from its draw `r` (the offer counts only where the source
    /// has no sample pending).
    #[inline(always)]
    pub fn draw(&self, r: u64) -> (bool, bool) {
        ((r >> 32) < self.valid, (r & 0xffff_ffff) < self.ce)
    }

    /// The next `len` (at most 64) cycles' draws as two masks, bit i the cycle i:
    /// `(offer_bits, ce_bits)`, in the same order as `len` calls of [`Packed::draw`].
    #[inline(always)]
    pub fn draw_block(&self, rng: &mut Xoshiro256PlusPlus, len: u32) -> (u64, u64) {
        let (mut offer_bits, mut ce_bits) = (0u64, 0u64);
        for i in 0..len {
            let (offer, ce) = self.draw(rand::Rng::next_u64(rng));
            offer_bits |= (offer as u64) << i;
            ce_bits |= (ce as u64) << i;
        }
        (offer_bits, ce_bits)
    }
}

/// One order of drawing a cycle's `(offer, ce)` from the traffic's stream, `wanted` whether
/// the source can offer (none pending, not run out): [`Bernoulli`] (`Vectors`), [`Packed`],
/// or [`Draws`] (either, chosen when the drive starts).
pub trait Draw {
    fn draw(&self, rng: &mut Xoshiro256PlusPlus, wanted: bool) -> (bool, bool);
    /// Whether the bubble codes come from the traffic's stream (`Vectors`) or from one of
    /// their own.
    fn bubbles_in_stream(&self) -> bool;
}

/// The vectors order: a draw for the offer (only where it is wanted), then one for `ce`.
#[derive(Clone, Copy, Debug)]
pub struct Bernoulli {
    p_valid: f64,
    p_ce: f64,
}

impl Draw for Bernoulli {
    #[inline(always)]
    fn draw(&self, rng: &mut Xoshiro256PlusPlus, wanted: bool) -> (bool, bool) {
        let offer = wanted && rng.random_bool(self.p_valid);
        (offer, rng.random_bool(self.p_ce))
    }
    #[inline(always)]
    fn bubbles_in_stream(&self) -> bool {
        true
    }
}

impl Draw for Packed {
    #[inline(always)]
    fn draw(&self, rng: &mut Xoshiro256PlusPlus, wanted: bool) -> (bool, bool) {
        let (offer, ce) = Packed::draw(self, rng.next_u64());
        (wanted && offer, ce)
    }
    #[inline(always)]
    fn bubbles_in_stream(&self) -> bool {
        false
    }
}

/// A traffic's order as a value, for drivers that take the traffic as it comes
/// (`cycle::Driver`): a match a cycle. [`drive`] picks the order once, outside its loop.
#[derive(Clone, Copy, Debug)]
pub enum Draws {
    Vectors(Bernoulli),
    Packed(Packed),
}

impl Draws {
    pub fn of(t: &Traffic) -> Draws {
        match t.order {
            Order::Vectors => Draws::Vectors(t.bernoulli()),
            Order::Packed => Draws::Packed(t.packed()),
        }
    }
}

impl Draw for Draws {
    #[inline(always)]
    fn draw(&self, rng: &mut Xoshiro256PlusPlus, wanted: bool) -> (bool, bool) {
        match self {
            Draws::Vectors(b) => b.draw(rng, wanted),
            Draws::Packed(p) => Draw::draw(p, rng, wanted),
        }
    }
    #[inline(always)]
    fn bubbles_in_stream(&self) -> bool {
        matches!(self, Draws::Vectors(_))
    }
}

/// Where a drive's samples come from: each with the output code expected of it, in order,
/// and what the data ports carry on a cycle without a valid sample.
pub trait Source {
    /// What the data ports carry: a sample, or an index the model's step looks up.
    type Data: Copy;
    /// Whether the samples can run out (a list offered round and round cannot): a drive
    /// over a source that cannot tests for the end not at all.
    const ENDS: bool;
    /// The next sample; `None`: no more.
    fn next(&mut self) -> Option<Self::Data>;
    /// The output code expected of `d`, the sample [`Source::next`] gave last (read when
    /// the model takes it: a list keeps its codes apart, so the driver carries none).
    fn expected(&self, d: Self::Data) -> i64;
    /// The data ports in cycle `c` without a valid sample, from `rng` if drawn (the
    /// traffic's stream in the vectors order, a stream of their own in the packed one).
    fn bubble(&mut self, c: u64, rng: &mut Xoshiro256PlusPlus) -> Self::Data;
}

/// A list of samples by index, round and round (`FastPipe::drive`, `TimingPipe::drive`, the
/// bench's harness file): the data is a sample's index while `in_valid` is high, and on a
/// bubble cycle `c` the index `c % garbage` of a list of garbage codes (none drawn).
#[derive(Clone, Copy, Debug)]
pub struct Round<'a> {
    expected: &'a [u16],
    garbage: usize,
    next: usize,
}

impl<'a> Round<'a> {
    /// Samples `0..expected.len()`, sample `i` expecting `expected[i]`; `garbage` codes.
    pub fn new(expected: &'a [u16], garbage: usize) -> Self {
        assert!(!expected.is_empty() && garbage > 0);
        Round {
            expected,
            garbage,
            next: 0,
        }
    }
}

impl Source for Round<'_> {
    type Data = usize;
    const ENDS: bool = false;
    #[inline(always)]
    fn next(&mut self) -> Option<usize> {
        let i = self.next;
        self.next = if i + 1 == self.expected.len() {
            0
        } else {
            i + 1
        };
        Some(i)
    }
    #[inline(always)]
    fn expected(&self, i: usize) -> i64 {
        self.expected[i] as i64
    }
    #[inline(always)]
    fn bubble(&mut self, c: u64, _: &mut Xoshiro256PlusPlus) -> usize {
        c as usize % self.garbage
    }
}

/// The ports during one cycle of a [`Drive`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Ports<D> {
    pub reset: bool,
    pub ce: bool,
    pub in_valid: bool,
    pub data: D,
    pub in_ready: bool,
    pub out_valid: bool,
    /// The output port: the last register's code while `out_valid`, 0 otherwise.
    pub out: i64,
}

/// The one driver of a port-level model: the traffic's stream drawn in its order, the
/// source holding its sample (and `in_valid`) until the model takes it (a transfer in
/// either direction happens on a cycle with `ce` high), the data ports carrying the
/// source's bubble codes without one, every output checked by a [`Checker`].
#[derive(Clone, Debug)]
pub struct Drive<S: Source, D: Draw> {
    pub source: S,
    draw: D,
    rng: Xoshiro256PlusPlus,
    /// The bubble codes' own stream (the packed order's).
    bubbles: Xoshiro256PlusPlus,
    resets: Resets,
    pending: Option<S::Data>,
    ended: bool,
    /// The outputs checked against the expected codes.
    pub check: Checker,
}

impl<S: Source, D: Draw> Drive<S, D> {
    /// The driver of `source` with the pattern of `t`, drawn in the order `draw`.
    pub fn new(source: S, t: &Traffic, draw: D) -> Self {
        Drive {
            source,
            draw,
            rng: t.stream(),
            bubbles: Xoshiro256PlusPlus::seed_from_u64(t.seed ^ Traffic::BUBBLE_SALT),
            resets: t.resets(),
            pending: None,
            ended: false,
            check: Checker::default(),
        }
    }

    /// Clock `c` (the model's count, which the reset schedule reads): `step` is the model's
    /// clock on the input ports, returning the outputs seen during it (`in_ready` before the
    /// edge). `None`, with no clock run, once the source has run out and no output is due.
    #[inline(always)]
    pub fn cycle(
        &mut self,
        c: u64,
        step: impl FnOnce(&Inputs<S::Data>) -> Outputs<i64>,
    ) -> Option<Ports<S::Data>> {
        let ended = S::ENDS && self.ended;
        let (offer, ce) = self
            .draw
            .draw(&mut self.rng, self.pending.is_none() && !ended);
        if offer {
            self.pending = self.source.next();
            self.ended = S::ENDS && self.pending.is_none();
        }
        if S::ENDS && self.ended && self.pending.is_none() && self.check.in_flight() == 0 {
            return None;
        }
        let reset = self.resets.at(c);
        let data = match self.pending {
            Some(d) => d,
            None if self.draw.bubbles_in_stream() => self.source.bubble(c, &mut self.rng),
            None => self.source.bubble(c, &mut self.bubbles),
        };
        let in_valid = self.pending.is_some();
        let o = step(&Inputs {
            reset,
            ce,
            in_valid,
            data,
        });
        // `in_ready` as seen during the cycle, before its edge: whether the input is taken.
        let accepted = !reset && ce && in_valid && o.in_ready;
        let want = if accepted { self.pending.take() } else { None };
        let source = &self.source;
        let want = want.map(|d| source.expected(d));
        self.check.cycle(reset, ce, (o.out_valid, o.data), want);
        Some(Ports {
            reset,
            ce,
            in_valid,
            data,
            in_ready: o.in_ready,
            out_valid: o.out_valid,
            out: if o.out_valid { o.data } else { 0 },
        })
    }
}

/// [`Drive`] for `cycles` clocks from the model's clock `start` (fewer if the source runs
/// out), drawn in the order `draw`; `step` is the model's clock as in [`Drive::cycle`],
/// given the clock's number. A hot loop passes the order as a type ([`Bernoulli`] or
/// [`Packed`], matched on `t.order` outside, each with a step of its own: `FastPipe::drive`),
/// so that each order's loop is compiled on its own with the model's clock inlined (one
/// step closure called from two loops was kept out of line: +3 % instructions a clock,
/// callgrind); others pass [`Draws::of`], a match a cycle.
#[inline(always)]
pub fn drive<S: Source, D: Draw>(
    start: u64,
    source: S,
    t: &Traffic,
    draw: D,
    cycles: u64,
    mut step: impl FnMut(u64, &Inputs<S::Data>) -> Outputs<i64>,
) -> DriveStats {
    let mut d = Drive::new(source, t, draw);
    for c in start..start + cycles {
        if d.cycle(c, |i| step(c, i)).is_none() {
            return d.check.stats(c - start);
        }
    }
    d.check.stats(cycles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reset_schedule_and_its_next_cycle_agree() {
        let t = Traffic {
            mid_reset_at: Some(10),
            ..Traffic::random(1)
        };
        let r = t.resets();
        let resets: Vec<u64> = (0..20).filter(|&c| r.at(c)).collect();
        assert_eq!(resets, [0, 1, 10, 11]);
        for c in 0..20 {
            let next = (c..20).find(|&k| r.at(k)).unwrap_or(u64::MAX);
            assert_eq!(r.next(c), next, "{c}");
        }
    }

    #[test]
    fn the_checker_flushes_on_reset_and_counts_a_missing_output() {
        let mut k = Checker::default();
        k.cycle(false, true, (false, 0), Some(5));
        k.cycle(false, true, (true, 5), Some(6));
        k.cycle(true, true, (false, 0), None);
        assert_eq!((k.compared, k.mismatches, k.flushed), (1, 0, 1));
        k.cycle(false, true, (true, 6), None);
        assert_eq!((k.mismatches, k.accepted), (1, 2));
    }
}
