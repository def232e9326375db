//! The cluster recipes of docs/cluster.md, run for real: a one-node SLURM cluster on this
//! host (munged, slurmctld and slurmd as root, scripts/cluster/local-slurm) runs the job
//! array of scripts/cluster/slurm-sweep, and GNU parallel runs scripts/cluster/parallel-sweep;
//! each merged result must be the unsharded sweep's JSON (timing and shard list removed).
//! The doc shows those scripts verbatim (checked here), so its commands are the ones run.
//!
//! The tools (Debian's slurm-wlm, munge, parallel) are installed by scripts/test; a missing
//! one fails the test. The SLURM test needs root (its daemons run as root, like CI); as
//! another user it is skipped, saying so, since no cluster can start then.

use serde_json::Value;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::Command;
use tempfile::TempDir;

/// A small sweep (16 points, 2 000 samples) with a target, so that the merge recomputes
/// the answer as well as the front.
const SWEEP: [&str; 7] = [
    "--param",
    "w_x=12..15",
    "--param",
    "w_coef=10..13",
    "--count",
    "2000",
    "--target-lsb",
];
const TARGET: &str = "1";
const SHARDS: &str = "3";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// PATH with the test's chebrdf first: the scripts (and the SLURM tasks, which inherit
/// the submitting environment) call `chebrdf`.
fn path_with_chebrdf() -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_chebrdf")).parent().unwrap();
    format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

fn need(tool: &str) {
    let found = Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        found,
        "{tool} is missing: scripts/test installs it (slurm-wlm, munge, parallel)"
    );
}

fn run(cmd: &mut Command, what: &str) {
    let out = cmd.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn stripped(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("elapsed_s");
    o.remove("shards");
    v
}

/// The unsharded sweep in `dir` (whole.json), stripped of its timing.
fn whole(dir: &Path) -> Value {
    let out = dir.join("whole.json");
    run(
        Command::new(env!("CARGO_BIN_EXE_chebrdf"))
            .arg("sweep")
            .args(SWEEP)
            .arg(TARGET)
            .args(["--json", "--out", "whole.json"])
            .current_dir(dir),
        "the unsharded sweep",
    );
    stripped(&out)
}

fn check_merge(dir: &Path, how: &str) {
    let merged = stripped(&dir.join("sweep.json"));
    assert_eq!(merged["points"].as_array().unwrap().len(), 16, "{how}");
    assert_eq!(
        merged,
        whole(dir),
        "{how}: the merge differs from the unsharded sweep"
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        17,
        "{how}: a header and one row per point"
    );
    for k in 1..=3 {
        assert!(
            dir.join(format!("shard_{k}.json")).is_file(),
            "{how}: shard {k}"
        );
    }
}

/// A port nobody listens on now (the kernel's pick; the cluster binds it a moment later).
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Stops the cluster's daemons (by the pids they wrote) however the test ends.
struct Cluster(PathBuf);

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(root().join("scripts/cluster/local-slurm"))
            .arg("stop")
            .arg(&self.0)
            .status();
    }
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

#[test]
fn slurm_job_array_merges_to_the_unsharded_sweep() {
    for tool in ["munged", "slurmctld", "slurmd", "sbatch", "sinfo"] {
        need(tool);
    }
    if !is_root() {
        eprintln!(
            "skipped: the one-node SLURM cluster runs its daemons as root, and this is not root"
        );
        return;
    }
    let state = TempDir::new().unwrap();
    let cluster = Cluster(state.path().to_path_buf());
    let (ctld, slurmd) = (free_port(), free_port());
    run(
        Command::new(root().join("scripts/cluster/local-slurm"))
            .arg("start")
            .arg(&cluster.0)
            .args([ctld.to_string(), slurmd.to_string()]),
        "starting the one-node SLURM cluster",
    );
    let work = TempDir::new().unwrap();
    // Bounded: a job that never leaves the queue (a daemon gone) must fail the test, not
    // hang CI; the whole run takes about 10 s.
    run(
        Command::new("timeout")
            .arg("300")
            .arg(root().join("scripts/cluster/slurm-sweep"))
            .arg(SHARDS)
            .args(SWEEP)
            .arg(TARGET)
            .env("SLURM_CONF", cluster.0.join("slurm.conf"))
            .env("PATH", path_with_chebrdf())
            .current_dir(work.path()),
        "scripts/cluster/slurm-sweep",
    );
    for k in 1..=3 {
        assert!(
            work.path().join(format!("sweep_{k}.log")).is_file(),
            "task {k}'s log"
        );
    }
    check_merge(work.path(), "SLURM");
}

#[test]
fn gnu_parallel_merges_to_the_unsharded_sweep() {
    need("parallel");
    let work = TempDir::new().unwrap();
    run(
        Command::new(root().join("scripts/cluster/parallel-sweep"))
            .args([SHARDS, ":"])
            .args(SWEEP)
            .arg(TARGET)
            .env("PATH", path_with_chebrdf())
            .current_dir(work.path()),
        "scripts/cluster/parallel-sweep",
    );
    check_merge(work.path(), "GNU parallel");
}

/// docs/cluster.md shows the scripts the tests run, each whole in one code block, and the
/// command lines they run them with.
#[test]
fn the_doc_shows_the_scripts_that_run() {
    let doc = std::fs::read_to_string(root().join("docs/cluster.md")).unwrap();
    let sweep = format!("{} {TARGET}", SWEEP.join(" "));
    for line in [
        format!("chebrdf sweep {sweep} --json --out whole.json\n"),
        format!("scripts/cluster/slurm-sweep {SHARDS} {sweep}\n"),
        format!("scripts/cluster/parallel-sweep {SHARDS} : {sweep}\n"),
    ] {
        assert!(
            doc.contains(&line),
            "docs/cluster.md lacks the test's command {line}"
        );
    }
    for f in [
        "sweep.sbatch",
        "slurm-sweep",
        "parallel-sweep",
        "local-slurm",
    ] {
        let text = std::fs::read_to_string(root().join("scripts/cluster").join(f)).unwrap();
        let block = format!("```bash\n{text}```\n");
        assert!(
            doc.contains(&block),
            "docs/cluster.md lacks scripts/cluster/{f} verbatim"
        );
    }
}
