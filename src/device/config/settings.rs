//! The settings of a configuration, written once: the table of `with_settings!` below gives
//! each setting's field of [`Config`] (its JSON key and `--config` key), its type and
//! default, the [`Param`] that names it (`sweep --param`, the report's width sweep), how a
//! value is parsed and which values it accepts, which unit has it, whether the file leaves
//! it out at its default, its command-line flag (help line, place in `--help`, the type the
//! flag parses) and where the configuration's one-line descriptions name it. From the table
//! come the struct, its `Default`, its JSON writer, an explog set's view of it
//! ([`ExplogKeys`]), the parameter enum and its parsing, the lines of `device/describe.rs`
//! and the clap flags ([`ConfigFlags`], which the binary's `ConfigArgs` flattens); the
//! rounding points have a table of their own (`rounding.rs`). The explog unit's settings
//! are a section of the table, `explog { .. }`: what they share (an `Option<u32>`, `None`
//! by default, the explog unit's, left out of the JSON while `None`, the help line's
//! `Explog: ` prefix and its `[default: N]`) is said once, each row gives only its name,
//! kind, default and places, and the unit's widths after defaults ([`ExplogWidths`],
//! `Config::explog_widths`) come from the same rows, so a default and its help line cannot
//! drift apart.
//!
//! ```text
//!   with_settings! { WIn w_in: Option<u32> = None; width; shared; flag 8 "..": u32; line 9 9 key }
//!       '--> settings!: Config { w_in, .. }, Default, Serialize (the JSON key "w_in")
//!                       Param::WIn, "w_in", is_int, accepted 4..=26, apply("14"), set_int(14)
//!                       which unit has it: explog_key, ExplogKeys; line_places, value_text
//!                       ConfigFlags { w_in: Option<u32> } (clap) as `--w-in`, 9th in --help
//! ```
//!
//! `--help` and the lines keep orders of their own (the flags' and the lines' places), so
//! that the table's order stays the JSON's. Adding a setting: a row here (an explog one in
//! its section; a third unit's settings, a section of their own beside it), its use and,
//! to sweep it, its place in [`crate::device::param::Param::ALL`]'s order (a test checks it).

use super::{ArgMode, DotForm, FrontEnd, Micro, Place, RoundingPoints, Unit, UnitPoints};
use crate::device::coeffs::Source;
use crate::hw::fixed_point::{Overflow, Rounding};
use serde::ser::{SerializeStruct, Serializer};
use serde::{Deserialize, Serialize};
use std::ops::RangeInclusive;

