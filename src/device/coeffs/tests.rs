//! The unit tests of the coefficients: the paper's laws against the exact fit, the interval
//! end, the error measures against brute force, the fit's limits and the cut points.

use super::*;
use std::sync::OnceLock;

const TOL: f64 = 0.02;

/// The Cheb tables for n = 1..=1000, computed once for all tests.
fn cheb_table(var: Variable) -> &'static [Entry] {
    static ANGLE: OnceLock<Vec<Entry>> = OnceLock::new();
    static COSINE: OnceLock<Vec<Entry>> = OnceLock::new();
    let cell = match var {
        Variable::Angle => &ANGLE,
        Variable::Cosine => &COSINE,
    };
    cell.get_or_init(|| table(var, Source::Cheb, 1, 1000, TOL).unwrap())
}

fn rel_dev_from_law(e: &Entry) -> f64 {
    (e.a / law(e.n).a - 1.0).abs()
}

#[test]
fn angle_a_follows_the_paper_law() {
    let t = cheb_table(Variable::Angle);
    // SPEC: within about 1 % of -0.272 n - 0.16 for n >= 10. It holds from n = 19 on; for
    // n = 10..=18 the exact method lands 1.0-1.9 % off (A is less negative than the law),
    // and the gap shrinks monotonically with n. This records that finding exactly.
    for e in &t[18..] {
        assert!(
            rel_dev_from_law(e) < 0.01,
            "n = {}: A = {}, law {}",
            e.n,
            e.a,
            law(e.n).a
        );
    }
    let small = &t[9..18];
    for w in small.windows(2) {
        assert!(rel_dev_from_law(&w[1]) < rel_dev_from_law(&w[0]));
    }
    for e in small {
        let d = rel_dev_from_law(e);
        assert!((0.01..0.02).contains(&d), "n = {}: deviation {d}", e.n);
        assert!(e.a > law(e.n).a, "n = {}", e.n);
    }
    // Slope: the law's -0.272 per unit n, to 0.2 %.
    let slope = (t[999].a - t[99].a) / 900.0;
    assert!((slope / -0.272 - 1.0).abs() < 0.002, "slope {slope}");
}

#[test]
fn angle_c_is_a_little_above_one() {
    for e in cheb_table(Variable::Angle) {
        assert!(e.c > 1.0 && e.c < 1.02, "n = {}: C = {}", e.n, e.c);
        // The relative error at x = 0 is C - 1, so it is bounded by the tolerance.
        assert!(e.c - 1.0 <= TOL);
    }
}

#[test]
fn angle_b_is_near_the_paper_law_for_large_n() {
    // Not claimed by the SPEC, but a sanity check of the B expansion: within 10 % of the
    // law from n = 64 on.
    for e in &cheb_table(Variable::Angle)[63..] {
        let d = (e.b / law(e.n).b - 1.0).abs();
        assert!(d < 0.1, "n = {}: B = {}, law {}", e.n, e.b, law(e.n).b);
    }
}

#[test]
fn x_end_is_the_largest_interval_within_tolerance() {
    for var in Variable::ALL {
        for n in [1, 2, 3, 5, 10, 31, 32, 100, 256, 999, 1000] {
            let b = interval_end(var, n, TOL).unwrap();
            let q = chebyshev_fit(var, n, b);
            let err = max_rel_err(var, n, &q, b);
            assert!(err <= TOL + 1e-12, "{var} n = {n}: err {err} at b = {b}");
            if b < var.upper_bound() {
                // Tight: the error at x_end is the tolerance, not far below it.
                assert!(err > TOL * (1.0 - 1e-6), "{var} n = {n}: err {err}");
                let b2 = 1.01 * b;
                let err2 = max_rel_err(var, n, &chebyshev_fit(var, n, b2), b2);
                assert!(err2 > TOL, "{var} n = {n}: refit at 1.01 b gives {err2}");
            } else {
                assert!(
                    var == Variable::Cosine && n <= 2,
                    "{var} n = {n} hit the bound"
                );
            }
        }
    }
}

#[test]
fn x_end_depends_on_the_tolerance() {
    let tight = interval_end(Variable::Angle, 100, 0.001).unwrap();
    let loose = interval_end(Variable::Angle, 100, 0.05).unwrap();
    let default = interval_end(Variable::Angle, 100, TOL).unwrap();
    assert!(tight < default && default < loose);
    let q = chebyshev_fit(Variable::Angle, 100, tight);
    assert!(max_rel_err(Variable::Angle, 100, &q, tight) <= 0.001 + 1e-12);
}

