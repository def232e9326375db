//! Exhaustive checks over argument codes: for every exponent `n` in `1..=n_max` and every
//! code of the quadratic's argument, the output must be non-increasing in the argument
//! (no rings in the periphery), and the bit-true model must equal the float golden model.
//!
//! The argument is fed straight into the Horner stages (what `core` mode does with its
//! `x` port), so the check covers the angle, cosine and core coefficient tables alike.
//! Codes at and past the cut point give 0 by construction; the scan runs to the cut and a
//! few codes beyond it.

use crate::device::datapath::{Input, Token};
use crate::device::design::{Design, StageKind};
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

/// The output code for argument code `x` and exponent `n`, through the Horner stages only.
#[inline]
pub fn horner_out(d: &Design, x: i64, n: u32) -> Token {
    let mut t = Token {
        input: Input {
            x,
            n,
            ..Input::default()
        },
        x,
        rom: d.rom.read_lanes(n as i64).0,
        ..Token::default()
    };
    t = d.eval_stage(StageKind::Horner1, &t);
    d.eval_stage(StageKind::Horner2, &t)
}

/// Scans every argument code up to the cut (plus `beyond` codes past it) for every `n`.
pub fn monotone(d: &Design, beyond: i64) -> Scan {
    let mut scan = Scan::default();
    let x_max = d.fmt.x.max_raw();
    for n in 1..=d.cfg.n_max {
        let cut = d.rom.read(n).x_cut.min(x_max);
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
// `verify --exhaustive`.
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

use crate::device::config::{ArgMode, FrontEnd};
use crate::models::fast::Fast;
use crate::models::golden;
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// How `exhaustive` runs.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Worker threads (default: every core).
    pub threads: Option<usize>,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Also compare the reference model (`Design::eval`, the spec the fast model is checked
    /// against in tests/fast.rs) on every point, besides the float golden model.
    pub reference: bool,
}

/// One exponent's figures.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PerN {
    pub n: u32,
    /// The cut code (first argument code with output 0).
    pub x_cut: i64,
    /// Argument codes evaluated for this n.
    pub points: u64,
    /// Max `|out - ideal|` in output LSBs, and where (argument code; in the vector modes
    /// the d code).
    pub max_abs_err_lsb: f64,
    pub at: i64,
}

/// A disagreement between models.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
pub struct Mismatch {
    pub n: u32,
    /// Argument code (core, Horner scan) or d code (argument sweep).
    pub code: i64,
    pub fast: i64,
    pub reference: i64,
    pub golden: Option<i64>,
}

/// The outcome of `verify --exhaustive`.
#[derive(Clone, Debug, Serialize)]
pub struct Exhaustive {
    pub config: String,
    /// What was covered, in words.
    pub space: Vec<String>,
    /// (argument code, n) points through the Horner stages.
    pub horner_points: u64,
    /// d codes through the whole device (vector modes).
    pub d_codes: u64,
    /// Points compared with the float golden model.
    pub golden_points: u64,
    pub reference_mismatches: u64,
    pub golden_mismatches: u64,
    pub first_mismatch: Option<Mismatch>,
    pub monotone: bool,
    pub violation: Option<Violation>,
    /// The argument unit's x(d) is non-increasing on (0, 1] (vector modes).
    pub argument_monotone: Option<bool>,
    /// `n = 0` and `n > n_max` give 0 on every code checked.
    pub n_out_of_range_zero: bool,
    /// d <= 0 gives 0 and d > 1 gives the output of d = 1 (vector modes).
    pub d_edges_ok: Option<bool>,
    /// Inputs that could not be built to hit a d code (must be 0).
    pub construction_misses: u64,
    pub max_abs_err_lsb: f64,
    pub worst_n: u32,
    pub saturations: u64,
    pub wraps: u64,
    pub per_n: Vec<PerN>,
    pub threads: usize,
    pub elapsed_s: f64,
    pub pass: bool,
    pub failures: Vec<String>,
}

/// Per-n result of a Horner scan.
#[derive(Clone, Debug, Default)]
struct NScan {
    points: u64,
    golden_points: u64,
    ref_mism: u64,
    golden_mism: u64,
    first: Option<Mismatch>,
    violation: Option<Violation>,
    events: Events,
    max_err: f64,
    at: i64,
    /// The codes, kept for the composition of the vector modes.
    codes: Vec<u16>,
}

fn bar(progress: bool, len: u64, what: &str) -> ProgressBar {
    crate::io::progress::bar(progress, len, what, false)
}

/// `cos^n(x)` in output LSBs, 0 where `cos x <= 0`.
#[inline]
fn ideal_lsb(c: f64, n: u32, full: f64) -> f64 {
    if c > 0.0 {
        c.powi(n as i32) * full
    } else {
        0.0
    }
}

/// Runs the exhaustive checks of the design's mode.
pub fn exhaustive(d: &Design, o: &Options) -> crate::Result<Exhaustive> {
    let threads = o
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| crate::Error::Config(format!("thread pool: {e}")))?;
    let start = Instant::now();
    let mut r = pool.install(|| match d.cfg.arg {
        ArgMode::Core => exhaustive_core(d, o),
        ArgMode::Angle | ArgMode::Cosine => exhaustive_vectors(d, o),
    })?;
    r.threads = threads;
    r.elapsed_s = start.elapsed().as_secs_f64();
    Ok(r)
}

