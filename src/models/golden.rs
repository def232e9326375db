//! The float golden model: the datapath written again in f64 real values, applying the same
//! rounding and overflow at the same requantisation points. It shares the design's formats
//! and ROM words (data), but none of the integer arithmetic: values are reals, a
//! requantisation is `floor`/`round` of `v * 2^f` with the overflow handled on the real
//! line. Every intermediate of an accepted design fits the 53-bit mantissa
//! (`Design::new` rejects the others), so this model is exact and must agree with the
//! bit-true model bit for bit.

use crate::device::config::{DotForm, FrontEnd};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::device::units::{Back, Explog};
use crate::hw::fixed_point::{Format, Overflow, Rounding};

/// Rounds real `v` to `fmt`'s grid by `r` and handles overflow by `o`; returns the real value.
fn q(v: f64, fmt: Format, r: Rounding, o: Overflow) -> f64 {
    let scale = (fmt.frac_bits as f64).exp2();
    let s = v * scale;
    let k = match r {
        Rounding::Trunc => s.floor(),
        Rounding::HalfUp => (s + 0.5).floor(),
        Rounding::HalfEven => s.round_ties_even(),
    };
    let lo = fmt.min_raw() as f64;
    let hi = fmt.max_raw() as f64;
    let k = if k < lo || k > hi {
        match o {
            Overflow::Saturate => k.clamp(lo, hi),
            Overflow::Wrap => {
                let span = (fmt.width() as f64).exp2();
                k - span * ((k - lo) / span).floor()
            }
        }
    } else {
        k
    };
    k / scale
}

