//! The device's configuration: what the user sets (front end, argument mode, coefficient
//! source, micro-architecture, widths, rounding) and the validation that turns it into the
//! signal formats every block works on.
//!
//! `Config` is the user-facing, partly-defaulted form (CLI flags and `--config FILE.json`,
//! same keys in snake_case); [`Config::check`] fills the mode-dependent defaults and checks
//! every limit that needs no coefficient table, returning the concrete [`Widths`]. The
//! format of each signal follows from them in `formats`.

use crate::device::coeffs::{Source, Variable};
use crate::hw::fixed_point::{Overflow, Rounding};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// Which illumination model feeds the argument: the dot product(s) in front of the unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FrontEnd {
    /// `d = N . H`.
    #[default]
    Blinn,
    /// `R = 2 (L . N) N - L`, `d = V . R`.
    Phong,
}

/// How the quadratic's argument is formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ArgMode {
    /// The paper's model: `x = arccos(d)` by the angle unit.
    #[default]
    Angle,
    /// The quadratic in `t = 1 - d`, fitted to `(1 - t)^n`.
    Cosine,
    /// `x` is an input port (the paper's Figure 8 alone).
    Core,
}

/// How the two Horner multiplications are mapped to hardware.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Micro {
    /// Two multipliers, one result per clock.
    #[default]
    Parallel,
    /// One multiplier used twice, one result every two clocks.
    Shared,
}

macro_rules! names {
    ($t:ty { $($v:ident => $s:literal),+ $(,)? }) => {
        impl $t {
            pub const ALL: &'static [$t] = &[$(<$t>::$v),+];
            pub const fn name(&self) -> &'static str { match self { $(<$t>::$v => $s),+ } }
        }
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result { f.write_str(self.name()) }
        }
        impl std::str::FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> std::result::Result<Self, String> {
                match s {
                    $($s => Ok(<$t>::$v),)+
                    _ => Err(format!("unknown value `{s}` (expected one of: {})", [$($s),+].join(", "))),
                }
            }
        }
    };
}
names!(FrontEnd { Blinn => "blinn", Phong => "phong" });
names!(ArgMode { Angle => "angle", Cosine => "cosine", Core => "core" });
names!(Micro { Parallel => "parallel", Shared => "shared" });

impl ArgMode {
    /// The variable the coefficients are fitted in (`core` evaluates the paper's quadratic).
    pub const fn variable(&self) -> Variable {
        match self {
            ArgMode::Cosine => Variable::Cosine,
            ArgMode::Angle | ArgMode::Core => Variable::Angle,
        }
    }
}

/// The named requantisation points of the datapath, each with its rounding mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoundingPoints {
    /// Dot product(s) to `d` (and to `L . N` in phong).
    pub dot: Rounding,
    /// The mirror vector `R` (phong).
    pub reflect: Rounding,
    /// The angle unit's square root `s` (half-up and half-even agree: a square root of an
    /// integer never ties).
    pub sqrt: Rounding,
    /// The angle unit's correction polynomial `p`, `q`.
    pub poly: Rounding,
    /// The argument `x` (angle) or `t` (cosine).
    pub x: Rounding,
    /// Horner's first step `t = A x + B`.
    pub t: Rounding,
    /// Horner's second step to the output code.
    pub out: Rounding,
}

impl Default for RoundingPoints {
    fn default() -> Self {
        RoundingPoints::all(Rounding::HalfUp)
    }
}

impl RoundingPoints {
    pub const NAMES: [&'static str; 7] = ["dot", "reflect", "sqrt", "poly", "x", "t", "out"];

    pub const fn all(r: Rounding) -> Self {
        RoundingPoints {
            dot: r,
            reflect: r,
            sqrt: r,
            poly: r,
            x: r,
            t: r,
            out: r,
        }
    }

    /// The mode of a point by name (for [`crate::device::param::Param::Round`]).
    pub fn get_mut(&mut self, name: &str) -> Option<&mut Rounding> {
        Some(match name {
            "dot" => &mut self.dot,
            "reflect" => &mut self.reflect,
            "sqrt" => &mut self.sqrt,
            "poly" => &mut self.poly,
            "x" => &mut self.x,
            "t" => &mut self.t,
            "out" => &mut self.out,
            _ => return None,
        })
    }

    pub fn get(&self, name: &str) -> Option<Rounding> {
        let mut c = *self;
        c.get_mut(name).map(|r| *r)
    }
}

/// The configuration as the user gives it. `None` widths take the mode's default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub model: FrontEnd,
    pub arg: ArgMode,
    pub coef: Source,
    pub micro: Micro,
    pub n_max: u32,
    /// Vector component width (sQ1.(w_in-2): +1.0 is representable).
    pub w_in: Option<u32>,
    /// Dot-product result width (sQ1.(w_d-2)).
    pub w_d: Option<u32>,
    /// Argument width (angle, core: uQ1.(w_x-1) radians; cosine: uQ0.w_x).
    pub w_x: Option<u32>,
    /// Coefficient width (A, B and C words of the ROM).
    pub w_coef: Option<u32>,
    /// Output width (UNORM: code / (2^w_out - 1)).
    pub w_out: u32,
    /// Relative tolerance that sets the interval end b(n).
    pub tol: f64,
    pub rounding: RoundingPoints,
    pub overflow: Overflow,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            model: FrontEnd::Blinn,
            arg: ArgMode::Angle,
            coef: Source::ChebC1,
            micro: Micro::Parallel,
            n_max: 1000,
            w_in: None,
            w_d: None,
            w_x: None,
            w_coef: None,
            w_out: 8,
            tol: 0.02,
            rounding: RoundingPoints::default(),
            overflow: Overflow::Saturate,
        }
    }
}

