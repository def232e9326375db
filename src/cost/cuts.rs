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
//! The segments are the blocks' own cost functions (`DotProduct::cost`,
//! `AngleUnit::cost`, ..., gathered per stage by `Design::stage_logic`, which hands them
//! here: this file knows segments and a clock, not the device), so an uncut stage costs
//! what it did and a cut one what its pieces do. A cut is a register after a segment; [`Cut::masks`] carries one bit per
//! segment boundary, in the order the RTL's `CUT_*` parameters read them
//! (docs/design.md section 9 lists every bit).

use crate::Result;
use crate::cost::{Block, Part, Seg, StageLogic, T_REG_NS};
use serde::Serialize;

/// Where a stage's block is cut into clocked sub-stages (`../shared/SPEC.md` section 11):
/// one bit mask per parallel path of the block (the blocks' cost functions name the places
/// each bit stands for; `rtl_model/` takes the masks as the `CUT_*` parameters), and the
/// number of registers the stage then has. A stage without cuts has `depth` 1.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Cut {
    /// One mask per path: bit `i` set puts a register after the path's segment `i`.
    pub masks: Vec<u64>,
    /// Registers of the stage: 1 + the most cuts of any path.
    pub depth: usize,
    /// The masks are of the stage's fine segments ([`StageLogic::fine`]): its coarse ones
    /// could not meet the clock. Not in JSON: the masks say the same in the RTL's bits.
    #[serde(skip)]
    pub fine: bool,
}

impl Cut {
    pub fn none(paths: usize) -> Cut {
        Cut {
            masks: vec![0; paths],
            depth: 1,
            fine: false,
        }
    }
}

/// One stage as the chooser sees it: its name (for the error), its logic as segments, and,
/// for a stage that may not be cut, why (the error says it).
pub struct Stage<'a> {
    pub name: &'a str,
    pub logic: StageLogic,
    pub uncut: Option<&'a str>,
}

/// The combinational budget of one period at `target_mhz` on `part`, in HX8K ns.
pub fn budget_ns(target_mhz: f64, part: Part) -> f64 {
    1000.0 / (target_mhz * part.timing_scale()) - T_REG_NS
}

/// The cuts of every stage for `target_mhz` on `part`. Fails, naming the stage, when one
/// segment alone is longer than the period (or a stage that cannot be cut is).
pub fn choose(stages: &[Stage], target_mhz: f64, part: Part) -> Result<Vec<Cut>> {
    if !part.timing_scale().is_finite() {
        return Err(crate::Error::Config(format!(
            "target_mhz needs a timing model of the part, and the {part} has none (resource \
             counts only): cut for an iCE40 part"
        )));
    }
    let budget = budget_ns(target_mhz, part);
    let mut cuts = Vec::with_capacity(stages.len());
    for st in stages {
        let l = &st.logic;
        // The coarse segments first; the fine ones (cuts the RTL gained later) only when
        // the coarse cannot meet the clock, so a configuration that met it keeps its cuts
        // (on the part the fine ones are taken first on, they alone).
        let coarse = if l.fine_first(part) {
            Err((0, 0, 0.0))
        } else {
            stage_cut(st, &l.paths, budget, part)
        };
        let cut = match (coarse, &l.fine) {
            (Err(_), Some(fine)) => {
                let mut c = stage_cut(st, fine, budget, part)
                    .map_err(|(pi, i, p)| too_long(st, target_mhz, part, pi, i, p))?;
                c.fine = true;
                c
            }
            (r, _) => r.map_err(|(pi, i, p)| too_long(st, target_mhz, part, pi, i, p))?,
        };
        cuts.push(cut);
    }
    Ok(cuts)
}

/// The error of a stage whose segment `i` of path `pi` takes `p` ns alone.
fn too_long(st: &Stage, target_mhz: f64, part: Part, pi: usize, i: usize, p: f64) -> crate::Error {
    crate::Error::Config(format!(
        "target_mhz = {target_mhz} cannot be met on the {part}: stage {} {} takes {p:.1} ns \
         alone (at most {:.1} MHz)",
        st.name,
        match st.uncut {
            Some(why) => format!("({why})"),
            None => format!("segment {i} of path {pi}"),
        },
        part.fmax_mhz(p),
    ))
}

/// The cuts of one stage whose logic is `paths`: the fewest that fit `budget`, path by
/// path, then as even as that depth allows. `Err((path, segment, ns))` when a segment
/// alone is longer.
fn stage_cut(
    st: &Stage,
    paths: &[Vec<Seg>],
    budget: f64,
    part: Part,
) -> std::result::Result<Cut, (usize, usize, f64)> {
    let mut fewest = Vec::with_capacity(paths.len());
    for (pi, path) in paths.iter().enumerate() {
        let mask = greedy(path, budget, part, st.uncut.is_none()).map_err(|(i, p)| (pi, i, p))?;
        fewest.push(mask);
    }
    let depth = 1 + fewest.iter().map(|m| m.count_ones()).max().unwrap_or(0);
    // Then as even as that depth allows: the smallest budget that still needs no more
    // registers (greedy cuts fill the first sub-stages to the brim, where any error of
    // the model shows first).
    let masks = paths
        .iter()
        .zip(fewest)
        .map(|(path, mask)| balance(path, mask, depth - 1, budget, part))
        .collect();
    Ok(Cut {
        masks,
        depth: depth as usize,
        fine: false,
    })
}

/// The cuts of one path, from its start: a register before the segment that would take the
/// run past `budget` (none when `cut` is false). `Err((segment, ns))` when a segment alone
/// is longer.
fn greedy(
    path: &[Seg],
    budget: f64,
    part: Part,
    cut: bool,
) -> std::result::Result<u64, (usize, f64)> {
    let mut mask = 0u64;
    let mut run = Block::NONE;
    for (i, seg) in path.iter().enumerate() {
        // The part's path: a DSP multiplier is faster than the LUT array.
        let with = run.then(seg.block);
        // A run with a path on the part, though no LUT delay (a split product's slices'
        // sum, `cost::slices_apart`: only the UP5K's `ns_after`), may take a cut after it.
        let has_path = run.delay_ns > 0.0 || part.path_ns(&run) > 0.0;
        if part.path_ns(&with) > budget && has_path && cut {
            mask |= 1 << Seg::mask_bit(path, i - 1);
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
fn balance(path: &[Seg], mask: u64, cuts: u32, budget: f64, part: Part) -> u64 {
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
    for (path, &mask) in l.paths_of(cut).iter().zip(&cut.masks) {
        let mut sub = 0;
        let mut run = Block::NONE;
        for (i, seg) in path.iter().enumerate() {
            run = run.then(seg.block);
            if mask >> Seg::mask_bit(path, i) & 1 == 1 {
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
    for (path, &mask) in l.paths_of(cut).iter().zip(&cut.masks) {
        for (i, seg) in path.iter().enumerate() {
            if mask >> Seg::mask_bit(path, i) & 1 == 1 {
                bits += seg.bits;
            }
        }
        let pad = cut.depth - 1 - mask.count_ones() as usize;
        bits += pad as u32 * path.last().map_or(0, |s| s.bits);
    }
    bits + (cut.depth as u32 - 1) * (through + 1)
}
