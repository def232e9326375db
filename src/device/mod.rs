//! The device: its configuration, the format of every signal, the Chebyshev coefficients,
//! the hardware blocks, and their composition into a [`design::Design`] whose
//! [`datapath`] every model runs.

pub mod blocks;
pub mod coeffs;
pub mod config;
pub mod datapath;
pub mod describe;
pub mod design;
pub mod formats;
pub mod param;
