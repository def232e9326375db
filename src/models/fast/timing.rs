//! `TimingPipe`: the port-level cycle-accurate model that keeps only the timing per clock.
//! The values are computed apart, in batches on the vector kernel ([`Fast::eval_codes`]);
//! each clock then moves valid bits and codes, never a block.
//!
//! ```text
//!             in_valid, ce, reset                                  out_valid, out
//!   samples --Fast::eval_codes--> codes[i]                              ^
//!                                    |  take (in_valid & in_ready & ce) |
//!                                    v                                  |
//!   valid:  [ reg 0 ][ reg 1 ] ... [ reg depth-2 ] --------------> [ last: out code ]
//!   codes:  ring of the codes of the tokens in reg 0 .. depth-2, oldest first
//! ```
//!
//! Why this is the same machine as `FastPipe` and `clock::Pipeline`, port by port: a
//! register loads only from a valid predecessor, so the contents of an invalid register
//! (stale data, or what a reset left behind) never move on; the only stale value the ports
//! show is the last register's, which `out` reads whether valid or not. So the pipeline's
//! observable state is the valid mask, the codes of the valid tokens in order, and the
//! last register's code: a token's code is fixed when it is taken (the stages are a
//! function of the sample), and it reaches `out` when the token reaches the last register.
//! `in_ready` and the valid bits follow `FastPipe::step` exactly (shared micro-architecture:
//! `in_ready` low while a token younger than the initiation interval is in flight).
//! tests/fast.rs checks it against both every cycle.

use super::{DriveStats, Fast, PipeOut};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::hw::clock::{Valid, initiation_interval};
use crate::models::traffic::{Draws, Feed, Order, Round, Traffic, drive};

mod words;

/// Ring slots: more than the at most `MAX_LATENCY - 1` tokens before the last register.
const RING: usize = 64;
const _: () = assert!(crate::device::design::MAX_LATENCY < RING);

/// The port-level cycle-accurate model over precomputed codes (see the module).
#[derive(Clone, Debug)]
pub struct TimingPipe {
    fast: Fast,
    depth: usize,
    /// The valid bits (every register of a cut stage counts).
    valid: Valid,
    /// Codes of the valid tokens in registers `0..depth - 1`, oldest at `head`.
    ring: [u16; RING],
    head: usize,
    len: usize,
    /// The last register's code (stale unless its valid bit is set).
    last: u16,
    pub cycle: u64,
}

impl TimingPipe {
    /// The model of `d`, its codes computed on `fast`'s kernel.
    pub fn new(d: &Design, fast: Fast) -> TimingPipe {
        let ii = initiation_interval(&d);
        TimingPipe {
            fast,
            depth: d.latency(),
            valid: Valid::new(d.latency(), ii),
            ring: [0; RING],
            head: 0,
            len: 0,
            last: 0,
            cycle: 0,
        }
    }

    pub fn latency(&self) -> usize {
        self.depth
    }

    /// `in_ready` during the current cycle.
    #[inline(always)]
    pub fn in_ready(&self) -> bool {
        self.valid.in_ready()
    }

    /// The outputs during the current cycle.
    #[inline(always)]
    pub fn outputs(&self) -> PipeOut {
        PipeOut {
            in_ready: self.in_ready(),
            out_valid: self.valid.last(),
            out: self.last as i64,
        }
    }

    /// Register `i`'s valid bit.
    pub fn valid(&self, i: usize) -> bool {
        self.valid.get(i)
    }

    /// One clock cycle with the sample `input` on the data ports (its code computed by
    /// the one-sample path only if it is taken); returns the outputs seen during it.
    pub fn step(&mut self, reset: bool, ce: bool, in_valid: bool, input: &Input) -> PipeOut {
        let take = !reset && ce && in_valid && self.in_ready();
        let code = if take {
            self.fast.eval(input).out as u16
        } else {
            0
        };
        self.step_code(reset, ce, in_valid, code)
    }