fn new_report(d: &Design) -> Exhaustive {
    Exhaustive {
        config: crate::runs::sim::describe(d),
        space: Vec::new(),
        horner_points: 0,
        d_codes: 0,
        golden_points: 0,
        reference_mismatches: 0,
        golden_mismatches: 0,
        first_mismatch: None,
        monotone: true,
        violation: None,
        argument_monotone: None,
        n_out_of_range_zero: true,
        d_edges_ok: None,
        construction_misses: 0,
        max_abs_err_lsb: 0.0,
        worst_n: 0,
        saturations: 0,
        wraps: 0,
        per_n: Vec::new(),
        threads: 0,
        elapsed_s: 0.0,
        pass: false,
        failures: Vec::new(),
    }
}

/// Scans argument codes `0..=x_hi` at exponent `n`: fast codes, checked against the
/// reference (`reference(x)`) and, where given, the golden model of `golden_design`.
fn scan_n(
    d: &Design,
    fast: &Fast,
    golden_design: Option<&Design>,
    n: u32,
    x_hi: i64,
    core_error: Option<&[f64]>,
    with_reference: bool,
) -> NScan {
    let len = (x_hi + 1) as usize;
    let mut s = NScan {
        codes: vec![0u16; len],
        ..NScan::default()
    };
    s.events = fast.horner_codes(n, 0, &mut s.codes);
    let full = d.fmt.full_scale();
    let mut prev = i64::MAX;
    for x in 0..=x_hi {
        let c = s.codes[x as usize] as i64;
        let inp = Input {
            x,
            n,
            ..Input::default()
        };
        let reference = if !with_reference {
            c
        } else if d.cfg.arg == ArgMode::Core {
            d.eval(&inp).out
        } else {
            horner_out(d, x, n).out
        };
        let g = golden_design.map(|gd| golden::eval(gd, &inp));
        s.golden_points += g.is_some() as u64;
        let bad_ref = reference != c;
        let bad_golden = g.is_some_and(|g| g != c);
        s.ref_mism += bad_ref as u64;
        s.golden_mism += bad_golden as u64;
        if (bad_ref || bad_golden) && s.first.is_none() {
            s.first = Some(Mismatch {
                n,
                code: x,
                fast: c,
                reference,
                golden: g,
            });
        }
        if c > prev && s.violation.is_none() {
            s.violation = Some(Violation { n, x, prev, out: c });
        }
        prev = c;
        if let Some(cos) = core_error {
            let e = (c as f64 - ideal_lsb(cos[x as usize], n, full)).abs();
            if e > s.max_err {
                s.max_err = e;
                s.at = x;
            }
        }
    }
    s.points = len as u64;
    s
}

