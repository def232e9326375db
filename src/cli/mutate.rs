//! `chebrdf mutate`: the mutation score of a vector set (Yosys `mutate` on the reference
//! RTL elaborated for the set's configuration; every mutant run through the testbench,
//! every survivor put to an equivalence proof); non-zero exit if a mutant that is not
//! proven equivalent survives.

use anyhow::{Result, bail};
use chebrdf::rtl::mutate;
use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Args)]
pub struct MutateArgs {
    /// Mutants to make, sampled evenly over the design by Yosys (`mutate -list N`).
    #[arg(long, default_value_t = 200)]
    pub count: usize,
    /// Seed of the sampling (`mutate -list -seed`).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The simulator of the mutants: verilator or icarus. All mutants are in one netlist
    /// (Yosys `mutate -ctrl`, as MCY does), built once; each mutant is a run of it.
    #[arg(long, default_value = "verilator")]
    pub sim: chebrdf::rtl::cosim::Simulator,
    /// Build each mutant's own netlist instead of the one netlist of all (the slower way,
    /// about a second of Icarus or half a minute of Verilator per mutant).
    #[arg(long)]
    pub per_mutant: bool,
    /// The RTL directory [default: the crate's rtl_model/].
    #[arg(long, value_name = "DIR")]
    pub rtl: Option<PathBuf>,
    /// A further vector set of the same configuration (e.g. `export --workload hard`):
    /// survivors that fail it are reported as exposed (holes of the set under test). Repeat
    /// for several.
    #[arg(long, value_name = "DIR")]
    pub expose: Vec<PathBuf>,
    /// Seconds for each survivor's equivalence proof.
    #[arg(long, default_value_t = 60)]
    pub prove_timeout: u64,
    /// Seconds for the proof of each survivor inside the whole unit (the flattened mutated
    /// unit against the original, from power-up), made when its module's proof and the
    /// --expose sets leave it open; 0: none.
    #[arg(long, default_value_t = 0)]
    pub prove_unit: u64,
    /// Induction depth of each proof, in cycles.
    #[arg(long, default_value_t = 12)]
    pub prove_steps: usize,
    /// Run the range walk (as `cosim --coverage --ranges`: the RTL over every d code and
    /// every key x in_exp pair, minutes) and prove each survivor left open again with the
    /// bits it shows 0 set on the original module's side.
    #[arg(long)]
    pub ranges: bool,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Exit 0 even if a mutant that is not proven equivalent survives.
    #[arg(long)]
    pub no_fail: bool,
    /// The vector set under test (from `chebrdf export`).
    pub dir: PathBuf,
}

pub fn run(a: MutateArgs) -> Result<()> {
    let mut opts = mutate::Options::new(a.rtl.unwrap_or_else(chebrdf::rtl::cosim::default_rtl_dir));
    opts.count = a.count;
    opts.seed = a.seed;
    opts.sim = a.sim;
    opts.per_mutant = a.per_mutant;
    opts.expose = a.expose;
    opts.prove_timeout = Duration::from_secs(a.prove_timeout);
    opts.prove_steps = a.prove_steps;
    opts.prove_unit = Duration::from_secs(a.prove_unit);
    opts.ranges = a.ranges;
    opts.progress = std::io::stderr().is_terminal();
    let report = mutate::run(&a.dir, &opts)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", mutate::table(&report));
    }
    let live = report.live_survivors();
    if live > 0 && !a.no_fail {
        bail!(
            "{live} mutants survive that are not proven equivalent ({} exposed, {} undecided)",
            report.total.exposed,
            report.total.undecided
        );
    }
    Ok(())
}
