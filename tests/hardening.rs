//! Nothing lost on failure, and overflow never silent (issue 7, items 3 and 4).
//!
//! * An export killed with SIGKILL at any moment leaves no vector directory that looks
//!   complete: either no `DIR`, or a `DIR` whose manifest's hashes match its files.
//! * `--force` over an existing set: killed at any moment, `DIR` is the old set, intact, or
//!   the new one, complete; never neither.
//! * Two exports racing for one `DIR`: one complete set and one clear error.
//! * Standard output on a full disk or a closed pipe: an error line or a quiet stop, never
//!   a panic.
//! * A configuration built to overflow: `sim --json`, the export manifest and the sweep's
//!   CSV count the same saturations and wraps on the same samples, and not zero.
//!
//! The kill points are spread over the export's measured run time (debug or release alike),
//! with extra ones near its end, where the set is committed.

use serde_json::Value;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_chebrdf"))
}

fn run(args: &[&str], cwd: &Path) -> Output {
    bin().args(args).current_dir(cwd).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The export's five files.
const FILES: [&str; 5] = [
    "rom.hex",
    "stim.hex",
    "expect.hex",
    "params.vh",
    "manifest.json",
];

/// Whether `dir` is a complete vector set: every file present, the manifest of our format,
/// each file's size and SHA-256 as the manifest lists them, nothing else in the directory.
/// Returns the manifest's seed.
fn complete_set(dir: &Path) -> Result<u64, String> {
    let m: Value = serde_json::from_slice(
        &std::fs::read(dir.join("manifest.json")).map_err(|e| format!("manifest: {e}"))?,
    )
    .map_err(|e| format!("manifest is not JSON: {e}"))?;
    if m["format"] != "chebrdf-vectors" {
        return Err(format!("manifest format {}", m["format"]));
    }
    let files = m["files"].as_object().ok_or("no `files` in the manifest")?;
    for f in FILES.iter().filter(|&&f| f != "manifest.json") {
        let e = files.get(*f).ok_or(format!("{f} not in the manifest"))?;
        let bytes = std::fs::read(dir.join(f)).map_err(|e| format!("{f}: {e}"))?;
        if e["bytes"].as_u64() != Some(bytes.len() as u64) {
            return Err(format!(
                "{f}: {} bytes, manifest {}",
                bytes.len(),
                e["bytes"]
            ));
        }
        if e["sha256"].as_str() != Some(hex(&Sha256::digest(&bytes)).as_str()) {
            return Err(format!("{f}: SHA-256 differs from the manifest's"));
        }
    }
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = FILES.iter().map(|s| s.to_string()).collect();
    want.sort();
    if names != want {
        return Err(format!("files {names:?}"));
    }
    m["seed"].as_u64().ok_or("no seed".into())
}

/// The staging directories (`.NAME.partial-*`) left in `parent`.
fn partials(parent: &Path, name: &str) -> Vec<PathBuf> {
    std::fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&format!(".{name}.partial-"))
        })
        .collect()
}

/// Samples of the export that gets killed: long enough to kill part-way in release mode.
// Large enough that an export lasts a few hundred ms, so kills land part-way and two runs
// overlap: 60 000 took 48 ms once export was made faster (issue 13).
const KILL_COUNT: &str = "400000";

fn export_args<'a>(out: &'a str, seed: &'a str, count: &'a str, force: bool) -> Vec<&'a str> {
    let mut a = vec![
        "export", "--n-max", "64", "--out", out, "--count", count, "--seed", seed,
    ];
    if force {
        a.push("--force");
    }
    a
}

/// The wall time of one complete export of `KILL_COUNT` samples into a scratch directory.
fn export_time(parent: &Path) -> Duration {
    let start = Instant::now();
    let o = run(&export_args("timing", "9", KILL_COUNT, false), parent);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = start.elapsed();
    std::fs::remove_dir_all(parent.join("timing")).unwrap();
    t
}

