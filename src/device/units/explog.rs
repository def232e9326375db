//! The explog unit (`../shared/SPEC.md` section 10): `c^n = 2^(n log2 c)` from the front
//! end's `d`, a log2 unit, a multiplier by n and an exp2 unit, each table independent of n.
//!
//! ```text
//!   d --[log_norm]--|r|--[log_t]--|r|--[log_l]--|r|--[mul_n]--|r|--[exp_t]--|r|--[exp_y, clamp]--|r|--> out
//!       c = m 2^-k       t            L = l - k      P = n L      split P, t     2^f >> I
//! ```

use crate::Result;
use crate::cost::StageLogic;
use crate::device::blocks::clamp::{self, clamp};
use crate::device::blocks::exp2_unit::Exp2Unit;
use crate::device::blocks::log2_unit::Log2Unit;
use crate::device::blocks::mul_n::{MulN, MulNFormats};
use crate::device::blocks::seg_table::SegLayout;
use crate::device::config::{Config, ExplogWidths, Widths, bits_for, check_mantissa};
use crate::device::datapath::{StageKind, Token, flag};
use crate::hw::fixed_point::Format;
use serde::Serialize;

/// The explog unit's signals beyond the front end's `vin`, `d` (docs/design.md, "The
/// explog unit"): derived once in `Explog::new` from the widths and the two tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ExplogFormats {
    /// `c`: `d` clamped to `(0, 1]`, and the normalised `m` in `[1, 2)`.
    pub c: Format,
    /// The normalising shift `k` (`c = m 2^-k`).
    pub k: Format,
    /// The log table's Horner variable `r`, the low bits of `m`.
    pub r_log: Format,
    /// The log2 table: its word layout and its steps `t`, `l`.
    pub log: SegLayout,
    /// `L = log2 c`.
    pub l: Format,
    /// `P = n L`, clamped at `-(i_max + 1)`.
    pub p: Format,
    /// The exp table's Horner variable `r`, the low bits of `P`.
    pub r_exp: Format,
    /// The exp2 table: its word layout and its steps `t`, `2^f`.
    pub exp: SegLayout,
    /// The integer part `I` of `-P`.
    pub i: Format,
    /// The shifted, rounded value before the clamp (`w_out` fraction bits).
    pub y: Format,
    /// The output code.
    pub out: Format,
}

/// The explog unit's own blocks and formats.
#[derive(Clone, Debug)]
pub struct Explog {
    pub w: ExplogWidths,
    pub fmt: ExplogFormats,
    pub log: Log2Unit,
    pub mul: MulN,
    pub exp: Exp2Unit,
    /// Width of the `n` port.
    w_n: u32,
}

impl Explog {
    /// Builds the two tables, derives the formats and compiles the blocks.
    pub fn new(cfg: &Config, w: &Widths) -> Result<Explog> {
        let ew = cfg.explog_widths();
        let (r, ovf) = (&cfg.rounding, cfg.overflow);
        let fd = w.w_d - 2;
        let log_bits = ew.log_segments.trailing_zeros();
        let exp_bits = ew.exp_segments.trailing_zeros();
        let log = Log2Unit::new(fd, log_bits, ew.log_frac, r.log, ovf)?;
        let y = Format::signed(1, w.w_out);
        let exp = Exp2Unit::new(ew.p_frac, exp_bits, ew.exp_frac, y, r.exp, r.out, ovf)?;
        let l = Log2Unit::l_format(fd, ew.log_frac);
        let p = Exp2Unit::p_format(w.w_out, ew.p_frac);
        let mul = MulN::new(
            MulNFormats { l, w_n: w.w_n, p },
            exp.i_max,
            cfg.n_max,
            r.p,
            ovf,
        );
        let fmt = ExplogFormats {
            c: Format::unsigned(1, fd),
            k: Format::unsigned(bits_for(fd as u64), 0),
            r_log: Format::unsigned(0, fd - log_bits),
            log: log.table.layout,
            l,
            p,
            r_exp: Format::unsigned(0, ew.p_frac - exp_bits),
            exp: exp.table.layout,
            i: Format::unsigned(bits_for(exp.i_max as u64 + 1), 0),
            y,
            out: Format::unsigned(0, w.w_out),
        };
        // The widest full-width sums: the Horner steps and the product n L.
        for (name, t) in [("log2", &fmt.log), ("exp2", &fmt.exp)] {
            check_mantissa(&format!("{name} Horner t r"), t.t.width() + t.fr + 1)?;
            check_mantissa(&format!("{name} Horner a r"), t.w_a + t.fr + 1)?;
        }
        check_mantissa("n L", l.width() + w.w_n)?;
        check_mantissa("2^f << (i_max - I)", fmt.exp.y.width() + exp.i_max)?;
        Ok(Explog {
            w: ew,
            fmt,
            log,
            mul,
            exp,
            w_n: w.w_n,
        })
    }

