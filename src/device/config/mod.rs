//! The device's configuration: what the user sets (front end, argument mode, coefficient
//! source, micro-architecture, widths, rounding) and the validation that turns it into the
//! signal formats every block works on.
//!
//! `Config` is the user-facing, partly-defaulted form (CLI flags and `--config FILE.json`,
//! same keys in snake_case); [`Config::check`] fills the mode-dependent defaults and checks
//! every limit that needs no coefficient table, returning the concrete [`Widths`]. The
//! format of each signal follows from them in `formats`.
//!
//! The folder: this file holds the settings, their shared limits and the paper unit's
//! checks; `explog.rs` the explog unit's own widths, their defaults and its checks (the
//! paper unit's settings it refuses by name); `settings.rs` the table of the settings
//! (the struct [`Config`], its JSON keys, the parameters that name them); `rounding.rs` the
//! table of the requantisation points.

mod explog;
mod rounding;
mod settings;
pub use explog::explog_w_in;
pub use rounding::{Place, Point, RoundingPoints, UnitPoints};
pub use settings::{Config, ConfigFlags, ExplogKeys, ExplogWidths, Param};

use crate::device::coeffs::{Source, Variable};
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

/// Which unit computes `cos^n`: the paper's quadratic in the angle (the default), or
/// `exp2(n log2 c)` from segment tables (`../shared/SPEC.md` section 10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Unit {
    /// Romanyuk et al.: `A(n) x^2 + B(n) x + C(n)` from a ROM word per n.
    #[default]
    Paper,
    /// `c^n = 2^(n log2 c)`: a log2 unit, a multiplier by n and an exp2 unit, each a
    /// piecewise quadratic from a table that does not depend on n.
    Explog,
}

impl Unit {
    /// Whether this is the paper unit (the default, which the JSON leaves out).
    pub fn is_paper(&self) -> bool {
        match self {
            Unit::Paper => true,
            Unit::Explog => false,
        }
    }

    /// The unit's top module in `rtl_model/` (its file is the name with `.v`).
    pub const fn rtl_top(self) -> &'static str {
        match self {
            Unit::Paper => "brdf_unit",
            Unit::Explog => "brdf_explog",
        }
    }
}

/// How the Blinn dot product `d = N . H` is formed (docs/design.md section 8e).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DotForm {
    /// Three products and their sum (the paper's).
    #[default]
    Product,
    /// `1 - |N - H|^2 / 2`: three differences and three squares, equal to `N . H` for unit
    /// vectors; the inputs' rounding then moves `d` by `O(h |N - H|)` instead of `O(h)`, so it
    /// vanishes at the highlight's peak (explog, blinn).
    Distance,
}

