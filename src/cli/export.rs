//! `chebrdf export`: a vector set for an RTL implementation written into a directory
//! (docs/vectors.md).

use super::config_flags::ConfigArgs;
use super::input_flags::InputArgs;
use anyhow::Result;
use chebrdf::device::config::Config;
use chebrdf::device::design::Design;
use chebrdf::rtl::export;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
#[command(mut_arg("count", |a| a.help("Number of samples [default: 10000]; with --inputs, at most this many rows [default: every row of a file]")))]
pub struct ExportArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// The vector directory to write (created atomically).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace DIR if it already holds a vector set (a directory that is not one is never replaced).
    #[arg(long)]
    pub force: bool,
    /// Cycle at which a 2-cycle reset pulse is inserted: a cycle number, `none`, or `auto`
    /// (at reset cycles + interval * samples / 3, about a third of the way).
    #[arg(long, value_name = "CYCLE|auto|none", default_value = "auto")]
    pub mid_reset: chebrdf::rtl::export::MidReset,
    /// Also write the cycle-accurate model's waveform (VCD) of exactly these cycles.
    #[arg(long, value_name = "FILE.vcd")]
    pub vcd: Option<PathBuf>,
    /// Leave out the directed samples that follow the random ones (the hard list,
    /// saturating vectors, out-of-range n, each ROM word's cut and levels, the square
    /// root's ties: docs/vectors.md). Only the random workload carries them.
    #[arg(long)]
    pub no_directed: bool,
    /// Write the smallest set found that keeps this export's mutant kills and its
    /// coverage instead (runs `chebrdf mutate` and `cosim --coverage`: minutes to an hour;
    /// the manifest's `regression` key says how it was chosen and what it keeps).
    #[arg(long)]
    pub regression: bool,
    /// Mutants whose kills the regression set must keep (`mutate --count`).
    #[arg(long, value_name = "N", default_value_t = 200, requires = "regression")]
    pub regression_mutants: usize,
    /// With --regression: also keep the full set's line and toggle coverage (Verilator
    /// coverage runs; samples of the full set are added until nothing is missed).
    #[arg(long, requires = "regression")]
    pub regression_coverage: bool,
}

impl ExportArgs {
    /// The export options for `cfg`.
    pub fn options(&self, cfg: &Config) -> Result<chebrdf::rtl::export::Options> {
        let mut input = self.input.clone();
        input.count = input.count.or(Some(chebrdf::rtl::export::DEFAULT_COUNT));
        let source = match &input.inputs {
            Some(p) => format!("csv {}", p.display()),
            None => input.workload.to_string(),
        };
        Ok(chebrdf::rtl::export::Options {
            samples: input.samples(cfg)?,
            seed: input.seed,
            mid_reset: self.mid_reset,
            source,
            vcd: self.vcd.clone(),
            force: self.force,
            directed: !self.no_directed
                && input.inputs.is_none()
                && input.workload == chebrdf::inputs::workload::Workload::Random,
        })
    }
}

pub fn run(a: ExportArgs) -> Result<()> {
    let cfg = a.config.resolve_with(Some(&a.input))?;
    let design = Design::new(&cfg)?;
    let opts = a.options(&cfg)?;
    if a.regression {
        if a.vcd.is_some() {
            anyhow::bail!("--regression writes no waveform: leave out --vcd");
        }
        let mut m = chebrdf::rtl::mutate::Options::new(chebrdf::rtl::cosim::default_rtl_dir());
        m.count = a.regression_mutants;
        m.progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
        let r = chebrdf::rtl::regression::regression(
            &design,
            &opts,
            &m,
            a.regression_coverage,
            &a.out,
        )?;
        let coverage = match (r.lines_hit, r.lines_hit_full, r.toggled, r.toggled_full) {
            (Some(l), Some(lf), Some(t), Some(tf)) => {
                format!("lines {l} of the full set's {lf}, toggles {t} of {tf}")
            }
            _ => "coverage not kept (--regression-coverage)".to_string(),
        };
        println!(
            "wrote {}: regression set of {} cycles, {} samples (full set {} cycles, {} samples); kills {} of the full set's {} ({} mutants); {coverage}",
            a.out.display(),
            r.cycles,
            r.samples,
            r.full_cycles,
            r.full_samples,
            r.killed,
            r.killed_full,
            r.mutants,
        );
        return Ok(());
    }
    let summary = export::export(&design, &opts, &a.out)?;
    println!("{}", export::summary_text(&summary));
    Ok(())
}
