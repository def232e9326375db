//! Pipelining to a clock (`--target-mhz`, SPEC section 11) on the command line: the
//! estimate meets the clock with a longer latency and the same interval, each stage's
//! sub-stage paths fit the period (a bound computed here from the clock, not read back),
//! the vector set carries the cuts (also where the clock needs none), and a clock the parts
//! cannot reach is refused.

mod common;

use common::{chebrdf, json_of};
use tempfile::TempDir;

/// One period at `mhz` on the HX8K, less the register overhead (cost::T_REG_NS = 1.2 ns).
fn budget_ns(mhz: f64) -> f64 {
    1000.0 / mhz - 1.2
}

#[test]
fn estimate_meets_40_mhz_with_a_longer_latency_and_the_same_interval() {
    let base = json_of("estimate", &[]);
    assert_eq!(base["latency_cycles"], 5);
    assert!(base["fmax_mhz"].as_f64().unwrap() < 40.0);
    for (mhz, unit) in [(40.0, "paper"), (50.0, "paper"), (40.0, "explog")] {
        let e = json_of(
            "estimate",
            &["--target-mhz", &mhz.to_string(), "--unit", unit],
        );
        let fmax = e["fmax_mhz"].as_f64().unwrap();
        assert!(fmax >= mhz, "{unit} at {mhz} MHz: Fmax {fmax}");
        assert_eq!(e["initiation_interval"], 1);
        let stages = e["stages"].as_array().unwrap();
        let depths: u64 = stages.iter().map(|s| s["depth"].as_u64().unwrap()).sum();
        assert_eq!(e["latency_cycles"].as_u64().unwrap(), depths);
        assert!(depths > stages.len() as u64, "{unit} at {mhz}: nothing cut");
        for s in stages {
            let subs = s["sub_paths_ns"].as_array().map_or(vec![], |v| v.clone());
            for p in &subs {
                assert!(p.as_f64().unwrap() <= budget_ns(mhz) + 1e-9, "{s}");
            }
            if s["depth"].as_u64().unwrap() > 1 {
                assert_eq!(subs.len() as u64, s["depth"].as_u64().unwrap(), "{s}");
            }
        }
    }
    let paper = json_of("estimate", &["--target-mhz", "40"]);
    assert!(paper["latency_cycles"].as_u64().unwrap() > 5);
}

