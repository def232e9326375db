//! Mutation testing of a vector set: how many small bugs in the reference RTL the set
//! catches. Yosys's `mutate` pass (the one YosysHQ's MCY is built on) makes N mutants of
//! the RTL elaborated for the set's configuration; as in MCY they all go into one netlist,
//! the bank, where the control input `mutsel` selects one (`bank`), so the testbench
//! (`tb_brdf.v`, as `chebrdf cosim`) is built once and each mutant is one run of it on all
//! cores, ended at its first mismatch; every survivor is then put to an equivalence proof
//! of its mutated module and, if it has none, to further vector sets.
//!
//! ```text
//!   DIR/params.vh --yosys: chparam, prep--> design.il --mutate -list N -seed S--> mutations
//!        |                                                    |
//!        v                                                    v
//!   tb_brdf.v + bank.v (mutate -ctrl) --verilator | iverilog, once--> +mutsel=k on DIR
//!        --> killed | survived  (+mutsel=0, the original, must pass)
//!   survived --miter -equiv of the module, sat -tempinduct--> equivalent | differs | unknown
//!   not equivalent --run on each --expose set--> exposed (set, cycle) | undecided
//! ```
//!
//! A mutant whose netlist, as written or flattened and optimised by Yosys, is byte for byte
//! the original's (a constant written over the same constant, an unused port) is a no-op;
//! each mutant's own netlist is written for that (and for `per_mutant`, the way before the
//! bank: one build per mutant and run).
//! The proof is of the mutated module alone, for every input and, with registers, every
//! cycle from power-up (the module's parameters are the configuration's): a proof is sound
//! for the whole unit, but a module that differs for some input may still be equivalent in
//! the unit, where that input never comes; such a survivor that no set exposes is
//! undecided, listed with why. `report` has the figures, the table and the JSON.

mod bank;
pub mod ranges;
mod report;
mod yosys;

pub use report::{Class, ModuleRow, MutantResult, Report, table};
pub use yosys::{Mutation, Proof, UnitProof, parameter_names, params_vh_values, parse_mutation};

use crate::rtl::cosim::{self, CosimError, Simulator};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Why a mutation run could not give a verdict.
#[derive(Debug, thiserror::Error)]
pub enum MutateError {
    #[error(
        "`{program}` not found: mutation testing needs it (Debian package `{package}`: apt-get install {package})"
    )]
    Missing {
        program: &'static str,
        package: &'static str,
    },
    #[error(transparent)]
    Cosim(#[from] CosimError),
    #[error("yosys failed in {step}:\n{log}")]
    Yosys { step: &'static str, log: String },
    #[error(
        "the unmutated netlist fails {0} ({1}); the set does not match the RTL, so no mutant can be judged"
    )]
    OriginalFails(PathBuf, String),
    #[error(
        "{0} is of another configuration than the set under test (its parameter {1} differs); --expose sets must share the configuration"
    )]
    OtherConfig(PathBuf, String),
    #[error("--count must be at least 1")]
    NoMutants,
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

type Result<T> = std::result::Result<T, MutateError>;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> MutateError + '_ {
    move |source| MutateError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// Mutants (besides the `none` one Yosys lists first, which is not counted).
    pub count: usize,
    pub seed: u64,
    /// The RTL directory (`rtl_model/`, its `tb_brdf.v` included).
    pub rtl: PathBuf,
    pub sim: Simulator,
    /// Further vector sets of the same configuration that survivors are run on.
    pub expose: Vec<PathBuf>,
    /// Time for each equivalence proof.
    pub prove_timeout: Duration,
    /// Induction depth of each proof (at least the module's register depth).
    pub prove_steps: usize,
    pub progress: bool,
    /// Time for the proof of a survivor inside the whole unit (zero: none), made when its
    /// module's proof and the further sets leave it open.
    pub prove_unit: Duration,
    /// Put survivors to the proofs and the further sets (`export --regression`, which needs
    /// only the kills, does not).
    pub prove: bool,
    /// Build each mutant's own netlist for each run (the way before the bank: slower, kept
    /// to check the bank against).
    pub per_mutant: bool,
    /// Run the range walk (`rtl::ranges`) and prove each survivor that its module's plain
    /// proof leaves open again, with the bits the walk shows 0 set on the original's side
    /// (`ranges`): equivalent wherever the unit can drive the module.
    pub ranges: bool,
}

