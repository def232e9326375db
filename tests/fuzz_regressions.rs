//! The fuzz targets' inputs replayed as ordinary tests, on the stable toolchain (CI has no
//! nightly, so the fuzzers themselves do not run there; docs/results.md, "Hardening", lists
//! their runs).
//!
//! Every file under `fuzz/seeds/TARGET/` (the hand-written seeds and a minimised sample of
//! the corpus the fuzzers grew) and `fuzz/regressions/TARGET/` (each input a fuzzer found a
//! bug with, kept after the fix) goes through `fuzz/harness.rs`, the same function the fuzz
//! target calls. A reproducer therefore fails here exactly as it crashed there.

#[path = "../fuzz/harness.rs"]
mod harness;

use std::path::{Path, PathBuf};

/// A fuzz target: its name (the folder of its inputs) and its body.
type Target = (&'static str, fn(&[u8]));

const TARGETS: [Target; 4] = [
    ("config_json", harness::config_json),
    ("inputs_csv", harness::inputs_csv),
    ("obj", harness::obj),
    ("vectors", harness::vectors),
];

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = rd
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

/// Replays every file of `fuzz/KIND/TARGET/`, reporting all that fail, not just the first.
fn replay(kind: &str) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz")
        .join(kind);
    let mut failures = Vec::new();
    let mut count = 0;
    for (target, run) in TARGETS {
        for f in files(&root.join(target)) {
            let data = std::fs::read(&f).unwrap();
            count += 1;
            if let Err(e) = std::panic::catch_unwind(|| run(&data)) {
                let msg = e
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                failures.push(format!("{}: {msg}", f.display()));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {count} inputs failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    count
}

#[test]
fn seeds_and_corpus_sample_pass() {
    let n = replay("seeds");
    assert!(n >= 4, "only {n} seed files found");
}

#[test]
fn fuzzer_reproducers_pass() {
    replay("regressions");
}

/// `fuzz/regressions/obj/vn_*`: a normal is normalised without squaring its components
/// raw, so `vn 1e200 0 0` is the unit x axis (it came out as the zero vector) and
/// `vn 1e-200 0 0` too (it was refused as zero-length).
#[test]
fn extreme_normals_normalise_to_unit_vectors() {
    for v in ["1e200", "1e-200", "1.7e308"] {
        let text = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn {v} 0 0\nf 1//1 2//1 3//1\n");
        let m = chebrdf::inputs::obj::parse(&text).unwrap_or_else(|e| panic!("vn {v} 0 0: {e}"));
        assert_eq!(m.normals, vec![[1.0, 0.0, 0.0]], "vn {v} 0 0");
    }
    // Computed normals of a triangle of huge coordinates: +z, not NaN.
    let m = chebrdf::inputs::obj::parse("v 0 0 0\nv 1e200 0 0\nv 0 1e200 0\nf 1 2 3\n").unwrap();
    assert!(
        m.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]),
        "{:?}",
        m.normals
    );
}
