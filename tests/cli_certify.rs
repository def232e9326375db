//! The certificate on the command line: `verify --certify` (the bound, its parts, the
//! observed maximum beside it), `sim --certify` (`certified_max_err_lsb` beside
//! `max_abs_err_lsb`) and `sweep --certified` (points judged by the bound).

mod common;
use common::{chebrdf, json_of};

#[test]
fn verify_certify_json_has_the_bound_its_parts_and_the_observed_max() {
    let j = json_of(
        "verify",
        &[
            "--certify",
            "--unit",
            "explog",
            "--n-max",
            "200",
            "--observe",
            "20000",
        ],
    );
    let c = j["certified_max_err_lsb"].as_f64().unwrap();
    let p = &j["parts"];
    let (dp, inp, out) = (
        p["datapath_lsb"].as_f64().unwrap(),
        p["input_rounding_lsb"].as_f64().unwrap(),
        p["output_rounding_lsb"].as_f64().unwrap(),
    );
    assert_eq!(out, 0.5);
    assert!(dp >= 0.5 && c >= dp && c <= dp + inp, "{c} {dp} {inp}");
    let seen = j["observed_max_err_lsb"].as_f64().unwrap();
    assert!(seen > 0.3 && seen <= c, "observed {seen}, bound {c}");
    assert_eq!(j["observed"]["past_bound"], 0);
    assert_eq!(j["certificate"]["per_n"].as_array().unwrap().len(), 200);
    // The table for people names the parts.
    let out = chebrdf()
        .args(["verify", "--certify", "--unit", "explog", "--n-max", "50"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "certified max |error|",
        "parts: datapath",
        "observed max |error|",
    ] {
        assert!(text.contains(needle), "{needle} in {text}");
    }
}

#[test]
fn verify_needs_a_mode() {
    let out = chebrdf().arg("verify").output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--exhaustive or --certify"), "{err}");
}

#[test]
fn sim_certify_carries_the_bound_beside_the_observed_max() {
    let j = json_of(
        "sim",
        &[
            "--certify",
            "--unit",
            "explog",
            "--model",
            "phong",
            "--n-max",
            "100",
            "--count",
            "5000",
        ],
    );
    let bound = j["certified_max_err_lsb"].as_f64().unwrap();
    let seen = j["max_abs_err_lsb"].as_f64().unwrap();
    assert!(seen <= bound, "{seen} > {bound}");
    assert!(j["certificate"]["datapath_lsb"].as_f64().unwrap() > 0.5);
}

/// A narrow w_in is within 1 LSB on a few samples at small n_max but not certified; the
/// certified sweep picks the wider one, and its bound holds on the samples.
#[test]
fn sweep_certified_judges_points_by_the_bound() {
    let j = json_of(
        "sweep",
        &[
            "--unit",
            "explog",
            "--n-max",
            "64",
            "--count",
            "2000",
            "--certified",
            "--target-lsb",
            "1",
            "--param",
            "w_in=12,20",
            "--param",
            "w_d=21",
        ],
    );
    let pts = j["points"].as_array().unwrap();
    assert_eq!(pts.len(), 2);
    let cert = |i: usize| pts[i]["certified_max_err_lsb"].as_f64().unwrap();
    let seen = |i: usize| pts[i]["errors"]["max_abs_err_lsb"].as_f64().unwrap();
    for i in 0..2 {
        assert!(seen(i) <= cert(i), "point {i}: {} > {}", seen(i), cert(i));
    }
    assert!(cert(0) > 1.0 && cert(1) <= 1.0, "{} {}", cert(0), cert(1));
    assert_eq!(j["target"]["found"], 1);
    // Certified is against ideal only.
    let out = chebrdf()
        .args([
            "sweep",
            "--certified",
            "--against",
            "algorithm",
            "--param",
            "w_in=16,18",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--against ideal"));
}
