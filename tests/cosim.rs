//! Co-simulation of the reference RTL (`rtl_model/`) against exported vectors, in Icarus
//! Verilog and in Verilator: every mode, front end and micro-architecture, the narrowest
//! and widest accepted widths, n_max other than 1000, saturating and wrapping overflow, each
//! with at least 10 000 samples plus bubbles, stalls and a mid-run reset. Each
//! configuration is built once per simulator (the Verilator builds dominate the time); the
//! tests run in parallel. A missing simulator fails these tests, it does not skip them.
//!
//! Also: the testbench can fail (a corrupted expect word and a corrupted ROM word give
//! `RESULT: FAIL`), and `chebrdf cosim` passes the verdict on as its exit status.

mod common;

use chebrdf::rtl::cosim::{self, Build, Simulator};
use common::cosim::{
    build_and_pass_both, check_cut, check_traffic, manifest, overrange_run, pass,
    vcd_names_the_models_signals,
};
use std::path::{Path, PathBuf};
use std::process::Command;

const SAMPLES: &str = "10000";

fn rtl() -> PathBuf {
    cosim::default_rtl_dir()
}

fn export(dir: &Path, args: &[&str]) -> serde_json::Value {
    common::cosim::export(dir, SAMPLES, args)
}

/// Exports, builds in both simulators, runs, and checks the traffic the vectors hold.
/// Returns the vector directory and the builds (for further runs on copies).
fn cosim_both(name: &str, args: &[&str]) -> (tempfile::TempDir, PathBuf, Vec<Build>) {
    let t = tempfile::Builder::new()
        .prefix(&format!("cosim-{name}-"))
        .tempdir()
        .unwrap();
    let dir = t.path().join("v");
    let m = export(&dir, args);
    assert!(m["counts"]["samples"].as_u64().unwrap() >= 10_000);
    check_traffic(&m);
    let builds = build_and_pass_both(name, &dir, &m);
    (t, dir, builds)
}

