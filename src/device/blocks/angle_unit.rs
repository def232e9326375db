//! The angle unit: `x = arccos(d)` in fixed point, without a transcendental function.
//!
//! ```text
//!   stage 1 (angle_root)                                    stage 2 (angle_x)
//!   d --clamp[0,1]--> u = 1 - d --+--> isqrt(2u) --[`sqrt`]--> s ----------------+
//!                      uQ0.fd     |                            uQ1.fs            |
//!                                 +--> p = k1 + k2 (2u) --[`poly`]--> p uQ0.fk    *--[`x`]--> x uQ1.fs
//!                                 +--> q = p (2u) --------[`poly`]--> q uQ0.fq --(1+q)
//! ```
//!
//! The chord of the angle, `s = |N - H| = sqrt(2 (1 - d)) = 2 sin(gamma / 2)`, is exact;
//! the unit then inverts it with `gamma = 2 asin(s / 2) ~= s (1 + k1 s^2 + k2 s^4)`. The
//! Taylor series of `2 asin(s/2)` (k1 = 1/24, k2 = 3/640) is off by 12 mrad at 90 degrees;
//! the constants below are a minimax fit of the same form over `s` in `[0, sqrt 2]`
//! (gamma up to 90 degrees), with a maximum error of 0.50 mrad, and, because the fit
//! keeps the form `s + O(s^3)`, an error that vanishes like `s^3` near the epicentre where
//! large exponents look. `s^2 = 2u` is known exactly, so the unit needs no squarer:
//! one square root (a digit recurrence, `fs + 1` iterations) and three multipliers.
//!
//! `d > 1` (a not-quite-unit vector) is clamped to 1 and flagged; `d <= 0` is flagged as
//! back-facing (the output will be 0).

use crate::cost;
use crate::device::config::RoundingPoints;
use crate::device::formats::PaperFormats;
use crate::hw::fixed_point::{Format, Overflow, Requant, Rounding, quantize_f64};
use crate::hw::lane::Lane;

/// Minimax coefficients of `2 asin(s/2) / s - 1 ~= k1 s^2 + k2 s^4` on `[0, sqrt 2]`
/// (absolute error of `x` at most 5.04e-4 rad).
pub const K1: f64 = 0.038_750_23;
pub const K2: f64 = 0.008_216_04;

/// The unit compiled for its formats (`d`; `PaperFormats`: `u`, `s`, `k`, `q`, `x`): its
/// quantised constants and its requantisation points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AngleUnit {
    /// `K1`, `K2` in format `k`.
    pub k1: i64,
    pub k2: i64,
    /// 1.0 in `d`'s format.
    one_d: i64,
    /// `s^2 = 2u` is the code of `u` read with `fd - 1` fraction bits: this shift brings it
    /// to the `2 fs` fraction bits of the radicand.
    rad_shift: u32,
    /// `k1` aligned to `k2 u` (`fk + fd - 1` fraction bits).
    k1_sh: i64,
    /// 1.0 in `q`'s format.
    one_q: i64,
    /// The square root rounds to nearest (else it truncates).
    sqrt_nearest: bool,
    /// The points `poly` (to `p`, to `q`) and `x`.
    p: Requant,
    q: Requant,
    x: Requant,
    /// What the unit was compiled for (its cost reads them).
    d_fmt: Format,
    fmt: PaperFormats,
    rounding: RoundingPoints,
    ovf: Overflow,
}

/// What stage 1 hands to stage 2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Root<L: Lane> {
    pub s: L,
    pub q: L,
    /// `d <= 0`.
    pub back: L::Mask,
    /// `d > 1` was clamped.
    pub clamped: L::Mask,
}

/// `K1`, `K2` quantised to format `k` (the codes params.vh and the manifest carry).
pub fn constants(k: Format) -> (i64, i64) {
    let k1 = quantize_f64(K1, k, Rounding::HalfEven).expect("k1 < 1");
    let k2 = quantize_f64(K2, k, Rounding::HalfEven).expect("k2 < 1");
    (k1, k2)
}

impl AngleUnit {
    /// The unit for `d` and the formats `f` (only the angle unit's are read) with the
    /// rounding modes of its points `sqrt`, `poly` and `x`. Built in angle mode only.
    pub fn new(d: Format, f: &PaperFormats, r: &RoundingPoints, ovf: Overflow) -> AngleUnit {
        let (fd, fs, fk, fq) = (d.frac_bits, f.s.frac_bits, f.k.frac_bits, f.q.frac_bits);
        let (k1, k2) = constants(f.k);
        let fd1 = fd.max(1) - 1;
        AngleUnit {
            k1,
            k2,
            one_d: 1i64 << fd,
            rad_shift: (2 * fs + 1).saturating_sub(fd),
            k1_sh: k1 << fd1,
            one_q: 1i64 << fq,
            sqrt_nearest: r.sqrt != Rounding::Trunc,
            p: Requant::new(fk + fd1, f.k, r.poly, ovf),
            q: Requant::new(fk + fd1, f.q, r.poly, ovf),
            x: Requant::new(fs + fq, Format::unsigned(1, fs), r.x, ovf),
            d_fmt: d,
            fmt: *f,
            rounding: *r,
            ovf,
        }
    }

