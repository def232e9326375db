//! The finalists through Yosys and nextpnr (`rtl::synth`): the whole unit placed when the
//! estimate says it fits the part or nearly (`Candidate::near_fit`), each stage placed
//! alone otherwise (as `synth --per-stage` does), and the figures the choice uses.
//!
//! ```text
//!   finalists, best estimate first
//!     --calibration: a finalist whose estimate is past the best's by more than the
//!       estimate's spread (CELLS_RATIO) cannot win: not synthesised
//!     --Yosys, side by side (one job per core)--------------------> cells of each
//!     --nextpnr, the fewest synthesised cells first, until one fits and meets the clock
//!       and the budgets: the rest cannot beat it on the objective, not placed
//! ```
//!
//! So the common case costs one Yosys run per finalist, run in parallel, and one nextpnr
//! run (nextpnr takes about twice Yosys's CPU on the explog unit), and the chosen unit is
//! always synthesised and placed.

use super::search::Progress;
use super::{Candidate, Limit, Objective, Requirement, Result, weighted_cells};
use crate::device::design::Design;
use crate::rtl::synth::{self, Options};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A finalist's synthesised figures.
#[derive(Clone, Debug, Serialize)]
pub struct Synthesised {
    /// LUT4 + CARRY + DFF as Yosys maps them.
    pub cells: u64,
    pub lut4: u64,
    pub carry: u64,
    pub dff: u64,
    pub bram: u64,
    pub dsp: u64,
    /// Placed and routed (the whole unit, or the slowest stage placed alone).
    pub fmax_mhz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fmax_note: Option<String>,
    /// Whether the stages were placed one by one (the whole unit did not fit).
    pub per_stage: bool,
    /// Whether the synthesised cells fit the part.
    pub fits: bool,
    /// Why nextpnr was not run on it: a finalist with no more cells had already placed and
    /// met everything (it cannot win).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub not_placed: Option<String>,
    /// Yosys's and nextpnr's wall time.
    pub seconds: f64,
}

/// What confirmation did with one finalist: its synthesis, or why it was not synthesised.
#[derive(Clone, Debug)]
pub struct Confirmed {
    pub synth: Option<Synthesised>,
    pub skipped: Option<String>,
}

/// The band of synthesised / estimated logic cells: the calibration table's rows run from
/// 0.916 to 1.029 (docs/calibration.md, Yosys 0.23, both units, pipelined or not), widened
/// by about 0.04 each side. A finalist whose estimate times the low end exceeds the best
/// estimate times the high end cannot synthesise to fewer cells.
pub const CELLS_RATIO: (f64, f64) = (0.88, 1.07);

/// The objective's value of synthesised (or estimated) figures, smaller better.
fn score(o: Objective, c: &Candidate, cells: f64, bram: u64, dsp: u64) -> f64 {
    let w = cells + (weighted_cells(0, bram, dsp));
    match o {
        Objective::Cells => w,
        Objective::CellsLatency => w * c.latency as f64,
        Objective::Error => c.err_lsb.unwrap_or(f64::INFINITY),
    }
}

/// Whether synthesis places `c` stage by stage (the whole unit is past the part).
fn per_stage(c: &Candidate, r: &Requirement) -> bool {
    c.fails.contains(&Limit::Fit) && !c.near_fit(r)
}

