//! The Yosys side of `mutate`: the reference RTL elaborated for one vector set's
//! configuration (its `params.vh`), the list of mutations (`mutate -list`), one Verilog
//! netlist per mutant, and the equivalence proof of a mutated module against the original.
//!
//! ```text
//!   rtl_model/brdf_*.v + params.vh values --chparam, prep--> design.il, original.v
//!   design.il --mutate -list N -seed S -none--> mutations.txt (one `mutate -mode ...` a line)
//!   design.il + line k --mutate, write_verilog--> mutant_k.v      (one Yosys run for all)
//!   design.il + line k --miter -equiv of the module, sat--> proven | differs | timeout
//! ```
//!
//! The scripts are those of YosysHQ's MCY (`mutate -list N -seed S -none -cfg
//! pick_cover_prcnt 0`, then the listed `mutate -mode ...` per mutant), run in the work
//! directory, which holds copies of the set's tables: the RTL's default `ROM_FILE` names
//! (`rom.hex`, `log_rom.hex`, `exp_rom.hex`) are read there, so each netlist carries its tables
//! and a mutation may change a bit of them.

use super::{MutateError, Result, io};
use crate::device::config::Unit;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The elaborated design of one configuration, in its work directory.
pub struct Elaborated {
    /// The top module: `brdf_unit` or `brdf_explog`.
    pub top: &'static str,
    pub work: PathBuf,
    /// The netlist of the unmutated design (`original.v`).
    pub original: PathBuf,
}

/// One line of `mutate -list`: a mutation and where it lies.
#[derive(Clone, Debug)]
pub struct Mutation {
    /// The `mutate -mode ...` command as Yosys listed it.
    pub command: String,
    pub mode: String,
    /// The module as Yosys names it (`$paramod$...\brdf_requant` for a parametrised one).
    pub module: String,
    /// The Verilog module it comes from (`brdf_requant`); empty for the `none` mutation.
    pub base_module: String,
    pub cell: String,
    /// The first `-src` location (file:line.col-line.col), without the directory.
    pub src: String,
}

/// Runs Yosys on a script file in `work`; its log goes to `NAME.log`.
fn yosys(work: &Path, script: &str, name: &str) -> Result<(bool, String)> {
    yosys_limited(work, script, name, None)
}

/// [`yosys`], a failure being the error of `step` (with the log's last lines).
pub(super) fn run(work: &Path, script: &str, name: &str, step: &'static str) -> Result<String> {
    let (ok, log) = yosys(work, script, name)?;
    if !ok {
        return Err(MutateError::Yosys {
            step,
            log: tail(&log),
        });
    }
    Ok(log)
}

/// The most memory one proof may take (kB): the whole unit's miter can grow past a few GB.
const PROOF_MEMORY_KB: u64 = 2_000_000;

/// [`yosys`], killed after `limit` (wall time) and kept under [`PROOF_MEMORY_KB`] when given.
fn yosys_limited(
    work: &Path,
    script: &str,
    name: &str,
    limit: Option<Duration>,
) -> Result<(bool, String)> {
    let path = work.join(format!("{name}.ys"));
    std::fs::write(&path, script).map_err(io(&path))?;
    let mut cmd = match limit {
        None => Command::new("yosys"),
        Some(t) => {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!(
                    "ulimit -v {PROOF_MEMORY_KB}; exec timeout -k 5 {} yosys \"$@\"",
                    t.as_secs().max(1)
                ))
                .arg("sh");
            c
        }
    };
    let out = cmd
        .arg("-q")
        .arg("-l")
        .arg(format!("{name}.log"))
        .arg(&path)
        .current_dir(work)
        .output()
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                MutateError::Missing {
                    program: "yosys",
                    package: "yosys",
                }
            } else {
                io(Path::new("yosys"))(e)
            }
        })?;
    let log = std::fs::read_to_string(work.join(format!("{name}.log"))).unwrap_or_default();
    Ok((out.status.success(), log))
}

