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
