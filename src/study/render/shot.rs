//! One exponent's shot: the reference (ideal `cos^n`) and device images shaded from the
//! G-buffer, their difference, and the [`Summary`] of the differences and the worst pixel.

use super::raster::{GBuffer, Geom};
use super::{ALBEDO, HEAT_FULL_LSB, KA, KD, KS};
use crate::device::config::ArgMode;
use crate::device::design::Design;
use crate::inputs::vec3::dot;
use crate::inputs::workload::Sample;
use crate::io::plot::{Rgb, heat};
use crate::models::ideal::ideal;
use serde::Serialize;

/// Where the worst pixel is.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Worst {
    pub x: u32,
    pub y: u32,
    /// The specular angle there (`N.H` or `V.R`), degrees.
    pub gamma_deg: f64,
    /// Ideal and device specular factor there, in 8-bit LSB.
    pub ideal_lsb: f64,
    pub device_lsb: f64,
}

/// The figures of one exponent.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    pub n: u32,
    /// Pixels covered by the object.
    pub pixels: u64,
    /// Object pixels whose ideal specular factor is at least half an 8-bit LSB (the whole
    /// visible highlight).
    pub highlight_pixels: u64,
    /// Final images: max and mean (over object pixels) of `max_channel |device - reference|`.
    pub image_max_abs_lsb: u32,
    pub image_mean_abs_lsb: f64,
    /// Object pixels more than 1 LSB apart in the final images, and their share.
    pub image_pixels_over_1lsb: u64,
    pub image_share_over_1lsb: f64,
    /// The specular factor alone, `|device code - 255 cos^n|` scaled to 8 bits.
    pub spec_max_abs_lsb: f64,
    pub spec_mean_abs_lsb: f64,
    pub spec_pixels_over_1lsb: u64,
    /// Object pixels where the ideal is at least 1 LSB but the device outputs 0 (past its cut).
    pub cut_while_visible_pixels: u64,
    /// CIEDE2000 between the two images over object pixels: max, mean, share above 1.0.
    pub ciede2000_max: f64,
    pub ciede2000_mean: f64,
    pub ciede2000_share_over_1: f64,
    pub worst: Option<Worst>,
    /// The fit interval end `b(n)` and the device's cut, as angles in degrees.
    pub fit_end_deg: f64,
    pub cut_deg: f64,
}

/// One exponent's images and figures.
pub struct Shot {
    pub reference: Rgb,
    pub device: Rgb,
    pub diff: Rgb,
    pub summary: Summary,
}

/// Converts a ROM entry's argument (angle, or `t = 1 - cos`) to an angle in degrees.
fn arg_to_deg(arg: ArgMode, x: f64) -> f64 {
    match arg {
        ArgMode::Cosine => (1.0 - x).clamp(-1.0, 1.0).acos().to_degrees(),
        ArgMode::Angle | ArgMode::Core => x.to_degrees(),
    }
}

fn shade(g: &Geom, spec: f64) -> [u8; 3] {
    let diffuse = KA + KD * dot(g.n, g.l).max(0.0);
    std::array::from_fn(|k| {
        ((ALBEDO[k] * diffuse + KS * spec).clamp(0.0, 1.0) * 255.0).round() as u8
    })
}

/// The specular angle of a pixel's sample, for the summary.
fn gamma_of(s: &Sample) -> f64 {
    crate::models::ideal::cos_gamma(s).map_or(90.0, |c| c.clamp(-1.0, 1.0).acos().to_degrees())
}

