//! Phong with the light behind the surface (issue 22 item 6, docs/design.md section 4): the
//! specular term is 0 when `L . N <= 0`, whatever `V . R` is. The expectations are made by
//! hand here, not by the program: a light behind the surface with the viewer on the mirror
//! vector (`V = R`, where the old device gave full scale) must give 0 in every model, the
//! kernels, the port-level models, the interop model and the RTL (Icarus and Verilator); a
//! light just above the horizon with `V = R` (ideal exactly 1) must give (nearly) full scale.
//! On random Phong workloads (about 5 % of them lit from behind) the kernels agree with the
//! reference and every sample whose light is clearly behind gives 0. A missing simulator
//! fails the RTL test, it does not skip it.

mod common;

use chebrdf::device::config::{ArgMode, Config, FrontEnd, Micro, Unit};
use chebrdf::device::datapath::{Input, flag};
use chebrdf::device::design::Design;
use chebrdf::inputs::workload::{Generator, Sample, Workload};
use chebrdf::interop::Model;
use chebrdf::models::cycle::{Driver, Traffic};
use chebrdf::models::fast::{Fast, FastPipe, Kernel, TimingPipe};
use chebrdf::models::traffic::Order;
use chebrdf::models::{golden, ideal};
use common::cosim::{build_and_pass_both, check_traffic};

fn norm(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / l)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// What a hand-made sample must give.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Want {
    /// The light behind the surface: exactly 0.
    Zero,
    /// The light above the horizon and `V = R`: ideal 1, so (nearly) full scale.
    Full,
}

/// The hand-made set: four normals, lights at `L . N = c` for `c` behind (down to -1) and
/// just above the horizon, the viewer on the mirror vector `R = 2 c N - L` (a unit vector:
/// `V . R = 1`) or a milliradian off it, exponents 1 to 1000. Also `L . N = 0` exactly
/// (axis-aligned, so the rounded `ln` is exactly 0 too), with `V = R = -L`.
fn hand_set() -> Vec<(Sample, Want)> {
    let normals = [
        [0.0, 0.0, 1.0],
        norm([1.0, 1.0, 1.0]),
        norm([0.3, -0.5, 0.8]),
        norm([-0.7, 0.1, 0.2]),
    ];
    let mut out = Vec::new();
    for (i, &n) in normals.iter().enumerate() {
        let t = norm(cross(n, norm([0.2, 0.9, -0.4 + i as f64 * 0.1])));
        let b = cross(n, t);
        for (c, want) in [
            (-1.0, Want::Zero),
            (-0.9, Want::Zero),
            (-0.5, Want::Zero),
            (-0.1, Want::Zero),
            (-0.02, Want::Zero),
            (0.02, Want::Full),
            (0.05, Want::Full),
            (0.3, Want::Full),
        ] {
            let s: f64 = (1.0f64 - c * c).max(0.0).sqrt();
            let l = norm(std::array::from_fn(|k| c * n[k] + s * t[k]));
            let ln = dot(l, n);
            let r = norm(std::array::from_fn(|k| 2.0 * ln * n[k] - l[k]));
            // A milliradian off R, toward the binormal.
            let off = norm(std::array::from_fn(|k| r[k] + 1e-3 * b[k]));
            for exp in [1, 8, 100, 1000] {
                out.push((Sample::Phong { n, l, v: r, exp }, want));
                if want == Want::Zero {
                    out.push((Sample::Phong { n, l, v: off, exp }, want));
                }
            }
        }
    }
    for exp in [1, 1000] {
        let (z, x) = ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        out.push((
            Sample::Phong {
                n: z,
                l: x,
                v: [-1.0, 0.0, 0.0],
                exp,
            },
            Want::Zero,
        ));
    }
    out
}

/// The configurations: the paper unit in both argument modes and both micro-architectures,
/// pipelined, and the explog unit (default and pipelined).
fn configs() -> Vec<(&'static str, Config)> {
    let phong = Config {
        model: FrontEnd::Phong,
        ..Config::default()
    };
    let explog = Config {
        unit: Unit::Explog,
        ..phong.clone()
    };
    vec![
        ("paper angle", phong.clone()),
        (
            "paper cosine shared",
            Config {
                arg: ArgMode::Cosine,
                micro: Micro::Shared,
                ..phong.clone()
            },
        ),
        (
            "paper angle 40 MHz",
            Config {
                target_mhz: Some(40.0),
                ..phong.clone()
            },
        ),
        ("explog", explog.clone()),
        (
            "explog 50 MHz",
            Config {
                target_mhz: Some(50.0),
                ..explog
            },
        ),
    ]
}

fn kernels() -> Vec<Kernel> {
    Kernel::CONCRETE
        .into_iter()
        .filter(|k| k.available())
        .collect()
}

