//! The bodies of the fuzz targets, shared by `fuzz/fuzz_targets/*.rs` (libFuzzer, nightly)
//! and `tests/fuzz_regressions.rs` (stable, every test run), so that a reproducer replayed as
//! a test goes through exactly the checks that found it.
//!
//! Each function takes the raw bytes of one outside file, feeds them to the parser the
//! binary uses on such a file, and panics if the parser panics or if what it accepted breaks
//! a promise that the rest of the program relies on:
//!
//! | target        | parser                                   | promise checked on success      |
//! |---------------|------------------------------------------|---------------------------------|
//! | `config_json` | `Config::from_json_str`, `check`, `Design::new` | JSON round trip; a design that evaluates |
//! | `inputs_csv`  | `workload::parse_csv`                    | ranges; `--dump` text reads back the same; bit-true = golden |
//! | `obj`         | `obj::parse`                             | indices in range, unit finite normals |
//! | `vectors`     | `export::is_vector_manifest`, `Manifest::from_json`, `cosim::parse_result` | a manifest read writes back what it read; a verdict agrees with its counts |
//!
//! An error is always an acceptable answer (the binary prints it as its `error:` line), as
//! long as its message is not empty.

#![allow(dead_code)]

use chebrdf::device::config::{ArgMode, Config, FrontEnd};
use chebrdf::device::design::Design;
use chebrdf::inputs::workload::{self, Sample};
use std::path::Path;
use std::sync::OnceLock;

/// Exponent range of the designs the accepted inputs are evaluated on: small, so that a
/// design is built in milliseconds.
pub const N_MAX: u32 = 64;

/// The six modes, in the order the first byte of an `inputs_csv` case selects them.
pub const MODES: [(FrontEnd, ArgMode); 6] = [
    (FrontEnd::Blinn, ArgMode::Angle),
    (FrontEnd::Blinn, ArgMode::Cosine),
    (FrontEnd::Blinn, ArgMode::Core),
    (FrontEnd::Phong, ArgMode::Angle),
    (FrontEnd::Phong, ArgMode::Cosine),
    (FrontEnd::Phong, ArgMode::Core),
];

/// The default design of each mode at `n_max = N_MAX`, built once.
fn design(mode: usize) -> &'static Design {
    static DESIGNS: OnceLock<Vec<Design>> = OnceLock::new();
    &DESIGNS.get_or_init(|| {
        MODES
            .iter()
            .map(|&(model, arg)| {
                Design::new(&Config {
                    model,
                    arg,
                    n_max: N_MAX,
                    ..Config::default()
                })
                .expect("the default design of every mode builds")
            })
            .collect()
    })[mode]
}

/// Feeds `inputs` through the bit-true model and the float golden model of `d`: the output
/// code is in range and the two agree.
fn evaluate(d: &Design, samples: &[Sample]) {
    let max = (1i64 << d.w.w_out) - 1;
    for s in samples {
        let input = d.quantize_input(s);
        let tok = d.eval(&input);
        assert!(
            (0..=max).contains(&tok.out),
            "output code {} outside 0..={max} for {s:?}",
            tok.out
        );
        let golden = chebrdf::models::golden::eval(d, &input);
        assert_eq!(tok.out, golden, "bit-true and golden disagree on {s:?}");
    }
}

/// A `--config FILE.json`.
pub fn config_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let cfg = match Config::from_json_str(text) {
        Ok(c) => c,
        Err(msg) => {
            assert!(!msg.is_empty(), "an empty error message");
            return;
        }
    };
    // What was read is what the manifest writes back: the round trip must be exact, or a
    // vector set's recorded configuration would not rebuild the same design.
    let again = serde_json::to_string(&cfg).expect("a configuration serialises");
    let back = Config::from_json_str(&again)
        .unwrap_or_else(|e| panic!("the serialised configuration `{again}` does not parse: {e}"));
    assert_eq!(back, cfg, "JSON round trip of `{text}` changed it");
    if cfg.check().is_err() {
        return;
    }
    // Building the ROM fits n_max polynomials: only small ones, to keep each case fast.
    if cfg.n_max > N_MAX {
        return;
    }
    let d = match Design::new(&cfg) {
        Ok(d) => d,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    let samples: Vec<Sample> = workload::hard_cases(cfg.model, cfg.arg, cfg.n_max)
        .into_iter()
        .step_by(7)
        .take(24)
        .collect();
    evaluate(&d, &samples);
}

