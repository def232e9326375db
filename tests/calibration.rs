//! The cost model against synthesis (docs/calibration.md).
//!
//! * Every configuration of the committed table: today's estimate must stay within 15 % of
//!   the LUT4 + CARRY + DFF that Yosys measured, and within 25 % of nextpnr's Fmax. This
//!   catches a change of the estimator (or of a unit's formats) that drifts from the
//!   hardware, in seconds.
//! * The configurations marked `ci`: synthesis, place and route are run again, now, and
//!   the fresh measurements must meet the same bounds against the estimate. This needs
//!   yosys and nextpnr-ice40 and FAILS without them (the error names the package).
//! * Parts with DSPs: `synth --part up5k` (c01) and `synth --part ecp5` (c05) must map
//!   exactly the DSPs and block RAMs the estimate counts, cells within 15 %; and
//!   `synth --per-stage` on c01 reports one nextpnr Fmax per stage (about 35 s in all).
//! * `regenerate` (ignored: more than an hour on two cores) synthesises every configuration
//!   and rewrites the table in docs/calibration.md:
//!   `cargo test --release --test calibration -- --ignored regenerate --nocapture`

use assert_cmd::Command;
use serde_json::Value;
use std::path::PathBuf;

/// Cells must be within this fraction of the measurement.
const CELLS_TOL: f64 = 0.15;
/// Fmax must be within this fraction of the measurement.
const FMAX_TOL: f64 = 0.25;

/// The calibration configurations: name, flags, and whether CI re-synthesises it (the
/// quick ones: about a minute in all).
const TABLE: &[(&str, &str, bool)] = &[
    ("c01", "--arg core --w-x 10 --w-coef 10", true),
    (
        "c02",
        "--arg core --w-x 10 --w-coef 10 --micro shared",
        true,
    ),
    ("c03", "--arg core", false),
    (
        "c04",
        "--arg core --w-x 20 --w-coef 20 --n-max 255 --micro shared",
        false,
    ),
    (
        "c05",
        "--arg cosine --w-in 10 --w-d 12 --w-x 14 --w-coef 12",
        false,
    ),
    (
        "c06",
        "--arg cosine --w-in 14 --w-d 16 --w-x 16 --w-coef 14 --n-max 255 --micro shared",
        false,
    ),
    ("c07", "--arg cosine", false),
    ("c08", "--w-in 12 --w-d 14 --w-x 12 --w-coef 12", false),
    (
        "c09",
        "--w-in 10 --w-d 12 --w-x 14 --w-coef 14 --micro shared",
        false,
    ),
    (
        "c10",
        "--model phong --arg cosine --w-in 10 --w-d 12 --w-x 14 --w-coef 12",
        false,
    ),
    (
        "c11",
        "--model phong --w-in 8 --w-d 10 --w-x 10 --w-coef 10",
        false,
    ),
    (
        "c12",
        "--coef cheb --w-in 12 --w-d 16 --w-x 16 --w-coef 14 --rounding trunc",
        false,
    ),
    (
        "c13",
        "--arg core --n-max 64 --w-x 12 --w-coef 12 --rounding half-even --overflow wrap",
        true,
    ),
    (
        "c14",
        "--arg cosine --w-out 10 --w-in 12 --w-d 14 --w-x 18 --w-coef 18 --n-max 500",
        false,
    ),
    ("c15", "", false),
    // The explog unit.
    (
        "c16",
        "--unit explog --w-in 22 --w-d 23 --log-frac 20 --p-frac 13 --exp-frac 12",
        false,
    ),
    (
        "c17",
        "--unit explog --w-in 18 --w-d 20 --log-frac 20 --p-frac 13 --exp-frac 12",
        false,
    ),
    (
        "c18",
        "--unit explog --w-in 12 --w-d 14 --log-segments 8 --log-frac 12 --p-frac 10 --exp-segments 4 --exp-frac 8 --w-out 6",
        true,
    ),
    (
        "c19",
        "--unit explog --model phong --w-in 12 --w-d 14 --log-frac 14 --p-frac 11 --exp-frac 10",
        false,
    ),
    // Pipelined to a clock (`--target-mhz`).
    ("c20", "--arg cosine --target-mhz 40", false),
    ("c21", "--arg cosine --target-mhz 50", false),
    (
        "c22",
        "--unit explog --w-in 18 --w-d 20 --log-frac 20 --p-frac 13 --exp-frac 12 --target-mhz 40",
        false,
    ),
    (
        "c23",
        "--unit explog --w-in 18 --w-d 20 --log-frac 20 --p-frac 13 --exp-frac 12 --target-mhz 50",
        false,
    ),
    (
        "c24",
        "--arg core --w-x 10 --w-coef 10 --target-mhz 60",
        true,
    ),
];

