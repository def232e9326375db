//! Test vectors for an RTL implementation of the device: the cycle-accurate model's ports,
//! cycle by cycle, as `$readmemh` files, with the coefficient ROM, the Verilog parameters of
//! the configuration and a manifest (docs/vectors.md specifies every file).
//!
//! ```text
//!   samples --quantize_input--> (input, bit-true out) --> Driver<TimingPipe> -CycleRecord--+
//!   (on a thread of their own,     (bubbles, stalls, resets; with --vcd:              |
//!    Fast in batches)               cycle::Driver and Design::eval)                   |
//!        +----------------------------------------------------------------------------+
//!        +--> stim.hex    reset, ce, in_valid, in_exp, in_* (one line per cycle)
//!        +--> expect.hex  in_ready, out_valid, out      (one line per cycle)
//!   Design --> rom.hex, params.vh;  counts + SHA-256 of the four --> manifest.json
//!   (explog: log_rom.hex and exp_rom.hex, its two segment tables, instead of rom.hex)
//! ```
//!
//! The formats are pure functions of the design and the records (bytes out); where the bytes
//! go is decided in one place, [`StagedDir`] (over
//! [`output::StagedDir`](crate::io::output::StagedDir)): a temporary directory beside the
//! destination, renamed into place once every file is complete, so a failed or killed export
//! never leaves a half-written vector set under the user's name.
//!
//! The folder, from the top down: `run` (the export itself), which uses `drive` (the fast
//! models driven with `cycle::Driver`'s traffic), `manifest` (the typed `manifest.json`,
//! written and read), `params` (`params.vh`), `staged` (where the bytes go) and `layout`
//! (the packed words of the `.hex` files); all of them use `set` (the options and counts of
//! an export, its summary). This file holds the file names, the errors and the destination
//! policy.

mod directed;
mod drive;
mod layout;
mod manifest;
mod params;
mod run;
mod set;
mod staged;

pub use directed::samples as directed_samples;
pub use layout::{
    Field, Layout, WORD_LIMBS, expect_array, expect_layout, expect_values, rom_hex, rom_layout,
    seg_hex, seg_layout, stim_layout, stim_values, stim_values_into,
};
pub use manifest::{
    AngleInfo, CutInfo, ExplogFormatsInfo, ExplogInfo, ExplogWidthsInfo, FormatsInfo, Manifest,
    RegressionInfo, SegInfo, SetEntry, TrafficInfo, WidthsInfo,
};
pub use params::{params_vh, unit_of_params};
pub use run::export;
pub use set::{Counts, FileInfo, MidReset, Options, Summary, summary_text};
pub use staged::{StagedDir, StagedFile};

use std::path::{Path, PathBuf};

/// The file names of a vector set.
pub const ROM_HEX: &str = "rom.hex";
/// The explog unit's two segment tables (its sets have no `rom.hex`).
pub const LOG_ROM_HEX: &str = "log_rom.hex";
pub const EXP_ROM_HEX: &str = "exp_rom.hex";
pub const STIM_HEX: &str = "stim.hex";
pub const EXPECT_HEX: &str = "expect.hex";
pub const PARAMS_VH: &str = "params.vh";
pub const MANIFEST: &str = "manifest.json";

/// What `manifest.json` says it is, so that `--force` replaces only a vector set.
pub const FORMAT_NAME: &str = "chebrdf-vectors";
pub const FORMAT_VERSION: u32 = 1;

/// Default sample count of `export` (smaller than `sim`'s: every sample costs RTL time).
pub const DEFAULT_COUNT: u64 = 10_000;

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error(transparent)]
    Model(#[from] crate::Error),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{0} exists and is not a chebrdf vector set (no {MANIFEST} of format `{FORMAT_NAME}`); refusing to replace it"
    )]
    NotAVectorSet(PathBuf),
    /// A `manifest.json` that is not one of this format (`reason` says where it differs).
    #[error("{path}: not a chebrdf vector manifest: {reason}")]
    BadManifest { path: PathBuf, reason: String },
    #[error("{0} already holds a vector set; pass --force to replace it")]
    Exists(PathBuf),
    #[error("{0} exists and is not a directory")]
    NotADirectory(PathBuf),
    #[error("sample {index}: exponent n = {n} does not fit the {w_n}-bit in_exp port")]
    PortRange { index: u64, n: u32, w_n: u32 },
    /// The cycle-accurate model disagreed with the bit-true model: the vectors would be wrong.
    #[error(
        "the cycle-accurate model disagrees with the bit-true model ({mismatches} mismatches, {lost} outputs lost, {conflicts} resource conflicts); no vectors written"
    )]
    ModelDisagrees {
        mismatches: u64,
        lost: u64,
        conflicts: u64,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

type Result<T> = std::result::Result<T, ExportError>;

/// Refuses a destination that is a file, a directory that is not a vector set, or (without
/// `--force`) an existing vector set. An empty directory is as good as none.
pub fn check_destination(out: &Path, force: bool) -> Result<()> {
    let meta = match std::fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io(out)(e)),
    };
    if !meta.is_dir() {
        return Err(ExportError::NotADirectory(out.to_path_buf()));
    }
    if std::fs::read_dir(out).map_err(io(out))?.next().is_none() {
        return Ok(());
    }
    if !is_vector_set(out) {
        return Err(ExportError::NotAVectorSet(out.to_path_buf()));
    }
    if !force {
        return Err(ExportError::Exists(out.to_path_buf()));
    }
    Ok(())
}

/// Whether a set carries the pipeline's cuts (params.vh's `CHEBRDF_CUTS`, `CUT_*`,
/// `DEPTH_*`; the manifest's `cuts`): whenever the configuration names a clock, even one
/// that needs no cut (every mask 0, every depth 1), so that such a set says how it was
/// pipelined rather than looking like a set that never asked.
fn has_cuts(d: &crate::device::design::Design) -> bool {
    d.is_cut() || d.cfg.target_mhz.is_some()
}

/// Whether `dir` holds a `manifest.json` of this format.
pub fn is_vector_set(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(MANIFEST)).is_ok_and(|text| is_vector_manifest(&text))
}

/// Whether `text` is a `manifest.json` of this format (the fuzz target calls this).
pub fn is_vector_manifest(text: &str) -> bool {
    let Ok(v) = serde_json::from_str::<serde_json::Value>(text) else {
        return false;
    };
    v.get("format").and_then(|f| f.as_str()) == Some(FORMAT_NAME)
}
