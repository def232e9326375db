//! Co-simulation of the explog unit's reference RTL (`rtl_model/brdf_explog.v`) against
//! exported explog vector sets, in Icarus Verilog and in Verilator: both front ends, log2
//! tables of 1 to 64 segments, exp2 tables of 1 to 16, `w_out` 6, 8 and 10, the explog
//! widths varied, every rounding mode (also mixed per point), saturating and wrapping
//! overflow (with over-range vectors that wrap), n_max 255 and 1000. Each set is small (a
//! few hundred samples, with bubbles, stalls and a mid-run reset): the Verilator builds
//! dominate the time, and the paper unit's long runs (tests/cosim.rs) already cover the
//! shared clocking. A missing simulator fails these tests, it does not skip them.
//!
//! Also: a corrupted table word gives `RESULT: FAIL`, and the RTL's VCD has every signal of
//! the model's explog waveform.

mod common;

use chebrdf::rtl::cosim;
use common::cosim::{
    build_and_pass_both, check_cut, check_traffic, manifest, overrange_run,
    vcd_names_the_models_signals,
};
use std::path::{Path, PathBuf};

const SAMPLES: &str = "400";

fn export(dir: &Path, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["--unit", "explog"];
    all.extend_from_slice(args);
    common::cosim::export(dir, SAMPLES, &all)
}

/// Exports an explog set, checks its traffic and files, and co-simulates it in both
/// simulators; returns the temporary directory, the set and the builds.
fn cosim_both(name: &str, args: &[&str]) -> (tempfile::TempDir, PathBuf, Vec<cosim::Build>) {
    let t = tempfile::Builder::new()
        .prefix(&format!("cosim-explog-{name}-"))
        .tempdir()
        .unwrap();
    let dir = t.path().join("v");
    let m = export(&dir, args);
    check_traffic(&m);
    assert!(m["explog"]["formats"]["log"]["w_a"].as_u64().unwrap() >= 1);
    assert!(
        !dir.join("rom.hex").exists(),
        "an explog set has no rom.hex"
    );
    for f in ["log_rom.hex", "exp_rom.hex"] {
        assert!(
            m["files"][f]["layout"]["width"].as_u64().unwrap() > 0,
            "{f}"
        );
    }
    let params = std::fs::read_to_string(dir.join("params.vh")).unwrap();
    assert!(params.contains("`define CHEBRDF_EXPLOG"));
    let builds = build_and_pass_both(name, &dir, &m);
    (t, dir, builds)
}

/// The default explog configuration; one corrupted log2 table word must fail in both
/// simulators, and the RTL's VCD must name every signal of the model's waveform.
#[test]
fn default_blinn_passes_and_a_corrupted_table_fails() {
    let (t, dir, builds) = cosim_both("default", &[]);
    let bad = t.path().join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    for f in [
        "params.vh",
        "stim.hex",
        "expect.hex",
        "log_rom.hex",
        "exp_rom.hex",
    ] {
        std::fs::copy(dir.join(f), bad.join(f)).unwrap();
    }
    // Every segment's c set to 0: every output with d in (0, 1) changes.
    let text = std::fs::read_to_string(dir.join("log_rom.hex")).unwrap();
    let m = manifest(&dir);
    let w_c = m["explog"]["formats"]["log"]["w_c"].as_u64().unwrap() as u32;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            let digits = l.len();
            let v = u128::from_str_radix(l, 16).unwrap() & !((1u128 << w_c) - 1);
            format!("{v:0digits$x}")
        })
        .collect();
    std::fs::write(bad.join("log_rom.hex"), lines.join("\n") + "\n").unwrap();
    for b in &builds {
        let v = b.run(&bad, None).unwrap();
        assert!(!v.pass, "{}: a corrupted table passed", b.sim);
        assert!(v.mismatches > 0);
    }

    // The RTL's waveform: every register the model's waveform shows, by name.
    let cfg = chebrdf::device::config::Config {
        unit: chebrdf::device::config::Unit::Explog,
        ..Default::default()
    };
    let design = chebrdf::device::design::Design::new(&cfg).unwrap();
    vcd_names_the_models_signals(&dir, &t.path().join("rtl.vcd"), &design);
}

#[test]
fn phong_default() {
    cosim_both("phong", &["--model", "phong"]);
}

#[test]
fn blinn_8_log_4_exp_segments_trunc() {
    cosim_both(
        "blinn-8-4-trunc",
        &[
            "--log-segments",
            "8",
            "--exp-segments",
            "4",
            "--rounding",
            "trunc",
        ],
    );
}

