//! `chebrdf sweep-merge`: the JSON outputs of one sweep's shards joined.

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
    /// Write one CSV row per point to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Print the merged result as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the merged JSON result to FILE (atomically).
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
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
    super::sweep::output(&r, a.csv.as_deref(), a.out.as_deref(), a.json)
}
