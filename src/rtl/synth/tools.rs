//! Running the tools and reading what they report: Yosys (the cells of a `stat -json`, the
//! transistors of a `stat -tech cmos`) and nextpnr-ice40 (the Fmax of its `--report`), each
//! run's output kept as a log in the work directory.

use super::{Options, Result, SynthError, dsp, io, sdf};
use crate::cost::Ice40;
use crate::cost::Part;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A tool: its program name and the Debian package that installs it.
#[derive(Clone, Copy)]
pub(super) struct Tool {
    program: &'static str,
    package: &'static str,
}

pub(super) const YOSYS: Tool = Tool {
    program: "yosys",
    package: "yosys",
};
const NEXTPNR: Tool = Tool {
    program: "nextpnr-ice40",
    package: "nextpnr-ice40",
};

pub(super) fn run(tool: Tool, cmd: &mut Command, log: &Path) -> Result<Output> {
    let out = cmd.output().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            SynthError::Missing {
                program: tool.program,
                package: tool.package,
            }
        } else {
            SynthError::Io {
                path: PathBuf::from(tool.program),
                source: e,
            }
        }
    })?;
    let mut text = out.stdout.clone();
    text.extend_from_slice(&out.stderr);
    std::fs::write(log, &text).map_err(io(log))?;
    Ok(out)
}

/// Runs Yosys quietly in `dir` on `script`, its output to `log`; a failed run is the error
/// [`SynthError::ToolFailed`] named `tool` (with the log's tail).
pub(super) fn yosys(dir: &Path, script: &str, log: &Path, tool: &'static str) -> Result<()> {
    let o = run(
        YOSYS,
        Command::new("yosys")
            .current_dir(dir)
            .arg("-q")
            .arg("-p")
            .arg(script),
        log,
    )?;
    if !o.status.success() {
        return Err(SynthError::ToolFailed {
            tool,
            log: tail(&o),
        });
    }
    Ok(())
}

/// Checks that the tools the options need are installed, before any work.
pub fn check_tools(opts: &Options) -> Result<()> {
    let mut tools = vec![YOSYS];
    if opts.place_and_route && opts.part.is_ice40() {
        tools.push(NEXTPNR);
    }
    for t in tools {
        Command::new(t.program)
            .arg("--version")
            .output()
            .map_err(|e| {
                if e.kind() == std::io::ErrorKind::NotFound {
                    SynthError::Missing {
                        program: t.program,
                        package: t.package,
                    }
                } else {
                    SynthError::Io {
                        path: PathBuf::from(t.program),
                        source: e,
                    }
                }
            })?;
    }
    Ok(())
}

/// The last lines of a tool's log, on one line, for an error message.
pub(super) fn tail(o: &Output) -> String {
    let mut s = String::from_utf8_lossy(&o.stdout).into_owned();
    s.push_str(&String::from_utf8_lossy(&o.stderr));
    let lines: Vec<&str> = s.lines().filter(|l| !l.trim().is_empty()).collect();
    let start = lines.len().saturating_sub(4);
    lines[start..].join(" | ")
}

/// A path in a Yosys script: `read_verilog` takes it in double quotes (outputs are written
/// under plain relative names instead: `tee -o` keeps quotes).
pub(super) fn q(p: &Path) -> String {
    format!("\"{}\"", p.display())
}

