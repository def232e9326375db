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
//!
//! The folder: `spec` (the definition, its parsing and the grid), `run` (the evaluation of the
//! points, the front, the target, the merge), `output` (CSV, JSON, the table); this file
//! holds the error type and the records of a result.

mod output;
mod run;
mod spec;

pub use output::{table, target_text, to_csv, to_json};
pub use run::{errors, finish, mark_pareto, merge, run};
pub use spec::{
    Against, MAX_POINTS, Param, Spec, check_grid, grid, grid_len, grid_point, param_names,
    parse_param, parse_shard,
};

use crate::device::config::Config;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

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
    #[error(
        "the grid has {points} points ({sizes}), more than the {max} a sweep runs: narrow the ranges, add a STEP, or raise the limit with --max-points"
    )]
    TooLarge {
        points: u64,
        sizes: String,
        max: u64,
    },
    #[error("sweep-merge: {0}")]
    Merge(String),
    #[error(transparent)]
    Model(#[from] crate::Error),
}

type Result<T> = std::result::Result<T, SweepError>;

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
    /// The certified bound (`sweep --certified`): proven over every exact unit input.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certified_max_err_lsb: Option<f64>,
}

impl Point {
    /// The max error the target and the front use: against ideal, the certified bound
    /// where the sweep computed one.
    pub fn max_err(&self, against: Against) -> f64 {
        match against {
            Against::Ideal => self
                .certified_max_err_lsb
                .unwrap_or(self.errors.max_abs_err_lsb),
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
    /// The first invalid points (at most [`SKIPPED_KEPT`] per run, in index order), as
    /// examples: a grid of millions of invalid points would otherwise keep millions of
    /// reasons.
    pub skipped: Vec<Skipped>,
    /// How many points were invalid in all (results written before this count existed hold
    /// every skipped point: [`SweepResult::invalid`] falls back to the list's length).
    #[serde(default)]
    pub skipped_total: usize,
    pub target: Option<Target>,
    pub elapsed_s: f64,
}

pub const FORMAT: &str = "chebrdf-sweep-1";

/// The invalid points a run keeps as examples (the table shows ten).
pub const SKIPPED_KEPT: usize = 100;

impl SweepResult {
    /// The number of invalid points (kept or not).
    pub fn invalid(&self) -> usize {
        self.skipped_total.max(self.skipped.len())
    }
}
