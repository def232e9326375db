//! Where the samples of a run come from: a generated workload, a CSV file, or samples already
//! in hand. `sim`, `export`, `synth`, the bench and the sweep all take a [`SampleSource`] and
//! turn it into samples for one front end, argument mode and `n_max` with [`SampleSource::open`]
//! or [`SampleSource::load`], so that a source means the same everywhere.
//!
//! A sweep's JSON records its source (so that `sweep-merge` can check that shards match): the
//! generated and CSV variants serialise as they always have; samples in hand are not a
//! definition and do not serialise.

use crate::Result;
use crate::device::config::{ArgMode, FrontEnd};
use crate::inputs::workload::{Generator, Sample, Workload, read_csv};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Where the samples come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum SampleSource {
    /// `count` samples of a generated workload from `seed`.
    Generated {
        workload: Workload,
        count: u64,
        seed: u64,
    },
    /// The rows of a CSV file (at most `count`), read when the samples are asked for (a
    /// sweep reads it once per front end and mode, which the rows' meaning depends on).
    Csv { path: PathBuf, count: Option<u64> },
    /// Samples already read (the CLI reads `--inputs` up front, so that a bad file fails
    /// before a run starts; a test passes its own).
    #[serde(skip)]
    Given(Vec<Sample>),
}

/// The samples of a source as a stream, and how many it holds.
pub type Stream<'a> = (u64, Box<dyn Iterator<Item = Sample> + 'a>);

impl SampleSource {
    /// The samples for `model`, `arg` and `n_max`, streamed: a generated workload is never
    /// held in memory whole.
    pub fn open(&self, model: FrontEnd, arg: ArgMode, n_max: u32) -> Result<Stream<'_>> {
        Ok(match self {
            SampleSource::Generated {
                workload,
                count,
                seed,
            } => (
                *count,
                Box::new(
                    Generator::new(*workload, model, arg, n_max.max(1), *seed)
                        .take(*count as usize),
                ),
            ),
            SampleSource::Csv { .. } => {
                let v = self.load(model, arg, n_max)?;
                (v.len() as u64, Box::new(v.into_iter()))
            }
            SampleSource::Given(v) => (v.len() as u64, Box::new(v.iter().cloned())),
        })
    }

    /// The samples for `model`, `arg` and `n_max`, collected.
    pub fn load(&self, model: FrontEnd, arg: ArgMode, n_max: u32) -> Result<Vec<Sample>> {
        Ok(match self {
            SampleSource::Csv { path, count } => {
                let mut v = read_csv(path, model, arg, n_max)?;
                if let Some(c) = count {
                    v.truncate(*c as usize);
                }
                v
            }
            SampleSource::Given(v) => v.clone(),
            SampleSource::Generated { .. } => self.open(model, arg, n_max)?.1.collect(),
        })
    }
}
