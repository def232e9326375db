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
//! ([`crate::cost`]); the device's by the design-level estimate ([`crate::cost::estimate`]). The
//! N . H dot product in front, common to all, is left out. Every datapath is cut into
//! cycles of at most [`PERIOD_NS`] of logic (40 MHz on the iCE40 HX8K): latency is that
//! count of cycles.

use crate::cost::{self, Part};
use crate::device::coeffs::{self, Source, Variable};
use crate::device::config::{ArgMode, Config};
use crate::device::design::Design;
use crate::device::param::Param;
use crate::inputs::vec3;
use crate::inputs::workload::Sample;
use crate::io::plot::{self, DrawError, Figure, PALETTE, Panel, Series, Style};
use crate::models::ideal::{cos_gamma, ideal};
use crate::runs::metrics::Acc;
use crate::study::methods::{Device, Estimate, FULL, Kind, Method, N_MAX, Ops};
use crate::study::render;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The clock every datapath is pipelined to: 40 MHz, less the register overhead.
pub const PERIOD_NS: f64 = 1000.0 / 40.0 - cost::T_REG_NS;
/// The exponents of the angle figure and the scene.
pub const SHOW_NS: [u32; 4] = [8, 32, 128, 512];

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
            command: "chebrdf report --quick --out DIR".into(),
        }
    }
}

/// Uniform in `[0, 1)` from the top 53 bits of one word (as `workload` makes them).
fn unit(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn unit_vector(rng: &mut Xoshiro256PlusPlus) -> [f64; 3] {
    loop {
        let a = 2.0 * unit(rng) - 1.0;
        let b = 2.0 * unit(rng) - 1.0;
        let s = a * a + b * b;
        if s < 1.0 && s > 0.0 {
            let r = 2.0 * (1.0 - s).sqrt();
            return normalize([a * r, b * r, 1.0 - 2.0 * s]);
        }
    }
}

/// `v / |v|` by division, not [`vec3::normalize`]'s multiplication by the reciprocal: the
/// two differ in the last bit, and the report's sample set is defined by this one.
fn normalize(v: [f64; 3]) -> [f64; 3] {
    let l = vec3::dot(v, v).sqrt();
    v.map(|c| c / l)
}

/// `N` turned by `gamma` about a random axis perpendicular to it.
fn turned(rng: &mut Xoshiro256PlusPlus, n: [f64; 3], gamma: f64) -> [f64; 3] {
    let w = loop {
        let r = unit_vector(rng);
        let d = r[0] * n[0] + r[1] * n[1] + r[2] * n[2];
        let w = [r[0] - d * n[0], r[1] - d * n[1], r[2] - d * n[2]];
        if w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > 0.01 {
            break normalize(w);
        }
    };
    normalize(std::array::from_fn(|k| {
        n[k] * gamma.cos() + w[k] * gamma.sin()
    }))
}

/// The highlight workload (module docs): Blinn samples, `near + far` per exponent.
pub fn highlight_workload(ns: &[u32], near: usize, far: usize, seed: u64) -> Vec<Sample> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut out = Vec::with_capacity(ns.len() * (near + far));
    for &exp in ns {
        let top = FRAC_PI_2.min(6.0 / f64::from(exp).sqrt());
        for (count, span) in [(near, top), (far, FRAC_PI_2)] {
            for k in 0..count {
                let u = unit(&mut rng);
                let gamma = span * (k as f64 + u) / count as f64;
                let n = unit_vector(&mut rng);
                let h = turned(&mut rng, n, gamma);
                out.push(Sample::Blinn { n, h, exp });
            }
        }
    }
    out
}

/// The plane-sweep sample at angle `gamma`.
pub fn plane_sample(gamma: f64, exp: u32) -> Sample {
    Sample::Blinn {
        n: [0.0, 0.0, 1.0],
        h: [gamma.sin(), 0.0, gamma.cos()],
        exp,
    }
}