fn doc_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/calibration.md")
}

const BEGIN: &str = "<!-- calibration table: begin -->";
const END: &str = "<!-- calibration table: end -->";

fn chebrdf_json(args: &[&str]) -> Value {
    let out = Command::cargo_bin("chebrdf")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "chebrdf {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn flags(s: &str) -> Vec<&str> {
    s.split_whitespace().collect()
}

/// A measured row of the committed table.
#[derive(Debug)]
struct Measured {
    name: String,
    cells: f64,
    fmax: Option<f64>,
}

fn committed() -> Vec<Measured> {
    let doc = std::fs::read_to_string(doc_path()).expect("docs/calibration.md");
    let body = &doc[doc.find(BEGIN).expect("table begin marker")..doc.find(END).expect("end")];
    body.lines()
        .filter(|l| l.starts_with("| c"))
        .map(|l| {
            let c: Vec<&str> = l.split('|').map(str::trim).collect();
            // | name | flags | LUT4 | CARRY | DFF | BRAM | cells | est | ratio | GE | est GE | Fmax | est | ratio |
            let num = |i: usize| c[i].parse::<f64>().ok();
            Measured {
                name: c[1].to_string(),
                cells: num(7).expect("measured cells"),
                fmax: num(12),
            }
        })
        .collect()
}

fn within(measured: f64, estimate: f64, tol: f64) -> bool {
    (estimate - measured).abs() <= tol * measured
}

fn est_cells(e: &Value) -> f64 {
    let i = &e["ice40"];
    (i["lut4"].as_u64().unwrap() + i["carry"].as_u64().unwrap() + i["dff"].as_u64().unwrap()) as f64
}

#[test]
fn the_table_covers_enough_configurations() {
    let rows = committed();
    assert!(rows.len() >= 12, "{} rows", rows.len());
    assert_eq!(rows.len(), TABLE.len(), "every configuration has a row");
    for (m, (name, _, _)) in rows.iter().zip(TABLE) {
        assert_eq!(&m.name, name);
    }
    // Over the modes and micro-architectures: core, cosine, angle; blinn and phong;
    // parallel and shared.
    let all: String = TABLE.iter().map(|t| t.1).collect::<Vec<_>>().join(" ");
    for needle in ["core", "cosine", "phong", "shared"] {
        assert!(all.contains(needle), "{needle}");
    }
    assert!(TABLE.iter().any(|t| !t.1.contains("--arg")), "angle mode");
    assert!(rows.iter().filter(|r| r.fmax.is_some()).count() >= 12);
}

/// Rows whose Fmax is outside the tolerance, named in docs/calibration.md with the
/// reason: the test holds them outside (when the model learns them, move them back).
const FMAX_RESIDUALS: &[&str] = &["c23"];

