//! A simulation run: samples from a workload (or a CSV) go through the bit-true model, the
//! float golden model, the fast model on the chosen kernel (`--kernel`, in batches) and the
//! cycle-accurate model under random bubbles and stalls; every output is compared, and the error against the ideal and algorithm references is
//! summarised in a [`Report`].

use crate::device::datapath::{Input, flag};
use crate::device::design::Design;
use crate::hw::fixed_point::Format;
use crate::hw::waveform::Waveform;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::{Sample, csv_fields, csv_header};
use crate::io::output::AtomicFile;
use crate::models::cycle::{self, Driver, Traffic};
use crate::models::fast::{Fast, Kernel};
use crate::models::golden;
use crate::models::ideal::{algorithm_at_cut, ideal};
use crate::runs::metrics::{Acc, ErrStats};
use crate::{Error, Result};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// What a run does besides comparing.
pub struct Options {
    pub samples: SampleSource,
    pub seed: u64,
    /// One CSV row per sample: inputs, `out`, `ideal`.
    pub dump: Option<PathBuf>,
    /// A waveform of the ports and stage registers.
    pub vcd: Option<PathBuf>,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// The kernel of the fast model's cross-check (`Auto`: the widest the CPU has).
    pub kernel: Kernel,
}

/// The outcome of a run (`sim --json` prints it).
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub latency_cycles: usize,
    pub initiation_interval: usize,
    pub samples: u64,
    pub cycles: u64,
    /// Bit-true = float golden on every sample, and cycle-accurate = bit-true on every output.
    pub bit_exact: bool,
    pub mismatches: u64,
    pub mismatches_golden: u64,
    pub mismatches_cycle: u64,
    /// Samples where the fast model on `kernel` gives another code than the bit-true model.
    pub mismatches_fast: u64,
    /// The fast model's kernel (resolved).
    pub kernel: Kernel,
    /// Against ideal `cos^n`, over samples with `n` in range.
    pub max_abs_err_lsb: f64,
    pub mean_abs_err_lsb: f64,
    /// Share of the samples with `n` in range whose code is the correctly rounded ideal,
    /// `out == round(cos^n (2^w_out - 1))`.
    pub correctly_rounded: f64,
    /// Max `|out - ideal| / ideal` where ideal >= 0.5.
    pub max_rel_err_epicentre: f64,
    pub epicentre_samples: u64,
    /// `|algorithm - ideal|`.
    pub approximation: ErrStats,
    /// `|out - algorithm|` over the samples where the device and the algorithm are on the
    /// same side of the cut: the error of the widths (inputs and arithmetic).
    pub quantisation: ErrStats,
    /// Samples whose quantised argument lies on the other side of the cut from the exact
    /// one (one side outputs 0, the other the quadratic's value there), and their
    /// `|out - algorithm|`. Where the cut is a step (the cosine mode's vertex, about 0.18 of
    /// full scale) this is the step; where the quadratic reaches 0 there (angle) it is small.
    pub cut_crossings: u64,
    pub cut_crossing: ErrStats,
    pub saturations: u64,
    pub wraps: u64,
    /// Samples with an overflow event anywhere in the datapath.
    pub samples_with_overflow: u64,
    pub back_facing: u64,
    pub d_clamped: u64,
    pub n_out_of_range: u64,
    pub beyond_cut: u64,
    /// Enabled cycles in which an input waited for `in_ready` (back-pressure of `shared`).
    pub input_waits: u64,
    /// Shared-resource conflicts (must be 0).
    pub conflicts: u64,
    pub elapsed_s: f64,
}

/// Errors of one output code against the references, in LSBs of the output.
pub struct SampleErr {
    pub vs_ideal: f64,
    pub approx: f64,
    /// `out - algorithm`.
    pub quant: f64,
    /// The device's quantised argument and the exact one lie on different sides of the
    /// cut: `quant` is then the cut's step, not the widths' error.
    pub crossed_cut: bool,
    pub ideal: f64,
}

