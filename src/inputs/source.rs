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
use crate::inputs::workload::{CsvRows, Generator, Sample, Workload};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    ///
    /// A regular file is streamed: [`SampleSource::open`] reads it once to check every row
    /// and count them (so a bad file fails before a run starts, and the run knows its
    /// length), then again as the run takes the samples; memory holds a line, whatever the
    /// file's size. A pipe or a device cannot be read twice: it is read into memory, at most
    /// `count` rows, or [`PIPE_ROWS`] without a count (more is an error that asks for one).
    Csv {
        path: PathBuf,
        count: Option<u64>,
        /// Rows may carry exponents outside `1..=n_max` (`--out-of-range-n`).
        #[serde(default)]
        any_n: bool,
    },
    /// Samples already read (a test passes its own).
    #[serde(skip)]
    Given(Vec<Sample>),
}

/// The most rows read from a pipe or a device (which is held in memory) when no count is
/// given: the default `--count`.
pub const PIPE_ROWS: u64 = 100_000;

/// The samples of a source as a stream, and how many it holds.
// `Send`: `export` generates (or reads) its samples on a thread of their own.
pub type Stream<'a> = (u64, Box<dyn Iterator<Item = Sample> + Send + 'a>);

impl SampleSource {
    /// The samples for `model`, `arg` and `n_max`, streamed: a generated workload is never
    /// held in memory whole.
    pub fn open(&self, model: FrontEnd, arg: ArgMode, n_max: u32) -> Result<Stream<'_>> {
        self.open_set(model, arg, n_max, None)
    }

    /// [`SampleSource::open`] for a unit whose ROM holds the exponent set `set` (`--n-set`):
    /// generated exponents are drawn from the set, and a CSV row's `n` must be in it.
    pub fn open_set(
        &self,
        model: FrontEnd,
        arg: ArgMode,
        n_max: u32,
        set: Option<&[u32]>,
    ) -> Result<Stream<'_>> {
        let n_set = set.map(|s| s.to_vec());
        Ok(match self {
            SampleSource::Generated {
                workload,
                count,
                seed,
            } => (
                *count,
                Box::new(
                    Generator::new(*workload, model, arg, n_max.max(1), *seed)
                        .with_set(n_set)
                        .take(*count as usize),
                ),
            ),
            SampleSource::Csv { path, count, any_n } if is_regular(path) => {
                let mut n = 0u64;
                for row in CsvRows::open(path, model, arg, n_max, *count)?
                    .out_of_range_n(*any_n)
                    .n_set(n_set.clone())
                {
                    row?;
                    n += 1;
                }
                // Checked just now: a row that fails on the second reading means the file
                // changed in between, and the stream ends there (the run's sample count then
                // falls short of `n`, which sim reports as lost samples).
                let rows = CsvRows::open(path, model, arg, n_max, Some(n))?
                    .out_of_range_n(*any_n)
                    .n_set(n_set);
                (n, Box::new(rows.map_while(|r| r.ok())))
            }
            SampleSource::Csv { .. } => {
                let v = self.load_set(model, arg, n_max, set)?;
                (v.len() as u64, Box::new(v.into_iter()))
            }
            SampleSource::Given(v) => (v.len() as u64, Box::new(v.iter().cloned())),
        })
    }

    /// The samples for `model`, `arg` and `n_max`, collected.
    pub fn load(&self, model: FrontEnd, arg: ArgMode, n_max: u32) -> Result<Vec<Sample>> {
        self.load_set(model, arg, n_max, None)
    }

    /// [`SampleSource::load`] for an exponent set (see [`SampleSource::open_set`]).
    pub fn load_set(
        &self,
        model: FrontEnd,
        arg: ArgMode,
        n_max: u32,
        set: Option<&[u32]>,
    ) -> Result<Vec<Sample>> {
        Ok(match self {
            SampleSource::Csv { path, count, any_n } => {
                // Held whole by the caller: never more than the count, or [`PIPE_ROWS`] from
                // a pipe without one (a regular file without one is read to its end, as it
                // always was).
                let limit = match count {
                    Some(c) => Some(*c),
                    None if !is_regular(path) => Some(PIPE_ROWS + 1),
                    None => None,
                };
                let mut rows = CsvRows::open(path, model, arg, n_max, limit)?
                    .out_of_range_n(*any_n)
                    .n_set(set.map(|s| s.to_vec()));
                let v = rows.by_ref().collect::<Result<Vec<_>>>()?;
                if count.is_none() && limit.is_some_and(|l| v.len() as u64 >= l) {
                    return Err(crate::Error::Inputs {
                        path: path.clone(),
                        line: rows.line(),
                        msg: format!(
                            "more than {PIPE_ROWS} rows from a pipe or device, which is held in memory: give --count N to take the first N"
                        ),
                    });
                }
                v
            }
            SampleSource::Given(v) => v.clone(),
            SampleSource::Generated { .. } => self.open_set(model, arg, n_max, set)?.1.collect(),
        })
    }
}

/// Whether `path` is a regular file (which can be read twice), not a pipe or a device.
fn is_regular(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| m.is_file())
}

/// The distinct exponents of a CSV of inputs, in increasing order (`--n-set auto`).
pub fn distinct_exponents(
    path: &Path,
    model: FrontEnd,
    arg: ArgMode,
    n_max: u32,
    count: Option<u64>,
) -> Result<Vec<u32>> {
    let mut set = std::collections::BTreeSet::new();
    for row in CsvRows::open(path, model, arg, n_max, count)? {
        set.insert(row?.exp());
    }
    Ok(set.into_iter().collect())
}
