//! The speed-against-error report: every comparison method ([`crate::study::methods`]) and the
//! device on one workload, the device's error against angle and width, area against error,
//! and a scene that shows whether the paper's "no visual difference" holds.
//!
//! ```text
//!   highlight workload --+--> each method's float model ----+--> method table (error, monotone,
//!   (every n, gamma over |                                  |    operators, area, latency, speed)
//!    the whole highlight)+--> device: bit-true Design ------+--> area_vs_error.{svg,png}
//!   plane sweep (N = z, H in the xz plane) --> monotone check, error_vs_angle.{svg,png}
//!   a few widths x small workload --> bit-true --> error_vs_width.{svg,png}
//!   sphere scene, n = 8, 32, 128, 512 --> render --> sphere_strip.png, pixel counts
//! ```
//!
//! Workloads (deterministic; [`highlight_workload`]):
//!
//! * **highlight**: for every exponent `n` in the list, `near` angles stratified over
//!   `[0, min(pi/2, 6/sqrt(n))]` (the whole visible highlight: `cos^n` is `e^-18` there) and
//!   `far` over `[0, pi/2]`, each as a Blinn sample: a random unit normal `N` and `H` turned
//!   from it by `gamma` about a random perpendicular axis. The full report uses every `n` in
//!   `1..=1000` with 1024 + 256 angles (1.28 million samples).
//! * **plane sweep**: `N = (0, 0, 1)`, `H = (sin gamma, 0, cos gamma)`, gamma on a grid: the
//!   device's `d` then falls monotonically, so its output must too.
//!
//! Error figures are in LSB of an 8-bit output against `cos^n` of the float vectors, as
//! `sim` computes them (`sim::sample_err`): the device row of the table is what
//! `chebrdf sim --inputs` would report on the same samples.
//!
//! Areas: every method's datapath is costed with the cost model's primitives
//! ([`crate::cost`]); the device's by the design-level estimate ([`crate::models::estimate`]). The
//! N . H dot product in front, common to all, is left out. Every datapath is cut into
//! cycles of at most [`PERIOD_NS`] of logic (40 MHz on the iCE40 HX8K): latency is that
//! count of cycles.
//!
//! The folder: `building` (the measurements and [`build`]), `figures` (the four figures),
//! `markdown` (the tables, the verdict, `report.md`), `workload` (the workloads, which
//! `building` and `figures` share); this file holds the options, the records of a report
//! and the files it writes.

mod building;
mod figures;
mod markdown;
mod workload;

pub use building::{build, cut_rows, devices, method_rows, width_sweep};
pub use figures::figures;
pub use markdown::{
    band_table, best_per_band, cut_table, markdown, method_table, scene_table, verdict,
};
pub use workload::{highlight_workload, plane_sample};

use crate::cost;
use crate::device::config::ArgMode;
use crate::io::plot::{self, DrawError, Panel};
use crate::study::methods::{Estimate, N_MAX};
use crate::study::render;
use serde::Serialize;
use std::path::Path;

/// The clock every datapath is pipelined to: 40 MHz, less the register overhead.
pub const PERIOD_NS: f64 = 1000.0 / 40.0 - cost::T_REG_NS;
/// The exponents of the angle figure and the scene.
pub const SHOW_NS: [u32; 4] = [8, 32, 128, 512];

/// The bands of n every method's error is also given for (issue 14): a single max over
/// `1..=1000` hides what each method is for (Lyon's worst is at n = 1, Kuijk-Blake's at large
/// n). Inclusive bounds.
pub const BANDS: [(u32, u32); 4] = [(1, 7), (8, 63), (64, 255), (256, N_MAX)];

/// A method's max error over the exponents of one band of the workload.
#[derive(Clone, Debug, Serialize)]
pub struct BandErr {
    pub n_lo: u32,
    pub n_hi: u32,
    /// `None` when the workload has no exponent in the band.
    pub max_abs_lsb: Option<f64>,
    pub worst_n: Option<u32>,
}

