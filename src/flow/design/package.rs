//! The package `design --out DIR` writes, all at once (`io::plot::write_dir`: staged beside
//! the destination, renamed into place complete; an existing directory is replaced only if
//! it is an earlier package, one holding `design.json`).
//!
//! ```text
//!   DIR/rtl/chebrdf_top.v      the wrapper, parameters fixed (wrapper.rs)
//!   DIR/rtl/brdf_*.v           the unit's reference RTL
//!   DIR/rtl/*.hex              its tables (read from rtl/ by the wrapper)
//!   DIR/vectors/               an exported set (stim, expect, params.vh, tables, manifest)
//!   DIR/vectors/tb_brdf.v      the reference testbench (CHEBRDF_TOP: drives chebrdf_top)
//!   DIR/Makefile               lint (verilator -Wall), Icarus and Verilator co-simulation
//!   DIR/design.json, design.md, pareto.svg
//! ```

use super::run::Decision;
use super::space::UNITS;
use super::{Basis, Candidate, DesignError, Result};
use crate::device::config::Unit;
use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::io::plot::{Figure, PALETTE, Panel, Series, Style};
use crate::models::estimate::{Estimate, estimate};
use crate::rtl::{cosim, export};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

pub const FORMAT: &str = "chebrdf-design-1";
/// Samples of the package's vector set (the scene's first ones, or a generated workload).
pub const VECTOR_SAMPLES: u64 = 2000;

/// design.json.
#[derive(Serialize)]
pub struct DesignJson<'a> {
    pub format: &'static str,
    pub decision: &'a Decision,
    /// The chosen unit's certificate (the bound's parts, where it is reached), when its
    /// error is certified.
    pub certificate: Option<serde_json::Value>,
    pub estimate: &'a Estimate,
    /// The points on the Pareto front (cells against error) of those judged.
    pub pareto: Vec<&'a Candidate>,
    pub files: Vec<String>,
    pub commands: Vec<String>,
}