/// Runs Yosys's synthesis for `part` on what `read` reads (in `vectors`, the directory of
/// params.vh), writes the netlist and `stat -json` under `dir` (the parent of `vectors`),
/// and returns the cells of `module`: every type, and the counts the estimate compares.
pub(super) fn yosys_cells(
    part: Part,
    vectors: &Path,
    read: &str,
    module: &str,
    netlist: &str,
    stat: &str,
    log: &Path,
) -> Result<(std::collections::BTreeMap<String, u64>, Ice40)> {
    let synth = match part {
        Part::Hx8k => "synth_ice40 -top synth_top",
        // The multipliers to SB_MAC16 (the issue's "parts with multipliers").
        Part::Up5k => "synth_ice40 -dsp -top synth_top",
        Part::Ecp5 => "synth_ecp5 -top synth_top",
    };
    let script = format!("{read}{synth} -json ../{netlist}; tee -q -o ../{stat} stat -json");
    let tool = if part.is_ice40() {
        "yosys synth_ice40"
    } else {
        "yosys synth_ecp5"
    };
    yosys(vectors, &script, log, tool)?;
    let stat_path = vectors.parent().unwrap_or(vectors).join(stat);
    let cells_by_type = unit_cells(&stat_path, module)?;
    let count = |pred: &dyn Fn(&str) -> bool| -> u64 {
        cells_by_type
            .iter()
            .filter(|(k, _)| pred(k))
            .map(|(_, v)| *v)
            .sum()
    };
    let ice40 = if part.is_ice40() {
        Ice40 {
            lut4: count(&|k| k == "SB_LUT4"),
            carry: count(&|k| k == "SB_CARRY"),
            dff: count(&|k| k.starts_with("SB_DFF")),
            bram: count(&|k| k.starts_with("SB_RAM40")),
            dsp: count(&|k| k == "SB_MAC16"),
        }
    } else {
        // The ECP5's counterparts, field by field.
        Ice40 {
            lut4: count(&|k| k == "LUT4"),
            carry: count(&|k| k == "CCU2C"),
            dff: count(&|k| k == "TRELLIS_FF"),
            bram: count(&|k| k == "DP16KD"),
            dsp: count(&|k| k == "MULT18X18D"),
        }
    };
    Ok((cells_by_type, ice40))
}

/// nextpnr-ice40 on `netlist`: the Fmax, or why there is none when it does not fit. A
/// placement that misses `--freq` is a measurement, not a failure (`--timing-allow-fail`:
/// nextpnr 0.4 otherwise exits with an error after placing, and the Fmax below the target
/// is what `design` needs to try its next finalist).
pub(super) fn nextpnr(
    opts: &Options,
    netlist: &Path,
    report: &Path,
    log: &Path,
) -> Result<(Option<f64>, Option<String>)> {
    // On the UP5K the DSPs' paths are timed on a copy with their clocks tied low (dsp.rs).
    let copy = if opts.part == Part::Up5k {
        Some(dsp::timing_copy(&read_json(netlist)?))
    } else {
        None
    };
    let placed = match copy.as_ref().and_then(|c| c.netlist.as_ref()) {
        Some(copy) => {
            let p = netlist.with_file_name("netlist_timing.json");
            std::fs::write(&p, copy.to_string()).map_err(io(&p))?;
            p
        }
        None => netlist.to_path_buf(),
    };
    // The placed delays, for the paths through each DSP (sdf.rs).
    let sdf = netlist.with_file_name("placed.sdf");
    let mut cmd = Command::new("nextpnr-ice40");
    if copy.is_some() {
        cmd.arg("--sdf").arg(&sdf);
    }
    let o = run(
        NEXTPNR,
        cmd.args(opts.part.nextpnr_args())
            .arg("--json")
            .arg(&placed)
            .arg("--report")
            .arg(report)
            .arg("--freq")
            .arg(opts.freq_mhz.map_or("1".to_string(), |f| format!("{f}")))
            .arg("--timing-allow-fail")
            .args(["--seed", &opts.seed.to_string(), "-q"]),
        log,
    )?;
    if o.status.success() {
        let f = report_fmax(report)?;
        let text = std::fs::read_to_string(report).map_err(io(report))?;
        return Ok(match (dsp::parse_dsp_paths(&text), copy) {
            (Some(p), Some(c)) if !c.blocks.is_empty() => {
                let bound = dsp::dsp_bound_ns(&p, &c.blocks);
                let mut note = dsp::note(f, &p, bound, c.moved);
                // Block by block where the SDF reads: the longest path through any DSP.
                let text = std::fs::read_to_string(&sdf).unwrap_or_default();
                let per_block = sdf::longest(&text, &|i| c.through_ns(i)).and_then(|l| l.dsp);
                let ns = match &per_block {
                    Some((ns, first)) => {
                        note.push_str(&sdf::note(*ns, first, bound));
                        *ns
                    }
                    None => bound,
                };
                (Some(f.min(1000.0 / ns)), Some(note))
            }
            _ => (Some(f), None),
        });
    }
    let log = tail(&o);
    if log.contains("Unable to place")
        || log.contains("more")
        || log.contains("available")
        || log.contains("exceeds")
    {
        Ok((None, Some(format!("does not fit the {}: {log}", opts.part))))
    } else {
        Err(SynthError::ToolFailed {
            tool: "nextpnr-ice40",
            log,
        })
    }
}

