//! `chebrdf estimate`: area, latency, interval and critical path from the cost model.

use super::config_flags::ConfigArgs;
use anyhow::Result;
use chebrdf::device::design::Design;
use clap::Args;

#[derive(Args)]
pub struct EstimateArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: EstimateArgs) -> Result<()> {
    let design = Design::new(&a.config.resolve()?)?;
    let e = chebrdf::models::estimate::estimate(&design, design.cfg.part());
    if a.json {
        println!("{}", serde_json::to_string_pretty(&e)?);
    } else {
        print!("{}", chebrdf::models::estimate::summary(&design, &e));
    }
    Ok(())
}
