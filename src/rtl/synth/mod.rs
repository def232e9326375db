//! Synthesis of the reference RTL (`rtl_model/`) for one configuration, with the real tools,
//! to measure what [`crate::models::estimate`] predicts:
//!
//! ```text
//!   Design --export (params.vh, rom.hex)--> tmp/vectors/
//!   synth_top.v (wrapper) + rtl_model/brdf_*.v
//!     --yosys synth_ice40 -------------------> cells of brdf_unit (stat -json), netlist.json
//!     --yosys synth -flatten; abc -g cmos ---> transistors of brdf_unit (stat -tech cmos)
//!   (explog: brdf_explog in its own wrapper, its segment tables from log_rom.hex, exp_rom.hex)
//!   netlist.json --nextpnr-ice40 --{part} ---> Fmax (report.json)
//! ```
//!
//! The wrapper `synth_top` feeds every input port of `brdf_unit` from one shift register and
//! folds the outputs into one XOR, so that the part's pins do not limit the configuration
//! and every path of the unit, the first stage's included, starts and ends at a register.
//! The unit is kept as its own module (`keep_hierarchy`), so its cells are counted apart
//! from the wrapper's. In the CMOS run the coefficient ROM is a black box: an array of
//! constants would become logic there, and its block RAM has no transistor count; the
//! estimate's `ge_logic` is the comparable figure (the explog unit's two segment tables
//! are black boxes there in the same way). `--part up5k` adds `-dsp` (multipliers in
//! SB_MAC16); `--part ecp5` runs `synth_ecp5` instead, without place and route (no
//! nextpnr-ecp5 here). `--per-stage` also places each stage alone (`stages.rs`).
//!
//! Everything happens in a temporary directory (removed afterwards unless `keep` names a
//! directory to copy it to), never in the current directory.

use crate::cost::Ice40;
use crate::cost::Part;
use crate::device::design::Design;
use crate::device::units::Back;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::Workload;
use crate::models::estimate::{Estimate, estimate};
use crate::rtl::export;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

/// Why a synthesis run failed.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    #[error("`{program}` was not found on PATH: install the Debian package `{package}`")]
    Missing {
        program: &'static str,
        package: &'static str,
    },
    #[error("{tool} failed: {log}")]
    ToolFailed { tool: &'static str, log: String },
    #[error("no RTL sources (brdf_*.v) in {0}")]
    NoSources(PathBuf),
    #[error("could not read {what}: {msg}")]
    Parse { what: String, msg: String },
    #[error(transparent)]
    Export(#[from] export::ExportError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

type Result<T> = std::result::Result<T, SynthError>;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SynthError + '_ {
    move |source| SynthError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    pub part: Part,
    /// The RTL directory (`rtl_model/` of the crate by default).
    pub rtl: PathBuf,
    /// Also run `synth; abc -g cmos; stat -tech cmos`.
    pub transistors: bool,
    /// Also run nextpnr for Fmax.
    pub place_and_route: bool,
    /// nextpnr's placer seed.
    pub seed: u64,
    /// The clock nextpnr places for (`--freq`, timing-driven toward it); none: 1 MHz, so
    /// that the placement is not steered and the Fmax is the netlist's as it falls.
    pub freq_mhz: Option<f64>,
    /// Also place and route each pipeline stage alone (`stages.rs`).
    pub per_stage: bool,
    /// Copy the work directory (scripts, netlist, logs, reports) here.
    pub keep: Option<PathBuf>,
}

impl Options {
    pub fn new(part: Part) -> Options {
        Options {
            part,
            rtl: crate::rtl::cosim::default_rtl_dir(),
            transistors: true,
            place_and_route: true,
            seed: 1,
            freq_mhz: None,
            per_stage: false,
            keep: None,
        }
    }
}

/// Wall time of each tool run, seconds.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timings {
    pub export_s: f64,
    pub yosys_ice40_s: f64,
    pub yosys_cmos_s: f64,
    pub nextpnr_s: f64,
    pub total_s: f64,
}

