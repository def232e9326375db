//! The quantisation figure (device against the unquantised algorithm) measures the widths,
//! in every argument mode: it falls as the widths grow, and the cut's step, where a
//! quantised argument lands on the other side of the cut, is reported apart
//! (`cut_crossings`), not inside it. The reference is the algorithm model, written in f64
//! apart from the datapath; what is asserted is a trend and a bound that a datapath error,
//! or a cut placed differently in the two models, would break.

mod common;

use serde_json::Value;

fn sim(args: &[&str]) -> Value {
    let args = [&["--seed", "3"], args].concat();
    common::json_of("sim", &args)
}

fn quant_max(v: &Value) -> f64 {
    v["quantisation"]["max_abs_err_lsb"].as_f64().unwrap()
}

/// Narrow, default and wide widths per mode: (w_in, w_d, w_x, w_coef).
fn ladder(arg: &str) -> [[u32; 4]; 3] {
    match arg {
        "cosine" => [[16, 20, 18, 12], [20, 24, 22, 16], [24, 26, 24, 20]],
        _ => [[16, 20, 12, 12], [20, 24, 16, 16], [24, 26, 20, 22]],
    }
}

#[test]
fn quantisation_shrinks_as_the_widths_grow_in_every_mode() {
    for arg in ["angle", "cosine", "core"] {
        let figs: Vec<f64> = ladder(arg)
            .iter()
            .map(|w| {
                let ws = w.map(|v| v.to_string());
                let v = sim(&[
                    "--arg", arg, "--count", "40000", "--w-in", &ws[0], "--w-d", &ws[1], "--w-x",
                    &ws[2], "--w-coef", &ws[3],
                ]);
                assert_eq!(v["bit_exact"], Value::Bool(true));
                quant_max(&v)
            })
            .collect();
        assert!(
            figs[0] > figs[1] && figs[1] > figs[2],
            "{arg}: quantisation {figs:?} does not fall with the widths"
        );
        // At the default widths a few LSB (the cut's step of ~47-62 LSB would show here if it
        // were counted in), and at the widest under one LSB.
        assert!(figs[1] < 4.0, "{arg}: {figs:?}");
        assert!(figs[2] < 1.0, "{arg}: {figs:?}");
    }
}

#[test]
fn the_cut_step_is_reported_apart_and_the_algorithm_cuts_where_the_device_does() {
    // In cosine mode the cut is a step of about 0.18 of full scale: a crossing shows it
    // whole (tens of LSB), and crossings are rare (only a quantised argument within an LSB
    // or so of the cut crosses it).
    let v = sim(&["--arg", "cosine", "--count", "200000"]);
    let crossings = v["cut_crossings"].as_u64().unwrap();
    let samples = v["samples"].as_u64().unwrap();
    assert!(
        crossings * 1000 < samples,
        "{crossings} crossings of {samples}"
    );
    // This seed's workload has a few (3): each shows the whole step, which the quantisation
    // figure below would hold if the crossings were not set apart.
    assert!(crossings > 0, "no crossing: the split is not exercised");
    assert!(v["cut_crossing"]["max_abs_err_lsb"].as_f64().unwrap() > 10.0);
    assert!(quant_max(&v) < 4.0, "{v}");
}

#[test]
fn a_cosine_sweep_against_the_algorithm_meets_one_lsb() {
    let v = common::json_of(
        "sweep",
        &[
            "--arg",
            "cosine",
            "--param",
            "w_in=20..24:4",
            "--param",
            "w_d=24..26:2",
            "--param",
            "w_x=22..24:2",
            "--param",
            "w_coef=16..18:2",
            "--against",
            "algorithm",
            "--target-lsb",
            "1",
            "--count",
            "20000",
        ],
    );
    assert!(
        v["target"]["found"].is_u64(),
        "no point meets 1 LSB: {}",
        v["target"]
    );
}
