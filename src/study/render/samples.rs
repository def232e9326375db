//! `render --samples FILE.csv`: the device's inputs of every lit pixel of the scene, in the
//! `--inputs` CSV format, so that `sweep --inputs FILE.csv` sizes a unit to that scene.
//!
//! Materials (`render --exponents N,N,...`): the object's screen extent, from its top row of
//! pixels to its bottom row, is cut into `k` horizontal bands of equal height, and band `i`
//! (from the top) has exponent `N_i` (on the teapot with four exponents: four bands of its
//! height, the lid at the first). Without materials each `--n` gives one row
//! per lit pixel (the whole scene at that exponent, as the strip draws it).
//!
//! A pixel is lit where `N . L > 0`, the render's gate on the specular term; an unlit pixel
//! has no highlight and is left out.

use super::GBuffer;
use crate::device::config::{ArgMode, FrontEnd};
use crate::inputs::vec3::dot;
use crate::inputs::workload::{Sample, csv_fields, csv_header};

/// The exponent of each pixel row under `materials`: `None` for rows without the object.
pub fn material_rows(g: &GBuffer, materials: &[u32]) -> Vec<Option<u32>> {
    let w = g.width as usize;
    let has = |j: usize| g.px[j * w..(j + 1) * w].iter().any(Option::is_some);
    let rows: Vec<usize> = (0..g.height as usize).filter(|&j| has(j)).collect();
    let mut out = vec![None; g.height as usize];
    if let (Some(&top), Some(&bottom), false) = (rows.first(), rows.last(), materials.is_empty()) {
        let span = (bottom - top + 1) as f64;
        let k = materials.len();
        for (j, o) in out.iter_mut().enumerate().take(bottom + 1).skip(top) {
            let band = (((j - top) as f64 / span) * k as f64) as usize;
            *o = Some(materials[band.min(k - 1)]);
        }
    }
    out
}

/// The samples of every lit pixel: with `materials`, one per pixel at its band's exponent;
/// otherwise one per pixel for each of `ns`.
pub fn lit_samples(
    g: &GBuffer,
    front: FrontEnd,
    materials: Option<&[u32]>,
    ns: &[u32],
) -> Vec<Sample> {
    let w = g.width as usize;
    let mut v = Vec::new();
    let rows = materials.map(|m| material_rows(g, m));
    let lit = |j: usize| {
        g.px[j * w..(j + 1) * w]
            .iter()
            .flatten()
            .filter(|geo| dot(geo.n, geo.l) > 0.0)
            .copied()
            .collect::<Vec<_>>()
    };
    match rows {
        Some(rows) => {
            for (j, n) in rows.iter().enumerate() {
                if let Some(n) = n {
                    v.extend(lit(j).iter().map(|geo| geo.sample(front, *n)));
                }
            }
        }
        None => {
            for &n in ns {
                for j in 0..g.height as usize {
                    v.extend(lit(j).iter().map(|geo| geo.sample(front, n)));
                }
            }
        }
    }
    v
}

/// The samples as an `--inputs` CSV (header and one row per sample).
pub fn samples_csv(samples: &[Sample], front: FrontEnd, arg: ArgMode) -> Vec<u8> {
    let mut s = String::from(csv_header(front, arg));
    s.push('\n');
    for x in samples {
        s += &csv_fields(x);
        s.push('\n');
    }
    s.into_bytes()
}