impl Options {
    /// The defaults of `chebrdf mutate` for the set's RTL directory.
    pub fn new(rtl: PathBuf) -> Options {
        Options {
            count: 200,
            seed: 1,
            rtl,
            sim: Simulator::Verilator,
            expose: Vec::new(),
            prove_timeout: Duration::from_secs(60),
            prove_steps: 12,
            progress: false,
            per_mutant: false,
            prove: true,
            prove_unit: Duration::ZERO,
            ranges: false,
        }
    }
}

/// The parameters of the top module as the set's `params.vh` gives them (what a netlist
/// is elaborated for).
fn configuration(rtl: &Path, vectors: &Path) -> Result<Vec<(String, i64)>> {
    let params_path = vectors.join("params.vh");
    let text = std::fs::read_to_string(&params_path).map_err(io(&params_path))?;
    let top = crate::rtl::export::unit_of_params(&text).rtl_top();
    let top_path = rtl.join(format!("{top}.v"));
    let src = std::fs::read_to_string(&top_path).map_err(io(&top_path))?;
    let values = params_vh_values(&text);
    Ok(parameter_names(&src)
        .into_iter()
        .filter_map(|n| values.iter().find(|(v, _)| *v == n).cloned())
        .collect())
}

/// The verdict of one run: `None` if it passes, else the first mismatching cycle.
fn first_failure(v: cosim::Verdict) -> Option<u64> {
    if v.pass {
        None
    } else {
        Some(v.first_mismatch.unwrap_or(0))
    }
}

/// The testbench around the mutants for one vector set: the bank built once, or (with
/// `per_mutant`) a build of each mutant's own netlist per run.
struct Bench<'a> {
    e: &'a yosys::Elaborated,
    sim: Simulator,
    tb: PathBuf,
    vectors: PathBuf,
    bank: Option<cosim::Build>,
}

impl<'a> Bench<'a> {
    fn new(e: &'a yosys::Elaborated, opts: &Options, tb: &Path, vectors: &Path) -> Result<Self> {
        let bank = match opts.per_mutant {
            true => None,
            false => Some(cosim::build_netlist(
                opts.sim,
                tb,
                &bank::path(e),
                bank::WRAPPER,
                vectors,
            )?),
        };
        Ok(Bench {
            e,
            sim: opts.sim,
            tb: tb.to_path_buf(),
            vectors: vectors.to_path_buf(),
            bank,
        })
    }

    /// Runs mutant `k` (the original for `None`), ending at its first mismatch.
    fn run(&self, k: Option<usize>) -> Result<Option<u64>> {
        let v = match &self.bank {
            Some(b) => {
                let sel = format!("mutsel={}", k.map_or(0, bank::select));
                b.run_with(&self.vectors, None, &["stop_on_mismatch", &sel])?
            }
            None => {
                let netlist = match k {
                    Some(k) => yosys::mutant_path(self.e, k),
                    None => self.e.original.clone(),
                };
                let b =
                    cosim::build_netlist(self.sim, &self.tb, &netlist, self.e.top, &self.vectors)?;
                b.run_with(&self.vectors, None, &["stop_on_mismatch"])?
            }
        };
        Ok(first_failure(v))
    }

    /// The unmutated design must pass the set, or no verdict on a mutant means anything.
    fn check_original(&self) -> Result<()> {
        match self.run(None)? {
            None => Ok(()),
            Some(c) => Err(MutateError::OriginalFails(
                self.vectors.clone(),
                format!("first mismatch at cycle {c}"),
            )),
        }
    }
}

/// What the proof and the further sets made of survivor `k`.
struct Settled {
    k: usize,
    class: Class,
    why: String,
    /// The set that exposes it and the first failing cycle there.
    hit: Option<(String, u64)>,
    secs: f64,
}

