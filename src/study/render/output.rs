//! A render's output: the captioned strip of every exponent, the readable summary, the
//! files of the output directory (`summary.json`, the PNGs) and [`run`], which writes them.

use super::shot::Summary;
use super::{Camera, HEAT_FULL_LSB, KS, Options, Render, RenderError, render};
use crate::device::design::Design;
use crate::io::plot::{DrawError, Rgb};
use serde::Serialize;
use std::path::Path;

/// The strip: one column per exponent (reference, device, difference from top to bottom),
/// captioned.
pub fn strip(r: &Render) -> Result<Rgb, DrawError> {
    let Some(first) = r.shots.first() else {
        return Ok(Rgb::new(1, 1, (255, 255, 255)));
    };
    let (tw, th) = (first.reference.width, first.reference.height);
    let (gap, head, left) = (4u32, 40u32, 0u32);
    let cols = r.shots.len() as u32;
    let w = left + cols * tw + (cols + 1) * gap;
    let h = head + 3 * th + 4 * gap;
    let mut img = Rgb::new(w, h, (255, 255, 255));
    for (c, shot) in r.shots.iter().enumerate() {
        let x = left + gap + c as u32 * (tw + gap);
        for (row, tile) in [&shot.reference, &shot.device, &shot.diff]
            .into_iter()
            .enumerate()
        {
            img.blit(tile, x, head + gap + row as u32 * (th + gap));
        }
        let s = &shot.summary;
        img.text(&format!("n = {}", s.n), x as i32 + 4, 3, 16, (0, 0, 0))?;
        img.text(
            &format!(
                "max {} LSB, {:.1}% > 1 LSB",
                s.image_max_abs_lsb,
                100.0 * s.image_share_over_1lsb
            ),
            x as i32 + 4,
            22,
            12,
            (60, 60, 60),
        )?;
        for (row, name) in ["ideal cos^n", "device", "|difference|"].iter().enumerate() {
            img.text(
                name,
                x as i32 + 4,
                (head + gap + row as u32 * (th + gap) + 3) as i32,
                12,
                (235, 235, 235),
            )?;
        }
    }
    Ok(img)
}

/// The readable summary.
pub fn summary_text(r: &Render) -> String {
    let mut t = format!(
        "scene {} ({} camera), {}\n\
         difference of the final 8-bit images (ks = {KS}); means over the object's pixels; heat map: sqrt scale, {HEAT_FULL_LSB} LSB = white\n",
        r.scene, r.camera, r.config
    );
    t += &format!(
        "{:>5} {:>7} {:>9} {:>8} {:>9} {:>8} {:>9} {:>9} {:>8} {:>8} {:>7} {:>7}  {}\n",
        "n",
        "pixels",
        "highlight",
        "max LSB",
        "mean LSB",
        ">1 LSB",
        "spec max",
        "cut+vis",
        "dE00 max",
        "dE00 avg",
        "b(n)",
        "cut",
        "worst pixel"
    );
    for s in r.shots.iter().map(|s| &s.summary) {
        let worst = s.worst.as_ref().map_or(String::from("-"), |w| {
            format!(
                "({}, {}) at {:.2} deg: ideal {:.1}, device {:.1} LSB",
                w.x, w.y, w.gamma_deg, w.ideal_lsb, w.device_lsb
            )
        });
        t += &format!(
            "{:>5} {:>7} {:>9} {:>8} {:>9.3} {:>7.2}% {:>9.2} {:>9} {:>8.2} {:>8.4} {:>7} {:>7}  {}\n",
            s.n,
            s.pixels,
            s.highlight_pixels,
            s.image_max_abs_lsb,
            s.image_mean_abs_lsb,
            100.0 * s.image_share_over_1lsb,
            s.spec_max_abs_lsb,
            s.cut_while_visible_pixels,
            s.ciede2000_max,
            s.ciede2000_mean,
            deg(s.fit_end_deg),
            deg(s.cut_deg),
            worst
        );
    }
    t += &format!("time: {:.2} s\n", r.elapsed_s);
    t
}

/// An angle column: `23.35°`, or `-` where there is none (NaN: the explog unit).
fn deg(v: f64) -> String {
    if v.is_nan() {
        "-".into()
    } else {
        format!("{v:.2}°")
    }
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    scene: &'a str,
    camera: Camera,
    config: &'a str,
    ks: f64,
    elapsed_s: f64,
    shots: Vec<&'a Summary>,
}

/// The output directory's files: per exponent `n<N>_reference.png`, `n<N>_device.png`,
/// `n<N>_diff.png`, then `strip.png`, `summary.txt` and `summary.json`.
pub fn files(r: &Render) -> Result<Vec<(String, Vec<u8>)>, RenderError> {
    let mut out = Vec::new();
    let png = |img: &Rgb, what: &str| {
        img.png().map_err(|msg| DrawError {
            what: what.to_string(),
            msg,
        })
    };
    for s in &r.shots {
        let n = s.summary.n;
        out.push((
            format!("n{n}_reference.png"),
            png(&s.reference, "reference")?,
        ));
        out.push((format!("n{n}_device.png"), png(&s.device, "device")?));
        out.push((format!("n{n}_diff.png"), png(&s.diff, "difference")?));
    }
    out.push(("strip.png".into(), png(&strip(r)?, "strip")?));
    out.push(("summary.txt".into(), summary_text(r).into_bytes()));
    let json = SummaryJson {
        scene: &r.scene,
        camera: r.camera,
        config: &r.config,
        ks: KS,
        elapsed_s: r.elapsed_s,
        shots: r.shots.iter().map(|s| &s.summary).collect(),
    };
    let mut j = serde_json::to_vec_pretty(&json).expect("plain data serialises");
    j.push(b'\n');
    out.push(("summary.json".into(), j));
    Ok(out)
}

/// Renders and writes the output directory atomically ([`crate::io::plot::write_dir`]).
pub fn run(d: &Design, opts: &Options, out: &Path) -> Result<Render, RenderError> {
    let r = render(d, opts)?;
    crate::io::plot::write_dir(out, &files(&r)?, "summary.json")?;
    Ok(r)
}