/// Folds the per-n scans into the report.
fn fold_scans(r: &mut Exhaustive, d: &Design, scans: &[NScan]) {
    for (i, s) in scans.iter().enumerate() {
        let n = i as u32 + 1;
        r.horner_points += s.points;
        r.golden_points += s.golden_points;
        r.reference_mismatches += s.ref_mism;
        r.golden_mismatches += s.golden_mism;
        if r.first_mismatch.is_none() {
            r.first_mismatch = s.first;
        }
        if r.violation.is_none() {
            r.violation = s.violation;
        }
        r.saturations += s.events.saturations as u64;
        r.wraps += s.events.wraps as u64;
        r.per_n.push(PerN {
            n,
            x_cut: d.rom.read(n).x_cut,
            points: s.points,
            max_abs_err_lsb: s.max_err,
            at: s.at,
        });
    }
    r.monotone = r.violation.is_none();
}

/// `n = 0` and every `n` past `n_max` up to the port's range give 0 on every code in
/// `0..=x_hi` (the ROM's zero word).
fn out_of_range_zero(fast: &Fast, d: &Design, x_hi: i64) -> bool {
    let top = ((1u64 << d.w_n()) - 1).min(d.cfg.n_max as u64 + 2) as u32;
    let mut ns = vec![0u32];
    ns.extend(d.cfg.n_max + 1..=top.max(d.cfg.n_max + 1));
    ns.par_iter().all(|&n| {
        let mut buf = vec![0u16; (x_hi + 1) as usize];
        fast.horner_codes(n, 0, &mut buf);
        buf.iter().all(|&c| c == 0)
    })
}

fn finish(r: &mut Exhaustive) {
    let (worst_n, worst) = r
        .per_n
        .iter()
        .map(|p| (p.n, p.max_abs_err_lsb))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    r.worst_n = worst_n;
    r.max_abs_err_lsb = worst;
    let mut f = Vec::new();
    if r.reference_mismatches > 0 {
        f.push(format!(
            "{} fast/reference mismatches, first {:?}",
            r.reference_mismatches, r.first_mismatch
        ));
    }
    if r.golden_mismatches > 0 {
        f.push(format!(
            "{} bit-true/golden mismatches, first {:?}",
            r.golden_mismatches, r.first_mismatch
        ));
    }
    if let Some(v) = r.violation {
        f.push(format!(
            "not monotone: n = {} code {} gives {} after {}",
            v.n, v.x, v.out, v.prev
        ));
    }
    if r.argument_monotone == Some(false) {
        f.push("the argument unit's x(d) rises somewhere on (0, 1]".into());
    }
    if !r.n_out_of_range_zero {
        f.push("n = 0 or n > n_max gave a non-zero output".into());
    }
    if r.d_edges_ok == Some(false) {
        f.push("d <= 0 gave a non-zero output, or d > 1 differed from d = 1".into());
    }
    if r.construction_misses > 0 {
        f.push(format!(
            "{} d codes could not be reached by the built inputs",
            r.construction_misses
        ));
    }
    r.pass = f.is_empty();
    r.failures = f;
}

