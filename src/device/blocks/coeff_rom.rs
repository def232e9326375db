//! The coefficient ROM: one word per specular exponent `n` in `1..=n_max`, read
//! synchronously (its output is registered, as a block RAM's is).
//!
//! ```text
//!   word(n) = | A_m (ab) | B_m (ab) | C_m (c) | e (e) | x_cut (x) |     MSB ... LSB
//! ```
//!
//! Per-n scale. The argument that matters shrinks like `1/sqrt(n)` (angle) or `1/n`
//! (cosine) while the coefficients grow like `n` or `n^2`, so one fixed format would waste
//! bits at one end. Each word therefore carries an exponent `e`: the datapath evaluates the
//! quadratic in `x' = x * 2^e` (a left shift of the argument), and the ROM stores
//! `A_m = A k / 4^e`, `B_m = B k / 2^e`, `C_m = C k`, which are all of order one. `e` is the
//! largest shift that keeps `x'` below 4 for every argument short of the cut point.
//! `k = (2^w_out - 1) / 2^w_out` folds the UNORM output scale into the words, so that the
//! final rounding to `w_out` fraction bits yields the code `round(y (2^w_out - 1))`.
//!
//! Cut point. `x_cut` is the first argument code at which the device outputs 0: the
//! parabola's zero crossing in the angle variable, and in the cosine variable the point
//! (never past the parabola's vertex) that minimises the absolute error, so the output is
//! non-increasing in every mode. An address outside `1..=n_max` reads the all-zero word,
//! whose `x_cut = 0` makes every argument lie beyond the cut: `n = 0` and `n > n_max` give 0.

use crate::cost;
use crate::device::coeffs::Entry;
use crate::device::config::bits_for;
use crate::hw::fixed_point::{Format, Rounding, quantize_f64};
use crate::hw::lane::Lane;
use crate::{Error, Result};
use bitvec::prelude::*;

/// One ROM word, as raw codes of the formats in [`Rom`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RomWord {
    pub a: i64,
    pub b: i64,
    pub c: i64,
    pub e: u32,
    pub x_cut: i64,
}

/// A ROM word as the datapath reads it, in lanes (one sample or several, each its own `n`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Word<L: Lane> {
    pub a: L,
    pub b: L,
    pub c: L,
    pub e: L,
    pub x_cut: L,
}

/// The quantised coefficient table and the formats of its fields (the word's layout, which
/// the ROM chooses from the coefficients' magnitudes; `Formats` takes them from here).
#[derive(Clone, Debug)]
pub struct Rom {
    /// Word `n - 1` holds exponent `n`.
    pub words: Vec<RomWord>,
    /// The words as the read port reads them, `[A, B, C, e, x_cut]`, with the all-zero
    /// word at both ends (address 0 and `n_max + 1`).
    rows: Vec<[i64; 5]>,
    /// The float coefficients the words were quantised from (unscaled A, B, C).
    pub entries: Vec<Entry>,
    /// Format of `A_m` and `B_m`.
    pub ab: Format,
    /// Format of `C_m`.
    pub c: Format,
    /// Format of `e`.
    pub e: Format,
    /// Format of `x_cut` (that of the argument).
    pub x: Format,
    /// The output scale `k` folded into the words.
    pub out_scale: f64,
    /// The words hold the quadratic in `u = x_cut - x` instead of `x` (cosine variable).
    ///
    /// Horner with rounding is monotone only when each step is: in the angle variable
    /// `A, B <= 0`, so `t = A x + B <= 0` falls with `x` and so does `t x`. In the cosine
    /// variable the fit is convex (`A > 0`) and `t = A x + B` rises while negative: a
    /// rounding step of `t` can lift `t x` by one LSB, and the output with it (seen at
    /// n = 2). About the cut, `u = x_cut - x` runs the other way and the coefficients
    /// `A_u = A`, `B_u = -(2 A x_cut + B) >= 0` (the cut never lies past the vertex) make
    /// `t = A_u u + B_u >= 0` and `t u` both rise with `u`: monotone, for one subtractor.
    pub reflected: bool,
    /// Addressed by a material index (`--n-set`): word `i` is read at code `i` and codes
    /// `k..` read the zero word. Otherwise word `n - 1` at code `n`, and code 0 reads zero.
    pub indexed: bool,
}

/// Fraction bits below which a coefficient word is useless (and the config rejected).
const MIN_COEF_FRAC: u32 = 2;

