//! `chebrdf sweep` and `sweep-merge` through the binary: parameter errors, skipped points,
//! agreement of the error figures with `sim`, the Pareto marks, the target, shards.

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

fn chebrdf() -> Command {
    Command::cargo_bin("chebrdf").expect("the binary is built")
}

fn json_of(args: &[&str]) -> Value {
    let out = chebrdf().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn fails_with(args: &[&str], needle: &str) {
    let out = chebrdf().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error:"), "{err}");
    assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
}

#[test]
fn bad_parameters_are_clear_errors() {
    fails_with(&["sweep", "--param", "w_x=16..12"], "empty range");
    fails_with(&["sweep", "--param", "w_x=12..16:0"], "STEP");
    fails_with(&["sweep", "--param", "w_bogus=1..2"], "unknown parameter");
    fails_with(&["sweep", "--param", "arg=angle,tangent"], "tangent");
    fails_with(
        &["sweep", "--param", "w_x=12,13", "--param", "w_x=14"],
        "twice",
    );
    fails_with(&["sweep", "--param", "w_x=12", "--shard", "3/2"], "--shard");
    // Beyond a parameter's accepted range (config::W_MAX = 26): refused before anything is
    // built, naming the range (issue 16).
    fails_with(
        &["sweep", "--param", "w_in=27..28", "--count", "10"],
        "outside the accepted range 4..=26 of w_in",
    );
    // Every point invalid: w_x = 4, 5 within the range, but too narrow for w_d = 24.
    fails_with(
        &["sweep", "--param", "w_x=4..5", "--count", "10"],
        "invalid configuration",
    );
}

#[test]
fn invalid_points_are_skipped_and_counted() {
    // With w_d = 24 in angle mode, w_x = 10 and 11 are too narrow (values outside a
    // parameter's own range are refused outright: `bad_parameters_are_clear_errors`).
    let v = json_of(&[
        "sweep",
        "--n-max",
        "16",
        "--param",
        "w_x=10..13",
        "--count",
        "200",
        "--json",
    ]);
    assert_eq!(v["total_points"], 4);
    assert_eq!(v["points"].as_array().unwrap().len(), 2);
    assert_eq!(v["skipped_total"], 2);
    let skipped = v["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 2);
    for s in skipped {
        assert!(s["reason"].as_str().unwrap().contains("w_x"), "{s}");
    }
}

#[test]
fn a_one_point_sweep_agrees_with_sim() {
    // sim runs the cycle-accurate driver and its own error accumulation; the sweep only the
    // bit-true model: the error figures and the event counts must be the same.
    for extra in [
        vec!["--workload", "random"],
        vec!["--workload", "hard", "--w-in", "8", "--overflow", "wrap"],
    ] {
        let mut sim_args = vec!["sim", "--json", "--count", "3000", "--n-max", "100"];
        sim_args.extend(&extra);
        let sim = json_of(&sim_args);
        let mut sw_args = vec![
            "sweep", "--json", "--count", "3000", "--n-max", "100", "--param", "w_x=16",
        ];
        sw_args.extend(&extra);
        let sw = json_of(&sw_args);
        let p = &sw["points"][0];
        let e = &p["errors"];
        assert_eq!(e["max_abs_err_lsb"], sim["max_abs_err_lsb"], "{extra:?}");
        assert_eq!(e["max_rel_err_epicentre"], sim["max_rel_err_epicentre"]);
        assert_eq!(
            e["max_err_vs_algorithm_lsb"],
            sim["quantisation"]["max_abs_err_lsb"]
        );
        assert_eq!(e["saturations"], sim["saturations"]);
        assert_eq!(e["wraps"], sim["wraps"]);
        assert_eq!(e["epicentre_samples"], sim["epicentre_samples"]);
        assert_eq!(p["latency_cycles"], sim["latency_cycles"]);
    }
}

fn sweep_json(extra: &[&str]) -> Value {
    let mut args = vec![
        "sweep",
        "--json",
        "--arg",
        "core",
        "--n-max",
        "64",
        "--count",
        "2000",
        "--param",
        "w_x=8..14:2",
        "--param",
        "w_coef=8..14:3",
        "--param",
        "micro=parallel,shared",
    ];
    args.extend(extra);
    json_of(&args)
}

fn max_err(p: &Value, key: &str) -> f64 {
    p["errors"][key].as_f64().unwrap()
}

#[test]
fn pareto_marks_and_the_target_are_consistent() {
    let v = sweep_json(&["--target-lsb", "2", "--against", "algorithm"]);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 4 * 3 * 2);
    let key = "max_err_vs_algorithm_lsb";
    let dominated = |p: &Value| {
        pts.iter().any(|q| {
            let (ga, gb) = (q["ge"].as_f64().unwrap(), p["ge"].as_f64().unwrap());
            let (ea, eb) = (max_err(q, key), max_err(p, key));
            ga <= gb && ea <= eb && (ga < gb || ea < eb)
        })
    };
    for p in pts {
        assert_eq!(p["pareto"].as_bool().unwrap(), !dominated(p), "{p}");
    }
    let t = &v["target"];
    let within: Vec<&Value> = pts.iter().filter(|p| max_err(p, key) <= 2.0).collect();
    match t["found"].as_u64() {
        Some(i) => {
            let f = &pts[i as usize];
            assert!(max_err(f, key) <= 2.0);
            let ge = f["ge"].as_f64().unwrap();
            assert!(within.iter().all(|p| p["ge"].as_f64().unwrap() >= ge));
            // The cheapest within the target is on the front.
            assert!(f["pareto"].as_bool().unwrap());
        }
        None => assert!(within.is_empty()),
    }
    // Wider words never make the estimate smaller (same micro-architecture, same w_coef).
    for p in pts {
        for q in pts {
            let same = ["w_coef", "micro"]
                .iter()
                .all(|k| p["values"][k] == q["values"][k]);
            let (wp, wq): (u32, u32) = (
                p["values"]["w_x"].as_str().unwrap().parse().unwrap(),
                q["values"]["w_x"].as_str().unwrap().parse().unwrap(),
            );
            if same && wp < wq {
                assert!(p["lut4"].as_u64() <= q["lut4"].as_u64(), "{p} vs {q}");
            }
        }
    }
}

#[test]
fn an_unreachable_target_says_so() {
    let out = chebrdf()
        .args([
            "sweep",
            "--arg",
            "core",
            "--n-max",
            "64",
            "--count",
            "500",
            "--param",
            "w_x=8,9",
            "--target-lsb",
            "0",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("NO point"), "{text}");
}

#[test]
fn shards_merge_into_the_whole_sweep() {
    let dir = TempDir::new().unwrap();
    let whole = sweep_json(&[]);
    let mut files = Vec::new();
    for k in 1..=3 {
        let f = dir.path().join(format!("s{k}.json"));
        let shard = format!("{k}/3");
        let v = sweep_json(&["--shard", &shard]);
        std::fs::write(&f, serde_json::to_vec(&v).unwrap()).unwrap();
        files.push(f);
    }
    let csv = dir.path().join("merged.csv");
    let mut args = vec!["sweep-merge".to_string(), "--json".into()];
    args.extend(files.iter().map(|f| f.display().to_string()));
    args.extend(["--csv".into(), csv.display().to_string()]);
    let merged = json_of(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let strip = |v: &Value| {
        let mut pts = v["points"].clone();
        for p in pts.as_array_mut().unwrap() {
            p.as_object_mut().unwrap().remove("pareto");
        }
        pts
    };
    assert_eq!(strip(&merged), strip(&whole));
    // The front is recomputed over the whole sweep after the merge.
    let marks = |v: &Value| -> Vec<bool> {
        v["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["pareto"].as_bool().unwrap())
            .collect()
    };
    assert_eq!(marks(&merged), marks(&whole));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 24);
    assert!(text.starts_with("w_x,w_coef,micro,index,"));

    // A missing or repeated shard is refused.
    let two: Vec<String> = files[..2].iter().map(|f| f.display().to_string()).collect();
    let mut a = vec!["sweep-merge"];
    a.extend(two.iter().map(String::as_str));
    fails_with(&a, "missing");
    let f0 = files[0].display().to_string();
    fails_with(&["sweep-merge", &f0, &f0], "twice");
}

/// docs/cluster.md's promise: the shards of a sweep (run as the SLURM and GNU parallel
/// examples run them, `--shard K/N --json --out shard_K.json`), merged by `sweep-merge`,
/// are exactly the unsharded sweep. Only the timing (`elapsed_s`) and the provenance of the
/// result (`shards`: [1] for one run, every shard for a merge) may differ. The grid has
/// invalid points (skipped, with reasons), a target, and a number of points that the shard
/// count does not divide.
#[test]
fn merged_shards_are_exactly_the_unsharded_sweep() {
    let dir = TempDir::new().unwrap();
    let base = [
        "sweep",
        "--n-max",
        "64",
        "--count",
        "400",
        "--param",
        "w_x=10..13",
        "--param",
        "w_coef=9,12,16",
        "--param",
        "micro=parallel,shared",
        "--target-lsb",
        "3",
    ];
    let whole = dir.path().join("whole.json");
    let mut args = base.to_vec();
    args.extend(["--json", "--out", whole.to_str().unwrap()]);
    json_of(&args);
    let n = 5;
    let mut shards = Vec::new();
    for k in 1..=n {
        let f = dir.path().join(format!("shard_{k}.json"));
        let shard = format!("{k}/{n}");
        let mut args = base.to_vec();
        args.extend(["--shard", &shard, "--json", "--out", f.to_str().unwrap()]);
        json_of(&args);
        shards.push(f.display().to_string());
    }
    let merged = dir.path().join("merged.json");
    let mut args = vec!["sweep-merge", "--target-lsb", "3", "--json"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let printed = json_of(&args);

    let strip = |mut v: Value| {
        let o = v.as_object_mut().unwrap();
        o.remove("elapsed_s");
        o.remove("shards");
        v
    };
    let read = |p: &std::path::Path| -> Value {
        serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
    };
    let (whole, merged) = (read(&whole), read(&merged));
    assert_eq!(printed, merged, "--json and --out hold the same result");
    assert!(
        whole["skipped_total"].as_u64().unwrap() > 0,
        "the grid has invalid points"
    );
    assert_eq!(whole["shards"], serde_json::json!([1]));
    let all: Vec<usize> = (1..=n).collect();
    assert_eq!(merged["shards"], serde_json::json!(all));
    assert_eq!(strip(merged), strip(whole));
}
