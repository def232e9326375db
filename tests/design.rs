//! `chebrdf design`: the search against the exhaustive grid on small spaces (by the
//! estimate and the observed error, no synthesis), the error of an impossible requirement,
//! and one small package whose Makefile lints and co-simulates it in Icarus and Verilator
//! (the tools must be installed: the test fails without them).

mod common;

use chebrdf::cost::Part;
use chebrdf::device::config::{FrontEnd, Unit};
use chebrdf::device::param::Param;
use chebrdf::flow::design::judge::Judge;
use chebrdf::flow::design::search::{exhaustive, search};
use chebrdf::flow::design::space::{Axis, Setting, Space};
use chebrdf::flow::design::{Basis, Objective, Requirement, Serve};
use chebrdf::inputs::source::SampleSource;
use chebrdf::inputs::workload::Workload;
use chebrdf::runs::sweep::Against;

fn requirement(target_lsb: f64, objective: Objective, max_cells: Option<u64>) -> Requirement {
    Requirement {
        inputs: None,
        model: FrontEnd::Blinn,
        serve: Serve::Range { lo: 1, hi: 64 },
        w_out: 8,
        target_lsb,
        against: Against::Ideal,
        target_mhz: None,
        part: Part::Hx8k,
        max_latency: None,
        max_cells,
        objective,
        observed: true,
    }
}

/// The tests' samples: 2 000 random blinn inputs (seed 7) with n up to `n_max`, loaded once.
fn samples(n_max: u32) -> SampleSource {
    let samples = SampleSource::Generated {
        workload: Workload::Random,
        count: 2000,
        seed: 7,
    }
    .load(FrontEnd::Blinn, Default::default(), n_max)
    .expect("generated samples");
    SampleSource::Given(samples)
}

/// A judge on a small generated workload, judged by what it observes.
fn judge(r: &Requirement) -> Judge {
    Judge::with(
        samples(64),
        r.against,
        &r.serve,
        Box::new(|_, _| Ok((f64::NAN, Basis::Observed))),
    )
}

/// The explog unit over four of its widths and one rounding point (4 x 4 x 4 x 3 x 2 = 384
/// points), the other settings at their defaults.
fn small_explog(r: &Requirement) -> Space {
    let mut s = chebrdf::flow::design::space::explog(r);
    s.axes = vec![
        Axis::range(Param::WIn, 14, 17),
        Axis::range(Param::LogFrac, 12, 15),
        Axis::range(Param::PFrac, 7, 10),
        Axis::range(Param::ExpFrac, 8, 10),
        Axis::modes(
            Setting::Param(Param::round_at("p").unwrap()),
            &["trunc", "half-up"],
        ),
    ];
    s.start = vec![3, 3, 3, 2, 1];
    assert_eq!(s.base.unit, Unit::Explog);
    s
}

fn best_of(o: &chebrdf::flow::design::search::Outcome) -> &chebrdf::flow::design::Candidate {
    &o.candidates[o.best.expect("a point meets the requirement")]
}

#[test]
fn the_search_finds_the_grid_optimum_on_a_small_space() {
    for (target, objective, max_cells) in [
        (1.5, Objective::Cells, None),
        (1.0, Objective::CellsLatency, None),
        (2.0, Objective::Error, Some(6000)),
    ] {
        let r = requirement(target, objective, max_cells);
        let s = small_explog(&r);
        let j = judge(&r);
        let grid = exhaustive(&s, &r, &j).unwrap();
        let found = search(&s, &r, &j, &|_| {}).unwrap();
        let (g, f) = (best_of(&grid), best_of(&found));
        assert!(
            g.err_lsb.unwrap() <= target && f.err_lsb.unwrap() <= target,
            "{target}"
        );
        // The same optimum (its score; the point itself when the score is unique).
        assert_eq!(
            f.score(objective),
            g.score(objective),
            "{objective} {target}: search {} against the grid's {}",
            f.label(),
            g.label()
        );
        // The search built a fraction of the grid.
        assert!(
            found.candidates.len() < grid.candidates.len(),
            "{} of {}",
            found.candidates.len(),
            grid.candidates.len()
        );
    }
}

