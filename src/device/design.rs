//! The resolved device: a validated configuration with the shared formats, the front end
//! (`front`), the unit behind it (`units::Back`: the paper unit's ROM and blocks, or the
//! explog unit's), the list of pipeline stages and, pipelined to a clock (`target_mhz`),
//! where each stage's block is cut into clocked sub-stages (`Cut`, chosen by `cost::cuts`;
//! `registers` lists them in order). Every model (bit-true, cycle-accurate, float golden,
//! exporters, cost) works from a `Design`, so they cannot disagree about a format.

use crate::Result;
use crate::cost::cuts::{self, Cut};
use crate::cost::{Seg, StageLogic};
use crate::device::config::{Config, FrontEnd, Micro, Widths};
use crate::device::datapath::{Input, StageKind, Token, stage_list};
use crate::device::formats::Formats;
use crate::device::front::Front;
use crate::device::stage::Stage;
use crate::device::units::{Argument, Back, Paper, with_stage};
use crate::hw::clock::Kernel;
use crate::hw::fixed_point::{Events, Format, Overflow};

/// Largest latency a configuration's cuts may reach (the port-level models keep a token's
/// code per register in a ring of this many slots and the valid bits in a `u64`).
pub const MAX_LATENCY: usize = 48;

/// A validated, resolved configuration: its formats, its front end and its unit, every
/// block compiled for them. Every model runs these blocks; none holds a format of its own.
#[derive(Clone, Debug)]
pub struct Design {
    pub cfg: Config,
    pub w: Widths,
    /// The formats every unit shares (`vin`, `d`, `out`); the unit's own are in `back`.
    pub fmt: Formats,
    pub front: Front,
    pub back: Back,
    pub stages: Vec<StageKind>,
    /// Each stage's cuts (parallel to `stages`; every depth 1 without `target_mhz`).
    pub cuts: Vec<Cut>,
    /// The registers in order: the stage each belongs to, and whether it is the stage's
    /// last (the one that holds the stage's outputs; the others carry the token along).
    pub registers: Vec<(usize, bool)>,
}

impl Design {
    /// Validates `cfg`, builds the unit (its ROM or tables), derives every format and
    /// compiles the blocks. Fails with a message that names the parameter at fault.
    pub fn new(cfg: &Config) -> Result<Design> {
        let w = cfg.check()?;
        let fmt = Formats::new(&w);
        let back = Back::new(cfg, &w, &fmt)?;
        if back.has_vectors() {
            Front::check_intermediates(cfg.model, cfg.dot_form, &fmt)?;
        }
        back.check_intermediates()?;
        let (list, depth) = stage_list(cfg.unit, cfg.model, cfg.arg);
        let mut design = Design {
            cfg: cfg.clone(),
            w,
            front: Front::new(cfg, &fmt, w.w_n),
            fmt,
            back,
            stages: list[..depth].to_vec(),
            cuts: Vec::new(),
            registers: Vec::new(),
        };
        let cuts = match cfg.target_mhz {
            Some(f) => cuts::choose(&design.cut_stages(), f, cfg.part())?,
            None => design.stages.iter().map(|k| Cut::none(k.paths())).collect(),
        };
        design.set_cuts(cuts)?;
        Ok(design)
    }

    /// One stage's logic, on one sample: the blocks of `device::blocks`, compiled in
    /// `Design::new`, with the flags and events the token collects.
    #[inline]
    pub fn eval_stage(&self, kind: StageKind, t: &Token) -> Token {
        let mut o = *t;
        self.run_stage(kind, &mut o);
        o
    }

    /// [`Design::eval_stage`] in place: a stage writes only its own outputs (and ORs its
    /// flags), so the token it reads and the one it writes can be the same.
    #[inline]
    fn run_stage(&self, kind: StageKind, o: &mut Token) {
        let mut ev = 0i64;
        with_stage!(kind, &self.front, &self.back, |S, p| S::eval(p, o, &mut ev));
        o.events.add(Events::of(ev as u32, self.wraps()));
    }

    /// Whether the design's requantisation points wrap (else they saturate).
    pub fn wraps(&self) -> bool {
        self.cfg.overflow == Overflow::Wrap
    }

    /// The bit-true model: every stage in order, no timing.
    pub fn eval(&self, input: &Input) -> Token {
        let mut t = Token {
            input: *input,
            ..Token::default()
        };
        self.eval_stages(&self.stages, &mut t);
        t
    }

