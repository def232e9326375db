//! The `chebrdf` binary: parses the command line, runs the command (src/cli/, one module per
//! command), and reports a failure as one `error:` line on stderr and a non-zero exit status.

mod cli;

use clap::Parser;
use std::io::Write;

fn main() {
    let args = cli::Cli::parse();
    chebrdf::io::interrupt::install();
    if let Err(e) = cli::run(args) {
        // Whatever the error a Ctrl-C caused on its way out, it is reported as the interrupt.
        if chebrdf::io::interrupt::interrupted() {
            chebrdf::io::interrupt::report();
            std::process::exit(chebrdf::io::interrupt::EXIT_STATUS);
        }
        // Not `eprintln!`, which would panic if standard error is unwritable too.
        let _ = writeln!(std::io::stderr(), "error: {}", cli::one_line(&e));
        std::process::exit(1);
    }
}
