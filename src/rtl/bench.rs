//! `chebrdf bench`: the simulator's speed on this machine, in one run, against Verilator on
//! the reference RTL at the same configuration.
//!
//! ```text
//!   Design --Fast--------------> bit-true samples/s (one thread, every core; vectors in, code out)
//!          --Fast (core twin)--> bit-true samples/s of the Horner core alone (x, n in)
//!          --FastPipe::drive---> cycle-accurate cycles/s  (random valid / ce, every output checked)
//!          --cycle::Driver-----> the reference cycle model's cycles/s (same traffic shape)
//!          --export::export----> vector export cycles/s and MB/s (into a temporary directory)
//!          --verilator --------> the RTL's cycles/s: a generated C++ harness drives brdf_unit
//!                                with the same traffic from memory (tracing off, -O3)
//! ```
//!
//! Every figure is the median of `runs` timed runs. The traffic and the samples come from
//! memory (a buffer of quantised samples that stays in the cache, replayed round and
//! round), so the figures measure the models, not a generator or a disk. The bench checks
//! what it times: the fast models' codes are compared with the reference model before any
//! timing, the cycle models compare every output they produce, and a run with a mismatch
//! fails the bench.

use crate::device::config::{ArgMode, Config};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::{Generator, Workload};
use crate::models::cycle::{Driver, Traffic};
use crate::models::fast::{Fast, FastPipe};
use crate::rtl::export;
use crate::runs::sim::describe;
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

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
    /// Fast cycle-accurate model (`FastPipe`), one thread, cycles per second.
    pub cycle_accurate_cps: f64,
    /// The reference cycle model (`cycle::Driver` on `clock::Pipeline<&Design>`).
    pub cycle_accurate_reference_cps: f64,
    /// Fast bit-true model, one thread, samples per second (vectors in, code out).
    pub bit_true_sps: f64,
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
    /// Verilator on `rtl_model/`, one thread, cycles per second.
    pub verilator_cps: Option<f64>,
    /// Seconds to generate and build the harness (not part of `verilator_cps`).
    pub verilator_build_s: Option<f64>,
    pub verilator_version: Option<String>,
    /// Why Verilator was skipped, if it was.
    pub verilator_note: Option<String>,
    /// Ratios against Verilator's cycles per second.
    pub cycle_accurate_vs_verilator: Option<f64>,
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
    pub cycle_accurate_reference_cps: Option<f64>,
    pub bit_true_sps: Option<f64>,
    pub bit_true_reference_sps: Option<f64>,
    pub core_sps: Option<f64>,
    pub verilator_cps: Option<f64>,
    pub cycle_accurate_vs_verilator: Option<f64>,
}

/// Every timed run's rate, per figure.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunSamples {
    pub cycle_accurate_cps_cpu: Vec<f64>,
    pub cycle_accurate_reference_cps_cpu: Vec<f64>,
    pub bit_true_sps_cpu: Vec<f64>,
    pub bit_true_reference_sps_cpu: Vec<f64>,
    pub core_sps_cpu: Vec<f64>,
    pub verilator_cps_cpu: Vec<f64>,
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

/// The median of a non-empty list.
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    }
}

/// Samples in the replayed buffer: small enough to stay in a core's L2 cache.
const BUFFER: usize = 16_384;

/// The bench's samples: the `random` workload quantised to port codes.
fn samples(d: &Design, seed: u64, count: usize) -> Vec<Input> {
    Generator::new(Workload::Random, d.cfg.model, d.cfg.arg, d.cfg.n_max, seed)
        .take(count)
        .map(|s| d.quantize_input(&s))
        .collect()
}

