//! Parameter sweeps: every point of a grid over widths and modes, with the error figures of
//! the bit-true model on a workload, the cost estimate and the latency; the Pareto-optimal
//! points (area against max error) and the cheapest point within an error target.
//!
//! ```text
//!   base Config x --param NAME=LO..HI[:STEP] | NAME=a,b,c (repeatable)
//!     --> points (cartesian product, first parameter outermost; shard K/N keeps every N-th)
//!     --> per point, in parallel:  Design::new (invalid -> skipped, with its reason)
//!                                  bit-true eval of the samples -> error figures (sim's)
//!                                  estimate -> GE, iCE40 cells, Fmax; latency, interval
//!     --> Pareto front (GE against max error), --target-lsb: the cheapest within E LSB
//! ```
//!
//! The error figures are those of `sim` ([`crate::runs::sim::sample_err`]): against ideal
//! `cos^n`, against the algorithm (the unquantised quadratic: the quantisation error), the
//! approximation error (algorithm against ideal), the epicentre (ideal >= 0.5) relative and
//! absolute errors, and the overflow events. Only the bit-true model runs (no cycle-accurate
//! driver, no golden check: `sim` and the tests establish that they agree).
//!
//! A sweep's JSON ([`SweepResult`]) carries its definition, so that `sweep-merge` can check
//! that shards belong to one sweep before joining them.

use crate::cost::Part;
use crate::cost::estimate::estimate;
use crate::device::config::{ArgMode, Config, FrontEnd};
use crate::device::datapath::flag;
use crate::device::design::Design;
use crate::device::param;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::Sample;
use crate::runs::metrics::Acc;
use crate::runs::sim::sample_err;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::sync::Arc;

/// Why a sweep could not run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("--param `{spec}`: {msg}")]
    Param { spec: String, msg: String },
    #[error("--shard `{0}`: expected K/N with 1 <= K <= N")]
    Shard(String),
    #[error("every one of the {0} points is an invalid configuration (first: {1})")]
    AllInvalid(usize, String),
    #[error("the sweep has no points")]
    Empty,
    #[error("sweep-merge: {0}")]
    Merge(String),
    #[error(transparent)]
    Model(#[from] crate::Error),
}

type Result<T> = std::result::Result<T, SweepError>;

/// Every parameter name, for messages and `--help` (those of [`param::Param`]: integer
/// ones take ranges and lists, the others lists; `round_POINT` sets one requantisation
/// point, `rounding` them all).
pub fn param_names() -> Vec<String> {
    param::Param::names()
        .into_iter()
        .map(str::to_string)
        .collect()
}

/// One swept parameter and its values, as strings in canonical form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub values: Vec<String>,
}

/// Parses `NAME=LO..HI[:STEP]` (integers, inclusive) or `NAME=v1,v2,...`.
pub fn parse_param(spec: &str) -> Result<Param> {
    let err = |msg: String| SweepError::Param {
        spec: spec.to_string(),
        msg,
    };
    let (name, rhs) = spec
        .split_once('=')
        .ok_or_else(|| err("expected NAME=LO..HI[:STEP] or NAME=v1,v2,...".into()))?;
    let name = name.trim().replace('-', "_");
    let setting: param::Param = name.parse().map_err(&err)?;
    let rhs = rhs.trim();
    let is_int = setting.is_int();
    let values: Vec<String> = if let Some((lo, rest)) = rhs.split_once("..") {
        if !is_int {
            return Err(err(format!(
                "`{name}` is not an integer parameter: give a list, NAME=a,b"
            )));
        }
        let (hi, step) = match rest.split_once(':') {
            Some((h, s)) => (h, Some(s)),
            None => (rest, None),
        };
        let num = |s: &str, what: &str| -> Result<u32> {
            s.trim()
                .parse::<u32>()
                .map_err(|_| err(format!("{what} `{s}` is not a non-negative integer")))
        };
        let (lo, hi) = (num(lo, "LO")?, num(hi.trim_start_matches('='), "HI")?);
        let step = match step {
            Some(s) => num(s, "STEP")?,
            None => 1,
        };
        if step == 0 {
            return Err(err("STEP must be at least 1".into()));
        }
        if lo > hi {
            return Err(err(format!("empty range: LO = {lo} > HI = {hi}")));
        }
        (lo..=hi)
            .step_by(step as usize)
            .map(|v| v.to_string())
            .collect()
    } else {
        let v: Vec<String> = rhs.split(',').map(|s| s.trim().to_string()).collect();
        if v.iter().any(|s| s.is_empty()) {
            return Err(err("empty value in the list".into()));
        }
        v
    };
    // Check every value now, against a default configuration, so that a typo fails at once
    // rather than as thousands of invalid points.
    for v in &values {
        let mut c = Config::default();
        setting.apply(&mut c, v).map_err(&err)?;
    }
    let mut seen = values.clone();
    seen.sort();
    seen.dedup();
    if seen.len() != values.len() {
        return Err(err("a value is listed twice".into()));
    }
    Ok(Param { name, values })
}

