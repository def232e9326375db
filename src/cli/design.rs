//! `chebrdf design`: the requirement from flags (over an optional JSON file), the search of
//! both units, the finalists synthesised, the package written (`flow::design`).

use anyhow::{Context, Result, bail};
use chebrdf::cost::Part;
use chebrdf::device::config::{ArgMode, FrontEnd, N_MAX_LIMIT};
use chebrdf::flow::design::{self, Objective, Requirement, Serve, run::Options};
use chebrdf::runs::sweep::Against;
use clap::Args;
use serde::Deserialize;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args)]
pub struct DesignArgs {
    /// The requirement as JSON (keys as the flags in snake_case: inputs, model, n_range,
    /// n_set, w_out, target_lsb, against, target_mhz, part, max_latency, max_cells,
    /// objective, observed); flags override it.
    #[arg(long, value_name = "FILE.json")]
    pub config: Option<PathBuf>,
    /// A scene's samples (`render --samples`): the unit serves its exponents, and they
    /// screen every candidate.
    #[arg(long, value_name = "FILE.csv")]
    pub inputs: Option<PathBuf>,
    /// Front end: blinn (N.H) or phong (V.R; 0 when the light is behind the surface, L.N <= 0) [default: blinn].
    #[arg(long)]
    pub model: Option<FrontEnd>,
    /// The exponents served, LO..HI [default without --inputs: 1..1000].
    #[arg(long, value_name = "LO..HI", conflicts_with = "n_set")]
    pub n_range: Option<String>,
    /// The exponents served, N,N,... (the materials; default with --inputs: the scene's).
    #[arg(long, value_name = "N,N,...")]
    pub n_set: Option<String>,
    /// Output width (UNORM code) [default: 8].
    #[arg(long)]
    pub w_out: Option<u32>,
    /// The largest error allowed, in output LSBs (required, here or in the file).
    #[arg(long)]
    pub target_lsb: Option<f64>,
    /// What the error is measured against: ideal cos^n (judged by the certified bound) or
    /// the algorithm (the unquantised quadratic; observed on the samples) [default: ideal].
    #[arg(long)]
    pub against: Option<Against>,
    /// The clock (MHz) the unit is pipelined for and must meet.
    #[arg(long)]
    pub target_mhz: Option<f64>,
    /// The part: hx8k, up5k (multipliers in its DSPs), ecp5 [default: hx8k].
    #[arg(long)]
    pub part: Option<Part>,
    /// The most cycles from input to output.
    #[arg(long)]
    pub max_latency: Option<usize>,
    /// The most logic cells (LUT4 + CARRY + DFF).
    #[arg(long)]
    pub max_cells: Option<u64>,
    /// What to minimise: cells, cells-latency (cells x cycles), or error (the lowest error
    /// within --max-cells) [default: cells].
    #[arg(long)]
    pub objective: Option<Objective>,
    /// Judge by the largest error observed on the samples instead of the certificate
    /// (reported as observed).
    #[arg(long)]
    pub observed: bool,
    /// Finalists confirmed by Yosys and nextpnr (0: the estimate decides).
    #[arg(long, default_value_t = 2)]
    pub confirm: usize,
    /// nextpnr's placer seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the package (rtl/, vectors/, Makefile, design.json, design.md) here; an
    /// existing directory is replaced only if it is an earlier package.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the decision as JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Print every progress line on stderr with its time since the start (for logs: where
    /// the wall time goes); without it a terminal shows one status line, and others none.
    #[arg(long)]
    pub log: bool,
}

/// The requirement file: every key optional, flags override.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ReqFile {
    inputs: Option<PathBuf>,
    model: Option<FrontEnd>,
    n_range: Option<String>,
    n_set: Option<Vec<u32>>,
    w_out: Option<u32>,
    target_lsb: Option<f64>,
    against: Option<Against>,
    target_mhz: Option<f64>,
    part: Option<Part>,
    max_latency: Option<usize>,
    max_cells: Option<u64>,
    objective: Option<Objective>,
    observed: Option<bool>,
}

