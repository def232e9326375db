//! The certified bound (`runs::certify`, docs/design.md section 8c) is sound: no input from
//! the project's workloads (random, hard cases) nor from dense angle grids built here, apart
//! from any generator of the crate (exact rotations of random unit vectors, over the whole
//! highlight of each exponent, and near-worst-case orientations), exceeds the bound of its
//! exponent; and a narrower input raises the bound.

use chebrdf::device::config::{Config, DotForm, FrontEnd, Unit};
use chebrdf::device::design::Design;
use chebrdf::inputs::workload::{Generator, Sample, Workload};
use chebrdf::models::fast::Fast;
use chebrdf::models::ideal;
use chebrdf::runs::certify::{Certificate, CertifyOptions, certify};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn uni(rng: &mut impl Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn norm(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / l)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn random_unit(rng: &mut impl Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = std::array::from_fn(|_| 2.0 * uni(rng) - 1.0);
        let l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if l2 > 0.01 && l2 <= 1.0 {
            return norm(v);
        }
    }
}

/// Near `(+-1, +-1, +-1)/sqrt3`, where the rounding errors of three components add most.
fn diagonal_unit(rng: &mut impl Rng) -> [f64; 3] {
    let s: [f64; 3] = std::array::from_fn(|_| if uni(rng) < 0.5 { -1.0 } else { 1.0 });
    norm(std::array::from_fn(|i| {
        s[i] * (1.0 + 1e-3 * (uni(rng) - 0.5))
    }))
}

/// `a` turned by `angle` toward a random direction perpendicular to it.
fn at_angle(rng: &mut impl Rng, a: [f64; 3], angle: f64) -> [f64; 3] {
    let p = norm(cross(a, random_unit(rng)));
    let (s, c) = angle.sin_cos();
    norm(std::array::from_fn(|i| c * a[i] + s * p[i]))
}

/// The angle at which `cos^n` falls to `frac` LSB of full scale (the highlight's end).
fn highlight_end(n: u32, full: f64, frac: f64) -> f64 {
    (frac / full).powf(1.0 / n as f64).acos()
}

/// Samples over the whole highlight of each exponent: `per_n` angles evenly spread on
/// `[0, 1.05 * end]`, each with a random (or near-diagonal) orientation.
fn angle_grid(model: FrontEnd, ns: &[u32], per_n: usize, full: f64, seed: u64) -> Vec<Sample> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut out = Vec::new();
    for &n in ns {
        let end = 1.05 * highlight_end(n, full, 0.5);
        for i in 0..per_n {
            let g = end * i as f64 / (per_n - 1) as f64;
            let diag = i % 3 == 0;
            let base = |rng: &mut Xoshiro256PlusPlus| {
                if diag {
                    diagonal_unit(rng)
                } else {
                    random_unit(rng)
                }
            };
            out.push(match model {
                FrontEnd::Blinn => {
                    let nv = base(&mut rng);
                    Sample::Blinn {
                        n: nv,
                        h: at_angle(&mut rng, nv, g),
                        exp: n,
                    }
                }
                FrontEnd::Phong => {
                    let nv = base(&mut rng);
                    // Light at up to 80 degrees from the normal (near-normal incidence on
                    // every third sample, the front end's worst case).
                    let th = if diag {
                        1e-3 * uni(&mut rng)
                    } else {
                        1.4 * uni(&mut rng)
                    };
                    let l = at_angle(&mut rng, nv, th);
                    let ln: f64 = (0..3).map(|k| l[k] * nv[k]).sum();
                    let r = norm(std::array::from_fn(|k| 2.0 * ln * nv[k] - l[k]));
                    Sample::Phong {
                        n: nv,
                        l,
                        v: at_angle(&mut rng, r, g),
                        exp: n,
                    }
                }
            });
        }
    }
    out
}

fn is_unit(v: &[f64; 3]) -> bool {
    ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - 1.0).abs() < 1e-12
}

/// Inside the certificate's domain: unit vectors (the hard cases also hold zero and
/// not-quite-unit vectors, which the bound does not cover), an exponent of the table, and
/// in phong a light outside the terminator band `|L.N| <= e_ln` (section 8c).
fn in_domain(s: &Sample, n_max: u32, e_ln: Option<f64>) -> bool {
    let n = s.exp();
    (1..=n_max).contains(&n)
        && match s {
            Sample::Blinn { n, h, .. } => is_unit(n) && is_unit(h),
            Sample::Phong { n, l, v, .. } => {
                is_unit(n)
                    && is_unit(l)
                    && is_unit(v)
                    && (0..3).map(|k| l[k] * n[k]).sum::<f64>().abs() > e_ln.unwrap()
            }
            Sample::Core { .. } => false,
        }
}