/// Measured / estimated, per figure (`None` where a side is missing or zero).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Ratios {
    /// LUT4 + CARRY + DFF.
    pub cells: Option<f64>,
    pub lut4: Option<f64>,
    pub carry: Option<f64>,
    pub dff: Option<f64>,
    pub bram: Option<f64>,
    pub dsp: Option<f64>,
    /// transistors / 4 against `ge_logic`.
    pub ge_logic: Option<f64>,
    pub fmax: Option<f64>,
}

/// What `chebrdf synth` reports.
#[derive(Clone, Debug, Serialize)]
pub struct SynthReport {
    pub config: String,
    pub part: Part,
    /// Cells of `brdf_unit` after `synth_ice40` (SB_DFF* of every flavour summed).
    pub ice40: Ice40,
    /// Every cell type and its count, as Yosys reports them.
    pub cells_by_type: std::collections::BTreeMap<String, u64>,
    /// Yosys's CMOS transistor estimate of `brdf_unit` (the ROM a black box).
    pub transistors: Option<u64>,
    /// `transistors / 4`: NAND2 gate equivalents.
    pub ge_logic: Option<f64>,
    /// nextpnr's Fmax of the clock; `None` when not placed (or it did not fit).
    pub fmax_mhz: Option<f64>,
    /// Why there is no Fmax, when there is none; where it comes from when it is the
    /// per-stage figure.
    pub fmax_note: Option<String>,
    /// nextpnr's Fmax of the whole unit (`fmax_mhz` unless it did not fit and the
    /// per-stage figure stands in).
    pub whole_fmax_mhz: Option<f64>,
    /// `--per-stage`: each stage placed and routed alone.
    pub per_stage: Option<Vec<StageSynth>>,
    pub estimate: Estimate,
    /// measured / estimate.
    pub ratio: Ratios,
    pub timings: Timings,
}

/// One stage of `--per-stage`: nextpnr's Fmax of the stage alone beside the estimate's.
#[derive(Clone, Debug, Serialize)]
pub struct StageSynth {
    pub stage: &'static str,
    pub fmax_mhz: Option<f64>,
    pub estimate_fmax_mhz: f64,
    /// The estimate's path of the stage (HX8K ns).
    pub estimate_path_ns: f64,
    /// Cells of the stage's logic and register (`stage_unit`).
    pub cells: Ice40,
    pub estimate_cells: Ice40,
    /// What the stage's wrapper does differently from the unit.
    pub note: Option<&'static str>,
    pub yosys_s: f64,
    pub nextpnr_s: f64,
}

pub mod stages;
mod wrappers;
use wrappers::{ROM_STUB, SEG_ROM_STUB, WRAPPER, WRAPPER_EXPLOG};

/// A tool: its program name and the Debian package that installs it.
#[derive(Clone, Copy)]
struct Tool {
    program: &'static str,
    package: &'static str,
}

const YOSYS: Tool = Tool {
    program: "yosys",
    package: "yosys",
};
const NEXTPNR: Tool = Tool {
    program: "nextpnr-ice40",
    package: "nextpnr-ice40",
};