    /// One of the unit's stages on token `o` (see `Design::run_stage`).
    #[inline(always)]
    pub fn run_stage(&self, kind: StageKind, o: &mut Token, ev: &mut i64) {
        match kind {
            StageKind::LogNorm => {
                let n = self.log.norm(o.d);
                o.flags |= flag::one(n.back, flag::BACK) | flag::one(n.clamped, flag::D_CLAMPED);
                o.xl.norm = n;
            }
            StageKind::LogT => o.xl.lt = self.log.step1(&o.xl.norm, ev),
            StageKind::LogL => {
                let n = &o.xl.norm;
                o.xl.l = self.log.step2(o.xl.lt, n.r, n.seg.c, n.k, ev);
            }
            StageKind::MulN => {
                let (p, bad) = self.mul.eval(o.xl.l, o.input.n as i64, ev);
                o.xl.p = p;
                o.flags |= flag::one(bad, flag::N_BAD);
            }
            StageKind::ExpT => {
                let s = self.exp.split(o.xl.p);
                o.xl.et = self.exp.step1(&s, ev);
                o.flags |= flag::one(s.beyond, flag::BEYOND);
                o.xl.split = s;
            }
            StageKind::ExpY => {
                let s = &o.xl.split;
                o.y = self.exp.step2(o.xl.et, s.r, s.seg.c, s.i, ev);
                let kill = o.flags & (flag::BACK | flag::BEYOND | flag::N_BAD) != 0;
                o.out = clamp(o.y, kill, self.fmt.out.width());
            }
            k => unreachable!("stage {} is not one of the explog unit's", k.name()),
        }
    }
}

/// What each of the unit's stages is for the cost model, the cut chooser and the VCD.
impl Explog {
    /// The stage's logic as cost segments (the clamp on exp_y's last).
    pub fn logic(&self, kind: StageKind) -> StageLogic {
        let x = &self.fmt;
        match kind {
            StageKind::LogNorm | StageKind::LogT | StageKind::LogL => {
                let (n, t, l) = self.log.cost();
                match kind {
                    StageKind::LogNorm => n,
                    StageKind::LogT => t,
                    _ => l,
                }
            }
            StageKind::MulN => self.mul.cost(),
            StageKind::ExpT | StageKind::ExpY => {
                let (t, y) = self.exp.cost();
                if kind == StageKind::ExpT {
                    t
                } else {
                    y.then(clamp::cost(x.y.width(), x.out.width()))
                }
            }
            k => unreachable!("stage {} is not one of the explog unit's", k.name()),
        }
    }

    /// Bits of the register that ends the stage beside its valid bit
    /// (rtl_model/brdf_explog.v): each stage's fields, `n` until mul_n, the kill flags
    /// after it.
    pub fn register_bits(&self, kind: StageKind) -> u32 {
        let (x, w_n) = (&self.fmt, self.w_n);
        match kind {
            StageKind::LogNorm => x.k.width() + x.r_log.width() + x.log.word_bits() + 2 + w_n,
            StageKind::LogT => {
                x.log.t.width() + x.k.width() + x.r_log.width() + x.log.w_c + 1 + w_n
            }
            StageKind::LogL => x.l.width() + 1 + w_n,
            StageKind::MulN => x.p.width() + 2,
            StageKind::ExpT => x.i.width() + x.r_exp.width() + x.exp.w_c + x.exp.t.width() + 1,
            _ => x.out.width(),
        }
    }

    /// The fields that pass through the stage untouched.
    pub fn through_bits(&self, kind: StageKind) -> u32 {
        let (x, w_n) = (&self.fmt, self.w_n);
        match kind {
            StageKind::LogT => x.k.width() + x.r_log.width() + x.log.w_c + 1 + w_n,
            StageKind::LogL => x.k.width() + 1 + w_n,
            StageKind::MulN => 1,
            StageKind::ExpT => 2,
            StageKind::ExpY => 2 + x.i.width(),
            _ => 0,
        }
    }

    /// The data fields of the stage's register, with their widths (the VCD's names).
    pub fn fields(&self, kind: StageKind) -> Vec<(&'static str, u32)> {
        let x = &self.fmt;
        match kind {
            StageKind::LogNorm => {
                let l = &x.log;
                vec![
                    ("k", x.k.width()),
                    ("r", x.r_log.width()),
                    ("a", l.w_a),
                    ("b", l.w_b),
                    ("c", l.w_c),
                    ("back", 1),
                ]
            }
            StageKind::LogT => vec![("t", x.log.t.width())],
            StageKind::LogL => vec![("l", x.l.width())],
            StageKind::MulN => vec![("p", x.p.width()), ("bad", 1)],
            StageKind::ExpT => vec![
                ("i", x.i.width()),
                ("r", x.r_exp.width()),
                ("c", x.exp.w_c),
                ("t", x.exp.t.width()),
                ("beyond", 1),
            ],
            _ => vec![("out", x.out.width())],
        }
    }

    /// The values of [`Explog::fields`] in token `t`, as bits.
    pub fn values(&self, kind: StageKind, t: &Token, v: &mut Vec<u64>) {
        let x = &self.fmt;
        match kind {
            StageKind::LogNorm => {
                let n = &t.xl.norm;
                v.extend([
                    n.k as u64,
                    n.r as u64,
                    bits(n.seg.a, x.log.w_a),
                    bits(n.seg.b, x.log.w_b),
                    bits(n.seg.c, x.log.w_c),
                    n.back as u64,
                ])
            }
            StageKind::LogT => v.push(x.log.t.to_bits(t.xl.lt)),
            StageKind::LogL => v.push(x.l.to_bits(t.xl.l)),
            StageKind::MulN => v.extend([x.p.to_bits(t.xl.p), (t.flags & flag::N_BAD != 0) as u64]),
            StageKind::ExpT => {
                let s = &t.xl.split;
                v.extend([
                    s.i as u64,
                    s.r as u64,
                    bits(s.seg.c, x.exp.w_c),
                    x.exp.t.to_bits(t.xl.et),
                    s.beyond as u64,
                ])
            }
            _ => v.push(t.out as u64),
        }
    }
}

/// The low `w` bits of `v` (two's complement), as a VCD vector shows a signed field.
fn bits(v: i64, w: u32) -> u64 {
    (v as u64) & ((1u64 << w) - 1)
}
