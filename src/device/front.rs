//! The front end every unit shares: the dot product(s) and, in phong, the reflection, from
//! the input vectors to `d` (the stages `dot`, or `dot_ln`, `reflect`, `dot_vr`). In phong a
//! light behind the surface (`ln <= 0`) is flagged at `reflect` and gives `d = 0` at
//! `dot_vr`: back-facing, output 0 in every unit.
//!
//! ```text
//!  blinn:  N,H --[dot]--|r|--> d
//!  phong:  N,L,V --[dot_ln]--|r|--[reflect, behind = ln <= 0]--|r|--[dot_vr, behind ? 0]--|r|--> d
//! ```

use crate::Result;
use crate::cost::StageLogic;
use crate::device::blocks::dot_product::{self, DotProduct};
use crate::device::blocks::reflect::{self, Reflect};
use crate::device::config::{Config, DotForm, FrontEnd, check_mantissa};
use crate::device::datapath::{Owner, StageKind, Token, flag};
use crate::device::formats::Formats;

/// The front end's blocks, compiled for the shared formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Front {
    pub dot: DotProduct,
    pub reflect: Reflect,
}

impl Front {
    pub fn new(cfg: &Config, f: &Formats) -> Front {
        let (r, ovf) = (&cfg.rounding, cfg.overflow);
        Front {
            dot: DotProduct::with_form(f.vin, f.d, r.dot, ovf, cfg.dot_form),
            reflect: Reflect::new(f.d, f.vin, r.reflect, ovf),
        }
    }

    /// The full-width sums of the front end fit the f64 mantissa.
    pub fn check_intermediates(model: FrontEnd, form: DotForm, f: &Formats) -> Result<()> {
        check_mantissa("dot-product sum", dot_product::form_width(f.vin, form))?;
        if model == FrontEnd::Phong {
            check_mantissa("reflect 2 (L.N) N - L", reflect::full_width(f.d, f.vin))?;
        }
        Ok(())
    }

    /// Whether `kind` is a stage of the front end.
    pub const fn owns(kind: StageKind) -> bool {
        matches!(kind.owner(), Owner::Front)
    }

    /// Front-end stage `kind` on token `o` (see `Design::run_stage`).
    #[inline(always)]
    pub fn run_stage(&self, kind: StageKind, o: &mut Token, ev: &mut i64) {
        let v = &o.input.v;
        match kind {
            StageKind::Dot => o.d = self.dot.eval(&v[0], &v[1], ev),
            StageKind::DotLn => o.ln = self.dot.eval(&v[1], &v[0], ev),
            StageKind::Reflect => {
                o.r = self.reflect.eval(o.ln, &v[0], &v[1], ev);
                o.flags |= flag::one(Reflect::behind(o.ln), flag::LIGHT_BEHIND);
            }
            StageKind::DotVr => {
                let behind = o.flags & flag::LIGHT_BEHIND != 0;
                o.d = Reflect::cull(behind, self.dot.eval(&v[2], &o.r, ev));
            }
            k => unreachable!("stage {} is not the front end's", k.name()),
        }
    }

    /// The stage's logic as cost segments (`cost::cuts`).
    pub fn logic(&self, kind: StageKind) -> StageLogic {
        match kind {
            StageKind::Reflect => self.reflect.cost(),
            StageKind::DotVr => self.dot.cost().then(self.reflect.cull_cost()),
            _ => self.dot.cost(),
        }
    }

    /// Bits of the register that ends the stage beside its valid bit (brdf_front.v): the
    /// stage's outputs, the exponent and the vectors a later stage reads (after `reflect`,
    /// also the flag `behind`).
    pub fn register_bits(kind: StageKind, f: &Formats, w_n: u32) -> u32 {
        let (w_in, w_d) = (f.vin.width(), f.d.width());
        match kind {
            StageKind::DotLn => w_d + w_n + 9 * w_in,
            StageKind::Reflect => 6 * w_in + w_n + 1,
            _ => w_d + w_n,
        }
    }

    /// The fields that pass through the stage untouched (the exponent, the vectors a later
    /// stage reads, the flag `behind` from `reflect`'s start to `dot_vr`'s end).
    pub fn through_bits(kind: StageKind, f: &Formats, w_n: u32) -> u32 {
        let w_in = f.vin.width();
        match kind {
            StageKind::DotLn => w_n + 9 * w_in,
            StageKind::Reflect => w_n + 3 * w_in + 1,
            StageKind::DotVr => w_n + 1,
            _ => w_n,
        }
    }

    /// The data fields of the stage's register, with their widths (the VCD's names).
    pub fn fields(kind: StageKind, f: &Formats) -> Vec<(&'static str, u32)> {
        match kind {
            StageKind::DotLn => vec![("ln", f.d.width())],
            StageKind::Reflect => vec![
                ("r_x", f.vin.width()),
                ("r_y", f.vin.width()),
                ("r_z", f.vin.width()),
                ("behind", 1),
            ],
            _ => vec![("d", f.d.width())],
        }
    }

    /// The values of [`Front::fields`] in token `t`, as bits.
    pub fn values(kind: StageKind, f: &Formats, t: &Token, v: &mut Vec<u64>) {
        match kind {
            StageKind::DotLn => v.push(f.d.to_bits(t.ln)),
            StageKind::Reflect => {
                v.extend(t.r.map(|c| f.vin.to_bits(c)));
                v.push((t.flags & flag::LIGHT_BEHIND != 0) as u64);
            }
            _ => v.push(f.d.to_bits(t.d)),
        }
    }
}
