//! The hard cases of SPEC section 7, each with the property it must keep.

use chebrdf::device::coeffs::Source;
use chebrdf::device::config::{ArgMode, Config, FrontEnd, Micro, W_MAX, W_OUT_MAX};
use chebrdf::device::datapath::flag;
use chebrdf::device::design::Design;
use chebrdf::hw::fixed_point::{Overflow, Rounding};
use chebrdf::inputs::source::SampleSource;
use chebrdf::inputs::workload::{Sample, Workload};
use chebrdf::models::{golden, ideal};
use chebrdf::runs::sim;
use chebrdf::runs::verify::{horner_out, monotone, paper};

fn design(model: FrontEnd, arg: ArgMode) -> Design {
    Design::new(&Config {
        model,
        arg,
        ..Config::default()
    })
    .unwrap()
}

fn vector_designs() -> Vec<Design> {
    let mut v = Vec::new();
    for model in [FrontEnd::Blinn, FrontEnd::Phong] {
        for arg in [ArgMode::Angle, ArgMode::Cosine] {
            v.push(design(model, arg));
        }
    }
    v
}

/// A sample where the angle between N and the reflected/half vector is set by `h`.
fn sample(d: &Design, n: [f64; 3], h: [f64; 3], exp: u32) -> Sample {
    match d.cfg.model {
        FrontEnd::Blinn => Sample::Blinn { n, h, exp },
        // N = L = n makes R = n; the viewer V plays H's part.
        FrontEnd::Phong => Sample::Phong { n, l: n, v: h, exp },
    }
}

/// Runs one sample through the bit-true model and checks the golden model agrees.
fn run(d: &Design, s: &Sample) -> (i64, u8) {
    let inp = d.quantize_input(s);
    let t = d.eval(&inp);
    assert_eq!(t.out, golden::eval(d, &inp), "golden disagrees on {s:?}");
    assert!((0..=255).contains(&t.out));
    (t.out, t.flags)
}

const Z: [f64; 3] = [0.0, 0.0, 1.0];

#[test]
fn back_facing_gives_zero_and_is_flagged() {
    for d in vector_designs() {
        for h in [[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -0.6, -0.8]] {
            for exp in [1, 1000] {
                let (out, flags) = run(&d, &sample(&d, Z, h, exp));
                assert_eq!(out, 0);
                assert_ne!(flags & flag::BACK, 0, "{h:?}");
            }
        }
    }
}

#[test]
fn gamma_zero_gives_full_scale_for_every_exponent() {
    // C = 1 (cheb-c1) is the paper's exact peak: 1.0 maps to the top code. With cheb, C is a
    // little above 1 and the clamp holds the top code.
    for d in vector_designs() {
        for exp in [1, 2, 500, 1000] {
            assert_eq!(
                run(&d, &sample(&d, Z, Z, exp)).0,
                255,
                "{} {} n {exp}",
                d.cfg.model,
                d.cfg.arg
            );
        }
    }
    for coef in [Source::Cheb, Source::Law] {
        let d = Design::new(&Config {
            coef,
            ..Config::default()
        })
        .unwrap();
        assert_eq!(run(&d, &sample(&d, Z, Z, 1000)).0, 255);
    }
}

#[test]
fn axis_aligned_vectors_are_exact() {
    // +1.0 is representable (sQ1.f), so an axis vector dotted with itself is exactly 1.
    for d in vector_designs() {
        for a in [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], Z] {
            let inp = d.quantize_input(&sample(&d, a, a, 7));
            let one_in = 1i64 << d.fmt.vin.frac_bits;
            assert!(inp.v[0].iter().all(|&c| c.abs() == one_in || c == 0));
            let t = d.eval(&inp);
            assert_eq!(t.d, 1i64 << d.fmt.d.frac_bits, "{a:?}");
            assert_eq!(t.flags & flag::D_CLAMPED, 0);
            assert_eq!(t.out, 255);
        }
    }
}

#[test]
fn d_a_few_lsb_above_one_is_clamped_not_wrapped() {
    // A normal 1e-5 too long: d = |N|^2 lands several LSB above 1 after quantisation.
    for d in vector_designs() {
        let long = [0.6 * 1.00001, 0.0, 0.8 * 1.00001];
        let (out, flags) = run(&d, &sample(&d, long, long, 1000));
        assert_ne!(flags & flag::D_CLAMPED, 0, "{} {}", d.cfg.model, d.cfg.arg);
        assert_eq!(out, 255, "clamped to d = 1, so the peak");
    }
}

