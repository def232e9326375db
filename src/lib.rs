//! chebrdf: a cycle-accurate, bit-true simulator of a hardware unit that computes the specular
//! term `cos^n(gamma)` of the Phong and Blinn models with a quadratic `A(n) x^2 + B(n) x + C(n)`
//! whose coefficients come from Chebyshev interpolation (Romanyuk et al., 2022).
//!
//! Generic machinery (`fixed_point`, `clock`, `waveform`) is kept apart from the device's
//! blocks (`dot_product`, `reflect`, `angle_unit`, `cosine_unit`, `coeff_rom`, `horner`,
//! `clamp`), their composition (`design`, `datapath`, `cycle`), the reference models
//! (`ideal`, `golden`) and the runs built on them (`workload`, `sim`).

pub mod angle_unit;
pub mod bench;
pub mod clamp;
pub mod clock;
pub mod coeff_rom;
pub mod coeffs;
pub mod config;
pub mod cosim;
pub mod cosine_unit;
pub mod cost;
pub mod cycle;
pub mod datapath;
pub mod design;
pub mod dot_product;
pub mod error;
pub mod estimate;
pub mod export;
pub mod fast;
pub mod fixed_point;
pub mod golden;
pub mod horner;
pub mod ideal;
pub mod methods;
pub mod obj;
pub mod output;
pub mod plot;
pub mod reflect;
pub mod render;
pub mod report;
pub mod sim;
pub mod sweep;
pub mod synth;
pub mod verify;
pub mod waveform;
pub mod workload;

pub use error::{Error, Result};
