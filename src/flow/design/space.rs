//! The search spaces: for each unit, the axes the search moves along (each a setting of
//! [`Config`] by name, [`crate::device::param::Param`], with its values in increasing cost
//! where they have an order), the base configuration the requirement fixes (front end,
//! exponents, output width, clock, part), and the configuration of a point.
//!
//! ```text
//!   Requirement --spaces--> [ Space { name, base: Config, axes: [Axis { param, values }] } ]
//!   point = one index per axis --Space::config--> base + each axis's value --> Design::new
//! ```
//!
//! The pipeline cuts are not an axis: `Design::new` chooses them for the clock
//! (`cost::cuts`), so every point meets `target_mhz` by the estimate when it can.

use super::{Requirement, Serve};
// `Point` here is a point of the space; a rounding point is a `RoundAt`.
use crate::device::config::{Config, Point as RoundAt, Unit};
use crate::device::param::Param;
use crate::hw::fixed_point::Rounding;

/// What an axis sets: a configuration parameter, or whether a paper unit for a set of
/// exponents holds the set (`n_cover=set`) or the whole range `1..=n_max` (`range`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    Param(Param),
    NCover,
}

impl Setting {
    pub fn name(self) -> &'static str {
        match self {
            Setting::Param(p) => p.name(),
            Setting::NCover => "n_cover",
        }
    }

    fn apply(self, c: &mut Config, v: &str) {
        match self {
            Setting::Param(p) => p.apply(c, v).expect("the axes hold valid values"),
            Setting::NCover => {
                if v == "range" {
                    c.n_set = None;
                }
            }
        }
    }
}

/// One axis: a setting and the values it takes. `ordered` axes (widths, segments) are
/// searched one step at a time; the others (modes) by trying every value. A `restart` axis
/// (a mode that changes which widths are buildable, as the dot product's form does) gives
/// the search one start per value: the best end of one form need not be a neighbour of
/// any point the other form's descent passes.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub setting: Setting,
    pub values: Vec<String>,
    pub ordered: bool,
    pub restart: bool,
}

impl Axis {
    /// An integer axis `lo..=hi`.
    pub fn range(param: Param, lo: u32, hi: u32) -> Axis {
        Axis {
            setting: Setting::Param(param),
            values: (lo..=hi).map(|v| v.to_string()).collect(),
            ordered: true,
            restart: false,
        }
    }

    /// An ordered axis over the given integers.
    pub fn ints(param: Param, v: &[u32]) -> Axis {
        Axis {
            setting: Setting::Param(param),
            values: v.iter().map(u32::to_string).collect(),
            ordered: true,
            restart: false,
        }
    }

    /// A mode axis.
    pub fn modes(setting: Setting, v: &[&str]) -> Axis {
        Axis {
            setting,
            values: v.iter().map(|s| s.to_string()).collect(),
            ordered: false,
            restart: false,
        }
    }

    /// A mode axis each of whose values is a start of its own (`restart`).
    pub fn forms(setting: Setting, v: &[&str]) -> Axis {
        Axis {
            restart: true,
            ..Axis::modes(setting, v)
        }
    }

    /// The index of `v`, or the nearest integer value (for a start point).
    pub fn index_of(&self, v: &str) -> usize {
        if let Some(i) = self.values.iter().position(|x| x == v) {
            return i;
        }
        let Ok(t) = v.parse::<i64>() else { return 0 };
        (0..self.values.len())
            .min_by_key(|&i| (self.values[i].parse::<i64>().unwrap_or(0) - t).abs())
            .unwrap_or(0)
    }
}

/// A point: an index into each axis's values.
pub type Point = Vec<usize>;

/// One unit's space.
#[derive(Clone, Debug)]
pub struct Space {
    /// `paper` or `explog`.
    pub name: String,
    pub base: Config,
    pub axes: Vec<Axis>,
    /// Where the search starts (the unit's default widths, on the axes).
    pub start: Point,
}

impl Space {
    /// The configuration of `p` (values applied in axis order, so `n_cover` precedes the
    /// rest).
    pub fn config(&self, p: &Point) -> Config {
        let mut c = self.base.clone();
        for (a, &i) in self.axes.iter().zip(p) {
            a.setting.apply(&mut c, &a.values[i]);
        }
        c
    }

    /// The point's values by name.
    pub fn values(&self, p: &Point) -> Vec<(String, String)> {
        self.axes
            .iter()
            .zip(p)
            .map(|(a, &i)| (a.setting.name().to_string(), a.values[i].clone()))
            .collect()
    }

    /// The search's starts: `start` (first) and it with every other combination of the
    /// `restart` axes' values.
    pub fn starts(&self) -> Vec<Point> {
        let mut out = vec![self.start.clone()];
        for (k, a) in self.axes.iter().enumerate().filter(|(_, a)| a.restart) {
            out = out
                .into_iter()
                .flat_map(|p: Point| {
                    let mut v = vec![p.clone()];
                    for j in (0..a.values.len()).filter(|&j| j != p[k]) {
                        let mut q = p.clone();
                        q[k] = j;
                        v.push(q);
                    }
                    v
                })
                .collect();
        }
        out
    }

    /// The number of points of the whole grid.
    pub fn size(&self) -> u128 {
        self.axes.iter().map(|a| a.values.len() as u128).product()
    }

    /// Every point of the grid, first axis outermost (for small spaces: the test's
    /// exhaustive reference).
    pub fn grid(&self) -> Vec<Point> {
        let mut out = vec![vec![]];
        for a in &self.axes {
            out = out
                .into_iter()
                .flat_map(|p: Point| {
                    (0..a.values.len()).map(move |i| {
                        let mut q = p.clone();
                        q.push(i);
                        q
                    })
                })
                .collect();
        }
        out
    }
}

