//! SPEC section 7's hard cases, one pass of the list the `hard` workload cycles: for each
//! front end and argument mode, the exact edges (gamma = 0, axis-aligned, longer and shorter
//! than unit, back-facing, zero vectors, rounding ties) and the multiples of `1 / sqrt(n)`.

use super::{BELOW_2, CORE_X_MAX, Sample, Shape, reflect};
use crate::device::config::{ArgMode, FrontEnd};
use crate::inputs::vec3::{add, cross, normalize, scale};
use std::f64::consts::{FRAC_PI_2, PI};

/// SPEC section 7's hard cases for the mode, in the order the `hard` workload cycles them
/// (one pass of the list). Every exponent is in `1..=n_max`, but for two samples at the
/// peak with `n = 0` and `n = n_max + 1` (where the `in_exp` port holds that code), whose
/// defined output is 0.
///
/// Vectors (blinn `N, H`; phong `N, L, V` with the same ideas through `R = 2 (L . N) N - L`):
/// gamma = 0 exactly on the z axis for n = 1 and n_max; axis-aligned vectors (components
/// +-1); vectors 1e-6 to 16e-6 longer than unit (d a few LSB above 1 after quantising) and
/// shorter; back-facing (d = -1, d = 0 exactly, d just below and just above 0); the zero vector
/// in each position; gamma at multiples of 1/8 of `1 / sqrt(n)` up to `6 / sqrt(n)` for n in
/// {1, 2, 10, 100, 999, n_max} (across b(n) and the parabola's zero crossing); components of
/// exactly +-0.5 and 0.25, and components on rounding ties `0.5 + 2^-(f+1)`, `0.5 +
/// 3 * 2^-(f+1)` (both signs) of the input formats with f = 2, 6, 10, 14, 18 (the default
/// w_in = 20), 22 and 24 fraction bits.
///
/// Core: x = 0, 65 points evenly over [0, 1.99], the same multiples of `1 / sqrt(n)`, the ties
/// `(k + 0.5) * 2^-15` of the default w_x = 16 (k = 65535 is `2 - 2^-16`, whose round-up
/// overflows the format) and ties `1 + 2^-(f+1)`, `1 + 3 * 2^-(f+1)` for other widths, and
/// the largest value below 2.
///
/// # Panics
/// If `n_max` is 0.
pub fn hard_cases(front: FrontEnd, arg: ArgMode, n_max: u32) -> Vec<Sample> {
    assert!(n_max >= 1, "n_max must be at least 1");
    let mut ns: Vec<u32> = [1, 2, 10, 100, 999, n_max]
        .into_iter()
        .filter(|&n| n <= n_max)
        .collect();
    ns.sort_unstable();
    ns.dedup();
    let ends = if n_max == 1 { vec![1] } else { vec![1, n_max] };
    let mid = 10.min(n_max);
    // The multiples m / sqrt(n) of the grid: fine up to 4 (the highlight, b(n) and the zero
    // crossing near 1.9 / sqrt(n) for large n), coarser beyond.
    let multiples: Vec<f64> = (0..=32)
        .map(|k| k as f64 / 8.0)
        .chain([4.5, 5.0, 5.5, 6.0])
        .collect();
    let mut v = match Shape::of(front, arg) {
        Shape::Core => hard_core(&ns, &ends, &multiples),
        Shape::Blinn => hard_blinn(&ns, &ends, mid, &multiples),
        Shape::Phong => hard_phong(&ns, &ends, mid, &multiples),
    };
    // Exponents the table does not hold, at the peak: n = 0 and n_max + 1 (where the port
    // has that code), whose defined output is 0, so that an exported hard set carries them.
    let port = super::field::port_max(n_max);
    let peak = v[0];
    for n in [0, n_max + 1].into_iter().filter(|&n| n <= port) {
        v.push(peak.with_exp(n));
    }
    v
}

