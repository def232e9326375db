//! Exhaustive checks over argument codes: for every exponent `n` in `1..=n_max` and every
//! code of the quadratic's argument, the output must be non-increasing in the argument
//! (no rings in the periphery), and the bit-true model must equal the float golden model.
//!
//! The argument is fed straight into the Horner stages (what `core` mode does with its
//! `x` port), so the check covers the angle, cosine and core coefficient tables alike.
//! Codes at and past the cut point give 0 by construction; the scan runs to the cut and a
//! few codes beyond it.

mod exhaustive;
mod explog;
mod report;
mod scan;
mod vectors;

pub use exhaustive::exhaustive;
pub(crate) use explog::composition_breaks;
pub use report::{Exhaustive, Mismatch, PerN, summary};
pub use scan::Options;
pub use vectors::input_for_d;

use crate::device::config::{ArgMode, FrontEnd, Unit};
use crate::device::datapath::stage_list;
use crate::device::datapath::{Input, Token};
use crate::device::design::Design;
use crate::device::units::{Back, Paper};
use crate::hw::fixed_point::Events;

/// The first violation found, if any.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Violation {
    pub n: u32,
    /// The argument code at which the output rose.
    pub x: i64,
    pub prev: i64,
    pub out: i64,
}

/// Outcome of a monotonicity scan.
#[derive(Clone, Copy, Debug, Default)]
pub struct Scan {
    /// Argument codes evaluated.
    pub points: u64,
    /// Overflow events met in the Horner stages.
    pub events: Events,
    pub violation: Option<Violation>,
}

/// The paper unit of `d`, for the checks of its Horner stages.
///
/// # Panics
///
/// On an explog design, which has none (those checks are the paper unit's).
pub fn paper(d: &Design) -> &Paper {
    match &d.back {
        Back::Paper(p) => p,
        Back::Explog(_) => panic!("a check of the paper unit's Horner stages on an explog design"),
    }
}

/// The output code for argument code `x` and exponent `n`, through the ROM read and the
/// Horner stages only: core mode's stages (`fetch`, `horner1`, `horner2`), whatever the
/// design's mode (a paper-unit design: see [`paper`]).
#[inline]
pub fn horner_out(d: &Design, x: i64, n: u32) -> Token {
    paper(d);
    let mut t = Token {
        input: Input {
            x,
            n,
            ..Input::default()
        },
        ..Token::default()
    };
    let (core, depth) = const { stage_list(Unit::Paper, FrontEnd::Blinn, ArgMode::Core) };
    d.eval_stages(&core[..depth], &mut t);
    t
}

/// Scans every argument code up to the cut (plus `beyond` codes past it) for every `n`.
pub fn monotone(d: &Design, beyond: i64) -> Scan {
    let mut scan = Scan::default();
    let p = paper(d);
    let x_max = p.fmt.x.max_raw();
    for n in d.codes() {
        let cut = p.rom.read(n).x_cut.min(x_max);
        let mut prev = i64::MAX;
        for x in 0..=(cut + beyond).min(x_max) {
            let t = horner_out(d, x, n);
            scan.points += 1;
            scan.events.add(t.events);
            if t.out > prev && scan.violation.is_none() {
                scan.violation = Some(Violation {
                    n,
                    x,
                    prev,
                    out: t.out,
                });
            }
            prev = t.out;
        }
    }
    scan
}

// ---------------------------------------------------------------------------------------
// `verify --exhaustive` (exhaustive.rs: the entry point and core mode; vectors.rs: the
// angle and cosine modes; explog.rs: the explog unit; scan.rs: what they share; report.rs:
// the report and its verdict).
//
//   core:    every x code (0 ..= 2^w_x - 1) x every n (1 ..= n_max), plus n = 0 and
//            n = n_max + 1 on every code:  fast = reference (`Design::eval`) = golden,
//            non-increasing in x, |out - cos^n(x) (2^w_out - 1)| per n and overall.
//   angle /  (a) every d code in [-64, 1 + 64 LSB] through the whole device (vectors built
//   cosine       to give exactly that d; n cycling over 0 ..= n_max + 1): fast = reference
//                = golden; x(d) non-increasing on (0, 1]; d > 1 gives x(1); d <= 0 gives 0.
//            (b) every x code (cosine: every code up to the cut + 64, past which the cut
//                comparator forces 0) x every n through the Horner stages: fast = reference
//                (= golden of the core-mode twin, which has the same ROM, in angle mode);
//                non-increasing in x, hence in the angle.
//            (c) out(d, n) = H_n(x(d)) over every d code in (0, 1] and every n: the error
//                against (d 2^-f_d)^n (the argument unit's and the quadratic's error; the
//                dot product's is not in it), exact from the interval endpoints of x(d)
//                (the ideal is monotone in d, the output constant on an interval).