#[test]
fn phong_64_log_segments_w_out_10_half_even() {
    cosim_both(
        "phong-64-w10-half-even",
        &[
            "--model",
            "phong",
            "--log-segments",
            "64",
            "--w-out",
            "10",
            "--rounding",
            "half-even",
        ],
    );
}

#[test]
fn blinn_w_out_10_wide_fractions() {
    cosim_both(
        "blinn-w10-wide",
        &[
            "--w-out",
            "10",
            "--log-frac",
            "24",
            "--p-frac",
            "16",
            "--exp-frac",
            "16",
        ],
    );
}

#[test]
fn blinn_n255_narrow_fractions_mixed_rounding() {
    cosim_both(
        "blinn-n255-mixed",
        &[
            "--n-max",
            "255",
            "--p-frac",
            "12",
            "--exp-frac",
            "11",
            "--round-at",
            "log=half-even",
            "--round-at",
            "p=trunc",
            "--round-at",
            "exp=trunc",
            "--round-at",
            "out=half-even",
        ],
    );
}

#[test]
fn narrow_blinn_4_log_2_exp_segments() {
    cosim_both(
        "narrow-blinn",
        &[
            "--w-in",
            "10",
            "--w-d",
            "10",
            "--w-out",
            "6",
            "--log-segments",
            "4",
            "--exp-segments",
            "2",
            "--log-frac",
            "10",
            "--p-frac",
            "8",
            "--exp-frac",
            "8",
        ],
    );
}

/// Narrow log and exp grids, where each table's `t` keeps more fraction bits than its
/// coefficients (`t` on `fr + seg_bits + 1` bits, so that the segments stay monotone).
#[test]
fn t_finer_than_the_coefficient_grid() {
    let d = chebrdf::device::design::Design::new(&chebrdf::device::config::Config {
        unit: chebrdf::device::config::Unit::Explog,
        log_frac: Some(18),
        exp_frac: Some(10),
        ..Default::default()
    })
    .unwrap();
    let f = &d.back.explog().expect("an explog design").fmt;
    assert!(f.log.t.frac_bits > f.log.fc && f.exp.t.frac_bits > f.exp.fc);
    cosim_both("t-finer", &["--log-frac", "18", "--exp-frac", "10"]);
}

#[test]
fn single_segment_tables_phong() {
    cosim_both(
        "one-segment-phong",
        &[
            "--model",
            "phong",
            "--log-segments",
            "1",
            "--exp-segments",
            "1",
        ],
    );
}

/// Over-range phong vectors (components uniform in [-2, 2]) with wrapping overflow: the dot
/// products and the mirror vector wrap, and d > 1 is clamped.
#[test]
fn overrange_phong_wrap() {
    let args = ["--model", "phong", "--overflow", "wrap"];
    overrange_run(&args, (400, 0x9e37_79b9_7f4a_7c15), ("wraps", 10), |a| {
        cosim_both("overrange-phong-wrap", a)
    });
}

/// Yosys 0.23 synthesises `brdf_explog` for iCE40 with a narrow set's parameters and its
/// tables; `check -assert` fails on a design problem, and the segment tables must be LUTs
/// (the issue allows the unit at most 2 block RAMs; it uses none).
#[test]
fn yosys_synthesises_explog_without_block_ram() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    export(
        &dir,
        &[
            "--model",
            "phong",
            "--w-in",
            "8",
            "--w-d",
            "8",
            "--w-out",
            "4",
            "--log-segments",
            "4",
            "--exp-segments",
            "2",
            "--log-frac",
            "8",
            "--p-frac",
            "6",
            "--exp-frac",
            "6",
            "--n-max",
            "64",
        ],
    );
    // params.vh names DOT_FORM only for a distance-form set (docs/vectors.md): a product
    // set such as this one keeps the RTL's default, 0.
    let log = common::cosim::yosys_synth(
        "brdf_explog",
        &dir,
        &["DOT_FORM"],
        &[
            ("LOG_ROM_FILE", "log_rom.hex"),
            ("EXP_ROM_FILE", "exp_rom.hex"),
        ],
        "explog",
    );
    // The statistics at the end (the log also names the RAM cells when it loads the
    // cell library).
    let stat = &log[log.rfind("Printing statistics").expect("stat ran")..];
    assert!(
        !stat.contains("SB_RAM40_4K"),
        "a table went into block RAM:\n{stat}"
    );
}

