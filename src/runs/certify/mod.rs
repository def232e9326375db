//! The certified error bound (docs/design.md section 8c): the largest error the device's
//! output can have against ideal `cos^n` of the **exact** unit input vectors, for every
//! input, proven rather than sampled.
//!
//! ```text
//!   exact unit vectors --[source rounding, dot / reflect]--> code k     |c - value(k)| bounded: front.rs
//!   code k --[the datapath, every code, every n, exactly]--> out(k)      walk.rs
//!   bound = max over n, k of max over c reaching k of |out(k) - FS c^n|
//! ```
//!
//! The parts beside it: `datapath` (every code against the ideal of its own value: the
//! approximation, the datapath's roundings and the output rounding), `input rounding`
//! (what the front end's bound can do to the ideal, `FS (1 - (1 - w)^n)` at its worst, `w`
//! the width of a code's reachable interval), and the output rounding's 0.5 LSB floor. The
//! bound is at most datapath + input rounding, and usually below: the two are not largest
//! on the same code.
//!
//! Phong's light behind the surface (`L . N <= 0`) gives 0 in the device (decided on the
//! rounded `ln`) and in the ideal (on the exact `L . N`). Where the two signs can differ,
//! the terminator band `|L . N| <= e_ln` ([`FrontBound::e_ln`]), one side is 0 and the other
//! may be near full scale (`R . N = L . N`, so a viewer on the grazing `R` sees `V . R ~ 1`):
//! no bound below full scale holds there, so the band is left out of the domain and
//! reported apart ([`Terminator`]). Outside it the device's side is the exact one's: the
//! samples behind are 0 = 0, the lit ones the walk's.

mod compose;
mod front;
mod report;
mod walk;

pub use front::{FrontBound, bound as front_bound};
pub use report::{Observed, in_domain, in_terminator, observe, summary};
pub use walk::Worst;

use crate::device::config::ArgMode;
use crate::device::design::Design;
use crate::device::units::Back;
use crate::models::fast::Fast;
use compose::assemble;
use rayon::prelude::*;
use std::time::Instant;
use walk::{NWalk, Space};

/// How [`certify`] runs.
#[derive(Clone, Debug, Default)]
pub struct CertifyOptions {
    /// Worker threads (default: `RAYON_NUM_THREADS` if set, else every core).
    pub threads: Option<usize>,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Walk every code even where a monotone output lets binary search find the runs (the
    /// explog unit): slower, the same certificate; the tests' cross-check.
    pub code_by_code: bool,
    /// Only these exponents (`None`: every exponent the design serves). Each exponent's
    /// walk is independent of the others, so the per-n bounds are the full certificate's
    /// and the overall bound is their maximum over the list: the bound for a requirement
    /// that serves only these (`chebrdf design`), and a lower bound of the whole one.
    pub exponents: Option<Vec<u32>>,
}

/// One exponent's certificate.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CertPerN {
    pub n: u32,
    pub certified_max_err_lsb: f64,
    pub datapath_max_err_lsb: f64,
    pub input_rounding_lsb: f64,
    /// Where the certified bound is reached.
    pub at: Worst,
}

/// The certificate over a band of exponents.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Band {
    pub n_lo: u32,
    pub n_hi: u32,
    pub certified_max_err_lsb: f64,
    pub datapath_max_err_lsb: f64,
    pub n_at: u32,
}

/// The exact count of (code, n) pairs whose output is the correctly rounded ideal of the
/// code's own value.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Rounded {
    pub pairs: u64,
    pub exact: u64,
    pub share: f64,
    /// The pairs where the output or the correctly rounded ideal is not 0 (the highlight).
    pub highlight_pairs: u64,
    pub highlight_exact: u64,
    pub highlight_share: f64,
    /// `false` when the argument unit's map from d to x is not monotone: the count is then
    /// over hulls, not exact (the bound is sound either way).
    pub exact_count: bool,
}