impl Rom {
    /// Quantises `entries` (n = 1, 2, ... in order) into words for an argument of format `x`,
    /// with `w_coef`-bit coefficient fields and the output scale of a `w_out`-bit code.
    /// `reflected` selects the Horner variable `u = x_cut - x` (see [`Rom::reflected`]).
    pub fn build(
        entries: &[Entry],
        x: Format,
        w_coef: u32,
        w_out: u32,
        reflected: bool,
    ) -> Result<Rom> {
        let k = ((1u64 << w_out) - 1) as f64 / (1u64 << w_out) as f64;
        let xs_max = (1i64 << (x.frac_bits + 2)) - 1; // x' in uQ2.fx
        // Per n: the cut code, the quadratic in the Horner variable, and the exponent that
        // keeps the largest Horner argument before the cut below 4.
        let mut polys = Vec::with_capacity(entries.len());
        for en in entries {
            let code = (en.x_cut / x.lsb()).ceil();
            let mut code = if code.is_finite() {
                code.clamp(1.0, x.max_raw() as f64) as i64
            } else {
                x.max_raw()
            };
            let (a, b, c) = (en.a, en.b, en.c);
            let poly = if reflected {
                if a > 0.0 {
                    // Never past the vertex, where a convex parabola turns back up: there
                    // B_u below would turn negative.
                    let v = (-b / (2.0 * a) / x.lsb()).floor();
                    if v.is_finite() {
                        code = code.min(v as i64).max(1);
                    }
                }
                // f(x) = f(cut - u) = a u^2 + b_u u + c_u
                let cut = code as f64 * x.lsb();
                (a, (-(2.0 * a * cut + b)).max(0.0), (a * cut + b) * cut + c)
            } else {
                (a, b, c)
            };
            let u_hi = if reflected { code } else { code - 1 };
            let mut e = 0u32;
            while e < 31 && u_hi << (e + 1) <= xs_max {
                e += 1;
            }
            polys.push((code, e, poly));
        }
        // Integer bits of A_m, B_m: the fewest that hold every word.
        let mut int_bits = 0u32;
        let ab = loop {
            if int_bits + 1 + MIN_COEF_FRAC > w_coef {
                return Err(Error::Config(format!(
                    "w_coef = {w_coef} cannot hold the coefficients: with the per-n scale they need {int_bits} integer bits, a sign bit and at least {MIN_COEF_FRAC} fraction bits"
                )));
            }
            let f = Format::signed(int_bits, w_coef - 1 - int_bits);
            let fits = polys.iter().all(|&(_, e, p)| {
                let (am, bm) = scaled(p, e, k);
                quantize_f64(am, f, Rounding::HalfEven).is_some()
                    && quantize_f64(bm, f, Rounding::HalfEven).is_some()
            });
            if fits {
                break f;
            }
            int_bits += 1;
        };
        // C may fall slightly below 0 in the reflected form (the value at the cut).
        let c_fmt = if reflected {
            Format::signed(1, ab.frac_bits)
        } else {
            Format::unsigned(1, ab.frac_bits)
        };
        let max_e = polys.iter().map(|&(_, e, _)| e).max().unwrap_or(0);
        let e_fmt = Format::unsigned(bits_for(max_e as u64), 0);
        let mut words = Vec::with_capacity(entries.len());
        for (en, &(x_cut, e, p)) in entries.iter().zip(&polys) {
            let (am, bm) = scaled(p, e, k);
            let a = quantize_f64(am, ab, Rounding::HalfEven).expect("checked above");
            let b = quantize_f64(bm, ab, Rounding::HalfEven).expect("checked above");
            let c =
                quantize_f64(p.2 * k, c_fmt, Rounding::HalfEven).ok_or_else(|| Error::Coeffs {
                    n: en.n,
                    msg: format!("C = {} does not fit {c_fmt}", p.2),
                })?;
            words.push(RomWord { a, b, c, e, x_cut });
        }
        let mut rows = Vec::with_capacity(words.len() + 2);
        rows.push([0; 5]);
        rows.extend(words.iter().map(|w| [w.a, w.b, w.c, w.e as i64, w.x_cut]));
        rows.push([0; 5]);
        Ok(Rom {
            words,
            rows,
            entries: entries.to_vec(),
            ab,
            c: c_fmt,
            e: e_fmt,
            x,
            out_scale: k,
            reflected,
            indexed: false,
        })
    }

    /// The same words addressed by a material index (code `i` reads word `i`).
    pub fn indexed(mut self) -> Rom {
        self.indexed = true;
        self
    }

    /// The largest Horner argument code (before the scale) of a word short of its cut.
    pub fn u_max(&self, w: &RomWord) -> i64 {
        if self.reflected {
            w.x_cut
        } else {
            (w.x_cut - 1).max(0)
        }
    }

    /// The ROM read: the word of exponent `n`, or the all-zero word outside `1..=n_max`.
    #[inline]
    pub fn read(&self, n: u32) -> RomWord {
        let addr = if self.indexed {
            Some(n as usize)
        } else {
            (n as usize).checked_sub(1)
        };
        match addr.and_then(|i| self.words.get(i)) {
            Some(w) => *w,
            None => RomWord::default(),
        }
    }

