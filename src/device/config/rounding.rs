//! The requantisation points of the datapath, declared once in the table of `points!`
//! below: from it come the enum [`Point`], the struct [`RoundingPoints`] (one field per
//! point, the JSON keys of `rounding`), each point's name (`--round-at POINT=MODE`), its
//! sweep parameter (`round_POINT`) and where it sits: in the front end both units share,
//! in one unit, or at the output. A point is never an index or a string in the code: what
//! takes one by name parses it here ([`Point::from_name`]) and holds the variant.
//!
//! ```text
//!   front end: dot, reflect --> paper: sqrt, poly, x, t  --> output: out
//!                               explog: log, p, exp      --^
//! ```
//!
//! Adding a point: one line of the table, its use in the block that rounds there, and its
//! code in the RTL; the flags, the sweep, the JSON keys, `--help` and the describe lines
//! follow.

use super::Unit;
use crate::hw::fixed_point::Rounding;
use serde::ser::{SerializeStruct, Serializer};
use serde::{Deserialize, Serialize};

/// Where a point sits, which says which units have it and in what order a unit lists its
/// points (front end, the unit's own, the output).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Place {
    /// The shared front end (both units).
    Front,
    /// Inside one unit.
    In(Unit),
    /// The output step (both units).
    Output,
}

impl Place {
    /// Whether a unit at this place has the point.
    pub const fn of(self, unit: Unit) -> bool {
        match self {
            Place::Front | Place::Output => true,
            Place::In(u) => u as u8 == unit as u8,
        }
    }

    /// The rank of the place in a unit's list of points.
    const fn rank(self) -> u8 {
        match self {
            Place::Front => 0,
            Place::In(_) => 1,
            Place::Output => 2,
        }
    }
}