/// Random codes for the data ports of bubble cycles (as `cycle::Driver` puts on them).
fn garbage(d: &Design, seed: u64, count: usize) -> Vec<Input> {
    let f = &d.fmt;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x6761_7262);
    (0..count)
        .map(|_| {
            let mut v = [[0i64; 3]; 3];
            for row in v.iter_mut() {
                for c in row.iter_mut() {
                    *c = f.vin.from_bits(rng.next_u64());
                }
            }
            Input {
                v,
                x: f.x.from_bits(rng.next_u64()),
                n: (rng.next_u64() & ((1 << d.w_n()) - 1)) as u32,
            }
        })
        .collect()
}

/// Fails unless the fast model's codes equal the reference model's on every sample.
fn check_fast(d: &Design, ins: &[Input], codes: &[u16]) -> Result<()> {
    for (i, c) in ins.iter().zip(codes) {
        let want = d.eval(i).out;
        if want != *c as i64 {
            return Err(Error::Config(format!(
                "bench: the fast model gives {c} where the reference gives {want} on {i:?}"
            )));
        }
    }
    Ok(())
}

/// Seconds the calling thread has run on a CPU (`/proc/thread-self/schedstat`), where the
/// system tells it: on a shared machine the wall clock also counts the time others held
/// the core.
pub fn thread_cpu_s() -> Option<f64> {
    let t = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(t.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

/// The 1-minute load average (`/proc/loadavg`).
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Times `work(reps)` (which does `reps * unit` items): calibrates `reps` to about `run_s`
/// seconds, then returns the rate of each of `runs` runs by the wall clock, and by the
/// calling thread's on-CPU time (empty where the system does not tell it).
fn time_runs(
    runs: usize,
    run_s: f64,
    unit: f64,
    mut work: impl FnMut(u64),
) -> (Vec<f64>, Vec<f64>) {
    let mut reps = 1u64;
    loop {
        let t = Instant::now();
        work(reps);
        let s = t.elapsed().as_secs_f64();
        if s >= run_s / 4.0 || reps >= 1 << 40 {
            reps = ((reps as f64) * run_s / s.max(1e-9)).ceil().max(1.0) as u64;
            break;
        }
        reps *= 4;
    }
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..runs {
        let c0 = thread_cpu_s();
        let t = Instant::now();
        work(reps);
        let secs = t.elapsed().as_secs_f64();
        wall.push(reps as f64 * unit / secs);
        if let (Some(a), Some(b)) = (c0, thread_cpu_s())
            && b > a
        {
            cpu.push(reps as f64 * unit / (b - a));
        }
    }
    (wall, cpu)
}

/// Bit-true samples/s of `fast` on `ins`, one thread, and on `threads` threads at once.
fn bit_true_rates(fast: &Fast, ins: &[Input], o: &Options) -> ((Vec<f64>, Vec<f64>), Vec<f64>) {
    let mut out = vec![0u16; ins.len()];
    let one = time_runs(o.runs, o.run_s, ins.len() as f64, |reps| {
        for _ in 0..reps {
            fast.eval_codes(std::hint::black_box(ins), &mut out);
            std::hint::black_box(&out);
        }
    });
    let threads = o.threads.max(1);
    let all = time_runs(o.runs, o.run_s, (ins.len() * threads) as f64, |reps| {
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    let mine = ins.to_vec();
                    let mut out = vec![0u16; mine.len()];
                    for _ in 0..reps {
                        fast.eval_codes(std::hint::black_box(&mine), &mut out);
                        std::hint::black_box(&out);
                    }
                });
            }
        });
    })
    .0;
    (one, all)
}

/// The default traffic of `cycle::Traffic::random`, for the fast driver.
fn drive_traffic(seed: u64) -> Traffic {
    Traffic::random(seed)
}

