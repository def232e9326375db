//! The search of one unit's space, and the exhaustive grid it is checked against.
//!
//! ```text
//!   start: the unit's defaults, one start per value of a restart axis (the dot
//!          product's form, start.rs); made buildable (every ordered axis one step down
//!          together), then while they miss the error target every ordered axis one step
//!          up together (less those whose step cannot be built), or where that ends short
//!          a climb one step at a time (a raise, a trade, a mode); each start descended and
//!          refined, the best end kept
//!   descend: the neighbours one step away on one axis (any value of a mode axis), each
//!          built and estimated (in parallel); those that rank better, cheapest first, are
//!          judged (screen, lower bound, then bound) until one is within the target: move
//!          there; repeat
//!   refine: each ordered axis one or two steps down, the others repaired (raised one step
//!          at a time, the step that lowers the steering error most) until the target is
//!          met, a descent with that axis held, then a free one; a better end is the new
//!          point, and refinement starts again; the end when no axis gives one
//!   certified requirement: the above on the lower bound (screen and probe, judge.rs),
//!          the end certified; missed: its worst n join the probe, again from the end
//!          repaired (raised until the new lower bound meets the target)
//!   contend (`search_for`, contend.rs): the cheapest built points not yet certified
//!          (nor refused), certified until the confirmation has `want` to choose among;
//!          a better certified one is descended from and becomes the end
//! ```
//!
//! A point's rank is (how far it exceeds the part's capacity, the clock and the budgets
//! `max_cells`, `max_latency`, relative; the objective): a search that starts over them
//! first moves toward them, and one within them never leaves them. The error is hard: a
//! move must keep it within the target. Every point built is kept (the package's plot and runners-up).

pub use super::Outcome;
use super::judge::Judge;
use super::space::{Point, Space};
use super::{Candidate, Limit, Objective, Requirement, cheap_fails, excess};
use crate::device::design::Design;
use crate::io::interrupt;
use crate::models::estimate::estimate;
use rayon::prelude::*;

mod contend;
mod start;
pub use contend::{CONTEND_BOUNDS, search_for};
use std::collections::HashMap;
use std::sync::Arc;

/// Progress: a line of status (points tried, best so far).
pub type Progress<'a> = dyn Fn(&str) + Sync + 'a;

/// A point built and estimated (its design, and whether it fits the part), or why it is
/// invalid.
type Built = std::result::Result<(Candidate, Arc<Design>, bool), String>;

struct Searcher<'a> {
    space: &'a Space,
    req: &'a Requirement,
    judge: &'a Judge,
    progress: &'a Progress<'a>,
    index: HashMap<Point, Option<usize>>,
    /// The design of each candidate, built once (building the explog unit's tables walks
    /// every code of each, a large part of judging a point).
    designs: Vec<Arc<Design>>,
    out: Outcome,
    /// The largest screen a point may have to count as within the target.
    limit: f64,
    /// Whether judging computes the bound (else the screen alone decides).
    certify: bool,
    /// Bounds the current phase may still compute.
    bounds_left: usize,
}

impl<'a> Searcher<'a> {
    /// A search of `space` that has built nothing yet.
    fn new(
        space: &'a Space,
        req: &'a Requirement,
        judge: &'a Judge,
        progress: &'a Progress<'a>,
    ) -> Self {
        Searcher {
            space,
            req,
            judge,
            progress,
            index: HashMap::new(),
            designs: vec![],
            limit: req.target_lsb,
            certify: true,
            bounds_left: usize::MAX,
            out: Outcome {
                candidates: vec![],
                best: None,
                invalid: 0,
                first_invalid: None,
                screened: 0,
                probed: 0,
                bounded: 0,
            },
        }
    }