/// An `--inputs FILE.csv`. The first byte picks the mode and the second `n_max` (1..=64);
/// the rest is the file.
pub fn inputs_csv(data: &[u8]) {
    if data.len() < 2 {
        return;
    }
    let mode = data[0] as usize % MODES.len();
    let n_max = 1 + data[1] as u32 % N_MAX;
    let Ok(text) = std::str::from_utf8(&data[2..]) else {
        return;
    };
    let (front, arg) = MODES[mode];
    let path = Path::new("fuzz.csv");
    let samples = match workload::parse_csv(path, text, front, arg, n_max) {
        Ok(s) => s,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    assert!(!samples.is_empty(), "accepted a file without rows");
    for s in &samples {
        assert!((1..=n_max).contains(&s.exp()), "n out of range in {s:?}");
        let floats: Vec<f64> = match (*s, front, arg) {
            (Sample::Core { x, .. }, _, ArgMode::Core) => {
                assert!((0.0..2.0).contains(&x), "x = {x} accepted");
                vec![x]
            }
            (Sample::Blinn { n, h, .. }, FrontEnd::Blinn, ArgMode::Angle | ArgMode::Cosine) => {
                [n, h].concat()
            }
            (Sample::Phong { n, l, v, .. }, FrontEnd::Phong, ArgMode::Angle | ArgMode::Cosine) => {
                [n, l, v].concat()
            }
            _ => panic!("{s:?} is not a sample of {front} {arg}"),
        };
        assert!(
            floats.iter().all(|v| v.is_finite() && v.abs() <= 2.0),
            "a component out of range accepted: {s:?}"
        );
    }
    // `sim --dump` writes the samples back in this form: it must read back bit for bit.
    let mut dumped = format!("{}\n", workload::csv_header(front, arg));
    for s in &samples {
        dumped += &workload::csv_fields(s);
        dumped.push('\n');
    }
    let again = workload::parse_csv(path, &dumped, front, arg, n_max)
        .unwrap_or_else(|e| panic!("the dumped samples do not read back: {e}\n{dumped}"));
    assert_eq!(again.len(), samples.len());
    for (a, b) in again.iter().zip(&samples) {
        assert!(same_bits(a, b), "{a:?} read back as {b:?}");
    }
    evaluate(design(mode), &samples);
}

/// Equal to the bit (`-0.0` is not `0.0`; `PartialEq` would say it is).
fn same_bits(a: &Sample, b: &Sample) -> bool {
    let bits = |s: &Sample| -> Vec<u64> {
        let (f, e): (Vec<f64>, u32) = match *s {
            Sample::Blinn { n, h, exp } => ([n, h].concat(), exp),
            Sample::Phong { n, l, v, exp } => ([n, l, v].concat(), exp),
            Sample::Core { x, exp } => (vec![x], exp),
        };
        f.iter().map(|v| v.to_bits()).chain([e as u64]).collect()
    };
    std::mem::discriminant(a) == std::mem::discriminant(b) && bits(a) == bits(b)
}

/// A `--scene FILE.obj`.
pub fn obj(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mesh = match chebrdf::inputs::obj::parse(text) {
        Ok(m) => m,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    assert!(!mesh.triangles.is_empty(), "accepted a mesh without faces");
    assert!(
        mesh.positions.iter().flatten().all(|c| c.is_finite()),
        "a position is not finite"
    );
    for (i, nrm) in mesh.normals.iter().enumerate() {
        let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
        assert!(
            nrm.iter().all(|c| c.is_finite()) && (len - 1.0).abs() < 1e-9,
            "normal {i} = {nrm:?} is not a finite unit vector"
        );
    }
    for t in &mesh.triangles {
        for c in t {
            assert!(c.v < mesh.positions.len(), "corner {c:?}: position index");
            assert!(c.n < mesh.normals.len(), "corner {c:?}: normal index");
        }
    }
    let (lo, hi) = mesh.bounds();
    for k in 0..3 {
        assert!(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k]);
    }
}

/// A vector directory's `manifest.json` (read by `export --force` to decide whether a
/// directory may be replaced, and by `cosim --unit` for the set's unit) and a testbench log
/// (read by `cosim` for its verdict).
pub fn vectors(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = chebrdf::rtl::export::is_vector_manifest(text);
    match chebrdf::rtl::export::Manifest::from_json(text) {
        Ok(m) => {
            let again = m.to_json();
            let back =
                chebrdf::rtl::export::Manifest::from_json(std::str::from_utf8(&again).unwrap());
            assert_eq!(back.as_ref().ok(), Some(&m), "manifest round trip");
        }
        Err(e) => assert!(!e.is_empty()),
    }
    if let Some((pass, _cycles, mismatches, _first, line)) = chebrdf::rtl::cosim::parse_result(text)
    {
        assert!(line.starts_with("RESULT:"), "verdict from `{line}`");
        assert_eq!(pass, mismatches == 0, "verdict against its count: `{line}`");
        assert!(text.lines().any(|l| l == line));
    }
}
