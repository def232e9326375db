//! The plain data of an export, below every other file of the folder: what an export takes
//! ([`Options`], [`MidReset`]) and what it made ([`Counts`], [`FileInfo`], [`Summary`],
//! and the line [`summary_text`] the CLI prints). `run` fills them, `drive` counts into
//! [`Counts`], `staged` makes a [`FileInfo`] per file and `manifest` writes and reads them.

use super::layout::Layout;
use crate::inputs::source::SampleSource;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Where the mid-run reset pulse goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MidReset {
    /// None.
    Off,
    /// At cycle `reset_cycles + interval * samples / 3`: inside the run, since taking the
    /// samples alone needs `interval * samples` cycles.
    #[default]
    Auto,
    /// At this cycle (no pulse if the run ends before).
    At(u64),
}

impl std::str::FromStr for MidReset {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "none" | "off" => Ok(MidReset::Off),
            "auto" => Ok(MidReset::Auto),
            _ => s
                .parse()
                .map(MidReset::At)
                .map_err(|_| format!("`{s}` is not a cycle number, `auto` or `none`")),
        }
    }
}

/// What to export.
pub struct Options {
    pub samples: SampleSource,
    pub seed: u64,
    pub mid_reset: MidReset,
    /// Where the samples came from, for the manifest (`random`, `csv sha256:...`).
    pub source: String,
    /// Also write the cycle-accurate model's waveform of exactly these cycles.
    pub vcd: Option<PathBuf>,
    /// Replace an existing vector set.
    pub force: bool,
    /// Append the directed samples (`directed`) after `samples`.
    pub directed: bool,
}

/// What the vectors contain (`manifest.json`, `counts`).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    pub cycles: u64,
    /// Samples offered to the device (each is accepted once).
    pub samples: u64,
    /// Outputs taken (out_valid and ce high): samples minus those flushed by a reset.
    pub outputs: u64,
    pub flushed_by_reset: u64,
    pub reset_cycles: u64,
    /// Cycles with `ce` low.
    pub stall_cycles: u64,
    /// Cycles with `in_valid` low.
    pub bubble_cycles: u64,
    /// Enabled cycles with `in_valid` high and `in_ready` low (the source waits).
    pub input_waits: u64,
    /// Overflow events of the bit-true model over all samples.
    pub saturations: u64,
    pub wraps: u64,
}

/// The summary of an export.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub dir: PathBuf,
    pub latency: usize,
    pub interval: usize,
    pub mid_reset_at: Option<u64>,
    pub counts: Counts,
    pub files: BTreeMap<String, FileInfo>,
}

/// A file of the set, as the manifest lists it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileInfo {
    pub sha256: String,
    pub bytes: u64,
    pub lines: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layout: Option<Layout>,
}

/// The readable summary `export` prints.
pub fn summary_text(s: &Summary) -> String {
    let c = &s.counts;
    let reset = match s.mid_reset_at {
        Some(m) if m < c.cycles => {
            format!("mid-run reset at cycle {m} flushed {}", c.flushed_by_reset)
        }
        Some(m) => format!("mid-run reset at cycle {m} lies past the end: none"),
        None => "no mid-run reset".into(),
    };
    format!(
        "wrote {dir}: {cyc} cycles, {n} samples, {out} outputs; {reset}; {st} stall, {bu} bubble cycles; latency {lat}, interval {ii}; saturations {sat}, wraps {wr}",
        dir = s.dir.display(),
        cyc = c.cycles,
        n = c.samples,
        out = c.outputs,
        st = c.stall_cycles,
        bu = c.bubble_cycles,
        lat = s.latency,
        ii = s.interval,
        sat = c.saturations,
        wr = c.wraps,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mid_reset_parses() {
        assert_eq!("none".parse::<MidReset>(), Ok(MidReset::Off));
        assert_eq!("auto".parse::<MidReset>(), Ok(MidReset::Auto));
        assert_eq!("17".parse::<MidReset>(), Ok(MidReset::At(17)));
        assert!("x".parse::<MidReset>().is_err());
    }
}
