//! Generic hardware machinery, free of anything about BRDFs: runtime fixed-point formats and
//! the one requantiser (`fixed_point`), the lanes that block arithmetic is written over
//! (`lane`), the clocked pipeline with valid, ce, reset and shared resources (`clock`), VCD
//! waveforms (`waveform`), and the golden-section search the coefficient fits share
//! (`search`).

pub mod clock;
pub mod fixed_point;
pub mod lane;
pub mod search;
pub mod waveform;
