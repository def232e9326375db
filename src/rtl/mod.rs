//! The bridge to the Verilog of `rtl_model/`: vector files (`export`), co-simulation under
//! Icarus and Verilator (`cosim`), Yosys and nextpnr (`synth`), and the speed bench.

pub mod bench;
pub mod cosim;
pub mod export;
pub mod synth;
