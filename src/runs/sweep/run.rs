//! The run of a sweep: the error figures of one design on the samples, every point of the
//! grid (or of a shard) built and evaluated in parallel, the Pareto front and the target
//! (`finish`), and the merge of shard results.

use super::spec::{Against, Spec, config_of, grid_len, grid_point};
use super::{
    Errors, FORMAT, Point, Result, SKIPPED_KEPT, Skipped, SweepError, SweepResult, Target,
};
use crate::device::config::{ArgMode, FrontEnd};
use crate::device::datapath::flag;
use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::Sample;
use crate::io::interrupt;
use crate::models::estimate::estimate;
use crate::runs::metrics::Acc;
use crate::runs::sim::sample_err;
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

/// The error figures of `d` on `samples` from the bit-true model.
pub fn errors(d: &Design, samples: &[Sample]) -> Errors {
    let mut e = Errors::default();
    let full = d.fmt.full_scale();
    let (mut vs_ideal, mut quant, mut approx) = (Acc::default(), Acc::default(), Acc::default());
    for s in samples {
        let tok = d.eval(&d.quantize_input(s));
        e.saturations += tok.events.saturations as u64;
        e.wraps += tok.events.wraps as u64;
        e.samples_with_overflow += tok.events.any() as u64;
        if tok.flags & flag::N_BAD != 0 {
            e.n_out_of_range += 1;
            continue;
        }
        let se = sample_err(d, s, tok.out, tok.flags);
        e.samples += 1;
        // Against the algorithm: the widths' error alone; a crossing of the cut is the cut's
        // step (see `sim::Report::cut_crossing`), counted apart.
        let ei = se.vs_ideal.abs();
        vs_ideal.add(ei);
        match se.widths_err() {
            Some(q) => {
                quant.add(q);
            }
            None => e.cut_crossings += 1,
        }
        approx.add(se.approx);
        if se.ideal >= 0.5 {
            e.epicentre_samples += 1;
            e.max_abs_err_epicentre_lsb = e.max_abs_err_epicentre_lsb.max(ei);
            let rel = (tok.out as f64 / full - se.ideal).abs() / se.ideal;
            e.max_rel_err_epicentre = e.max_rel_err_epicentre.max(rel);
        }
    }
    e.max_abs_err_lsb = vs_ideal.max();
    e.mean_abs_err_lsb = vs_ideal.mean();
    e.max_err_vs_algorithm_lsb = quant.max();
    e.mean_err_vs_algorithm_lsb = quant.mean();
    e.max_approx_err_lsb = approx.max();
    e
}

/// A grid point with its design (or why it has none).
type Built = (
    usize,
    BTreeMap<String, String>,
    std::result::Result<Design, String>,
);

/// The samples for one (front end, argument mode, n_max): generated or read.
type SampleKey = (FrontEnd, ArgMode, u32, Option<Vec<u32>>);

fn load_samples(src: &SampleSource, key: SampleKey) -> Result<Vec<Sample>> {
    let (model, arg, n_max, set) = key;
    Ok(src.load_set(model, arg, n_max, set.as_deref())?)
}

/// Sample sets kept between chunks: each is up to `--count` samples, and a sweep over
/// `n_max` has one per value, so only a few stay in memory (those of the chunk at hand, at
/// least); one swept outermost is loaded once per value, as before.
const SAMPLE_SETS_KEPT: usize = 8;

