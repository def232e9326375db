//! The directed part of an export: samples chosen for the corners that random samples
//! reach too rarely for a vector set to catch a bug there (issue 25, found from the
//! survivors of `chebrdf mutate`). They follow the random samples, under the same traffic,
//! so the random part's cycles are those of a set without them (`--no-directed`).
//!
//! ```text
//!   hard list (SPEC 7: ties, axis-aligned, back-facing, zero vectors, n = 0, n_max + 1)
//!   + saturation: vectors of components near +-2 (d and L . N far past the format)
//!   + every in_exp code that addresses no word (n = 0, n_max + 1 .. port max)
//!   + per ROM word n: x = x_cut - 1, x_cut, x_cut + 1 (the cut compare), the peak d = 1,
//!     and d = k^(1/n) for outputs k = 3/4, 1/4, 1/20 (every field of the word in use)
//!   + angle mode: the d codes where the square root's digit recurrence compares equal
//!     (rem = 4 r + 1 at each step; rem = r, r + 1 at the rounding), each at three n
//! ```
//!
//! Every target is a code of `d` (or of `in_x` in core mode), reached exactly: the vector
//! components are multiples of the input LSB, so quantising them is exact, and the
//! construction below makes `N . H` (blinn) or `V . R` (phong) that code with no rounding
//! (checked on the bit-true model: a construction that misses its code is left out).

use crate::device::config::FrontEnd;
use crate::device::design::Design;
use crate::device::units::paper::Argument;
use crate::inputs::workload::{Generator, Sample, Workload, hard_cases};

/// The output levels (fractions of full scale) each word is visited at: high on the
/// highlight, half way down its flank, and its tail.
const LEVELS: [f64; 3] = [0.75, 0.25, 0.05];

/// The directed samples for `d` (empty for a design without vector inputs or `in_x`).
pub fn samples(d: &Design) -> Vec<Sample> {
    let mut out = Vec::new();
    let cfg = &d.cfg;
    let set = cfg.n_set.as_deref();
    // One pass of the hard list, with the exponents mapped onto the set as the hard
    // workload maps them.
    let hard = hard_cases(cfg.model, cfg.arg, cfg.n_max.max(1)).len();
    out.extend(
        Generator::new(Workload::Hard, cfg.model, cfg.arg, cfg.n_max.max(1), 1)
            .with_set(set.map(|s| s.to_vec()))
            .take(hard),
    );
    let b = Builder::new(d);
    let exps = exponents(d);
    let probe = [exps[0], exps[exps.len() / 2], exps[exps.len() - 1]];
    out.extend(b.saturation(&probe));
    out.extend(b.out_of_range(d));
    for &n in &exps {
        out.extend(b.word(n));
    }
    out.extend(b.sqrt_ties(&exps));
    out
}

/// The exponents the ROM holds, in word order.
fn exponents(d: &Design) -> Vec<u32> {
    match &d.cfg.n_set {
        Some(set) => set.clone(),
        None => (1..=d.cfg.n_max.max(1)).collect(),
    }
}

/// How the argument `x` (angle, `t`, or the `in_x` port) follows from `d`.
enum Arg<'a> {
    Angle(&'a crate::device::blocks::angle_unit::AngleUnit),
    Cosine(&'a crate::device::blocks::cosine_unit::CosineUnit),
    Core,
    /// The explog unit: no argument unit and no cut.
    None,
}

/// Makes samples with a given `d` (or `x`) code.
struct Builder<'a> {
    d: &'a Design,
    arg: Arg<'a>,
    /// Fraction bits of the input components and of `d`.
    f_in: u32,
    f_d: u32,
    /// `x_cut` of each word (paper unit), by exponent.
    cuts: Vec<(u32, i64)>,
}

