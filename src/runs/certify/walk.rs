//! The exhaustive part of the certificate: for one exponent, every code the datapath can
//! see after the front end, grouped into runs of equal output, each run's output against
//! the ideal over every exact value that can reach the run.
//!
//! ```text
//!   codes k (d, or x in core mode) --[device, exactly: Fast]--> out(k)
//!   runs [a, b] of equal out y  -->  reachable v in [a lsb + lo, b lsb + hi]   (front.rs)
//!   err(run) = max |y - FS g(v)| over that interval = at its two ends   (g monotone in v)
//! ```
//!
//! `g` is `max(c, 0)^n` of the cosine `c` (vector modes) or `cos^n x`, 0 past `cos x <= 0`
//! (core mode, `x` the angle): monotone, so an interval's worst case is at an end, and only
//! run ends are evaluated (a few hundred per exponent where the output is monotone).

use crate::device::design::Design;

/// The value axis of one walk.
#[derive(Clone, Copy, Debug)]
pub(super) struct Space {
    /// Value of one code.
    pub lsb: f64,
    /// A code `k` is reached from values in `[k lsb + lo, k lsb + hi]` (`lo <= 0 <= hi`).
    pub lo: f64,
    pub hi: f64,
    /// The domain of values: `[v_min, v_max]` (the cosine's `[-1, 1]`, the angle's `[0, 2]`).
    pub v_min: f64,
    pub v_max: f64,
    /// The top code takes every value up to `v_max` (the source saturates to it).
    pub top: i64,
    /// `true`: the variable is the angle (`g` falls as it grows).
    pub angle: bool,
    /// Codes whose own value lies in the domain: the datapath part and the correctly
    /// rounded count run over these.
    pub dp_lo: i64,
    pub dp_hi: i64,
    /// `2^w_out - 1`.
    pub full: f64,
    /// The reach that grows with the distance from the top (the distance form's
    /// `e_slope`, front.rs): a value `c` reaches `F` with `|F - c| <= (hi or -lo) +
    /// slope sqrt(2 (1 - c))`; 0 for the others (vector modes only).
    pub slope: f64,
}

/// `sqrt(2 (1 - c))`, `c` clamped to `[-1, 1]`: `|N - H|` of unit vectors with `N.H = c`.
fn dist(c: f64) -> f64 {
    (2.0 * (1.0 - c.clamp(-1.0, 1.0))).sqrt()
}

impl Space {
    /// The smallest value that can reach code `a` (before the domain's clamp). With a
    /// slope, any such `c` has `c >= X - slope dist(c)`, `X = a lsb + lo`; `dist` falls as
    /// `c` grows, so a lower bound `c_k` of `c` gives the next, `X - slope dist(c_k)`, from
    /// `c_0 = X - 2 slope` (`dist <= 2`): each is sound, two steps are tight to `slope^3`.
    pub fn reach_lo(&self, a: i64) -> f64 {
        let x = a as f64 * self.lsb + self.lo;
        if self.slope == 0.0 {
            return x;
        }
        let c1 = x - self.slope * dist(x - 2.0 * self.slope);
        x - self.slope * dist(c1)
    }

    /// The largest value that can reach code `b`. With a slope, `c - slope dist(c)` grows
    /// with `c`, so the reachable `c` end at the root `c*` of `c* - slope dist(c*) = Y`,
    /// `Y = b lsb + hi`; `c* >= Y`, so `dist(c*) <= dist(Y)` and `c* <= Y + slope dist(Y)`.
    pub fn reach_hi(&self, b: i64) -> f64 {
        let y = b as f64 * self.lsb + self.hi;
        if self.slope == 0.0 {
            return y;
        }
        y + self.slope * dist(y)
    }

    /// The ideal in output LSBs at value `v`, exponent `n`.
    #[inline]
    pub fn ideal(&self, v: f64, n: u32) -> f64 {
        let c = if self.angle { v.cos() } else { v };
        if c > 0.0 {
            c.powi(n as i32) * self.full
        } else {
            0.0
        }
    }