/// The table. A row: the parameter's variant, the field and its type and default, how a
/// value is read (`kind`), which unit has it (`shared`, `paper`, `explog`), and, after
/// `skip`, the test that leaves the key out of the JSON.
///
/// Kinds: `width` (`Option<u32>` in `W_MIN..=W_MAX`, `None` the unit's default), `segments`
/// (`Option<u32>` up to `SEGMENTS_MAX`), `count(LO, HI)` (`u32`), `mode` (`FromStr`),
/// `option` (`Option<T>` of a `FromStr`), `number` (`f64`), `clock` (`Option<f64>` or
/// `none`), `points` (every rounding point at once), `list` (the exponent set, which
/// `--n-set` sets and no parameter names).
macro_rules! settings {
    ($(
        $(#[doc = $doc:expr])*
        $v:ident $f:ident : $ty:ty = $default:expr; $kind:ident $(($($ka:expr),*))?; $place:ident
        $(; skip $skip:path)?
        ; flag $order:literal $help:tt $({ $($attr:tt)* })? : $fty:ty
        ; line $every:literal $short:literal $style:ident,
    )+) => {
        /// The configuration as the user gives it. `None` widths take the mode's default.
        #[derive(Clone, Debug, PartialEq, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct Config {
            $( $(#[doc = $doc])* pub $f: $ty, )+
        }

        impl Default for Config {
            fn default() -> Self {
                Config { $($f: $default),+ }
            }
        }

        /// Every key in the order of the table; a key whose `skip` test holds is left out.
        impl Serialize for Config {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let mut st = s.serialize_struct("Config", settings!(@count $($f)+))?;
                $( settings!(@write st, stringify!($f), &self.$f $(, $skip)?); )+
                st.end()
            }
        }

        /// An explog configuration as the explog unit's own keys (what an explog vector
        /// set's manifest writes as its `config`): the shared settings, the explog unit's
        /// rounding points, its widths after defaults, none of the paper unit's. Read back
        /// as a [`Config`], it is the same configuration (the widths then given).
        pub struct ExplogKeys<'a>(pub &'a Config);

        impl Serialize for ExplogKeys<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let (c, e) = (self.0, self.0.explog_widths());
                let mut st = s.serialize_struct("Config", settings!(@count $($f)+))?;
                $( settings!(@explog $place $kind, st, c, e, $f $(, $skip)?); )+
                st.end()
            }
        }

        /// The table's command-line flags (its `flag` column): one `Option` per setting,
        /// in `--help` at the row's place, with the row's help line and the type it
        /// parses. The binary's `ConfigArgs` (`cli/config_flags.rs`) flattens it beside
        /// `--config` and `--round-at`.
        #[derive(Clone, Debug, Default, clap::Args)]
        pub struct ConfigFlags {
            $(
                #[arg(long, display_order = $order, help = $help $(, $($attr)*)?)]
                pub $f: Option<$fty>,
            )+
        }

        impl ConfigFlags {
            /// Every flag given, set over `c` by its kind (`--n-set` aside: the binary
            /// reads its `auto` from the inputs).
            pub fn set_over(&self, c: &mut Config) {
                $( settings!(@flag $kind, c.$f, self.$f); )+
            }
        }

        /// A named setting of [`Config`].
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Param {
            $( $(#[doc = $doc])* $v, )+
            /// One requantisation point (`round_<point>`).
            Round(super::Point),
        }

        impl Param {
            /// The name, in snake_case (the key of the JSON configuration where there is one).
            pub fn name(self) -> &'static str {
                match self {
                    $( Param::$v => stringify!($f), )+
                    Param::Round(p) => p.param_name(),
                }
            }

            /// The one unit that has the setting (`None`: both).
            pub fn unit(self) -> Option<Unit> {
                match self {
                    $( Param::$v => settings!(@unit $place), )+
                    Param::Round(p) => match p.place() {
                        Place::In(u) => Some(u),
                        Place::Front | Place::Output => None,
                    },
                }
            }

            /// Whether the value is an integer (so that a sweep may give a range).
            pub fn is_int(self) -> bool {
                self.accepted().is_some()
            }

            /// The values [`Config::check`] accepts for an integer parameter on its own
            /// (`None` for the others). A value outside can never make a valid
            /// configuration, so `sweep --param` refuses a range that leaves it before
            /// building anything; a value inside may still be invalid with the others (w_d
            /// too wide for w_x, segments not a power of two), which the sweep finds point
            /// by point.
            pub fn accepted(self) -> Option<RangeInclusive<u32>> {
                match self {
                    $( Param::$v => settings!(@accepted $kind $(($($ka),*))?), )+
                    Param::Round(_) => None,
                }
            }

            /// Whether the setting is given in `c` rather than left to the unit's default
            /// (only the optional widths can be left so).
            pub fn is_given(self, c: &Config) -> bool {
                match self {
                    $( Param::$v => settings!(@given $kind, c.$f), )+
                    Param::Round(_) => false,
                }
            }

            /// Sets this parameter of `c` to `value`, parsed as the parameter's type; the
            /// message says why a value is not one.
            pub fn apply(self, c: &mut Config, value: &str) -> Result<(), String> {
                match self {
                    $( Param::$v => settings!(@apply $kind, self, c, c.$f, value), )+
                    Param::Round(p) => *c.rounding.at_mut(p) = value.parse::<Rounding>()?,
                }
                Ok(())
            }

            /// Sets an integer parameter of `c` to `v` (an error for the others).
            pub fn set_int(self, c: &mut Config, v: u32) -> Result<(), String> {
                match self {
                    $( Param::$v => settings!(@set_int $kind, self, c.$f, v), )+
                    Param::Round(_) => return Err(format!("`{}` is not an integer parameter", self.name())),
                }
                Ok(())
            }

            /// Where the configuration's lines (`device/describe.rs`) name the setting: its
            /// place in the line of every setting (params.vh's head) and in the short line
            /// of the reports (0: not named there), and whether the short line gives the
            /// value bare (`blinn`) rather than as `name=value`.
            pub fn line_places(self) -> (u32, u32, bool) {
                match self {
                    $( Param::$v => ($every, $short, settings!(@bare $style)), )+
                    Param::Round(_) => (0, 0, false),
                }
            }

            /// Whether the lines leave the setting out of `c`: where its `skip` test holds
            /// (the paper unit's name, the product form, a full-range set), a width aside.
            pub fn left_out(self, c: &Config) -> bool {
                match self {
                    $( Param::$v => settings!(@left_out $kind, c.$f $(, $skip)?), )+
                    Param::Round(_) => false,
                }
            }

            /// The setting's value in `c` as the lines write it: a width after its default,
            /// the exponent set as `8,32,..`, the rounding points as `dot=.. out=..` (the
            /// unit's points in their order).
            pub fn value_text(self, c: &Config) -> String {
                match self {
                    $( Param::$v => settings!(@text $kind $place, c, $f), )+
                    Param::Round(p) => c.rounding.get(p).to_string(),
                }
            }

            /// Every setting, in the order of the table (that of the JSON keys).
            pub const TABLE: [Param; settings!(@count $($f)+)] = [$(Param::$v),+];
        }
    };

    (@count $($f:ident)+) => { 0 $(+ settings!(@one $f))+ };

    (@flag mode, $c:expr, $flag:expr) => { if let Some(v) = $flag { $c = v; } };
    (@flag count, $c:expr, $flag:expr) => { if let Some(v) = $flag { $c = v; } };
    (@flag number, $c:expr, $flag:expr) => { if let Some(v) = $flag { $c = v; } };
    (@flag points, $c:expr, $flag:expr) => {
        if let Some(r) = $flag { $c = RoundingPoints::all(r); }
    };
    (@flag list, $c:expr, $flag:expr) => {};
    // width, segments, clock, option: an `Option` set where the flag is given.
    (@flag $kind:ident, $c:expr, $flag:expr) => { if $flag.is_some() { $c = $flag; } };
    (@one $f:ident) => { 1 };

    (@write $st:ident, $k:expr, $v:expr) => { $st.serialize_field($k, $v)?; };
    (@write $st:ident, $k:expr, $v:expr, $skip:path) => {
        if $skip($v) { $st.skip_field($k)?; } else { $st.serialize_field($k, $v)?; }
    };

    (@explog paper $kind:ident, $st:ident, $c:ident, $e:ident, $f:ident $(, $skip:path)?) => {};
    (@explog explog $kind:ident, $st:ident, $c:ident, $e:ident, $f:ident $(, $skip:path)?) => {
        $st.serialize_field(stringify!($f), &$e.$f)?;
    };
    (@explog shared points, $st:ident, $c:ident, $e:ident, $f:ident $(, $skip:path)?) => {
        $st.serialize_field(stringify!($f), &UnitPoints { points: $c.$f, unit: Unit::Explog })?;
    };
    (@explog shared $kind:ident, $st:ident, $c:ident, $e:ident, $f:ident $(, $skip:path)?) => {
        settings!(@write $st, stringify!($f), &$c.$f $(, $skip)?);
    };

    (@bare bare) => { true };
    (@bare key) => { false };

    // A width the JSON leaves out is the unit's default: the lines name it all the same.
    (@left_out width, $x:expr $(, $skip:path)?) => { false };
    (@left_out segments, $x:expr $(, $skip:path)?) => { false };
    (@left_out $kind:ident, $x:expr) => { false };
    (@left_out $kind:ident, $x:expr, $skip:path) => { $skip(&$x) };

    (@text width explog, $c:ident, $f:ident) => { $c.explog_widths().$f.to_string() };
    (@text segments $place:ident, $c:ident, $f:ident) => { $c.explog_widths().$f.to_string() };
    (@text width $place:ident, $c:ident, $f:ident) => { $c.widths().$f.to_string() };
    (@text list $place:ident, $c:ident, $f:ident) => {
        $c.$f.as_ref().map_or(String::new(), |set| {
            set.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(",")
        })
    };
    (@text points $place:ident, $c:ident, $f:ident) => {{
        let points: Vec<String> = super::Point::of($c.unit)
            .into_iter()
            .map(|p| format!("{}={}", p.name(), $c.$f.get(p)))
            .collect();
        points.join(" ")
    }};
    (@text clock $place:ident, $c:ident, $f:ident) => {
        $c.$f.map_or("none".to_string(), |v| v.to_string())
    };
    (@text option $place:ident, $c:ident, $f:ident) => {
        $c.$f.map_or("none".to_string(), |v| v.to_string())
    };
    (@text $kind:ident $place:ident, $c:ident, $f:ident) => { $c.$f.to_string() };

    (@unit shared) => { None };
    (@unit paper) => { Some(Unit::Paper) };
    (@unit explog) => { Some(Unit::Explog) };

    (@accepted width) => { Some(super::W_MIN..=super::W_MAX) };
    (@accepted segments) => { Some(1..=super::SEGMENTS_MAX) };
    (@accepted count($lo:expr, $hi:expr)) => { Some($lo..=$hi) };
    (@accepted $kind:ident) => { None };

    (@given width, $x:expr) => { $x.is_some() };
    (@given segments, $x:expr) => { $x.is_some() };
    (@given $kind:ident, $x:expr) => { false };

    (@apply mode, $p:ident, $c:ident, $x:expr, $val:ident) => { $x = parse($val)? };
    (@apply option, $p:ident, $c:ident, $x:expr, $val:ident) => { $x = Some(parse($val)?) };
    (@apply number, $p:ident, $c:ident, $x:expr, $val:ident) => {
        $x = $val.parse::<f64>().map_err(|_| format!("`{}` is not a number", $val))?
    };
    (@apply clock, $p:ident, $c:ident, $x:expr, $val:ident) => {
        $x = match $val {
            "none" => None,
            v => Some(v.parse::<f64>().map_err(|_| format!("`{v}` is not a number (MHz) or `none`"))?),
        }
    };
    (@apply points, $p:ident, $c:ident, $x:expr, $val:ident) => {
        $x = RoundingPoints::all($val.parse::<Rounding>()?)
    };
    (@apply list, $p:ident, $c:ident, $x:expr, $val:ident) => {
        $x = Some(super::parse_n_set($val)?)
    };
    (@apply $kind:ident, $p:ident, $c:ident, $x:expr, $val:ident) => {{
        let v = $val.parse::<u32>().map_err(|_| format!("`{}` is not an integer", $val))?;
        return $p.set_int($c, v);
    }};

    (@set_int width, $p:ident, $x:expr, $v:ident) => { $x = Some($v) };
    (@set_int segments, $p:ident, $x:expr, $v:ident) => { $x = Some($v) };
    (@set_int count, $p:ident, $x:expr, $v:ident) => { $x = $v };
    (@set_int $kind:ident, $p:ident, $x:expr, $v:ident) => {
        return Err(format!("`{}` is not an integer parameter", $p.name()))
    };
}

