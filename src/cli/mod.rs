//! Command-line flags. This module only parses and validates flags and resolves them into
//! the library's types; `main.rs` runs the commands. It is one file of about 730 lines on
//! purpose: every command's flags side by side, so that a flag shared by several commands
//! is declared once (`ConfigArgs`, `InputArgs`) and `--help` reads the same everywhere.

use anyhow::{Context, Result, bail};
use chebrdf::device::coeffs::Source;
use chebrdf::device::config::{ArgMode, Config, FrontEnd, Micro, Unit};
use chebrdf::hw::fixed_point::{Overflow, Rounding};
use chebrdf::inputs::source::SampleSource;
use chebrdf::inputs::workload::Workload;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "chebrdf",
    version,
    about = "Cycle-accurate, bit-true simulator of a Chebyshev-quadratic specular (cos^n) unit",
    long_about = "Cycle-accurate, bit-true simulator of a hardware unit that computes the Phong/Blinn \
specular term cos^n(gamma) as A(n) x^2 + B(n) x + C(n) with Chebyshev-interpolated coefficients \
(Romanyuk et al., 2022). See docs/design.md for the datapath and docs/vectors.md for the files."
)]
pub struct Cli {
    #[command(subcommand)]
    pub cmd: Cmd,
}

#[derive(Subcommand)]
pub enum Cmd {
    /// Print the Chebyshev coefficients A, B, C and the interval end b(n) per exponent.
    Coeffs(CoeffsArgs),
    /// Simulate the device on a workload: bit-true vs float golden vs cycle-accurate, and the
    /// error against ideal cos^n.
    Sim(SimArgs),
    /// Write test vectors for an RTL implementation into a directory: rom.hex, stim.hex,
    /// expect.hex, params.vh, manifest.json (docs/vectors.md).
    Export(ExportArgs),
    /// Build and run the reference RTL testbench (rtl_model/tb_brdf.v) on a vector directory
    /// in Icarus Verilog or Verilator; the exit status is its verdict.
    Cosim(CosimArgs),
    /// Measure the simulator's speed (cycle-accurate, bit-true, export) against Verilator on
    /// the reference RTL at the same configuration; medians of several runs.
    Bench(BenchArgs),
    /// Check the device over a whole input space: bit-true = float golden, monotonicity and
    /// the error against ideal (use --exhaustive); non-zero exit if any check fails.
    Verify(VerifyArgs),
    /// Estimate area (NAND2 GE, iCE40 cells), latency, initiation interval and the critical
    /// path per stage with the Fmax it implies, from the cost model (docs/calibration.md).
    Estimate(EstimateArgs),
    /// Synthesise the reference RTL for the configuration with Yosys (synth_ice40 cells;
    /// synth + abc -g cmos transistors) and place and route it with nextpnr-ice40 (Fmax);
    /// the measured figures beside the estimate and their ratio.
    Synth(SynthArgs),
    /// Sweep widths and modes over a base configuration: per point, the bit-true model's
    /// error on a workload, the cost estimate and the latency; Pareto points marked, and the
    /// cheapest point within --target-lsb. Runs the points in parallel on all cores.
    Sweep(SweepArgs),
    /// Join the JSON outputs of the shards of one sweep (`sweep --shard K/N --json`).
    SweepMerge(SweepMergeArgs),
    /// Render a lit scene (the sphere or a FILE.obj) with the device on the specular term and
    /// the ideal cos^n beside it: PNG images, a difference heat map and a summary per exponent.
    Render(RenderArgs),
    /// Write the speed-against-error report (report.md, figures as SVG and PNG, report.json)
    /// into a directory: every comparison method and the device on one workload.
    Report(ReportArgs),
}

