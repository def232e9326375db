//! Where a run's samples come from (`InputArgs`), shared by sim, export and sweep: a
//! generated workload or a CSV of float inputs.

use anyhow::{Result, bail};
use chebrdf::device::config::Config;
use chebrdf::inputs::source::SampleSource;
use chebrdf::inputs::workload::Workload;
use clap::Args;
use std::path::PathBuf;

/// Where the samples come from.
#[derive(Args, Clone)]
pub struct InputArgs {
    /// Generated workload: random (highlight-weighted), sphere (a lit sphere), hard (SPEC hard cases).
    #[arg(long, default_value = "random", conflicts_with = "inputs")]
    pub workload: Workload,
    /// A CSV of float inputs with a header (nx,ny,nz,hx,hy,hz,n | nx,ny,nz,lx,ly,lz,vx,vy,vz,n | x,n).
    #[arg(long, value_name = "FILE.csv")]
    pub inputs: Option<PathBuf>,
    /// Number of samples [default: 100000]; with --inputs, at most this many rows [default:
    /// every row of a file; a pipe or device: up to 100000, more asks for --count].
    #[arg(long)]
    pub count: Option<u64>,
    /// Seed of the workload and of the bubble/stall pattern.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// With --inputs: accept rows whose n is 0 or above n_max (up to the in_exp port's
    /// largest code), to exercise the device's defined out-of-range behaviour (output 0,
    /// counted as "n out of range"); with --n-set, an n outside the set, sent as the index
    /// past the set (k), when the port has that code.
    #[arg(long, requires = "inputs")]
    pub out_of_range_n: bool,
}

/// The most samples one run may ask for: past this a run would take hours (and an export
/// tens of gigabytes), which is a typo rather than a plan.
pub const MAX_COUNT: u64 = 1_000_000_000;

impl InputArgs {
    /// Rejects a `--count` of 0 or above [`MAX_COUNT`].
    pub fn check_count(&self) -> Result<()> {
        match self.count {
            Some(0) => bail!("--count must be at least 1"),
            Some(c) if c > MAX_COUNT => {
                bail!("--count {c} is more than the {MAX_COUNT} samples a run may have")
            }
            _ => Ok(()),
        }
    }

    pub fn samples(&self, _cfg: &Config) -> Result<SampleSource> {
        self.check_count()?;
        Ok(match &self.inputs {
            // Streamed by the run (`SampleSource::Csv`), which checks every row before the
            // first is used.
            Some(p) => SampleSource::Csv {
                path: p.clone(),
                count: self.count,
                any_n: self.out_of_range_n,
            },
            None => SampleSource::Generated {
                workload: self.workload,
                count: self.count.unwrap_or(100_000),
                seed: self.seed,
            },
        })
    }
}