    /// Stages `kinds` in order on token `t`, in place: a part of the datapath (the checks
    /// that start a token past the front end, or read a signal before the output).
    pub fn eval_stages(&self, kinds: &[StageKind], t: &mut Token) {
        for &k in kinds {
            self.run_stage(k, t);
        }
    }

    /// Whether the front end is used (not in the paper unit's core mode).
    pub fn has_vectors(&self) -> bool {
        self.back.has_vectors()
    }

    /// The format of the `in_x` port: the paper unit's argument in core mode; `None` where
    /// the port does not exist.
    pub fn x_port(&self) -> Option<Format> {
        match &self.back {
            Back::Paper(Paper {
                arg: Argument::Core,
                fmt,
                ..
            }) => Some(fmt.x),
            Back::Paper(_) | Back::Explog(_) => None,
        }
    }

    /// Number of input vectors on the port (0 in core mode).
    pub fn input_vectors(&self) -> usize {
        match self.cfg.model {
            _ if !self.has_vectors() => 0,
            FrontEnd::Blinn => 2,
            FrontEnd::Phong => 3,
        }
    }

    /// The stages as the cut chooser sees them: their logic, and which may not be cut.
    fn cut_stages(&self) -> Vec<cuts::Stage<'static>> {
        self.stages
            .iter()
            .map(|&k| cuts::Stage {
                name: k.name(),
                logic: self.stage_logic(k),
                uncut: (self.cfg.micro == Micro::Shared && k.info().shares_multiplier)
                    .then_some("the shared multiplier's step, which is not cut"),
            })
            .collect()
    }

    /// Stage `i`'s cut masks as the RTL's `CUT_*` parameters take them: the chooser's
    /// registers ([`Cut::masks`]) and, on the UP5K, where a cut follows a product of two
    /// SB_MAC16 that the RTL takes apart (the next segment starts with the slices' sum,
    /// `cost::slices_apart`), `cost::dsp::CUT_SLICES_BIT` + the cut's bit: the slices registered
    /// apart, summed after the register. Not a register: depths, latency and every value
    /// are those of the masks alone.
    pub fn rtl_masks(&self, i: usize) -> Vec<u64> {
        let mut masks = self.cuts[i].masks.clone();
        if self.cfg.part() != crate::cost::Part::Up5k {
            return masks;
        }
        let logic = self.stage_logic(self.stages[i]);
        // The paths the masks were chosen on (the fine ones: their segments' own bits).
        for (path, mask) in logic.paths_of(&self.cuts[i]).iter().zip(masks.iter_mut()) {
            // Segment j + 1 starts with the slices' sum of a product ending segment j.
            for (j, next) in path.iter().enumerate().skip(1).map(|(j, s)| (j - 1, s)) {
                let bit = Seg::mask_bit(path, j);
                if *mask >> bit & 1 == 1 && next.block.cost.dsp16.ns_after > 0.0 {
                    *mask |= 1 << (crate::cost::dsp::CUT_SLICES_BIT + bit);
                }
            }
        }
        masks
    }

    /// Installs `cuts` (one per stage) and the register list they give.
    pub fn set_cuts(&mut self, cuts: Vec<Cut>) -> Result<()> {
        assert_eq!(cuts.len(), self.stages.len());
        if self.cfg.micro == Micro::Shared
            && self
                .stages
                .iter()
                .zip(&cuts)
                .any(|(k, c)| k.info().shares_multiplier && c.depth > 1)
        {
            return Err(crate::Error::Config(
                "the shared micro-architecture's Horner stages cannot be cut (its one \
                 multiplier serves both steps in adjacent cycles)"
                    .into(),
            ));
        }
        let registers: Vec<(usize, bool)> = cuts
            .iter()
            .enumerate()
            .flat_map(|(i, c)| (0..c.depth).map(move |j| (i, j + 1 == c.depth)))
            .collect();
        if registers.len() > MAX_LATENCY {
            return Err(crate::Error::Config(format!(
                "the cuts give a latency of {} cycles, more than the {MAX_LATENCY} the models \
                 support: lower target_mhz",
                registers.len()
            )));
        }
        self.cuts = cuts;
        self.registers = registers;
        Ok(())
    }

    /// Whether any stage is cut (the vector files then carry the `CUT_*` parameters).
    pub fn is_cut(&self) -> bool {
        self.cuts.iter().any(|c| c.depth > 1)
    }

    /// Pipeline depth: one register per stage and one per cut, so the latency in cycles.
    pub fn latency(&self) -> usize {
        self.registers.len()
    }

    /// Which shared resource register `reg`'s logic uses, if any. In `shared`, the stages
    /// that share the multiplier (both Horner steps) use the one; the initiation interval
    /// follows from this (see `clock`).
    pub fn resource(&self, reg: usize) -> Option<&'static str> {
        let (stage, _) = self.registers[reg];
        (self.cfg.micro == Micro::Shared && self.stages[stage].info().shares_multiplier)
            .then_some("horner_mul")
    }

    /// Width of the `n` port.
    pub fn w_n(&self) -> u32 {
        self.w.w_n
    }

    /// The exponents the ROM holds, in the order of their `in_exp` code: the set
    /// (`--n-set`, code = index) or `1..=n_max` (code = n).
    pub fn exponents(&self) -> Vec<u32> {
        match &self.cfg.n_set {
            Some(set) => set.clone(),
            None => (1..=self.cfg.n_max).collect(),
        }
    }

    /// The `in_exp` code of exponent `n`: `n` itself for the full range; with a set, its
    /// index, and for an `n` not in the set the first code past it (`k`, which reads the
    /// zero word: output 0, counted as out of range).
    pub fn exp_code(&self, n: u32) -> u32 {
        match &self.cfg.n_set {
            Some(set) => set.iter().position(|&m| m == n).unwrap_or(set.len()) as u32,
            None => n,
        }
    }

    /// The `in_exp` codes that address a word, in word order: `0..k` with a set, `1..=n_max`
    /// otherwise.
    pub fn codes(&self) -> Vec<u32> {
        match &self.cfg.n_set {
            Some(set) => (0..set.len() as u32).collect(),
            None => (1..=self.cfg.n_max).collect(),
        }
    }

    /// The exponents the ROM holds, as text: `1..=n_max`, or the set with its indices
    /// (`{8, 32} (in_exp = index 0..=1)`).
    pub fn exponents_text(&self) -> String {
        match &self.cfg.n_set {
            Some(set) => {
                let list: Vec<String> = set.iter().map(|n| n.to_string()).collect();
                format!(
                    "{{{}}} (in_exp = index 0..={})",
                    list.join(", "),
                    set.len() - 1
                )
            }
            None => format!("1..={}", self.cfg.n_max),
        }
    }

    /// The ROM word that holds exponent `n`, if any.
    pub fn word_index(&self, n: u32) -> Option<usize> {
        match &self.cfg.n_set {
            Some(set) => set.iter().position(|&m| m == n),
            None => (1..=self.cfg.n_max).contains(&n).then(|| n as usize - 1),
        }
    }

    /// The exponent an `in_exp` code stands for, `None` where the ROM holds no word for it.
    pub fn exp_of_code(&self, code: u32) -> Option<u32> {
        match &self.cfg.n_set {
            Some(set) => set.get(code as usize).copied(),
            None => (1..=self.cfg.n_max).contains(&code).then_some(code),
        }
    }

    /// The `in_exp` codes (within the port) that the ROM holds no word for, at most `extra`
    /// past the last word: full range `0` and `n_max + 1..`, with a set `k..`.
    pub fn bad_codes(&self, extra: u32) -> Vec<u32> {
        let port = (1u64 << self.w_n()) - 1;
        let (mut v, first) = match &self.cfg.n_set {
            Some(set) => (Vec::new(), set.len() as u64),
            None => (vec![0], self.cfg.n_max as u64 + 1),
        };
        // Full range: n_max + 1 is always checked, as it always was (the models take it even
        // where the port cannot carry it).
        let top = port.min(first + extra as u64 - 1);
        let top = if self.cfg.n_set.is_none() {
            top.max(first)
        } else {
            top
        };
        v.extend((first..=top).map(|c| c as u32));
        v
    }
}