#[derive(Args)]
pub struct CoeffsArgs {
    /// A single exponent.
    #[arg(long, conflicts_with = "n_range")]
    pub n: Option<u32>,
    /// A range of exponents, LO..HI inclusive [default: 1..1000].
    #[arg(long, value_name = "LO..HI")]
    pub n_range: Option<String>,
    /// Coefficient source: cheb (exact per n), cheb-c1 (C forced to 1), law (the paper's fitted laws).
    #[arg(long, default_value = "cheb")]
    pub coef: Source,
    /// Variable of the fit: angle (x = gamma) or cosine (t = 1 - cos gamma).
    #[arg(long, default_value = "angle")]
    pub arg: chebrdf::device::coeffs::Variable,
    /// Relative tolerance that defines the interval end b(n).
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub tol: f64,
    /// Print a JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

impl CoeffsArgs {
    /// The inclusive exponent range asked for.
    pub fn range(&self) -> Result<(u32, u32)> {
        if let Some(n) = self.n {
            if n == 0 {
                bail!("--n must be at least 1");
            }
            if n > chebrdf::device::config::N_MAX_LIMIT {
                bail!(
                    "--n {n} goes beyond {}",
                    chebrdf::device::config::N_MAX_LIMIT
                );
            }
            return Ok((n, n));
        }
        let Some(r) = &self.n_range else {
            return Ok((1, 1000));
        };
        let (lo, hi) = r
            .split_once("..")
            .with_context(|| format!("--n-range `{r}` is not of the form LO..HI"))?;
        let lo: u32 = lo
            .trim()
            .parse()
            .with_context(|| format!("--n-range: `{lo}` is not an integer"))?;
        let hi: u32 = hi
            .trim()
            .parse()
            .with_context(|| format!("--n-range: `{hi}` is not an integer"))?;
        if lo == 0 || hi < lo {
            bail!("--n-range {r} is empty or starts below 1");
        }
        if hi > chebrdf::device::config::N_MAX_LIMIT {
            bail!(
                "--n-range {r} goes beyond {}",
                chebrdf::device::config::N_MAX_LIMIT
            );
        }
        Ok((lo, hi))
    }
}

/// The device configuration, as flags over an optional JSON file.
#[derive(Args, Clone)]
pub struct ConfigArgs {
    /// A JSON configuration (keys as the flags, in snake_case); flags override it.
    #[arg(long, value_name = "FILE.json")]
    pub config: Option<PathBuf>,
    /// Unit: paper (the quadratic in the angle from a ROM word per n, the default) or explog
    /// (exp2(n log2 c) from two segment tables; meets 1 LSB at 8 bits).
    #[arg(long)]
    pub unit: Option<Unit>,
    /// Front end: blinn (N.H) or phong (V.R).
    #[arg(long)]
    pub model: Option<FrontEnd>,
    /// Argument: angle (x = arccos d, the paper), cosine (t = 1 - d), core (x is an input).
    #[arg(long)]
    pub arg: Option<ArgMode>,
    /// Coefficient source: cheb, cheb-c1 (C = 1, the default) or law.
    #[arg(long)]
    pub coef: Option<Source>,
    /// Micro-architecture: parallel (two multipliers) or shared (one, interval 2).
    #[arg(long)]
    pub micro: Option<Micro>,
    /// Largest exponent in the ROM.
    #[arg(long)]
    pub n_max: Option<u32>,
    /// The exponents the ROM holds, N[,N...] (distinct, each in 1..=n_max): word i holds the
    /// i-th, and the in_exp port carries that material index (ceil(log2 k) bits, at least
    /// 1; an index >= k gives 0, counted as n out of range). `auto`: the distinct n of
    /// --inputs, in increasing order (an error without --inputs). Paper unit only.
    #[arg(long, value_name = "N,N,...|auto")]
    pub n_set: Option<String>,
    /// Vector component width, sQ1.(w_in-2) [default: 20; explog 22].
    #[arg(long)]
    pub w_in: Option<u32>,
    /// Dot-product width, sQ1.(w_d-2) [default: 24; explog 23].
    #[arg(long)]
    pub w_d: Option<u32>,
    /// Argument width [default: 16; 22 in cosine mode].
    #[arg(long)]
    pub w_x: Option<u32>,
    /// Coefficient width in the ROM [default: 16].
    #[arg(long)]
    pub w_coef: Option<u32>,
    /// Output width (UNORM code) [default: 8].
    #[arg(long)]
    pub w_out: Option<u32>,
    /// Relative tolerance that defines the interval end b(n) [default: 0.02].
    #[arg(long, allow_negative_numbers = true)]
    pub tol: Option<f64>,
    /// Rounding mode of every requantisation point: trunc, half-up, half-even.
    #[arg(long)]
    pub rounding: Option<Rounding>,
    /// Explog: segments of the log2 table, a power of two [default: 32].
    #[arg(long)]
    pub log_segments: Option<u32>,
    /// Explog: fraction bits of L = log2 c [default: 20].
    #[arg(long)]
    pub log_frac: Option<u32>,
    /// Explog: fraction bits of P = n L [default: 13].
    #[arg(long)]
    pub p_frac: Option<u32>,
    /// Explog: segments of the exp2 table, a power of two [default: 16].
    #[arg(long)]
    pub exp_segments: Option<u32>,
    /// Explog: fraction bits of 2^f [default: 12].
    #[arg(long)]
    pub exp_frac: Option<u32>,
    /// Rounding mode of one point, POINT=MODE (paper: dot, reflect, sqrt, poly, x, t, out;
    /// explog: dot, reflect, log, p, exp, out); repeatable.
    #[arg(long, value_name = "POINT=MODE")]
    pub round_at: Vec<String>,
    /// Overflow mode of every requantisation point: saturate or wrap (events are counted).
    #[arg(long)]
    pub overflow: Option<Overflow>,
    /// Pipeline to this clock (MHz): every block whose estimated path is longer than a
    /// period on the part is cut into clocked sub-stages (the latency grows, the interval
    /// does not) [default: one register per stage].
    #[arg(long, value_name = "MHZ")]
    pub target_mhz: Option<f64>,
    /// The part the design is costed, timed (and --target-mhz met) on: hx8k (iCE40 ct256,
    /// no DSPs, the default), up5k (iCE40 sg48: multipliers in its eight SB_MAC16, `synth
    /// -dsp`) or ecp5 (LFE5U-25F, MULT18X18D: resource counts only, no Fmax model, no
    /// place and route: nextpnr-ecp5 is not installed).
    #[arg(long)]
    pub part: Option<chebrdf::cost::Part>,
}

impl ConfigArgs {
    /// The configuration: the file (or the defaults), then each flag given.
    pub fn resolve(&self) -> Result<Config> {
        self.resolve_with(None)
    }

