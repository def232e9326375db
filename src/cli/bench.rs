//! `chebrdf bench`: the simulator's speed against Verilator on the reference RTL.

use super::config_flags::ConfigArgs;
use anyhow::{Result, bail};
use chebrdf::device::design::Design;
use chebrdf::rtl::bench;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Timed runs per figure (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Seconds each timed run aims at.
    #[arg(long, default_value_t = 0.3)]
    pub run_secs: f64,
    /// Seed of the samples and of the traffic.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Samples of each export run.
    #[arg(long, default_value_t = 200_000)]
    pub export_samples: u64,
    /// Threads of the all-cores figures [default: every core].
    #[arg(long)]
    pub threads: Option<usize>,
    /// The RTL directory [default: the crate's rtl_model/].
    #[arg(long, value_name = "DIR")]
    pub rtl: Option<PathBuf>,
    /// Skip the Verilator measurement.
    #[arg(long)]
    pub no_verilator: bool,
    /// The batch kernel: the widest the CPU has (auto), or one forced (refused where the CPU
    /// lacks it).
    #[arg(long, default_value = "auto", value_name = "auto|scalar|avx2|avx512")]
    pub kernel: chebrdf::models::fast::Kernel,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

impl BenchArgs {
    pub fn options(&self) -> Result<chebrdf::rtl::bench::Options> {
        if self.runs == 0 {
            bail!("--runs must be at least 1");
        }
        if !(self.run_secs.is_finite() && self.run_secs > 0.0) {
            bail!("--run-secs must be a positive number of seconds");
        }
        if self.export_samples == 0 {
            bail!("--export-samples must be at least 1");
        }
        let mut o = chebrdf::rtl::bench::Options {
            runs: self.runs,
            run_s: self.run_secs,
            seed: self.seed,
            export_samples: self.export_samples,
            kernel: self.kernel.resolve().map_err(anyhow::Error::msg)?,
            ..chebrdf::rtl::bench::Options::default()
        };
        if let Some(t) = self.threads {
            if t == 0 {
                bail!("--threads must be at least 1");
            }
            o.threads = t;
        }
        o.rtl = if self.no_verilator {
            None
        } else {
            Some(
                self.rtl
                    .clone()
                    .unwrap_or_else(chebrdf::rtl::cosim::default_rtl_dir),
            )
        };
        Ok(o)
    }
}

pub fn run(a: BenchArgs) -> Result<()> {
    let design = Design::new(&a.config.resolve()?)?;
    let report = bench::run(&design, &a.options()?)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", bench::table(&report));
    }
    Ok(())
}
