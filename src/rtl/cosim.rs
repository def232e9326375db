//! Co-simulation: builds the reference RTL's self-checking testbench (`rtl_model/tb_brdf.v`)
//! for a vector directory in Icarus Verilog or Verilator, runs it, and reads its verdict.
//!
//! ```text
//!   rtl_model/*.v + DIR/params.vh --[iverilog | verilator --binary]--> tb (in a temp dir)
//!   tb +vectors=DIR --> reads DIR/stim.hex, expect.hex, rom.hex (explog: log_rom.hex,
//!                       exp_rom.hex), compares every cycle
//!                   --> "RESULT: PASS cycles=N mismatches=0" | "RESULT: FAIL ..."
//! ```
//!
//! The commands are exactly those of docs/vectors.md, run in a temporary build directory
//! (never the user's working directory), so a user can repeat them by hand. A build serves
//! every vector directory of the same configuration (the vectors are read at run time; only
//! `params.vh` is compiled in).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// The simulators the testbench runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Simulator {
    Icarus,
    Verilator,
}

impl Simulator {
    pub const ALL: [Simulator; 2] = [Simulator::Icarus, Simulator::Verilator];

    pub const fn name(&self) -> &'static str {
        match self {
            Simulator::Icarus => "icarus",
            Simulator::Verilator => "verilator",
        }
    }

    /// The program that builds the testbench.
    pub const fn program(&self) -> &'static str {
        match self {
            Simulator::Icarus => "iverilog",
            Simulator::Verilator => "verilator",
        }
    }

    /// The Debian package that provides it.
    pub const fn package(&self) -> &'static str {
        match self {
            Simulator::Icarus => "iverilog",
            Simulator::Verilator => "verilator",
        }
    }
}

impl std::fmt::Display for Simulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Simulator {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "icarus" | "iverilog" => Ok(Simulator::Icarus),
            "verilator" => Ok(Simulator::Verilator),
            _ => Err(format!(
                "unknown simulator `{s}` (expected icarus or verilator)"
            )),
        }
    }
}

/// Why a co-simulation could not give a verdict.
#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    #[error(
        "`{program}` not found: the {sim} co-simulation needs it (Debian package `{package}`: apt-get install {package})"
    )]
    Missing {
        sim: Simulator,
        program: &'static str,
        package: &'static str,
    },
    #[error(
        "{0} is not a vector directory (no params.vh, stim.hex, expect.hex and rom.hex, or log_rom.hex and exp_rom.hex); make one with `chebrdf export --out DIR`"
    )]
    NotVectors(PathBuf),
    #[error("no Verilog sources (*.v) in {0}; point --rtl at the rtl_model directory")]
    NoSources(PathBuf),
    #[error("{sim} build failed ({status}):\n{log}")]
    Build {
        sim: Simulator,
        status: String,
        log: String,
    },
    #[error("the {sim} testbench ended without a RESULT line ({status}):\n{log}")]
    NoResult {
        sim: Simulator,
        status: String,
        log: String,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

type Result<T> = std::result::Result<T, CosimError>;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CosimError + '_ {
    move |source| CosimError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The reference RTL shipped with the crate.
pub fn default_rtl_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("rtl_model")
}

/// The `*.v` files of `rtl`, sorted (the `rtl_model/*.v` of the documented commands).
pub fn rtl_sources(rtl: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(rtl)
        .map_err(io(rtl))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "v") && p.is_file())
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(CosimError::NoSources(rtl.to_path_buf()));
    }
    Ok(v)
}

fn absolute(p: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(p).map_err(io(p))
}

fn check_vectors(dir: &Path) -> Result<()> {
    let all = |files: &[&str]| files.iter().all(|f| dir.join(f).is_file());
    // The paper unit's sets hold rom.hex, the explog unit's its two segment tables.
    let ok = all(&["params.vh", "stim.hex", "expect.hex"])
        && (all(&["rom.hex"]) || all(&["log_rom.hex", "exp_rom.hex"]));
    if ok {
        Ok(())
    } else {
        Err(CosimError::NotVectors(dir.to_path_buf()))
    }
}

/// Runs `cmd`, naming the Debian package when the program is missing.
fn run_cmd(sim: Simulator, cmd: &mut Command) -> Result<Output> {
    cmd.output().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            CosimError::Missing {
                sim,
                program: sim.program(),
                package: sim.package(),
            }
        } else {
            CosimError::Io {
                path: PathBuf::from(cmd.get_program()),
                source: e,
            }
        }
    })
}

fn log_of(o: &Output) -> String {
    let mut s = String::from_utf8_lossy(&o.stdout).into_owned();
    s.push_str(&String::from_utf8_lossy(&o.stderr));
    s
}

