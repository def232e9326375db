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
use crate::hw::clock::initiation_interval;
use crate::models::cycle::Traffic;

/// Ring slots: more than the at most `MAX_LATENCY - 1` tokens before the last register.
const RING: usize = 64;
const _: () = assert!(crate::device::design::MAX_LATENCY < RING);

/// The port-level cycle-accurate model over precomputed codes (see the module).
#[derive(Clone, Debug)]
pub struct TimingPipe {
    fast: Fast,
    depth: usize,
    /// Valid bit of register `i` at bit `i` (every register of a cut stage counts).
    valid: u64,
    /// Valid bits that hold `in_ready` low: the first `ii - 1` registers.
    busy_mask: u64,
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
            valid: 0,
            busy_mask: (1u64 << (ii - 1)) - 1,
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
        self.valid & self.busy_mask == 0
    }

    /// The outputs during the current cycle.
    #[inline(always)]
    pub fn outputs(&self) -> PipeOut {
        PipeOut {
            in_ready: self.in_ready(),
            out_valid: self.valid >> (self.depth - 1) & 1 == 1,
            out: self.last as i64,
        }
    }

    /// Register `i`'s valid bit.
    pub fn valid(&self, i: usize) -> bool {
        self.valid >> i & 1 == 1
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
            // The valid bits clear; the data stays, and only the last register's shows.
            self.valid = 0;
            self.len = 0;
            return out;
        }
        if !ce {
            return out;
        }
        let take = in_valid && out.in_ready;
        if self.depth == 1 {
            if take {
                self.last = code;
            }
        } else {
            if self.valid >> (self.depth - 2) & 1 == 1 {
                // The oldest token moves into the last register.
                self.last = self.ring[self.head];
                self.head = (self.head + 1) % RING;
                self.len -= 1;
            }
            if take {
                self.ring[(self.head + self.len) % RING] = code;
                self.len += 1;
            }
        }
        self.valid = ((self.valid << 1) | take as u64) & ((1u64 << self.depth) - 1);
        out
    }

    /// `FastPipe::drive` on this model, the same traffic and checks (the stats are equal),
    /// the samples' codes computed first in one batch on the kernel.
    pub fn drive(
        &mut self,
        samples: &[Input],
        expected: &[u16],
        garbage: &[Input],
        t: &Traffic,
        cycles: u64,
    ) -> DriveStats {
        assert!(!samples.is_empty() && samples.len() == expected.len() && !garbage.is_empty());
        // The data ports carry garbage in bubble cycles, which is never taken: only the
        // samples' codes matter.
        let mut codes = vec![0u16; samples.len()];
        self.fast.eval_codes(samples, &mut codes);
        super::pipe::drive_ports(self.cycle, expected, t, cycles, |_, reset, ce, pending| {
            let code = pending.map_or(0, |i| codes[i]);
            let ready = self.in_ready();
            (ready, self.step_code(reset, ce, pending.is_some(), code))
        })
    }
}