    /// Builds and estimates `pts` (those not seen yet, in parallel); their indices.
    fn estimate_all(&mut self, pts: &[Point]) -> Vec<Option<usize>> {
        let fresh: Vec<Point> = {
            let mut v: Vec<Point> = pts
                .iter()
                .filter(|p| !self.index.contains_key(*p))
                .cloned()
                .collect();
            v.sort();
            v.dedup();
            v
        };
        let built: Vec<(Point, Built)> = fresh
            .into_par_iter()
            .map(|p| {
                let r = self.build(&p);
                (p, r)
            })
            .collect();
        for (p, r) in built {
            let i = match r {
                Ok((mut c, d, fits)) => {
                    c.fails = cheap_fails(&c, self.req, fits);
                    self.out.candidates.push(c);
                    self.designs.push(d);
                    Some(self.out.candidates.len() - 1)
                }
                Err(e) => {
                    self.out.invalid += 1;
                    self.out.first_invalid.get_or_insert(e);
                    None
                }
            };
            self.index.insert(p, i);
        }
        pts.iter().map(|p| self.index[p]).collect()
    }

    fn build(&self, p: &Point) -> Built {
        let cfg = self.space.config(p);
        let d = Arc::new(Design::new(&cfg).map_err(|e| e.to_string())?);
        let e = estimate(&d, self.req.part);
        let (lut_cap, bram_cap) = self.req.part.capacity();
        let over = |used: u64, cap: u32| (used as f64 / (cap as f64).max(0.5) - 1.0).max(0.0);
        let fit_excess = over(e.ice40.lut4, lut_cap)
            + over(e.ice40.bram, bram_cap)
            + over(e.ice40.dsp, self.req.part.dsp_capacity());
        Ok((
            Candidate {
                space: self.space.name.clone(),
                values: self.space.values(p),
                config: cfg,
                cells: e.ice40.cells(),
                lut4: e.ice40.lut4,
                ge: e.ge,
                bram: e.ice40.bram,
                dsp: e.ice40.dsp,
                latency: e.latency_cycles,
                fmax_mhz: e.fmax_mhz,
                fit_excess,
                screen_lsb: None,
                lower_lsb: None,
                probe_version: 0,
                err_lsb: None,
                basis: None,
                fails: vec![],
            },
            d,
            e.fits,
        ))
    }

    /// Judges candidate `i`: its screen (once); when the bound is the certificate and the
    /// screen is within the limit, its lower bound (the probe; again when the probe has
    /// grown); then, when the search certifies and the lower bound is within the limit, its
    /// bound (once). Whether it counts as within the target in the current phase (by the
    /// lower bound alone while the search runs on the surrogate).
    fn judge(&mut self, i: usize) -> crate::Result<bool> {
        let cap = self.limit.min(self.req.target_lsb);
        if self.out.candidates[i].screen_lsb.is_none() {
            let d = self.designs[i].clone();
            let s = self.judge.screen(&d)?;
            self.out.screened += 1;
            let c = &mut self.out.candidates[i];
            c.screen_lsb = Some(s);
            if s > self.req.target_lsb {
                c.fails.push(Limit::Error);
                c.fails.sort();
            }
        }
        let c = &self.out.candidates[i];
        let s = c.screen_lsb.expect("screened above");
        if s > cap {
            return Ok(false);
        }
        self.probe_lower(i)?;
        let c = &self.out.candidates[i];
        if c.lower_lsb.is_some_and(|l| l > cap) {
            return Ok(false);
        }
        if c.err_lsb.is_none() {
            if !self.certify {
                return Ok(true);
            }
            if self.bounds_left == 0 {
                return Ok(false);
            }
            self.bounds_left -= 1;
            let d = self.designs[i].clone();
            (self.progress)(&format!(
                "{}: bound of {}",
                self.space.name,
                self.out.candidates[i].label()
            ));
            let t0 = std::time::Instant::now();
            let (b, basis) = self.judge.bound(&d, s)?;
            self.out.bounded += 1;
            (self.progress)(&format!(
                "{}: bound {b:.3} LSB ({:.1} s)",
                self.space.name,
                t0.elapsed().as_secs_f64()
            ));
            let c = &mut self.out.candidates[i];
            c.err_lsb = Some(b);
            c.basis = Some(basis);
            if b > self.req.target_lsb && !c.fails.contains(&Limit::Error) {
                c.fails.push(Limit::Error);
                c.fails.sort();
            }
        }
        let c = &self.out.candidates[i];
        Ok(c.err_lsb.is_some_and(|b| b <= self.req.target_lsb))
    }

