//! Figures and images as bytes, and the one place that puts a directory of them on disk.
//!
//! * [`Figure`]: panels of line and point series, drawn by `plotters` to SVG
//!   ([`Figure::svg`]) and to PNG ([`Figure::png`]) from the same description. Text uses
//!   DejaVu Sans embedded in the binary (the `dejavu` crate), so a machine without fonts draws
//!   the same labels. Log axes are drawn as linear axes over `log10` of the data with
//!   labels `10^k`.
//! * [`Rgb`]: an 8-bit RGB image, its PNG encoding ([`Rgb::png`]) and captions drawn on it.
//! * [`write_dir`]: writes a set of files into a fresh temporary directory beside the
//!   destination and renames it into place, so a failed run never leaves a half-written
//!   output directory under the user's name.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A drawing failed (plotters' error, as text).
#[derive(Debug, thiserror::Error)]
#[error("drawing {what}: {msg}")]
pub struct DrawError {
    pub what: String,
    pub msg: String,
}

fn draw_err(what: &str) -> impl Fn(String) -> DrawError + '_ {
    move |msg| DrawError {
        what: what.to_string(),
        msg,
    }
}

/// Registers the embedded font once per process.
fn fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the crate; failure is a build bug.
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "invalid font")
            .expect("the embedded DejaVu Sans font parses");
    });
}

/// How a series is drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum Style {
    Line,
    /// A dashed line.
    Dashed,
    /// Filled circles.
    Points,
    /// Filled circles with a text label beside each.
    Labelled(Vec<String>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub color: (u8, u8, u8),
    pub style: Style,
}

/// One chart: axes, series, and vertical marker lines.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    /// `(x, label)` vertical dashed lines.
    pub vlines: Vec<(f64, String)>,
}

/// Panels on a grid, with a caption and a footnote (the workload and the command).
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub caption: String,
    pub footnote: String,
    pub grid: (usize, usize),
    pub size: (u32, u32),
    pub panels: Vec<Panel>,
}

/// A fixed palette, distinguishable in print.
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];
pub const BLACK_RGB: (u8, u8, u8) = (0, 0, 0);

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn tr(log: bool, v: f64) -> f64 {
    if log { v.max(1e-300).log10() } else { v }
}

fn axis_label(log: bool, v: f64) -> String {
    if log {
        let p = 10f64.powf(v);
        if (v - v.round()).abs() < 1e-9 {
            if (-3.0..=5.0).contains(&v.round()) {
                format!("{}", p)
            } else {
                format!("1e{}", v.round())
            }
        } else {
            String::new()
        }
    } else if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-2) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Where to put each point's label, as a pixel offset of the text's top-left corner from
/// the point: greedily, the first of a ring of candidate places (right, left, above, below,
/// then further out) whose box overlaps no label placed before it and no point; if every
/// place overlaps, the one overlapping least. Text boxes are estimated from the font size
/// (11 px DejaVu Sans: about 6.3 px a character, 13 px high).
fn place_labels(anchors: &[(i32, i32)], labels: &[&str]) -> Vec<(i32, i32)> {
    type Box4 = (i32, i32, i32, i32);
    let overlap = |a: Box4, b: Box4| -> i64 {
        let w = (a.2.min(b.2) - a.0.max(b.0)).max(0);
        let h = (a.3.min(b.3) - a.1.max(b.1)).max(0);
        i64::from(w) * i64::from(h)
    };
    let dots: Vec<Box4> = anchors
        .iter()
        .map(|&(x, y)| (x - 4, y - 4, x + 4, y + 4))
        .collect();
    let mut placed: Vec<Box4> = Vec::new();
    let mut out = Vec::new();
    for (&(x, y), l) in anchors.iter().zip(labels) {
        let w = (l.chars().count() as f64 * 6.3).ceil() as i32;
        let h = 13;
        let mut cands = Vec::new();
        for ring in 0..4 {
            let d = 10 * ring;
            cands.extend([
                (7, -h / 2 - d),
                (7, -h / 2 + d),
                (-w - 8, -h / 2 - d),
                (-w - 8, -h / 2 + d),
                (-w / 2, -h - 6 - d),
                (-w / 2, 6 + d),
            ]);
        }
        let cost = |&(dx, dy): &(i32, i32)| -> i64 {
            let b = (x + dx, y + dy, x + dx + w, y + dy + h);
            placed.iter().chain(&dots).map(|&o| overlap(b, o)).sum()
        };
        let best = cands
            .iter()
            .find(|c| cost(c) == 0)
            .or_else(|| cands.iter().min_by_key(|c| cost(c)))
            .copied()
            .expect("candidates");
        placed.push((x + best.0, y + best.1, x + best.0 + w, y + best.1 + h));
        out.push(best);
    }
    out
}

