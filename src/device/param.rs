//! One configuration setting by name: the parameters that `sweep --param`, the CLI's
//! `--round-at POINT=MODE` and the report's width sweep set on a [`Config`]. Each name is
//! parsed once into a [`Param`], which then applies a value (a string from the command line,
//! or an integer from code) to a configuration; so the list of accepted names, the parsing
//! of each value and the messages of a bad one live here only.
//!
//! ```text
//!   "w_x" | "round_dot" | ...  --FromStr-->  Param  --apply("14") / set_int(14)-->  Config
//!   --round-at x=trunc         --Param::round_at("x")--^
//! ```

use crate::device::coeffs::Source;
use crate::device::config::{
    ArgMode, Config, FrontEnd, Micro, N_MAX_LIMIT, RoundingPoints, SEGMENTS_MAX, Unit, W_MAX,
    W_MIN, W_OUT_MAX,
};
use crate::hw::fixed_point::{Overflow, Rounding};
use std::ops::RangeInclusive;

/// A named setting of [`Config`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    WIn,
    WD,
    WX,
    WCoef,
    WOut,
    NMax,
    Model,
    Arg,
    Coef,
    Micro,
    Overflow,
    /// Every requantisation point at once.
    Rounding,
    Tol,
    /// The unit (paper or explog).
    Unit,
    LogSegments,
    LogFrac,
    PFrac,
    ExpSegments,
    ExpFrac,
    /// The clock the pipeline is cut for (MHz; `none`: one register per stage).
    TargetMhz,
    /// The part the design is timed and cut for.
    Part,
    /// One requantisation point: the index of its name in [`RoundingPoints::NAMES`].
    Round(usize),
}

/// The names of the [`Param::Round`] points, in the order of [`RoundingPoints::NAMES`]
/// (a test checks that they agree): spelled out so that [`Param::name`] is `'static`.
const ROUND_NAMES: [&str; 10] = [
    "round_dot",
    "round_reflect",
    "round_sqrt",
    "round_poly",
    "round_x",
    "round_t",
    "round_out",
    "round_log",
    "round_p",
    "round_exp",
];

impl Param {
    /// Every parameter, in the order of messages and `--help`: the integers, the modes, then
    /// the requantisation points.
    pub const ALL: [Param; 31] = [
        Param::WIn,
        Param::WD,
        Param::WX,
        Param::WCoef,
        Param::WOut,
        Param::NMax,
        Param::LogSegments,
        Param::LogFrac,
        Param::PFrac,
        Param::ExpSegments,
        Param::ExpFrac,
        Param::Unit,
        Param::Model,
        Param::Arg,
        Param::Coef,
        Param::Micro,
        Param::Overflow,
        Param::Rounding,
        Param::Tol,
        Param::TargetMhz,
        Param::Part,
        Param::Round(0),
        Param::Round(1),
        Param::Round(2),
        Param::Round(3),
        Param::Round(4),
        Param::Round(5),
        Param::Round(6),
        Param::Round(7),
        Param::Round(8),
        Param::Round(9),
    ];