/// The sweep's angles for `n`: `points` over the highlight and a quarter of that over the
/// rest of `[0, pi/2]`, increasing.
fn sweep_angles(n: u32, points: usize) -> Vec<f64> {
    let top = FRAC_PI_2.min(8.0 / f64::from(n).sqrt());
    let mut v: Vec<f64> = (0..=points)
        .map(|i| top * i as f64 / points as f64)
        .chain((0..=points / 4).map(|i| FRAC_PI_2 * i as f64 / (points / 4).max(1) as f64))
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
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
    pub widths: Vec<WidthPoint>,
    /// Configurations of the width sweep that were rejected (too narrow for a format).
    pub widths_rejected: usize,
    pub scene: Vec<render::Summary>,
    pub period_ns: f64,
    pub elapsed_s: f64,
    #[serde(skip)]
    angle_panels: Vec<Panel>,
    #[serde(skip)]
    strip_png: Vec<u8>,
}

/// Error statistics of one model over the workload.
struct Errs {
    abs: Acc,
    worst: (u32, f64),
    rel: f64,
    secs: f64,
}

/// Samples of the speed measurement (a prefix of the workload), and how many times it is
/// repeated (the fastest run counts: the machine may be busy with other work).
const SPEED_SAMPLES: usize = 100_000;
const SPEED_RUNS: usize = 3;

fn errors(work: &[Sample], ideals: &[f64], eval: impl Fn(&Sample) -> f64) -> Errs {
    let vals: Vec<f64> = work.iter().map(&eval).collect();
    let part = &work[..work.len().min(SPEED_SAMPLES)];
    let secs = (0..SPEED_RUNS)
        .map(|_| {
            let start = Instant::now();
            let acc: f64 = part.iter().map(&eval).sum();
            std::hint::black_box(acc);
            start.elapsed().as_secs_f64() / part.len().max(1) as f64
        })
        .fold(f64::INFINITY, f64::min);
    let mut e = Errs {
        abs: Acc::default(),
        worst: (0, 0.0),
        rel: 0.0,
        secs,
    };
    for ((s, &v), &id) in work.iter().zip(&vals).zip(ideals) {
        // v is in LSB already; the same expression as `sim::sample_err`.
        let err = (v - id * FULL).abs();
        if e.abs.add(err) {
            e.worst = (
                s.exp(),
                cos_gamma(s).map_or(90.0, |c| c.acos().to_degrees()),
            );
        }
        if id >= 0.5 {
            e.rel = e.rel.max((v / FULL - id).abs() / id);
        }
    }
    e
}

fn max_rise(values: impl Iterator<Item = f64>) -> f64 {
    let mut prev = f64::INFINITY;
    let mut rise = 0f64;
    for v in values {
        rise = rise.max(v - prev);
        prev = v;
    }
    rise
}

fn row(name: String, ops: &Ops, est: Option<Estimate>, e: &Errs, rise: f64) -> Row {
    Row {
        name,
        max_abs_lsb: e.abs.max(),
        worst_n: e.worst.0,
        worst_gamma_deg: e.worst.1,
        mean_abs_lsb: e.abs.mean(),
        max_rel_epicentre: e.rel,
        max_rise_lsb: rise,
        multipliers: ops.multipliers(),
        adders: ops.adders(),
        dividers: ops.dividers(),
        square_roots: ops.square_roots(),
        rom_bits: ops.rom_bits(),
        estimate: est,
        model_samples_per_s: 1.0 / e.secs.max(1e-12),
        note: ops.note.to_string(),
    }
}

/// The devices of the table: each coefficient source in the angle and cosine modes
/// (`law` exists only in the angle variable), default widths otherwise.
pub fn devices() -> Result<Vec<Device>, crate::Error> {
    let mut v = Vec::new();
    for arg in [ArgMode::Angle, ArgMode::Cosine] {
        for coef in Source::ALL {
            if coef == Source::Law && arg == ArgMode::Cosine {
                continue;
            }
            let cfg = Config {
                arg,
                coef,
                ..Config::default()
            };
            v.push(cfg);
        }
    }
    v.into_par_iter()
        .map(|cfg| Design::new(&cfg).map(Device::new))
        .collect()
}