/// Phong's terminator band, outside the certified domain: exact `|L . N| <= e_ln`, where the
/// rounded `ln`'s sign may differ from the exact one's.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Terminator {
    /// The band's half-width, the front end's bound on `|ln - L . N|`.
    pub e_ln: f64,
    /// The light's angle from the horizon that the band spans, in degrees (`asin e_ln`).
    pub degrees: f64,
    /// What holds inside it: the output is in `[0, 2^w_out - 1]` and the ideal in `[0, 1]`,
    /// so the error is at most full scale, and full scale can be reached (the device culls
    /// a light the exact vectors have lit, with the viewer on the grazing mirror vector).
    pub bound_lsb: f64,
    pub reason: String,
}

/// The certificate of a design.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Certificate {
    /// The proven bound on `|out - (2^w_out - 1) cos^n(gamma)|`, in output LSBs, over every
    /// exponent.
    pub certified_max_err_lsb: f64,
    /// Part: every code against the ideal of its own value (output rounding inside).
    pub datapath_max_err_lsb: f64,
    /// Part: the most the front end's bound can move the ideal, over every code and n.
    pub input_rounding_lsb: f64,
    /// Part: the floor any rounded output has (half an LSB).
    pub output_rounding_lsb: f64,
    /// The front end's proven bound, and `e_in` in LSBs of the code.
    pub front: FrontBound,
    /// Phong: the terminator band left out of the domain, and why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terminator: Option<Terminator>,
    pub e_in_codes: f64,
    pub at: Worst,
    pub per_n: Vec<CertPerN>,
    pub bands: Vec<Band>,
    pub correctly_rounded: Rounded,
    /// The output is non-increasing in the angle over every code walked, for every n.
    pub monotone: bool,
    /// What was proven, in words.
    pub domain: Vec<String>,
    /// (code, n) pairs the walks evaluated.
    pub codes_walked: u64,
    pub threads: usize,
    pub elapsed_s: f64,
}

/// A sound upward margin on every figure for its f64 evaluation (powi's error at n = 4096
/// is below 1e-12 of full scale).
pub(super) const EVAL_SLACK_LSB: f64 = 1e-9;

/// Certifies `design`: every exponent (or the set's), every code, exactly.
pub fn certify(design: &Design, o: &CertifyOptions) -> crate::Result<Certificate> {
    let run = crate::runs::pool::in_pool(o.threads, || certify_in_pool(design, o))?;
    let mut c = run.value;
    c.threads = run.threads;
    c.elapsed_s = run.elapsed_s;
    Ok(c)
}

/// [`certify`] in the caller's rayon pool (a sweep's points run side by side in theirs),
/// without a progress bar.
pub fn certify_here(design: &Design) -> crate::Result<Certificate> {
    certify_in(design, &CertifyOptions::default())
}

/// [`certify`] with options in the caller's rayon pool (`threads` and `progress` unused).
pub fn certify_in(design: &Design, o: &CertifyOptions) -> crate::Result<Certificate> {
    let start = Instant::now();
    let o = CertifyOptions {
        progress: false,
        ..o.clone()
    };
    let mut c = certify_in_pool(design, &o)?;
    c.threads = rayon::current_num_threads();
    c.elapsed_s = start.elapsed().as_secs_f64();
    Ok(c)
}