/// Accepted width range of every width parameter. The upper bound keeps every intermediate
/// within the 53-bit f64 mantissa (checked per signal in [`Config::resolve`]) so that the
/// float golden model is exact on every accepted configuration.
pub const W_MIN: u32 = 4;
pub const W_MAX: u32 = 26;
/// Output widths: 1 to 16 bits.
pub const W_OUT_MAX: u32 = 16;
/// Largest specular exponent the ROM can be built for.
pub const N_MAX_LIMIT: u32 = 4096;
/// The f64 mantissa: no intermediate may be wider.
pub const MANTISSA_BITS: u32 = 53;

/// Concrete widths after defaults.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Widths {
    pub w_in: u32,
    pub w_d: u32,
    pub w_x: u32,
    pub w_coef: u32,
    pub w_out: u32,
    /// Width of the `n` port: enough for `n_max`.
    pub w_n: u32,
}

impl Config {
    /// Reads a JSON configuration file (keys as in this struct; unknown keys are errors).
    pub fn from_json_file(path: &Path) -> Result<Config> {
        let err = |msg: String| Error::ConfigFile {
            path: path.to_path_buf(),
            msg,
        };
        let text =
            std::fs::read_to_string(path).map_err(|e| err(format!("cannot read it: {e}")))?;
        Config::from_json_str(&text).map_err(err)
    }

    /// Parses a JSON configuration (the text of a `--config` file; the error is the message
    /// [`Config::from_json_file`] puts after the path). The fuzz target calls this.
    pub fn from_json_str(text: &str) -> std::result::Result<Config, String> {
        // A byte-order mark, as some editors write, is not JSON but not an error either.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // serde would also accept a JSON array as the struct's fields in order: only an object
        // (named keys) is a configuration.
        match text.trim_start().chars().next() {
            Some('{') | None => {}
            Some(_) => {
                return Err(
                    "expected a JSON object of configuration keys (`{ \"w_x\": 16, ... }`)".into(),
                );
            }
        }
        serde_json::from_str(text).map_err(|e| e.to_string())
    }

    /// Widths after the mode's defaults.
    ///
    /// Defaults (docs/design.md justifies them): w_in = 20, w_d = 24, w_coef = 16; w_x = 16 in
    /// the angle and core modes, 22 in cosine mode where the argument `t` of a large-n
    /// highlight spans only a few thousandths.
    pub fn widths(&self) -> Widths {
        let w_x_default = match self.arg {
            ArgMode::Cosine => 22,
            ArgMode::Angle | ArgMode::Core => 16,
        };
        Widths {
            w_in: self.w_in.unwrap_or(20),
            w_d: self.w_d.unwrap_or(24),
            w_x: self.w_x.unwrap_or(w_x_default),
            w_coef: self.w_coef.unwrap_or(16),
            w_out: self.w_out,
            w_n: bits_for(self.n_max as u64),
        }
    }

    /// Checks every limit that does not need the coefficient table and derives the formats of
    /// the signals before the ROM. The ROM-dependent formats (coefficients, `t`, `y`) are
    /// completed by `coeff_rom`, which knows the coefficient magnitudes.
    pub fn check(&self) -> Result<Widths> {
        let w = self.widths();
        for (name, v) in [
            ("w_in", w.w_in),
            ("w_d", w.w_d),
            ("w_x", w.w_x),
            ("w_coef", w.w_coef),
        ] {
            if !(W_MIN..=W_MAX).contains(&v) {
                return Err(Error::Config(format!(
                    "{name} = {v} is outside the accepted range {W_MIN}..={W_MAX}"
                )));
            }
        }
        if !(1..=W_OUT_MAX).contains(&w.w_out) {
            return Err(Error::Config(format!(
                "w_out = {} is outside the accepted range 1..={W_OUT_MAX}",
                w.w_out
            )));
        }
        if !(1..=N_MAX_LIMIT).contains(&self.n_max) {
            return Err(Error::Config(format!(
                "n_max = {} is outside the accepted range 1..={N_MAX_LIMIT}",
                self.n_max
            )));
        }
        if !(self.tol.is_finite() && self.tol > 0.0 && self.tol < 1.0) {
            return Err(Error::Config(format!(
                "tol = {} must be a number in (0, 1)",
                self.tol
            )));
        }
        if self.coef == Source::Law && self.arg == ArgMode::Cosine {
            return Err(Error::Config(
                "coef = law is defined only for the angle variable (the paper's laws are in x = gamma); use cheb or cheb-c1 with arg = cosine".into(),
            ));
        }
        if self.arg == ArgMode::Angle {
            // The square root's radicand s^2 * 2^(2 fs) must be an integer: 2 fs >= fd - 1.
            let (fd, fs) = (w.w_d - 2, w.w_x - 1);
            if 2 * fs + 1 < fd {
                return Err(Error::Config(format!(
                    "w_d = {} is too wide for w_x = {} in angle mode: the square root keeps at most 2 (w_x - 1) + 1 = {} fraction bits of 1 - d (raise w_x or lower w_d)",
                    w.w_d,
                    w.w_x,
                    2 * fs + 1
                )));
            }
        }
        Ok(w)
    }
}

/// Bits needed to hold `v` as an unsigned number (at least 1).
pub fn bits_for(v: u64) -> u32 {
    (64 - v.leading_zeros()).max(1)
}

/// Rejects a signal wider than the f64 mantissa, naming it.
pub fn check_mantissa(signal: &str, bits: u32) -> Result<()> {
    if bits > MANTISSA_BITS {
        return Err(Error::Config(format!(
            "the intermediate `{signal}` needs {bits} bits, more than the {MANTISSA_BITS} the bit-exact float golden model can hold: narrow the widths"
        )));
    }
    Ok(())
}