/// Runs the bench.
pub fn run(d: &Design, o: &Options) -> Result<Report> {
    let load_start = load_average();
    let mut rs = RunSamples::default();
    let ins = samples(d, o.seed, BUFFER);
    let fast = Fast::new(d);
    let mut codes = vec![0u16; ins.len()];
    fast.eval_codes(&ins, &mut codes);
    check_fast(d, &ins, &codes)?;

    // Bit-true: fast, then the reference.
    let ((one, one_cpu), all) = bit_true_rates(&fast, &ins, o);
    rs.bit_true_sps = one;
    rs.bit_true_sps_cpu = one_cpu;
    rs.bit_true_sps_all_cores = all;
    let small = &ins[..2048];
    (rs.bit_true_reference_sps, rs.bit_true_reference_sps_cpu) =
        time_runs(o.runs, o.run_s, small.len() as f64, |reps| {
            for _ in 0..reps {
                for i in small {
                    std::hint::black_box(d.eval(std::hint::black_box(i)).out);
                }
            }
        });

    // Core mode at the same widths.
    let core_cfg = Config {
        arg: ArgMode::Core,
        ..d.cfg.clone()
    };
    let core = Design::new(&core_cfg)?;
    let core_fast = Fast::new(&core);
    let core_ins = samples(&core, o.seed, BUFFER);
    let mut core_codes = vec![0u16; core_ins.len()];
    core_fast.eval_codes(&core_ins, &mut core_codes);
    check_fast(&core, &core_ins, &core_codes)?;
    let ((one, one_cpu), all) = bit_true_rates(&core_fast, &core_ins, o);
    rs.core_sps = one;
    rs.core_sps_cpu = one_cpu;
    rs.core_sps_all_cores = all;

    // Cycle-accurate: the fast pipeline, every output checked.
    let junk = garbage(d, o.seed, 1024);
    let traffic = drive_traffic(o.seed);
    let mut failed = None;
    (rs.cycle_accurate_cps, rs.cycle_accurate_cps_cpu) =
        time_runs(o.runs, o.run_s, 65_536.0, |reps| {
            let mut pipe = FastPipe::new(d);
            let st = pipe.drive(&ins, &codes, &junk, &traffic, reps * 65_536);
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
        if drv.mismatches != 0 {
            failed = Some(drv.mismatches);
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
    let mut rep = Report {
        config: describe(d),
        machine: machine(),
        threads: o.threads,
        date: today(),
        runs: o.runs,
        cycle_accurate_cps: median(&rs.cycle_accurate_cps),
        cycle_accurate_reference_cps: median(&rs.cycle_accurate_reference_cps),
        bit_true_sps: median(&rs.bit_true_sps),
        bit_true_sps_all_cores: median(&rs.bit_true_sps_all_cores),
        bit_true_reference_sps: median(&rs.bit_true_reference_sps),
        core_sps: median(&rs.core_sps),
        core_sps_all_cores: median(&rs.core_sps_all_cores),
        export_cps: median(&rs.export_cps),
        export_mb_per_s: median(&export_mb),
        export_bytes: bytes,
        verilator_cps: None,
        verilator_build_s: None,
        verilator_version: None,
        verilator_note: None,
        cycle_accurate_vs_verilator: None,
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
                let vc = median(&rs.verilator_cps);
                rep.verilator_cps = Some(vc);
                rep.verilator_build_s = Some(v.build_s);
                rep.verilator_version = Some(v.version);
                rep.cycle_accurate_vs_verilator = Some(rep.cycle_accurate_cps / vc);
                rep.cycle_accurate_reference_vs_verilator =
                    Some(rep.cycle_accurate_reference_cps / vc);
                rep.bit_true_vs_verilator = Some(rep.bit_true_sps / vc);
                rep.export_vs_verilator = Some(rep.export_cps / vc);
            }
            Err(Skip::Absent(msg)) => rep.verilator_note = Some(msg),
            Err(Skip::Failed(e)) => return Err(e),
        },
    }
    let med = |v: &[f64]| (!v.is_empty()).then(|| median(v));
    rep.on_cpu = OnCpu {
        cycle_accurate_cps: med(&rs.cycle_accurate_cps_cpu),
        cycle_accurate_reference_cps: med(&rs.cycle_accurate_reference_cps_cpu),
        bit_true_sps: med(&rs.bit_true_sps_cpu),
        bit_true_reference_sps: med(&rs.bit_true_reference_sps_cpu),
        core_sps: med(&rs.core_sps_cpu),
        verilator_cps: med(&rs.verilator_cps_cpu),
        cycle_accurate_vs_verilator: None,
    };
    if let (Some(a), Some(b)) = (rep.on_cpu.cycle_accurate_cps, rep.on_cpu.verilator_cps) {
        rep.on_cpu.cycle_accurate_vs_verilator = Some(a / b);
    }
    rep.load_average.1 = load_average();
    rep.samples = rs;
    Ok(rep)
}

/// Export cycles/s and bytes/s of each run, and the bytes of one run.
fn export_rates(d: &Design, o: &Options) -> Result<(Vec<(f64, f64)>, u64)> {
    let tmp = tempfile::tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
    let mut rates = Vec::new();
    let mut bytes = 0;
    for run in 0..o.runs {
        let dir = tmp.path().join(format!("run{run}"));
        let opts = export::Options {
            samples: SampleSource::Generated {
                workload: Workload::Random,
                count: o.export_samples,
                seed: o.seed,
            },
            seed: o.seed,
            mid_reset: export::MidReset::Auto,
            source: "random".into(),
            vcd: None,
            force: false,
        };
        let t = Instant::now();
        let s = export::export(d, &opts, &dir)
            .map_err(|e| Error::Config(format!("bench: export failed: {e}")))?;
        let secs = t.elapsed().as_secs_f64();
        bytes = s.files.values().map(|f| f.bytes).sum::<u64>()
            + std::fs::metadata(dir.join(export::MANIFEST)).map_or(0, |m| m.len());
        rates.push((s.counts.cycles as f64 / secs, bytes as f64 / secs));
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok((rates, bytes))
}

// ---------------------------------------------------------------------------------------
// Verilator.

/// Why the Verilator figure is missing.
enum Skip {
    /// Verilator or the RTL is not there: the bench goes on without the figure.
    Absent(String),
    /// The harness did not build or disagreed with the model: the bench fails.
    Failed(Error),
}

struct VerilatorRuns {
    cps: Vec<f64>,
    cps_cpu: Vec<f64>,
    build_s: f64,
    version: String,
}

fn fail(msg: String) -> Skip {
    Skip::Failed(Error::Config(format!("bench: verilator: {msg}")))
}

/// The generated C++ harness: reads the samples, their expected codes and the garbage pool
/// from a binary file once, then drives `brdf_unit` for `cycles` cycles with the traffic of
/// [`FastPipe::drive`] (a xoshiro256++ stream, `ce` and the source's offer from one 64-bit
/// draw), comparing every output taken with the expected FIFO. Two `eval`s per cycle (inputs
/// settle with `clk` low, then the rising edge). Only the loop is timed.
pub fn harness_cpp(d: &Design) -> String {
    let vectors = crate::models::cycle::input_vectors(d);
    let mut set = String::new();
    for (i, v) in vectors.iter().enumerate() {
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            let _ = writeln!(set, "        top->in_{v}_{axis} = s.v[{}];", i * 3 + c);
        }
    }
    let core = d.cfg.arg == ArgMode::Core;
    if core {
        set.push_str("        top->in_x = s.x;\n");
    }
    format!(
        r#"// Generated by chebrdf bench (src/rtl/bench.rs): the Verilator speed harness of brdf_unit.
// {describe}
#include "Vbrdf_unit.h"
#include "verilated.h"
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

struct Sample {{ uint32_t n; uint32_t v[9]; uint32_t x; uint32_t expect; }};

static uint64_t s[4];
static inline uint64_t rotl(uint64_t x, int k) {{ return (x << k) | (x >> (64 - k)); }}
static inline uint64_t next() {{
    const uint64_t r = rotl(s[0] + s[3], 23) + s[0];
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0]; s[3] ^= s[1]; s[1] ^= s[2]; s[0] ^= s[3]; s[2] ^= t; s[3] = rotl(s[3], 45);
    return r;
}}

// Seconds this process has run on a CPU (/proc/self/schedstat), -1 where unknown.
static double cpu_seconds() {{
    FILE* f = fopen("/proc/self/schedstat", "r");
    if (!f) return -1.0;
    unsigned long long ns = 0;
    const int got = fscanf(f, "%llu", &ns);
    fclose(f);
    return got == 1 ? ns * 1e-9 : -1.0;
}}

static std::vector<Sample> load(FILE* f) {{
    uint64_t count = 0;
    if (fread(&count, 8, 1, f) != 1) {{ fprintf(stderr, "short file\n"); exit(2); }}
    std::vector<Sample> v(count);
    if (count && fread(v.data(), sizeof(Sample), count, f) != count) {{ fprintf(stderr, "short file\n"); exit(2); }}
    return v;
}}

int main(int argc, char** argv) {{
    if (argc < 6) {{ fprintf(stderr, "usage: %s STIM.bin CYCLES P_CE P_VALID SEED\n", argv[0]); return 2; }}
    FILE* f = fopen(argv[1], "rb");
    if (!f) {{ perror(argv[1]); return 2; }}
    std::vector<Sample> samples = load(f);
    std::vector<Sample> junk = load(f);
    fclose(f);
    const uint64_t cycles = strtoull(argv[2], nullptr, 10);
    const uint64_t ce_thr = (uint64_t)(atof(argv[3]) * 4294967296.0);
    const uint64_t valid_thr = (uint64_t)(atof(argv[4]) * 4294967296.0);
    uint64_t z = strtoull(argv[5], nullptr, 10);
    for (int i = 0; i < 4; i++) {{  // splitmix64 seeding
        z += 0x9e3779b97f4a7c15ULL;
        uint64_t x = z;
        x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
        x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
        s[i] = x ^ (x >> 31);
    }}
    VerilatedContext* ctx = new VerilatedContext;
    ctx->commandArgs(argc, argv);
    Vbrdf_unit* top = new Vbrdf_unit{{ctx}};
    top->clk = 0;
    top->rst = 1;
    top->ce = 1;
    top->in_valid = 0;
    top->eval();

    uint32_t fifo[16];
    unsigned head = 0, len = 0;
    bool pending = false;
    size_t idx = 0, next_idx = 0;
    uint64_t compared = 0, mismatches = 0, accepted = 0;
    const double c0 = cpu_seconds();
    auto t0 = std::chrono::steady_clock::now();
    for (uint64_t c = 0; c < cycles; c++) {{
        const uint64_t r = next();
        if (!pending && (r >> 32) < valid_thr) {{
            pending = true;
            idx = next_idx;
            if (++next_idx == samples.size()) next_idx = 0;
        }}
        const bool reset = c < {reset_cycles};
        const bool ce = (r & 0xffffffffULL) < ce_thr;
        const Sample& s = pending ? samples[idx] : junk[c % junk.size()];
        top->clk = 0;
        top->rst = reset;
        top->ce = ce;
        top->in_valid = pending;
        top->in_exp = s.n;
{set}        top->eval();
        const bool in_ready = top->in_ready;
        const bool out_valid = top->out_valid;
        const uint32_t out = top->out;
        if (out_valid && ce) {{
            compared++;
            if (len == 0 || fifo[head] != out) mismatches++;
            if (len) {{ head = (head + 1) % 16; len--; }}
        }}
        if (reset) len = 0;
        if (!reset && ce && pending && in_ready) {{
            fifo[(head + len) % 16] = s.expect;
            len++;
            accepted++;
            pending = false;
        }}
        top->clk = 1;
        top->eval();
    }}
    auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpu_seconds();
    const double secs = std::chrono::duration<double>(t1 - t0).count();
    printf("BENCH cycles=%llu seconds=%.9f cpu_seconds=%.9f compared=%llu mismatches=%llu accepted=%llu\n",
           (unsigned long long)cycles, secs, c0 < 0 || c1 < 0 ? -1.0 : c1 - c0, (unsigned long long)compared,
           (unsigned long long)mismatches, (unsigned long long)accepted);
    top->final();
    delete top;
    delete ctx;
    return mismatches ? 1 : 0;
}}
"#,
        describe = describe(d),
        reset_cycles = Traffic::random(0).reset_cycles,
        set = set,
    )
}

