//! The units behind the shared front end: the one place that lists them. A design's
//! back end is one [`Back`] variant, holding that unit's blocks and formats only, so a
//! paper design carries no explog state and the reverse.
//!
//! ```text
//!   front end (dot, reflect: `device::front`) --d--> Back::Paper  (argument, ROM, Horner)
//!                                                    Back::Explog (log2, mul_n, exp2)
//! ```
//!
//! Adding a unit: its blocks (`device::blocks`), a file here with its struct, its stages
//! (`datapath::StageKind`, `stage_list`) and their evaluation, a variant below and a
//! `config::Unit` value, and its RTL top; then the matches on `Back` the compiler names.

pub mod explog;
pub mod paper;

use crate::Result;
use crate::cost::StageLogic;
use crate::device::config::{Config, Unit, Widths};
use crate::device::datapath::{StageKind, Token};
use crate::device::formats::Formats;

pub use explog::{Explog, ExplogFormats};
pub use paper::{Argument, Paper};

/// The unit of a design, with its own blocks and formats.
// A design holds one `Back`, never a collection of them: the size difference costs nothing,
// and boxing the larger variant would add a pointer chase to every stage of the models.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Back {
    /// Romanyuk et al.: the argument unit, the coefficient ROM and Horner.
    Paper(Paper),
    /// `exp2(n log2 c)`: log2, the multiplier by n, exp2.
    Explog(Explog),
}

impl Back {
    /// The unit `cfg.unit` compiled for widths `w` (the shared formats `fmt`).
    pub fn new(cfg: &Config, w: &Widths, fmt: &Formats) -> Result<Back> {
        Ok(match cfg.unit {
            Unit::Paper => Back::Paper(Paper::new(cfg, w, fmt)?),
            Unit::Explog => Back::Explog(Explog::new(cfg, w)?),
        })
    }

    /// The unit's stage `kind` on token `o` (a stage of the front end is not the unit's).
    #[inline(always)]
    pub fn run_stage(&self, kind: StageKind, o: &mut Token, ev: &mut i64) {
        match self {
            Back::Paper(p) => p.run_stage(kind, o, ev),
            Back::Explog(x) => x.run_stage(kind, o, ev),
        }
    }

    /// The full-width intermediates of the unit fit the f64 mantissa (checked after the
    /// front end's).
    pub fn check_intermediates(&self) -> Result<()> {
        match self {
            Back::Paper(p) => p.check_intermediates(),
            Back::Explog(_) => Ok(()),
        }
    }

    /// The paper unit, if it is this one.
    pub fn paper(&self) -> Option<&Paper> {
        match self {
            Back::Paper(p) => Some(p),
            _ => None,
        }
    }

    /// The explog unit, if it is this one.
    pub fn explog(&self) -> Option<&Explog> {
        match self {
            Back::Explog(x) => Some(x),
            _ => None,
        }
    }

    /// Whether the unit reads the front end's `d` (all but the paper unit's core mode,
    /// whose argument is a port).
    pub fn has_vectors(&self) -> bool {
        !matches!(
            self,
            Back::Paper(Paper {
                arg: Argument::Core,
                ..
            })
        )
    }
}

/// The unit's stages as the cost model, the cut chooser and the VCD see them (each unit's
/// own file says what its stages are).
impl Back {
    pub fn logic(&self, kind: StageKind) -> StageLogic {
        match self {
            Back::Paper(p) => p.logic(kind),
            Back::Explog(x) => x.logic(kind),
        }
    }

    pub fn register_bits(&self, kind: StageKind) -> u32 {
        match self {
            Back::Paper(p) => p.register_bits(kind),
            Back::Explog(x) => x.register_bits(kind),
        }
    }

    pub fn through_bits(&self, kind: StageKind) -> u32 {
        match self {
            Back::Paper(p) => p.through_bits(kind),
            Back::Explog(x) => x.through_bits(kind),
        }
    }

    pub fn fields(&self, kind: StageKind) -> Vec<(&'static str, u32)> {
        match self {
            Back::Paper(p) => p.fields(kind),
            Back::Explog(x) => x.fields(kind),
        }
    }

    pub fn values(&self, kind: StageKind, t: &Token, v: &mut Vec<u64>) {
        match self {
            Back::Paper(p) => p.values(kind, t, v),
            Back::Explog(x) => x.values(kind, t, v),
        }
    }
}
