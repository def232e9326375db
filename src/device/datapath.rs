//! The device's datapath: its stages in pipeline order ([`StageKind`], [`stage_list`]),
//! what every consumer knows of a stage kind written once ([`StageInfo`], one row of
//! [`STAGES`] per kind: its name, which part computes it, its cut masks, its shared
//! resource, its ROM read, its RTL module),
//! each a pure function of the token in the register before it ([`Token`]; the
//! evaluation is the kind's `device::stage::Stage`, from the front end's and the unit's
//! blocks, which `Design::eval_stage` runs). The
//! bit-true model runs the stages back to back; the cycle-accurate model (`cycle`) runs the
//! same stages through the clocking machinery.
//!
//! ```text
//!  blinn:  N,H,n --[dot]--|r|--+
//!  phong:  N,L,V,n --[dot_ln]--|r|--[reflect]--|r|--[dot_vr]--|r|--+
//!                                                                  |  d
//!  angle:   +--[angle_root]--|r|--[angle_x + ROM read]--|r|--+
//!  cosine:  +--[cosine_t + ROM read]--|r|-------------------+  x, word(n)
//!  core:    x,n --[fetch + ROM read]--|r|-------------------+
//!                                                            |
//!           +--[horner1: cut, x' = x 2^e, t = A x' + B]--|r|--[horner2: y = t x' + C, clamp]--|r|--> out
//! ```
//!
//! Latency = number of stages: blinn/angle 5, phong/angle 7, blinn/cosine 4, phong/cosine 6,
//! core 3, in both micro-architectures; the interval is 1 (`parallel`) or 2 (`shared`).
//! With `target_mhz`, a stage's block may be cut into several registers (`cost::cuts`):
//! the latency is then the number of registers, the interval does not change.

use crate::device::blocks::angle_unit::Root;
use crate::device::blocks::coeff_rom::Word;
use crate::device::blocks::exp2_unit::Split;
use crate::device::blocks::horner::Step1;
use crate::device::blocks::log2_unit::Norm;
use crate::device::config::{ArgMode, FrontEnd, Unit};
use crate::hw::fixed_point::Events;
use serde::Serialize;

/// The input port values, as codes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Input {
    /// Blinn: `[N, H, 0]`; phong: `[N, L, V]`; core: unused. Format `vin`.
    pub v: [[i64; 3]; 3],
    /// Core mode's argument port, format `x`.
    pub x: i64,
    /// The specular exponent.
    pub n: u32,
}

/// Flags a token collects on its way (reported, never silent).
pub mod flag {
    /// `d <= 0`: back-facing, output 0.
    pub const BACK: u8 = 1;
    /// `d > 1` (a not-quite-unit vector) was clamped to 1.
    pub const D_CLAMPED: u8 = 2;
    /// `n = 0` or `n > n_max`: the ROM read the zero word, output 0.
    pub const N_BAD: u8 = 4;
    /// The argument lies at or past the cut point: output 0.
    pub const BEYOND: u8 = 8;
    /// Phong: `L . N <= 0` (the code `ln` of stage `dot_ln`), the light is behind the
    /// surface: set by `reflect`, carried in its register, and `dot_vr` gives `d = 0`, so the
    /// sample is back-facing (`BACK` too) and its output 0 whatever `V . R` is.
    pub const LIGHT_BEHIND: u8 = 16;

    /// `bit` in the lanes where `m` is set, 0 elsewhere (flags kept in lanes).
    #[inline(always)]
    pub fn lanes<L: crate::hw::lane::Lane>(m: L::Mask, bit: u8) -> L {
        L::select(m, L::splat(bit as i64), L::splat(0))
    }

    /// `bit` where `m`, for one sample.
    #[inline(always)]
    pub fn one(m: bool, bit: u8) -> u8 {
        lanes::<i64>(m, bit) as u8
    }
}

/// What a pipeline register holds: the inputs and every signal computed so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Token {
    pub input: Input,
    /// Phong: `L . N`.
    pub ln: i64,
    /// Phong: the mirror vector.
    pub r: [i64; 3],
    /// The cosine of the angle from the dot-product unit.
    pub d: i64,
    /// Angle unit stage 1 outputs.
    pub root: Root<i64>,
    /// The argument (angle or t).
    pub x: i64,
    /// The ROM word of `n`.
    pub rom: Word<i64>,
    /// Horner stage 1 outputs.
    pub step1: Step1<i64>,
    /// Horner stage 2 output, before the clamp.
    pub y: i64,
    /// The output code.
    pub out: i64,
    pub flags: u8,
    pub events: Events,
    /// The explog unit's signals.
    pub xl: ExplogSignals,
}

