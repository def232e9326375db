//! Mutation testing and coverage of vector sets (`chebrdf mutate`, `chebrdf cosim
//! --coverage`). The CI sample: 30 Yosys mutants of the default configuration's RTL on
//! the committed `vectors/` (200 random samples and the directed part, 10 674 cycles), its
//! survivors also run on two larger sets without the directed part, which must expose none
//! of them; a sample of them run the way before the bank (each mutant's own netlist, in
//! Icarus) must get the same verdicts. The full runs (`--count 200` on 10 000-sample sets) are docs/vectors.md's
//! command, not a test. A missing tool (yosys, iverilog, verilator) fails these tests.

use chebrdf::rtl::cosim;
use chebrdf::rtl::mutate::{self, Class};
use std::path::{Path, PathBuf};
use std::process::Command;

fn vectors() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("vectors")
}

/// Copies the committed set into a temporary directory.
fn copy_of_vectors() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(vectors()).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, t.path().join(p.file_name().unwrap())).unwrap();
    }
    t
}

/// The set's cycle count (its manifest's `counts.cycles`).
fn cycles_of(dir: &Path) -> u64 {
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    m["counts"]["cycles"].as_u64().unwrap()
}

/// Exports a set of the default configuration into `dir` with the binary.
fn export(dir: &Path, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["export", "--out"])
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_sample_of_mutants_on_the_default_set() {
    // The survivors also run on the sets without the directed part that caught the holes
    // before it existed (issue 25): 10 000 random samples and the hard workload. A survivor
    // either of them kills is a hole of the committed set (exposed): the test fails on it.
    let t = tempfile::tempdir().unwrap();
    let (random, hard) = (t.path().join("random"), t.path().join("hard"));
    export(&random, &["--no-directed"]);
    export(&hard, &["--workload", "hard"]);
    let mut opts = mutate::Options::new(cosim::default_rtl_dir());
    opts.count = 30;
    opts.seed = 1;
    opts.prove_timeout = std::time::Duration::from_secs(30);
    opts.expose = vec![random, hard];
    let r = mutate::run(&vectors(), &opts).expect("the mutation run");
    eprintln!("{}", mutate::table(&r));
    assert_eq!(r.total.exposed, 0, "holes of vectors/: {:?}", r.survivors);
    let cycles = cycles_of(&vectors());
    assert_eq!(r.count, r.mutants.len());
    assert!(
        r.count >= 25,
        "Yosys listed {} mutants of 30 asked for",
        r.count
    );
    let t = &r.total;
    assert_eq!(
        t.killed + t.no_op + t.equivalent + t.exposed + t.undecided,
        t.mutants
    );
    // The per-module rows add up to the total.
    let sum: usize = r.modules.iter().map(|m| m.mutants).sum();
    assert_eq!(sum, t.mutants);
    for m in &r.mutants {
        match m.class {
            // A killed mutant fails at a cycle of the set.
            Class::Killed => assert!(m.cycle.is_some_and(|c| c < cycles), "{m:?}"),
            Class::Survived => panic!("a survivor left unjudged: {m:?}"),
            _ => assert!(m.why.is_some(), "{m:?}"),
        }
    }
    // Most mutants of a datapath are visible on 200 samples; the survivors are listed.
    assert!(r.kill_rate > 0.5, "kill rate {}", r.kill_rate);
    assert_eq!(r.survivors.len(), t.mutants - t.killed);
    // The table names every survivor.
    let table = mutate::table(&r);
    for s in &r.survivors {
        assert!(table.contains(&format!("#{}", s.index)), "{table}");
    }

    // The bank (every mutant in one netlist, selected by mutsel, built once by Verilator)
    // gives each mutant the verdict and first failing cycle of the way before it: the
    // mutant's own netlist, built and run by Icarus. On every survivor and every third
    // killed mutant.
    assert_eq!(r.method, "bank");
    let sample: Vec<usize> = r
        .mutants
        .iter()
        .filter(|m| m.class != Class::Killed || m.index % 3 == 0)
        .map(|m| m.index)
        .collect();
    assert!(sample.len() >= 10, "{sample:?}");
    let mut own = opts.clone();
    own.per_mutant = true;
    own.sim = cosim::Simulator::Icarus;
    let got = mutate::kills(&vectors(), &own, &sample).expect("the mutants' own netlists");
    for (&k, g) in sample.iter().zip(&got) {
        let m = &r.mutants[k];
        let bank = if m.class == Class::Killed {
            m.cycle
        } else {
            None
        };
        assert_eq!(*g, bank, "mutant #{k} ({}): own netlist vs bank", m.command);
    }
}