/// `sqrt(v)` rounded to `f` fraction bits, exactly: the f64 square root is corrected by
/// squaring (exact for these magnitudes) until the rounding condition holds.
fn sqrt_q(v: f64, f: u32, r: Rounding) -> f64 {
    let scale = (f as f64).exp2();
    let n = v * scale * scale; // an integer
    let mut k = n.sqrt().floor();
    while k * k > n {
        k -= 1.0;
    }
    while (k + 1.0) * (k + 1.0) <= n {
        k += 1.0;
    }
    if r != Rounding::Trunc && n - k * k > k {
        k += 1.0;
    }
    k / scale
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The dot-product unit(s): `d` as a real.
fn front(dz: &Design, inp: &Input) -> f64 {
    let f = &dz.fmt;
    let r = &dz.cfg.rounding;
    let o = dz.cfg.overflow;
    let vec = |i: usize| inp.v[i].map(|c| f.vin.to_f64(c));
    match dz.cfg.model {
        FrontEnd::Blinn => match dz.cfg.dot_form {
            DotForm::Product => q(dot3(&vec(0), &vec(1)), f.d, r.dot, o),
            // 1 - |N - H|^2 / 2: every step exact in f64 (Design::new checks the widths).
            DotForm::Distance => {
                let (a, b) = (vec(0), vec(1));
                let e = [0, 1, 2].map(|i| a[i] - b[i]);
                q(1.0 - 0.5 * dot3(&e, &e), f.d, r.dot, o)
            }
        },
        FrontEnd::Phong => {
            let (nv, lv, vv) = (vec(0), vec(1), vec(2));
            let ln = q(dot3(&lv, &nv), f.d, r.dot, o);
            let rv = [0, 1, 2].map(|i| q(2.0 * ln * nv[i] - lv[i], f.vin, r.reflect, o));
            // The light behind the surface (or grazing it) lights nothing: d = 0, back-facing.
            if ln <= 0.0 {
                0.0
            } else {
                q(dot3(&vv, &rv), f.d, r.dot, o)
            }
        }
    }
}

/// A segment table's quadratic at real `v` in `[0, 1)` of the table's range (`segs`
/// segments): the segment's words as reals, both Horner steps rounded as the device does.
fn segment(
    t: &crate::device::blocks::seg_table::SegTable,
    v: f64,
    r: Rounding,
    o: Overflow,
) -> f64 {
    let l = &t.layout;
    let scaled = v * (1u64 << l.seg_bits) as f64;
    let i = scaled.floor();
    let u = scaled - i; // exact: a power-of-two scale of a fixed-point value
    let w = t.words[i as usize].map(|c| c as f64 * (-(l.fc as f64)).exp2());
    let tt = q(w[0] * u + w[1], l.t, r, o);
    q(tt * u + w[2], l.y, r, o)
}

/// The explog unit from the real `d` on.
fn explog(dz: &Design, x: &Explog, d: f64, n: u32) -> i64 {
    let r = &dz.cfg.rounding;
    let o = dz.cfg.overflow;
    let fd = dz.fmt.d.frac_bits;
    let back = d <= 0.0;
    let mut m = d.clamp((-(fd as f64)).exp2(), 1.0);
    let mut k = 0.0;
    while m < 1.0 {
        m *= 2.0;
        k += 1.0;
    }
    let big_l = segment(&x.log.table, m - 1.0, r.log, o) - k;
    let bad = n == 0 || n > dz.cfg.n_max;
    let i_max = x.exp.i_max as f64;
    let p = q((n as f64 * big_l).max(-(i_max + 1.0)), x.fmt.p, r.p, o);
    let i = -p.floor();
    let e = segment(&x.exp.table, p + i, r.exp, o);
    let y = q(e * (-i.min(i_max)).exp2(), x.fmt.y, r.out, o);
    if back || bad || i > i_max {
        0
    } else {
        let code = y * (dz.w.w_out as f64).exp2();
        code.clamp(0.0, dz.fmt.full_scale()) as i64
    }
}

/// The golden model's output code for one input.
pub fn eval(dz: &Design, inp: &Input) -> i64 {
    let r = &dz.cfg.rounding;
    let o = dz.cfg.overflow;
    let pu = match &dz.back {
        Back::Explog(x) => return explog(dz, x, front(dz, inp), inp.n),
        Back::Paper(p) => p,
    };
    let f = &pu.fmt;
    let mut back = false;
    let x = if let Some(xp) = dz.x_port() {
        xp.to_f64(inp.x)
    } else {
        let d = front(dz, inp);
        back = d <= 0.0;
        let u = 1.0 - d.clamp(0.0, 1.0);
        match pu.angle() {
            Some(a) => {
                let s2 = 2.0 * u;
                let s = sqrt_q(s2, f.s.frac_bits, r.sqrt);
                let p = q(f.k.to_f64(a.k1) + f.k.to_f64(a.k2) * s2, f.k, r.poly, o);
                let qq = q(p * s2, f.q, r.poly, o);
                q(s * (1.0 + qq), f.x, r.x, o)
            }
            None => q(if back { 0.0 } else { u }, f.x, r.x, o),
        }
    };
    // Horner in the scaled argument.
    let w = pu.rom.read(inp.n);
    let beyond = x >= f.x.to_f64(w.x_cut);
    let u = if pu.rom.reflected {
        f.x.to_f64(w.x_cut) - x
    } else {
        x
    };
    let xs = if beyond { 0.0 } else { u * (w.e as f64).exp2() };
    let t = q(f.ab.to_f64(w.a) * xs + f.ab.to_f64(w.b), f.t, r.t, o);
    let y = q(t * xs + f.c.to_f64(w.c), f.y, r.out, o);
    if back || beyond {
        0
    } else {
        let code = y * (dz.w.w_out as f64).exp2();
        code.clamp(0.0, dz.fmt.full_scale()) as i64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_requantisation_matches_the_integer_one_on_ties_and_wraps() {
        let fmt = Format::signed(2, 2);
        for raw in -200i64..200 {
            for r in Rounding::ALL {
                for o in [Overflow::Saturate, Overflow::Wrap] {
                    let (want, _) = crate::hw::fixed_point::requantize(raw, 4, fmt, r, o);
                    let got = q(raw as f64 / 16.0, fmt, r, o);
                    assert_eq!(got, fmt.to_f64(want), "raw {raw} {r} {o}");
                }
            }
        }
    }

    #[test]
    fn exact_square_root_rounds_like_isqrt() {
        for n in 0u64..3000 {
            let v = n as f64 / 256.0; // 8 fraction bits: radicand at 2 * 4
            let want_t = (n as f64).sqrt().floor() / 16.0;
            assert_eq!(sqrt_q(v, 4, Rounding::Trunc), want_t);
            let want_n = (n as f64).sqrt().round() / 16.0;
            assert_eq!(sqrt_q(v, 4, Rounding::HalfUp), want_n);
        }
    }
}