fn exhaustive_core(d: &Design, o: &Options) -> crate::Result<Exhaustive> {
    let fast = Fast::new(d);
    let x_hi = d.fmt.x.max_raw();
    let n_max = d.cfg.n_max;
    let mut r = new_report(d);
    r.space.push(format!(
        "core: every argument code 0..={x_hi} ({}) for every n in 1..={n_max}: {} points; fast = float golden{}, non-increasing in x, error against cos^n(x)",
        d.fmt.x,
        (x_hi + 1) * n_max as i64,
        if o.reference { " = reference (Design::eval)" } else { "" }
    ));
    r.space
        .push("n = 0 and n in n_max+1..=n_max+2 (within the port) on every code: output 0".into());
    let lsb = d.fmt.x.lsb();
    let cos: Vec<f64> = (0..=x_hi).map(|x| (x as f64 * lsb).cos()).collect();
    let pb = bar(o.progress, n_max as u64, "exponents");
    let scans: Vec<NScan> = (1..=n_max)
        .into_par_iter()
        .map(|n| {
            let mut s = scan_n(d, &fast, Some(d), n, x_hi, Some(&cos), o.reference);
            s.codes = Vec::new();
            pb.inc(1);
            s
        })
        .collect();
    pb.finish_and_clear();
    fold_scans(&mut r, d, &scans);
    r.n_out_of_range_zero = out_of_range_zero(&fast, d, x_hi);
    finish(&mut r);
    Ok(r)
}

/// Port codes whose front end produces exactly the dot-product code `dc` (see the module
/// note): the full-precision sum `F = dc 2^(2 f_in - f_d)` written as `q 2^f_in + r`.
/// Blinn: `N = (1, 1 LSB, 0)`, `H = (q, r, 0)`. Phong: `N = z`, `L = (-1 LSB, 0, 1)`, so
/// `L . N = 1` and `R = (1 LSB, 0, 1)` exactly, and `V = (r, 0, q)`. `None` when `dc` is not
/// a multiple of the dot product's resolution or the codes do not fit the input format.
pub fn input_for_d(d: &Design, dc: i64, n: u32) -> Option<Input> {
    let fi = d.fmt.vin.frac_bits;
    let fd = d.fmt.d.frac_bits;
    let full = if fd <= 2 * fi {
        dc << (2 * fi - fd)
    } else {
        let g = fd - 2 * fi;
        if dc & ((1 << g) - 1) != 0 {
            return None;
        }
        dc >> g
    };
    let one = 1i64 << fi;
    let (q, rem) = (full.div_euclid(one), full.rem_euclid(one));
    let vin = d.fmt.vin;
    if !vin.contains(q) || !vin.contains(rem) || !vin.contains(one) {
        return None;
    }
    let v = match d.cfg.model {
        FrontEnd::Blinn => [[one, 1, 0], [q, rem, 0], [0; 3]],
        FrontEnd::Phong => [[0, 0, one], [-1, 0, one], [rem, 0, q]],
    };
    Some(Input { v, x: 0, n })
}

