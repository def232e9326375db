//! What a mutation run found: each mutant's class, the counts overall and per module, the
//! two rates (killed of all mutants; killed of those not proven equivalent, the mutation
//! score), the readable table and the JSON (`chebrdf mutate --json`).

use super::{Mutation, Options};
use serde::Serialize;
use std::path::Path;

/// What became of a mutant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Class {
    /// The set under test fails it.
    Killed,
    /// Passed the set and not yet judged further (only during a run).
    Survived,
    /// The mutated netlist is the original's, byte for byte.
    NoOp,
    /// Passed, and its module is proven equivalent to the original.
    Equivalent,
    /// Passed the set under test but fails an `--expose` set: a hole in the set.
    Exposed,
    /// Passed; neither proven equivalent nor exposed.
    Undecided,
}

/// One mutant.
#[derive(Clone, Debug, Serialize)]
pub struct MutantResult {
    pub index: usize,
    pub mode: String,
    /// The Verilog module mutated (every instance of its configuration).
    pub module: String,
    pub cell: String,
    pub src: String,
    pub class: Class,
    /// The first failing cycle (killed: in the set under test; exposed: in `exposed_by`).
    pub cycle: Option<u64>,
    pub exposed_by: Option<String>,
    /// Why a survivor is classed as it is.
    pub why: Option<String>,
    pub prove_s: Option<f64>,
    /// The Yosys command that makes it (`read_rtlil design.il; <command>`).
    pub command: String,
}

impl MutantResult {
    pub(super) fn new(index: usize, m: &Mutation) -> MutantResult {
        MutantResult {
            index,
            mode: m.mode.clone(),
            module: m.base_module.clone(),
            cell: m.cell.clone(),
            src: m.src.clone(),
            class: Class::Survived,
            cycle: None,
            exposed_by: None,
            why: None,
            prove_s: None,
            command: m.command.clone(),
        }
    }
}

/// The counts of one module (or of all).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ModuleRow {
    pub module: String,
    pub mutants: usize,
    pub killed: usize,
    pub no_op: usize,
    pub equivalent: usize,
    pub exposed: usize,
    pub undecided: usize,
}

impl ModuleRow {
    fn add(&mut self, c: Class) {
        self.mutants += 1;
        match c {
            Class::Killed => self.killed += 1,
            Class::NoOp => self.no_op += 1,
            Class::Equivalent => self.equivalent += 1,
            Class::Exposed => self.exposed += 1,
            Class::Undecided | Class::Survived => self.undecided += 1,
        }
    }

    /// Killed of the mutants not shown equivalent (no-op or proven): the mutation score.
    pub fn score(&self) -> f64 {
        let live = self.mutants - self.no_op - self.equivalent;
        if live == 0 {
            1.0
        } else {
            self.killed as f64 / live as f64
        }
    }
}

/// The whole run.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub vectors: String,
    pub top: String,
    pub simulator: String,
    /// `bank` (every mutant in one netlist, built once) or `per-mutant` (a build each).
    pub method: String,
    pub seed: u64,
    pub count: usize,
    pub expose: Vec<String>,
    pub prove_timeout_s: u64,
    pub prove_steps: usize,
    pub total: ModuleRow,
    /// Killed of all mutants.
    pub kill_rate: f64,
    /// Killed of the mutants not shown equivalent.
    pub score: f64,
    pub modules: Vec<ModuleRow>,
    /// Every mutant the set did not kill, equivalent ones included.
    pub survivors: Vec<MutantResult>,
    pub mutants: Vec<MutantResult>,
    pub elaborate_s: f64,
    pub simulate_s: f64,
    pub prove_s: f64,
    pub seconds: f64,
}