fn parse_range(r: &str) -> Result<(u32, u32)> {
    let (lo, hi) = r
        .split_once("..")
        .with_context(|| format!("--n-range `{r}` is not of the form LO..HI"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<u32>()
            .with_context(|| format!("--n-range: `{s}` is not an integer"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if lo == 0 || hi < lo || hi > N_MAX_LIMIT {
        bail!("--n-range {r} must satisfy 1 <= LO <= HI <= {N_MAX_LIMIT}");
    }
    Ok((lo, hi))
}

impl DesignArgs {
    fn requirement(&self) -> Result<Requirement> {
        let f: ReqFile = match &self.config {
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("reading {}", p.display()))?;
                serde_json::from_str(&text).with_context(|| format!("{}", p.display()))?
            }
            None => ReqFile::default(),
        };
        let inputs = self.inputs.clone().or(f.inputs);
        let model = self.model.or(f.model).unwrap_or_default();
        let n_set = match &self.n_set {
            Some(s) => Some(
                s.split(',')
                    .map(|v| {
                        v.trim()
                            .parse::<u32>()
                            .with_context(|| format!("--n-set: `{v}` is not an integer"))
                    })
                    .collect::<Result<Vec<u32>>>()?,
            ),
            None if self.n_range.is_some() => None,
            None => f.n_set,
        };
        let n_range = self.n_range.clone().or(f.n_range);
        let serve = match (n_set, n_range, &inputs) {
            (Some(mut v), _, _) => {
                v.sort();
                v.dedup();
                if v.is_empty() || v[0] == 0 || *v.last().unwrap_or(&0) > N_MAX_LIMIT {
                    bail!("--n-set: every exponent must be in 1..={N_MAX_LIMIT}");
                }
                Serve::Set(v)
            }
            (None, Some(r), _) => {
                let (lo, hi) = parse_range(&r)?;
                Serve::Range { lo, hi }
            }
            (None, None, Some(p)) => Serve::Set(chebrdf::inputs::source::distinct_exponents(
                p,
                model,
                ArgMode::Angle,
                N_MAX_LIMIT,
                None,
            )?),
            (None, None, None) => Serve::Range { lo: 1, hi: 1000 },
        };
        let Some(target_lsb) = self.target_lsb.or(f.target_lsb) else {
            bail!("design needs --target-lsb T (the largest error allowed, in output LSBs)");
        };
        let w_out = self.w_out.or(f.w_out).unwrap_or(8);
        if !(1..=chebrdf::device::config::W_OUT_MAX).contains(&w_out) {
            bail!(
                "--w-out {w_out} is outside 1..={}",
                chebrdf::device::config::W_OUT_MAX
            );
        }
        Ok(Requirement {
            inputs,
            model,
            serve,
            w_out,
            target_lsb,
            against: self.against.or(f.against).unwrap_or_default(),
            target_mhz: self.target_mhz.or(f.target_mhz),
            part: self.part.or(f.part).unwrap_or_default(),
            max_latency: self.max_latency.or(f.max_latency),
            max_cells: self.max_cells.or(f.max_cells),
            objective: self.objective.or(f.objective).unwrap_or_default(),
            observed: self.observed || f.observed.unwrap_or(false),
        })
    }
}

pub fn run(a: DesignArgs) -> Result<()> {
    let req = a.requirement()?;
    if let Some(out) = &a.out
        && out.exists()
        && !(out.is_dir() && out.join("design.json").is_file())
        && std::fs::read_dir(out)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
    {
        bail!(
            "{}: exists and is not an earlier package (no design.json); not replacing it",
            out.display()
        );
    }
    let tty = std::io::stderr().is_terminal() && !a.log;
    let spinner = if tty {
        let s = indicatif::ProgressBar::new_spinner();
        s.enable_steady_tick(std::time::Duration::from_millis(200));
        s
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = std::time::Instant::now();
    let opts = Options {
        confirm: a.confirm,
        seed: a.seed,
    };
    let log = a.log;
    let progress = |m: &str| {
        let line = format!("[{:>5.1} s] {m}", start.elapsed().as_secs_f64());
        if log {
            eprintln!("{line}");
        }
        spinner.set_message(line);
    };
    let decision = design::run::decide(&req, &opts, &progress);
    spinner.finish_and_clear();
    let decision = decision?;
    let judge_source = design::judge::Judge::new(&req);
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let files = match &a.out {
        Some(out) => Some({
            progress(&format!("package: writing {}", out.display()));
            design::package::write(&decision, judge_source.samples_source(), out, &command)?
        }),
        None => None,
    };
    progress("package: done");
    if a.json {
        println!("{}", serde_json::to_string_pretty(&decision)?);
    } else {
        print!("{}", design::run::summary(&decision));
        if let (Some(out), Some(files)) = (&a.out, files) {
            println!(
                "wrote {} ({} files; `make -C {}` re-runs the co-simulation)",
                out.display(),
                files.len(),
                out.display()
            );
        }
        println!("time: {:.1} s", start.elapsed().as_secs_f64());
    }
    Ok(())
}
