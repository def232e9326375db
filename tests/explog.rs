//! The explog unit (`--unit explog`) against its accuracy target and an independent
//! reference: `cos^n` of the float vectors (sim), and `(d 2^-f_d)^n` over every `d` code
//! (verify --exhaustive), both computed in f64 apart from the datapath. What is asserted
//! would fail for a wrong table, a wrong split of `P`, a shift off by one, or a table that
//! is not monotone; the bit-true, golden and cycle-accurate models must also agree (the
//! proptests of tests/models.rs and tests/fast.rs draw explog configurations too).

mod common;

use chebrdf::device::config::{Config, Unit};
use chebrdf::device::design::Design;
use chebrdf::models::fast::Fast;
use serde_json::Value;

fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

/// The issue's acceptance figure: 1 M highlight-weighted samples at the default explog
/// configuration, within 1 LSB of `cos^n` at 8 bits, bit-exact across the models, and
/// correctly rounded on at least 99 % of the samples.
#[test]
fn default_explog_meets_one_lsb_over_a_million_samples() {
    let v = common::json_of("sim", &["--unit", "explog", "--count", "1000000"]);
    assert_eq!(v["bit_exact"], Value::Bool(true));
    assert!(f(&v, "max_abs_err_lsb") <= 1.0, "{}", v["max_abs_err_lsb"]);
    assert!(
        f(&v, "correctly_rounded") >= 0.99,
        "{}",
        v["correctly_rounded"]
    );
    assert_eq!(v["saturations"], 0);
    // The paper unit on the same samples is some 60 LSB off: the comparison means something.
    let p = common::json_of("sim", &["--count", "200000"]);
    assert!(f(&p, "max_abs_err_lsb") > 30.0);
}

/// Every d code, every n: monotone, the models agree, within 1 LSB of (d 2^-f_d)^n.
#[test]
fn exhaustive_explog_passes_and_is_monotone() {
    let v = common::json_of("verify", &["--exhaustive", "--unit", "explog"]);
    assert_eq!(v["pass"], Value::Bool(true), "{}", v["failures"]);
    assert_eq!(v["monotone"], Value::Bool(true));
    assert_eq!(v["argument_monotone"], Value::Bool(true));
    assert_eq!(v["reference_mismatches"], 0);
    assert_eq!(v["golden_mismatches"], 0);
    assert!(f(&v, "max_abs_err_lsb") <= 1.0);
    assert_eq!(v["per_n"].as_array().unwrap().len(), 1000);
}

/// The cheapest 10-bit configuration the docs name holds 1 LSB of the 10-bit output.
#[test]
fn ten_bit_configuration_meets_one_lsb() {
    let v = common::json_of(
        "sim",
        &[
            "--unit",
            "explog",
            "--w-out",
            "10",
            "--w-in",
            "23",
            "--w-d",
            "24",
            "--log-frac",
            "22",
            "--p-frac",
            "13",
            "--exp-frac",
            "12",
            "--count",
            "300000",
        ],
    );
    assert_eq!(v["bit_exact"], Value::Bool(true));
    assert!(f(&v, "max_abs_err_lsb") <= 1.0, "{}", v["max_abs_err_lsb"]);
}

/// Narrower tables are worse, by the Chebyshev error law: the log table's error falls like
/// h^3, so 4 segments must miss 1 LSB at n = 1000 where 32 meet it.
#[test]
fn fewer_log_segments_cost_accuracy() {
    let err = |segs: &str| {
        let v = common::json_of(
            "sim",
            &[
                "--unit",
                "explog",
                "--log-segments",
                segs,
                "--count",
                "100000",
            ],
        );
        f(&v, "max_abs_err_lsb")
    };
    let (coarse, fine) = (err("4"), err("32"));
    assert!(coarse > 1.5 && fine < 1.0, "4: {coarse}, 32: {fine}");
}

