//! The float inputs that drive the simulator: generated workloads and CSV input files.
//!
//! A [`Sample`] is one input before quantisation to the device's input codes: the vectors
//! `N, H` (blinn) or `N, L, V` (phong) and the exponent `n`, or in `core` mode the angle `x`
//! itself. A [`Generator`] is an endless, deterministic stream of samples of one [`Workload`]:
//!
//! * `random`: exponents log-uniform over `1..=n_max`, uniformly random normals, and angles
//!   concentrated on the highlight (80 % within `4 / sqrt(n)` of its centre) with the rest
//!   spread over `[0, pi]` so the periphery and back-facing inputs are tested too;
//! * `sphere`: a procedural scene (a lit unit sphere seen orthographically), the kind of input
//!   SPEC section 8 asks for: smooth geometry rather than uniform random codes;
//! * `hard`: SPEC section 7's hard cases as a fixed list, then the same list again and again
//!   with perturbations of a few 1e-6 so long runs keep probing the same edges.
//!
//! [`read_csv`] reads a user's inputs in the same float form, and [`csv_header`] /
//! [`csv_fields`] write them (`--dump`), so a dumped workload reads back bit for bit.
//!
//! Reproducibility: the random stream is `Xoshiro256PlusPlus::seed_from_u64(seed)` and the
//! uniform variates are made here from its raw 64-bit words (not through `rand`'s
//! distributions, whose algorithms may change between versions). Unit vectors use only
//! `+ - * / sqrt`, which IEEE 754 makes exact-rounded everywhere; angles go through `sin`,
//! `cos`, `acos`, `ln` and `exp`, which come from the platform's libm and may differ in the
//! last bit between platforms.

use crate::device::config::{ArgMode, FrontEnd};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::hw::fixed_point::{Rounding, quantize_f64};
use crate::inputs::vec3::{add, cross, dot, normalize, scale, sub};
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;
use std::path::Path;

/// One input sample as float values (before quantisation to the device's input codes).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Sample {
    /// Blinn: surface normal N and half vector H (unit vectors, except in hard cases), exponent n.
    Blinn { n: [f64; 3], h: [f64; 3], exp: u32 },
    /// Phong: N, direction to light L, direction to viewer V.
    Phong {
        n: [f64; 3],
        l: [f64; 3],
        v: [f64; 3],
        exp: u32,
    },
    /// Core mode: the angle x in radians is the input, exponent n.
    Core { x: f64, exp: u32 },
}

impl Design {
    /// The input port codes for a float sample: components rounded to nearest (ties to
    /// even) and saturated to the input format, as the scene's vertex hardware would deliver
    /// them. The argument port in core mode likewise.
    pub fn quantize_input(&self, s: &Sample) -> Input {
        let q = |v: f64, f| {
            quantize_f64(v, f, Rounding::HalfEven).unwrap_or(if v > 0.0 {
                f.max_raw()
            } else {
                f.min_raw()
            })
        };
        let vin = self.fmt.vin;
        let qv = |a: &[f64; 3]| [q(a[0], vin), q(a[1], vin), q(a[2], vin)];
        match s {
            Sample::Blinn { n, h, exp } => Input {
                v: [qv(n), qv(h), [0; 3]],
                x: 0,
                n: *exp,
            },
            Sample::Phong { n, l, v, exp } => Input {
                v: [qv(n), qv(l), qv(v)],
                x: 0,
                n: *exp,
            },
            Sample::Core { x, exp } => Input {
                v: [[0; 3]; 3],
                x: q(*x, self.fmt.x),
                n: *exp,
            },
        }
    }
}

impl Sample {
    /// The specular exponent `n`.
    pub fn exp(&self) -> u32 {
        match *self {
            Sample::Blinn { exp, .. } | Sample::Phong { exp, .. } | Sample::Core { exp, .. } => exp,
        }
    }
}

/// Which generated workload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Workload {
    Random,
    Sphere,
    Hard,
}

impl Workload {
    pub const ALL: &'static [Workload] = &[Workload::Random, Workload::Sphere, Workload::Hard];

    pub const fn name(&self) -> &'static str {
        match self {
            Workload::Random => "random",
            Workload::Sphere => "sphere",
            Workload::Hard => "hard",
        }
    }
}

