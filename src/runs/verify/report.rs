//! What `verify --exhaustive` reports: the [`Exhaustive`] record and its parts, the empty
//! report a run starts from, the verdict folded from the counts (`finish`), and the readable
//! summary the CLI prints.

use super::Violation;
use crate::device::config::Unit;
use crate::device::design::Design;
use serde::Serialize;
/// One exponent's figures.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PerN {
    pub n: u32,
    /// The cut code (first argument code with output 0).
    pub x_cut: i64,
    /// Argument codes evaluated for this n.
    pub points: u64,
    /// Max `|out - ideal|` in output LSBs, and where (argument code; in the vector modes
    /// the d code).
    pub max_abs_err_lsb: f64,
    pub at: i64,
}

/// A disagreement between models.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
pub struct Mismatch {
    pub n: u32,
    /// Argument code (core, Horner scan) or d code (argument sweep).
    pub code: i64,
    pub fast: i64,
    pub reference: i64,
    pub golden: Option<i64>,
}

/// The outcome of `verify --exhaustive`.
#[derive(Clone, Debug, Serialize)]
pub struct Exhaustive {
    pub config: String,
    /// What was covered, in words.
    pub space: Vec<String>,
    /// (argument code, n) points through the Horner stages.
    pub horner_points: u64,
    /// d codes through the whole device (vector modes).
    pub d_codes: u64,
    /// Points compared with the float golden model.
    pub golden_points: u64,
    pub reference_mismatches: u64,
    pub golden_mismatches: u64,
    pub first_mismatch: Option<Mismatch>,
    pub monotone: bool,
    pub violation: Option<Violation>,
    /// The argument unit's x(d) is non-increasing on (0, 1] (vector modes).
    pub argument_monotone: Option<bool>,
    /// `n = 0` and `n > n_max` give 0 on every code checked.
    pub n_out_of_range_zero: bool,
    /// d <= 0 gives 0 and d > 1 gives the output of d = 1 (vector modes).
    pub d_edges_ok: Option<bool>,
    /// Inputs that could not be built to hit a d code (must be 0).
    pub construction_misses: u64,
    pub max_abs_err_lsb: f64,
    pub worst_n: u32,
    pub saturations: u64,
    pub wraps: u64,
    pub per_n: Vec<PerN>,
    pub threads: usize,
    pub elapsed_s: f64,
    pub pass: bool,
    pub failures: Vec<String>,
}
/// What a sweep of whole-device points counts: points, the two kinds of mismatch, and the
/// first (the vector modes' and the explog unit's `d` sweeps share it).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Tally {
    pub points: u64,
    pub ref_mism: u64,
    pub golden_mism: u64,
    pub first: Option<Mismatch>,
}

impl Tally {
    /// One point: the fast code against the reference's and the golden model's; `also_bad`
    /// marks a reference mismatch found elsewhere (an intermediate signal).
    pub fn record(
        &mut self,
        n: u32,
        code: i64,
        fast: i64,
        reference: i64,
        golden: i64,
        also_bad: bool,
    ) {
        self.points += 1;
        let (bad_ref, bad_golden) = (fast != reference || also_bad, golden != fast);
        self.ref_mism += bad_ref as u64;
        self.golden_mism += bad_golden as u64;
        if (bad_ref || bad_golden) && self.first.is_none() {
            self.first = Some(Mismatch {
                n,
                code,
                fast,
                reference,
                golden: Some(golden),
            });
        }
    }

    /// Both tallies in one.
    pub fn merge(mut self, o: Tally) -> Tally {
        self.points += o.points;
        self.ref_mism += o.ref_mism;
        self.golden_mism += o.golden_mism;
        self.first = self.first.or(o.first);
        self
    }

    /// Into the report.
    pub fn report(&self, r: &mut Exhaustive) {
        r.d_codes += self.points;
        r.add_checks(self.points, self.ref_mism, self.golden_mism, self.first);
    }
}

impl Exhaustive {
    /// A scan's comparisons: points checked against the golden model, mismatches against
    /// the reference and the golden model, the scan's first mismatch (the report keeps the
    /// first scan's).
    pub(super) fn add_checks(
        &mut self,
        golden_points: u64,
        ref_mism: u64,
        golden_mism: u64,
        first: Option<Mismatch>,
    ) {
        self.golden_points += golden_points;
        self.reference_mismatches += ref_mism;
        self.golden_mismatches += golden_mism;
        if self.first_mismatch.is_none() {
            self.first_mismatch = first;
        }
    }
}