fn draw_panel<DB: DrawingBackend>(p: &Panel, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
    let (x0, x1) = (tr(p.log_x, p.x_range.0), tr(p.log_x, p.x_range.1));
    let (y0, y1) = (tr(p.log_y, p.y_range.0), tr(p.log_y, p.y_range.1));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 17))
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(58)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let (lx, ly) = (p.log_x, p.log_y);
    let fx = move |v: &f64| axis_label(lx, *v);
    let fy = move |v: &f64| axis_label(ly, *v);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .light_line_style(RGBColor(235, 235, 235));
    if lx {
        mesh.x_labels(((x1 - x0).ceil() as usize + 1).max(2));
    }
    if ly {
        mesh.y_labels(((y1 - y0).ceil() as usize + 1).max(2));
    }
    mesh.draw().map_err(|e| e.to_string())?;
    for (x, label) in &p.vlines {
        let x = tr(lx, *x);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x, y0), (x, y1)],
                4,
                4,
                RGBColor(90, 90, 90).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (x, y1 - 0.04 * (y1 - y0)),
                ("sans-serif", 12).into_font().color(&RGBColor(60, 60, 60)),
            )))
            .map_err(|e| e.to_string())?;
    }
    let mut legend = false;
    for s in &p.series {
        let c = rgb(s.color);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|(x, y)| {
                x.is_finite() && y.is_finite() && (!lx || *x > 0.0) && (!ly || *y > 0.0)
            })
            .map(|&(x, y)| (tr(lx, x), tr(ly, y)))
            .collect();
        let anno = match &s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| e.to_string())?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                .map_err(|e| e.to_string())?,
            Style::Points => chart
                .draw_series(pts.iter().map(|&q| Circle::new(q, 4, c.filled())))
                .map_err(|e| e.to_string())?,
            Style::Labelled(labels) => {
                let shown: Vec<((f64, f64), &String)> = s
                    .points
                    .iter()
                    .zip(labels)
                    .filter(|&(&(x, y), _)| {
                        x.is_finite() && y.is_finite() && (!lx || x > 0.0) && (!ly || y > 0.0)
                    })
                    .map(|(&(x, y), l)| ((tr(lx, x), tr(ly, y)), l))
                    .collect();
                let anchors: Vec<(i32, i32)> =
                    shown.iter().map(|(q, _)| chart.backend_coord(q)).collect();
                let offsets = place_labels(
                    &anchors,
                    &shown.iter().map(|(_, l)| l.as_str()).collect::<Vec<_>>(),
                );
                chart
                    .draw_series(shown.iter().zip(offsets).map(|(&(q, l), off)| {
                        EmptyElement::at(q)
                            + Text::new(
                                l.clone(),
                                off,
                                ("sans-serif", 11).into_font().color(&RGBColor(40, 40, 40)),
                            )
                    }))
                    .map_err(|e| e.to_string())?;
                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, 4, c.filled())))
                    .map_err(|e| e.to_string())?
            }
        };
        if !s.name.is_empty() {
            legend = true;
            anno.label(s.name.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
            });
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(f: &Figure, root: DrawingArea<DB, Shift>) -> Result<(), String> {
    fonts();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(&f.caption, ("sans-serif", 20))
        .map_err(|e| e.to_string())?;
    let (body, foot) = root.split_vertically(f.size.1 as i32 - 60);
    // One line per ` | `-separated part, so a long workload description stays readable.
    for (k, line) in f.footnote.split(" | ").enumerate() {
        foot.draw_text(
            line,
            &("sans-serif", 12)
                .into_font()
                .color(&RGBColor(70, 70, 70))
                .into_text_style(&foot),
            (10, 5 + 17 * k as i32),
        )
        .map_err(|e| e.to_string())?;
    }
    for (p, area) in f.panels.iter().zip(body.split_evenly(f.grid)) {
        draw_panel(p, &area)?;
    }
    root.present().map_err(|e| e.to_string())
}

