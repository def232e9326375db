//! The units behind the shared front end: the one place that lists them. A design's
//! back end is one [`Back`] variant, holding that unit's blocks and formats only, so a
//! paper design carries no explog state and the reverse.
//!
//! ```text
//!   front end (dot, reflect: `device::front`) --d--> Back::Paper  (argument, ROM, Horner)
//!                                                    Back::Explog (log2, mul_n, exp2)
//! ```
//!
//! Adding a unit: its blocks (`device::blocks`), a file here with its struct and one
//! `device::stage::Stage` per stage (with their `datapath::StageKind`s, `STAGES` rows and
//! `stage_list` part), a variant below, the arms of [`with_stage!`], a `config::Unit`
//! value, and its RTL top; then the matches on `Back` the compiler names.

pub mod explog;
pub mod paper;

use crate::Result;
use crate::device::config::{Config, Unit, Widths};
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
            Back::Explog(_) => None,
        }
    }

    /// The explog unit, if it is this one.
    pub fn explog(&self) -> Option<&Explog> {
        match self {
            Back::Explog(x) => Some(x),
            Back::Paper(_) => None,
        }
    }

    /// Whether the unit reads the front end's `d` (all but the paper unit's core mode,
    /// whose argument is a port).
    pub fn has_vectors(&self) -> bool {
        match self {
            Back::Paper(p) => p.arg != Argument::Core,
            Back::Explog(_) => true,
        }
    }
}

/// Runs `$body` with `$S` the stage type of `$kind` (its `device::stage::Stage`) and `$p`
/// its part of the design: `$front` (a `&Front`) for the front end's stages, the unit of
/// `$back` (a `&Back`) for the unit's. The one place that finds a stage from its kind:
/// every model, the estimate, the cut chooser and the VCD go through it. With `$kind` a
/// constant (the fast pipeline's stage list) the match folds to the one stage.
macro_rules! with_stage {
    ($kind:expr, $front:expr, $back:expr, |$S:ident, $p:ident| $body:expr) => {{
        use $crate::device::datapath::StageKind as K;
        use $crate::device::units::{Back as B, explog as x, paper as u};
        use $crate::device::front as f;
        // Every kind has its arm (no wildcard: a new `StageKind` is named here); a unit's
        // stage finds its unit's variant of `$back`, any other is a design without the stage.
        match $kind {
            K::Dot => with_stage!(@front $front, $S = f::Dot, $p, $body),
            K::DotLn => with_stage!(@front $front, $S = f::DotLn, $p, $body),
            K::Reflect => with_stage!(@front $front, $S = f::Reflect, $p, $body),
            K::DotVr => with_stage!(@front $front, $S = f::DotVr, $p, $body),
            K::AngleRoot => with_stage!(@unit $back, Paper, $S = u::AngleRoot, $p, $body),
            K::AngleX => with_stage!(@unit $back, Paper, $S = u::AngleX, $p, $body),
            K::CosineT => with_stage!(@unit $back, Paper, $S = u::CosineT, $p, $body),
            K::Fetch => with_stage!(@unit $back, Paper, $S = u::Fetch, $p, $body),
            K::Horner1 => with_stage!(@unit $back, Paper, $S = u::Horner1, $p, $body),
            K::Horner2 => with_stage!(@unit $back, Paper, $S = u::Horner2, $p, $body),
            K::LogNorm => with_stage!(@unit $back, Explog, $S = x::LogNorm, $p, $body),
            K::LogT => with_stage!(@unit $back, Explog, $S = x::LogT, $p, $body),
            K::LogL => with_stage!(@unit $back, Explog, $S = x::LogL, $p, $body),
            K::MulN => with_stage!(@unit $back, Explog, $S = x::MulN, $p, $body),
            K::ExpT => with_stage!(@unit $back, Explog, $S = x::ExpT, $p, $body),
            K::ExpY => with_stage!(@unit $back, Explog, $S = x::ExpY, $p, $body),
        }
    }};
    (@front $front:expr, $S:ident = $t:ty, $p:ident, $body:expr) => {{
        #[allow(dead_code)]
        type $S = $t;
        let $p = $front;
        $body
    }};
    (@unit $back:expr, $v:ident, $S:ident = $t:ty, $p:ident, $body:expr) => {{
        #[allow(dead_code)]
        type $S = $t;
        // The stage's owner is the variant `$v` (checked at compile time against its row).
        const _: () = assert!(matches!(
            <$S as $crate::device::stage::Stage>::KIND.owner(),
            $crate::device::datapath::Owner::$v
        ));
        match $back {
            B::$v($p) => $body,
            _ => unreachable!(
                "stage {} is not one of this design's",
                <$S as $crate::device::stage::Stage>::KIND.name()
            ),
        }
    }};
}
pub(crate) use with_stage;