/// A copy of a vector directory with one line of `file` replaced by `edit`.
fn corrupt(
    dir: &Path,
    to: &Path,
    file: &str,
    pick: impl Fn(usize, &str) -> Option<String>,
) -> usize {
    std::fs::create_dir_all(to).unwrap();
    for f in [
        "params.vh",
        "stim.hex",
        "expect.hex",
        "rom.hex",
        "manifest.json",
    ] {
        std::fs::copy(dir.join(f), to.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(dir.join(file)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let (k, new) = lines
        .iter()
        .enumerate()
        .find_map(|(k, l)| pick(k, l).map(|n| (k, n)))
        .expect("a line to corrupt");
    assert_ne!(lines[k], new);
    lines[k] = new;
    std::fs::write(to.join(file), lines.join("\n") + "\n").unwrap();
    k
}

/// Flips the lowest bit of a hex line.
fn flip_lsb(line: &str) -> String {
    let (head, last) = line.split_at(line.len() - 1);
    let d = u32::from_str_radix(last, 16).unwrap() ^ 1;
    format!("{head}{d:x}")
}

#[test]
fn default_config_passes_and_corrupted_vectors_fail() {
    let (t, dir, builds) = cosim_both("default", &[]);
    let m = manifest(&dir);
    let out_valid_bit = m["files"]["expect.hex"]["layout"]["fields"][1]["lsb"]
        .as_u64()
        .unwrap();

    // One expect word: the output code of the first valid output, off by one LSB.
    let bad_expect = t.path().join("bad_expect");
    let k = corrupt(&dir, &bad_expect, "expect.hex", |_, l| {
        let v = u64::from_str_radix(l, 16).unwrap();
        ((v >> out_valid_bit) & 1 == 1).then(|| flip_lsb(l))
    });
    // One ROM word: n = 1 (about a tenth of the log-uniform exponents) set to zero, so its
    // outputs drop to 0.
    let bad_rom = t.path().join("bad_rom");
    corrupt(&dir, &bad_rom, "rom.hex", |_, l| {
        Some("0".repeat(l.len())).filter(|z| z != l)
    });

    for b in &builds {
        let v = b.run(&bad_expect, None).unwrap();
        assert!(!v.pass, "{}: a corrupted expect word passed", b.sim);
        assert_eq!(v.mismatches, 1, "{}: {}", b.sim, v.result_line);
        assert_eq!(v.first_mismatch, Some(k as u64));
        assert!(v.result_line.starts_with(&format!(
            "RESULT: FAIL cycles={} mismatches=1 first_mismatch_cycle={k}",
            m["counts"]["cycles"]
        )));
        assert!(
            v.report[0].starts_with(&format!("MISMATCH cycle={k} expected")),
            "{:?}",
            v.report
        );

        let v = b.run(&bad_rom, None).unwrap();
        assert!(!v.pass, "{}: a corrupted ROM word passed", b.sim);
        assert!(v.mismatches > 0);
        // at most 10 mismatches printed, then the verdict
        assert!(v.report.len() <= 11);
        assert!(v.report.last().unwrap().starts_with("RESULT: FAIL"));
    }
}

#[test]
fn phong_angle_shared_half_even() {
    cosim_both(
        "phong-angle-shared",
        &[
            "--model",
            "phong",
            "--micro",
            "shared",
            "--rounding",
            "half-even",
        ],
    );
}

#[test]
fn blinn_cosine_wrap_trunc() {
    cosim_both(
        "blinn-cosine-wrap",
        &[
            "--arg",
            "cosine",
            "--overflow",
            "wrap",
            "--rounding",
            "trunc",
        ],
    );
}

#[test]
fn phong_cosine_shared_n255_mixed_rounding() {
    cosim_both(
        "phong-cosine-shared-n255",
        &[
            "--model",
            "phong",
            "--arg",
            "cosine",
            "--micro",
            "shared",
            "--n-max",
            "255",
            "--round-at",
            "dot=trunc",
            "--round-at",
            "reflect=half-even",
            "--round-at",
            "out=half-even",
        ],
    );
}

#[test]
fn core_n64_cheb_mixed_rounding() {
    cosim_both(
        "core-n64",
        &[
            "--arg",
            "core",
            "--n-max",
            "64",
            "--coef",
            "cheb",
            "--round-at",
            "t=trunc",
            "--round-at",
            "out=half-even",
        ],
    );
}

#[test]
fn core_shared_law() {
    cosim_both(
        "core-shared-law",
        &["--arg", "core", "--micro", "shared", "--coef", "law"],
    );
}

#[test]
fn narrowest_blinn_angle_wrap() {
    cosim_both(
        "narrow-blinn-angle",
        &[
            "--w-in",
            "4",
            "--w-d",
            "4",
            "--w-x",
            "4",
            "--w-coef",
            "4",
            "--w-out",
            "1",
            "--overflow",
            "wrap",
        ],
    );
}

#[test]
fn narrowest_phong_cosine_shared() {
    // w_x = 5 is the narrowest argument the cosine ROM accepts at these widths.
    cosim_both(
        "narrow-phong-cosine",
        &[
            "--model", "phong", "--arg", "cosine", "--micro", "shared", "--w-in", "4", "--w-d",
            "4", "--w-x", "5", "--w-coef", "4", "--w-out", "1", "--n-max", "64",
        ],
    );
}

#[test]
fn narrowest_core_trunc() {
    cosim_both(
        "narrow-core",
        &[
            "--arg",
            "core",
            "--w-x",
            "4",
            "--w-coef",
            "4",
            "--w-out",
            "1",
            "--n-max",
            "255",
            "--rounding",
            "trunc",
        ],
    );
}

#[test]
fn widest_phong_angle_half_even() {
    cosim_both(
        "wide-phong-angle",
        &[
            "--model",
            "phong",
            "--w-in",
            "26",
            "--w-d",
            "26",
            "--w-x",
            "26",
            "--w-coef",
            "26",
            "--w-out",
            "16",
            "--rounding",
            "half-even",
        ],
    );
}

#[test]
fn widest_blinn_cosine_shared() {
    cosim_both(
        "wide-blinn-cosine",
        &[
            "--arg", "cosine", "--micro", "shared", "--w-in", "26", "--w-d", "26", "--w-x", "26",
            "--w-coef", "26", "--w-out", "16",
        ],
    );
}

#[test]
fn widest_core_shared_wrap() {
    cosim_both(
        "wide-core",
        &[
            "--arg",
            "core",
            "--micro",
            "shared",
            "--w-x",
            "26",
            "--w-coef",
            "26",
            "--w-out",
            "16",
            "--overflow",
            "wrap",
        ],
    );
}

#[test]
fn overrange_phong_vectors_wrap() {
    let args = ["--model", "phong", "--overflow", "wrap", "--n-max", "255"];
    overrange_run(
        &args,
        (10_000, 0x2545_f491_4f6c_dd1d),
        ("wraps", 1000),
        |a| cosim_both("overrange-phong-wrap", a),
    );
}

#[test]
fn overrange_blinn_vectors_saturate_cosine_shared() {
    let args = ["--arg", "cosine", "--micro", "shared"];
    overrange_run(
        &args,
        (10_000, 0x2545_f491_4f6c_dd1d),
        ("saturations", 1000),
        |a| cosim_both("overrange-blinn-saturate", a),
    );
}

#[test]
fn sphere_scene_trunc_w_out_10() {
    cosim_both(
        "sphere",
        &[
            "--workload",
            "sphere",
            "--rounding",
            "trunc",
            "--w-out",
            "10",
        ],
    );
}

/// `chebrdf cosim` on the committed sample: the RESULT line and the exit status.
#[test]
fn the_cosim_command_passes_the_verdict_on() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sample = repo.join("vectors");
    for sim in ["icarus", "verilator"] {
        let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
            .args(["cosim", "--sim", sim])
            .arg(&sample)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{sim}: {stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(stdout.contains("RESULT: PASS cycles="), "{stdout}");
    }
    // A failing set: non-zero exit, the RESULT line, and an error line.
    let t = tempfile::tempdir().unwrap();
    let bad = t.path().join("bad");
    corrupt(&sample, &bad, "expect.hex", |k, l| {
        (k == 40).then(|| flip_lsb(l))
    });
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["cosim", "--sim", "icarus"])
        .arg(&bad)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("RESULT: FAIL") && stdout.contains("first_mismatch_cycle=40"),
        "{stdout}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error:"));
    // The RTL VCD: written where asked, with the model's signal names.
    vcd_names_the_models_signals(
        &sample,
        &t.path().join("rtl.vcd"),
        &chebrdf::device::design::Design::new(&Default::default()).unwrap(),
    );
}