/// The method table on the highlight workload.
pub fn method_rows(work: &[Sample], ns: &[u32], sweep: usize, devices: &[Device]) -> Vec<Row> {
    let ideals: Vec<f64> = work.iter().map(ideal).collect();
    let methods = Method::all();
    // Fit every per-n table before timing anything.
    methods.par_iter().for_each(|m| {
        ns.par_iter().for_each(|&n| m.prepare(n));
    });
    let mut rows = Vec::new();
    let period = PERIOD_NS;
    let part = Part::default();
    // The device whose datapath the single minimax quadratic shares.
    let angle_cheb = devices
        .iter()
        .find(|d| d.design.cfg.arg == ArgMode::Angle && d.design.cfg.coef == Source::Cheb);
    for m in &methods {
        let e = errors(work, &ideals, |s| m.eval_sample(s) * FULL);
        let rise = ns
            .iter()
            .map(|&n| {
                max_rise(
                    sweep_angles(n, sweep)
                        .into_iter()
                        .map(|x| m.eval_x(x, n) * FULL),
                )
            })
            .fold(0.0, f64::max);
        let ops = m.ops();
        let est = match (m.kind, angle_cheb) {
            (Kind::MinimaxQuad, Some(d)) => Some(d.estimate(period, part)),
            _ => ops.estimate(period, part),
        };
        rows.push(row(m.name(), &ops, est, &e, rise));
    }
    for d in devices {
        let full = d.design.fmt.full_scale();
        let e = errors(work, &ideals, |s| d.eval_code(s) as f64 * FULL / full);
        let rise = ns
            .iter()
            .map(|&n| {
                max_rise(
                    sweep_angles(n, sweep)
                        .into_iter()
                        .map(|x| d.eval_code(&plane_sample(x, n)) as f64),
                )
            })
            .fold(0.0, f64::max);
        let ops = d.ops();
        rows.push(row(
            d.name(),
            &ops,
            Some(d.estimate(period, part)),
            &e,
            rise,
        ));
    }
    rows
}

/// The device's cut per exponent (angle mode, the given device).
pub fn cut_rows(d: &Device, ns: &[u32], sweep: usize) -> Vec<CutRow> {
    ns.iter()
        .map(|&n| {
            let e = &d.design.rom.entries[n as usize - 1];
            let var = d.design.cfg.arg.variable();
            let to_deg = |x: f64| match var {
                Variable::Angle => x.to_degrees(),
                Variable::Cosine => (1.0 - x).acos().to_degrees(),
            };
            let q = e.quadratic();
            let inside = coeffs::max_abs_err(var, n, &q, 0.0, e.x_end) * FULL;
            let whole = (coeffs::max_abs_err(var, n, &q, 0.0, e.x_cut)
                .max(coeffs::target(var, n, e.x_cut)))
                * FULL;
            let over: Vec<f64> = sweep_angles(n, sweep)
                .into_iter()
                .filter(|&x| {
                    let s = plane_sample(x, n);
                    (d.eval_code(&s) as f64 - ideal(&s) * FULL).abs() > 1.0
                })
                .collect();
            CutRow {
                n,
                fit_end_deg: to_deg(e.x_end),
                cut_deg: to_deg(e.x_cut),
                ideal_at_cut_lsb: coeffs::target(var, n, e.x_cut) * FULL,
                max_inside_lsb: inside,
                max_whole_lsb: whole,
                over_1lsb_from_deg: over.first().map(|x| x.to_degrees()),
                over_1lsb_to_deg: over.last().map(|x| x.to_degrees()),
            }
        })
        .collect()
}

/// Max error of a design against ideal and against its algorithm on `work`, LSB of its
/// output scaled to 8 bits.
fn design_errors(d: &Design, work: &[Sample]) -> (f64, f64) {
    let full = d.fmt.full_scale();
    work.iter().fold((0f64, 0f64), |(a, b), s| {
        let tok = d.eval(&d.quantize_input(s));
        let e = crate::runs::sim::sample_err(d, s, tok.out, tok.flags);
        // Against the algorithm: the widths' error, without the cut's step where the
        // quantised argument crossed the cut (as `sim` reports it).
        let q = e.widths_err().map_or(0.0, f64::abs);
        (
            a.max(e.vs_ideal.abs() * FULL / full),
            b.max(q * FULL / full),
        )
    })
}

