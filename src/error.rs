//! The library's error type: one enum whose variants carry what went wrong and where, so the
//! binary can print a single `error:` line that names the problem.

use std::path::PathBuf;

/// Every failure the library reports.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value is outside what the model accepts.
    #[error("invalid configuration: {0}")]
    Config(String),
    /// The configuration file could not be parsed (malformed JSON, unknown key, wrong type).
    #[error("config file {path}: {msg}")]
    ConfigFile { path: PathBuf, msg: String },
    /// An inputs file is malformed; `line` is 1-based, 0 when it concerns the whole file.
    #[error("inputs file {path}, line {line}: {msg}")]
    Inputs {
        path: PathBuf,
        line: usize,
        msg: String,
    },
    /// Codes or float inputs handed to the bit-true model from another language
    /// (`interop`) that the unit's ports or the CLI's inputs checks refuse.
    #[error("inputs: {0}")]
    Ports(String),
    /// A numeric procedure (coefficient fit, interval search) did not reach its target.
    #[error("coefficients for n = {n}: {msg}")]
    Coeffs { n: u32, msg: String },
    /// Ctrl-C (SIGINT) stopped the run ([`crate::io::interrupt`]).
    #[error("interrupted")]
    Interrupted,
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;
