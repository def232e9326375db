//! The co-simulation helpers of tests/cosim.rs (the paper unit) and tests/cosim_explog.rs
//! (the explog unit), written once: export a set with the binary, check the traffic its
//! counts record, build it in both simulators and run it to a passing verdict, read its
//! manifest, write a CSV of over-range vectors and co-simulate a set of them, and
//! synthesise a unit with Yosys at a set's parameters.

use chebrdf::rtl::cosim::{self, Build, Simulator, Verdict};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Exports `count` samples of `args` into `dir` with the binary (so the CLI flags are what
/// is tested); returns the set's manifest.
pub fn export(dir: &Path, count: &str, args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["export", "--out", dir.to_str().unwrap(), "--count", count])
        .args(args)
        .output()
        .expect("chebrdf runs");
    assert!(
        out.status.success(),
        "export {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    manifest(dir)
}

/// The set's `manifest.json` as JSON.
pub fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap()
}

/// A pipelined set's manifest (`--target-mhz`): it lists its cuts, and its latency is
/// above one register per stage, so something was cut.
pub fn check_cut(name: &str, m: &serde_json::Value) {
    let cuts = m["cuts"]
        .as_array()
        .expect("a pipelined set lists its cuts");
    assert!(
        m["latency"].as_u64().unwrap() > cuts.len() as u64,
        "{name}: nothing cut"
    );
}

/// The traffic every co-simulated set must hold: bubbles, stalls, the start and the
/// mid-run reset, and outputs that the mid-run reset flushed.
pub fn check_traffic(m: &serde_json::Value) {
    let c = &m["counts"];
    assert!(c["bubble_cycles"].as_u64().unwrap() > 0, "no bubbles");
    assert!(c["stall_cycles"].as_u64().unwrap() > 0, "no stalls");
    assert_eq!(c["reset_cycles"], 4, "start reset and mid-run reset");
    assert!(
        c["flushed_by_reset"].as_u64().unwrap() > 0,
        "the mid-run reset flushed nothing"
    );
}

/// Runs a build on `dir`; panics with the testbench's report unless it passes.
pub fn pass(b: &Build, dir: &Path) -> Verdict {
    let v = b
        .run(dir, None)
        .unwrap_or_else(|e| panic!("{}: {e}", b.sim));
    assert!(
        v.pass,
        "{} on {}: {}\n{}",
        b.sim,
        dir.display(),
        v.result_line,
        v.report.join("\n")
    );
    v
}

/// Builds the set in `dir` in both simulators and runs it: every cycle of the manifest's
/// `m` checked, no mismatch. Returns the builds (for further runs on copies).
pub fn build_and_pass_both(name: &str, dir: &Path, m: &serde_json::Value) -> Vec<Build> {
    let cycles = m["counts"]["cycles"].as_u64().unwrap();
    let mut builds = Vec::new();
    for sim in Simulator::ALL {
        let b = cosim::build(sim, &cosim::default_rtl_dir(), dir, false)
            .unwrap_or_else(|e| panic!("{name}: {sim} build: {e}"));
        let v = pass(&b, dir);
        assert_eq!((v.cycles, v.mismatches), (cycles, 0), "{name}: {sim}");
        eprintln!(
            "{name}: {sim}: {} (build {:.1} s, run {:.1} s)",
            v.result_line,
            b.build_time.as_secs_f64(),
            v.run_time.as_secs_f64()
        );
        builds.push(b);
    }
    builds
}

/// Writes a CSV of `rows` over-range vectors from `seed` (see [`overrange_csv`]: 9
/// components a row if `args` choose phong, else 6; `n` up to the `--n-max` of `args`,
/// else 1000, the default), has `run` (the test file's export and co-simulation, returning
/// what keeps the set alive, its directory and the builds) export it with `args` and
/// `--inputs`, and checks that the manifest counts more than `min` events of `key`
/// (`wraps`, `saturations`).
pub fn overrange_run<T, B>(
    args: &[&str],
    (rows, seed): (usize, u64),
    (key, min): (&str, u64),
    run: impl FnOnce(&[&str]) -> (T, PathBuf, B),
) {
    let components = if args.contains(&"phong") { 9 } else { 6 };
    let n_max = args
        .windows(2)
        .find(|w| w[0] == "--n-max")
        .map_or(1000, |w| w[1].parse().unwrap());
    let t = tempfile::tempdir().unwrap();
    let csv = t.path().join("overrange.csv");
    overrange_csv(&csv, components, n_max, rows, seed);
    let mut all = args.to_vec();
    all.extend(["--inputs", csv.to_str().unwrap()]);
    let (_keep, dir, _) = run(&all);
    let m = manifest(&dir);
    assert!(
        m["counts"][key].as_u64().unwrap() > min,
        "{key}: {}",
        m["counts"]
    );
}

