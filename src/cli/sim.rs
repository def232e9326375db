//! `chebrdf sim`: the device on a workload, bit-true against the float golden and the
//! cycle-accurate models; a non-zero exit when they disagree.

use super::config_flags::ConfigArgs;
use super::input_flags::InputArgs;
use anyhow::{Result, bail};
use chebrdf::device::design::Design;
use chebrdf::runs::{certify, sim};
use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Also certify the design (`verify --certify`, docs/design.md section 8c): the proven
    /// bound over every exact unit input, `certified_max_err_lsb` beside `max_abs_err_lsb`
    /// (which is observed, on this run's samples) in the JSON.
    #[arg(long)]
    pub certify: bool,
    /// Write one CSV row per sample: the inputs (as --inputs takes them: `n` is the exponent,
    /// not the in_exp code, which with --n-set is its index in the set), the output code
    /// `out` and the `ideal` value.
    #[arg(long, value_name = "FILE.csv")]
    pub dump: Option<PathBuf>,
    /// Write a waveform (VCD) of the ports and stage registers.
    #[arg(long, value_name = "FILE.vcd")]
    pub vcd: Option<PathBuf>,
    /// The batch kernel: the widest the CPU has (auto), or one forced (refused where the CPU
    /// lacks it).
    #[arg(long, default_value = "auto", value_name = "auto|scalar|avx2|avx512")]
    pub kernel: chebrdf::models::fast::Kernel,
}

pub fn run(a: SimArgs) -> Result<()> {
    let cfg = a.config.resolve_with(Some(&a.input))?;
    let design = Design::new(&cfg)?;
    let opts = sim::Options {
        samples: a.input.samples(&cfg)?,
        seed: a.input.seed,
        dump: a.dump,
        vcd: a.vcd,
        progress: std::io::stderr().is_terminal(),
        kernel: a.kernel.resolve().map_err(anyhow::Error::msg)?,
    };
    let report = sim::run(&design, &opts)?;
    let cert = if a.certify {
        let o = certify::CertifyOptions {
            progress: std::io::stderr().is_terminal(),
            ..certify::CertifyOptions::default()
        };
        Some(certify::certify(&design, &o)?)
    } else {
        None
    };
    if a.json {
        let mut v = serde_json::to_value(&report)?;
        if let (Some(c), Some(m)) = (&cert, v.as_object_mut()) {
            m.insert(
                "certified_max_err_lsb".into(),
                c.certified_max_err_lsb.into(),
            );
            m.insert(
                "certificate".into(),
                serde_json::json!({
                    "datapath_lsb": c.datapath_max_err_lsb,
                    "input_rounding_lsb": c.input_rounding_lsb,
                    "output_rounding_lsb": c.output_rounding_lsb,
                    "at": c.at,
                    "bands": c.bands,
                    "correctly_rounded": c.correctly_rounded,
                    "elapsed_s": c.elapsed_s,
                }),
            );
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}", sim::summary(&design, &report));
        if let Some(c) = &cert {
            print!("{}", certify::summary(c, None));
        }
    }
    if !report.bit_exact {
        bail!(
            "the models disagree: {} mismatches ({} golden, {} cycle)",
            report.mismatches,
            report.mismatches_golden,
            report.mismatches_cycle
        );
    }
    Ok(())
}