    /// Stage 1: clamp, `u = 1 - d`, the square root and the correction polynomial.
    #[inline(always)]
    pub fn root<L: Lane>(&self, d: L, ev: &mut L) -> Root<L> {
        let one = L::splat(self.one_d);
        let back = d.le(L::splat(0));
        let clamped = d.gt(one);
        let u = one - d.vmax(L::splat(0)).vmin(one); // uQ1.fd (1.0 only when back-facing)
        // s^2 = 2u, with 2 fs fraction bits: below 2^(2 fs + 2) <= 2^52.
        let rad = u << self.rad_shift;
        let r = rad.isqrt();
        // Rounded to nearest: sqrt(v) >= r + 1/2 <=> v >= r^2 + r + 1/4 <=> v > r^2 + r
        // (a square root of an integer never ties, so half-up and half-even agree).
        let s = if self.sqrt_nearest {
            r + L::ones((rad - r * r).gt(r))
        } else {
            r
        };
        // p = k1 + k2 s^2, then q = p s^2: frac fk + fd - 1
        let p = self
            .p
            .apply(L::splat(self.k1_sh) + L::splat(self.k2) * u, ev);
        let q = self.q.apply(p * u, ev);
        Root {
            s,
            q,
            back,
            clamped,
        }
    }

    /// Stage 2: `x = s (1 + q)`.
    #[inline(always)]
    pub fn angle<L: Lane>(&self, s: L, q: L, ev: &mut L) -> L {
        self.x.apply(s * (L::splat(self.one_q) + q), ev) // uQ1.fq times uQ1.fs
    }

    /// The whole unit on one `d` code (tests, the exhaustive sweep over `d` codes).
    pub fn eval(&self, d: i64) -> i64 {
        let mut ev = 0;
        let r = self.root(d, &mut ev);
        self.angle(r.s, r.q, &mut ev)
    }
}

