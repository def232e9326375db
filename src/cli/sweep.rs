//! `chebrdf sweep`: widths and modes swept over a base configuration; also the output
//! (files, table or JSON) that `sweep-merge` shares.

use super::config_flags::ConfigArgs;
use super::input_flags::InputArgs;
use anyhow::{Result, bail};
use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args)]
pub struct SweepArgs {
    /// The base configuration every point starts from.
    #[command(flatten)]
    pub config: ConfigArgs,
    /// The samples of every point (of each point's front end and mode).
    #[command(flatten)]
    pub input: InputArgs,
    /// A swept parameter, repeatable: NAME=LO..HI[:STEP] (integers, inclusive) or
    /// NAME=v1,v2,... Names: w_in, w_d, w_x, w_coef, w_out, n_max, and the explog unit's
    /// log_segments, log_frac, p_frac, exp_segments, exp_frac (integers); unit, model, arg,
    /// coef, micro, overflow, rounding, tol, round_dot, round_reflect, round_sqrt,
    /// round_poly, round_x, round_t, round_out, round_log, round_p, round_exp (lists). The grid is the cartesian product,
    /// the first parameter outermost. An empty range, a zero step, an unknown name or value
    /// is an error, and so is a value outside the parameter's accepted range (w_x=1..3000:
    /// widths take 4..=26); a point that is not a valid configuration (say w_d too wide for
    /// w_x) is skipped and counted, the first ones listed with their reason (all points
    /// invalid is an error).
    #[arg(long = "param", value_name = "NAME=RANGE|LIST", required = true)]
    pub params: Vec<String>,
    /// The cheapest point (least GE) whose max error stays within E output LSBs; says so
    /// plainly when no point does.
    #[arg(long, value_name = "E")]
    pub target_lsb: Option<f64>,
    /// The most points the grid may have (a larger one is refused, with its size).
    #[arg(long, value_name = "N", default_value_t = chebrdf::runs::sweep::MAX_POINTS)]
    pub max_points: u64,
    /// The reference of the target and of the Pareto front: ideal (cos^n) or algorithm
    /// (the unquantised quadratic: the quantisation error alone).
    #[arg(long, default_value = "ideal")]
    pub against: chebrdf::runs::sweep::Against,
    /// Judge every point by its certified bound (`verify --certify`, docs/design.md
    /// section 8c: proven over every exact unit input) instead of the samples' maximum: the
    /// target and the Pareto front against ideal use it. About 2 s per point on 2 cores (the
    /// explog unit's runs by binary search, the paper unit's every code).
    #[arg(long)]
    pub certified: bool,
    /// Run only the K-th of N slices of the points (every N-th point from the K-th, 1-based);
    /// join the shards' --json outputs with `chebrdf sweep-merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    #[command(flatten)]
    pub output: ResultFlags<SweepHelp>,
}

/// Where a sweep's result goes (`sweep` and `sweep-merge`): a CSV file, a JSON file, the
/// table or the JSON on stdout. `H` gives the two commands' own words for `--json`, `--out`.
#[derive(Args)]
pub struct ResultFlags<H: ResultHelp> {
    /// Write one CSV row per point to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    #[arg(long, help = H::JSON)]
    pub json: bool,
    #[arg(long, value_name = "FILE.json", help = H::OUT)]
    pub out: Option<PathBuf>,
    #[arg(skip)]
    help: std::marker::PhantomData<H>,
}

/// The help lines of [`ResultFlags`] that differ between the commands.
pub trait ResultHelp: Clone + Send + Sync + 'static {
    const JSON: &'static str;
    const OUT: &'static str;
}

#[derive(Clone)]
pub struct SweepHelp;

impl ResultHelp for SweepHelp {
    const JSON: &'static str =
        "Print the whole result as JSON (the input of sweep-merge) instead of the table";
    const OUT: &'static str =
        "Write the JSON result to FILE (atomically) besides printing the table";
}

impl<H: ResultHelp> ResultFlags<H> {
    /// Writes a sweep's files and prints its table or JSON.
    pub fn write(&self, r: &chebrdf::runs::sweep::SweepResult) -> Result<()> {
        if let Some(p) = &self.csv {
            chebrdf::io::output::write_atomic(p, &chebrdf::runs::sweep::to_csv(r))?;
        }
        if let Some(p) = &self.out {
            chebrdf::io::output::write_atomic(p, &chebrdf::runs::sweep::to_json(r))?;
        }
        if self.json {
            print!(
                "{}",
                String::from_utf8_lossy(&chebrdf::runs::sweep::to_json(r))
            );
        } else {
            print!("{}", chebrdf::runs::sweep::table(r));
        }
        Ok(())
    }
}

impl SweepArgs {
    pub fn spec(&self) -> Result<chebrdf::runs::sweep::Spec> {
        let base = self.config.resolve_with(Some(&self.input))?;
        let params = self
            .params
            .iter()
            .map(|p| chebrdf::runs::sweep::parse_param(p))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        for (i, p) in params.iter().enumerate() {
            if params[..i].iter().any(|q| q.name == p.name) {
                bail!("--param {} is given twice", p.name);
            }
        }
        let samples = self.input.samples(&base)?;
        let shard = self
            .shard
            .as_deref()
            .map(chebrdf::runs::sweep::parse_shard)
            .transpose()?;
        if let Some(t) = self.target_lsb
            && !(t.is_finite() && t >= 0.0)
        {
            bail!("--target-lsb must be a non-negative number");
        }
        if self.certified && self.against != chebrdf::runs::sweep::Against::Ideal {
            bail!("--certified bounds the error against ideal cos^n: use it with --against ideal");
        }
        Ok(chebrdf::runs::sweep::Spec {
            certified: self.certified,
            part: base.part(),
            base,
            params,
            samples,
            shard,
        })
    }
}

pub fn run(a: SweepArgs) -> Result<()> {
    let spec = a.spec()?;
    let total = chebrdf::runs::sweep::check_grid(&spec.params, a.max_points)?;
    let bar = progress_bar(total);
    let r = chebrdf::runs::sweep::run(&spec, a.against, a.target_lsb, &|| bar.inc(1))?;
    bar.finish_and_clear();
    a.output.write(&r)
}

/// A progress bar on a terminal (stderr), hidden otherwise.
fn progress_bar(len: u64) -> indicatif::ProgressBar {
    chebrdf::io::progress::bar(std::io::stderr().is_terminal(), len, "points", false)
}
