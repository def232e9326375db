//! The front end's part of the certificate: how far the rounding of the input vectors and
//! the dot-product / reflect arithmetic can move the dot-product code's value from the exact
//! cosine of the exact unit vectors. A proven worst case over every unit vector, written
//! out below (and in docs/design.md section 8c).
//!
//! ```text
//!   exact unit N, H (L, V) --[source: round to nearest, |delta_i| <= h = 2^-f_in / 2]--> codes
//!        --[dot: exact sum F, then `dot`]--> k        F = k lsb_d + off, off in [f_lo, f_hi]
//!   so   c  in  [k lsb_d + f_lo - e_in,  k lsb_d + f_hi + e_in]     with |F - c| <= e_in
//! ```
//!
//! **Blinn.** `F - c = N.dH + dN.H + dN.dH`. With `|x . d| <= h |x|_1 <= h sqrt3 |x|_2`:
//! `e_in = 2 sqrt3 h + 3 h^2`.
//!
//! **Phong.** `a = V.N`, `b = L.N`, `R = 2 b N - L` (unit). The device forms
//! `ln = L~.N~ + e1` (`|e1| <= r_d`, the `dot` rounding), `R~ = 2 ln N~ - L~ + rho`
//! (`|rho_i| <= r_in`, the `reflect` rounding) and `F = V~.R~`. With
//! `D = ln - b = L.dN + dL.N + dL.dN + e1`, `|D| <= 2 sqrt3 h + 3 h^2 + r_d`, and
//! `dR = R~ - R = 2 D N~ + 2 b dN - dL + rho`:
//!
//! ```text
//!   F - c =  dN.(2 a L + 2 b V)      |2aL + 2bV|_2 <= 2(|a| + |b|) <= 4   -> 4 sqrt3 h
//!          + dL.(2 a N - V)          |2aN - V|_2 = 1 exactly               ->   sqrt3 h
//!          + dV.R                    |R|_2 = 1                             ->   sqrt3 h
//!          + 2 a (dL.dN) + 2 a e1                                          -> 6 h^2 + 2 r_d
//!          + 2 D (V.dN) + V.rho + dV.dR        -> 2 sqrt3 h |D| + sqrt3 r_in + h |dR|_1
//!   |dR|_1 <= 2 |D| (sqrt3 + 3 h) + 9 h + 3 r_in
//! ```
//!
//! The first three terms are reached together at normal incidence (`N = L = V`, each near
//! `(1, 1, 1)/sqrt3` with its rounding errors all `+h`), so the bound is tight to first order.
//! No point overflows for unit inputs: `|F| <= (1 + sqrt3 h)^2 < 2`, `|R~_i| <= 1 + |dR_i| < 2`.
//!
//! **Blinn, distance form** (`dot_form = distance`: `F = 1 - |N~ - H~|^2 / 2`). With
//! `t = N - H`, `c = N.H = 1 - |t|^2 / 2` (unit vectors) and `e = dN - dH` (`|e_i| <= 2h`):
//! `|N~ - H~|^2 = |t|^2 + 2 t.e + |e|^2`, so
//!
//! ```text
//!   F - c = -t.e - |e|^2 / 2       |t.e| <= 2h |t|_1 <= 2 sqrt3 h |t|,  |t| = sqrt(2 (1 - c))
//!                                  0 <= |e|^2 / 2 <= 6 h^2
//! ```
//!
//! so `|F - c| <= e_in + e_slope sqrt(2 (1 - c))` with `e_slope = 2 sqrt3 h` and `e_in = 6 h^2`
//! (plus `e_slope^2 / 2`, which covers the largest `F`, `1 + e_slope^2 / 2`, at the top
//! code): at the highlight's peak the inputs' rounding no longer moves `d` by `2 sqrt3 h`.

use crate::device::config::{DotForm, FrontEnd};
use crate::device::design::Design;
use crate::hw::fixed_point::Rounding;

/// Where the exact value lies around a rounded code: `exact = code lsb + off`,
/// `off in [lo, hi]`, for a point rounding by `shift` bits (`shift <= 0`: exact).
pub fn offsets(r: Rounding, shift: i32, lsb: f64) -> (f64, f64) {
    match (shift <= 0, r) {
        (true, _) => (0.0, 0.0),
        (false, Rounding::Trunc) => (0.0, lsb),
        (false, _) => (-0.5 * lsb, 0.5 * lsb),
    }
}

/// The largest `|exact - rounded|` of a point.
fn radius(o: (f64, f64)) -> f64 {
    o.0.abs().max(o.1.abs())
}