pub(super) fn new_report(d: &Design) -> Exhaustive {
    Exhaustive {
        config: crate::device::describe::short(d),
        space: Vec::new(),
        horner_points: 0,
        d_codes: 0,
        golden_points: 0,
        reference_mismatches: 0,
        golden_mismatches: 0,
        first_mismatch: None,
        monotone: true,
        violation: None,
        argument_monotone: None,
        n_out_of_range_zero: true,
        d_edges_ok: None,
        construction_misses: 0,
        max_abs_err_lsb: 0.0,
        worst_n: 0,
        saturations: 0,
        wraps: 0,
        per_n: Vec::new(),
        threads: 0,
        elapsed_s: 0.0,
        pass: false,
        failures: Vec::new(),
    }
}
pub(super) fn finish(r: &mut Exhaustive) {
    let (worst_n, worst) = r
        .per_n
        .iter()
        .map(|p| (p.n, p.max_abs_err_lsb))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    r.worst_n = worst_n;
    r.max_abs_err_lsb = worst;
    let mut f = Vec::new();
    if r.reference_mismatches > 0 {
        f.push(format!(
            "{} fast/reference mismatches, first {:?}",
            r.reference_mismatches, r.first_mismatch
        ));
    }
    if r.golden_mismatches > 0 {
        f.push(format!(
            "{} bit-true/golden mismatches, first {:?}",
            r.golden_mismatches, r.first_mismatch
        ));
    }
    if let Some(v) = r.violation {
        f.push(format!(
            "not monotone: n = {} code {} gives {} after {}",
            v.n, v.x, v.out, v.prev
        ));
    }
    if r.argument_monotone == Some(false) {
        f.push("the argument unit's x(d) rises somewhere on (0, 1]".into());
    }
    if !r.n_out_of_range_zero {
        f.push("n = 0 or n > n_max gave a non-zero output".into());
    }
    if r.d_edges_ok == Some(false) {
        f.push("d <= 0 gave a non-zero output, or d > 1 differed from d = 1".into());
    }
    if r.construction_misses > 0 {
        f.push(format!(
            "{} d codes could not be reached by the built inputs",
            r.construction_misses
        ));
    }
    r.pass = f.is_empty();
    r.failures = f;
}

/// The readable summary of an exhaustive run.
pub fn summary(r: &Exhaustive) -> String {
    let mut s = format!("{}\n", r.config);
    for line in &r.space {
        s += &format!("  {line}\n");
    }
    s += &format!(
        "points: {} (argument code, n) through Horner, {} d codes through the whole device, {} compared with the float golden model\n",
        r.horner_points, r.d_codes, r.golden_points
    );
    s += &format!(
        "mismatches: fast/reference {}, bit-true/golden {}\n",
        r.reference_mismatches, r.golden_mismatches
    );
    s += &format!(
        "monotone: {}{}\n",
        r.monotone,
        r.argument_monotone
            .map_or(String::new(), |m| format!("; x(d) non-increasing: {m}"))
    );
    s += &format!(
        "max |error| vs ideal: {:.3} LSB (n = {}); overflow events: saturations {}, wraps {}\n",
        r.max_abs_err_lsb, r.worst_n, r.saturations, r.wraps
    );
    let pick: Vec<&PerN> = r
        .per_n
        .iter()
        .filter(|p| {
            [1, 2, 10, 100, 1000].contains(&p.n)
                || p.n == r.worst_n
                || p.n as usize == r.per_n.len()
        })
        .collect();
    // The explog unit has no cut: its per-n figure is where the highlight ends.
    let edge = match crate::device::describe::unit_of_short(&r.config) {
        Unit::Paper => "x_cut",
        Unit::Explog => "0 below d",
    };
    for p in pick {
        s += &format!(
            "  n = {:>4}: {edge} {:>6}, max |error| {:.3} LSB at code {}\n",
            p.n, p.x_cut, p.max_abs_err_lsb, p.at
        );
    }
    s += &format!(
        "time: {:.2} s on {} threads\nresult: {}",
        r.elapsed_s,
        r.threads,
        if r.pass {
            "PASS".to_string()
        } else {
            format!("FAIL: {}", r.failures.join("; "))
        }
    );
    s
}