impl fmt::Display for Workload {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Workload {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Workload::ALL
            .iter()
            .copied()
            .find(|w| w.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Workload::ALL.iter().map(|w| w.name()).collect();
                format!(
                    "unknown workload `{s}` (expected one of: {})",
                    names.join(", ")
                )
            })
    }
}

/// The sample kind a (front end, argument mode) pair takes: `core` ignores the front end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    Blinn,
    Phong,
    Core,
}

impl Shape {
    fn of(front: FrontEnd, arg: ArgMode) -> Shape {
        match (arg, front) {
            (ArgMode::Core, _) => Shape::Core,
            (_, FrontEnd::Blinn) => Shape::Blinn,
            (_, FrontEnd::Phong) => Shape::Phong,
        }
    }
}

/// Upper end of the generated core-mode angles: a margin below the `[0, 2)` input range so
/// that no generated angle saturates the argument format by itself (the hard list goes closer).
const CORE_X_MAX: f64 = 1.99;
/// The largest f64 below 2: the top of the core input range `[0, 2)`.
const BELOW_2: f64 = 1.999_999_999_999_999_8;
/// Half-width of the hard list's perturbations: a few 1e-6, about one LSB of the default
/// 20-bit input (2^-18 = 3.8e-6), so perturbed cases land on neighbouring codes.
const PERTURB: f64 = 4e-6;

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
        }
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
        let exp = top.min(self.n_max);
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

/// SPEC section 7's hard cases for the mode, in the order the `hard` workload cycles them
/// (one pass of the list). Every exponent is in `1..=n_max`.
///
/// Vectors (blinn `N, H`; phong `N, L, V` with the same ideas through `R = 2 (L . N) N - L`):
/// gamma = 0 exactly on the z axis for n = 1 and n_max; axis-aligned vectors (components
/// +-1); vectors 1e-6 to 16e-6 longer than unit (d a few LSB above 1 after quantising) and
/// shorter; back-facing (d = -1, d = 0 exactly, d just below and just above 0); the zero vector
/// in each position; gamma at multiples of 1/8 of `1 / sqrt(n)` up to `6 / sqrt(n)` for n in
/// {1, 2, 10, 100, 999, n_max} (across b(n) and the parabola's zero crossing); components of
/// exactly +-0.5 and 0.25, and components on rounding ties `0.5 + 2^-(f+1)`, `0.5 +
/// 3 * 2^-(f+1)` (both signs) of the input formats with f = 2, 6, 10, 14, 18 (the default
/// w_in = 20), 22 and 24 fraction bits.
///
/// Core: x = 0, 65 points evenly over [0, 1.99], the same multiples of `1 / sqrt(n)`, the ties
/// `(k + 0.5) * 2^-15` of the default w_x = 16 (k = 65535 is `2 - 2^-16`, whose round-up
/// overflows the format) and ties `1 + 2^-(f+1)`, `1 + 3 * 2^-(f+1)` for other widths, and
/// the largest value below 2.
///
/// # Panics
/// If `n_max` is 0.
pub fn hard_cases(front: FrontEnd, arg: ArgMode, n_max: u32) -> Vec<Sample> {
    assert!(n_max >= 1, "n_max must be at least 1");
    let mut ns: Vec<u32> = [1, 2, 10, 100, 999, n_max]
        .into_iter()
        .filter(|&n| n <= n_max)
        .collect();
    ns.sort_unstable();
    ns.dedup();
    let ends = if n_max == 1 { vec![1] } else { vec![1, n_max] };
    let mid = 10.min(n_max);
    // The multiples m / sqrt(n) of the grid: fine up to 4 (the highlight, b(n) and the zero
    // crossing near 1.9 / sqrt(n) for large n), coarser beyond.
    let multiples: Vec<f64> = (0..=32)
        .map(|k| k as f64 / 8.0)
        .chain([4.5, 5.0, 5.5, 6.0])
        .collect();
    match Shape::of(front, arg) {
        Shape::Core => hard_core(&ns, &ends, &multiples),
        Shape::Blinn => hard_blinn(&ns, &ends, mid, &multiples),
        Shape::Phong => hard_phong(&ns, &ends, mid, &multiples),
    }
}

/// Components on rounding ties of formats with `f` fraction bits, both signs: the two
/// offsets put the lower neighbour on an even and an odd code, so half-up and half-even
/// disagree on one of them, and truncation on both.
fn tie_components() -> Vec<f64> {
    let mut out = Vec::new();
    for f in [2, 6, 10, 14, 18, 22, 24] {
        let half = (-(f as f64 + 1.0)).exp2();
        for t in [0.5 + half, 0.5 + 3.0 * half] {
            out.extend([t, -t]);
        }
    }
    out
}