impl Report {
    pub(super) fn new(
        vectors: &Path,
        top: &str,
        opts: &Options,
        mutants: Vec<MutantResult>,
        [elaborate_s, simulate_s, prove_s]: [f64; 3],
        seconds: f64,
    ) -> Report {
        let mut total = ModuleRow {
            module: "all".into(),
            ..ModuleRow::default()
        };
        let mut modules: Vec<ModuleRow> = Vec::new();
        for m in &mutants {
            total.add(m.class);
            let row = match modules.iter().position(|r| r.module == m.module) {
                Some(i) => &mut modules[i],
                None => {
                    modules.push(ModuleRow {
                        module: m.module.clone(),
                        ..ModuleRow::default()
                    });
                    modules.last_mut().expect("just pushed")
                }
            };
            row.add(m.class);
        }
        modules.sort_by(|a, b| a.module.cmp(&b.module));
        let kill_rate = total.killed as f64 / total.mutants.max(1) as f64;
        Report {
            vectors: vectors.display().to_string(),
            top: top.to_string(),
            simulator: opts.sim.name().to_string(),
            method: if opts.per_mutant {
                "per-mutant"
            } else {
                "bank"
            }
            .to_string(),
            seed: opts.seed,
            count: mutants.len(),
            expose: opts
                .expose
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            prove_timeout_s: opts.prove_timeout.as_secs(),
            prove_steps: opts.prove_steps,
            score: total.score(),
            total,
            kill_rate,
            modules,
            survivors: mutants
                .iter()
                .filter(|m| m.class != Class::Killed)
                .cloned()
                .collect(),
            mutants,
            elaborate_s,
            simulate_s,
            prove_s,
            seconds,
        }
    }

    /// Survivors that are not shown equivalent: holes of the set (exposed) or unknowns.
    pub fn live_survivors(&self) -> usize {
        self.total.exposed + self.total.undecided
    }
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// The readable report: one row per module and the total, then every survivor.
pub fn table(r: &Report) -> String {
    let mut s = format!(
        "{} mutants of {} ({}, {}, seed {}) on {}: {} killed ({}), score {} of those not equivalent; {:.0} s\n\n",
        r.count,
        r.top,
        r.simulator,
        r.method,
        r.seed,
        r.vectors,
        r.total.killed,
        pct(r.kill_rate),
        pct(r.score),
        r.seconds
    );
    s += &format!(
        "{:<18} {:>7} {:>6} {:>5} {:>5} {:>7} {:>9} {:>7}\n",
        "module", "mutants", "killed", "no-op", "equiv", "exposed", "undecided", "score"
    );
    for row in r.modules.iter().chain(std::iter::once(&r.total)) {
        s += &format!(
            "{:<18} {:>7} {:>6} {:>5} {:>5} {:>7} {:>9} {:>7}\n",
            row.module,
            row.mutants,
            row.killed,
            row.no_op,
            row.equivalent,
            row.exposed,
            row.undecided,
            pct(row.score())
        );
    }
    if !r.survivors.is_empty() {
        s += "\nsurvivors:\n";
    }
    for m in &r.survivors {
        let class = match m.class {
            Class::NoOp => "no-op".to_string(),
            Class::Equivalent => "equivalent (module proven)".to_string(),
            Class::Exposed => format!(
                "EXPOSED by {} at cycle {}",
                m.exposed_by.as_deref().unwrap_or("?"),
                m.cycle.unwrap_or(0)
            ),
            _ => format!("UNDECIDED: {}", m.why.as_deref().unwrap_or("")),
        };
        s += &format!(
            "  #{:<4} {:<16} {:<7} {:<28} {}\n",
            m.index, m.module, m.mode, m.src, class
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn score_leaves_out_equivalent_mutants() {
        let mut row = ModuleRow::default();
        for c in [
            Class::Killed,
            Class::Killed,
            Class::Killed,
            Class::NoOp,
            Class::Equivalent,
            Class::Undecided,
        ] {
            row.add(c);
        }
        assert_eq!((row.mutants, row.killed, row.undecided), (6, 3, 1));
        assert_eq!(row.score(), 0.75);
        assert_eq!(ModuleRow::default().score(), 1.0);
    }
}