#[test]
fn estimates_stay_within_tolerance_of_the_committed_measurements() {
    let rows = committed();
    let mut bad = Vec::new();
    for (m, (name, f, _)) in rows.iter().zip(TABLE) {
        let mut args = vec!["estimate", "--json"];
        args.extend(flags(f));
        let e = chebrdf_json(&args);
        let cells = est_cells(&e);
        if !within(m.cells, cells, CELLS_TOL) {
            bad.push(format!(
                "{name}: cells {cells} against {} measured",
                m.cells
            ));
        }
        if let Some(fm) = m.fmax {
            let fe = e["fmax_mhz"].as_f64().unwrap();
            if within(fm, fe, FMAX_TOL) == FMAX_RESIDUALS.contains(name) {
                bad.push(format!(
                    "{name}: Fmax {fe:.1} against {fm:.1} measured{}",
                    if FMAX_RESIDUALS.contains(name) {
                        " (a listed residual now within tolerance: take it off the list)"
                    } else {
                        ""
                    }
                ));
            }
        }
    }
    assert!(bad.is_empty(), "the estimator drifted: {bad:#?}");
}

#[test]
fn synthesis_of_the_ci_subset_agrees_with_the_estimate() {
    for (name, f, ci) in TABLE {
        if !ci {
            continue;
        }
        let mut args = vec!["synth", "--json", "--no-transistors"];
        args.extend(flags(f));
        let r = chebrdf_json(&args);
        let m = &r["ice40"];
        let cells = (m["lut4"].as_u64().unwrap()
            + m["carry"].as_u64().unwrap()
            + m["dff"].as_u64().unwrap()) as f64;
        let est = est_cells(&r["estimate"]);
        assert!(
            within(cells, est, CELLS_TOL),
            "{name}: {est} estimated, {cells} synthesised"
        );
        let fm = r["fmax_mhz"].as_f64().expect("the CI subset fits the part");
        let fe = r["estimate"]["fmax_mhz"].as_f64().unwrap();
        assert!(
            within(fm, fe, FMAX_TOL),
            "{name}: Fmax {fe:.1} estimated, {fm:.1} measured"
        );
    }
}

fn opt(v: &Value, p: usize) -> String {
    v.as_f64().map_or("-".to_string(), |x| format!("{x:.p$}"))
}

#[test]
#[ignore = "synthesises every configuration (over an hour); rewrites docs/calibration.md"]
fn regenerate() {
    use std::sync::Mutex;
    let results: Mutex<Vec<(usize, Value)>> = Mutex::new(Vec::new());
    let next = Mutex::new(0usize);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let i = {
                        let mut n = next.lock().unwrap();
                        *n += 1;
                        *n - 1
                    };
                    if i >= TABLE.len() {
                        break;
                    }
                    let mut args = vec!["synth", "--json"];
                    args.extend(flags(TABLE[i].1));
                    let v = chebrdf_json(&args);
                    eprintln!("{} done", TABLE[i].0);
                    results.lock().unwrap().push((i, v));
                }
            });
        }
    });
    let mut res = results.into_inner().unwrap();
    res.sort_by_key(|r| r.0);
    let mut t = String::from(
        "| name | flags | LUT4 | CARRY | DFF | BRAM | cells | est. cells | ratio | GE (CMOS/4) | est. GE | Fmax MHz | est. Fmax | ratio | synth s |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (i, r) in &res {
        let (name, f, ci) = TABLE[*i];
        let m = &r["ice40"];
        let cells =
            m["lut4"].as_u64().unwrap() + m["carry"].as_u64().unwrap() + m["dff"].as_u64().unwrap();
        let e = &r["estimate"];
        t += &format!(
            "| {name} | `{}`{} | {} | {} | {} | {} | {cells} | {} | {} | {} | {:.0} | {} | {:.1} | {} | {:.0} |\n",
            if f.is_empty() { "(default)" } else { f },
            if ci { " (ci)" } else { "" },
            m["lut4"],
            m["carry"],
            m["dff"],
            m["bram"],
            est_cells(e),
            opt(&r["ratio"]["cells"], 3),
            opt(&r["ge_logic"], 0),
            e["ge_logic"].as_f64().unwrap(),
            opt(&r["fmax_mhz"], 1),
            e["fmax_mhz"].as_f64().unwrap(),
            opt(&r["ratio"]["fmax"], 3),
            r["timings"]["total_s"].as_f64().unwrap(),
        );
    }
    let doc = std::fs::read_to_string(doc_path()).unwrap();
    let (a, b) = (
        doc.find(BEGIN).unwrap() + BEGIN.len(),
        doc.find(END).unwrap(),
    );
    let new = format!("{}\n{t}{}", &doc[..a], &doc[b..]);
    std::fs::write(doc_path(), new).unwrap();
    print!("{t}");
}