/// A generic direction (no component small or on a tie) and a unit vector perpendicular to it,
/// from which the gamma grids are built.
fn generic_frame() -> ([f64; 3], [f64; 3]) {
    let n0 = normalize([0.3, -0.4, 0.85]);
    let w0 = normalize(cross(n0, [1.0, 0.0, 0.0]));
    (n0, w0)
}

fn turn(u: [f64; 3], w: [f64; 3], gamma: f64) -> [f64; 3] {
    add(scale(u, gamma.cos()), scale(w, gamma.sin()))
}

const Z: [f64; 3] = [0.0, 0.0, 1.0];
const ZERO: [f64; 3] = [0.0; 3];
const AXES: [[f64; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];
const LONGER: [f64; 5] = [1e-6, 2e-6, 4e-6, 8e-6, 16e-6];

fn hard_blinn(ns: &[u32], ends: &[u32], mid: u32, multiples: &[f64]) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut push = |n: [f64; 3], h: [f64; 3], exp: u32| out.push(Sample::Blinn { n, h, exp });
    let (n0, w0) = generic_frame();
    let diag = normalize([1.0, 1.0, 1.0]);
    for &e in ends {
        // gamma = 0 exactly: d = 1, x = 0, the peak.
        push(Z, Z, e);
        // Axis-aligned: +-1 components, gamma 0, d = 0 exactly and d = -1.
        for a in AXES {
            push(a, a, e);
            push(a, scale(a, -1.0), e);
        }
        push([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], e);
        push([0.0, -1.0, 0.0], [0.0, 0.0, 1.0], e);
        // Longer than unit: d above 1 after quantising (the arccos domain).
        for k in LONGER {
            push(scale(Z, 1.0 + k), scale(Z, 1.0 + k), e);
            push(scale(diag, 1.0 + k), scale(diag, 1.0 + k), e);
            push(scale(n0, 1.0 + k), scale(n0, 1.0 + k), e);
        }
        // Off unit length both ways at gamma 0 and near it.
        for k in LONGER {
            push(scale(Z, 1.0 - k), scale(Z, 1.0 + k), e);
            push(scale(n0, 1.0 - k), scale(n0, 1.0 - k), e);
            push(scale(n0, 1.0 + k), scale(turn(n0, w0, 0.01), 1.0 - k), e);
        }
        // Back-facing and the terminator: H = -N, H perpendicular to N, d just below and just
        // above 0.
        push(n0, scale(n0, -1.0), e);
        push(n0, w0, e);
        push(n0, turn(n0, w0, FRAC_PI_2 + 1e-4), e);
        push(n0, turn(n0, w0, FRAC_PI_2 - 1e-4), e);
        push(n0, turn(n0, w0, FRAC_PI_2 - 1e-6), e);
        // The zero vector in each position.
        push(ZERO, Z, e);
        push(Z, ZERO, e);
        push(ZERO, ZERO, e);
        push(ZERO, n0, e);
    }
    // The gamma grid across b(n) and the zero crossing.
    for &e in ns {
        let step = 1.0 / (e as f64).sqrt();
        for &m in multiples {
            if m * step <= PI {
                push(n0, turn(n0, w0, m * step), e);
            }
        }
    }
    // Components of exactly +-0.5 and 0.25 (codes in every format), then rounding ties.
    let r2 = 0.5f64.sqrt();
    for e in [mid, *ends.last().unwrap()] {
        push([0.5, -0.5, r2], [0.5, -0.5, r2], e);
        push([0.5, -0.5, r2], [-0.5, 0.5, r2], e);
        push(
            [0.25, 0.5, (0.6875f64).sqrt()],
            [0.5, 0.25, (0.6875f64).sqrt()],
            e,
        );
        // Unit, with two exact quarter components.
        let q = [-0.25, -0.25, 0.875f64.sqrt()];
        push(q, q, e);
        for t in tie_components() {
            let z = (1.0 - t * t).sqrt();
            push([t, 0.0, z], [t, 0.0, z], e);
            push([t, 0.0, z], [0.0, -t, z], e);
            push([0.0, 0.0, 1.0], [t, t, 0.0], e);
        }
    }
    out
}

