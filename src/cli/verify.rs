//! `chebrdf verify`: the device checked over a whole input space; a non-zero exit if any
//! check fails.

use super::config_flags::ConfigArgs;
use anyhow::{Result, bail};
use chebrdf::device::design::Design;
use chebrdf::runs::verify;
use clap::Args;
use std::io::IsTerminal;

#[derive(Args)]
pub struct VerifyArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Every argument code for every n (core mode), or the stated sub-space of the vector
    /// front ends (every d code into the argument unit, composed with every argument code).
    #[arg(long)]
    pub exhaustive: bool,
    /// Worker threads; the report is the same for any count [default: RAYON_NUM_THREADS if
    /// set, else every core].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also compare the reference model (Design::eval) on every point of the core scan,
    /// besides the float golden model (slower; tests/fast.rs checks the fast model against it).
    #[arg(long)]
    pub reference: bool,
    /// The batch kernel: the widest the CPU has (auto), or one forced (refused where the CPU
    /// lacks it).
    #[arg(long, default_value = "auto", value_name = "auto|scalar|avx2|avx512")]
    pub kernel: chebrdf::models::fast::Kernel,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: VerifyArgs) -> Result<()> {
    let design = Design::new(&a.config.resolve()?)?;
    if !a.exhaustive {
        bail!("verify needs --exhaustive (the only mode so far)");
    }
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    let opts = verify::Options {
        threads: a.threads,
        progress: std::io::stderr().is_terminal(),
        reference: a.reference,
        kernel: a.kernel.resolve().map_err(anyhow::Error::msg)?,
    };
    let report = verify::exhaustive(&design, &opts)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}", verify::summary(&report));
    }
    if !report.pass {
        bail!("verify --exhaustive failed: {}", report.failures.join("; "));
    }
    Ok(())
}