/// Confirms `cands` (best estimate first): each one's synthesis, or why it was skipped.
pub fn confirm_all(
    cands: &[Candidate],
    r: &Requirement,
    seed: u64,
    progress: &Progress<'_>,
) -> Result<Vec<Confirmed>> {
    let Some(best) = cands.first() else {
        return Ok(vec![]);
    };
    // The calibration's verdict, before any tool runs.
    let best_hi = score(
        r.objective,
        best,
        best.cells as f64 * CELLS_RATIO.1,
        best.bram,
        best.dsp,
    );
    let skipped: Vec<Option<String>> = cands
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let lo = score(r.objective, c, c.cells as f64 * CELLS_RATIO.0, c.bram, c.dsp);
            (k > 0 && r.objective != Objective::Error && lo > best_hi).then(|| {
                format!(
                    "not synthesised: its estimate ({} cells) is past the best's ({}) by more than the estimate's spread (synthesised / estimated {}..{}): it cannot synthesise smaller",
                    c.cells, best.cells, CELLS_RATIO.0, CELLS_RATIO.1
                )
            })
        })
        .collect();
    let work = tempfile::Builder::new()
        .prefix("chebrdf-design-")
        .tempdir()
        .map_err(|e| crate::Error::Config(format!("temporary directory: {e}")))?;
    let jobs: Vec<usize> = (0..cands.len()).filter(|&k| skipped[k].is_none()).collect();
    let total = jobs.len();
    let done = AtomicUsize::new(0);
    let yosys = parallel(jobs.len(), |j| {
        let k = jobs[j];
        let c = &cands[k];
        progress(&format!(
            "synthesis: Yosys on {} (finalist {}, {} jobs side by side)",
            c.label(),
            k + 1,
            workers(total)
        ));
        let out = count(c, r, seed, &work.path().join(k.to_string()));
        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
        progress(&format!("synthesis: Yosys {n}/{total} done"));
        out
    });
    let mut synths: Vec<Option<Synthesised>> = vec![None; cands.len()];
    for (j, s) in yosys.into_iter().enumerate() {
        synths[jobs[j]] = Some(s?);
    }
    // nextpnr, the best synthesised score first, until one meets everything.
    let mut order: Vec<usize> = jobs
        .iter()
        .copied()
        .filter(|&k| needs_place(&cands[k], r))
        .collect();
    let synth_score = |k: usize| {
        let s = synths[k].as_ref().expect("counted");
        score(r.objective, &cands[k], s.cells as f64, s.bram, s.dsp)
    };
    order.sort_by(|&a, &b| synth_score(a).total_cmp(&synth_score(b)));
    let mut winner: Option<usize> = None;
    for &k in &order {
        if let Some(w) = winner {
            let placed = synths[w].as_ref().expect("placed").cells;
            let s = synths[k].as_mut().expect("counted");
            s.not_placed = Some(format!(
                "not placed: {} cells synthesised, no fewer than the {placed} of the finalist that placed and met the requirement",
                s.cells
            ));
            continue;
        }
        progress(&format!(
            "synthesis: nextpnr on {} ({} cells synthesised)",
            cands[k].label(),
            synths[k].as_ref().expect("counted").cells
        ));
        let (f, note, secs) = synth::place(
            &work.path().join(k.to_string()),
            &options(&cands[k], r, seed),
        )?;
        let s = synths[k].as_mut().expect("counted");
        s.fmax_mhz = f;
        s.fmax_note = note;
        s.seconds += secs;
        let meets = s.fits
            && f.is_some_and(|f| r.target_mhz.is_none_or(|t| f >= t))
            && r.max_cells.is_none_or(|m| s.cells <= m);
        if meets {
            winner = Some(k);
        }
    }
    Ok(cands
        .iter()
        .enumerate()
        .map(|(k, _)| Confirmed {
            synth: synths[k].take(),
            skipped: skipped[k].clone(),
        })
        .collect())
}

/// Whether the whole unit is placed after Yosys (an iCE40, not stage by stage).
fn needs_place(c: &Candidate, r: &Requirement) -> bool {
    r.part.is_ice40() && !per_stage(c, r)
}

/// The synthesis options of `c` for the requirement's part.
fn options(c: &Candidate, r: &Requirement, seed: u64) -> Options {
    let mut o = Options::new(r.part);
    o.transistors = false;
    o.seed = seed;
    // Placed for the clock it must meet: nextpnr's timing-driven placement then works for it.
    o.freq_mhz = r.target_mhz;
    // nextpnr places only what fits: a unit over the part's LUTs is placed stage by stage,
    // unless it is near enough for the placement to decide (`Candidate::near_fit`).
    o.per_stage = per_stage(c, r);
    // The ECP5 has no nextpnr here: resource counts only.
    o.place_and_route = r.part.is_ice40();
    o
}

/// Yosys on `c` (stage by stage, placed there, when it does not fit), its work directory
/// kept in `keep` for nextpnr.
fn count(c: &Candidate, r: &Requirement, seed: u64, keep: &Path) -> Result<Synthesised> {
    let d = Design::new(&c.config)?;
    let mut o = options(c, r, seed);
    // The whole unit is placed later, by `synth::place`, if it can still win.
    if needs_place(c, r) {
        o.place_and_route = false;
    }
    o.keep = Some(PathBuf::from(keep));
    let s = synth::synth(&d, &o)?;
    let (lut_cap, bram_cap) = r.part.capacity();
    Ok(Synthesised {
        cells: s.ice40.cells(),
        lut4: s.ice40.lut4,
        carry: s.ice40.carry,
        dff: s.ice40.dff,
        bram: s.ice40.bram,
        dsp: s.ice40.dsp,
        fmax_mhz: s.fmax_mhz,
        fmax_note: if needs_place(c, r) { None } else { s.fmax_note },
        per_stage: o.per_stage,
        fits: s.ice40.lut4 <= lut_cap as u64
            && s.ice40.bram <= bram_cap as u64
            && s.ice40.dsp <= r.part.dsp_capacity() as u64,
        not_placed: None,
        seconds: s.timings.total_s,
    })
}

/// Side-by-side jobs for `n` tasks: one per core (Yosys and nextpnr run one thread each).
fn workers(n: usize) -> usize {
    std::thread::available_parallelism()
        .map_or(1, |p| p.get())
        .min(n)
        .max(1)
}

/// `f(0..n)` on [`workers`] threads, the results in order.
fn parallel<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let out: Vec<Mutex<Option<T>>> = (0..n).map(|_| Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..workers(n) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= n {
                        break;
                    }
                    let v = f(i);
                    *out[i].lock().expect("not poisoned") = Some(v);
                }
            });
        }
    });
    out.into_iter()
        .map(|m| {
            m.into_inner()
                .expect("not poisoned")
                .expect("every task ran")
        })
        .collect()
}