/// The widths the width sweep varies, in the order of its table and figure.
const WIDTH_PARAMS: [Param; 4] = [Param::WX, Param::WCoef, Param::WIn, Param::WD];

/// The width sweep: one parameter at a time from the default configuration.
pub fn width_sweep(work: &[Sample], widths: &[u32]) -> (Vec<WidthPoint>, usize) {
    let mut points: Vec<(Param, ArgMode, u32)> = Vec::new();
    for arg in [ArgMode::Angle, ArgMode::Cosine] {
        for &w in widths {
            for p in WIDTH_PARAMS {
                points.push((p, arg, w));
            }
        }
    }
    let out: Vec<Option<WidthPoint>> = points
        .into_par_iter()
        .map(|(param, arg, w)| {
            let mut cfg = Config {
                arg,
                ..Config::default()
            };
            param
                .set_int(&mut cfg, w)
                .expect("the width sweep varies widths");
            let d = Design::new(&cfg).ok()?;
            let (vi, va) = design_errors(&d, work);
            Some(WidthPoint {
                param: param.name(),
                arg,
                width: w,
                max_vs_ideal_lsb: vi,
                max_vs_algorithm_lsb: va,
            })
        })
        .collect();
    let rejected = out.iter().filter(|p| p.is_none()).count();
    (out.into_iter().flatten().collect(), rejected)
}

/// The error-against-angle panels: ideal, the device in both modes, and their errors.
fn angle_panels(devices: &[Device]) -> Vec<Panel> {
    let pick = |arg: ArgMode| {
        devices
            .iter()
            .find(|d| d.design.cfg.arg == arg && d.design.cfg.coef == Source::ChebC1)
    };
    let (Some(da), Some(dc)) = (pick(ArgMode::Angle), pick(ArgMode::Cosine)) else {
        return Vec::new();
    };
    SHOW_NS
        .iter()
        .map(|&n| {
            let top = FRAC_PI_2.min(5.0 / f64::from(n).sqrt());
            let xs: Vec<f64> = (0..=600).map(|i| top * i as f64 / 600.0).collect();
            let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
                xs.iter().map(|&x| (x.to_degrees(), f(x))).collect()
            };
            let id = |x: f64| ideal(&plane_sample(x, n)) * FULL;
            let dev = |d: &Device, x: f64| d.eval_code(&plane_sample(x, n)) as f64;
            let e = &da.design.rom.entries[n as usize - 1];
            Panel {
                title: format!("n = {n}"),
                x_label: "angle gamma (degrees)".into(),
                y_label: "8-bit LSB".into(),
                x_range: (0.0, top.to_degrees()),
                y_range: (-70.0, 265.0),
                series: vec![
                    Series {
                        name: "ideal 255 cos^n".into(),
                        points: curve(&id),
                        color: plot::BLACK_RGB,
                        style: Style::Line,
                    },
                    Series {
                        name: "device (angle, cheb-c1)".into(),
                        points: curve(&|x| dev(da, x)),
                        color: PALETTE[0],
                        style: Style::Line,
                    },
                    Series {
                        name: "device (cosine, cheb-c1)".into(),
                        points: curve(&|x| dev(dc, x)),
                        color: PALETTE[2],
                        style: Style::Dashed,
                    },
                    Series {
                        name: "error, angle".into(),
                        points: curve(&|x| dev(da, x) - id(x)),
                        color: PALETTE[1],
                        style: Style::Line,
                    },
                    Series {
                        name: "error, cosine".into(),
                        points: curve(&|x| dev(dc, x) - id(x)),
                        color: PALETTE[3],
                        style: Style::Dashed,
                    },
                ],
                vlines: vec![
                    (e.x_end.to_degrees(), "b(n)".into()),
                    (e.x_cut.to_degrees(), "cut".into()),
                ],
                ..Panel::default()
            }
        })
        .collect()
}