/// The cheap configuration the DSP and per-stage checks synthesise (c01: core mode, 10-bit
/// coefficients, well inside every part).
const SMALL: &str = "--arg core --w-x 10 --w-coef 10";

#[test]
fn up5k_synthesis_maps_the_multipliers_to_as_many_dsps_as_estimated() {
    // `synth --part up5k` runs `synth_ice40 -dsp`; its SB_MAC16 count must be the
    // estimate's (Yosys's mul2dsp rule, src/cost/dsp.rs), exactly. Needs yosys, fails
    // without it. And on the ECP5 (`synth_ecp5`, MULT18X18D and DP16KD).
    // c05 (cosine, 10-bit inputs): three dot-product multipliers and the Horner pair.
    let cosine = "--arg cosine --w-in 10 --w-d 12 --w-x 14 --w-coef 12";
    for (f, part) in [(SMALL, "up5k"), (cosine, "ecp5")] {
        let mut args = vec![
            "synth",
            "--json",
            "--no-transistors",
            "--no-pnr",
            "--part",
            part,
        ];
        args.extend(flags(f));
        let r = chebrdf_json(&args);
        let (m, e) = (&r["ice40"], &r["estimate"]["ice40"]);
        assert!(m["dsp"].as_u64().unwrap() > 0, "{part} {f}: no DSP mapped");
        assert_eq!(
            m["dsp"], e["dsp"],
            "{part} {f}: DSPs synthesised / estimated"
        );
        assert_eq!(m["bram"], e["bram"], "{part} {f}: BRAMs");
        let cells = (m["lut4"].as_u64().unwrap()
            + m["carry"].as_u64().unwrap()
            + m["dff"].as_u64().unwrap()) as f64;
        let est = est_cells(&r["estimate"]);
        assert!(
            within(cells, est, CELLS_TOL),
            "{part} {f}: {est} estimated, {cells} synthesised"
        );
    }
}

#[test]
fn per_stage_synthesis_reports_one_fmax_per_stage() {
    // Each stage placed and routed alone (nextpnr-ice40), beside the estimate's figure;
    // the whole unit fits, so `fmax_mhz` stays the whole unit's.
    let mut args = vec!["synth", "--json", "--no-transistors", "--per-stage"];
    args.extend(flags(SMALL));
    let r = chebrdf_json(&args);
    let st = r["per_stage"].as_array().expect("per_stage");
    let names: Vec<&str> = st.iter().map(|s| s["stage"].as_str().unwrap()).collect();
    assert_eq!(names, ["fetch", "horner1", "horner2"]);
    for s in st {
        let f = s["fmax_mhz"].as_f64().expect("every stage placed");
        let e = s["estimate_fmax_mhz"].as_f64().unwrap();
        assert!(f > 0.0 && e > 0.0);
    }
    // horner1 holds the ROM (its block RAM's clock-to-out is on the path).
    assert!(st[1]["cells"]["bram"].as_u64().unwrap() > 0);
    assert_eq!(r["fmax_mhz"], r["whole_fmax_mhz"]);
    let slowest = st
        .iter()
        .map(|s| s["fmax_mhz"].as_f64().unwrap())
        .fold(f64::MAX, f64::min);
    // A stage alone is never slower than the unit it is part of, give or take the placer.
    assert!(slowest >= 0.8 * r["fmax_mhz"].as_f64().unwrap());
}