/// A testbench built for one configuration (one `params.vh`), in its own temporary directory.
pub struct Build {
    pub sim: Simulator,
    dir: tempfile::TempDir,
    exe: PathBuf,
    /// Wall time of the build.
    pub build_time: Duration,
}

/// The testbench's verdict on one vector directory.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    pub pass: bool,
    pub cycles: u64,
    pub mismatches: u64,
    pub first_mismatch: Option<u64>,
    /// The `RESULT:` line as printed.
    pub result_line: String,
    /// The testbench's own lines (`MISMATCH ...`, `ERROR ...`, `RESULT: ...`).
    pub report: Vec<String>,
    /// Wall time of the run.
    pub run_time: Duration,
}

/// Builds the testbench of `rtl` for the configuration of `vectors` (its `params.vh`).
/// `trace` enables waveform dumping in Verilator (Icarus always can).
pub fn build(sim: Simulator, rtl: &Path, vectors: &Path, trace: bool) -> Result<Build> {
    let sources = rtl_sources(&absolute(rtl)?)?;
    let flags = BuildFlags {
        trace,
        ..BuildFlags::default()
    };
    build_sources(sim, &sources, vectors, &flags)
}

/// How a testbench is built beyond its sources.
#[derive(Clone, Debug, Default)]
pub struct BuildFlags {
    /// Verilator: waveform dumping (`--trace`).
    pub trace: bool,
    /// Verilator: line and toggle coverage; the sources then include a C++ main that writes
    /// the counts (`rtl::coverage`), built with `--cc --exe --build` instead of `--binary`.
    pub coverage: bool,
    /// `NAME=VALUE` macro definitions (`-D`).
    pub defines: Vec<String>,
    /// Verilator: the sources include a netlist written by Yosys, whose width and
    /// combinational-loop warnings (a vector assigned in pieces) are not the RTL's; they are
    /// not fatal there.
    pub netlist: bool,
}

/// Builds the testbench `tb` around a netlist already elaborated for the configuration of
/// `vectors` (`top` its module name, `tb_brdf.v`'s `CHEBRDF_NETLIST`): `chebrdf mutate`'s
/// mutants. The netlist holds the tables; the testbench does not load them.
pub fn build_netlist(
    sim: Simulator,
    tb: &Path,
    netlist: &Path,
    top: &str,
    vectors: &Path,
) -> Result<Build> {
    let sources = [absolute(tb)?, absolute(netlist)?];
    let flags = BuildFlags {
        defines: vec![format!("CHEBRDF_NETLIST={top}")],
        netlist: true,
        ..BuildFlags::default()
    };
    build_sources(sim, &sources, vectors, &flags)
}

/// Builds the testbench from `sources` (one of them `tb_brdf.v`) for the set `vectors`.
pub fn build_sources(
    sim: Simulator,
    sources: &[PathBuf],
    vectors: &Path,
    flags: &BuildFlags,
) -> Result<Build> {
    check_vectors(vectors)?;
    let vectors = absolute(vectors)?;
    let dir = tempfile::Builder::new()
        .prefix("chebrdf-cosim-")
        .tempdir()
        .map_err(io(Path::new("temporary build directory")))?;
    let start = Instant::now();
    let (mut cmd, exe) = match sim {
        Simulator::Icarus => {
            let exe = dir.path().join("tb");
            let mut c = Command::new("iverilog");
            c.args(["-g2012", "-s", "tb_brdf", "-I"])
                .arg(&vectors)
                .arg("-o")
                .arg(&exe);
            for d in &flags.defines {
                c.arg(format!("-D{d}"));
            }
            (c, exe)
        }
        Simulator::Verilator => {
            let mdir = dir.path().join("obj_dir");
            let mut c = Command::new("verilator");
            if flags.coverage {
                // A main of the caller's among the sources (one that writes the counts).
                c.args(["--cc", "--exe", "--build"]);
            } else {
                c.arg("--binary");
            }
            c.args(["--timing", "-j", "2"])
                .arg(format!("-I{}", vectors.display()))
                .args(["--top-module", "tb_brdf", "--Mdir"])
                .arg(&mdir);
            if flags.trace {
                c.arg("--trace");
            }
            if flags.coverage {
                c.args(["--coverage-line", "--coverage-toggle"]);
            }
            if flags.netlist {
                c.args(["-Wno-fatal", "-Wno-lint", "-Wno-UNOPTFLAT"]);
            }
            for d in &flags.defines {
                c.arg(format!("-D{d}"));
            }
            (c, mdir.join("Vtb_brdf"))
        }
    };
    cmd.args(sources).current_dir(dir.path());
    let out = run_cmd(sim, &mut cmd)?;
    if !out.status.success() || !exe.is_file() {
        return Err(CosimError::Build {
            sim,
            status: out.status.to_string(),
            log: log_of(&out),
        });
    }
    Ok(Build {
        sim,
        dir,
        exe,
        build_time: start.elapsed(),
    })
}

