//! The bridge to the Verilog of `rtl_model/`: vector files (`export`), co-simulation under
//! Icarus and Verilator (`cosim`), Yosys and nextpnr (`synth`), the speed bench, and the
//! strength of a vector set: its mutation score (`mutate`) and coverage (`coverage`), and
//! the smallest set found that keeps both (`regression`).

pub mod bench;
pub mod cosim;
pub mod coverage;
pub mod export;
pub mod mutate;
pub mod ranges;
pub mod regression;
pub mod synth;