impl Figure {
    /// The figure as an SVG document.
    pub fn svg(&self) -> Result<Vec<u8>, DrawError> {
        let mut s = String::new();
        draw_figure(
            self,
            SVGBackend::with_string(&mut s, self.size).into_drawing_area(),
        )
        .map_err(draw_err(&self.caption))?;
        Ok(s.into_bytes())
    }

    /// The figure as a PNG image.
    pub fn png(&self) -> Result<Vec<u8>, DrawError> {
        let (w, h) = self.size;
        let mut img = Rgb::new(w, h, (255, 255, 255));
        draw_figure(
            self,
            BitMapBackend::with_buffer(&mut img.data, (w, h)).into_drawing_area(),
        )
        .map_err(draw_err(&self.caption))?;
        img.png().map_err(draw_err(&self.caption))
    }
}

/// An 8-bit RGB image, row-major, top row first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl Rgb {
    pub fn new(width: u32, height: u32, fill: (u8, u8, u8)) -> Rgb {
        let mut data = Vec::with_capacity((width * height * 3) as usize);
        for _ in 0..width * height {
            data.extend([fill.0, fill.1, fill.2]);
        }
        Rgb {
            width,
            height,
            data,
        }
    }

    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        let i = ((y * self.width + x) * 3) as usize;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    pub fn set(&mut self, x: u32, y: u32, c: [u8; 3]) {
        let i = ((y * self.width + x) * 3) as usize;
        self.data[i..i + 3].copy_from_slice(&c);
    }

    /// Copies `src` with its top-left corner at `(x, y)` (clipped).
    pub fn blit(&mut self, src: &Rgb, x: u32, y: u32) {
        for j in 0..src.height.min(self.height.saturating_sub(y)) {
            for i in 0..src.width.min(self.width.saturating_sub(x)) {
                self.set(x + i, y + j, src.get(i, j));
            }
        }
    }

    /// Draws `text` with its top-left corner at `(x, y)`.
    pub fn text(
        &mut self,
        text: &str,
        x: i32,
        y: i32,
        size: u32,
        color: (u8, u8, u8),
    ) -> Result<(), DrawError> {
        fonts();
        let (w, h) = (self.width, self.height);
        let root = BitMapBackend::with_buffer(&mut self.data, (w, h)).into_drawing_area();
        root.draw_text(
            text,
            &("sans-serif", size)
                .into_font()
                .color(&rgb(color))
                .into_text_style(&root),
            (x, y),
        )
        .and_then(|_| root.present())
        .map_err(|e| draw_err(text)(e.to_string()))
    }

    /// The PNG encoding (best compression: these images go into the repository).
    pub fn png(&self) -> Result<Vec<u8>, String> {
        use image::ImageEncoder;
        use image::codecs::png::{CompressionType, FilterType, PngEncoder};
        let mut out = Vec::new();
        PngEncoder::new_with_quality(&mut out, CompressionType::Best, FilterType::Adaptive)
            .write_image(
                &self.data,
                self.width,
                self.height,
                image::ExtendedColorType::Rgb8,
            )
            .map_err(|e| e.to_string())?;
        Ok(out)
    }
}