    /// The read port, in lanes: the word of each lane's exponent `n` (the all-zero word
    /// outside `1..=n_max`, whose `x_cut = 0` puts every argument beyond the cut) and the
    /// lanes where `n` was outside. Address `min(n, n_max + 1)` reads word `n` or a zero word.
    #[inline(always)]
    pub fn read_lanes<L: Lane>(&self, n: L) -> (Word<L>, L::Mask) {
        let n_max = self.words.len() as i64;
        // Indexed: code i reads column entry i + 1 (word i).
        let n = if self.indexed { n + L::splat(1) } else { n };
        let bad = n.lt(L::splat(1)) | n.gt(L::splat(n_max));
        let addr = n.vmax(L::splat(0)).vmin(L::splat(n_max + 1));
        // SAFETY: `addr` is clamped to `0..=n_max + 1`, and `rows` holds `n_max + 2` rows
        // (the words and a zero word at each end, built in `Rom::build`).
        let [a, b, c, e, x_cut] = unsafe { L::gather_rows(&self.rows, addr) };
        (Word { a, b, c, e, x_cut }, bad)
    }

    pub fn n_max(&self) -> u32 {
        self.words.len() as u32
    }

    /// Bits per word.
    pub fn word_bits(&self) -> u32 {
        2 * self.ab.width() + self.c.width() + self.e.width() + self.x.width()
    }

    /// Total ROM bits.
    pub fn bits(&self) -> u64 {
        self.word_bits() as u64 * self.words.len() as u64
    }

    /// Packs a word at its exact width, most significant field (A) first: the layout of
    /// `rom.hex` and of the RTL's ROM.
    pub fn pack(&self, w: &RomWord) -> BitVec<u64, Msb0> {
        let mut bits = BitVec::<u64, Msb0>::with_capacity(self.word_bits() as usize);
        for (fmt, raw) in [
            (self.ab, w.a),
            (self.ab, w.b),
            (self.c, w.c),
            (self.e, w.e as i64),
            (self.x, w.x_cut),
        ] {
            push_field(&mut bits, fmt.to_bits(raw), fmt.width());
        }
        bits
    }

    /// The inverse of [`Rom::pack`].
    pub fn unpack(&self, bits: &BitSlice<u64, Msb0>) -> RomWord {
        let mut pos = 0usize;
        let mut take = |fmt: Format| {
            let w = fmt.width() as usize;
            let v: u64 = bits[pos..pos + w].load_be();
            pos += w;
            fmt.from_bits(v)
        };
        let a = take(self.ab);
        let b = take(self.ab);
        let c = take(self.c);
        let e = take(self.e) as u32;
        let x_cut = take(self.x);
        RomWord { a, b, c, e, x_cut }
    }
}

impl Rom {
    /// Bits of the word that are not the same in every word, per field `[A, B, C, e,
    /// x_cut]`: synthesis keeps only these columns of the ROM (C is the constant 1 with the
    /// `cheb-c1` coefficients, and `e` and `x_cut` rarely use their top bits).
    pub fn live_bits(&self) -> [u32; 5] {
        let fields = |w: &RomWord| [w.a, w.b, w.c, w.e as i64, w.x_cut];
        let fmts = [self.ab, self.ab, self.c, self.e, self.x];
        let mut live = [0u32; 5];
        if let Some(first) = self.words.first() {
            let f0 = fields(first);
            for (i, fmt) in fmts.iter().enumerate() {
                let mut diff = 0u64;
                for w in &self.words {
                    diff |= fmt.to_bits(fields(w)[i]) ^ fmt.to_bits(f0[i]);
                }
                live[i] = diff.count_ones();
            }
        }
        live
    }

    /// The ROM's area and read delay (`rtl_model/brdf_coeff_rom.v`): the address check
    /// `1 <= n <= n_max` and `n - 1` on a `w_n`-bit carry chain, the live columns in block
    /// RAM (or LUTs, for a small table) and the mask that zeroes the word of a bad address.
    pub fn cost(&self, w_n: u32) -> (cost::RomKind, cost::Block) {
        let live: u32 = self.live_bits().iter().sum();
        let (kind, mem) = cost::rom(self.words.len() as u64, live.max(1));
        let addr = if self.indexed {
            // The index is the address: only the check `i < k`.
            cost::cmp_const(w_n)
        } else {
            cost::cmp_const(w_n)
                .beside(cost::sub(w_n))
                .then(cost::mux(w_n, 2))
        };
        let mask = cost::logic(live as f64, 1.0);
        let mut b = addr.then(mem).then(mask);
        // The `bad` flag's register.
        b.cost += cost::reg(1);
        (kind, b)
    }
}

