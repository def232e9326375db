//! `chebrdf synth`: the reference RTL synthesised with Yosys and placed and routed with
//! nextpnr-ice40, beside the estimate.

use super::config_flags::ConfigArgs;
use anyhow::Result;
use chebrdf::device::config::Config;
use chebrdf::device::design::Design;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct SynthArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Also place and route each pipeline stage alone and report its Fmax beside the
    /// estimate's; when the whole unit does not fit the part, `fmax_mhz` is the slowest
    /// stage's (routing between stages left out).
    #[arg(long)]
    pub per_stage: bool,
    /// The RTL directory [default: the crate's rtl_model/].
    #[arg(long, value_name = "DIR")]
    pub rtl: Option<PathBuf>,
    /// Skip the CMOS transistor count (one Yosys run less).
    #[arg(long)]
    pub no_transistors: bool,
    /// Skip place and route (no Fmax).
    #[arg(long)]
    pub no_pnr: bool,
    /// nextpnr's placer seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Copy the work directory (wrapper, netlist, logs, reports) to DIR.
    #[arg(long, value_name = "DIR")]
    pub keep: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

impl SynthArgs {
    /// The options for `cfg` (its part: --part).
    pub fn options(&self, cfg: &Config) -> chebrdf::rtl::synth::Options {
        let mut o = chebrdf::rtl::synth::Options::new(cfg.part());
        if let Some(r) = &self.rtl {
            o.rtl = r.clone();
        }
        o.transistors = !self.no_transistors;
        o.place_and_route = !self.no_pnr;
        o.seed = self.seed;
        o.per_stage = self.per_stage;
        o.keep = self.keep.clone();
        o
    }
}

pub fn run(a: SynthArgs) -> Result<()> {
    let design = Design::new(&a.config.resolve()?)?;
    let r = chebrdf::rtl::synth::synth(&design, &a.options(&design.cfg))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", chebrdf::rtl::synth::summary(&r));
    }
    Ok(())
}
