//! `chebrdf bench`: the simulator's speed on this machine, in one run, against Verilator on
//! the reference RTL at the same configuration.
//!
//! ```text
//!   Design --Fast--------------> bit-true samples/s (one thread, every core; vectors in, code out)
//!          --Fast (core twin)--> bit-true samples/s of the Horner core alone (x, n in)
//!          --Fast, per kernel--> bit-true samples/s on scalar, AVX2, AVX-512 (those the CPU has)
//!          --TimingPipe::drive-> cycle-accurate cycles/s, port level (random valid / ce,
//!                                every output checked; codes in batches on the kernel)
//!          --FastPipe::drive---> the same, stage by stage (`cycle_accurate_stage_cps`)
//!          --cycle::Driver-----> the reference cycle model's cycles/s (same traffic shape)
//!          --export::export----> vector export cycles/s and MB/s (into a temporary directory)
//!          --verilator --------> the RTL's cycles/s: a generated C++ harness drives brdf_unit
//!                                with the same traffic from memory (tracing off, -O3), and
//!                                the same binary streaming every cycle's ports from memory
//!                                (only the outputs compared: `verilator_stream_cps`)
//! ```
//!
//! Every figure is the median of `runs` timed runs. The traffic and the samples come from
//! memory (a buffer of quantised samples that stays in the cache, replayed round and
//! round), so the figures measure the models, not a generator or a disk. The bench checks
//! what it times: the fast models' codes are compared with the reference model before any
//! timing, the cycle models compare every output they produce, and a run with a mismatch
//! fails the bench.
//!
//! The files: this one holds the command ([`run`]) and its result types ([`Options`],
//! [`Report`]); `timing` the bench's samples and the timed runs with their median;
//! `verilator` the generated C++ harness and the Verilator build and run; `record` the
//! machine, the date and the readable table.

mod record;
mod timing;
mod verilator;

pub use record::{machine, table, today};
pub use timing::{load_average, median, thread_cpu_s};
pub use verilator::{harness_cpp, harness_stimulus, parameter_overrides};

use crate::device::config::{ArgMode, Config};
use crate::device::describe::short as describe;
use crate::device::design::Design;
use crate::device::units::Back;
use crate::models::cycle::{Driver, Traffic};
use crate::models::fast::{Fast, FastPipe, Kernel, TimingPipe};
use crate::models::traffic::Feed;
use crate::{Error, Result};
use serde::Serialize;
use std::path::PathBuf;
use timing::{
    BUFFER, bit_true_rates, check_fast, drive_traffic, explog_core_rates, export_rates, garbage,
    samples, time_runs,
};
use verilator::{Skip, verilator};

/// What to measure, and how long.
#[derive(Clone, Debug)]
pub struct Options {
    /// Timed runs per figure (the median is reported).
    pub runs: usize,
    /// Seconds each timed run aims at.
    pub run_s: f64,
    pub seed: u64,
    /// The RTL directory (`rtl_model/`); `None` skips Verilator.
    pub rtl: Option<PathBuf>,
    /// Samples of the export measurement.
    pub export_samples: u64,
    /// Threads of the all-cores figure (default: every core).
    pub threads: usize,
    /// The kernel of the headline figures (`Auto`: the widest the CPU has).
    pub kernel: Kernel,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            runs: 5,
            run_s: 0.3,
            seed: 1,
            rtl: Some(crate::rtl::cosim::default_rtl_dir()),
            export_samples: 200_000,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            kernel: Kernel::Auto,
        }
    }
}

