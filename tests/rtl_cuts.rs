//! The pipeline cuts of the reference RTL (SPEC section 11, issue 12), checked without a
//! Rust model of them: tests/rtl/tb_cuts.v runs the uncut unit and several cut ones on the
//! same random traffic (stalls, bubbles, resets) and requires each cut unit to behave as the
//! uncut one followed by its extra depth, cycle by cycle (see its header). Icarus covers
//! every front end, argument mode and micro-architecture of the paper unit (and its narrowest
//! and widest widths) and both explog front ends; Verilator the default paper configuration
//! and explog phong, on longer runs.
//! Also: `verilator --lint-only -Wall` is clean with the cuts at 0 and with masks set, and
//! the bench fails when its expected depth is off by one. A missing simulator fails these
//! tests, it does not skip them.

use chebrdf::rtl::cosim;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bench() -> PathBuf {
    repo().join("tests/rtl/tb_cuts.v")
}

/// rtl_model/*.v but the vector testbench (tb_brdf.v).
fn sources() -> Vec<PathBuf> {
    cosim::rtl_sources(&cosim::default_rtl_dir())
        .unwrap()
        .into_iter()
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with("tb_"))
        .collect()
}

/// Runs `cmd`; a simulator that cannot be started fails the test, naming its package.
fn run(mut cmd: Command, package: &str) -> Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("{cmd:?} could not run ({e}): apt-get install {package}"))
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// A small vector set of `args` (its params.vh, tables and stimulus data are what the bench
/// needs; the data repeat over the run).
fn export(dir: &Path, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["export", "--out", dir.to_str().unwrap(), "--count", "600"])
        .args(args)
        .output()
        .expect("chebrdf runs");
    assert!(out.status.success(), "export {args:?}: {}", text(&out));
}

/// Builds tb_cuts for the set in `vectors` with Icarus, runs it for `cycles`, returns the
/// bench's report (its `SET` and `RESULT` lines).
fn icarus(vectors: &Path, cycles: u32, defines: &[&str]) -> (bool, String) {
    let t = tempfile::tempdir().unwrap();
    let exe = t.path().join("tb");
    let mut c = Command::new("iverilog");
    c.args(["-g2012", "-s", "tb_cuts", "-I"])
        .arg(vectors)
        .arg("-o")
        .arg(&exe)
        .args(defines.iter().map(|d| format!("-D{d}")))
        .arg(bench())
        .args(sources());
    let out = run(c, "iverilog");
    assert!(out.status.success(), "iverilog: {}", text(&out));
    let mut c = Command::new("vvp");
    c.arg("-n")
        .arg(&exe)
        .arg(format!("+cycles={cycles}"))
        .current_dir(vectors);
    verdict(run(c, "iverilog"))
}

fn verilator(vectors: &Path, cycles: u32) -> (bool, String) {
    let t = tempfile::tempdir().unwrap();
    let mdir = t.path().join("obj");
    let mut c = Command::new("verilator");
    c.args(["--binary", "--timing", "-j", "2"])
        .arg(format!("-I{}", vectors.display()))
        .args(["--top-module", "tb_cuts", "-o", "tb", "--Mdir"])
        .arg(&mdir)
        .arg(bench())
        .args(sources());
    let out = run(c, "verilator");
    assert!(out.status.success(), "verilator: {}", text(&out));
    let mut c = Command::new(mdir.join("tb"));
    c.arg(format!("+cycles={cycles}")).current_dir(vectors);
    verdict(run(c, "verilator"))
}

fn verdict(out: Output) -> (bool, String) {
    let s = text(&out);
    let report: Vec<&str> = s
        .lines()
        .filter(|l| l.starts_with("SET") || l.starts_with("RESULT") || l.starts_with("MISMATCH"))
        .collect();
    let pass = report.iter().any(|l| l.starts_with("RESULT: PASS"));
    assert!(
        pass || report.iter().any(|l| l.starts_with("RESULT: FAIL")),
        "no verdict:\n{s}"
    );
    (pass, report.join("\n"))
}

/// Exports `modes` under `t` and runs the bench on each set in Icarus.
fn icarus_modes(t: &Path, modes: &[(&str, &[&str])]) {
    for (name, args) in modes {
        let dir = t.join(name);
        export(&dir, args);
        let (pass, report) = icarus(&dir, ICARUS_CYCLES, &[]);
        eprintln!("icarus {name}:\n{report}");
        assert!(pass, "icarus {name}:\n{report}");
    }
}

/// Icarus runs the paper unit at about 1 000 cycles a second with five units in the bench.
const ICARUS_CYCLES: u32 = 2000;