/// The lowest output a `Full` sample may give: the explog unit is certified within 1 LSB
/// (docs/design.md section 8c), the paper unit's quadratic within a few percent at its peak.
fn full_floor(d: &Design) -> i64 {
    let full = d.fmt.full_scale();
    match d.cfg.unit {
        Unit::Explog => (full - 3.0) as i64,
        Unit::Paper => (0.9 * full) as i64,
    }
}

/// Every port-level model on `ins` at full throughput, then drained: the outputs in order.
fn port_outputs(d: &Design, ins: &[Input]) -> [Vec<i64>; 2] {
    let mut fp = FastPipe::new(d);
    let mut tp = TimingPipe::new(d, Fast::new(d));
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut i = 0;
    let mut cycle = 0;
    while a.len() < ins.len() || b.len() < ins.len() {
        let inp = ins.get(i).copied().unwrap_or_default();
        let valid = i < ins.len() && fp.in_ready();
        let reset = cycle < 2;
        let o1 = fp.step(reset, true, valid && !reset, &inp);
        let o2 = tp.step(reset, true, valid && !reset, &inp);
        assert_eq!(o1.in_ready, o2.in_ready);
        if o1.out_valid {
            a.push(o1.out);
        }
        if o2.out_valid {
            b.push(o2.out);
        }
        if valid && !reset && o1.in_ready {
            i += 1;
        }
        cycle += 1;
        assert!(cycle < 100 * (ins.len() + 50), "the pipeline stalled");
    }
    [a, b]
}

#[test]
fn every_model_gives_0_behind_the_surface_and_not_above_it() {
    let set = hand_set();
    for (name, cfg) in configs() {
        let d = Design::new(&cfg).unwrap();
        let fast = Fast::new(&d);
        let ins: Vec<Input> = set.iter().map(|(s, _)| d.quantize_input(s)).collect();
        let floor = full_floor(&d);
        // The reference bit-true model, the float golden model, the one-sample fast path.
        for ((s, want), inp) in set.iter().zip(&ins) {
            let t = d.eval(inp);
            let behind = t.flags & flag::LIGHT_BEHIND != 0;
            match want {
                Want::Zero => {
                    assert_eq!(t.out, 0, "{name}: {s:?}");
                    assert!(behind && t.flags & flag::BACK != 0, "{name}: flags {s:?}");
                    assert_eq!(t.d, 0, "{name}: d of {s:?}");
                    assert_eq!(ideal::ideal(s), 0.0, "{name}: ideal of {s:?}");
                }
                Want::Full => {
                    assert!(t.out >= floor, "{name}: {s:?} gives {}", t.out);
                    assert!(!behind, "{name}: {s:?}");
                    assert!(
                        (ideal::ideal(s) - 1.0).abs() < 1e-9,
                        "{name}: ideal of {s:?}"
                    );
                }
            }
            assert_eq!(golden::eval(&d, inp), t.out, "{name}: golden on {s:?}");
            let f = fast.eval(inp);
            assert_eq!((f.out, f.flags), (t.out, t.flags), "{name}: fast on {s:?}");
        }
        let reference: Vec<i64> = ins.iter().map(|i| d.eval(i).out).collect();
        // Every batch kernel this CPU has (scalar, AVX2, AVX-512: the same generic code).
        for k in kernels() {
            let mut out = vec![0u16; ins.len()];
            fast.clone()
                .with_kernel(k)
                .unwrap()
                .eval_codes(&ins, &mut out);
            let out: Vec<i64> = out.into_iter().map(i64::from).collect();
            assert_eq!(out, reference, "{name}: kernel {k:?}");
        }
        // The port-level models, and the reference pipeline against the hand expectation
        // (0 behind; the bit-true code above the horizon).
        for (which, got) in ["FastPipe", "TimingPipe"]
            .iter()
            .zip(port_outputs(&d, &ins))
        {
            assert_eq!(got, reference, "{name}: {which}");
        }
        let feed = set
            .iter()
            .zip(&ins)
            .zip(&reference)
            .map(|(((_, w), &i), &r)| (i, if *w == Want::Zero { 0 } else { r }));
        let traffic = Traffic {
            p_ce: 0.7,
            p_valid: 0.8,
            reset_cycles: 2,
            mid_reset_at: None,
            seed: 9,
            order: Order::Vectors,
        };
        let mut drv = Driver::new(&d, feed, traffic);
        for _ in drv.by_ref() {}
        assert_eq!(
            (drv.check().mismatches, drv.check().compared),
            (0, set.len() as u64),
            "{name}: cycle-accurate pipeline"
        );
        // The interop model (what the Python and C bindings wrap), from the float vectors.
        let m = Model::new(&cfg).unwrap();
        let k = set.len();
        let arrays: Vec<Vec<f64>> = (0..3)
            .map(|j| {
                set.iter()
                    .flat_map(|(s, _)| match s {
                        Sample::Phong { n, l, v, .. } => [n, l, v][j].to_vec(),
                        _ => unreachable!(),
                    })
                    .collect()
            })
            .collect();
        let vecs: Vec<&[f64]> = arrays.iter().map(|a| a.as_slice()).collect();
        let exps: Vec<i64> = set.iter().map(|(s, _)| s.exp() as i64).collect();
        let mut rows = vec![0i64; k * m.ports().len()];
        m.quantise(&vecs, None, &exps, &mut rows).unwrap();
        let (mut out, mut fl) = (vec![0u16; k], vec![0u8; k]);
        m.eval_rows(&rows, &mut out, Some(&mut fl)).unwrap();
        // Without flags the rows run on the batch kernel instead.
        let mut batch = vec![0u16; k];
        m.eval_rows(&rows, &mut batch, None).unwrap();
        assert_eq!(batch, out, "{name}: interop batch rows");
        for (i, (s, want)) in set.iter().enumerate() {
            assert_eq!(out[i] as i64, reference[i], "{name}: interop on {s:?}");
            assert_eq!(
                fl[i] & flag::LIGHT_BEHIND != 0,
                *want == Want::Zero,
                "{name}: interop flags on {s:?}"
            );
        }
    }
}