/// The bench's figures (`bench --json`). Rates are medians over `runs`; `None` where a
/// figure could not be measured (the reason is in `verilator_note`).
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub config: String,
    pub machine: String,
    pub threads: usize,
    pub date: String,
    pub runs: usize,
    /// The kernel of the headline figures (`bit_true_sps`, `core_sps`, `cycle_accurate_cps`).
    pub kernel: Kernel,
    /// The fastest port-level cycle-accurate model (`TimingPipe`: the timing per clock,
    /// the codes in batches on the kernel), one thread, cycles per second.
    pub cycle_accurate_cps: f64,
    /// The stage-by-stage cycle-accurate model (`FastPipe`), one thread.
    pub cycle_accurate_stage_cps: f64,
    /// The reference cycle model (`cycle::Driver` on `clock::Pipeline<&Design>`).
    pub cycle_accurate_reference_cps: f64,
    /// Fast bit-true model, one thread, samples per second (vectors in, code out), on the
    /// kernel.
    pub bit_true_sps: f64,
    /// The same on each kernel (`None` where the CPU lacks it).
    pub bit_true_sps_scalar: Option<f64>,
    pub bit_true_sps_avx2: Option<f64>,
    pub bit_true_sps_avx512: Option<f64>,
    /// The same on every core (`threads` threads).
    pub bit_true_sps_all_cores: f64,
    /// The reference bit-true model (`Design::eval`), one thread.
    pub bit_true_reference_sps: f64,
    /// Fast bit-true model in core mode (x, n in) at the same widths, one thread.
    pub core_sps: f64,
    pub core_sps_all_cores: f64,
    /// `export` into a temporary directory: cycles per second and MB (1e6 bytes) per second.
    pub export_cps: f64,
    pub export_mb_per_s: f64,
    /// Bytes one export run wrote.
    pub export_bytes: u64,
    /// Verilator on `rtl_model/`, one thread, cycles per second (the project's harness:
    /// the traffic generated in C++ as the model's driver does, a FIFO of expected codes).
    pub verilator_cps: Option<f64>,
    /// The same RTL through the streaming harness (every cycle's ports replayed from memory,
    /// only the outputs compared: `verilator::stream_file`), one thread.
    pub verilator_stream_cps: Option<f64>,
    /// Seconds to generate and build the harness (not part of `verilator_cps`).
    pub verilator_build_s: Option<f64>,
    pub verilator_version: Option<String>,
    /// Why Verilator was skipped, if it was.
    pub verilator_note: Option<String>,
    /// Ratios against Verilator's cycles per second.
    pub cycle_accurate_vs_verilator: Option<f64>,
    /// `cycle_accurate_cps` against the streaming harness.
    pub cycle_accurate_vs_verilator_stream: Option<f64>,
    pub cycle_accurate_stage_vs_verilator: Option<f64>,
    pub cycle_accurate_reference_vs_verilator: Option<f64>,
    pub bit_true_vs_verilator: Option<f64>,
    pub export_vs_verilator: Option<f64>,
    /// The same one-thread figures by on-CPU time instead of the wall clock (`None` where
    /// the system does not tell it): on a shared machine, what the model does with the
    /// time it gets.
    pub on_cpu: OnCpu,
    /// The 1-minute load average at the start and at the end of the bench.
    pub load_average: (Option<f64>, Option<f64>),
    /// The individual runs, for the record.
    pub samples: RunSamples,
}

/// One-thread rates by on-CPU time (medians).
#[derive(Clone, Debug, Default, Serialize)]
pub struct OnCpu {
    pub cycle_accurate_cps: Option<f64>,
    pub cycle_accurate_stage_cps: Option<f64>,
    pub bit_true_sps_scalar: Option<f64>,
    pub bit_true_sps_avx2: Option<f64>,
    pub bit_true_sps_avx512: Option<f64>,
    pub cycle_accurate_reference_cps: Option<f64>,
    pub bit_true_sps: Option<f64>,
    pub bit_true_reference_sps: Option<f64>,
    pub core_sps: Option<f64>,
    pub verilator_cps: Option<f64>,
    pub verilator_stream_cps: Option<f64>,
    pub cycle_accurate_vs_verilator: Option<f64>,
    pub cycle_accurate_vs_verilator_stream: Option<f64>,
    pub cycle_accurate_stage_vs_verilator: Option<f64>,
}

