//! `verify --exhaustive` for the explog unit: every `d` code through the whole unit, every
//! `n`, and monotonicity both directly and by composition.
//!
//! ```text
//!   (a) every d code in [-64, 1 + 64 LSB] through the whole device, inputs built to give
//!       exactly that d, n cycling over 0..=n_max+1: fast = reference = float golden;
//!       d <= 0 gives 0, d > 1 the output of d = 1
//!   (b) monotone by composition: L(d) non-decreasing over every d code in (0, 1] and
//!       2^P non-decreasing over every P code in [-(i_max + 1), 0]; P = n L is monotone in L
//!       for every n >= 0 (a product, a clamp from below and a rounding, each monotone), so
//!       out(d, n) is non-increasing in the angle for every n
//!   (c) for every n in 1..=n_max: every d code from 1 down to where the output is 0 and the
//!       ideal below half an LSB (below that both stay so: the output by (b), the ideal
//!       because it falls with d), checked non-increasing as d falls, and the max
//!       |out - (d 2^-f_d)^n (2^w_out - 1)|: the unit's error from d on (the dot product's
//!       own rounding of the vectors is `sim`'s)
//!   (d) n = 0 and n in n_max+1..=n_max+2 give 0 on every d code in (0, 1]
//! ```

use super::report::{Exhaustive, PerN, Tally, finish, new_report};
use super::scan::{Options, bar, d_codes, ideal_lsb};
use super::{Violation, input_for_d};
use crate::device::datapath::StageKind;
use crate::device::datapath::Token;
use crate::device::design::Design;
use crate::device::units::Explog;
use crate::hw::fixed_point::Events;
use crate::models::fast::Fast;
use crate::models::golden;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Mutex;