/// `K/N` (1-based).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || SweepError::Shard(s.to_string());
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Which error the target and the Pareto front look at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Against {
    /// `|out - ideal cos^n|`.
    #[default]
    Ideal,
    /// `|out - algorithm|`: the quantisation error alone.
    Algorithm,
}

impl std::str::FromStr for Against {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "ideal" => Ok(Against::Ideal),
            "algorithm" => Ok(Against::Algorithm),
            _ => Err(format!(
                "unknown reference `{s}` (expected ideal or algorithm)"
            )),
        }
    }
}

impl std::fmt::Display for Against {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Against::Ideal => "ideal",
            Against::Algorithm => "algorithm",
        })
    }
}

/// A sweep's definition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    pub base: Config,
    pub params: Vec<Param>,
    pub samples: SampleSource,
    pub part: Part,
    pub shard: Option<(usize, usize)>,
}

/// The error figures of one point, in output LSBs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Errors {
    /// Samples with `n` in range (the figures are over these).
    pub samples: u64,
    pub max_abs_err_lsb: f64,
    pub mean_abs_err_lsb: f64,
    /// Against the algorithm: the quantisation error (over the samples on the same side of
    /// the cut in the device and the algorithm).
    pub max_err_vs_algorithm_lsb: f64,
    pub mean_err_vs_algorithm_lsb: f64,
    /// Samples whose quantised argument crossed the cut (`sim::Report::cut_crossings`).
    #[serde(default)]
    pub cut_crossings: u64,
    /// Algorithm against ideal: the approximation error.
    pub max_approx_err_lsb: f64,
    /// Where ideal >= 0.5.
    pub epicentre_samples: u64,
    pub max_abs_err_epicentre_lsb: f64,
    pub max_rel_err_epicentre: f64,
    pub saturations: u64,
    pub wraps: u64,
    pub samples_with_overflow: u64,
    pub n_out_of_range: u64,
}

/// One evaluated point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Index in the whole (unsharded) sweep.
    pub index: usize,
    /// The swept parameters' values at this point.
    pub values: BTreeMap<String, String>,
    pub config: Config,
    pub errors: Errors,
    pub ge: f64,
    pub lut4: u64,
    pub carry: u64,
    pub dff: u64,
    pub bram: u64,
    pub fmax_mhz: f64,
    pub latency_cycles: usize,
    pub initiation_interval: usize,
    /// Whether the estimated cells fit the part (LUT4 and BRAM).
    pub fits: bool,
    /// On the Pareto front of GE against the max error of `against`.
    pub pareto: bool,
}

impl Point {
    /// The max error the target and the front use.
    pub fn max_err(&self, against: Against) -> f64 {
        match against {
            Against::Ideal => self.errors.max_abs_err_lsb,
            Against::Algorithm => self.errors.max_err_vs_algorithm_lsb,
        }
    }
}

/// A point that is not a valid configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Skipped {
    pub index: usize,
    pub values: BTreeMap<String, String>,
    pub reason: String,
}

/// The answer to `--target-lsb`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub lsb: f64,
    pub against: Against,
    /// Index (in `points`) of the cheapest point within the target, if any.
    pub found: Option<usize>,
    /// The smallest max error of the sweep, when nothing is within the target.
    pub best_err_lsb: Option<f64>,
}

/// A sweep's (or a shard's, or a merge's) result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    pub format: String,
    pub spec: Spec,
    /// Points of the whole sweep (before sharding).
    pub total_points: usize,
    /// The shards this result holds (all of them after a merge).
    pub shards: Vec<usize>,
    pub against: Against,
    pub points: Vec<Point>,
    pub skipped: Vec<Skipped>,
    pub target: Option<Target>,
    pub elapsed_s: f64,
}

pub const FORMAT: &str = "chebrdf-sweep-1";

