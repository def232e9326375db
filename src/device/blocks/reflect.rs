//! The reflect step of the Phong front end: the mirror vector `R = 2 (L . N) N - L`, from the
//! dot product `ln = L . N` and the two vectors. Three multipliers, three subtractors, no
//! normalisation (for unit `N`, `L`, `R` is a unit vector). Beside it, the sign of `ln`: a
//! light behind the surface (`ln <= 0`) lights nothing, so the flag `behind` travels in the
//! stage's register and `dot_vr` gives `d = 0` for it (section 4 of docs/design.md).
//!
//! ```text
//!   ln (sQ1.fd) --*-- <<1 --(-)-- full sQ3.(fd+f_in) --[requantize `reflect`]--> R_i  sQ1.f_in
//!   N_i (vin) ----/         |
//!   L_i (vin) --<< fd ------+
//!   ln --[<= 0]--> behind (1 bit)          and in dot_vr:  d = behind ? 0 : V . R
//! ```

use crate::cost;
use crate::hw::fixed_point::{Format, Overflow, Requant, Rounding};
use crate::hw::lane::Lane;

/// The step, compiled for its formats: `R_i = 2 ln N_i - L_i`, `ln` in `d`, the vectors
/// and `R` in `vin`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reflect {
    /// Fraction bits of `ln`: `L_i` is aligned to the product `ln N_i` by this shift.
    fd: u32,
    /// The point `reflect`: from `fd + f_in` fraction bits to `vin`.
    rq: Requant,
    /// What the step was compiled for (its cost reads them).
    d: Format,
    vin: Format,
    rounding: Rounding,
    overflow: Overflow,
}

impl Reflect {
    pub fn new(d: Format, vin: Format, rounding: Rounding, overflow: Overflow) -> Reflect {
        Reflect {
            fd: d.frac_bits,
            rq: Requant::new(d.frac_bits + vin.frac_bits, vin, rounding, overflow),
            d,
            vin,
            rounding,
            overflow,
        }
    }

    /// The step's area and delay, from the formats it was compiled for ([`logic`]).
    pub fn cost(&self) -> cost::StageLogic {
        logic(self.d, self.vin, self.rounding, self.overflow)
    }

    /// The cull at the end of `dot_vr`: `d` or 0, one 2:1 mux per bit of `d`.
    pub fn cull_cost(&self) -> cost::Block {
        cost::mux(self.d.width(), 2)
    }

    /// The mirror vector, each component rounded once.
    #[inline(always)]
    pub fn eval<L: Lane>(&self, ln: L, n: &[L; 3], l: &[L; 3], ev: &mut L) -> [L; 3] {
        // frac fd + f_in
        [0, 1, 2].map(|i| self.rq.apply(((ln * n[i]) << 1) - (l[i] << self.fd), ev))
    }

    /// The light is behind the surface (or grazing it): `ln = L . N <= 0`. The sign bit and a
    /// zero test of `ln`, no arithmetic.
    #[inline(always)]
    pub fn behind<L: Lane>(ln: L) -> L::Mask {
        ln.le(L::splat(0))
    }

    /// `d` of stage `dot_vr` for a light on side `behind`: 0 (back-facing) when behind.
    #[inline(always)]
    pub fn cull<L: Lane>(behind: L::Mask, d: L) -> L {
        L::select(behind, L::splat(0), d)
    }
}

/// Width of the full-precision value, for the mantissa check and the cost model.
pub const fn full_width(d_fmt: Format, vin: Format) -> u32 {
    d_fmt.width() + vin.width() + 1
}

/// The step's area and delay (`rtl_model/brdf_reflect.v`): per component, one
/// `ln x N_i` product with `L_i` subtracted in its tree, and `reflect`.
///
/// Two segments (`CUT_REFLECT` between them): the products `ln N` beside the test
/// `ln <= 0`, then `- L` and the requantisation (L and the flag travel to the second).
fn logic(d_fmt: Format, vin: Format, rounding: Rounding, overflow: Overflow) -> cost::StageLogic {
    let fw = full_width(d_fmt, vin);
    let (prod, add) = cost::macc_split(d_fmt.into(), vin.into(), 1, fw);
    let req = cost::requantize(
        fw,
        d_fmt.frac_bits as i32,
        vin,
        rounding,
        overflow == Overflow::Saturate,
    );
    cost::StageLogic::path(vec![
        cost::Seg::new(
            prod.times(3).beside(cost::cmp_const(d_fmt.width())),
            3 * (d_fmt.width() + 2 * vin.width()),
        ),
        cost::Seg::new(add.then(req).times(3), 3 * vin.width()),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_of_a_45_degree_light_about_z() {
        // N = z, L = (1, 0, 1)/sqrt2 -> R = (-1, 0, 1)/sqrt2.
        let vin = Format::signed(1, 14);
        let d = Format::signed(1, 20);
        let c = (std::f64::consts::FRAC_1_SQRT_2 * 16384.0).round() as i64;
        let ln = (std::f64::consts::FRAC_1_SQRT_2 * (1 << 20) as f64).round() as i64;
        let mut ev = 0;
        let r = Reflect::new(d, vin, Rounding::HalfEven, Overflow::Saturate).eval(
            ln,
            &[0, 0, 1 << 14],
            &[c, 0, c],
            &mut ev,
        );
        assert_eq!(ev, 0);
        assert_eq!(r[0], -c);
        assert_eq!(r[1], 0);
        assert!((r[2] - c).abs() <= 1);
    }
}