    /// [`ConfigArgs::resolve`], with the inputs CSV that `--n-set auto` takes its set from
    /// (`None`: the command has no inputs, and `auto` is an error).
    pub fn resolve_with(&self, inputs: Option<&InputArgs>) -> Result<Config> {
        let mut c = self.resolve_flags()?;
        match self.n_set.as_deref().map(str::trim) {
            None => {}
            Some("auto") => {
                let Some(path) = inputs.and_then(|i| i.inputs.as_deref()) else {
                    bail!(
                        "--n-set auto takes the set from the distinct n of --inputs FILE.csv, and this run has none (give the exponents, e.g. --n-set 8,32,128,512)"
                    );
                };
                let count = inputs.and_then(|i| i.count);
                let set = chebrdf::inputs::source::distinct_exponents(
                    path, c.model, c.arg, c.n_max, count,
                )?;
                c.n_set = Some(set);
            }
            Some(list) => {
                c.n_set =
                    Some(chebrdf::device::config::parse_n_set(list).map_err(anyhow::Error::msg)?);
            }
        }
        if let Some(set) = &c.n_set {
            chebrdf::device::config::check_n_set(set, c.n_max)?;
        }
        Ok(c)
    }

    fn resolve_flags(&self) -> Result<Config> {
        let mut c = match &self.config {
            Some(p) => Config::from_json_file(p)?,
            None => Config::default(),
        };
        macro_rules! set {
            ($($f:ident),*) => { $( if let Some(v) = self.$f { c.$f = v; } )* };
        }
        set!(unit, model, arg, coef, micro, n_max, tol, overflow);
        macro_rules! set_opt {
            ($($f:ident),*) => { $( if self.$f.is_some() { c.$f = self.$f; } )* };
        }
        set_opt!(w_in, w_d, w_x, w_coef);
        set_opt!(log_segments, log_frac, p_frac, exp_segments, exp_frac);
        set_opt!(target_mhz, part);
        if let Some(v) = self.w_out {
            c.w_out = v;
        }
        if let Some(r) = self.rounding {
            c.rounding = chebrdf::device::config::RoundingPoints::all(r);
        }
        for spec in &self.round_at {
            let (point, mode) = spec
                .split_once('=')
                .with_context(|| format!("--round-at `{spec}` is not of the form POINT=MODE"))?;
            let point = chebrdf::device::param::Param::round_at(point).with_context(|| {
                format!(
                    "--round-at: unknown point `{point}` (expected one of: {})",
                    chebrdf::device::config::RoundingPoints::NAMES.join(", ")
                )
            })?;
            point
                .apply(&mut c, mode)
                .map_err(|e| anyhow::anyhow!("--round-at `{spec}`: {e}"))?;
        }
        Ok(c)
    }
}

/// Where the samples come from.
#[derive(Args, Clone)]
pub struct InputArgs {
    /// Generated workload: random (highlight-weighted), sphere (a lit sphere), hard (SPEC hard cases).
    #[arg(long, default_value = "random", conflicts_with = "inputs")]
    pub workload: Workload,
    /// A CSV of float inputs with a header (nx,ny,nz,hx,hy,hz,n | nx,ny,nz,lx,ly,lz,vx,vy,vz,n | x,n).
    #[arg(long, value_name = "FILE.csv")]
    pub inputs: Option<PathBuf>,
    /// Number of samples [default: 100000]; with --inputs, at most this many rows [default:
    /// every row of a file; a pipe or device: up to 100000, more asks for --count].
    #[arg(long)]
    pub count: Option<u64>,
    /// Seed of the workload and of the bubble/stall pattern.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// With --inputs: accept rows whose n is 0 or above n_max (up to the in_exp port's
    /// largest code), to exercise the device's defined out-of-range behaviour (output 0,
    /// counted as "n out of range"); with --n-set, an n outside the set, sent as the index
    /// past the set (k), when the port has that code.
    #[arg(long, requires = "inputs")]
    pub out_of_range_n: bool,
}

/// The most samples one run may ask for: past this a run would take hours (and an export
/// tens of gigabytes), which is a typo rather than a plan.
pub const MAX_COUNT: u64 = 1_000_000_000;

impl InputArgs {
    /// Rejects a `--count` of 0 or above [`MAX_COUNT`].
    pub fn check_count(&self) -> Result<()> {
        match self.count {
            Some(0) => bail!("--count must be at least 1"),
            Some(c) if c > MAX_COUNT => {
                bail!("--count {c} is more than the {MAX_COUNT} samples a run may have")
            }
            _ => Ok(()),
        }
    }

