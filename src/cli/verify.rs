//! `chebrdf verify`: the device checked over a whole input space; a non-zero exit if any
//! check fails.

use super::config_flags::ConfigArgs;
use anyhow::{Result, bail};
use chebrdf::device::design::Design;
use chebrdf::runs::{certify, verify};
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
    /// The certified error bound (docs/design.md section 8c): the largest error any exact
    /// unit input can produce against ideal cos^n, proven (the front end's rounding bound
    /// composed with every code of the datapath for every n), its parts, and the observed
    /// maximum of a sampled workload beside it. With --exhaustive, both run.
    #[arg(long)]
    pub certify: bool,
    /// --certify over these exponents only (the bound for a unit that serves only them, as
    /// `design` judges a scene's materials; the observed maximum is over them too).
    #[arg(long, value_name = "N,N,...", requires = "certify")]
    pub exponents: Option<String>,
    /// Samples of the random workload (plus the hard cases) whose observed maximum
    /// --certify prints beside the bound.
    #[arg(long, default_value_t = 200_000, value_name = "N")]
    pub observe: usize,
    /// Seed of that workload.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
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
    if !a.exhaustive && !a.certify {
        bail!("verify needs --exhaustive or --certify");
    }
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    if !a.exhaustive {
        return run_certify(&a, &design, None);
    }
    let opts = verify::Options {
        threads: a.threads,
        progress: std::io::stderr().is_terminal(),
        reference: a.reference,
        kernel: a.kernel.resolve().map_err(anyhow::Error::msg)?,
    };
    let report = verify::exhaustive(&design, &opts)?;
    if a.certify {
        run_certify(&a, &design, Some(&report))?;
    } else if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}", verify::summary(&report));
    }
    if !report.pass {
        bail!("verify --exhaustive failed: {}", report.failures.join("; "));
    }
    Ok(())
}

/// `--certify`: the bound, its parts and the observed maximum (with `--exhaustive`'s report
/// beside them under `exhaustive` in the JSON); a non-zero exit if a sample exceeds it.
fn run_certify(a: &VerifyArgs, design: &Design, ex: Option<&verify::Exhaustive>) -> Result<()> {
    let opts = certify::CertifyOptions {
        threads: a.threads,
        progress: std::io::stderr().is_terminal(),
        code_by_code: false,
        exponents: match &a.exponents {
            Some(list) => Some(
                list.split(',')
                    .map(|v| {
                        v.trim()
                            .parse::<u32>()
                            .map_err(|_| anyhow::anyhow!("--exponents: `{v}` is not an integer"))
                    })
                    .collect::<Result<Vec<u32>>>()?,
            ),
            None => None,
        },
    };
    let c = certify::certify(design, &opts)?;
    let o = certify::observe(design, &c, a.observe, a.seed);
    if a.json {
        let mut v = serde_json::json!({
            "config": chebrdf::device::describe::short(design),
            "certified_max_err_lsb": c.certified_max_err_lsb,
            "parts": {
                "datapath_lsb": c.datapath_max_err_lsb,
                "input_rounding_lsb": c.input_rounding_lsb,
                "output_rounding_lsb": c.output_rounding_lsb,
            },
            "observed_max_err_lsb": o.max_abs_err_lsb,
            "observed": o,
            "certificate": c,
        });
        if let Some(ex) = ex {
            v["exhaustive"] = serde_json::to_value(ex)?;
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        if let Some(ex) = ex {
            println!("{}", verify::summary(ex));
        }
        println!("{}", chebrdf::device::describe::short(design));
        print!("{}", certify::summary(&c, Some(&o)));
    }
    if o.past_bound > 0 {
        bail!(
            "{} samples exceed their certified bound: the proof does not hold",
            o.past_bound
        );
    }
    Ok(())
}
