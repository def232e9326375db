//! The models that must agree (SPEC section 6), over random configurations: bit-true = float
//! golden on every input, and cycle-accurate = bit-true delayed by the latency under random
//! valid / ce / reset patterns. Widths span the accepted range, modes every combination.

use chebrdf::device::config::{ArgMode, Config, FrontEnd, Micro};
use chebrdf::device::datapath::Input;
use chebrdf::device::design::Design;
use chebrdf::models::cycle::{Driver, Traffic};
use chebrdf::models::golden;
use chebrdf::models::traffic::Order;
mod common;

use common::{config, inputs};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn bit_true_equals_float_golden(cfg in config(), seed in any::<u64>()) {
        // Configurations the model rejects are skipped here; the rejections themselves are
        // tested in tests/cli_battery.rs.
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        for inp in inputs(&d, seed, 3000) {
            let bt = d.eval(&inp).out;
            prop_assert_eq!(bt, golden::eval(&d, &inp), "input {:?}", inp);
            prop_assert!((0..(1i64 << d.w.w_out)).contains(&bt));
        }
    }

    #[test]
    fn cycle_accurate_equals_bit_true_delayed(
        cfg in config(),
        seed in any::<u64>(),
        p_ce in 0.3f64..=1.0,
        p_valid in 0.2f64..=1.0,
        mid_reset in proptest::option::of(10u64..400),
    ) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        let ins = inputs(&d, seed, 600);
        let count = ins.len() as u64;
        let feed = ins.into_iter().map(|i| (i, d.eval(&i).out));
        let traffic = Traffic { p_ce, p_valid, reset_cycles: 2, mid_reset_at: mid_reset, seed, order: Order::Vectors };
        let mut drv = Driver::new(&d, feed, traffic);
        for _ in drv.by_ref() {}
        prop_assert_eq!(drv.check().mismatches, 0);
        prop_assert_eq!(drv.check().compared + drv.check().flushed, count, "every sample came out or was flushed");
        prop_assert_eq!(drv.check().accepted, count);
        prop_assert_eq!(drv.pipe.conflicts, 0);
        if mid_reset.is_none() {
            prop_assert_eq!(drv.check().flushed, 0);
        }
    }
}

/// A share of the random configurations must be accepted, or the properties above prove
/// nothing.
#[test]
fn random_configurations_are_mostly_accepted() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut ok, mut total) = (0, 0);
    for _ in 0..200 {
        let cfg = config().new_tree(&mut runner).unwrap().current();
        total += 1;
        ok += Design::new(&cfg).is_ok() as u32;
    }
    assert!(ok * 3 >= total, "only {ok} of {total} accepted");
}

/// Latency from the structure: the first valid output appears `stages` cycles after the
/// input, counted independently of the model from the block diagram.
#[test]
fn first_output_appears_after_the_structural_latency() {
    let cases = [
        (FrontEnd::Blinn, ArgMode::Angle, 5),
        (FrontEnd::Phong, ArgMode::Angle, 7),
        (FrontEnd::Blinn, ArgMode::Cosine, 4),
        (FrontEnd::Phong, ArgMode::Cosine, 6),
        (FrontEnd::Blinn, ArgMode::Core, 3),
    ];
    for (model, arg, stages) in cases {
        for micro in [Micro::Parallel, Micro::Shared] {
            let d = Design::new(&Config {
                model,
                arg,
                micro,
                n_max: 16,
                ..Config::default()
            })
            .unwrap();
            assert_eq!(d.latency(), stages);
            let inp = Input {
                n: 3,
                ..Input::default()
            };
            let traffic = Traffic {
                p_ce: 1.0,
                p_valid: 1.0,
                reset_cycles: 2,
                mid_reset_at: None,
                seed: 0,
                order: Order::Vectors,
            };
            let mut drv = Driver::new(&d, std::iter::once((inp, d.eval(&inp).out)), traffic);
            let recs: Vec<_> = drv.by_ref().collect();
            let taken = recs.iter().position(|r| r.in_valid && !r.reset).unwrap();
            let out = recs.iter().position(|r| r.out_valid).unwrap();
            assert_eq!(out - taken, stages, "{model} {arg} {micro}");
            assert_eq!(
                drv.pipe.initiation_interval(),
                if micro == Micro::Shared { 2 } else { 1 }
            );
        }
    }
}

/// With inputs offered on every cycle, `shared` takes one every second cycle and
/// `parallel` one per cycle.
#[test]
fn throughput_follows_the_interval() {
    for (micro, ii) in [(Micro::Parallel, 1u64), (Micro::Shared, 2)] {
        let d = Design::new(&Config {
            micro,
            n_max: 16,
            ..Config::default()
        })
        .unwrap();
        let n = 1000u64;
        let feed = (0..n).map(|i| {
            let inp = Input {
                n: (i % 16) as u32 + 1,
                ..Input::default()
            };
            (inp, d.eval(&inp).out)
        });
        let traffic = Traffic {
            p_ce: 1.0,
            p_valid: 1.0,
            reset_cycles: 0,
            mid_reset_at: None,
            seed: 0,
            order: Order::Vectors,
        };
        let mut drv = Driver::new(&d, feed, traffic);
        let cycles = drv.by_ref().count() as u64;
        assert_eq!(drv.check().mismatches, 0);
        // n items at one per ii cycles, plus the pipeline's fill.
        assert!(
            cycles >= ii * (n - 1) + d.latency() as u64
                && cycles <= ii * n + d.latency() as u64 + 1,
            "{micro}: {cycles}"
        );
    }
}