fn certify_in_pool(d: &Design, o: &CertifyOptions) -> crate::Result<Certificate> {
    let fast = Fast::new(d);
    let fb = front::bound(d);
    let core = d.x_port().is_some();
    let full = d.fmt.full_scale();
    let listed = |n: u32| o.exponents.as_ref().is_none_or(|v| v.contains(&n));
    let codes: Vec<u32> = d
        .codes()
        .into_iter()
        .filter(|&c| listed(d.exp_of_code(c).unwrap_or(c)))
        .collect();
    let explog_ns: Vec<u32> = (1..=d.cfg.n_max).filter(|&n| listed(n)).collect();
    let none_served = codes.is_empty()
        || match d.back {
            Back::Paper(_) => false,
            Back::Explog(_) => explog_ns.is_empty(),
        };
    if none_served {
        return Err(crate::Error::Config(format!(
            "certify: none of the exponents {:?} is served by the design ({})",
            o.exponents.as_deref().unwrap_or(&[]),
            d.exponents_text()
        )));
    }
    let pb = crate::io::progress::bar(o.progress, codes.len() as u64, "exponents", false);
    let mut domain = Vec::new();
    let (walks, sp, exact_count) = if core {
        let sp = Space {
            lsb: crate::runs::verify::paper(d).fmt.x.lsb(),
            lo: -fb.e_in,
            hi: fb.e_in,
            v_min: 0.0,
            v_max: 2.0,
            top: crate::runs::verify::paper(d).fmt.x.max_raw(),
            angle: true,
            dp_lo: 0,
            dp_hi: crate::runs::verify::paper(d).fmt.x.max_raw(),
            full,
            slope: 0.0,
        };
        domain.push(format!(
            "core: every angle x in [0, 2) rounded to nearest to {} (|error| <= {:.3e}); every x code through the Horner stages for every n in {}",
            crate::runs::verify::paper(d).fmt.x,
            fb.e_in,
            d.exponents_text()
        ));
        (walk_core(d, &fast, &sp, &codes, &pb), sp, true)
    } else {
        let sp = vector_space(d, &fb, full);
        domain.push(vector_domain(d, &fb));
        match &d.back {
            Back::Explog(xl) => {
                let (l, e) = crate::runs::verify::composition_breaks(d, xl);
                let proven = l.is_none() && e.is_none();
                domain.push(format!(
                "explog: every d code from {} down, for every n in 1..={}, through the whole unit{}",
                sp.top,
                d.cfg.n_max,
                if proven {
                    "; below the first code whose output is 0 and whose reachable ideal is under 0.5 LSB the output stays 0 (L non-decreasing over every d code and 2^P over every P code: verify's check (b))"
                } else {
                    " down to code 1 (the composition is not monotone: no tail skipped)"
                }
            ));
                (
                    walk_explog(&fast, &sp, &explog_ns, proven, o.code_by_code, &pb),
                    sp,
                    true,
                )
            }
            Back::Paper(_) => {
                let (w, ok) = walk_paper_vectors(d, &fast, &sp, &codes, &pb);
                domain.push(format!(
                "{}: every d code in 1..={} through the argument unit, every x code through the Horner stages for every n in {}; d <= 0 gives 0 (back-facing)",
                d.cfg.arg,
                sp.top,
                d.exponents_text()
            ));
                (w, sp, ok)
            }
        }
    };
    pb.finish_and_clear();
    if let Some(v) = &o.exponents {
        domain.push(format!(
            "restricted to the listed exponents ({} of them, {}..={}): the bound holds for those n only",
            v.len(),
            v.iter().min().unwrap_or(&0),
            v.iter().max().unwrap_or(&0)
        ));
    }
    let ns: Vec<u32> = match d.back {
        Back::Paper(_) => codes
            .iter()
            .map(|&c| d.exp_of_code(c).unwrap_or(c))
            .collect(),
        Back::Explog(_) => explog_ns,
    };
    Ok(assemble(&fb, &sp, &ns, walks, exact_count, domain))
}

/// The cosine axis of the vector modes: code `k` is reached from `[k lsb + lo - e_in,
/// k lsb + hi + e_in]`, up to the largest code any unit input reaches.
fn vector_space(d: &Design, fb: &FrontBound, full: f64) -> Space {
    let lsb = d.fmt.d.lsb();
    let one = 1i64 << d.fmt.d.frac_bits;
    let lo = fb.lo - fb.e_in;
    let top = (((1.0 - lo) / lsb).floor() as i64).min(d.fmt.d.max_raw());
    Space {
        lsb,
        lo,
        hi: fb.hi + fb.e_in,
        v_min: -1.0,
        v_max: 1.0,
        top: top.max(one),
        angle: false,
        dp_lo: 1,
        dp_hi: one,
        full,
        slope: fb.e_slope,
    }
}

