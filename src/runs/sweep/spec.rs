//! A sweep's definition: the swept parameters (`NAME=LO..HI[:STEP]` or `NAME=a,b,c`), the
//! shard, the error the target looks at, the [`Spec`] itself, and the grid of points with
//! the configuration of each.

use super::{Result, SweepError};
use crate::cost::Part;
use crate::device::config::Config;
use crate::device::param;
use crate::inputs::source::SampleSource;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Every parameter name, for messages and `--help` (those of [`param::Param`]: integer
/// ones take ranges and lists, the others lists; `round_POINT` sets one requantisation
/// point, `rounding` them all).
pub fn param_names() -> Vec<String> {
    param::Param::names()
        .into_iter()
        .map(str::to_string)
        .collect()
}

/// One swept parameter and its values, as strings in canonical form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub values: Vec<String>,
}

/// Parses `NAME=LO..HI[:STEP]` (integers, inclusive) or `NAME=v1,v2,...`.
pub fn parse_param(spec: &str) -> Result<Param> {
    let err = |msg: String| SweepError::Param {
        spec: spec.to_string(),
        msg,
    };
    let (name, rhs) = spec
        .split_once('=')
        .ok_or_else(|| err("expected NAME=LO..HI[:STEP] or NAME=v1,v2,...".into()))?;
    let name = name.trim().replace('-', "_");
    let setting: param::Param = name.parse().map_err(&err)?;
    let rhs = rhs.trim();
    let is_int = setting.is_int();
    let values: Vec<String> = if let Some((lo, rest)) = rhs.split_once("..") {
        if !is_int {
            return Err(err(format!(
                "`{name}` is not an integer parameter: give a list, NAME=a,b"
            )));
        }
        let (hi, step) = match rest.split_once(':') {
            Some((h, s)) => (h, Some(s)),
            None => (rest, None),
        };
        let num = |s: &str, what: &str| -> Result<u32> {
            s.trim()
                .parse::<u32>()
                .map_err(|_| err(format!("{what} `{s}` is not a non-negative integer")))
        };
        let (lo, hi) = (num(lo, "LO")?, num(hi.trim_start_matches('='), "HI")?);
        let step = match step {
            Some(s) => num(s, "STEP")?,
            None => 1,
        };
        if step == 0 {
            return Err(err("STEP must be at least 1".into()));
        }
        if lo > hi {
            return Err(err(format!("empty range: LO = {lo} > HI = {hi}")));
        }
        // Before the values are made: `w_x=1..3000000` would otherwise be three million
        // strings, and then as many invalid points.
        check_accepted(setting, lo, hi).map_err(&err)?;
        (lo..=hi)
            .step_by(step as usize)
            .map(|v| v.to_string())
            .collect()
    } else {
        let v: Vec<String> = rhs.split(',').map(|s| s.trim().to_string()).collect();
        if v.iter().any(|s| s.is_empty()) {
            return Err(err("empty value in the list".into()));
        }
        v
    };
    // Check every value now, against a default configuration and the parameter's accepted
    // range, so that a typo fails at once rather than as thousands of invalid points.
    for v in &values {
        let mut c = Config::default();
        setting.apply(&mut c, v).map_err(&err)?;
        if let Ok(n) = v.parse::<u32>() {
            check_accepted(setting, n, n).map_err(&err)?;
        }
    }
    let mut seen = values.clone();
    seen.sort();
    seen.dedup();
    if seen.len() != values.len() {
        return Err(err("a value is listed twice".into()));
    }
    Ok(Param { name, values })
}

/// Refuses `lo..=hi` if it leaves the values `setting` accepts ([`param::Param::accepted`]),
/// naming that range.
fn check_accepted(setting: param::Param, lo: u32, hi: u32) -> std::result::Result<(), String> {
    let Some(ok) = setting.accepted() else {
        return Ok(());
    };
    if ok.contains(&lo) && ok.contains(&hi) {
        return Ok(());
    }
    let what = if lo == hi {
        format!("{setting} = {lo} is")
    } else {
        format!("{lo}..{hi} goes")
    };
    Err(format!(
        "{what} outside the accepted range {}..={} of {setting}",
        ok.start(),
        ok.end()
    ))
}

/// The most points a sweep runs unless `--max-points` says otherwise: at a few milliseconds
/// a point, 10^6 points are hours of work, more likely a typo than a plan.
pub const MAX_POINTS: u64 = 1_000_000;

/// The number of points of the grid of `params` (saturating: a product beyond `u64` is as
/// much too large as any other).
pub fn grid_len(params: &[Param]) -> u64 {
    params
        .iter()
        .fold(1u64, |n, p| n.saturating_mul(p.values.len() as u64))
}

/// Refuses a grid of more than `max` points, with its size; the size otherwise.
pub fn check_grid(params: &[Param], max: u64) -> Result<u64> {
    let n = grid_len(params);
    if n > max {
        let sizes: Vec<String> = params.iter().map(|p| p.values.len().to_string()).collect();
        return Err(SweepError::TooLarge {
            points: n,
            sizes: sizes.join(" x "),
            max,
        });
    }
    Ok(n)
}

