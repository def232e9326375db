//! `chebrdf cosim`: the reference RTL testbench run on a vector set in Icarus Verilog or
//! Verilator; the exit status is its verdict.

use anyhow::{Result, bail};
use chebrdf::device::config::Unit;
use chebrdf::rtl::cosim;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct CosimArgs {
    /// The simulator: icarus or verilator.
    #[arg(long, default_value = "icarus")]
    pub sim: chebrdf::rtl::cosim::Simulator,
    /// The RTL directory [default: the crate's rtl_model/].
    #[arg(long, value_name = "DIR")]
    pub rtl: Option<PathBuf>,
    /// Dump the RTL simulation's waveform (VCD) to this file.
    #[arg(long, value_name = "FILE.vcd")]
    pub vcd: Option<PathBuf>,
    /// The unit the set must be of (paper or explog): an error before any simulation if the
    /// set's manifest says otherwise. The testbench takes the unit from the set itself.
    #[arg(long)]
    pub unit: Option<Unit>,
    /// The vector directory (from `chebrdf export`).
    pub dir: PathBuf,
}

impl CosimArgs {
    /// Checks `--unit` against the set's `manifest.json`.
    pub fn check_unit(&self) -> Result<()> {
        let Some(want) = self.unit else {
            return Ok(());
        };
        let have = chebrdf::rtl::export::Manifest::read(&self.dir)?.unit();
        if have != want {
            bail!(
                "{}: the vector set is of the {have} unit, not {want} (--unit {want})",
                self.dir.display()
            );
        }
        Ok(())
    }

    pub fn rtl_dir(&self) -> PathBuf {
        self.rtl
            .clone()
            .unwrap_or_else(chebrdf::rtl::cosim::default_rtl_dir)
    }
}

pub fn run(a: CosimArgs) -> Result<()> {
    a.check_unit()?;
    let verdict = cosim::cosim(a.sim, &a.rtl_dir(), &a.dir, a.vcd.as_deref())?;
    for line in &verdict.report {
        println!("{line}");
    }
    if !verdict.pass {
        bail!(
            "the RTL disagrees with the vectors ({} mismatches)",
            verdict.mismatches
        );
    }
    Ok(())
}
