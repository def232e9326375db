//! `chebrdf design`: from a requirement (what the unit serves, the error it may make, the
//! clock, the part, the budgets) to the cheapest unit that meets it, confirmed by synthesis
//! and written as a package an RTL team can take as it is.
//!
//! ```text
//!   Requirement --space::spaces--> one Space per unit (axes: widths, segments, rounding
//!        |                         per point, n-set or n_max, arg, micro; cuts follow the clock)
//!        v
//!   search::run: per space, a feasible start (every width raised together), then descent
//!        |       one axis at a time (neighbours ranked by the estimate, the cheapest judged
//!        |       first), then refinement (pairs of axes, steps of two) until nothing improves
//!        |       judge: screen on samples (a lower bound of the certificate), then the bound
//!        |       contenders: the cheapest built points certified until --confirm of them
//!        |       meet the requirement (the estimate ranks them finer than it predicts Yosys)
//!        v
//!   confirm: the best few through Yosys + nextpnr (rtl::synth; per stage if it does not fit)
//!        v
//!   package::write: rtl/ (wrapper top, unit, tables), vectors/ (+ testbench), design.json,
//!                   design.md (+ Pareto plot), Makefile (Icarus and Verilator)
//! ```
//!
//! The folder: `space` (the axes of each unit and a point's configuration), `judge` (the
//! error a requirement is judged by), `search` (the descent and the exhaustive grid it is
//! tested against), `confirm` (synthesis of the finalists), `package` and `wrapper` (the
//! files); this file holds the requirement, the records and the error type.

pub mod confirm;
pub mod judge;
pub mod package;
pub mod run;
pub mod search;
pub mod space;
pub mod wrapper;

use crate::cost::Part;
use crate::device::config::{Config, FrontEnd};
use crate::runs::sweep::Against;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// What the search minimises among the points that meet the requirement.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Fewest logic cells (LUT4 + CARRY + DFF; GE breaks ties).
    #[default]
    Cells,
    /// Fewest cells times latency (cycles).
    CellsLatency,
    /// The lowest error within the cell budget (`max_cells`, required).
    Error,
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "cells" => Ok(Objective::Cells),
            "cells-latency" => Ok(Objective::CellsLatency),
            "error" => Ok(Objective::Error),
            _ => Err(format!(
                "unknown objective `{s}` (expected cells, cells-latency or error)"
            )),
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Objective::Cells => "cells",
            Objective::CellsLatency => "cells-latency",
            Objective::Error => "error",
        })
    }
}

/// The exponents the unit must serve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Serve {
    /// Every n in `lo..=hi` (the unit is built for `1..=hi`).
    Range { lo: u32, hi: u32 },
    /// These materials' exponents (increasing, distinct).
    Set(Vec<u32>),
}

impl Serve {
    /// The exponents, in increasing order.
    pub fn exponents(&self) -> Vec<u32> {
        match self {
            Serve::Range { lo, hi } => (*lo..=*hi).collect(),
            Serve::Set(v) => v.clone(),
        }
    }

    pub fn n_max(&self) -> u32 {
        match self {
            Serve::Range { hi, .. } => *hi,
            Serve::Set(v) => v.iter().copied().max().unwrap_or(1),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Serve::Range { lo, hi } => format!("n in {lo}..={hi}"),
            Serve::Set(v) => {
                let s: Vec<String> = v.iter().map(u32::to_string).collect();
                format!("n in {{{}}}", s.join(","))
            }
        }
    }
}

/// The requirement, as `chebrdf design` takes it (flags, or a JSON file with these keys).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Requirement {
    /// A scene's samples (`render --samples`): the front end's inputs and the exponents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inputs: Option<PathBuf>,
    #[serde(default)]
    pub model: FrontEnd,
    pub serve: Serve,
    pub w_out: u32,
    pub target_lsb: f64,
    #[serde(default)]
    pub against: Against,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_mhz: Option<f64>,
    #[serde(default)]
    pub part: Part,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_latency: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_cells: Option<u64>,
    #[serde(default)]
    pub objective: Objective,
    /// Judge by the observed error on the samples instead of the certificate (labelled so).
    #[serde(default)]
    pub observed: bool,
}