pub(super) fn exhaustive_explog(d: &Design, xl: &Explog, o: &Options) -> crate::Result<Exhaustive> {
    let fast = o.fast(d)?;
    let mut r = new_report(d);
    let fd = d.fmt.d.frac_bits;
    let one = 1i64 << fd;
    let n_max = d.cfg.n_max;
    let pb = bar(o.progress, 3 + n_max as u64, "steps");

    // (a) Every d code through the whole device, all three models.
    let (d_lo, d_hi) = d_codes(d);
    r.space.push(format!(
        "explog {}: (a) every d code {d_lo}..={d_hi} ({}) through the whole device, inputs built to give exactly that d, n cycling over 0..={}: fast = reference = float golden; d <= 0 gives 0, d > 1 the output of d = 1",
        d.cfg.model,
        d.fmt.d,
        n_max + 1
    ));
    #[derive(Default)]
    struct Sweep {
        tally: Tally,
        misses: u64,
        edges_bad: u64,
    }
    let sweep = (d_lo..=d_hi)
        .into_par_iter()
        .fold(Sweep::default, |mut s, dc| {
            let n = ((dc - d_lo) as u64 % (n_max as u64 + 2)) as u32;
            let Some(inp) = input_for_d(d, dc, n) else {
                s.misses += 1;
                return s;
            };
            let tok = d.eval(&inp);
            if tok.d != dc {
                s.misses += 1;
                return s;
            }
            let f = fast.eval(&inp).out;
            s.tally
                .record(n, dc, f, tok.out, golden::eval(d, &inp), false);
            let edge_bad = (dc <= 0 && f != 0) || (dc > one && fast.explog_from_d(one, n).out != f);
            s.edges_bad += edge_bad as u64;
            s
        })
        .reduce(Sweep::default, |mut a, b| {
            a.tally = a.tally.merge(b.tally);
            a.misses += b.misses;
            a.edges_bad += b.edges_bad;
            a
        });
    pb.inc(1);
    sweep.tally.report(&mut r);
    r.construction_misses = sweep.misses;
    r.d_edges_ok = Some(sweep.edges_bad == 0);

    // (b) Monotone by composition: L over every d code, 2^P over every P code.
    let (l_rises, e_falls) = composition_breaks(d, xl);
    pb.inc(2);
    let p_lo = -((xl.exp.i_max as i64 + 1) << xl.fmt.p.frac_bits);
    r.space.push(format!(
        "(b) monotone by composition: L = log2 c non-decreasing over every d code in 1..={one}, 2^P non-decreasing over every P code in {p_lo}..=0 ({}); P = n L monotone in L for n >= 0",
        xl.fmt.p
    ));
    r.argument_monotone = Some(l_rises.is_none() && e_falls.is_none());
    if let Some(dc) = l_rises {
        r.violation = Some(Violation {
            n: 0,
            x: dc,
            prev: log_of(d, dc - 1),
            out: log_of(d, dc),
        });
    } else if let Some(p) = e_falls {
        r.violation = Some(Violation {
            n: 0,
            x: p,
            prev: exp_of(d, p - 1),
            out: exp_of(d, p),
        });
    }

    // (c) Every n: d from 1 down to the end of the highlight.
    r.space.push(format!(
        "(c) every n in 1..={n_max}: every d code from {one} down to where the output is 0 and (d 2^-{fd})^n (2^w_out - 1) < 0.5: fast codes non-increasing as d falls, max |out - (d 2^-{fd})^n (2^w_out - 1)|"
    ));
    let full = d.fmt.full_scale();
    let dl = d.fmt.d.lsb();
    struct NScan {
        points: u64,
        err: f64,
        at: i64,
        violation: Option<Violation>,
        events: Events,
        zero_at: i64,
    }
    // One job per n: a scan's length falls from every d code (n = 1) to a few hundred
    // (n = n_max), and rayon's halving split of the range left one thread the heavy low n
    // (1.7 : 1 CPU between the two threads on the defaults); single-n jobs are stolen
    // one by one and even out.
    let scans: Vec<NScan> = (1..n_max + 1)
        .into_par_iter()
        .with_max_len(1)
        .map(|n| {
            const BLOCK: usize = 4096;
            let mut buf = [0u16; BLOCK];
            let mut s = NScan {
                points: 0,
                err: 0.0,
                at: one,
                violation: None,
                events: Events::default(),
                zero_at: 0,
            };
            let mut prev = -1i64; // the output at the larger d
            let mut hi = one;
            'scan: while hi >= 1 {
                let lo = (hi - BLOCK as i64 + 1).max(1);
                let len = (hi - lo + 1) as usize;
                s.events.add(fast.explog_codes(n, lo, &mut buf[..len]));
                for dc in (lo..=hi).rev() {
                    let c = buf[(dc - lo) as usize] as i64;
                    s.points += 1;
                    if prev >= 0 && c > prev && s.violation.is_none() {
                        s.violation = Some(Violation {
                            n,
                            x: dc,
                            prev,
                            out: c,
                        });
                    }
                    prev = c;
                    let id = ideal_lsb(dc as f64 * dl, n, full);
                    let e = (c as f64 - id).abs();
                    if e > s.err {
                        s.err = e;
                        s.at = dc;
                    }
                    if c == 0 && id < 0.5 {
                        s.zero_at = dc;
                        break 'scan;
                    }
                }
                hi = lo - 1;
            }
            pb.inc(1);
            s
        })
        .collect();
    for (i, s) in scans.iter().enumerate() {
        r.horner_points += s.points;
        if r.violation.is_none() {
            r.violation = s.violation;
        }
        r.saturations += s.events.saturations as u64;
        r.wraps += s.events.wraps as u64;
        r.per_n.push(PerN {
            n: i as u32 + 1,
            x_cut: s.zero_at,
            points: s.points,
            max_abs_err_lsb: s.err,
            at: s.at,
        });
    }
    r.monotone = r.violation.is_none();

    // (d) n outside the table's range.
    r.space.push(format!(
        "(d) n = 0 and n in {}..={} on every d code in 1..={one}: output 0",
        n_max + 1,
        n_max + 2
    ));
    let top = ((1u64 << d.w_n()) - 1).min(n_max as u64 + 2) as u32;
    let mut ns = vec![0u32];
    ns.extend(n_max + 1..=top.max(n_max + 1));
    r.n_out_of_range_zero = ns.par_iter().all(|&n| {
        let mut buf = vec![0u16; 4096];
        (1..=one).step_by(4096).all(|lo| {
            let len = (one - lo + 1).min(4096) as usize;
            fast.explog_codes(n, lo, &mut buf[..len]);
            buf[..len].iter().all(|&c| c == 0)
        })
    });
    pb.finish_and_clear();
    finish(&mut r);
    Ok(r)
}

