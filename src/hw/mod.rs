//! Generic hardware machinery, free of anything about BRDFs: runtime fixed-point formats and
//! the one requantiser (`fixed_point`), the lanes that block arithmetic is written over
//! (`lane`), the clocked pipeline with valid, ce, reset and shared resources (`clock`), and
//! VCD waveforms (`waveform`).

pub mod clock;
pub mod fixed_point;
pub mod lane;
pub mod waveform;