/// The device's figures with float inputs through its algorithm (unquantised coefficients,
/// exact arccos or cosine; `models::ideal::algorithm`), beside the bit-true row, so that the
/// device is compared with the float methods on the same footing (issue 14).
#[derive(Clone, Debug, Serialize)]
pub struct AlgorithmErr {
    pub max_abs_lsb: f64,
    pub max_rel_epicentre: f64,
    pub bands: Vec<BandErr>,
}

/// What can go wrong making the report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Device(#[from] crate::Error),
    #[error(transparent)]
    Draw(#[from] DrawError),
    #[error(transparent)]
    Render(#[from] render::RenderError),
}

/// How big the workloads are.
#[derive(Clone, Debug, Serialize)]
pub struct Options {
    /// Exponents of the highlight workload.
    pub ns: Vec<u32>,
    /// Angles per exponent over the highlight, and over the whole quarter circle.
    pub near: usize,
    pub far: usize,
    /// Points per exponent of the monotonicity sweep.
    pub sweep: usize,
    /// Exponents and angles of the width sweep's workload.
    pub width_ns: Vec<u32>,
    pub width_near: usize,
    /// The widths each parameter of the width sweep takes.
    pub widths: Vec<u32>,
    pub seed: u64,
    /// Image size of the scene.
    pub scene_size: u32,
    /// The clock the units are pipelined to, and the part they are estimated on
    /// (`--target-mhz`, `--part`: the side-by-side table's area, latency and Fmax).
    pub target_mhz: Option<f64>,
    pub part: crate::cost::Part,
    /// The command line that regenerates the report (quoted under every figure).
    pub command: String,
}

/// `count` exponents spread log-uniformly over `1..=n_max`, always with 1, 8, 32, 128, 512
/// and `n_max`.
pub fn log_ns(count: usize, n_max: u32) -> Vec<u32> {
    let mut v: Vec<u32> = (0..count)
        .map(|i| {
            (f64::from(n_max).ln() * i as f64 / (count.max(2) - 1) as f64)
                .exp()
                .round() as u32
        })
        .chain([1, 8, 32, 128, 512, n_max])
        .map(|n| n.clamp(1, n_max))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

impl Options {
    /// The full report: every n, 1280 angles each.
    pub fn full() -> Options {
        Options {
            ns: (1..=N_MAX).collect(),
            near: 1024,
            far: 256,
            sweep: 2048,
            width_ns: log_ns(24, N_MAX),
            width_near: 256,
            widths: (8..=24).step_by(2).collect(),
            seed: 1,
            scene_size: 256,
            target_mhz: None,
            part: crate::cost::Part::default(),
            command: "chebrdf report --out DIR".into(),
        }
    }

    /// A small report for tests (`--quick`).
    pub fn quick() -> Options {
        Options {
            ns: log_ns(12, N_MAX),
            near: 96,
            far: 32,
            sweep: 256,
            width_ns: log_ns(6, N_MAX),
            width_near: 48,
            widths: vec![10, 14, 18],
            seed: 1,
            scene_size: 64,
            target_mhz: None,
            part: crate::cost::Part::default(),
            command: "chebrdf report --quick --out DIR".into(),
        }
    }
}

/// One row of the method table.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub name: String,
    /// Max `|method - cos^n|` over the whole highlight workload, 8-bit LSB, and where.
    pub max_abs_lsb: f64,
    pub worst_n: u32,
    pub worst_gamma_deg: f64,
    pub mean_abs_lsb: f64,
    /// Max relative error where `cos^n >= 0.5`.
    pub max_rel_epicentre: f64,
    /// The max error per band of n ([`BANDS`]).
    pub bands: Vec<BandErr>,
    /// Device rows: the same figures for float inputs through the algorithm.
    pub algorithm: Option<AlgorithmErr>,
    /// Largest rise of the output along increasing angle (plane sweep), LSB; 0 = monotone.
    pub max_rise_lsb: f64,
    pub multipliers: usize,
    pub adders: usize,
    pub dividers: usize,
    pub square_roots: usize,
    pub rom_bits: u64,
    pub estimate: Option<Estimate>,
    /// Samples per second of the method's software model, single thread.
    pub model_samples_per_s: f64,
    pub note: String,
}

/// The device's cut in detail, per exponent.
#[derive(Clone, Debug, Serialize)]
pub struct CutRow {
    pub n: u32,
    pub fit_end_deg: f64,
    pub cut_deg: f64,
    /// `255 cos^n` at the cut: the step down to 0 there.
    pub ideal_at_cut_lsb: f64,
    /// Max |algorithm - ideal| inside `[0, b(n)]` and over the whole quarter circle.
    pub max_inside_lsb: f64,
    pub max_whole_lsb: f64,
    /// Max relative error `|q - cos^n| / cos^n` inside `[0, b(n)]`.
    pub max_rel_inside: f64,
    /// The angles between which the bit-true device is more than 1 LSB off (plane sweep).
    pub over_1lsb_from_deg: Option<f64>,
    pub over_1lsb_to_deg: Option<f64>,
}

/// One point of the width sweep.
#[derive(Clone, Debug, Serialize)]
pub struct WidthPoint {
    pub param: &'static str,
    pub arg: ArgMode,
    pub width: u32,
    pub max_vs_ideal_lsb: f64,
    pub max_vs_algorithm_lsb: f64,
}

/// Everything the report shows.
#[derive(Serialize)]
pub struct Report {
    pub options: Options,
    pub samples: usize,
    pub rows: Vec<Row>,
    pub cut: Vec<CutRow>,
    /// The same for the plain Chebyshev fit (`angle`, `cheb`), which keeps to the 2 %
    /// tolerance inside `[0, b(n)]` where `cheb-c1` trades some of it for continuity.
    pub cut_cheb: Vec<CutRow>,
    pub widths: Vec<WidthPoint>,
    /// Configurations of the width sweep that were rejected (too narrow for a format).
    pub widths_rejected: usize,
    pub scene: Vec<render::Summary>,
    /// The two units side by side (the paper's default and the explog default).
    pub units: Vec<UnitRow>,
    /// The sphere scene through the explog unit.
    pub explog_scene: Vec<render::Summary>,
    pub period_ns: f64,
    pub elapsed_s: f64,
    #[serde(skip)]
    pub(super) angle_panels: Vec<Panel>,
    #[serde(skip)]
    pub(super) strip_png: Vec<u8>,
    #[serde(skip)]
    pub(super) explog_strip_png: Vec<u8>,
}

/// One unit of the side-by-side table: the whole unit (its dot product included), at its
/// default configuration.
#[derive(Clone, Debug, Serialize)]
pub struct UnitRow {
    pub unit: String,
    /// Over the highlight workload, 8-bit LSB.
    pub max_abs_lsb: f64,
    /// Share of the workload whose code is the correctly rounded ideal.
    pub correctly_rounded: f64,
    pub max_rise_lsb: f64,
    /// The design-level estimate of the whole unit on the iCE40 HX8K.
    pub cells: u64,
    pub bram: u64,
    pub ge: f64,
    pub latency_cycles: usize,
    pub fmax_mhz: f64,
    pub model_samples_per_s: f64,
}

/// Every file of the report directory.
pub fn files(r: &Report) -> Result<Vec<(String, Vec<u8>)>, ReportError> {
    let mut out = vec![("report.md".to_string(), markdown(r).into_bytes())];
    let mut j = serde_json::to_vec_pretty(r).expect("plain data serialises");
    j.push(b'\n');
    out.push(("report.json".into(), j));
    for (name, f) in figures(r) {
        out.push((format!("{name}.svg"), f.svg()?));
        out.push((format!("{name}.png"), f.png()?));
    }
    out.push(("sphere_strip.png".into(), r.strip_png.clone()));
    out.push(("sphere_strip_explog.png".into(), r.explog_strip_png.clone()));
    Ok(out)
}

/// Builds the report and writes `out` atomically.
pub fn run(opts: &Options, out: &Path) -> Result<Report, ReportError> {
    let r = build(opts)?;
    plot::write_dir(out, &files(&r)?, "report.md")?;
    Ok(r)
}
