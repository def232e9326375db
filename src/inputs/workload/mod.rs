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
//!
//! The folder: `generator` (the [`Generator`] and the sphere scene), `hard` (SPEC section
//! 7's hard cases), `csv` (reading and writing inputs CSV), `field` (the check of one field,
//! which the bindings share); this file holds the [`Sample`], the [`Workload`] names and the
//! limits they share.

mod csv;
mod field;
mod generator;
mod hard;

pub use csv::{CsvRows, csv_fields, csv_header, parse_csv, read_csv};
pub use field::check_field;
pub use generator::{Generator, SPHERE_EXPONENTS, SPHERE_VIEW, sphere_light};
pub use hard::hard_cases;

use crate::device::config::{ArgMode, FrontEnd};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::hw::fixed_point::SatQuantizer;
use crate::inputs::vec3::{dot, scale, sub};
use std::fmt;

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
        let q = SatQuantizer::new(self.fmt.vin);
        let qv = |a: &[f64; 3]| q.apply3(a);
        match s {
            Sample::Blinn { n, h, exp } => Input {
                v: [qv(n), qv(h), [0; 3]],
                x: 0,
                n: self.exp_code(*exp),
            },
            Sample::Phong { n, l, v, exp } => Input {
                v: [qv(n), qv(l), qv(v)],
                x: 0,
                n: self.exp_code(*exp),
            },
            Sample::Core { x, exp } => Input {
                v: [[0; 3]; 3],
                // Only core mode has the port (elsewhere the field is not read).
                x: self.x_port().map_or(0, |f| SatQuantizer::new(f).apply(*x)),
                n: self.exp_code(*exp),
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

    /// The same sample with exponent `n`.
    pub fn with_exp(mut self, n: u32) -> Sample {
        match &mut self {
            Sample::Blinn { exp, .. } | Sample::Phong { exp, .. } | Sample::Core { exp, .. } => {
                *exp = n
            }
        }
        self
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

/// The mirror vector `R = 2 (L . N) N - L`.
fn reflect(n: [f64; 3], l: [f64; 3]) -> [f64; 3] {
    sub(scale(n, 2.0 * dot(l, n)), l)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) const MODES: [(FrontEnd, ArgMode); 3] = [
        (FrontEnd::Blinn, ArgMode::Angle),
        (FrontEnd::Phong, ArgMode::Cosine),
        (FrontEnd::Phong, ArgMode::Core),
    ];

    pub(super) fn take(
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

    pub(super) fn vectors(s: &Sample) -> Vec<[f64; 3]> {
        match *s {
            Sample::Blinn { n, h, .. } => vec![n, h],
            Sample::Phong { n, l, v, .. } => vec![n, l, v],
            Sample::Core { .. } => vec![],
        }
    }

    /// `cos gamma` as the device's front end defines it.
    pub(super) fn cos_gamma(s: &Sample) -> f64 {
        match *s {
            Sample::Blinn { n, h, .. } => dot(n, h),
            Sample::Phong { n, l, v, .. } => dot(v, reflect(n, l)),
            Sample::Core { x, .. } => x.cos(),
        }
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
