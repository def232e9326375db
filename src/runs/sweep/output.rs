//! A sweep's output, as bytes written by the caller (`output::write_atomic`): the CSV (one
//! row per point), the JSON, the readable table and the answer to `--target-lsb` in words.

use super::spec::Against;
use super::{SweepResult, Target};
use std::fmt::Write as _;

const CSV_COLUMNS: &[&str] = &[
    "index",
    "max_abs_err_lsb",
    "mean_abs_err_lsb",
    "max_err_vs_algorithm_lsb",
    "mean_err_vs_algorithm_lsb",
    "max_approx_err_lsb",
    "max_abs_err_epicentre_lsb",
    "max_rel_err_epicentre",
    "saturations",
    "wraps",
    "samples_with_overflow",
    "n_out_of_range",
    "samples",
    "ge",
    "lut4",
    "carry",
    "dff",
    "bram",
    "fmax_mhz",
    "latency_cycles",
    "initiation_interval",
    "fits",
    "pareto",
];

/// One CSV row per point: the swept parameters, then the figures.
pub fn to_csv(r: &SweepResult) -> Vec<u8> {
    let names: Vec<&str> = r.spec.params.iter().map(|p| p.name.as_str()).collect();
    let mut s = names.join(",");
    // The certified column only in a certified sweep (the file is unchanged otherwise).
    let cert_col = r.spec.certified.then_some("certified_max_err_lsb");
    for c in CSV_COLUMNS.iter().copied().chain(cert_col) {
        if !s.is_empty() {
            s.push(',');
        }
        s.push_str(c);
    }
    s.push('\n');
    for p in &r.points {
        let e = &p.errors;
        let mut row: Vec<String> = names.iter().map(|n| p.values[*n].clone()).collect();
        row.extend([
            p.index.to_string(),
            format!("{:.4}", e.max_abs_err_lsb),
            format!("{:.5}", e.mean_abs_err_lsb),
            format!("{:.4}", e.max_err_vs_algorithm_lsb),
            format!("{:.5}", e.mean_err_vs_algorithm_lsb),
            format!("{:.4}", e.max_approx_err_lsb),
            format!("{:.4}", e.max_abs_err_epicentre_lsb),
            format!("{:.6}", e.max_rel_err_epicentre),
            e.saturations.to_string(),
            e.wraps.to_string(),
            e.samples_with_overflow.to_string(),
            e.n_out_of_range.to_string(),
            e.samples.to_string(),
            format!("{:.0}", p.ge),
            p.lut4.to_string(),
            p.carry.to_string(),
            p.dff.to_string(),
            p.bram.to_string(),
            format!("{:.2}", p.fmax_mhz),
            p.latency_cycles.to_string(),
            p.initiation_interval.to_string(),
            p.fits.to_string(),
            p.pareto.to_string(),
        ]);
        if r.spec.certified {
            row.push(
                p.certified_max_err_lsb
                    .map_or(String::new(), |c| format!("{c:.4}")),
            );
        }
        s += &row.join(",");
        s.push('\n');
    }
    s.into_bytes()
}

pub fn to_json(r: &SweepResult) -> Vec<u8> {
    let mut v = serde_json::to_vec_pretty(r).expect("a sweep result serialises");
    v.push(b'\n');
    v
}