#[test]
fn d_just_above_zero_is_dark_and_in_range() {
    for d in vector_designs() {
        let g = std::f64::consts::FRAC_PI_2 - 1e-4;
        let (out, flags) = run(&d, &sample(&d, Z, [g.sin(), 0.0, g.cos()], 1));
        assert_eq!(flags & flag::BACK, 0, "d > 0 is not back-facing");
        // cos^1 = 1e-4 is 0.03 LSB: the device must give 0 or 1, never a large value.
        assert!(out <= 1, "{out}");
    }
}

#[test]
fn zero_vectors_give_zero_without_panic() {
    let zero = [0.0; 3];
    for d in vector_designs() {
        for (n, h) in [(zero, Z), (Z, zero), (zero, zero)] {
            let (out, flags) = run(&d, &sample(&d, n, h, 10));
            assert_eq!(out, 0);
            assert_ne!(flags & flag::BACK, 0);
        }
    }
    let d = design(FrontEnd::Phong, ArgMode::Angle);
    for (l, v) in [(zero, Z), (Z, zero)] {
        let (out, _) = run(
            &d,
            &Sample::Phong {
                n: Z,
                l,
                v,
                exp: 10,
            },
        );
        assert_eq!(out, 0);
        assert_eq!(
            ideal::ideal(&Sample::Phong {
                n: Z,
                l,
                v,
                exp: 10
            }),
            0.0
        );
    }
}

#[test]
fn the_output_clamps_to_zero_at_the_parabola_crossing_never_wraps() {
    // Wrap mode on every point: if any format in Horner were too narrow for the values short
    // of the cut, the scan would count a wrap and the output could jump to a large value.
    for arg in [ArgMode::Core, ArgMode::Cosine] {
        for coef in [Source::Cheb, Source::ChebC1] {
            let d = Design::new(&Config {
                arg,
                coef,
                overflow: Overflow::Wrap,
                ..Config::default()
            })
            .unwrap();
            let scan = monotone(&d, 256);
            assert!(scan.violation.is_none(), "{:?}", scan.violation);
            assert_eq!(scan.events.wraps, 0);
        }
    }
    // At the crossing itself: the last code before the cut is small, the cut gives 0.
    let d = Design::new(&Config {
        arg: ArgMode::Core,
        ..Config::default()
    })
    .unwrap();
    for n in [1, 10, 100, 1000] {
        let w = paper(&d).rom.read(n);
        assert_eq!(horner_out(&d, w.x_cut, n).out, 0);
        assert!(horner_out(&d, w.x_cut - 1, n).out <= 2, "n {n}");
        // and the crossing is the float parabola's root (to a code).
        let e = &paper(&d).rom.entries[n as usize - 1];
        assert!(
            (paper(&d).fmt.x.to_f64(w.x_cut) - e.x_cut).abs() <= paper(&d).fmt.x.lsb(),
            "n {n}"
        );
    }
}

#[test]
fn at_the_interval_end_the_device_tracks_the_algorithm() {
    // At x = b(n) the relative error reaches the tolerance (2 %), and the device must follow
    // the algorithm there within the quantisation error (a few LSB), not fall off.
    let d = Design::new(&Config {
        arg: ArgMode::Core,
        coef: Source::Cheb,
        ..Config::default()
    })
    .unwrap();
    for n in [1, 10, 100, 1000] {
        let e = paper(&d).rom.entries[n as usize - 1];
        let s = Sample::Core { x: e.x_end, exp: n };
        let (out, _) = run(&d, &s);
        let alg = ideal::algorithm(&d, &s) * 255.0;
        let id = ideal::ideal(&s) * 255.0;
        assert!(
            (out as f64 - alg).abs() <= 1.0,
            "n {n}: out {out} algorithm {alg}"
        );
        assert!(
            (alg - id).abs() / id <= 0.0201,
            "n {n}: the tolerance holds at b(n)"
        );
    }
}