/// Shades the G-buffer for exponent `n` with the ideal term and with the device.
pub fn shoot(d: &Design, g: &GBuffer, n: u32) -> Shot {
    let (w, h) = (g.width, g.height);
    let bg = (24, 24, 28);
    let mut reference = Rgb::new(w, h, bg);
    let mut device = Rgb::new(w, h, bg);
    let mut diff = Rgb::new(w, h, (96, 96, 96));
    let full = d.fmt.full_scale();
    let mut s = Summary {
        n,
        pixels: 0,
        highlight_pixels: 0,
        image_max_abs_lsb: 0,
        image_mean_abs_lsb: 0.0,
        image_pixels_over_1lsb: 0,
        image_share_over_1lsb: 0.0,
        spec_max_abs_lsb: 0.0,
        spec_mean_abs_lsb: 0.0,
        spec_pixels_over_1lsb: 0,
        cut_while_visible_pixels: 0,
        ciede2000_max: 0.0,
        ciede2000_mean: 0.0,
        ciede2000_share_over_1: 0.0,
        worst: None,
        // The explog unit has no fit interval and no cut: NaN, shown as "-" (null in JSON).
        fit_end_deg: f64::NAN,
        cut_deg: f64::NAN,
    };
    // The explog unit has no ROM, hence no entry.
    let entries = d.back.paper().map_or(&[][..], |p| &p.rom.entries[..]);
    if let Some(e) = d.word_index(n).and_then(|i| entries.get(i)) {
        s.fit_end_deg = arg_to_deg(d.cfg.arg, e.x_end);
        s.cut_deg = arg_to_deg(d.cfg.arg, e.x_cut);
    }
    let (mut sum_img, mut sum_spec, mut sum_de, mut de_over) = (0u64, 0.0, 0.0, 0u64);
    let mut worst_spec = -1.0;
    for j in 0..h {
        for i in 0..w {
            let Some(geo) = g.px[(j * w + i) as usize] else {
                continue;
            };
            s.pixels += 1;
            let sample = geo.sample(d.cfg.model, n);
            let lit = dot(geo.n, geo.l) > 0.0;
            let id = if lit { ideal(&sample) } else { 0.0 };
            let code = if lit {
                d.eval(&d.quantize_input(&sample)).out
            } else {
                0
            };
            let dev = code as f64 / full;
            let (cr, cd) = (shade(&geo, id), shade(&geo, dev));
            reference.set(i, j, cr);
            device.set(i, j, cd);
            let dimg = (0..3)
                .map(|k| cr[k].abs_diff(cd[k]) as u32)
                .max()
                .unwrap_or(0);
            let dspec = (dev - id).abs() * 255.0;
            s.image_max_abs_lsb = s.image_max_abs_lsb.max(dimg);
            sum_img += u64::from(dimg);
            s.image_pixels_over_1lsb += u64::from(dimg > 1);
            sum_spec += dspec;
            s.spec_pixels_over_1lsb += u64::from(dspec > 1.0);
            s.highlight_pixels += u64::from(id * 255.0 >= 0.5);
            s.cut_while_visible_pixels += u64::from(code == 0 && id * 255.0 >= 1.0);
            if dspec > worst_spec {
                worst_spec = dspec;
                s.worst = Some(Worst {
                    x: i,
                    y: j,
                    gamma_deg: gamma_of(&sample),
                    ideal_lsb: id * 255.0,
                    device_lsb: dev * 255.0,
                });
            }
            let de = if dimg == 0 {
                0.0
            } else {
                let rgb8 = |c: [u8; 3]| rgb::RGB8::new(c[0], c[1], c[2]);
                f64::from(empfindung::cie00::diff(rgb8(cr), rgb8(cd)))
            };
            s.ciede2000_max = s.ciede2000_max.max(de);
            sum_de += de;
            de_over += u64::from(de > 1.0);
            diff.set(i, j, heat((f64::from(dimg) / HEAT_FULL_LSB).sqrt()));
        }
    }
    if s.pixels > 0 {
        let p = s.pixels as f64;
        s.image_mean_abs_lsb = sum_img as f64 / p;
        s.image_share_over_1lsb = s.image_pixels_over_1lsb as f64 / p;
        s.spec_mean_abs_lsb = sum_spec / p;
        s.ciede2000_mean = sum_de / p;
        s.ciede2000_share_over_1 = de_over as f64 / p;
    }
    s.spec_max_abs_lsb = worst_spec.max(0.0);
    Shot {
        reference,
        device,
        diff,
        summary: s,
    }
}
