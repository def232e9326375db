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
//! `device::stage::Stage` per stage (with their `datapath::StageKind`s and `STAGES` rows),
//! a variant below, its stages' rows in [`with_stage!`]'s table, a `config::Unit` value,
//! and its RTL top; then every match on `Unit` and `Back` the compiler names (none has a
//! wildcard; docs/design.md section 0 lists them and the few places left by hand).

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
            Back::Paper(p) => !matches!(p.arg, Argument::Core),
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
    ($kind:expr, $front:expr, $back:expr, |$S:ident, $p:ident| $body:expr) => {
        with_stage!(@table $kind, $front, $back, $S, $p, $body;
            front: Dot, DotLn, Reflect, DotVr;
            unit: AngleRoot Paper u, AngleX Paper u, CosineT Paper u, Fetch Paper u,
                Horner1 Paper u, Horner2 Paper u, LogNorm Explog x, LogT Explog x,
                LogL Explog x, MulN Explog x, ExpT Explog x, ExpY Explog x)
    };
    // Each stage kind, its `Stage` type (named as the kind, in its owner's module) and, for
    // a unit's stage, the `Back` variant that holds its part.
    (@table $kind:expr, $front:expr, $back:expr, $S:ident, $p:ident, $body:expr;
        front: $($fk:ident),+; unit: $($uk:ident $uv:ident $um:ident),+) => {{
        use $crate::device::datapath::{Owner, StageKind as K};
        use $crate::device::units::{Back as B, explog as x, paper as u};
        use $crate::device::front as f;
        // At compile time: every kind is in the table (a match without a wildcard, so a new
        // `StageKind` is named here), and a unit's stage reads the variant of its owner.
        const _: () = match K::Dot {
            $(K::$fk)|+ | $(K::$uk)|+ => (),
        };
        $(const _: () = assert!(matches!(
            <$um::$uk as $crate::device::stage::Stage>::KIND.owner(),
            Owner::$uv
        ));)+
        match ($kind, $back) {
            $((K::$fk, _) => with_stage!(@front $front, $S = f::$fk, $p, $body),)+
            $((K::$uk, B::$uv($p)) => with_stage!(@unit $S = $um::$uk, $body),)+
            // Only a design of another unit than the stage's gets here (a caller's bug).
            (k, _) => unreachable!("stage {} is not one of this design's", k.name()),
        }
    }};
    (@front $front:expr, $S:ident = $t:ty, $p:ident, $body:expr) => {{
        #[allow(dead_code)]
        type $S = $t;
        let $p = $front;
        $body
    }};
    (@unit $S:ident = $t:ty, $body:expr) => {{
        #[allow(dead_code)]
        type $S = $t;
        $body
    }};
}
pub(crate) use with_stage;