fn exhaustive_vectors(d: &Design, o: &Options) -> crate::Result<Exhaustive> {
    let fast = Fast::new(d);
    let mut r = new_report(d);
    let fd = d.fmt.d.frac_bits;
    let one = 1i64 << fd;
    let margin = 64i64;
    let n_max = d.cfg.n_max;
    let x_max = d.fmt.x.max_raw();
    let cosine = d.cfg.arg == ArgMode::Cosine;

    // (a) Every d code through the whole device.
    let d_lo = (-margin).max(d.fmt.d.min_raw());
    let d_hi = (one + margin).min(d.fmt.d.max_raw());
    r.space.push(format!(
        "{} {}: (a) every d code {d_lo}..={d_hi} ({}) through the whole device, inputs built to give exactly that d, n cycling over 0..={}: fast = reference = float golden; x(d) non-increasing on (0, 1]; d <= 0 gives 0, d > 1 the output of d = 1",
        d.cfg.model,
        d.cfg.arg,
        d.fmt.d,
        n_max + 1
    ));
    let pb = bar(
        o.progress,
        (d_hi - d_lo + 1) as u64 + n_max as u64 * 2,
        "steps",
    );
    let xs_of_d: Vec<i64> = (d_lo..=d_hi)
        .into_par_iter()
        .map(|dc| fast.argument(dc).0)
        .collect();
    const CHUNK: i64 = 1 << 14;
    let chunks: Vec<(i64, i64)> = (d_lo..=d_hi)
        .step_by(CHUNK as usize)
        .map(|a| (a, (a + CHUNK - 1).min(d_hi)))
        .collect();
    #[derive(Default)]
    struct DSweep {
        points: u64,
        ref_mism: u64,
        golden_mism: u64,
        first: Option<Mismatch>,
        misses: u64,
        edges_ok: bool,
    }
    let x_one = fast.argument(one).0;
    let sweeps: Vec<DSweep> = chunks
        .par_iter()
        .map(|&(a, b)| {
            let mut s = DSweep {
                edges_ok: true,
                ..DSweep::default()
            };
            for dc in a..=b {
                let n = ((dc - d_lo) as u64 % (n_max as u64 + 2)) as u32;
                let Some(inp) = input_for_d(d, dc, n) else {
                    s.misses += 1;
                    continue;
                };
                let tok = d.eval(&inp);
                if tok.d != dc {
                    s.misses += 1;
                    continue;
                }
                let f = fast.eval(&inp).out;
                let g = golden::eval(d, &inp);
                s.points += 1;
                let x = xs_of_d[(dc - d_lo) as usize];
                let bad_ref = f != tok.out || x != tok.x;
                let bad_golden = g != f;
                s.ref_mism += bad_ref as u64;
                s.golden_mism += bad_golden as u64;
                if (bad_ref || bad_golden) && s.first.is_none() {
                    s.first = Some(Mismatch {
                        n,
                        code: dc,
                        fast: f,
                        reference: tok.out,
                        golden: Some(g),
                    });
                }
                if dc <= 0 && f != 0 {
                    s.edges_ok = false;
                }
                if dc > one {
                    let at_one = input_for_d(d, one, n).map(|i| fast.eval(&i).out);
                    if x != x_one || at_one != Some(f) {
                        s.edges_ok = false;
                    }
                }
            }
            pb.inc((b - a + 1) as u64);
            s
        })
        .collect();
    let mut edges_ok = true;
    for s in &sweeps {
        r.d_codes += s.points;
        r.golden_points += s.points;
        r.reference_mismatches += s.ref_mism;
        r.golden_mismatches += s.golden_mism;
        r.construction_misses += s.misses;
        if r.first_mismatch.is_none() {
            r.first_mismatch = s.first;
        }
        edges_ok &= s.edges_ok;
    }
    r.d_edges_ok = Some(edges_ok);
    let pos = |dc: i64| (dc - d_lo) as usize;
    let arg_monotone = (2..=one).all(|dc| xs_of_d[pos(dc)] <= xs_of_d[pos(dc - 1)]);
    r.argument_monotone = Some(arg_monotone);

    // (b) Every argument code (cosine: up to the cut + margin) for every n.
    let twin = Design::new(&crate::device::config::Config {
        arg: ArgMode::Core,
        ..d.cfg.clone()
    })
    .ok()
    .filter(|t| {
        !cosine && t.rom.words == d.rom.words && t.fmt.x == d.fmt.x && t.horner == d.horner
    });
    r.space.push(format!(
        "(b) every argument code {} for every n in 1..={n_max} through the Horner stages{}; non-increasing in x",
        if cosine {
            format!("0..=min(x_cut + {margin}, {x_max}) (past it the cut comparator gives 0)")
        } else {
            format!("0..={x_max}")
        },
        match (twin.is_some(), o.reference) {
            (true, true) => ": fast = reference = float golden of the core-mode twin (same ROM)",
            (true, false) => ": fast = float golden of the core-mode twin (same ROM)",
            (false, _) => ": fast = reference (the golden model is compared in (a))",
        }
    ));
    let scans: Vec<NScan> = (1..=n_max)
        .into_par_iter()
        .map(|n| {
            let x_hi = if cosine {
                (d.rom.read(n).x_cut + margin).min(x_max)
            } else {
                x_max
            };
            let s = scan_n(
                d,
                &fast,
                twin.as_ref(),
                n,
                x_hi,
                None,
                o.reference || twin.is_none(),
            );
            pb.inc(1);
            s
        })
        .collect();
    fold_scans(&mut r, d, &scans);

    // (c) The error over every (d, n), d in (0, 1].
    r.space.push(format!(
        "(c) out(d, n) = H_n(x(d)) for every d code in 1..={one} and every n: max |out - (d 2^-{fd})^n (2^w_out - 1)|, from the endpoints of each x's d interval"
    ));
    // x code -> the d interval (first, last) that maps to it.
    let mut interval = vec![(i64::MAX, i64::MIN); (x_max + 1) as usize];
    for dc in 1..=one {
        let x = xs_of_d[pos(dc)];
        if (0..=x_max).contains(&x) {
            let e = &mut interval[x as usize];
            e.0 = e.0.min(dc);
            e.1 = e.1.max(dc);
        }
    }
    let full = d.fmt.full_scale();
    let dl = d.fmt.d.lsb();
    let errs: Vec<(f64, i64)> = scans
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            let n = i as u32 + 1;
            let mut worst = (0.0f64, 0i64);
            let mut beyond_best: Option<i64> = None;
            for (x, &(a, b)) in interval.iter().enumerate() {
                if a > b {
                    continue;
                }
                let out = match s.codes.get(x) {
                    Some(&c) => c as f64,
                    None => {
                        // Past the scan: 0 (the cut); the ideal is largest at the largest d.
                        beyond_best = Some(beyond_best.map_or(b, |v: i64| v.max(b)));
                        continue;
                    }
                };
                for dc in [a, b] {
                    let e = (out - ideal_lsb(dc as f64 * dl, n, full)).abs();
                    if e > worst.0 {
                        worst = (e, dc);
                    }
                }
            }
            if let Some(dc) = beyond_best {
                let e = ideal_lsb(dc as f64 * dl, n, full);
                if e > worst.0 {
                    worst = (e, dc);
                }
            }
            pb.inc(1);
            worst
        })
        .collect();
    pb.finish_and_clear();
    for (p, (e, at)) in r.per_n.iter_mut().zip(errs) {
        p.max_abs_err_lsb = e;
        p.at = at;
    }
    r.n_out_of_range_zero =
        out_of_range_zero(&fast, d, if cosine { margin.min(x_max) } else { x_max });
    finish(&mut r);
    Ok(r)
}

