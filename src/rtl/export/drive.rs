//! The export's fast path: the same cycles as [`cycle::Driver`] on the reference pipeline,
//! from the port-level cycle-accurate model ([`TimingPipe`], its codes from the fast
//! bit-true model [`Fast`] in batches on the vector kernel), the samples made on a thread
//! of their own ([`drive`]).
//!
//! Recording the ports through the reference pipeline (stage by stage, a `Token` per
//! register) and the reference `Design::eval` per sample bounded the export at about 2 M
//! cycles/s once the hex formatting was fixed; the ports are all a vector set holds, and
//! `TimingPipe` is bit-exact with the reference on them (in_ready, out_valid, out, cycle by
//! cycle: tests/fast.rs), as `Fast` is on codes and overflow events. `cycle::Driver` runs on
//! `TimingPipe` (`Driver::with_pipe`): the same traffic from the same random stream, so the
//! files are the same bytes: tests/export.rs
//! compares them with those of the reference path, which `--vcd` still takes (the waveform
//! needs every stage register, which only the reference pipeline has).

use super::ExportError;
use super::set::Counts;
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::hw::clock::{Inputs, Outputs};
use crate::inputs::workload::Sample;
use crate::models::cycle::{CycleRecord, Driver, PortModel, Traffic};
use crate::models::fast::{Fast, FastOut, TimingPipe};
use crate::models::traffic::Checker;
use std::cell::Cell;
use std::rc::Rc;
use std::sync::mpsc::Receiver;

/// Samples quantised and evaluated per batch: large enough for the lane path and to make
/// the hand-over between threads rare, small enough to stay in cache.
const BATCH: usize = 1024;

/// Batches in flight between the sample thread and the driver.
const BATCHES_QUEUED: usize = 8;

/// A batch: the inputs and their bit-true output codes.
type Batch = (Vec<Input>, Vec<i64>);

/// The samples as `(input, bit-true output code)`, quantised and evaluated a batch at a time
/// by [`Fast`], with the counts `export` keeps per sample (samples, overflow events, the
/// first `n` that does not fit the port).
struct Producer<'a, 's> {
    d: &'a Design,
    fast: Fast,
    src: Box<dyn Iterator<Item = Sample> + Send + 's>,
    inputs: Vec<Input>,
    codes: Vec<u16>,
    counts: Counts,
    port_err: Option<ExportError>,
}

impl<'a, 's> Producer<'a, 's> {
    fn new(d: &'a Design, src: Box<dyn Iterator<Item = Sample> + Send + 's>) -> Self {
        Producer {
            d,
            fast: Fast::new(d),
            src,
            inputs: Vec::with_capacity(BATCH),
            codes: Vec::with_capacity(BATCH),
            counts: Counts::default(),
            port_err: None,
        }
    }

    /// The next batch; empty once the samples are exhausted.
    fn batch(&mut self) -> Batch {
        self.inputs.clear();
        self.inputs.extend(
            self.src
                .by_ref()
                .take(BATCH)
                .map(|s| self.d.quantize_input(&s)),
        );
        // The codes on the vector kernel, the batch's events counted there: the export
        // keeps only their totals (and the first `n` that does not fit the port).
        self.codes.clear();
        self.codes.resize(self.inputs.len(), 0);
        let ev = self.fast.eval_codes_events(&self.inputs, &mut self.codes);
        for inp in &self.inputs {
            note_port(self.d, inp, &mut self.counts, &mut self.port_err);
        }
        self.counts.saturations += ev.saturations as u64;
        self.counts.wraps += ev.wraps as u64;
        let codes = self.codes.iter().map(|&c| c as i64).collect();
        // The inputs move to the driver as they are (a fresh buffer for the next batch costs
        // less than copying them).
        (
            std::mem::replace(&mut self.inputs, Vec::with_capacity(BATCH)),
            codes,
        )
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
    note_port(d, input, counts, port_err);
    counts.saturations += o.events.saturations as u64;
    counts.wraps += o.events.wraps as u64;
}

/// [`note_sample`] without the events: the sample, and the first whose `n` does not fit
/// the `in_exp` port.
fn note_port(d: &Design, input: &Input, counts: &mut Counts, port_err: &mut Option<ExportError>) {
    if input.n as u64 >= 1u64 << d.w_n() && port_err.is_none() {
        *port_err = Some(ExportError::PortRange {
            index: counts.samples,
            n: input.n,
            w_n: d.w_n(),
        });
    }
    counts.samples += 1;
}

/// The batches as they arrive from the sample thread, one sample at a time; the code of
/// the last one handed out also goes to `code`, which [`Timed`] reads.
struct Received {
    rx: Receiver<Batch>,
    cur: Batch,
    pos: usize,
    code: Rc<Cell<u16>>,
}

/// [`TimingPipe`] as the driver's port model: the code of the sample on the data ports is
/// the one the sample thread computed (the driver offers the samples in the order it
/// receives them, and takes the next only once the pending one is taken, so the last one
/// received is the one on the ports). The values are the fast bit-true model's, held
/// equal to the reference by tests/fast.rs; what the driver checks here is the timing:
/// every output in order, at its cycle, none lost or invented. `FastPipe` (the stages one
/// by one) took a quarter of the export's time for the same ports.
struct Timed {
    pipe: TimingPipe,
    code: Rc<Cell<u16>>,
}

impl PortModel for Timed {
    fn cycle(&self) -> u64 {
        self.pipe.cycle
    }
    fn step_ports(&mut self, i: &Inputs<Input>) -> Outputs<i64> {
        let o = self
            .pipe
            .step_code(i.reset, i.ce, i.in_valid, self.code.get());
        o.ports()
    }
}

impl Iterator for Received {
    type Item = (Input, i64);

