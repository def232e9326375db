//! The OBJ loader on the shared meshes and on hand-written files, and the renders.

use assert_cmd::Command;
use chebrdf::device::config::{Config, FrontEnd};
use chebrdf::device::design::Design;
use chebrdf::inputs::obj::{self, ObjError};
use chebrdf::inputs::workload::sphere_light;
use chebrdf::models::ideal::ideal;
use chebrdf::study::render::{self, Camera, Options, Scene, Up};
use std::path::PathBuf;

fn data() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("skipped: {} is absent", d.display());
        None
    }
}

fn unit(v: [f64; 3]) -> bool {
    ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - 1.0).abs() < 1e-12
}

#[test]
fn teapot_and_bunny_load_with_computed_normals() {
    let Some(d) = data() else { return };
    let t = obj::load(&d.join("teapot.obj")).unwrap();
    assert_eq!(t.positions.len(), 480);
    assert_eq!(t.triangles.len(), 880);
    // No vn in the file: one computed normal per distinct position.
    assert!(t.computed_normals > 0 && t.computed_normals <= 480);
    assert!(t.normals.iter().all(|n| unit(*n)));
    assert!(
        t.triangles
            .iter()
            .flatten()
            .all(|c| c.v < 480 && c.n < t.normals.len())
    );
    let b = obj::load(&d.join("bunny.obj")).unwrap();
    assert_eq!(b.positions.len(), 252);
    assert!(!b.triangles.is_empty() && b.normals.iter().all(|n| unit(*n)));
}

#[test]
fn hand_written_objs() {
    // A unit quad without normals, as one 4-corner face in v/vt form: two triangles, and
    // the computed normals are the face's (+z for counter-clockwise corners).
    let m = obj::parse("# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\n")
        .unwrap();
    assert_eq!(m.triangles.len(), 2);
    assert_eq!(m.computed_normals, 4);
    for c in m.triangles.iter().flatten() {
        assert_eq!(m.normals[c.n], [0.0, 0.0, 1.0]);
    }
    // v//vn with negative indices, and a pentagon as a fan of three.
    let m = obj::parse(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 2 0\nv 0 1 0\nvn 0 0 -3\nf -5//-1 -4//-1 -3//-1 -2//-1 -1//-1\n",
    )
    .unwrap();
    assert_eq!(m.triangles.len(), 3);
    assert_eq!(m.computed_normals, 0);
    assert_eq!(m.normals, vec![[0.0, 0.0, -1.0]]);
    // Bad index: named with its line.
    let e = obj::parse("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n").unwrap_err();
    assert!(
        matches!(
            e,
            ObjError::Index {
                line: 5,
                index: 4,
                count: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("line 5"));
    let e = obj::parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n").unwrap_err();
    assert!(matches!(e, ObjError::Index { index: -4, .. }), "{e}");
    // Malformed lines.
    for bad in [
        "v 1 2\n",
        "v 1 2 nan\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/ 2/ 3/ /1\n",
        "vn 0 0 0\n",
        "v 0 0 0\n",
    ] {
        assert!(obj::parse(bad).is_err(), "accepted {bad:?}");
    }
}

/// The sphere at n = 8: the brightest specular pixel of the reference is where the half
/// vector equals the normal, computed here: N = H = normalize(L + V) seen along z.
#[test]
fn sphere_highlight_sits_where_h_equals_n() {
    let size = 201u32;
    let g = render::sphere_gbuffer(size, Camera::Ortho);
    let l = sphere_light();
    let h = {
        let s = [l[0], l[1], l[2] + 1.0];
        let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        s.map(|c| c / len)
    };
    // The screen window is [-1.05, 1.05]^2 with y up.
    let want_i = ((h[0] / 1.05 + 1.0) / 2.0 * f64::from(size)).floor() as i64;
    let want_j = ((1.0 - h[1] / 1.05) / 2.0 * f64::from(size)).floor() as i64;
    let mut best = (-1.0, 0i64, 0i64);
    for j in 0..size {
        for i in 0..size {
            if let Some(p) = g.px[(j * size + i) as usize] {
                let s = ideal(&p.sample(FrontEnd::Blinn, 8));
                if s > best.0 {
                    best = (s, i64::from(i), i64::from(j));
                }
            }
        }
    }
    assert!(
        (best.1 - want_i).abs() <= 1 && (best.2 - want_j).abs() <= 1,
        "{best:?} vs ({want_i}, {want_j})"
    );
    assert!(best.0 > 0.999, "{best:?}");
    // The reference image is saturated white there.
    let d = Design::new(&Config::default()).unwrap();
    let shot = render::shoot(&d, &g, 8);
    assert_eq!(
        shot.reference.get(best.1 as u32, best.2 as u32),
        [255, 255, 255]
    );
    // The worst pixel lies at the device's cut, where cos^8 is still ~57 LSB.
    let w = shot.summary.worst.clone().unwrap();
    assert!((w.gamma_deg - shot.summary.cut_deg).abs() < 0.3, "{w:?}");
    assert_eq!(w.device_lsb, 0.0);
    assert!(shot.summary.image_max_abs_lsb >= 50);
    assert!(shot.summary.ciede2000_max > 5.0);
}

#[test]
fn render_cli_writes_images_and_summaries() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("sphere");
    Command::cargo_bin("chebrdf")
        .unwrap()
        .args([
            "render", "--scene", "sphere", "--n", "8,32", "--size", "48", "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    for f in [
        "n8_reference.png",
        "n8_device.png",
        "n8_diff.png",
        "n32_diff.png",
        "strip.png",
        "summary.txt",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(j["shots"].as_array().unwrap().len(), 2);
    assert_eq!(j["shots"][1]["n"], 32);
    // Errors: an unknown scene, a malformed mesh, core mode.
    Command::cargo_bin("chebrdf")
        .unwrap()
        .args(["render", "--scene", "cube", "--n", "8", "--out"])
        .arg(t.path().join("x"))
        .assert()
        .failure();
    let bad = t.path().join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let a = Command::cargo_bin("chebrdf")
        .unwrap()
        .args(["render", "--n", "8", "--scene"])
        .arg(&bad)
        .arg("--out")
        .arg(t.path().join("y"))
        .assert()
        .failure();
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.starts_with("error:") && err.contains("line 3"), "{err}");
    assert!(!t.path().join("y").exists());
    Command::cargo_bin("chebrdf")
        .unwrap()
        .args(["render", "--n", "8", "--arg", "core", "--out"])
        .arg(t.path().join("z"))
        .assert()
        .failure();
}

#[test]
fn teapot_renders() {
    let Some(d) = data() else { return };
    let design = Design::new(&Config::default()).unwrap();
    let mut o = Options::new(Scene::Obj(d.join("teapot.obj")), vec![8, 128]);
    o.size = 64;
    o.up = Up::Z;
    let r = render::render(&design, &o).unwrap();
    assert_eq!(r.camera, Camera::Perspective);
    for s in &r.shots {
        // The teapot covers a good part of the frame, and the highlight is there.
        assert!(s.summary.pixels > 64 * 64 / 8, "{}", s.summary.pixels);
        assert!(s.summary.highlight_pixels > 0);
    }
    // Files come out for a mesh too.
    let files = render::files(&r).unwrap();
    assert!(
        files
            .iter()
            .any(|(n, b)| n == "strip.png" && &b[1..4] == b"PNG")
    );
}
