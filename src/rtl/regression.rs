//! `export --regression`: the smallest vector set (fewest cycles) found that keeps the full
//! set's mutant kills and its coverage, for users whose simulator time is costly.
//!
//! ```text
//!   full set (export) --mutate--> killed mutants, each with its first failing cycle
//!        |                          |  cycle -> the sample whose output (or whose transfer)
//!        |                          v  the testbench was checking then
//!        |                  cover: one sample per killed mutant (every mutant's first kill)
//!        v                          |
//!   coverage (Verilator, with        + every 16th, 4th, then every sample of the full set while
//!   --regression-coverage) -------->  |   REG misses a line or a toggle that the full set reaches
//!                                   v
//!                  REG = those samples, in order, under the same traffic --mutate--> kills
//!                  a kill lost (traffic around it) --> its neighbours added, and its sample
//!                  sent again at the end, past the mid-run reset; again (3 rounds)
//!                  still lost --> the full set's first samples up to the last lost kill's
//!                  cycle (the mid-run reset where the full set has it, or after that cycle):
//!                  the set's cycles up to there are the full set's, so is the kill
//!                  a kill lost even so --> the full set itself
//! ```
//!
//! Each mutant's kill set is known only by its first failing cycle (the mutants run with
//! `+stop_on_mismatch`), so the cover takes that one sample per mutant: a greedy set cover
//! over singletons. A kill can still be lost: the smaller set's traffic (the bubbles, their
//! garbage inputs and the stalls all come from one random stream, and the mid-run reset sits
//! a third of the way through whatever length the set has) differs from the full set's
//! around the sample, and some mutants fail only under one pattern of it (a stall or a
//! reset while a token sits in one sub-stage, a bubble's garbage in a register that is not
//! valid-qualified). The replay step removes that chance: the traffic stream draws the same
//! values as long as the same samples come in the same order, so a prefix of the full set's
//! samples, with the mid-run reset kept where it was or past the kill, repeats the full
//! set's cycles exactly up to the kill. The manifest's `regression` key says how the set was
//! chosen and what it keeps, measured on the set written (not assumed).