/// The class of survivor `k` from its module's proof, the further sets' runs and the proof
/// inside the whole unit (if made).
fn settle(
    k: usize,
    (proof, secs): (&Proof, f64),
    hit: Option<(String, u64)>,
    ranged: Option<(usize, f64)>,
    unit: Option<(UnitProof, f64)>,
    opts: &Options,
) -> Settled {
    let module_why = match proof {
        Proof::Equivalent => "its module is proven equivalent (miter, sat -tempinduct)",
        Proof::Differs => {
            "the module differs from the original for some input (SAT), which the unit may never give it"
        }
        Proof::Unknown => "no proof of the module within the time and induction depth",
    };
    let mut out = Settled {
        k,
        class: Class::Undecided,
        why: module_why.to_string(),
        hit,
        secs,
    };
    if *proof == Proof::Equivalent {
        out.class = Class::Equivalent;
        return out;
    }
    if let Some((facts, s)) = ranged {
        out.secs += s;
        out.class = Class::Equivalent;
        out.why = format!(
            "{module_why}; proven equivalent for every input the unit can give it: the miter holds wherever the {facts} bits of the module that the range walk shows 0 for every input (rtl::ranges) are 0 (sat -tempinduct with them set on the original)"
        );
        return out;
    }
    if out.hit.is_some() {
        out.class = Class::Exposed;
        return out;
    }
    let Some((u, unit_secs)) = unit else {
        return out;
    };
    out.secs += unit_secs;
    match u {
        UnitProof::Equivalent => {
            out.class = Class::Equivalent;
            out.why = format!(
                "{module_why}; proven equivalent inside the whole unit (the flattened unit at the configuration's parameters and tables, miter, sat -tempinduct)"
            );
        }
        UnitProof::Exposed(c, trace) => {
            out.class = Class::Exposed;
            out.hit = Some(("sat: the whole unit from power-up".into(), c as u64));
            out.why = format!(
                "{module_why}; inside the whole unit an input sequence from power-up tells it apart at cycle {c} (SAT): {}",
                trace.join(", ")
            );
        }
        UnitProof::Clean(n) => {
            out.why = format!(
                "{module_why}; inside the whole unit no input sequence tells it apart in the first {n} cycles from power-up (SAT), and no induction closed within {} steps and {} s",
                opts.prove_steps,
                opts.prove_unit.as_secs()
            );
        }
    }
    out
}

/// The elaborated design of the set `vectors`, its mutations, and their netlists (one per
/// mutant; and the bank unless `per_mutant`).
fn prepare(
    rtl: &Path,
    vectors: &Path,
    work: &Path,
    opts: &Options,
) -> Result<(yosys::Elaborated, Vec<Mutation>)> {
    let e = yosys::elaborate(rtl, vectors, work)?;
    let mutations: Vec<Mutation> = yosys::list(&e, opts.count, opts.seed)?
        .into_iter()
        .filter(|m| m.mode != "none")
        .collect();
    yosys::write_mutants(&e, &mutations)?;
    if !opts.per_mutant {
        bank::write(&e, &mutations)?;
    }
    Ok((e, mutations))
}

fn work_dir() -> Result<tempfile::TempDir> {
    tempfile::Builder::new()
        .prefix("chebrdf-mutate-")
        .tempdir()
        .map_err(io(Path::new("temporary work directory")))
}