/// A CSV of `rows` over-range vectors (components uniform in [-2, 2] from a xorshift seeded
/// with `seed`, so dot products and mirror vectors leave their formats) with `n` in
/// `1..=n_max`: exercises saturation and wrap-around. `components`: 6 (blinn) or 9 (phong).
pub fn overrange_csv(path: &Path, components: usize, n_max: u32, rows: usize, seed: u64) {
    let mut state = seed;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let header = if components == 6 {
        "nx,ny,nz,hx,hy,hz"
    } else {
        "nx,ny,nz,lx,ly,lz,vx,vy,vz"
    };
    let mut s = format!("{header},n\n");
    for _ in 0..rows {
        for _ in 0..components {
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            s += &format!("{:.6},", -2.0 + 4.0 * u);
        }
        s += &format!("{}\n", 1 + next() % n_max as u64);
    }
    std::fs::write(path, s).unwrap();
}

/// Yosys synthesises the unit `top` (rtl_model/`top`.v) for iCE40 at the parameters of the
/// set in `dir`: every `parameter integer` of the module set by `chparam` from params.vh's
/// value (a name in `optional` kept at the RTL's default where params.vh leaves it out, as
/// it does for a full-range set's N_WORDS and a product set's DOT_FORM), `files` the table
/// parameters (name, file in `dir`); every source but the testbenches read, `check -assert`
/// (a multiple driver, a loop) must pass. Returns Yosys's log. `what`: the run's name in a
/// failure.
pub fn yosys_synth(
    top: &str,
    dir: &Path,
    optional: &[&str],
    files: &[(&str, &str)],
    what: &str,
) -> String {
    let rtl = cosim::default_rtl_dir();
    let unit = std::fs::read_to_string(rtl.join(format!("{top}.v"))).unwrap();
    let names: Vec<&str> = unit
        .lines()
        .filter_map(|l| l.trim().strip_prefix("parameter integer "))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(names.len() > 30, "{names:?}");
    let sources: Vec<String> = cosim::rtl_sources(&rtl)
        .unwrap()
        .iter()
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with("tb_"))
        .map(|p| p.display().to_string())
        .collect();
    let params = std::fs::read_to_string(dir.join("params.vh")).unwrap();
    let value = |p: &str| -> Option<String> {
        params.lines().find_map(|l| {
            let rest = l.strip_prefix("localparam integer ")?;
            let (n, v) = rest.split_once('=')?;
            (n.trim() == p).then(|| v.split(';').next().unwrap().trim().to_string())
        })
    };
    let mut chparam = String::from("chparam");
    for p in &names {
        match value(p) {
            Some(v) => chparam += &format!(" -set {p} {v}"),
            None if optional.contains(p) => {}
            None => panic!("{what}: {p} not in params.vh"),
        }
    }
    for (p, f) in files {
        chparam += &format!(" -set {p} \"{}\"", dir.join(f).display());
    }
    let script = format!(
        "read_verilog -defer {}; {chparam} {top}; synth_ice40 -top {top}; check -assert; stat",
        sources.join(" ")
    );
    let out = Command::new("yosys")
        .args(["-p", &script])
        .current_dir(dir.parent().unwrap_or(dir))
        .output()
        .unwrap_or_else(|e| panic!("yosys (Debian package yosys) could not run: {e}"));
    let log = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{what}: yosys failed:\n{log}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(log.contains("SB_LUT4"), "{what}: no logic?\n{log}");
    log
}

/// `chebrdf cosim --sim icarus --vcd` on the set in `dir`: the RTL's waveform, written to
/// `vcd`, must name every register the model's waveform of `design` shows.
pub fn vcd_names_the_models_signals(
    dir: &Path,
    vcd: &Path,
    design: &chebrdf::device::design::Design,
) {
    let out = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(["cosim", "--sim", "icarus", "--vcd"])
        .arg(vcd)
        .arg(dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(vcd).unwrap();
    // `$var reg 24 W dot_d [23:0] $end`: the name is the fifth word.
    let names: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("$var"))
        .filter_map(|l| l.split_whitespace().nth(4))
        .collect();
    for (name, _) in chebrdf::models::cycle::signals(design) {
        assert!(
            names.contains(&name.as_str()),
            "{name} missing from the RTL VCD"
        );
    }
}
