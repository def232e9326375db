//! `chebrdf sweep-merge`: the JSON outputs of one sweep's shards joined.

use super::sweep::{ResultFlags, ResultHelp};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct SweepMergeArgs {
    /// The shards' JSON files (`sweep --shard K/N --json`).
    #[arg(required = true, value_name = "FILE.json")]
    pub files: Vec<PathBuf>,
    /// As for sweep.
    #[arg(long, value_name = "E")]
    pub target_lsb: Option<f64>,
    /// As for sweep.
    #[arg(long, default_value = "ideal")]
    pub against: chebrdf::runs::sweep::Against,
    #[command(flatten)]
    pub output: ResultFlags<MergeHelp>,
}

#[derive(Clone)]
pub struct MergeHelp;

impl ResultHelp for MergeHelp {
    const JSON: &'static str = "Print the merged result as JSON instead of the table";
    const OUT: &'static str = "Write the merged JSON result to FILE (atomically)";
}

pub fn run(a: SweepMergeArgs) -> Result<()> {
    let mut parts = Vec::new();
    for f in &a.files {
        let text =
            std::fs::read_to_string(f).map_err(|e| anyhow::anyhow!("{}: {e}", f.display()))?;
        parts.push(
            serde_json::from_str(&text)
                .map_err(|e| anyhow::anyhow!("{}: not a sweep result: {e}", f.display()))?,
        );
    }
    let r = chebrdf::runs::sweep::merge(parts, a.against, a.target_lsb)?;
    a.output.write(&r)
}