/// What each stage is for the cost model (`cost::estimate`), the cut chooser (`cost::cuts`)
/// and the waveform (`models::cycle`): the front end's or the unit's.
impl Design {
    /// The stage's logic as cost segments.
    pub fn stage_logic(&self, kind: StageKind) -> StageLogic {
        with_stage!(kind, &self.front, &self.back, |S, p| S::logic(p))
    }

    /// Bits of the register that ends the stage, its valid bit included.
    pub fn register_bits(&self, kind: StageKind) -> u32 {
        1 + with_stage!(kind, &self.front, &self.back, |S, p| S::register_bits(p))
    }

    /// The fields that pass through the stage untouched (the RTL's side registers: the
    /// exponent until it is used, the flags, the vectors a later stage reads).
    pub fn through_bits(&self, kind: StageKind) -> u32 {
        with_stage!(kind, &self.front, &self.back, |S, p| S::through_bits(p))
    }

    /// The data fields of the stage's register, with their widths.
    pub fn stage_fields(&self, kind: StageKind) -> Vec<(&'static str, u32)> {
        with_stage!(kind, &self.front, &self.back, |S, p| S::fields(p))
    }

    /// The values of [`Design::stage_fields`] in token `t`, as bits, appended to `v`.
    pub fn stage_values(&self, kind: StageKind, t: &Token, v: &mut Vec<u64>) {
        with_stage!(kind, &self.front, &self.back, |S, p| S::values(p, t, v))
    }
}