/// `cosim --unit explog` on an explog set says PASS; `--unit paper` on it is refused before
/// any simulation, with one error line.
#[test]
fn cosim_checks_the_sets_unit() {
    let dir = tempfile::tempdir().unwrap();
    export(dir.path(), &[]);
    let out = assert_cmd::Command::cargo_bin("chebrdf")
        .unwrap()
        .args(["cosim", "--unit", "explog"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("RESULT: PASS"));
    let out = assert_cmd::Command::cargo_bin("chebrdf")
        .unwrap()
        .args(["cosim", "--unit", "paper"])
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && err.starts_with("error:")
            && err.contains("explog unit, not paper")
    );
}

/// Pipelined explog sets (`--target-mhz`): the cut registers of brdf_explog against the
/// model's latency in both simulators.
/// `args`: the export's flags, separated by spaces.
fn cosim_pipelined(name: &str, args: &str) {
    let args: Vec<&str> = args.split_whitespace().collect();
    let (_t, dir, _) = cosim_both(name, &args);
    check_cut(name, &manifest(&dir));
}

#[test]
fn pipelined_blinn_40_mhz() {
    cosim_pipelined("pipe-40", "--target-mhz 40");
}

#[test]
fn pipelined_phong_50_mhz_trunc() {
    cosim_pipelined(
        "pipe-phong-50",
        "--target-mhz 50 --model phong --rounding trunc",
    );
}

/// A narrow explog unit at 35 MHz on the UP5K: the cut chooser puts a register inside
/// log_norm's normaliser (`CUT_LOG_NORM`, named in params.vh only when set), after mul_n's
/// product, after its slices' sum and after its clamp (`CUT_MUL_N` bits 0, 2 and 1), and mul_n's 17 x 11 product, split by Yosys over a SB_MAC16 and LUTs, is
/// registered as its two slices (bit 8, `cost::dsp::CUT_SLICES_BIT`: the RTL's other
/// form, same values), and exp_y is cut before its shift (`CUT_EXP_Y` bit 1, in brdf_exp2:
/// exp_y's fine segments are the UP5K's model); both simulators pass, and the RTL's
/// waveform has the model's `log_norm_c_valid` vector and `exp_y_c1_valid`.
#[test]
fn pipelined_up5k_35_mhz_log_norm_and_mul_n_cuts() {
    let flags = "--w-in 8 --w-d 14 --log-frac 12 --p-frac 9 --exp-frac 8 --part up5k \
                 --target-mhz 35";
    let args: Vec<&str> = flags.split_whitespace().collect();
    let (t, dir, _) = cosim_both("pipe-up5k-35", &args);
    let m = manifest(&dir);
    check_cut(flags, &m);
    let vh = std::fs::read_to_string(dir.join("params.vh")).unwrap();
    let (p, _) = chebrdf::flow::design::wrapper::params(&vh);
    assert!(vh.contains("`define CHEBRDF_CUT_LOG_NORM"));
    assert!(p["CUT_LOG_NORM"] > 0 && p["DEPTH_LOG_NORM"] > 1, "{vh}");
    assert_eq!(
        p["CUT_MUL_N"],
        7 | 1 << chebrdf::cost::dsp::CUT_SLICES_BIT,
        "mul_n cut after its product (its slices apart), the slices' sum and its clamp"
    );
    assert_eq!(p["CUT_EXP_Y"] & 2, 2, "exp_y cut before its shift");
    let cfg = chebrdf::device::config::Config::from_json_str(
        r#"{"unit": "explog", "w_in": 8, "w_d": 14, "log_frac": 12, "p_frac": 9,
            "exp_frac": 8, "part": "up5k", "target_mhz": 35}"#,
    )
    .unwrap();
    let design = chebrdf::device::design::Design::new(&cfg).unwrap();
    vcd_names_the_models_signals(&dir, &t.path().join("rtl.vcd"), &design);
}

