//! The whole flow of `design` up to the files: both units searched, the finalists
//! synthesised, the choice, the runners-up and why they lost, or the error naming the
//! tightest constraint and the closest point when nothing meets the requirement.

use super::confirm::{Synthesised, confirm_all};
use super::judge::Judge;
use super::search::{Progress, search_for};
use super::space::spaces;
use super::{Candidate, DesignError, Limit, Objective, Requirement, Result};
use serde::Serialize;
use std::time::Instant;

/// How the flow runs.
#[derive(Clone, Debug)]
pub struct Options {
    /// Finalists confirmed by synthesis (0: none, the estimate decides).
    pub confirm: usize,
    /// nextpnr's placer seed.
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            confirm: 3,
            seed: 1,
        }
    }
}

/// One unit's search, in short.
#[derive(Clone, Debug, Serialize)]
pub struct SpaceSummary {
    pub space: String,
    /// Points of the whole grid (the search visits a small part).
    pub grid_points: f64,
    pub built: usize,
    pub invalid: usize,
    pub screened: usize,
    /// Points whose lower bound (the certificate over the probe's exponents) was computed.
    pub probed: usize,
    pub bounded: usize,
    /// The best point of this unit (its label), if any meets the requirement.
    pub best: Option<String>,
}

impl SpaceSummary {
    /// The best point's label, or that none meets the requirement (as the summary and the
    /// package's design.md both say it).
    pub fn best_label(&self) -> &str {
        self.best.as_deref().unwrap_or("none meets the requirement")
    }
}

/// A finalist: its point, its synthesis (when confirmed) and, for runners-up, why it lost.
#[derive(Clone, Debug, Serialize)]
pub struct Finalist {
    pub candidate: Candidate,
    pub synth: Option<Synthesised>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why_not: Option<String>,
}

/// What the flow decided (design.json holds it, with the certificate and files).
#[derive(Clone, Debug, Serialize)]
pub struct Decision {
    pub requirement: Requirement,
    pub chosen: Finalist,
    pub runners_up: Vec<Finalist>,
    pub spaces: Vec<SpaceSummary>,
    /// Every point built (the Pareto plot's).
    pub candidates: Vec<Candidate>,
    /// Notes a reader must see (a placed clock below the target, an observed basis).
    pub warnings: Vec<String>,
    pub search_s: f64,
    pub synth_s: f64,
}

/// Runs the search over both units and confirms the best few.
pub fn decide(req: &Requirement, opts: &Options, progress: &Progress<'_>) -> Result<Decision> {
    check(req)?;
    let judge = Judge::new(req);
    let t0 = Instant::now();
    let mut all: Vec<Candidate> = vec![];
    let mut summaries = vec![];
    let mut first_invalid: Option<String> = None;
    for sp in spaces(req) {
        let o = search_for(&sp, req, &judge, progress, opts.confirm.max(1))?;
        if first_invalid.is_none() {
            first_invalid = o.first_invalid.clone();
        }
        summaries.push(SpaceSummary {
            space: sp.name.clone(),
            grid_points: sp.size() as f64,
            built: o.candidates.len(),
            invalid: o.invalid,
            screened: o.screened,
            probed: o.probed,
            bounded: o.bounded,
            best: o.best.map(|i| o.candidates[i].label()),
        });
        all.extend(o.candidates);
    }
    let search_s = t0.elapsed().as_secs_f64();
    let rank = |c: &Candidate| c.score(req.objective);
    let mut feasible: Vec<&Candidate> = all.iter().filter(|c| c.feasible()).collect();
    // None fits by the estimate: the ones just over the part's LUT4 go to synthesis, which
    // decides (placed whole; those that do not place lose).
    let near = feasible.is_empty() && opts.confirm > 0;
    if near {
        feasible = all.iter().filter(|c| c.near_fit(req)).collect();
    }
    feasible.sort_by(|a, b| rank(a).total_cmp(&rank(b)));
    if feasible.is_empty() {
        return Err(infeasible(req, &all, first_invalid.as_deref()));
    }
    // The finalists: the best of each unit first, then the next best overall.
    let mut finalists: Vec<Candidate> = vec![];
    for unit in super::space::UNITS {
        if let Some(c) = feasible.iter().find(|c| c.space == unit.name()) {
            finalists.push((*c).clone());
        }
    }
    for c in &feasible {
        if finalists.len() >= opts.confirm.max(1) {
            break;
        }
        if !finalists.iter().any(|f| f.config == c.config) {
            finalists.push((*c).clone());
        }
    }
    finalists.sort_by(|a, b| rank(a).total_cmp(&rank(b)));
    finalists.truncate(opts.confirm.max(1));

    let t1 = Instant::now();
    let confirmed = if opts.confirm > 0 {
        confirm_all(
            &finalists[..opts.confirm.min(finalists.len())],
            req,
            opts.seed,
            progress,
        )?
    } else {
        vec![]
    };
    let mut done: Vec<Finalist> = vec![];
    for (k, c) in finalists.into_iter().enumerate() {
        let (synth, skipped) = match confirmed.get(k) {
            Some(x) => (x.synth.clone(), x.skipped.clone()),
            None => (None, None),
        };
        done.push(Finalist {
            candidate: c,
            synth,
            why_not: skipped,
        });
    }
    let synth_s = t1.elapsed().as_secs_f64();
    let (chosen, runners_up, mut warnings) = choose(req, done);
    if near {
        let f = synth_fails(req, &chosen);
        if !f.is_empty() {
            let c = &chosen.candidate;
            return Err(DesignError::Infeasible {
                tightest: format!(
                    "{} (no point fits by the estimate; the nearest, synthesised, {})",
                    Limit::Fit.describe(req),
                    f.join(", ")
                ),
                closest: format!(
                    "{} ({} cells synthesised, max error {:.3} LSB certified)",
                    c.label(),
                    cells(&chosen),
                    c.err_lsb.unwrap_or(f64::NAN)
                ),
            });
        }
        warnings.push(format!(
            "no point fits the {} by the estimate ({} LUT4 for this one); synthesis placed it whole",
            req.part, chosen.candidate.lut4
        ));
    }
    Ok(Decision {
        requirement: req.clone(),
        chosen,
        runners_up,
        spaces: summaries,
        candidates: all,
        warnings,
        search_s,
        synth_s,
    })
}