/// Components on rounding ties of formats with `f` fraction bits, both signs: the two
/// offsets put the lower neighbour on an even and an odd code, so half-up and half-even
/// disagree on one of them, and truncation on both.
fn tie_components() -> Vec<f64> {
    let mut out = Vec::new();
    for f in [2, 6, 10, 14, 18, 22, 24] {
        let half = (-(f as f64 + 1.0)).exp2();
        for t in [0.5 + half, 0.5 + 3.0 * half] {
            out.extend([t, -t]);
        }
    }
    out
}

/// A generic direction (no component small or on a tie) and a unit vector perpendicular to it,
/// from which the gamma grids are built.
fn generic_frame() -> ([f64; 3], [f64; 3]) {
    let n0 = normalize([0.3, -0.4, 0.85]);
    let w0 = normalize(cross(n0, [1.0, 0.0, 0.0]));
    (n0, w0)
}

fn turn(u: [f64; 3], w: [f64; 3], gamma: f64) -> [f64; 3] {
    add(scale(u, gamma.cos()), scale(w, gamma.sin()))
}

const Z: [f64; 3] = [0.0, 0.0, 1.0];
const ZERO: [f64; 3] = [0.0; 3];
const AXES: [[f64; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];
const LONGER: [f64; 5] = [1e-6, 2e-6, 4e-6, 8e-6, 16e-6];

fn hard_blinn(ns: &[u32], ends: &[u32], mid: u32, multiples: &[f64]) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut push = |n: [f64; 3], h: [f64; 3], exp: u32| out.push(Sample::Blinn { n, h, exp });
    let (n0, w0) = generic_frame();
    let diag = normalize([1.0, 1.0, 1.0]);
    for &e in ends {
        // gamma = 0 exactly: d = 1, x = 0, the peak.
        push(Z, Z, e);
        // Axis-aligned: +-1 components, gamma 0, d = 0 exactly and d = -1.
        for a in AXES {
            push(a, a, e);
            push(a, scale(a, -1.0), e);
        }
        push([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], e);
        push([0.0, -1.0, 0.0], [0.0, 0.0, 1.0], e);
        // Longer than unit: d above 1 after quantising (the arccos domain).
        for k in LONGER {
            push(scale(Z, 1.0 + k), scale(Z, 1.0 + k), e);
            push(scale(diag, 1.0 + k), scale(diag, 1.0 + k), e);
            push(scale(n0, 1.0 + k), scale(n0, 1.0 + k), e);
        }
        // Off unit length both ways at gamma 0 and near it.
        for k in LONGER {
            push(scale(Z, 1.0 - k), scale(Z, 1.0 + k), e);
            push(scale(n0, 1.0 - k), scale(n0, 1.0 - k), e);
            push(scale(n0, 1.0 + k), scale(turn(n0, w0, 0.01), 1.0 - k), e);
        }
        // Back-facing and the terminator: H = -N, H perpendicular to N, d just below and just
        // above 0.
        push(n0, scale(n0, -1.0), e);
        push(n0, w0, e);
        push(n0, turn(n0, w0, FRAC_PI_2 + 1e-4), e);
        push(n0, turn(n0, w0, FRAC_PI_2 - 1e-4), e);
        push(n0, turn(n0, w0, FRAC_PI_2 - 1e-6), e);
        // The zero vector in each position.
        push(ZERO, Z, e);
        push(Z, ZERO, e);
        push(ZERO, ZERO, e);
        push(ZERO, n0, e);
    }
    // The gamma grid across b(n) and the zero crossing.
    for &e in ns {
        let step = 1.0 / (e as f64).sqrt();
        for &m in multiples {
            if m * step <= PI {
                push(n0, turn(n0, w0, m * step), e);
            }
        }
    }
    // Components of exactly +-0.5 and 0.25 (codes in every format), then rounding ties.
    let r2 = 0.5f64.sqrt();
    for e in [mid, *ends.last().unwrap()] {
        push([0.5, -0.5, r2], [0.5, -0.5, r2], e);
        push([0.5, -0.5, r2], [-0.5, 0.5, r2], e);
        push(
            [0.25, 0.5, (0.6875f64).sqrt()],
            [0.5, 0.25, (0.6875f64).sqrt()],
            e,
        );
        // Unit, with two exact quarter components.
        let q = [-0.25, -0.25, 0.875f64.sqrt()];
        push(q, q, e);
        for t in tie_components() {
            let z = (1.0 - t * t).sqrt();
            push([t, 0.0, z], [t, 0.0, z], e);
            push([t, 0.0, z], [0.0, -t, z], e);
            push([0.0, 0.0, 1.0], [t, t, 0.0], e);
        }
    }
    out
}