#[test]
fn an_impossible_requirement_is_one_error_line_naming_the_limit_and_the_closest_point() {
    let out = common::chebrdf()
        .args([
            "design",
            "--n-range",
            "1..64",
            "--target-lsb",
            "0.1",
            "--max-cells",
            "1000",
            "--observed",
            "--confirm",
            "0",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: no unit meets the requirement: max error against ideal <= 0.1 LSB"),
        "{err}"
    );
    assert!(
        err.contains("closest: explog") || err.contains("closest: paper"),
        "{err}"
    );
    // Judged by the certificate, a target under half an LSB is named impossible: some
    // exact input's ideal lies halfway between two codes.
    let out = common::chebrdf()
        .args([
            "design",
            "--n-range",
            "1..64",
            "--target-lsb",
            "0.1",
            "--max-cells",
            "1000",
            "--confirm",
            "0",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(
            "error: no unit meets the requirement: max error against ideal <= 0.1 LSB (impossible"
        ),
        "{err}"
    );
    assert!(err.contains("; closest: "), "{err}");
}

/// A small requirement (n 1..16, 1.5 LSB observed, no synthesis) whose package is quick to make.
const SMALL_PACKAGE: [&str; 9] = [
    "design",
    "--n-range",
    "1..16",
    "--target-lsb",
    "1.5",
    "--observed",
    "--confirm",
    "0",
    "--out",
];

#[test]
fn a_small_package_lints_and_cosimulates_in_both_simulators() {
    let t = tempfile::tempdir().unwrap();
    let pkg = t.path().join("pkg");
    let out = common::chebrdf()
        .args(SMALL_PACKAGE)
        .arg(&pkg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "design.json",
        "design.md",
        "pareto.svg",
        "Makefile",
        "rtl/chebrdf_top.v",
        "vectors/tb_brdf.v",
        "vectors/params.vh",
    ] {
        assert!(pkg.join(f).is_file(), "{f}");
    }
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(pkg.join("design.json")).unwrap()).unwrap();
    assert_eq!(j["format"], "chebrdf-design-1");
    let err = j["decision"]["chosen"]["candidate"]["err_lsb"]
        .as_f64()
        .unwrap();
    assert!(err <= 1.5, "{err}");
    let make = std::process::Command::new("make")
        .arg("-C")
        .arg(&pkg)
        .output()
        .expect("make runs");
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&make.stdout),
        String::from_utf8_lossy(&make.stderr)
    );
    assert!(make.status.success(), "{log}");
    let verdicts = log
        .lines()
        .filter(|l| l.starts_with("RESULT: PASS"))
        .count();
    assert_eq!(verdicts, 2, "{log}");
    // A second run replaces its own package; a foreign directory is refused.
    let foreign = t.path().join("mine");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("keep.txt"), "x").unwrap();
    let out = common::chebrdf()
        .args(SMALL_PACKAGE)
        .arg(&foreign)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(foreign.join("keep.txt").is_file());
}

/// The explog unit over w_in (whose input rounding the samples barely see) and two
/// fraction widths, for 1..=64 against ideal judged by the certificate.
fn small_certified(r: &Requirement) -> Space {
    let mut s = chebrdf::flow::design::space::explog(r);
    s.axes = vec![
        Axis::range(Param::WIn, 12, 19),
        Axis::range(Param::PFrac, 7, 10),
        Axis::range(Param::ExpFrac, 8, 10),
    ];
    s.base.w_d = Some(19);
    s.start = vec![7, 3, 2];
    s
}