/// What the explog unit's registers hold beside the front end's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExplogSignals {
    /// Stage log_norm's outputs.
    pub norm: Norm<i64>,
    /// The log table's Horner step 1.
    pub lt: i64,
    /// `L = log2 c`.
    pub l: i64,
    /// `P = n L`.
    pub p: i64,
    /// Stage exp_t's split of `P`.
    pub split: Split<i64>,
    /// The exp table's Horner step 1.
    pub et: i64,
}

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

/// Which part of a design computes a stage (its `device::stage::Stage` is implemented in
/// that part's file, and `units::with_stage!` hands it that part).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Owner {
    /// The shared front end (`device::front`).
    Front,
    /// The paper unit (`units::paper`).
    Paper,
    /// The explog unit (`units::explog`).
    Explog,
}

/// What every model and tool knows of a stage kind apart from a design's formats, written
/// once: the row of [`STAGES`] for the kind. The formats' side (the evaluation, the logic,
/// the register's bits and VCD fields) is its `device::stage::Stage`, in its owner's file.
#[derive(Clone, Copy, Debug)]
pub struct StageInfo {
    pub kind: StageKind,
    /// Its name: the VCD's and the RTL's `<name>_*` registers, `DEPTH_<NAME>`, the report.
    pub name: &'static str,
    pub owner: Owner,
    /// Its cut masks in `params.vh`, one per parallel path of its logic (name, comment);
    /// none where its block takes no `CUT` parameter (a register or a table read).
    pub cut_masks: &'static [(&'static str, &'static str)],
    /// Whether, in the `shared` micro-architecture, it uses the one Horner multiplier
    /// (the initiation interval follows; such a stage is never cut).
    pub shares_multiplier: bool,
    /// Whether it reads the coefficient ROM (the ROM's area is booked on it, its read
    /// delay on the next stage's path).
    pub reads_rom: bool,
    /// Whether the VCD shows its cut registers' valid bits as one vector (`<name>_c_valid`,
    /// as the RTL's angle_root has them) rather than one signal each.
    pub cut_valids_as_vector: bool,
    /// Whether `params.vh` names its cut masks only when one is set (behind the define
    /// `CHEBRDF_CUT_<NAME>`, which makes `tb_brdf` pass them and its `DEPTH_*` on): a stage
    /// whose cut came after pipelined sets were published, so that those keep their bytes.
    pub masks_when_set: bool,
    /// The `rtl_model/` modules that compute it (none for the paper unit's core-mode
    /// fetch, a register of `brdf_unit` itself).
    pub rtl: &'static [&'static str],
}

/// The comment of a single cut mask.
const BLOCK: &str = "cuts of the stage's block";

/// A row of [`STAGES`] with the common defaults.
const fn row(
    kind: StageKind,
    name: &'static str,
    owner: Owner,
    cut_masks: &'static [(&'static str, &'static str)],
    rtl: &'static [&'static str],
) -> StageInfo {
    StageInfo {
        kind,
        name,
        owner,
        cut_masks,
        shares_multiplier: false,
        reads_rom: false,
        cut_valids_as_vector: false,
        masks_when_set: false,
        rtl,
    }
}

/// Every stage kind, in the order of [`StageKind`] (a test checks it), each written once.
pub const STAGES: [StageInfo; 16] = {
    use Owner::*;
    use StageKind::*;
    [
        row(
            Dot,
            "dot",
            Front,
            &[("CUT_DOT", BLOCK)],
            &["brdf_dot_product"],
        ),
        row(
            DotLn,
            "dot_ln",
            Front,
            &[("CUT_DOT_LN", BLOCK)],
            &["brdf_dot_product"],
        ),
        row(
            Reflect,
            "reflect",
            Front,
            &[("CUT_REFLECT", BLOCK)],
            &["brdf_reflect"],
        ),
        row(
            DotVr,
            "dot_vr",
            Front,
            &[("CUT_DOT_VR", BLOCK)],
            &["brdf_dot_product"],
        ),
        StageInfo {
            cut_valids_as_vector: true,
            ..row(
                AngleRoot,
                "angle_root",
                Paper,
                &[
                    ("CUT_SQRT", "angle_root: square-root cuts"),
                    ("CUT_POLY", "angle_root: polynomial cuts"),
                ],
                &["brdf_angle_root"],
            )
        },
        StageInfo {
            reads_rom: true,
            ..row(
                AngleX,
                "angle_x",
                Paper,
                &[("CUT_ANGLE_X", BLOCK)],
                &["brdf_angle_x"],
            )
        },
        StageInfo {
            reads_rom: true,
            ..row(CosineT, "cosine_t", Paper, &[], &["brdf_cosine_unit"])
        },
        StageInfo {
            reads_rom: true,
            ..row(Fetch, "fetch", Paper, &[], &[])
        },
        StageInfo {
            shares_multiplier: true,
            ..row(
                Horner1,
                "horner1",
                Paper,
                &[("CUT_HORNER1", BLOCK)],
                &["brdf_horner"],
            )
        },
        StageInfo {
            shares_multiplier: true,
            ..row(
                Horner2,
                "horner2",
                Paper,
                &[("CUT_HORNER2", BLOCK)],
                &["brdf_horner", "brdf_clamp"],
            )
        },
        StageInfo {
            cut_valids_as_vector: true,
            masks_when_set: true,
            ..row(
                LogNorm,
                "log_norm",
                Explog,
                &[("CUT_LOG_NORM", BLOCK)],
                &["brdf_log2"],
            )
        },
        row(
            LogT,
            "log_t",
            Explog,
            &[("CUT_LOG_T", BLOCK)],
            &["brdf_seg_step"],
        ),
        row(
            LogL,
            "log_l",
            Explog,
            &[("CUT_LOG_L", BLOCK)],
            &["brdf_seg_step"],
        ),
        row(
            MulN,
            "mul_n",
            Explog,
            &[("CUT_MUL_N", BLOCK)],
            &["brdf_mul_n"],
        ),
        row(
            ExpT,
            "exp_t",
            Explog,
            &[("CUT_EXP_T", BLOCK)],
            &["brdf_exp2", "brdf_seg_rom", "brdf_seg_step"],
        ),
        row(
            ExpY,
            "exp_y",
            Explog,
            &[("CUT_EXP_Y", BLOCK)],
            &["brdf_seg_step", "brdf_clamp"],
        ),
    ]
};