/// Every point of the grid: the swept values, first parameter outermost.
pub fn grid(params: &[Param]) -> Vec<BTreeMap<String, String>> {
    let mut pts = vec![BTreeMap::new()];
    for p in params {
        let mut next = Vec::with_capacity(pts.len() * p.values.len());
        for base in &pts {
            for v in &p.values {
                let mut m = base.clone();
                m.insert(p.name.clone(), v.clone());
                next.push(m);
            }
        }
        pts = next;
    }
    pts
}

/// The configuration of a grid point: the base with the point's values set in the order of
/// the parameters (so `rounding` before `round_x` lets the second override the first).
fn config_of(spec: &Spec, values: &BTreeMap<String, String>) -> Config {
    let mut c = spec.base.clone();
    for p in &spec.params {
        if let Some(v) = values.get(&p.name) {
            let setting: param::Param = p.name.parse().expect("names were checked when parsed");
            setting
                .apply(&mut c, v)
                .expect("values were checked when parsed");
        }
    }
    c
}

/// The error figures of `d` on `samples` from the bit-true model.
pub fn errors(d: &Design, samples: &[Sample]) -> Errors {
    let mut e = Errors::default();
    let full = d.fmt.full_scale();
    let (mut vs_ideal, mut quant, mut approx) = (Acc::default(), Acc::default(), Acc::default());
    for s in samples {
        let tok = d.eval(&d.quantize_input(s));
        e.saturations += tok.events.saturations as u64;
        e.wraps += tok.events.wraps as u64;
        e.samples_with_overflow += tok.events.any() as u64;
        if tok.flags & flag::N_BAD != 0 {
            e.n_out_of_range += 1;
            continue;
        }
        let se = sample_err(d, s, tok.out, tok.flags);
        e.samples += 1;
        // Against the algorithm: the widths' error alone; a crossing of the cut is the cut's
        // step (see `sim::Report::cut_crossing`), counted apart.
        let ei = se.vs_ideal.abs();
        vs_ideal.add(ei);
        match se.widths_err() {
            Some(q) => {
                quant.add(q);
            }
            None => e.cut_crossings += 1,
        }
        approx.add(se.approx);
        if se.ideal >= 0.5 {
            e.epicentre_samples += 1;
            e.max_abs_err_epicentre_lsb = e.max_abs_err_epicentre_lsb.max(ei);
            let rel = (tok.out as f64 / full - se.ideal).abs() / se.ideal;
            e.max_rel_err_epicentre = e.max_rel_err_epicentre.max(rel);
        }
    }
    e.max_abs_err_lsb = vs_ideal.max();
    e.mean_abs_err_lsb = vs_ideal.mean();
    e.max_err_vs_algorithm_lsb = quant.max();
    e.mean_err_vs_algorithm_lsb = quant.mean();
    e.max_approx_err_lsb = approx.max();
    e
}

/// A grid point with its design (or why it has none).
type Built = (
    usize,
    BTreeMap<String, String>,
    std::result::Result<Design, String>,
);

/// The samples for one (front end, argument mode, n_max): generated or read.
type SampleKey = (FrontEnd, ArgMode, u32);

fn load_samples(src: &SampleSource, key: SampleKey) -> Result<Vec<Sample>> {
    let (model, arg, n_max) = key;
    Ok(src.load(model, arg, n_max)?)
}