/// The binary stimulus file the harness reads: a count and `Sample` records (`n`, nine
/// vector components and `x` as port bit patterns, the expected code), samples then garbage.
pub fn harness_stimulus(d: &Design, ins: &[Input], codes: &[u16], junk: &[Input]) -> Vec<u8> {
    let mut b = Vec::new();
    let mut put = |list: &[Input], exp: Option<&[u16]>| {
        b.extend_from_slice(&(list.len() as u64).to_le_bytes());
        for (k, i) in list.iter().enumerate() {
            let mut w = [0u32; 12];
            w[0] = i.n & ((1u32 << d.w_n()) - 1);
            for r in 0..3 {
                for c in 0..3 {
                    w[1 + r * 3 + c] = d.fmt.vin.to_bits(i.v[r][c]) as u32;
                }
            }
            w[10] = d.fmt.x.to_bits(i.x) as u32;
            w[11] = exp.map_or(0, |e| e[k] as u32);
            for x in w {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
    };
    put(ins, Some(codes));
    put(junk, None);
    b
}

/// `-G` overrides of `brdf_unit`'s parameters from the configuration's `params.vh`: every
/// `localparam` of `params.vh` that the unit declares as a `parameter`.
pub fn parameter_overrides(d: &Design, unit_src: &str) -> Vec<String> {
    let params = export::params_vh(d, &export::Counts::default());
    let declared: Vec<&str> = unit_src
        .split("parameter")
        .skip(1)
        .filter_map(|rest| {
            let rest = rest.trim_start().strip_prefix("integer").unwrap_or(rest);
            rest.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .find(|w| !w.is_empty())
        })
        .collect();
    let mut out = Vec::new();
    for line in params.lines() {
        let Some(rest) = line.trim().strip_prefix("localparam integer ") else {
            continue;
        };
        let Some((name, value)) = rest.split_once('=') else {
            continue;
        };
        let name = name.trim();
        let value = value.split(';').next().unwrap_or("").trim();
        if declared.contains(&name) {
            out.push(format!("-G{name}={value}"));
        }
    }
    out
}

fn verilator(
    d: &Design,
    rtl: &Path,
    ins: &[Input],
    codes: &[u16],
    junk: &[Input],
    traffic: &Traffic,
    o: &Options,
) -> std::result::Result<VerilatorRuns, Skip> {
    let version = match Command::new("verilator").arg("--version").output() {
        Ok(out) if out.status.success() => String::from_utf8_lossy(&out.stdout).trim().to_string(),
        _ => {
            return Err(Skip::Absent(
                "skipped: `verilator` not found (Debian package `verilator`: apt-get install verilator)".into(),
            ));
        }
    };
    let unit = rtl.join("brdf_unit.v");
    let unit_src = std::fs::read_to_string(&unit).map_err(|_| {
        Skip::Absent(format!(
            "skipped: no RTL at {} (the reference RTL, issue 3)",
            unit.display()
        ))
    })?;
    let mut sources: Vec<PathBuf> = std::fs::read_dir(rtl)
        .map_err(|e| fail(format!("{}: {e}", rtl.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "v")
                && !p
                    .file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("tb_"))
        })
        .collect();
    sources.sort();

    let t0 = Instant::now();
    let tmp = tempfile::tempdir().map_err(|e| fail(e.to_string()))?;
    let dir = tmp.path();
    let w = |name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(name), bytes).map_err(|e| fail(format!("{name}: {e}")))
    };
    w("bench_main.cpp", harness_cpp(d).as_bytes())?;
    w("rom.hex", &export::rom_hex(d))?;
    w("stim.bin", &harness_stimulus(d, ins, codes, junk))?;
    let mut cmd = Command::new("verilator");
    cmd.args(["--cc", "--exe", "--build", "-O3", "-j", "2", "-Wno-fatal"])
        .args([
            "-CFLAGS",
            "-O3",
            "--top-module",
            "brdf_unit",
            "--Mdir",
            "obj",
        ])
        .args(["-o", "Vbench"])
        .args(parameter_overrides(d, &unit_src))
        .arg(format!("-GROM_FILE=\"{}\"", dir.join("rom.hex").display()))
        .args(&sources)
        .arg("bench_main.cpp")
        .current_dir(dir);
    let out = cmd.output().map_err(|e| fail(e.to_string()))?;
    if !out.status.success() {
        let log = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = log.lines().rev().take(20).collect();
        return Err(fail(format!(
            "build failed ({}): {}",
            out.status,
            tail.into_iter().rev().collect::<Vec<_>>().join("\n")
        )));
    }
    let build_s = t0.elapsed().as_secs_f64();
    let exe = dir.join("obj").join("Vbench");
    let run = |cycles: u64| -> std::result::Result<(f64, f64, f64), Skip> {
        let out = Command::new(&exe)
            .arg(dir.join("stim.bin"))
            .arg(cycles.to_string())
            .arg(traffic.p_ce.to_string())
            .arg(traffic.p_valid.to_string())
            .arg(traffic.seed.to_string())
            .output()
            .map_err(|e| fail(e.to_string()))?;
        let text = String::from_utf8_lossy(&out.stdout);
        let line = text
            .lines()
            .find(|l| l.starts_with("BENCH "))
            .ok_or_else(|| fail(format!("no BENCH line ({}): {text}", out.status)))?;
        let field = |k: &str| -> f64 {
            line.split_whitespace()
                .find_map(|kv| kv.strip_prefix(k)?.strip_prefix('=')?.parse().ok())
                .unwrap_or(f64::NAN)
        };
        let (secs, mism, compared) = (field("seconds"), field("mismatches"), field("compared"));
        if mism != 0.0 || compared.is_nan() || compared == 0.0 {
            return Err(fail(format!(
                "the RTL disagreed with the model: {line} (run `chebrdf cosim` to find where)"
            )));
        }
        let cpu = field("cpu_seconds");
        Ok((cycles as f64 / secs, secs, cycles as f64 / cpu))
    };
    // Calibrate to about run_s per run.
    let (_, s, _) = run(200_000)?;
    let cycles = ((200_000.0 * o.run_s / s.max(1e-6)) as u64).max(100_000);
    let (mut cps, mut cps_cpu) = (Vec::new(), Vec::new());
    for _ in 0..o.runs {
        let (wall, _, cpu) = run(cycles)?;
        cps.push(wall);
        if cpu.is_finite() && cpu > 0.0 {
            cps_cpu.push(cpu);
        }
    }
    Ok(VerilatorRuns {
        cps,
        cps_cpu,
        build_s,
        version,
    })
}