#[test]
fn the_certified_search_is_steered_by_a_sound_lower_bound_to_the_grid_optimum() {
    let mut r = requirement(1.5, Objective::Cells, None);
    r.observed = false;
    let s = small_certified(&r);
    let src = || samples(64);
    let certifying = || Judge::certifying(src(), Against::Ideal, &r.serve);
    let grid = exhaustive(&s, &r, &certifying()).unwrap();
    let found = search(&s, &r, &certifying(), &|_| {}).unwrap();
    let (g, f) = (best_of(&grid), best_of(&found));
    assert_eq!(g.basis, Some(Basis::Certified));
    assert!(f.err_lsb.unwrap() <= 1.5, "{}", f.label());
    assert_eq!(
        f.score(Objective::Cells),
        g.score(Objective::Cells),
        "search {} against the grid's {}",
        f.label(),
        g.label()
    );
    // The lower bound is sound: never above the certificate wherever both were computed.
    let both: Vec<_> = grid
        .candidates
        .iter()
        .filter_map(|c| Some((c.lower_lsb?, c.err_lsb?, c)))
        .collect();
    assert!(both.len() > 5, "{}", both.len());
    for (l, e, c) in both {
        assert!(
            l <= e + 1e-12,
            "{}: lower {l} above the bound {e}",
            c.label()
        );
    }
    // The search certified few points: the lower bound refused the others.
    assert!(
        found.bounded * 4 <= grid.bounded,
        "{} bounds against the grid's {}",
        found.bounded,
        grid.bounded
    );
    // Where steering matters: the cheapest point by the samples alone is not certified.
    let mut o = r.clone();
    o.observed = true;
    let by_samples = exhaustive(&s, &o, &judge(&o)).unwrap();
    let b = best_of(&by_samples);
    let d = chebrdf::device::design::Design::new(&b.config).unwrap();
    let c = chebrdf::runs::certify::certify(&d, &Default::default()).unwrap();
    assert!(
        c.certified_max_err_lsb > 1.5,
        "{}: certified {} (the samples' choice meets the target: the space does not test the steering)",
        b.label(),
        c.certified_max_err_lsb
    );
}

/// The whole range (no clock: no timing fit decides it) within 0.74 LSB, over the dot
/// product's form and `w_in` 17..=25, started where the product form first certifies
/// (`w_in` 25; certified 0.711 LSB there, 0.760 at 24): the distance form cannot be built
/// there (its sum of squares would need 54 bits, more than the bit-exact golden model
/// holds; 24 is its widest), and the product form certifies nowhere below it, so a descent
/// from that start alone stays there. The distance form certifies from `w_in` 19 (0.717).
/// (Before the dot product's fine cuts this space was a clock's: the distance form's
/// squarers missed 40 MHz on the HX8K past `w_in` 21; with them it builds at every `w_in`
/// wherever the back end does, on both parts.)
fn two_forms(r: &Requirement) -> Space {
    let mut s = chebrdf::flow::design::space::explog(r);
    s.axes = vec![
        Axis::forms(Setting::Param(Param::DotForm), &["product", "distance"]),
        Axis::range(Param::WIn, 17, 25),
    ];
    s.base.w_d = Some(22);
    s.base.log_frac = Some(21);
    s.base.p_frac = Some(12);
    s.base.exp_frac = Some(12);
    s.start = vec![0, 8];
    s
}

#[test]
fn a_form_whose_defaults_cannot_be_built_has_a_start_of_its_own() {
    let mut r = requirement(0.74, Objective::Cells, None);
    r.observed = false;
    r.serve = Serve::Range { lo: 1, hi: 1000 };
    let s = two_forms(&r);
    assert_eq!(s.starts(), vec![vec![0, 8], vec![1, 8]]);
    // The distance form's start is not buildable: the search must lower it first.
    let distance_default = chebrdf::device::design::Design::new(&s.config(&vec![1, 8]));
    assert!(
        distance_default.is_err(),
        "the space does not test the start"
    );
    let src = || samples(1000);
    let certifying = || Judge::certifying(src(), Against::Ideal, &r.serve);
    let grid = exhaustive(&s, &r, &certifying()).unwrap();
    let found = search(&s, &r, &certifying(), &|_| {}).unwrap();
    let (g, f) = (best_of(&grid), best_of(&found));
    assert!(g.fails.is_empty(), "the grid's optimum {}", g.label());
    assert_eq!(g.config.dot_form.to_string(), "distance", "{}", g.label());
    // The product form's start is the only other: it must be a point the search cannot
    // leave for the optimum (certified there, not one step below, its other form unbuilt).
    let at = |p: &Vec<usize>| {
        let c = s.config(p);
        grid.candidates
            .iter()
            .find(|x| x.config.dot_form == c.dot_form && x.config.w_in == c.w_in)
            .and_then(|x| x.err_lsb)
    };
    assert!(
        at(&vec![0, 8]).is_some_and(|e| e <= 0.74),
        "{:?}",
        at(&vec![0, 8])
    );
    assert!(
        at(&vec![0, 7]).is_none_or(|e| e > 0.74),
        "{:?}",
        at(&vec![0, 7])
    );
    assert_eq!(
        (f.label(), f.fails.clone()),
        (g.label(), g.fails.clone()),
        "search against the grid's optimum"
    );
}