/// A value of a `FromStr` type, its error as the message.
fn parse<T: std::str::FromStr>(value: &str) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    value.parse::<T>().map_err(|e| e.to_string())
}

/// The table's rows, handed to `$cb` (`settings!`, which makes everything above from them,
/// the clap flags included, so that the row grammar is matched in one place). A row: the [`Param`] variant, the field, its type and default,
/// its kind, its unit, the JSON skip test, and its flag: the place in `--help` (20 is
/// `--round-at`'s, the table of points'), the help line, clap's extra attributes, the type
/// the flag parses.
// rustfmt re-indents the help strings' backslash continuations inside this body differently
// on every run (it never settles, so `cargo fmt --check` fails after `cargo fmt`): the
// table is laid out by hand.
#[rustfmt::skip]
macro_rules! with_settings {
    ($cb:ident) => {
        with_settings! { @sections $cb
        [
            /// The unit (`paper` unless set; not written when it is the paper's, so that the paper
            /// unit's files stay as they were).
            Unit unit: Unit = Unit::Paper; mode; shared; skip Unit::is_paper
                ; flag 1 "Unit: paper (the quadratic in the angle from a ROM word per n, the \
            default) or explog (exp2(n log2 c) from two segment tables; meets 1 LSB at 8 \
            bits)" : $crate::device::config::Unit
                ; line 1 1 bare,
            Model model: FrontEnd = FrontEnd::Blinn; mode; shared
                ; flag 2 "Front end: blinn (N.H) or phong (V.R; 0 when the light is behind the \
            surface, L.N <= 0)" : $crate::device::config::FrontEnd
                ; line 2 2 bare,
            Arg arg: ArgMode = ArgMode::Angle; mode; paper
                ; flag 3 "Argument: angle (x = arccos d, the paper), cosine (t = 1 - d), core (x \
            is an input)" : $crate::device::config::ArgMode
                ; line 4 4 bare,
            Coef coef: Source = Source::ChebC1; mode; paper
                ; flag 4 "Coefficient source: cheb, cheb-c1 (C = 1, the default) or law"
                    : $crate::device::coeffs::Source
                ; line 5 5 key,
            Micro micro: Micro = Micro::Parallel; mode; paper
                ; flag 5 "Micro-architecture: parallel (two multipliers) or shared (one, interval \
            2)" : $crate::device::config::Micro
                ; line 6 6 bare,
            NMax n_max: u32 = 1000; count(1, super::N_MAX_LIMIT); shared
                ; flag 6 "Largest exponent in the ROM" : u32
                ; line 7 7 key,
            /// The exponents the coefficient ROM holds (`--n-set`), in the order of their material
            /// index (the `in_exp` port then carries the index, ceil(log2 k) bits, at least 1);
            /// `None` is the full range `1..=n_max`, addressed by `n` (not written then, so that
            /// the files of a full-range configuration stay as they were).
            NSet n_set: Option<Vec<u32>> = None; list; paper; skip Option::is_none
                ; flag 7 "The exponents the ROM holds, N[,N...] (distinct, each in 1..=n_max): \
            word i holds the i-th, and the in_exp port carries that material index \
            (ceil(log2 k) bits, at least 1; an index >= k gives 0, counted as n out of \
            range). `auto`: the distinct n of --inputs, in increasing order (an error \
            without --inputs). Paper unit only" { value_name = "N,N,...|auto" } : String
                ; line 21 8 key,
            /// Vector component width (sQ1.(w_in-2): +1.0 is representable).
            WIn w_in: Option<u32> = None; width; shared
                ; flag 8 "Vector component width, sQ1.(w_in-2) [default: 20; explog 23 blinn, 24 \
            phong: the certified defaults]" : u32
                ; line 9 9 key,
            /// Dot-product result width (sQ1.(w_d-2)).
            WD w_d: Option<u32> = None; width; shared
                ; flag 9 "Dot-product width, sQ1.(w_d-2) [default: 24; explog w_in + 1]" : u32
                ; line 10 10 key,
            /// Argument width (angle, core: uQ1.(w_x-1) radians; cosine: uQ0.w_x).
            WX w_x: Option<u32> = None; width; paper
                ; flag 10 "Argument width [default: 16; 22 in cosine mode]" : u32
                ; line 11 11 key,
            /// Coefficient width (A, B and C words of the ROM).
            WCoef w_coef: Option<u32> = None; width; paper
                ; flag 11 "Coefficient width in the ROM [default: 16]" : u32
                ; line 12 12 key,
            /// Output width (UNORM: code / (2^w_out - 1)).
            WOut w_out: u32 = 8; count(1, super::W_OUT_MAX); shared
                ; flag 12 "Output width (UNORM code) [default: 8]" : u32
                ; line 18 18 key,
            /// Relative tolerance that sets the interval end b(n).
            Tol tol: f64 = 0.02; number; paper
                ; flag 13 "Relative tolerance that defines the interval end b(n) [default: 0.02]"
                    { allow_negative_numbers = true } : f64
                ; line 8 0 key,
            /// Every requantisation point at once (the JSON key: each point's mode).
            Rounding rounding: RoundingPoints = RoundingPoints::default(); points; shared
                ; flag 14 "Rounding mode of every requantisation point: trunc, half-up, half-even"
                    : $crate::hw::fixed_point::Rounding
                ; line 20 0 key,
            Overflow overflow: Overflow = Overflow::Saturate; mode; shared
                ; flag 21 "Overflow mode of every requantisation point: saturate or wrap (events \
            are counted)" : $crate::hw::fixed_point::Overflow
                ; line 19 19 key,
            /// How the blinn dot product is formed: product (the paper's) or distance (1 - |N -
            /// H|^2 / 2, the explog unit's blinn front end only, Config::check; docs/design.md 8e).
            DotForm dot_form: DotForm = DotForm::Product; mode; shared; skip DotForm::is_product
                ; flag 22 "Explog, blinn: how the dot product is formed: product (N.H) or distance \
            (1 - |N - H|^2 / 2: the inputs' rounding no longer counts n times at the \
            highlight's peak, so a narrower w_in certifies; docs/design.md section 8e) \
            [default: product]" : $crate::device::config::DotForm
                ; line 3 3 key,
        ]
        // The explog unit's section (see the arm below): a row gives the parameter, the
        // field, its kind and default (the help's `[default: N]` written from it), its
        // place in `--help`, its help line and its places in the lines.
        explog {
            LogSegments log_segments: segments = 32; 15 "segments of the log2 table, a power of two"; 13 13,
            LogFrac log_frac: width = 23; 16 "fraction bits of L = log2 c"; 14 14, // the table's grid: 2 more
            PFrac p_frac: width = 15; 17 "fraction bits of P = n L"; 15 15, // the exp2 unit's argument
            ExpSegments exp_segments: segments = 16; 18 "segments of the exp2 table, a power of two"; 16 16,
            ExpFrac exp_frac: width = 15; 19 "fraction bits of 2^f"; 17 17, // the table's grid: 2 more
        }
        [
            /// The clock (MHz) the pipeline is cut for (`cost::cuts`); none: one register per
            /// stage.
            TargetMhz target_mhz: Option<f64> = None; clock; shared; skip Option::is_none
                ; flag 23 "Pipeline to this clock (MHz): every block whose estimated path is \
            longer than a period on the part is cut into clocked sub-stages (the latency \
            grows, the interval does not) [default: one register per stage]"
                    { value_name = "MHZ" } : f64
                ; line 0 0 key,
            /// The part the design is costed and cut for; none: the HX8K.
            Part part: Option<$crate::cost::Part> = None; option; shared; skip Option::is_none
                ; flag 24 "The part the design is costed, timed (and --target-mhz met) on: hx8k \
            (iCE40 ct256, no DSPs, the default), up5k (iCE40 sg48: multipliers in its \
            eight SB_MAC16, `synth -dsp`) or ecp5 (LFE5U-25F, MULT18X18D: resource counts \
            only, no Fmax model, no place and route: nextpnr-ecp5 is not installed)"
                    : $crate::cost::Part
                ; line 0 0 key,
        ]
        }
    };

    // The explog unit's section: what its rows share is said here once (an `Option<u32>`,
    // `None` its default; the explog unit's; left out of the JSON while `None`; the help
    // line's `Explog: ` and `[default: N]`; named `key=value`), and its widths after
    // defaults, [`ExplogWidths`], come from the same rows.
    (@sections $cb:ident [$($before:tt)*] explog {
        $($v:ident $f:ident : $kind:ident = $default:literal; $order:literal $help:literal;
          $every:literal $short:literal),+ $(,)?
    } [$($after:tt)*]) => {
        $cb! {
            $($before)*
            $(
                #[doc = concat!("Explog: ", $help, " (`None`: ", $default, ").")]
                $v $f: Option<u32> = None; $kind; explog; skip Option::is_none
                ; flag $order (concat!("Explog: ", $help, " [default: ", $default, "]")) : u32
                ; line $every $short key,
            )+
            $($after)*
        }

        /// The explog unit's own widths, after defaults (`Config::explog_widths`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
        pub struct ExplogWidths {
            $( #[doc = concat!("The ", $help, ".")] pub $f: u32, )+
        }

        impl Config {
            /// The explog widths after defaults (meaningful only for `unit = explog`).
            pub fn explog_widths(&self) -> ExplogWidths {
                ExplogWidths { $($f: self.$f.unwrap_or($default)),+ }
            }
        }
    };
}

with_settings!(settings);
