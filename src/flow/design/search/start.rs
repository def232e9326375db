//! Where a search starts: one start per combination of the space's `restart` axes (the
//! dot product's form), each the unit's defaults made buildable and then raised until
//! within the error target.
//!
//! ```text
//!   defaults, with the form's value
//!     --not buildable (Design::new refuses it: the distance form's squarers at the
//!       product form's w_in miss the clock)--> every ordered axis one step down
//!       together, until buildable
//!     --misses the target--> every ordered axis one step up together, or if that cannot
//!       be built one axis after another, each step kept if the point stays buildable;
//!       until within the target
//!     --the raise ends short of the target--> climb, from the point of the raise the
//!       error judged closest: one step at a time, an ordered axis up (where that cannot be
//!       built, with a trade: another ordered axis down or a mode's other value), or a
//!       mode's other value; the buildable step closest to the target, trades and modes
//!       only where they lower the error; until within the target or no step builds
//!     --the climb ends short too--> once more (lower, raise, climb) from the start with
//!       the log, p and exp roundings truncating
//! ```
//!
//! Without the first arrow a form whose defaults cannot be built had no start at all, and
//! without the exception in the second a raise past what the form can build ended it.
//! Without the climb, a clock that bounds several axes at once, or a mode held at its
//! default, ended the start short of the target. Observed (the teapot's samples, the UP5K
//! at 40 MHz, on d06299d and 5cf30ad): the lowering reached w_in 14, segments 4; the raise
//! passed w_in 16 (probe's lower bound 5.7 LSB), then every axis up and the segments to
//! 128 while log_frac stayed at 15 (lower bound near 3 LSB): past it, log_l's half-up
//! rounding misses the clock. No point met the target; the climb trades the rounding to
//! truncation for log_frac's step and ends within it (certified 0.959 LSB at w_in 17). The
//! climb runs only when the raise fails, so a start the raise found is unchanged.

use super::Searcher;
use crate::device::config::Point as RoundAt;
use crate::device::param::Param;
use crate::flow::design::space::{Point, Setting};
use crate::io::interrupt;