#[test]
fn a_set_the_rtl_fails_is_refused() {
    // With one expect word flipped, the unmutated netlist fails: no mutant can be judged.
    let t = copy_of_vectors();
    let path = t.path().join("expect.hex");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let k = 100;
    let last = lines[k].pop().unwrap();
    let flipped = char::from_digit(last.to_digit(16).unwrap() ^ 1, 16).unwrap();
    lines[k].push(flipped);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["mutate", "--count", "4"])
        .arg(t.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the unmutated netlist fails") && err.contains("cycle 100"),
        "{err}"
    );
}

#[test]
fn coverage_of_the_default_set() {
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["cosim", "--coverage", "--json"])
        .arg(vectors())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(c["pass"].as_bool().unwrap());
    let modules = c["modules"].as_array().unwrap();
    let names: Vec<&str> = modules
        .iter()
        .map(|m| m["module"].as_str().unwrap())
        .collect();
    for m in ["brdf_unit", "brdf_front", "brdf_horner", "brdf_coeff_rom"] {
        assert!(names.contains(&m), "{names:?}");
    }
    let (hit, points) = (
        c["lines_hit"].as_u64().unwrap(),
        c["line_points"].as_u64().unwrap(),
    );
    // Every line point is reached: the RTL elaborates no branch that the configuration
    // cannot take (the loads of uncut sub-stages' valid bits, the distance form's functions
    // in a product-form unit sit in generate branches of their own).
    let missed: Vec<&serde_json::Value> = modules
        .iter()
        .flat_map(|m| m["missed_lines"].as_array().unwrap())
        .collect();
    assert!(hit > 0 && hit == points, "{hit} of {points}: {missed:?}");
    let untoggled: Vec<&str> = modules
        .iter()
        .flat_map(|m| m["untoggled"].as_array().unwrap())
        .map(|b| b.as_str().unwrap())
        .collect();
    // The front end's valid bit does toggle (bubbles, resets).
    assert!(!untoggled.contains(&"dut.fe_valid"));
    // Bits Yosys proves constant under the configuration are listed apart, and none of
    // them toggled in the run (Verilator's counts are the independent side here): the angle
    // constant k1's bits; L and V, which the blinn unit never sees (the testbench ties
    // those ports to 0: the set's stim.hex has no field for them); the phong registers a
    // blinn unit ties to 0, which nothing reads.
    let constant: Vec<&str> = modules
        .iter()
        .flat_map(|m| m["constant"].as_array().unwrap())
        .map(|b| b.as_str().unwrap())
        .collect();
    assert_eq!(
        c["constant_bits"].as_u64().unwrap() as usize,
        constant.len()
    );
    for bit in [
        "dut.g_angle.u_angle_root.k1[0]",
        "dut.in_l_x[0]",
        "dut.in_v_z[19]",
        "dut.u_front.in_l_x[0]",
        "dut.u_front.dot_ln_ln[0]",
        "dut.fetch_x[0]",
    ] {
        assert!(constant.contains(&bit), "{bit} not listed as constant");
    }
    assert!(constant.iter().all(|b| !untoggled.contains(b)));
    assert_eq!(
        c["constant_but_toggled"].as_array().unwrap().len(),
        0,
        "{}",
        c["constant_but_toggled"]
    );
    let toggled = c["toggled"].as_u64().unwrap();
    let bits = c["toggle_bits"].as_u64().unwrap();
    assert!(toggled + untoggled.len() as u64 + constant.len() as u64 == bits);
}

#[test]
fn a_regression_set_keeps_the_kills_in_fewer_cycles() {
    let t = tempfile::tempdir().unwrap();
    let reg = t.path().join("reg");
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["export", "--regression", "--regression-mutants", "6"])
        .args(["--n-max", "16", "--count", "100", "--out"])
        .arg(&reg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(reg.join("manifest.json")).unwrap()).unwrap();
    let r = &m["regression"];
    let n = |k: &str| r[k].as_u64().unwrap();
    assert!(n("cycles") < n("full_cycles"), "{r}");
    assert_eq!(n("cycles"), m["counts"]["cycles"].as_u64().unwrap());
    assert_eq!(n("killed"), n("killed_full"), "{r}");
    // Coverage not asked for: not measured (the Verilator runs of --regression-coverage
    // take minutes each).
    assert!(r["toggled"].is_null(), "{r}");
    // The set is a vector set like any other: the reference RTL passes it.
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .arg("cosim")
        .arg(&reg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}