/// Kill delays: fractions of the run time from start to past the end, denser near the end.
fn kill_points(t: Duration) -> Vec<Duration> {
    let fractions = [
        0.0, 0.05, 0.15, 0.3, 0.5, 0.7, 0.85, 0.92, 0.96, 0.98, 0.99, 1.0, 1.01, 1.03,
    ];
    fractions.iter().map(|f| t.mul_f64(*f)).collect()
}

/// Starts the export and SIGKILLs it after `after` (if it is still running).
fn kill_after(args: &[&str], cwd: &Path, after: Duration) {
    let mut child = bin()
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let _ = child.kill(); // SIGKILL on Unix: no destructor, no cleanup runs.
    child.wait().unwrap();
}

#[test]
fn a_killed_export_never_leaves_a_set_that_looks_complete() {
    let t = tempfile::tempdir().unwrap();
    let time = export_time(t.path());
    let (mut none, mut complete) = (0, 0);
    for (i, after) in kill_points(time).into_iter().enumerate() {
        kill_after(&export_args("v", "3", KILL_COUNT, false), t.path(), after);
        let dir = t.path().join("v");
        if dir.exists() {
            // The rename into place happened: the set must be whole.
            assert_eq!(
                complete_set(&dir),
                Ok(3),
                "kill {i} after {after:?} (of {time:?}) left an incomplete set"
            );
            complete += 1;
            std::fs::remove_dir_all(&dir).unwrap();
        } else {
            none += 1;
        }
        // What a kill may leave is hidden staging, never under the name.
        for p in partials(t.path(), "v") {
            std::fs::remove_dir_all(p).unwrap();
        }
        let left: Vec<_> = std::fs::read_dir(t.path()).unwrap().collect();
        assert!(left.is_empty(), "kill {i} left {left:?}");
    }
    // The early kills did catch it part-way.
    assert!(none >= 3, "{none} kills part-way, {complete} after the end");
}

#[test]
fn a_killed_force_export_keeps_the_old_set_until_the_new_one_is_complete() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    let old = |t: &Path| {
        let o = run(&export_args("v", "1", "3000", true), t);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(t.join("v/manifest.json")).unwrap()
    };
    let old_manifest = old(t.path());
    let time = export_time(t.path());
    let (mut kept, mut replaced) = (0, 0);
    for (i, after) in kill_points(time).into_iter().enumerate() {
        kill_after(&export_args("v", "2", KILL_COUNT, true), t.path(), after);
        match complete_set(&dir) {
            Ok(1) => {
                assert_eq!(
                    std::fs::read(dir.join("manifest.json")).unwrap(),
                    old_manifest,
                    "kill {i}: the old set changed"
                );
                kept += 1;
            }
            Ok(2) => {
                replaced += 1;
                old(t.path());
            }
            other => panic!(
                "kill {i} after {after:?} (of {time:?}) of a --force export left {other:?} at {}",
                dir.display()
            ),
        }
        for p in partials(t.path(), "v") {
            std::fs::remove_dir_all(p).unwrap();
        }
    }
    assert!(kept >= 3, "{kept} kills part-way, {replaced} after the end");
}

