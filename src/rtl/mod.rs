//! The bridge to the Verilog of `rtl_model/`: vector files (`export`), co-simulation under
//! Icarus and Verilator (`cosim`), Yosys and nextpnr (`synth`), the speed bench, and the
//! mutation score of a vector set (`mutate`).

pub mod bench;
pub mod cosim;
pub mod export;
pub mod mutate;
pub mod synth;