/// The table: each point's variant, field (and name), sweep parameter, place and meaning.
macro_rules! points {
    ($( $(#[doc = $doc:literal])* $v:ident $f:ident $param:literal $place:expr; )+) => {
        /// One requantisation point of the datapath.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Point { $( $(#[doc = $doc])* $v, )+ }

        impl Point {
            /// Every point, in the order of the table (the order of [`RoundingPoints`]'s
            /// keys and of the messages).
            pub const ALL: [Point; points!(@count $($v)+)] = [$(Point::$v),+];

            /// The name (`--round-at`, the JSON key in `rounding`).
            pub const fn name(self) -> &'static str {
                match self { $(Point::$v => stringify!($f)),+ }
            }

            /// The sweep parameter that sets this point alone (`round_<name>`).
            pub const fn param_name(self) -> &'static str {
                match self { $(Point::$v => $param),+ }
            }

            /// Where the point sits.
            pub const fn place(self) -> Place {
                match self { $(Point::$v => $place),+ }
            }
        }

        /// The rounding mode of every requantisation point.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct RoundingPoints { $( $(#[doc = $doc])* pub $f: Rounding, )+ }

        impl RoundingPoints {
            /// Every point's name, in table order.
            pub const NAMES: [&'static str; points!(@count $($v)+)] = [$(stringify!($f)),+];

            /// Every point in mode `r`.
            pub const fn all(r: Rounding) -> Self {
                RoundingPoints { $($f: r),+ }
            }

            /// The mode of point `p`.
            pub const fn get(&self, p: Point) -> Rounding {
                match p { $(Point::$v => self.$f),+ }
            }

            /// The mode of point `p`, to set.
            pub fn at_mut(&mut self, p: Point) -> &mut Rounding {
                match p { $(Point::$v => &mut self.$f),+ }
            }
        }
    };
    (@count $($v:ident)*) => { 0 $(+ points!(@one $v))* };
    (@one $v:ident) => { 1 };
}

points! {
    /// Dot product(s) to `d` (and to `L . N` in phong).
    Dot dot "round_dot" Place::Front;
    /// The mirror vector `R` (phong).
    Reflect reflect "round_reflect" Place::Front;
    /// The angle unit's square root `s` (half-up and half-even agree: a square root of an
    /// integer never ties).
    Sqrt sqrt "round_sqrt" Place::In(Unit::Paper);
    /// The angle unit's correction polynomial `p`, `q`.
    Poly poly "round_poly" Place::In(Unit::Paper);
    /// The argument `x` (angle) or `t` (cosine).
    X x "round_x" Place::In(Unit::Paper);
    /// Horner's first step `t = A x + B`.
    T t "round_t" Place::In(Unit::Paper);
    /// Horner's second step to the output code (both units).
    Out out "round_out" Place::Output;
    /// Explog: the log2 unit's two Horner steps (`t`, `l`).
    Log log "round_log" Place::In(Unit::Explog);
    /// Explog: the product `P = n L`.
    P p "round_p" Place::In(Unit::Explog);
    /// Explog: the exp2 unit's two Horner steps.
    Exp exp "round_exp" Place::In(Unit::Explog);
}

impl Point {
    /// The point of a name (`x` for [`Point::X`]).
    pub fn from_name(name: &str) -> Option<Point> {
        Point::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The points `unit` has, in its datapath's order: the front end's, its own, the
    /// output's.
    pub fn of(unit: Unit) -> Vec<Point> {
        let mut v: Vec<Point> = Point::ALL
            .into_iter()
            .filter(|p| p.place().of(unit))
            .collect();
        v.sort_by_key(|p| p.place().rank());
        v
    }
}

impl Default for RoundingPoints {
    fn default() -> Self {
        RoundingPoints::all(Rounding::HalfUp)
    }
}

/// Every point by name, in table order; a point of the explog unit only where it is not
/// half-up, so that the paper unit's files stay as they were before the explog unit.
impl Serialize for RoundingPoints {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("RoundingPoints", Point::ALL.len())?;
        for p in Point::ALL {
            let r = self.get(p);
            // The points that came with the explog unit are left out at their default.
            let newer = match p.place() {
                Place::Front | Place::Output | Place::In(Unit::Paper) => false,
                Place::In(Unit::Explog) => true,
            };
            if newer && r.is_half_up() {
                st.skip_field(p.name())?;
            } else {
                st.serialize_field(p.name(), &r)?;
            }
        }
        st.end()
    }
}

/// The points of one unit only, in its order ([`Point::of`]): what an explog set's
/// manifest writes as its `rounding`.
pub struct UnitPoints {
    pub points: RoundingPoints,
    pub unit: Unit,
}

impl Serialize for UnitPoints {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let of = Point::of(self.unit);
        let mut st = s.serialize_struct("RoundingPoints", of.len())?;
        for p in of {
            st.serialize_field(p.name(), &self.points.get(p))?;
        }
        st.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_unit_lists_its_points_in_datapath_order() {
        let names = |u| Point::of(u).iter().map(|p| p.name()).collect::<Vec<_>>();
        assert_eq!(
            names(Unit::Paper),
            ["dot", "reflect", "sqrt", "poly", "x", "t", "out"]
        );
        assert_eq!(
            names(Unit::Explog),
            ["dot", "reflect", "log", "p", "exp", "out"]
        );
    }

    #[test]
    fn names_parse_back_and_address_their_field() {
        for (i, p) in Point::ALL.into_iter().enumerate() {
            assert_eq!(Point::from_name(p.name()), Some(p));
            assert_eq!(RoundingPoints::NAMES[i], p.name());
            assert_eq!(p.param_name(), format!("round_{}", p.name()));
            let mut r = RoundingPoints::default();
            *r.at_mut(p) = Rounding::Trunc;
            // Exactly this point changed, and the JSON key of the field is the name.
            for q in Point::ALL {
                assert_eq!(r.get(q) == Rounding::Trunc, q == p, "{p:?} {q:?}");
            }
            let json = serde_json::to_value(r).unwrap();
            assert_eq!(json[p.name()], "trunc", "{p:?}");
        }
        assert_eq!(Point::from_name("bogus"), None);
    }
}