#[test]
fn max_rel_err_matches_a_brute_force_grid() {
    // Includes quadratics whose worst point is interior (the law, C forced to 1).
    for (var, n, q, b) in [
        (Variable::Angle, 10, law(10), 0.36),
        (Variable::Angle, 1000, law(1000), 0.0365),
        (
            Variable::Angle,
            50,
            chebyshev_fit(Variable::Angle, 50, 0.2),
            0.2,
        ),
        (
            Variable::Angle,
            50,
            chebyshev_fit(Variable::Angle, 50, 0.2),
            0.1,
        ),
        (
            Variable::Cosine,
            7,
            chebyshev_fit(Variable::Cosine, 7, 0.15),
            0.15,
        ),
        (
            Variable::Cosine,
            7,
            Quadratic {
                c: 1.0,
                ..chebyshev_fit(Variable::Cosine, 7, 0.15)
            },
            0.15,
        ),
    ] {
        let m = 200_000;
        let brute = (0..=m)
            .map(|i| {
                let x = b * i as f64 / m as f64;
                let g = target(var, n, x);
                (g - q.eval(x)).abs() / g
            })
            .fold(0.0, f64::max);
        let fast = max_rel_err(var, n, &q, b);
        assert!(
            fast >= brute * (1.0 - 1e-9),
            "{var} n = {n}: {fast} < {brute}"
        );
        assert!(
            (fast / brute - 1.0).abs() < 1e-6,
            "{var} n = {n}: {fast} vs {brute}"
        );
    }
}

#[test]
fn law_reproduces_the_formulas_at_the_piece_boundaries() {
    let expect = [
        (1, -0.432, -0.176),
        (31, -8.592, -0.716),
        (32, -8.864, -0.700),
        (63, -17.296, -1.010),
        (64, -17.568, -1.020),
        (255, -69.520, -1.975),
        (256, -69.792, -1.968),
        (1000, -272.160, -4.200),
        (2000, -544.160, -7.200),
    ];
    for (n, a, b) in expect {
        let q = law(n);
        assert!((q.a - a).abs() < 1e-12, "A({n}) = {}", q.a);
        assert!((q.b - b).abs() < 1e-12, "B({n}) = {}", q.b);
        assert_eq!(q.c, 1.0);
    }
}

#[test]
fn fit_interpolates_g_at_the_chebyshev_nodes() {
    for var in Variable::ALL {
        for n in [1, 2, 3, 10, 100, 1000] {
            for b in [1e-3, 0.01, 0.1, 0.5, interval_end(var, n, TOL).unwrap()] {
                let q = chebyshev_fit(var, n, b);
                for (k, xi) in chebyshev_nodes(b).into_iter().enumerate() {
                    let d = (q.eval(xi) - target(var, n, xi)).abs();
                    assert!(d < 1e-12, "{var} n = {n} b = {b} node {k}: {d}");
                }
            }
        }
    }
    // Nodes are the cos(pi (k - 1/2) / 3) points mapped to [0, b].
    let nodes = chebyshev_nodes(2.0);
    let s3 = 3f64.sqrt() / 2.0;
    for (x, want) in nodes.into_iter().zip([1.0 + s3, 1.0, 1.0 - s3]) {
        assert!((x - want).abs() < 1e-15);
    }
}

#[test]
fn fit_tends_to_the_taylor_polynomial_for_small_b() {
    for var in Variable::ALL {
        let n = 7;
        let small = chebyshev_fit(var, n, 1e-4);
        let limit = chebyshev_fit(var, n, 0.0);
        assert!(
            (small.a - limit.a).abs() < 1e-3 * limit.a.abs(),
            "{var}: {small:?} {limit:?}"
        );
        assert!(
            (small.b - limit.b).abs() < 1e-3,
            "{var}: {small:?} {limit:?}"
        );
        assert!(
            (small.c - limit.c).abs() < 1e-9,
            "{var}: {small:?} {limit:?}"
        );
    }
}

#[test]
fn cosine_fit_is_convex_with_a_tiny_interval_at_large_n() {
    let t = cheb_table(Variable::Cosine);
    for e in &t[1..] {
        assert!(e.a > 0.0, "n = {}: a = {}", e.n, e.a);
    }
    assert!(t[999].x_end < 0.01, "x_end(1000) = {}", t[999].x_end);
    for e in t {
        let q = e.quadratic();
        let vertex = if q.a > 0.0 {
            -q.b / (2.0 * q.a)
        } else {
            f64::INFINITY
        };
        assert!(e.x_cut >= e.x_end && e.x_cut <= vertex.min(1.0), "{e:?}");
        assert!(e.max_rel_err <= TOL + 1e-12, "{e:?}");
    }
    // n <= 2: the target is a quadratic, fitted exactly on the whole domain.
    assert_eq!((t[1].a, t[1].b, t[1].c, t[1].x_end), (1.0, -2.0, 1.0, 1.0));
    assert_eq!(t[1].max_rel_err, 0.0);
}

