//! The report's figures: error against angle (the plane sweep through the device in both
//! modes), error against width, area against error and error by band of n, as [`Figure`]s drawn to SVG and PNG
//! by the caller.

use super::markdown::workload_text;
use super::workload::{WIDTH_PARAMS, plane_sample};
use super::{BANDS, BandErr, Options, Report, Row, SHOW_NS, WidthPoint};
use crate::device::coeffs::Source;
use crate::device::config::ArgMode;
use crate::device::param::Param;
use crate::io::plot::{self, Figure, PALETTE, Panel, Series, Style};
use crate::models::ideal::ideal;
use crate::study::methods::{Device, FULL};
use std::f64::consts::FRAC_PI_2;

/// The error-against-angle panels: ideal, the device in both modes, and their errors.
pub(super) fn angle_panels(devices: &[Device]) -> Vec<Panel> {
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
            let rom = &da.design.back.paper().expect("the angle-mode device").rom;
            let e = &rom.entries[n as usize - 1];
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

fn footnote(o: &Options, what: &str) -> String {
    format!("{what} | regenerate: {}", o.command)
}

/// The four figures.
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
    let front = staircase(&pts.iter().map(|p| (p.1, p.2)).collect::<Vec<_>>());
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
                        name: "Pareto front (least area for a given max error)".into(),
                        points: front,
                        color: PALETTE[1],
                        style: Style::Line,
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
    figs.push(("error_by_band", band_figure(r)));
    figs
}

/// The Pareto front of `(error, area)` points as a staircase: for a tolerated error `x`,
/// the least area of a design at or below `x`. It is a step function (constant between the
/// front's designs, dropping at each), so it is drawn as one: a straight segment between two
/// designs would read as designs in between that do not exist. The steps run from the
/// panel's right edge (error 300) to the most accurate design, then up.
fn staircase(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = pts.to_vec();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for &(e, a) in &sorted {
        if front.last().is_none_or(|l| e < l.0) {
            front.push((e, a));
        }
    }
    let mut out = Vec::new();
    if let Some(&(e0, a0)) = front.first() {
        out.push((300.0f64.max(e0), a0));
    }
    for w in front.windows(2) {
        out.push((w[0].0, w[0].1));
        out.push((w[0].0, w[1].1));
    }
    if let Some(&(e, a)) = front.last() {
        out.push((e, a));
        out.push((e, a * 1e3));
    }
    out
}

/// Every method's max error per band of n: the float methods on the left, the devices
/// (bit-true, and dashed with float inputs through their algorithm) on the right.
fn band_figure(r: &Report) -> Figure {
    let xs: Vec<f64> = (1..=BANDS.len()).map(|k| k as f64).collect();
    let pts = |b: &[BandErr]| -> Vec<(f64, f64)> {
        xs.iter()
            .zip(b)
            .filter_map(|(&x, b)| b.max_abs_lsb.map(|e| (x, e.max(0.001))))
            .collect()
    };
    let (mut methods, mut devices) = (Vec::new(), Vec::new());
    for (k, row) in r.rows.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let style = if k < PALETTE.len() {
            Style::Line
        } else {
            Style::Dashed
        };
        match &row.algorithm {
            None => methods.push(Series {
                name: row.name.clone(),
                points: pts(&row.bands),
                color,
                style,
            }),
            Some(a) => {
                let color = PALETTE[devices.len() / 2 % PALETTE.len()];
                devices.push(Series {
                    name: row.name.clone(),
                    points: pts(&row.bands),
                    color,
                    style: Style::Line,
                });
                devices.push(Series {
                    name: format!("{} (float inputs)", row.name),
                    points: pts(&a.bands),
                    color,
                    style: Style::Dashed,
                });
            }
        }
    }
    let bands: Vec<String> = BANDS
        .iter()
        .enumerate()
        .map(|(k, (lo, hi))| format!("{} = n {lo}-{hi}", k + 1))
        .collect();
    let panel = |title: &str, series| Panel {
        title: title.into(),
        x_label: format!("band of n ({})", bands.join(", ")),
        y_label: "max |error| (8-bit LSB)".into(),
        x_range: (0.8, BANDS.len() as f64 + 1.6),
        y_range: (0.001, 300.0),
        log_y: true,
        series,
        ..Panel::default()
    };
    Figure {
        caption: "Max error per band of n, every method".into(),
        footnote: footnote(&r.options, &workload_text(&r.options, r.samples)),
        grid: (1, 2),
        size: (1400, 640),
        panels: vec![panel("float methods", methods), panel("devices", devices)],
    }
}