/// The teapot unit (the HX8K design's teapot answer: distance form, w_in 17, w_d 20, log
/// 32/19, p 10, exp 32/8, log/p/exp trunc) at 40 MHz on the UP5K: mul_n's product is
/// split over two SB_MAC16, and its slices' sum and its clamp, one UP5K cycle too long
/// together, take a cycle each (`CUT_MUL_N` bits 0, 2, 1 and the slices apart, bit 8:
/// 263, four registers); both simulators pass, and the RTL's waveform has the model's
/// `mul_n_c3_valid`. Bit 8 is not a register: the same set with `CUT_MUL_N` 7 (the
/// product whole before bit 0's register, bit 2's register after it) passes too.
#[test]
fn pipelined_up5k_40_mhz_mul_n_sum_apart_from_its_clamp() {
    let flags = "--dot-form distance --w-in 17 --w-d 20 --log-segments 32 --log-frac 19 \
                 --p-frac 10 --exp-segments 32 --exp-frac 8 --round-at log=trunc \
                 --round-at p=trunc --round-at exp=trunc --part up5k --target-mhz 40";
    let args: Vec<&str> = flags.split_whitespace().collect();
    let (t, dir, _) = cosim_both("pipe-up5k-40", &args);
    let m = manifest(&dir);
    check_cut(flags, &m);
    let vh = std::fs::read_to_string(dir.join("params.vh")).unwrap();
    let (p, _) = chebrdf::flow::design::wrapper::params(&vh);
    let slices = 1 << chebrdf::cost::dsp::CUT_SLICES_BIT;
    assert_eq!(
        (p["CUT_MUL_N"], p["DEPTH_MUL_N"]),
        (7 | slices, 4),
        "mul_n cut after its product (slices apart), its slices' sum and its clamp"
    );
    let cfg = chebrdf::device::config::Config::from_json_str(
        r#"{"unit": "explog", "dot_form": "distance", "w_in": 17, "w_d": 20,
            "log_segments": 32, "log_frac": 19, "p_frac": 10, "exp_segments": 32,
            "exp_frac": 8, "rounding": {"log": "trunc", "p": "trunc", "exp": "trunc"},
            "part": "up5k", "target_mhz": 40}"#,
    )
    .unwrap();
    let design = chebrdf::device::design::Design::new(&cfg).unwrap();
    assert!(
        chebrdf::models::cycle::signals(&design)
            .iter()
            .any(|(n, _)| n == "mul_n_c3_valid")
    );
    vcd_names_the_models_signals(&dir, &t.path().join("rtl.vcd"), &design);
    // Bit 8 off: the same expected traffic.
    let whole = t.path().join("whole");
    std::fs::create_dir_all(&whole).unwrap();
    for e in std::fs::read_dir(&dir).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), whole.join(e.file_name())).unwrap();
    }
    let from = format!("{:>10};", 7 | slices);
    let edited: Vec<String> = vh
        .lines()
        .map(|l| match l.starts_with("localparam integer CUT_MUL_N ") {
            true => l.replace(&from, &format!("{:>10};", 7)),
            false => l.to_string(),
        })
        .collect();
    std::fs::write(whole.join("params.vh"), edited.join("\n") + "\n").unwrap();
    let (p, _) = chebrdf::flow::design::wrapper::params(
        &std::fs::read_to_string(whole.join("params.vh")).unwrap(),
    );
    assert_eq!(p["CUT_MUL_N"], 7);
    build_and_pass_both("pipe-up5k-40-whole", &whole, &m);
}

/// The dot product's distance form (`dot_form = distance`: 1 - |N - H|^2 / 2, its squares
/// written out as partial products), uncut and cut for 40 MHz (`CUT_DOT = 1`: the three
/// squares registered, their sum after the cut), and for 25 MHz on the UP5K, which its two
/// coarse segments cannot meet (`CUT_DOT = 20`: the row groups and the sum's compressors
/// registered, the fine segments' bits 2 and 4; 5, the squares instead of the
/// compressors, before bit 4 existed): both simulators pass, and params.vh defines the
/// form.
#[test]
fn blinn_distance_form_uncut_and_cut() {
    for (name, mhz) in [
        ("distance", ""),
        ("distance-40", ", \"target_mhz\": 40"),
        (
            "distance-up5k-25",
            ", \"target_mhz\": 25, \"part\": \"up5k\"",
        ),
    ] {
        let t = tempfile::tempdir().unwrap();
        let cfg = t.path().join("c.json");
        std::fs::write(
            &cfg,
            format!(
                "{{\"unit\": \"explog\", \"w_in\": 14, \"w_d\": 18, \"log_frac\": 16, \"p_frac\": 11, \"exp_frac\": 10, \"dot_form\": \"distance\"{mhz}}}"
            ),
        )
        .unwrap();
        let (_t, dir, _) = cosim_both(name, &["--config", cfg.to_str().unwrap()]);
        let params = std::fs::read_to_string(dir.join("params.vh")).unwrap();
        assert!(params.contains("`define CHEBRDF_DOT_FORM"), "{name}");
        assert_eq!(
            params.contains("`define CHEBRDF_CUTS"),
            !mhz.is_empty(),
            "{name}"
        );
        if name == "distance-up5k-25" {
            assert!(
                params.contains("CUT_DOT          =         20;"),
                "{params}"
            );
        }
    }
}