impl AngleUnit {
    /// The unit's area and delay per stage, `(angle_root, angle_x)`, as
    /// `rtl_model/brdf_angle_root.v` and `brdf_angle_x.v` build it.
    ///
    /// Stage 1: the clamp of `d` (two tests and the `1 - d` subtractor with its mux), then
    /// in parallel the square root of the `2 fs + 2`-bit radicand (`fs + 1` iterations) and
    /// the polynomial: `k2 u` (a constant multiplier) plus `k1`, `poly`, `p u` (a variable
    /// multiplier), `poly`. Stage 2: `s (1 + q)` and `x`.
    pub fn cost(&self) -> (cost::StageLogic, cost::StageLogic) {
        use cost::Seg;
        let (d, f, r, ovf) = (self.d_fmt, &self.fmt, &self.rounding, self.ovf);
        let sat = ovf == Overflow::Saturate;
        let (fd, fs, fk, fq) = (d.frac_bits, f.s.frac_bits, f.k.frac_bits, f.q.frac_bits);
        let x = Format::unsigned(1, fs);
        let uw = fd + 1;
        let pw = fk + fd + 2;
        let tests =
            cost::cmp_const(d.width()).beside(cost::logic((d.width() as f64 / 3.0).ceil(), 1.0));
        let u = cost::sub(uw).beside(tests).then(cost::mux(uw, 2));
        // Stage 1's two paths from u (`CUT_SQRT`, `CUT_POLY`): the square root's
        // iterations, and the polynomial's product, p, product, q.
        let rw = 2 * fs + 2;
        let (step, h, rounding) = cost::isqrt_steps(rw, r.sqrt != Rounding::Trunc);
        let mut sqrt = vec![Seg::new(u, rw)];
        for j in 1..=h {
            // After the first, each iteration's boundary with the one before merges no
            // LUT level (their sum is the unrolled recurrence's measured delay).
            let mut it = step;
            if j > 1 {
                it.delay_ns += cost::T_MERGE_NS;
            }
            // The remainder, the root's j bits and the radicand's unread bit pairs.
            sqrt.push(Seg::new(it, h + 2 + j + 2 * (h - j)));
        }
        // The rounding correction (empty when the root truncates); nothing follows it.
        sqrt.push(Seg::new(rounding, f.s.width()));
        let p_full = cost::mul_const(uw, self.k2 as u64).then(cost::add(pw));
        // The polynomial path starts from u too; its area is booked on the root's path.
        let p_first = cost::Block {
            cost: p_full.cost,
            delay_ns: u.then(p_full).delay_ns,
        };
        let poly = vec![
            Seg::new(p_first, pw + uw),
            Seg::new(
                cost::requantize(pw, fd as i32 - 1, f.k, r.poly, sat),
                f.k.width() + uw,
            ),
            Seg::new(cost::mul(f.k.into(), cost::Operand::unsigned(uw)), pw),
            Seg::new(
                cost::requantize(pw, (fk + fd - 1 - fq) as i32, f.q, r.poly, sat),
                f.q.width(),
            ),
        ];
        let stage1 = cost::StageLogic {
            paths: vec![sqrt, poly],
            ..Default::default()
        };
        let fw = f.s.width() + f.q.width() + 2;
        let stage2 = cost::StageLogic::path(vec![
            Seg::new(
                cost::mul(f.s.into(), cost::Operand::unsigned(f.q.width() + 1)),
                fw,
            ),
            Seg::new(
                cost::requantize(fw, (fs + fq - x.frac_bits) as i32, x, r.x, sat),
                x.width(),
            ),
        ]);
        (stage1, stage2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::config::{ArgMode, Widths};

    fn unit_r(w_d: u32, w_x: u32, r: Rounding) -> (AngleUnit, Fmts) {
        let w = Widths {
            w_in: 20,
            w_d,
            w_x,
            w_coef: 16,
            w_out: 8,
            w_n: 10,
        };
        let p = PaperFormats::argument(ArgMode::Angle, &w);
        let d = Format::signed(1, w_d - 2);
        let f = Fmts { d, s: p.s, x: p.x };
        (
            AngleUnit::new(d, &p, &RoundingPoints::all(r), Overflow::Saturate),
            f,
        )
    }

    /// The formats the tests read.
    struct Fmts {
        d: Format,
        s: Format,
        x: Format,
    }

    fn unit(w_d: u32, w_x: u32) -> (AngleUnit, Fmts) {
        unit_r(w_d, w_x, Rounding::HalfEven)
    }

    #[test]
    fn square_root_rounds_as_asked() {
        // s = sqrt(2 (1 - d)) with 2 fs = fd - 1 + rad_shift fraction bits; against f64.
        for r in [Rounding::Trunc, Rounding::HalfUp] {
            let (a, f) = unit_r(18, 16, r);
            for d in (0..=(1i64 << 16)).step_by(7) {
                let u = (1i64 << 16) - d;
                let exact = (2.0 * f.d.to_f64(u)).sqrt() * (f.s.frac_bits as f64).exp2();
                let want = if r == Rounding::Trunc {
                    exact.floor()
                } else {
                    exact.round()
                };
                assert_eq!(a.root(d, &mut 0).s, want as i64, "d {d} {r}");
            }
        }
    }

    #[test]
    fn angle_error_over_every_d_code_is_within_the_fit_bound() {
        // Independent reference: f64 acos. Bound = fit error 5.04e-4 rad + a few LSB of x.
        let (a, f) = unit(18, 16);
        let lsb = f.x.lsb();
        let mut worst: f64 = 0.0;
        for d in 1..=(1i64 << 16) {
            let x = f.x.to_f64(a.eval(d));
            worst = worst.max((x - f.d.to_f64(d).acos()).abs());
        }
        assert!(worst <= 5.04e-4 + 3.0 * lsb, "worst {worst}");
        // and the minimax fit really beats the Taylor series' 12 mrad
        assert!(worst < 1e-3);
    }

    #[test]
    fn angle_is_exact_near_the_epicentre() {
        // Small angles: the s^3 term vanishes, only rounding remains (a few LSB of x).
        let (a, f) = unit(26, 16);
        for g in [0.0f64, 1e-3, 1e-2, 0.05] {
            let d = (g.cos() * (1u64 << 24) as f64).round() as i64;
            let x = f.x.to_f64(a.eval(d));
            assert!(
                (x - f.d.to_f64(d).acos()).abs() < 3.0 * f.x.lsb(),
                "gamma {g}: {x}"
            );
        }
    }

    #[test]
    fn angle_is_monotone_in_d_and_clamps_above_one() {
        let (a, _) = unit_r(14, 12, Rounding::HalfUp);
        let one = 1i64 << 12;
        let mut prev = i64::MAX;
        for d in 1..=one {
            let x = a.eval(d);
            assert!(x <= prev, "x rose at d = {d}");
            prev = x;
        }
        assert_eq!(a.eval(one), 0);
        let r = a.root(one + 3, &mut 0);
        assert!(r.clamped && !r.back && r.s == 0);
        assert!(a.root(0, &mut 0).back);
    }
}
