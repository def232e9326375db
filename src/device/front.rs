//! The front end every unit shares: the dot product(s) and, in phong, the reflection, from
//! the input vectors to `d` (the stages `dot`, or `dot_ln`, `reflect`, `dot_vr`). In phong a
//! light behind the surface (`ln <= 0`) is flagged at `reflect` and gives `d = 0` at
//! `dot_vr`: back-facing, output 0 in every unit. Each of the four stages is one
//! `device::stage::Stage` below (a unit struct named as its `StageKind`).
//!
//! ```text
//!  blinn:  N,H --[dot]--|r|--> d
//!  phong:  N,L,V --[dot_ln]--|r|--[reflect, behind = ln <= 0]--|r|--[dot_vr, behind ? 0]--|r|--> d
//! ```

use crate::Result;
use crate::cost::StageLogic;
use crate::device::blocks::dot_product::{self, DotProduct};
use crate::device::blocks::reflect;
use crate::device::config::{Config, DotForm, FrontEnd, check_mantissa};
use crate::device::datapath::{StageKind, Token, flag};
use crate::device::formats::Formats;
use crate::device::stage::{Signals, Stage};

/// The front end's blocks, compiled for the shared formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Front {
    pub dot: DotProduct,
    pub reflect: reflect::Reflect,
    /// The shared formats (its registers' widths).
    fmt: Formats,
    /// Width of the `n` port, which its registers carry.
    w_n: u32,
}

impl Front {
    pub fn new(cfg: &Config, f: &Formats, w_n: u32) -> Front {
        let (r, ovf) = (&cfg.rounding, cfg.overflow);
        Front {
            dot: DotProduct::with_form(f.vin, f.d, r.dot, ovf, cfg.dot_form),
            reflect: reflect::Reflect::new(f.d, f.vin, r.reflect, ovf),
            fmt: *f,
            w_n,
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
}

/// Blinn: `d = N . H`.
pub struct Dot;
/// Phong: `ln = L . N`.
pub struct DotLn;
/// Phong: `R = 2 ln N - L`, `behind = ln <= 0`.
pub struct Reflect;
/// Phong: `d = V . R`, 0 where the light is behind.
pub struct DotVr;

// The front end's registers (brdf_front.v): each stage's outputs, the exponent and the
// vectors a later stage reads (after `reflect`, also the flag `behind`).

impl Stage for Dot {
    const KIND: StageKind = StageKind::Dot;
    type Part = Front;
    #[inline(always)]
    fn eval<S: Signals>(f: &Front, s: &mut S, ev: &mut S::L) {
        let d = f.dot.eval(&s.vector(0), &s.vector(1), ev);
        s.set_d(d);
    }
    fn logic(f: &Front) -> StageLogic {
        f.dot.cost()
    }
    fn register_bits(f: &Front) -> u32 {
        f.fmt.d.width() + f.w_n
    }
    fn through_bits(f: &Front) -> u32 {
        f.w_n
    }
    fn fields(f: &Front) -> Vec<(&'static str, u32)> {
        vec![("d", f.fmt.d.width())]
    }
    fn values(f: &Front, t: &Token, v: &mut Vec<u64>) {
        v.push(f.fmt.d.to_bits(t.d))
    }
}

impl Stage for DotLn {
    const KIND: StageKind = StageKind::DotLn;
    type Part = Front;
    #[inline(always)]
    fn eval<S: Signals>(f: &Front, s: &mut S, ev: &mut S::L) {
        let ln = f.dot.eval(&s.vector(1), &s.vector(0), ev);
        s.set_ln(ln);
    }
    fn logic(f: &Front) -> StageLogic {
        f.dot.cost()
    }
    fn register_bits(f: &Front) -> u32 {
        f.fmt.d.width() + f.w_n + 9 * f.fmt.vin.width()
    }
    fn through_bits(f: &Front) -> u32 {
        f.w_n + 9 * f.fmt.vin.width()
    }
    fn fields(f: &Front) -> Vec<(&'static str, u32)> {
        vec![("ln", f.fmt.d.width())]
    }
    fn values(f: &Front, t: &Token, v: &mut Vec<u64>) {
        v.push(f.fmt.d.to_bits(t.ln))
    }
}

impl Stage for Reflect {
    const KIND: StageKind = StageKind::Reflect;
    type Part = Front;
    #[inline(always)]
    fn eval<S: Signals>(f: &Front, s: &mut S, ev: &mut S::L) {
        let ln = s.ln();
        let r = f.reflect.eval(ln, &s.vector(0), &s.vector(1), ev);
        s.set_mirror(r);
        s.set_flag(flag::LIGHT_BEHIND, reflect::Reflect::behind(ln));
    }
    fn logic(f: &Front) -> StageLogic {
        f.reflect.cost()
    }
    fn register_bits(f: &Front) -> u32 {
        6 * f.fmt.vin.width() + f.w_n + 1
    }
    fn through_bits(f: &Front) -> u32 {
        f.w_n + 3 * f.fmt.vin.width() + 1
    }
    fn fields(f: &Front) -> Vec<(&'static str, u32)> {
        let w = f.fmt.vin.width();
        vec![("r_x", w), ("r_y", w), ("r_z", w), ("behind", 1)]
    }
    fn values(f: &Front, t: &Token, v: &mut Vec<u64>) {
        v.extend(t.r.map(|c| f.fmt.vin.to_bits(c)));
        v.push((t.flags & flag::LIGHT_BEHIND != 0) as u64);
    }
}

impl Stage for DotVr {
    const KIND: StageKind = StageKind::DotVr;
    type Part = Front;
    #[inline(always)]
    fn eval<S: Signals>(f: &Front, s: &mut S, ev: &mut S::L) {
        let behind = s.any(flag::LIGHT_BEHIND);
        let d = f.dot.eval(&s.vector(2), &s.mirror(), ev);
        s.set_d(reflect::Reflect::cull(behind, d));
    }
    fn logic(f: &Front) -> StageLogic {
        f.dot.cost().then(f.reflect.cull_cost())
    }
    fn register_bits(f: &Front) -> u32 {
        f.fmt.d.width() + f.w_n
    }
    fn through_bits(f: &Front) -> u32 {
        f.w_n + 1
    }
    fn fields(f: &Front) -> Vec<(&'static str, u32)> {
        vec![("d", f.fmt.d.width())]
    }
    fn values(f: &Front, t: &Token, v: &mut Vec<u64>) {
        v.push(f.fmt.d.to_bits(t.d))
    }
}
