//! `chebrdf sim` end to end (issue 2, item 6): bit-exact runs in every mode, front end and
//! micro-architecture, the JSON report's keys, the per-sample dump, the VCD, and writing to
//! a device in place.
//!
//! Every case runs the real binary in a fresh temporary directory, with relative paths, so
//! that "no file left behind" is checked by listing that directory afterwards.

mod common;

use common::{chebrdf, is_char_device, listing};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;
use tempfile::TempDir;

const BLINN: &str = "nx,ny,nz,hx,hy,hz,n";
const PHONG: &str = "nx,ny,nz,lx,ly,lz,vx,vy,vz,n";
const CORE: &str = "x,n";

/// The keys issue 2 asks of `sim --json`.
const SIM_KEYS: [&str; 12] = [
    "latency_cycles",
    "initiation_interval",
    "samples",
    "bit_exact",
    "mismatches",
    "max_abs_err_lsb",
    "mean_abs_err_lsb",
    "max_rel_err_epicentre",
    "approximation",
    "quantisation",
    "saturations",
    "wraps",
];

fn sim_json(args: &[&str]) -> Value {
    common::json_of("sim", args)
}

/// Pipeline depth from the datapath (SPEC section 4, docs/design.md): blinn has one dot
/// product stage, phong three (L.N, reflect, V.R); the angle unit two (square root, then
/// x = s (1 + q)), the cosine unit one (t = 1 - d), core one (the x port's register and the
/// ROM read); Horner two. Core mode has no front end.
fn expected_latency(model: &str, arg: &str) -> u64 {
    let front = match (arg, model) {
        ("core", _) => 0,
        (_, "blinn") => 1,
        (_, "phong") => 3,
        _ => unreachable!(),
    };
    let argument = match arg {
        "angle" => 2,
        "cosine" | "core" => 1,
        _ => unreachable!(),
    };
    front + argument + 2
}

fn check_report(r: &Value, what: &str, samples: u64, latency: u64, interval: u64) {
    for k in SIM_KEYS {
        assert!(r.get(k).is_some(), "{what}: key `{k}` missing in {r}");
    }
    for k in ["approximation", "quantisation"] {
        for s in ["max_abs_err_lsb", "mean_abs_err_lsb"] {
            assert!(r[k][s].as_f64().is_some(), "{what}: `{k}.{s}` missing");
        }
    }
    assert_eq!(r["bit_exact"], true, "{what}: {r}");
    assert_eq!(r["mismatches"], 0, "{what}: {r}");
    assert_eq!(r["samples"], samples, "{what}");
    assert_eq!(r["latency_cycles"], latency, "{what}: latency");
    assert_eq!(r["initiation_interval"], interval, "{what}: interval");
    let max = r["max_abs_err_lsb"].as_f64().unwrap();
    let mean = r["mean_abs_err_lsb"].as_f64().unwrap();
    assert!(max.is_finite() && mean >= 0.0 && mean <= max, "{what}: {r}");
    let rel = r["max_rel_err_epicentre"].as_f64().unwrap();
    assert!(rel.is_finite() && rel >= 0.0, "{what}: {r}");
    assert!(r["saturations"].as_u64().is_some() && r["wraps"].as_u64().is_some());
}

#[test]
fn sim_default_configuration_is_bit_exact() {
    let r = sim_json(&["--count", "20000"]);
    check_report(&r, "default", 20000, expected_latency("blinn", "angle"), 1);
    // The default overflow mode saturates: nothing wraps.
    assert_eq!(r["wraps"], 0);
}

#[test]
fn sim_every_mode_front_end_and_micro_architecture_is_bit_exact() {
    for model in ["blinn", "phong"] {
        for arg in ["angle", "cosine", "core"] {
            for (micro, interval) in [("parallel", 1), ("shared", 2)] {
                let what = format!("{model} {arg} {micro}");
                let r = sim_json(&[
                    "--model", model, "--arg", arg, "--micro", micro, "--count", "5000",
                ]);
                check_report(&r, &what, 5000, expected_latency(model, arg), interval);
            }
        }
    }
}

#[test]
fn narrowest_coefficient_width_is_accepted_and_bit_exact() {
    // The per-n scale keeps the ROM words of order one: 4 bits (sign, one integer bit, two
    // fraction bits) hold them, coarsely. The models must still agree.
    let r = sim_json(&["--w-coef", "4", "--count", "2000"]);
    check_report(&r, "w_coef 4", 2000, 5, 1);
}