    /// The correctly rounded code of the ideal at code `k`.
    fn rounded(&self, k: i64, n: u32) -> i64 {
        (self.ideal(k as f64 * self.lsb, n) + 0.5).floor() as i64
    }
}

/// Where a maximum was reached.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Worst {
    pub n: u32,
    /// The code (d, or x in core mode) whose output is compared.
    pub code: i64,
    /// The exact value (cosine, or angle in core mode) at which the error is reached.
    pub value: f64,
    /// The device's output there.
    pub out: i64,
    /// The ideal there, in output LSBs.
    pub ideal_lsb: f64,
    pub err_lsb: f64,
}

/// One exponent's tally.
#[derive(Clone, Debug, Default)]
pub(super) struct NWalk {
    pub cert: Worst,
    pub dp: Worst,
    /// (code, n) pairs counted, those correctly rounded, and those where both the output
    /// and the correctly rounded ideal are 0 (outside the highlight).
    pub pairs: u64,
    pub exact: u64,
    pub zero_exact: u64,
    /// The output rose as the code fell (or the angle grew) somewhere.
    pub rises: bool,
    pub codes: u64,
    /// The run being built: `(a, b, y)`, codes `a..=b`.
    run: Option<(i64, i64, i64)>,
}

impl NWalk {
    fn cand(w: &mut Worst, n: u32, code: i64, value: f64, out: i64, ideal: f64) {
        let e = (out as f64 - ideal).abs();
        if e > w.err_lsb {
            *w = Worst {
                n,
                code,
                value,
                out,
                ideal_lsb: ideal,
                err_lsb: e,
            };
        }
    }

    /// Adds code range `a..=b` with output `y`; merged with the run being built when the
    /// two are adjacent with the same output (a hull that overlaps another is kept apart:
    /// evaluating it alone over its whole interval is still sound).
    pub fn push(&mut self, sp: &Space, n: u32, a: i64, b: i64, y: i64) {
        self.codes += (b - a + 1) as u64;
        match self.run {
            Some((ra, rb, ry)) if ry == y && (b + 1 == ra || rb + 1 == a) => {
                self.run = Some((ra.min(a), rb.max(b), y));
            }
            Some(r) => {
                // Walks run from the ideal's largest values down: a larger output next is a rise.
                self.rises |= y > r.2;
                self.flush_run(sp, n, r);
                self.run = Some((a, b, y));
            }
            None => self.run = Some((a, b, y)),
        }
    }

    pub fn finish(&mut self, sp: &Space, n: u32) {
        if let Some(r) = self.run.take() {
            self.flush_run(sp, n, r);
        }
    }

    fn flush_run(&mut self, sp: &Space, n: u32, (a, b, y): (i64, i64, i64)) {
        let lo = sp.reach_lo(a).max(sp.v_min);
        let hi = if b >= sp.top {
            sp.v_max
        } else {
            sp.reach_hi(b).min(sp.v_max)
        };
        for (code, v) in [(a, lo), (b, hi)] {
            Self::cand(&mut self.cert, n, code, v, y, sp.ideal(v, n));
        }
        let (a2, b2) = (a.max(sp.dp_lo), b.min(sp.dp_hi));
        if a2 > b2 {
            return;
        }
        for k in [a2, b2] {
            let v = k as f64 * sp.lsb;
            Self::cand(&mut self.dp, n, k, v, y, sp.ideal(v, n));
        }
        self.pairs += (b2 - a2 + 1) as u64;
        let exact = count_rounded_to(sp, n, a2, b2, y);
        self.exact += exact;
        if y == 0 {
            self.zero_exact += exact;
        }
    }