#[test]
fn cosine_cut_minimises_the_cost() {
    // Brute-force cost on a fine grid of cuts; the chosen cut must be as good, to 1e-6.
    for n in [3, 10, 100, 1000] {
        let e = entry(Variable::Cosine, Source::Cheb, n, TOL).unwrap();
        let q = e.quadratic();
        let cost = |c: f64| {
            max_abs_err(Variable::Cosine, n, &q, 0.0, c).max(target(Variable::Cosine, n, c))
        };
        let hi = (-q.b / (2.0 * q.a)).min(1.0);
        let best = (0..=2000)
            .map(|i| cost(e.x_end + (hi - e.x_end) * i as f64 / 2000.0))
            .fold(f64::INFINITY, f64::min);
        assert!(
            cost(e.x_cut) <= best * (1.0 + 1e-6),
            "n = {n}: {} > {best}",
            cost(e.x_cut)
        );
    }
}

#[test]
fn angle_cut_is_the_first_root() {
    for n in [1, 10, 1000] {
        let e = entry(Variable::Angle, Source::Cheb, n, TOL).unwrap();
        let q = e.quadratic();
        assert!(
            q.eval(e.x_cut).abs() < 1e-9,
            "n = {n}: q(x_cut) = {}",
            q.eval(e.x_cut)
        );
        assert!(e.x_cut > e.x_end && e.x_cut < FRAC_PI_2);
        // Decreasing and positive on [0, x_cut).
        for i in 0..1000 {
            let x = e.x_cut * i as f64 / 1000.0;
            assert!(q.eval(x) > 0.0);
            assert!(2.0 * q.a * x + q.b <= 0.0);
        }
    }
    // No positive root below the cap: the cap.
    let flat = Quadratic {
        a: 0.0,
        b: -0.1,
        c: 1.0,
    };
    assert_eq!(cut_point(Variable::Angle, 1, &flat, 1.0), FRAC_PI_2);
    // A non-convex quadratic in the cosine variable falls back to the root rule, cap 1.
    let concave = Quadratic {
        a: -1.0,
        b: -1.0,
        c: 1.0,
    };
    let r = cut_point(Variable::Cosine, 3, &concave, 0.1);
    assert!((r - (5f64.sqrt() - 1.0) / 2.0).abs() < 1e-15);
}

#[test]
fn law_with_cosine_is_an_error() {
    let err = entry(Variable::Cosine, Source::Law, 10, TOL).unwrap_err();
    match &err {
        Error::Coeffs { n, msg } => {
            assert_eq!(*n, 10);
            assert!(msg.contains("angle"), "{msg}");
        }
        other => panic!("wrong error {other:?}"),
    }
    assert!(table(Variable::Cosine, Source::Law, 1, 3, TOL).is_err());
    assert!(entry(Variable::Angle, Source::Law, 10, TOL).is_ok());
}

#[test]
fn entries_of_each_source() {
    let cheb = entry(Variable::Angle, Source::Cheb, 100, TOL).unwrap();
    let c1 = entry(Variable::Angle, Source::ChebC1, 100, TOL).unwrap();
    let lw = entry(Variable::Angle, Source::Law, 100, TOL).unwrap();
    assert_eq!((c1.a, c1.b, c1.c), (cheb.a, cheb.b, 1.0));
    assert_eq!((lw.a, lw.b, lw.c), (law(100).a, law(100).b, 1.0));
    assert_eq!(c1.x_end, cheb.x_end);
    assert_eq!(lw.x_end, cheb.x_end);
    // Forcing C = 1 moves the fit off its equioscillation, so its error is larger.
    assert!(c1.max_rel_err > cheb.max_rel_err);
    assert!(c1.x_cut < cheb.x_cut);
}

#[test]
fn bad_arguments_are_errors() {
    for tol in [0.0, -0.1, 1.0, 2.0, f64::NAN, f64::INFINITY] {
        assert!(interval_end(Variable::Angle, 10, tol).is_err(), "tol {tol}");
    }
    assert!(matches!(
        interval_end(Variable::Angle, 0, TOL),
        Err(Error::Coeffs { n: 0, .. })
    ));
    assert!(entry(Variable::Cosine, Source::Cheb, 0, TOL).is_err());
    assert!(table(Variable::Angle, Source::Cheb, 0, 2, TOL).is_err());
    assert!(
        table(Variable::Angle, Source::Cheb, 5, 4, TOL)
            .unwrap()
            .is_empty()
    );
}