// ---------------------------------------------------------------------------------------
// The record.

/// The CPU model and the core count.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores")
}

/// Today's date (UTC), `YYYY-MM-DD`.
pub fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    // Days to civil date (H. Hinnant's algorithm).
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + (month <= 2) as i64;
    format!("{year:04}-{month:02}-{day:02}")
}

/// Millions, with three significant digits.
fn m(v: f64) -> String {
    format!("{:.3}", v / 1e6)
}

/// The readable table (also the Markdown of docs/results.md).
pub fn table(r: &Report) -> String {
    let ratio = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.2}x"));
    let opt =
        |x: Option<f64>, unit: &str| x.map_or("-".to_string(), |v| format!("{} {unit}", m(v)));
    let mut s = String::new();
    let _ = writeln!(s, "{}", r.config);
    let load = |x: Option<f64>| x.map_or("?".to_string(), |v| format!("{v:.1}"));
    let _ = writeln!(
        s,
        "machine: {}; date {}; medians of {} runs; load average {} at the start, {} at the end",
        r.machine,
        r.date,
        r.runs,
        load(r.load_average.0),
        load(r.load_average.1)
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| figure | median (wall clock) | vs Verilator | median (on-CPU time) | vs Verilator (on-CPU) |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|");
    let vc = r.verilator_cps;
    let vs = |x: f64| vc.map(|v| x / v);
    let c = &r.on_cpu;
    let vs_cpu = |x: Option<f64>| match (x, c.verilator_cps) {
        (Some(a), Some(b)) => Some(a / b),
        _ => None,
    };
    let cyc = "M cycles/s";
    let smp = "M samples/s";
    // name, wall-clock rate, its ratio, on-CPU rate, its ratio
    type Row<'a> = (&'a str, String, Option<f64>, String, Option<f64>);
    let rows: Vec<Row> = vec![
        (
            "cycle-accurate, fast (FastPipe), 1 thread",
            opt(Some(r.cycle_accurate_cps), cyc),
            r.cycle_accurate_vs_verilator,
            opt(c.cycle_accurate_cps, cyc),
            c.cycle_accurate_vs_verilator,
        ),
        (
            "cycle-accurate, reference (cycle::Driver), 1 thread",
            opt(Some(r.cycle_accurate_reference_cps), cyc),
            r.cycle_accurate_reference_vs_verilator,
            opt(c.cycle_accurate_reference_cps, cyc),
            vs_cpu(c.cycle_accurate_reference_cps),
        ),
        (
            "Verilator (rtl_model/, -O3), 1 thread",
            opt(vc, cyc),
            vc.map(|_| 1.0),
            opt(c.verilator_cps, cyc),
            c.verilator_cps.map(|_| 1.0),
        ),
        (
            "bit-true, fast, full path, 1 thread",
            opt(Some(r.bit_true_sps), smp),
            r.bit_true_vs_verilator,
            opt(c.bit_true_sps, smp),
            vs_cpu(c.bit_true_sps),
        ),
        (
            "bit-true, fast, full path, all cores",
            opt(Some(r.bit_true_sps_all_cores), smp),
            vs(r.bit_true_sps_all_cores),
            "-".into(),
            None,
        ),
        (
            "bit-true, reference (Design::eval), 1 thread",
            opt(Some(r.bit_true_reference_sps), smp),
            vs(r.bit_true_reference_sps),
            opt(c.bit_true_reference_sps, smp),
            vs_cpu(c.bit_true_reference_sps),
        ),
        (
            "bit-true, fast, core mode, 1 thread",
            opt(Some(r.core_sps), smp),
            vs(r.core_sps),
            opt(c.core_sps, smp),
            vs_cpu(c.core_sps),
        ),
        (
            "bit-true, fast, core mode, all cores",
            opt(Some(r.core_sps_all_cores), smp),
            vs(r.core_sps_all_cores),
            "-".into(),
            None,
        ),
        (
            "export (vectors to a temp dir), 1 thread",
            opt(Some(r.export_cps), cyc),
            r.export_vs_verilator,
            "-".into(),
            None,
        ),
        (
            "export throughput",
            format!("{:.1} MB/s", r.export_mb_per_s),
            None,
            "-".into(),
            None,
        ),
    ];
    for (name, v, x, vcpu, xcpu) in rows {
        let _ = writeln!(
            s,
            "| {name} | {v} | {} | {vcpu} | {} |",
            ratio(x),
            ratio(xcpu)
        );
    }
    if let Some(b) = r.verilator_build_s {
        let _ = writeln!(
            s,
            "\nVerilator build (generate + verilate + compile, not timed above): {b:.1} s; {}",
            r.verilator_version.as_deref().unwrap_or("")
        );
    }
    if let Some(n) = &r.verilator_note {
        let _ = writeln!(s, "\nVerilator: {n}");
    }
    s
}