#[test]
fn icarus_paper_every_mode() {
    // The repository's default set (blinn, angle, parallel), then every other mode.
    let (pass, report) = icarus(&repo().join("vectors"), ICARUS_CYCLES, &[]);
    eprintln!("icarus default:\n{report}");
    assert!(pass, "icarus default:\n{report}");
    let t = tempfile::tempdir().unwrap();
    icarus_modes(
        t.path(),
        &[
            (
                "phong-angle-shared",
                &["--model", "phong", "--micro", "shared"],
            ),
            (
                "phong-angle",
                &["--model", "phong", "--rounding", "half-even"],
            ),
            (
                "blinn-cosine-shared",
                &["--arg", "cosine", "--micro", "shared"],
            ),
            (
                "phong-cosine-wrap",
                &["--model", "phong", "--arg", "cosine", "--overflow", "wrap"],
            ),
            // The narrowest widths: W_S = 4, a 5-bit CUT_SQRT.
            (
                "narrow-blinn-angle",
                &[
                    "--w-in", "4", "--w-d", "4", "--w-x", "5", "--w-coef", "4", "--w-out", "1",
                    "--n-max", "64",
                ],
            ),
            // core: only the Horner cuts (parallel) apply.
            ("core", &["--arg", "core", "--rounding", "half-even"]),
        ],
    );
}

#[test]
fn icarus_explog_widest_paper_and_a_failing_control() {
    let t = tempfile::tempdir().unwrap();
    icarus_modes(
        t.path(),
        &[
            ("explog-blinn", &["--unit", "explog"]),
            (
                "explog-phong-trunc",
                &[
                    "--unit",
                    "explog",
                    "--model",
                    "phong",
                    "--rounding",
                    "trunc",
                ],
            ),
        ],
    );
    // The widest widths (W_S = 26: a 27-bit CUT_SQRT, 34 extra sub-stages in set 0), on a
    // shorter run (this bench is the slowest in Icarus).
    let wide = t.path().join("wide-phong-angle");
    export(
        &wide,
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
    let (pass, report) = icarus(&wide, 1000, &[]);
    eprintln!("icarus wide-phong-angle:\n{report}");
    assert!(pass, "icarus wide-phong-angle:\n{report}");
    // The bench can fail: set 0 expecting one edge too few.
    let (pass, report) = icarus(&repo().join("vectors"), 1000, &["TB_CUTS_BREAK"]);
    assert!(!pass, "a wrong depth passed:\n{report}");
    assert!(report.contains("MISMATCH set=0"), "{report}");
    assert!(!report.contains("MISMATCH set=1"), "{report}");
}

#[test]
fn verilator_default_and_explog_phong() {
    let t = tempfile::tempdir().unwrap();
    let explog = t.path().join("explog-phong");
    export(&explog, &["--unit", "explog", "--model", "phong"]);
    for (name, dir) in [
        ("default", repo().join("vectors")),
        ("explog-phong", explog),
    ] {
        let (pass, report) = verilator(&dir, 20_000);
        eprintln!("verilator {name}:\n{report}");
        assert!(pass, "verilator {name}:\n{report}");
    }
}

/// The distance form's five CUT_DOT bits (magnitudes, row groups, squares, the sum's
/// compressors, the sum; the bench's explog sets 0-2 take CUT_DOT 31, 6 and 25 when
/// params.vh defines the form), in both simulators, against the uncut unit.
#[test]
fn distance_form_cuts_in_icarus_and_verilator() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("distance");
    export(
        &dir,
        &[
            "--unit",
            "explog",
            "--dot-form",
            "distance",
            "--w-in",
            "14",
            "--w-d",
            "18",
            "--log-frac",
            "16",
            "--p-frac",
            "11",
            "--exp-frac",
            "10",
        ],
    );
    let (pass, report) = icarus(&dir, ICARUS_CYCLES, &[]);
    eprintln!("icarus distance:\n{report}");
    assert!(pass, "icarus distance:\n{report}");
    let (pass, report) = verilator(&dir, 20_000);
    eprintln!("verilator distance:\n{report}");
    assert!(pass, "verilator distance:\n{report}");
}