/// Every sample within its exponent's bound; returns the largest error seen.
fn assert_within(d: &Design, c: &Certificate, samples: &[Sample], what: &str) -> f64 {
    let fast = Fast::new(d);
    let inputs: Vec<_> = samples.iter().map(|s| d.quantize_input(s)).collect();
    let mut out = vec![0u16; inputs.len()];
    fast.eval_codes(&inputs, &mut out);
    let full = d.fmt.full_scale();
    let mut worst = 0f64;
    for (s, &o) in samples.iter().zip(&out) {
        let n = s.exp();
        let bound = c.per_n[(n - 1) as usize].certified_max_err_lsb;
        let e = (o as f64 - ideal::ideal(s) * full).abs();
        assert!(
            e <= bound,
            "{what}: sample {s:?} errs {e} LSB, past its bound {bound} (n = {n})"
        );
        worst = worst.max(e);
    }
    worst
}

const NS: [u32; 14] = [1, 2, 3, 7, 10, 31, 64, 100, 255, 500, 661, 940, 998, 1000];

/// The project's random and hard workloads (1 M and its hard list) and the grids above.
fn check(cfg: Config, what: &str) -> Certificate {
    let d = Design::new(&cfg).unwrap();
    let c = certify(&d, &CertifyOptions::default()).unwrap();
    assert_eq!(c.per_n.len(), d.cfg.n_max as usize);
    assert!(c.certified_max_err_lsb <= c.datapath_max_err_lsb + c.input_rounding_lsb);
    assert!(c.certified_max_err_lsb >= c.datapath_max_err_lsb);
    let n_max = d.cfg.n_max;
    let mut samples: Vec<Sample> = Generator::new(Workload::Random, cfg.model, cfg.arg, n_max, 11)
        .take(1_000_000)
        .filter(|s| in_domain(s, n_max, c.front.e_ln))
        .collect();
    samples.extend(
        Generator::new(Workload::Hard, cfg.model, cfg.arg, n_max, 0)
            .take(20_000)
            .filter(|s| in_domain(s, n_max, c.front.e_ln)),
    );
    let seen_w = assert_within(&d, &c, &samples, &format!("{what}, workloads"));
    let grid = angle_grid(cfg.model, &NS, 40_000, d.fmt.full_scale(), 5);
    let seen_g = assert_within(&d, &c, &grid, &format!("{what}, angle grid"));
    eprintln!(
        "{what}: certified {:.3}, seen {seen_w:.3} (workloads) {seen_g:.3} (grid)",
        c.certified_max_err_lsb
    );
    c
}

#[test]
fn paper_default_is_within_its_certificate() {
    let c = check(Config::default(), "paper default");
    // The paper's quadratic is cut where cos^n is still about 0.23 of full scale.
    assert!(c.certified_max_err_lsb > 55.0 && c.certified_max_err_lsb < 65.0);
}

fn explog(model: FrontEnd) -> Config {
    Config {
        unit: Unit::Explog,
        model,
        ..Config::default()
    }
}

#[test]
fn explog_blinn_default_is_within_its_certificate() {
    let c = check(explog(FrontEnd::Blinn), "explog blinn");
    assert!(
        c.certified_max_err_lsb <= 1.0,
        "{}",
        c.certified_max_err_lsb
    );
}

/// The distance form (`dot_form = distance`, 1 - |N - H|^2 / 2) at a narrow input: every
/// workload and grid sample within its certificate, and its input-rounding part a small
/// fraction of the product form's at the same widths (the rounding no longer moves d by
/// 2 sqrt3 h at the peak), so the bound can fall below the product's.
#[test]
fn explog_distance_form_is_within_its_certificate() {
    let cfg = |form| Config {
        w_in: Some(14),
        w_d: Some(20),
        log_frac: Some(18),
        p_frac: Some(12),
        exp_frac: Some(10),
        dot_form: form,
        ..explog(FrontEnd::Blinn)
    };
    let c = check(cfg(DotForm::Distance), "explog distance w_in 14");
    let d = Design::new(&cfg(DotForm::Product)).unwrap();
    let p = certify(&d, &CertifyOptions::default()).unwrap();
    assert!(
        c.input_rounding_lsb < 0.2 * p.input_rounding_lsb,
        "distance {} against product {}",
        c.input_rounding_lsb,
        p.input_rounding_lsb
    );
    assert!(c.certified_max_err_lsb < p.certified_max_err_lsb);
}

#[test]
fn explog_phong_default_is_within_its_certificate() {
    let c = check(explog(FrontEnd::Phong), "explog phong");
    assert!(
        c.certified_max_err_lsb <= 1.0,
        "{}",
        c.certified_max_err_lsb
    );
}

