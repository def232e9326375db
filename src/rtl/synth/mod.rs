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

//!
//! The folder: this file (the options, the errors and the run), `tools` (Yosys and nextpnr
//! run and read), `dsp` (the UP5K's SB_MAC16 paths, timed by hand), `report` (the report and its table), `wrappers` (the whole unit's
//! synthesis tops and the ROM black boxes), `stages` (the per-stage tops).

pub mod dsp;
mod report;
pub mod sdf;
pub mod stages;
mod tools;
mod wrappers;

pub use report::{Ratios, StageSynth, SynthReport, Timings, summary};
pub use tools::{check_tools, parse_report_fmax, parse_transistors, parse_unit_transistors};

use crate::cost::Ice40;
use crate::cost::Part;
use crate::device::config::Unit;
use crate::device::design::Design;
use crate::inputs::source::SampleSource;
use crate::inputs::workload::Workload;
use crate::models::estimate::{Estimate, estimate};
use crate::rtl::export;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tools::{copy_dir, nextpnr, q, unit_transistors, yosys_cells};
use wrappers::{ROM_STUB, SEG_ROM_STUB, WRAPPER, WRAPPER_EXPLOG};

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

/// Synthesises, places and routes `d`; the estimate on the same part rides along.
pub fn synth(d: &Design, opts: &Options) -> Result<SynthReport> {
    let start = Instant::now();
    check_tools(opts)?;
    let unit = d.cfg.unit;
    let sources = sources(opts, unit)?;
    let work = tempfile::Builder::new()
        .prefix("chebrdf-synth-")
        .tempdir()
        .map_err(io(&std::env::temp_dir()))?;
    let dir = work.path().to_path_buf();
    let mut t = Timings::default();

    let t0 = Instant::now();
    let vectors = dir.join("vectors");
    export_vectors(d, &vectors)?;
    t.export_s = t0.elapsed().as_secs_f64();
    let wrapper = write_wrapper(unit, &dir, &vectors)?;
    let read_all = |files: &[PathBuf]| read_script(&wrapper, files);

    // Cells.
    let t0 = Instant::now();
    let (cells_by_type, ice40) = yosys_cells(
        opts.part,
        &vectors,
        &read_all(&sources),
        unit.rtl_top(),
        "netlist.json",
        "stat_ice40.json",
        &dir.join("yosys_ice40.log"),
    )?;
    t.yosys_ice40_s = t0.elapsed().as_secs_f64();

    // Transistors, the ROM a black box.
    let transistors = if opts.transistors {
        let t0 = Instant::now();
        let n = transistors(unit, &dir, &vectors, &sources, &read_all)?;
        t.yosys_cmos_s = t0.elapsed().as_secs_f64();
        Some(n)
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
            &dir.join("netlist.json"),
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
    let ge_logic = transistors.map(|t| t as f64 / 4.0);
    let ratio = ratios(&ice40, ge_logic, fmax_mhz, &est);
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
        ratio,
        timings: t,
    })
}

/// nextpnr alone on the netlist of an earlier [`synth`] (run with `place_and_route` off and
/// `keep` set: `netlist.json` in the kept directory): the Fmax, or why there is none, and
/// nextpnr's wall time. `chebrdf design` counts every finalist with Yosys first and places
/// only those that can still win.
pub fn place(kept: &Path, opts: &Options) -> Result<(Option<f64>, Option<String>, f64)> {
    check_tools(opts)?;
    let t0 = Instant::now();
    let (f, note) = nextpnr(
        opts,
        &kept.join("netlist.json"),
        &kept.join("nextpnr_report.json"),
        &kept.join("nextpnr.log"),
    )?;
    Ok((f, note, t0.elapsed().as_secs_f64()))
}

/// The unit's RTL files in `opts.rtl` (`brdf_*.v`), sorted, as absolute paths.
fn sources(opts: &Options, unit: Unit) -> Result<Vec<PathBuf>> {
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
    // The explog unit has no per-n ROM: leave its file out (Yosys would elaborate it with its
    // default rom.hex, which an explog set does not have).
    match unit {
        Unit::Paper => {}
        Unit::Explog => sources.retain(|p| !p.ends_with("brdf_coeff_rom.v")),
    }
    sources
        .into_iter()
        .map(|p| std::fs::canonicalize(&p).map_err(io(&p)))
        .collect()
}

/// params.vh and rom.hex (explog: the two tables) from the export module, on a one-sample
/// vector set in `vectors`.
fn export_vectors(d: &Design, vectors: &Path) -> Result<()> {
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
        vectors,
    )?;
    Ok(())
}

/// Writes the unit's wrapper `dir/synth_top.v`, its ROM files' paths defined in front.
fn write_wrapper(unit: Unit, dir: &Path, vectors: &Path) -> Result<PathBuf> {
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
    Ok(wrapper)
}

/// The `read_verilog` commands of a Yosys script: the wrapper, then `files`. Yosys keeps
/// quotes in an -I path, and elaborates the ROM once with its default file name: the
/// script runs in the vector directory.
fn read_script(wrapper: &Path, files: &[PathBuf]) -> String {
    let mut s = format!("read_verilog -I. {}; ", q(wrapper));
    for f in files {
        s += &format!("read_verilog {}; ", q(f));
    }
    s
}

/// Yosys's CMOS transistor count of the unit (`synth -flatten; abc -g cmos`), its ROM a
/// black box.
fn transistors(
    unit: Unit,
    dir: &Path,
    vectors: &Path,
    sources: &[PathBuf],
    read_all: &dyn Fn(&[PathBuf]) -> String,
) -> Result<u64> {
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
    tools::yosys(
        vectors,
        &script,
        &dir.join("yosys_cmos.log"),
        "yosys synth (cmos)",
    )?;
    unit_transistors(&stat_cmos, unit.rtl_top())
}

/// Measured / estimated, figure by figure.
fn ratios(ice40: &Ice40, ge_logic: Option<f64>, fmax_mhz: Option<f64>, est: &Estimate) -> Ratios {
    let ratio = |m: f64, e: f64| (m > 0.0 && e > 0.0).then(|| m / e);
    Ratios {
        cells: ratio(ice40.cells() as f64, est.ice40.cells() as f64),
        lut4: ratio(ice40.lut4 as f64, est.ice40.lut4 as f64),
        carry: ratio(ice40.carry as f64, est.ice40.carry as f64),
        dff: ratio(ice40.dff as f64, est.ice40.dff as f64),
        bram: ratio(ice40.bram as f64, est.ice40.bram as f64),
        dsp: ratio(ice40.dsp as f64, est.ice40.dsp as f64),
        ge_logic: ge_logic.and_then(|g| ratio(g, est.ge_logic)),
        fmax: fmax_mhz.and_then(|f| ratio(f, est.fmax_mhz)),
    }
}

/// The report's note where the ECP5 has no place and route.
const NO_NEXTPNR_ECP5: &str = "no place and route on the ECP5: nextpnr-ecp5 (and prjtrellis) are not installed; resource counts only";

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
        let read = read_script(&wrapper, sources);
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
