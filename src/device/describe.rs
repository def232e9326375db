//! The one-line descriptions of a configuration: [`short`], the `config:` line of the
//! reports (sim, verify, bench, synth, estimate, render), and [`every_setting`], the head
//! of a vector set's `params.vh`, which names every setting so that the file tells its
//! configuration. They read only the design, so that every layer above it (the cost
//! estimate as much as the runs and the RTL tools) names a design the same way.

use crate::device::design::Design;
use crate::device::units::Back;
use std::fmt::Write as _;

/// One line naming the configuration.
pub fn short(d: &Design) -> String {
    let c = &d.cfg;
    let w = &d.w;
    if let Back::Explog(x) = &d.back {
        let e = &x.w;
        return format!(
            "config: explog {} n_max={} w_in={} w_d={} log_segments={} log_frac={} p_frac={} exp_segments={} exp_frac={} w_out={} overflow={}",
            c.model,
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
        );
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
    let (c, w, e, r) = (&d.cfg, &d.w, &x.w, &d.cfg.rounding);
    format!(
        "config: unit=explog model={} n_max={} w_in={} w_d={} log_segments={} log_frac={} p_frac={} exp_segments={} exp_frac={} w_out={} overflow={} rounding: dot={} reflect={} log={} p={} exp={} out={}",
        c.model,
        c.n_max,
        w.w_in,
        w.w_d,
        e.log_segments,
        e.log_frac,
        e.p_frac,
        e.exp_segments,
        e.exp_frac,
        w.w_out,
        c.overflow,
        r.dot,
        r.reflect,
        r.log,
        r.p,
        r.exp,
        r.out
    )
}

/// [`every_setting`] of the paper unit's settings (the whole line of its sets).
fn describe_paper(d: &Design) -> String {
    let c = &d.cfg;
    let w = &d.w;
    let r = &c.rounding;
    format!(
        "config: model={} arg={} coef={} micro={} n_max={} tol={} w_in={} w_d={} w_x={} w_coef={} w_out={} overflow={} rounding: dot={} reflect={} sqrt={} poly={} x={} t={} out={}",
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
        r.dot,
        r.reflect,
        r.sqrt,
        r.poly,
        r.x,
        r.t,
        r.out
    )
}
