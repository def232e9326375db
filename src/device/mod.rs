//! The device: its configuration, the format of every signal, the Chebyshev coefficients,
//! the hardware blocks, the shared front end and the units behind it, and their
//! composition into a [`design::Design`] whose [`datapath`] every model runs.
//!
//! Inside the folder the imports run down this list: `design` (and `param`) use `units`
//! and `front`, which use `stage` (the descriptor each stage kind implements), which uses
//! `datapath` (stage kinds, tokens), `formats`, `blocks`, `coeffs` and `config`.

pub mod blocks;
pub mod coeffs;
pub mod config;
pub mod datapath;
pub mod describe;
pub mod design;
pub mod formats;
pub mod front;
pub mod param;
pub mod stage;
pub mod units;
