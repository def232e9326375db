//! The bindings at work (docs/interop.md): the Python package's own tests (tests of
//! `bindings/python/tests`, among them `eval_float` against `chebrdf sim --dump`), the
//! cocotb bench of `examples/cocotb` under Icarus and Verilator, and the DPI-C bench of
//! `examples/dpi` under Verilator, each on the paper default, an explog and a pipelined
//! (`--target-mhz 40`) configuration, and each shown to fail on a corrupted ROM word and on
//! a flipped output bit.
//!
//! `scripts/interop-env` builds what they need first (a venv in `.venv` with the pinned
//! maturin, numpy, cocotb and pytest, the package, `libchebrdf_capi.so`); a missing tool
//! (python3, iverilog, verilator, make) fails these tests, as every HDL test here does.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

struct Env {
    root: PathBuf,
    venv_bin: PathBuf,
    capi: PathBuf,
    /// The three vector sets (`default`, `explog`, `pipe40`) and their faulty copies.
    sets: tempfile::TempDir,
}

/// Output of a command that ran (panics, naming it, when it could not start).
fn run(cmd: &mut Command) -> (bool, String) {
    let o = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {:?}: {e}", cmd.get_program()));
    let mut log = String::from_utf8_lossy(&o.stdout).into_owned();
    log += &String::from_utf8_lossy(&o.stderr);
    (o.status.success(), log)
}

const SETS: [(&str, &[&str]); 3] = [
    ("default", &[]),
    ("explog", &["--unit", "explog"]),
    ("pipe40", &["--target-mhz", "40"]),
];

fn env() -> &'static Env {
    static ENV: OnceLock<Env> = OnceLock::new();
    ENV.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let (ok, log) = run(Command::new(root.join("scripts/interop-env")).current_dir(&root));
        assert!(ok, "scripts/interop-env failed:\n{log}");
        let sets = tempfile::tempdir().unwrap();
        for (name, flags) in SETS {
            let (ok, log) = run(Command::new(env!("CARGO_BIN_EXE_chebrdf"))
                .args(["export", "--count", "16", "--out"])
                .arg(sets.path().join(name))
                .args(flags));
            assert!(ok, "export {name}: {log}");
        }
        Env {
            venv_bin: root.join(".venv/bin"),
            capi: root.join("target/release/libchebrdf_capi.so"),
            root,
            sets,
        }
    })
}

/// A localparam of a set's params.vh.
fn param(set: &Path, name: &str) -> u32 {
    let text = std::fs::read_to_string(set.join("params.vh")).unwrap();
    text.lines()
        .find_map(|l| {
            let mut w = l.split_whitespace();
            (w.next()? == "localparam" && w.nth(1)? == name).then_some(())?;
            w.nth(1)?.trim_end_matches(';').parse().ok()
        })
        .unwrap_or_else(|| panic!("{name} not in params.vh"))
}

