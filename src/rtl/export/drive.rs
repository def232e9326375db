//! The export's fast path: the same cycles as [`cycle::Driver`] on the reference pipeline,
//! from the fast cycle-accurate model ([`FastPipe`]) fed by the fast bit-true model
//! ([`Fast`]) in batches.
//!
//! Recording the ports through the reference pipeline (stage by stage, a `Token` per
//! register) and the reference `Design::eval` per sample bounded the export at about 2 M
//! cycles/s once the hex formatting was fixed; the ports are all a vector set holds, and
//! `FastPipe` is bit-exact with the reference on them (in_ready, out_valid, out, cycle by
//! cycle: tests/fast.rs), as `Fast` is on codes and overflow events. [`FastDriver`] draws the
//! traffic from the same random stream in the same order as `cycle::Driver` (a `random_bool`
//! for the source's offer while it has nothing pending, one for `ce`, eleven words of
//! garbage on a cycle without a valid input), so the files are the same bytes: tests/export.rs
//! compares them with those of the reference path, which `--vcd` still takes (the waveform
//! needs every stage register, which only the reference pipeline has).

use super::ExportError;
use super::run::Counts;
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::inputs::workload::Sample;
use crate::models::cycle::{CycleRecord, Traffic};
use crate::models::fast::{Fast, FastOut, FastPipe};
use rand::{Rng, RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::VecDeque;

/// Samples quantised and evaluated per batch: large enough for the lane path, small enough
/// to stay in cache.
const BATCH: usize = 1024;

/// The samples as `(input, bit-true output code)`, quantised and evaluated a batch at a time
/// by [`Fast`], with the counts `export` keeps per sample (samples, overflow events, the
/// first `n` that does not fit the port).
pub(super) struct BatchFeed<'a, 's> {
    d: &'a Design,
    fast: Fast,
    src: Box<dyn Iterator<Item = Sample> + 's>,
    inputs: Vec<Input>,
    outs: Vec<FastOut>,
    pos: usize,
    pub counts: Counts,
    pub port_err: Option<ExportError>,
}

impl<'a, 's> BatchFeed<'a, 's> {
    pub fn new(d: &'a Design, src: Box<dyn Iterator<Item = Sample> + 's>) -> Self {
        BatchFeed {
            d,
            fast: Fast::new(d),
            src,
            inputs: Vec::with_capacity(BATCH),
            outs: Vec::with_capacity(BATCH),
            pos: 0,
            counts: Counts::default(),
            port_err: None,
        }
    }

    fn refill(&mut self) {
        self.inputs.clear();
        self.inputs.extend(
            self.src
                .by_ref()
                .take(BATCH)
                .map(|s| self.d.quantize_input(&s)),
        );
        self.outs.clear();
        self.outs.resize(self.inputs.len(), FastOut::default());
        self.fast.eval_batch(&self.inputs, &mut self.outs);
        for (inp, o) in self.inputs.iter().zip(&self.outs) {
            note_sample(self.d, inp, o, &mut self.counts, &mut self.port_err);
        }
        self.pos = 0;
    }
}

/// Counts one sample the way `export` reports it: the sample, its overflow events, and the
/// first whose `n` does not fit the `in_exp` port.
pub(super) fn note_sample(
    d: &Design,
    input: &Input,
    o: &FastOut,
    counts: &mut Counts,
    port_err: &mut Option<ExportError>,
) {
    if input.n as u64 >= 1u64 << d.w_n() && port_err.is_none() {
        *port_err = Some(ExportError::PortRange {
            index: counts.samples,
            n: input.n,
            w_n: d.w_n(),
        });
    }
    counts.samples += 1;
    counts.saturations += o.events.saturations as u64;
    counts.wraps += o.events.wraps as u64;
}

impl Iterator for BatchFeed<'_, '_> {
    type Item = (Input, i64);

    fn next(&mut self) -> Option<(Input, i64)> {
        if self.pos == self.inputs.len() {
            self.refill();
            if self.inputs.is_empty() {
                return None;
            }
        }
        let i = self.pos;
        self.pos += 1;
        Some((self.inputs[i], self.outs[i].out))
    }
}

/// `cycle::Driver` on [`FastPipe`]: the same traffic, the same records, the same checks of
/// every output against the bit-true code (no resource-conflict count: that is the
/// reference pipeline's, and tests/fast.rs and tests/models.rs hold it at 0).
pub(super) struct FastDriver<'a, I: Iterator<Item = (Input, i64)>> {
    pub pipe: FastPipe,
    design: &'a Design,
    pub inputs: I,
    traffic: Traffic,
    rng: Xoshiro256PlusPlus,
    pending: Option<(Input, i64)>,
    exhausted: bool,
    expected: VecDeque<i64>,
    pub compared: u64,
    pub mismatches: u64,
    pub flushed: u64,
}

