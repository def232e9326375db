//! The [`Generator`]: the endless, deterministic stream of the `random`, `sphere` and
//! `hard` workloads, made from the raw words of `Xoshiro256PlusPlus` (module docs of
//! `workload`), and the sphere scene's constants.

use super::{BELOW_2, CORE_X_MAX, PERTURB, Sample, Shape, Workload, hard_cases, reflect};
use crate::device::config::{ArgMode, FrontEnd};
use crate::inputs::vec3::{add, dot, normalize, scale, sub};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::{FRAC_PI_2, PI};
/// The sphere scene's viewer direction (orthographic view along -z).
pub const SPHERE_VIEW: [f64; 3] = [0.0, 0.0, 1.0];
/// The sphere scene's exponents, cycled (each clamped to `n_max`; the last is `n_max`).
pub const SPHERE_EXPONENTS: [u32; 6] = [1, 8, 32, 128, 512, u32::MAX];

/// The sphere scene's light direction, `normalize(1, 1, 2)`: from the upper right and in
/// front, 35 degrees off the view axis, so the highlight sits inside the disc and the
/// terminator (where `N . H` crosses 0) is visible too.
pub fn sphere_light() -> [f64; 3] {
    normalize([1.0, 1.0, 2.0])
}

/// An endless, deterministic stream of samples of the given kind for the front end / mode
/// (core mode => Sample::Core; otherwise Blinn or Phong per `front`). Constant memory: it does
/// not pre-generate samples (only the hard list, whose length does not depend on the count).
pub struct Generator {
    kind: Workload,
    shape: Shape,
    n_max: u32,
    rng: Xoshiro256PlusPlus,
    index: u64,
    /// The hard cases (empty for the other workloads).
    hard: Vec<Sample>,
    /// The exponents of a unit built for a set (`--n-set`): every sample's `n` is one.
    set: Option<Vec<u32>>,
}

impl Generator {
    /// # Panics
    /// If `n_max` is 0 (no valid exponent exists; `Config::check` rejects it before).
    pub fn new(kind: Workload, front: FrontEnd, arg: ArgMode, n_max: u32, seed: u64) -> Generator {
        assert!(n_max >= 1, "n_max must be at least 1");
        let hard = match kind {
            Workload::Hard => hard_cases(front, arg, n_max),
            Workload::Random | Workload::Sphere => Vec::new(),
        };
        Generator {
            kind,
            shape: Shape::of(front, arg),
            n_max,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            index: 0,
            hard,
            set: None,
        }
    }

    /// The workload for a unit whose ROM holds only `set` (`None`: the full range). Random
    /// exponents are drawn uniformly from the set, the sphere cycles through it, and each
    /// hard case's `n` becomes the set's nearest exponent (in `ln n`); the hard cases' out-of-
    /// range exponents stay out of the set (`n = 0`, sent as index `k`) where the port has
    /// such a code, and are left out where the set fills the port.
    pub fn with_set(mut self, set: Option<Vec<u32>>) -> Generator {
        if let Some(set) = &set {
            let full = 1usize << crate::device::config::index_bits(set.len()) == set.len();
            let n_max = self.n_max;
            let nearest = |n: u32| {
                *set.iter()
                    .min_by(|&&a, &&b| {
                        let d = |m: u32| ((m as f64).ln() - (n as f64).ln()).abs();
                        d(a).total_cmp(&d(b))
                    })
                    .expect("a set is not empty")
            };
            self.hard = self
                .hard
                .iter()
                .filter_map(|h| {
                    let n = h.exp();
                    if n == 0 || n > n_max {
                        (!full).then(|| h.with_exp(0))
                    } else {
                        Some(h.with_exp(nearest(n)))
                    }
                })
                .collect();
        }
        self.set = set;
        self
    }