use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::Sample;
use crate::models::cycle::Traffic;
use crate::rtl::cosim::CosimError;
use crate::rtl::coverage::{self, Coverage};
use crate::rtl::export::{self, ExportError, Manifest, MidReset, RegressionInfo};
use crate::rtl::mutate::{self, Class, MutateError};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Why a regression set could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RegressionError {
    #[error(transparent)]
    Export(#[from] ExportError),
    #[error(transparent)]
    Mutate(#[from] MutateError),
    #[error(transparent)]
    Cosim(#[from] CosimError),
}

type Result<T> = std::result::Result<T, RegressionError>;

/// Rounds of adding the neighbours of kills the smaller set lost.
const ROUNDS: usize = 3;
/// Samples either side of a lost kill's sample added in a round.
const WINDOW: usize = 4;

/// Writes the regression set of the export `opts` of `d` to `out`; `mopts` are the mutation
/// run's options (its count and seed choose the mutants that must stay killed).
pub fn regression(
    d: &Design,
    opts: &export::Options,
    mopts: &mutate::Options,
    keep_coverage: bool,
    out: &Path,
) -> Result<RegressionInfo> {
    export::check_destination(out, opts.force)?;
    let work = tempfile::Builder::new()
        .prefix("chebrdf-regression-")
        .tempdir()
        .map_err(|e| ExportError::Io {
            path: "temporary directory".into(),
            source: e,
        })?;
    let full_dir = work.path().join("full");
    let full = export::export(
        d,
        &scratch(opts, opts.samples.clone(), opts.directed, opts.mid_reset),
        &full_dir,
    )?;
    let (samples, random) = all_samples(d, opts)?;
    // Only the kills matter here: no proofs of the survivors.
    let report = mutate::run(
        &full_dir,
        &mutate::Options {
            prove: false,
            ..mopts.clone()
        },
    )?;
    let killed: Vec<(usize, u64)> = report
        .mutants
        .iter()
        .filter(|m| m.class == Class::Killed)
        .filter_map(|m| Some((m.index, m.cycle?)))
        .collect();
    let (shown, taken) = shown_samples(d, &full_dir)?;
    let at = |c: u64| shown.get(c as usize).copied().unwrap_or(0);
    // The samples taken up to cycle c of the full set: with samples 0..=taken(c) first, a set
    // draws the full set's traffic through cycle c (the one pending then is among them).
    let taken_by = |c: u64| taken.get(c as usize).copied().unwrap_or(samples.len());
    let mut chosen: BTreeSet<usize> = killed.iter().map(|&(_, c)| at(c)).collect();

    let cov_full = match keep_coverage {
        true => Some(coverage::run(&mopts.rtl, &full_dir)?),
        false => None,
    };
    // Coverage: every `stride`-th sample of the full set joins while the smaller set misses
    // a line or a toggle that the full set reaches (16, 4, then 1: the whole set).
    let mut stride = usize::MAX;
    let mut rounds = 0;
    // Samples sent again after all the others: a lost kill's sample may lie where the
    // mid-run reset (a third of the way through) flushes it, and that place moves with the
    // set's length, so its neighbours can be flushed too.
    let mut again: BTreeSet<usize> = BTreeSet::new();
    let reg_dir = work.path().join("reg");
    // The replay step: the last full-set cycle whose kill the set must repeat exactly.
    let mut replay: Option<u64> = None;
    // The last step: the full set itself.
    let mut whole = false;
    // What the first cover lost, for the manifest (full-set cycles of those kills).
    let mut lost_first: Option<Vec<u64>> = None;
    let (cov, kept, dir) = loop {
        let dir: PathBuf = if whole {
            full_dir.clone()
        } else {
            let given: Vec<Sample> = chosen.iter().chain(&again).map(|&j| samples[j]).collect();
            let mid_reset = replay_reset(opts, full.mid_reset_at, replay, || {
                let ii = crate::hw::clock::initiation_interval(&d) as u64;
                Traffic::random(opts.seed).reset_cycles + ii * given.len() as u64 / 3
            });
            let _ = std::fs::remove_dir_all(&reg_dir);
            export::export(
                d,
                &scratch(opts, SampleSource::Given(given), false, mid_reset),
                &reg_dir,
            )?;
            reg_dir.clone()
        };
        let cov = match &cov_full {
            Some(full) if whole => Some(full.clone()),
            Some(full) => {
                let cov = coverage::run(&mopts.rtl, &dir)?;
                if !covers(&cov, full) && stride > 1 {
                    stride = if stride == usize::MAX { 16 } else { stride / 4 };
                    chosen.extend((0..samples.len()).step_by(stride.max(1)));
                    continue;
                }
                Some(cov)
            }
            None => None,
        };
        let which: Vec<usize> = killed.iter().map(|&(k, _)| k).collect();
        let got = mutate::kills(&dir, mopts, &which)?;
        let lost: Vec<u64> = killed
            .iter()
            .zip(&got)
            .filter(|(_, g)| g.is_none())
            .map(|(&(_, c), _)| c)
            .collect();
        lost_first.get_or_insert_with(|| lost.clone());
        if lost.is_empty() || whole {
            break (cov, killed.len() - lost.len(), dir);
        }
        if rounds < ROUNDS {
            rounds += 1;
            for c in lost {
                let j = at(c);
                again.insert(j);
                chosen.extend(
                    j.saturating_sub(WINDOW * rounds)..(j + WINDOW * rounds + 1).min(samples.len()),
                );
            }
        } else if replay.is_none() {
            let last = lost.iter().copied().max().unwrap_or(0);
            replay = Some(last);
            chosen.extend(0..(taken_by(last) + 1).min(samples.len()));
        } else {
            whole = true;
        }
    };
    let reg = Manifest::read(&dir)?;
    let lost_first = lost_first.unwrap_or_default();
    let steps = match (replay, whole) {
        (_, true) => ", and at last the full set itself (a kill was still lost)".to_string(),
        (Some(c), false) => format!(
            ", then the full set's samples up to cycle {c} (the last kill still lost: the set repeats the full set's cycles up to it, the mid-run reset kept where the full set has it or after that cycle)"
        ),
        (None, false) => String::new(),
    };
    let info = RegressionInfo {
        method: format!(
            "first-kill cover of {} mutants (chebrdf mutate --count {} --seed {}): the sample each killed mutant first fails on{}, plus {rounds} round(s) of the neighbours of kills lost to the traffic (and the lost kill's sample sent again after the others, past the mid-run reset){steps}; the first cover lost {} kill(s){}",
            report.count,
            mopts.count,
            mopts.seed,
            match (&cov_full, stride) {
                (None, _) => ", coverage not kept (not measured)".to_string(),
                (Some(_), usize::MAX) =>
                    ", which kept the full set's coverage as it was".to_string(),
                (Some(_), s) => format!(
                    ", plus every {s}th sample of the full set's {} ({random} random, then the directed part) for its coverage",
                    samples.len()
                ),
            },
            lost_first.len(),
            match lost_first.is_empty() {
                true => String::new(),
                false => format!(
                    " (first failing at full-set cycles {:?}; the full set's mid-run reset at {:?})",
                    lost_first, full.mid_reset_at
                ),
            }
        ),
        mutants: report.count,
        mutate_seed: mopts.seed,
        killed_full: killed.len(),
        killed: kept,
        full_cycles: full.counts.cycles,
        full_samples: full.counts.samples,
        cycles: reg.counts.cycles,
        samples: reg.counts.samples,
        lines_hit_full: cov_full.as_ref().map(|c| c.lines_hit),
        lines_hit: cov.as_ref().map(|c| c.lines_hit),
        toggled_full: cov_full.as_ref().map(|c| c.toggled),
        toggled: cov.as_ref().map(|c| c.toggled),
    };
    let mut m = reg;
    m.regression = Some(info.clone());
    m.inputs = format!("regression of {}", opts.source);
    // The set goes into place as an export does: staged beside `out`, renamed when whole.
    let stage = export::StagedDir::new(out)?;
    for name in m.files.keys() {
        let p = dir.join(name);
        let bytes = std::fs::read(&p).map_err(|e| ExportError::Io { path: p, source: e })?;
        stage.write(name, &bytes, None)?;
    }
    stage.write(export::MANIFEST, &m.to_json(), None)?;
    stage.commit(opts.force)?;
    Ok(info)
}

/// The export options for a scratch set of `samples`.
fn scratch(
    opts: &export::Options,
    samples: SampleSource,
    directed: bool,
    mid_reset: MidReset,
) -> export::Options {
    export::Options {
        samples,
        seed: opts.seed,
        mid_reset,
        source: opts.source.clone(),
        vcd: None,
        force: false,
        directed,
    }
}

/// The full set's samples in the order offered (the directed part after the others), and
/// how many come before the directed part.
fn all_samples(d: &Design, opts: &export::Options) -> Result<(Vec<Sample>, usize)> {
    let c = &d.cfg;
    let mut v = opts
        .samples
        .load_set(c.model, c.arg, c.n_max, c.n_set.as_deref())
        .map_err(ExportError::from)?;
    let random = v.len();
    if opts.directed {
        v.extend(export::directed_samples(d));
    }
    Ok((v, random))
}

/// The mid-run reset of a smaller set. Without a replay step, the export's own choice
/// (`auto_at` is where `Auto` puts it for this set). With one, the set must repeat the full
/// set's cycles through `replay`: a full-set reset at or before that cycle stays where it
/// is; otherwise the set's own reset may stay only if it comes after that cycle, else it
/// moves to the cycle after. A reset the user placed (`At`) or left out is the same in both.
fn replay_reset(
    opts: &export::Options,
    full_at: Option<u64>,
    replay: Option<u64>,
    auto_at: impl FnOnce() -> u64,
) -> MidReset {
    match (opts.mid_reset, replay, full_at) {
        (MidReset::Auto, Some(c), Some(m)) if m <= c => MidReset::At(m),
        (MidReset::Auto, Some(c), _) if auto_at() <= c => MidReset::At(c + 1),
        (r, _, _) => r,
    }
}

/// Whether `reg` reaches every line and toggles every bit that `full` does.
fn covers(reg: &Coverage, full: &Coverage) -> bool {
    let set =
        |c: &Coverage, f: fn(&coverage::ModuleCoverage) -> &Vec<String>| -> BTreeSet<String> {
            c.modules
                .iter()
                .flat_map(|m| f(m).iter().cloned())
                .collect()
        };
    let (lr, lf) = (
        set(reg, |m| &m.missed_lines),
        set(full, |m| &m.missed_lines),
    );
    let (tr, tf) = (set(reg, |m| &m.untoggled), set(full, |m| &m.untoggled));
    lr.is_subset(&lf) && tr.is_subset(&tf)
}

/// For each cycle of the set in `dir`, the index of the sample the testbench checks then:
/// the one whose output is shown, else the last one taken (a control mutant fails on
/// `in_ready` or `out_valid` near it), read back from `stim.hex` and `expect.hex` with the
/// transfer rules of docs/vectors.md; and for each cycle the samples taken up to it.
fn shown_samples(d: &Design, dir: &Path) -> Result<(Vec<usize>, Vec<usize>)> {
    let read = |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p).map_err(|e| ExportError::Io { path: p, source: e })
    };
    let (stim, expect) = (read(export::STIM_HEX)?, read(export::EXPECT_HEX)?);
    let (sl, el) = (export::stim_layout(d), export::expect_layout(d));
    let pos = |l: &export::Layout, n: &str| l.fields.iter().find(|f| f.name == n).map(|f| f.lsb);
    let bit = |line: &str, p: Option<u32>| -> bool {
        let Some(p) = p else { return false };
        let b = line.as_bytes();
        let k = (p / 4) as usize;
        k < b.len()
            && (char::from(b[b.len() - 1 - k]).to_digit(16).unwrap_or(0) >> (p % 4)) & 1 == 1
    };
    let (p_rst, p_ce, p_iv) = (pos(&sl, "rst"), pos(&sl, "ce"), pos(&sl, "in_valid"));
    let (p_ir, p_ov) = (pos(&el, "in_ready"), pos(&el, "out_valid"));
    let mut queue = std::collections::VecDeque::new();
    let (mut taken, mut last) = (0usize, 0usize);
    let (mut shown, mut taken_by) = (Vec::new(), Vec::new());
    for (s, e) in stim.lines().zip(expect.lines()) {
        let (rst, ce, iv) = (bit(s, p_rst), bit(s, p_ce), bit(s, p_iv));
        let (ir, ov) = (bit(e, p_ir), bit(e, p_ov));
        shown.push(if ov {
            *queue.front().unwrap_or(&last)
        } else {
            last
        });
        if ov && ce {
            queue.pop_front();
        }
        if rst {
            queue.clear();
        }
        if !rst && ce && iv && ir {
            queue.push_back(taken);
            last = taken;
            taken += 1;
        }
        taken_by.push(taken);
    }
    Ok((shown, taken_by))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::config::Config;
    use crate::inputs::workload::Workload;

    /// The replay step's premise: the first samples of a set, under the same seed, repeat
    /// its cycles (every stim.hex and expect.hex line) up to a chosen cycle once the mid-run
    /// reset is placed by `replay_reset`; left to `Auto`, the reset moves and they do not.
    #[test]
    fn a_prefix_of_the_samples_repeats_the_full_sets_cycles() {
        let d = Design::new(&Config::default()).unwrap();
        let t = tempfile::tempdir().unwrap();
        let opts = export::Options {
            samples: SampleSource::Generated {
                workload: Workload::Random,
                count: 300,
                seed: 3,
            },
            seed: 5,
            mid_reset: MidReset::Auto,
            source: "random".into(),
            vcd: None,
            force: false,
            directed: false,
        };
        let full = export::export(&d, &opts, &t.path().join("full")).unwrap();
        let m = full.mid_reset_at.unwrap();
        let (samples, _) = all_samples(&d, &opts).unwrap();
        let (_, taken) = shown_samples(&d, &t.path().join("full")).unwrap();
        let lines = |dir: &str, f: &str| -> Vec<String> {
            let text = std::fs::read_to_string(t.path().join(dir).join(f)).unwrap();
            text.lines().map(str::to_string).collect()
        };
        // A kill before the full set's mid-run reset and one after it.
        for (name, c) in [("before", m - 3), ("after", m + 30)] {
            let k = taken[c as usize] + 1;
            let auto = Traffic::random(opts.seed).reset_cycles + k as u64 / 3;
            for (dir, mid) in [
                (
                    format!("{name}-replay"),
                    replay_reset(&opts, Some(m), Some(c), || auto),
                ),
                (format!("{name}-auto"), MidReset::Auto),
            ] {
                let given = SampleSource::Given(samples[..k].to_vec());
                export::export(&d, &scratch(&opts, given, false, mid), &t.path().join(&dir))
                    .unwrap();
                let same = [export::STIM_HEX, export::EXPECT_HEX].iter().all(|f| {
                    let (a, b) = (lines("full", f), lines(&dir, f));
                    b.len() > c as usize && a[..=c as usize] == b[..=c as usize]
                });
                assert_eq!(
                    same,
                    dir.ends_with("replay"),
                    "{dir}: {mid:?}, full reset {m}"
                );
            }
        }
    }

    #[test]
    fn the_replay_keeps_or_moves_the_mid_run_reset() {
        let opts = export::Options {
            samples: SampleSource::Given(Vec::new()),
            seed: 1,
            mid_reset: MidReset::Auto,
            source: String::new(),
            vcd: None,
            force: false,
            directed: false,
        };
        assert_eq!(replay_reset(&opts, Some(50), None, || 10), MidReset::Auto);
        assert_eq!(
            replay_reset(&opts, Some(50), Some(60), || 10),
            MidReset::At(50)
        );
        assert_eq!(
            replay_reset(&opts, Some(50), Some(40), || 10),
            MidReset::At(41)
        );
        assert_eq!(
            replay_reset(&opts, Some(50), Some(40), || 45),
            MidReset::Auto
        );
        let at = export::Options {
            mid_reset: MidReset::At(7),
            ..opts
        };
        assert_eq!(replay_reset(&at, Some(7), Some(40), || 45), MidReset::At(7));
    }
}
