//! The error a requirement is judged by. Two figures per point:
//!
//! * the **screen**: the largest error of the bit-true model on the screening samples (the
//!   scene's, or a generated highlight workload), cheap (milliseconds). Every sample is an
//!   input the certificate covers, so the screen never exceeds the certified bound: a point
//!   whose screen misses the target is rejected without certifying it.
//! * the **bound**: what the requirement is judged by, [`Bound`]. Against ideal it is the
//!   certificate (`runs::certify`, proven over every input and every served exponent);
//!   against the algorithm, or when the user asks for it (`--observed`), it is the screen
//!   itself, labelled [`Basis::Observed`].
//!
//! ```text
//!   Design --screen(samples)--> max |err| seen --(> target: rejected)
//!                   \--bound--> certified bound (or the screen, labelled observed)
//! ```

use super::{Basis, Requirement, Serve};
use crate::device::config::ArgMode;
use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::{Sample, Workload};
use crate::runs::certify::{Certificate, CertifyOptions, certify};
use crate::runs::sweep::{Against, errors};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Samples of a generated workload when the requirement gives no scene.
pub const SCREEN_SAMPLES: u64 = 20_000;

/// The figure a point is judged by, and how it was obtained.
pub type Bound = dyn Fn(&Design, &[u32]) -> crate::Result<(f64, Basis)> + Sync;

/// The samples of one argument mode, ROM kind (a set or not) and `n_max`.
type SampleKey = (ArgMode, bool, u32);

/// The judge of one requirement: the samples (per argument mode and ROM kind, loaded
/// once each) and the bound.
pub struct Judge {
    source: SampleSource,
    against: Against,
    served: Vec<u32>,
    bound: Box<Bound>,
    /// Whether the bound costs more than a screen (the certificate).
    costly: bool,
    samples: Mutex<HashMap<SampleKey, Arc<Vec<Sample>>>>,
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
        let bound: Box<Bound> = if r.observed || r.against == Against::Algorithm {
            Box::new(|_, _| Ok((f64::NAN, Basis::Observed)))
        } else {
            Box::new(certified)
        };
        let mut j = Judge::with(source, r.against, &r.serve, bound);
        j.costly = !(r.observed || r.against == Against::Algorithm);
        j
    }

    /// Whether the bound costs more than a screen (the search then runs on the screen).
    pub fn costly(&self) -> bool {
        self.costly
    }

    /// A judge with its own samples and bound (tests).
    pub fn with(source: SampleSource, against: Against, serve: &Serve, bound: Box<Bound>) -> Judge {
        Judge {
            source,
            against,
            served: serve.exponents(),
            bound,
            costly: false,
            samples: Mutex::new(HashMap::new()),
        }
    }

    fn samples_for(&self, d: &Design) -> crate::Result<Arc<Vec<Sample>>> {
        let key = (d.cfg.arg, d.cfg.n_set.is_some(), d.cfg.n_max);
        if let Some(s) = self.samples.lock().expect("not poisoned").get(&key) {
            return Ok(s.clone());
        }
        let s = Arc::new(self.source.load_set(
            d.cfg.model,
            d.cfg.arg,
            d.cfg.n_max,
            d.cfg.n_set.as_deref(),
        )?);
        self.samples
            .lock()
            .expect("not poisoned")
            .insert(key, s.clone());
        Ok(s)
    }

    /// The largest error on the screening samples, against the requirement's reference.
    pub fn screen(&self, d: &Design) -> crate::Result<f64> {
        let s = self.samples_for(d)?;
        let e = errors(d, &s);
        Ok(match self.against {
            Against::Ideal => e.max_abs_err_lsb,
            Against::Algorithm => e.max_err_vs_algorithm_lsb,
        })
    }

    /// The figure the requirement is judged by (`screen` already known).
    pub fn bound(&self, d: &Design, screen: f64) -> crate::Result<(f64, Basis)> {
        let (b, basis) = (self.bound)(d, &self.served)?;
        Ok(match basis {
            Basis::Observed => (screen, Basis::Observed),
            Basis::Certified => (b, Basis::Certified),
        })
    }

    pub fn samples_source(&self) -> &SampleSource {
        &self.source
    }
}

/// The certified bound over the served exponents (`runs::certify`): the largest of the
/// certificate's per-n bounds over them (an explog certificate covers every n up to its
/// `n_max`; the served ones are what the requirement asks about).
pub fn certified(d: &Design, served: &[u32]) -> crate::Result<(f64, Basis)> {
    let c = certify(d, &CertifyOptions::default())?;
    Ok((served_bound(&c, served), Basis::Certified))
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