/// Builds the whole report.
pub fn build(opts: &Options) -> Result<Report, ReportError> {
    let start = Instant::now();
    let devices = devices()?;
    let work = highlight_workload(&opts.ns, opts.near, opts.far, opts.seed);
    let rows = method_rows(&work, &opts.ns, opts.sweep, &devices);
    let default = devices
        .iter()
        .find(|d| d.design.cfg == Config::default())
        .expect("the default configuration is among the devices");
    let cut = cut_rows(
        default,
        &[1, 2, 8, 32, 128, 512, 1000],
        opts.sweep.max(2048),
    );
    let wwork = highlight_workload(
        &opts.width_ns,
        opts.width_near,
        opts.width_near / 4,
        opts.seed + 1,
    );
    let (widths, widths_rejected) = width_sweep(&wwork, &opts.widths);
    let mut ropts = render::Options::new(render::Scene::Sphere, SHOW_NS.to_vec());
    ropts.size = opts.scene_size;
    let r = render::render(&default.design, &ropts)?;
    let strip_png = render::strip(&r)?.png().map_err(|msg| DrawError {
        what: "scene strip".into(),
        msg,
    })?;
    Ok(Report {
        options: opts.clone(),
        samples: work.len(),
        rows,
        cut,
        widths,
        widths_rejected,
        scene: r.shots.into_iter().map(|s| s.summary).collect(),
        period_ns: PERIOD_NS,
        elapsed_s: start.elapsed().as_secs_f64(),
        angle_panels: angle_panels(&devices),
        strip_png,
    })
}

fn workload_text(o: &Options, samples: usize) -> String {
    let ns = if o.ns.len() == N_MAX as usize {
        format!("every n in 1..={N_MAX}")
    } else {
        format!("n in {:?}", o.ns)
    };
    format!(
        "highlight workload: {ns}, {} + {} Blinn samples each (gamma over [0, min(90 deg, 6/sqrt(n))] and over [0, 90 deg]), seed {}: {samples} samples",
        o.near, o.far, o.seed
    )
}

fn footnote(o: &Options, what: &str) -> String {
    format!("{what} | regenerate: {}", o.command)
}