/// A unit placed whole on the UP5K (session 35): its configuration (JSON keys as the flags),
/// the cuts it was placed with (per stage in order: mask, registers, whether the mask is of
/// the fine segments; the RTL's `CUT_*` values besides, bit 8 included), and what
/// `synth --part up5k` measured: the fabric's longest register-to-register path (nextpnr's
/// clock) and the longest through a SB_MAC16 (its SDF read block by block, `sdf.rs`), ns.
struct PlacedUp5k {
    name: &'static str,
    config: &'static str,
    cuts: [(u64, usize, bool); 7],
    rtl_cuts: [u64; 7],
    fabric_ns: f64,
    dsp_ns: f64,
}

const TEAPOT_UNIT: &str = r#"{"unit": "explog", "dot_form": "distance", "w_in": 17, "w_d": 20,
    "log_segments": 32, "log_frac": 19, "p_frac": 10, "exp_segments": 32, "exp_frac": 8,
    "rounding": {"log": "trunc", "p": "trunc", "exp": "trunc"}, "part": "up5k"}"#;

/// Placed with Yosys 0.23 `synth_ice40 -dsp` and nextpnr-ice40 0.4 `--seed 1` on the RTL of
/// 6c8b63a (`chebrdf synth ... --part up5k --target-mhz F --seed 1 --keep DIR`, load 3-5;
/// docs/calibration.md "The UP5K placed whole" has the commands and each sub-stage). The
/// teapot's unit at 40 MHz's cuts: main's estimate refuses that target (mul_n's slices'
/// sum and clamp, 10.1 ns alone), so it was placed by a binary that only skips that refusal.
const PLACED_UP5K: &[PlacedUp5k] = &[
    // On main 5cf30ad (`CUT_MUL_N` bit 2), the cuts the chooser gives at 40 MHz: seed 1
    // 24.77 ns fabric, 20.9 through the DSPs (40.4 MHz, this session's run, load 5); seeds
    // 2 and 3 23.83 / 21.2 and 24.86 / 23.6 (the rtl developer's runs, load ~5): the larger.
    PlacedUp5k {
        name: "teapot unit, 40 MHz (CUT_MUL_N bit 2)",
        config: TEAPOT_UNIT,
        cuts: [
            (15, 5, true),
            (10, 3, false),
            (1, 2, false),
            (1, 2, false),
            (7, 4, true),
            (0, 1, false),
            (7, 4, true),
        ],
        rtl_cuts: [15, 10, 1, 257, 263, 0, 7],
        fabric_ns: 24.86,
        dsp_ns: 23.6,
    },
    PlacedUp5k {
        name: "teapot unit, 40 MHz cuts",
        config: TEAPOT_UNIT,
        cuts: [
            (15, 5, true),
            (10, 3, false),
            (1, 2, false),
            (1, 2, false),
            (3, 3, false),
            (0, 1, false),
            (7, 4, true),
        ],
        rtl_cuts: [15, 10, 1, 257, 259, 0, 7],
        fabric_ns: 28.96,
        dsp_ns: 24.54,
    },
    PlacedUp5k {
        name: "teapot unit, --target-mhz 34",
        config: TEAPOT_UNIT,
        cuts: [
            (15, 5, true),
            (4, 2, false),
            (0, 1, false),
            (1, 2, false),
            (3, 3, false),
            (0, 1, false),
            (2, 2, true),
        ],
        rtl_cuts: [15, 4, 0, 257, 259, 0, 2],
        fabric_ns: 29.75,
        dsp_ns: 26.52,
    },
    PlacedUp5k {
        name: "narrow unit, --target-mhz 40",
        config: r#"{"unit": "explog", "dot_form": "distance", "w_in": 15, "w_d": 16,
            "log_segments": 64, "log_frac": 11, "p_frac": 7, "exp_segments": 32,
            "exp_frac": 9, "rounding": {"dot": "half-up", "reflect": "half-up",
            "log": "half-up", "p": "half-up", "exp": "half-up", "out": "half-up"},
            "part": "up5k"}"#,
        cuts: [
            (15, 5, true),
            (4, 2, false),
            (0, 1, false),
            (1, 2, false),
            (3, 3, false),
            (0, 1, false),
            (7, 4, true),
        ],
        rtl_cuts: [15, 4, 0, 1, 3, 0, 7],
        fabric_ns: 25.70,
        dsp_ns: 27.66,
    },
];

