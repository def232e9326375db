//! `chebrdf report`: the speed-against-error report written into a directory.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct ReportArgs {
    /// A small workload (seconds instead of a minute; for tests and quick looks).
    #[arg(long)]
    pub quick: bool,
    /// The output directory (written atomically; an earlier report there is replaced).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Pipeline the units of the side-by-side table to this clock (MHz; as for estimate).
    #[arg(long, value_name = "MHZ")]
    pub target_mhz: Option<f64>,
    /// The part the units are estimated on: hx8k (the default) or up5k.
    #[arg(long, default_value = "hx8k")]
    pub part: chebrdf::cost::Part,
}

impl ReportArgs {
    pub fn options(&self) -> chebrdf::study::report::Options {
        let mut o = if self.quick {
            chebrdf::study::report::Options::quick()
        } else {
            chebrdf::study::report::Options::full()
        };
        o.target_mhz = self.target_mhz;
        o.part = self.part;
        if let Some(f) = self.target_mhz {
            o.command += &format!(" --target-mhz {f}");
        }
        if self.part != chebrdf::cost::Part::default() {
            o.command += &format!(" --part {}", self.part);
        }
        o
    }
}

pub fn run(a: ReportArgs) -> Result<()> {
    let r = chebrdf::study::report::run(&a.options(), &a.out)?;
    println!(
        "wrote {} ({} samples, {:.1} s)",
        a.out.join("report.md").display(),
        r.samples,
        r.elapsed_s
    );
    Ok(())
}
