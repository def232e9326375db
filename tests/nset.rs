//! Units built for an exponent set (`--n-set`, issue 15): the ROM holds the set's words
//! addressed by a material index, `in_exp` is ceil(log2 k) bits wide. The set's vectors pass
//! the reference testbench in Icarus and Verilator (a missing simulator fails, not skips);
//! `sim` is bit-exact; an index past the set gives 0 and is counted; an `n` not in the set
//! in `--inputs` is an error naming the row; `--n-set auto` takes the inputs' distinct n;
//! `render --samples` writes rows that read back. The render tests need `../shared/data`
//! and skip only when it is absent.

use assert_cmd::Command;
use chebrdf::device::config::{ArgMode, Config, FrontEnd};
use chebrdf::device::design::Design;
use chebrdf::inputs::workload::parse_csv;
use chebrdf::rtl::cosim::{self, Simulator};
use chebrdf::runs::verify::paper;
use std::path::{Path, PathBuf};

fn chebrdf() -> Command {
    Command::cargo_bin("chebrdf").expect("the chebrdf binary is built")
}

fn run_ok(args: &[&str]) -> String {
    let out = chebrdf().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn run_err(args: &[&str]) -> String {
    let out = chebrdf().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let e = String::from_utf8(out.stderr).unwrap();
    assert!(e.starts_with("error:"), "{args:?}: {e}");
    e
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&run_ok(args)).unwrap()
}

/// Exports `args` and co-simulates the set in both simulators.
fn cosim_set(args: &[&str]) -> serde_json::Value {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    let mut a = vec!["export", "--out", dir.to_str().unwrap(), "--count", "10000"];
    a.extend_from_slice(args);
    run_ok(&a);
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    for sim in Simulator::ALL {
        let b = cosim::build(sim, &cosim::default_rtl_dir(), &dir, false)
            .unwrap_or_else(|e| panic!("{args:?}: {sim} build: {e}"));
        let v = b.run(&dir, None).unwrap_or_else(|e| panic!("{sim}: {e}"));
        assert!(
            v.pass,
            "{sim} {args:?}: {}\n{}",
            v.result_line,
            v.report.join("\n")
        );
        assert_eq!(v.mismatches, 0);
    }
    m
}

#[test]
fn set_vectors_pass_icarus_and_verilator_with_a_two_bit_in_exp() {
    let m = cosim_set(&["--n-set", "3,17,200,999"]);
    assert_eq!(m["widths"]["w_n"], 2);
    assert_eq!(m["config"]["n_set"], serde_json::json!([3, 17, 200, 999]));
    assert_eq!(m["n_set"][3]["index"], 3);
    assert_eq!(m["n_set"][3]["n"], 999);
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    run_ok(&[
        "export",
        "--out",
        dir.to_str().unwrap(),
        "--count",
        "100",
        "--n-set",
        "3,17,200,999",
    ]);
    let p = std::fs::read_to_string(dir.join("params.vh")).unwrap();
    assert!(p.contains("`define CHEBRDF_NSET"), "{p}");
    assert!(
        p.contains("localparam integer N_WORDS          =          4;"),
        "{p}"
    );
    assert!(
        p.contains("localparam integer N_SET_3          =        999;"),
        "{p}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("rom.hex"))
            .unwrap()
            .lines()
            .count(),
        4
    );
}

#[test]
fn set_vectors_pass_in_other_modes_and_with_an_index_past_the_set() {
    // k = 3: index 3 is past the set; the hard workload sends it (n = 0 there).
    let m = cosim_set(&["--n-set", "3,17,200", "--workload", "hard"]);
    assert_eq!(m["widths"]["w_n"], 2);
    cosim_set(&["--n-set", "5", "--arg", "core"]);
    cosim_set(&[
        "--n-set",
        "1,2,1000,64,7",
        "--model",
        "phong",
        "--arg",
        "cosine",
        "--micro",
        "shared",
    ]);
}

