//! The certificate put together from the walks of every exponent: each exponent's bound
//! and parts (the input-rounding part from the width of a code's reachable interval), the
//! overall bound with the code where it is reached, the n bands, the correctly rounded
//! count, and Phong's terminator band reported apart.
//!
//! ```text
//!   NWalk per n (walk.rs) + FrontBound (front.rs) --> CertPerN per n --> Band per n range
//!                                                 \-> Certificate (max over n, parts, counts)
//! ```

use super::front::FrontBound;
use super::walk::{NWalk, Space, Worst};
use super::{Band, CertPerN, Certificate, EVAL_SLACK_LSB, Rounded, Terminator};

/// The input-rounding part at exponent `n`: the most `FS |g(v') - g(v)|` can be for `v'`
/// within a code's reachable interval of `v`. Vector modes: `g = max(c, 0)^n` is convex,
/// so the worst is at the top, `FS (1 - (1 - w)^n)`. Core mode: at most `FS w max|g'|`.
/// With a slope (the distance form), `w` grows as `c` leaves the top: the largest of
/// `FS (c^n - (c - w(c))^n)` over 4 096 values of `c` spaced geometrically below 1 (a
/// reported part, evaluated rather than bounded: the certified bound is the walk's).
fn input_part(sp: &Space, n: u32) -> f64 {
    let w = sp.hi.max(-sp.lo);
    if sp.slope > 0.0 && !sp.angle {
        let g = |c: f64| c.max(0.0).powi(n as i32);
        return (0..4096)
            .map(|k| {
                let c = 1.0 - (-(k as f64) / 128.0).exp2();
                let wc = w + sp.slope * (2.0 * (1.0 - c)).sqrt();
                sp.full * (g(c) - g(c - wc))
            })
            .fold(0.0, f64::max);
    }
    if sp.angle {
        let nf = n as f64;
        let slope = if n == 1 {
            1.0
        } else {
            let x = (1.0 / (nf - 1.0).sqrt()).atan();
            nf * x.cos().powi(n as i32 - 1) * x.sin()
        };
        sp.full * w * slope
    } else {
        sp.full * (1.0 - (1.0 - w).powi(n as i32))
    }
}

/// The terminator band of a phong design whose `ln` is good to `e_ln`.
fn terminator(e_ln: f64, full: f64) -> Terminator {
    Terminator {
        e_ln,
        degrees: e_ln.min(1.0).asin().to_degrees(),
        bound_lsb: full,
        reason: "the light's side is decided on the rounded L.N: within e_ln of the horizon it may be culled while the exact vectors light the surface (the ideal up to 1 where V lies on the grazing R) or lit while they do not; the error there is bounded only by full scale".into(),
    }
}

const BANDS: [(u32, u32); 4] = [(1, 31), (32, 63), (64, 255), (256, u32::MAX)];

pub(super) fn assemble(
    fb: &FrontBound,
    sp: &Space,
    ns: &[u32],
    walks: Vec<NWalk>,
    exact_count: bool,
    domain: Vec<String>,
) -> Certificate {
    let mut per_n = Vec::with_capacity(walks.len());
    let mut r = Rounded {
        exact_count,
        ..Rounded::default()
    };
    let (mut at, mut dp, mut inp, mut walked, mut monotone) =
        (Worst::default(), 0f64, 0f64, 0, true);
    for (w, &n) in walks.iter().zip(ns) {
        let ip = input_part(sp, n) + EVAL_SLACK_LSB;
        per_n.push(CertPerN {
            n,
            certified_max_err_lsb: w.cert.err_lsb + EVAL_SLACK_LSB,
            datapath_max_err_lsb: w.dp.err_lsb + EVAL_SLACK_LSB,
            input_rounding_lsb: ip,
            at: w.cert,
        });
        if w.cert.err_lsb > at.err_lsb {
            at = w.cert;
        }
        dp = dp.max(w.dp.err_lsb);
        inp = inp.max(ip);
        walked += w.codes;
        monotone &= !w.rises;
        r.pairs += w.pairs;
        r.exact += w.exact;
        r.highlight_pairs += w.pairs - w.zero_exact;
        r.highlight_exact += w.exact - w.zero_exact;
    }
    r.share = r.exact as f64 / r.pairs.max(1) as f64;
    r.highlight_share = r.highlight_exact as f64 / r.highlight_pairs.max(1) as f64;
    let bands = BANDS
        .iter()
        .filter_map(|&(lo, hi)| {
            let inb: Vec<&CertPerN> = per_n.iter().filter(|p| p.n >= lo && p.n <= hi).collect();
            let worst = inb
                .iter()
                .max_by(|a, b| a.certified_max_err_lsb.total_cmp(&b.certified_max_err_lsb))?;
            Some(Band {
                n_lo: lo,
                n_hi: hi.min(inb.last().map_or(lo, |p| p.n)),
                certified_max_err_lsb: worst.certified_max_err_lsb,
                datapath_max_err_lsb: inb
                    .iter()
                    .map(|p| p.datapath_max_err_lsb)
                    .fold(0.0, f64::max),
                n_at: worst.n,
            })
        })
        .collect();
    Certificate {
        certified_max_err_lsb: at.err_lsb + EVAL_SLACK_LSB,
        datapath_max_err_lsb: dp + EVAL_SLACK_LSB,
        input_rounding_lsb: inp,
        output_rounding_lsb: 0.5,
        front: *fb,
        terminator: fb.e_ln.map(|e| terminator(e, sp.full)),
        e_in_codes: fb.e_in / sp.lsb,
        at,
        per_n,
        bands,
        correctly_rounded: r,
        monotone,
        domain,
        codes_walked: walked,
        threads: 0,
        elapsed_s: 0.0,
    }
}
