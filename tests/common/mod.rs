//! Helpers shared by the test files: the random-configuration and input strategies of
//! tests/models.rs and tests/fast.rs (random configurations across the accepted widths and
//! every mode, and input codes that mix scene samples, hard cases and arbitrary port
//! values), and the command-line helpers of tests/cli_*.rs (the binary, a directory's
//! listing, the character-device check, a command's JSON); `cosim` holds the co-simulation
//! helpers of tests/cosim.rs and tests/cosim_explog.rs.
#![allow(dead_code)]

pub mod cosim;

use assert_cmd::Command;
use chebrdf::device::coeffs::Source;
use chebrdf::device::config::{ArgMode, Config, FrontEnd, Micro, RoundingPoints, Unit};
use chebrdf::device::datapath::Input;
use chebrdf::device::design::Design;
use chebrdf::hw::fixed_point::{Overflow, Rounding};
use chebrdf::inputs::workload::{Generator, Workload};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeSet;
use std::path::Path;

pub fn rounding() -> impl Strategy<Value = Rounding> {
    prop_oneof![
        Just(Rounding::Trunc),
        Just(Rounding::HalfUp),
        Just(Rounding::HalfEven)
    ]
}

/// Widths biased toward the ends of the accepted range, where formats break first.
pub fn width() -> impl Strategy<Value = u32> {
    prop_oneof![4u32..=8, 9u32..=22, 23u32..=26]
}

prop_compose! {
    pub fn config()(
        model in prop_oneof![Just(FrontEnd::Blinn), Just(FrontEnd::Phong)],
        arg in prop_oneof![Just(ArgMode::Angle), Just(ArgMode::Cosine), Just(ArgMode::Core)],
        coef in prop_oneof![Just(Source::Cheb), Just(Source::ChebC1), Just(Source::Law)],
        micro in prop_oneof![Just(Micro::Parallel), Just(Micro::Shared)],
        n_max in prop_oneof![1u32..=4, 5u32..=300, Just(1000u32)],
        w_in in width(), w_d in width(), w_x in width(), w_coef in width(),
        w_out in 1u32..=16,
        r in proptest::array::uniform10(rounding()),
        wrap in any::<bool>(),
        explog in proptest::bool::weighted(0.25),
        log_bits in 0u32..=6, log_frac in 8u32..=24, p_frac in 6u32..=20,
        exp_bits in 0u32..=5, exp_frac in 6u32..=20,
    ) -> Config {
        let c = Config {
            model, arg,
            coef: if arg == ArgMode::Cosine && coef == Source::Law { Source::Cheb } else { coef },
            micro, n_max,
            w_in: Some(w_in), w_d: Some(w_d), w_x: Some(w_x), w_coef: Some(w_coef), w_out,
            tol: 0.02,
            rounding: RoundingPoints {
                dot: r[0], reflect: r[1], sqrt: r[2], poly: r[3], x: r[4], t: r[5], out: r[6],
                log: r[7], p: r[8], exp: r[9],
            },
            overflow: if wrap { Overflow::Wrap } else { Overflow::Saturate },
            ..Config::default()
        };
        if explog {
            Config {
                unit: Unit::Explog,
                arg: ArgMode::Angle,
                coef: Source::ChebC1,
                micro: Micro::Parallel,
                w_x: None,
                w_coef: None,
                log_segments: Some(1 << log_bits),
                log_frac: Some(log_frac),
                p_frac: Some(p_frac),
                exp_segments: Some(1 << exp_bits),
                exp_frac: Some(exp_frac),
                ..c
            }
        } else {
            c
        }
    }
}

/// Random port codes: anything the format holds, including n = 0 and n > n_max, so the
/// overflow and out-of-range paths are exercised, not only the unit vectors of a scene.
pub fn random_input(d: &Design, rng: &mut Xoshiro256PlusPlus) -> Input {
    let f = &d.fmt;
    let mut v = [[0i64; 3]; 3];
    for row in v.iter_mut() {
        for c in row.iter_mut() {
            *c = f.vin.from_bits(rng.next_u64());
        }
    }
    Input {
        v,
        // The paper unit's argument format (read in core mode only).
        x: d.back
            .paper()
            .map_or(f.vin, |p| p.fmt.x)
            .from_bits(rng.next_u64()),
        n: (rng.next_u64() & ((1 << d.w_n()) - 1)) as u32,
    }
}

pub fn inputs(d: &Design, seed: u64, count: usize) -> Vec<Input> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let scene = Generator::new(Workload::Random, d.cfg.model, d.cfg.arg, d.cfg.n_max, seed);
    let hard = Generator::new(Workload::Hard, d.cfg.model, d.cfg.arg, d.cfg.n_max, seed);
    let mut v: Vec<Input> = scene
        .take(count / 2)
        .map(|s| d.quantize_input(&s))
        .collect();
    v.extend(hard.take(count / 4).map(|s| d.quantize_input(&s)));
    while v.len() < count {
        v.push(random_input(d, &mut rng));
    }
    v
}

// ------------------------------------------------------------------------------------------
// The command line (tests/cli_*.rs)
// ------------------------------------------------------------------------------------------

/// The `chebrdf` binary under test.
pub fn chebrdf() -> Command {
    Command::cargo_bin("chebrdf").expect("the chebrdf binary is built")
}

/// `chebrdf CMD ARGS... --json`: asserts that it succeeds and parses what it prints.
pub fn json_of(cmd: &str, args: &[&str]) -> serde_json::Value {
    let out = chebrdf()
        .arg(cmd)
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{cmd} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{cmd} --json: {e}"))
}

/// Every path under `dir`, relative to it, hidden files included.
pub fn listing(dir: &Path) -> BTreeSet<String> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeSet<String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            out.insert(p.strip_prefix(root).unwrap().to_string_lossy().into_owned());
            if p.is_dir() {
                walk(root, &p, out);
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

#[cfg(unix)]
pub fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(p).is_ok_and(|m| m.file_type().is_char_device())
}