/// The UP5K estimate is not optimistic on a whole placed unit: with the cuts each unit was
/// placed with, its estimated longest path (register included, in UP5K ns) is at least the
/// placed one, the fabric's and the one through the DSPs (the recorded placements are the
/// independent reference; `UP5K_UNIT_ROUTING` and `T_MAC16_NETS_NS` are fitted on them).
/// The cuts are rebuilt from the recorded masks and checked against the placed `CUT_*`.
#[test]
fn up5k_estimate_is_not_below_its_whole_placements() {
    use chebrdf::cost::{Part, T_REG_NS, cuts::Cut};
    use chebrdf::device::{config::Config, design::Design};
    for row in PLACED_UP5K {
        let mut d = Design::new(&Config::from_json_str(row.config).unwrap()).unwrap();
        let cuts = row
            .cuts
            .iter()
            .map(|&(mask, depth, fine)| Cut {
                masks: vec![mask],
                depth,
                fine,
            })
            .collect();
        d.set_cuts(cuts).unwrap();
        let rtl: Vec<u64> = (0..d.stages.len()).map(|i| d.rtl_masks(i)[0]).collect();
        assert_eq!(rtl, row.rtl_cuts, "{}: the placed CUT_* values", row.name);
        let e = chebrdf::models::estimate::estimate(&d, Part::Up5k);
        let ns = |comb: f64| (comb + T_REG_NS) * Part::Up5k.timing_scale();
        let est = ns(e.critical_path_ns);
        let subs: Vec<String> = e
            .stages
            .iter()
            .map(|s| {
                let p: Vec<String> = if s.sub_paths_ns.is_empty() {
                    vec![format!("{:.1}", ns(s.path_ns))]
                } else {
                    s.sub_paths_ns
                        .iter()
                        .map(|&p| format!("{:.1}", ns(p)))
                        .collect()
                };
                format!("{} [{}]", s.stage, p.join(" "))
            })
            .collect();
        println!("{}: estimated {est:.2} ns; {}", row.name, subs.join(", "));
        if row.fabric_ns.max(row.dsp_ns) <= 25.0 {
            // Placed within 40 MHz's period: the estimate does not refuse it at 40 MHz, and
            // cuts it as it was placed but for the sum's compressors parted from its chain
            // (`CUT_DOT` bit 4, since `T_DOT_SUM_PLACED_UP5K_NS`: placed, that sum was
            // 24.2-25.7 ns of 25 over nine placements).
            let cfg = row
                .config
                .replace("\"part\"", "\"target_mhz\": 40, \"part\"");
            let at40 = Design::new(&Config::from_json_str(&cfg).unwrap()).unwrap();
            let rtl40: Vec<u64> = (0..at40.stages.len())
                .map(|i| at40.rtl_masks(i)[0])
                .collect();
            let mut want = row.rtl_cuts;
            want[0] |= 1 << 4;
            assert_eq!(rtl40, want, "{}: the cuts for 40 MHz", row.name);
        }
        for (what, placed) in [("fabric", row.fabric_ns), ("DSP", row.dsp_ns)] {
            assert!(
                est >= placed,
                "{}: estimated {est:.2} ns, below the placed {what} path {placed:.2}",
                row.name
            );
        }
    }
}