/// The `parameter` names of a module's source file, in order.
pub fn parameter_names(src: &str) -> Vec<String> {
    src.lines()
        .filter_map(|l| l.trim_start().strip_prefix("parameter "))
        .map(|rest| {
            let rest = rest.trim_start();
            let rest = rest.strip_prefix("integer ").unwrap_or(rest).trim_start();
            // A ranged one (`parameter [31:0] CUT_DOT = 0`, the pipeline cuts).
            let rest = match rest.strip_prefix('[') {
                Some(r) => r.split_once(']').map_or(r, |(_, after)| after).trim_start(),
                None => rest,
            };
            rest.chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect::<String>()
        })
        .filter(|n| !n.is_empty())
        .collect()
}

/// The integer `localparam`s of a `params.vh`, by name.
pub fn params_vh_values(text: &str) -> Vec<(String, i64)> {
    text.lines()
        .filter_map(|l| l.trim_start().strip_prefix("localparam integer "))
        .filter_map(|rest| {
            let (name, v) = rest.split_once('=')?;
            let v = v.split(';').next()?.trim().parse().ok()?;
            Some((name.trim().to_string(), v))
        })
        .collect()
}

/// What every script of one configuration starts with: the RTL read and its top module's
/// parameters set from the set's `params.vh` (its tables copied into `work`).
struct Frontend {
    top: &'static str,
    /// `read_verilog` and `chparam`, one command a line.
    script: String,
    /// The set's `params.vh`.
    params: String,
}

fn frontend(rtl: &Path, vectors: &Path, work: &Path) -> Result<Frontend> {
    let params_path = vectors.join("params.vh");
    let params = std::fs::read_to_string(&params_path).map_err(io(&params_path))?;
    let unit = crate::rtl::export::unit_of_params(&params);
    let top = unit.rtl_top();
    let tables: &[&str] = match unit {
        Unit::Paper => &["rom.hex"],
        Unit::Explog => &["log_rom.hex", "exp_rom.hex"],
    };
    for t in tables {
        let from = vectors.join(t);
        std::fs::copy(&from, work.join(t)).map_err(io(&from))?;
    }
    let sources: Vec<PathBuf> = crate::rtl::cosim::rtl_sources(rtl)
        .map_err(MutateError::Cosim)?
        .into_iter()
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| !n.starts_with("tb_"))
        })
        .collect();
    let top_path = rtl.join(format!("{top}.v"));
    let top_src = std::fs::read_to_string(&top_path).map_err(io(&top_path))?;
    let values = params_vh_values(&params);
    let mut chparam = String::new();
    for name in parameter_names(&top_src) {
        // String parameters (the table files) keep their defaults, read in `work`.
        if let Some((_, v)) = values.iter().find(|(n, _)| *n == name) {
            chparam += &format!(" -set {name} {v}");
        }
    }
    let files: Vec<String> = sources
        .iter()
        .map(|p| format!("\"{}\"", p.display()))
        .collect();
    let script = format!(
        "read_verilog -defer {files}\n\
         chparam{chparam} {top}\n",
        files = files.join(" "),
    );
    Ok(Frontend {
        top,
        script,
        params,
    })
}

/// Elaborates the RTL of `rtl` for the configuration of the set `vectors` in `work`.
pub fn elaborate(rtl: &Path, vectors: &Path, work: &Path) -> Result<Elaborated> {
    let f = frontend(rtl, vectors, work)?;
    let top = f.top;
    let script = format!(
        "{}hierarchy -top {top}\n\
         prep -top {top}\n\
         write_rtlil design.il\n\
         write_verilog -noattr original.v\n",
        f.script
    );
    run(work, &script, "elaborate", "elaboration")?;
    Ok(Elaborated {
        top,
        work: work.to_path_buf(),
        original: work.join("original.v"),
    })
}