    /// Uniform in `[0, 1)` from the top 53 bits of one word: every value a multiple of 2^-53.
    fn unit(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A uniformly distributed unit vector (Marsaglia 1972): a point uniform in the unit disc
    /// maps onto the sphere with only a square root, no trigonometry.
    fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let (a, b) = (self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0));
            let s = a * a + b * b;
            if s < 1.0 {
                let r = 2.0 * (1.0 - s).sqrt();
                return normalize([a * r, b * r, 1.0 - 2.0 * s]);
            }
        }
    }

    /// A uniformly random unit vector perpendicular to the unit vector `u`.
    fn perpendicular(&mut self, u: [f64; 3]) -> [f64; 3] {
        loop {
            let r = self.unit_vector();
            let w = sub(r, scale(u, dot(r, u)));
            // Reject near-parallel draws, where cancellation would cost precision.
            if dot(w, w) > 0.01 {
                return normalize(w);
            }
        }
    }

    /// `u` turned by `gamma` about a random axis perpendicular to it: rotating `u` about a unit
    /// axis `a` with `a . u = 0` gives `u cos(gamma) + (a x u) sin(gamma)`, and `a x u` is just
    /// another random unit vector perpendicular to `u`.
    fn rotate_random(&mut self, u: [f64; 3], gamma: f64) -> [f64; 3] {
        let w = self.perpendicular(u);
        normalize(add(scale(u, gamma.cos()), scale(w, gamma.sin())))
    }

    /// Log-uniform exponent: `floor(exp(U ln(n_max + 1)))`, so `P(n = k)` is proportional to
    /// `ln((k + 1) / k)` and each decade of n gets about the same share.
    fn log_uniform_exp(&mut self) -> u32 {
        if let Some(set) = &self.set {
            let k = set.len();
            let i = ((self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * k as f64)
                as usize;
            return set[i.min(k - 1)];
        }
        let n = (self.unit() * (self.n_max as f64 + 1.0).ln()).exp().floor();
        (n as u32).clamp(1, self.n_max)
    }

    /// The highlight angle: mostly inside `4 / sqrt(n)` (where `cos^n` falls to e^-8, i.e.
    /// the whole visible highlight and the parabola's zero crossing), sometimes anywhere.
    fn highlight_angle(&mut self, exp: u32, cap: f64, full: f64) -> f64 {
        if self.unit() < 0.8 {
            self.uniform(0.0, cap.min(4.0 / (exp as f64).sqrt()))
        } else {
            self.uniform(0.0, full)
        }
    }

    fn random_sample(&mut self) -> Sample {
        let exp = self.log_uniform_exp();
        match self.shape {
            Shape::Core => {
                let x = self.highlight_angle(exp, CORE_X_MAX, CORE_X_MAX);
                Sample::Core { x, exp }
            }
            Shape::Blinn => {
                let n = self.unit_vector();
                let gamma = self.highlight_angle(exp, FRAC_PI_2, PI);
                let h = self.rotate_random(n, gamma);
                Sample::Blinn { n, h, exp }
            }
            Shape::Phong => {
                let n = self.unit_vector();
                let mut l = self.unit_vector();
                // Mostly a lit surface; a light behind it stays possible (about 5 %) because the
                // device computes V . R whatever the sign of L . N.
                if dot(l, n) < 0.0 && self.unit() < 0.9 {
                    l = scale(l, -1.0);
                }
                let r = normalize(reflect(n, l));
                let gamma = self.highlight_angle(exp, FRAC_PI_2, PI);
                let v = self.rotate_random(r, gamma);
                Sample::Phong { n, l, v, exp }
            }
        }
    }

    fn sphere_sample(&mut self) -> Sample {
        let top = SPHERE_EXPONENTS[(self.index % SPHERE_EXPONENTS.len() as u64) as usize];
        let exp = match &self.set {
            Some(set) => set[(self.index % set.len() as u64) as usize],
            None => top.min(self.n_max),
        };
        // A uniform pixel strictly inside the disc, so N.z > 0.
        let (px, py) = loop {
            let (a, b) = (self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0));
            if a * a + b * b < 1.0 {
                break (a, b);
            }
        };
        let n = [px, py, (1.0 - px * px - py * py).sqrt()];
        let (l, v) = (sphere_light(), SPHERE_VIEW);
        let h = normalize(add(l, v));
        match self.shape {
            Shape::Blinn => Sample::Blinn { n, h, exp },
            Shape::Phong => Sample::Phong { n, l, v, exp },
            Shape::Core => Sample::Core {
                x: dot(n, h).clamp(-1.0, 1.0).acos(),
                exp,
            },
        }
    }

    fn hard_sample(&mut self) -> Sample {
        let len = self.hard.len() as u64;
        let base = self.hard[(self.index % len) as usize];
        if self.index < len {
            return base;
        }
        match base {
            Sample::Blinn { n, h, exp } => Sample::Blinn {
                n: self.perturb(n),
                h: self.perturb(h),
                exp,
            },
            Sample::Phong { n, l, v, exp } => Sample::Phong {
                n: self.perturb(n),
                l: self.perturb(l),
                v: self.perturb(v),
                exp,
            },
            Sample::Core { x, exp } => Sample::Core {
                x: (x + self.uniform(-PERTURB, PERTURB)).clamp(0.0, BELOW_2),
                exp,
            },
        }
    }

    /// The zero vector stays zero: a perturbed one would be a tiny vector with a direction,
    /// which the ideal model normalises and the device (rightly) sees as zero.
    fn perturb(&mut self, u: [f64; 3]) -> [f64; 3] {
        if u == [0.0; 3] {
            return u;
        }
        u.map(|c| (c + self.uniform(-PERTURB, PERTURB)).clamp(-2.0, 2.0))
    }
}

