//! Pipelining to a clock (`../shared/SPEC.md` section 11): where each stage's logic may be
//! cut into clocked sub-stages, and the cuts that make every sub-stage's estimated path fit
//! one period of `target_mhz` on the part, as FloPoCo's `frequency=` does for its operators.
//!
//! ```text
//!   stage k:  |r| --[seg 0]--(cut?)--[seg 1]--(cut?)-- ... --[seg m]--> |r|
//!             (the angle unit's stage 1: two such paths side by side, square root and
//!              polynomial; the shorter is padded with registers at its end)
//!
//!   budget = 1000 / (target_mhz * part timing scale) - T_REG     (HX8K ns)
//!   each path, greedily from its start: a cut before the segment that would overflow it
//!   depth(k) = 1 + the most cuts of any path;   latency = sum of depths;   interval as before
//! ```
//!
//! The segments are the blocks' own cost functions (`dot_product::cost`,
//! `AngleUnit::cost`, ...), so an uncut stage costs what it did and a cut one what its
//! pieces do. A cut is a register after a segment; [`Cut::masks`] carries one bit per
//! segment boundary, in the order the RTL's `CUT_*` parameters read them
//! (docs/design.md section 9 lists every bit).

use crate::Result;
use crate::cost::{Block, Part, StageLogic, T_REG_NS};
use crate::device::config::Micro;
use crate::device::datapath::StageKind;
use crate::device::design::{Cut, Design};

/// Number of parallel paths of a stage's logic (its masks).
pub const fn paths(kind: StageKind) -> usize {
    match kind {
        StageKind::AngleRoot => 2,
        _ => 1,
    }
}

/// The logic of stage `kind` of `d` as segments (the ROM's read delay on horner1's first,
/// the clamp on the last stage's last): the front end's or the unit's own.
pub fn logic(d: &Design, kind: StageKind) -> StageLogic {
    d.stage_logic(kind)
}

/// The combinational budget of one period at `target_mhz` on `part`, in HX8K ns.
pub fn budget_ns(target_mhz: f64, part: Part) -> f64 {
    1000.0 / (target_mhz * part.timing_scale()) - T_REG_NS
}

/// The cuts of every stage of `d` for `target_mhz` on `part`. Fails, naming the stage, when
/// one segment alone is longer than the period (or the stage cannot be cut: the shared
/// micro-architecture's Horner steps).
pub fn choose(d: &Design, target_mhz: f64, part: Part) -> Result<Vec<Cut>> {
    if !part.timing_scale().is_finite() {
        return Err(crate::Error::Config(format!(
            "target_mhz needs a timing model of the part, and the {part} has none (resource \
             counts only): cut for an iCE40 part"
        )));
    }
    let budget = budget_ns(target_mhz, part);
    let mut cuts = Vec::with_capacity(d.stages.len());
    for &kind in &d.stages {
        let l = logic(d, kind);
        let shared_horner =
            d.cfg.micro == Micro::Shared && matches!(kind, StageKind::Horner1 | StageKind::Horner2);
        // The fewest cuts that fit the budget, path by path.
        let mut fewest = Vec::with_capacity(l.paths.len());
        for (pi, path) in l.paths.iter().enumerate() {
            match greedy(path, budget, part, !shared_horner) {
                Ok(mask) => fewest.push(mask),
                Err((i, p)) => {
                    return Err(crate::Error::Config(format!(
                        "target_mhz = {target_mhz} cannot be met on the {part}: stage {} {} \
                         takes {p:.1} ns alone (at most {:.1} MHz)",
                        kind.name(),
                        if shared_horner {
                            "(the shared multiplier's step, which is not cut)".to_string()
                        } else {
                            format!("segment {i} of path {pi}")
                        },
                        part.fmax_mhz(p),
                    )));
                }
            }
        }
        let depth = 1 + fewest.iter().map(|m| m.count_ones()).max().unwrap_or(0);
        // Then as even as that depth allows: the smallest budget that still needs no more
        // registers (greedy cuts fill the first sub-stages to the brim, where any error of
        // the model shows first).
        let masks = l
            .paths
            .iter()
            .zip(fewest)
            .map(|(path, mask)| balance(path, mask, depth - 1, budget, part))
            .collect();
        cuts.push(Cut {
            masks,
            depth: depth as usize,
        });
    }
    Ok(cuts)
}

/// The cuts of one path, from its start: a register before the segment that would take the
/// run past `budget` (none when `cut` is false). `Err((segment, ns))` when a segment alone
/// is longer.
fn greedy(
    path: &[crate::cost::Seg],
    budget: f64,
    part: Part,
    cut: bool,
) -> std::result::Result<u64, (usize, f64)> {
    let mut mask = 0u64;
    let mut run = Block::NONE;
    for (i, seg) in path.iter().enumerate() {
        // The part's path: a DSP multiplier is faster than the LUT array.
        let with = run.then(seg.block);
        if part.path_ns(&with) > budget && run.delay_ns > 0.0 && cut {
            mask |= 1 << (i - 1);
            run = seg.block;
        } else {
            run = with;
        }
        let p = part.path_ns(&run);
        if p > budget {
            return Err((i, p));
        }
    }
    Ok(mask)
}

/// The greedy cuts of `path` at the smallest budget (within 0.05 ns) that needs at most
/// `cuts` of them; `mask` (the cuts at `budget`) when nothing smaller does.
fn balance(path: &[crate::cost::Seg], mask: u64, cuts: u32, budget: f64, part: Part) -> u64 {
    if mask == 0 {
        return 0;
    }
    let (mut lo, mut hi, mut best) = (0.0f64, budget, mask);
    while hi - lo > 0.05 {
        let mid = 0.5 * (lo + hi);
        match greedy(path, mid, part, true) {
            Ok(m) if m.count_ones() <= cuts => {
                best = m;
                hi = mid;
            }
            _ => lo = mid,
        }
    }
    best
}