/// The unit's input ports that the testbench drives with 0 for this set: those whose
/// field the set's `stim.hex` does not carry (`HAS_<FIELD> = 0` in `params.vh`; the
/// testbench's `wire [..] in_x = (HAS_IN_X != 0) ? sw[..] : 0` lines name them).
pub fn tied_ports(tb: &str, params: &str) -> Vec<String> {
    let values = params_vh_values(params);
    tb.lines()
        .filter_map(|l| {
            let (lhs, rhs) = l.trim().strip_prefix("wire ")?.split_once('=')?;
            let port = lhs.rsplit(']').next()?.trim();
            let has = rhs.trim().strip_prefix("(HAS_")?.split_once(' ')?.0;
            let absent = values
                .iter()
                .any(|(n, v)| n.strip_prefix("HAS_") == Some(has) && *v == 0);
            (absent && !port.is_empty()).then(|| port.to_string())
        })
        .collect()
}

/// The last lines of a log, for an error message.
fn tail(log: &str) -> String {
    let lines: Vec<&str> = log.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(6)..].join("\n")
}

/// The value after `flag` in a `mutate` command line.
fn arg_of<'a>(line: &'a str, flag: &str) -> Option<&'a str> {
    let mut words = line.split_whitespace();
    while let Some(w) = words.next() {
        if w == flag {
            return words.next();
        }
    }
    None
}

/// Parses one line of `mutate -list`.
pub fn parse_mutation(line: &str) -> Option<Mutation> {
    let line = line.trim();
    if !line.starts_with("mutate ") {
        return None;
    }
    let module = arg_of(line, "-module").unwrap_or("").to_string();
    // `$paramod$<hash>\brdf_requant` (or `$paramod\brdf_requant\W=8...`): the name after
    // the first backslash, up to the next one.
    let base_module = match module.split_once('\\') {
        Some((_, rest)) => rest.split('\\').next().unwrap_or(rest).to_string(),
        None => module.clone(),
    };
    let src = arg_of(line, "-src")
        .map(|s| s.rsplit('/').next().unwrap_or(s).to_string())
        .unwrap_or_default();
    Some(Mutation {
        command: line.to_string(),
        mode: arg_of(line, "-mode")?.to_string(),
        module,
        base_module,
        cell: arg_of(line, "-cell").unwrap_or("").to_string(),
        src,
    })
}

/// `count` mutations (plus the `none` one, first) from `seed`, sampled evenly over the
/// design by Yosys.
pub fn list(e: &Elaborated, count: usize, seed: u64) -> Result<Vec<Mutation>> {
    // `-none` puts the `none` mutation among the N listed: ask for one more.
    let script = format!(
        "read_rtlil design.il\n\
         mutate -list {} -seed {seed} -none -cfg pick_cover_prcnt 0 -o mutations.txt\n",
        count + 1
    );
    run(&e.work, &script, "list", "mutate -list")?;
    let path = e.work.join("mutations.txt");
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    Ok(text.lines().filter_map(parse_mutation).collect())
}

/// The netlist file of mutant `k`.
pub fn mutant_path(e: &Elaborated, k: usize) -> PathBuf {
    e.work.join(format!("mutant_{k:04}.v"))
}

/// The flattened and optimised netlist of mutant `k` (of the original: `k = None`).
pub fn flat_path(e: &Elaborated, k: Option<usize>) -> PathBuf {
    match k {
        Some(k) => e.work.join(format!("mutant_{k:04}.flat.v")),
        None => e.work.join("original.flat.v"),
    }
}

/// Flattens and optimises the design in Yosys, then writes it.
const FLAT: &str = "flatten\nopt -full\nopt_clean -purge\nwrite_verilog -noattr";