fn vector_domain(d: &Design, fb: &FrontBound) -> String {
    let what = match fb.e_ln {
        Some(e) => format!(
            "every triple of exact unit vectors N, L, V with |L.N| > {e:.4e} (L.N <= 0: the light behind the surface, output 0 and ideal 0; the terminator band |L.N| <= e_ln is outside, bounded only by full scale)"
        ),
        None => "every pair of exact unit vectors".into(),
    };
    let slope = if fb.e_slope > 0.0 {
        format!(
            " + {:.4e} sqrt(2 (1 - c)) (the distance form 1 - |N - H|^2 / 2)",
            fb.e_slope
        )
    } else {
        String::new()
    };
    format!(
        "{}: {what}, components rounded to nearest to {} by the source; the dot product's value is within {:.4e} ({:.2} codes of {}){slope} of the exact cosine c, by the bound of runs/certify/front.rs",
        d.cfg.model,
        d.fmt.vin,
        fb.e_in,
        fb.e_in / d.fmt.d.lsb(),
        d.fmt.d
    )
}

/// Core mode: every x code, runs in order of the angle.
fn walk_core(
    d: &Design,
    fast: &Fast,
    sp: &Space,
    codes: &[u32],
    pb: &indicatif::ProgressBar,
) -> Vec<NWalk> {
    let x_max = crate::runs::verify::paper(d).fmt.x.max_raw();
    codes
        .par_iter()
        .map(|&code| {
            let n = d.exp_of_code(code).unwrap_or(code);
            let mut buf = vec![0u16; (x_max + 1) as usize];
            fast.horner_codes(code, 0, &mut buf);
            let mut w = NWalk::default();
            for (x, &y) in buf.iter().enumerate() {
                w.push(sp, n, x as i64, x as i64, y as i64);
            }
            w.finish(sp, n);
            pb.inc(1);
            w
        })
        .collect()
}

/// The paper unit's vector modes: the argument unit's map from every reachable d code to
/// x once, then per n every x code's hull of d codes, in order of falling d.
fn walk_paper_vectors(
    d: &Design,
    fast: &Fast,
    sp: &Space,
    codes: &[u32],
    pb: &indicatif::ProgressBar,
) -> (Vec<NWalk>, bool) {
    let xs: Vec<i64> = (1..=sp.top)
        .into_par_iter()
        .map(|dc| fast.argument(dc).0)
        .collect();
    let contiguous = xs.windows(2).all(|w| w[1] <= w[0]);
    let hull = walk::x_hulls(d, &xs, 1);
    // suffix_top[x]: the largest d code whose x is x or more.
    let mut suffix_top = vec![i64::MIN; hull.len() + 1];
    for x in (0..hull.len()).rev() {
        suffix_top[x] = suffix_top[x + 1].max(hull[x].1);
    }
    let x_max = crate::runs::verify::paper(d).fmt.x.max_raw();
    let cosine = d.cfg.arg == ArgMode::Cosine;
    let walks = codes
        .par_iter()
        .map(|&code| {
            let n = d.exp_of_code(code).unwrap_or(code);
            // Past the cut the comparator forces 0 (clamp's `beyond`): scan to it.
            let x_hi = if cosine {
                crate::runs::verify::paper(d)
                    .rom
                    .read(code)
                    .x_cut
                    .min(x_max)
            } else {
                x_max
            };
            let mut buf = vec![0u16; (x_hi + 1) as usize];
            fast.horner_codes(code, 0, &mut buf);
            let mut w = NWalk::default();
            for (x, &(a, b, _)) in hull.iter().enumerate().take(buf.len()) {
                if a <= b {
                    w.push(sp, n, a, b, buf[x] as i64);
                }
            }
            // Past the scan every x gives 0: one run where the map is monotone (the d codes
            // left are then 1..=the largest of them), hull by hull where it is not.
            let from = buf.len().min(hull.len());
            if contiguous {
                if suffix_top[from] >= 1 {
                    w.push(sp, n, 1, suffix_top[from], 0);
                }
            } else {
                for &(a, b, _) in &hull[from..] {
                    if a <= b {
                        w.push(sp, n, a, b, 0);
                    }
                }
            }
            w.finish(sp, n);
            // d <= 0: back-facing, output 0 (the clamp's `back`).
            w.zero_tail(sp, n, 0, 0);
            pb.inc(1);
            w
        })
        .collect();
    (walks, contiguous)
}

