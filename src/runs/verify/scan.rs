//! What the three runs of `verify --exhaustive` (core, vector modes, explog) share: their
//! options, the progress bar, the ideal in output LSBs, and the per-exponent scan of every
//! argument code through the Horner stages with its folding into the report.

use super::report::{Exhaustive, Mismatch, PerN};
use super::{Violation, horner_out};
use crate::device::config::ArgMode;
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::hw::fixed_point::Events;
use crate::models::fast::Fast;
use crate::models::golden;
use indicatif::ProgressBar;
use rayon::prelude::*;

/// How `exhaustive` runs.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Worker threads (default: `RAYON_NUM_THREADS` if set, else every core).
    pub threads: Option<usize>,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Also compare the reference model (`Design::eval`, the spec the fast model is checked
    /// against in tests/fast.rs) on every point, besides the float golden model.
    pub reference: bool,
    /// The fast model's batch kernel (`Auto`: the widest the CPU has).
    pub kernel: crate::models::fast::Kernel,
}

impl Options {
    /// The fast model the scans run, on the kernel asked for (an error where the CPU lacks it).
    pub(super) fn fast(&self, d: &Design) -> crate::Result<Fast> {
        Fast::new(d)
            .with_kernel(self.kernel)
            .map_err(crate::Error::Config)
    }
}

/// How many codes past the ends of its range an every-code scan runs (`d` past 0 and 1,
/// a cosine argument past the cut): a wrapped or clamped code just outside is where an
/// error would show.
pub(super) const D_MARGIN: i64 = 64;

/// The `d` codes of the every-code scans: `-D_MARGIN ..= 1 + D_MARGIN` within the format.
pub(super) fn d_codes(d: &Design) -> (i64, i64) {
    let one = 1i64 << d.fmt.d.frac_bits;
    let lo = (-D_MARGIN).max(d.fmt.d.min_raw());
    let hi = (one + D_MARGIN).min(d.fmt.d.max_raw());
    (lo, hi)
}

/// Per-n result of a Horner scan.
#[derive(Clone, Debug, Default)]
pub(super) struct NScan {
    points: u64,
    golden_points: u64,
    ref_mism: u64,
    golden_mism: u64,
    first: Option<Mismatch>,
    violation: Option<Violation>,
    events: Events,
    max_err: f64,
    at: i64,
    /// The codes, kept for the composition of the vector modes.
    pub(super) codes: Vec<u16>,
}

pub(super) fn bar(progress: bool, len: u64, what: &str) -> ProgressBar {
    crate::io::progress::bar(progress, len, what, false)
}

/// `cos^n(x)` in output LSBs, 0 where `cos x <= 0`.
#[inline]
pub(super) fn ideal_lsb(c: f64, n: u32, full: f64) -> f64 {
    if c > 0.0 {
        c.powi(n as i32) * full
    } else {
        0.0
    }
}

/// Scans argument codes `0..=x_hi` at exponent `n`: fast codes, checked against the
/// reference (`reference(x)`) and, where given, the golden model of `golden_design`.
pub(super) fn scan_n(
    d: &Design,
    fast: &Fast,
    golden_design: Option<&Design>,
    n: u32,
    x_hi: i64,
    core_error: Option<&[f64]>,
    with_reference: bool,
) -> NScan {
    let len = (x_hi + 1) as usize;
    let mut s = NScan {
        codes: vec![0u16; len],
        ..NScan::default()
    };
    s.events = fast.horner_codes(n, 0, &mut s.codes);
    let full = d.fmt.full_scale();
    // `n` is the in_exp code; the exponent it stands for (a set's index -> n).
    let n_exp = d.exp_of_code(n).unwrap_or(n);
    let mut prev = i64::MAX;
    for x in 0..=x_hi {
        let c = s.codes[x as usize] as i64;
        let inp = Input {
            x,
            n,
            ..Input::default()
        };
        let reference = if !with_reference {
            c
        } else if d.cfg.arg == ArgMode::Core {
            d.eval(&inp).out
        } else {
            horner_out(d, x, n).out
        };
        let g = golden_design.map(|gd| golden::eval(gd, &inp));
        s.golden_points += g.is_some() as u64;
        let bad_ref = reference != c;
        let bad_golden = g.is_some_and(|g| g != c);
        s.ref_mism += bad_ref as u64;
        s.golden_mism += bad_golden as u64;
        if (bad_ref || bad_golden) && s.first.is_none() {
            s.first = Some(Mismatch {
                n,
                code: x,
                fast: c,
                reference,
                golden: g,
            });
        }
        if c > prev && s.violation.is_none() {
            s.violation = Some(Violation { n, x, prev, out: c });
        }
        prev = c;
        if let Some(cos) = core_error {
            let e = (c as f64 - ideal_lsb(cos[x as usize], n_exp, full)).abs();
            if e > s.max_err {
                s.max_err = e;
                s.at = x;
            }
        }
    }
    s.points = len as u64;
    s
}

/// Folds the per-n scans into the report.
pub(super) fn fold_scans(r: &mut Exhaustive, d: &Design, scans: &[NScan]) {
    let codes = d.codes();
    for (s, &code) in scans.iter().zip(&codes) {
        let n = d.exp_of_code(code).unwrap_or(code);
        r.horner_points += s.points;
        r.add_checks(s.golden_points, s.ref_mism, s.golden_mism, s.first);
        if r.violation.is_none() {
            r.violation = s.violation;
        }
        r.saturations += s.events.saturations as u64;
        r.wraps += s.events.wraps as u64;
        r.per_n.push(PerN {
            n,
            x_cut: super::paper(d).rom.read(code).x_cut,
            points: s.points,
            max_abs_err_lsb: s.max_err,
            at: s.at,
        });
    }
    r.monotone = r.violation.is_none();
}

/// `n = 0` and every `n` past `n_max` up to the port's range give 0 on every code in
/// `0..=x_hi` (the ROM's zero word).
pub(super) fn out_of_range_zero(fast: &Fast, d: &Design, x_hi: i64) -> bool {
    let ns = d.bad_codes(2);
    ns.par_iter().all(|&n| {
        let mut buf = vec![0u16; (x_hi + 1) as usize];
        fast.horner_codes(n, 0, &mut buf);
        buf.iter().all(|&c| c == 0)
    })
}
