//! The directed part of an export (docs/vectors.md, "The directed part"): each target it
//! claims is reached, checked on the bit-true model's signals and, for the square root's
//! ties, against an integer square root computed here (not the recurrence the directed part
//! scans); the out-of-range exponents and the saturating vectors are in the files; and the
//! cycles before it are those of the same export without it (`--no-directed`).

use chebrdf::device::config::{ArgMode, Config, FrontEnd, Unit};
use chebrdf::device::design::Design;
use chebrdf::rtl::export::directed_samples;
use std::path::Path;
use std::process::Command;

fn configs() -> Vec<Config> {
    vec![
        Config::default(),
        Config {
            model: FrontEnd::Phong,
            arg: ArgMode::Cosine,
            n_max: 255,
            ..Config::default()
        },
        Config {
            arg: ArgMode::Core,
            n_max: 64,
            ..Config::default()
        },
        Config {
            n_set: Some(vec![3, 17, 200, 999]),
            ..Config::default()
        },
    ]
}

/// The directed samples' bit-true tokens.
fn tokens(d: &Design) -> Vec<chebrdf::device::datapath::Token> {
    directed_samples(d)
        .iter()
        .map(|s| d.eval(&d.quantize_input(s)))
        .collect()
}

/// A sample with d = 0 exactly (the largest argument a d code gives): N = (1, 0, 0),
/// H or R = (0, 1, 0).
fn at_d_zero(d: &Design, code: u32) -> chebrdf::inputs::workload::Sample {
    use chebrdf::inputs::workload::Sample;
    let exp = d.cfg.n_set.as_ref().map_or(code, |s| s[code as usize]);
    match d.cfg.model {
        FrontEnd::Blinn => Sample::Blinn {
            n: [1.0, 0.0, 0.0],
            h: [0.0, 1.0, 0.0],
            exp,
        },
        FrontEnd::Phong => Sample::Phong {
            n: [1.0, 0.0, 0.0],
            l: [0.0, -1.0, 0.0],
            v: [0.0, 1.0, 0.0],
            exp,
        },
    }
}

#[test]
fn every_word_is_sent_at_its_cut_either_side_and_its_peak() {
    for cfg in configs() {
        let d = Design::new(&cfg).unwrap();
        let p = d.back.paper().unwrap();
        let toks = tokens(&d);
        let codes = d.codes();
        assert_eq!(codes.len(), p.rom.words.len());
        for (code, w) in codes.iter().zip(&p.rom.words) {
            let at = |x: i64| toks.iter().any(|t| t.input.n == *code && t.x == x);
            // The cut itself (beyond: output 0) and either side of it (x(d) is a staircase
            // whose steps are below an x LSB at every cut of these configurations).
            assert!(
                toks.iter()
                    .any(|t| t.input.n == *code && t.x < w.x_cut && t.x >= w.x_cut - 3),
                "{cfg:?} n code {code}: no sample just short of the cut"
            );
            // (In cosine mode t = 1 - d stops at 1.0, below some small n's cuts.)
            let top = match cfg.arg {
                ArgMode::Core => i64::MAX,
                _ => d.eval(&d.quantize_input(&at_d_zero(&d, *code))).x,
            };
            assert!(
                w.x_cut > top
                    || toks
                        .iter()
                        .any(|t| t.input.n == *code && t.x >= w.x_cut && t.x <= w.x_cut + 3),
                "{cfg:?} n code {code}: no sample at or just past the cut"
            );
            // The peak.
            assert!(at(0), "{cfg:?} n code {code}: no sample at the peak");
        }
    }
}

#[test]
fn every_exponent_outside_the_rom_is_sent() {
    for cfg in configs() {
        let d = Design::new(&cfg).unwrap();
        let toks = tokens(&d);
        let port = (1u32 << d.w_n()) - 1;
        let words = d.codes();
        let outside: Vec<u32> = (0..=port).filter(|c| !words.contains(c)).collect();
        let sent: Vec<u32> = toks.iter().map(|t| t.input.n).collect();
        // Full range: n = 0 and n_max + 1 at least, and the port's largest code; with a
        // set, the index past it (the one code a sample can name).
        // (A set that fills the port, like the 4-word one here, leaves no code outside.)
        assert!(outside.first().is_none_or(|c| sent.contains(c)), "{cfg:?}");
        if cfg.n_set.is_none() {
            assert!(sent.contains(&0) && sent.contains(&port), "{cfg:?}");
            assert!(
                cfg.n_max + 1 > port || sent.contains(&(cfg.n_max + 1)),
                "{cfg:?}"
            );
        }
        // Their output is 0 (the all-zero word).
        for t in toks.iter().filter(|t| !words.contains(&t.input.n)) {
            assert_eq!(t.out, 0, "{cfg:?}");
        }
    }
}

