use super::*;
use crate::device::config::{ArgMode, Unit};
use crate::models::fast::Kernel;
use rand::{Rng, SeedableRng};

fn model(cfg: Config) -> Model {
    Model::new(&cfg).unwrap()
}

/// Random in-range rows of port codes (every code of each port's format, `in_exp` over the
/// whole port, so out-of-range exponents too).
fn rows(m: &Model, k: usize, seed: u64) -> Vec<i64> {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let p = m.ports().len();
    (0..k * p)
        .map(|i| m.port_format(i % p).from_bits(rng.next_u64()))
        .collect()
}

fn configs() -> Vec<Config> {
    vec![
        Config::default(),
        Config {
            model: FrontEnd::Phong,
            arg: ArgMode::Cosine,
            n_max: 300,
            ..Config::default()
        },
        Config {
            arg: ArgMode::Core,
            ..Config::default()
        },
        Config {
            unit: Unit::Explog,
            ..Config::default()
        },
        Config {
            n_set: Some(vec![8, 32, 128, 512]),
            ..Config::default()
        },
        Config {
            target_mhz: Some(40.0),
            ..Config::default()
        },
    ]
}

/// Batches (kernel, and the flags path) give the reference model's code and flags
/// (`Design::eval`, the specification) row for row, past a chunk boundary.
#[test]
fn rows_agree_with_the_reference_model() {
    for cfg in configs() {
        let m = model(cfg);
        let k = CHUNK + 37;
        let codes = rows(&m, k, 3);
        let (mut out, mut out2, mut flags) = (vec![0u16; k], vec![0u16; k], vec![0u8; k]);
        m.eval_rows(&codes, &mut out, None).unwrap();
        m.eval_rows(&codes, &mut out2, Some(&mut flags)).unwrap();
        for kernel in Kernel::CONCRETE.into_iter().filter(|k| k.available()) {
            let mut other = vec![0u16; k];
            let mk = m.clone().with_kernel(kernel).unwrap();
            mk.eval_rows(&codes, &mut other, None).unwrap();
            assert_eq!(other, out, "kernel {kernel}");
        }
        let mut gold = vec![0u16; k];
        m.golden_rows(&codes, &mut gold).unwrap();
        for (i, row) in codes.chunks_exact(m.ports().len()).enumerate() {
            let t = m.design().eval(&m.input(row).unwrap());
            assert_eq!(
                (out[i] as i64, out2[i] as i64, flags[i]),
                (t.out, t.out, t.flags),
                "row {i}"
            );
            assert_eq!(gold[i] as i64, t.out, "golden, row {i}");
            assert_eq!(m.eval_row(row).unwrap().out, t.out);
        }
    }
}

/// The RTL-order entry point reads the ports its mode has, by name.
#[test]
fn rtl_ports_pick_the_modes_ports() {
    let m = model(Config {
        model: FrontEnd::Phong,
        ..Config::default()
    });
    let row = rows(&m, 1, 9);
    let mut all = [0i64; 14];
    for (name, &c) in m.ports().iter().zip(&row) {
        all[RTL_PORTS.iter().position(|p| p == name).unwrap()] = c;
    }
    all[3] = 123_456_789; // in_h_x: phong has no H port, so it is not read
    assert_eq!(m.input_rtl(&all).unwrap(), m.input(&row).unwrap());
}

/// A code the port cannot carry, or a row of the wrong length, is an error naming it.
#[test]
fn bad_rows_are_errors() {
    let m = model(Config::default());
    let mut row = rows(&m, 1, 1);
    row[4] = 1 << 19; // sQ1.18 holds -2^19 ..= 2^19 - 1
    let e = m.eval_row(&row).unwrap_err().to_string();
    assert!(
        e.contains("in_h_y = 524288 is outside its format sQ1.18"),
        "{e}"
    );
    row[4] = 0;
    row[6] = 1024; // in_exp is 10 bits
    let e = m.eval_row(&row).unwrap_err().to_string();
    assert!(e.contains("in_exp = 1024"), "{e}");
    let e = m.eval_row(&row[..5]).unwrap_err().to_string();
    assert!(e.contains("a row holds 5 codes, expected 7"), "{e}");
    let mut out = vec![0u16; 2];
    let e = m.eval_rows(&row, &mut out, None).unwrap_err().to_string();
    assert!(e.contains("7 codes for 2 rows of 7"), "{e}");
}