const MAKEFILE: &str = r#"# Re-runs the co-simulation of chebrdf_top (rtl/) on the vector set (vectors/) in Icarus
# Verilog and in Verilator, and lints the RTL; chebrdf is not needed. `make` runs all three;
# each simulator target fails unless the testbench prints RESULT: PASS.
RTL := $(sort $(wildcard rtl/*.v))
TB := vectors/tb_brdf.v

.PHONY: all lint icarus verilator clean
all: lint icarus verilator

lint:
	verilator --lint-only -Wall --top-module chebrdf_top $(RTL)

build/icarus/tb: $(RTL) $(TB) vectors/params.vh
	mkdir -p build/icarus
	iverilog -g2012 -DCHEBRDF_TOP -s tb_brdf -I vectors -o $@ $(RTL) $(TB)

icarus: build/icarus/tb
	cd rtl && vvp -n ../build/icarus/tb +vectors=../vectors > ../build/icarus.log
	cat build/icarus.log
	grep -q '^RESULT: PASS' build/icarus.log

build/verilator/Vtb_brdf: $(RTL) $(TB) vectors/params.vh
	verilator --binary --timing -j 2 -DCHEBRDF_TOP -Ivectors --top-module tb_brdf \
		--Mdir build/verilator $(RTL) $(TB) > build-verilator.log || (cat build-verilator.log; false)
	rm -f build-verilator.log

verilator: build/verilator/Vtb_brdf
	cd rtl && ../build/verilator/Vtb_brdf +vectors=../vectors > ../build/verilator.log
	cat build/verilator.log
	grep -q '^RESULT: PASS' build/verilator.log

clean:
	rm -rf build
"#;

/// Writes the package of `decision` to `out`; the files' names.
pub fn write(
    decision: &Decision,
    samples: &SampleSource,
    out: &Path,
    command: &str,
) -> Result<Vec<String>> {
    let c = &decision.chosen.candidate;
    let d = Design::new(&c.config)?;
    let unit = d.cfg.unit;
    let mut files: Vec<(String, Vec<u8>)> = vec![];

    // The vector set, exported into a temporary directory and carried over.
    let tmp = tempfile::Builder::new()
        .prefix("chebrdf-design-")
        .tempdir()
        .map_err(|e| crate::Error::io(std::env::temp_dir(), e))?;
    let vec_dir = tmp.path().join("vectors");
    let source = match samples {
        SampleSource::Csv { path, any_n, .. } => SampleSource::Csv {
            path: path.clone(),
            count: Some(VECTOR_SAMPLES),
            any_n: *any_n,
        },
        SampleSource::Generated { workload, seed, .. } => SampleSource::Generated {
            workload: *workload,
            count: VECTOR_SAMPLES,
            seed: *seed,
        },
        SampleSource::Given(v) => SampleSource::Given(v.clone()),
    };
    export::export(
        &d,
        &export::Options {
            samples: source,
            seed: 1,
            mid_reset: export::MidReset::Auto,
            source: "chebrdf design".into(),
            vcd: None,
            force: false,
            directed: false,
        },
        &vec_dir,
    )?;
    let read = |p: &Path| std::fs::read(p).map_err(|e| DesignError::Model(crate::Error::io(p, e)));
    let mut names: Vec<String> = std::fs::read_dir(&vec_dir)
        .map_err(|e| crate::Error::io(&vec_dir, e))?
        .filter_map(|e| e.ok().and_then(|e| e.file_name().into_string().ok()))
        .collect();
    names.sort();
    let tables: &[&str] = match unit {
        Unit::Paper => &[export::ROM_HEX],
        Unit::Explog => &[export::LOG_ROM_HEX, export::EXP_ROM_HEX],
    };
    // The explog unit has no per-n ROM: its package leaves the ROM's module out.
    let without_rom = match unit {
        Unit::Paper => false,
        Unit::Explog => true,
    };
    for n in &names {
        let bytes = read(&vec_dir.join(n))?;
        if tables.contains(&n.as_str()) {
            files.push((format!("rtl/{n}"), bytes.clone()));
        }
        files.push((format!("vectors/{n}"), bytes));
    }
    let params_vh = String::from_utf8_lossy(&read(&vec_dir.join(export::PARAMS_VH))?).into_owned();

    // The RTL: the unit's files, the wrapper, the testbench.
    let rtl = cosim::default_rtl_dir();
    for p in cosim::rtl_sources(&rtl).map_err(|e| DesignError::Requirement(e.to_string()))? {
        let name = p
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        if name == "tb_brdf.v" {
            files.push(("vectors/tb_brdf.v".into(), read(&p)?));
        } else if name.starts_with("brdf_") && !(without_rom && name == "brdf_coeff_rom.v") {
            files.push((format!("rtl/{name}"), read(&p)?));
        }
    }
    let describe = crate::device::describe::short(&d);
    let top = super::wrapper::top(&params_vh, unit, &describe.replace('\n', " "))
        .map_err(DesignError::Requirement)?;
    files.push(("rtl/chebrdf_top.v".into(), top.into_bytes()));
    files.push(("Makefile".into(), MAKEFILE.as_bytes().to_vec()));

    // The plot, the JSON and the page.
    let fig = pareto_figure(decision);
    files.push(("pareto.svg".into(), fig.svg()?));
    let est = estimate(&d, decision.requirement.part);
    let certificate = match c.basis {
        Some(Basis::Certified) => {
            super::judge::certificate_json(&d, &decision.requirement.serve.exponents())?
        }
        _ => None,
    };
    let mut names: Vec<String> = files.iter().map(|f| f.0.clone()).collect();
    names.extend(["design.json".into(), "design.md".into()]);
    names.sort();
    let commands = vec![command.to_string(), format!("make -C {}", out.display())];
    let j = DesignJson {
        format: FORMAT,
        decision,
        certificate,
        estimate: &est,
        pareto: pareto(&decision.candidates),
        files: names.clone(),
        commands,
    };
    let mut json = serde_json::to_vec_pretty(&j).expect("the package's record serialises");
    json.push(b'\n');
    files.push(("design.md".into(), markdown(&j, &describe).into_bytes()));
    files.push(("design.json".into(), json));
    crate::io::plot::write_dir(out, &files, "design.json")?;
    Ok(names)
}

/// The judged points no other judged point beats on both cells and error.
pub fn pareto(all: &[Candidate]) -> Vec<&Candidate> {
    let judged: Vec<&Candidate> = all.iter().filter(|c| c.err_lsb.is_some()).collect();
    let mut front: Vec<&Candidate> = judged
        .iter()
        .copied()
        .filter(|a| {
            let (ca, ea) = (a.cells, a.err_lsb.unwrap_or(f64::INFINITY));
            !judged.iter().any(|b| {
                let (cb, eb) = (b.cells, b.err_lsb.unwrap_or(f64::INFINITY));
                cb <= ca && eb <= ea && (cb < ca || eb < ea)
            })
        })
        .collect();
    front.sort_by_key(|c| c.cells);
    front.dedup_by(|a, b| a.cells == b.cells && a.err_lsb == b.err_lsb);
    front
}

/// Cells against error of every screened point, per unit, with the front, the chosen one
/// and the target.
fn pareto_figure(d: &Decision) -> Figure {
    let r = &d.requirement;
    let err = |c: &Candidate| c.err_lsb.or(c.lower_lsb).or(c.screen_lsb);
    let pts = |space: &str| -> Vec<(f64, f64)> {
        d.candidates
            .iter()
            .filter(|c| c.space == space)
            .filter_map(|c| err(c).map(|e| (c.cells as f64, e.max(1e-3))))
            .collect()
    };
    let all: Vec<(f64, f64)> = UNITS.iter().flat_map(|u| pts(u.name())).collect();
    let xmax = all.iter().map(|p| p.0).fold(1.0, f64::max) * 1.05;
    let xmin = all.iter().map(|p| p.0).fold(xmax, f64::min) * 0.95;
    let ymax = all.iter().map(|p| p.1).fold(r.target_lsb, f64::max) * 1.5;
    let ymin = all.iter().map(|p| p.1).fold(r.target_lsb, f64::min) / 1.5;
    let front: Vec<(f64, f64)> = pareto(&d.candidates)
        .iter()
        .filter_map(|c| err(c).map(|e| (c.cells as f64, e)))
        .collect();
    let ch = &d.chosen.candidate;
    Figure {
        caption: format!(
            "chebrdf design: the points judged, {} at {} (estimated cells)",
            r.part,
            r.target_mhz
                .map_or("no target clock".to_string(), |f| format!("{f} MHz"))
        ),
        footnote: format!(
            "error against {} (certified where judged, else observed on the samples); dashed: the target {} LSB",
            r.against, r.target_lsb
        ),
        grid: (1, 1),
        size: (900, 560),
        panels: vec![Panel {
            title: String::new(),
            x_label: "cells (LUT4 + CARRY + DFF, estimated)".into(),
            y_label: format!("max error against {} (LSB)", r.against),
            x_range: (xmin, xmax),
            y_range: (ymin, ymax),
            log_x: false,
            log_y: true,
            series: UNITS
                .iter()
                .enumerate()
                .map(|(i, u)| Series {
                    name: u.name().into(),
                    points: pts(u.name()),
                    color: PALETTE[i],
                    style: Style::Points,
                })
                .chain([
                    Series {
                        name: "Pareto front".into(),
                        points: front,
                        color: PALETTE[UNITS.len()],
                        style: Style::Line,
                    },
                    Series {
                        name: "target".into(),
                        points: vec![(xmin, r.target_lsb), (xmax, r.target_lsb)],
                        color: (0, 0, 0),
                        style: Style::Dashed,
                    },
                    Series {
                        name: "chosen".into(),
                        points: vec![(ch.cells as f64, err(ch).unwrap_or(r.target_lsb))],
                        color: PALETTE[UNITS.len() + 1],
                        style: Style::Labelled(vec!["chosen".into()]),
                    },
                ])
                .collect(),
            vlines: vec![],
        }],
    }
}

fn synth_line(f: &super::run::Finalist) -> String {
    match &f.synth {
        Some(s) => format!(
            "{} cells ({} LUT4, {} CARRY, {} DFF), {} BRAM, {} DSP, placed {}",
            s.cells,
            s.lut4,
            s.carry,
            s.dff,
            s.bram,
            s.dsp,
            s.fmax_mhz
                .map_or("-".to_string(), |f| format!("{f:.1} MHz"))
        ),
        None => "not synthesised".into(),
    }
}

/// design.md: the same record for people.
fn markdown(j: &DesignJson, describe: &str) -> String {
    let d = j.decision;
    let r = &d.requirement;
    let c = &d.chosen.candidate;
    let mut s = String::from("# chebrdf design\n\n");
    let _ = writeln!(s, "## Requirement\n");
    let _ = writeln!(
        s,
        "* serves: {} ({}), {} front end, {}-bit output\n* max error against {} <= {} LSB{}\n* clock: {}, part: {}{}{}\n* objective: {}\n",
        r.serve.describe(),
        r.inputs
            .as_ref()
            .map_or("no scene".to_string(), |p| format!("scene {}", p.display())),
        r.model,
        r.w_out,
        r.against,
        r.target_lsb,
        if r.observed {
            " (judged on the samples, observed)"
        } else {
            ""
        },
        r.target_mhz
            .map_or("none".to_string(), |f| format!("{f} MHz")),
        r.part,
        r.max_latency
            .map_or(String::new(), |m| format!(", latency <= {m}")),
        r.max_cells
            .map_or(String::new(), |m| format!(", cells <= {m}")),
        r.objective
    );
    let _ = writeln!(s, "## Chosen unit\n\n`{}`\n\n{describe}\n", c.label());
    let _ = writeln!(
        s,
        "| | |\n|---|---|\n| max error | {:.3} LSB against {} ({}) |\n| estimate | {} cells, {:.0} GE, {} BRAM, {} DSP, {:.1} MHz, latency {} |\n| synthesised | {} |\n",
        c.err_lsb.unwrap_or(f64::NAN),
        r.against,
        match c.basis {
            Some(Basis::Certified) => "certified bound, every input and served n",
            _ => "observed on the samples: not a bound",
        },
        c.cells,
        c.ge,
        c.bram,
        c.dsp,
        c.fmax_mhz,
        c.latency,
        synth_line(&d.chosen)
    );
    for w in &d.warnings {
        let _ = writeln!(s, "**Note:** {w}\n");
    }
    let _ = writeln!(
        s,
        "## Runners-up\n\n| point | estimate | synthesised | why not |\n|---|---|---|---|"
    );
    for f in &d.runners_up {
        let _ = writeln!(
            s,
            "| `{}` | {} cells, {:.3} LSB | {} | {} |",
            f.candidate.label(),
            f.candidate.cells,
            f.candidate.err_lsb.unwrap_or(f64::NAN),
            synth_line(f),
            f.why_not.as_deref().unwrap_or("")
        );
    }
    let _ = writeln!(
        s,
        "\n## Search\n\n| unit | grid | built | invalid | screened | probed | bounds | best |\n|---|---|---|---|---|---|---|---|"
    );
    for sp in &d.spaces {
        let _ = writeln!(
            s,
            "| {} | {:.2e} | {} | {} | {} | {} | {} | {} |",
            sp.space,
            sp.grid_points,
            sp.built,
            sp.invalid,
            sp.screened,
            sp.probed,
            sp.bounded,
            sp.best_label()
        );
    }
    let _ = writeln!(
        s,
        "\nSearch {:.1} s, synthesis {:.1} s. The plot: every point judged, cells (estimated) against error (the certified bound where it was computed, else the sound lower bound of it, else the largest error on the samples).\n\n![Pareto](pareto.svg)\n",
        d.search_s, d.synth_s
    );
    let _ = writeln!(
        s,
        "## Files\n\n`make` lints `rtl/` (`verilator -Wall`) and co-simulates `chebrdf_top` on `vectors/` in Icarus and Verilator (`make icarus`, `make verilator`). The tables are read from `rtl/` (the simulators run there).\n"
    );
    for f in &j.files {
        let _ = writeln!(s, "* `{f}`");
    }
    let _ = writeln!(s, "\nMade by: `{}`", j.commands[0]);
    s
}