const ROUNDINGS: [&str; 3] = ["trunc", "half-up", "half-even"];

/// The base configuration of a unit for the requirement.
fn base(r: &Requirement, unit: Unit) -> Config {
    let mut c = Config {
        unit,
        model: r.model,
        w_out: r.w_out,
        n_max: r.serve.n_max(),
        target_mhz: r.target_mhz,
        part: Some(r.part),
        ..Config::default()
    };
    match unit {
        // The paper unit's ROM holds the set; the explog unit has no per-n table.
        Unit::Paper => {
            if let Serve::Set(v) = &r.serve {
                c.n_set = Some(v.clone());
            }
        }
        Unit::Explog => {}
    }
    c
}

/// The paper unit's space: widths, argument mode, micro-architecture, rounding per point,
/// and, for a set of exponents, whether the ROM holds the set or the whole range.
pub fn paper(r: &Requirement) -> Space {
    let mut axes = vec![];
    if let Serve::Set(_) = r.serve {
        // `n_cover=range` drops the set: a full 1..=n_max ROM (in block RAM) may cost fewer
        // cells than a k-word ROM in LUTs.
        axes.push(Axis::modes(Setting::NCover, &["set", "range"]));
    }
    axes.extend([
        Axis::range(Param::WIn, 8, 24),
        Axis::range(Param::WD, 8, 26),
        Axis::range(Param::WX, 6, 24),
        Axis::range(Param::WCoef, 6, 24),
        Axis::modes(Setting::Param(Param::Arg), &["angle", "cosine"]),
        Axis::modes(Setting::Param(Param::Micro), &["parallel", "shared"]),
    ]);
    for p in [
        RoundAt::Dot,
        RoundAt::Sqrt,
        RoundAt::Poly,
        RoundAt::X,
        RoundAt::T,
        RoundAt::Out,
    ] {
        axes.push(Axis::modes(Setting::Param(Param::Round(p)), &ROUNDINGS));
    }
    let mut s = Space {
        name: Unit::Paper.name().into(),
        base: base(r, Unit::Paper),
        axes,
        start: vec![],
    };
    s.start = start_of(&s);
    s
}

/// The explog unit's space: widths, table segments, rounding per point, and in blinn the
/// dot product's form (its exponent range is `1..=n_max`: it has no per-n table to
/// restrict).
pub fn explog(r: &Requirement) -> Space {
    let mut axes = vec![];
    if r.model == crate::device::config::FrontEnd::Blinn {
        // The distance form 1 - |N - H|^2 / 2: squares instead of products, and an input
        // rounding that vanishes at the peak (a narrower w_in certifies). A start of its
        // own: where the distance form cannot be built at the product form's start (a
        // clock its dot product misses, or w_in past 24: its sum of squares over 53 bits)
        // and the product form certifies nowhere below it, a descent of the product form
        // never reaches the distance form (tests/design.rs).
        axes.push(Axis::forms(
            Setting::Param(Param::DotForm),
            &["product", "distance"],
        ));
    }
    axes.extend([
        Axis::range(Param::WIn, 8, 24),
        Axis::range(Param::WD, 8, 26),
        Axis::ints(Param::LogSegments, &[4, 8, 16, 32, 64, 128]),
        Axis::range(Param::LogFrac, 8, 24),
        Axis::range(Param::PFrac, 4, 20),
        Axis::ints(Param::ExpSegments, &[4, 8, 16, 32, 64, 128]),
        Axis::range(Param::ExpFrac, 6, 20),
    ]);
    for p in [
        RoundAt::Dot,
        RoundAt::Log,
        RoundAt::P,
        RoundAt::Exp,
        RoundAt::Out,
    ] {
        axes.push(Axis::modes(Setting::Param(Param::Round(p)), &ROUNDINGS));
    }
    let mut s = Space {
        name: Unit::Explog.name().into(),
        base: base(r, Unit::Explog),
        axes,
        start: vec![],
    };
    s.start = start_of(&s);
    s
}

/// Every unit, in the order of the search (and of the plot's series): each once.
pub const UNITS: [Unit; 2] = [Unit::Explog, Unit::Paper];
const _: () = assert!(UNITS.len() == Unit::ALL.len(), "UNITS lists every unit");

/// The space of `unit`.
pub fn space(r: &Requirement, unit: Unit) -> Space {
    match unit {
        Unit::Paper => paper(r),
        Unit::Explog => explog(r),
    }
}

/// Every unit's space, in the order of [`UNITS`].
pub fn spaces(r: &Requirement) -> Vec<Space> {
    UNITS.iter().map(|&u| space(r, u)).collect()
}

/// The unit's defaults on the axes: its documented default widths, half-up rounding.
fn start_of(s: &Space) -> Point {
    let c = &s.base;
    let w = c.widths();
    let e = c.explog_widths();
    s.axes
        .iter()
        .map(|a| {
            let Setting::Param(param) = a.setting else {
                return 0;
            };
            let v = match param {
                Param::WIn => w.w_in.to_string(),
                Param::WD => w.w_d.to_string(),
                Param::WX => w.w_x.to_string(),
                Param::WCoef => w.w_coef.to_string(),
                Param::LogSegments => e.log_segments.to_string(),
                Param::LogFrac => e.log_frac.to_string(),
                Param::PFrac => e.p_frac.to_string(),
                Param::ExpSegments => e.exp_segments.to_string(),
                Param::ExpFrac => e.exp_frac.to_string(),
                Param::Round(_) => Rounding::HalfUp.name().to_string(),
                _ => a.values[0].clone(),
            };
            a.index_of(&v)
        })
        .collect()
}