fn check(r: &Requirement) -> Result<()> {
    let bad = |m: String| Err(DesignError::Requirement(m));
    if !(r.target_lsb.is_finite() && r.target_lsb > 0.0) {
        return bad(format!(
            "--target-lsb {} must be a positive number",
            r.target_lsb
        ));
    }
    if r.objective == Objective::Error && r.max_cells.is_none() {
        return bad(
            "--objective error minimises the error within a cell budget: give --max-cells".into(),
        );
    }
    if let super::Serve::Set(v) = &r.serve
        && v.is_empty()
    {
        return bad("the set of exponents is empty".into());
    }
    Ok(())
}

/// The synthesised cells of a finalist (the estimate's when not synthesised).
fn cells(f: &Finalist) -> u64 {
    f.synth.as_ref().map_or(f.candidate.cells, |s| s.cells)
}

/// Whether a finalist meets the budgets and the clock as synthesised.
fn synth_fails(r: &Requirement, f: &Finalist) -> Vec<String> {
    let mut v = vec![];
    // Not synthesised: the reason it was skipped (none when confirmation is off).
    let Some(s) = &f.synth else {
        return f.why_not.iter().cloned().collect();
    };
    if let Some(m) = r.max_cells
        && s.cells > m
    {
        v.push(format!(
            "{} cells synthesised, over --max-cells {m}",
            s.cells
        ));
    }
    if let (Some(t), Some(p)) = (r.target_mhz, s.fmax_mhz)
        && p < t
    {
        v.push(format!("placed at {p:.1} MHz, below --target-mhz {t}"));
    }
    if !s.fits {
        v.push(format!("does not fit the {} as synthesised", r.part));
    } else if let Some(why) = &s.not_placed {
        v.push(why.clone());
    } else if r.part.is_ice40() && !s.per_stage && s.fmax_mhz.is_none() {
        v.push(format!(
            "nextpnr did not place it{}",
            s.fmax_note
                .as_deref()
                .map_or(String::new(), |n| format!(" ({n})"))
        ));
    }
    v
}