fn hard_phong(ns: &[u32], ends: &[u32], mid: u32, multiples: &[f64]) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut push =
        |n: [f64; 3], l: [f64; 3], v: [f64; 3], exp: u32| out.push(Sample::Phong { n, l, v, exp });
    let (n0, w0) = generic_frame();
    // A light 0.5 rad off the normal, its mirror vector, and a unit vector perpendicular to
    // both from which the viewer is turned away from R.
    let l0 = turn(n0, w0, 0.5);
    let r0 = reflect(n0, l0);
    let u0 = normalize(cross(r0, n0));
    let diag = normalize([1.0, 1.0, 1.0]);
    for &e in ends {
        // gamma = 0 exactly: L = V = N, R = N, d = 1.
        push(Z, Z, Z, e);
        // Axis-aligned.
        for a in AXES {
            push(a, a, a, e);
        }
        // L . N = 0: R = -L, so V = -L gives d = 1 and V = L gives d = -1.
        push(Z, [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], e);
        push(Z, [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], e);
        push([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], e);
        // L = -N: R = -N; V = N is back-facing (d = -1), V = -N gives d = 1 from behind.
        push(Z, scale(Z, -1.0), Z, e);
        push(Z, scale(Z, -1.0), scale(Z, -1.0), e);
        push(n0, scale(n0, -1.0), n0, e);
        // Longer than unit: L . N above 1, R longer still, d a few LSB above 1.
        for k in LONGER {
            push(scale(Z, 1.0 + k), scale(Z, 1.0 + k), scale(Z, 1.0 + k), e);
            push(
                scale(diag, 1.0 + k),
                scale(diag, 1.0 + k),
                scale(diag, 1.0 + k),
                e,
            );
            push(scale(n0, 1.0 + k), l0, scale(r0, 1.0 + k), e);
        }
        // Off unit length both ways.
        for k in LONGER {
            push(Z, scale(Z, 1.0 - k), scale(Z, 1.0 + k), e);
            push(
                scale(n0, 1.0 - k),
                scale(l0, 1.0 + k),
                scale(r0, 1.0 - k),
                e,
            );
            push(scale(n0, 1.0 + k), scale(l0, 1.0 - k), r0, e);
        }
        // Back-facing and the terminator around V . R = 0.
        push(n0, l0, scale(r0, -1.0), e);
        push(n0, l0, u0, e);
        push(n0, l0, turn(r0, u0, FRAC_PI_2 + 1e-4), e);
        push(n0, l0, turn(r0, u0, FRAC_PI_2 - 1e-4), e);
        push(n0, l0, turn(r0, u0, FRAC_PI_2 - 1e-6), e);
        // The zero vector in each position.
        push(ZERO, Z, Z, e);
        push(Z, ZERO, Z, e);
        push(Z, Z, ZERO, e);
        push(ZERO, ZERO, ZERO, e);
        push(n0, ZERO, r0, e);
    }
    for &e in ns {
        let step = 1.0 / (e as f64).sqrt();
        for &m in multiples {
            if m * step <= PI {
                push(n0, l0, turn(r0, u0, m * step), e);
            }
        }
    }
    let r2 = 0.5f64.sqrt();
    for e in [mid, *ends.last().unwrap()] {
        let a = [0.5, -0.5, r2];
        push(a, a, a, e);
        // L . N = r2, so R = 2 r2 N - L = (-0.5, 0.5, r2) = V: d = 1 through exact halves.
        push(Z, a, [-0.5, 0.5, r2], e);
        push(
            [0.25, 0.5, (0.6875f64).sqrt()],
            Z,
            [0.5, 0.25, (0.6875f64).sqrt()],
            e,
        );
        for t in tie_components() {
            let z = (1.0 - t * t).sqrt();
            let v = [t, 0.0, z];
            push(v, v, v, e);
            // R = 2 z N - L = (-t, 0, z) for N = z axis: the viewer on R, ties in L and V.
            push(Z, v, [-t, 0.0, z], e);
            push([0.0, t, z], [t, 0.0, z], Z, e);
        }
    }
    out
}