#[test]
fn explog_10_bit_is_within_its_certificate() {
    let c = check(
        Config {
            w_out: 10,
            w_in: Some(25),
            w_d: Some(26),
            log_frac: Some(23),
            p_frac: Some(14),
            exp_frac: Some(14),
            ..explog(FrontEnd::Blinn)
        },
        "explog 10-bit",
    );
    assert!(
        c.certified_max_err_lsb <= 1.0,
        "{}",
        c.certified_max_err_lsb
    );
}

/// Pipeline registers do not change a single output (tests/fast.rs): the pipelined unit's
/// certificate is the uncut one's, and holds on the samples.
#[test]
fn pipelined_explog_is_within_its_certificate() {
    let cut = check(
        Config {
            target_mhz: Some(50.0),
            ..explog(FrontEnd::Blinn)
        },
        "explog at 50 MHz",
    );
    let d = Design::new(&explog(FrontEnd::Blinn)).unwrap();
    let uncut = certify(&d, &CertifyOptions::default()).unwrap();
    assert_eq!(cut.certified_max_err_lsb, uncut.certified_max_err_lsb);
}

/// The explog walk finds each exponent's runs by binary search where the composition is
/// proven monotone; walking every code gives the same certificate, figure for figure.
#[test]
fn binary_search_walk_equals_the_code_by_code_walk() {
    for model in [FrontEnd::Blinn, FrontEnd::Phong] {
        let d = Design::new(&Config {
            n_max: 300,
            w_in: Some(16),
            w_d: Some(17),
            ..explog(model)
        })
        .unwrap();
        let fast = certify(&d, &CertifyOptions::default()).unwrap();
        let slow = certify(
            &d,
            &CertifyOptions {
                code_by_code: true,
                ..CertifyOptions::default()
            },
        )
        .unwrap();
        assert_eq!(fast.certified_max_err_lsb, slow.certified_max_err_lsb);
        assert_eq!(fast.datapath_max_err_lsb, slow.datapath_max_err_lsb);
        assert_eq!(fast.at, slow.at);
        assert_eq!(fast.correctly_rounded.exact, slow.correctly_rounded.exact);
        assert_eq!(fast.correctly_rounded.pairs, slow.correctly_rounded.pairs);
        for (a, b) in fast.per_n.iter().zip(&slow.per_n) {
            assert_eq!(
                a.certified_max_err_lsb, b.certified_max_err_lsb,
                "n {}",
                a.n
            );
        }
    }
}

/// Narrower inputs: the front end's bound and the certified bound both grow, and the
/// samples still stay within it.
#[test]
fn a_narrower_input_raises_the_bound() {
    let base = certify(
        &Design::new(&explog(FrontEnd::Blinn)).unwrap(),
        &CertifyOptions::default(),
    )
    .unwrap();
    let cfg = Config {
        w_in: Some(18),
        ..explog(FrontEnd::Blinn)
    };
    let narrow = check(cfg, "explog blinn w_in 18");
    assert!(narrow.front.e_in > 4.0 * base.front.e_in);
    assert!(narrow.certified_max_err_lsb > base.certified_max_err_lsb + 1.0);
}

/// A certificate over listed exponents (what `chebrdf design` judges a set by, and its
/// probe's lower bound) holds the whole certificate's rows for those n, bit for bit, and
/// its bound is their largest: each exponent's walk is its own.
#[test]
fn a_certificate_over_listed_exponents_is_the_whole_ones_rows() {
    let explog = Config {
        unit: Unit::Explog,
        n_max: 64,
        w_in: Some(14),
        w_d: Some(15),
        ..Config::default()
    };
    let paper = Config {
        n_max: 64,
        ..Config::default()
    };
    for cfg in [explog, paper] {
        let d = Design::new(&cfg).unwrap();
        let whole = certify(&d, &CertifyOptions::default()).unwrap();
        let listed = vec![3u32, 17, 40, 64];
        let part = certify(
            &d,
            &CertifyOptions {
                exponents: Some(listed.clone()),
                ..CertifyOptions::default()
            },
        )
        .unwrap();
        let ns: Vec<u32> = part.per_n.iter().map(|p| p.n).collect();
        assert_eq!(ns, listed, "{:?}", cfg.unit);
        let mut top = 0f64;
        for p in &part.per_n {
            let w = whole.per_n.iter().find(|w| w.n == p.n).unwrap();
            assert_eq!(
                p.certified_max_err_lsb, w.certified_max_err_lsb,
                "n {}",
                p.n
            );
            assert_eq!(p.datapath_max_err_lsb, w.datapath_max_err_lsb, "n {}", p.n);
            assert_eq!(p.at, w.at, "n {}", p.n);
            top = top.max(p.certified_max_err_lsb);
        }
        assert_eq!(part.certified_max_err_lsb, top);
        assert!(part.certified_max_err_lsb <= whole.certified_max_err_lsb);
        // An exponent the design does not serve is an error, not an empty certificate.
        assert!(
            certify(
                &d,
                &CertifyOptions {
                    exponents: Some(vec![65]),
                    ..CertifyOptions::default()
                },
            )
            .is_err()
        );
    }
}