    pub fn samples(&self, _cfg: &Config) -> Result<SampleSource> {
        self.check_count()?;
        Ok(match &self.inputs {
            // Streamed by the run (`SampleSource::Csv`), which checks every row before the
            // first is used.
            Some(p) => SampleSource::Csv {
                path: p.clone(),
                count: self.count,
                any_n: self.out_of_range_n,
            },
            None => SampleSource::Generated {
                workload: self.workload,
                count: self.count.unwrap_or(100_000),
                seed: self.seed,
            },
        })
    }
}

#[derive(Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub input: InputArgs,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write one CSV row per sample: the inputs, the output code `out` and the `ideal` value.
    #[arg(long, value_name = "FILE.csv")]
    pub dump: Option<PathBuf>,
    /// Write a waveform (VCD) of the ports and stage registers.
    #[arg(long, value_name = "FILE.vcd")]
    pub vcd: Option<PathBuf>,
    /// The batch kernel: the widest the CPU has (auto), or one forced (refused where the CPU
    /// lacks it).
    #[arg(long, default_value = "auto", value_name = "auto|scalar|avx2|avx512")]
    pub kernel: chebrdf::models::fast::Kernel,
}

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
        })
    }
}

#[derive(Args)]
pub struct CosimArgs {
    /// The simulator: icarus or verilator.
    #[arg(long, default_value = "icarus")]
    pub sim: chebrdf::rtl::cosim::Simulator,
    /// The RTL directory [default: the crate's rtl_model/].
    #[arg(long, value_name = "DIR")]
    pub rtl: Option<PathBuf>,
    /// Dump the RTL simulation's waveform (VCD) to this file.
    #[arg(long, value_name = "FILE.vcd")]
    pub vcd: Option<PathBuf>,
    /// The unit the set must be of (paper or explog): an error before any simulation if the
    /// set's manifest says otherwise. The testbench takes the unit from the set itself.
    #[arg(long)]
    pub unit: Option<Unit>,
    /// The vector directory (from `chebrdf export`).
    pub dir: PathBuf,
}

impl CosimArgs {
    /// Checks `--unit` against the set's `manifest.json`.
    pub fn check_unit(&self) -> Result<()> {
        let Some(want) = self.unit else {
            return Ok(());
        };
        let path = self.dir.join("manifest.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let m: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not JSON", path.display()))?;
        let have = match m["config"]["unit"].as_str() {
            None => Unit::Paper, // not written for the paper unit
            Some(u) => u
                .parse::<Unit>()
                .map_err(|e| anyhow::anyhow!("{}: unit: {e}", path.display()))?,
        };
        if have != want {
            bail!(
                "{}: the vector set is of the {have} unit, not {want} (--unit {want})",
                self.dir.display()
            );
        }
        Ok(())
    }

    pub fn rtl_dir(&self) -> PathBuf {
        self.rtl
            .clone()
            .unwrap_or_else(chebrdf::rtl::cosim::default_rtl_dir)
    }
}