/// The fast path's explog codes against ideal `c^n` directly, on a few exact d codes.
#[test]
fn axis_and_edge_codes() {
    let d = Design::new(&Config {
        unit: Unit::Explog,
        ..Config::default()
    })
    .unwrap();
    let fast = Fast::new(&d);
    let one = 1i64 << d.fmt.d.frac_bits;
    for n in [1u32, 2, 7, 100, 1000] {
        assert_eq!(fast.explog_from_d(one, n).out, 255, "d = 1, n = {n}");
        assert_eq!(fast.explog_from_d(0, n).out, 0);
        assert_eq!(fast.explog_from_d(-5, n).out, 0);
        assert_eq!(fast.explog_from_d(one + 3, n).out, 255, "clamped to 1");
        // Half way down the highlight: c^n = 0.5.
        let c = 0.5f64.powf(1.0 / n as f64);
        let code = (c * one as f64).round() as i64;
        let want = (c * one as f64).round() / one as f64;
        let want = want.powi(n as i32) * 255.0;
        let got = fast.explog_from_d(code, n).out as f64;
        assert!((got - want).abs() <= 1.0, "n {n}: {got} vs {want}");
    }
    assert_eq!(
        fast.explog_from_d(one, 0).out,
        0,
        "n = 0 reads as out of range"
    );
    assert_eq!(fast.explog_from_d(one, 1001).out, 0);
}

/// Settings of the other unit are refused by name, not ignored.
#[test]
fn the_other_units_settings_are_errors() {
    for (args, says) in [
        (
            &["--unit", "explog", "--w-x", "14"][..],
            "w_x is a width of the paper unit",
        ),
        (
            &["--unit", "explog", "--micro", "shared"][..],
            "parallel only",
        ),
        (&["--unit", "explog", "--arg", "cosine"][..], "arg = cosine"),
        (
            &["--unit", "explog", "--log-segments", "3"][..],
            "power of two",
        ),
        (
            &["--log-frac", "18"][..],
            "log_frac is a setting of the explog unit",
        ),
    ] {
        let out = common::chebrdf()
            .arg("sim")
            .args(args)
            .args(["--count", "10"])
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error:") && err.contains(says),
            "{args:?}: {err}"
        );
    }
}

/// docs/vectors.md's `requant` of a sum `v` of `from` fraction bits to `to` fraction bits
/// in a `w`-bit signed field: rounding `mode` (0 trunc, 1 half-up, 2 half-even) off the
/// `from - to` dropped bits (a left shift when negative), then saturation.
fn doc_requant(v: i64, from: i64, to: i64, w: i64, mode: i64) -> i64 {
    let k = from - to;
    let r = if k <= 0 {
        v << -k
    } else {
        let half = 1i64 << (k - 1);
        match mode {
            0 => v >> k,
            1 => (v + half) >> k,
            _ => (v + half - 1 + ((v >> k) & 1)) >> k,
        }
    };
    r.clamp(-(1i64 << (w - 1)), (1i64 << (w - 1)) - 1)
}

/// A segment table read from its `.hex` file: `(a, b, c)` per line, the fields two's
/// complement of `w_a | w_b | w_c` bits, most significant first.
fn doc_table(path: &std::path::Path, w: [i64; 3]) -> Vec<[i64; 3]> {
    let sext = |v: i64, bits: i64| (v << (64 - bits)) >> (64 - bits);
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let word = u128::from_str_radix(l, 16).unwrap();
            let c = (word & ((1 << w[2]) - 1)) as i64;
            let b = ((word >> w[2]) & ((1 << w[1]) - 1)) as i64;
            let a = ((word >> (w[1] + w[2])) & ((1 << w[0]) - 1)) as i64;
            [sext(a, w[0]), sext(b, w[1]), sext(c, w[2])]
        })
        .collect()
}