/// Every timed run's rate, per figure.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunSamples {
    pub cycle_accurate_cps_cpu: Vec<f64>,
    pub cycle_accurate_stage_cps_cpu: Vec<f64>,
    pub cycle_accurate_stage_cps: Vec<f64>,
    /// Per concrete kernel the CPU has: (kernel, wall-clock rates, on-CPU rates).
    pub bit_true_sps_kernels: Vec<(Kernel, Vec<f64>, Vec<f64>)>,
    pub cycle_accurate_reference_cps_cpu: Vec<f64>,
    pub bit_true_sps_cpu: Vec<f64>,
    pub bit_true_reference_sps_cpu: Vec<f64>,
    pub core_sps_cpu: Vec<f64>,
    pub verilator_cps_cpu: Vec<f64>,
    pub verilator_stream_cps: Vec<f64>,
    pub verilator_stream_cps_cpu: Vec<f64>,
    pub cycle_accurate_cps: Vec<f64>,
    pub cycle_accurate_reference_cps: Vec<f64>,
    pub bit_true_sps: Vec<f64>,
    pub bit_true_sps_all_cores: Vec<f64>,
    pub bit_true_reference_sps: Vec<f64>,
    pub core_sps: Vec<f64>,
    pub core_sps_all_cores: Vec<f64>,
    pub export_cps: Vec<f64>,
    pub verilator_cps: Vec<f64>,
}