/// A perceptually ordered heat colour for `v` in `[0, 1]` (black, purple, red, orange,
/// yellow, white; an approximation of matplotlib's `inferno`).
pub fn heat(v: f64) -> [u8; 3] {
    const STOPS: [(f64, [f64; 3]); 6] = [
        (0.0, [0.0, 0.0, 4.0]),
        (0.2, [66.0, 10.0, 104.0]),
        (0.4, [147.0, 38.0, 103.0]),
        (0.6, [221.0, 81.0, 58.0]),
        (0.8, [252.0, 165.0, 10.0]),
        (1.0, [252.0, 255.0, 164.0]),
    ];
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let k = STOPS.iter().position(|s| s.0 >= v).unwrap_or(5).max(1);
    let (a, b) = (STOPS[k - 1], STOPS[k]);
    let t = (v - a.0) / (b.0 - a.0);
    std::array::from_fn(|i| (a.1[i] + t * (b.1[i] - a.1[i])).round() as u8)
}

/// Writes `files` (name, bytes) as the directory `dest`, atomically: into a temporary
/// directory beside it, then swapped in ([`crate::io::output::StagedDir`]). An existing `dest` is replaced only if it is empty
/// or holds `marker` (the output of an earlier run); anything else is refused, so a typo
/// never removes a user's directory. Names may contain `/` for subdirectories.
pub fn write_dir(dest: &Path, files: &[(String, Vec<u8>)], marker: &str) -> crate::Result<()> {
    use crate::Error;
    use std::io::Write;
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |e| Error::io(p, e)
    };
    if dest.exists() {
        let ok = dest.is_dir()
            && (dest.join(marker).is_file()
                || std::fs::read_dir(dest).map_err(io(dest))?.next().is_none());
        if !ok {
            return Err(Error::io(
                dest,
                std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    format!("exists and is not an earlier output (no {marker}); not replacing it"),
                ),
            ));
        }
    }
    let at = |e: crate::io::output::StageError| Error::io(e.path, e.source);
    let stage = crate::io::output::StagedDir::new(dest, ".chebrdf-out-").map_err(at)?;
    for (name, bytes) in files {
        let mut f = stage.create(name).map_err(io(&dest.join(name)))?;
        f.write_all(bytes).map_err(io(&dest.join(name)))?;
    }
    // The check above makes any existing `dest` an earlier output: replace it.
    stage.commit(true).map_err(at)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_ends_and_order() {
        assert_eq!(heat(0.0), [0, 0, 4]);
        assert_eq!(heat(1.0), [252, 255, 164]);
        let lum = |c: [u8; 3]| c.iter().map(|&v| v as u32).sum::<u32>();
        assert!((1..=10).all(|i| lum(heat(i as f64 / 10.0)) >= lum(heat((i - 1) as f64 / 10.0))));
    }

    #[test]
    fn a_figure_draws_to_svg_and_png() {
        let f = Figure {
            caption: "test".into(),
            footnote: "foot".into(),
            grid: (1, 1),
            size: (320, 240),
            panels: vec![Panel {
                title: "p".into(),
                x_range: (1.0, 100.0),
                y_range: (0.0, 1.0),
                log_x: true,
                series: vec![Series {
                    name: "s".into(),
                    points: vec![(1.0, 0.1), (10.0, 0.5), (100.0, 0.9)],
                    color: PALETTE[0],
                    style: Style::Line,
                }],
                ..Panel::default()
            }],
        };
        let svg = String::from_utf8(f.svg().unwrap()).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("test"));
        let png = f.png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn write_dir_refuses_foreign_directories_and_replaces_its_own() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path().join("out");
        write_dir(&d, &[("a.txt".into(), b"1".to_vec())], "a.txt").unwrap();
        write_dir(&d, &[("a.txt".into(), b"2".to_vec())], "a.txt").unwrap();
        assert_eq!(std::fs::read(d.join("a.txt")).unwrap(), b"2");
        let foreign = t.path().join("mine");
        std::fs::create_dir(&foreign).unwrap();
        std::fs::write(foreign.join("keep.txt"), b"x").unwrap();
        assert!(write_dir(&foreign, &[("a.txt".into(), b"1".to_vec())], "a.txt").is_err());
        assert!(foreign.join("keep.txt").is_file());
        // No temporary directory is left behind.
        let left: Vec<_> = std::fs::read_dir(t.path()).unwrap().collect();
        assert_eq!(left.len(), 2);
    }
}
