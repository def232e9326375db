//! The bench's record: the machine and the date it ran on, and the readable table of a
//! [`Report`] (also the Markdown of docs/results.md).

use super::Report;
use crate::device::config::Unit;
use crate::device::describe::unit_of_short;
use std::fmt::Write as _;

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
    let _ = writeln!(
        s,
        "kernel: {} (the full path, core and port-level figures)",
        r.kernel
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
    // A measured figure's row: its rate by the wall clock and by on-CPU time ("-" where it
    // is not measured: a kernel the CPU lacks, on-CPU time over all cores), each with its
    // ratio to Verilator's rate by the same clock (the report's stored ratios are these
    // quotients too).
    let rated = |(name, wall, cpu, unit): (&'static str, Option<f64>, Option<f64>, &str)| -> Row {
        (
            name,
            opt(wall, unit),
            wall.and_then(vs),
            opt(cpu, unit),
            vs_cpu(cpu),
        )
    };
    // name, wall-clock rate, on-CPU rate, unit
    let models = [
        (
            "cycle-accurate, fast, port level (TimingPipe), 1 thread",
            Some(r.cycle_accurate_cps),
            c.cycle_accurate_cps,
            cyc,
        ),
        (
            "cycle-accurate, fast, stage by stage (FastPipe), 1 thread",
            Some(r.cycle_accurate_stage_cps),
            c.cycle_accurate_stage_cps,
            cyc,
        ),
        (
            "cycle-accurate, reference (cycle::Driver), 1 thread",
            Some(r.cycle_accurate_reference_cps),
            c.cycle_accurate_reference_cps,
            cyc,
        ),
    ];
    let mut rows: Vec<Row> = models.into_iter().map(rated).collect();
    rows.extend([
        (
            "Verilator (rtl_model/, -O3), 1 thread",
            opt(vc, cyc),
            vc.map(|_| 1.0),
            opt(c.verilator_cps, cyc),
            c.verilator_cps.map(|_| 1.0),
        ),
        (
            "Verilator, streaming harness (ports from memory, outputs compared), 1 thread",
            opt(r.verilator_stream_cps, cyc),
            None,
            opt(c.verilator_stream_cps, cyc),
            None,
        ),
        (
            "TimingPipe against the streaming harness",
            "-".into(),
            r.cycle_accurate_vs_verilator_stream,
            "-".into(),
            c.cycle_accurate_vs_verilator_stream,
        ),
    ]);
    // The full path, then on each kernel forced (in the kernels' order), the reference,
    // the core, the export.
    let paths = [
        (
            "bit-true, fast, full path, 1 thread",
            Some(r.bit_true_sps),
            c.bit_true_sps,
            smp,
        ),
        (
            "bit-true, fast, full path, kernel scalar, 1 thread",
            r.bit_true_sps_scalar,
            c.bit_true_sps_scalar,
            smp,
        ),
        (
            "bit-true, fast, full path, kernel avx2, 1 thread",
            r.bit_true_sps_avx2,
            c.bit_true_sps_avx2,
            smp,
        ),
        (
            "bit-true, fast, full path, kernel avx512, 1 thread",
            r.bit_true_sps_avx512,
            c.bit_true_sps_avx512,
            smp,
        ),
        (
            "bit-true, fast, full path, all cores",
            Some(r.bit_true_sps_all_cores),
            None,
            smp,
        ),
        (
            "bit-true, reference (Design::eval), 1 thread",
            Some(r.bit_true_reference_sps),
            c.bit_true_reference_sps,
            smp,
        ),
        (core_label(r, "1 thread"), Some(r.core_sps), c.core_sps, smp),
        (
            core_label(r, "all cores"),
            Some(r.core_sps_all_cores),
            None,
            smp,
        ),
        (
            "export (vectors to a temp dir), 1 thread",
            Some(r.export_cps),
            None,
            cyc,
        ),
    ];
    rows.extend(paths.into_iter().map(rated));
    rows.push((
        "export throughput",
        format!("{:.1} MB/s", r.export_mb_per_s),
        None,
        "-".into(),
        None,
    ));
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

/// The core figure's row: the paper unit's core mode (x, n in), or the explog unit from `d`
/// on (it has no core mode).
fn core_label(r: &super::Report, threads: &str) -> &'static str {
    match (unit_of_short(&r.config), threads == "1 thread") {
        (Unit::Paper, true) => "bit-true, fast, core mode, 1 thread",
        (Unit::Paper, false) => "bit-true, fast, core mode, all cores",
        (Unit::Explog, true) => "bit-true, fast, explog from d on, 1 thread",
        (Unit::Explog, false) => "bit-true, fast, explog from d on, all cores",
    }
}