fn hard_core(ns: &[u32], ends: &[u32], multiples: &[f64]) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut push = |x: f64, exp: u32| out.push(Sample::Core { x, exp });
    for &e in ends {
        push(0.0, e);
        for k in 0..=64 {
            push(k as f64 * (CORE_X_MAX / 64.0), e);
        }
        // Ties of the default uQ1.15 argument, from the bottom to the top code.
        for k in [
            0u32, 1, 2, 3, 255, 256, 4095, 20000, 32767, 32768, 65534, 65535,
        ] {
            push((k as f64 + 0.5) * (-15f64).exp2(), e);
        }
        for f in [7, 11, 19, 21, 25] {
            let half = (-(f as f64 + 1.0)).exp2();
            push(1.0 + half, e);
            push(1.0 + 3.0 * half, e);
        }
        push(BELOW_2, e);
    }
    for &e in ns {
        let step = 1.0 / (e as f64).sqrt();
        for &m in multiples {
            if m * step < CORE_X_MAX {
                push(m * step, e);
            }
        }
    }
    out
}

/// The CSV header for the mode (used by --dump and by tests).
pub fn csv_header(front: FrontEnd, arg: ArgMode) -> &'static str {
    match Shape::of(front, arg) {
        Shape::Blinn => "nx,ny,nz,hx,hy,hz,n",
        Shape::Phong => "nx,ny,nz,lx,ly,lz,vx,vy,vz,n",
        Shape::Core => "x,n",
    }
}

/// The sample's input fields as CSV text, in header order (f64 printed with `{}`, Rust's
/// shortest representation that parses back to the same bits; no trailing newline).
pub fn csv_fields(s: &Sample) -> String {
    let (floats, exp): (Vec<f64>, u32) = match *s {
        Sample::Blinn { n, h, exp } => ([n, h].concat(), exp),
        Sample::Phong { n, l, v, exp } => ([n, l, v].concat(), exp),
        Sample::Core { x, exp } => (vec![x], exp),
    };
    let mut out: Vec<String> = floats.iter().map(|v| format!("{v}")).collect();
    out.push(exp.to_string());
    out.join(",")
}

/// Reads a CSV of float inputs with a header line. Columns, exactly these names in this order
/// (see [`csv_header`]): blinn `nx,ny,nz,hx,hy,hz,n`, phong `nx,ny,nz,lx,ly,lz,vx,vy,vz,n`,
/// core (whatever the front end) `x,n`.
///
/// Whitespace around fields is allowed, and empty lines at the end; `#` comment lines, empty
/// lines before the last row, and a file with a header but no rows are errors. Values must be
/// finite; vector components within `[-2, 2]` (the input format holds `[-2, 2)`: 2 itself
/// saturates, which is the quantiser's business); core `x` within `[0, 2)` radians; `n` an
/// integer (`3` or `3.0`) in `1..=n_max`. Every error is `Error::Inputs` with the 1-based line
/// and a message naming the column or the problem.
pub fn read_csv(path: &Path, front: FrontEnd, arg: ArgMode, n_max: u32) -> Result<Vec<Sample>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_csv(path, &text, front, arg, n_max)
}