fn hard_phong(ns: &[u32], ends: &[u32], mid: u32, multiples: &[f64]) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut push =
        |n: [f64; 3], l: [f64; 3], v: [f64; 3], exp: u32| out.push(Sample::Phong { n, l, v, exp });
    let (n0, w0) = generic_frame();
    // A light 0.5 rad off the normal, its mirror vector, and a unit vector perpendicular to
    // both from which the viewer is turned away from R.
    let l0 = turn(n0, w0, 0.5);
    let r0 = reflect(n0, l0);
    let u0 = normalize(cross(r0, n0));
    let diag = normalize([1.0, 1.0, 1.0]);
    for &e in ends {
        // gamma = 0 exactly: L = V = N, R = N, d = 1.
        push(Z, Z, Z, e);
        // Axis-aligned.
        for a in AXES {
            push(a, a, a, e);
        }
        // L . N = 0: R = -L, so V = -L gives V . R = 1 and V = L gives -1; the light grazes
        // the surface, which counts as behind it: output 0 either way.
        push(Z, [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], e);
        push(Z, [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], e);
        push([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], e);
        // L = -N: R = -N; V = N is back-facing (V . R = -1), V = -N has V . R = 1 but the
        // light is behind the surface: output 0.
        push(Z, scale(Z, -1.0), Z, e);
        push(Z, scale(Z, -1.0), scale(Z, -1.0), e);
        push(n0, scale(n0, -1.0), n0, e);
        // Longer than unit: L . N above 1, R longer still, d a few LSB above 1.
        for k in LONGER {
            push(scale(Z, 1.0 + k), scale(Z, 1.0 + k), scale(Z, 1.0 + k), e);
            push(
                scale(diag, 1.0 + k),
                scale(diag, 1.0 + k),
                scale(diag, 1.0 + k),
                e,
            );
            push(scale(n0, 1.0 + k), l0, scale(r0, 1.0 + k), e);
        }
        // Off unit length both ways.
        for k in LONGER {
            push(Z, scale(Z, 1.0 - k), scale(Z, 1.0 + k), e);
            push(
                scale(n0, 1.0 - k),
                scale(l0, 1.0 + k),
                scale(r0, 1.0 - k),
                e,
            );
            push(scale(n0, 1.0 + k), scale(l0, 1.0 - k), r0, e);
        }
        // The light just below and just above the horizon, the viewer on its mirror vector
        // (V . R = 1): 0 below, full scale above; 1e-6 lies within the input rounding of
        // the horizon at the default widths (the terminator band, docs/design.md 8c).
        for t in [-1e-3, -1e-6, 1e-6, 1e-3] {
            let l = turn(n0, w0, FRAC_PI_2 - t);
            push(n0, l, reflect(n0, l), e);
        }
        // Back-facing and the terminator around V . R = 0.
        push(n0, l0, scale(r0, -1.0), e);
        push(n0, l0, u0, e);
        push(n0, l0, turn(r0, u0, FRAC_PI_2 + 1e-4), e);
        push(n0, l0, turn(r0, u0, FRAC_PI_2 - 1e-4), e);
        push(n0, l0, turn(r0, u0, FRAC_PI_2 - 1e-6), e);
        // The zero vector in each position.
        push(ZERO, Z, Z, e);
        push(Z, ZERO, Z, e);
        push(Z, Z, ZERO, e);
        push(ZERO, ZERO, ZERO, e);
        push(n0, ZERO, r0, e);
    }
    for &e in ns {
        let step = 1.0 / (e as f64).sqrt();
        for &m in multiples {
            if m * step <= PI {
                push(n0, l0, turn(r0, u0, m * step), e);
            }
        }
    }
    let r2 = 0.5f64.sqrt();
    for e in [mid, *ends.last().unwrap()] {
        let a = [0.5, -0.5, r2];
        push(a, a, a, e);
        // L . N = r2, so R = 2 r2 N - L = (-0.5, 0.5, r2) = V: d = 1 through exact halves.
        push(Z, a, [-0.5, 0.5, r2], e);
        push(
            [0.25, 0.5, (0.6875f64).sqrt()],
            Z,
            [0.5, 0.25, (0.6875f64).sqrt()],
            e,
        );
        for t in tie_components() {
            let z = (1.0 - t * t).sqrt();
            let v = [t, 0.0, z];
            push(v, v, v, e);
            // R = 2 z N - L = (-t, 0, z) for N = z axis: the viewer on R, ties in L and V.
            push(Z, v, [-t, 0.0, z], e);
            push([0.0, t, z], [t, 0.0, z], Z, e);
        }
    }
    out
}