/// Runs the bench.
pub fn run(d: &Design, o: &Options) -> Result<Report> {
    let load_start = load_average();
    let mut rs = RunSamples::default();
    let ins = samples(d, o.seed, BUFFER);
    let kernel = o.kernel.resolve().map_err(Error::Config)?;
    let fast = Fast::new(d).with_kernel(kernel).map_err(Error::Config)?;
    let mut codes = vec![0u16; ins.len()];
    fast.eval_codes(&ins, &mut codes);
    check_fast(d, &ins, &codes)?;

    // Bit-true: fast, then the reference.
    let ((one, one_cpu), all) = bit_true_rates(&fast, &ins, o);
    rs.bit_true_sps = one;
    rs.bit_true_sps_cpu = one_cpu;
    rs.bit_true_sps_all_cores = all;
    // Each kernel the CPU has, checked before it is timed.
    for k in Kernel::CONCRETE.into_iter().filter(|k| k.available()) {
        let kf = fast.clone().with_kernel(k).map_err(Error::Config)?;
        let mut kc = vec![0u16; ins.len()];
        kf.eval_codes(&ins, &mut kc);
        check_fast(d, &ins, &kc)?;
        let mut out = vec![0u16; ins.len()];
        let (w, c) = time_runs(o.runs, o.run_s, ins.len() as f64, |reps| {
            for _ in 0..reps {
                kf.eval_codes(std::hint::black_box(&ins), &mut out);
                std::hint::black_box(&out);
            }
        });
        rs.bit_true_sps_kernels.push((k, w, c));
    }
    let small = &ins[..2048];
    (rs.bit_true_reference_sps, rs.bit_true_reference_sps_cpu) =
        time_runs(o.runs, o.run_s, small.len() as f64, |reps| {
            for _ in 0..reps {
                for i in small {
                    std::hint::black_box(d.eval(std::hint::black_box(i)).out);
                }
            }
        });

    // Core mode at the same widths (the explog unit: the unit from d on).
    match d.back {
        Back::Explog(_) => {
            let ((one, one_cpu), all) = explog_core_rates(&fast, d, o);
            rs.core_sps = one;
            rs.core_sps_cpu = one_cpu;
            rs.core_sps_all_cores = all;
        }
        Back::Paper(_) => {
            let core_cfg = Config {
                arg: ArgMode::Core,
                ..d.cfg.clone()
            };
            let core = Design::new(&core_cfg)?;
            let core_fast = Fast::new(&core)
                .with_kernel(kernel)
                .map_err(Error::Config)?;
            let core_ins = samples(&core, o.seed, BUFFER);
            let mut core_codes = vec![0u16; core_ins.len()];
            core_fast.eval_codes(&core_ins, &mut core_codes);
            check_fast(&core, &core_ins, &core_codes)?;
            let ((one, one_cpu), all) = bit_true_rates(&core_fast, &core_ins, o);
            rs.core_sps = one;
            rs.core_sps_cpu = one_cpu;
            rs.core_sps_all_cores = all;
        }
    }

    // Cycle-accurate, port level: the timing per clock, the codes in batches on the
    // kernel, every output checked against the codes checked above.
    let junk = garbage(d, o.seed, 1024);
    let feed = Feed::new(&ins, &codes, &junk);
    let traffic = drive_traffic(o.seed);
    let mut failed = None;
    (rs.cycle_accurate_cps, rs.cycle_accurate_cps_cpu) =
        time_runs(o.runs, o.run_s, 65_536.0, |reps| {
            let mut pipe = TimingPipe::new(d, fast.clone());
            let st = pipe.drive(&feed, &traffic, reps * 65_536);
            if st.mismatches != 0 || st.compared == 0 {
                failed = Some(st.mismatches);
            }
        });
    if let Some(m) = failed {
        return Err(Error::Config(format!(
            "bench: the port-level cycle-accurate model mismatched {m} outputs"
        )));
    }
    // Cycle-accurate, stage by stage (the model `--vcd` uses), the same traffic.
    (rs.cycle_accurate_stage_cps, rs.cycle_accurate_stage_cps_cpu) =
        time_runs(o.runs, o.run_s, 65_536.0, |reps| {
            let mut pipe = FastPipe::new(d);
            let st = pipe.drive(&feed, &traffic, reps * 65_536);
            if st.mismatches != 0 || st.compared == 0 {
                failed = Some(st.mismatches);
            }
        });
    if let Some(m) = failed {
        return Err(Error::Config(format!(
            "bench: the fast cycle-accurate model mismatched {m} outputs"
        )));
    }
    // The reference cycle model, fed from the same buffer.
    (
        rs.cycle_accurate_reference_cps,
        rs.cycle_accurate_reference_cps_cpu,
    ) = time_runs(o.runs, o.run_s, 1.0, |reps| {
        let feed = ins.iter().zip(&codes).cycle().map(|(i, c)| (*i, *c as i64));
        let mut drv = Driver::new(d, feed, Traffic::random(o.seed));
        for _ in 0..reps {
            std::hint::black_box(drv.next());
        }
        if drv.check().mismatches != 0 {
            failed = Some(drv.check().mismatches);
        }
    });
    if let Some(m) = failed {
        return Err(Error::Config(format!(
            "bench: the reference cycle model mismatched {m} outputs"
        )));
    }

    // Export into a temporary directory.
    let (export_cps, bytes) = export_rates(d, o)?;
    rs.export_cps = export_cps.iter().map(|r| r.0).collect();
    let export_mb: Vec<f64> = export_cps.iter().map(|r| r.1 / 1e6).collect();

    // Verilator.
    let med = |v: &[f64]| (!v.is_empty()).then(|| median(v));
    let per_kernel = |k: Kernel, cpu: bool| {
        rs.bit_true_sps_kernels
            .iter()
            .find(|r| r.0 == k)
            .and_then(|r| med(if cpu { &r.2 } else { &r.1 }))
    };
    let mut rep = Report {
        config: describe(d),
        machine: machine(),
        threads: o.threads,
        date: today(),
        runs: o.runs,
        kernel,
        cycle_accurate_cps: median(&rs.cycle_accurate_cps),
        cycle_accurate_stage_cps: median(&rs.cycle_accurate_stage_cps),
        cycle_accurate_reference_cps: median(&rs.cycle_accurate_reference_cps),
        bit_true_sps: median(&rs.bit_true_sps),
        bit_true_sps_scalar: per_kernel(Kernel::Scalar, false),
        bit_true_sps_avx2: per_kernel(Kernel::Avx2, false),
        bit_true_sps_avx512: per_kernel(Kernel::Avx512, false),
        bit_true_sps_all_cores: median(&rs.bit_true_sps_all_cores),
        bit_true_reference_sps: median(&rs.bit_true_reference_sps),
        core_sps: median(&rs.core_sps),
        core_sps_all_cores: median(&rs.core_sps_all_cores),
        export_cps: median(&rs.export_cps),
        export_mb_per_s: median(&export_mb),
        export_bytes: bytes,
        verilator_cps: None,
        verilator_stream_cps: None,
        verilator_build_s: None,
        verilator_version: None,
        verilator_note: None,
        cycle_accurate_vs_verilator: None,
        cycle_accurate_vs_verilator_stream: None,
        cycle_accurate_stage_vs_verilator: None,
        cycle_accurate_reference_vs_verilator: None,
        bit_true_vs_verilator: None,
        export_vs_verilator: None,
        on_cpu: OnCpu::default(),
        load_average: (load_start, None),
        samples: RunSamples::default(),
    };
    match &o.rtl {
        None => rep.verilator_note = Some("skipped (--no-verilator)".into()),
        Some(rtl) => match verilator(d, rtl, &ins, &codes, &junk, &traffic, o) {
            Ok(v) => {
                rs.verilator_cps = v.cps;
                rs.verilator_cps_cpu = v.cps_cpu;
                rs.verilator_stream_cps = v.stream_cps;
                rs.verilator_stream_cps_cpu = v.stream_cps_cpu;
                let vc = median(&rs.verilator_cps);
                rep.verilator_cps = Some(vc);
                rep.verilator_stream_cps = med(&rs.verilator_stream_cps);
                rep.cycle_accurate_vs_verilator_stream =
                    rep.verilator_stream_cps.map(|s| rep.cycle_accurate_cps / s);
                rep.verilator_build_s = Some(v.build_s);
                rep.verilator_version = Some(v.version);
                rep.cycle_accurate_vs_verilator = Some(rep.cycle_accurate_cps / vc);
                rep.cycle_accurate_stage_vs_verilator = Some(rep.cycle_accurate_stage_cps / vc);
                rep.cycle_accurate_reference_vs_verilator =
                    Some(rep.cycle_accurate_reference_cps / vc);
                rep.bit_true_vs_verilator = Some(rep.bit_true_sps / vc);
                rep.export_vs_verilator = Some(rep.export_cps / vc);
            }
            Err(Skip::Absent(msg)) => rep.verilator_note = Some(msg),
            Err(Skip::Failed(e)) => return Err(e),
        },
    }
    rep.on_cpu = OnCpu {
        cycle_accurate_cps: med(&rs.cycle_accurate_cps_cpu),
        cycle_accurate_stage_cps: med(&rs.cycle_accurate_stage_cps_cpu),
        bit_true_sps_scalar: per_kernel(Kernel::Scalar, true),
        bit_true_sps_avx2: per_kernel(Kernel::Avx2, true),
        bit_true_sps_avx512: per_kernel(Kernel::Avx512, true),
        cycle_accurate_reference_cps: med(&rs.cycle_accurate_reference_cps_cpu),
        bit_true_sps: med(&rs.bit_true_sps_cpu),
        bit_true_reference_sps: med(&rs.bit_true_reference_sps_cpu),
        core_sps: med(&rs.core_sps_cpu),
        verilator_cps: med(&rs.verilator_cps_cpu),
        verilator_stream_cps: med(&rs.verilator_stream_cps_cpu),
        cycle_accurate_vs_verilator: None,
        cycle_accurate_vs_verilator_stream: None,
        cycle_accurate_stage_vs_verilator: None,
    };
    if let (Some(a), Some(b)) = (
        rep.on_cpu.cycle_accurate_cps,
        rep.on_cpu.verilator_stream_cps,
    ) {
        rep.on_cpu.cycle_accurate_vs_verilator_stream = Some(a / b);
    }
    if let Some(b) = rep.on_cpu.verilator_cps {
        rep.on_cpu.cycle_accurate_vs_verilator = rep.on_cpu.cycle_accurate_cps.map(|a| a / b);
        rep.on_cpu.cycle_accurate_stage_vs_verilator =
            rep.on_cpu.cycle_accurate_stage_cps.map(|a| a / b);
    }
    rep.load_average.1 = load_average();
    rep.samples = rs;
    Ok(rep)
}