/// Phong near the terminator, the viewer on the mirror vector (the ideal is 1 wherever the
/// light is lit): just outside the band `|L.N| <= e_ln` every sample is within its bound (lit:
/// near full scale; behind: exactly 0); inside it the rounded `ln` does flip the light's side
/// (some lit samples give 0), which is why the band is reported apart, with full scale as
/// its bound. A narrow `w_in` makes the band wide enough to aim at.
#[test]
fn phong_terminator_band_is_reported_apart_and_its_edges_hold() {
    for cfg in [
        Config {
            model: FrontEnd::Phong,
            w_in: Some(12),
            w_d: Some(14),
            ..Config::default()
        },
        Config {
            w_in: Some(12),
            w_d: Some(13),
            ..explog(FrontEnd::Phong)
        },
    ] {
        let d = Design::new(&cfg).unwrap();
        let c = certify(&d, &CertifyOptions::default()).unwrap();
        let e_ln = c.front.e_ln.unwrap();
        let band = c
            .terminator
            .as_ref()
            .expect("phong reports its terminator band");
        assert_eq!(band.e_ln, e_ln);
        assert_eq!(band.bound_lsb, d.fmt.full_scale());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
        let (mut edge, mut inside) = (Vec::new(), Vec::new());
        for i in 0..60_000 {
            let nv = if i % 2 == 0 {
                random_unit(&mut rng)
            } else {
                diagonal_unit(&mut rng)
            };
            // L at L.N = t: outside the band (1 to 3 e_ln either side) or inside it.
            let t = match i % 3 {
                0 => e_ln * (1.0 + 1e-6 + 2.0 * uni(&mut rng)),
                1 => -e_ln * (1.0 + 1e-6 + 2.0 * uni(&mut rng)),
                _ => e_ln * 0.5 * uni(&mut rng),
            };
            let p = norm(cross(nv, random_unit(&mut rng)));
            let s = (1.0 - t * t).sqrt();
            let l = norm(std::array::from_fn(|k| t * nv[k] + s * p[k]));
            let ln: f64 = (0..3).map(|k| l[k] * nv[k]).sum();
            let r = norm(std::array::from_fn(|k| 2.0 * ln * nv[k] - l[k]));
            let smp = Sample::Phong {
                n: nv,
                l,
                v: r,
                exp: [1, 10, 100, 1000][i % 4],
            };
            if ln.abs() > e_ln {
                edge.push(smp);
            } else {
                inside.push(smp);
            }
        }
        assert!(edge.len() > 30_000 && inside.len() > 15_000);
        assert!(edge.iter().all(|s| in_domain(s, d.cfg.n_max, Some(e_ln))));
        assert!(
            edge.iter()
                .all(|s| chebrdf::runs::certify::in_domain(&d, s))
        );
        assert!(
            inside
                .iter()
                .all(|s| chebrdf::runs::certify::in_terminator(&d, s))
        );
        let worst = assert_within(&d, &c, &edge, "the terminator band's edges");
        // Outside the band the rounded ln's sign is the exact one's (the bound e_ln itself,
        // which the bound above needs at every n, also at n = 1000 where w_in 12 allows
        // nearly full scale): lit samples are never culled, those behind always are.
        for s in &edge {
            let Sample::Phong { n, l, .. } = s else {
                unreachable!()
            };
            let ln: f64 = (0..3).map(|k| l[k] * n[k]).sum();
            let t = d.eval(&d.quantize_input(s));
            let culled = t.flags & chebrdf::device::datapath::flag::LIGHT_BEHIND != 0;
            assert_eq!(culled, ln < 0.0, "{s:?}: ln code {}", t.ln);
            if culled {
                assert_eq!(t.out, 0);
            }
        }
        eprintln!(
            "{}: e_ln {e_ln:.3e}, band edges seen {worst:.3}",
            d.cfg.unit
        );
        // Inside: lit in exact arithmetic (t > 0), culled by the rounded ln on some samples.
        let fast = Fast::new(&d);
        let culled = inside
            .iter()
            .filter(|s| {
                let t = d.eval(&d.quantize_input(s));
                ideal::ideal(s) > 0.99 && t.out == 0 && fast.eval(&d.quantize_input(s)).out == 0
            })
            .count();
        assert!(culled > 100, "{}: {culled} culled in the band", d.cfg.unit);
    }
}