#[derive(Args)]
pub struct EstimateArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub struct SynthArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Also place and route each pipeline stage alone and report its Fmax beside the
    /// estimate's; when the whole unit does not fit the part, `fmax_mhz` is the slowest
    /// stage's (routing between stages left out).
    #[arg(long)]
    pub per_stage: bool,
    /// The RTL directory [default: the crate's rtl_model/].
    #[arg(long, value_name = "DIR")]
    pub rtl: Option<PathBuf>,
    /// Skip the CMOS transistor count (one Yosys run less).
    #[arg(long)]
    pub no_transistors: bool,
    /// Skip place and route (no Fmax).
    #[arg(long)]
    pub no_pnr: bool,
    /// nextpnr's placer seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Copy the work directory (wrapper, netlist, logs, reports) to DIR.
    #[arg(long, value_name = "DIR")]
    pub keep: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

impl SynthArgs {
    /// The options for `cfg` (its part: --part).
    pub fn options(&self, cfg: &Config) -> chebrdf::rtl::synth::Options {
        let mut o = chebrdf::rtl::synth::Options::new(cfg.part());
        if let Some(r) = &self.rtl {
            o.rtl = r.clone();
        }
        o.transistors = !self.no_transistors;
        o.place_and_route = !self.no_pnr;
        o.seed = self.seed;
        o.per_stage = self.per_stage;
        o.keep = self.keep.clone();
        o
    }
}

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Timed runs per figure (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Seconds each timed run aims at.
    #[arg(long, default_value_t = 0.3)]
    pub run_secs: f64,
    /// Seed of the samples and of the traffic.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Samples of each export run.
    #[arg(long, default_value_t = 200_000)]
    pub export_samples: u64,
    /// Threads of the all-cores figures [default: every core].
    #[arg(long)]
    pub threads: Option<usize>,
    /// The RTL directory [default: the crate's rtl_model/].
    #[arg(long, value_name = "DIR")]
    pub rtl: Option<PathBuf>,
    /// Skip the Verilator measurement.
    #[arg(long)]
    pub no_verilator: bool,
    /// The batch kernel: the widest the CPU has (auto), or one forced (refused where the CPU
    /// lacks it).
    #[arg(long, default_value = "auto", value_name = "auto|scalar|avx2|avx512")]
    pub kernel: chebrdf::models::fast::Kernel,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

impl BenchArgs {
    pub fn options(&self) -> Result<chebrdf::rtl::bench::Options> {
        if self.runs == 0 {
            bail!("--runs must be at least 1");
        }
        if !(self.run_secs.is_finite() && self.run_secs > 0.0) {
            bail!("--run-secs must be a positive number of seconds");
        }
        if self.export_samples == 0 {
            bail!("--export-samples must be at least 1");
        }
        let mut o = chebrdf::rtl::bench::Options {
            runs: self.runs,
            run_s: self.run_secs,
            seed: self.seed,
            export_samples: self.export_samples,
            kernel: self.kernel.resolve().map_err(anyhow::Error::msg)?,
            ..chebrdf::rtl::bench::Options::default()
        };
        if let Some(t) = self.threads {
            if t == 0 {
                bail!("--threads must be at least 1");
            }
            o.threads = t;
        }
        o.rtl = if self.no_verilator {
            None
        } else {
            Some(
                self.rtl
                    .clone()
                    .unwrap_or_else(chebrdf::rtl::cosim::default_rtl_dir),
            )
        };
        Ok(o)
    }
}

#[derive(Args)]
pub struct VerifyArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Every argument code for every n (core mode), or the stated sub-space of the vector
    /// front ends (every d code into the argument unit, composed with every argument code).
    #[arg(long)]
    pub exhaustive: bool,
    /// Worker threads [default: every core].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also compare the reference model (Design::eval) on every point of the core scan,
    /// besides the float golden model (slower; tests/fast.rs checks the fast model against it).
    #[arg(long)]
    pub reference: bool,
    /// The batch kernel: the widest the CPU has (auto), or one forced (refused where the CPU
    /// lacks it).
    #[arg(long, default_value = "auto", value_name = "auto|scalar|avx2|avx512")]
    pub kernel: chebrdf::models::fast::Kernel,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// The scene: `sphere` (procedural, no file) or a Wavefront FILE.obj.
    #[arg(long, default_value = "sphere", value_name = "sphere|FILE.obj")]
    pub scene: chebrdf::study::render::Scene,
    /// Specular exponents, comma-separated (one column of the strip each) [default: the
    /// --exponents].
    #[arg(
        long,
        value_delimiter = ',',
        required_unless_present = "exponents",
        value_name = "N[,N...]"
    )]
    pub n: Vec<u32>,
    /// Materials for --samples: the object's screen extent is cut into one horizontal band
    /// per exponent, of equal height, the first at the top.
    #[arg(long, value_delimiter = ',', value_name = "N[,N...]")]
    pub exponents: Vec<u32>,
    /// Write the device inputs (N, H, n; phong: N, L, V, n) of every lit pixel (N.L > 0) to
    /// FILE.csv in the --inputs format: with --exponents one row per pixel at its band's
    /// exponent, otherwise one per pixel for each --n.
    #[arg(long, value_name = "FILE.csv")]
    pub samples: Option<PathBuf>,
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Camera: ortho or perspective [default: ortho for the sphere, perspective for a mesh].
    #[arg(long)]
    pub camera: Option<chebrdf::study::render::Camera>,
    /// The mesh axis that points up on screen: x, y or z.
    #[arg(long, default_value = "y")]
    pub up: chebrdf::study::render::Up,
    /// View direction: degrees about the up axis.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub azimuth: f64,
    /// View direction: degrees above the horizon.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub elevation: f64,
    /// Print the summary as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// The output directory (written atomically; an earlier render there is replaced).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