impl Searcher<'_> {
    /// The starts of the space that meet the target (surrogate or certified, as judging is
    /// set), in the order of `Space::starts`.
    pub(super) fn starts(&mut self) -> crate::Result<Vec<Point>> {
        let mut v = vec![];
        for p in self.space.starts() {
            if let Some(q) = self.start_from(p)? {
                v.push(q);
            }
        }
        Ok(v)
    }

    /// The first start that meets the target.
    pub(super) fn start(&mut self) -> crate::Result<Option<Point>> {
        for p in self.space.starts() {
            if let Some(q) = self.start_from(p)? {
                return Ok(Some(q));
            }
        }
        Ok(None)
    }

    /// From `p`: made buildable, then raised until within the target; `None` when no
    /// buildable point on the way meets it.
    fn start_from(&mut self, p: Point) -> crate::Result<Option<Point>> {
        let mut closest = None;
        if let Some(q) = self.raise(p.clone(), &mut closest)? {
            return Ok(Some(q));
        }
        let found = match closest.take() {
            Some((_, q)) => self.climb(q)?,
            None => None,
        };
        // Once more with the internal roundings truncating: on the UP5K at 40 MHz (main
        // fcfafa1's estimate) the half-up start's raise stopped at log_frac 13 and its
        // climb drifted on the segments, while log/p/exp truncating (the teapot's HX8K
        // answer's modes) builds the fractions that certify. Only where the first failed, so
        // a start found before is unchanged.
        let t = self.truncating(&p);
        if found.is_some() || t == p {
            return Ok(found);
        }
        if let Some(q) = self.raise(t, &mut closest)? {
            return Ok(Some(q));
        }
        match closest {
            Some((_, q)) => self.climb(q),
            None => Ok(None),
        }
    }

    /// `p` with the roundings inside the datapath (log, p, exp: the ones whose requantiser
    /// sits on a sub-stage a wider fraction lengthens) set to truncation.
    fn truncating(&self, p: &Point) -> Point {
        let mut q = p.clone();
        for (k, a) in self.space.axes.iter().enumerate() {
            let inside = matches!(
                a.setting,
                Setting::Param(Param::Round(RoundAt::Log | RoundAt::P | RoundAt::Exp))
            );
            if let (true, Some(j)) = (inside, a.values.iter().position(|v| v == "trunc")) {
                q[k] = j;
            }
        }
        q
    }

    /// From `p`: made buildable, then every ordered axis raised together (one at a time
    /// where that cannot be built) until within the target; `None` when none is. `closest`
    /// is set to the point of the raise whose steering error was lowest.
    fn raise(
        &mut self,
        mut p: Point,
        closest: &mut Option<(f64, Point)>,
    ) -> crate::Result<Option<Point>> {
        let ordered: Vec<usize> = (0..p.len())
            .filter(|&k| self.space.axes[k].ordered)
            .collect();
        let built = |s: &mut Self, q: &Point| s.estimate_all(std::slice::from_ref(q))[0];
        while built(self, &p).is_none() {
            let mut lowered = false;
            for &k in &ordered {
                if p[k] > 0 {
                    p[k] -= 1;
                    lowered = true;
                }
            }
            if !lowered {
                return Ok(None);
            }
        }
        loop {
            interrupt::check()?;
            let i = built(self, &p).expect("buildable: checked before the raise");
            if self.judge(i)? {
                return Ok(Some(p));
            }
            let e = self.steer(i);
            if closest.as_ref().is_none_or(|(c, _)| e < *c) {
                *closest = Some((e, p.clone()));
            }
            let up: Vec<usize> = ordered
                .iter()
                .copied()
                .filter(|&k| p[k] + 1 < self.space.axes[k].values.len())
                .collect();
            let raise = |q: &Point, axes: &[usize]| {
                let mut r = q.clone();
                for &k in axes {
                    r[k] += 1;
                }
                r
            };
            let mut next = raise(&p, &up);
            if built(self, &next).is_none() {
                // One axis at a time, each step kept only if the point stays buildable (two
                // steps each buildable alone may not be together: one segment's delay).
                next = p.clone();
                for &k in &up {
                    let r = raise(&next, &[k]);
                    if built(self, &r).is_some() {
                        next = r;
                    }
                }
            }
            self.status("start", None);
            if next == p {
                return Ok(None);
            }
            p = next;
        }
    }

    /// From `p` (buildable), one step at a time: an ordered axis one step up; where that
    /// cannot be built, it with a trade (another ordered axis one step down, or a mode
    /// axis's other value: log rounding that truncates shortens the sub-path a wider
    /// log_frac lengthens); or a mode axis's other value alone. Trades and modes are taken
    /// only where they lower the steering error, so a climb cannot cycle (raises only rise).
    /// Among the steps that build, the cheapest within the target ends the climb; else the
    /// one with the lowest steering error (then rank) is taken. `None` when no step builds.
    fn climb(&mut self, mut p: Point) -> crate::Result<Option<Point>> {
        let axes = &self.space.axes;
        loop {
            interrupt::check()?;
            let i = self.index[&p].expect("the climb stays on built points");
            if self.judge(i)? {
                return Ok(Some(p));
            }
            let here = self.closeness(i)?;
            let step = |q: &Point, k: usize, j: usize| {
                let mut r = q.clone();
                r[k] = j;
                r
            };
            let ups: Vec<Point> = (0..p.len())
                .filter(|&k| axes[k].ordered && p[k] + 1 < axes[k].values.len())
                .map(|k| step(&p, k, p[k] + 1))
                .collect();
            let built = self.estimate_all(&ups);
            // (whether the step is a raise alone, the point)
            let mut steps: Vec<(bool, Point)> = vec![];
            for (q, b) in ups.into_iter().zip(built) {
                if b.is_some() {
                    steps.push((true, q));
                    continue;
                }
                for (l, a) in axes.iter().enumerate().filter(|&(l, _)| q[l] == p[l]) {
                    if a.ordered {
                        if q[l] > 0 {
                            steps.push((false, step(&q, l, q[l] - 1)));
                        }
                    } else {
                        for j in (0..a.values.len()).filter(|&j| j != q[l]) {
                            steps.push((false, step(&q, l, j)));
                        }
                    }
                }
            }
            for (k, a) in axes.iter().enumerate().filter(|(_, a)| !a.ordered) {
                for j in (0..a.values.len()).filter(|&j| j != p[k]) {
                    steps.push((false, step(&p, k, j)));
                }
            }
            let pts: Vec<Point> = steps.iter().map(|s| s.1.clone()).collect();
            let idx = self.estimate_all(&pts);
            let mut met: Option<(usize, Point)> = None;
            let mut best: Option<((bool, f64), f64, Point)> = None;
            for ((raise, q), i) in steps.into_iter().zip(idx) {
                let Some(i) = i else { continue };
                if self.judge(i)? {
                    if met
                        .as_ref()
                        .is_none_or(|(m, _)| self.rank(i) < self.rank(*m))
                    {
                        met = Some((i, q));
                    }
                    continue;
                }
                let key = (self.closeness(i)?, self.rank(i).1);
                if !raise && key.0 >= here {
                    continue;
                }
                if best.as_ref().is_none_or(|b| key < (b.0, b.1)) {
                    best = Some((key.0, key.1, q));
                }
            }
            self.status("start (climb)", None);
            if let Some((_, q)) = met {
                return Ok(Some(q));
            }
            match best {
                Some((_, _, q)) => p = q,
                None => return Ok(None),
            }
        }
    }

    /// How close judged candidate `i` is to the target, for the climb: whether its screen
    /// misses the target, then its steering error, every point whose screen is within the
    /// target compared on its lower bound (probed now if the phase's limit skipped it). A
    /// point whose screen misses is not probed (the paper unit's probe takes ~0.4 s a point,
    /// and a climb passes hundreds) and ranks after every point whose screen does not.
    fn closeness(&mut self, i: usize) -> crate::Result<(bool, f64)> {
        let miss = self.out.candidates[i]
            .screen_lsb
            .is_none_or(|s| s > self.req.target_lsb);
        if !miss {
            self.probe_lower(i)?;
        }
        Ok((miss, self.steer(i)))
    }
}