/// The judge's screen against ideal (fast model, ideal computed once, samples split over
/// the pool) is `runs::sweep::errors`'s `max_abs_err_lsb` to the bit, on each unit's start
/// and on every axis's ends (the others at the start), for Blinn and Phong, a range and a
/// set; the screen against the algorithm is `errors`'s figure too.
#[test]
fn the_screen_is_the_sweeps_max_error_to_the_bit() {
    use chebrdf::device::design::Design;
    use chebrdf::runs::sweep::errors;
    let mut checked = 0;
    for (model, serve) in [
        (FrontEnd::Blinn, Serve::Range { lo: 1, hi: 64 }),
        (FrontEnd::Phong, Serve::Range { lo: 1, hi: 64 }),
        (FrontEnd::Blinn, Serve::Set(vec![8, 32, 64])),
    ] {
        let mut r = requirement(1.0, Objective::Cells, None);
        r.model = model;
        r.serve = serve;
        let src = SampleSource::Given(
            SampleSource::Generated {
                workload: Workload::Random,
                count: 3000,
                seed: 11,
            }
            .load(model, Default::default(), 64)
            .expect("generated samples"),
        );
        for against in [Against::Ideal, Against::Algorithm] {
            let j = Judge::certifying(src.clone(), against, &r.serve);
            for s in chebrdf::flow::design::space::spaces(&r) {
                let mut points = vec![s.start.clone()];
                for (k, a) in s.axes.iter().enumerate() {
                    for v in [0, a.values.len() - 1] {
                        let mut p = s.start.clone();
                        p[k] = v;
                        points.push(p);
                    }
                }
                for p in points {
                    let Ok(d) = Design::new(&s.config(&p)) else {
                        continue;
                    };
                    let samples = src
                        .load_set(d.cfg.model, d.cfg.arg, d.cfg.n_max, d.cfg.n_set.as_deref())
                        .unwrap();
                    let e = errors(&d, &samples);
                    let want = match against {
                        Against::Ideal => e.max_abs_err_lsb,
                        Against::Algorithm => e.max_err_vs_algorithm_lsb,
                    };
                    let got = j.screen(&d).unwrap();
                    assert_eq!(
                        got.to_bits(),
                        want.to_bits(),
                        "{model:?} {against} {:?}: screen {got} against errors {want}",
                        s.config(&p).unit
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 60, "{checked} designs checked");
}

/// The contenders (`search_for`, what confirmation chooses among) on the 96-point space
/// judged by the certificate: the end is still the grid's certified optimum, and the three
/// best certified points it hands on are the grid's three best (their scores), each with
/// the grid's certificate at that point.
#[test]
fn the_contenders_are_the_grids_best_certified_points() {
    use chebrdf::flow::design::search::search_for;
    let mut r = requirement(1.5, Objective::Cells, None);
    r.observed = false;
    let s = small_certified(&r);
    let certifying = || Judge::certifying(samples(64), Against::Ideal, &r.serve);
    let grid = exhaustive(&s, &r, &certifying()).unwrap();
    let want = 3;
    let found = search_for(&s, &r, &certifying(), &|_| {}, want).unwrap();
    assert_eq!(
        best_of(&found).score(Objective::Cells),
        best_of(&grid).score(Objective::Cells),
        "search {} against the grid's {}",
        best_of(&found).label(),
        best_of(&grid).label()
    );
    let best = |o: &chebrdf::flow::design::search::Outcome| {
        let mut v: Vec<_> = o
            .candidates
            .iter()
            .filter(|c| c.feasible() && c.err_lsb.is_some_and(|e| e <= 1.5))
            .cloned()
            .collect();
        v.sort_by(|a, b| {
            a.score(Objective::Cells)
                .total_cmp(&b.score(Objective::Cells))
        });
        v.truncate(want);
        v
    };
    let (g, f) = (best(&grid), best(&found));
    assert_eq!(f.len(), want, "{} certified within the target", f.len());
    for (a, b) in f.iter().zip(&g) {
        assert_eq!(
            a.score(Objective::Cells),
            b.score(Objective::Cells),
            "contender {} against the grid's {}",
            a.label(),
            b.label()
        );
    }
    for c in &f {
        let on_grid = grid
            .candidates
            .iter()
            .find(|x| x.config == c.config)
            .unwrap();
        assert_eq!(c.err_lsb, on_grid.err_lsb, "{}", c.label());
    }
}

/// A start whose raise cannot reach the target: the space of `small_explog`'s widths with
/// the output rounding as its one mode axis, started at the top of every width with the
/// output truncated (no truncated point is within 1 LSB on the samples; rounded half-up,
/// 0.78 at best). The raise ends where it starts; the climb (start.rs) takes the mode step
/// that lowers the error and the search ends at the grid's optimum. Before the climb the
/// search found no point at all.
fn held_mode(r: &Requirement) -> Space {
    let mut s = chebrdf::flow::design::space::explog(r);
    s.axes = vec![
        Axis::range(Param::WIn, 14, 17),
        Axis::range(Param::LogFrac, 12, 15),
        Axis::range(Param::PFrac, 7, 10),
        Axis::modes(
            Setting::Param(Param::round_at("out").unwrap()),
            &["trunc", "half-up"],
        ),
    ];
    s.start = vec![3, 3, 3, 0];
    s
}

#[test]
fn a_start_whose_raise_misses_the_target_climbs_to_a_point_that_meets_it() {
    for target in [0.9, 1.0, 1.2] {
        let r = requirement(target, Objective::Cells, None);
        let s = held_mode(&r);
        let j = judge(&r);
        let grid = exhaustive(&s, &r, &j).unwrap();
        // The space tests the climb: every point with the start's mode misses the target.
        let held = |c: &chebrdf::flow::design::Candidate| c.config.rounding.out.name() == "trunc";
        assert!(
            grid.candidates
                .iter()
                .filter(|c| held(c))
                .all(|c| c.screen_lsb.unwrap() > target),
            "a truncated point meets {target}: the raise alone would find it"
        );
        let found = search(&s, &r, &j, &|_| {}).unwrap();
        let (g, f) = (best_of(&grid), best_of(&found));
        assert!(f.err_lsb.unwrap() <= target, "{}", f.label());
        assert_eq!(
            f.score(Objective::Cells),
            g.score(Objective::Cells),
            "{target}: search {} against the grid's {}",
            f.label(),
            g.label()
        );
    }
}

/// The explog unit's whole space on the UP5K at 40 MHz, every n in 1..=1000, judged on the
/// tests' samples: the start's half-up raise stops where log_l's rounding misses the clock
/// and its climb drifts on the segments (main fcfafa1: no unit, closest 1.145 LSB); its
/// retry with the log, p and exp roundings truncating finds points that meet the target,
/// each one the estimate builds at 40 MHz.
#[test]
fn the_start_retries_with_truncating_roundings_where_its_climb_ends_short() {
    let mut r = requirement(1.0, Objective::Cells, None);
    r.serve = Serve::Range { lo: 1, hi: 1000 };
    r.part = Part::Up5k;
    r.target_mhz = Some(40.0);
    let s = chebrdf::flow::design::space::explog(&r);
    let j = Judge::with(
        samples(1000),
        r.against,
        &r.serve,
        Box::new(|_, _| Ok((f64::NAN, Basis::Observed))),
    );
    let found = search(&s, &r, &j, &|_| {}).unwrap();
    let f = best_of(&found);
    assert!(f.err_lsb.unwrap() <= 1.0, "{}", f.label());
    let d = chebrdf::device::design::Design::new(&f.config).unwrap();
    let e = chebrdf::models::estimate::estimate(&d, Part::Up5k);
    assert!(e.fmax_mhz >= 40.0, "{}: {} MHz", f.label(), e.fmax_mhz);
}