/// The three figures.
pub fn figures(r: &Report) -> Vec<(&'static str, Figure)> {
    let o = &r.options;
    let mut figs = Vec::new();
    if !r.angle_panels.is_empty() {
        figs.push((
            "error_vs_angle",
            Figure {
                caption:
                    "Device output and error against angle (bit-true, default widths, 8-bit output)"
                        .into(),
                footnote: footnote(
                    o,
                    "plane sweep N = (0,0,1), H = (sin g, 0, cos g), 601 angles per n",
                ),
                grid: (2, 2),
                size: (1100, 820),
                panels: r.angle_panels.clone(),
            },
        ));
    }
    let mut series = Vec::new();
    let mut series_q = Vec::new();
    let mut k = 0;
    for arg in [ArgMode::Angle, ArgMode::Cosine] {
        for p in WIDTH_PARAMS.map(Param::name) {
            let pts: Vec<&WidthPoint> = r
                .widths
                .iter()
                .filter(|w| w.param == p && w.arg == arg)
                .collect();
            if pts.is_empty() {
                continue;
            }
            let style = if arg == ArgMode::Angle {
                Style::Line
            } else {
                Style::Dashed
            };
            series.push(Series {
                name: format!("{p} ({arg})"),
                points: pts
                    .iter()
                    .map(|w| (f64::from(w.width), w.max_vs_ideal_lsb.max(0.05)))
                    .collect(),
                color: PALETTE[k % 4],
                style: style.clone(),
            });
            series_q.push(Series {
                name: format!("{p} ({arg})"),
                points: pts
                    .iter()
                    .map(|w| (f64::from(w.width), w.max_vs_algorithm_lsb.max(0.05)))
                    .collect(),
                color: PALETTE[k % 4],
                style,
            });
            k += 1;
        }
    }
    let wdesc = format!(
        "bit-true model, one width changed at a time from the defaults (cheb-c1); n in {:?}, {} + {} samples each",
        o.width_ns,
        o.width_near,
        o.width_near / 4
    );
    figs.push((
        "error_vs_width",
        Figure {
            caption: "Max error against width (8-bit output)".into(),
            footnote: footnote(o, &wdesc),
            grid: (1, 2),
            size: (1200, 560),
            panels: vec![
                Panel {
                    title: "against ideal cos^n".into(),
                    x_label: "width (bits)".into(),
                    y_label: "max |error| (LSB)".into(),
                    x_range: (7.5, 24.5),
                    y_range: (0.05, 400.0),
                    log_y: true,
                    series,
                    ..Panel::default()
                },
                Panel {
                    title: "against the unquantised algorithm (quantisation alone)".into(),
                    x_label: "width (bits)".into(),
                    y_label: "max |error| (LSB)".into(),
                    x_range: (7.5, 24.5),
                    y_range: (0.05, 400.0),
                    log_y: true,
                    series: series_q,
                    ..Panel::default()
                },
            ],
        },
    ));
    // Area against error, with the Pareto front.
    let pts: Vec<(&Row, f64, f64)> = r
        .rows
        .iter()
        .filter_map(|row| {
            row.estimate
                .map(|e| (row, row.max_abs_lsb.max(0.001), e.cost.ge))
        })
        .collect();
    let mut front: Vec<(f64, f64)> = Vec::new();
    let mut sorted = pts.clone();
    sorted.sort_by(|a, b| a.2.total_cmp(&b.2));
    let mut best = f64::INFINITY;
    for &(_, e, a) in &sorted {
        if e < best {
            best = e;
            front.push((e, a));
        }
    }
    let (amin, amax) = pts.iter().fold((f64::INFINITY, 0f64), |(lo, hi), p| {
        (lo.min(p.2), hi.max(p.2))
    });
    figs.push((
        "area_vs_error",
        Figure {
            caption: "Area against max error over the whole highlight, with the Pareto front"
                .into(),
            footnote: footnote(
                o,
                &format!(
                    "{}; areas: cost model (NAND2 GE, ROMs included), dot product excluded",
                    workload_text(o, r.samples)
                ),
            ),
            grid: (1, 1),
            size: (1100, 720),
            panels: vec![Panel {
                title: String::new(),
                x_label: "max |error| over the whole highlight (8-bit LSB)".into(),
                y_label: "area (GE)".into(),
                x_range: (0.001, 300.0),
                y_range: ((amin / 2.0).max(1.0), amax * 3.0),
                log_x: true,
                log_y: true,
                series: vec![
                    Series {
                        name: "Pareto front".into(),
                        points: front,
                        color: PALETTE[1],
                        style: Style::Dashed,
                    },
                    Series {
                        name: String::new(),
                        points: pts.iter().map(|p| (p.1, p.2)).collect(),
                        color: PALETTE[0],
                        style: Style::Labelled(
                            pts.iter().map(|p| format!(" {}", p.0.name)).collect(),
                        ),
                    },
                ],
                vlines: vec![(1.0, "1 LSB".into())],
            }],
        },
    ));
    figs
}

fn fmt_opt<T>(v: Option<T>, f: impl Fn(T) -> String) -> String {
    v.map_or("-".into(), f)
}

/// The method table in Markdown.
pub fn method_table(rows: &[Row]) -> String {
    let mut t = String::from(
        "| method | max abs err (LSB) | worst at (n, gamma) | max rel err, epicentre | monotone | mul | add | div | sqrt | ROM bits | area (GE) | iCE40 LUT4 / BRAM | latency (cycles) | model speed (Msample/s) |\n\
         |---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let mono = if r.max_rise_lsb <= 1e-9 {
            "yes".to_string()
        } else {
            format!("no (rises {:.2} LSB)", r.max_rise_lsb)
        };
        let hw = r.estimate.is_some();
        let cnt = |v: usize| if hw { v.to_string() } else { "-".into() };
        let _ = writeln!(
            t,
            "| {} | {:.3} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            r.name,
            r.max_abs_lsb,
            if r.max_abs_lsb > 0.0 {
                format!("{}, {:.2}°", r.worst_n, r.worst_gamma_deg)
            } else {
                "-".into()
            },
            r.max_rel_epicentre,
            mono,
            cnt(r.multipliers),
            cnt(r.adders),
            cnt(r.dividers),
            cnt(r.square_roots),
            if hw {
                r.rom_bits.to_string()
            } else {
                "-".into()
            },
            fmt_opt(r.estimate, |e| format!("{:.0}", e.cost.ge)),
            fmt_opt(r.estimate, |e| format!(
                "{:.0} / {:.0}",
                e.cost.lut4, e.cost.bram
            )),
            fmt_opt(r.estimate, |e| e.latency_cycles.to_string()),
            r.model_samples_per_s / 1e6,
        );
    }
    t
}

