//! The resolved device: a validated configuration with the format of every signal, the
//! quantised coefficient ROM, every block compiled for its formats, the list of pipeline
//! stages and, pipelined to a clock (`target_mhz`), where each stage's block is cut into
//! clocked sub-stages (`Cut`, chosen by `cost::cuts`; `registers` lists them in order).
//! Every model (bit-true, cycle-accurate, float golden, exporters, cost) works from a
//! `Design`, so they cannot disagree about a format.

use crate::Result;
use crate::device::blocks::angle_unit::AngleUnit;
use crate::device::blocks::coeff_rom::Rom;
use crate::device::blocks::cosine_unit::CosineUnit;
use crate::device::blocks::dot_product::{self, DotProduct};
use crate::device::blocks::exp2_unit::Exp2Unit;
use crate::device::blocks::horner::Horner;
use crate::device::blocks::log2_unit::Log2Unit;
use crate::device::blocks::mul_n::MulN;
use crate::device::blocks::reflect::{self, Reflect};
use crate::device::coeffs;
use crate::device::config::{
    ArgMode, Config, ExplogWidths, FrontEnd, Micro, Unit, Widths, bits_for, check_mantissa,
};
use crate::device::formats::{ExplogFormats, Formats, bits_of};
use crate::hw::fixed_point::Format;
use serde::Serialize;

/// One pipeline stage: a block of combinational logic followed by its register.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StageKind {
    /// Blinn: `d = N . H`.
    Dot,
    /// Phong: `ln = L . N`.
    DotLn,
    /// Phong: `R = 2 ln N - L`.
    Reflect,
    /// Phong: `d = V . R`.
    DotVr,
    /// Angle unit stage 1: clamp, square root, correction polynomial.
    AngleRoot,
    /// Angle unit stage 2: `x = s (1 + q)`, and the ROM read.
    AngleX,
    /// Cosine unit: `t = 1 - d`, and the ROM read.
    CosineT,
    /// Core mode: registers the `x` port, and the ROM read.
    Fetch,
    /// Horner step 1: cut comparator, scale, `t = A x' + B`.
    Horner1,
    /// Horner step 2: `y = t x' + C`, output rounding and clamp.
    Horner2,
    /// Explog: clamp, normalise `c = m 2^-k`, read the log2 segment.
    LogNorm,
    /// Explog: the log2 table's Horner step 1.
    LogT,
    /// Explog: its step 2, and `L = l - k`.
    LogL,
    /// Explog: `P = n L`.
    MulN,
    /// Explog: split `P`, read the exp2 segment, Horner step 1.
    ExpT,
    /// Explog: Horner step 2, the shift by the integer part, output rounding and clamp.
    ExpY,
}

impl StageKind {
    pub const fn name(&self) -> &'static str {
        match self {
            StageKind::Dot => "dot",
            StageKind::DotLn => "dot_ln",
            StageKind::Reflect => "reflect",
            StageKind::DotVr => "dot_vr",
            StageKind::AngleRoot => "angle_root",
            StageKind::AngleX => "angle_x",
            StageKind::CosineT => "cosine_t",
            StageKind::Fetch => "fetch",
            StageKind::Horner1 => "horner1",
            StageKind::Horner2 => "horner2",
            StageKind::LogNorm => "log_norm",
            StageKind::LogT => "log_t",
            StageKind::LogL => "log_l",
            StageKind::MulN => "mul_n",
            StageKind::ExpT => "exp_t",
            StageKind::ExpY => "exp_y",
        }
    }
}

/// Largest number of stages of any configuration (phong, explog).
pub const MAX_DEPTH: usize = 9;

/// Largest latency a configuration's cuts may reach (the port-level models keep a token's
/// code per register in a ring of this many slots and the valid bits in a `u64`).
pub const MAX_LATENCY: usize = 48;

/// Where a stage's block is cut into clocked sub-stages (`../shared/SPEC.md` section 11):
/// one bit mask per parallel path of the block (`cost::cuts` names the places each bit
/// stands for; `rtl_model/` takes the masks as the `CUT_*` parameters), and the number of
/// registers the stage then has. A stage without cuts has `depth` 1 and is today's stage.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Cut {
    /// One mask per path: bit `i` set puts a register after the path's segment `i`.
    pub masks: Vec<u64>,
    /// Registers of the stage: 1 + the most cuts of any path.
    pub depth: usize,
}

impl Cut {
    pub fn none(paths: usize) -> Cut {
        Cut {
            masks: vec![0; paths],
            depth: 1,
        }
    }
}

