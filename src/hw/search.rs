//! Golden-section search for the extremum of a unimodal function on an interval: the one
//! copy that the coefficient fit (the cut point, `device::coeffs::cut`; the error's peaks,
//! `device::coeffs::chebyshev`) and the minimax study (`study::methods::minimax`) run.
//! Nothing here knows what the function is.
//!
//! ```text
//!   l ------- x1 ----- x2 ------- r      x1 = r - (r - l)/phi,  x2 = l + (r - l)/phi
//!   f(x1) below f(x2) (or tied, by `Ties`): keep [l, x2], old x1 is the new x2
//!   else:                                   keep [x1, r], old x2 is the new x1
//! ```
//!
//! One new evaluation per step; the bracket shrinks by `1/phi` each time.

/// `1 / phi = (sqrt 5 - 1) / 2`.
pub const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// Which side a tie `f(x1) == f(x2)` keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ties {
    /// `[l, x2]`.
    Left,
    /// `[x1, r]`.
    Right,
}

/// Where a search stopped: the bracket `[l, r]` and its two inner points with their values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket {
    pub l: f64,
    pub r: f64,
    pub x1: f64,
    pub f1: f64,
    pub x2: f64,
    pub f2: f64,
}

/// Golden-section steps towards a minimum of `f` on `[l, r]`: `iters` of them, or fewer
/// once the bracket is narrower than `tol` (0: never). `f` is called in order, `x1` before
/// `x2` at the start, then once per step.
pub fn minimise(
    l: f64,
    r: f64,
    iters: usize,
    tol: f64,
    ties: Ties,
    f: impl FnMut(f64) -> f64,
) -> Bracket {
    steps(l, r, iters, tol, ties, f, || false)
}

/// [`minimise`], also stopping before a step where `done()` holds.
fn steps(
    mut l: f64,
    mut r: f64,
    iters: usize,
    tol: f64,
    ties: Ties,
    mut f: impl FnMut(f64) -> f64,
    done: impl Fn() -> bool,
) -> Bracket {
    let mut x1 = r - INV_PHI * (r - l);
    let mut x2 = l + INV_PHI * (r - l);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    for _ in 0..iters {
        if done() {
            break;
        }
        let keep_left = match ties {
            Ties::Left => f1 <= f2,
            Ties::Right => f1 < f2,
        };
        if keep_left {
            r = x2;
            x2 = x1;
            f2 = f1;
            x1 = r - INV_PHI * (r - l);
            f1 = f(x1);
        } else {
            l = x1;
            x1 = x2;
            f1 = f2;
            x2 = l + INV_PHI * (r - l);
            f2 = f(x2);
        }
        if r - l < tol {
            break;
        }
    }
    Bracket {
        l,
        r,
        x1,
        f1,
        x2,
        f2,
    }
}

/// The largest value of `f` that [`minimise`] of `-f` (a tie keeps the left side) sees in
/// `iters` steps, or the first one above `stop` (checked before each step; `f64::INFINITY`:
/// never).
pub fn maximum_until(l: f64, r: f64, iters: usize, stop: f64, f: impl Fn(f64) -> f64) -> f64 {
    let best: std::cell::Cell<Option<f64>> = std::cell::Cell::new(None);
    let seen = |v: f64| best.set(Some(best.get().map_or(v, |b| b.max(v))));
    steps(
        l,
        r,
        iters,
        0.0,
        Ties::Left,
        |x| {
            let v = f(x);
            seen(v);
            -v
        },
        || best.get().is_some_and(|b| b > stop),
    );
    best.get().expect("a search evaluates f")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_parabolas_vertex_and_a_peak() {
        let b = minimise(-1.0, 3.0, 60, 0.0, Ties::Left, |x| (x - 0.7) * (x - 0.7));
        assert!((0.5 * (b.l + b.r) - 0.7).abs() < 1e-9, "{b:?}");
        assert!(b.l <= 0.7 && 0.7 <= b.r);
        let m = maximum_until(0.0, std::f64::consts::PI, 40, f64::INFINITY, f64::sin);
        assert!(maximum_until(0.0, std::f64::consts::PI, 40, 0.5, f64::sin) > 0.5);
        assert!((m - 1.0).abs() < 1e-12, "{m}");
    }

    #[test]
    fn stops_at_the_tolerance_and_counts_evaluations() {
        let mut calls = 0;
        let b = minimise(0.0, 1.0, 100, 1e-3, Ties::Right, |x| {
            calls += 1;
            x
        });
        assert!(b.r - b.l < 1e-3);
        // 1 / phi^k < 1e-3 first at k = 15: two starting evaluations and one per step.
        assert_eq!(calls, 2 + 15);
        assert!(INV_PHI == 0.5 * (5f64.sqrt() - 1.0));
    }
}
