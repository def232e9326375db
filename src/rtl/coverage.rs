//! Coverage of a vector set: the reference RTL's testbench built under Verilator with line
//! and toggle coverage, run on the set, and Verilator's `coverage.dat` read back per module
//! of the unit (the testbench's own lines and signals left out).
//!
//! ```text
//!   rtl_model/*.v + DIR/params.vh + main.cpp --verilator --coverage-line --coverage-toggle-->
//!   Vtb_brdf +vectors=DIR --> RESULT line, coverage.dat (one count per point)
//!   coverage.dat --points under tb_brdf.dut--> per module: lines hit, bits toggled, the rest listed
//! ```
//!
//! Verilator's `--binary` main does not write the coverage file, so the build uses a main of
//! its own (`MAIN_CPP`): the same loop, then `coveragep()->write("coverage.dat")`. A toggle
//! point is one bit of one signal of one instance, counted on each change of the bit (a
//! constant 1 is counted once, at time 0, from the simulator's initial 0: `with_constants`
//! takes those back); a line point is one block of statements.

use crate::rtl::cosim::{self, CosimError, Simulator, Verdict};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The main of the coverage build: Verilator's `--main` loop, then the coverage file.
const MAIN_CPP: &str = r#"// The coverage build's main (chebrdf cosim --coverage): Verilator's --main loop, then
// the coverage counts written to coverage.dat in the working directory.
#include "verilated.h"
#include "verilated_cov.h"
#include "Vtb_brdf.h"
int main(int argc, char** argv) {
    const std::unique_ptr<VerilatedContext> contextp{new VerilatedContext};
    contextp->commandArgs(argc, argv);
    const std::unique_ptr<Vtb_brdf> topp{new Vtb_brdf{contextp.get()}};
    while (!contextp->gotFinish()) {
        topp->eval();
        if (!topp->eventsPending()) break;
        contextp->time(topp->nextTimeSlot());
    }
    topp->final();
    contextp->coveragep()->write("coverage.dat");
    return 0;
}
"#;

/// The coverage of one module of the unit (all its instances).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ModuleCoverage {
    pub module: String,
    pub line_points: usize,
    pub lines_hit: usize,
    pub toggle_bits: usize,
    pub toggled: usize,
    /// `file:line` of each line point never reached.
    pub missed_lines: Vec<String>,
    /// `instance.signal[bit]` of each bit that never toggled both ways (and is not among
    /// `constant`).
    pub untoggled: Vec<String>,
    /// Bits that never toggled and that Yosys proves constant under the configuration
    /// ([`with_constants`]): no set can toggle them.
    pub constant: Vec<String>,
    /// The bits that did toggle and their counts (for [`with_constants`]; not in the JSON).
    #[serde(skip)]
    pub toggled_bits: Vec<(String, u64)>,
}

/// A whole coverage run.
#[derive(Clone, Debug, Serialize)]
pub struct Coverage {
    pub vectors: String,
    pub verdict: String,
    pub pass: bool,
    pub modules: Vec<ModuleCoverage>,
    pub line_points: usize,
    pub lines_hit: usize,
    pub toggle_bits: usize,
    pub toggled: usize,
    /// Toggle bits proven constant ([`with_constants`]; 0 before).
    pub constant_bits: usize,
    /// Bits Yosys calls constant that toggled in the run all the same: a contradiction
    /// between the two tools (the proof or the names wrong), listed rather than hidden;
    /// empty when they agree.
    pub constant_but_toggled: Vec<String>,
    /// The range walk's figures (`--ranges`), whose constant bits are among `constant`.
    pub range_walk: Option<WalkFigures>,
}

/// The figures of a range walk (`rtl::ranges`, which fills them in), as the report gives them.
#[derive(Clone, Debug, Default, Serialize)]
pub struct WalkFigures {
    /// Samples of walk A (every `d` code), the distinct keys it found, the `in_exp` codes,
    /// walk B's samples, and in all (with the replayed first one).
    pub d_codes: u64,
    pub keys: u64,
    pub exp_codes: u64,
    pub walk_b: u64,
    pub samples: u64,
    /// Toggle bits of the unit the walk saw, and of those the ones it never moved
    /// (counted at most once) within its claim: constant for every token.
    pub toggle_bits: usize,
    pub constant_bits: usize,
    pub seconds: f64,
}