/// Parses the text of an inputs CSV as [`read_csv`] does; `path` only names the file in
/// errors. The fuzz target calls this.
pub fn parse_csv(
    path: &Path,
    text: &str,
    front: FrontEnd,
    arg: ArgMode,
    n_max: u32,
) -> Result<Vec<Sample>> {
    let err = |line: usize, msg: String| Error::Inputs {
        path: path.to_path_buf(),
        line,
        msg,
    };
    let shape = Shape::of(front, arg);
    let header = csv_header(front, arg);
    let columns: Vec<&str> = header.split(',').collect();

    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<&str> = text.lines().collect();
    // Trailing empty lines are allowed; everything up to the last non-empty line is checked.
    let used = lines
        .iter()
        .rposition(|l| !l.trim().is_empty())
        .map_or(0, |i| i + 1);
    if used == 0 {
        return Err(err(
            1,
            format!("the file is empty: expected the header `{header}`"),
        ));
    }

    let got: Vec<&str> = lines[0].split(',').map(str::trim).collect();
    if got != columns {
        let detail = match columns.iter().zip(&got).position(|(a, b)| a != b) {
            Some(i) => format!(
                "column {} is `{}`, expected `{}`",
                i + 1,
                got[i],
                columns[i]
            ),
            None => format!("{} columns, expected {}", got.len(), columns.len()),
        };
        return Err(err(
            1,
            format!(
                "header `{}` does not match ({detail}): expected `{header}` for {}",
                lines[0].trim(),
                mode_name(front, arg)
            ),
        ));
    }
    if used == 1 {
        return Err(err(2, format!("no data rows after the header `{header}`")));
    }

    let mut samples = Vec::with_capacity(used - 1);
    for (i, raw) in lines[1..used].iter().enumerate() {
        let line = i + 2;
        let row = raw.trim();
        if row.is_empty() {
            return Err(err(
                line,
                "empty line (empty lines are allowed only at the end of the file)".into(),
            ));
        }
        if row.starts_with('#') {
            return Err(err(line, "comment lines (`#`) are not allowed".into()));
        }
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != columns.len() {
            return Err(err(
                line,
                format!(
                    "{} fields, expected {} (`{header}`)",
                    fields.len(),
                    columns.len()
                ),
            ));
        }
        let mut values = Vec::with_capacity(fields.len());
        for (&col, &field) in columns.iter().zip(&fields) {
            let v = parse_finite(field).map_err(|m| err(line, format!("column `{col}`: {m}")))?;
            let range = if col == "n" {
                check_exp(v, n_max)
            } else if col == "x" {
                check_range(v, 0.0, 2.0, true, " radians")
            } else {
                check_range(v, -2.0, 2.0, false, "")
            };
            range.map_err(|m| err(line, format!("column `{col}`: `{field}` {m}")))?;
            values.push(v);
        }
        let exp = values[values.len() - 1] as u32;
        let vec3 = |k: usize| [values[k], values[k + 1], values[k + 2]];
        samples.push(match shape {
            Shape::Blinn => Sample::Blinn {
                n: vec3(0),
                h: vec3(3),
                exp,
            },
            Shape::Phong => Sample::Phong {
                n: vec3(0),
                l: vec3(3),
                v: vec3(6),
                exp,
            },
            Shape::Core => Sample::Core { x: values[0], exp },
        });
    }
    Ok(samples)
}

fn mode_name(front: FrontEnd, arg: ArgMode) -> String {
    match arg {
        ArgMode::Core => "core mode".into(),
        _ => format!("the {front} front end"),
    }
}

fn parse_finite(field: &str) -> std::result::Result<f64, String> {
    // Rust's parser accepts "nan" and "inf": they parse, and are then rejected by name.
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("`{field}` is not finite")),
        Err(_) if field.is_empty() => Err("empty field is not a number".into()),
        Err(_) => Err(format!("`{field}` is not a number")),
    }
}

fn check_exp(v: f64, n_max: u32) -> std::result::Result<(), String> {
    if v.fract() != 0.0 {
        return Err("is not an integer (the exponent n must be)".into());
    }
    if v < 1.0 || v > n_max as f64 {
        return Err(format!("is outside 1..={n_max} (n_max)"));
    }
    Ok(())
}

fn check_range(
    v: f64,
    lo: f64,
    hi: f64,
    open: bool,
    unit: &str,
) -> std::result::Result<(), String> {
    let above = if open { v >= hi } else { v > hi };
    if v < lo || above {
        let close = if open { ')' } else { ']' };
        return Err(format!("is outside [{lo}, {hi}{close}{unit}"));
    }
    Ok(())
}