/// Writes every mutant's netlist in one Yosys run (the design is loaded once and restored
/// before each mutation).
pub fn write_mutants(e: &Elaborated, ms: &[Mutation]) -> Result<()> {
    let mut script = String::from("read_rtlil design.il\ndesign -save original\n");
    for (k, m) in ms.iter().enumerate() {
        script += &format!(
            "design -load original\n{}\nwrite_verilog -noattr mutant_{k:04}.v\n",
            m.command
        );
    }
    run(&e.work, &script, "mutants", "writing the mutants")?;
    Ok(())
}

/// Writes the flattened and optimised netlist of mutant `k` (the original for `None`),
/// each in a Yosys run of its own from `design.il`, so that the names Yosys makes up come
/// out alike: a mutant whose flat netlist is the original's changes nothing (an unused
/// port, a constant written over itself). Names that still come out otherwise only make a
/// no-op look like a change, never the other way round.
pub fn write_flat(e: &Elaborated, k: Option<usize>, m: Option<&Mutation>) -> Result<PathBuf> {
    let path = flat_path(e, k);
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("flat.v");
    let cmd = m.map(|m| m.command.as_str()).unwrap_or("");
    let script = format!("read_rtlil design.il\n{cmd}\n{FLAT} {name}\n");
    let stem = name.trim_end_matches(".v").replace('.', "_");
    run(&e.work, &script, &stem, "flattening a mutant")?;
    Ok(path)
}

/// What the equivalence proof of one mutated module gave.
#[derive(Clone, Debug, PartialEq)]
pub enum Proof {
    /// The mutated module equals the original for every input (and, with registers, every
    /// cycle from power-up: temporal induction).
    Equivalent,
    /// Some input of the module tells them apart (its other instances' contexts may never
    /// produce it).
    Differs,
    /// Neither within the time and the steps.
    Unknown,
}

/// Proves `m`'s module equivalent to the original (a miter of the two, flattened, `sat
/// -tempinduct` from power-up with all registers zero), within `timeout`.
/// `sets` are further `sat` options (`-set gold.WIRE[..] V`: constraints on the original's
/// wires, kept through the optimisation; `mutate::ranges`), empty for the plain proof.
pub fn prove(
    e: &Elaborated,
    k: usize,
    m: &Mutation,
    (steps, timeout): (usize, Duration),
    sets: &str,
) -> Result<(Proof, f64)> {
    let start = Instant::now();
    let secs = timeout.as_secs().max(1);
    let keep = match sets.is_empty() {
        true => "",
        false => "setattr -set keep 1 chebrdf_gold/w:*\n",
    };
    let script = format!(
        "read_rtlil design.il\n\
         design -save original\n\
         {cmd}\n\
         rename {module} chebrdf_mutant\n\
         design -copy-from original -as chebrdf_gold {module}\n\
         {keep}\
         miter -equiv -flatten -make_assert -ignore_gold_x chebrdf_gold chebrdf_mutant chebrdf_miter\n\
         hierarchy -top chebrdf_miter\n\
         memory_map\n\
         opt -fast\n\
         sat -prove-asserts -set-init-zero -tempinduct -seq 1 -maxsteps {steps} -timeout {secs}{sets} chebrdf_miter\n",
        cmd = m.command,
        module = m.module,
    );
    // Killed at the time limit or out of memory: no proof.
    let limit = timeout + Duration::from_secs(30);
    let name = match sets.is_empty() {
        true => format!("prove_{k:04}"),
        false => format!("prove_ranges_{k:04}"),
    };
    let (_, log) = yosys_limited(&e.work, &script, &name, Some(limit))?;
    let proof = if log.contains("Induction step proven: SUCCESS!") {
        Proof::Equivalent
    } else if log.contains("model found for base case") {
        Proof::Differs
    } else {
        // A timeout, or an induction that did not close within the steps.
        Proof::Unknown
    };
    Ok((proof, start.elapsed().as_secs_f64()))
}