/// Why `design` could not give a unit.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error("requirement: {0}")]
    Requirement(String),
    /// Nothing meets the requirement: the constraint that excluded the most promising
    /// points, and the closest point found.
    #[error("no unit meets the requirement: {tightest}; closest: {closest}")]
    Infeasible { tightest: String, closest: String },
    #[error(transparent)]
    Model(#[from] crate::Error),
    #[error(transparent)]
    Synth(#[from] crate::rtl::synth::SynthError),
    #[error(transparent)]
    Export(#[from] crate::rtl::export::ExportError),
    #[error(transparent)]
    Draw(#[from] crate::io::plot::DrawError),
}

pub type Result<T> = std::result::Result<T, DesignError>;

/// A constraint of the requirement (the reason a point is not a solution).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Limit {
    /// The error bound above `target_lsb`.
    Error,
    /// More cells than `max_cells`.
    Cells,
    /// More cycles than `max_latency`.
    Latency,
    /// The estimated clock below `target_mhz`.
    Clock,
    /// More LUT4, BRAM or DSP than the part holds.
    Fit,
}

impl Limit {
    pub fn describe(self, r: &Requirement) -> String {
        match self {
            Limit::Error => format!(
                "max error against {} <= {} LSB",
                r.against,
                fmt_num(r.target_lsb)
            ),
            Limit::Cells => format!("cells <= {}", r.max_cells.unwrap_or(0)),
            Limit::Latency => format!("latency <= {} cycles", r.max_latency.unwrap_or(0)),
            Limit::Clock => format!("Fmax >= {} MHz", fmt_num(r.target_mhz.unwrap_or(0.0))),
            Limit::Fit => format!("fits the {}", r.part),
        }
    }
}

fn fmt_num(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// How a point's error figure was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Basis {
    /// The certified bound (`runs::certify`): proven over every input and served n.
    Certified,
    /// The largest error seen on the samples: an observation, not a bound.
    Observed,
}

/// What a block RAM or a DSP block counts for in the objective, in logic cells: about what
/// it replaces (a 4-kbit table is 256 LUT4 of 16 bits; a 16 x 16 multiplier some 300 cells).
/// Without it the fewest cells would move every table into block RAM, which the part has
/// but the designer may want for something else.
pub const HARD_BLOCK_CELLS: f64 = 256.0;

/// Cells with each hard block counted at [`HARD_BLOCK_CELLS`].
pub fn weighted_cells(cells: u64, bram: u64, dsp: u64) -> f64 {
    cells as f64 + HARD_BLOCK_CELLS * (bram + dsp) as f64
}

/// One evaluated point of a search.
#[derive(Clone, Debug, Serialize)]
pub struct Candidate {
    /// The unit's space (`paper` or `explog`) and the point's values on its axes.
    pub space: String,
    pub values: Vec<(String, String)>,
    pub config: Config,
    pub cells: u64,
    /// LUT4 of the estimate (what the part's capacity counts).
    pub lut4: u64,
    pub ge: f64,
    pub bram: u64,
    pub dsp: u64,
    pub latency: usize,
    pub fmax_mhz: f64,
    /// How far the estimate exceeds the part's LUT4, BRAM and DSP (relative; 0 when it fits).
    pub fit_excess: f64,
    /// The largest error seen on the screening samples (against the requirement's
    /// reference), when screened.
    pub screen_lsb: Option<f64>,
    /// A sound lower bound of the certified bound, when the bound is the certificate and
    /// the screen is within the target: the larger of the screen and the certificate over
    /// the probe's exponents (`judge::Judge::lower`). What the search is steered by.
    pub lower_lsb: Option<f64>,
    /// The probe's version `lower_lsb` was computed with (a newer probe holds more n).
    #[serde(skip)]
    pub probe_version: u64,
    /// The figure the requirement is judged by, when judged.
    pub err_lsb: Option<f64>,
    pub basis: Option<Basis>,
    /// The constraints it breaks (empty: a solution).
    pub fails: Vec<Limit>,
}

/// How far over the part's LUT4 (relative) the estimate may put a point that is otherwise
/// a solution for synthesis to decide (placed whole): the estimate runs 5 to 10 % above
/// Yosys on the explog unit (docs/calibration.md), so a point the estimate puts just over
/// the part may place.
pub const NEAR_FIT: f64 = 0.10;

impl Candidate {
    pub fn feasible(&self) -> bool {
        self.fails.is_empty() && self.err_lsb.is_some()
    }

    /// Within the error target (judged) and every budget, over the part only by its LUT4
    /// and by at most [`NEAR_FIT`] (its BRAM and DSP counts are exact, and within the part):
    /// synthesis decides.
    pub fn near_fit(&self, r: &Requirement) -> bool {
        let (lut, bram) = r.part.capacity();
        self.err_lsb.is_some_and(|e| e <= r.target_lsb)
            && self.fails == [Limit::Fit]
            && self.bram <= bram as u64
            && self.dsp <= r.part.dsp_capacity() as u64
            && self.lut4 as f64 <= lut as f64 * (1.0 + NEAR_FIT)
    }

    /// The values as `name=value` words.
    pub fn label(&self) -> String {
        let v: Vec<String> = self
            .values
            .iter()
            .map(|(a, b)| format!("{a}={b}"))
            .collect();
        format!("{} {}", self.space, v.join(" "))
    }

    /// The cells the objective counts: the logic cells and each hard block at
    /// [`HARD_BLOCK_CELLS`].
    pub fn weighted_cells(&self) -> f64 {
        weighted_cells(self.cells, self.bram, self.dsp)
    }

    /// The objective's value (smaller is better): `err` for the error objective.
    pub fn score(&self, o: Objective) -> f64 {
        match o {
            Objective::Cells => self.weighted_cells() + self.ge * 1e-7,
            Objective::CellsLatency => self.weighted_cells() * self.latency as f64 + self.ge * 1e-7,
            Objective::Error => {
                self.err_lsb
                    .or(self.lower_lsb)
                    .or(self.screen_lsb)
                    .unwrap_or(f64::INFINITY)
                    + self.cells as f64 * 1e-9
            }
        }
    }
}

/// What the search of one space found.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Every point built (valid configurations), in the order they were evaluated.
    pub candidates: Vec<Candidate>,
    /// The best point within the error target (index in `candidates`), if any.
    pub best: Option<usize>,
    /// Points refused by `Design::new` (invalid combinations), and the first reason.
    pub invalid: usize,
    pub first_invalid: Option<String>,
    /// Points judged (screened), probed (the lower bound), and bounds computed.
    pub screened: usize,
    pub probed: usize,
    pub bounded: usize,
}

/// The relative excess of a point over the budgets, the part and the clock (0 within them).
pub(super) fn excess(c: &Candidate, r: &Requirement) -> f64 {
    let mut e = c.fit_excess;
    if let Some(t) = r.target_mhz {
        e += (t / c.fmax_mhz - 1.0).max(0.0);
    }
    if let Some(m) = r.max_cells {
        e += (c.cells as f64 / m.max(1) as f64 - 1.0).max(0.0);
    }
    if let Some(m) = r.max_latency {
        e += (c.latency as f64 / m.max(1) as f64 - 1.0).max(0.0);
    }
    e
}

/// The hard limits a point breaks that need no judging (fit, clock).
pub(super) fn cheap_fails(c: &Candidate, r: &Requirement, fits: bool) -> Vec<Limit> {
    let mut f = vec![];
    if !fits {
        f.push(Limit::Fit);
    }
    if let Some(t) = r.target_mhz
        && c.fmax_mhz < t * (1.0 - 1e-9)
    {
        f.push(Limit::Clock);
    }
    if r.max_cells.is_some_and(|m| c.cells > m) {
        f.push(Limit::Cells);
    }
    if r.max_latency.is_some_and(|m| c.latency > m) {
        f.push(Limit::Latency);
    }
    f
}
