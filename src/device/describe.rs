//! The one-line descriptions of a configuration: [`short`], the `config:` line of the
//! reports (sim, verify, bench, synth, estimate, render), and [`every_setting`], the head
//! of a vector set's `params.vh`, which names every setting so that the file tells its
//! configuration. They read only the design, so that every layer above it (the cost
//! estimate as much as the runs and the RTL tools) names a design the same way.

use crate::device::config::Point;
use crate::device::design::Design;
use crate::device::units::Back;
use std::fmt::Write as _;

/// One line naming the configuration.
pub fn short(d: &Design) -> String {
    let c = &d.cfg;
    let w = &d.w;
    if let Back::Explog(x) = &d.back {
        return format!("config: explog {} {}", c.model, explog_settings(d, x));
    }
    let set = match &c.n_set {
        Some(set) => {
            let list: Vec<String> = set.iter().map(|n| n.to_string()).collect();
            format!(" n_set={}", list.join(","))
        }
        None => String::new(),
    };
    format!(
        "config: {} {} coef={} {} n_max={}{set} w_in={} w_d={} w_x={} w_coef={} w_out={} overflow={}",
        c.model,
        c.arg,
        c.coef,
        c.micro,
        c.n_max,
        w.w_in,
        w.w_d,
        w.w_x,
        w.w_coef,
        w.w_out,
        c.overflow
    )
}

/// One line naming the configuration (every setting, so that a params.vh tells its config):
/// the unit's own settings only (an explog set's line names no paper width or point).
pub fn every_setting(d: &Design) -> String {
    let Back::Explog(x) = &d.back else {
        let mut s = describe_paper(d);
        if let Some(set) = &d.cfg.n_set {
            let list: Vec<String> = set.iter().map(|n| n.to_string()).collect();
            let _ = write!(s, " n_set={}", list.join(","));
        }
        return s;
    };
    format!(
        "config: unit=explog model={} {}{}",
        d.cfg.model,
        explog_settings(d, x),
        points(d)
    )
}

/// The explog unit's settings after the front end's model, as both lines name them.
fn explog_settings(d: &Design, x: &crate::device::units::Explog) -> String {
    let (c, w, e) = (&d.cfg, &d.w, &x.w);
    // The distance form is named; the product form is not (every earlier line stays).
    let form = match c.dot_form {
        crate::device::config::DotForm::Product => "",
        crate::device::config::DotForm::Distance => "dot_form=distance ",
    };
    format!(
        "{form}n_max={} w_in={} w_d={} log_segments={} log_frac={} p_frac={} exp_segments={} exp_frac={} w_out={} overflow={}",
        c.n_max,
        w.w_in,
        w.w_d,
        e.log_segments,
        e.log_frac,
        e.p_frac,
        e.exp_segments,
        e.exp_frac,
        w.w_out,
        c.overflow
    )
}

/// ` rounding: dot=... out=...`: the mode of every point of the design's unit, in its order.
fn points(d: &Design) -> String {
    let mut s = " rounding:".to_string();
    for p in Point::of(d.cfg.unit) {
        let _ = write!(s, " {}={}", p.name(), d.cfg.rounding.get(p));
    }
    s
}

/// [`every_setting`] of the paper unit's settings (the whole line of its sets).
fn describe_paper(d: &Design) -> String {
    let c = &d.cfg;
    let w = &d.w;
    format!(
        "config: model={} arg={} coef={} micro={} n_max={} tol={} w_in={} w_d={} w_x={} w_coef={} w_out={} overflow={}{}",
        c.model,
        c.arg,
        c.coef,
        c.micro,
        c.n_max,
        c.tol,
        w.w_in,
        w.w_d,
        w.w_x,
        w.w_coef,
        w.w_out,
        c.overflow,
        points(d)
    )
}