/// The explog unit as docs/vectors.md ("Explog sets") states it, from `d` on, written apart
/// from the model from nothing but an exported set's params.vh and its two tables, on every
/// configuration where a table's Horner step keeps more fraction bits than its coefficients
/// (`F_<pre>_T > <pre>_FC`: `--w-d 24`, `--log-frac 18`, `--p-frac 14`), where the documented
/// shifts differ from the plain `FR`: every d code of a stride over `[-64 LSB, 1 + 64 LSB]`
/// and exponents across the range, output for output against the model (`Design::eval`).
#[test]
fn the_documented_explog_formulas_hold_where_f_t_is_not_fc() {
    let t = tempfile::tempdir().unwrap();
    let configs: [&[&str]; 5] = [
        &[],
        &["--log-frac", "20"],
        &["--log-frac", "18"],
        &["--p-frac", "17"],
        &[
            "--p-frac",
            "15",
            "--rounding",
            "half-even",
            "--model",
            "phong",
        ],
    ];
    let mut n_differ = 0;
    for (i, args) in configs.iter().enumerate() {
        let dir = t.path().join(format!("s{i}"));
        let mut a = vec!["export", "--unit", "explog", "--count", "10", "--out"];
        a.push(dir.to_str().unwrap());
        a.extend_from_slice(args);
        let o = common::chebrdf().args(&a).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let params: std::collections::HashMap<String, i64> =
            std::fs::read_to_string(dir.join("params.vh"))
                .unwrap()
                .lines()
                .filter_map(|l| l.strip_prefix("localparam integer "))
                .map(|r| {
                    let (n, v) = r.split_once('=').unwrap();
                    let v = v.split(';').next().unwrap().trim().parse().unwrap();
                    (n.trim().to_string(), v)
                })
                .collect();
        let p = |n: &str| *params.get(n).unwrap_or_else(|| panic!("{n}"));
        let differs = p("F_LOG_T") != p("LOG_FC") || p("F_EXP_T") != p("EXP_FC");
        // Which of these has F_T != FC follows the defaults' widths (issue 22 re-chose them);
        // the test only needs some that do, counted below.
        n_differ += usize::from(differs);
        let log = doc_table(
            &dir.join("log_rom.hex"),
            [p("LOG_W_A"), p("LOG_W_B"), p("LOG_W_C")],
        );
        let exp = doc_table(
            &dir.join("exp_rom.hex"),
            [p("EXP_W_A"), p("EXP_W_B"), p("EXP_W_C")],
        );
        // Horner's two steps of one table, as documented: t drops FR + FC - F_T bits, the
        // second step aligns c by FR + F_T - FC and drops FR + F_T - F_y.
        let horner = |w: [i64; 3], r: i64, pre: &str, fy: i64, wy: i64, mode: i64| {
            let (fr, fc, ft) = (
                p(&format!("{pre}_FR")),
                p(&format!("{pre}_FC")),
                p(&format!("F_{pre}_T")),
            );
            let t = doc_requant(
                w[0] * r + (w[1] << fr),
                fr + fc,
                ft,
                p(&format!("W_{pre}_T")),
                mode,
            );
            doc_requant(t * r + (w[2] << (fr + ft - fc)), fr + ft, fy, wy, mode)
        };
        let fd = p("F_D");
        let documented = |dc: i64, n: i64| -> i64 {
            // 1. log_norm
            let back = dc <= 0;
            let mut c = if back { 1 } else { dc.min(1 << fd) };
            let mut k = 0;
            for s in [16, 8, 4, 2, 1] {
                if s <= fd && c < 1 << (fd + 1 - s) {
                    c <<= s;
                    k += s;
                }
            }
            let (fr, seg_bits) = (p("LOG_FR"), p("LOG_SEG_BITS"));
            let seg = ((c >> fr) & ((1 << seg_bits) - 1)) as usize;
            let r = c & ((1 << fr) - 1);
            // 2, 3. log_t, log_l; L = l - k 2^F_L
            let l = horner(log[seg], r, "LOG", p("F_LOG_L"), p("W_LOG_L"), p("R_LOG"));
            let big_l = l - (k << p("F_L"));
            // 4. mul_n
            let bad = n == 0 || n > p("N_MAX");
            let i_max = p("I_MAX");
            let prod = (big_l * n).max(-(i_max + 1) << p("F_L"));
            let pp = doc_requant(prod, p("F_L"), p("F_P"), p("W_P"), p("R_P"));
            // 5. exp_t
            let i = -(pp >> p("F_P"));
            let beyond = i > i_max;
            let (efr, eseg_bits) = (p("EXP_FR"), p("EXP_SEG_BITS"));
            let seg = ((pp >> efr) & ((1 << eseg_bits) - 1)) as usize;
            let r = pp & ((1 << efr) - 1);
            // 6. exp_y
            let e = horner(exp[seg], r, "EXP", p("F_EXP_E"), p("W_EXP_E"), p("R_EXP"));
            let y = doc_requant(
                e << (i_max - i.min(i_max)),
                p("F_EXP_E") + i_max,
                p("W_OUT"),
                p("W_EXP_Y"),
                p("R_OUT"),
            );
            if back || bad || beyond {
                0
            } else {
                y.clamp(0, (1 << p("W_OUT")) - 1)
            }
        };
        let mut cfg = Config {
            unit: Unit::Explog,
            ..Config::default()
        };
        for pair in args.chunks(2) {
            let v = pair[1];
            match pair[0] {
                "--w-d" => cfg.w_d = Some(v.parse().unwrap()),
                "--log-frac" => cfg.log_frac = Some(v.parse().unwrap()),
                "--p-frac" => cfg.p_frac = Some(v.parse().unwrap()),
                "--rounding" => {
                    cfg.rounding = chebrdf::device::config::RoundingPoints::all(v.parse().unwrap())
                }
                "--model" => cfg.model = v.parse().unwrap(),
                other => panic!("{other}"),
            }
        }
        let d = Design::new(&cfg).unwrap();
        assert_eq!(d.fmt.d.frac_bits as i64, fd, "{args:?}");
        let (lo, hi) = (-64, (1i64 << fd) + 64);
        let stride = ((hi - lo) / 20_000).max(1) | 1;
        let mut checked = 0;
        for dc in (lo..=hi).step_by(stride as usize).chain([0, 1, 1 << fd]) {
            for n in [1, 2, 3, 17, 100, 255, 999, 1000, 0, 1001] {
                let Some(input) = chebrdf::runs::verify::input_for_d(&d, dc, n) else {
                    continue;
                };
                let model = d.eval(&input).out;
                assert_eq!(
                    model,
                    documented(dc, n as i64),
                    "{args:?}: d code {dc}, n {n}"
                );
                checked += 1;
            }
        }
        assert!(checked > 100_000, "{args:?}: {checked} points");
    }
    assert!(
        n_differ >= 3,
        "only {n_differ} of the configurations have F_T != FC"
    );
}

