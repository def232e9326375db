//! The range walk (`chebrdf cosim --coverage --ranges`, src/rtl/ranges.rs) on a narrow set
//! (w_d 13, n_max 16: 8 192 d codes, 32 in_exp codes, a minute of Verilator): the bits it
//! calls constant are checked against an independent run, the set's own coverage run
//! (random samples and the directed part, with bubbles, stalls and a mid-run reset), which
//! must toggle none of them; and a walk over part of the domain, whose "constants" are not
//! all constant, must be contradicted by that run. The default sets' walks (16.8 M d codes,
//! ~50 000 keys x 1 024 codes, about 16 minutes each) are docs/vectors.md's command, not a
//! test. A missing tool (verilator, yosys) fails these tests.

mod common;

use chebrdf::rtl::{coverage, ranges};
use std::path::{Path, PathBuf};

fn rtl() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("rtl_model")
}

/// A narrow paper set: w_in 12, w_d 13, w_x 10, n_max 16, 2 000 random samples.
fn narrow_set(dir: &Path) {
    common::cosim::export(
        dir,
        "2000",
        &[
            "--w-in", "12", "--w-d", "13", "--w-x", "10", "--n-max", "16",
        ],
    );
}

#[test]
fn the_walk_leaves_no_reachable_bit_untoggled_and_none_it_calls_constant_toggles() {
    let t = tempfile::tempdir().unwrap();
    narrow_set(t.path());
    let c = common::json_of(
        "cosim",
        &["--coverage", "--ranges", t.path().to_str().unwrap()],
    );
    assert!(c["pass"].as_bool().unwrap());
    let w = &c["range_walk"];
    let n = |v: &serde_json::Value| v.as_u64().unwrap();
    assert_eq!(n(&w["d_codes"]), 1 << 13);
    assert_eq!(n(&w["exp_codes"]), 32);
    assert!(n(&w["keys"]) > 100, "{w}");
    assert_eq!(n(&w["walk_b"]), n(&w["keys"]) * n(&w["exp_codes"]));
    assert_eq!(n(&w["samples"]), n(&w["d_codes"]) + n(&w["walk_b"]) + 1);
    // The independent side: the set's own run toggles none of the walk's constants.
    assert_eq!(c["constant_but_toggled"], serde_json::json!([]));
    // Every bit not proven constant is toggled by the set (100 % reachable toggle).
    assert_eq!(
        n(&c["toggled"]),
        n(&c["toggle_bits"]) - n(&c["constant_bits"]),
        "untoggled: {:?}",
        c["modules"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| &m["untoggled"])
            .collect::<Vec<_>>()
    );
    // The high bits of the output rounding sum are among the walk's constants (the
    // polynomial never leaves [0, 1]), and no front-end bit is claimed.
    let constant: Vec<&str> = c["modules"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|m| m["constant"].as_array().unwrap())
        .map(|b| b.as_str().unwrap())
        .collect();
    assert!(
        constant.contains(&"dut.u_horner.u_y.rnd[20]"),
        "{constant:?}"
    );
    assert!(
        !constant
            .iter()
            .any(|b| b.starts_with("dut.u_front.g_blinn.u_dot.ax["))
    );
}

#[test]
fn a_walk_over_part_of_the_domain_is_contradicted_by_the_set() {
    let t = tempfile::tempdir().unwrap();
    narrow_set(t.path());
    let mut c = coverage::run(&rtl(), t.path()).unwrap();
    assert!(c.pass, "{}", c.verdict);
    // d in [0, 63] only and no key x code pairs: many bits that move never move here.
    let dom = ranges::Domain {
        d: Some((0, 63)),
        no_keys: true,
    };
    let w = ranges::walk(&rtl(), t.path(), dom).unwrap();
    assert_eq!(w.figures.samples, 65);
    coverage::with_constants(&mut c, &ranges::names(&w));
    assert!(
        c.constant_but_toggled
            .iter()
            .any(|b| b.starts_with("dut.u_horner.")),
        "{:?}",
        c.constant_but_toggled
    );
}
