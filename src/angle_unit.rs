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
use crate::fixed_point::{Events, Format, Overflow, Rounding, quantize_f64, requantize};

/// Minimax coefficients of `2 asin(s/2) / s - 1 ~= k1 s^2 + k2 s^4` on `[0, sqrt 2]`
/// (absolute error of `x` at most 5.04e-4 rad).
pub const K1: f64 = 0.038_750_23;
pub const K2: f64 = 0.008_216_04;

/// The formats of the angle unit's signals and its quantised constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AngleUnit {
    pub d: Format,
    pub u: Format,
    pub s: Format,
    pub k: Format,
    pub q: Format,
    pub x: Format,
    /// `K1`, `K2` in format `k`.
    pub k1: i64,
    pub k2: i64,
}

/// What stage 1 hands to stage 2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Root {
    pub s: i64,
    pub q: i64,
    /// `d <= 0`.
    pub back: bool,
    /// `d > 1` was clamped.
    pub clamped: bool,
}

/// Rounded integer square root of `v >= 0`. `floor` for `Trunc`; to nearest otherwise (a
/// square root of an integer is never exactly half-way, so the two nearest modes agree).
#[inline]
pub fn isqrt_round(v: u64, rounding: Rounding) -> u64 {
    let r = v.isqrt();
    match rounding {
        Rounding::Trunc => r,
        // sqrt(v) >= r + 1/2  <=>  v >= r^2 + r + 1/4  <=>  v > r^2 + r
        Rounding::HalfUp | Rounding::HalfEven => r + (v - r * r > r) as u64,
    }
}

impl AngleUnit {
    /// The unit for a dot product of format `d` and an angle of format `x` (uQ1.fs).
    /// `k` keeps three more fraction bits than `s` (the constants' error, times s^3 <= 2.8,
    /// stays below an LSB of x); `q` keeps one more (its rounding error, times s <= 1.42,
    /// stays below half an LSB of x).
    pub fn new(d: Format, x: Format) -> AngleUnit {
        let fs = x.frac_bits;
        let k = Format::unsigned(0, fs + 3);
        AngleUnit {
            d,
            // 1.0 when back-facing (d <= 0 clamps to 0), hence one integer bit.
            u: Format::unsigned(1, d.frac_bits),
            s: Format::unsigned(1, fs),
            k,
            q: Format::unsigned(0, fs + 1),
            x,
            k1: quantize_f64(K1, k, Rounding::HalfEven).expect("k1 < 1"),
            k2: quantize_f64(K2, k, Rounding::HalfEven).expect("k2 < 1"),
        }
    }

    /// Stage 1: clamp, `u = 1 - d`, the square root and the correction polynomial.
    #[inline]
    pub fn root(
        &self,
        d: i64,
        sqrt_r: Rounding,
        poly_r: Rounding,
        ovf: Overflow,
    ) -> (Root, Events) {
        let fd = self.d.frac_bits;
        let one = 1i64 << fd;
        let back = d <= 0;
        let clamped = d > one;
        let dc = d.clamp(0, one);
        let u = one - dc; // uQ0.fd (1.0 only when back-facing)
        // s^2 = 2u: the same raw code with fd - 1 fraction bits.
        let fs = self.s.frac_bits;
        let radicand = (u as u64) << (2 * fs + 1 - fd); // frac 2 fs
        let s = isqrt_round(radicand, sqrt_r) as i64;
        let fk = self.k.frac_bits;
        // p = k1 + k2 s^2: frac fk + fd - 1
        let (p, e1) = requantize(
            (self.k1 << (fd - 1)) + self.k2 * u,
            fk + fd - 1,
            self.k,
            poly_r,
            ovf,
        );
        // q = p s^2: frac fk + fd - 1
        let (q, e2) = requantize(p * u, fk + fd - 1, self.q, poly_r, ovf);
        let mut ev = e1;
        ev.add(e2);
        (
            Root {
                s,
                q,
                back,
                clamped,
            },
            ev,
        )
    }

    /// Stage 2: `x = s (1 + q)`.
    #[inline]
    pub fn angle(&self, r: &Root, x_r: Rounding, ovf: Overflow) -> (i64, Events) {
        let fq = self.q.frac_bits;
        let one_q = (1i64 << fq) + r.q; // uQ1.fq
        requantize(r.s * one_q, self.s.frac_bits + fq, self.x, x_r, ovf)
    }