/// What the proof of a mutant inside the whole unit gave.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitProof {
    /// The flattened mutated unit equals the original for every input sequence from
    /// power-up (temporal induction closed).
    Equivalent,
    /// An input sequence from power-up tells them apart at this cycle (the base case):
    /// the sequence, one `cycle port value` a line, as SAT found it.
    Exposed(usize, Vec<String>),
    /// No difference in the first this many cycles from power-up; the induction did not
    /// close within the steps and the time.
    Clean(usize),
}

/// Proves `m` inside the whole unit: the mutated unit, flattened with the configuration's
/// parameters and tables, against the original (a miter whose identical logic Yosys
/// merges), `sat -tempinduct` from power-up with all registers zero (as `brdf_unit` powers
/// up), within `timeout`. Unlike the module's proof, a base case that fails here is a
/// real input sequence of the unit.
pub fn prove_unit(
    e: &Elaborated,
    k: usize,
    m: &Mutation,
    steps: usize,
    timeout: Duration,
) -> Result<(UnitProof, f64)> {
    let start = Instant::now();
    let secs = timeout.as_secs().max(1);
    let top = e.top;
    let script = format!(
        "read_rtlil design.il
         {cmd}
         flatten
         rename {top} chebrdf_mutant
         design -stash mutant
         read_rtlil design.il
         flatten
         rename {top} chebrdf_gold
         design -copy-from mutant -as chebrdf_mutant chebrdf_mutant
         miter -equiv -flatten -make_assert -ignore_gold_x chebrdf_gold chebrdf_mutant chebrdf_miter
         hierarchy -top chebrdf_miter
         memory_map
         opt -fast
         sat -prove-asserts -set-init-zero -tempinduct -seq 1 -maxsteps {steps} -timeout {secs} -show-inputs chebrdf_miter
",
        cmd = m.command,
    );
    let limit = timeout + Duration::from_secs(60);
    let (_, log) = yosys_limited(&e.work, &script, &format!("unit_{k:04}"), Some(limit))?;
    let clean = log.matches("Induction step failed").count();
    let proof = if log.contains("Induction step proven: SUCCESS!") {
        UnitProof::Equivalent
    } else if log.contains("model found for base case") {
        UnitProof::Exposed(clean + 1, counterexample(&log))
    } else {
        UnitProof::Clean(clean)
    };
    Ok((proof, start.elapsed().as_secs_f64()))
}

/// The input lines of the model `sat -show-inputs` printed (`  STEP \in_x  DEC  HEX  BIN`),
/// as `STEP in_x DEC`.
fn counterexample(log: &str) -> Vec<String> {
    log.lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            let step: usize = w.first()?.parse().ok()?;
            let name = w.get(1)?.strip_prefix('\\')?;
            Some(format!("{step} {name} {}", w.get(2)?))
        })
        .collect()
}

