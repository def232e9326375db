//! The error a requirement is judged by. Three figures per point, cheapest first:
//!
//! * the **screen**: the largest error of the bit-true model on the screening samples (the
//!   scene's, or a generated highlight workload), milliseconds. Every sample is an input the
//!   certificate covers, so the screen never exceeds the certified bound: a point whose
//!   screen misses the target is rejected without certifying it.
//! * the **probe** (when the bound is the certificate): the certificate over a few of the
//!   served exponents ([`Judge::probe`]: all of them up to 48, else the top 32 and a
//!   geometric spread, plus the four worst exponents of every full certificate computed). Each
//!   exponent's certified bound does not depend on the others, so the probe's maximum is a
//!   sound lower bound of the whole certificate, and it holds the input-rounding term (the
//!   front end's `e_in` through the ideal's slope at each probed n) that the samples miss:
//!   the search is steered and pruned by `max(screen, probe)`, tens of milliseconds.
//! * the **bound**: what the requirement is judged by, [`Bound`]. Against ideal it is the
//!   certificate (`runs::certify`, proven over every input and every served exponent, and
//!   only those); against the algorithm, or when the user asks for it (`--observed`), it is
//!   the screen itself, labelled [`Basis::Observed`]. The exponents where a certificate is
//!   largest join the probe, so the next lower bounds hold them exactly.
//!
//! ```text
//!   Design --screen(samples)----------> max |err| seen     (> target: rejected)
//!          --probe(certify, few n)-----> lower bound        (> target: rejected)
//!          --bound(certify, served n)--> certified bound (or the screen, labelled observed)
//!                                          \--its worst n join the probe
//! ```

use super::{Basis, Requirement, Serve};
use crate::device::config::ArgMode;
use crate::device::datapath::flag;
use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::{Sample, Workload};
use crate::models::fast::Fast;
use crate::models::ideal::ideal;
use crate::runs::certify::{Certificate, CertifyOptions, certify, certify_in};
use crate::runs::metrics::Acc;
use crate::runs::sweep::{Against, errors};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Samples of a generated workload when the requirement gives no scene.
pub const SCREEN_SAMPLES: u64 = 20_000;

/// The figure a point is judged by, and how it was obtained.
pub type Bound = dyn Fn(&Design, &[u32]) -> crate::Result<(f64, Basis)> + Sync;

/// The samples of one argument mode, ROM kind (a set or not) and `n_max`.
type SampleKey = (ArgMode, bool, u32);

/// Exponents the probe starts from when the requirement serves more: the top
/// [`PROBE_TOP`] and a geometric spread.
const PROBE_START: usize = 48;
const PROBE_TOP: usize = 32;
/// The exponents of a full certificate's largest per-n bounds that join the probe.
const PROBE_JOIN: usize = 4;

/// The judge of one requirement: the samples (per argument mode and ROM kind, loaded
/// once each), the bound, and the probe's exponents.
pub struct Judge {
    source: SampleSource,
    against: Against,
    served: Vec<u32>,
    /// `None`: the bound is the certificate over the served exponents (with the probe).
    bound: Option<Box<Bound>>,
    /// The probe's exponents and their version (bumped when one joins).
    probe: Mutex<(u64, Vec<u32>)>,
    samples: Mutex<HashMap<SampleKey, Arc<Screen>>>,
}

/// The screening samples of one key, and each one's ideal `cos^n`: it depends on the sample
/// alone, so it is computed once, not once a point.
struct Screen {
    samples: Vec<Sample>,
    ideal: Vec<f64>,
}

/// The probe's first exponents: every served one up to [`PROBE_START`], else the top
/// [`PROBE_TOP`] (the input-rounding term grows with n) and a geometric spread from the
/// lowest.
pub fn probe_start(served: &[u32]) -> Vec<u32> {
    if served.len() <= PROBE_START {
        return served.to_vec();
    }
    let mut v: Vec<u32> = served[served.len() - PROBE_TOP..].to_vec();
    let m = PROBE_START - PROBE_TOP;
    for k in 0..m {
        // Index k of m along the served list, spaced geometrically in position.
        let f = (served.len() as f64).powf(k as f64 / (m - 1) as f64) - 1.0;
        v.push(served[(f as usize).min(served.len() - 1)]);
    }
    v.sort_unstable();
    v.dedup();
    v
}

