//! `verify::exhaustive` against brute force: on small configurations, the report's counts,
//! monotonicity verdicts and error figures must equal what a direct evaluation of the
//! reference model over the same space gives; and the inputs it builds for the vector
//! front ends must hit every d code exactly.

use chebrdf::device::config::{ArgMode, Config, FrontEnd, RoundingPoints};
use chebrdf::device::datapath::Input;
use chebrdf::device::design::Design;
use chebrdf::hw::fixed_point::{Overflow, Rounding};
use chebrdf::runs::verify::{self, Options, input_for_d, paper};

fn opts() -> Options {
    Options {
        threads: Some(2),
        progress: false,
        reference: true,
        ..Options::default()
    }
}

fn full(d: &Design) -> f64 {
    ((1u64 << d.w.w_out) - 1) as f64
}

#[test]
fn core_mode_report_equals_brute_force() {
    for r in Rounding::ALL {
        let d = Design::new(&Config {
            arg: ArgMode::Core,
            n_max: 30,
            w_x: Some(11),
            rounding: RoundingPoints::all(r),
            ..Config::default()
        })
        .unwrap();
        let rep = verify::exhaustive(&d, &opts()).unwrap();
        assert!(rep.pass, "{:?}", rep.failures);
        let codes = paper(&d).fmt.x.max_raw() + 1;
        assert_eq!(rep.horner_points, codes as u64 * 30);
        assert_eq!(rep.golden_points, rep.horner_points);
        assert_eq!(rep.per_n.len(), 30);
        let mut worst: f64 = 0.0;
        for p in &rep.per_n {
            let mut e_n: f64 = 0.0;
            let mut prev = i64::MAX;
            for x in 0..codes {
                let out = d
                    .eval(&Input {
                        x,
                        n: p.n,
                        ..Input::default()
                    })
                    .out;
                assert!(out <= prev, "the reference itself rose: n {} x {x}", p.n);
                prev = out;
                let c = (x as f64 * paper(&d).fmt.x.lsb()).cos();
                let ideal = if c > 0.0 { c.powi(p.n as i32) } else { 0.0 };
                e_n = e_n.max((out as f64 - ideal * full(&d)).abs());
            }
            assert!(
                (p.max_abs_err_lsb - e_n).abs() < 1e-9,
                "n {}: {} vs {e_n}",
                p.n,
                p.max_abs_err_lsb
            );
            worst = worst.max(e_n);
        }
        assert!((rep.max_abs_err_lsb - worst).abs() < 1e-9);
        assert!(rep.max_abs_err_lsb > 0.0);
    }
}

/// The composition (c) of the vector modes: the report's per-n error equals the maximum
/// over every d code in (0, 1] of a direct evaluation of the whole device.
#[test]
fn vector_modes_error_equals_brute_force_over_every_d() {
    for (model, arg) in [
        (FrontEnd::Blinn, ArgMode::Angle),
        (FrontEnd::Phong, ArgMode::Cosine),
        (FrontEnd::Phong, ArgMode::Angle),
        (FrontEnd::Blinn, ArgMode::Cosine),
    ] {
        let d = Design::new(&Config {
            model,
            arg,
            n_max: 12,
            w_in: Some(10),
            w_d: Some(12),
            w_x: Some(10),
            ..Config::default()
        })
        .unwrap();
        let rep = verify::exhaustive(&d, &opts()).unwrap();
        assert!(rep.pass, "{model} {arg}: {:?}", rep.failures);
        assert_eq!(rep.construction_misses, 0);
        let fd = d.fmt.d.frac_bits;
        let one = 1i64 << fd;
        assert_eq!(rep.d_codes as i64, one + 64 + 64 + 1);
        assert_eq!(rep.argument_monotone, Some(true));
        for p in &rep.per_n {
            let mut e_n: f64 = 0.0;
            for dc in 1..=one {
                let inp = input_for_d(&d, dc, p.n).unwrap();
                let out = d.eval(&inp).out as f64;
                let ideal = (dc as f64 * d.fmt.d.lsb()).powi(p.n as i32);
                e_n = e_n.max((out - ideal * full(&d)).abs());
            }
            assert!(
                (p.max_abs_err_lsb - e_n).abs() < 1e-9,
                "{model} {arg} n {}: {} vs {e_n}",
                p.n,
                p.max_abs_err_lsb
            );
        }
    }
}

