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
//! ```
//!
//! Without the first arrow a form whose defaults cannot be built had no start at all, and
//! without the exception in the second a raise past what the form can build ended it.

use super::Searcher;
use crate::flow::design::space::Point;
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
    fn start_from(&mut self, mut p: Point) -> crate::Result<Option<Point>> {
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
}