#[test]
fn table_rows_match_entries() {
    let t = table(Variable::Angle, Source::ChebC1, 40, 45, TOL).unwrap();
    let ns: Vec<u32> = t.iter().map(|e| e.n).collect();
    assert_eq!(ns, (40..=45).collect::<Vec<_>>());
    assert_eq!(
        t[2],
        entry(Variable::Angle, Source::ChebC1, 42, TOL).unwrap()
    );
}

#[test]
fn angle_x_end_decreases_with_n() {
    let t = cheb_table(Variable::Angle);
    for w in t.windows(2) {
        assert!(
            w[1].x_end < w[0].x_end,
            "x_end({}) >= x_end({})",
            w[1].n,
            w[0].n
        );
    }
    let c = cheb_table(Variable::Cosine);
    for w in c[1..].windows(2) {
        assert!(
            w[1].x_end < w[0].x_end,
            "cosine x_end({}) >= x_end({})",
            w[1].n,
            w[0].n
        );
    }
}

#[test]
fn names_round_trip() {
    for v in Variable::ALL {
        assert_eq!(v.to_string().parse::<Variable>().unwrap(), v);
        assert_eq!(serde_json::to_string(&v).unwrap(), format!("\"{v}\""));
        assert_eq!(
            serde_json::from_str::<Variable>(&format!("\"{v}\"")).unwrap(),
            v
        );
    }
    for s in Source::ALL {
        assert_eq!(s.to_string().parse::<Source>().unwrap(), s);
        assert_eq!(serde_json::to_string(&s).unwrap(), format!("\"{s}\""));
        assert_eq!(
            serde_json::from_str::<Source>(&format!("\"{s}\"")).unwrap(),
            s
        );
    }
    assert_eq!(Source::ChebC1.to_string(), "cheb-c1");
    let e = "cheb_c1".parse::<Source>().unwrap_err();
    assert!(e.contains("cheb, cheb-c1, law"), "{e}");
    let e = "gamma".parse::<Variable>().unwrap_err();
    assert!(e.contains("angle, cosine"), "{e}");
}

/// The ends stored at build time are the search's, bit for bit, for every stored `n`; and
/// this build has them (else the default design would search them on every start).
#[test]
fn stored_interval_ends_equal_the_search() {
    assert!(built::stored(), "build.rs stored no interval ends");
    for var in Variable::ALL {
        let searched = built::search_all(var).unwrap();
        for (i, b) in searched.iter().enumerate() {
            let n = i as u32 + 1;
            let stored = built::stored_end(var, n, built::TOL).unwrap();
            assert_eq!(stored.to_bits(), b.to_bits(), "{var} n = {n}");
            assert_eq!(interval_end(var, n, TOL).unwrap().to_bits(), b.to_bits());
        }
        // Outside the key: searched at run time.
        assert!(built::stored_end(var, built::N_MAX + 1, built::TOL).is_none());
        assert!(built::stored_end(var, 10, 0.02000000001).is_none());
    }
}

/// The stored key is the configuration's default: the default design reads the table.
#[test]
fn stored_interval_ends_are_the_defaults() {
    let cfg = crate::device::config::Config::default();
    assert_eq!(cfg.tol.to_bits(), built::TOL.to_bits());
    assert_eq!(cfg.n_max, built::N_MAX);
}

/// The search as it was before its predicate stopped at the first point above the
/// tolerance: the full `max_rel_err` of every probed interval. The early stop must not
/// change a single bit of `b(n)`, for stored and searched tolerances alike.
#[test]
fn early_stopping_search_equals_the_full_one() {
    // The same scan and bisection on the full error measure (no early stop).
    let full_search = |var: Variable, n: u32, tol: f64| {
        chebyshev::search_end(var, n, |b| {
            max_rel_err(var, n, &chebyshev_fit(var, n, b), b) <= tol
        })
        .unwrap()
    };
    for var in Variable::ALL {
        for tol in [0.02, 0.005, 0.1] {
            for n in (1..=1000).step_by(37).chain([2, 3, 999, 1000]) {
                let want = full_search(var, n, tol);
                let got = chebyshev::search_interval_end(var, n, tol).unwrap();
                assert_eq!(got.to_bits(), want.to_bits(), "{var} n = {n} tol = {tol}");
            }
        }
    }
}