fn run(tool: Tool, cmd: &mut Command, log: &Path) -> Result<Output> {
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
fn tail(o: &Output) -> String {
    let mut s = String::from_utf8_lossy(&o.stdout).into_owned();
    s.push_str(&String::from_utf8_lossy(&o.stderr));
    let lines: Vec<&str> = s.lines().filter(|l| !l.trim().is_empty()).collect();
    let start = lines.len().saturating_sub(4);
    lines[start..].join(" | ")
}

/// A path in a Yosys script: `read_verilog` takes it in double quotes (outputs are written
/// under plain relative names instead: `tee -o` keeps quotes).
fn q(p: &Path) -> String {
    format!("\"{}\"", p.display())
}

/// Synthesises, places and routes `d`; the estimate on the same part rides along.
pub fn synth(d: &Design, opts: &Options) -> Result<SynthReport> {
    let start = Instant::now();
    check_tools(opts)?;
    let mut sources: Vec<PathBuf> = crate::rtl::cosim::rtl_sources(&opts.rtl)
        .map_err(|_| SynthError::NoSources(opts.rtl.clone()))?
        .into_iter()
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("brdf_"))
        })
        .collect();
    sources.sort();
    if sources.is_empty() {
        return Err(SynthError::NoSources(opts.rtl.clone()));
    }
    let unit = Unit::of(d);
    // The explog unit has no per-n ROM: leave its file out (Yosys would elaborate it with its
    // default rom.hex, which an explog set does not have).
    if unit == Unit::Explog {
        sources.retain(|p| !p.ends_with("brdf_coeff_rom.v"));
    }
    let sources: Vec<PathBuf> = sources
        .into_iter()
        .map(|p| std::fs::canonicalize(&p).map_err(io(&p)))
        .collect::<Result<_>>()?;

    let work = tempfile::Builder::new()
        .prefix("chebrdf-synth-")
        .tempdir()
        .map_err(io(&std::env::temp_dir()))?;
    let dir = work.path().to_path_buf();
    let mut t = Timings::default();

    // params.vh and rom.hex come from the export module, on a one-sample vector set.
    let t0 = Instant::now();
    let vectors = dir.join("vectors");
    export::export(
        d,
        &export::Options {
            samples: SampleSource::Generated {
                workload: Workload::Random,
                count: 1,
                seed: 1,
            },
            seed: 1,
            mid_reset: export::MidReset::Off,
            source: "chebrdf synth".into(),
            vcd: None,
            force: false,
            directed: false,
        },
        &vectors,
    )?;
    t.export_s = t0.elapsed().as_secs_f64();
    let wrapper = dir.join("synth_top.v");
    let text = match unit {
        Unit::Paper => format!(
            "`define ROM_PATH \"{}\"\n{WRAPPER}",
            vectors.join(export::ROM_HEX).display()
        ),
        Unit::Explog => format!(
            "`define LOG_ROM_PATH \"{}\"\n`define EXP_ROM_PATH \"{}\"\n{WRAPPER_EXPLOG}",
            vectors.join(export::LOG_ROM_HEX).display(),
            vectors.join(export::EXP_ROM_HEX).display()
        ),
    };
    std::fs::write(&wrapper, text).map_err(io(&wrapper))?;

    // Cells.
    let netlist = dir.join("netlist.json");
    let read_all = |files: &[PathBuf]| -> String {
        // Yosys keeps quotes in an -I path, and elaborates the ROM once with its default file
        // name: run in the vector directory.
        let mut s = format!("read_verilog -I. {}; ", q(&wrapper));
        for f in files {
            s += &format!("read_verilog {}; ", q(f));
        }
        s
    };
    let t0 = Instant::now();
    let (cells_by_type, ice40) = yosys_cells(
        opts.part,
        &vectors,
        &read_all(&sources),
        unit.module(),
        "netlist.json",
        "stat_ice40.json",
        &dir.join("yosys_ice40.log"),
    )?;
    t.yosys_ice40_s = t0.elapsed().as_secs_f64();

    // Transistors, the ROM a black box.
    let transistors = if opts.transistors {
        let stub = dir.join("rom_stub.v");
        let (stub_text, rom_file) = match unit {
            Unit::Paper => (ROM_STUB, "brdf_coeff_rom.v"),
            Unit::Explog => (SEG_ROM_STUB, "brdf_seg_rom.v"),
        };
        std::fs::write(&stub, stub_text).map_err(io(&stub))?;
        let logic: Vec<PathBuf> = sources
            .iter()
            .filter(|p| !p.ends_with(rom_file))
            .cloned()
            .collect();
        let stat_cmos = dir.join("stat_cmos.txt");
        let script = format!(
            "read_verilog -lib {}; {}synth -flatten -top synth_top; abc -g cmos; tee -q -o ../stat_cmos.txt stat -tech cmos",
            q(&stub),
            read_all(&logic),
        );
        let t0 = Instant::now();
        let o = run(
            YOSYS,
            Command::new("yosys")
                .current_dir(&vectors)
                .arg("-q")
                .arg("-p")
                .arg(&script),
            &dir.join("yosys_cmos.log"),
        )?;
        t.yosys_cmos_s = t0.elapsed().as_secs_f64();
        if !o.status.success() {
            return Err(SynthError::ToolFailed {
                tool: "yosys synth (cmos)",
                log: tail(&o),
            });
        }
        Some(unit_transistors(&stat_cmos, unit.module())?)
    } else {
        None
    };

    // Fmax.
    let est = estimate(d, opts.part);
    let (whole_fmax, mut fmax_note) = if !opts.place_and_route {
        (None, Some("place and route not run".to_string()))
    } else if !opts.part.is_ice40() {
        (None, Some(NO_NEXTPNR_ECP5.to_string()))
    } else {
        let t0 = Instant::now();
        let r = nextpnr(
            opts,
            &netlist,
            &dir.join("nextpnr_report.json"),
            &dir.join("nextpnr.log"),
        )?;
        t.nextpnr_s = t0.elapsed().as_secs_f64();
        r
    };
    let mut fmax_mhz = whole_fmax;
    let per_stage = if opts.per_stage {
        let st = per_stage(d, opts, &est, &dir, &sources)?;
        let slowest = st
            .iter()
            .filter_map(|s| s.fmax_mhz)
            .reduce(f64::min)
            .filter(|_| st.iter().all(|s| s.fmax_mhz.is_some()));
        if fmax_mhz.is_none()
            && opts.place_and_route
            && let Some(f) = slowest
        {
            fmax_mhz = Some(f);
            fmax_note = Some(format!(
                "the whole unit: {}; fmax_mhz is the slowest stage placed alone (routing \
                 between stages and the whole placement's congestion left out)",
                fmax_note.unwrap_or_default()
            ));
        }
        Some(st)
    } else {
        None
    };

    if let Some(k) = &opts.keep {
        copy_dir(&dir, k)?;
    }
    let ratio = |m: f64, e: f64| (m > 0.0 && e > 0.0).then(|| m / e);
    let ge_logic = transistors.map(|t| t as f64 / 4.0);
    let ratios = Ratios {
        cells: ratio(ice40.cells() as f64, est.ice40.cells() as f64),
        lut4: ratio(ice40.lut4 as f64, est.ice40.lut4 as f64),
        carry: ratio(ice40.carry as f64, est.ice40.carry as f64),
        dff: ratio(ice40.dff as f64, est.ice40.dff as f64),
        bram: ratio(ice40.bram as f64, est.ice40.bram as f64),
        dsp: ratio(ice40.dsp as f64, est.ice40.dsp as f64),
        ge_logic: ge_logic.and_then(|g| ratio(g, est.ge_logic)),
        fmax: fmax_mhz.and_then(|f| ratio(f, est.fmax_mhz)),
    };
    t.total_s = start.elapsed().as_secs_f64();
    Ok(SynthReport {
        config: describe(d),
        part: opts.part,
        ice40,
        cells_by_type,
        transistors,
        ge_logic,
        fmax_mhz,
        fmax_note,
        whole_fmax_mhz: whole_fmax,
        per_stage,
        estimate: est,
        ratio: ratios,
        timings: t,
    })
}