/// The choice among the finalists: those that meet everything as synthesised, by the
/// objective (synthesised cells where known); the others lose with their reason.
fn choose(r: &Requirement, mut v: Vec<Finalist>) -> (Finalist, Vec<Finalist>, Vec<String>) {
    let hard = |f: &Finalist| match &f.synth {
        Some(s) => super::weighted_cells(s.cells, s.bram, s.dsp),
        None => f.candidate.weighted_cells(),
    };
    let score = |f: &Finalist| match r.objective {
        Objective::Cells => hard(f),
        Objective::CellsLatency => hard(f) * f.candidate.latency as f64,
        Objective::Error => f.candidate.err_lsb.unwrap_or(f64::INFINITY),
    };
    v.sort_by(|a, b| {
        (!synth_fails(r, a).is_empty())
            .cmp(&!synth_fails(r, b).is_empty())
            .then(score(a).total_cmp(&score(b)))
    });
    let mut it = v.into_iter();
    let chosen = it.next().expect("at least one finalist");
    let mut warnings = vec![];
    let f = synth_fails(r, &chosen);
    if !f.is_empty() {
        warnings.push(format!(
            "the chosen unit {}: no finalist met the requirement as synthesised",
            f.join(", ")
        ));
    }
    if chosen.candidate.basis == Some(super::Basis::Observed) {
        warnings.push(
            "the error is the largest seen on the samples (observed), not a certified bound".into(),
        );
    }
    let runners: Vec<Finalist> = it
        .map(|mut f| {
            let fails = synth_fails(r, &f);
            f.why_not = Some(if !fails.is_empty() {
                fails.join("; ")
            } else {
                match r.objective {
                    Objective::Error => format!(
                        "larger error: {:.3} LSB against {:.3}",
                        f.candidate.err_lsb.unwrap_or(f64::NAN),
                        chosen.candidate.err_lsb.unwrap_or(f64::NAN)
                    ),
                    _ => format!(
                        "larger: {} cells{} against {}",
                        cells(&f),
                        if r.objective == Objective::CellsLatency {
                            format!(" x {} cycles", f.candidate.latency)
                        } else {
                            String::new()
                        },
                        cells(&chosen)
                    ),
                }
            });
            f
        })
        .collect();
    (chosen, runners, warnings)
}

/// The error when nothing meets the requirement: the constraint that stopped the closest
/// point (the one that breaks the fewest constraints, by the least), and that point; when
/// no point could be built, why the first one was refused.
fn infeasible(r: &Requirement, all: &[Candidate], invalid: Option<&str>) -> DesignError {
    let over = |c: &Candidate, l: Limit| -> f64 {
        match l {
            Limit::Error => c
                .err_lsb
                .or(c.lower_lsb)
                .or(c.screen_lsb)
                .map_or(f64::INFINITY, |e| e / r.target_lsb - 1.0),
            Limit::Cells => c.cells as f64 / r.max_cells.unwrap_or(1).max(1) as f64 - 1.0,
            Limit::Latency => c.latency as f64 / r.max_latency.unwrap_or(1).max(1) as f64 - 1.0,
            Limit::Clock => r.target_mhz.unwrap_or(0.0) / c.fmax_mhz - 1.0,
            Limit::Fit => c.fit_excess,
        }
        .max(0.0)
    };
    // Points whose error is known to be within the target or not (a screen within it
    // without a bound says nothing).
    let judged = all
        .iter()
        .filter(|c| c.err_lsb.is_some() || c.fails.contains(&Limit::Error));
    let closest = judged.min_by(|a, b| {
        let ka = (
            a.fails.len(),
            a.fails.iter().map(|&l| over(a, l)).sum::<f64>(),
        );
        let kb = (
            b.fails.len(),
            b.fails.iter().map(|&l| over(b, l)).sum::<f64>(),
        );
        ka.partial_cmp(&kb).expect("finite or infinite, never NaN")
    });
    let Some(c) = closest else {
        return DesignError::Infeasible {
            tightest: match invalid {
                Some(why) if all.is_empty() => format!("no configuration can be built ({why})"),
                _ => "no configuration could be built and judged (every point invalid or off the part or the clock)".into(),
            },
            closest: "none".into(),
        };
    };
    // The cheapest point within the error target (certified), when the closest is not one:
    // what relaxing the other constraints would give.
    let within = all
        .iter()
        .filter(|o| {
            o.err_lsb.is_some_and(|e| e <= r.target_lsb) && !o.fails.contains(&Limit::Error)
        })
        .min_by(|a, b| {
            let ka = (
                a.fails.iter().map(|&l| over(a, l)).sum::<f64>(),
                a.score(r.objective),
            );
            let kb = (
                b.fails.iter().map(|&l| over(b, l)).sum::<f64>(),
                b.score(r.objective),
            );
            ka.partial_cmp(&kb).expect("finite")
        })
        .filter(|o| c.fails.contains(&Limit::Error) && !std::ptr::eq(*o, c));
    let tightest: Vec<String> = c
        .fails
        .iter()
        .map(|&l| match l {
            // Which of the part's resources it overflows.
            Limit::Fit => {
                let (lut, bram) = r.part.capacity();
                let dsp = r.part.dsp_capacity();
                let mut over = vec![];
                if c.lut4 > lut as u64 {
                    over.push(format!("{} LUT4 of {lut}", c.lut4));
                }
                if c.bram > bram as u64 {
                    over.push(format!("{} BRAM of {bram}", c.bram));
                }
                if c.dsp > dsp as u64 {
                    over.push(format!("{} DSP of {dsp}", c.dsp));
                }
                format!("{} ({} needed)", l.describe(r), over.join(", "))
            }
            // Exact unit inputs reach every ideal value, some halfway between two codes: no
            // unit is within less than half an LSB of ideal over every input.
            Limit::Error
                if r.against == crate::runs::sweep::Against::Ideal
                    && !r.observed
                    && r.target_lsb < 0.5 =>
            {
                format!(
                    "{} (impossible: certified over every input no unit is within less than 0.5 LSB, as some exact input's ideal lies halfway between two codes)",
                    l.describe(r)
                )
            }
            _ => l.describe(r),
        })
        .collect();
    DesignError::Infeasible {
        tightest: tightest.join(" and "),
        closest: format!(
            "{} ({} cells, {} cycles, {:.1} MHz estimated, {})",
            c.label(),
            c.cells,
            c.latency,
            c.fmax_mhz,
            match (c.err_lsb, c.basis, c.lower_lsb, c.screen_lsb) {
                (Some(e), Some(super::Basis::Certified), _, _) =>
                    format!("max error {e:.3} LSB certified"),
                (Some(e), _, _, _) => format!("max error {e:.3} LSB observed on the samples"),
                (None, _, Some(l), _) => format!(
                    "max error at least {l:.3} LSB (its certificate over the probe's exponents)"
                ),
                (None, _, None, s) => format!(
                    "max error {:.3} LSB observed on the samples",
                    s.unwrap_or(f64::NAN)
                ),
            }
        ) + &within.map_or(String::new(), |o| {
            format!(
                "; within the error: {} ({} cells, {} LUT4, {} BRAM, {} DSP, {:.1} MHz estimated, max error {:.3} LSB, breaks {})",
                o.label(),
                o.cells,
                o.lut4,
                o.bram,
                o.dsp,
                o.fmax_mhz,
                o.err_lsb.unwrap_or(f64::NAN),
                o.fails.iter().map(|l| l.describe(r)).collect::<Vec<_>>().join(" and ")
            )
        }),
    }
}