#[test]
fn sim_on_a_set_is_bit_exact_and_counts_an_index_past_the_set() {
    let r = json(&[
        "sim",
        "--n-set",
        "3,17,200,999",
        "--count",
        "20000",
        "--json",
    ]);
    assert_eq!(r["bit_exact"], true);
    assert_eq!(r["n_out_of_range"], 0);
    let r = json(&[
        "sim",
        "--n-set",
        "3,17,200",
        "--workload",
        "hard",
        "--count",
        "5000",
        "--json",
    ]);
    assert_eq!(r["bit_exact"], true);
    assert!(r["n_out_of_range"].as_u64().unwrap() > 0, "{r}");
    // The model itself: index k reads the zero word, output 0, flagged.
    let d = Design::new(&Config {
        n_set: Some(vec![3, 17, 200]),
        ..Config::default()
    })
    .unwrap();
    assert_eq!(d.w_n(), 2);
    assert_eq!(d.exp_code(200), 2);
    assert_eq!(d.exp_code(5), 3);
    let s = chebrdf::inputs::workload::Sample::Blinn {
        n: [0.0, 0.0, 1.0],
        h: [0.0, 0.0, 1.0],
        exp: 5,
    };
    let tok = d.eval(&d.quantize_input(&s));
    assert_eq!(tok.out, 0);
    assert_ne!(tok.flags & chebrdf::device::datapath::flag::N_BAD, 0);
    let ok = d.eval(&d.quantize_input(&s.with_exp(17)));
    assert_eq!(ok.out, 255);
    // The set's words are the full-range ROM's words for those n, where the formats agree.
    let full = Design::new(&Config::default()).unwrap();
    let set = Design::new(&Config {
        n_set: Some(vec![8, 32, 128, 512, 1000]),
        ..Config::default()
    })
    .unwrap();
    assert_eq!(paper(&set).fmt.ab, paper(&full).fmt.ab);
    for (i, n) in [8u32, 32, 128, 512, 1000].into_iter().enumerate() {
        assert_eq!(paper(&set).rom.read(i as u32), paper(&full).rom.read(n));
    }
}

fn write_inputs(dir: &Path, ns: &[u32]) -> PathBuf {
    let p = dir.join("in.csv");
    let mut s = String::from("nx,ny,nz,hx,hy,hz,n\n");
    for (i, n) in ns.iter().enumerate() {
        let a = 0.001 * i as f64;
        s += &format!("0,0,1,{},0,{},{n}\n", a.sin(), a.cos());
    }
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn inputs_map_n_to_the_index_and_auto_takes_their_distinct_n() {
    let t = tempfile::tempdir().unwrap();
    let p = write_inputs(t.path(), &[512, 8, 32, 8, 128, 512]);
    let ps = p.to_str().unwrap();
    let e = run_err(&["sim", "--inputs", ps, "--n-set", "8,32,128"]);
    assert!(
        e.contains("line 2") && e.contains("not in the n set 8,32,128"),
        "{e}"
    );
    let r = json(&["sim", "--inputs", ps, "--n-set", "auto", "--json"]);
    assert_eq!(r["bit_exact"], true);
    assert_eq!(r["samples"], 6);
    let s = run_ok(&["sim", "--inputs", ps, "--n-set", "auto"]);
    assert!(s.contains("n_set=8,32,128,512"), "{s}");
    // With --out-of-range-n an n outside the set is sent as index k and counted.
    let r = json(&[
        "sim",
        "--inputs",
        ps,
        "--n-set",
        "8,32,128",
        "--out-of-range-n",
        "--json",
    ]);
    assert_eq!(r["n_out_of_range"], 2);
    // ... unless the set fills the port.
    let e = run_err(&[
        "sim",
        "--inputs",
        ps,
        "--n-set",
        "8,32,128,1",
        "--out-of-range-n",
    ]);
    assert!(e.contains("fill every in_exp code"), "{e}");
    // Sweep and export take auto too.
    let out = t.path().join("v");
    run_ok(&[
        "export",
        "--inputs",
        ps,
        "--n-set",
        "auto",
        "--out",
        out.to_str().unwrap(),
    ]);
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["config"]["n_set"], serde_json::json!([8, 32, 128, 512]));
    let s = run_ok(&[
        "sweep",
        "--inputs",
        ps,
        "--n-set",
        "auto",
        "--param",
        "w_x=14,16",
        "--target-lsb",
        "1",
        "--against",
        "algorithm",
    ]);
    assert!(s.contains("cheapest point"), "{s}");
}

#[test]
fn bad_sets_are_clear_errors() {
    for (set, want) in [
        ("8,8", "given twice"),
        ("0,5", "outside 1..=1000"),
        ("", "empty"),
        ("abc", "`abc` is not an exponent"),
        ("4,2000", "outside 1..=1000"),
        ("auto", "--inputs"),
    ] {
        let e = run_err(&["sim", "--count", "10", "--n-set", set]);
        assert!(e.contains(want), "{set}: {e}");
    }
    let e = run_err(&["estimate", "--n-set", "auto"]);
    assert!(e.contains("--inputs"), "{e}");
    let e = run_err(&[
        "sim", "--unit", "explog", "--n-set", "8,32", "--count", "10",
    ]);
    assert!(e.contains("explog"), "{e}");
    // A set up to n_max = 4096.
    run_ok(&[
        "sim", "--n-max", "4096", "--n-set", "4096,1", "--count", "100",
    ]);
}

