//! The `chebrdf` binary: parses the command line, runs the command, prints the result.
//! Every failure ends as one `error:` line on stderr and a non-zero exit status.

mod cli;

use anyhow::{Result, bail};
use chebrdf::device::coeffs;
use chebrdf::device::design::Design;
use chebrdf::rtl::bench;
use chebrdf::rtl::{cosim, export};
use chebrdf::runs::sim;
use chebrdf::runs::verify;
use clap::Parser;
use cli::{Cli, Cmd};
use std::io::{IsTerminal, Write};

// `print!` and `println!` panic when standard output fails (`> /dev/full`, a closed pipe):
// these shadow them in this file with versions that return the failure as an error (`?`).
macro_rules! print {
    ($($t:tt)*) => { emit(format_args!($($t)*))? };
}
macro_rules! println {
    ($($t:tt)*) => { emit(format_args!("{}\n", format_args!($($t)*)))? };
}

/// Writes to standard output. A closed pipe (`chebrdf coeffs | head`) is not an error: the
/// rest of the output is dropped and the run goes on to its own verdict and exit status.
fn emit(args: std::fmt::Arguments) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => anyhow::Context::context(r, "writing to standard output"),
    }
}

fn main() {
    let cli = Cli::parse();
    chebrdf::io::interrupt::install();
    if let Err(e) = run(cli) {
        // Whatever the error a Ctrl-C caused on its way out, it is reported as the interrupt.
        if chebrdf::io::interrupt::interrupted() {
            chebrdf::io::interrupt::report();
            std::process::exit(chebrdf::io::interrupt::EXIT_STATUS);
        }
        // Not `eprintln!`, which would panic if standard error is unwritable too.
        let _ = writeln!(std::io::stderr(), "error: {}", one_line(&e));
        std::process::exit(1);
    }
}