/// Runs the sweep (its shard, if any). `progress` is called once per finished point.
pub fn run(
    spec: &Spec,
    against: Against,
    target_lsb: Option<f64>,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let start = std::time::Instant::now();
    let all = grid(&spec.params);
    if all.is_empty() {
        return Err(SweepError::Empty);
    }
    let total = all.len();
    let mine: Vec<(usize, BTreeMap<String, String>)> = all
        .into_iter()
        .enumerate()
        .filter(|(i, _)| match spec.shard {
            Some((k, n)) => i % n == k - 1,
            None => true,
        })
        .collect();

    // Designs first (each builds its coefficient table), then the samples they need.
    let built: Vec<Built> = mine
        .into_par_iter()
        .map(|(i, v)| {
            let cfg = config_of(spec, &v);
            let d = Design::new(&cfg).map_err(|e| e.to_string());
            if d.is_err() {
                progress();
            }
            (i, v, d)
        })
        .collect();
    let mut keys: Vec<SampleKey> = built
        .iter()
        .filter_map(|(_, _, d)| d.as_ref().ok())
        .map(|d| (d.cfg.model, d.cfg.arg, d.cfg.n_max))
        .collect();
    keys.sort_by_key(|k| (k.0 as u8, k.1 as u8, k.2));
    keys.dedup();
    let mut samples: HashMap<SampleKey, Arc<Vec<Sample>>> = HashMap::new();
    for k in keys {
        samples.insert(k, Arc::new(load_samples(&spec.samples, k)?));
    }

    let evaluated: Vec<std::result::Result<Point, Skipped>> = built
        .into_par_iter()
        .map(|(index, values, d)| match d {
            Err(reason) => Err(Skipped {
                index,
                values,
                reason,
            }),
            Ok(d) => {
                let s = &samples[&(d.cfg.model, d.cfg.arg, d.cfg.n_max)];
                let errors = errors(&d, s);
                let est = estimate(&d, spec.part);
                progress();
                Ok(Point {
                    index,
                    values,
                    config: d.cfg.clone(),
                    errors,
                    ge: est.ge,
                    lut4: est.ice40.lut4,
                    carry: est.ice40.carry,
                    dff: est.ice40.dff,
                    bram: est.ice40.bram,
                    fmax_mhz: est.fmax_mhz,
                    latency_cycles: est.latency_cycles,
                    initiation_interval: est.initiation_interval,
                    fits: est.fits,
                    pareto: false,
                })
            }
        })
        .collect();
    let mut points = Vec::new();
    let mut skipped = Vec::new();
    for r in evaluated {
        match r {
            Ok(p) => points.push(p),
            Err(s) => skipped.push(s),
        }
    }
    if points.is_empty() && !skipped.is_empty() {
        return Err(SweepError::AllInvalid(
            skipped.len(),
            skipped[0].reason.clone(),
        ));
    }
    let mut res = SweepResult {
        format: FORMAT.into(),
        spec: spec.clone(),
        total_points: total,
        shards: match spec.shard {
            Some((k, _)) => vec![k],
            None => vec![1],
        },
        against,
        points,
        skipped,
        target: None,
        elapsed_s: 0.0,
    };
    finish(&mut res, against, target_lsb);
    res.elapsed_s = start.elapsed().as_secs_f64();
    Ok(res)
}

/// Marks the Pareto front and answers the target (after a run or a merge).
pub fn finish(r: &mut SweepResult, against: Against, target_lsb: Option<f64>) {
    r.against = against;
    r.points.sort_by_key(|p| p.index);
    r.skipped.sort_by_key(|s| s.index);
    mark_pareto(&mut r.points, against);
    r.target = target_lsb.map(|lsb| {
        let found = r
            .points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.max_err(against) <= lsb)
            .min_by(|(_, a), (_, b)| {
                a.ge.total_cmp(&b.ge)
                    .then(a.max_err(against).total_cmp(&b.max_err(against)))
            })
            .map(|(i, _)| i);
        Target {
            lsb,
            against,
            found,
            best_err_lsb: if found.is_none() {
                r.points.iter().map(|p| p.max_err(against)).reduce(f64::min)
            } else {
                None
            },
        }
    });
}

/// A point is Pareto-optimal when no other is at most as large and at most as wrong, and
/// strictly better in one of the two.
pub fn mark_pareto(points: &mut [Point], against: Against) {
    let keys: Vec<(f64, f64)> = points.iter().map(|p| (p.ge, p.max_err(against))).collect();
    for (i, p) in points.iter_mut().enumerate() {
        let (a, e) = keys[i];
        p.pareto = !keys
            .iter()
            .any(|&(a2, e2)| a2 <= a && e2 <= e && (a2 < a || e2 < e));
    }
}

/// Joins shard results of one sweep.
pub fn merge(
    parts: Vec<SweepResult>,
    against: Against,
    target_lsb: Option<f64>,
) -> Result<SweepResult> {
    let mut it = parts.into_iter();
    let mut acc = it
        .next()
        .ok_or_else(|| SweepError::Merge("no files".into()))?;
    let n = acc.spec.shard.map_or(1, |s| s.1);
    for p in it {
        let mut a = acc.spec.clone();
        let mut b = p.spec.clone();
        a.shard = None;
        b.shard = None;
        if a != b || p.total_points != acc.total_points || p.format != acc.format {
            return Err(SweepError::Merge(
                "the files are not shards of one sweep (their base configuration, parameters, samples or part differ)".into(),
            ));
        }
        if p.spec.shard.map_or(1, |s| s.1) != n {
            return Err(SweepError::Merge(
                "the files split the sweep into different numbers of shards".into(),
            ));
        }
        for s in &p.shards {
            if acc.shards.contains(s) {
                return Err(SweepError::Merge(format!("shard {s}/{n} is given twice")));
            }
        }
        acc.shards.extend(p.shards);
        acc.points.extend(p.points);
        acc.skipped.extend(p.skipped);
        acc.elapsed_s += p.elapsed_s;
    }
    acc.shards.sort();
    let missing: Vec<String> = (1..=n)
        .filter(|k| !acc.shards.contains(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Merge(format!(
            "shards missing: {}",
            missing.join(", ")
        )));
    }
    acc.spec.shard = None;
    finish(&mut acc, against, target_lsb);
    Ok(acc)
}