#[test]
fn a_missing_simulator_names_its_package() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let empty = tempfile::tempdir().unwrap();
    for (sim, package) in [("icarus", "iverilog"), ("verilator", "verilator")] {
        let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
            .args(["cosim", "--sim", sim])
            .arg(repo.join("vectors"))
            .env("PATH", empty.path())
            .output()
            .unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error:") && err.contains(&format!("apt-get install {package}")),
            "{err}"
        );
    }
}

/// Yosys 0.23 synthesises `brdf_unit` for iCE40 in every mode and micro-architecture, with
/// the parameters of a vector set's params.vh (narrow widths keep it quick) and its ROM
/// from rom.hex; `check -assert` fails on a design problem (a multiple driver, a loop).
#[test]
fn yosys_synthesises_every_mode() {
    let narrow = [
        "--w-in", "6", "--w-d", "6", "--w-x", "6", "--w-coef", "6", "--w-out", "4",
    ];
    for (name, mode) in [
        (
            "blinn-angle-shared",
            &["--micro", "shared", "--n-max", "64"][..],
        ),
        ("phong-angle", &["--model", "phong", "--n-max", "64"][..]),
        (
            "phong-cosine-shared-wrap",
            &[
                "--model",
                "phong",
                "--arg",
                "cosine",
                "--micro",
                "shared",
                "--overflow",
                "wrap",
                "--n-max",
                "64",
            ][..],
        ),
        (
            "core",
            &["--arg", "core", "--n-max", "64", "--rounding", "half-even"][..],
        ),
    ] {
        let t = tempfile::tempdir().unwrap();
        let dir = t.path().join("v");
        common::cosim::export(&dir, "10", &[&narrow[..], mode].concat());
        // brdf_unit's integer parameters from params.vh (an exponent set's N_WORDS and
        // N_BASE, which a full-range set's params.vh leaves to their defaults, as they are).
        common::cosim::yosys_synth(
            "brdf_unit",
            &dir,
            &["N_WORDS", "N_BASE"],
            &[("ROM_FILE", "rom.hex")],
            name,
        );
    }
}

