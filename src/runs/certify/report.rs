//! The certificate for people (a table) and the observed maximum printed beside it: the
//! largest error a sampled workload (the random workload and the hard cases, the unit
//! vectors among them: the bound's domain) actually shows.

use super::Certificate;
use crate::device::design::Design;
use crate::inputs::workload::{Generator, Sample, Workload};
use crate::models::fast::Fast;
use crate::models::ideal;

/// The largest error seen on a workload, and where.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Observed {
    pub workload: String,
    pub seed: u64,
    pub samples: u64,
    pub max_abs_err_lsb: f64,
    /// The exponent of the worst sample, and its error against its own n's bound.
    pub n_at: u32,
    /// Samples past their exponent's certified bound: 0, or the proof is wrong.
    pub past_bound: u64,
}

fn is_unit(v: &[f64; 3]) -> bool {
    ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - 1.0).abs() < 1e-12
}

/// In the bound's domain: unit vectors (the hard cases also hold zero and not-quite-unit
/// vectors) and an exponent of the design's table, and in phong the light outside the
/// terminator band ([`in_terminator`]); core mode: any angle in `[0, 2)`.
pub fn in_domain(d: &Design, s: &Sample) -> bool {
    d.word_index(s.exp()).is_some()
        && match s {
            Sample::Blinn { n, h, .. } => is_unit(n) && is_unit(h),
            Sample::Phong { n, l, v, .. } => {
                is_unit(n) && is_unit(l) && is_unit(v) && !in_terminator(d, s)
            }
            Sample::Core { x, .. } => (0.0..2.0).contains(x),
        }
}

/// A phong sample whose exact `|L . N|` lies within the front end's `e_ln` of 0: the light's
/// side may be decided either way (`Certificate::terminator`).
pub fn in_terminator(d: &Design, s: &Sample) -> bool {
    match (s, super::front_bound(d).e_ln) {
        (Sample::Phong { n, l, .. }, Some(e)) => {
            ideal::light_cos(n, l).is_some_and(|c| c.abs() <= e)
        }
        _ => false,
    }
}

/// `count` samples of the random workload (seed `seed`) and the hard list, those in the
/// domain, through the fast model against ideal `cos^n`.
pub fn observe(d: &Design, c: &Certificate, count: usize, seed: u64) -> Observed {
    let (model, arg, n_max) = (d.cfg.model, d.cfg.arg, d.cfg.n_max);
    // Each sample against its exponent's bound; a certificate over listed exponents
    // (`CertifyOptions::exponents`) is observed on those only.
    let bound_of: std::collections::HashMap<u32, f64> = c
        .per_n
        .iter()
        .map(|p| (p.n, p.certified_max_err_lsb))
        .collect();
    let listed = |s: &Sample| bound_of.contains_key(&s.exp());
    let mut samples: Vec<Sample> = Generator::new(Workload::Random, model, arg, n_max, seed)
        .with_set(d.cfg.n_set.clone())
        .take(count)
        .filter(|s| in_domain(d, s) && listed(s))
        .collect();
    let hard = crate::inputs::workload::hard_cases(model, arg, n_max);
    samples.extend(hard.into_iter().filter(|s| in_domain(d, s) && listed(s)));
    let fast = Fast::new(d);
    let inputs: Vec<_> = samples.iter().map(|s| d.quantize_input(s)).collect();
    let mut out = vec![0u16; inputs.len()];
    fast.eval_codes(&inputs, &mut out);
    let full = d.fmt.full_scale();
    let mut o = Observed {
        workload: if c.terminator.is_some() {
            "random + hard (unit vectors, outside the terminator band)".into()
        } else {
            "random + hard (unit vectors)".into()
        },
        seed,
        samples: samples.len() as u64,
        ..Observed::default()
    };
    for (s, &y) in samples.iter().zip(&out) {
        let e = (y as f64 - ideal::ideal(s) * full).abs();
        if bound_of.get(&s.exp()).is_some_and(|&b| e > b) {
            o.past_bound += 1;
        }
        if e > o.max_abs_err_lsb {
            o.max_abs_err_lsb = e;
            o.n_at = s.exp();
        }
    }
    o
}

/// The certificate as a table: the bound, its parts, per band, where reached, the
/// correctly rounded share, and the observed maximum beside it when given.
pub fn summary(c: &Certificate, observed: Option<&Observed>) -> String {
    let mut s = String::from("certified error bound (docs/design.md section 8c)\n");
    for line in &c.domain {
        s += &format!("  {line}\n");
    }
    s += &format!(
        "certified max |error| vs ideal cos^n: {:.4} LSB (n = {}, code {}, exact value {:.9}: out {} against {:.4})\n",
        c.certified_max_err_lsb, c.at.n, c.at.code, c.at.value, c.at.out, c.at.ideal_lsb
    );
    if let Some(t) = &c.terminator {
        s += &format!(
            "  outside the bound: the terminator band |L.N| <= {:.3e} (the light within {:.2e} degrees of the horizon), where the light's side may be decided either way: error up to full scale ({:.0} LSB)\n",
            t.e_ln, t.degrees, t.bound_lsb
        );
    }
    s += &format!(
        "  parts: datapath {:.4} (every code against the ideal of its own value), input rounding {:.4} (e_in = {:.3e}, {:.2} codes), output rounding {:.1}\n",
        c.datapath_max_err_lsb,
        c.input_rounding_lsb,
        c.front.e_in,
        c.e_in_codes,
        c.output_rounding_lsb
    );
    if let Some(o) = observed {
        s += &format!(
            "observed max |error|: {:.4} LSB (n = {}) over {} samples ({}, seed {}); {} past their bound\n",
            o.max_abs_err_lsb, o.n_at, o.samples, o.workload, o.seed, o.past_bound
        );
    }
    s += "  n band        certified  datapath  at n\n";
    for b in &c.bands {
        s += &format!(
            "  {:>4}..={:<4}   {:>9.4} {:>9.4}  {}\n",
            b.n_lo, b.n_hi, b.certified_max_err_lsb, b.datapath_max_err_lsb, b.n_at
        );
    }
    let r = &c.correctly_rounded;
    s += &format!(
        "correctly rounded (code, n) pairs: {:.4} % of {} ({:.4} % of the {} in the highlight, where the output or the rounded ideal is not 0){}\n",
        100.0 * r.share,
        r.pairs,
        100.0 * r.highlight_share,
        r.highlight_pairs,
        if r.exact_count {
            ""
        } else {
            " (over hulls: the argument map is not monotone)"
        }
    );
    s += &format!(
        "monotone over every code walked: {}; {} (code, n) pairs covered in {:.2} s on {} threads\n",
        c.monotone, c.codes_walked, c.elapsed_s, c.threads
    );
    s
}