#[test]
fn largest_exponent_and_coefficient_fit_their_formats() {
    // n_max at the accepted limit: A(4096) ~ -1114 must fit through the per-n scale, and the
    // datapath must not overflow on any code.
    let cfg = Config {
        arg: ArgMode::Core,
        n_max: chebrdf::device::config::N_MAX_LIMIT,
        ..Config::default()
    };
    let d = Design::new(&cfg).unwrap();
    let w = paper(&d).rom.read(cfg.n_max);
    let s = (w.e as f64).exp2();
    let a = paper(&d).rom.ab.to_f64(w.a) * s * s / paper(&d).rom.out_scale;
    let want = paper(&d).rom.entries.last().unwrap().a;
    assert!(want < -1000.0);
    assert!(
        (a - want).abs() <= paper(&d).rom.ab.lsb() * s * s,
        "{a} vs {want}"
    );
    let scan = monotone(&d, 4);
    assert!(scan.violation.is_none());
    assert_eq!(scan.events.saturations, 0);
}

#[test]
fn input_rounding_ties_go_to_even() {
    let d = design(FrontEnd::Blinn, ArgMode::Angle);
    let f = d.fmt.vin.frac_bits as i32;
    let lsb = 2f64.powi(-f);
    // 0.5 + lsb/2 lies half-way between two codes; ties to even picks the even one.
    for k in [0.5, 0.25, -0.5] {
        let v = k + lsb / 2.0;
        let inp = d.quantize_input(&Sample::Blinn {
            n: [v, 0.0, 0.0],
            h: Z,
            exp: 1,
        });
        assert_eq!(inp.v[0][0] % 2, 0, "{v}");
        assert!((inp.v[0][0] as f64 * lsb - v).abs() <= lsb / 2.0);
    }
}

fn bit_exact_run(cfg: &Config) {
    let d = Design::new(cfg).unwrap_or_else(|e| panic!("{cfg:?}: {e}"));
    for kind in [Workload::Hard, Workload::Random] {
        let r = sim::run(
            &d,
            &sim::Options {
                samples: SampleSource::Generated {
                    workload: kind,
                    count: 3000,
                    seed: 5,
                },
                seed: 5,
                dump: None,
                vcd: None,
                progress: false,
                kernel: chebrdf::models::fast::Kernel::Auto,
            },
        )
        .unwrap();
        assert!(r.bit_exact, "{cfg:?} {kind}: {r:?}");
    }
}

/// All four widths equal to `w`.
fn uniform(model: FrontEnd, arg: ArgMode, micro: Micro, w: u32, w_out: u32) -> Config {
    Config {
        model,
        arg,
        micro,
        w_in: Some(w),
        w_d: Some(w),
        w_x: Some(w),
        w_coef: Some(w),
        w_out,
        ..Config::default()
    }
}

#[test]
fn narrowest_and_widest_configs_are_accepted_and_bit_exact() {
    // The accepted extremes depend on the mode (the per-n scale needs more coefficient
    // integer bits when a coarse cosine argument; the mantissa bound caps the widest): find
    // them, check they lie near the nominal limits, and run them.
    for model in [FrontEnd::Blinn, FrontEnd::Phong] {
        for arg in [ArgMode::Angle, ArgMode::Cosine, ArgMode::Core] {
            for micro in [Micro::Parallel, Micro::Shared] {
                let ok = |w, w_out| Design::new(&uniform(model, arg, micro, w, w_out)).is_ok();
                let narrow = (chebrdf::device::config::W_MIN..=W_MAX)
                    .find(|&w| ok(w, 1))
                    .unwrap();
                // A cosine argument of a few bits puts the cut of large n at code 1, where the
                // scale cannot tame A ~ n^2: that mode needs w >= 8.
                let limit = if arg == ArgMode::Cosine { 8 } else { 6 };
                assert!(narrow <= limit, "{model} {arg}: narrowest {narrow}");
                assert!(!ok(narrow - 1, 1));
                let mut cfg = uniform(model, arg, micro, narrow, 1);
                cfg.rounding = chebrdf::device::config::RoundingPoints::all(Rounding::Trunc);
                bit_exact_run(&cfg);
                let wide = (chebrdf::device::config::W_MIN..=W_MAX)
                    .rev()
                    .find(|&w| ok(w, W_OUT_MAX))
                    .unwrap();
                assert!(wide >= 24, "{model} {arg}: widest {wide}");
                bit_exact_run(&uniform(model, arg, micro, wide, W_OUT_MAX));
            }
        }
    }
    // Beyond the nominal limit is rejected whatever the mode.
    let too_wide = Config {
        w_in: Some(W_MAX + 1),
        ..Config::default()
    };
    assert!(Design::new(&too_wide).is_err());
}