impl DotForm {
    pub fn is_product(&self) -> bool {
        *self == DotForm::Product
    }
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
names!(Unit { Paper => "paper", Explog => "explog" });
names!(DotForm { Product => "product", Distance => "distance" });

impl ArgMode {
    /// The variable the coefficients are fitted in (`core` evaluates the paper's quadratic).
    pub const fn variable(&self) -> Variable {
        match self {
            ArgMode::Cosine => Variable::Cosine,
            ArgMode::Angle | ArgMode::Core => Variable::Angle,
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
/// Most segments of an explog table (`log_segments`, `exp_segments`; a power of two).
pub const SEGMENTS_MAX: u32 = 256;
/// Accepted target clocks (MHz): from a clock every stage meets uncut to one beyond what
/// the parts' fastest register-to-register path allows.
pub const TARGET_MHZ_MIN: f64 = 1.0;
pub const TARGET_MHZ_MAX: f64 = 400.0;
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
    /// The part the design is costed and cut for.
    pub fn part(&self) -> crate::cost::Part {
        self.part.unwrap_or_default()
    }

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
        let (w_in, w_d) = match self.unit {
            Unit::Paper => (20, 24),
            Unit::Explog => (explog_w_in(self.model), explog_w_in(self.model) + 1),
        };
        let w_x_default = match self.arg {
            ArgMode::Cosine => 22,
            ArgMode::Angle | ArgMode::Core => 16,
        };
        Widths {
            w_in: self.w_in.unwrap_or(w_in),
            w_d: self.w_d.unwrap_or(w_d),
            w_x: self.w_x.unwrap_or(w_x_default),
            w_coef: self.w_coef.unwrap_or(16),
            w_out: self.w_out,
            w_n: match &self.n_set {
                Some(set) => index_bits(set.len()),
                None => bits_for(self.n_max as u64),
            },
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
        if let Some(f) = self.target_mhz
            && !(f.is_finite() && (TARGET_MHZ_MIN..=TARGET_MHZ_MAX).contains(&f))
        {
            return Err(Error::Config(format!(
                "target_mhz = {f} is outside the accepted range {TARGET_MHZ_MIN}..={TARGET_MHZ_MAX}"
            )));
        }
        let has_distance = match self.unit {
            Unit::Paper => false,
            Unit::Explog => self.model == FrontEnd::Blinn,
        };
        if self.dot_form == DotForm::Distance && !has_distance {
            return Err(Error::Config(format!(
                "dot_form = distance (1 - |N - H|^2 / 2) is the explog unit's blinn front end only, not {} {}",
                self.unit, self.model
            )));
        }
        if let Some(set) = &self.n_set {
            check_n_set(set, self.n_max)?;
            match self.unit {
                Unit::Paper => {}
                Unit::Explog => {
                    return Err(Error::Config(
                        "n_set is a setting of the paper unit's coefficient ROM: the explog unit has no per-n table (its exponent is a multiplier operand), so --unit explog takes no --n-set".into(),
                    ));
                }
            }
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
        match self.unit {
            Unit::Paper => self.check_paper(&w)?,
            Unit::Explog => self.check_explog()?,
        }
        Ok(w)
    }

    /// The paper unit's limits: no other unit's settings (refused by name rather than
    /// ignored), and in angle mode a square root that keeps the fraction bits of `1 - d`.
    fn check_paper(&self, w: &Widths) -> Result<()> {
        if let Some((k, u)) = self.foreign_key() {
            return Err(Error::Config(format!(
                "{k} is a setting of the {u} unit: add unit = {u} (--unit {u}) or leave it out"
            )));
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
        Ok(())
    }
}

/// Bits needed to hold `v` as an unsigned number (at least 1).
pub fn bits_for(v: u64) -> u32 {
    (64 - v.leading_zeros()).max(1)
}

/// Width of the `in_exp` port that carries a material index `0..k`: ceil(log2 k), at least 1.
pub fn index_bits(k: usize) -> u32 {
    if k <= 2 { 1 } else { bits_for(k as u64 - 1) }
}

/// Checks an exponent set: not empty, every exponent in `1..=n_max`, no duplicates.
pub fn check_n_set(set: &[u32], n_max: u32) -> Result<()> {
    if set.is_empty() {
        return Err(Error::Config(
            "n_set is empty: give at least one exponent".into(),
        ));
    }
    for (i, &n) in set.iter().enumerate() {
        if !(1..=n_max).contains(&n) {
            return Err(Error::Config(format!(
                "n_set: exponent {n} is outside 1..={n_max} (n_max; raise --n-max up to {N_MAX_LIMIT} for larger exponents)"
            )));
        }
        if set[..i].contains(&n) {
            return Err(Error::Config(format!("n_set: exponent {n} is given twice")));
        }
    }
    Ok(())
}

/// Parses an exponent list `8,32,128,512` (the `--n-set` flag's text; `auto` is the
/// command line's, resolved from the inputs before this).
pub fn parse_n_set(text: &str) -> std::result::Result<Vec<u32>, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("--n-set is empty: give exponents such as 8,32,128,512 (or auto)".into());
    }
    t.split(',')
        .map(|f| {
            let f = f.trim();
            f.parse::<u32>().map_err(|_| {
                format!("--n-set: `{f}` is not an exponent (a positive integer; the list is comma-separated, e.g. 8,32,128,512)")
            })
        })
        .collect()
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