    /// One clock cycle, `code` the output code of the sample on the data ports (read only
    /// if the sample is taken): the semantics of `FastPipe::step`.
    #[inline(always)]
    pub fn step_code(&mut self, reset: bool, ce: bool, in_valid: bool, code: u16) -> PipeOut {
        let out = self.outputs();
        self.cycle += 1;
        if reset {
            // The tokens in flight are killed; the data stays, and only the last
            // register's shows.
            self.len = 0;
        }
        let load = self.valid.edge(reset, ce, in_valid);
        if self.depth == 1 {
            if load & 1 == 1 {
                self.last = code;
            }
        } else {
            if load >> (self.depth - 1) & 1 == 1 {
                // The oldest token moves into the last register.
                self.last = self.ring[self.head];
                self.head = (self.head + 1) % RING;
                self.len -= 1;
            }
            if load & 1 == 1 {
                self.ring[(self.head + self.len) % RING] = code;
                self.len += 1;
            }
        }
        out
    }

    /// `FastPipe::drive` on this model, the same traffic and checks (the stats are equal),
    /// the samples' codes computed first in one batch on the kernel. In the packed order
    /// and for `depth >= 2`: a
    /// fully pipelined unit (an interval of one) from empty registers, the usual case, runs
    /// whole blocks of up to 64 clocks as word arithmetic on the block's masks ([`words`]);
    /// otherwise [`TimingPipe::drive_blocks`]'s clock loop. Otherwise `traffic::drive`.
    pub fn drive(&mut self, feed: &Feed, t: &Traffic, cycles: u64) -> DriveStats {
        // The data ports carry garbage in bubble cycles, which is never taken: only the
        // samples' codes matter.
        let (samples, expected, _) = feed.parts();
        let mut codes = vec![0u16; samples.len()];
        self.fast.eval_codes(samples, &mut codes);
        if self.depth < 2 || t.order != Order::Packed {
            // The one driver, clock by clock (the block loops below are the packed order's).
            let source = Round::new(expected, 1);
            return drive(self.cycle, source, t, Draws::of(t), cycles, |_, i| {
                let code = if i.in_valid { codes[i.data] } else { 0 };
                self.step_code(i.reset, i.ce, i.in_valid, code).ports()
            });
        }
        if !self.valid.can_stall() && self.valid.bits() == 0 {
            // Interval 1 from empty registers: whole blocks as words (`words`).
            let e = words::drive(
                self.depth as u32,
                self.last,
                &codes,
                expected,
                t,
                self.cycle,
                cycles,
            );
            // The valid bits they leave, pushed in oldest first through the one edge rule.
            for k in (0..self.depth).rev() {
                self.valid.shift(e.valid >> k & 1 == 1);
            }
            (self.last, self.ring, self.len) = (e.last, e.ring, e.len);
            self.head = 0;
            self.cycle += cycles;
            e.stats
        } else if !self.valid.can_stall() {
            self.drive_blocks::<false>(&codes, expected, t, cycles)
        } else {
            self.drive_blocks::<true>(&codes, expected, t, cycles)
        }
    }

