//! `verify --exhaustive`: the entry point (thread pool, dispatch on the unit and the
//! argument mode) and the core-mode run. The checks are listed in the note at the end of
//! `verify/mod.rs`; the scan the modes share is in `scan.rs`.

use super::report::{Exhaustive, finish, new_report};
use super::scan::{NScan, Options, bar, fold_scans, out_of_range_zero, scan_n};
use super::vectors::exhaustive_vectors;
use crate::device::design::Design;
use crate::device::units::{Argument, Back, Paper};
use rayon::prelude::*;

/// Runs the exhaustive checks of the design's mode.
pub fn exhaustive(d: &Design, o: &Options) -> crate::Result<Exhaustive> {
    // Ctrl-C during the scans makes their results partial: `in_pool` says so. (The scans
    // do not poll; the handler ends a long one after its grace, with nothing to clean up:
    // verify writes no file.)
    let run = crate::runs::pool::in_pool(o.threads, || match &d.back {
        Back::Explog(x) => super::explog::exhaustive_explog(d, x, o),
        Back::Paper(p) if p.arg == Argument::Core => exhaustive_core(d, p, o),
        Back::Paper(p) => exhaustive_vectors(d, p, o),
    })?;
    let mut r = run.value;
    r.threads = run.threads;
    r.elapsed_s = run.elapsed_s;
    Ok(r)
}

fn exhaustive_core(d: &Design, p: &Paper, o: &Options) -> crate::Result<Exhaustive> {
    let fast = o.fast(d)?;
    let x_hi = p.fmt.x.max_raw();
    let n_max = d.codes().len() as u32;
    let mut r = new_report(d);
    r.space.push(format!(
        "core: every argument code 0..={x_hi} ({}) for every n in {}: {} points; fast = float golden{}, non-increasing in x, error against cos^n(x)",
        p.fmt.x,
        d.exponents_text(),
        (x_hi + 1) * n_max as i64,
        if o.reference { " = reference (Design::eval)" } else { "" }
    ));
    r.space
        .push("n = 0 and n in n_max+1..=n_max+2 (within the port) on every code: output 0".into());
    let lsb = p.fmt.x.lsb();
    let cos: Vec<f64> = (0..=x_hi).map(|x| (x as f64 * lsb).cos()).collect();
    let pb = bar(o.progress, n_max as u64, "exponents");
    let scans: Vec<NScan> = d
        .codes()
        .into_par_iter()
        .map(|n| {
            let mut s = scan_n(d, &fast, Some(d), n, x_hi, Some(&cos), o.reference);
            s.codes = Vec::new();
            pb.inc(1);
            s
        })
        .collect();
    pb.finish_and_clear();
    fold_scans(&mut r, d, &scans);
    r.n_out_of_range_zero = out_of_range_zero(&fast, d, x_hi);
    finish(&mut r);
    Ok(r)
}