impl SampleErr {
    /// The widths' error (`quant`), or `None` where the sample crossed the cut: the one rule
    /// by which sim, sweep and the report keep the cut's step out of the quantisation figure.
    pub fn widths_err(&self) -> Option<f64> {
        (!self.crossed_cut).then_some(self.quant)
    }
}

/// The error figures of one sample given its output code and flags (`datapath::flag`).
pub fn sample_err(d: &Design, s: &Sample, out: i64, flags: u8) -> SampleErr {
    let full = d.fmt.full_scale();
    let id = ideal(s);
    let (al, al_beyond) = algorithm_at_cut(d, s);
    let dev_beyond = flags & flag::BEYOND != 0;
    SampleErr {
        vs_ideal: out as f64 - id * full,
        approx: (al - id) * full,
        quant: out as f64 - al * full,
        // Back-facing on either side is not a crossing of the cut (cos^n and the output
        // both vanish there), nor is an exponent outside the ROM.
        crossed_cut: flags & (flag::BACK | flag::N_BAD) == 0
            && al_beyond.is_some_and(|b| b != dev_beyond),
        ideal: id,
    }
}

/// Runs the simulation.
pub fn run(d: &Design, opts: &Options) -> Result<Report> {
    let start = Instant::now();
    let (total, mut iter) =
        opts.samples
            .open_set(d.cfg.model, d.cfg.arg, d.cfg.n_max, d.cfg.n_set.as_deref())?;

    // A short run is over before a bar would be worth drawing.
    let bar = crate::io::progress::bar(opts.progress && total >= 100_000, total, "samples", true);

    let mut dump = match &opts.dump {
        Some(p) => {
            let mut f = AtomicFile::create(p)?;
            writeln!(
                f.writer(),
                "{},out,ideal",
                csv_header(d.cfg.model, d.cfg.arg)
            )
            .map_err(|e| Error::io(p, e))?;
            Some((f, p.clone()))
        }
        None => None,
    };

    let mut r = Report {
        latency_cycles: d.latency(),
        initiation_interval: 0,
        samples: 0,
        cycles: 0,
        bit_exact: false,
        mismatches: 0,
        mismatches_golden: 0,
        mismatches_cycle: 0,
        mismatches_fast: 0,
        kernel: Kernel::Auto,
        max_abs_err_lsb: 0.0,
        mean_abs_err_lsb: 0.0,
        max_rel_err_epicentre: 0.0,
        epicentre_samples: 0,
        approximation: ErrStats::default(),
        quantisation: ErrStats::default(),
        cut_crossings: 0,
        cut_crossing: ErrStats::default(),
        saturations: 0,
        wraps: 0,
        samples_with_overflow: 0,
        back_facing: 0,
        d_clamped: 0,
        n_out_of_range: 0,
        beyond_cut: 0,
        input_waits: 0,
        conflicts: 0,
        elapsed_s: 0.0,
        correctly_rounded: 0.0,
    };
    let mut rounded_ok = 0u64;
    let (mut e_ideal, mut e_approx, mut e_quant) = (Acc::default(), Acc::default(), Acc::default());
    let mut e_cross = Acc::default();
    let full = d.fmt.full_scale();
    let mut dump_err: Option<Error> = None;
    // The fast model on the kernel, checked in batches of the samples and their codes.
    let fast = Fast::new(d)
        .with_kernel(opts.kernel)
        .map_err(Error::Config)?;
    r.kernel = fast.kernel();
    const BATCH: usize = 4096;
    let mut batch: Vec<(Input, i64)> = Vec::with_capacity(BATCH);
    let mut mism_fast = 0u64;
    let mut check_batch = |batch: &mut Vec<(Input, i64)>| {
        let ins: Vec<Input> = batch.iter().map(|b| b.0).collect();
        let mut codes = vec![0u16; ins.len()];
        fast.eval_codes(&ins, &mut codes);
        mism_fast += batch
            .iter()
            .zip(&codes)
            .filter(|(b, c)| b.1 != **c as i64)
            .count() as u64;
        batch.clear();
    };

    // The bit-true and golden checks and the error figures happen as each sample is handed
    // to the driver; the driver then checks the cycle-accurate model against the bit-true
    // output.
    let feed = std::iter::from_fn(|| {
        let s = iter.next()?;
        let input: Input = d.quantize_input(&s);
        let tok = d.eval(&input);
        r.samples += 1;
        if golden::eval(d, &input) != tok.out {
            r.mismatches_golden += 1;
        }
        r.saturations += tok.events.saturations as u64;
        r.wraps += tok.events.wraps as u64;
        r.samples_with_overflow += tok.events.any() as u64;
        r.back_facing += (tok.flags & flag::BACK != 0) as u64;
        r.d_clamped += (tok.flags & flag::D_CLAMPED != 0) as u64;
        r.beyond_cut += (tok.flags & (flag::BEYOND | flag::N_BAD) == flag::BEYOND) as u64;
        if tok.flags & flag::N_BAD != 0 {
            r.n_out_of_range += 1;
        } else {
            let e = sample_err(d, &s, tok.out, tok.flags);
            rounded_ok += (tok.out as f64 == (e.ideal * full).round()) as u64;
            e_ideal.add(e.vs_ideal);
            e_approx.add(e.approx);
            match e.widths_err() {
                Some(q) => {
                    e_quant.add(q);
                }
                None => {
                    r.cut_crossings += 1;
                    e_cross.add(e.quant);
                }
            }
            if e.ideal >= 0.5 {
                r.epicentre_samples += 1;
                let rel = (tok.out as f64 / full - e.ideal).abs() / e.ideal;
                r.max_rel_err_epicentre = r.max_rel_err_epicentre.max(rel);
            }
        }
        // One row per sample, out-of-range n included (its ideal is still cos^n).
        if let Some((f, p)) = dump.as_mut()
            && dump_err.is_none()
            && let Err(err) = writeln!(f.writer(), "{},{},{}", csv_fields(&s), tok.out, ideal(&s))
        {
            dump_err = Some(Error::io(p.as_path(), err));
        }
        if r.samples.is_multiple_of(4096) {
            bar.set_position(r.samples);
        }
        batch.push((input, tok.out));
        if batch.len() == BATCH {
            check_batch(&mut batch);
        }
        Some((input, tok.out))
    });

    let mut driver = Driver::new(d, feed, Traffic::random(opts.seed));
    // The waveform streams into a temporary file that is renamed into place at the end.
    let mut vcd_file = match &opts.vcd {
        Some(p) => Some((AtomicFile::create(p)?, p.clone())),
        None => None,
    };
    let mut wave = match vcd_file.as_mut() {
        Some((f, p)) => Some((
            Waveform::new(f.writer(), "brdf_unit", &cycle::signals(d))
                .map_err(|e| Error::io(p.as_path(), e))?,
            p.clone(),
        )),
        None => None,
    };
    let cycles = loop {
        // Ctrl-C: stop between cycles; the dump and the waveform are dropped unwritten.
        if driver.pipe.cycle.is_multiple_of(4096) {
            crate::io::interrupt::check()?;
        }
        let regs = if wave.is_some() {
            cycle::register_values(d, &driver.pipe)
        } else {
            Vec::new()
        };
        match driver.next() {
            Some(rec) => {
                if let Some((w, p)) = wave.as_mut() {
                    w.sample(&cycle::values(d, &regs, &rec))
                        .map_err(|e| Error::io(p.as_path(), e))?;
                }
            }
            None => break driver.pipe.cycle,
        }
    };
    bar.finish_and_clear();
    let ii = driver.pipe.initiation_interval();
    let (check, dropped, conflicts) = (
        driver.check().clone(),
        driver.pipe.dropped,
        driver.pipe.conflicts,
    );
    drop(driver);
    check_batch(&mut batch);
    r.mismatches_fast = mism_fast;
    r.initiation_interval = ii;
    r.input_waits = dropped;
    r.conflicts = conflicts;
    // Every sample must come out (or be flushed by a reset): a lost one is a mismatch too.
    r.mismatches_cycle = check.mismatches + check.lost(r.samples);
    r.cycles = cycles;
    r.mismatches = r.mismatches_golden + r.mismatches_cycle + r.mismatches_fast;
    r.bit_exact = r.mismatches == 0 && r.conflicts == 0 && r.samples > 0;
    let s = e_ideal.stats();
    r.max_abs_err_lsb = s.max_abs_err_lsb;
    r.mean_abs_err_lsb = s.mean_abs_err_lsb;
    let in_range = r.samples - r.n_out_of_range;
    r.correctly_rounded = if in_range > 0 {
        rounded_ok as f64 / in_range as f64
    } else {
        0.0
    };
    r.approximation = e_approx.stats();
    r.quantisation = e_quant.stats();
    r.cut_crossing = e_cross.stats();
    if let Some(e) = dump_err {
        return Err(e);
    }
    if let Some((w, p)) = wave {
        w.finish().map_err(|e| Error::io(p.as_path(), e))?;
    }
    // Every file is flushed before any is renamed into place: a write error on one leaves
    // none behind.
    for f in [vcd_file.as_mut(), dump.as_mut()].into_iter().flatten() {
        f.0.flush()?;
    }
    if let Some((f, _)) = vcd_file {
        f.commit()?;
    }
    if let Some((f, _)) = dump {
        f.commit()?;
    }
    r.elapsed_s = start.elapsed().as_secs_f64();
    Ok(r)
}