impl Coverage {
    /// Toggled of the bits not proven constant: the reachable-toggle coverage.
    pub fn reachable_toggle_fraction(&self) -> f64 {
        self.toggled as f64 / (self.toggle_bits - self.constant_bits).max(1) as f64
    }
    pub fn line_fraction(&self) -> f64 {
        self.lines_hit as f64 / self.line_points.max(1) as f64
    }
    pub fn toggle_fraction(&self) -> f64 {
        self.toggled as f64 / self.toggle_bits.max(1) as f64
    }
}

/// One point of `coverage.dat`.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// `line` or `toggle` (the `page` key's `v_line/...`, `v_toggle/...`).
    pub kind: String,
    pub module: String,
    pub file: String,
    pub line: u32,
    /// The signal of a toggle point (`name[bit]`), the block of a line point.
    pub comment: String,
    /// The instance (`tb_brdf.dut.u_front`).
    pub hier: String,
    pub count: u64,
}

/// Parses the points of a `coverage.dat` (lines `C '<key>\x02<value>\x01...' <count>`).
pub fn parse_points(text: &str) -> Vec<Point> {
    let mut out = Vec::new();
    for line in text.lines() {
        let Some(rest) = line.strip_prefix("C '") else {
            continue;
        };
        let Some((body, count)) = rest.rsplit_once("' ") else {
            continue;
        };
        let Ok(count) = count.trim().parse::<u64>() else {
            continue;
        };
        let mut kv: BTreeMap<&str, &str> = BTreeMap::new();
        for field in body.split('\u{1}').filter(|f| !f.is_empty()) {
            if let Some((k, v)) = field.split_once('\u{2}') {
                kv.insert(k, v);
            }
        }
        let page = kv.get("page").copied().unwrap_or("");
        let (kind, module) = match page.split_once('/') {
            Some((p, m)) => (p.trim_start_matches("v_"), m),
            None => (page, ""),
        };
        // Verilator names a parametrised module's variants `brdf_requant__W18_...`.
        let module = module.split("__").next().unwrap_or(module);
        let hier = kv.get("h").copied().unwrap_or("");
        out.push(Point {
            kind: kind.to_string(),
            module: module.to_string(),
            file: kv.get("f").copied().unwrap_or("").to_string(),
            line: kv.get("l").and_then(|l| l.parse().ok()).unwrap_or(0),
            comment: kv.get("o").copied().unwrap_or("").to_string(),
            hier: hier.strip_prefix("TOP.").unwrap_or(hier).to_string(),
            count,
        });
    }
    out
}