/// The stages of a configuration, in order, and their number. A `const fn`, so that the fast
/// kernels can fix the stage list at compile time from the same definition.
pub const fn stage_list(
    unit: Unit,
    model: FrontEnd,
    arg: ArgMode,
) -> ([StageKind; MAX_DEPTH], usize) {
    use StageKind::*;
    let mut s = [Fetch; MAX_DEPTH];
    let mut n = 0;
    if matches!(unit, Unit::Explog) || !matches!(arg, ArgMode::Core) {
        if matches!(model, FrontEnd::Phong) {
            s[0] = DotLn;
            s[1] = Reflect;
            s[2] = DotVr;
            n = 3;
        } else {
            s[0] = Dot;
            n = 1;
        }
    }
    if matches!(unit, Unit::Explog) {
        let tail = [LogNorm, LogT, LogL, MulN, ExpT, ExpY];
        let mut i = 0;
        while i < tail.len() {
            s[n + i] = tail[i];
            i += 1;
        }
        return (s, n + tail.len());
    }
    match arg {
        ArgMode::Angle => {
            s[n] = AngleRoot;
            s[n + 1] = AngleX;
            n += 2;
        }
        ArgMode::Cosine => {
            s[n] = CosineT;
            n += 1;
        }
        ArgMode::Core => {
            s[n] = Fetch;
            n += 1;
        }
    }
    s[n] = Horner1;
    s[n + 1] = Horner2;
    (s, n + 2)
}

/// A validated, resolved configuration: its formats, its ROM, and every block compiled for
/// them. Every model runs these blocks; none holds a format of its own.
#[derive(Clone, Debug)]
pub struct Design {
    pub cfg: Config,
    pub w: Widths,
    pub fmt: Formats,
    pub rom: Rom,
    pub dot: DotProduct,
    pub reflect: Reflect,
    pub angle: AngleUnit,
    pub cosine: CosineUnit,
    pub horner: Horner,
    /// The explog unit's blocks (`unit = explog`; the paper unit's fields above then hold
    /// only the front end: `rom` is empty).
    pub explog: Option<Explog>,
    pub stages: Vec<StageKind>,
    /// Each stage's cuts (parallel to `stages`; every depth 1 without `target_mhz`).
    pub cuts: Vec<Cut>,
    /// The registers in order: the stage each belongs to, and whether it is the stage's
    /// last (the one that holds the stage's outputs; the others carry the token along).
    pub registers: Vec<(usize, bool)>,
}

/// The explog unit's own blocks and formats.
#[derive(Clone, Debug)]
pub struct Explog {
    pub w: ExplogWidths,
    pub fmt: ExplogFormats,
    pub log: Log2Unit,
    pub mul: MulN,
    pub exp: Exp2Unit,
}

impl Explog {
    fn new(cfg: &Config, w: &Widths) -> Result<Explog> {
        let ew = cfg.explog_widths();
        let (r, ovf) = (&cfg.rounding, cfg.overflow);
        let fd = w.w_d - 2;
        let log_bits = ew.log_segments.trailing_zeros();
        let exp_bits = ew.exp_segments.trailing_zeros();
        let log = Log2Unit::new(fd, log_bits, ew.log_frac, r.log, ovf)?;
        let y = Format::signed(1, w.w_out);
        let exp = Exp2Unit::new(ew.p_frac, exp_bits, ew.exp_frac, y, r.exp, r.out, ovf)?;
        let l = Log2Unit::l_format(fd, ew.log_frac);
        let p = Exp2Unit::p_format(w.w_out, ew.p_frac);
        let mul = MulN::new(ew.log_frac, p, exp.i_max, cfg.n_max, r.p, ovf);
        let fmt = ExplogFormats {
            c: Format::unsigned(1, fd),
            k: Format::unsigned(bits_for(fd as u64), 0),
            r_log: Format::unsigned(0, fd - log_bits),
            log: log.table.layout,
            l,
            p,
            r_exp: Format::unsigned(0, ew.p_frac - exp_bits),
            exp: exp.table.layout,
            i: Format::unsigned(bits_for(exp.i_max as u64 + 1), 0),
            y,
            out: Format::unsigned(0, w.w_out),
        };
        // The widest full-width sums: the Horner steps and the product n L.
        for (name, t) in [("log2", &fmt.log), ("exp2", &fmt.exp)] {
            check_mantissa(&format!("{name} Horner t r"), t.t.width() + t.fr + 1)?;
            check_mantissa(&format!("{name} Horner a r"), t.w_a + t.fr + 1)?;
        }
        check_mantissa("n L", l.width() + w.w_n)?;
        check_mantissa("2^f << (i_max - I)", fmt.exp.y.width() + exp.i_max)?;
        Ok(Explog {
            w: ew,
            fmt,
            log,
            mul,
            exp,
        })
    }
}