impl Judge {
    /// The requirement's judge: its scene's samples (or a generated workload), and the
    /// certificate against ideal unless `observed` is asked for.
    pub fn new(r: &Requirement) -> Judge {
        let source = match &r.inputs {
            Some(p) => SampleSource::Csv {
                path: p.clone(),
                count: None,
                any_n: false,
            },
            None => SampleSource::Generated {
                workload: Workload::Random,
                count: SCREEN_SAMPLES,
                seed: 1,
            },
        };
        if r.observed || r.against == Against::Algorithm {
            Judge::with(
                source,
                r.against,
                &r.serve,
                Box::new(|_, _| Ok((f64::NAN, Basis::Observed))),
            )
        } else {
            Judge::certifying(source, r.against, &r.serve)
        }
    }

    /// Whether the bound is the certificate (seconds a point: the search then runs on the
    /// screen and the probe, and certifies the points it ends at).
    pub fn costly(&self) -> bool {
        self.bound.is_none()
    }

    /// A judge with its own samples and bound (tests).
    pub fn with(source: SampleSource, against: Against, serve: &Serve, bound: Box<Bound>) -> Judge {
        let mut j = Judge::certifying(source, against, serve);
        j.bound = Some(bound);
        j
    }

    /// A judge with its own samples, judging by the certificate over the served exponents.
    pub fn certifying(source: SampleSource, against: Against, serve: &Serve) -> Judge {
        let served = serve.exponents();
        Judge {
            source,
            against,
            probe: Mutex::new((0, probe_start(&served))),
            served,
            bound: None,
            samples: Mutex::new(HashMap::new()),
        }
    }

    /// The probe's version (it changes when an exponent joins) and exponents.
    pub fn probe(&self) -> (u64, Vec<u32>) {
        self.probe.lock().expect("not poisoned").clone()
    }

    /// The certificate over the probe's exponents: a sound lower bound of the certified
    /// bound over the served ones (the largest of a subset of the same per-n bounds), and
    /// the probe's version it was computed with. In the caller's thread pool, as a sweep's
    /// points are: a probe is small.
    pub fn lower(&self, d: &Design) -> crate::Result<(f64, u64)> {
        let (version, ns) = self.probe();
        let c = certify_in(
            d,
            &CertifyOptions {
                exponents: Some(ns.clone()),
                ..CertifyOptions::default()
            },
        )?;
        Ok((served_bound(&c, &ns), version))
    }

    fn samples_for(&self, d: &Design) -> crate::Result<Arc<Screen>> {
        let key = (d.cfg.arg, d.cfg.n_set.is_some(), d.cfg.n_max);
        if let Some(s) = self.samples.lock().expect("not poisoned").get(&key) {
            return Ok(s.clone());
        }
        let samples =
            self.source
                .load_set(d.cfg.model, d.cfg.arg, d.cfg.n_max, d.cfg.n_set.as_deref())?;
        let ideal = samples.iter().map(ideal).collect();
        let s = Arc::new(Screen { samples, ideal });
        self.samples
            .lock()
            .expect("not poisoned")
            .insert(key, s.clone());
        Ok(s)
    }

    /// The largest error on the screening samples, against the requirement's reference.
    /// Against ideal, the figure `runs::sweep::errors` gives as `max_abs_err_lsb` (its
    /// `|out - ideal * full|` over the samples whose n the unit holds), with the outputs
    /// from the fast model (bit-exact with `Design::eval`, tests/fast.rs), the ideal
    /// computed once, and the samples split over the pool: a maximum does not depend on
    /// the order. tests/design.rs checks it against `errors` to the bit.
    pub fn screen(&self, d: &Design) -> crate::Result<f64> {
        let s = self.samples_for(d)?;
        Ok(match self.against {
            Against::Ideal => max_vs_ideal(d, &s.samples, &s.ideal),
            Against::Algorithm => errors(d, &s.samples).max_err_vs_algorithm_lsb,
        })
    }