impl StageKind {
    /// The kind's row of [`STAGES`].
    pub const fn info(self) -> &'static StageInfo {
        &STAGES[self as usize]
    }

    /// Number of parallel paths of the stage's logic (its cut masks): the angle unit's
    /// square root and polynomial side by side, one path elsewhere.
    pub const fn paths(&self) -> usize {
        let n = self.info().cut_masks.len();
        if n > 1 { n } else { 1 }
    }

    pub const fn name(&self) -> &'static str {
        self.info().name
    }

    /// Which part of the design computes it.
    pub const fn owner(&self) -> Owner {
        self.info().owner
    }
}

/// Largest number of stages of any configuration (phong, explog).
pub const MAX_DEPTH: usize = 9;

/// The stages of a configuration, in order, and their number. A `const fn`, so that the fast
/// kernels can fix the stage list at compile time from the same definition.
pub const fn stage_list(
    unit: Unit,
    model: FrontEnd,
    arg: ArgMode,
) -> ([StageKind; MAX_DEPTH], usize) {
    use StageKind::*;
    // The front end, where the unit reads the vectors (all but the paper unit's core mode,
    // whose argument is a port).
    let vectors = match unit {
        Unit::Paper => !matches!(arg, ArgMode::Core),
        Unit::Explog => true,
    };
    let front: &[StageKind] = match model {
        _ if !vectors => &[],
        FrontEnd::Blinn => &[Dot],
        FrontEnd::Phong => &[DotLn, Reflect, DotVr],
    };
    let back: &[StageKind] = match unit {
        Unit::Paper => match arg {
            ArgMode::Angle => &[AngleRoot, AngleX, Horner1, Horner2],
            ArgMode::Cosine => &[CosineT, Horner1, Horner2],
            ArgMode::Core => &[Fetch, Horner1, Horner2],
        },
        Unit::Explog => &[LogNorm, LogT, LogL, MulN, ExpT, ExpY],
    };
    let mut s = [Fetch; MAX_DEPTH];
    let mut n = 0;
    while n < front.len() {
        s[n] = front[n];
        n += 1;
    }
    let mut i = 0;
    while i < back.len() {
        s[n + i] = back[i];
        i += 1;
    }
    (s, n + back.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Row `i` of the table is the kind whose discriminant is `i`, each name once, and
    /// every module a row names is a file of `rtl_model/` that its unit's top (or the
    /// front end) instantiates.
    #[test]
    fn the_table_is_in_kind_order_and_names_real_modules() {
        let rtl = concat!(env!("CARGO_MANIFEST_DIR"), "/rtl_model");
        let top = |o: Owner| {
            let f = match o {
                Owner::Front => "brdf_front.v",
                Owner::Paper => "brdf_unit.v",
                Owner::Explog => "brdf_explog.v",
            };
            std::fs::read_to_string(format!("{rtl}/{f}")).unwrap()
        };
        for (i, s) in STAGES.iter().enumerate() {
            assert_eq!(s.kind as usize, i, "{}", s.name);
            assert_eq!(STAGES.iter().filter(|t| t.name == s.name).count(), 1);
            for m in s.rtl {
                assert!(
                    std::path::Path::new(&format!("{rtl}/{m}.v")).exists(),
                    "{m}"
                );
                assert!(top(s.owner).contains(&format!("{m} #(")), "{}: {m}", s.name);
            }
        }
    }
}