/// Runs the sweep (its shard, if any). `progress` is called once per finished point.
///
/// The points are made from their index, a chunk at a time, and each chunk is built and
/// evaluated in parallel before the next is made: memory holds one chunk's designs, the
/// valid points' figures and at most [`SKIPPED_KEPT`] invalid ones, whatever the grid's size.
/// An interrupt ([`crate::io::interrupt`]) stops the run between points.
pub fn run(
    spec: &Spec,
    against: Against,
    target_lsb: Option<f64>,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let start = std::time::Instant::now();
    let total = grid_len(&spec.params);
    if total == 0 {
        return Err(SweepError::Empty);
    }
    let mut mine = (0..total).filter(|i| match spec.shard {
        Some((k, n)) => i % n as u64 == k as u64 - 1,
        None => true,
    });
    // A few points per thread: enough to keep every core busy, few enough that an interrupt
    // is seen within a point or two.
    let chunk = 4 * rayon::current_num_threads().max(1);
    let mut samples: HashMap<SampleKey, Arc<Vec<Sample>>> = HashMap::new();
    let mut points = Vec::new();
    let mut skipped = Vec::new();
    let mut invalid = 0usize;
    loop {
        let indices: Vec<u64> = mine.by_ref().take(chunk).collect();
        if indices.is_empty() {
            break;
        }
        interrupt::check()?;
        // Designs first (each builds its coefficient table), then the samples they need.
        let built: Vec<Built> = indices
            .into_par_iter()
            .map(|i| {
                let v = grid_point(&spec.params, i);
                let d = if interrupt::interrupted() {
                    Err("interrupted".to_string())
                } else {
                    Design::new(&config_of(spec, &v)).map_err(|e| e.to_string())
                };
                if d.is_err() {
                    progress();
                }
                (i as usize, v, d)
            })
            .collect();
        interrupt::check()?;
        let mut keys: Vec<SampleKey> = built
            .iter()
            .filter_map(|(_, _, d)| d.as_ref().ok())
            .map(|d| (d.cfg.model, d.cfg.arg, d.cfg.n_max, d.cfg.n_set.clone()))
            .collect();
        keys.sort_by_key(|k| (k.0 as u8, k.1 as u8, k.2));
        keys.dedup();
        if samples.len() + keys.len() > SAMPLE_SETS_KEPT {
            samples.retain(|k, _| keys.contains(k));
        }
        for k in keys {
            if let std::collections::hash_map::Entry::Vacant(e) = samples.entry(k.clone()) {
                e.insert(Arc::new(load_samples(&spec.samples, k)?));
            }
        }

        let evaluated: Vec<std::result::Result<Point, Skipped>> = built
            .into_par_iter()
            .map(|(index, values, d)| match d {
                Err(reason) => Err(Skipped {
                    index,
                    values,
                    reason,
                }),
                Ok(d) => {
                    let s = &samples[&(d.cfg.model, d.cfg.arg, d.cfg.n_max, d.cfg.n_set.clone())];
                    let errors = errors(&d, s);
                    // In this pool, beside the other points (no pool of its own).
                    let certified = spec
                        .certified
                        .then(|| {
                            crate::runs::certify::certify_here(&d).map(|c| c.certified_max_err_lsb)
                        })
                        .transpose()
                        .map_err(|e| Skipped {
                            index,
                            values: values.clone(),
                            reason: format!("certify: {e}"),
                        })?;
                    // The point's own part (a swept `part`), the base's otherwise.
                    let est = estimate(&d, d.cfg.part());
                    progress();
                    Ok(Point {
                        index,
                        values,
                        config: d.cfg.clone(),
                        errors,
                        ge: est.ge,
                        lut4: est.ice40.lut4,
                        carry: est.ice40.carry,
                        dff: est.ice40.dff,
                        bram: est.ice40.bram,
                        fmax_mhz: est.fmax_mhz,
                        latency_cycles: est.latency_cycles,
                        initiation_interval: est.initiation_interval,
                        fits: est.fits,
                        pareto: false,
                        certified_max_err_lsb: certified,
                    })
                }
            })
            .collect();
        // A point skipped because of the interrupt is no invalid point: stop here.
        interrupt::check()?;
        for r in evaluated {
            match r {
                Ok(p) => points.push(p),
                Err(s) => {
                    invalid += 1;
                    if skipped.len() < SKIPPED_KEPT {
                        skipped.push(s);
                    }
                }
            }
        }
    }
    if points.is_empty() && invalid > 0 {
        return Err(SweepError::AllInvalid(invalid, skipped[0].reason.clone()));
    }
    let mut res = SweepResult {
        format: FORMAT.into(),
        spec: spec.clone(),
        total_points: total as usize,
        shards: match spec.shard {
            Some((k, _)) => vec![k],
            None => vec![1],
        },
        against,
        points,
        skipped,
        skipped_total: invalid,
        target: None,
        elapsed_s: 0.0,
    };
    finish(&mut res, against, target_lsb);
    res.elapsed_s = start.elapsed().as_secs_f64();
    Ok(res)
}