    /// The figure the requirement is judged by (`screen` already known). A certificate's
    /// worst exponents join the probe.
    pub fn bound(&self, d: &Design, screen: f64) -> crate::Result<(f64, Basis)> {
        let (b, basis) = match &self.bound {
            Some(f) => f(d, &self.served)?,
            None => {
                let c = certify(d, &self.options())?;
                // The exponents of its largest per-n bounds (the worst first).
                let mut worst: Vec<(f64, u32)> = c
                    .per_n
                    .iter()
                    .map(|p| (p.certified_max_err_lsb, p.n))
                    .collect();
                worst.sort_by(|a, b| b.0.total_cmp(&a.0));
                let mut p = self.probe.lock().expect("not poisoned");
                let mut grew = false;
                for &(_, n) in worst.iter().take(PROBE_JOIN) {
                    if !p.1.contains(&n) {
                        p.1.push(n);
                        grew = true;
                    }
                }
                if grew {
                    p.1.sort_unstable();
                    p.0 += 1;
                }
                (served_bound(&c, &self.served), Basis::Certified)
            }
        };
        Ok(match basis {
            Basis::Observed => (screen, Basis::Observed),
            Basis::Certified => (b, Basis::Certified),
        })
    }

    /// The certificate's options: the served exponents only.
    fn options(&self) -> CertifyOptions {
        CertifyOptions {
            exponents: Some(self.served.clone()),
            ..CertifyOptions::default()
        }
    }

    pub fn samples_source(&self) -> &SampleSource {
        &self.source
    }
}

/// `max |out - ideal * full|` over the samples whose n the unit holds (0 with none).
fn max_vs_ideal(d: &Design, samples: &[Sample], ideal: &[f64]) -> f64 {
    const CHUNK: usize = 1024;
    let fast = Fast::new(d);
    let full = d.fmt.full_scale();
    samples
        .par_chunks(CHUNK)
        .zip(ideal.par_chunks(CHUNK))
        .map(|(s, id)| {
            let mut acc = Acc::default();
            for (s, &id) in s.iter().zip(id) {
                let o = fast.eval(&d.quantize_input(s));
                if o.flags & flag::N_BAD == 0 {
                    acc.add(o.out as f64 - id * full);
                }
            }
            acc.max()
        })
        .reduce(|| 0.0, f64::max)
}

fn served_bound(c: &Certificate, served: &[u32]) -> f64 {
    let set: std::collections::HashSet<u32> = served.iter().copied().collect();
    c.per_n
        .iter()
        .filter(|p| set.contains(&p.n))
        .map(|p| p.certified_max_err_lsb)
        .reduce(f64::max)
        .unwrap_or(c.certified_max_err_lsb)
}

/// The certificate of `d` as JSON, for design.json, with the bound over the served
/// exponents beside it.
pub fn certificate_json(d: &Design, served: &[u32]) -> crate::Result<Option<serde_json::Value>> {
    let c = certify(d, &CertifyOptions::default())?;
    let mut v = serde_json::to_value(&c).expect("a certificate serialises");
    if let Some(o) = v.as_object_mut() {
        o.insert(
            "served_max_err_lsb".into(),
            serde_json::json!(served_bound(&c, served)),
        );
        // The per-n rows of an explog certificate run to n_max: keep the served ones.
        if let Some(rows) = o.get_mut("per_n").and_then(|r| r.as_array_mut()) {
            rows.retain(|r| {
                r["n"]
                    .as_u64()
                    .is_some_and(|n| served.contains(&(n as u32)))
            });
        }
    }
    Ok(Some(v))
}