    /// The whole unit, for tests and the exhaustive sweep over `d` codes.
    pub fn eval(&self, d: i64, r: Rounding) -> i64 {
        let (root, _) = self.root(d, r, r, Overflow::Saturate);
        self.angle(&root, r, Overflow::Saturate).0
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
    pub fn cost(
        &self,
        r: &crate::config::RoundingPoints,
        ovf: Overflow,
    ) -> (cost::Block, cost::Block) {
        let sat = ovf == Overflow::Saturate;
        let (fd, fs, fk, fq) = (
            self.d.frac_bits,
            self.s.frac_bits,
            self.k.frac_bits,
            self.q.frac_bits,
        );
        let uw = fd + 1;
        let pw = fk + fd + 2;
        let tests = cost::cmp_const(self.d.width())
            .beside(cost::logic((self.d.width() as f64 / 3.0).ceil(), 1.0));
        let u = cost::sub(uw).beside(tests).then(cost::mux(uw, 2));
        let root = cost::isqrt(2 * fs + 2, r.sqrt != Rounding::Trunc);
        let p = cost::mul_const(uw, self.k2 as u64)
            .then(cost::add(pw))
            .then(cost::requantize(pw, fd as i32 - 1, self.k, r.poly, sat));
        let q = cost::mul(self.k.into(), cost::Operand::unsigned(uw)).then(cost::requantize(
            pw,
            (fk + fd - 1 - fq) as i32,
            self.q,
            r.poly,
            sat,
        ));
        let stage1 = u.then(root.beside(p.then(q)));
        let fw = self.s.width() + self.q.width() + 2;
        let stage2 = cost::mul(self.s.into(), cost::Operand::unsigned(self.q.width() + 1)).then(
            cost::requantize(fw, (fs + fq - self.x.frac_bits) as i32, self.x, r.x, sat),
        );
        (stage1, stage2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(w_d: u32, w_x: u32) -> AngleUnit {
        AngleUnit::new(Format::signed(1, w_d - 2), Format::unsigned(1, w_x - 1))
    }

    #[test]
    fn isqrt_rounds_as_asked() {
        for v in 0u64..5000 {
            let exact = (v as f64).sqrt();
            assert_eq!(isqrt_round(v, Rounding::Trunc), exact.floor() as u64);
            assert_eq!(isqrt_round(v, Rounding::HalfUp), exact.round() as u64);
        }
    }

    #[test]
    fn angle_error_over_every_d_code_is_within_the_fit_bound() {
        // Independent reference: f64 acos. Bound = fit error 5.04e-4 rad + a few LSB of x.
        let a = unit(18, 16);
        let lsb = a.x.lsb();
        let mut worst: f64 = 0.0;
        for d in 1..=(1i64 << 16) {
            let x = a.x.to_f64(a.eval(d, Rounding::HalfEven));
            worst = worst.max((x - a.d.to_f64(d).acos()).abs());
        }
        assert!(worst <= 5.04e-4 + 3.0 * lsb, "worst {worst}");
        // and the minimax fit really beats the Taylor series' 12 mrad
        assert!(worst < 1e-3);
    }

    #[test]
    fn angle_is_exact_near_the_epicentre() {
        // Small angles: the s^3 term vanishes, only rounding remains (a few LSB of x).
        let a = unit(26, 16);
        for g in [0.0f64, 1e-3, 1e-2, 0.05] {
            let d = (g.cos() * (1u64 << 24) as f64).round() as i64;
            let x = a.x.to_f64(a.eval(d, Rounding::HalfEven));
            assert!(
                (x - a.d.to_f64(d).acos()).abs() < 3.0 * a.x.lsb(),
                "gamma {g}: {x}"
            );
        }
    }

    #[test]
    fn angle_is_monotone_in_d_and_clamps_above_one() {
        let a = unit(14, 12);
        let one = 1i64 << 12;
        let mut prev = i64::MAX;
        for d in 1..=one {
            let x = a.eval(d, Rounding::HalfUp);
            assert!(x <= prev, "x rose at d = {d}");
            prev = x;
        }
        assert_eq!(a.eval(one, Rounding::HalfUp), 0);
        let (r, _) = a.root(
            one + 3,
            Rounding::HalfUp,
            Rounding::HalfUp,
            Overflow::Saturate,
        );
        assert!(r.clamped && !r.back && r.s == 0);
        let (r, _) = a.root(0, Rounding::HalfUp, Rounding::HalfUp, Overflow::Saturate);
        assert!(r.back);
    }
}
