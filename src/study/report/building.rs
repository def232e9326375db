//! Building a report: the measurements (each method's errors and speed, the device around
//! its cut, the width sweep) on the workloads of `workload.rs`, and [`build`], which runs
//! them all and renders the scene.

use super::figures::angle_panels;
use super::workload::{WIDTH_PARAMS, highlight_workload, plane_sample, sweep_angles};
use super::{
    AlgorithmErr, BANDS, BandErr, CutRow, Options, PERIOD_NS, Report, ReportError, Row, SHOW_NS,
    WidthPoint,
};
use crate::cost::Part;
use crate::device::coeffs::{self, Source, Variable};
use crate::device::config::{ArgMode, Config};
use crate::device::design::Design;
use crate::device::param::Param;
use crate::device::units::Back;
use crate::inputs::workload::Sample;
use crate::io::plot::DrawError;
use crate::models::ideal::{algorithm, cos_gamma, ideal};
use crate::runs::metrics::Acc;
use crate::study::methods::{Device, Estimate, FULL, Kind, Method, Ops};
use crate::study::render;
use rayon::prelude::*;
use std::time::Instant;

/// Error statistics of one model over the workload.
struct Errs {
    abs: Acc,
    worst: (u32, f64),
    rel: f64,
    secs: f64,
    /// Per band of [`BANDS`]: the max error and its n.
    bands: [Option<(f64, u32)>; BANDS.len()],
}

impl Errs {
    fn bands(&self) -> Vec<BandErr> {
        BANDS
            .iter()
            .zip(&self.bands)
            .map(|(&(n_lo, n_hi), b)| BandErr {
                n_lo,
                n_hi,
                max_abs_lsb: b.map(|b| b.0),
                worst_n: b.map(|b| b.1),
            })
            .collect()
    }
}

/// Samples of the speed measurement (a prefix of the workload), and how many times it is
/// repeated (the fastest run counts: the machine may be busy with other work).
const SPEED_SAMPLES: usize = 100_000;
const SPEED_RUNS: usize = 3;

fn errors(work: &[Sample], ideals: &[f64], eval: impl Fn(&Sample) -> f64) -> Errs {
    let mut e = accuracy(work, ideals, &eval);
    let part = &work[..work.len().min(SPEED_SAMPLES)];
    e.secs = (0..SPEED_RUNS)
        .map(|_| {
            let start = Instant::now();
            let acc: f64 = part.iter().map(&eval).sum();
            std::hint::black_box(acc);
            start.elapsed().as_secs_f64() / part.len().max(1) as f64
        })
        .fold(f64::INFINITY, f64::min);
    e
}