/// The clocked datapath: one register per entry of `Design::registers`. A cut stage's
/// registers before its last carry the token along (the RTL's hold the block's partial
/// results there, which no port shows); its last computes the stage, so that every value
/// a port or a stage register shows appears on the cycle the RTL's does.
impl Kernel for &Design {
    type Token = Token;
    fn depth(&self) -> usize {
        self.registers.len()
    }
    #[inline]
    fn eval(&self, reg: usize, input: &Token) -> Token {
        let mut o = *input;
        self.eval_into(reg, input, &mut o);
        o
    }
    #[inline]
    fn eval_into(&self, reg: usize, input: &Token, out: &mut Token) {
        *out = *input;
        let (stage, last) = self.registers[reg];
        if last {
            self.run_stage(self.stages[stage], out);
        }
    }
    fn resource(&self, stage: usize) -> Option<&'static str> {
        Design::resource(self, stage)
    }
}

#[cfg(test)]
mod tests {
    //! The pipelining to a clock (`Design::new` with `target_mhz`, `cost::cuts::choose`).
    use super::*;
    use crate::cost::cuts::{budget_ns, sub_paths};
    use crate::cost::{Part, StageLogic};
    use crate::device::config::{ArgMode, Config, FrontEnd, Unit};

    fn design(cfg: Config) -> Design {
        Design::new(&cfg).unwrap()
    }

    /// Uncut, the segments chain to the stage's block; cut, every sub-stage fits the
    /// budget and the deepest path sets the depth.
    #[test]
    fn every_sub_stage_fits_the_period_and_uncut_is_one_register() {
        for &unit in Unit::ALL {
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
                        let l = d.stage_logic(*k);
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

    /// On the UP5K a cut after a product of two SB_MAC16 that the RTL takes apart names
    /// `CUT_SLICES_BIT` in the RTL's mask and nothing else (depth and registers are the
    /// chooser's); on the HX8K, and where a product fits one block, the masks are the cuts.
    #[test]
    fn split_products_cut_on_the_up5k_register_their_slices_apart() {
        use crate::cost::dsp::CUT_SLICES_BIT;
        let cfg = |part: Part, f: f64| {
            Config::from_json_str(&format!(
                r#"{{"unit": "explog", "w_in": 8, "w_d": 14, "log_frac": 12, "p_frac": 9,
                    "exp_frac": 8, "part": "{part}", "target_mhz": {f}}}"#
            ))
            .unwrap()
        };
        let up = design(cfg(Part::Up5k, 30.0));
        let i = up
            .stages
            .iter()
            .position(|k| *k == StageKind::MulN)
            .unwrap();
        assert_eq!(up.cuts[i].masks, vec![3]);
        assert_eq!(up.rtl_masks(i), vec![3 | 1 << CUT_SLICES_BIT]);
        for (j, k) in up.stages.iter().enumerate() {
            let extra = up.rtl_masks(j)[0] & !up.cuts[j].masks[0];
            // Only after a product: bit 0 set, and only its slices' bit.
            assert!(extra == 0 || extra == 1 << CUT_SLICES_BIT, "{k:?}");
            assert!(extra == 0 || up.cuts[j].masks[0] & 1 == 1, "{k:?}");
        }
        for f in [34.0, 40.0, 50.0] {
            let hx = design(cfg(Part::Hx8k, f));
            for j in 0..hx.stages.len() {
                assert_eq!(hx.rtl_masks(j), hx.cuts[j].masks);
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
            let l = d.stage_logic(StageKind::AngleRoot);
            let c = &d.cuts[i];
            let worst = |m: u64| {
                let one = StageLogic::path(l.paths[0].clone());
                let cut = Cut {
                    masks: vec![m],
                    depth: 1 + m.count_ones() as usize,
                    fine: false,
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