/// Marks the Pareto front and answers the target (after a run or a merge).
pub fn finish(r: &mut SweepResult, against: Against, target_lsb: Option<f64>) {
    r.against = against;
    r.points.sort_by_key(|p| p.index);
    r.skipped.sort_by_key(|s| s.index);
    mark_pareto(&mut r.points, against);
    r.target = target_lsb.map(|lsb| {
        let found = r
            .points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.max_err(against) <= lsb)
            .min_by(|(_, a), (_, b)| {
                a.ge.total_cmp(&b.ge)
                    .then(a.max_err(against).total_cmp(&b.max_err(against)))
            })
            .map(|(i, _)| i);
        Target {
            lsb,
            against,
            found,
            best_err_lsb: if found.is_none() {
                r.points.iter().map(|p| p.max_err(against)).reduce(f64::min)
            } else {
                None
            },
        }
    });
}

/// A point is Pareto-optimal when no other is at most as large and at most as wrong, and
/// strictly better in one of the two.
pub fn mark_pareto(points: &mut [Point], against: Against) {
    let keys: Vec<(f64, f64)> = points.iter().map(|p| (p.ge, p.max_err(against))).collect();
    for (i, p) in points.iter_mut().enumerate() {
        let (a, e) = keys[i];
        p.pareto = !keys
            .iter()
            .any(|&(a2, e2)| a2 <= a && e2 <= e && (a2 < a || e2 < e));
    }
}

/// Joins shard results of one sweep.
pub fn merge(
    parts: Vec<SweepResult>,
    against: Against,
    target_lsb: Option<f64>,
) -> Result<SweepResult> {
    let mut it = parts.into_iter();
    let mut acc = it
        .next()
        .ok_or_else(|| SweepError::Merge("no files".into()))?;
    let n = acc.spec.shard.map_or(1, |s| s.1);
    for p in it {
        let mut a = acc.spec.clone();
        let mut b = p.spec.clone();
        a.shard = None;
        b.shard = None;
        if a != b || p.total_points != acc.total_points || p.format != acc.format {
            return Err(SweepError::Merge(
                "the files are not shards of one sweep (their base configuration, parameters, samples or part differ)".into(),
            ));
        }
        if p.spec.shard.map_or(1, |s| s.1) != n {
            return Err(SweepError::Merge(
                "the files split the sweep into different numbers of shards".into(),
            ));
        }
        for s in &p.shards {
            if acc.shards.contains(s) {
                return Err(SweepError::Merge(format!("shard {s}/{n} is given twice")));
            }
        }
        acc.skipped_total = acc.invalid() + p.invalid();
        acc.shards.extend(p.shards);
        acc.points.extend(p.points);
        acc.skipped.extend(p.skipped);
        acc.elapsed_s += p.elapsed_s;
    }
    acc.shards.sort();
    let missing: Vec<String> = (1..=n)
        .filter(|k| !acc.shards.contains(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Merge(format!(
            "shards missing: {}",
            missing.join(", ")
        )));
    }
    acc.spec.shard = None;
    finish(&mut acc, against, target_lsb);
    // Each shard kept its first examples; the merge keeps the sweep's first ones.
    acc.skipped.truncate(SKIPPED_KEPT);
    Ok(acc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::config::Config;

    fn pt(ge: f64, err: f64) -> Point {
        Point {
            index: 0,
            values: BTreeMap::new(),
            config: Config::default(),
            errors: Errors {
                max_abs_err_lsb: err,
                ..Errors::default()
            },
            ge,
            lut4: 0,
            carry: 0,
            dff: 0,
            bram: 0,
            fmax_mhz: 0.0,
            latency_cycles: 0,
            initiation_interval: 0,
            fits: true,
            pareto: false,
            certified_max_err_lsb: None,
        }
    }

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let mut v = vec![
            pt(10.0, 5.0),
            pt(20.0, 1.0),
            pt(20.0, 2.0),
            pt(30.0, 1.0),
            pt(5.0, 9.0),
        ];
        mark_pareto(&mut v, Against::Ideal);
        let front: Vec<bool> = v.iter().map(|p| p.pareto).collect();
        assert_eq!(front, [true, true, false, false, true]);
    }
}