    /// Candidate `i`'s lower bound on the current probe (computed when the bound is the
    /// certificate and not known yet, or the probe has grown since); `i` is screened.
    fn probe_lower(&mut self, i: usize) -> crate::Result<()> {
        let c = &self.out.candidates[i];
        let s = c.screen_lsb.expect("screened first");
        let version = self.judge.probe().0;
        if !self.judge.costly()
            || c.err_lsb.is_some()
            || (c.lower_lsb.is_some() && c.probe_version == version)
        {
            return Ok(());
        }
        let d = self.designs[i].clone();
        let (l, v) = self.judge.lower(&d)?;
        self.out.probed += 1;
        let c = &mut self.out.candidates[i];
        c.lower_lsb = Some(l.max(s));
        c.probe_version = v;
        // A lower bound past the target: the certificate is too (sound rejection).
        if l > self.req.target_lsb && !c.fails.contains(&Limit::Error) {
            c.fails.push(Limit::Error);
            c.fails.sort();
        }
        Ok(())
    }

    /// The error figure the search steers by: the bound when known, else the lower bound,
    /// else the screen.
    fn steer(&self, i: usize) -> f64 {
        let c = &self.out.candidates[i];
        c.err_lsb
            .or(c.lower_lsb)
            .or(c.screen_lsb)
            .unwrap_or(f64::INFINITY)
    }

    /// The bound of a point within the screen limit (computed now if the surrogate phase
    /// skipped it): whether it is within the target.
    fn certified(&mut self, p: &Point) -> crate::Result<bool> {
        let (certify, left, limit) = (self.certify, self.bounds_left, self.limit);
        self.certify = true;
        self.bounds_left = self.bounds_left.max(1);
        self.limit = self.req.target_lsb;
        let ok = match self.index[p] {
            Some(i) => self.judge(i)?,
            None => false,
        };
        self.certify = certify;
        self.bounds_left = left.saturating_sub(1);
        self.limit = limit;
        Ok(ok)
    }

    fn rank(&self, i: usize) -> (f64, f64) {
        let c = &self.out.candidates[i];
        (excess(c, self.req), c.score(self.req.objective))
    }

    fn status(&self, phase: &str, cur: Option<usize>) {
        let best = match cur {
            Some(i) => {
                let c = &self.out.candidates[i];
                format!(
                    "best {} cells, {} cycles, {}",
                    c.cells,
                    c.latency,
                    match (c.err_lsb, c.lower_lsb) {
                        (Some(e), _) => format!("{e:.3} LSB"),
                        (None, Some(l)) => format!(">= {l:.3} LSB (lower bound)"),
                        _ => format!("{:.3} LSB on the samples", c.screen_lsb.unwrap_or(f64::NAN)),
                    }
                )
            }
            None => "no point meets the requirement yet".into(),
        };
        (self.progress)(&format!(
            "{} {phase}: {} points built, {} judged, {} probed, {} bounds; {best}",
            self.space.name,
            self.out.candidates.len(),
            self.out.screened,
            self.out.probed,
            self.out.bounded
        ));
    }

    /// The points one step from `p` on one axis (every other value on a mode axis), the
    /// `frozen` axis left as it is.
    fn neighbours(&self, p: &Point, frozen: Option<usize>) -> Vec<Point> {
        let mut v = vec![];
        for (k, a) in self.space.axes.iter().enumerate() {
            if Some(k) == frozen {
                continue;
            }
            let others: Vec<usize> = if a.ordered {
                [p[k].wrapping_sub(1), p[k] + 1]
                    .into_iter()
                    .filter(|&j| j < a.values.len())
                    .collect()
            } else {
                (0..a.values.len()).filter(|&j| j != p[k]).collect()
            };
            for j in others {
                let mut q = p.clone();
                q[k] = j;
                v.push(q);
            }
        }
        v
    }