/// The explog unit. Where the composition is proven monotone (`proven`: the output is
/// non-decreasing in `d` for every `n`), each exponent's runs of equal output are found by
/// binary search for the first `d` code of each output level (about `2^w_out log2(2^f_d)`
/// evaluations per exponent instead of every code: the same runs, so the same figures, as
/// the code-by-code walk, which `code_by_code` forces and tests/certify.rs compares).
/// Otherwise every d code from the top down, in blocks through the fast kernel.
fn walk_explog(
    fast: &Fast,
    sp: &Space,
    ns: &[u32],
    proven: bool,
    code_by_code: bool,
    pb: &indicatif::ProgressBar,
) -> Vec<NWalk> {
    if proven && !code_by_code {
        return ns
            .par_iter()
            .map(|&n| {
                let w = explog_levels(fast, sp, n);
                pb.inc(1);
                w
            })
            .collect();
    }
    const BLOCK: i64 = 4096;
    ns.par_iter()
        .map(|&n| {
            let mut buf = vec![0u16; BLOCK as usize];
            let mut w = NWalk::default();
            let mut hi = sp.top;
            let mut stopped = false;
            while hi >= 1 {
                let lo = (hi - BLOCK + 1).max(1);
                let len = (hi - lo + 1) as usize;
                fast.explog_codes(n, lo, &mut buf[..len]);
                for dc in (lo..=hi).rev() {
                    w.push(sp, n, dc, dc, buf[(dc - lo) as usize] as i64);
                }
                let reach = sp.ideal(sp.reach_hi(lo), n);
                if proven && buf[0] == 0 && reach < 0.5 {
                    w.finish(sp, n);
                    w.zero_tail(sp, n, 0, lo - 1);
                    stopped = true;
                    break;
                }
                hi = lo - 1;
            }
            if !stopped {
                w.finish(sp, n);
                w.zero_tail(sp, n, 0, 0);
            }
            pb.inc(1);
            w
        })
        .collect()
}

/// One exponent's runs by binary search over the output levels (the output is
/// non-decreasing in `d` on `1..=top`): the run of level `y` is `first(y)..first(y + 1)`.
fn explog_levels(fast: &Fast, sp: &Space, n: u32) -> NWalk {
    let out = |dc: i64| fast.explog_from_d(dc, n).out;
    // The first code in 1..=top whose output is at least y (top + 1 if none).
    let first = |y: i64| {
        let (mut lo, mut hi) = (1i64, sp.top + 1);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if out(mid) >= y {
                hi = mid
            } else {
                lo = mid + 1
            }
        }
        lo
    };
    let (y_bot, y_top) = (out(1), out(sp.top));
    let mut w = NWalk::default();
    let mut b = sp.top;
    for y in (y_bot + 1..=y_top).rev() {
        let a = first(y);
        if a <= b {
            w.push(sp, n, a, b, y);
            b = a - 1;
        }
    }
    if b >= 1 {
        w.push(sp, n, 1, b, y_bot);
    }
    w.finish(sp, n);
    // d <= 0: back-facing, output 0 (the clamp's `back`).
    w.zero_tail(sp, n, 0, 0);
    w
}