impl<'a, I: Iterator<Item = (Input, i64)>> FastDriver<'a, I> {
    pub fn new(design: &'a Design, inputs: I, traffic: Traffic) -> Self {
        FastDriver {
            pipe: FastPipe::new(design),
            design,
            inputs,
            traffic,
            // The seed and salt of `cycle::Driver`: the same stream.
            rng: Xoshiro256PlusPlus::seed_from_u64(traffic.seed ^ Traffic::SALT),
            pending: None,
            exhausted: false,
            expected: VecDeque::new(),
            compared: 0,
            mismatches: 0,
            flushed: 0,
        }
    }

    /// `cycle::Driver`'s garbage: nine vector components, then `x`, then `n`, in that order.
    fn garbage(&mut self) -> Input {
        let f = &self.design.fmt;
        let mut v = [[0i64; 3]; 3];
        for row in v.iter_mut() {
            for c in row.iter_mut() {
                *c = f.vin.from_bits(self.rng.next_u64());
            }
        }
        let x = f.x.from_bits(self.rng.next_u64());
        let n = (self.rng.next_u64() & ((1 << self.design.w_n()) - 1)) as u32;
        Input { v, x, n }
    }
}

impl<I: Iterator<Item = (Input, i64)>> Iterator for FastDriver<'_, I> {
    type Item = CycleRecord;

    /// One cycle, step for step as `cycle::Driver::next`.
    fn next(&mut self) -> Option<CycleRecord> {
        if self.pending.is_none() && !self.exhausted && self.rng.random_bool(self.traffic.p_valid) {
            self.pending = self.inputs.next();
            self.exhausted = self.pending.is_none();
        }
        if self.exhausted && self.pending.is_none() && self.expected.is_empty() {
            return None;
        }
        let cycle = self.pipe.cycle;
        let t = &self.traffic;
        let reset =
            cycle < t.reset_cycles || t.mid_reset_at.is_some_and(|m| cycle >= m && cycle < m + 2);
        let ce = self.rng.random_bool(t.p_ce);
        let in_valid = self.pending.is_some();
        let input = match self.pending {
            Some((i, _)) => i,
            None => self.garbage(),
        };
        let accepted = !reset && ce && in_valid && self.pipe.in_ready();
        let out = self.pipe.step(reset, ce, in_valid, &input);
        let code = if out.out_valid { out.out } else { 0 };
        if out.out_valid && ce {
            self.compared += 1;
            if self.expected.pop_front() != Some(code) {
                self.mismatches += 1;
            }
        }
        if reset {
            self.flushed += self.expected.len() as u64;
            self.expected.clear();
        }
        if accepted {
            let (_, want) = self.pending.take().expect("in_valid");
            self.expected.push_back(want);
        }
        Some(CycleRecord {
            cycle,
            reset,
            ce,
            in_valid,
            input,
            in_ready: out.in_ready,
            out_valid: out.out_valid,
            out: code,
        })
    }
}