    /// One improving move from `p` among its neighbours, cheapest first.
    fn improve(&mut self, p: &Point, frozen: Option<usize>) -> crate::Result<Option<Point>> {
        let cur = self.index[p].expect("a built point");
        let nb = self.neighbours(p, frozen);
        let idx = self.estimate_all(&nb);
        let here = self.rank(cur);
        let by_error = self.req.objective == Objective::Error;
        let mut better: Vec<(usize, Point)> = nb
            .into_iter()
            .zip(idx)
            .filter_map(|(p, i)| i.map(|i| (i, p)))
            .filter(|&(i, _)| {
                // The error objective's rank is known only once judged: every point within
                // the budgets is a contender.
                let r = self.rank(i);
                if by_error { r.0 <= here.0 } else { r < here }
            })
            .collect();
        // The error objective's rank needs the bound: judge them all, best kept.
        if by_error {
            let mut found: Option<(usize, Point)> = None;
            for (i, p) in better {
                interrupt::check()?;
                if self.judge(i)?
                    && self.rank(i) < here
                    && found
                        .as_ref()
                        .is_none_or(|(f, _)| self.rank(i) < self.rank(*f))
                {
                    found = Some((i, p));
                }
            }
            return Ok(found.map(|f| f.1));
        }
        better.sort_by(|a, b| self.rank(a.0).partial_cmp(&self.rank(b.0)).expect("finite"));
        for (i, p) in better {
            interrupt::check()?;
            if self.judge(i)? {
                return Ok(Some(p));
            }
        }
        Ok(None)
    }

    /// Descends from `p` (within the error target) until no neighbour improves.
    fn descend(&mut self, mut p: Point, frozen: Option<usize>) -> crate::Result<Point> {
        loop {
            self.status("descent", self.index[&p]);
            match self.improve(&p, frozen)? {
                Some(q) => p = q,
                None => return Ok(p),
            }
        }
    }

    /// From `q` (which may miss the target), raises one ordered axis at a time, the one
    /// whose step lowers the screened error most (`frozen` stays), until the target is met;
    /// at most `REPAIR_STEPS` steps.
    fn repair(&mut self, mut q: Point, frozen: usize) -> crate::Result<Option<Point>> {
        for _ in 0..REPAIR_STEPS {
            interrupt::check()?;
            let Some(i) = self.estimate_all(std::slice::from_ref(&q))[0] else {
                return Ok(None);
            };
            if self.judge(i)? {
                return Ok(Some(q));
            }
            let ups: Vec<Point> = (0..q.len())
                .filter(|&l| l != frozen && self.space.axes[l].ordered)
                .filter(|&l| q[l] + 1 < self.space.axes[l].values.len())
                .map(|l| {
                    let mut r = q.clone();
                    r[l] += 1;
                    r
                })
                .collect();
            let idx = self.estimate_all(&ups);
            let mut best: Option<(f64, f64, Point)> = None;
            for (r, i) in ups.into_iter().zip(idx) {
                let Some(i) = i else { continue };
                self.judge(i)?;
                let key = (self.steer(i), self.rank(i).1);
                if best.as_ref().is_none_or(|b| key < (b.0, b.1)) {
                    best = Some((key.0, key.1, r));
                }
            }
            match best {
                Some((_, _, r)) => q = r,
                None => return Ok(None),
            }
        }
        Ok(None)
    }

    /// Refinement: each ordered axis one or two steps down, the others repaired to the
    /// target, a descent with that axis held, then a free one; the first that ends better
    /// than `p`.
    fn refine(&mut self, p: &Point) -> crate::Result<Option<Point>> {
        let here = self.rank(self.index[p].expect("a built point"));
        for k in 0..p.len() {
            if !self.space.axes[k].ordered {
                continue;
            }
            for d in 1..=2 {
                if p[k] < d {
                    continue;
                }
                let mut q = p.clone();
                q[k] -= d;
                self.status("refinement", self.index[p]);
                let Some(r) = self.repair(q, k)? else {
                    continue;
                };
                let r = self.descend(r, Some(k))?;
                let r = self.descend(r, None)?;
                if self.rank(self.index[&r].expect("a built point")) < here {
                    return Ok(Some(r));
                }
            }
        }
        Ok(None)
    }

    /// Start, descend, refine: the best point under the current judging, over every start
    /// of the space (`start.rs`); from `from` alone (a point that met the target under an
    /// earlier judging: kept or repaired) when given.
    fn local(&mut self, from: Option<Point>) -> crate::Result<Option<Point>> {
        let from = match from {
            Some(q) => self.repair(q, usize::MAX)?,
            None => None,
        };
        let starts = match from {
            Some(p) => vec![p],
            None => self.starts()?,
        };
        let mut best = None;
        for p in starts {
            let mut p = self.descend(p, None)?;
            while let Some(q) = self.refine(&p)? {
                p = q;
            }
            best = self.better(best, p);
        }
        Ok(best)
    }