/// The device's cut in Markdown.
pub fn cut_table(rows: &[CutRow]) -> String {
    let mut t = String::from(
        "| n | b(n) | cut | 255 cos^n at the cut | max err in [0, b(n)] | max err, whole highlight | device > 1 LSB off: first and last angle |\n\
         |---:|---:|---:|---:|---:|---:|---|\n",
    );
    for c in rows {
        let band = match (c.over_1lsb_from_deg, c.over_1lsb_to_deg) {
            (Some(a), Some(b)) => format!("{a:.2}°, {b:.2}°"),
            _ => "nowhere".into(),
        };
        let _ = writeln!(
            t,
            "| {} | {:.2}° | {:.2}° | {:.1} LSB | {:.2} LSB | {:.1} LSB | {} |",
            c.n,
            c.fit_end_deg,
            c.cut_deg,
            c.ideal_at_cut_lsb,
            c.max_inside_lsb,
            c.max_whole_lsb,
            band
        );
    }
    t
}

/// The scene's pixel counts in Markdown.
pub fn scene_table(s: &[render::Summary]) -> String {
    let mut t = String::from(
        "| n | object pixels | highlight pixels (ideal >= 0.5 LSB) | max diff (LSB) | pixels > 1 LSB off | cut while visible (ideal >= 1 LSB, device 0) | CIEDE2000 max / mean | pixels with dE00 > 1 |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for x in s {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} ({:.1} %) | {} | {:.1} / {:.3} | {:.1} % |",
            x.n,
            x.pixels,
            x.highlight_pixels,
            x.image_max_abs_lsb,
            x.image_pixels_over_1lsb,
            100.0 * x.image_share_over_1lsb,
            x.cut_while_visible_pixels,
            x.ciede2000_max,
            x.ciede2000_mean,
            100.0 * x.ciede2000_share_over_1
        );
    }
    t
}

/// The verdict on the paper's claim, with the numbers.
pub fn verdict(r: &Report) -> String {
    let dev = r.rows.iter().find(|x| x.name == "device-angle-cheb-c1");
    let inside = r.cut.iter().map(|c| c.max_inside_lsb).fold(0.0, f64::max);
    let whole = r.cut.iter().map(|c| c.max_whole_lsb).fold(0.0, f64::max);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "**No, not over the whole highlight.** Inside the fit interval `[0, b(n)]` the paper's quadratic \
         stays within its 2 % relative tolerance, which is at most {inside:.1} LSB of an 8-bit output \
         (n in the cut table). But `b(n)` is not where the highlight ends: past it the parabola keeps \
         falling, crosses zero at the cut while `cos^n` is still about {:.0} LSB (0.23 of full scale), and the \
         device outputs 0 from there on. The worst error over the whole highlight is {whole:.1} LSB for the \
         algorithm and {:.1} LSB for the bit-true device on the highlight workload.",
        r.cut.iter().map(|c| c.ideal_at_cut_lsb).fold(0.0, f64::max),
        dev.map_or(f64::NAN, |d| d.max_abs_lsb),
    );
    if let (Some(a), Some(b)) = (r.scene.first(), r.scene.last()) {
        let _ = writeln!(
            t,
            "\nIn the sphere scene ({} px square, orthographic, light at 35° off the view axis) \
             the cut shows as a hard-edged ring: at n = {} it leaves {} of {} object pixels more than 1 LSB off \
             (max {} LSB, CIEDE2000 up to {:.1}, where 1 is one just-noticeable difference), at n = {} still {} pixels \
             (max {} LSB, CIEDE2000 up to {:.1}). A difference of 20 in CIEDE2000 is plainly visible.",
            r.options.scene_size,
            a.n,
            a.image_pixels_over_1lsb,
            a.pixels,
            a.image_max_abs_lsb,
            a.ciede2000_max,
            b.n,
            b.image_pixels_over_1lsb,
            b.image_max_abs_lsb,
            b.ciede2000_max
        );
    }
    t
}

