//! The check of a port-level run, apart from the traffic that drives it: [`Checker`] holds
//! the expected code of every token a model accepted in a FIFO and compares each output the
//! consumer takes with the oldest (a reset drops what is in flight); [`DriveStats`] is what
//! a driving run reports of it. Every run of the one driver (`traffic::Drive`: `cycle::Driver`,
//! `FastPipe::drive`, `TimingPipe::drive`) is checked by this one type, so "the same
//! outputs" means the same thing for every port model.
//!
//! ```text
//!   accepted (expected code) --> |FIFO (64 slots)| --oldest--> == out (out_valid & ce)
//!                                 ^ reset: flushed
//! ```

/// What a driving run saw.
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