    fn better(&self, a: Option<Point>, b: Point) -> Option<Point> {
        match a {
            Some(a)
                if self.rank(self.index[&a].expect("built"))
                    <= self.rank(self.index[&b].expect("built")) =>
            {
                Some(a)
            }
            _ => Some(b),
        }
    }

    /// With a cheap bound (observed), or for the error objective, the search judges every
    /// point by its bound. With the certificate (seconds a point) it runs on the lower
    /// bound (the screen and the probe) as a surrogate, and certifies the point it ends at.
    /// Every better neighbour of that point was refused by a sound lower bound, so a
    /// certified end is the certified search's end too. If its bound misses the target,
    /// the exponent where it is reached has joined the probe (the lower bound now holds it
    /// exactly at that point) and the search runs again from that end, repaired (at most
    /// `SURROGATE_ROUNDS` rounds); should the probe not have grown, the limit is lowered by
    /// the gap between bound and lower bound instead. A final descent by the certificate (at
    /// most `POLISH_BOUNDS` bounds) takes back what a lowered limit gave away.
    fn run(&mut self) -> crate::Result<()> {
        if !self.judge.costly() || self.req.objective == Objective::Error {
            self.certify = true;
            self.out.best = match self.local(None)? {
                Some(p) => self.index[&p],
                None => None,
            };
            return Ok(());
        }
        let target = self.req.target_lsb;
        let mut best: Option<Point> = None;
        self.certify = false;
        let mut from: Option<Point> = None;
        for round in 1..=SURROGATE_ROUNDS {
            let Some(p) = self.local(from.take())? else {
                break;
            };
            let i = self.index[&p].expect("built");
            let before = self.judge.probe().0;
            if self.certified(&p)? {
                best = self.better(best, p);
                break;
            }
            let c = &self.out.candidates[i];
            (self.progress)(&format!(
                "{} round {round}: the end certifies at {:.3} LSB (lower bound {:.3}); probe now {} exponents",
                self.space.name,
                c.err_lsb.unwrap_or(f64::NAN),
                c.lower_lsb.unwrap_or(f64::NAN),
                self.judge.probe().1.len()
            ));
            from = Some(p.clone());
            if self.judge.probe().0 == before {
                let gap = c.err_lsb.unwrap_or(target) - c.lower_lsb.or(c.screen_lsb).unwrap_or(0.0);
                let limit = (target - gap).min(self.limit - 0.05 * target);
                if limit <= 0.0 {
                    break;
                }
                self.limit = limit;
            }
        }
        self.limit = target;
        self.certify = true;
        self.bounds_left = POLISH_BOUNDS;
        let p = match best {
            Some(b) => Some(self.descend(b, None)?),
            None => self.start()?.map(|p| self.descend(p, None)).transpose()?,
        };
        self.out.best = p.and_then(|p| self.index[&p]);
        Ok(())
    }
}

/// Rounds of the surrogate search (each a start, descent and refinement on the screen).
const SURROGATE_ROUNDS: usize = 12;
/// Bounds the final descent by the certificate may compute.
const POLISH_BOUNDS: usize = 60;

/// The most steps a repair takes (each raises one axis by one step).
const REPAIR_STEPS: usize = 8;

/// Searches one space for the best point meeting the requirement.
pub fn search(
    space: &Space,
    req: &Requirement,
    judge: &Judge,
    progress: &Progress<'_>,
) -> crate::Result<Outcome> {
    search_for(space, req, judge, progress, 0)
}

/// Every point of the space built and judged: the best within the error target, ranked as
/// the search ranks (the reference the search is tested against; only for small spaces).
pub fn exhaustive(space: &Space, req: &Requirement, judge: &Judge) -> crate::Result<Outcome> {
    let mut s = Searcher::new(space, req, judge, &|_| {});
    let grid = space.grid();
    let idx = s.estimate_all(&grid);
    let mut best: Option<usize> = None;
    for i in idx.into_iter().flatten() {
        if s.judge(i)? && best.is_none_or(|b| s.rank(i) < s.rank(b)) {
            best = Some(i);
        }
    }
    s.out.best = best;
    Ok(s.out)
}
