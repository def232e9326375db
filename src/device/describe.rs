//! The one-line descriptions of a configuration: [`short`], the `config:` line of the
//! reports (sim, verify, bench, synth, estimate, render), and [`every_setting`], the head
//! of a vector set's `params.vh`, which names every setting so that the file tells its
//! configuration. They read only the design, so that every layer above it (the cost
//! estimate as much as the runs and the RTL tools) names a design the same way. Which
//! settings each line names, in which order and how, is the `line` column of the table of
//! settings (`device/config/settings.rs`).

use crate::device::config::{Param, Unit};
use crate::device::design::Design;
use std::fmt::Write as _;

/// One line naming the configuration: the settings of the table's short line (its `line`
/// column), the mode bare where the table says so.
pub fn short(d: &Design) -> String {
    let mut s = String::from("config:");
    for p in named(d, |p| p.line_places().1) {
        let v = p.value_text(&d.cfg);
        if p.line_places().2 {
            let _ = write!(s, " {v}");
        } else {
            let _ = write!(s, " {}={v}", p.name());
        }
    }
    s
}

/// The unit a [`short`] line describes (a report read back, a bench record): the line
/// starts with the unit's name, but for the paper unit, whose name the line leaves out as
/// its JSON does (the default).
pub fn unit_of_short(line: &str) -> Unit {
    line.strip_prefix("config: ")
        .and_then(|l| l.split(' ').next())
        .and_then(|w| w.parse().ok())
        .unwrap_or(Unit::Paper)
}

/// One line naming the configuration (every setting, so that a params.vh tells its config):
/// the unit's own settings only (an explog set's line names no paper width or point), in
/// the table's order of this line; the rounding points as `rounding: dot=.. out=..`.
pub fn every_setting(d: &Design) -> String {
    let mut s = String::from("config:");
    for p in named(d, |p| p.line_places().0) {
        let sep = if p == Param::Rounding { ": " } else { "=" };
        let _ = write!(s, " {}{sep}{}", p.name(), p.value_text(&d.cfg));
    }
    s
}

/// The settings a line names, in its order (`place`, 0: not in the line): those of `d`'s
/// unit and the shared ones, but those the configuration's JSON leaves out (the paper
/// unit's name, the product form, a full-range set's exponents).
fn named(d: &Design, place: impl Fn(Param) -> u32) -> Vec<Param> {
    let mut v: Vec<(u32, Param)> = Param::TABLE
        .iter()
        .filter(|p| p.unit().is_none_or(|u| u == d.cfg.unit) && !p.left_out(&d.cfg))
        .map(|&p| (place(p), p))
        .filter(|&(at, _)| at > 0)
        .collect();
    v.sort_by_key(|&(at, _)| at);
    v.into_iter().map(|(_, p)| p).collect()
}