impl<'a> Builder<'a> {
    fn new(d: &'a Design) -> Builder<'a> {
        let arg = match d.back.paper().map(|p| &p.arg) {
            Some(Argument::Angle(a)) => Arg::Angle(a),
            Some(Argument::Cosine(c)) => Arg::Cosine(c),
            Some(Argument::Core) => Arg::Core,
            None => Arg::None,
        };
        let cuts = match d.back.paper() {
            Some(p) => exponents(d)
                .into_iter()
                .zip(&p.rom.words)
                .map(|(n, w)| (n, w.x_cut))
                .collect(),
            None => Vec::new(),
        };
        Builder {
            d,
            arg,
            f_in: d.fmt.vin.frac_bits,
            f_d: d.fmt.d.frac_bits,
            cuts,
        }
    }

    fn one_d(&self) -> i64 {
        1i64 << self.f_d
    }

    /// The argument code for a `d` code (`None` in core mode and in the explog unit).
    fn x_of(&self, dc: i64) -> Option<i64> {
        match &self.arg {
            Arg::Angle(a) => Some(a.eval(dc)),
            Arg::Cosine(c) => {
                let mut ev = 0i64;
                Some(c.eval(dc, &mut ev).t)
            }
            _ => None,
        }
    }

    fn comp(&self, code: i64) -> f64 {
        code as f64 / (1u64 << self.f_in) as f64
    }

    /// A sample whose front end gives exactly the code `dc` of `d`, at exponent `n`.
    ///
    /// Blinn: `N = (1, 2^-k, 0)`, `H = (hi, lo, 0)` with `k = f_d - f_in`, so `N . H =
    /// hi + lo 2^-k` is `dc` with no rounding. Phong: `N = (1, 0, 0)` and `L = (1, -hi,
    /// -lo)` make `L . N = 1` (the light in front, whatever `dc`) and the mirror vector
    /// `2 (L . N) N - L = (1, hi, lo)` exactly, and `V = (0, 1, 2^-k)`. `None` if the
    /// bit-true model does not give `dc` (a format too narrow for the construction).
    fn at_d(&self, dc: i64, n: u32) -> Option<Sample> {
        let k = self.f_d.saturating_sub(self.f_in);
        if k > self.f_in {
            return None;
        }
        let (hi, lo) = if self.f_d >= self.f_in {
            (dc >> k, dc & ((1i64 << k) - 1))
        } else {
            (dc << (self.f_in - self.f_d), 0)
        };
        let vin = self.d.fmt.vin;
        if !vin.contains(hi) {
            return None;
        }
        let one = self.comp(1i64 << self.f_in);
        let tiny = if k > 0 {
            self.comp(1i64 << (self.f_in - k))
        } else {
            0.0
        };
        let s = match self.d.cfg.model {
            FrontEnd::Blinn => Sample::Blinn {
                n: [one, tiny, 0.0],
                h: [self.comp(hi), self.comp(lo), 0.0],
                exp: n,
            },
            FrontEnd::Phong => Sample::Phong {
                n: [one, 0.0, 0.0],
                l: [one, -self.comp(hi), -self.comp(lo)],
                v: [0.0, one, tiny],
                exp: n,
            },
        };
        let got = self.d.eval(&self.d.quantize_input(&s)).d;
        (got == dc).then_some(s)
    }

    /// A core-mode sample with `in_x = xc`.
    fn at_x_port(&self, xc: i64, n: u32) -> Option<Sample> {
        let f = self.d.x_port()?;
        let xc = xc.clamp(f.min_raw(), f.max_raw());
        Some(Sample::Core {
            x: xc as f64 / (1u64 << f.frac_bits) as f64,
            exp: n,
        })
    }

    /// A sample whose argument is `x` code `xc` if some `d` code gives it, else the
    /// nearest one below it (the smallest `d` whose argument is at most `xc`).
    fn at_x(&self, xc: i64, n: u32) -> Option<Sample> {
        if matches!(self.arg, Arg::Core) {
            return self.at_x_port(xc, n);
        }
        // x(d) does not increase with d over [0, 1]: bisect for the first d with x <= xc.
        let (mut lo, mut hi) = (0i64, self.one_d());
        if self.x_of(hi)? > xc {
            return None;
        }
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.x_of(mid)? <= xc {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        self.at_d(lo, n)
    }

    /// The code of `d` nearest `cos gamma = c` (the `in_x` code of `acos c` in core mode).
    fn at_cos(&self, c: f64, n: u32) -> Option<Sample> {
        if matches!(self.arg, Arg::Core) {
            let f = self.d.x_port()?;
            let xc = (c.clamp(-1.0, 1.0).acos() * (1u64 << f.frac_bits) as f64).round() as i64;
            return self.at_x_port(xc, n);
        }
        let dc = (c * self.one_d() as f64).round() as i64;
        self.at_d(dc.clamp(0, self.one_d()), n)
    }

    /// The samples of one word: its cut and either side, the peak and the output levels.
    fn word(&self, n: u32) -> Vec<Sample> {
        let mut v = Vec::new();
        if let Some(&(_, cut)) = self.cuts.iter().find(|(m, _)| *m == n) {
            for x in [cut - 1, cut, cut + 1] {
                v.extend(self.at_x(x.max(0), n));
            }
        }
        v.extend(self.at_cos(1.0, n));
        for k in LEVELS {
            v.extend(self.at_cos(k.powf(1.0 / n as f64), n));
        }
        v
    }

    /// Vectors of components near +-2: `d` (and phong's `L . N`, `R`) far past their
    /// format, both signs, so that saturation (or wrapping) shows at the output.
    fn saturation(&self, ns: &[u32]) -> Vec<Sample> {
        if matches!(self.arg, Arg::Core) {
            return Vec::new();
        }
        let big = self.comp(self.d.fmt.vin.max_raw());
        let cases: [([f64; 3], [f64; 3]); 4] = [
            ([big, big, big], [big, big, big]),
            ([big, big, big], [-big, -big, -big]),
            ([big, 0.0, 0.0], [big, 0.0, 0.0]),
            ([big, -big, 0.0], [-big, big, 0.0]),
        ];
        let mut v = Vec::new();
        for &n in ns {
            for (a, b) in cases {
                v.push(match self.d.cfg.model {
                    FrontEnd::Blinn => Sample::Blinn { n: a, h: b, exp: n },
                    // L = N keeps the light in front (L . N > 0, saturating); V = b
                    // sends R's saturated components to d with either sign.
                    FrontEnd::Phong => Sample::Phong {
                        n: a,
                        l: a,
                        v: b,
                        exp: n,
                    },
                });
            }
        }
        v
    }

    /// Every `in_exp` code that addresses no word (n = 0, n_max + 1 up to the port's
    /// largest; with a set, the one index past it that a sample can name), at the peak and
    /// half way down, whose defined output is 0.
    fn out_of_range(&self, d: &Design) -> Vec<Sample> {
        let port = (1u64 << d.w_n()) - 1;
        let mut ns: Vec<u32> = match &d.cfg.n_set {
            // exp_code sends an exponent outside the set to index k (when the port has it).
            Some(set) if (set.len() as u64) <= port => vec![0],
            Some(_) => vec![],
            None => {
                let top = port.min(u32::MAX as u64) as u32;
                let mut v = vec![0];
                v.extend((d.cfg.n_max + 1..=top).take(4));
                v.push(top);
                v.into_iter()
                    .filter(|&n| n == 0 || n > d.cfg.n_max)
                    .collect()
            }
        };
        ns.sort_unstable();
        ns.dedup();
        let mut v = Vec::new();
        for n in ns {
            v.extend(self.at_cos(1.0, n));
            v.extend(self.at_cos(0.99, n));
        }
        v
    }

    /// Angle mode: the `d` codes at which the square root's recurrence (brdf_isqrt.v)
    /// compares equal, at each step (`rem = 4 r + 1`: `>=` and `>` differ) and at the
    /// rounding (`rem = r` and `rem = r + 1`), two near the peak and one far from it each,
    /// each sent at the three exponents whose cut lies nearest to 1.3, 2 and 4 times its
    /// argument (where the output moves most with it).
    fn sqrt_ties(&self, exps: &[u32]) -> Vec<Sample> {
        let Arg::Angle(_) = self.arg else {
            return Vec::new();
        };
        let Some(p) = self.d.back.paper() else {
            return Vec::new();
        };
        let f_s = p.fmt.s.frac_bits;
        let h = f_s + 1;
        let Some(rsh) = (2 * f_s + 1).checked_sub(self.f_d) else {
            return Vec::new();
        };
        if 2 * h + 2 > 62 {
            return Vec::new();
        }
        // Feature j < h: step j compares equal; h: rem = r; h + 1: rem = r + 1.
        let features = h as usize + 2;
        let mut first: Vec<Vec<i64>> = vec![Vec::new(); features];
        let mut last: Vec<Option<i64>> = vec![None; features];
        let rem_mask = (1u64 << (h + 2)) - 1;
        let low_h = (1u64 << h) - 1;
        for u in 0..=self.one_d() as u64 {
            let v = u << rsh;
            let (mut rem, mut r) = (0u64, 0u64);
            let mut hit = |f: usize| {
                if first[f].len() < 2 {
                    first[f].push(u as i64);
                }
                last[f] = Some(u as i64);
            };
            for (j, i) in (0..h).rev().enumerate() {
                rem = (((rem & low_h) << 2) | ((v >> (2 * i)) & 3)) & rem_mask;
                let trial = (r << 2) | 1;
                if rem == trial {
                    hit(j);
                }
                if rem >= trial {
                    rem -= trial;
                    r = (r << 1) | 1;
                } else {
                    r <<= 1;
                }
            }
            if rem == r {
                hit(h as usize);
            }
            if rem == r + 1 {
                hit(h as usize + 1);
            }
        }
        let mut us: Vec<i64> = first
            .into_iter()
            .zip(last)
            .flat_map(|(f, l)| f.into_iter().chain(l))
            .collect();
        us.sort_unstable();
        us.dedup();
        let mut out = Vec::new();
        for u in us {
            let dc = self.one_d() - u;
            let Some(x) = self.x_of(dc) else { continue };
            let mut ns: Vec<u32> = [1.3, 2.0, 4.0]
                .iter()
                .map(|&m| self.nearest_cut(m * x as f64, exps))
                .collect();
            ns.dedup();
            for n in ns {
                out.extend(self.at_d(dc, n));
            }
        }
        out
    }

    /// The exponent whose cut is nearest `x` (the first exponent without cuts).
    fn nearest_cut(&self, x: f64, exps: &[u32]) -> u32 {
        self.cuts
            .iter()
            .min_by(|a, b| (a.1 as f64 - x).abs().total_cmp(&(b.1 as f64 - x).abs()))
            .map_or(exps[0], |c| c.0)
    }
}