impl Design {
    /// Validates `cfg`, builds the ROM, derives every format and compiles the blocks. Fails
    /// with a message that names the parameter at fault.
    pub fn new(cfg: &Config) -> Result<Design> {
        let w = cfg.check()?;
        let front = Formats::front(cfg.arg, &w);
        let explog = match cfg.unit {
            Unit::Explog => Some(Explog::new(cfg, &w)?),
            Unit::Paper => None,
        };
        let table = match cfg.unit {
            Unit::Paper => coeffs::table(cfg.arg.variable(), cfg.coef, 1, cfg.n_max, cfg.tol)?,
            Unit::Explog => Vec::new(),
        };
        let reflected = cfg.arg == ArgMode::Cosine;
        let rom = match &cfg.n_set {
            // The set's words are the full table's, in the order of their index.
            Some(set) => {
                let t: Vec<_> = set.iter().map(|&n| table[n as usize - 1]).collect();
                Rom::build(&t, front.x, w.w_coef, w.w_out, reflected)?.indexed()
            }
            None => Rom::build(&table, front.x, w.w_coef, w.w_out, reflected)?,
        };
        let fmt = Formats::new(cfg.arg, &w, &rom)?;
        let (r, ovf) = (&cfg.rounding, cfg.overflow);
        let (list, depth) = stage_list(cfg.unit, cfg.model, cfg.arg);
        let mut design = Design {
            cfg: cfg.clone(),
            w,
            dot: DotProduct::new(fmt.vin, fmt.d, r.dot, ovf),
            reflect: Reflect::new(fmt.d, fmt.vin, r.reflect, ovf),
            angle: AngleUnit::new(&fmt, r, ovf),
            cosine: CosineUnit::new(fmt.d, fmt.x, r.x, ovf),
            horner: Horner::new(&fmt, reflected, r, ovf),
            fmt,
            rom,
            explog,
            stages: list[..depth].to_vec(),
            cuts: Vec::new(),
            registers: Vec::new(),
        };
        design.check_intermediates()?;
        let cuts = match cfg.target_mhz {
            Some(f) => crate::cost::cuts::choose(&design, f, cfg.part())?,
            None => design
                .stages
                .iter()
                .map(|&k| Cut::none(crate::cost::cuts::paths(k)))
                .collect(),
        };
        design.set_cuts(cuts)?;
        Ok(design)
    }

    /// Every full-width intermediate must fit the f64 mantissa (the golden model is then
    /// exact); the widest ones are named here.
    fn check_intermediates(&self) -> Result<()> {
        let f = &self.fmt;
        if self.has_vectors() {
            check_mantissa("dot-product sum", dot_product::full_width(f.vin))?;
            if self.cfg.model == FrontEnd::Phong {
                check_mantissa("reflect 2 (L.N) N - L", reflect::full_width(f.d, f.vin))?;
            }
        }
        if self.cfg.arg == ArgMode::Angle && self.explog.is_none() {
            check_mantissa("square-root radicand", 2 * f.s.frac_bits + 2)?;
            // From the constants' actual codes (k2 is small): p's and q's full-width sums.
            let a = &self.angle;
            let u_max = (1i64 << f.u.frac_bits) as f64; // u <= 1
            let p_full = (a.k1 << (f.u.frac_bits - 1)) as f64 + a.k2 as f64 * u_max;
            let p_max = a.k1 as f64 + 2.0 * a.k2 as f64 + 1.0; // p = k1 + k2 s^2, s^2 <= 2
            check_mantissa("angle polynomial k1 + k2 s^2", bits_of(p_full))?;
            check_mantissa("angle polynomial p s^2", bits_of(p_max * u_max))?;
            check_mantissa("angle s (1 + q)", f.s.width() + f.q.width() + 1)?;
        }
        Ok(())
    }

    /// Installs `cuts` (one per stage) and the register list they give.
    pub fn set_cuts(&mut self, cuts: Vec<Cut>) -> Result<()> {
        assert_eq!(cuts.len(), self.stages.len());
        if self.cfg.micro == Micro::Shared
            && self
                .stages
                .iter()
                .zip(&cuts)
                .any(|(k, c)| matches!(k, StageKind::Horner1 | StageKind::Horner2) && c.depth > 1)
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

    /// Which shared resource register `reg`'s logic uses, if any. In `shared`, both Horner
    /// stages use the one multiplier; the initiation interval follows from this (see
    /// `clock`).
    pub fn resource(&self, reg: usize) -> Option<&'static str> {
        let (stage, _) = self.registers[reg];
        match (self.cfg.micro, self.stages[stage]) {
            (Micro::Shared, StageKind::Horner1 | StageKind::Horner2) => Some("horner_mul"),
            _ => None,
        }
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

    /// The explog unit's blocks; panics on the paper unit (callers match on the unit).
    pub fn xl(&self) -> &Explog {
        self.explog
            .as_ref()
            .expect("an explog stage in a paper-unit design")
    }
}