fn hard_core(ns: &[u32], ends: &[u32], multiples: &[f64]) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut push = |x: f64, exp: u32| out.push(Sample::Core { x, exp });
    for &e in ends {
        push(0.0, e);
        for k in 0..=64 {
            push(k as f64 * (CORE_X_MAX / 64.0), e);
        }
        // Ties of the default uQ1.15 argument, from the bottom to the top code.
        for k in [
            0u32, 1, 2, 3, 255, 256, 4095, 20000, 32767, 32768, 65534, 65535,
        ] {
            push((k as f64 + 0.5) * (-15f64).exp2(), e);
        }
        for f in [7, 11, 19, 21, 25] {
            let half = (-(f as f64 + 1.0)).exp2();
            push(1.0 + half, e);
            push(1.0 + 3.0 * half, e);
        }
        push(BELOW_2, e);
    }
    for &e in ns {
        let step = 1.0 / (e as f64).sqrt();
        for &m in multiples {
            if m * step < CORE_X_MAX {
                push(m * step, e);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::{cos_gamma, vectors};
    use super::*;
    #[test]
    fn hard_has_the_spec_cases() {
        for n_max in [1, 5, 1000] {
            let b = hard_cases(FrontEnd::Blinn, ArgMode::Angle, n_max);
            let z = [0.0, 0.0, 1.0];
            for e in [1, n_max] {
                assert!(b.contains(&Sample::Blinn { n: z, h: z, exp: e }));
            }
            assert!(b.iter().any(|s| vectors(s).contains(&ZERO)));
            assert!(b.iter().any(|s| cos_gamma(s) < -0.99));
            assert!(b.iter().any(|s| cos_gamma(s) == 0.0));
            assert!(b.iter().any(|s| cos_gamma(s) > 1.0 + 1e-5));

            let p = hard_cases(FrontEnd::Phong, ArgMode::Cosine, n_max);
            for e in [1, n_max] {
                assert!(p.contains(&Sample::Phong {
                    n: z,
                    l: z,
                    v: z,
                    exp: e
                }));
            }
            for k in 0..3 {
                assert!(
                    p.iter().any(|s| vectors(s)[k] == ZERO),
                    "zero vector in slot {k}"
                );
            }
            assert!(p.iter().any(|s| cos_gamma(s) < -0.99));

            let c = hard_cases(FrontEnd::Blinn, ArgMode::Core, n_max);
            for e in [1, n_max] {
                assert!(c.contains(&Sample::Core { x: 0.0, exp: e }));
                assert!(c.contains(&Sample::Core {
                    x: 2.0 - (-16f64).exp2(),
                    exp: e
                }));
            }
            // In the table's range, but for the last two (n = 0 and n_max + 1, at the peak,
            // where the port has the code).
            let port = super::super::field::port_max(n_max);
            for v in [&b, &p, &c] {
                let extra: Vec<u32> = [0, n_max + 1].into_iter().filter(|&n| n <= port).collect();
                let (body, tail) = v.split_at(v.len() - extra.len());
                assert!(body.iter().all(|s| (1..=n_max).contains(&s.exp())));
                assert_eq!(tail.iter().map(|s| s.exp()).collect::<Vec<_>>(), extra);
            }
        }
    }
}