/// The front end's bound: the code `k`'s reachable exact values are
/// `[k lsb + lo - e_in, k lsb + hi + e_in]`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FrontBound {
    /// Proven bound on `|F - c|` (F the dot product's full-precision sum, c the exact
    /// cosine; in core mode the source's rounding of the angle), with `e_slope`:
    /// `|F - c| <= e_in + e_slope sqrt(2 (1 - c))`.
    pub e_in: f64,
    /// The part of the bound that grows with the distance `|N - H| = sqrt(2 (1 - c))` (the
    /// distance form's; 0 for the others).
    pub e_slope: f64,
    /// The last rounding point's offsets (`dot`; 0 in core mode).
    pub lo: f64,
    pub hi: f64,
    /// Phong: the bound on `|ln - L.N|` (the light's side is decided on `ln`, so exact
    /// `|L.N|` below this is the terminator band where the device may decide either way).
    pub e_ln: Option<f64>,
}

/// A sound upward margin for the f64 evaluation of the bound's few terms.
const SLACK: f64 = 1.0 + 1e-9;

/// The bound for `design`'s front end (inputs rounded to nearest by the source, as
/// `Design::quantize_input` does).
pub fn bound(design: &Design) -> FrontBound {
    let s3 = 3f64.sqrt();
    if let Some(x) = design.x_port() {
        return FrontBound {
            e_in: 0.5 * x.lsb() * SLACK,
            e_slope: 0.0,
            lo: 0.0,
            hi: 0.0,
            e_ln: None,
        };
    }
    let vin = design.fmt.vin;
    let dfmt = design.fmt.d;
    let h = 0.5 * vin.lsb();
    let distance = design.cfg.dot_form == DotForm::Distance;
    let dot_shift = (2 * vin.frac_bits + u32::from(distance)) as i32 - dfmt.frac_bits as i32;
    let (lo, hi) = offsets(design.cfg.rounding.dot, dot_shift, dfmt.lsb());
    let r_d = radius((lo, hi));
    let mut e_slope = 0.0;
    let (e_in, e_ln) = match design.cfg.model {
        FrontEnd::Blinn if distance => {
            e_slope = 2.0 * s3 * h;
            (6.0 * h * h + 0.5 * e_slope * e_slope, None)
        }
        FrontEnd::Blinn => (2.0 * s3 * h + 3.0 * h * h, None),
        FrontEnd::Phong => {
            let r_in = radius(offsets(
                design.cfg.rounding.reflect,
                dfmt.frac_bits as i32,
                vin.lsb(),
            ));
            let dd = 2.0 * s3 * h + 3.0 * h * h + r_d;
            let dr1 = 2.0 * dd * (s3 + 3.0 * h) + 9.0 * h + 3.0 * r_in;
            let e =
                6.0 * s3 * h + 6.0 * h * h + 2.0 * r_d + 2.0 * s3 * h * dd + s3 * r_in + h * dr1;
            (e, Some(dd * SLACK))
        }
    };
    FrontBound {
        e_in: e_in * SLACK,
        e_slope: e_slope * SLACK,
        lo,
        hi,
        e_ln,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::config::{Config, DotForm, Unit};
    use crate::inputs::workload::Sample;
    use rand::{Rng, SeedableRng};

    /// Uniform in `[-1, 1)`.
    fn uni(rng: &mut impl Rng) -> f64 {
        (rng.next_u64() >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }

    fn unit_vec(rng: &mut impl Rng) -> [f64; 3] {
        loop {
            let v: [f64; 3] = std::array::from_fn(|_| uni(rng));
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.1 && l <= 1.0 {
                return v.map(|c| c / l);
            }
        }
    }

    /// Near (1, 1, 1)/sqrt3, where the L1 norms (and so the bound's terms) are largest.
    fn diag_vec(rng: &mut impl Rng, spread: f64) -> [f64; 3] {
        let v: [f64; 3] = std::array::from_fn(|_| 1.0 + spread * uni(rng));
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / l)
    }

    /// The device's own dot product (its full-precision sum, before `dot`) against the exact
    /// cosine, on random and near-worst-case unit vectors: never past `e_in` (the proof's
    /// check), and within a few times of it somewhere (the bound is not slack).
    fn check(model: FrontEnd, w_in: u32) {
        let cfg = Config {
            unit: Unit::Explog,
            model,
            w_in: Some(w_in),
            w_d: Some(w_in + 1),
            ..Config::default()
        };
        let d = Design::new(&cfg).unwrap();
        let b = bound(&d);
        let dl = d.fmt.d.lsb();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let mut worst = 0f64;
        for i in 0..200_000 {
            let s = match (model, i % 2) {
                (FrontEnd::Blinn, 0) => Sample::Blinn {
                    n: unit_vec(&mut rng),
                    h: unit_vec(&mut rng),
                    exp: 1,
                },
                (FrontEnd::Blinn, _) => Sample::Blinn {
                    n: diag_vec(&mut rng, 1e-3),
                    h: diag_vec(&mut rng, 1e-3),
                    exp: 1,
                },
                (FrontEnd::Phong, 0) => Sample::Phong {
                    n: unit_vec(&mut rng),
                    l: unit_vec(&mut rng),
                    v: unit_vec(&mut rng),
                    exp: 1,
                },
                (FrontEnd::Phong, _) => Sample::Phong {
                    n: diag_vec(&mut rng, 1e-3),
                    l: diag_vec(&mut rng, 1e-3),
                    v: diag_vec(&mut rng, 1e-3),
                    exp: 1,
                },
            };
            let c = crate::models::ideal::geometric_cos_gamma(&s).unwrap();
            let tok = d.eval(&d.quantize_input(&s));
            if let Sample::Phong { n, l, .. } = &s {
                // ln against the exact L.N: within e_ln (the terminator band's width); a
                // light behind the surface gives d = 0, no dot product to compare.
                let e_ln = b.e_ln.unwrap();
                let off_ln = crate::models::ideal::light_cos(n, l).unwrap() - tok.ln as f64 * dl;
                assert!(off_ln.abs() <= e_ln, "ln off by {off_ln}, e_ln {e_ln}");
                if tok.flags & crate::device::datapath::flag::LIGHT_BEHIND != 0 {
                    assert_eq!(tok.d, 0);
                    continue;
                }
            }
            // The code's value against c: within [lo - e_in, hi + e_in] of it.
            let off = c - tok.d as f64 * dl;
            assert!(
                off >= b.lo - b.e_in && off <= b.hi + b.e_in,
                "{model} w_in {w_in}: c {c} code {} off {off} bound {b:?}",
                tok.d
            );
            worst = worst.max(off.abs() - b.hi.abs());
        }
        assert!(
            worst > 0.25 * b.e_in,
            "{model}: the bound {} is far from any sample ({worst})",
            b.e_in
        );
    }

    /// The distance form: the code's value against the exact cosine `c` within
    /// `[lo, hi]` widened by `e_in + e_slope sqrt(2 (1 - c))`, on pairs at small angles
    /// (the highlight, where the slope term is smallest) and random ones; and the slope term
    /// is reached within a few times somewhere (not slack).
    fn check_distance(w_in: u32) {
        let cfg = Config {
            unit: Unit::Explog,
            w_in: Some(w_in),
            w_d: Some(w_in + 6),
            dot_form: DotForm::Distance,
            ..Config::default()
        };
        let d = Design::new(&cfg).unwrap();
        let b = bound(&d);
        assert!(b.e_slope > 0.0);
        let dl = d.fmt.d.lsb();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
        let mut worst = 0f64;
        for i in 0..200_000 {
            let n = if i % 2 == 0 {
                diag_vec(&mut rng, 1e-2)
            } else {
                unit_vec(&mut rng)
            };
            // H at an angle up to 0.3 rad from N (or anywhere, one in four).
            let h = if i % 4 == 3 {
                unit_vec(&mut rng)
            } else {
                let t = unit_vec(&mut rng);
                let g = 0.3 * uni(&mut rng).abs();
                let v: [f64; 3] = std::array::from_fn(|k| n[k] + g * t[k]);
                let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                v.map(|x| x / l)
            };
            let s = Sample::Blinn { n, h, exp: 1 };
            let c = crate::models::ideal::geometric_cos_gamma(&s).unwrap();
            let tok = d.eval(&d.quantize_input(&s));
            let reach = b.e_in + b.e_slope * (2.0 * (1.0 - c)).max(0.0).sqrt();
            let off = c - tok.d as f64 * dl;
            assert!(
                off >= b.lo - reach && off <= b.hi + reach,
                "w_in {w_in}: c {c} code {} off {off} reach {reach} bound {b:?}",
                tok.d
            );
            if c < 0.999 {
                let slope = b.e_slope * (2.0 * (1.0 - c)).sqrt();
                worst = worst.max((off.abs() - b.hi.abs().max(b.lo.abs())) / slope);
            }
        }
        assert!(
            worst > 0.25,
            "w_in {w_in}: the slope term is far from any sample ({worst})"
        );
    }

    #[test]
    fn distance_form_within_its_bound() {
        check_distance(10);
        check_distance(16);
    }

    #[test]
    fn blinn_front_end_within_its_bound() {
        check(FrontEnd::Blinn, 12);
        check(FrontEnd::Blinn, 22);
    }

    #[test]
    fn phong_front_end_within_its_bound() {
        check(FrontEnd::Phong, 12);
        check(FrontEnd::Phong, 22);
    }

    #[test]
    fn offsets_of_each_rounding() {
        assert_eq!(offsets(Rounding::Trunc, 3, 1.0), (0.0, 1.0));
        assert_eq!(offsets(Rounding::HalfEven, 3, 1.0), (-0.5, 0.5));
        assert_eq!(offsets(Rounding::HalfUp, 0, 1.0), (0.0, 0.0));
    }
}
