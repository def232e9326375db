//! The bench's timed runs: the samples it replays from memory (and the garbage of bubble
//! cycles), the check of the fast model before any timing, the calibrated timed runs by the
//! wall clock and by on-CPU time, and their median.

use super::Options;
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::{Generator, Workload};
use crate::models::cycle::{Traffic, bubble_input};
use crate::models::fast::Fast;
use crate::models::traffic::Order;
use crate::rtl::export;
use crate::{Error, Result};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;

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
pub(super) const BUFFER: usize = 16_384;

/// The bench's samples: the `random` workload quantised to port codes.
pub(super) fn samples(d: &Design, seed: u64, count: usize) -> Vec<Input> {
    Generator::new(Workload::Random, d.cfg.model, d.cfg.arg, d.cfg.n_max, seed)
        .with_set(d.cfg.n_set.clone())
        .take(count)
        .map(|s| d.quantize_input(&s))
        .collect()
}

/// Random codes for the data ports of bubble cycles (as `cycle::Driver` puts on them,
/// `cycle::bubble_input`), from a stream of their own.
pub(super) fn garbage(d: &Design, seed: u64, count: usize) -> Vec<Input> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x6761_7262);
    (0..count).map(|_| bubble_input(d, &mut rng)).collect()
}

/// Fails unless the fast model's codes equal the reference model's on every sample.
pub(super) fn check_fast(d: &Design, ins: &[Input], codes: &[u16]) -> Result<()> {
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
pub(super) fn time_runs(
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
pub(super) fn bit_true_rates(
    fast: &Fast,
    ins: &[Input],
    o: &Options,
) -> ((Vec<f64>, Vec<f64>), Vec<f64>) {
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

/// The explog unit's "core" figure: the unit from `d` on (its log2, mul_n and exp2 blocks,
/// no front end), over the top 64 Ki `d` codes (the highlight) at n = 1, 8, 64, 512.
pub(super) fn explog_core_rates(
    fast: &Fast,
    d: &crate::device::design::Design,
    o: &Options,
) -> ((Vec<f64>, Vec<f64>), Vec<f64>) {
    const SPAN: usize = 1 << 16;
    const NS: [u32; 4] = [1, 8, 64, 512];
    let d0 = (1i64 << d.fmt.d.frac_bits) - SPAN as i64 + 1;
    let pass = |out: &mut [u16]| {
        for n in NS {
            fast.explog_codes(n, std::hint::black_box(d0), out);
            std::hint::black_box(&*out);
        }
    };
    let per_rep = (SPAN * NS.len()) as f64;
    let mut out = vec![0u16; SPAN];
    let one = time_runs(o.runs, o.run_s, per_rep, |reps| {
        for _ in 0..reps {
            pass(&mut out);
        }
    });
    let threads = o.threads.max(1);
    let all = time_runs(o.runs, o.run_s, per_rep * threads as f64, |reps| {
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    let mut out = vec![0u16; SPAN];
                    for _ in 0..reps {
                        pass(&mut out);
                    }
                });
            }
        });
    })
    .0;
    (one, all)
}

/// The default pattern of `cycle::Traffic::random`, for the fast drivers: in the packed
/// order, which the Verilator harness's C++ draws too.
pub(super) fn drive_traffic(seed: u64) -> Traffic {
    Traffic::random(seed).in_order(Order::Packed)
}

/// Export cycles/s and bytes/s of each run, and the bytes of one run.
pub(super) fn export_rates(d: &Design, o: &Options) -> Result<(Vec<(f64, f64)>, u64)> {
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
            directed: false,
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
