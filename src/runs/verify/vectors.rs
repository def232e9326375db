//! `verify --exhaustive` in the vector modes (angle, cosine): inputs built to hit every
//! dot-product code, (a) the sweep of every d code through the whole device, (b) the Horner
//! scan, and (c) the error of the composition over every (d, n).

use super::report::{Exhaustive, Tally, finish, new_report};
use super::scan::{
    D_MARGIN, NScan, Options, bar, d_codes, fold_scans, ideal_lsb, out_of_range_zero, scan_n,
};
use crate::device::config::{ArgMode, FrontEnd};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::device::units::Paper;
use crate::models::golden;
use rayon::prelude::*;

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

pub(super) fn exhaustive_vectors(d: &Design, p: &Paper, o: &Options) -> crate::Result<Exhaustive> {
    let fast = o.fast(d)?;
    let mut r = new_report(d);
    let fd = d.fmt.d.frac_bits;
    let one = 1i64 << fd;
    let margin = D_MARGIN;
    let n_max = d.cfg.n_max;
    let x_max = p.fmt.x.max_raw();
    let cosine = d.cfg.arg == ArgMode::Cosine;

    // (a) Every d code through the whole device.
    let (d_lo, d_hi) = d_codes(d);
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
        tally: Tally,
        misses: u64,
        edges_ok: bool,
    }
    let x_one = fast.argument(one).0;
    // The in_exp codes (a) cycles through: the ROM's words' and the out-of-range ones (full
    // range: 0..=n_max + 1; a set: 0..k and k where the port has it).
    let cycle: Vec<u32> = {
        let mut v = d.codes();
        v.extend(d.bad_codes(1));
        v.sort_unstable();
        v
    };
    let sweeps: Vec<DSweep> = chunks
        .par_iter()
        .map(|&(a, b)| {
            let mut s = DSweep {
                edges_ok: true,
                ..DSweep::default()
            };
            for dc in a..=b {
                let n = cycle[((dc - d_lo) as u64 % cycle.len() as u64) as usize];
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
                let x = xs_of_d[(dc - d_lo) as usize];
                s.tally
                    .record(n, dc, f, tok.out, golden::eval(d, &inp), x != tok.x);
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
        s.tally.report(&mut r);
        r.construction_misses += s.misses;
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
        let t = super::paper(t);
        !cosine && t.rom.words == p.rom.words && t.fmt.x == p.fmt.x && t.horner == p.horner
    });
    r.space.push(format!(
        "(b) every argument code {} for every n in {} through the Horner stages{}; non-increasing in x",
        if cosine {
            format!("0..=min(x_cut + {margin}, {x_max}) (past it the cut comparator gives 0)")
        } else {
            format!("0..={x_max}")
        },
        d.exponents_text(),
        match (twin.is_some(), o.reference) {
            (true, true) => ": fast = reference = float golden of the core-mode twin (same ROM)",
            (true, false) => ": fast = float golden of the core-mode twin (same ROM)",
            (false, _) => ": fast = reference (the golden model is compared in (a))",
        }
    ));
    let codes = d.codes();
    let scans: Vec<NScan> = codes
        .clone()
        .into_par_iter()
        .map(|n| {
            let x_hi = if cosine {
                (p.rom.read(n).x_cut + margin).min(x_max)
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
            let n = d.exp_of_code(codes[i]).unwrap_or(codes[i]);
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