#[test]
fn two_exports_racing_for_one_directory_give_one_set_and_one_clear_error() {
    let t = tempfile::tempdir().unwrap();
    let time = export_time(t.path());
    for round in 0..4 {
        let spawn = |seed: &str| {
            bin()
                .args(export_args("v", seed, KILL_COUNT, false))
                .current_dir(t.path())
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (spawn("11"), spawn("12"));
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        let ok: Vec<u64> = [(&a, 11), (&b, 12)]
            .iter()
            .filter(|(o, _)| o.status.success())
            .map(|(_, s)| *s)
            .collect();
        assert_eq!(
            ok.len(),
            1,
            "round {round}: {} exports succeeded\n{}\n{}",
            ok.len(),
            stderr(&a),
            stderr(&b)
        );
        let loser = if a.status.success() { &b } else { &a };
        let err = stderr(loser);
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "round {round}: {err}");
        assert!(
            lines[0].starts_with("error: ")
                && lines[0].contains("already holds a vector set; pass --force"),
            "round {round}: the loser says `{err}`"
        );
        let dir = t.path().join("v");
        assert_eq!(complete_set(&dir), Ok(ok[0]), "round {round}");
        assert!(partials(t.path(), "v").is_empty(), "round {round}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
    // The two really ran side by side: each export takes `time`, both together little more.
    assert!(
        time > Duration::from_millis(50),
        "exports too short to overlap: {time:?}"
    );
}

#[test]
fn standard_output_on_a_full_disk_is_an_error_and_a_closed_pipe_is_not() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let full = std::fs::File::options()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = bin()
        .args(["coeffs", "--n-range", "1..50"])
        .stdout(full)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(
        err.trim_end(),
        "error: writing to standard output: No space left on device (os error 28)"
    );

    // A reader that stops early (`| head -1`): no panic, the command's own exit status.
    let mut child = bin()
        .args(["coeffs", "--n-range", "1..4000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
}

// ------------------------------------------------------------------------------------------
// Overflow
// ------------------------------------------------------------------------------------------

/// Inputs built to overflow the dot product: vectors of length up to 1.9 (within the
/// accepted [-2, 2] components), so `N . H` reaches 3.6 where the `d` format holds < 2,
/// mixed with ordinary unit vectors that do not overflow.
const OVERFLOWING: &str = "nx,ny,nz,hx,hy,hz,n\n\
    1.3,1.3,0,1.3,1.3,0,5\n\
    0,0,1,0,0,1,5\n\
    1.9,0,0,1.9,0,0,10\n\
    0.6,0,0.8,0,0,1,3\n\
    -1.5,-1.2,0,-1.5,-1.2,0,7\n\
    1.2,0,1.2,1.2,0,1.2,64\n\
    0,0.8,0.6,0,0.6,0.8,2\n";

/// `(saturations, wraps)` of `sim --json`, of the export's manifest and of the sweep's CSV
/// row, for the configuration `cfg` on `in.csv`.
fn overflow_counts(dir: &Path, cfg: &[&str], overflow: &str) -> [(u64, u64); 3] {
    let mut sim = vec![
        "sim",
        "--inputs",
        "in.csv",
        "--json",
        "--overflow",
        overflow,
    ];
    sim.extend_from_slice(cfg);
    let o = run(&sim, dir);
    // The models agree even when they overflow: exit 0.
    assert!(o.status.success(), "sim {cfg:?}: {}", stderr(&o));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    let from_sim = (
        r["saturations"].as_u64().unwrap(),
        r["wraps"].as_u64().unwrap(),
    );

    let out = format!("vec-{overflow}");
    let mut export = vec![
        "export",
        "--inputs",
        "in.csv",
        "--out",
        &out,
        "--overflow",
        overflow,
    ];
    export.extend_from_slice(cfg);
    let o = run(&export, dir);
    assert!(o.status.success(), "export {cfg:?}: {}", stderr(&o));
    let m: Value =
        serde_json::from_slice(&std::fs::read(dir.join(&out).join("manifest.json")).unwrap())
            .unwrap();
    let from_export = (
        m["counts"]["saturations"].as_u64().unwrap(),
        m["counts"]["wraps"].as_u64().unwrap(),
    );
    // The summary line says so too.
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(
        summary.contains(&format!(
            "saturations {}, wraps {}",
            from_export.0, from_export.1
        )),
        "{summary}"
    );

    let csv = format!("sweep-{overflow}.csv");
    let param = format!("overflow={overflow}");
    let mut sweep = vec![
        "sweep", "--inputs", "in.csv", "--param", &param, "--csv", &csv,
    ];
    sweep.extend_from_slice(cfg);
    let o = run(&sweep, dir);
    assert!(o.status.success(), "sweep {cfg:?}: {}", stderr(&o));
    let text = std::fs::read_to_string(dir.join(&csv)).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().expect("one sweep point").split(',').collect();
    let col = |name: &str| -> u64 {
        let i = head
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no `{name}` column in {head:?}"));
        row[i].parse().unwrap()
    };
    let from_sweep = (col("saturations"), col("wraps"));
    [from_sim, from_export, from_sweep]
}

#[test]
fn overflow_is_counted_alike_by_sim_export_and_sweep() {
    let t = tempfile::tempdir().unwrap();
    std::fs::write(t.path().join("in.csv"), OVERFLOWING).unwrap();
    for cfg in [
        &["--n-max", "64"][..],
        &["--n-max", "64", "--w-d", "8", "--w-in", "8"][..],
        &["--n-max", "64", "--arg", "cosine", "--w-d", "10"][..],
    ] {
        let sat = overflow_counts(t.path(), cfg, "saturate");
        assert_eq!(sat[0], sat[1], "{cfg:?} saturate: sim vs export");
        assert_eq!(sat[0], sat[2], "{cfg:?} saturate: sim vs sweep");
        assert!(sat[0].0 > 0, "{cfg:?}: no saturation counted");
        assert_eq!(sat[0].1, 0, "{cfg:?}: saturate mode wrapped");

        let wrap = overflow_counts(t.path(), cfg, "wrap");
        assert_eq!(wrap[0], wrap[1], "{cfg:?} wrap: sim vs export");
        assert_eq!(wrap[0], wrap[2], "{cfg:?} wrap: sim vs sweep");
        assert!(wrap[0].1 > 0, "{cfg:?}: no wrap counted");
        for d in ["vec-saturate", "vec-wrap"] {
            std::fs::remove_dir_all(t.path().join(d)).unwrap();
        }
    }
}

// ------------------------------------------------------------------------------------------
// Modes
// ------------------------------------------------------------------------------------------

/// A file written atomically is made as a temporary file, private (0600) by default; the
/// rename keeps that mode. Every output must get what `File::create` and `create_dir` give
/// under the same umask, or another user (or a testbench run as one) cannot read it.
#[cfg(unix)]
#[test]
fn outputs_get_the_mode_of_an_ordinary_new_file() {
    use std::os::unix::fs::PermissionsExt;
    let t = tempfile::tempdir().unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    std::fs::File::create(t.path().join("ref.txt")).unwrap();
    std::fs::create_dir(t.path().join("ref.d")).unwrap();
    let (file, dir) = (
        mode(&t.path().join("ref.txt")),
        mode(&t.path().join("ref.d")),
    );
    let o = run(
        &[
            "sim", "--n-max", "64", "--count", "20", "--dump", "d.csv", "--vcd", "w.vcd",
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&export_args("v", "1", "20", false), t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["d.csv", "w.vcd"] {
        assert_eq!(
            mode(&t.path().join(f)),
            file,
            "{f}: mode {:o}",
            mode(&t.path().join(f))
        );
    }
    assert_eq!(mode(&t.path().join("v")), dir, "the vector directory");
    for f in FILES {
        assert_eq!(mode(&t.path().join("v").join(f)), file, "v/{f}");
    }
}

// ------------------------------------------------------------------------------------------
// Odd meshes
// ------------------------------------------------------------------------------------------

/// A mesh scaled by 2^600 or 2^-990 (exact in binary) renders exactly as the unit one: the
/// renderer's fit squared raw coordinates, so a mesh past 1e154 fitted to a point (0 pixels)
/// and the OBJ loader's computed normals came out NaN.
#[test]
fn a_mesh_renders_the_same_at_any_scale() {
    let t = tempfile::tempdir().unwrap();
    let tri = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.3, 0.2, 0.9],
    ];
    let render = |k: f64| -> Value {
        let mut obj = String::new();
        for v in tri {
            obj += &format!("v {} {} {}\n", v[0] * k, v[1] * k, v[2] * k);
        }
        obj += "f 1 2 3\nf 1 2 4\nf 2 3 4\n";
        let name = format!("m{}.obj", k.log2());
        std::fs::write(t.path().join(&name), obj).unwrap();
        let out = format!("r{}", k.log2());
        let o = run(
            &[
                "render", "--n-max", "64", "--n", "4,32", "--size", "24", "--scene", &name,
                "--out", &out, "--json",
            ],
            t.path(),
        );
        assert!(o.status.success(), "scale {k:e}: {}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let unit = render(1.0);
    assert!(
        unit[0]["pixels"].as_u64().unwrap() > 50,
        "the unit mesh covers pixels: {unit}"
    );
    for k in [2f64.powi(600), 2f64.powi(-990)] {
        assert_eq!(render(k), unit, "the mesh scaled by {k:e}");
    }
}

/// Runs the binary under `ulimit -v` (2 GB of address space: a run that tried to hold a
/// typo's worth of points or a whole endless file would fail to allocate, not swap the
/// machine) with a shell `PREFIX` (a pipe into it, say), and kills it past `secs`.
fn bounded(prefix: &str, args: &[&str], cwd: &Path, secs: u64) -> (Option<i32>, String, Duration) {
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let script = format!(
        "ulimit -v 2000000; {prefix} exec '{}' {}",
        env!("CARGO_BIN_EXE_chebrdf"),
        quoted.join(" ")
    );
    let start = Instant::now();
    let mut child = Command::new("sh")
        .args(["-c", &script])
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
            return (st.code(), err, start.elapsed());
        }
        if start.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} still running after {secs} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Asserts one `error:` line containing `needle`, a failure status, no panic.
fn one_error_line(args: &[&str], prefix: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (code, err, took) = bounded(prefix, args, dir.path(), 20);
    assert_eq!(code, Some(1), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    assert!(lines[0].starts_with("error: "), "{args:?}: {err}");
    assert!(
        lines[0].contains(needle),
        "{args:?}: `{needle}` not in {err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
    assert!(took < Duration::from_secs(10), "{args:?} took {took:?}");
}

#[test]
fn sizes_a_typo_makes_end_in_one_error_line_in_bounded_memory() {
    // The three of issue 16.
    let range = "outside the accepted range 4..=26 of w_x";
    for (args, needle) in [
        (
            &[
                "sweep",
                "--param",
                "w_x=1..3000000",
                "--param",
                "w_coef=1..3000000",
                "--count",
                "10",
            ][..],
            range,
        ),
        (
            &[
                "sweep",
                "--param",
                "w_x=1..3000",
                "--param",
                "w_coef=1..3000",
                "--count",
                "10",
            ][..],
            range,
        ),
        (
            &["sim", "--inputs", "/dev/zero"][..],
            "line 1: the line is longer than",
        ),
        // Of the same kind: every range, list, count and size.
        (
            &["sim", "--inputs", "/dev/zero", "--count", "10"][..],
            "line 1: the line is longer than",
        ),
        (
            &[
                "sweep",
                "--param",
                "w_x=4..26",
                "--param",
                "w_coef=4..26",
                "--param",
                "n_max=1..4096",
                "--count",
                "10",
            ][..],
            "the grid has 2166784 points (23 x 23 x 4096)",
        ),
        (
            &[
                "sweep",
                "--param",
                "w_x=4..26",
                "--param",
                "w_coef=4..26",
                "--param",
                "w_in=4..26",
                "--param",
                "w_d=4..26",
                "--param",
                "w_out=1..16",
                "--param",
                "n_max=1..4096",
                "--param",
                "rounding=trunc,half-even",
                "--count",
                "10",
            ][..],
            "--max-points",
        ),
        (
            &["sweep", "--param", "n_max=1..4294967295", "--count", "10"][..],
            "accepted range 1..=4096 of n_max",
        ),
        (
            &["sweep", "--param", "w_out=0..100000", "--count", "10"][..],
            "accepted range 1..=16 of w_out",
        ),
        (
            &["sweep", "--param", "w_coef=8,16,1000000", "--count", "10"][..],
            "w_coef = 1000000 is outside the accepted range 4..=26",
        ),
        (
            &[
                "sweep",
                "--unit",
                "explog",
                "--param",
                "log_segments=1..100000000",
                "--count",
                "10",
            ][..],
            "accepted range 1..=256 of log_segments",
        ),
        (
            &["sweep", "--param", "w_x=12..16", "--count", "99999999999"][..],
            "is more than",
        ),
        (&["sim", "--count", "99999999999"][..], "is more than"),
        (
            &["export", "--count", "99999999999", "--out", "v"][..],
            "is more than",
        ),
        (
            &["sim", "--n-max", "4294967295"][..],
            "n_max = 4294967295 is outside",
        ),
        (&["coeffs", "--n", "4294967295"][..], "4294967295"),
        (
            &["render", "--n", "8", "--size", "4294967295", "--out", "r"][..],
            "--size 4294967295 is outside 16..=2048",
        ),
    ] {
        one_error_line(args, "", needle);
    }
    // A pipe that never ends: read up to --count and no further (and, without one, refused
    // past the default rather than held whole).
    let endless = "(echo nx,ny,nz,hx,hy,hz,n; yes 0,0,1,0,0,1,5) |";
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sim",
        "--n-max",
        "64",
        "--inputs",
        "/dev/stdin",
        "--count",
        "5000",
    ];
    let (code, err, _) = bounded(endless, &args, dir.path(), 20);
    assert_eq!(code, Some(0), "{err}");
    one_error_line(
        &["sim", "--n-max", "64", "--inputs", "/dev/stdin"],
        endless,
        "give --count N",
    );
}

#[test]
fn a_large_inputs_file_is_streamed() {
    // 40 MB of rows read under a 2 GB address-space limit in constant memory would pass
    // either way; what shows the stream is --count: the rows after it are never read, so a
    // bad row there is no error (it was, when the file was read whole).
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("nx,ny,nz,hx,hy,hz,n\n");
    let row = "0.1,0.2,0.97,0.05,0.1,0.99,17\n";
    while text.len() < 40_000_000 {
        text += row;
    }
    text += "not,a,row\n";
    std::fs::write(dir.path().join("big.csv"), &text).unwrap();
    let args = [
        "sim", "--n-max", "64", "--inputs", "big.csv", "--count", "20000",
    ];
    let (code, err, _) = bounded("", &args, dir.path(), 60);
    assert_eq!(code, Some(0), "{err}");
    let args = ["sim", "--n-max", "64", "--inputs", "big.csv", "--json"];
    let (code, err, _) = bounded("", &args, dir.path(), 120);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("3 fields, expected 7"), "{err}");
}

/// Sends SIGINT to `args` after `after` and checks the clean stop: status 130, one
/// `error: interrupted` line, nothing left in the working directory but `keep`.
fn interrupted(args: &[&str], after: Duration) {
    let dir = tempfile::tempdir().unwrap();
    let mut child = bin()
        .args(args)
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    assert!(
        child.try_wait().unwrap().is_none(),
        "{args:?} ended too soon"
    );
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "{args:?} ignored SIGINT"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{args:?}: {err}");
    assert_eq!(err, "error: interrupted\n", "{args:?}");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "{args:?} left {left:?}");
}

#[test]
fn ctrl_c_leaves_nothing_half_written_and_says_so_once() {
    let t = Duration::from_millis(1200);
    // sim polls between cycles; its dump is being streamed to a temporary file.
    interrupted(&["sim", "--count", "50000000", "--dump", "out.csv"], t);
    // The sweep polls between points; its outputs are written at the end.
    interrupted(
        &[
            "sweep",
            "--param",
            "w_x=12..26",
            "--param",
            "w_coef=8..26",
            "--count",
            "200000",
            "--csv",
            "out.csv",
            "--out",
            "out.json",
        ],
        t,
    );
    // The export's loop does not poll: the handler removes its staging directory itself.
    interrupted(&["export", "--count", "20000000", "--out", "vec"], t);
    // verify writes nothing; its scans end or the handler ends them.
    interrupted(
        &["verify", "--exhaustive", "--n-max", "4096", "--w-x", "22"],
        t,
    );
}