/// Mutates the RTL for the configuration of the set `vectors` and runs every mutant on it.
pub fn run(vectors: &Path, opts: &Options) -> Result<Report> {
    if opts.count == 0 {
        return Err(MutateError::NoMutants);
    }
    let start = Instant::now();
    let rtl = std::fs::canonicalize(&opts.rtl).map_err(io(&opts.rtl))?;
    let vectors = std::fs::canonicalize(vectors).map_err(io(vectors))?;
    let tb = rtl.join("tb_brdf.v");
    let config = configuration(&rtl, &vectors)?;
    let mut expose = Vec::new();
    for set in &opts.expose {
        let set = std::fs::canonicalize(set).map_err(io(set))?;
        let other = configuration(&rtl, &set)?;
        if let Some((name, _)) = config.iter().find(|p| !other.contains(p)) {
            return Err(MutateError::OtherConfig(set, name.clone()));
        }
        expose.push(set);
    }
    let work = work_dir()?;
    let (e, mutations) = prepare(&rtl, &vectors, work.path(), opts)?;
    let bench = Bench::new(&e, opts, &tb, &vectors)?;
    bench.check_original()?;
    let original = std::fs::read(&e.original).map_err(io(&e.original))?;
    let original_flat = yosys::write_flat(&e, None, None)?;
    let original_flat = std::fs::read(&original_flat).map_err(io(&original_flat))?;
    let elaborate_s = start.elapsed().as_secs_f64();

    let t_sim = Instant::now();
    let bar = crate::io::progress::bar(opts.progress, mutations.len() as u64, "mutants", false);
    let mut results: Vec<MutantResult> = mutations
        .par_iter()
        .enumerate()
        .map(|(k, m)| -> Result<MutantResult> {
            let path = yosys::mutant_path(&e, k);
            let text = std::fs::read(&path).map_err(io(&path))?;
            let mut r = MutantResult::new(k, m);
            if text == original {
                r.class = Class::NoOp;
                r.why = Some("the mutated netlist is the original's".into());
            } else if let Some(c) = bench.run(Some(k))? {
                r.class = Class::Killed;
                r.cycle = Some(c);
            } else {
                // Only a survivor is worth flattening (a second or two of Yosys each).
                // A mutant Yosys cannot optimise (a register tied to a constant against
                // its power-up value: conflicting init values) is no no-op.
                let flat = match yosys::write_flat(&e, Some(k), Some(m)) {
                    Ok(flat) => std::fs::read(&flat).map_err(io(&flat))?,
                    Err(MutateError::Yosys { .. }) => Vec::new(),
                    Err(err) => return Err(err),
                };
                if flat == original_flat {
                    r.class = Class::NoOp;
                    r.why = Some(
                        "flattened and optimised, the mutated netlist is the original's".into(),
                    );
                }
            }
            bar.inc(1);
            Ok(r)
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let simulate_s = t_sim.elapsed().as_secs_f64();

    // Survivors: the proof, then the other sets for those it does not settle.
    let t_prove = Instant::now();
    let survivors: Vec<usize> = results
        .iter()
        .filter(|r| r.class == Class::Survived && opts.prove)
        .map(|r| r.index)
        .collect();
    for r in results.iter_mut().filter(|r| r.class == Class::Survived) {
        r.class = Class::Undecided;
        r.why = Some("not put to a proof (only the kills were asked for)".into());
    }
    let bar = crate::io::progress::bar(opts.progress, survivors.len() as u64, "survivors", false);
    let proofs: Vec<(usize, Proof, f64)> = survivors
        .par_iter()
        .map(|&k| -> Result<_> {
            let steps = (opts.prove_steps, opts.prove_timeout);
            let (proof, secs) = yosys::prove(&e, k, &mutations[k], steps, "")?;
            bar.inc(1);
            Ok((k, proof, secs))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let mut open: Vec<usize> = proofs
        .iter()
        .filter(|(_, p, _)| *p != Proof::Equivalent)
        .map(|(k, _, _)| *k)
        .collect();
    // The range facts for those the plain proof leaves open.
    let mut ranged: Vec<Option<(usize, f64)>> = vec![None; mutations.len()];
    if opts.ranges && !open.is_empty() {
        let walk = crate::rtl::ranges::walk(&rtl, &vectors, Default::default())?;
        let zero: std::collections::BTreeSet<String> = walk
            .constant
            .iter()
            .filter(|(_, one)| !**one)
            .map(|(n, _)| n.clone())
            .collect();
        let il_path = e.work.join("design.il");
        let il = std::fs::read_to_string(&il_path).map_err(io(&il_path))?;
        let h = ranges::Hierarchy::parse(&il, e.top);
        let bar = crate::io::progress::bar(opts.progress, open.len() as u64, "ranges", false);
        let got = open
            .par_iter()
            .map(|&k| -> Result<_> {
                let facts = h.facts(&mutations[k].module, &zero);
                let mut out = None;
                if !facts.is_empty() {
                    let sets = ranges::set_options(&facts);
                    let steps = (opts.prove_steps, opts.prove_timeout);
                    let (p, secs) = yosys::prove(&e, k, &mutations[k], steps, &sets)?;
                    out = (p == Proof::Equivalent).then_some((facts.len(), secs));
                }
                bar.inc(1);
                Ok((k, out))
            })
            .collect::<Result<Vec<_>>>()?;
        bar.finish_and_clear();
        for (k, r) in got {
            ranged[k] = r;
        }
        open.retain(|&k| ranged[k].is_none());
    }
    // Each further set's bench is built only if a survivor is left for it.
    let mut hits: Vec<Option<(String, u64)>> = vec![None; mutations.len()];
    for set in &expose {
        let left: Vec<usize> = open
            .iter()
            .copied()
            .filter(|&k| hits[k].is_none())
            .collect();
        if left.is_empty() {
            break;
        }
        let b = Bench::new(&e, opts, &tb, set)?;
        b.check_original()?;
        let got = left
            .par_iter()
            .map(|&k| b.run(Some(k)))
            .collect::<Result<Vec<_>>>()?;
        for (&k, c) in left.iter().zip(got) {
            hits[k] = c.map(|c| (set.display().to_string(), c));
        }
    }
    // Left: the proof inside the whole unit, if asked for.
    let left: Vec<usize> = open
        .iter()
        .copied()
        .filter(|&k| hits[k].is_none() && !opts.prove_unit.is_zero())
        .collect();
    let bar = crate::io::progress::bar(opts.progress, left.len() as u64, "whole unit", false);
    let units: Vec<(usize, UnitProof, f64)> = left
        .par_iter()
        .map(|&k| -> Result<_> {
            let (p, secs) =
                yosys::prove_unit(&e, k, &mutations[k], opts.prove_steps, opts.prove_unit)?;
            bar.inc(1);
            Ok((k, p, secs))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let mut unit: Vec<Option<(UnitProof, f64)>> = vec![None; mutations.len()];
    for (k, p, secs) in units {
        unit[k] = Some((p, secs));
    }
    let settled = proofs.into_iter().map(|(k, proof, secs)| {
        let (hit, u) = (hits[k].take(), unit[k].take());
        settle(k, (&proof, secs), hit, ranged[k], u, opts)
    });
    for st in settled {
        let r = &mut results[st.k];
        r.class = st.class;
        r.why = Some(st.why);
        r.prove_s = Some(st.secs);
        if let Some((set, c)) = st.hit {
            r.exposed_by = Some(set);
            r.cycle = Some(c);
        }
    }
    let prove_s = t_prove.elapsed().as_secs_f64();
    Ok(Report::new(
        &vectors,
        e.top,
        opts,
        results,
        [elaborate_s, simulate_s, prove_s],
        start.elapsed().as_secs_f64(),
    ))
}

/// Runs the mutants `which` of a run with `opts` (their indices in its report) on another
/// set of the same configuration: each one's first failing cycle there, `None` if it
/// passes. No proofs: `export --regression` asks only whether a smaller set keeps the kills.
pub fn kills(vectors: &Path, opts: &Options, which: &[usize]) -> Result<Vec<Option<u64>>> {
    let rtl = std::fs::canonicalize(&opts.rtl).map_err(io(&opts.rtl))?;
    let vectors = std::fs::canonicalize(vectors).map_err(io(vectors))?;
    let tb = rtl.join("tb_brdf.v");
    let work = work_dir()?;
    let (e, _) = prepare(&rtl, &vectors, work.path(), opts)?;
    let bench = Bench::new(&e, opts, &tb, &vectors)?;
    bench.check_original()?;
    let bar = crate::io::progress::bar(opts.progress, which.len() as u64, "mutants", false);
    let out = which
        .par_iter()
        .map(|&k| {
            let r = bench.run(Some(k));
            bar.inc(1);
            r
        })
        .collect::<Result<Vec<_>>>()?;
    bar.finish_and_clear();
    Ok(out)
}

/// The bits of the unit that Yosys proves constant under the configuration of the set
/// `vectors`, named as the coverage report names a toggle point (`dut.INSTANCE.SIGNAL[BIT]`,
/// a one-bit signal without the index): the RTL elaborated for the set's parameters and
/// tables, flattened with every wire kept, the input ports the testbench ties to 0 for
/// this set (the fields its `stim.hex` does not carry: L and V of a blinn set) made
/// constants, the ROM mapped to logic, then constant propagation (`opt -full`). Sound but
/// not complete: a bit missing here may still never toggle (a rounding sum's high bit
/// that the formats' ranges fix, say).
pub fn constant_bits(rtl: &Path, vectors: &Path) -> Result<std::collections::BTreeSet<String>> {
    let rtl = std::fs::canonicalize(rtl).map_err(io(rtl))?;
    let vectors = std::fs::canonicalize(vectors).map_err(io(vectors))?;
    let work = tempfile::Builder::new()
        .prefix("chebrdf-constants-")
        .tempdir()
        .map_err(io(Path::new("temporary work directory")))?;
    yosys::constant_bits(&rtl, &vectors, work.path())
}
