//! The explog unit's section of the configuration: its default input width per front end
//! ([`explog_w_in`]) and the checks
//! `Config::check` runs for `unit = explog`: the table and fraction limits, and the paper
//! unit's settings it has no use for, rejected by name rather than ignored. Its five
//! settings and their defaults are the `explog { .. }` section of the settings table
//! (`settings.rs`), which also makes [`ExplogWidths`](super::ExplogWidths).

use super::{ArgMode, Config, FrontEnd, Micro, Param, SEGMENTS_MAX, Unit, W_MAX, W_MIN};
use crate::device::coeffs::Source;
use crate::{Error, Result};

/// The explog unit's default input width, per front end (`w_d` is one more), chosen by the
/// certified bound (docs/design.md section 8c; `chebrdf verify --certify`): at n = 1000 an
/// error `e` of the cosine moves the output by up to `n e`, and the front end's proven `e`
/// is `sqrt3 q` in Blinn but about `6 q` in Phong (its reflect step multiplies the normal's
/// rounding by up to 4), for `q` the input LSB. Blinn needs 23 bits, Phong 24, for a
/// certified bound within 1 LSB at 8 bits over every n in 1..=1000.
pub const fn explog_w_in(model: FrontEnd) -> u32 {
    match model {
        FrontEnd::Blinn => 23,
        FrontEnd::Phong => 24,
    }
}

impl Config {
    /// The first key of another unit than `self.unit` that is set, if any, and its unit.
    pub(super) fn foreign_key(&self) -> Option<(&'static str, Unit)> {
        Param::TABLE.into_iter().find_map(|p| match p.unit() {
            Some(u) if u != self.unit && p.is_given(self) => Some((p.name(), u)),
            _ => None,
        })
    }

    /// The explog unit's limits: its own widths, and the paper unit's settings it has no
    /// use for rejected by name rather than ignored.
    pub(super) fn check_explog(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Config(m));
        if let Some((k, u)) = self.foreign_key() {
            return bad(format!(
                "{k} is a width of the {u} unit; the explog unit takes log_frac, p_frac and exp_frac"
            ));
        }
        if self.arg != ArgMode::Angle {
            return bad(format!(
                "arg = {} is a mode of the paper unit; the explog unit forms its own argument (leave arg out)",
                self.arg
            ));
        }
        if self.micro != Micro::Parallel {
            return bad(
                "micro = shared is a variant of the paper unit's Horner stages; the explog unit is built parallel only".into(),
            );
        }
        if self.coef != Source::ChebC1 {
            return bad(format!(
                "coef = {} selects the paper unit's per-n coefficients; the explog unit fits its own segment tables",
                self.coef
            ));
        }
        let e = self.explog_widths();
        let fd = self.widths().w_d - 2;
        for (k, v, lo, hi) in [
            ("log_segments", e.log_segments, 1, SEGMENTS_MAX),
            ("exp_segments", e.exp_segments, 1, SEGMENTS_MAX),
        ] {
            if !(lo..=hi).contains(&v) || !v.is_power_of_two() {
                return bad(format!("{k} = {v} must be a power of two in {lo}..={hi}"));
            }
        }
        let log_bits = e.log_segments.trailing_zeros();
        if log_bits >= fd {
            return bad(format!(
                "log_segments = {} needs more than the {fd} fraction bits of d (w_d = {}): fewer segments or a wider w_d",
                e.log_segments,
                fd + 2
            ));
        }
        for (k, v) in [
            ("log_frac", e.log_frac),
            ("p_frac", e.p_frac),
            ("exp_frac", e.exp_frac),
        ] {
            if !(W_MIN..=W_MAX).contains(&v) {
                return bad(format!(
                    "{k} = {v} is outside the accepted range {W_MIN}..={W_MAX}"
                ));
            }
        }
        if e.exp_segments.trailing_zeros() >= e.p_frac {
            return bad(format!(
                "exp_segments = {} needs more than the p_frac = {} fraction bits of P: fewer segments or a larger p_frac",
                e.exp_segments, e.p_frac
            ));
        }
        Ok(())
    }
}

impl Config {
    /// This configuration as the explog unit's keys ([`ExplogKeys`](super::ExplogKeys)).
    pub fn explog_keys(&self) -> super::ExplogKeys<'_> {
        super::ExplogKeys(self)
    }
}