impl Build {
    /// Runs the testbench on `vectors` (of the configuration it was built for), optionally
    /// dumping a VCD.
    pub fn run(&self, vectors: &Path, vcd: Option<&Path>) -> Result<Verdict> {
        self.run_with(vectors, vcd, &[])
    }

    /// The build directory (a Verilator coverage run writes `coverage.dat` there).
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }

    /// [`Build::run`] with more plusargs (`stop_on_mismatch`: end at the first mismatch).
    pub fn run_with(
        &self,
        vectors: &Path,
        vcd: Option<&Path>,
        plusargs: &[&str],
    ) -> Result<Verdict> {
        check_vectors(vectors)?;
        let vectors = absolute(vectors)?;
        let mut cmd = match self.sim {
            Simulator::Icarus => {
                let mut c = Command::new("vvp");
                c.arg("-n").arg(&self.exe);
                c
            }
            Simulator::Verilator => Command::new(&self.exe),
        };
        cmd.arg(format!("+vectors={}", vectors.display()));
        for p in plusargs {
            cmd.arg(format!("+{p}"));
        }
        if let Some(v) = vcd {
            // The VCD path is taken relative to the caller's directory, not the build's.
            let v = if v.is_absolute() {
                v.to_path_buf()
            } else {
                std::env::current_dir().map_err(io(v))?.join(v)
            };
            cmd.arg(format!("+vcd={}", v.display()));
        }
        cmd.current_dir(self.dir.path());
        let start = Instant::now();
        let out = run_cmd(self.sim, &mut cmd)?;
        let run_time = start.elapsed();
        let log = log_of(&out);
        match parse_result(&log) {
            Some((pass, cycles, mismatches, first_mismatch, line)) => Ok(Verdict {
                pass: pass && out.status.success(),
                cycles,
                mismatches,
                first_mismatch,
                result_line: line,
                report: log
                    .lines()
                    .filter(|l| {
                        l.starts_with("MISMATCH")
                            || l.starts_with("ERROR")
                            || l.starts_with("RESULT:")
                    })
                    .map(str::to_string)
                    .collect(),
                run_time,
            }),
            None => Err(CosimError::NoResult {
                sim: self.sim,
                status: out.status.to_string(),
                log,
            }),
        }
    }
}

/// Builds and runs in one go.
pub fn cosim(sim: Simulator, rtl: &Path, vectors: &Path, vcd: Option<&Path>) -> Result<Verdict> {
    build(sim, rtl, vectors, vcd.is_some())?.run(vectors, vcd)
}

/// The testbench's `RESULT:` line: `(pass, cycles, mismatches, first mismatch, line)`.
/// Exactly one is expected; anything else is no verdict.
pub fn parse_result(log: &str) -> Option<(bool, u64, u64, Option<u64>, String)> {
    let mut lines = log.lines().filter(|l| l.starts_with("RESULT:"));
    let line = lines.next()?;
    if lines.next().is_some() {
        return None;
    }
    let mut words = line.split_whitespace().skip(1);
    let pass = match words.next()? {
        "PASS" => true,
        "FAIL" => false,
        _ => return None,
    };
    let (mut cycles, mut mismatches, mut first) = (None, None, None);
    for w in words {
        let (k, v) = w.split_once('=')?;
        let v: u64 = v.parse().ok()?;
        match k {
            "cycles" => cycles = Some(v),
            "mismatches" => mismatches = Some(v),
            "first_mismatch_cycle" => first = Some(v),
            _ => {}
        }
    }
    let (cycles, mismatches) = (cycles?, mismatches?);
    if pass != (mismatches == 0) {
        return None;
    }
    Some((pass, cycles, mismatches, first, line.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn result_lines_parse() {
        let p = parse_result("x\nRESULT: PASS cycles=12 mismatches=0\n").unwrap();
        assert_eq!((p.0, p.1, p.2, p.3), (true, 12, 0, None));
        let f = parse_result("RESULT: FAIL cycles=9 mismatches=2 first_mismatch_cycle=4").unwrap();
        assert_eq!((f.0, f.1, f.2, f.3), (false, 9, 2, Some(4)));
        assert!(parse_result("RESULT: PASS cycles=9 mismatches=2").is_none());
        assert!(
            parse_result("RESULT: PASS cycles=1 mismatches=0\nRESULT: PASS cycles=1 mismatches=0")
                .is_none()
        );
        assert!(parse_result("no verdict").is_none());
    }
}