#[test]
fn the_config_file_takes_n_set_and_a_full_range_config_does_not_write_it() {
    let c = Config::default();
    assert!(!serde_json::to_string(&c).unwrap().contains("n_set"));
    let t = tempfile::tempdir().unwrap();
    let p = t.path().join("c.json");
    std::fs::write(&p, r#"{ "n_set": [8, 32, 128, 512] }"#).unwrap();
    let s = run_ok(&["sim", "--config", p.to_str().unwrap(), "--count", "100"]);
    assert!(s.contains("n_set=8,32,128,512"), "{s}");
    std::fs::write(&p, r#"{ "n_set": [8, 8] }"#).unwrap();
    let e = run_err(&["sim", "--config", p.to_str().unwrap(), "--count", "100"]);
    assert!(e.contains("given twice"), "{e}");
}

#[test]
fn the_estimate_puts_a_small_set_in_luts() {
    let set = Design::new(&Config {
        n_set: Some(vec![8, 32, 128, 512]),
        ..Config::default()
    })
    .unwrap();
    let full = Design::new(&Config::default()).unwrap();
    let es = chebrdf::models::estimate::estimate(&set, chebrdf::cost::Part::Hx8k);
    let ef = chebrdf::models::estimate::estimate(&full, chebrdf::cost::Part::Hx8k);
    assert_eq!(es.ice40.bram, 0);
    assert!(ef.ice40.bram > 0);
    assert!(es.ge < ef.ge);
}

fn data() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("skipped: {} is absent", d.display());
        None
    }
}

#[test]
fn render_samples_read_back_as_inputs() {
    let Some(data) = data() else { return };
    let t = tempfile::tempdir().unwrap();
    let csv = t.path().join("teapot.csv");
    let teapot = data.join("teapot.obj");
    run_ok(&[
        "render",
        "--scene",
        teapot.to_str().unwrap(),
        "--exponents",
        "8,32,128,512",
        "--size",
        "64",
        "--samples",
        csv.to_str().unwrap(),
        "--out",
        t.path().join("img").to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = parse_csv(&csv, &text, FrontEnd::Blinn, ArgMode::Angle, 1000).unwrap();
    assert!(rows.len() > 500, "{}", rows.len());
    let mut ns: Vec<u32> = rows.iter().map(|s| s.exp()).collect();
    ns.sort();
    ns.dedup();
    assert_eq!(ns, vec![8, 32, 128, 512]);
    let r = json(&[
        "sim",
        "--inputs",
        csv.to_str().unwrap(),
        "--n-set",
        "auto",
        "--json",
    ]);
    assert_eq!(r["bit_exact"], true);
    assert_eq!(r["samples"], rows.len());
    // Phong rows too, one per lit pixel and --n.
    let csv2 = t.path().join("phong.csv");
    run_ok(&[
        "render",
        "--scene",
        teapot.to_str().unwrap(),
        "--n",
        "16",
        "--size",
        "32",
        "--model",
        "phong",
        "--samples",
        csv2.to_str().unwrap(),
        "--out",
        t.path().join("img2").to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv2).unwrap();
    assert!(text.starts_with("nx,ny,nz,lx,ly,lz,vx,vy,vz,n\n"));
    parse_csv(&csv2, &text, FrontEnd::Phong, ArgMode::Angle, 1000).unwrap();
}

#[test]
fn verify_exhaustive_scans_the_set() {
    for args in [
        &["--n-set", "3,17,200"][..],
        &["--n-set", "3,17,200,999", "--arg", "core"][..],
    ] {
        let mut a = vec!["verify", "--exhaustive", "--json"];
        a.extend_from_slice(args);
        let r = json(&a);
        assert_eq!(r["pass"], true, "{args:?}: {r}");
        let ns: Vec<u64> = r["per_n"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["n"].as_u64().unwrap())
            .collect();
        assert_eq!(ns[..3], [3, 17, 200], "{args:?}");
        assert_eq!(r["n_out_of_range_zero"], true);
    }
}
