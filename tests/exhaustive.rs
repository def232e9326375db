//! Exhaustive monotonicity over every argument code for every n at the default widths, in
//! each coefficient variable (SPEC section 6: "monotonicity ... checked exhaustively over
//! all argument codes in core mode"). Run in release: tens of millions of points.

use chebrdf::device::coeffs::Source;
use chebrdf::device::config::{ArgMode, Config};
use chebrdf::device::design::Design;
use chebrdf::runs::verify::{horner_out, monotone, paper};

fn check(cfg: Config) {
    let d = Design::new(&cfg).unwrap();
    let scan = monotone(&d, 64);
    assert!(
        scan.violation.is_none(),
        "{:?} {:?}",
        cfg.arg,
        scan.violation
    );
    assert_eq!(
        scan.events.saturations + scan.events.wraps,
        0,
        "overflow inside the Horner stages"
    );
    // The scan really covered the highlight of every n: at least the codes up to the cut.
    let covered: i64 = (1..=d.cfg.n_max).map(|n| paper(&d).rom.read(n).x_cut).sum();
    assert!(scan.points as i64 >= covered);
}

#[test]
fn core_mode_is_monotone_over_every_code_for_every_n() {
    for coef in [Source::ChebC1, Source::Cheb, Source::Law] {
        check(Config {
            arg: ArgMode::Core,
            coef,
            ..Config::default()
        });
    }
}

#[test]
fn cosine_tables_are_monotone_over_every_code_for_every_n() {
    for coef in [Source::ChebC1, Source::Cheb] {
        check(Config {
            arg: ArgMode::Cosine,
            coef,
            ..Config::default()
        });
    }
}

#[test]
fn every_code_past_the_cut_gives_zero_in_core_mode() {
    // Not just near the cut: every code to the top of the format, for a spread of n.
    let d = Design::new(&Config {
        arg: ArgMode::Core,
        ..Config::default()
    })
    .unwrap();
    for n in [1, 2, 7, 50, 333, 999, 1000] {
        let cut = paper(&d).rom.read(n).x_cut;
        for x in cut..=paper(&d).fmt.x.max_raw() {
            assert_eq!(horner_out(&d, x, n).out, 0, "n {n} x {x}");
        }
        assert!(
            horner_out(&d, cut - 1, n).out < 128,
            "n {n}: the cut lies in the periphery"
        );
    }
}