#[test]
fn an_export_of_a_pipelined_unit_carries_its_cuts() {
    let dir = TempDir::new().unwrap();
    let out = dir.path().join("v");
    let st = chebrdf()
        .args(["export", "--target-mhz", "40", "--count", "50", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let cuts = m["cuts"].as_array().expect("cuts in the manifest");
    let depth: u64 = cuts.iter().map(|c| c["depth"].as_u64().unwrap()).sum();
    assert_eq!(m["latency"].as_u64().unwrap(), depth);
    assert_eq!(m["config"]["target_mhz"], 40.0);
    let params = std::fs::read_to_string(out.join("params.vh")).unwrap();
    assert!(params.contains("`define CHEBRDF_CUTS"));
    assert!(params.contains(&format!("LATENCY          = {depth:>10}")));
    // Without the flag the set has no trace of cuts (vectors/ stays byte for byte).
    let plain = dir.path().join("p");
    let st = chebrdf()
        .args(["export", "--count", "50", "--out"])
        .arg(&plain)
        .output()
        .unwrap();
    assert!(st.status.success());
    let p = std::fs::read_to_string(plain.join("params.vh")).unwrap();
    assert!(!p.contains("CUT_") && !p.contains("DEPTH_"));
    let m = std::fs::read_to_string(plain.join("manifest.json")).unwrap();
    assert!(!m.contains("cuts") && !m.contains("target_mhz"));
}

/// A clock every stage meets without a cut (`--target-mhz 5`) still makes a pipelined set:
/// params.vh defines CHEBRDF_CUTS with every `CUT_*` 0 and every `DEPTH_*` 1, the manifest
/// lists `cuts` (one register a stage: the latency is the stage count), and the RTL passes
/// it (Icarus), for both units.
#[test]
fn a_clock_that_needs_no_cut_still_writes_the_cuts() {
    let dir = TempDir::new().unwrap();
    for unit in ["paper", "explog"] {
        let out = dir.path().join(unit);
        let st = chebrdf()
            .args([
                "export",
                "--target-mhz",
                "5",
                "--count",
                "40",
                "--unit",
                unit,
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
        let cuts = m["cuts"].as_array().expect("cuts in the manifest");
        assert!(cuts.iter().all(|c| c["depth"] == 1), "{unit}: {cuts:?}");
        assert_eq!(m["latency"].as_u64().unwrap(), cuts.len() as u64, "{unit}");
        let params = std::fs::read_to_string(out.join("params.vh")).unwrap();
        assert!(params.contains("`define CHEBRDF_CUTS"), "{unit}");
        let mut names = 0;
        for line in params.lines() {
            let Some(rest) = line.strip_prefix("localparam integer ") else {
                continue;
            };
            let (name, v) = rest.split_once('=').unwrap();
            let v: i64 = v.split(';').next().unwrap().trim().parse().unwrap();
            let name = name.trim();
            if name.starts_with("CUT_") {
                assert_eq!(v, 0, "{unit}: {name}");
                names += 1;
            } else if name.starts_with("DEPTH_") {
                assert_eq!(v, 1, "{unit}: {name}");
                names += 1;
            }
        }
        assert!(names > 10, "{unit}: {names} CUT_/DEPTH_ names");
        let st = chebrdf()
            .args(["cosim", "--sim", "icarus"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{unit}: {}{}",
            String::from_utf8_lossy(&st.stdout),
            String::from_utf8_lossy(&st.stderr)
        );
    }
}

#[test]
fn an_unreachable_or_bad_clock_is_an_error() {
    for (args, says) in [
        (&["--target-mhz", "300"][..], "cannot be met"),
        (&["--target-mhz", "0"][..], "target_mhz"),
        (&["--target-mhz", "nan"][..], "target_mhz"),
        (&["--target-mhz", "40", "--micro", "shared"][..], "shared"),
    ] {
        let out = chebrdf().arg("estimate").args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error:") && err.contains(says),
            "{args:?}: {err}"
        );
    }
}

/// The sweep takes the clock and the part as parameters: the same errors at every clock
/// (cuts change no value), a latency that grows with the clock, each point's Fmax at least
/// its target, and the UP5K (slower fabric) needing more cuts for the same clock.
#[test]
fn the_sweep_reads_area_and_latency_at_a_clock() {
    let r = json_of(
        "sweep",
        &[
            "--param",
            "target_mhz=none,20,40",
            "--param",
            "part=hx8k,up5k",
            "--count",
            "3000",
        ],
    );
    let points = r["points"].as_array().unwrap();
    // 40 MHz is beyond the UP5K's LUT multipliers (a product alone is longer than 25 ns
    // there): that point is skipped, saying so.
    assert_eq!(points.len(), 5);
    let skipped = r["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 1);
    assert!(
        skipped[0]["reason"]
            .as_str()
            .unwrap()
            .contains("cannot be met on the up5k")
    );
    let err0 = &points[0]["errors"]["max_abs_err_lsb"];
    let mut lat = std::collections::BTreeMap::new();
    for p in points {
        assert_eq!(&p["errors"]["max_abs_err_lsb"], err0);
        let v = &p["values"];
        let (t, part) = (
            v["target_mhz"].as_str().unwrap(),
            v["part"].as_str().unwrap(),
        );
        if let Ok(f) = t.parse::<f64>() {
            assert!(p["fmax_mhz"].as_f64().unwrap() >= f, "{p}");
        }
        lat.insert(
            (part.to_string(), t.to_string()),
            p["latency_cycles"].as_u64().unwrap(),
        );
    }
    let l = |p: &str, t: &str| lat[&(p.to_string(), t.to_string())];
    assert!(l("hx8k", "none") < l("hx8k", "20") && l("hx8k", "20") < l("hx8k", "40"));
    assert!(l("up5k", "20") > l("hx8k", "20"));
}
