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

/// The acceptance figure: 1 M highlight-weighted samples at the default explog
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