/// The readable summary of a report.
pub fn summary(d: &Design, r: &Report) -> String {
    let f: &Format = &d.fmt.out;
    format!(
        "{cfg}\n\
         pipeline: latency {lat} cycles, initiation interval {ii}; {cyc} cycles for {n} samples\n\
         bit-exact: {be} (golden mismatches {mg}, cycle mismatches {mc})\n\
         error vs ideal ({f}, LSB): max {mx:.3}, mean {mn:.4}; epicentre max relative {rel:.4} ({es} samples)\n\
         correctly rounded (out = round(ideal)): {cr:.2} % of the samples\n\
         approximation (algorithm vs ideal): max {amx:.3}, mean {amn:.4} LSB\n\
         quantisation (device vs algorithm): max {qmx:.3}, mean {qmn:.4} LSB\n\
         cut crossings (quantised argument on the other side of the cut): {cc} samples, max {ccx:.3} LSB\n\
         events: saturations {sat}, wraps {wr}; back-facing {bf}, d clamped {dc}, beyond cut {bc}, n out of range {nb}\n\
         time: {t:.2} s",
        cfg = crate::device::describe::short(d),
        lat = r.latency_cycles,
        ii = r.initiation_interval,
        cyc = r.cycles,
        n = r.samples,
        be = r.bit_exact,
        mg = r.mismatches_golden,
        mc = r.mismatches_cycle,
        mx = r.max_abs_err_lsb,
        mn = r.mean_abs_err_lsb,
        rel = r.max_rel_err_epicentre,
        es = r.epicentre_samples,
        cr = 100.0 * r.correctly_rounded,
        amx = r.approximation.max_abs_err_lsb,
        amn = r.approximation.mean_abs_err_lsb,
        qmx = r.quantisation.max_abs_err_lsb,
        qmn = r.quantisation.mean_abs_err_lsb,
        cc = r.cut_crossings,
        ccx = r.cut_crossing.max_abs_err_lsb,
        sat = r.saturations,
        wr = r.wraps,
        bf = r.back_facing,
        dc = r.d_clamped,
        bc = r.beyond_cut,
        nb = r.n_out_of_range,
        t = r.elapsed_s,
    )
}