/// `K/N` (1-based).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || SweepError::Shard(s.to_string());
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Which error the target and the Pareto front look at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Against {
    /// `|out - ideal cos^n|`.
    #[default]
    Ideal,
    /// `|out - algorithm|`: the quantisation error alone.
    Algorithm,
}

impl std::str::FromStr for Against {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "ideal" => Ok(Against::Ideal),
            "algorithm" => Ok(Against::Algorithm),
            _ => Err(format!(
                "unknown reference `{s}` (expected ideal or algorithm)"
            )),
        }
    }
}

impl std::fmt::Display for Against {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Against::Ideal => "ideal",
            Against::Algorithm => "algorithm",
        })
    }
}

/// A sweep's definition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    pub base: Config,
    pub params: Vec<Param>,
    pub samples: SampleSource,
    pub part: Part,
    pub shard: Option<(usize, usize)>,
    /// Judge the points by their certified bound (`runs::certify`) rather than by the
    /// samples' maximum: the target and the front against ideal use it.
    #[serde(default)]
    pub certified: bool,
}
/// The point `index` of the grid (`index < grid_len(params)`): the swept values, the first
/// parameter outermost (a mixed-radix number whose last digit is the last parameter's).
/// Points are made one at a time, so that the grid is never held whole.
pub fn grid_point(params: &[Param], index: u64) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let mut rest = index;
    for p in params.iter().rev() {
        let n = p.values.len() as u64;
        m.insert(p.name.clone(), p.values[(rest % n) as usize].clone());
        rest /= n;
    }
    m
}

/// Every point of the grid, in order, made as it is asked for.
pub fn grid(params: &[Param]) -> impl Iterator<Item = BTreeMap<String, String>> + '_ {
    (0..grid_len(params)).map(move |i| grid_point(params, i))
}

/// The configuration of a grid point: the base with the point's values set in the order of
/// the parameters (so `rounding` before `round_x` lets the second override the first).
pub(super) fn config_of(spec: &Spec, values: &BTreeMap<String, String>) -> Config {
    let mut c = spec.base.clone();
    for p in &spec.params {
        if let Some(v) = values.get(&p.name) {
            let setting: param::Param = p.name.parse().expect("names were checked when parsed");
            setting
                .apply(&mut c, v)
                .expect("values were checked when parsed");
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_lists_and_steps_parse() {
        let p = parse_param("w_x=10..16:3").unwrap();
        assert_eq!(p.values, ["10", "13", "16"]);
        let p = parse_param("arg=angle,cosine").unwrap();
        assert_eq!(p.values, ["angle", "cosine"]);
        assert_eq!(parse_param("w-coef=12..12").unwrap().values, ["12"]);
        assert_eq!(
            parse_param("round_x=trunc,half-even").unwrap().values.len(),
            2
        );
    }

    #[test]
    fn bad_parameters_are_refused_with_the_reason() {
        let msg = |s| parse_param(s).unwrap_err().to_string();
        assert!(msg("w_x=16..10").contains("empty range"));
        assert!(msg("w_x=10..16:0").contains("STEP"));
        assert!(msg("w_q=1..2").contains("unknown parameter"));
        assert!(msg("arg=angle,sine").contains("sine"));
        assert!(msg("arg=angle..cosine").contains("not an integer parameter"));
        assert!(msg("w_x").contains("NAME="));
        assert!(msg("w_x=8,8").contains("twice"));
        // Outside the accepted range: refused before any value is made, naming the range.
        let m = msg("w_x=1..3000000");
        assert!(
            m.contains("1..3000000 goes outside the accepted range 4..=26 of w_x"),
            "{m}"
        );
        assert!(msg("w_coef=12,27").contains("w_coef = 27 is outside the accepted range 4..=26"));
        assert!(msg("n_max=0..10").contains("1..=4096"));
    }

    #[test]
    fn a_grid_too_large_is_refused_with_its_size() {
        let ps = [
            parse_param("w_x=4..26").unwrap(),
            parse_param("w_coef=4..26").unwrap(),
            parse_param("n_max=1..4096").unwrap(),
        ];
        assert_eq!(grid_len(&ps), 23 * 23 * 4096);
        let e = check_grid(&ps, MAX_POINTS).unwrap_err().to_string();
        assert!(e.contains("2166784 points (23 x 23 x 4096)"), "{e}");
        assert!(e.contains("--max-points"), "{e}");
        assert_eq!(check_grid(&ps, 3_000_000).unwrap(), 2_166_784);
    }

    #[test]
    fn grid_is_the_cartesian_product_first_outermost() {
        let ps = [
            parse_param("w_x=10..11").unwrap(),
            parse_param("arg=angle,cosine").unwrap(),
        ];
        let g: Vec<_> = grid(&ps).collect();
        assert_eq!(g.len(), 4);
        assert_eq!(grid_point(&ps, 3), g[3]);
        assert_eq!(g[0]["w_x"], "10");
        assert_eq!(g[1]["arg"], "cosine");
        assert_eq!(g[2]["w_x"], "11");
    }

    #[test]
    fn shards_parse_and_reject_nonsense() {
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        for s in ["0/3", "4/3", "1", "a/b", "1/0"] {
            assert!(parse_shard(s).is_err(), "{s}");
        }
    }
}