/// The scaled coefficients `A k / 4^e`, `B k / 2^e`.
fn scaled(p: (f64, f64, f64), e: u32, k: f64) -> (f64, f64) {
    let s = (e as f64).exp2();
    (p.0 * k / (s * s), p.1 * k / s)
}

/// Appends the low `width` bits of `v`, most significant first.
pub fn push_field(bits: &mut BitVec<u64, Msb0>, v: u64, width: u32) {
    for i in (0..width).rev() {
        bits.push((v >> i) & 1 == 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::coeffs::{self, Source, Variable};

    fn rom(var: Variable, n_max: u32, x: Format) -> Rom {
        let t = coeffs::table(var, Source::Cheb, 1, n_max, 0.02).unwrap();
        Rom::build(&t, x, 16, 8, var == Variable::Cosine).unwrap()
    }

    #[test]
    fn pack_then_unpack_is_identity_and_exact_width() {
        let r = rom(Variable::Angle, 50, Format::unsigned(1, 15));
        for w in &r.words {
            let p = r.pack(w);
            assert_eq!(p.len() as u32, r.word_bits());
            assert_eq!(r.unpack(&p), *w);
        }
    }

    #[test]
    fn words_reproduce_the_float_quadratic() {
        // Undo the scale and compare with the float coefficients: the error is at most half
        // an LSB of the field, scaled back.
        let r = rom(Variable::Angle, 1000, Format::unsigned(1, 15));
        for (w, en) in r.words.iter().zip(&r.entries) {
            let s = (w.e as f64).exp2();
            let a = r.ab.to_f64(w.a) * s * s / r.out_scale;
            let b = r.ab.to_f64(w.b) * s / r.out_scale;
            assert!(
                (a - en.a).abs() <= 0.5 * r.ab.lsb() * s * s / r.out_scale + 1e-12,
                "n={}",
                en.n
            );
            assert!(
                (b - en.b).abs() <= 0.5 * r.ab.lsb() * s / r.out_scale + 1e-12,
                "n={}",
                en.n
            );
        }
    }

    #[test]
    fn scaled_argument_stays_below_four_before_the_cut() {
        let x = Format::unsigned(1, 15);
        let r = rom(Variable::Angle, 1000, x);
        for w in &r.words {
            assert!((w.x_cut - 1) << w.e < 4 << x.frac_bits);
            // and the exponent is the largest such: one more would overflow.
            assert!((w.x_cut - 1) << (w.e + 1) >= 4 << x.frac_bits || w.x_cut == 1);
        }
        // Exponents grow with n: the highlight narrows.
        assert!(r.words[999].e > r.words[0].e);
    }

    #[test]
    fn out_of_range_addresses_read_the_zero_word() {
        let r = rom(Variable::Angle, 10, Format::unsigned(1, 15));
        assert_eq!(r.read(0), RomWord::default());
        assert_eq!(r.read(11), RomWord::default());
        assert_eq!(r.read(10), r.words[9]);
        for n in [0u32, 1, 5, 10, 11, 4000] {
            let (w, bad) = r.read_lanes(n as i64);
            let want = r.read(n);
            assert_eq!(
                [w.a, w.b, w.c, w.e, w.x_cut],
                [want.a, want.b, want.c, want.e as i64, want.x_cut]
            );
            assert_eq!(bad, n == 0 || n > 10);
        }
    }

    #[test]
    fn an_indexed_rom_reads_word_i_at_code_i_and_zero_past_the_set() {
        let full = rom(Variable::Angle, 20, Format::unsigned(1, 15));
        let t = coeffs::table(Variable::Angle, Source::Cheb, 1, 20, 0.02).unwrap();
        let set: Vec<_> = [7usize, 2, 19].iter().map(|&n| t[n - 1]).collect();
        let r = Rom::build(&set, Format::unsigned(1, 15), 16, 8, false)
            .unwrap()
            .indexed();
        for (i, n) in [7u32, 2, 19].into_iter().enumerate() {
            assert_eq!(r.read(i as u32), full.read(n));
            let (w, bad) = r.read_lanes(i as i64);
            assert!(!bad);
            assert_eq!(w.x_cut, full.read(n).x_cut);
        }
        for code in [3u32, 4, 100] {
            assert_eq!(r.read(code), RomWord::default());
            let (w, bad) = r.read_lanes(code as i64);
            assert!(bad);
            assert_eq!(w.x_cut, 0);
        }
    }

    #[test]
    fn narrow_coefficient_width_is_rejected() {
        let t = coeffs::table(Variable::Angle, Source::Cheb, 1, 100, 0.02).unwrap();
        let err = Rom::build(&t, Format::unsigned(1, 15), 2, 8, false).unwrap_err();
        assert!(err.to_string().contains("w_coef = 2"), "{err}");
    }
}