impl RenderArgs {
    pub fn options(&self) -> chebrdf::study::render::Options {
        chebrdf::study::render::Options {
            size: self.size,
            camera: self.camera,
            up: self.up,
            azimuth_deg: self.azimuth,
            elevation_deg: self.elevation,
            ..chebrdf::study::render::Options::new(
                self.scene.clone(),
                if self.n.is_empty() {
                    self.exponents.clone()
                } else {
                    self.n.clone()
                },
            )
        }
    }
}

#[derive(Args)]
pub struct ReportArgs {
    /// A small workload (seconds instead of a minute; for tests and quick looks).
    #[arg(long)]
    pub quick: bool,
    /// The output directory (written atomically; an earlier report there is replaced).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Pipeline the units of the side-by-side table to this clock (MHz; as for estimate).
    #[arg(long, value_name = "MHZ")]
    pub target_mhz: Option<f64>,
    /// The part the units are estimated on: hx8k (the default) or up5k.
    #[arg(long, default_value = "hx8k")]
    pub part: chebrdf::cost::Part,
}

impl ReportArgs {
    pub fn options(&self) -> chebrdf::study::report::Options {
        let mut o = if self.quick {
            chebrdf::study::report::Options::quick()
        } else {
            chebrdf::study::report::Options::full()
        };
        o.target_mhz = self.target_mhz;
        o.part = self.part;
        if let Some(f) = self.target_mhz {
            o.command += &format!(" --target-mhz {f}");
        }
        if self.part != chebrdf::cost::Part::default() {
            o.command += &format!(" --part {}", self.part);
        }
        o
    }
}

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
    /// Run only the K-th of N slices of the points (every N-th point from the K-th, 1-based);
    /// join the shards' --json outputs with `chebrdf sweep-merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Write one CSV row per point to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Print the whole result as JSON (the input of sweep-merge) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the JSON result to FILE (atomically) besides printing the table.
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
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
        Ok(chebrdf::runs::sweep::Spec {
            part: base.part(),
            base,
            params,
            samples,
            shard,
        })
    }
}

#[derive(Args)]
pub struct SweepMergeArgs {
    /// The shards' JSON files (`sweep --shard K/N --json`).
    #[arg(required = true, value_name = "FILE.json")]
    pub files: Vec<PathBuf>,
    /// As for sweep.
    #[arg(long, value_name = "E")]
    pub target_lsb: Option<f64>,
    /// As for sweep.
    #[arg(long, default_value = "ideal")]
    pub against: chebrdf::runs::sweep::Against,
    /// Write one CSV row per point to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Print the merged result as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the merged JSON result to FILE (atomically).
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
}