/// `L = log2 c` of `d` code `dc`, through the log stages.
fn log_of(d: &Design, dc: i64) -> i64 {
    let mut t = Token {
        d: dc,
        ..Token::default()
    };
    d.eval_stages(
        &[StageKind::LogNorm, StageKind::LogT, StageKind::LogL],
        &mut t,
    );
    t.xl.l
}

/// The output code of `P` code `p`, through the exp stages.
fn exp_of(d: &Design, p: i64) -> i64 {
    let mut t = Token::default();
    t.xl.p = p;
    d.eval_stages(&[StageKind::ExpT, StageKind::ExpY], &mut t);
    t.out
}

/// Where the monotone composition breaks, if it does: the first `d` code in `2..=one` at
/// which `L` falls, and the first `P` code in `(-(i_max + 1), 0]` at which `2^P` falls.
/// Both `None` proves the output non-increasing as `d` falls for every `n >= 0` (check (b);
/// the certificate's walk stops on it where the output has reached 0).
///
/// Each half is a function of its block alone (the log2 block and the d width; the exp2
/// block, P's format and the output's: what `exp_of` reads), so each is kept per block,
/// keyed by the block's full `Debug` form (its tables, formats and roundings, every value
/// printed exactly): a search that moves the front end's widths (`chebrdf design`) walks
/// each block once.
pub(crate) fn composition_breaks(d: &Design, xl: &Explog) -> (Option<i64>, Option<i64>) {
    static L_SEEN: Memo = Mutex::new(None);
    static E_SEEN: Memo = Mutex::new(None);
    let l_key = format!("{:?} {:?}", xl.log, d.fmt.d);
    let e_key = format!("{:?} {:?} {:?}", xl.exp, xl.fmt.p, xl.fmt.out);
    let l = memo(&L_SEEN, l_key, || l_breaks(d));
    let e = memo(&E_SEEN, e_key, || e_breaks(d, xl));
    (l, e)
}

type Memo = Mutex<Option<HashMap<String, Option<i64>>>>;

/// The memo's value for `key`, computed by `f` when absent (outside the lock).
fn memo(m: &Memo, key: String, f: impl FnOnce() -> Option<i64>) -> Option<i64> {
    if let Some(v) = m
        .lock()
        .expect("not poisoned")
        .as_ref()
        .and_then(|h| h.get(&key))
    {
        return *v;
    }
    let v = f();
    m.lock()
        .expect("not poisoned")
        .get_or_insert_with(HashMap::new)
        .insert(key, v);
    v
}

/// The first `d` code in `2..=one` at which `L` falls.
fn l_breaks(d: &Design) -> Option<i64> {
    let one = 1i64 << d.fmt.d.frac_bits;
    // The log stages on one code in the fast model (what `log_of` runs on the reference
    // token, without a token per call: this walks every d code).
    let fast = Fast::new(d);
    let l_of = |dc: i64| fast.explog_l(dc);
    const CHUNK: i64 = 1 << 14;
    (0..(one + CHUNK - 1) / CHUNK)
        .into_par_iter()
        .find_map_first(|c| {
            let (a, b) = ((c * CHUNK).max(1), ((c + 1) * CHUNK).min(one));
            let mut prev = l_of(a);
            (a + 1..=b).find(|&dc| {
                let l = l_of(dc);
                let fell = l < prev;
                prev = l;
                fell
            })
        })
}

/// The first `P` code in `(-(i_max + 1), 0]` at which `2^P` falls.
fn e_breaks(d: &Design, xl: &Explog) -> Option<i64> {
    let p_lo = -((xl.exp.i_max as i64 + 1) << xl.fmt.p.frac_bits);
    (p_lo + 1..1)
        .into_par_iter()
        .find_first(|&p| exp_of(d, p) < exp_of(d, p - 1))
}