/// The error figures of `eval` on `work` (no timing).
fn accuracy(work: &[Sample], ideals: &[f64], eval: &impl Fn(&Sample) -> f64) -> Errs {
    let vals: Vec<f64> = work.iter().map(eval).collect();
    let mut e = Errs {
        abs: Acc::default(),
        worst: (0, 0.0),
        rel: 0.0,
        secs: 0.0,
        bands: [None; BANDS.len()],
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
        let n = s.exp();
        if let Some(k) = BANDS.iter().position(|&(lo, hi)| (lo..=hi).contains(&n)) {
            match &mut e.bands[k] {
                Some(b) if b.0 >= err => {}
                b => *b = Some((err, n)),
            }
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

/// The largest [`max_rise`] over the exponents `ns`, each along its sweep of angles:
/// `value(x, n)` the method's (or the device's) output at angle `x`.
fn worst_rise(ns: &[u32], sweep: usize, value: impl Fn(f64, u32) -> f64) -> f64 {
    ns.iter()
        .map(|&n| max_rise(sweep_angles(n, sweep).into_iter().map(|x| value(x, n))))
        .fold(0.0, f64::max)
}

fn row(name: String, ops: &Ops, est: Option<Estimate>, e: &Errs, rise: f64) -> Row {
    Row {
        name,
        max_abs_lsb: e.abs.max(),
        worst_n: e.worst.0,
        worst_gamma_deg: e.worst.1,
        mean_abs_lsb: e.abs.mean(),
        max_rel_epicentre: e.rel,
        bands: e.bands(),
        algorithm: None,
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
pub fn devices(target_mhz: Option<f64>, part: Part) -> Result<Vec<Device>, crate::Error> {
    let mut v = Vec::new();
    for arg in [ArgMode::Angle, ArgMode::Cosine] {
        for coef in Source::ALL {
            if coef == Source::Law && arg == ArgMode::Cosine {
                continue;
            }
            let cfg = Config {
                arg,
                coef,
                target_mhz,
                part: (part != Part::default()).then_some(part),
                ..Config::default()
            };
            v.push(cfg);
        }
    }
    // The second unit, at its defaults.
    v.push(Config {
        unit: crate::device::config::Unit::Explog,
        target_mhz,
        part: (part != Part::default()).then_some(part),
        ..Config::default()
    });
    v.into_par_iter()
        .map(|cfg| Design::new(&cfg).map(Device::new))
        .collect()
}

/// A unit's row of the side-by-side table: its method row's figures, the correctly rounded
/// share on the same workload, and the estimate of the whole unit.
fn unit_row(d: &Device, rows: &[Row], work: &[Sample]) -> super::UnitRow {
    let row = rows
        .iter()
        .find(|r| r.name == d.name())
        .expect("every device has a method row");
    let full = d.design.fmt.full_scale();
    let ok = work
        .iter()
        .filter(|s| d.eval_code(s) as f64 == (ideal(s) * full).round())
        .count();
    let e = crate::models::estimate::estimate(&d.design, d.design.cfg.part());
    super::UnitRow {
        unit: match d.design.back {
            Back::Paper(_) => "paper (angle, cheb-c1)".into(),
            Back::Explog(_) => "explog (exp2(n log2 c))".into(),
        },
        max_abs_lsb: row.max_abs_lsb,
        correctly_rounded: ok as f64 / work.len().max(1) as f64,
        max_rise_lsb: row.max_rise_lsb,
        cells: e.ice40.cells(),
        bram: e.ice40.bram,
        ge: e.ge,
        latency_cycles: e.latency_cycles,
        fmax_mhz: e.fmax_mhz,
        model_samples_per_s: row.model_samples_per_s,
    }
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
        let rise = worst_rise(ns, sweep, |x, n| m.eval_x(x, n) * FULL);
        let ops = m.ops();
        let est = match (m.kind, angle_cheb) {
            (Kind::MinimaxQuad | Kind::MinimaxQuadConcave, Some(d)) => {
                Some(d.estimate(period, part))
            }
            _ => ops.estimate(period, part),
        };
        rows.push(row(m.name(), &ops, est, &e, rise));
    }
    for d in devices {
        let full = d.design.fmt.full_scale();
        let e = errors(work, &ideals, |s| d.eval_code(s) as f64 * FULL / full);
        let rise = worst_rise(ns, sweep, |x, n| d.eval_code(&plane_sample(x, n)) as f64);
        let ops = d.ops();
        let mut r = row(d.name(), &ops, Some(d.estimate(period, part)), &e, rise);
        let a = accuracy(work, &ideals, &|s| algorithm(&d.design, s) * FULL);
        r.algorithm = Some(AlgorithmErr {
            max_abs_lsb: a.abs.max(),
            max_rel_epicentre: a.rel,
            bands: a.bands(),
        });
        rows.push(r);
    }
    rows
}

/// The device's cut per exponent (angle mode, the given device).
pub fn cut_rows(d: &Device, ns: &[u32], sweep: usize) -> Vec<CutRow> {
    ns.iter()
        .map(|&n| {
            let rom = &d.design.back.paper().expect("cut rows of a paper unit").rom;
            let e = &rom.entries[n as usize - 1];
            let var = d.design.cfg.arg.variable();
            let to_deg = |x: f64| match var {
                Variable::Angle => x.to_degrees(),
                Variable::Cosine => (1.0 - x).acos().to_degrees(),
            };
            let q = e.quadratic();
            let inside = coeffs::max_abs_err(var, n, &q, 0.0, e.x_end) * FULL;
            let rel_inside = (0..=4000)
                .map(|i| {
                    let x = e.x_end * f64::from(i) / 4000.0;
                    let g = coeffs::target(var, n, x);
                    (q.eval(x) - g).abs() / g
                })
                .fold(0.0, f64::max);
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
                max_rel_inside: rel_inside,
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

/// Builds the whole report.
pub fn build(opts: &Options) -> Result<Report, ReportError> {
    let start = Instant::now();
    let devices = devices(opts.target_mhz, opts.part)?;
    let work = highlight_workload(&opts.ns, opts.near, opts.far, opts.seed);
    let rows = method_rows(&work, &opts.ns, opts.sweep, &devices);
    let default = devices
        .iter()
        .find(|d| {
            // The default configuration, at the report's clock and part.
            Config {
                target_mhz: None,
                part: None,
                ..d.design.cfg.clone()
            } == Config::default()
        })
        .expect("the default configuration is among the devices");
    const CUT_NS: [u32; 8] = [1, 2, 4, 8, 32, 128, 512, 1000];
    let cut = cut_rows(default, &CUT_NS, opts.sweep.max(2048));
    let cheb = devices
        .iter()
        .find(|d| d.design.cfg.arg == ArgMode::Angle && d.design.cfg.coef == Source::Cheb)
        .expect("the angle cheb device is among the devices");
    let cut_cheb = cut_rows(cheb, &CUT_NS, opts.sweep.max(2048));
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
    let explog = devices
        .iter()
        .find(|d| d.design.back.explog().is_some())
        .expect("the explog unit is among the devices");
    let rx = render::render(&explog.design, &ropts)?;
    let explog_strip_png = render::strip(&rx)?.png().map_err(|msg| DrawError {
        what: "explog scene strip".into(),
        msg,
    })?;
    let units = [default, explog]
        .iter()
        .map(|d| unit_row(d, &rows, &work))
        .collect();
    Ok(Report {
        options: opts.clone(),
        samples: work.len(),
        rows,
        cut,
        cut_cheb,
        widths,
        widths_rejected,
        scene: r.shots.into_iter().map(|s| s.summary).collect(),
        units,
        explog_scene: rx.shots.into_iter().map(|s| s.summary).collect(),
        explog_strip_png,
        period_ns: PERIOD_NS,
        elapsed_s: start.elapsed().as_secs_f64(),
        angle_panels: angle_panels(&devices),
        strip_png,
    })
}
