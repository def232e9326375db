//! After the search: the contenders. The estimate ranks points a percent apart (the
//! whole-range unit's cheapest dozen lie within 2 %) more finely than it predicts Yosys
//! (synthesised / estimated runs 0.92 to 1.03 across the calibration rows), so the end of
//! one descent is not the only point worth synthesising, and the descent itself leaves
//! cheaper points built but never certified (neighbours ranked after the move it took).
//!
//! ```text
//!   built, within the clock, the part and the budgets, not refused by a sound lower
//!   bound, not yet certified, cheapest first
//!     --judged by the certificate (screen, lower bound, bound), until `want` points of
//!       the space are certified within the target and the next contender ranks past the
//!       want-th of them, or CONTEND_BOUNDS bounds are spent
//!     --the best certified point better than the search's end: a descent from it by the
//!       certificate (at most POLISH_BOUNDS bounds), then contenders again
//! ```
//!
//! Every figure is the same certificate the search judges by: a contender only widens
//! the set of certified points the confirmation (Yosys, nextpnr) chooses among.

use super::{Outcome, POLISH_BOUNDS, Progress, Searcher};
use crate::flow::design::judge::Judge;
use crate::flow::design::space::{Point, Space};
use crate::flow::design::{Requirement, excess};
use crate::io::interrupt;

/// Bounds the contenders may compute in one pass.
pub const CONTEND_BOUNDS: usize = 24;
/// Points one pass may judge (a screen or a lower bound each; most refuse by them).
const CONTEND_JUDGED: usize = 200;
/// Passes (each may end in a descent from a better certified point).
const CONTEND_ROUNDS: usize = 3;

/// [`super::search`], then its contenders certified until `want` points meet the
/// requirement (what confirmation chooses among; a better one found so becomes the end).
pub fn search_for(
    space: &Space,
    req: &Requirement,
    judge: &Judge,
    progress: &Progress<'_>,
    want: usize,
) -> crate::Result<Outcome> {
    let mut s = Searcher::new(space, req, judge, progress);
    s.run()?;
    s.contend(want)?;
    Ok(s.out)
}

impl Searcher<'_> {
    /// The points within the target as certified, best first.
    fn certified_ranked(&self) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.out.candidates.len())
            .filter(|&i| {
                let c = &self.out.candidates[i];
                c.feasible() && c.err_lsb.is_some_and(|e| e <= self.req.target_lsb)
            })
            .collect();
        v.sort_by(|&a, &b| self.rank(a).partial_cmp(&self.rank(b)).expect("finite"));
        v
    }

    /// The point of candidate `i`.
    fn point_of(&self, i: usize) -> Point {
        self.index
            .iter()
            .find(|&(_, &j)| j == Some(i))
            .map(|(p, _)| p.clone())
            .expect("every candidate has its point")
    }

    /// Certifies the contenders until `want` points are certified within the target (see
    /// the module's text); a certified one better than the search's end becomes the end,
    /// descended from.
    pub(super) fn contend(&mut self, want: usize) -> crate::Result<()> {
        if want == 0 {
            return Ok(());
        }
        self.limit = self.req.target_lsb;
        self.certify = true;
        for _ in 0..CONTEND_ROUNDS {
            self.bounds_left = CONTEND_BOUNDS;
            let mut order: Vec<usize> = (0..self.out.candidates.len())
                .filter(|&i| {
                    let c = &self.out.candidates[i];
                    c.fails.is_empty() && c.err_lsb.is_none() && excess(c, self.req) == 0.0
                })
                .collect();
            order.sort_by(|&a, &b| self.rank(a).partial_cmp(&self.rank(b)).expect("finite"));
            for i in order.into_iter().take(CONTEND_JUDGED) {
                interrupt::check()?;
                let top = self.certified_ranked();
                // It cannot enter the best `want` any more (nor can the rest: ranked after it).
                if self.bounds_left == 0
                    || top.len() >= want && self.rank(i) > self.rank(top[want - 1])
                {
                    break;
                }
                self.judge(i)?;
            }
            self.status("contenders", self.out.best);
            let Some(&b) = self.certified_ranked().first() else {
                return Ok(());
            };
            if self.out.best.is_some_and(|e| self.rank(e) <= self.rank(b)) {
                return Ok(());
            }
            self.bounds_left = POLISH_BOUNDS;
            let p = self.descend(self.point_of(b), None)?;
            self.out.best = self.index[&p];
        }
        Ok(())
    }
}