/// `report.md`.
pub fn markdown(r: &Report) -> String {
    let o = &r.options;
    let mut t = String::new();
    let _ = writeln!(t, "# chebrdf report\n");
    let _ = writeln!(
        t,
        "Regenerate: `{}` ({:.0} s on this machine). Workload of the method table: {}. \
         Errors are `|output - 255 cos^n|` in 8-bit LSB, `cos^n` of the float vectors; the device rows are \
         bit-true (default widths: w_in 20, w_d 24, w_x 16 angle / 22 cosine, w_coef 16, w_out 8).\n",
        o.command,
        r.elapsed_s,
        workload_text(o, r.samples)
    );
    let _ = writeln!(t, "## Is there a visual difference?\n\n{}", verdict(r));
    let _ = writeln!(
        t,
        "### Where the device's error is (default device: angle, cheb-c1)\n"
    );
    let _ = writeln!(
        t,
        "Algorithm-level figures (unquantised coefficients, exact arccos) from the coefficient table; the \
         band is the bit-true device on the plane sweep.\n\n{}",
        cut_table(&r.cut)
    );
    let _ = writeln!(
        t,
        "### The sphere scene\n\nSphere, {} px, default device, Blinn, `ks = 1`; reference = ideal `cos^n`. \
         Regenerate the images: `chebrdf render --scene sphere --n 8,32,128,512 --out DIR`.\n\n{}\n\
         ![sphere strip: ideal, device, difference](sphere_strip.png)\n",
        o.scene_size,
        scene_table(&r.scene)
    );
    let _ = writeln!(
        t,
        "## Methods\n\nEvery method on the highlight workload. Float models are unquantised (their hardware \
         adds up to 0.5 LSB of output rounding); tables store rounded entries. Monotone: output non-increasing \
         in the angle on the plane sweep ({} + {} angles per n, every n of the workload). Areas: the cost \
         model's primitives at nominal 16-bit widths (device rows: the design-level estimate), the common N.H \
         dot product left out, pipelined to {:.1} ns of logic per cycle (40 MHz on the iCE40 HX8K). Model \
         speed: samples per second of the software model, one thread, the fastest of 3 runs over the first 100 000 samples of the workload.\n\n{}",
        o.sweep,
        o.sweep / 4,
        r.period_ns,
        method_table(&r.rows)
    );
    let _ = writeln!(t, "Notes:\n");
    for row in &r.rows {
        let _ = writeln!(t, "* `{}`: {}", row.name, row.note);
    }
    let _ = writeln!(
        t,
        "\n## Figures\n\n\
         ![error against angle](error_vs_angle.png)\n\n\
         Error against angle: plane sweep, n = 8, 32, 128, 512, both argument modes (cheb-c1). `{}`\n\n\
         ![error against width](error_vs_width.png)\n\n\
         Error against width: bit-true, one width at a time from the defaults, {} rejected configurations \
         left out (a width too narrow for a format). `{}`\n\n\
         ![area against error](area_vs_error.png)\n\n\
         Area against max error with the Pareto front. `{}`\n",
        o.command, r.widths_rejected, o.command, o.command
    );
    t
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
    Ok(out)
}

/// Builds the report and writes `out` atomically.
pub fn run(opts: &Options, out: &Path) -> Result<Report, ReportError> {
    let r = build(opts)?;
    plot::write_dir(out, &files(&r)?, "report.md")?;
    Ok(r)
}