/// `verilator --lint-only -Wall` on both units, cuts at 0 and with masks (-G overrides).
#[test]
fn lint_clean_with_and_without_cuts() {
    let front = "-GCUT_DOT=1 -GDEPTH_DOT=2 -GCUT_DOT_LN=1 -GDEPTH_DOT_LN=2 -GCUT_REFLECT=1 \
                 -GDEPTH_REFLECT=2 -GCUT_DOT_VR=1 -GDEPTH_DOT_VR=2";
    let horner = "-GCUT_HORNER1=3 -GDEPTH_HORNER1=3 -GCUT_HORNER2=1 -GDEPTH_HORNER2=2";
    // W_S = 16 by default: 17 sqrt bits.
    let all = format!(
        "{front} -GCUT_SQRT=131071 -GCUT_POLY=7 -GDEPTH_ANGLE_ROOT=18 -GCUT_ANGLE_X=1 \
         -GDEPTH_ANGLE_X=2"
    );
    let sparse = "-GCUT_SQRT=65537 -GCUT_POLY=4 -GDEPTH_ANGLE_ROOT=3 -GCUT_HORNER1=2 \
                  -GDEPTH_HORNER1=2";
    let mut runs: Vec<(String, String)> = Vec::new();
    for (arg, model, micro) in [
        (0, 0, 0),
        (0, 1, 1),
        (1, 1, 0),
        (1, 0, 1),
        (2, 0, 0),
        (2, 1, 1),
    ] {
        let mode = format!("-GARG={arg} -GMODEL={model} -GMICRO={micro}");
        runs.push(("brdf_unit".into(), mode.clone()));
        let h = if micro == 0 { horner } else { "" };
        runs.push(("brdf_unit".into(), format!("{mode} {all} {h}")));
        if micro == 0 {
            runs.push(("brdf_unit".into(), format!("{mode} {sparse}")));
        }
    }
    let explog = format!(
        "{front} -GCUT_LOG_T=1 -GDEPTH_LOG_T=2 -GCUT_LOG_L=1 -GDEPTH_LOG_L=2 -GCUT_MUL_N=3 \
         -GDEPTH_MUL_N=3 -GCUT_EXP_T=1 -GDEPTH_EXP_T=2 -GCUT_EXP_Y=1 -GDEPTH_EXP_Y=2"
    );
    // log_norm: every bit (clamp, five steps), one bit (before the table read), two.
    let log_norm = [
        "-GCUT_LOG_NORM=63 -GDEPTH_LOG_NORM=7",
        "-GCUT_LOG_NORM=32 -GDEPTH_LOG_NORM=2",
        "-GCUT_LOG_NORM=5 -GDEPTH_LOG_NORM=3",
    ];
    for model in [0, 1] {
        runs.push(("brdf_explog".into(), format!("-GMODEL={model}")));
        runs.push(("brdf_explog".into(), format!("-GMODEL={model} {explog}")));
        runs.push((
            "brdf_explog".into(),
            format!("-GMODEL={model} {explog} {}", log_norm[model]),
        ));
    }
    runs.push((
        "brdf_explog".into(),
        format!("-GMODEL=0 {} -GCUT_MUL_N=2 -GDEPTH_MUL_N=2", log_norm[2]),
    ));
    // mul_n: every bit, bit 2 alone (the product before the clamp), bits 0 and 2, bits 1
    // and 2; with bit 8 (the default W_L 29: the slices apart) every bit and bits 0 and 2.
    for (cut, depth) in [(7, 4), (4, 2), (5, 3), (6, 3), (263, 4), (261, 3)] {
        runs.push((
            "brdf_explog".into(),
            format!("-GMODEL=0 -GCUT_MUL_N={cut} -GDEPTH_MUL_N={depth}"),
        ));
    }
    // exp_y: every bit, bit 0 alone, bits 1 and 2 (e and the shifted value, brdf_exp2).
    for (cut, depth) in [(7, 4), (1, 2), (6, 3), (2, 2), (4, 2)] {
        runs.push((
            "brdf_explog".into(),
            format!("-GMODEL=0 -GCUT_EXP_Y={cut} -GDEPTH_EXP_Y={depth}"),
        ));
    }
    // The distance form, uncut and with each of its cut masks' shapes.
    for (cut, depth) in [
        (0, 1),
        (1, 2),
        (15, 5),
        (6, 3),
        (9, 3),
        (31, 6),
        (16, 2),
        (25, 4),
    ] {
        runs.push((
            "brdf_explog".into(),
            format!("-GMODEL=0 -GDOT_FORM=1 -GCUT_DOT={cut} -GDEPTH_DOT={depth}"),
        ));
    }
    for (top, g) in runs {
        let mut c = Command::new("verilator");
        c.args(["--lint-only", "-Wall", "--top-module", &top])
            .args(g.split_whitespace())
            .args(sources());
        let out = run(c, "verilator");
        assert!(
            out.status.success() && text(&out).trim().is_empty(),
            "{top} {g}:\n{}",
            text(&out)
        );
    }
}