/// A copy of set `name` with the top bit of one ROM word inverted (the paper unit: the word
/// of n = 32, which the benches draw often; explog: segment 8 of the exp2 table).
fn corrupted(name: &str) -> PathBuf {
    let e = env();
    let (src, dst) = (
        e.sets.path().join(name),
        e.sets.path().join(format!("{name}-bad")),
    );
    if dst.exists() {
        return dst;
    }
    let tmp = e
        .sets
        .path()
        .join(format!("{name}-bad.tmp.{:?}", std::thread::current().id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for f in std::fs::read_dir(&src).unwrap() {
        let f = f.unwrap();
        std::fs::copy(f.path(), tmp.join(f.file_name())).unwrap();
    }
    let (file, line, width) = if src.join("rom.hex").exists() {
        ("rom.hex", 31, param(&src, "ROM_W"))
    } else {
        ("exp_rom.hex", 8, param(&src, "EXP_ROM_W"))
    };
    let text = std::fs::read_to_string(tmp.join(file)).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let w = &lines[line];
    let v = u128::from_str_radix(w, 16).unwrap() ^ (1u128 << (width - 1));
    lines[line] = format!("{v:0digits$x}", digits = w.len());
    std::fs::write(tmp.join(file), lines.join("\n") + "\n").unwrap();
    // Another test may have made it meanwhile: either copy is the same.
    let _ = std::fs::rename(&tmp, &dst);
    dst
}

/// Runs the cocotb bench under `sim` on the unit of set `name` (built once per simulator and
/// set), with the tables of `tables` and extra plusargs: `(passed, log)`.
fn cocotb(sim: &str, name: &str, tables: &Path, plusargs: &str) -> (bool, String) {
    let e = env();
    let build = e.sets.path().join(format!("build-{sim}-{name}"));
    let results = e.sets.path().join(format!(
        "results-{sim}-{name}-{}.xml",
        tables.file_name().unwrap().to_string_lossy()
    ));
    let path = format!(
        "{}:{}",
        e.venv_bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let (ok, log) = run(Command::new("make")
        .arg("-C")
        .arg(e.root.join("examples/cocotb"))
        .arg(format!("SIM={sim}"))
        .arg(format!("VECTORS={}", tables.display()))
        .arg(format!("SIM_BUILD={}", build.display()))
        .arg(format!("COCOTB_RESULTS_FILE={}", results.display()))
        .arg(format!("FAULT_PLUSARGS={plusargs}"))
        .env("PATH", path)
        .env("VIRTUAL_ENV", e.venv_bin.parent().unwrap())
        .env("CHEBRDF_TRANSACTIONS", "1000"));
    assert!(ok, "make (cocotb, {sim}, {name}) failed:\n{log}");
    let xml = std::fs::read_to_string(&results)
        .unwrap_or_else(|e| panic!("no {}: {e}\n{log}", results.display()));
    assert!(xml.contains("<testcase"), "no test ran:\n{log}");
    (!xml.contains("<failure"), format!("{xml}\n{log}"))
}

fn cocotb_sim(sim: &str, faults_on: &str) {
    for (name, _) in SETS {
        let set = env().sets.path().join(name);
        let (pass, log) = cocotb(sim, name, &set, "");
        assert!(pass, "cocotb {sim} {name} failed:\n{log}");
        assert!(log.contains(" 0 mismatches"), "{log}");
    }
    let set = env().sets.path().join(faults_on);
    let (pass, log) = cocotb(sim, faults_on, &corrupted(faults_on), "");
    assert!(!pass, "a corrupted ROM word went unnoticed:\n{log}");
    assert!(log.contains("mismatches, first: cycle"), "{log}");
    let (pass, log) = cocotb(sim, faults_on, &set, "+flip_out_at=300");
    assert!(!pass, "a flipped output bit went unnoticed:\n{log}");
    assert!(log.contains("1 mismatches, first: cycle"), "{log}");
}

#[test]
fn cocotb_under_icarus() {
    cocotb_sim("icarus", "default");
}

#[test]
fn cocotb_under_verilator() {
    cocotb_sim("verilator", "explog");
}

/// Builds the DPI-C bench for set `name` with Verilator: the executable.
fn dpi_build(name: &str) -> PathBuf {
    let e = env();
    let set = e.sets.path().join(name);
    let mdir = e.sets.path().join(format!("dpi-{name}"));
    let mut sources: Vec<PathBuf> = std::fs::read_dir(e.root.join("rtl_model"))
        .unwrap()
        .map(|f| f.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "v") && !p.ends_with("tb_brdf.v"))
        .collect();
    sources.sort();
    let (ok, log) = run(Command::new("verilator")
        .args([
            "--binary",
            "--timing",
            "-j",
            "2",
            "-Wno-fatal",
            "--top-module",
            "tb_dpi",
        ])
        .arg(format!("-I{}", set.display()))
        .arg("--Mdir")
        .arg(&mdir)
        .arg(e.root.join("examples/dpi/tb_dpi.sv"))
        .arg(e.root.join("examples/hdl/brdf_top.v"))
        .args(&sources)
        .arg(&e.capi)
        .arg("-LDFLAGS")
        .arg(format!("-Wl,-rpath,{}", e.capi.parent().unwrap().display())));
    assert!(ok, "verilator (dpi, {name}) failed:\n{log}");
    mdir.join("Vtb_dpi")
}

fn dpi_run(exe: &Path, tables: &Path, plusargs: &[&str]) -> (bool, String) {
    let (ok, log) = run(Command::new(exe)
        .arg(format!("+vectors={}", tables.display()))
        .arg("+transactions=2000")
        .args(plusargs));
    assert!(ok, "{} did not finish:\n{log}", exe.display());
    assert!(log.contains("RESULT: "), "{log}");
    (log.contains("RESULT: PASS"), log)
}

#[test]
fn dpi_c_under_verilator() {
    for (name, _) in SETS {
        let set = env().sets.path().join(name);
        let exe = dpi_build(name);
        let (pass, log) = dpi_run(&exe, &set, &[]);
        assert!(pass, "dpi {name}:\n{log}");
        if name == "default" {
            let (pass, log) = dpi_run(&exe, &corrupted(name), &[]);
            assert!(
                !pass && !log.contains("mismatches=0"),
                "corrupted ROM:\n{log}"
            );
            let (pass, log) = dpi_run(&exe, &set, &["+flip_out_at=500"]);
            assert!(
                !pass && log.contains("mismatches=1 "),
                "flipped bit:\n{log}"
            );
        }
    }
}

#[test]
fn python_package() {
    let e = env();
    let (ok, log) = run(Command::new(e.venv_bin.join("python"))
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(e.root.join("bindings/python/tests"))
        .env("CHEBRDF_BIN", env!("CARGO_BIN_EXE_chebrdf"))
        .current_dir(&e.root));
    assert!(ok, "pytest failed:\n{log}");
    assert!(log.contains(" passed"), "{log}");
}
