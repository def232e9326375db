//! `chebrdf cosim`: the reference RTL testbench run on a vector set in Icarus Verilog or
//! Verilator; the exit status is its verdict. With `--coverage`, Verilator's line and toggle
//! coverage of the unit per module.

use anyhow::{Result, bail};
use chebrdf::device::config::Unit;
use chebrdf::rtl::cosim;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct CosimArgs {
    /// The simulator: icarus or verilator [default: icarus; verilator with --coverage].
    #[arg(long)]
    pub sim: Option<chebrdf::rtl::cosim::Simulator>,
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
    /// Build under Verilator with line and toggle coverage and report, per module of the
    /// unit, the lines never reached and the bits that never toggled both ways.
    #[arg(long, conflicts_with = "vcd")]
    pub coverage: bool,
    /// With --coverage: also run the range walk (src/rtl/ranges.rs: the RTL over every d
    /// code and every key x in_exp pair, minutes) and count the bits it never moves as
    /// constant.
    #[arg(long, requires = "coverage")]
    pub ranges: bool,
    /// With --coverage: print the report as JSON.
    #[arg(long, requires = "coverage")]
    pub json: bool,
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
    if a.coverage {
        if a.sim == Some(cosim::Simulator::Icarus) {
            bail!("--coverage runs in Verilator (Icarus has no coverage): leave out --sim icarus");
        }
        let mut c = chebrdf::rtl::coverage::run(&a.rtl_dir(), &a.dir)?;
        let mut constant = chebrdf::rtl::mutate::constant_bits(&a.rtl_dir(), &a.dir)?;
        if a.ranges {
            let w = chebrdf::rtl::ranges::walk(&a.rtl_dir(), &a.dir, Default::default())?;
            constant.extend(chebrdf::rtl::ranges::names(&w));
            c.range_walk = Some(w.figures);
        }
        chebrdf::rtl::coverage::with_constants(&mut c, &constant);
        if a.json {
            println!("{}", serde_json::to_string_pretty(&c)?);
        } else {
            print!("{}", chebrdf::rtl::coverage::table(&c));
        }
        if !c.pass {
            bail!("the RTL disagrees with the vectors ({})", c.verdict);
        }
        return Ok(());
    }
    let sim = a.sim.unwrap_or(cosim::Simulator::Icarus);
    let verdict = cosim::cosim(sim, &a.rtl_dir(), &a.dir, a.vcd.as_deref())?;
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