/// Sums the points of the unit under test (instances under `tb_brdf.dut`) per module.
pub fn summarise(points: &[Point]) -> Vec<ModuleCoverage> {
    let mut by: BTreeMap<String, ModuleCoverage> = BTreeMap::new();
    for p in points {
        if !(p.hier == "tb_brdf.dut" || p.hier.starts_with("tb_brdf.dut.")) {
            continue;
        }
        let m = by
            .entry(p.module.clone())
            .or_insert_with(|| ModuleCoverage {
                module: p.module.clone(),
                ..ModuleCoverage::default()
            });
        let file = p.file.rsplit('/').next().unwrap_or(&p.file);
        match p.kind.as_str() {
            "line" | "block" | "branch" => {
                m.line_points += 1;
                if p.count > 0 {
                    m.lines_hit += 1;
                } else {
                    m.missed_lines
                        .push(format!("{file}:{} ({})", p.line, p.hier));
                }
            }
            "toggle" => {
                m.toggle_bits += 1;
                let inst = p.hier.strip_prefix("tb_brdf.").unwrap_or(&p.hier);
                let bit = format!("{inst}.{}", p.comment);
                if p.count > 0 {
                    m.toggled += 1;
                    m.toggled_bits.push((bit, p.count));
                } else {
                    m.untoggled.push(bit);
                }
            }
            _ => {}
        }
    }
    by.into_values().collect()
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CosimError + '_ {
    move |source| CosimError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Builds the testbench of `rtl` under Verilator with coverage, runs it on `vectors` and
/// reads the counts.
pub fn run(rtl: &Path, vectors: &Path) -> Result<Coverage, CosimError> {
    let sources = cosim::rtl_sources(&std::fs::canonicalize(rtl).map_err(io(rtl))?)?;
    let main_dir = tempfile::Builder::new()
        .prefix("chebrdf-coverage-")
        .tempdir()
        .map_err(io(Path::new("temporary directory")))?;
    let main = main_dir.path().join("main.cpp");
    std::fs::write(&main, MAIN_CPP).map_err(io(&main))?;
    let mut all: Vec<PathBuf> = vec![main];
    all.extend(sources);
    let flags = cosim::BuildFlags {
        coverage: true,
        ..cosim::BuildFlags::default()
    };
    let build = cosim::build_sources(Simulator::Verilator, &all, vectors, &flags)?;
    let verdict: Verdict = build.run(vectors, None)?;
    let dat = build.dir().join("coverage.dat");
    let text = std::fs::read_to_string(&dat).map_err(io(&dat))?;
    let modules = summarise(&parse_points(&text));
    let sum = |f: fn(&ModuleCoverage) -> usize| modules.iter().map(f).sum();
    Ok(Coverage {
        vectors: vectors.display().to_string(),
        verdict: verdict.result_line.clone(),
        pass: verdict.pass,
        line_points: sum(|m| m.line_points),
        lines_hit: sum(|m| m.lines_hit),
        toggle_bits: sum(|m| m.toggle_bits),
        toggled: sum(|m| m.toggled),
        constant_bits: 0,
        constant_but_toggled: Vec::new(),
        range_walk: None,
        modules,
    })
}

/// Moves the untoggled bits that are in `constant` (`mutate::constant_bits`: proven
/// constant under the configuration) from each module's `untoggled` to its `constant`.
/// Verilator counts a constant 1 once (its step from the simulator's initial 0 at time
/// 0): such a bit, counted once, is constant too and no longer counted as toggled. A bit
/// in `constant` counted more than once goes to `constant_but_toggled`.
pub fn with_constants(c: &mut Coverage, constant: &std::collections::BTreeSet<String>) {
    c.constant_but_toggled.clear();
    for m in &mut c.modules {
        let (k, u): (Vec<String>, Vec<String>) = std::mem::take(&mut m.untoggled)
            .into_iter()
            .partition(|b| constant.contains(b));
        m.constant = k;
        m.untoggled = u;
        let (init, toggled): (Vec<_>, Vec<_>) = std::mem::take(&mut m.toggled_bits)
            .into_iter()
            .partition(|(b, _)| constant.contains(b));
        m.toggled_bits = toggled;
        for (b, count) in init {
            if count <= 1 {
                m.toggled -= 1;
                m.constant.push(b);
            } else {
                c.constant_but_toggled.push(b);
            }
        }
    }
    c.toggled = c.modules.iter().map(|m| m.toggled).sum();
    c.constant_bits = c.modules.iter().map(|m| m.constant.len()).sum();
}

/// The readable report: per module, lines and toggles, then what was missed.
pub fn table(c: &Coverage) -> String {
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    let Coverage {
        lines_hit,
        line_points,
        toggled,
        toggle_bits,
        ..
    } = *c;
    let mut s = format!(
        "coverage of {} ({}): lines {lines_hit}/{line_points} ({:.1} %), toggle bits {toggled}/{toggle_bits} ({:.1} %)\n\n",
        c.vectors,
        c.verdict,
        pct(lines_hit, line_points),
        pct(toggled, toggle_bits)
    );
    if c.constant_bits > 0 {
        s += &format!(
            "{} bits proven constant under the configuration; reachable toggle bits {}/{} ({:.1} %)\n\n",
            c.constant_bits,
            c.toggled,
            c.toggle_bits - c.constant_bits,
            100.0 * c.reachable_toggle_fraction()
        );
    }
    if let Some(w) = &c.range_walk {
        s += &format!(
            "range walk: {} samples ({} d codes; {} keys, {} in walk B), {} bits never moved: constant for every input ({:.0} s)\n\n",
            w.samples, w.d_codes, w.keys, w.walk_b, w.constant_bits, w.seconds
        );
    }
    if !c.constant_but_toggled.is_empty() {
        s += &format!(
            "{} bits Yosys calls constant toggled in the run (a contradiction): {}\n\n",
            c.constant_but_toggled.len(),
            c.constant_but_toggled.join(", ")
        );
    }
    s += &format!(
        "{:<18} {:>11} {:>7} {:>15} {:>7}\n",
        "module", "lines", "%", "toggle bits", "%"
    );
    for m in &c.modules {
        let ModuleCoverage {
            lines_hit,
            line_points,
            toggled,
            toggle_bits,
            ..
        } = *m;
        s += &format!(
            "{:<18} {lines_hit:>5}/{line_points:<5} {:>6.1} {toggled:>7}/{toggle_bits:<7} {:>6.1}\n",
            m.module,
            pct(lines_hit, line_points),
            pct(toggled, toggle_bits)
        );
    }
    for m in &c.modules {
        if !m.missed_lines.is_empty() {
            s += &format!("\n{}: lines never reached:\n", m.module);
            for l in &m.missed_lines {
                s += &format!("  {l}\n");
            }
        }
        if !m.untoggled.is_empty() {
            s += &format!("\n{}: bits that never toggled both ways:\n", m.module);
            for b in &m.untoggled {
                s += &format!("  {b}\n");
            }
        }
        if !m.constant.is_empty() {
            s += &format!(
                "\n{}: bits proven constant under the configuration (Yosys):\n",
                m.module
            );
            for b in &m.constant {
                s += &format!("  {b}\n");
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_parse_and_sum_per_module() {
        let dat = "# SystemC::Coverage-3\n\
            C '\u{1}t\u{2}toggle\u{1}page\u{2}v_toggle/brdf_clamp__W8\u{1}f\u{2}/r/brdf_clamp.v\u{1}l\u{2}16\u{1}o\u{2}out[3]\u{1}h\u{2}TOP.tb_brdf.dut.u_clamp' 4\n\
            C '\u{1}t\u{2}toggle\u{1}page\u{2}v_toggle/brdf_clamp\u{1}f\u{2}/r/brdf_clamp.v\u{1}l\u{2}16\u{1}o\u{2}out[4]\u{1}h\u{2}tb_brdf.dut.u_clamp' 0\n\
            C '\u{1}t\u{2}line\u{1}page\u{2}v_line/brdf_clamp\u{1}f\u{2}/r/brdf_clamp.v\u{1}l\u{2}20\u{1}h\u{2}tb_brdf.dut.u_clamp' 0\n\
            C '\u{1}t\u{2}line\u{1}page\u{2}v_line/tb_brdf\u{1}f\u{2}/r/tb_brdf.v\u{1}l\u{2}9\u{1}h\u{2}tb_brdf' 0\n";
        let p = parse_points(dat);
        assert_eq!(p.len(), 4);
        assert_eq!(
            (p[0].kind.as_str(), p[0].module.as_str()),
            ("toggle", "brdf_clamp")
        );
        assert_eq!((p[0].line, p[0].count), (16, 4));
        let m = summarise(&p);
        // The testbench's own point is left out.
        assert_eq!(m.len(), 1);
        assert_eq!((m[0].toggle_bits, m[0].toggled), (2, 1));
        assert_eq!((m[0].line_points, m[0].lines_hit), (1, 0));
        assert_eq!(m[0].untoggled, ["dut.u_clamp.out[4]"]);
        assert_eq!(m[0].missed_lines, ["brdf_clamp.v:20 (tb_brdf.dut.u_clamp)"]);
    }
}