/// Each sub-stage's path (HX8K ns) of a stage cut by `cut`: per register, the longest of
/// the paths' runs of segments that end there (a padded path's last register has none).
pub fn sub_paths(l: &StageLogic, cut: &Cut, part: Part) -> Vec<f64> {
    let mut out = vec![0.0f64; cut.depth];
    for (path, &mask) in l.paths.iter().zip(&cut.masks) {
        let mut sub = 0;
        let mut run = Block::NONE;
        for (i, seg) in path.iter().enumerate() {
            run = run.then(seg.block);
            if mask >> i & 1 == 1 {
                out[sub] = out[sub].max(part.path_ns(&run));
                sub += 1;
                run = Block::NONE;
            }
        }
        out[sub] = out[sub].max(part.path_ns(&run));
    }
    out
}

/// The bits of the registers a stage's cuts add: each path's live signals at its cuts and
/// at its padding registers, and the fields that travel through the stage (`through`) with
/// a valid bit per added register.
pub fn added_register_bits(l: &StageLogic, cut: &Cut, through: u32) -> u32 {
    let mut bits = 0;
    for (path, &mask) in l.paths.iter().zip(&cut.masks) {
        for (i, seg) in path.iter().enumerate() {
            if mask >> i & 1 == 1 {
                bits += seg.bits;
            }
        }
        let pad = cut.depth - 1 - mask.count_ones() as usize;
        bits += pad as u32 * path.last().map_or(0, |s| s.bits);
    }
    bits + (cut.depth as u32 - 1) * (through + 1)
}

/// The fields that pass through stage `kind` untouched (the RTL's side registers).
pub fn through_bits(d: &Design, kind: StageKind) -> u32 {
    d.through_bits(kind)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::config::{ArgMode, Config, FrontEnd, Unit};

    fn design(cfg: Config) -> Design {
        Design::new(&cfg).unwrap()
    }

    /// Uncut, the segments chain to the stage's block; cut, every sub-stage fits the
    /// budget and the deepest path sets the depth.
    #[test]
    fn every_sub_stage_fits_the_period_and_uncut_is_one_register() {
        for unit in [Unit::Paper, Unit::Explog] {
            for model in [FrontEnd::Blinn, FrontEnd::Phong] {
                let base = Config {
                    unit,
                    model,
                    ..Config::default()
                };
                let d = design(base.clone());
                assert_eq!(d.latency(), d.stages.len());
                for f in [10.0, 25.0, 40.0, 50.0] {
                    let d = design(Config {
                        target_mhz: Some(f),
                        ..base.clone()
                    });
                    let budget = budget_ns(f, Part::Hx8k);
                    for (k, c) in d.stages.iter().zip(&d.cuts) {
                        let l = logic(&d, *k);
                        let subs = sub_paths(&l, c, Part::Hx8k);
                        assert_eq!(subs.len(), c.depth);
                        for s in &subs {
                            assert!(*s <= budget + 1e-9, "{k:?} at {f} MHz: {s} > {budget}");
                        }
                        // No cut that was not needed: the whole stage would not fit.
                        if c.depth > 1 {
                            assert!(l.block().delay_ns > budget, "{k:?} cut needlessly");
                        }
                    }
                    assert_eq!(d.latency(), d.cuts.iter().map(|c| c.depth).sum::<usize>());
                }
            }
        }
    }

    /// The cuts are as even as the depth allows: no single cut moved one segment either
    /// way lowers the stage's longest sub-stage (checked by brute force over every mask
    /// of the same count on the default unit's square root at 10 and 20 MHz).
    #[test]
    fn cuts_are_balanced() {
        for f in [10.0, 20.0] {
            let d = design(Config {
                target_mhz: Some(f),
                ..Config::default()
            });
            let i = d
                .stages
                .iter()
                .position(|k| *k == StageKind::AngleRoot)
                .unwrap();
            let l = logic(&d, StageKind::AngleRoot);
            let c = &d.cuts[i];
            let worst = |m: u64| {
                let one = StageLogic {
                    paths: vec![l.paths[0].clone()],
                };
                let cut = Cut {
                    masks: vec![m],
                    depth: 1 + m.count_ones() as usize,
                };
                sub_paths(&one, &cut, Part::Hx8k)
                    .into_iter()
                    .fold(0.0, f64::max)
            };
            let n = l.paths[0].len() - 1;
            let k = c.masks[0].count_ones();
            let best = (0u64..1 << n)
                .filter(|m| m.count_ones() == k)
                .map(worst)
                .fold(f64::MAX, f64::min);
            assert!(
                worst(c.masks[0]) <= best + 0.1,
                "{f} MHz: {} > {best}",
                worst(c.masks[0])
            );
        }
    }

    #[test]
    fn a_faster_clock_never_shortens_the_pipeline() {
        let mut last = 0;
        for f in [5.0, 10.0, 20.0, 30.0, 40.0, 45.0, 50.0] {
            let d = design(Config {
                target_mhz: Some(f),
                ..Config::default()
            });
            assert!(d.latency() >= last, "{f} MHz: {} < {last}", d.latency());
            last = d.latency();
        }
        assert!(last > 5);
    }

    #[test]
    fn an_unreachable_clock_is_an_error_naming_the_stage() {
        let e = Design::new(&Config {
            target_mhz: Some(300.0),
            ..Config::default()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("cannot be met"), "{e}");
        let e = Design::new(&Config {
            target_mhz: Some(40.0),
            arg: ArgMode::Cosine,
            micro: Micro::Shared,
            ..Config::default()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("horner1") && e.contains("shared"), "{e}");
    }
}