    fn next(&mut self) -> Option<(Input, i64)> {
        if self.pos == self.cur.0.len() {
            // A closed channel is the end of the samples (the producer sends no empty batch).
            self.cur = self.rx.recv().ok()?;
            self.pos = 0;
        }
        let i = self.pos;
        self.pos += 1;
        self.code.set(self.cur.1[i] as u16);
        Some((self.cur.0[i], self.cur.1[i]))
    }
}

/// What driving a port model over the samples gave ([`drive`], and the export's reference
/// run): the checker's counts, the cycle count, the per-sample counts.
pub(super) struct Driven {
    pub counts: Counts,
    pub port_err: Option<ExportError>,
    pub mismatches: u64,
    pub compared: u64,
    pub flushed: u64,
    pub cycles: u64,
    /// The reference pipeline's resource conflicts (`TimingPipe` counts none).
    pub conflicts: u64,
}

impl Driven {
    /// The counts of a finished run: the samples', the checker's at the end, the clocks.
    pub(super) fn new(
        (counts, port_err): (Counts, Option<ExportError>),
        check: &Checker,
        cycles: u64,
        conflicts: u64,
    ) -> Driven {
        Driven {
            counts,
            port_err,
            mismatches: check.mismatches,
            compared: check.compared,
            flushed: check.flushed,
            cycles,
            conflicts,
        }
    }
}

/// Drives [`TimingPipe`] over `src` with `traffic`, handing each cycle's record to `record`.
///
/// The samples are generated (or read), quantised and evaluated on a thread of their own,
/// a batch at a time: that is about half of the work (the workload generator's
/// trigonometry alone is a quarter), and the other half (the pipeline, the hex lines, the
/// hash and the writes) stays on the calling thread. The order of the samples, and so every
/// byte, does not depend on the threads. An error from `record` stops the run: dropping the
/// receiver makes the sample thread's next send fail, and it ends.
pub(super) fn drive<E>(
    d: &Design,
    src: Box<dyn Iterator<Item = Sample> + Send + '_>,
    traffic: Traffic,
    mut record: impl FnMut(&CycleRecord) -> std::result::Result<(), E>,
) -> std::result::Result<Driven, E> {
    std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(BATCHES_QUEUED);
        let producer = s.spawn(move || {
            let mut p = Producer::new(d, src);
            loop {
                let b = p.batch();
                if b.0.is_empty() || tx.send(b).is_err() {
                    break;
                }
            }
            (p.counts, p.port_err)
        });
        let code = Rc::new(Cell::new(0));
        let feed = Received {
            rx,
            cur: (Vec::new(), Vec::new()),
            pos: 0,
            code: code.clone(),
        };
        let pipe = Timed {
            pipe: TimingPipe::new(d, Fast::new(d)),
            code,
        };
        let mut driver = Driver::with_pipe(d, pipe, feed, traffic);
        let mut res = Ok(());
        for rec in driver.by_ref() {
            if let Err(e) = record(&rec) {
                res = Err(e);
                break;
            }
        }
        let (check, cycles) = (driver.check().clone(), driver.pipe.pipe.cycle);
        drop(driver);
        let samples = producer
            .join()
            .unwrap_or_else(|e| std::panic::resume_unwind(e));
        res.map(|()| Driven::new(samples, &check, cycles, 0))
    })
}
