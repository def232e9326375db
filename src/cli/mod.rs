//! The command line: `Cli` and its commands, one module per command, each with its flags
//! (`...Args`) and its `run()`, which resolves the flags into the library's types, runs the
//! command and prints its table or JSON. The flags several commands share are declared once:
//! the configuration in `config_flags.rs`, the samples in `input_flags.rs`, so that `--help`
//! reads the same everywhere. `main.rs` only parses, calls [`run`] and reports the error.

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::io::Write;

// `print!` and `println!` panic when standard output fails (`> /dev/full`, a closed pipe):
// these shadow them in every command module (declared below them) with versions that return
// the failure as an error (`?`).
macro_rules! print {
    ($($t:tt)*) => { $crate::cli::emit(format_args!($($t)*))? };
}
macro_rules! println {
    ($($t:tt)*) => { $crate::cli::emit(format_args!("{}\n", format_args!($($t)*)))? };
}

mod bench;
mod coeffs;
mod config_flags;
mod cosim;
mod design;
mod estimate;
mod export;
mod input_flags;
mod mutate;
mod render;
mod report;
mod sim;
mod sweep;
mod sweep_merge;
mod synth;
mod verify;

#[derive(Parser)]
#[command(
    name = "chebrdf",
    version,
    about = "Cycle-accurate, bit-true simulator of a Chebyshev-quadratic specular (cos^n) unit",
    long_about = "Cycle-accurate, bit-true simulator of a hardware unit that computes the Phong/Blinn \
specular term cos^n(gamma) as A(n) x^2 + B(n) x + C(n) with Chebyshev-interpolated coefficients \
(Romanyuk et al., 2022). See docs/design.md for the datapath and docs/vectors.md for the files."
)]
pub struct Cli {
    #[command(subcommand)]
    pub cmd: Cmd,
}

#[derive(Subcommand)]
pub enum Cmd {
    /// Print the Chebyshev coefficients A, B, C and the interval end b(n) per exponent.
    Coeffs(coeffs::CoeffsArgs),
    /// Simulate the device on a workload: bit-true vs float golden vs cycle-accurate, and the
    /// error against ideal cos^n.
    Sim(sim::SimArgs),
    /// Write test vectors for an RTL implementation into a directory: rom.hex, stim.hex,
    /// expect.hex, params.vh, manifest.json (docs/vectors.md).
    Export(export::ExportArgs),
    /// Build and run the reference RTL testbench (rtl_model/tb_brdf.v) on a vector directory
    /// in Icarus Verilog or Verilator; the exit status is its verdict.
    Cosim(cosim::CosimArgs),
    /// Measure how many bugs a vector set catches: mutants of the reference RTL (Yosys
    /// `mutate`) run through the testbench on all cores, survivors put to an equivalence
    /// proof; non-zero exit if one survives that is not proven equivalent.
    Mutate(mutate::MutateArgs),
    /// Measure the simulator's speed (cycle-accurate, bit-true, export) against Verilator on
    /// the reference RTL at the same configuration; medians of several runs.
    Bench(bench::BenchArgs),
    /// Check the device over a whole input space: bit-true = float golden, monotonicity and
    /// the error against ideal (use --exhaustive); non-zero exit if any check fails.
    Verify(verify::VerifyArgs),
    /// Estimate area (NAND2 GE, iCE40 cells), latency, initiation interval and the critical
    /// path per stage with the Fmax it implies, from the cost model (docs/calibration.md).
    Estimate(estimate::EstimateArgs),
    /// Synthesise the reference RTL for the configuration with Yosys (synth_ice40 cells;
    /// synth + abc -g cmos transistors) and place and route it with nextpnr-ice40 (Fmax);
    /// the measured figures beside the estimate and their ratio.
    Synth(synth::SynthArgs),
    /// Sweep widths and modes over a base configuration: per point, the bit-true model's
    /// error on a workload, the cost estimate and the latency; Pareto points marked, and the
    /// cheapest point within --target-lsb. Runs the points in parallel on all cores.
    Sweep(sweep::SweepArgs),
    /// Join the JSON outputs of the shards of one sweep (`sweep --shard K/N --json`).
    SweepMerge(sweep_merge::SweepMergeArgs),
    /// Render a lit scene (the sphere or a FILE.obj) with the device on the specular term and
    /// the ideal cos^n beside it: PNG images, a difference heat map and a summary per exponent.
    Render(render::RenderArgs),
    /// Write the speed-against-error report (report.md, figures as SVG and PNG, report.json)
    /// into a directory: every comparison method and the device on one workload.
    Report(report::ReportArgs),
    /// From a requirement (a scene's samples or a range of exponents, the error allowed, the
    /// clock, the part, budgets) to the cheapest unit that meets it: both units searched with
    /// the estimate, judged by the certified bound, the best few synthesised, and with --out
    /// a package (RTL with its parameters fixed, vectors, testbench, Makefile, design.md).
    Design(design::DesignArgs),
}

/// Runs the command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Coeffs(a) => coeffs::run(a),
        Cmd::Sim(a) => sim::run(a),
        Cmd::Export(a) => export::run(a),
        Cmd::Cosim(a) => cosim::run(a),
        Cmd::Mutate(a) => mutate::run(a),
        Cmd::Bench(a) => bench::run(a),
        Cmd::Verify(a) => verify::run(a),
        Cmd::Estimate(a) => estimate::run(a),
        Cmd::Synth(a) => synth::run(a),
        Cmd::Sweep(a) => sweep::run(a),
        Cmd::SweepMerge(a) => sweep_merge::run(a),
        Cmd::Render(a) => render::run(a),
        Cmd::Report(a) => report::run(a),
        Cmd::Design(a) => design::run(a),
    }
}

/// Writes to standard output. A closed pipe (`chebrdf coeffs | head`) is not an error: the
/// rest of the output is dropped and the run goes on to its own verdict and exit status.
fn emit(args: std::fmt::Arguments) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => anyhow::Context::context(r, "writing to standard output"),
    }
}

/// The error and its causes on one line, `outer: cause: ...`, skipping a cause whose text
/// the message already ends with (the library's I/O errors print their source themselves),
/// with any line breaks inside a message folded into spaces.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let s = cause.to_string();
        if msg.ends_with(&s) {
            continue;
        }
        if !msg.is_empty() {
            msg += ": ";
        }
        msg += &s;
    }
    msg.split_whitespace().collect::<Vec<_>>().join(" ")
}
