//! The report's numbers come from the models: a figure recomputed independently, and the
//! device row against `sim::run` on the same samples.

use chebrdf::device::config::Config;
use chebrdf::device::design::Design;
use chebrdf::inputs::source::SampleSource;
use chebrdf::runs::sim;
use chebrdf::study::methods::{Device, FULL, Kind, Method};
use chebrdf::study::report::{self, highlight_workload, method_rows};
use std::f64::consts::FRAC_PI_2;

/// Schlick's max error at n = 32, recomputed here on a fine grid of the angle from the
/// closed form (not through `methods`), against the report's row on its workload.
#[test]
fn schlick_row_matches_a_fine_grid() {
    let n = 32u32;
    let nf = f64::from(n);
    let grid = 400_000;
    let (mut worst, mut at) = (0f64, 0f64);
    for i in 0..=grid {
        let g = FRAC_PI_2 * i as f64 / grid as f64;
        let c = g.cos();
        let schlick = c / (nf - nf * c + c);
        let e = (schlick - c.powi(32)).abs() * 255.0;
        if e > worst {
            worst = e;
            at = g;
        }
    }
    let work = highlight_workload(&[n], 1024, 256, 7);
    let rows = method_rows(&work, &[n], 256, &[]);
    let row = rows.iter().find(|r| r.name == "schlick").unwrap();
    // The workload samples the angle at random points about 1e-3 rad apart: its maximum
    // sits just below the grid's (the error is smooth at its peak).
    assert!(
        row.max_abs_lsb <= worst + 1e-6,
        "{} > {worst}",
        row.max_abs_lsb
    );
    assert!(
        worst - row.max_abs_lsb < 0.01,
        "{} vs {worst}",
        row.max_abs_lsb
    );
    assert!((row.worst_gamma_deg - at.to_degrees()).abs() < 0.5);
    // Schlick is monotone and needs one divider.
    assert_eq!(row.max_rise_lsb, 0.0);
    assert_eq!(row.dividers, 1);
    // The Markdown table carries the same figure.
    let table = report::method_table(&rows);
    assert!(
        table.contains(&format!("| schlick | {:.3} |", row.max_abs_lsb)),
        "{table}"
    );
}

/// The device row's max error, mean error and epicentre error are what `sim::run` reports
/// for the same samples and design.
#[test]
fn device_row_equals_sim_run() {
    let ns = [1, 8, 32, 128, 512, 1000];
    let work = highlight_workload(&ns, 192, 64, 3);
    let design = Design::new(&Config::default()).unwrap();
    let devices = vec![Device::new(design.clone())];
    let rows = method_rows(&work, &ns, 64, &devices);
    let row = rows
        .iter()
        .find(|r| r.name == "device-angle-cheb-c1")
        .unwrap();
    let r = sim::run(
        &design,
        &sim::Options {
            samples: SampleSource::Given(work.clone()),
            seed: 1,
            dump: None,
            vcd: None,
            progress: false,
            kernel: chebrdf::models::fast::Kernel::Auto,
        },
    )
    .unwrap();
    assert!(r.bit_exact);
    assert_eq!(row.max_abs_lsb, r.max_abs_err_lsb);
    assert_eq!(row.max_rel_epicentre, r.max_rel_err_epicentre);
    assert!((row.mean_abs_lsb - r.mean_abs_err_lsb).abs() < 1e-9);
    // The cut at the parabola's zero crossing: the documented ~60 LSB.
    assert!(
        row.max_abs_lsb > 50.0 && row.max_abs_lsb < 62.0,
        "{}",
        row.max_abs_lsb
    );
    // Monotone on the plane sweep, and an area from the estimate.
    assert_eq!(row.max_rise_lsb, 0.0);
    assert!(row.estimate.unwrap().cost.ge > 1000.0);
}

/// The piecewise quadratic with 8 segments reaches half an LSB (its cut at the angle where
/// cos^n falls below half an LSB), the single minimax quadratic does not.
#[test]
fn quadratic_bounds() {
    for n in [2u32, 50, 700] {
        let p8 = Method::new(Kind::Piecewise(8));
        let mq = Method::new(Kind::MinimaxQuad);
        let (mut e8, mut eq) = (0f64, 0f64);
        for i in 0..=20_000 {
            let x = FRAC_PI_2 * i as f64 / 20_000.0;
            let g = x.cos().powi(n as i32);
            e8 = e8.max((p8.eval_x(x, n) - g).abs() * FULL);
            eq = eq.max((mq.eval_x(x, n) - g).abs() * FULL);
        }
        assert!(e8 <= 0.5 + 1e-9, "n = {n}: piecewise-8 {e8}");
        assert!(eq > 5.0 && eq < 20.0, "n = {n}: minimax quadratic {eq}");
    }
}

/// `report --quick` writes every file, and refuses to overwrite a directory that is not a
/// report.
#[test]
fn quick_report_writes_its_directory() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("rep");
    let mut o = report::Options::quick();
    o.ns = vec![1, 32, 1000];
    o.near = 32;
    o.far = 8;
    o.width_ns = vec![8, 512];
    o.widths = Vec::new();
    o.scene_size = 32;
    let r = report::run(&o, &out).unwrap();
    for f in [
        "report.md",
        "report.json",
        "error_vs_angle.svg",
        "error_vs_angle.png",
        "error_vs_width.svg",
        "error_vs_width.png",
        "area_vs_error.svg",
        "area_vs_error.png",
        "error_by_band.svg",
        "error_by_band.png",
        "sphere_strip.png",
        "sphere_strip_explog.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## Is there a visual difference?") && md.contains("| device-cosine-cheb |")
    );
    // Five paper-unit devices and the explog unit.
    assert_eq!(r.rows.len(), Kind::ALL.len() + 6);
    // The side-by-side table: the explog unit within 1 LSB where the paper unit is far off,
    // both monotone.
    assert!(md.contains("## The two units side by side"));
    let [paper, explog] = &r.units[..] else {
        panic!("two units")
    };
    assert!(paper.max_abs_lsb > 30.0 && explog.max_abs_lsb <= 1.0);
    assert!(explog.correctly_rounded > paper.correctly_rounded);
    assert_eq!((paper.max_rise_lsb, explog.max_rise_lsb), (0.0, 0.0));
    assert_eq!(explog.bram, 0);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["samples"], 3 * 40);
    // Per method, the max error per band of n; the devices also with float inputs.
    let rows = json["rows"].as_array().unwrap();
    for row in rows {
        let bands = row["bands"].as_array().unwrap();
        assert_eq!(bands.len(), report::BANDS.len());
        let worst = bands
            .iter()
            .filter_map(|b| b["max_abs_lsb"].as_f64())
            .fold(0.0, f64::max);
        assert_eq!(
            worst,
            row["max_abs_lsb"].as_f64().unwrap(),
            "{}",
            row["name"]
        );
        let is_device = row["name"].as_str().unwrap().starts_with("device-");
        assert_eq!(row["algorithm"].is_object(), is_device, "{}", row["name"]);
    }
    assert!(md.contains("### Error by band of n") && md.contains("* best for n 8-63: "));
    // A second run replaces it; a foreign directory is refused.
    report::run(&o, &out).unwrap();
    let foreign = t.path().join("mine");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "keep").unwrap();
    assert!(report::run(&o, &foreign).is_err());
    assert_eq!(
        std::fs::read_to_string(foreign.join("notes.txt")).unwrap(),
        "keep"
    );
}