/// Exponents outside the ROM reach the RTL through exported vectors: the hard workload's
/// n = 0 and n = n_max + 1 samples, and a CSV with such rows under `--out-of-range-n`. The
/// model's defined output (0) and the RTL's agree under both simulators.
#[test]
fn out_of_range_exponents_are_exported_and_pass() {
    let t = tempfile::tempdir().unwrap();
    let csv = t.path().join("bad_n.csv");
    let mut s = String::from("nx,ny,nz,hx,hy,hz,n\n");
    for n in [0, 1, 1000, 1001, 1023, 7] {
        s += &format!("0,0,1,0,0,1,{n}\n");
    }
    std::fs::write(&csv, s).unwrap();
    let refused = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["sim", "--inputs", csv.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        !refused.status.success() && err.contains("--out-of-range-n"),
        "{err}"
    );
    for (name, args) in [
        ("hard", vec!["--workload", "hard", "--count", "2000"]),
        (
            "csv",
            vec!["--inputs", csv.to_str().unwrap(), "--out-of-range-n"],
        ),
    ] {
        let dir = t.path().join(name);
        let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
            .args(["export", "--out", dir.to_str().unwrap()])
            .args(&args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // The stimulus carries n = 0 (its in_exp field is all zeros on some valid cycle).
        let sim = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
            .args(["sim", "--json"])
            .args(&args)
            .output()
            .unwrap();
        let v: serde_json::Value = serde_json::from_slice(&sim.stdout).unwrap();
        assert!(v["n_out_of_range"].as_u64().unwrap() >= 2, "{name}: {v}");
        assert_eq!(v["bit_exact"], true);
        for s in Simulator::ALL {
            let b = cosim::build(s, &rtl(), &dir, false).unwrap();
            pass(&b, &dir);
        }
    }
}

/// Pipelined sets (`--target-mhz`, docs/design.md section 8a): the RTL's generate-guarded
/// cut registers against the model's latency, in both simulators. The set's manifest says
/// which stages are cut; each test checks that something is.
/// `args`: the export's flags, separated by spaces.
fn cosim_pipelined(name: &str, args: &str) {
    let args: Vec<&str> = args.split_whitespace().collect();
    let (_t, dir, _) = cosim_both(name, &args);
    let m = manifest(&dir);
    check_cut(name, &m);
    let params = std::fs::read_to_string(dir.join("params.vh")).unwrap();
    assert!(params.contains("`define CHEBRDF_CUTS"));
    // The RTL's VCD names every signal of the model's waveform, the cut stages' valid bits
    // included.
    let vcd = dir.join("rtl.vcd");
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["cosim", "--sim", "icarus", "--vcd"])
        .arg(&vcd)
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&vcd).unwrap();
    let names: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("$var"))
        .filter_map(|l| l.split_whitespace().nth(4))
        .collect();
    let cfg: chebrdf::device::config::Config = serde_json::from_value(m["config"].clone()).unwrap();
    let d = chebrdf::device::design::Design::new(&cfg).unwrap();
    let mut cut_signals = 0;
    for (name, _) in chebrdf::models::cycle::signals(&d) {
        assert!(
            names.contains(&name.as_str()),
            "{name} missing from the RTL VCD"
        );
        cut_signals += (name.contains("_c") && name.ends_with("_valid")) as usize;
    }
    assert!(
        cut_signals > 0,
        "{name}: no sub-stage valid bit in the waveform"
    );
}

#[test]
fn pipelined_default_40_mhz() {
    cosim_pipelined("pipe-default-40", "--target-mhz 40");
}

#[test]
fn pipelined_phong_angle_50_mhz_half_even() {
    cosim_pipelined(
        "pipe-phong-50",
        "--target-mhz 50 --model phong --rounding half-even",
    );
}

#[test]
fn pipelined_blinn_angle_shared_25_mhz_wrap() {
    cosim_pipelined(
        "pipe-shared-25",
        "--target-mhz 25 --micro shared --overflow wrap",
    );
}

#[test]
fn pipelined_phong_angle_shared_10_mhz_up5k() {
    cosim_pipelined(
        "pipe-phong-shared-up5k",
        "--target-mhz 10 --part up5k --model phong --micro shared",
    );
}

#[test]
fn pipelined_core_50_mhz_trunc() {
    cosim_pipelined(
        "pipe-core-50",
        "--target-mhz 50 --arg core --rounding trunc",
    );
}

#[test]
fn pipelined_40_mhz_with_an_exponent_set() {
    cosim_pipelined("pipe-nset-40", "--target-mhz 40 --n-set 3,17,200,999");
}