// ---------------------------------------------------------------------------------------
// Output: bytes, written by the caller (`output::write_atomic`).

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
    for c in CSV_COLUMNS {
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
        r.skipped.len(),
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
        s += &line;
        s.push('\n');
    }
    if !r.skipped.is_empty() {
        let _ = writeln!(s, "skipped {} invalid points:", r.skipped.len());
        for k in r.skipped.iter().take(10) {
            let vals: Vec<String> = k.values.iter().map(|(a, b)| format!("{a}={b}")).collect();
            let _ = writeln!(s, "  {}: {}", vals.join(" "), k.reason);
        }
        if r.skipped.len() > 10 {
            let _ = writeln!(s, "  ... and {} more", r.skipped.len() - 10);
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
                "target: max error against {} <= {} LSB: cheapest point {} (index {}): {:.0} GE, {} cells, {} BRAM, Fmax {:.1} MHz; max error {:.3} LSB against {}, {:.3} against ideal ({:.3} in the epicentre)\n",
                t.against,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_lists_and_steps_parse() {
        let p = parse_param("w_x=10..16:3").unwrap();
        assert_eq!(p.values, ["10", "13", "16"]);
        let p = parse_param("arg=angle,cosine").unwrap();
        assert_eq!(p.values, ["angle", "cosine"]);
        assert_eq!(parse_param("w-coef=12..12").unwrap().values, ["12"]);
        assert_eq!(
            parse_param("round_x=trunc,half-even").unwrap().values.len(),
            2
        );
    }

    #[test]
    fn bad_parameters_are_refused_with_the_reason() {
        let msg = |s| parse_param(s).unwrap_err().to_string();
        assert!(msg("w_x=16..10").contains("empty range"));
        assert!(msg("w_x=10..16:0").contains("STEP"));
        assert!(msg("w_q=1..2").contains("unknown parameter"));
        assert!(msg("arg=angle,sine").contains("sine"));
        assert!(msg("arg=angle..cosine").contains("not an integer parameter"));
        assert!(msg("w_x").contains("NAME="));
        assert!(msg("w_x=8,8").contains("twice"));
    }

    #[test]
    fn grid_is_the_cartesian_product_first_outermost() {
        let ps = [
            parse_param("w_x=10..11").unwrap(),
            parse_param("arg=angle,cosine").unwrap(),
        ];
        let g = grid(&ps);
        assert_eq!(g.len(), 4);
        assert_eq!(g[0]["w_x"], "10");
        assert_eq!(g[1]["arg"], "cosine");
        assert_eq!(g[2]["w_x"], "11");
    }

    #[test]
    fn shards_parse_and_reject_nonsense() {
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        for s in ["0/3", "4/3", "1", "a/b", "1/0"] {
            assert!(parse_shard(s).is_err(), "{s}");
        }
    }

    fn pt(ge: f64, err: f64) -> Point {
        Point {
            index: 0,
            values: BTreeMap::new(),
            config: Config::default(),
            errors: Errors {
                max_abs_err_lsb: err,
                ..Errors::default()
            },
            ge,
            lut4: 0,
            carry: 0,
            dff: 0,
            bram: 0,
            fmax_mhz: 0.0,
            latency_cycles: 0,
            initiation_interval: 0,
            fits: true,
            pareto: false,
        }
    }

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let mut v = vec![
            pt(10.0, 5.0),
            pt(20.0, 1.0),
            pt(20.0, 2.0),
            pt(30.0, 1.0),
            pt(5.0, 9.0),
        ];
        mark_pareto(&mut v, Against::Ideal);
        let front: Vec<bool> = v.iter().map(|p| p.pareto).collect();
        assert_eq!(front, [true, true, false, false, true]);
    }
}
