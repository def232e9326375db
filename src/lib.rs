//! chebrdf: a cycle-accurate, bit-true simulator of a hardware unit that computes the specular
//! term `cos^n(gamma)` of the Phong and Blinn models with a quadratic `A(n) x^2 + B(n) x + C(n)`
//! whose coefficients come from Chebyshev interpolation (Romanyuk et al., 2022).
//!
//! The folders are the layers of the block diagram, each depending only on those above it
//! in this list (docs/design.md section 0 has the table of what may import what):
//!
//! * [`hw`]: generic hardware machinery (fixed-point formats and the requantiser, the
//!   clocked pipeline, waveforms), nothing about BRDFs;
//! * [`cost`]: area and delay of the primitives, the parts, and the cut chooser over a
//!   stage's segments; nothing about BRDFs either;
//! * [`device`]: the unit itself: configuration, formats, the Chebyshev coefficients, the
//!   [`device::blocks`] (one file per hardware block), the shared front end and the units
//!   behind it ([`device::units`]), their composition into a design and its datapath;
//! * [`models`]: ideal, float golden, cycle-accurate and fast models of a design, and its
//!   cost estimate;
//! * [`inputs`]: where samples come from (workloads, CSV, OBJ meshes, hard cases);
//! * [`runs`]: what runs a design on samples (sim, verify, certify, sweep);
//! * [`rtl`]: the bridge to the Verilog (vectors, co-simulation, synthesis, bench);
//! * [`study`]: the comparison with other methods, the report, renders;
//! * [`flow`]: flows over all of the above (`design`: from a requirement to an RTL package);
//! * [`interop`]: the bit-true model on rows of port codes, as the Python package and the
//!   C ABI (`bindings/`) call it;
//! * [`io`]: atomic output files and plots (used from `runs` up; imports only `error`).

pub mod cost;
pub mod device;
pub mod error;
pub mod flow;
pub mod hw;
pub mod inputs;
pub mod interop;
pub mod io;
pub mod models;
pub mod rtl;
pub mod runs;
pub mod study;

pub use error::{Error, Result};