fn read_dump(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn sim_dump_has_a_row_per_sample_with_out_and_ideal() {
    for (mode, header) in [
        (&["--model", "blinn"][..], BLINN),
        (&["--model", "phong", "--arg", "cosine"][..], PHONG),
        (&["--arg", "core"][..], CORE),
    ] {
        let dir = TempDir::new().unwrap();
        let f = dir.path().join("F.csv");
        chebrdf()
            .arg("sim")
            .args(mode)
            .args(["--count", "100", "--dump"])
            .arg(&f)
            .assert()
            .success();
        let text = std::fs::read_to_string(&f).unwrap();
        assert_eq!(text.lines().count(), 101, "{mode:?}");
        let (head, rows) = read_dump(&f);
        assert_eq!(head.join(","), format!("{header},out,ideal"), "{mode:?}");
        let i_out = head.len() - 2;
        for row in &rows {
            assert_eq!(row.len(), head.len(), "{mode:?}: {row:?}");
            let out: u32 = row[i_out]
                .parse()
                .unwrap_or_else(|_| panic!("`out` = {} is not an integer", row[i_out]));
            assert!(out <= 255, "out = {out}");
            let ideal: f64 = row[i_out + 1].parse().unwrap();
            assert!((0.0..=1.0).contains(&ideal), "ideal = {ideal}");
            for v in &row[..i_out] {
                assert!(v.parse::<f64>().unwrap().is_finite(), "{row:?}");
            }
        }
        // Only the dump itself: no temporary file left beside it.
        assert_eq!(listing(dir.path()), BTreeSet::from(["F.csv".to_string()]));
    }
}

#[test]
fn sim_dump_of_given_inputs_repeats_them() {
    let dir = TempDir::new().unwrap();
    let csv = "nx,ny,nz,hx,hy,hz,n\n\
               0,0,1,0,0,1,1\n\
               0,0,1,0,0,1,64\n\
               0,0,1,0,0,-1,5\n\
               0.6,0,0.8,0,0,1,10\n";
    std::fs::write(dir.path().join("in.csv"), csv).unwrap();
    chebrdf()
        .args([
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ])
        .current_dir(dir.path())
        .assert()
        .success();
    let (_, rows) = read_dump(&dir.path().join("out.csv"));
    assert_eq!(rows.len(), 4);
    let given: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    for (row, want) in rows.iter().zip(&given) {
        let got: Vec<f64> = row[..7].iter().map(|v| v.parse().unwrap()).collect();
        assert_eq!(&got, want);
    }
    let out = |i: usize| rows[i][7].parse::<u32>().unwrap();
    // gamma = 0: the full code at n = 1 and at n = n_max; back-facing: 0.
    assert_eq!(out(0), 255);
    assert_eq!(out(1), 255);
    assert_eq!(out(2), 0);
}

#[test]
fn sim_vcd_declares_the_ports_and_the_clock() {
    let dir = TempDir::new().unwrap();
    let f = dir.path().join("F.vcd");
    chebrdf()
        .args(["sim", "--count", "50", "--vcd"])
        .arg(&f)
        .assert()
        .success();
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(
        text.starts_with("$timescale"),
        "{}",
        &text[..text.len().min(80)]
    );
    // `$var wire WIDTH ID NAME $end`
    let vars: BTreeSet<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with("$var"))
        .filter_map(|l| l.split_whitespace().nth(4))
        .collect();
    for name in ["in_valid", "out_valid", "out", "clk"] {
        assert!(vars.contains(name), "`{name}` not declared; vars: {vars:?}");
    }
    assert!(text.contains("$enddefinitions"));
    // At least one clock cycle per sample.
    let stamps = text.lines().filter(|l| l.starts_with('#')).count();
    assert!(stamps >= 2 * 50, "{stamps} timestamps");
    assert_eq!(listing(dir.path()), BTreeSet::from(["F.vcd".to_string()]));
}

#[cfg(unix)]
#[test]
fn sim_writes_to_a_device_in_place() {
    // /dev/null is written, not replaced by a renamed temporary file.
    let null = Path::new("/dev/null");
    if !is_char_device(null) {
        return;
    }
    chebrdf()
        .args([
            "sim",
            "--count",
            "50",
            "--dump",
            "/dev/null",
            "--vcd",
            "/dev/null",
        ])
        .assert()
        .success();
    assert!(is_char_device(null), "/dev/null is no longer a device");
}

/// `--kernel` on sim, verify and bench: each kernel the CPU has runs (sim bit-exact, its
/// fast cross-check on that kernel), one it lacks is refused with one `error:` line, and an
/// unknown name is a usage error.
#[test]
fn kernel_switch_runs_each_kernel_the_cpu_has_and_refuses_the_rest() {
    use chebrdf::models::fast::Kernel;
    for k in Kernel::CONCRETE {
        let name = k.name();
        if k.available() {
            for unit in ["paper", "explog"] {
                let j = sim_json(&["--unit", unit, "--count", "3000", "--kernel", name]);
                assert_eq!(j["bit_exact"], true, "{unit} {name}");
                assert_eq!(j["kernel"], name);
                assert_eq!(j["mismatches_fast"], 0);
            }
        } else {
            for cmd in [
                &["sim", "--count", "10"][..],
                &["verify", "--exhaustive", "--arg", "core"],
                &["bench", "--runs", "1", "--no-verilator"],
            ] {
                let out = chebrdf()
                    .args(cmd)
                    .args(["--kernel", name])
                    .output()
                    .unwrap();
                let err = String::from_utf8_lossy(&out.stderr);
                assert!(!out.status.success(), "{cmd:?} {name}");
                assert!(err.starts_with("error: ") && err.contains(name), "{err}");
                assert_eq!(err.lines().count(), 1, "{err}");
            }
        }
    }
    let out = chebrdf()
        .args(["sim", "--count", "10", "--kernel", "avx3"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown kernel"));
}