/// The readable summary of an exhaustive run.
pub fn summary(r: &Exhaustive) -> String {
    let mut s = format!("{}\n", r.config);
    for line in &r.space {
        s += &format!("  {line}\n");
    }
    s += &format!(
        "points: {} (argument code, n) through Horner, {} d codes through the whole device, {} compared with the float golden model\n",
        r.horner_points, r.d_codes, r.golden_points
    );
    s += &format!(
        "mismatches: fast/reference {}, bit-true/golden {}\n",
        r.reference_mismatches, r.golden_mismatches
    );
    s += &format!(
        "monotone: {}{}\n",
        r.monotone,
        r.argument_monotone
            .map_or(String::new(), |m| format!("; x(d) non-increasing: {m}"))
    );
    s += &format!(
        "max |error| vs ideal: {:.3} LSB (n = {}); overflow events: saturations {}, wraps {}\n",
        r.max_abs_err_lsb, r.worst_n, r.saturations, r.wraps
    );
    let pick: Vec<&PerN> = r
        .per_n
        .iter()
        .filter(|p| {
            [1, 2, 10, 100, 1000].contains(&p.n)
                || p.n == r.worst_n
                || p.n as usize == r.per_n.len()
        })
        .collect();
    for p in pick {
        s += &format!(
            "  n = {:>4}: x_cut {:>6}, max |error| {:.3} LSB at code {}\n",
            p.n, p.x_cut, p.max_abs_err_lsb, p.at
        );
    }
    s += &format!(
        "time: {:.2} s on {} threads\nresult: {}",
        r.elapsed_s,
        r.threads,
        if r.pass {
            "PASS".to_string()
        } else {
            format!("FAIL: {}", r.failures.join("; "))
        }
    );
    s
}