    /// A candidate beside the runs: codes `a..=b` whose output is 0 and whose ideal (and
    /// every reachable value's) is at most `bound` (a tail the walk proved and skipped).
    pub fn zero_tail(&mut self, sp: &Space, n: u32, a: i64, b: i64) {
        if a > b {
            return;
        }
        let v = sp.reach_hi(b).min(sp.v_max);
        Self::cand(&mut self.cert, n, b, v, 0, sp.ideal(v, n));
        let (a2, b2) = (a.max(sp.dp_lo), b.min(sp.dp_hi));
        if a2 <= b2 {
            let v = b2 as f64 * sp.lsb;
            Self::cand(&mut self.dp, n, b2, v, 0, sp.ideal(v, n));
            let k = (b2 - a2 + 1) as u64;
            self.pairs += k;
            // The caller proved the ideal below half an LSB here: every code rounds to 0.
            self.exact += k;
            self.zero_exact += k;
        }
    }
}

/// How many codes in `a..=b` have a correctly rounded ideal equal to `y` (the rounded
/// ideal is monotone in the code, so the set is a range: two binary searches).
fn count_rounded_to(sp: &Space, n: u32, a: i64, b: i64, y: i64) -> u64 {
    // key(k) non-decreasing in k.
    let key = |k: i64| {
        let r = sp.rounded(k, n);
        if sp.angle { -r } else { r }
    };
    let t = if sp.angle { -y } else { y };
    // The first k in a..=b+1 with key(k) > lim.
    let first_above = |lim: i64| {
        let (mut lo, mut hi) = (a, b + 1);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if key(mid) > lim {
                hi = mid
            } else {
                lo = mid + 1
            }
        }
        lo
    };
    (first_above(t) - first_above(t - 1)).max(0) as u64
}

/// The codes the argument unit maps to each `x`: `hull[x] = (first d, last d, count)`.
pub(super) fn x_hulls(d: &Design, xs: &[i64], d_lo: i64) -> Vec<(i64, i64, u64)> {
    let x_max = crate::runs::verify::paper(d).fmt.x.max_raw();
    let mut hull = vec![(i64::MAX, i64::MIN, 0u64); (x_max + 1) as usize];
    for (i, &x) in xs.iter().enumerate() {
        if (0..=x_max).contains(&x) {
            let dc = d_lo + i as i64;
            let h = &mut hull[x as usize];
            h.0 = h.0.min(dc);
            h.1 = h.1.max(dc);
            h.2 += 1;
        }
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> Space {
        Space {
            lsb: 1.0 / 64.0,
            lo: -0.01,
            hi: 0.01,
            v_min: -1.0,
            v_max: 1.0,
            top: 70,
            angle: false,
            dp_lo: 1,
            dp_hi: 64,
            full: 255.0,
            slope: 0.0,
        }
    }

    /// The count of correctly rounded codes by binary search equals a count code by code.
    #[test]
    fn rounded_count_equals_brute_force() {
        let sp = space();
        for n in [1, 3, 17] {
            for y in 0..=255 {
                let brute = (1..=64).filter(|&k| sp.rounded(k, n) == y).count() as u64;
                assert_eq!(count_rounded_to(&sp, n, 1, 64, y), brute, "n {n} y {y}");
            }
        }
    }

    /// A run's error is the worst over every value its codes can be reached from: check
    /// against a dense scan of the interval.
    #[test]
    fn run_error_is_the_worst_over_its_interval() {
        let sp = space();
        let mut w = NWalk::default();
        w.push(&sp, 5, 40, 44, 120);
        w.finish(&sp, 5);
        let (lo, hi) = (40.0 / 64.0 - 0.01, 44.0 / 64.0 + 0.01);
        let dense = (0..=10_000)
            .map(|i| lo + (hi - lo) * i as f64 / 10_000.0)
            .map(|v| (120.0 - sp.ideal(v, 5)).abs())
            .fold(0.0, f64::max);
        assert!(w.cert.err_lsb >= dense - 1e-12);
        assert!(w.cert.err_lsb <= dense + 1e-3);
    }
}