/// The decision in words: the chosen unit, its figures, the runners-up, the search.
pub fn summary(d: &Decision) -> String {
    use std::fmt::Write as _;
    let r = &d.requirement;
    let c = &d.chosen.candidate;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "requirement: {}, max error against {} <= {} LSB, {}{}{}{}; objective {}",
        r.serve.describe(),
        r.against,
        r.target_lsb,
        r.part,
        r.target_mhz
            .map_or(String::new(), |f| format!(" at {f} MHz")),
        r.max_latency
            .map_or(String::new(), |m| format!(", latency <= {m}")),
        r.max_cells
            .map_or(String::new(), |m| format!(", cells <= {m}")),
        r.objective
    );
    for sp in &d.spaces {
        let SpaceSummary {
            space,
            built,
            invalid,
            screened,
            probed,
            bounded,
            ..
        } = sp;
        let _ = writeln!(
            s,
            "search {space}: {built} points built ({invalid} invalid), {screened} screened, \
             {probed} probed, {bounded} bounds; best: {}",
            sp.best_label()
        );
    }
    let line = |f: &Finalist| -> String {
        let c = &f.candidate;
        format!(
            "{}\n    estimate {} cells, {} BRAM, {} DSP, {:.1} MHz, latency {}; max error {:.3} LSB ({}){}",
            c.label(),
            c.cells,
            c.bram,
            c.dsp,
            c.fmax_mhz,
            c.latency,
            c.err_lsb.unwrap_or(f64::NAN),
            match c.basis {
                Some(super::Basis::Certified) => "certified",
                _ => "observed on the samples",
            },
            match &f.synth {
                Some(y) => format!(
                    "\n    synthesised {} cells ({} LUT4, {} CARRY, {} DFF), {} BRAM, {} DSP, placed {} ({:.0} s)",
                    y.cells,
                    y.lut4,
                    y.carry,
                    y.dff,
                    y.bram,
                    y.dsp,
                    y.fmax_mhz
                        .map_or("-".to_string(), |f| format!("{f:.1} MHz")),
                    y.seconds
                ),
                None => String::new(),
            }
        )
    };
    let _ = writeln!(s, "chosen: {}", line(&d.chosen));
    for f in &d.runners_up {
        let _ = writeln!(
            s,
            "runner-up: {}\n    lost: {}",
            line(f),
            f.why_not.as_deref().unwrap_or("")
        );
    }
    for w in &d.warnings {
        let _ = writeln!(s, "note: {w}");
    }
    let _ = writeln!(
        s,
        "search {:.1} s, synthesis {:.1} s; chosen config: {}",
        d.search_s,
        d.synth_s,
        serde_json::to_string(&c.config).unwrap_or_default()
    );
    s
}