/// The cells of the unit's module (`brdf_unit`, `brdf_explog`) in a `stat -json` file.
pub(super) fn unit_cells(
    path: &Path,
    module: &str,
) -> Result<std::collections::BTreeMap<String, u64>> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let bad = |msg: &str| SynthError::Parse {
        what: path.display().to_string(),
        msg: msg.into(),
    };
    // `tee` may put the command's log lines before the JSON.
    let json = &text[text.find('{').ok_or_else(|| bad("no JSON object"))?..];
    let v: serde_json::Value = serde_json::from_str(json).map_err(|e| bad(&e.to_string()))?;
    let modules = v["modules"]
        .as_object()
        .ok_or_else(|| bad("no `modules`"))?;
    let (_, unit) = modules
        .iter()
        .find(|(k, _)| k.ends_with(module))
        .ok_or_else(|| bad(&format!("no {module} module")))?;
    let cells = unit["num_cells_by_type"]
        .as_object()
        .ok_or_else(|| bad("no `num_cells_by_type`"))?;
    Ok(cells
        .iter()
        .filter_map(|(k, v)| v.as_u64().map(|n| (k.clone(), n)))
        .collect())
}

/// The transistor estimate of the unit's section of a `stat -tech cmos` log.
pub(super) fn unit_transistors(path: &Path, module: &str) -> Result<u64> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    parse_transistors(&text, module).ok_or_else(|| SynthError::Parse {
        what: path.display().to_string(),
        msg: format!("no transistor estimate for {module}"),
    })
}

/// The number after `Estimated number of transistors:` in the `=== ...brdf_unit ===`
/// section.
pub fn parse_unit_transistors(text: &str) -> Option<u64> {
    parse_transistors(text, "brdf_unit")
}

/// [`parse_unit_transistors`] of the section of `module`.
pub fn parse_transistors(text: &str, module: &str) -> Option<u64> {
    let mut in_unit = false;
    for line in text.lines() {
        let l = line.trim();
        if l.starts_with("===") {
            in_unit = l.trim_matches(|c| c == '=' || c == ' ').ends_with(module);
        } else if in_unit && let Some(rest) = l.strip_prefix("Estimated number of transistors:") {
            return rest.trim().trim_end_matches('+').parse().ok();
        }
    }
    None
}

/// The smallest achieved clock rate in a nextpnr `--report` file.
pub(super) fn report_fmax(path: &Path) -> Result<f64> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    parse_report_fmax(&text).ok_or_else(|| SynthError::Parse {
        what: path.display().to_string(),
        msg: "no `fmax` entry".into(),
    })
}

/// A JSON file (a Yosys netlist).
fn read_json(path: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    serde_json::from_str(&text).map_err(|e| SynthError::Parse {
        what: path.display().to_string(),
        msg: e.to_string(),
    })
}

pub fn parse_report_fmax(text: &str) -> Option<f64> {
    let v: serde_json::Value = serde_json::from_str(text).ok()?;
    v["fmax"]
        .as_object()?
        .values()
        .filter_map(|c| c["achieved"].as_f64())
        .reduce(f64::min)
}

pub(super) fn copy_dir(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to).map_err(io(to))?;
    for e in std::fs::read_dir(from).map_err(io(from))? {
        let e = e.map_err(io(from))?;
        let p = e.path();
        let dest = to.join(e.file_name());
        if p.is_dir() {
            copy_dir(&p, &dest)?;
        } else {
            std::fs::copy(&p, &dest).map_err(io(&dest))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transistors_are_read_from_the_unit_section_only() {
        let log = "=== $paramod$abc\\brdf_unit ===\n   Number of cells: 5\n   Estimated number of transistors:       1234\n\n=== synth_top ===\n   Estimated number of transistors:       99\n";
        assert_eq!(parse_unit_transistors(log), Some(1234));
        assert_eq!(
            parse_unit_transistors("=== synth_top ===\n Estimated number of transistors: 9\n"),
            None
        );
    }

    #[test]
    fn fmax_is_the_slowest_clock() {
        let r = r#"{"fmax": {"a": {"achieved": 50.5, "constraint": 1}, "b": {"achieved": 20.25, "constraint": 1}}}"#;
        assert_eq!(parse_report_fmax(r), Some(20.25));
        assert_eq!(parse_report_fmax("{}"), None);
    }
}