/// The readable table, the target's answer and the skipped points.
pub fn table(r: &SweepResult) -> String {
    let names: Vec<&str> = r.spec.params.iter().map(|p| p.name.as_str()).collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sweep: {} points{} ({} evaluated, {} invalid skipped); errors in output LSB; * = Pareto-optimal (GE vs max error against {}); cells, BRAM, fit (on the {}) and Fmax estimated",
        r.total_points,
        match r.spec.shard {
            Some((k, n)) => format!(", shard {k}/{n}"),
            None => String::new(),
        },
        r.points.len(),
        r.invalid(),
        r.against,
        r.spec.part
    );
    let mut head = String::from("  ");
    for n in &names {
        let _ = write!(head, "{:>9} ", n);
    }
    let _ = write!(
        head,
        "{:>9} {:>8} {:>9} {:>8} {:>8} {:>7} {:>7} {:>8} {:>6} {:>4} {:>3} {:>7} {:>3} {:>2}",
        "max_ideal",
        "mean",
        "max_algo",
        "max_epi",
        "rel_epi",
        "sat",
        "wrap",
        "GE",
        "cells",
        "BRAM",
        "fit",
        "Fmax",
        "lat",
        "II"
    );
    if r.spec.certified {
        let _ = write!(head, " {:>9}", "certified");
    }
    s += &head;
    s.push('\n');
    for p in &r.points {
        let e = &p.errors;
        let mut line = String::from(if p.pareto { "* " } else { "  " });
        for n in &names {
            let _ = write!(line, "{:>9} ", p.values[*n]);
        }
        let _ = write!(
            line,
            "{:>9.3} {:>8.4} {:>9.3} {:>8.3} {:>8.5} {:>7} {:>7} {:>8.0} {:>6} {:>4} {:>3} {:>7.1} {:>3} {:>2}",
            e.max_abs_err_lsb,
            e.mean_abs_err_lsb,
            e.max_err_vs_algorithm_lsb,
            e.max_abs_err_epicentre_lsb,
            e.max_rel_err_epicentre,
            e.saturations,
            e.wraps,
            p.ge,
            p.lut4 + p.carry + p.dff,
            p.bram,
            if p.fits { "yes" } else { "no" },
            p.fmax_mhz,
            p.latency_cycles,
            p.initiation_interval
        );
        if let Some(c) = p.certified_max_err_lsb {
            let _ = write!(line, " {c:>9.3}");
        }
        s += &line;
        s.push('\n');
    }
    if !r.skipped.is_empty() {
        let _ = writeln!(s, "skipped {} invalid points:", r.invalid());
        for k in r.skipped.iter().take(10) {
            let vals: Vec<String> = k.values.iter().map(|(a, b)| format!("{a}={b}")).collect();
            let _ = writeln!(s, "  {}: {}", vals.join(" "), k.reason);
        }
        if r.invalid() > 10 {
            let _ = writeln!(s, "  ... and {} more", r.invalid() - 10);
        }
    }
    if let Some(t) = &r.target {
        s += &target_text(r, t);
    }
    let _ = writeln!(s, "time: {:.2} s", r.elapsed_s);
    s
}

/// The answer to `--target-lsb`, in words.
pub fn target_text(r: &SweepResult, t: &Target) -> String {
    match t.found {
        Some(i) => {
            let p = &r.points[i];
            let vals: Vec<String> = p.values.iter().map(|(a, b)| format!("{a}={b}")).collect();
            format!(
                "target: max error against {}{} <= {} LSB: cheapest point {} (index {}): {:.0} GE, {} cells, {} BRAM, Fmax {:.1} MHz; max error {:.3} LSB against {}, {:.3} against ideal on the samples ({:.3} in the epicentre)\n",
                t.against,
                if p.certified_max_err_lsb.is_some() {
                    " (certified, over every input)"
                } else {
                    ""
                },
                t.lsb,
                vals.join(" "),
                p.index,
                p.ge,
                p.lut4 + p.carry + p.dff,
                p.bram,
                p.fmax_mhz,
                p.max_err(t.against),
                t.against,
                p.errors.max_abs_err_lsb,
                p.errors.max_abs_err_epicentre_lsb
            )
        }
        None => format!(
            "target: NO point of the sweep keeps the max error against {} within {} LSB (the best reaches {} LSB){}\n",
            t.against,
            t.lsb,
            t.best_err_lsb
                .map_or("-".to_string(), |e| format!("{e:.3}")),
            if t.against == Against::Ideal {
                "; against ideal the approximation itself (the parabola cut at its zero crossing) bounds the error: see max_approx_err_lsb, or ask --against algorithm"
            } else {
                ""
            }
        ),
    }
}