/// Random Phong workloads, which keep about 5 % of their lights behind the surface: every
/// kernel equals the reference, and every sample whose exact `L . N` is clearly negative
/// (past any rounding) gives 0 and is flagged.
#[test]
fn random_phong_workloads_with_lights_behind() {
    for (name, cfg) in configs() {
        let d = Design::new(&cfg).unwrap();
        for seed in [1, 2] {
            let samples: Vec<Sample> =
                Generator::new(Workload::Random, FrontEnd::Phong, cfg.arg, cfg.n_max, seed)
                    .take(40_000)
                    .collect();
            let ins: Vec<Input> = samples.iter().map(|s| d.quantize_input(s)).collect();
            let toks: Vec<_> = ins.iter().map(|i| d.eval(i)).collect();
            let mut behind = 0;
            for (s, t) in samples.iter().zip(&toks) {
                let Sample::Phong { n, l, .. } = s else {
                    unreachable!()
                };
                let c = ideal::light_cos(n, l).unwrap();
                if c < -1e-4 {
                    behind += 1;
                    assert_eq!(t.out, 0, "{name}: {s:?}");
                    assert!(t.flags & flag::LIGHT_BEHIND != 0);
                } else if c > 1e-4 {
                    assert!(t.flags & flag::LIGHT_BEHIND == 0, "{name}: {s:?}");
                }
            }
            assert!(
                behind > samples.len() / 40,
                "{name}: only {behind} lights behind"
            );
            let reference: Vec<i64> = toks.iter().map(|t| t.out).collect();
            for k in kernels() {
                let mut out = vec![0u16; ins.len()];
                Fast::new(&d)
                    .with_kernel(k)
                    .unwrap()
                    .eval_codes(&ins, &mut out);
                let out: Vec<i64> = out.into_iter().map(i64::from).collect();
                assert_eq!(out, reference, "{name}: kernel {k:?}, seed {seed}");
            }
        }
    }
}

/// The hand-made set through the RTL, in Icarus and in Verilator: the set's expected
/// outputs are the models' (checked above against the hand expectation), and both
/// simulators must reproduce them cycle by cycle.
#[test]
fn rtl_gives_0_behind_the_surface() {
    let t = tempfile::tempdir().unwrap();
    let csv = t.path().join("behind.csv");
    let mut text = String::from("nx,ny,nz,lx,ly,lz,vx,vy,vz,n\n");
    for (s, _) in hand_set() {
        let Sample::Phong { n, l, v, exp } = s else {
            unreachable!()
        };
        for c in n.iter().chain(&l).chain(&v) {
            text += &format!("{c},");
        }
        text += &format!("{exp}\n");
    }
    std::fs::write(&csv, text).unwrap();
    for (name, args) in [
        ("paper-angle", &["--model", "phong"][..]),
        (
            "paper-cosine-shared",
            &["--model", "phong", "--arg", "cosine", "--micro", "shared"][..],
        ),
        (
            "explog-50mhz",
            &["--model", "phong", "--unit", "explog", "--target-mhz", "50"][..],
        ),
    ] {
        let dir = t.path().join(name);
        let mut all = args.to_vec();
        all.extend(["--inputs", csv.to_str().unwrap()]);
        let m = common::cosim::export(&dir, "1000", &all);
        check_traffic(&m);
        build_and_pass_both(name, &dir, &m);
    }
}
