//! The report's deterministic workloads (docs in `report/mod.rs`): the highlight workload,
//! the plane sweep and its angles, and the widths the width sweep varies. Both the
//! measurements (`building`) and the figures (`figures`) take them from here.

use crate::device::param::Param;
use crate::inputs::vec3;
use crate::inputs::workload::Sample;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::FRAC_PI_2;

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
pub(super) fn sweep_angles(n: u32, points: usize) -> Vec<f64> {
    let top = FRAC_PI_2.min(8.0 / f64::from(n).sqrt());
    let mut v: Vec<f64> = (0..=points)
        .map(|i| top * i as f64 / points as f64)
        .chain((0..=points / 4).map(|i| FRAC_PI_2 * i as f64 / (points / 4).max(1) as f64))
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The widths the width sweep varies, in the order of its table and figure.
pub(super) const WIDTH_PARAMS: [Param; 4] = [Param::WX, Param::WCoef, Param::WIn, Param::WD];