/// floor(sqrt(v)) by bisection on u128 (independent of the digit recurrence).
fn isqrt(v: u64) -> u64 {
    let (mut lo, mut hi) = (0u64, 1u64 << 32);
    while lo + 1 < hi {
        let m = (lo + hi) / 2;
        if (m as u128) * (m as u128) <= v as u128 {
            lo = m;
        } else {
            hi = m;
        }
    }
    lo
}

#[test]
fn the_square_roots_rounding_ties_are_sent() {
    let d = Design::new(&Config::default()).unwrap();
    let p = d.back.paper().unwrap();
    let (fs, fd) = (p.fmt.s.frac_bits, d.fmt.d.frac_bits);
    let rsh = 2 * fs + 1 - fd;
    let toks = tokens(&d);
    // (v - r^2 = r + 1 cannot happen here: v is a multiple of 2^rsh and r^2 + r + 1 is odd.)
    let mut tie = 0;
    for t in &toks {
        if t.d <= 0 || t.d > 1 << fd {
            continue;
        }
        let v = (((1i64 << fd) - t.d) as u64) << rsh;
        let r = isqrt(v);
        tie += (v - r * r == r) as u32;
        // The model's root is that integer root rounded (s = r + (v - r^2 > r)).
        assert_eq!(t.root.s as u64, r + (v - r * r > r) as u64);
    }
    assert!(tie >= 3, "ties {tie}");
}

#[test]
fn saturating_vectors_are_sent() {
    for model in [FrontEnd::Blinn, FrontEnd::Phong] {
        let d = Design::new(&Config {
            model,
            ..Config::default()
        })
        .unwrap();
        let toks = tokens(&d);
        assert!(
            toks.iter().any(|t| t.events.saturations > 0),
            "{model:?}: no saturation"
        );
        // d past 1 (clamped) and d at the bottom of its format.
        assert!(toks.iter().any(|t| t.d > 1 << d.fmt.d.frac_bits));
        assert!(toks.iter().any(|t| t.d == d.fmt.d.min_raw()));
    }
    let d = Design::new(&Config {
        unit: Unit::Explog,
        ..Config::default()
    })
    .unwrap();
    assert!(tokens(&d).iter().any(|t| t.events.saturations > 0));
}

fn export(dir: &Path, extra: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["export", "--out"])
        .arg(dir)
        .args(["--count", "300"])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn the_directed_part_follows_the_random_one() {
    let t = tempfile::tempdir().unwrap();
    let (with, without) = (t.path().join("a"), t.path().join("b"));
    export(&with, &[]);
    export(&without, &["--no-directed"]);
    let m = |dir: &Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap()
    };
    let (ma, mb) = (m(&with), m(&without));
    assert!(mb.get("directed").is_none());
    let n = ma["directed"].as_u64().unwrap();
    assert_eq!(
        n,
        directed_samples(&Design::new(&Config::default()).unwrap()).len() as u64
    );
    assert_eq!(ma["counts"]["samples"].as_u64().unwrap(), 300 + n);
    assert_eq!(mb["counts"]["samples"], 300);
    // The mid-run reset is where the 300 random samples put it.
    assert_eq!(ma["traffic"]["mid_reset_at"], mb["traffic"]["mid_reset_at"]);
    // The cycles while the random samples are offered are the same lines.
    let lines = |dir: &Path, f: &str| -> Vec<String> {
        std::fs::read_to_string(dir.join(f))
            .unwrap()
            .lines()
            .map(str::to_string)
            .collect()
    };
    let cycles = mb["counts"]["cycles"].as_u64().unwrap() as usize;
    let same = cycles - 20;
    for f in ["stim.hex", "expect.hex"] {
        assert_eq!(lines(&with, f)[..same], lines(&without, f)[..same], "{f}");
    }
    assert!(lines(&with, "stim.hex").len() > cycles + n as usize);
}