/// exp_y's fine segments (`CUT_EXP_Y` bits 0-2, the UP5K's model from the start): the
/// coarse segments' logic (the same area), taken first on the UP5K only, longer there than
/// the coarse path (which placed at about twice its estimate), and what the chooser cuts
/// at 40 MHz on the UP5K: bit 2 at least, so that the shift and the output's rounding
/// (30.0 ns placed together) are never one sub-stage; on the HX8K the cuts stay coarse.
/// The UP5K's 40 MHz point is a narrow one (`w_in` 15, `log_frac` 11, `p_frac` 7: each
/// product one SB_MAC16), so that whether it builds does not hang on the split products'
/// fits (the teapot's widths missed 40 MHz there between 728b351 and 1e8c979).
#[test]
fn exp_y_fine_segments_are_the_up5k_model() {
    use chebrdf::cost::{Part, chain};
    use chebrdf::device::datapath::StageKind;
    let teapot = r#"{"unit": "explog", "n_max": 512, "w_in": 17, "w_d": 20,
        "rounding": {"dot": "half-up", "out": "half-up", "log": "trunc", "p": "trunc",
        "exp": "trunc"}, "dot_form": "distance", "log_segments": 32, "log_frac": 19,
        "p_frac": 10, "exp_segments": 32, "exp_frac": 8"#;
    let design = |extra: &str| {
        Design::new(&Config::from_json_str(&format!("{teapot}{extra}}}")).unwrap()).unwrap()
    };
    let d = design("");
    let l = d.stage_logic(StageKind::ExpY);
    let fine = l.fine.as_ref().expect("exp_y has fine segments");
    assert_eq!(fine[0].len(), 4, "product, + c, shift, output");
    let (coarse, all) = (l.block(), chain(&fine[0]));
    assert!((coarse.cost.ge - all.cost.ge).abs() < 1e-9);
    assert!((coarse.cost.lut4 - all.cost.lut4).abs() < 1e-9);
    assert!(l.fine_first(Part::Up5k) && !l.fine_first(Part::Hx8k));
    assert_eq!(l.block_on(Part::Hx8k), coarse);
    assert!(Part::Up5k.path_ns(&l.block_on(Part::Up5k)) > Part::Up5k.path_ns(&coarse));
    let exp_y = |d: &Design| {
        let i = d.stages.iter().position(|k| *k == StageKind::ExpY).unwrap();
        d.cuts[i].clone()
    };
    let narrow = r#"{"unit": "explog", "w_in": 15, "w_d": 16, "dot_form": "distance",
        "log_segments": 64, "log_frac": 11, "p_frac": 7, "exp_segments": 32, "exp_frac": 8,
        "target_mhz": 40, "part": "up5k"}"#;
    let up = exp_y(&Design::new(&Config::from_json_str(narrow).unwrap()).unwrap());
    assert!(up.fine && up.masks[0] & 4 == 4, "{up:?}");
    let hx = exp_y(&design(r#", "target_mhz": 40, "part": "hx8k""#));
    assert!(!hx.fine && hx.masks[0] & !1 == 0, "{hx:?}");
}