/// The mirror vector `R = 2 (L . N) N - L`.
fn reflect(n: [f64; 3], l: [f64; 3]) -> [f64; 3] {
    sub(scale(n, 2.0 * dot(l, n)), l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    const MODES: [(FrontEnd, ArgMode); 3] = [
        (FrontEnd::Blinn, ArgMode::Angle),
        (FrontEnd::Phong, ArgMode::Cosine),
        (FrontEnd::Phong, ArgMode::Core),
    ];

    fn take(
        kind: Workload,
        front: FrontEnd,
        arg: ArgMode,
        n_max: u32,
        seed: u64,
        count: usize,
    ) -> Vec<Sample> {
        Generator::new(kind, front, arg, n_max, seed)
            .take(count)
            .collect()
    }

    fn vectors(s: &Sample) -> Vec<[f64; 3]> {
        match *s {
            Sample::Blinn { n, h, .. } => vec![n, h],
            Sample::Phong { n, l, v, .. } => vec![n, l, v],
            Sample::Core { .. } => vec![],
        }
    }

    /// `cos gamma` as the device's front end defines it.
    fn cos_gamma(s: &Sample) -> f64 {
        match *s {
            Sample::Blinn { n, h, .. } => dot(n, h),
            Sample::Phong { n, l, v, .. } => dot(v, reflect(n, l)),
            Sample::Core { x, .. } => x.cos(),
        }
    }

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
    fn hard_has_the_spec_cases() {
        for n_max in [1, 5, 1000] {
            let b = hard_cases(FrontEnd::Blinn, ArgMode::Angle, n_max);
            let z = [0.0, 0.0, 1.0];
            for e in [1, n_max] {
                assert!(b.contains(&Sample::Blinn { n: z, h: z, exp: e }));
            }
            assert!(b.iter().any(|s| vectors(s).contains(&ZERO)));
            assert!(b.iter().any(|s| cos_gamma(s) < -0.99));
            assert!(b.iter().any(|s| cos_gamma(s) == 0.0));
            assert!(b.iter().any(|s| cos_gamma(s) > 1.0 + 1e-5));

            let p = hard_cases(FrontEnd::Phong, ArgMode::Cosine, n_max);
            for e in [1, n_max] {
                assert!(p.contains(&Sample::Phong {
                    n: z,
                    l: z,
                    v: z,
                    exp: e
                }));
            }
            for k in 0..3 {
                assert!(
                    p.iter().any(|s| vectors(s)[k] == ZERO),
                    "zero vector in slot {k}"
                );
            }
            assert!(p.iter().any(|s| cos_gamma(s) < -0.99));

            let c = hard_cases(FrontEnd::Blinn, ArgMode::Core, n_max);
            for e in [1, n_max] {
                assert!(c.contains(&Sample::Core { x: 0.0, exp: e }));
                assert!(c.contains(&Sample::Core {
                    x: 2.0 - (-16f64).exp2(),
                    exp: e
                }));
            }
            for s in b.iter().chain(&p).chain(&c) {
                assert!((1..=n_max).contains(&s.exp()), "{s:?}");
            }
        }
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

    fn write(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f.flush().unwrap();
        f
    }

    #[test]
    fn read_csv_round_trips_csv_fields() {
        for (front, arg) in MODES {
            let len = hard_cases(front, arg, 1000).len();
            let mut samples = take(Workload::Hard, front, arg, 1000, 2, 2 * len);
            samples.extend(take(Workload::Random, front, arg, 1000, 2, 500));
            samples.extend(take(Workload::Sphere, front, arg, 1000, 2, 50));
            let mut text = format!("{}\n", csv_header(front, arg));
            for s in &samples {
                text += &csv_fields(s);
                text += "\n";
            }
            text += "\n  \n";
            let f = write(&text);
            let back = read_csv(f.path(), front, arg, 1000).unwrap();
            assert_eq!(back.len(), samples.len());
            // Bit for bit, signed zeros included.
            for (a, b) in samples.iter().zip(&back) {
                assert_eq!(csv_fields(a), csv_fields(b));
                assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn read_csv_accepts_whitespace_and_integral_floats() {
        let f = write(" x , n \n 0.5 ,\t3\n1.0,4.0\r\n");
        let got = read_csv(f.path(), FrontEnd::Phong, ArgMode::Core, 10).unwrap();
        assert_eq!(
            got,
            vec![
                Sample::Core { x: 0.5, exp: 3 },
                Sample::Core { x: 1.0, exp: 4 }
            ]
        );
    }

    fn read_err(text: &str, front: FrontEnd, arg: ArgMode) -> (usize, String) {
        let f = write(text);
        match read_csv(f.path(), front, arg, 1000) {
            Err(Error::Inputs { line, msg, .. }) => {
                let shown = Error::Inputs {
                    path: f.path().into(),
                    line,
                    msg: msg.clone(),
                }
                .to_string();
                assert!(shown.contains(&format!("line {line}")), "{shown}");
                (line, msg)
            }
            other => panic!("{text:?}: expected an inputs error, got {other:?}"),
        }
    }

    #[test]
    fn read_csv_rejects_bad_files() {
        let bh = "nx,ny,nz,hx,hy,hz,n\n";
        let ok = "0,0,1,0,0,1,5\n";
        let cases: &[(String, usize, &[&str])] = &[
            (String::new(), 1, &["empty", "nx,ny,nz,hx,hy,hz,n"]),
            ("\n\n".into(), 1, &["empty"]),
            (
                "nx,ny,nz,lx,ly,lz,n\n0,0,1,0,0,1,5\n".into(),
                1,
                &["column 4 is `lx`, expected `hx`", bh.trim()],
            ),
            (
                "0,0,1,0,0,1,5\n".into(),
                1,
                &["header", "expected `nx,ny,nz,hx,hy,hz,n`"],
            ),
            ("nx,ny,nz,hx,hy,hz\n".into(), 1, &["6 columns, expected 7"]),
            (bh.into(), 2, &["no data rows"]),
            (
                format!("{bh}{ok}nan,0,1,0,0,1,5\n"),
                3,
                &["`nx`", "not finite"],
            ),
            (
                format!("{bh}{ok}{ok}0,0,1,0,inf,1,5\n"),
                4,
                &["`hy`", "not finite"],
            ),
            (
                format!("{bh}0,0,1,0,0,-infinity,5\n"),
                2,
                &["`hz`", "not finite"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,0\n"),
                2,
                &["`n`", "outside 1..=1000"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,1001\n"),
                2,
                &["`n`", "outside 1..=1000"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,2.5\n"),
                2,
                &["`n`", "not an integer"],
            ),
            (format!("{bh}0,0,1,0,0,1,nan\n"), 2, &["`n`", "not finite"]),
            (
                format!("{bh}{ok}0,0,1,0,0,1\n"),
                3,
                &["6 fields, expected 7"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,5,6\n"),
                2,
                &["8 fields, expected 7"],
            ),
            (
                format!("{bh}0,zero,1,0,0,1,5\n"),
                2,
                &["`ny`", "`zero` is not a number"],
            ),
            (format!("{bh}0,,1,0,0,1,5\n"), 2, &["`ny`", "not a number"]),
            (
                format!("{bh}0,0,2.5,0,0,1,5\n"),
                2,
                &["`nz`", "outside [-2, 2]"],
            ),
            (
                format!("{bh}0,0,1,-2.000001,0,1,5\n"),
                2,
                &["`hx`", "outside [-2, 2]"],
            ),
            (format!("{bh}# a comment\n{ok}"), 2, &["comment"]),
            (format!("{bh}{ok}\n{ok}"), 3, &["empty line"]),
        ];
        for (text, line, needles) in cases {
            let (got_line, msg) = read_err(text, FrontEnd::Blinn, ArgMode::Angle);
            assert_eq!(got_line, *line, "{text:?}: {msg}");
            for needle in *needles {
                assert!(msg.contains(needle), "{text:?}: `{msg}` lacks `{needle}`");
            }
        }
        // Core mode: x in [0, 2) radians.
        for (row, needle) in [
            ("2,5", "outside [0, 2)"),
            ("-0.001,5", "outside [0, 2)"),
            ("1,0", "`n`"),
        ] {
            let (line, msg) = read_err(
                &format!("x,n\n0,1\n{row}\n"),
                FrontEnd::Blinn,
                ArgMode::Core,
            );
            assert_eq!(line, 3);
            assert!(msg.contains(needle) && msg.contains('`'), "{msg}");
        }
        // The front end's header is not accepted in core mode, nor the other front end's.
        let (_, msg) = read_err(&format!("{bh}{ok}"), FrontEnd::Blinn, ArgMode::Core);
        assert!(msg.contains("expected `x,n`"), "{msg}");
        let (_, msg) = read_err(&format!("{bh}{ok}"), FrontEnd::Phong, ArgMode::Angle);
        assert!(msg.contains("nx,ny,nz,lx,ly,lz,vx,vy,vz,n"), "{msg}");
        // Edges that are allowed: |v| = 2 and n = n_max.
        let f = write(&format!("{bh}-2,0,2,0,0,1,1000\n"));
        assert_eq!(
            read_csv(f.path(), FrontEnd::Blinn, ArgMode::Angle, 1000)
                .unwrap()
                .len(),
            1
        );
    }

    #[test]
    fn read_csv_reports_a_missing_file_as_io() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("none.csv");
        assert!(matches!(
            read_csv(&missing, FrontEnd::Blinn, ArgMode::Angle, 10),
            Err(Error::Io { .. })
        ));
    }

    #[test]
    fn workload_names() {
        for w in Workload::ALL {
            assert_eq!(w.to_string().parse::<Workload>(), Ok(*w));
        }
        let e = "uniform".parse::<Workload>().unwrap_err();
        assert!(e.contains("random, sphere, hard"), "{e}");
    }
}