/// The flattened design's wire bits that are constants (see `mutate::constant_bits`), as
/// `dut.NAME[BIT]` (`dut.NAME` for one-bit wires). Its own elaboration, not `design.il`:
/// `prep` has already removed the wires nothing reads (a phong register of a blinn set,
/// tied to 0), and those are exactly the bits a coverage run lists. So: every wire kept
/// (`keep`, before `memory`, whose clean-up would remove them too), the ports the testbench ties to 0 for this set ([`tied_ports`]) made
/// constants, the ROM mapped to logic (a bit that is 0 in every word is a constant), then
/// constant propagation (`opt -full`).
pub fn constant_bits(
    rtl: &Path,
    vectors: &Path,
    work: &Path,
) -> Result<std::collections::BTreeSet<String>> {
    let f = frontend(rtl, vectors, work)?;
    let top = f.top;
    let tb_path = rtl.join("tb_brdf.v");
    let tb = std::fs::read_to_string(&tb_path).map_err(io(&tb_path))?;
    let tied = tied_ports(&tb, &f.params);
    let mut script = format!("{}hierarchy -top {top}\nproc\n", f.script);
    for p in &tied {
        script += &format!("delete -input {top}/{p}\n");
    }
    script += &format!("cd {top}\n");
    for p in &tied {
        script += &format!("connect -set {p} 0\n");
    }
    script +=
        "cd ..\nflatten\nsetattr -set keep 1 w:*\nmemory\nopt -full\nwrite_json constants.json\n";
    run(work, &script, "constants", "constant propagation")?;
    let path = work.join("constants.json");
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|err| MutateError::Yosys {
        step: "reading constants.json",
        log: err.to_string(),
    })?;
    let mut out = std::collections::BTreeSet::new();
    let nets = v["modules"][top]["netnames"].as_object();
    for (name, net) in nets.into_iter().flatten() {
        if net["hide_name"].as_u64() == Some(1) {
            continue;
        }
        let bits = net["bits"].as_array().map(Vec::as_slice).unwrap_or(&[]);
        let offset = net["offset"].as_i64().unwrap_or(0);
        let upto = net["upto"].as_u64() == Some(1);
        for (i, b) in bits.iter().enumerate() {
            if !matches!(b.as_str(), Some("0" | "1")) {
                continue;
            }
            if bits.len() == 1 {
                // Verilator indexes a one-bit vector by its range (`reg [1:1] v`: `v[1]`).
                out.insert(format!("dut.{name}"));
                out.insert(format!("dut.{name}[{offset}]"));
            } else {
                let k = if upto { bits.len() - 1 - i } else { i } as i64 + offset;
                out.insert(format!("dut.{name}[{k}]"));
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutation_lines_parse() {
        let l = r"mutate -mode inv -module $paramod$eedf\brdf_requant -cell $ternary$/x/brdf_requant.v:61$159 -port Y -portbit 11 -wire sat -wirebit 11 -src /x/rtl_model/brdf_requant.v:61.30-61.33 -src /x/brdf_requant.v:61.36-61.77";
        let m = parse_mutation(l).unwrap();
        assert_eq!(m.mode, "inv");
        assert_eq!(m.base_module, "brdf_requant");
        assert_eq!(m.module, r"$paramod$eedf\brdf_requant");
        assert_eq!(m.src, "brdf_requant.v:61.30-61.33");
        let n = parse_mutation("mutate -mode none").unwrap();
        assert_eq!((n.mode.as_str(), n.base_module.as_str()), ("none", ""));
        let top = parse_mutation("mutate -mode const0 -module brdf_unit -cell x").unwrap();
        assert_eq!(top.base_module, "brdf_unit");
        assert!(parse_mutation("# comment").is_none());
    }

    #[test]
    fn tied_ports_are_the_absent_fields() {
        let tb = "    wire [W_N-1:0] in_exp = sw[POS_IN_EXP +: W_N];\n    wire [W_IN-1:0] in_l_x = (HAS_IN_L_X != 0) ? sw[POS_IN_L_X +: W_IN] : {W_IN{1'b0}};\n    wire [W_X-1:0] in_x = (HAS_IN_X != 0) ? sw[POS_IN_X +: W_X] : {W_X{1'b0}};\n";
        let vh = "localparam integer HAS_IN_L_X = 0;\nlocalparam integer HAS_IN_X = 1;\n";
        assert_eq!(tied_ports(tb, vh), ["in_l_x"]);
    }

    #[test]
    fn parameters_and_values_parse() {
        let src = "module m #(\n    parameter integer N_MAX = 1000,\n    parameter ROM_FILE = \"rom.hex\",\n  parameter integer W_N=10,\n    parameter [31:0] CUT_DOT = 0,\n) ();\nlocalparam integer X = 1;";
        assert_eq!(
            parameter_names(src),
            ["N_MAX", "ROM_FILE", "W_N", "CUT_DOT"]
        );
        let vh = "localparam integer N_MAX            =       1000;  // x\nlocalparam integer K = -3;\n`define CHEBRDF_CUTS\n";
        assert_eq!(
            params_vh_values(vh),
            [("N_MAX".to_string(), 1000), ("K".to_string(), -3)]
        );
    }
}
