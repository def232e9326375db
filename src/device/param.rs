//! One configuration setting by name: the parameters that `sweep --param`, the CLI's
//! `--round-at POINT=MODE` and the report's width sweep set on a
//! [`Config`](crate::device::config::Config). Each name is parsed once into a [`Param`],
//! which then applies a value (a string from the command line, or an integer from code) to
//! a configuration. The parameters, their names, values and ranges come from the table of
//! settings (`device/config/settings.rs`) and of rounding points; this file gives their
//! order in messages and parses a name.
//!
//! ```text
//!   "w_x" | "round_dot" | ...  --FromStr-->  Param  --apply("14") / set_int(14)-->  Config
//!   --round-at x=trunc         --Param::round_at("x")--^
//! ```

use crate::device::config::Point;

pub use crate::device::config::Param;

/// The settings before the requantisation points in [`Param::ALL`], in the order of the
/// messages and `--help` (the integers, then the modes): every parameter of the table but
/// `n_set`, which only `--n-set` sets (a test checks it).
const SETTINGS: [Param; 22] = [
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
    Param::DotForm,
];

impl Param {
    /// Every parameter, in the order of messages and `--help`: the integers, the modes, then
    /// the requantisation points.
    pub const ALL: [Param; SETTINGS.len() + Point::ALL.len()] = {
        let mut all = [Param::WIn; SETTINGS.len() + Point::ALL.len()];
        let mut i = 0;
        while i < SETTINGS.len() {
            all[i] = SETTINGS[i];
            i += 1;
        }
        while i < all.len() {
            all[i] = Param::Round(Point::ALL[i - SETTINGS.len()]);
            i += 1;
        }
        all
    };

    /// Every name, for messages.
    pub fn names() -> Vec<&'static str> {
        Param::ALL.iter().map(|p| p.name()).collect()
    }

    /// The parameter of one requantisation point by its bare name (`x`, as `--round-at`
    /// takes it, for `round_x`).
    pub fn round_at(point: &str) -> Option<Param> {
        Point::from_name(point).map(Param::Round)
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
    use crate::device::config::Config;
    use crate::hw::fixed_point::Rounding;

    #[test]
    fn the_order_lists_every_setting_of_the_table_once() {
        for p in Param::TABLE {
            let n = SETTINGS.iter().filter(|q| **q == p).count();
            assert_eq!(n, (p != Param::NSet) as usize, "{p:?}");
        }
    }

    #[test]
    fn round_names_follow_the_points() {
        for p in Point::ALL {
            assert_eq!(Param::round_at(p.name()), Some(Param::Round(p)));
            assert_eq!(Param::Round(p).name(), format!("round_{}", p.name()));
        }
        assert_eq!(Param::ALL.len(), SETTINGS.len() + Point::ALL.len());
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
                if let Some(u) = p.unit() {
                    c.unit = u;
                }
                p.set_int(&mut c, v).unwrap();
                let e = c.check().unwrap_err().to_string();
                assert!(e.contains(p.name()), "{p} = {v}: {e}");
            }
        }
    }
}
