//! The traffic a port-level model is driven with, written once: the pattern ([`Traffic`]:
//! bubbles, stalls, the reset schedule, the seed of its own random stream), the check of
//! the outputs ([`Checker`]: every output taken compared, in order, with the expected code
//! of the token accepted, through a FIFO that a reset flushes) and the driver of the fast
//! models' loops ([`drive_packed`]).
//!
//! ```text
//!   Traffic --stream--> (offer, ce) a cycle --> source: holds a sample until taken --> model
//!                                                   |accepted: expected code             |
//!                                                   v                                    v
//!                                               Checker (FIFO, flushed by reset) <-- out_valid & ce
//! ```
//!
//! Two orders of drawing from the stream exist, and both stay: `cycle::Driver`'s (a draw
//! for the offer when the source has none pending, one for `ce`, then random codes for the
//! data ports of a bubble cycle), which defines the bytes of every exported vector file,
//! and the packed order ([`Packed`]: `ce` and the offer from one 64-bit draw a cycle), which
//! the bench's loops and its Verilator harness's C++ reproduce and which lets
//! `TimingPipe::drive` draw 64 cycles ahead. One order for both would change either every
//! exported file's bubble codes or the bench's harness and its fastest loop.

use crate::device::datapath::Input;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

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
}

impl Traffic {
    /// Mixed into the seed of every traffic stream (`cycle::Driver`'s, the packed loops'
    /// and the bench's Verilator harness's), so that they never share a stream with a
    /// workload.
    pub const SALT: u64 = 0x7261_6666_6963;

    /// The default pattern: 10 % stalls, 20 % bubbles, two reset cycles at the start.
    pub fn random(seed: u64) -> Traffic {
        Traffic {
            p_ce: 0.9,
            p_valid: 0.8,
            reset_cycles: 2,
            mid_reset_at: None,
            seed,
        }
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

/// What a packed driving run saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DriveStats {
    pub cycles: u64,
    pub accepted: u64,
    pub compared: u64,
    pub mismatches: u64,
    pub flushed: u64,
    /// Expected outputs still in flight at the end.
    pub in_flight: u64,
}

/// Slots of the checker's FIFO: at most one token per register is in flight, plus the one
/// taken this cycle (`design::MAX_LATENCY` + 1).
const FIFO: usize = 64;
const _: () = assert!(crate::device::design::MAX_LATENCY < FIFO);

/// The check of a port-level run: each accepted token's expected code in a FIFO, every
/// output taken (`out_valid` and `ce`: with `ce` low the output register holds the same
/// token, which the consumer must not take twice) compared with the oldest, a reset
/// dropping what is in flight.
#[derive(Clone, Debug)]
pub struct Checker {
    fifo: [i64; FIFO],
    head: usize,
    len: usize,
    /// Outputs compared with the expected codes.
    pub compared: u64,
    /// Outputs that differed (or appeared with no expected value).
    pub mismatches: u64,
    /// Expected outputs dropped by a reset.
    pub flushed: u64,
    /// Inputs the model accepted.
    pub accepted: u64,
}

impl Checker {
    /// Of `sent` inputs, how many never came out: neither compared nor flushed by a reset.
    pub fn lost(&self, sent: u64) -> u64 {
        sent.saturating_sub(self.compared + self.flushed)
    }
}

impl Default for Checker {
    fn default() -> Checker {
        Checker {
            fifo: [0; FIFO],
            head: 0,
            len: 0,
            compared: 0,
            mismatches: 0,
            flushed: 0,
            accepted: 0,
        }
    }
}

impl Checker {
    /// One cycle's ports: the output (`out` meaningful where `out_valid`), `reset`, `ce`,
    /// and the expected code of the input accepted on this cycle's edge, if any.
    #[inline(always)]
    pub fn cycle(
        &mut self,
        reset: bool,
        ce: bool,
        (out_valid, out): (bool, i64),
        accepted: Option<i64>,
    ) {
        if out_valid && ce {
            self.compared += 1;
            if self.len == 0 || self.fifo[self.head] != out {
                self.mismatches += 1;
            }
            if self.len > 0 {
                self.head = (self.head + 1) % FIFO;
                self.len -= 1;
            }
        }
        if reset {
            self.flushed += self.len as u64;
            self.len = 0;
        }
        if let Some(e) = accepted {
            self.fifo[(self.head + self.len) % FIFO] = e;
            self.len += 1;
            self.accepted += 1;
        }
    }

    /// Expected outputs in flight.
    pub fn in_flight(&self) -> usize {
        self.len
    }

    /// The counts as a packed run reports them, over `cycles` cycles.
    pub fn stats(&self, cycles: u64) -> DriveStats {
        DriveStats {
            cycles,
            accepted: self.accepted,
            compared: self.compared,
            mismatches: self.mismatches,
            flushed: self.flushed,
            in_flight: self.len as u64,
        }
    }
}

/// The driver of the packed order (`FastPipe::drive`, `TimingPipe::drive`, the bench's
/// harness file): the source offering sample indices `0, 1, ...` round and round over
/// `expected.len()` and holding each until it is taken, every output checked by a
/// [`Checker`]. `cycle` is called once per clock with the clock's number (counting from
/// `start`, the model's own count), `reset`, `ce` and the offered index, and returns the
/// model's `in_ready` before the edge and `(out_valid, out)` seen during the cycle.
#[inline(always)]
pub fn drive_packed(
    start: u64,
    expected: &[u16],
    t: &Traffic,
    cycles: u64,
    mut cycle: impl FnMut(u64, bool, bool, Option<usize>) -> (bool, (bool, i64)),
) -> DriveStats {
    use rand::Rng;
    let mut rng = t.stream();
    let packed = t.packed();
    let resets = t.resets();
    let mut check = Checker::default();
    let mut pending: Option<usize> = None;
    let mut next = 0usize;
    for c in start..start + cycles {
        let (offer, ce) = packed.draw(rng.next_u64());
        if pending.is_none() && offer {
            pending = Some(next);
            next += 1;
            if next == expected.len() {
                next = 0;
            }
        }
        let reset = resets.at(c);
        let (ready, out) = cycle(c, reset, ce, pending);
        let accepted = !reset && ce && pending.is_some() && ready;
        let taken = if accepted { pending.take() } else { None };
        check.cycle(reset, ce, out, taken.map(|i| expected[i] as i64));
    }
    check.stats(cycles)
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