/// The report's note where the ECP5 has no place and route.
const NO_NEXTPNR_ECP5: &str = "no place and route on the ECP5: nextpnr-ecp5 (and prjtrellis) are not installed; resource counts only";

/// Runs Yosys's synthesis for `part` on what `read` reads (in `vectors`, the directory of
/// params.vh), writes the netlist and `stat -json` under `dir` (the parent of `vectors`),
/// and returns the cells of `module`: every type, and the counts the estimate compares.
fn yosys_cells(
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
    let o = run(
        YOSYS,
        Command::new("yosys")
            .current_dir(vectors)
            .arg("-q")
            .arg("-p")
            .arg(&script),
        log,
    )?;
    if !o.status.success() {
        return Err(SynthError::ToolFailed {
            tool: if part.is_ice40() {
                "yosys synth_ice40"
            } else {
                "yosys synth_ecp5"
            },
            log: tail(&o),
        });
    }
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

/// nextpnr-ice40 on `netlist`: the Fmax, or why there is none when it does not fit.
fn nextpnr(
    opts: &Options,
    netlist: &Path,
    report: &Path,
    log: &Path,
) -> Result<(Option<f64>, Option<String>)> {
    let o = run(
        NEXTPNR,
        Command::new("nextpnr-ice40")
            .args(opts.part.nextpnr_args())
            .arg("--json")
            .arg(netlist)
            .arg("--report")
            .arg(report)
            .arg("--freq")
            .arg(opts.freq_mhz.map_or("1".to_string(), |f| format!("{f}")))
            .args(["--seed", &opts.seed.to_string(), "-q"]),
        log,
    )?;
    if o.status.success() {
        return Ok((Some(report_fmax(report)?), None));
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

/// `--per-stage`: every stage of `d` in its own wrapper ([`stages::wrapper`]), synthesised
/// and (on an iCE40) placed and routed alone, each in `dir/stage_<name>/`.
fn per_stage(
    d: &Design,
    opts: &Options,
    est: &Estimate,
    dir: &Path,
    sources: &[PathBuf],
) -> Result<Vec<StageSynth>> {
    if !stages::supported(d) {
        return Err(SynthError::Parse {
            what: "--per-stage".into(),
            msg: "the explog unit's stages have no per-stage wrapper yet".into(),
        });
    }
    let vectors = dir.join("vectors");
    let mut out = Vec::new();
    for (i, &kind) in d.stages.iter().enumerate() {
        let sd = dir.join(format!("stage_{}", kind.name()));
        std::fs::create_dir_all(&sd).map_err(io(&sd))?;
        let text = stages::wrapper(kind).expect("supported");
        let wrapper = sd.join("synth_top.v");
        std::fs::write(
            &wrapper,
            format!(
                "`define ROM_PATH \"{}\"\n{text}",
                vectors.join(export::ROM_HEX).display()
            ),
        )
        .map_err(io(&wrapper))?;
        let mut read = format!("read_verilog -I. {}; ", q(&wrapper));
        for f in sources {
            read += &format!("read_verilog {}; ", q(f));
        }
        let rel = format!("stage_{}", kind.name());
        let t0 = Instant::now();
        let (_, cells) = yosys_cells(
            opts.part,
            &vectors,
            &read,
            "stage_unit",
            &format!("{rel}/netlist.json"),
            &format!("{rel}/stat.json"),
            &sd.join("yosys.log"),
        )?;
        let yosys_s = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let fmax = if opts.part.is_ice40() && opts.place_and_route {
            nextpnr(
                opts,
                &sd.join("netlist.json"),
                &sd.join("report.json"),
                &sd.join("nextpnr.log"),
            )?
            .0
        } else {
            None
        };
        let e = &est.stages[i];
        out.push(StageSynth {
            stage: kind.name(),
            fmax_mhz: fmax,
            estimate_fmax_mhz: e.fmax_mhz,
            estimate_path_ns: e.path_ns,
            cells,
            estimate_cells: e.ice40,
            note: stages::note(d, kind),
            yosys_s,
            nextpnr_s: t0.elapsed().as_secs_f64(),
        });
    }
    Ok(out)
}

/// The configuration line of the report: `sim`'s (which names the explog unit's settings).
fn describe(d: &Design) -> String {
    crate::device::describe::short(d)
}

/// Which unit a design synthesises: its top module and the wrapper around it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Unit {
    Paper,
    Explog,
}

impl Unit {
    fn of(d: &Design) -> Unit {
        match d.back {
            Back::Explog(_) => Unit::Explog,
            Back::Paper(_) => Unit::Paper,
        }
    }

    /// The unit's module in rtl_model/.
    fn module(self) -> &'static str {
        match self {
            Unit::Paper => "brdf_unit",
            Unit::Explog => "brdf_explog",
        }
    }
}

/// The cells of the unit's module (`brdf_unit`, `brdf_explog`) in a `stat -json` file.
fn unit_cells(path: &Path, module: &str) -> Result<std::collections::BTreeMap<String, u64>> {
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
fn unit_transistors(path: &Path, module: &str) -> Result<u64> {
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
fn report_fmax(path: &Path) -> Result<f64> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    parse_report_fmax(&text).ok_or_else(|| SynthError::Parse {
        what: path.display().to_string(),
        msg: "no `fmax` entry".into(),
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

fn copy_dir(from: &Path, to: &Path) -> Result<()> {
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

/// The readable report.
pub fn summary(r: &SynthReport) -> String {
    let e = &r.estimate;
    let ratio = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    let opt = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |v| format!("{v:.p$}"));
    let part = match r.part {
        Part::Hx8k => "iCE40 hx8k (no DSPs)".to_string(),
        Part::Up5k => "iCE40 up5k (multipliers in SB_MAC16, synth_ice40 -dsp)".to_string(),
        Part::Ecp5 => "ECP5 LFE5U-25F (synth_ecp5; DSP = MULT18X18D)".to_string(),
    };
    let names = if r.part.is_ice40() {
        ["SB_LUT4", "SB_CARRY", "SB_DFF*", "SB_RAM40_4K"]
    } else {
        ["LUT4", "CCU2C", "TRELLIS_FF", "DP16KD"]
    };
    let mut s = format!(
        "{}\npart: {part}\n\n{:<22} {:>12} {:>12} {:>9}\n",
        r.config, "", "measured", "estimate", "ratio"
    );
    let mut row = |name: &str, m: String, est: String, rt: Option<f64>| {
        s += &format!("{name:<22} {m:>12} {est:>12} {:>9}\n", ratio(rt));
    };
    row(
        names[0],
        r.ice40.lut4.to_string(),
        e.ice40.lut4.to_string(),
        r.ratio.lut4,
    );
    row(
        names[1],
        r.ice40.carry.to_string(),
        e.ice40.carry.to_string(),
        r.ratio.carry,
    );
    row(
        names[2],
        r.ice40.dff.to_string(),
        e.ice40.dff.to_string(),
        r.ratio.dff,
    );
    row(
        "LUT4+CARRY+DFF",
        r.ice40.cells().to_string(),
        e.ice40.cells().to_string(),
        r.ratio.cells,
    );
    row(
        names[3],
        r.ice40.bram.to_string(),
        e.ice40.bram.to_string(),
        r.ratio.bram,
    );
    row(
        "DSP",
        r.ice40.dsp.to_string(),
        e.ice40.dsp.to_string(),
        r.ratio.dsp,
    );
    row(
        "GE (logic)",
        opt(r.ge_logic, 0),
        format!("{:.0}", e.ge_logic),
        r.ratio.ge_logic,
    );
    row(
        "Fmax MHz",
        opt(r.fmax_mhz, 1),
        format!("{:.1}", e.fmax_mhz),
        r.ratio.fmax,
    );
    if let Some(t) = r.transistors {
        s += &format!("transistors (CMOS, ROM excluded): {t}\n");
    }
    if let Some(n) = &r.fmax_note {
        s += &format!("Fmax: {n}\n");
    }
    if let Some(st) = &r.per_stage {
        s += &format!(
            "\nper stage, each placed alone:\n{:<11} {:>9} {:>9} {:>7} {:>9} {:>7} {:>7} {:>5} {:>4}\n",
            "stage", "Fmax MHz", "est. MHz", "ratio", "path ns", "LUT4", "est.", "DSP", "est."
        );
        for x in st {
            s += &format!(
                "{:<11} {:>9} {:>9.1} {:>7} {:>9.2} {:>7} {:>7} {:>5} {:>4}{}\n",
                x.stage,
                opt(x.fmax_mhz, 1),
                x.estimate_fmax_mhz,
                ratio(x.fmax_mhz.map(|f| f / x.estimate_fmax_mhz)),
                x.estimate_path_ns,
                x.cells.lut4,
                x.estimate_cells.lut4,
                x.cells.dsp,
                x.estimate_cells.dsp,
                x.note.map_or(String::new(), |n| format!("  ({n})")),
            );
        }
    }
    s += &format!(
        "time: export {:.1} s, yosys ice40 {:.1} s, yosys cmos {:.1} s, nextpnr {:.1} s, total {:.1} s\n",
        r.timings.export_s,
        r.timings.yosys_ice40_s,
        r.timings.yosys_cmos_s,
        r.timings.nextpnr_s,
        r.timings.total_s
    );
    s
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