impl Iterator for Generator {
    type Item = Sample;

    fn next(&mut self) -> Option<Sample> {
        let s = match self.kind {
            Workload::Random => self.random_sample(),
            Workload::Sphere => self.sphere_sample(),
            Workload::Hard => self.hard_sample(),
        };
        self.index += 1;
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::super::csv_fields;
    use super::super::tests::{MODES, cos_gamma, take, vectors};
    use super::*;
    #[test]
    fn same_seed_same_stream_different_seed_different_stream() {
        for kind in Workload::ALL.iter().copied() {
            for (front, arg) in MODES {
                let a = take(kind, front, arg, 1000, 7, 2000);
                assert_eq!(
                    a,
                    take(kind, front, arg, 1000, 7, 2000),
                    "{kind} {front} {arg}"
                );
                let b = take(kind, front, arg, 1000, 8, 2000);
                // The hard list's first pass is fixed; later passes are perturbed by the seed.
                let len = hard_cases(front, arg, 1000).len();
                assert!(len < 2000);
                let from = if kind == Workload::Hard { len } else { 0 };
                // Nearly all: a perturbed core x = 0 clamps to 0 under either seed a quarter
                // of the time.
                let same = a[from..]
                    .iter()
                    .zip(&b[from..])
                    .filter(|(x, y)| x == y)
                    .count();
                assert!(
                    same * 10 < a.len() - from,
                    "{kind} {front} {arg}: seeds 7 and 8 share {same} samples"
                );
            }
        }
    }

    #[test]
    fn random_and_sphere_vectors_are_unit_and_n_in_range() {
        for kind in [Workload::Random, Workload::Sphere] {
            for (front, arg) in MODES {
                for n_max in [1, 7, 1000] {
                    for s in take(kind, front, arg, n_max, 1, 20_000) {
                        assert!((1..=n_max).contains(&s.exp()), "{s:?}");
                        for v in vectors(&s) {
                            assert!((dot(v, v).sqrt() - 1.0).abs() < 1e-12, "{s:?}");
                        }
                        if let Sample::Core { x, .. } = s {
                            assert!((0.0..=CORE_X_MAX).contains(&x), "{s:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn random_covers_highlight_periphery_and_both_ends_of_n() {
        for (front, arg) in [
            (FrontEnd::Blinn, ArgMode::Angle),
            (FrontEnd::Phong, ArgMode::Angle),
        ] {
            let s = take(Workload::Random, front, arg, 1000, 3, 50_000);
            let total = s.len() as f64;
            let frac =
                |p: &dyn Fn(&Sample) -> bool| s.iter().filter(|x| p(x)).count() as f64 / total;
            // A uniform gamma over [0, pi] would put under 10 % of large-n samples in the
            // visible highlight; the workload must put most samples there.
            let lit = frac(&|x| cos_gamma(x).max(0.0).powi(x.exp() as i32) >= 0.01);
            assert!(
                lit >= 0.5,
                "{front}: only {lit} of samples in the highlight"
            );
            let back = frac(&|x| cos_gamma(x) <= 0.0);
            assert!(back >= 0.05, "{front}: only {back} back-facing");
            // Log-uniform n: each end of 1..=1000 gets about a third (uniform would give 1 %).
            let small = frac(&|x| x.exp() <= 10);
            let large = frac(&|x| x.exp() >= 100);
            assert!(
                small >= 0.25 && large >= 0.25,
                "{front}: n <= 10 {small}, n >= 100 {large}"
            );
            assert!(s.iter().any(|x| x.exp() == 1) && s.iter().any(|x| x.exp() == 1000));
        }
        let core = take(
            Workload::Random,
            FrontEnd::Blinn,
            ArgMode::Core,
            1000,
            3,
            50_000,
        );
        let lit = core
            .iter()
            .filter(|s| cos_gamma(s).max(0.0).powi(s.exp() as i32) >= 0.01)
            .count();
        assert!(lit as f64 >= 0.5 * core.len() as f64);
    }

    #[test]
    fn sphere_is_the_documented_scene() {
        let l = sphere_light();
        let h = normalize(add(l, SPHERE_VIEW));
        let blinn = take(
            Workload::Sphere,
            FrontEnd::Blinn,
            ArgMode::Angle,
            300,
            5,
            3000,
        );
        let core = take(
            Workload::Sphere,
            FrontEnd::Blinn,
            ArgMode::Core,
            300,
            5,
            3000,
        );
        let phong = take(
            Workload::Sphere,
            FrontEnd::Phong,
            ArgMode::Angle,
            300,
            5,
            3000,
        );
        for (i, ((b, c), p)) in blinn.iter().zip(&core).zip(&phong).enumerate() {
            let want = [1, 8, 32, 128, 300, 300][i % 6];
            assert_eq!((b.exp(), c.exp(), p.exp()), (want, want, want));
            let Sample::Blinn { n, h: hb, .. } = *b else {
                panic!()
            };
            assert_eq!(hb, h);
            assert!(n[2] > 0.0);
            // The same seed draws the same pixel, so core is the blinn scene through the angle.
            let Sample::Core { x, .. } = *c else { panic!() };
            assert!((x - dot(n, h).acos()).abs() < 1e-12);
            let Sample::Phong {
                n: np, l: lp, v, ..
            } = *p
            else {
                panic!()
            };
            assert_eq!((np, lp, v), (n, l, SPHERE_VIEW));
        }
        // The scene shows both the highlight and its fall-off.
        assert!(blinn.iter().any(|s| cos_gamma(s) > 0.999));
        assert!(blinn.iter().any(|s| cos_gamma(s) < 0.0));
    }

    #[test]
    fn hard_repeats_the_list_perturbed() {
        for (front, arg) in MODES {
            let list = hard_cases(front, arg, 1000);
            let got = take(Workload::Hard, front, arg, 1000, 9, 3 * list.len());
            assert_eq!(&got[..list.len()], &list[..]);
            let mut moved = 0;
            for (i, s) in got[list.len()..].iter().enumerate() {
                let base = list[i % list.len()];
                assert_eq!(s.exp(), base.exp());
                let (a, b) = (csv_fields(s), csv_fields(&base));
                let close = a.split(',').zip(b.split(',')).all(|(x, y)| {
                    (x.parse::<f64>().unwrap() - y.parse::<f64>().unwrap()).abs() <= PERTURB * 1.01
                });
                assert!(close, "{s:?} vs {base:?}");
                moved += (a != b) as usize;
            }
            assert!(moved > list.len(), "{front} {arg}: perturbations missing");
        }
    }
}