    /// The name, in snake_case (the key of the JSON configuration where there is one).
    pub fn name(self) -> &'static str {
        match self {
            Param::WIn => "w_in",
            Param::WD => "w_d",
            Param::WX => "w_x",
            Param::WCoef => "w_coef",
            Param::WOut => "w_out",
            Param::NMax => "n_max",
            Param::Model => "model",
            Param::Arg => "arg",
            Param::Coef => "coef",
            Param::Micro => "micro",
            Param::Overflow => "overflow",
            Param::Rounding => "rounding",
            Param::Tol => "tol",
            Param::Unit => "unit",
            Param::LogSegments => "log_segments",
            Param::LogFrac => "log_frac",
            Param::PFrac => "p_frac",
            Param::ExpSegments => "exp_segments",
            Param::ExpFrac => "exp_frac",
            Param::TargetMhz => "target_mhz",
            Param::Part => "part",
            Param::Round(i) => ROUND_NAMES[i],
        }
    }

    /// Every name, for messages.
    pub fn names() -> Vec<&'static str> {
        Param::ALL.iter().map(|p| p.name()).collect()
    }

    /// Whether the value is an integer (so that a sweep may give a range).
    pub fn is_int(self) -> bool {
        matches!(
            self,
            Param::WIn
                | Param::WD
                | Param::WX
                | Param::WCoef
                | Param::WOut
                | Param::NMax
                | Param::LogSegments
                | Param::LogFrac
                | Param::PFrac
                | Param::ExpSegments
                | Param::ExpFrac
        )
    }

    /// The values [`Config::check`](crate::device::config::Config::check) accepts for an
    /// integer parameter on its own (`None` for the others). A value outside can never make a
    /// valid configuration, so `sweep --param` refuses a range that leaves it before building
    /// anything; a value inside may still be invalid with the others (w_d too wide for w_x,
    /// segments not a power of two), which the sweep finds point by point.
    pub fn accepted(self) -> Option<RangeInclusive<u32>> {
        match self {
            Param::WIn
            | Param::WD
            | Param::WX
            | Param::WCoef
            | Param::LogFrac
            | Param::PFrac
            | Param::ExpFrac => Some(W_MIN..=W_MAX),
            Param::WOut => Some(1..=W_OUT_MAX),
            Param::NMax => Some(1..=N_MAX_LIMIT),
            Param::LogSegments | Param::ExpSegments => Some(1..=SEGMENTS_MAX),
            _ => None,
        }
    }

    /// The parameter of one requantisation point by its bare name (`x`, as `--round-at`
    /// takes it, for `round_x`).
    pub fn round_at(point: &str) -> Option<Param> {
        RoundingPoints::NAMES
            .iter()
            .position(|p| *p == point)
            .map(Param::Round)
    }

    /// Sets this parameter of `c` to `value`, parsed as the parameter's type; the message
    /// says why a value is not one.
    pub fn apply(self, c: &mut Config, value: &str) -> Result<(), String> {
        if self.is_int() {
            let v = value
                .parse::<u32>()
                .map_err(|_| format!("`{value}` is not an integer"))?;
            return self.set_int(c, v);
        }
        match self {
            Param::Model => c.model = value.parse::<FrontEnd>()?,
            Param::Unit => c.unit = value.parse::<Unit>()?,
            Param::Arg => c.arg = value.parse::<ArgMode>()?,
            Param::Coef => c.coef = value.parse::<Source>().map_err(|e| e.to_string())?,
            Param::Micro => c.micro = value.parse::<Micro>()?,
            Param::Overflow => c.overflow = value.parse::<Overflow>()?,
            Param::Rounding => c.rounding = RoundingPoints::all(value.parse::<Rounding>()?),
            Param::Tol => {
                c.tol = value
                    .parse::<f64>()
                    .map_err(|_| format!("`{value}` is not a number"))?
            }
            Param::TargetMhz => {
                c.target_mhz = match value {
                    "none" => None,
                    v => Some(
                        v.parse::<f64>()
                            .map_err(|_| format!("`{v}` is not a number (MHz) or `none`"))?,
                    ),
                }
            }
            Param::Part => c.part = Some(value.parse::<crate::cost::Part>()?),
            Param::Round(i) => {
                let r = value.parse::<Rounding>()?;
                *c.rounding
                    .get_mut(RoundingPoints::NAMES[i])
                    .expect("every index names a point") = r;
            }
            _ => unreachable!("the integer parameters were handled above"),
        }
        Ok(())
    }

    /// Sets an integer parameter of `c` to `v` (an error for the others).
    pub fn set_int(self, c: &mut Config, v: u32) -> Result<(), String> {
        match self {
            Param::WIn => c.w_in = Some(v),
            Param::WD => c.w_d = Some(v),
            Param::WX => c.w_x = Some(v),
            Param::WCoef => c.w_coef = Some(v),
            Param::WOut => c.w_out = v,
            Param::NMax => c.n_max = v,
            Param::LogSegments => c.log_segments = Some(v),
            Param::LogFrac => c.log_frac = Some(v),
            Param::PFrac => c.p_frac = Some(v),
            Param::ExpSegments => c.exp_segments = Some(v),
            Param::ExpFrac => c.exp_frac = Some(v),
            _ => return Err(format!("`{}` is not an integer parameter", self.name())),
        }
        Ok(())
    }
}

impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Param {
    type Err = String;

    fn from_str(name: &str) -> Result<Self, String> {
        Param::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| {
                format!(
                    "unknown parameter `{name}` (expected one of: {})",
                    Param::names().join(", ")
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_names_follow_the_points() {
        for (i, p) in RoundingPoints::NAMES.iter().enumerate() {
            assert_eq!(ROUND_NAMES[i], format!("round_{p}"));
            assert_eq!(Param::round_at(p), Some(Param::Round(i)));
        }
    }

    #[test]
    fn every_name_parses_back() {
        for p in Param::ALL {
            assert_eq!(p.name().parse::<Param>(), Ok(p));
        }
        let e = "w_bogus".parse::<Param>().unwrap_err();
        assert!(e.starts_with("unknown parameter `w_bogus` (expected one of: w_in, w_d,"));
    }

    #[test]
    fn applies_values() {
        let mut c = Config::default();
        Param::WX.apply(&mut c, "14").unwrap();
        assert_eq!(c.w_x, Some(14));
        Param::Rounding.apply(&mut c, "trunc").unwrap();
        Param::round_at("x")
            .unwrap()
            .apply(&mut c, "half-even")
            .unwrap();
        assert_eq!(c.rounding.x, Rounding::HalfEven);
        assert_eq!(c.rounding.dot, Rounding::Trunc);
        assert_eq!(
            Param::WX.apply(&mut c, "2.5").unwrap_err(),
            "`2.5` is not an integer"
        );
        assert!(Param::Arg.set_int(&mut c, 3).is_err());
    }

    #[test]
    fn every_integer_parameter_has_an_accepted_range_that_check_agrees_with() {
        for p in Param::ALL {
            assert_eq!(p.is_int(), p.accepted().is_some(), "{p}");
            let Some(r) = p.accepted() else { continue };
            // Just outside the range, the configuration is refused naming the parameter.
            for v in [*r.start() - 1, *r.end() + 1] {
                let mut c = Config::default();
                if matches!(
                    p,
                    Param::LogSegments
                        | Param::LogFrac
                        | Param::PFrac
                        | Param::ExpSegments
                        | Param::ExpFrac
                ) {
                    c.unit = Unit::Explog;
                }
                p.set_int(&mut c, v).unwrap();
                let e = c.check().unwrap_err().to_string();
                assert!(e.contains(p.name()), "{p} = {v}: {e}");
            }
        }
    }
}