/// A bad code in a batch is the error of its row, wherever it lies (in a block the kernel
/// runs, or in the tail): the rows before it get the reference's codes, nothing after it
/// is written, on every kernel the CPU has.
#[test]
fn a_bad_row_in_a_batch_stops_the_batch_there() {
    for cfg in [
        Config::default(),
        Config {
            model: FrontEnd::Phong,
            unit: Unit::Explog,
            ..Config::default()
        },
        Config {
            arg: ArgMode::Core,
            ..Config::default()
        },
    ] {
        let m = model(cfg);
        let (k, p) = (300, m.ports().len());
        let good = rows(&m, k, 5);
        let f = m.port_format(0);
        for kernel in Kernel::CONCRETE.into_iter().filter(|k| k.available()) {
            let mk = m.clone().with_kernel(kernel).unwrap();
            for (row, col, code) in [
                (5, 0, f.max_raw() + 1),
                (130, p - 2, f.min_raw() - 1),
                (200, p - 1, 1 << m.design().w_n()),
                (201, p - 1, -1),
                (290, 0, i64::MIN),
            ] {
                let mut codes = good.clone();
                codes[row * p + col] = code;
                let mut out = vec![u16::MAX; k];
                let e = mk.eval_rows(&codes, &mut out, None).unwrap_err();
                let want = m.input(&codes[row * p..(row + 1) * p]).unwrap_err();
                assert_eq!(e.to_string(), want.to_string(), "{kernel} row {row}");
                assert!(
                    e.to_string().contains(&format!("= {code} is outside")),
                    "{e}"
                );
                for (i, r) in codes.chunks_exact(p).take(row).enumerate() {
                    let t = m.design().eval(&m.input(r).unwrap());
                    assert_eq!(out[i] as i64, t.out, "{kernel}: row {i} before {row}");
                }
                assert!(out[row..].iter().all(|&o| o == u16::MAX), "{kernel} {row}");
            }
        }
    }
}

/// Quantisation rounds half to even at 2^-18 and saturates, as an independent formula
/// says; values the CLI's `--inputs` refuses are refused with its words.
#[test]
fn quantise_rounds_half_even_and_checks_like_the_cli() {
    let m = model(Config::default());
    let lsb = (-18f64).exp2();
    let n = [0.5 * lsb, 1.5 * lsb, -2.5 * lsb, 1.999_999_99, -2.0, 0.25];
    let h = [0.3, -0.7, 1.0, 0.0, 0.1, -0.1];
    let mut out = vec![0i64; 14];
    m.quantise(&[&n, &h], None, &[7, 1000], &mut out).unwrap();
    let max = (1 << 19) - 1;
    assert_eq!(&out[..3], &[0, 2, -2]);
    assert_eq!(&out[7..10], &[max, -(1 << 19), 65536]);
    assert_eq!(out[6], 7);
    assert_eq!(out[13], 1000);
    assert_eq!(out[3], (0.3f64 * 262144.0).round() as i64);
    let bad = [2.5, 0.0, 0.0, 0.0, 0.0, 0.0];
    let e = m
        .quantise(&[&bad, &h], None, &[7, 8], &mut out)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("row 0, column `nx`: `2.5` is outside [-2, 2)"),
        "{e}"
    );
    let e = m
        .quantise(&[&n, &h], None, &[7, 1001], &mut out)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("row 1, column `n`: `1001` is outside 1..=1000"),
        "{e}"
    );
}

/// A vector set's manifest gives its configuration back, and `params()` is the set's
/// params.vh (`vectors/`, written by `chebrdf export`) but the line counts.
#[test]
fn manifest_and_params_match_the_committed_vector_set() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("vectors");
    let m = Model::from_json_file(&root.join("manifest.json")).unwrap();
    let text = std::fs::read_to_string(root.join("params.vh")).unwrap();
    let want: Vec<(String, i64)> = text
        .lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            (w.next()? == "localparam").then_some(())?;
            let name = w.nth(1)?.to_string();
            let v = w.nth(1)?.trim_end_matches(';').parse().ok()?;
            Some((name, v))
        })
        .filter(|(n, _)| !matches!(n.as_str(), "CYCLES" | "SAMPLES" | "OUTPUTS"))
        .collect();
    assert!(want.len() > 50);
    assert_eq!(m.params(), want);
    assert_eq!(m.latency(), 5);
    let e = Model::config_from_json("{\"w_xx\": 3}", Path::new("c.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("config file c.json: unknown field `w_xx`"),
        "{e}"
    );
}