#[test]
fn built_inputs_hit_every_d_code_exactly() {
    // f_d below, between and above f_in .. 2 f_in.
    for (w_in, w_d) in [(12u32, 8u32), (10, 12), (6, 14), (4, 12)] {
        for model in [FrontEnd::Blinn, FrontEnd::Phong] {
            let d = Design::new(&Config {
                model,
                arg: ArgMode::Cosine,
                n_max: 4,
                w_in: Some(w_in),
                w_d: Some(w_d),
                w_x: Some(12),
                rounding: RoundingPoints::all(Rounding::Trunc),
                overflow: Overflow::Saturate,
                ..Config::default()
            })
            .unwrap();
            let (fi, fd) = (d.fmt.vin.frac_bits, d.fmt.d.frac_bits);
            let step = 1i64 << fd.saturating_sub(2 * fi);
            let one = 1i64 << fd;
            let mut hit = 0;
            let lo = (-70i64).max(d.fmt.d.min_raw());
            let hi = (one + 70).min(d.fmt.d.max_raw());
            for dc in lo..=hi {
                match input_for_d(&d, dc, 1) {
                    Some(inp) => {
                        assert_eq!(d.eval(&inp).d, dc, "w_in {w_in} w_d {w_d} {model}");
                        hit += 1;
                    }
                    // Only codes finer than the dot product's resolution are unreachable.
                    None => assert!(
                        dc % step != 0,
                        "w_in {w_in} w_d {w_d} {model}: d = {dc} not built"
                    ),
                }
            }
            assert!(hit as i64 >= (one + 1) / step, "w_in {w_in} w_d {w_d}");
        }
    }
}

/// The report is the same whatever the thread count (the scans are collected in order of
/// n and folded sequentially): only `threads` and `elapsed_s` may differ. Each mode's
/// walk (core, the vector front end, the explog unit) at 1, 2 and 3 threads.
#[test]
fn report_does_not_depend_on_the_thread_count() {
    use chebrdf::device::config::Unit;
    let cfgs = [
        Config {
            arg: ArgMode::Core,
            n_max: 30,
            w_x: Some(11),
            ..Config::default()
        },
        Config {
            n_max: 12,
            w_in: Some(10),
            w_d: Some(12),
            w_x: Some(10),
            ..Config::default()
        },
        Config {
            unit: Unit::Explog,
            n_max: 16,
            w_in: Some(12),
            w_d: Some(13),
            ..Config::default()
        },
    ];
    for cfg in cfgs {
        let d = Design::new(&cfg).unwrap();
        let json = |threads| {
            let o = Options {
                threads: Some(threads),
                ..opts()
            };
            let rep = verify::exhaustive(&d, &o).unwrap();
            assert_eq!(rep.threads, threads);
            let mut v = serde_json::to_value(&rep).unwrap();
            let m = v.as_object_mut().unwrap();
            m.remove("threads");
            m.remove("elapsed_s");
            v
        };
        let one = json(1);
        assert!(one["per_n"].as_array().is_some_and(|p| !p.is_empty()));
        for t in [2, 3] {
            assert_eq!(json(t), one, "{:?} {:?} at {t} threads", cfg.unit, cfg.arg);
        }
    }
}

/// Without --threads, verify takes RAYON_NUM_THREADS (what a SLURM task sets to its CPUs),
/// and says how many it ran on.
#[test]
fn verify_takes_rayon_num_threads_by_default() {
    let out = assert_cmd::Command::cargo_bin("chebrdf")
        .unwrap()
        .args([
            "verify",
            "--exhaustive",
            "--arg",
            "core",
            "--n-max",
            "8",
            "--w-x",
            "9",
        ])
        .arg("--json")
        .env("RAYON_NUM_THREADS", "3")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["threads"], 3);
}