    /// [`TimingPipe::drive`]'s clock loop for `depth >= 2`:
    /// `traffic::drive` (the packed order, a [`Round`] source) and
    /// [`TimingPipe::step_code`] fused, in blocks of up to 64 cycles. A first pass draws the
    /// block's random numbers (the same stream, in the same order) into two masks, `ce` and
    /// the source's offer; a second runs the clocks from the masks without data-dependent
    /// branches: every decision a mask or a conditional move. The model's ring and the
    /// checker's FIFO share one array of slots, one per token taken (its code, and the code
    /// expected of it in the high half): the model reads the code of the token entering the
    /// last register at `rh`, the checker the expected code of the next output at `fh`, and
    /// a take writes the slot at the shared tail (every cycle, a slot past the tail when
    /// nothing is taken). A reset empties both, so all three ends meet again at the tail.
    /// With `traffic::drive` and `step_code` in one loop the state did not fit the registers
    /// (150 instructions a clock, most of them spills). The reset cycles (the first ones and
    /// the mid-run pulse) run one at a time apart. The same machine, register by register:
    /// tests/fast.rs holds it equal to `FastPipe::drive` (the stats) and to the reference
    /// pipeline.
    ///
    /// One micro-architecture: `SHARED`, `in_ready` follows the busy mask; otherwise it is
    /// always high.
    #[inline(always)]
    fn drive_blocks<const SHARED: bool>(
        &mut self,
        codes: &[u16],
        expected: &[u16],
        t: &Traffic,
        cycles: u64,
    ) -> DriveStats {
        use rand::Rng;
        const MASK: usize = RING - 1;
        const _: () = assert!(RING.is_power_of_two());
        let mut rng = t.stream();
        let packed = t.packed();
        let resets = t.resets();
        let pairs: Vec<u32> = codes
            .iter()
            .zip(expected)
            .map(|(&c, &e)| c as u32 | (e as u32) << 16)
            .collect();
        let depth = self.depth as u32;
        // The slots: the model's ring (`rh..tail`, the tokens before the last register)
        // and the checker's FIFO (`fh..tail`, the tokens not yet seen at `out`).
        let mut slots = [0u32; RING];
        let (mut valid, mut last) = (self.valid, self.last);
        let mut tail = self.len;
        for (k, s) in slots.iter_mut().take(self.len).enumerate() {
            // What the pipe holds already, with no expected code: the checker's FIFO starts
            // empty, as `traffic::drive`'s does.
            *s = self.ring[(self.head + k) % RING] as u32;
        }
        let (mut rh, mut fh) = (0usize, tail);
        let (mut accepted, mut compared, mut mismatches, mut flushed) = (0u64, 0u64, 0u64, 0u64);
        let (mut pending, mut idx, mut next) = (false, 0usize, 0usize);
        let n = pairs.len();
        let (mut c, end) = (self.cycle, self.cycle + cycles);
        while c < end {
            if resets.at(c) {
                // A reset cycle: the outputs are seen, the valid bits clear, nothing moves.
                let (offer, ce) = packed.draw(rng.next_u64());
                if !pending && offer {
                    (pending, idx, next) = (true, next, if next + 1 == n { 0 } else { next + 1 });
                }
                if valid.get(depth as usize - 1) && ce {
                    compared += 1;
                    mismatches += (fh == tail || slots[fh & MASK] >> 16 != last as u32) as u64;
                    fh += (fh != tail) as usize;
                }
                flushed += (tail - fh) as u64;
                (rh, fh) = (tail, tail);
                valid.edge(true, ce, false);
                c += 1;
                continue;
            }
            let len = (end - c).min(64).min(resets.next(c) - c) as u32;
            let (mut offer_bits, mut ce_bits) = packed.draw_block(&mut rng, len);
            for _ in 0..len {
                let ce = ce_bits & 1 == 1;
                let offer = !pending & (offer_bits & 1 == 1);
                (ce_bits, offer_bits) = (ce_bits >> 1, offer_bits >> 1);
                // The source: offers its next sample when it has none pending.
                idx = if offer { next } else { idx };
                next += offer as usize;
                next = if next == n { 0 } else { next };
                pending |= offer;
                // The outputs during the cycle, checked against the expected codes.
                let seen = ce & ((valid.bits() >> (depth - 1)) & 1 == 1);
                let empty = fh == tail;
                compared += seen as u64;
                let wrong = empty | (slots[fh & MASK] >> 16 != last as u32);
                mismatches += (seen & wrong) as u64;
                fh += (seen & !empty) as usize;
                // The edge.
                let ready = !SHARED || valid.in_ready();
                let take = ce & pending & ready;
                let load = valid.shift_if(ce, take);
                let moves = (load >> (depth - 1)) & 1 == 1;
                let entering = slots[rh & MASK] as u16;
                last = if moves { entering } else { last };
                rh += moves as usize;
                slots[tail & MASK] = pairs[idx];
                tail += take as usize;
                accepted += take as u64;
                pending &= !take;
            }
            c += len as u64;
        }
        self.valid = valid;
        self.last = last;
        self.len = tail - rh;
        for k in 0..self.len {
            self.ring[k] = slots[(rh + k) & MASK] as u16;
        }
        self.head = 0;
        self.cycle = end;
        DriveStats {
            cycles,
            accepted,
            compared,
            mismatches,
            flushed,
            in_flight: (tail - fh) as u64,
        }
    }
}

/// `cycle::Driver` runs on this model as on the others (each sample's code from the
/// one-sample path when it is taken).
impl crate::models::cycle::PortModel for TimingPipe {
    fn cycle(&self) -> u64 {
        self.cycle
    }
    fn step_ports(
        &mut self,
        i: &crate::hw::clock::Inputs<Input>,
    ) -> crate::hw::clock::Outputs<i64> {
        self.step(i.reset, i.ce, i.in_valid, &i.data).ports()
    }
}