/// The error and its causes on one line, `outer: cause: ...`, skipping a cause whose text
/// the message already ends with (the library's I/O errors print their source themselves),
/// with any line breaks inside a message folded into spaces.
fn one_line(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let s = cause.to_string();
        if msg.ends_with(&s) {
            continue;
        }
        if !msg.is_empty() {
            msg += ": ";
        }
        msg += &s;
    }
    msg.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Coeffs(a) => {
            let (lo, hi) = a.range()?;
            let table = coeffs::table(a.arg, a.coef, lo, hi, a.tol)?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&table)?);
            } else {
                print!("{}", coeffs_table(&table));
            }
        }
        Cmd::Sim(a) => {
            let cfg = a.config.resolve_with(Some(&a.input))?;
            let design = Design::new(&cfg)?;
            let opts = sim::Options {
                samples: a.input.samples(&cfg)?,
                seed: a.input.seed,
                dump: a.dump,
                vcd: a.vcd,
                progress: std::io::stderr().is_terminal(),
                kernel: a.kernel.resolve().map_err(anyhow::Error::msg)?,
            };
            let report = sim::run(&design, &opts)?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                println!("{}", sim::summary(&design, &report));
            }
            if !report.bit_exact {
                bail!(
                    "the models disagree: {} mismatches ({} golden, {} cycle)",
                    report.mismatches,
                    report.mismatches_golden,
                    report.mismatches_cycle
                );
            }
        }
        Cmd::Export(a) => {
            let cfg = a.config.resolve_with(Some(&a.input))?;
            let design = Design::new(&cfg)?;
            let summary = export::export(&design, &a.options(&cfg)?, &a.out)?;
            println!("{}", export::summary_text(&summary));
        }
        Cmd::Cosim(a) => {
            a.check_unit()?;
            let verdict = cosim::cosim(a.sim, &a.rtl_dir(), &a.dir, a.vcd.as_deref())?;
            for line in &verdict.report {
                println!("{line}");
            }
            if !verdict.pass {
                bail!(
                    "the RTL disagrees with the vectors ({} mismatches)",
                    verdict.mismatches
                );
            }
        }
        Cmd::Bench(a) => {
            let design = Design::new(&a.config.resolve()?)?;
            let report = bench::run(&design, &a.options()?)?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print!("{}", bench::table(&report));
            }
        }
        Cmd::Verify(a) => {
            let design = Design::new(&a.config.resolve()?)?;
            if !a.exhaustive {
                bail!("verify needs --exhaustive (the only mode so far)");
            }
            let opts = verify::Options {
                threads: a.threads,
                progress: std::io::stderr().is_terminal(),
                reference: a.reference,
                kernel: a.kernel.resolve().map_err(anyhow::Error::msg)?,
            };
            let report = verify::exhaustive(&design, &opts)?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                println!("{}", verify::summary(&report));
            }
            if !report.pass {
                bail!("verify --exhaustive failed: {}", report.failures.join("; "));
            }
        }
        Cmd::Estimate(a) => {
            let design = Design::new(&a.config.resolve()?)?;
            let e = chebrdf::cost::estimate::estimate(&design, design.cfg.part());
            if a.json {
                println!("{}", serde_json::to_string_pretty(&e)?);
            } else {
                print!("{}", chebrdf::cost::estimate::summary(&design, &e));
            }
        }
        Cmd::Synth(a) => {
            let design = Design::new(&a.config.resolve()?)?;
            let r = chebrdf::rtl::synth::synth(&design, &a.options(&design.cfg))?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                print!("{}", chebrdf::rtl::synth::summary(&r));
            }
        }
        Cmd::Sweep(a) => {
            let spec = a.spec()?;
            let total = chebrdf::runs::sweep::check_grid(&spec.params, a.max_points)?;
            let bar = progress_bar(total);
            let r = chebrdf::runs::sweep::run(&spec, a.against, a.target_lsb, &|| bar.inc(1))?;
            bar.finish_and_clear();
            sweep_output(&r, a.csv.as_deref(), a.out.as_deref(), a.json)?;
        }
        Cmd::SweepMerge(a) => {
            let mut parts = Vec::new();
            for f in &a.files {
                let text = std::fs::read_to_string(f)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", f.display()))?;
                parts
                    .push(serde_json::from_str(&text).map_err(|e| {
                        anyhow::anyhow!("{}: not a sweep result: {e}", f.display())
                    })?);
            }
            let r = chebrdf::runs::sweep::merge(parts, a.against, a.target_lsb)?;
            sweep_output(&r, a.csv.as_deref(), a.out.as_deref(), a.json)?;
        }
        Cmd::Render(a) => {
            let design = Design::new(&a.config.resolve()?)?;
            let opts = a.options();
            if let Some(&n) = a
                .exponents
                .iter()
                .find(|&&n| design.word_index(n).is_none())
            {
                bail!(
                    "--exponents {n} is not an exponent the device holds (1..={}, or its --n-set)",
                    design.cfg.n_max
                );
            }
            let r = chebrdf::study::render::run(&design, &opts, &a.out)?;
            if let Some(path) = &a.samples {
                let g = chebrdf::study::render::gbuffer(&opts)?;
                let materials = (!a.exponents.is_empty()).then_some(a.exponents.as_slice());
                let v =
                    chebrdf::study::render::lit_samples(&g, design.cfg.model, materials, &opts.ns);
                let csv = chebrdf::study::render::samples_csv(&v, design.cfg.model, design.cfg.arg);
                chebrdf::io::output::write_atomic(path, &csv)?;
                eprintln!("wrote {} ({} lit-pixel samples)", path.display(), v.len());
            }
            if a.json {
                let shots: Vec<_> = r.shots.iter().map(|s| &s.summary).collect();
                println!("{}", serde_json::to_string_pretty(&shots)?);
            } else {
                print!("{}", chebrdf::study::render::summary_text(&r));
            }
        }
        Cmd::Report(a) => {
            let r = chebrdf::study::report::run(&a.options(), &a.out)?;
            println!(
                "wrote {} ({} samples, {:.1} s)",
                a.out.join("report.md").display(),
                r.samples,
                r.elapsed_s
            );
        }
    }
    Ok(())
}

/// The readable coefficient table.
fn coeffs_table(t: &[coeffs::Entry]) -> String {
    let mut s = format!(
        "{:>5} {:>14} {:>14} {:>12} {:>12} {:>12} {:>12}\n",
        "n", "A", "B", "C", "x_end", "max_rel_err", "x_cut"
    );
    for e in t {
        s += &format!(
            "{:>5} {:>14.6} {:>14.6} {:>12.8} {:>12.8} {:>12.6} {:>12.8}\n",
            e.n, e.a, e.b, e.c, e.x_end, e.max_rel_err, e.x_cut
        );
    }
    s
}

/// A progress bar on a terminal (stderr), hidden otherwise.
fn progress_bar(len: u64) -> indicatif::ProgressBar {
    chebrdf::io::progress::bar(std::io::stderr().is_terminal(), len, "points", false)
}

/// Writes a sweep's files and prints its table or JSON.
fn sweep_output(
    r: &chebrdf::runs::sweep::SweepResult,
    csv: Option<&std::path::Path>,
    out: Option<&std::path::Path>,
    json: bool,
) -> Result<()> {
    if let Some(p) = csv {
        chebrdf::io::output::write_atomic(p, &chebrdf::runs::sweep::to_csv(r))?;
    }
    if let Some(p) = out {
        chebrdf::io::output::write_atomic(p, &chebrdf::runs::sweep::to_json(r))?;
    }
    if json {
        print!(
            "{}",
            String::from_utf8_lossy(&chebrdf::runs::sweep::to_json(r))
        );
    } else {
        print!("{}", chebrdf::runs::sweep::table(r));
    }
    Ok(())
}
