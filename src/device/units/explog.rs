//! The explog unit (`../shared/SPEC.md` section 10): `c^n = 2^(n log2 c)` from the front
//! end's `d`, a log2 unit, a multiplier by n and an exp2 unit, each table independent of n.
//!
//! ```text
//!   d --[log_norm]--|r|--[log_t]--|r|--[log_l]--|r|--[mul_n]--|r|--[exp_t]--|r|--[exp_y, clamp]--|r|--> out
//!       c = m 2^-k       t            L = l - k      P = n L      split P, t     2^f >> I
//! ```
//!
//! Each stage is one `device::stage::Stage` (a unit struct named as its `StageKind`) after
//! the unit's struct: its evaluation, cost, register bits and waveform fields.

use crate::Result;
use crate::cost::StageLogic;
use crate::device::blocks::clamp::{self, clamp};
use crate::device::blocks::exp2_unit::Exp2Unit;
use crate::device::blocks::log2_unit::Log2Unit;
use crate::device::blocks::mul_n::{self, MulNFormats};
use crate::device::blocks::seg_table::SegLayout;
use crate::device::config::{Config, ExplogWidths, Widths, bits_for, check_mantissa};
use crate::device::datapath::{StageKind, Token, flag};
use crate::device::stage::{Signals, Stage};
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
    pub mul: mul_n::MulN,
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
        let mul = mul_n::MulN::new(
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
}

/// log2, stage 1: `c = m 2^-k` (d clamped to `(0, 1]`, normalised), the segment's word.
pub struct LogNorm;
/// log2, stage 2: the table's Horner step `t = a r + b`.
pub struct LogT;
/// log2, stage 3: `L = t r + c - k`.
pub struct LogL;
/// `P = n L`, clamped.
pub struct MulN;
/// exp2, stage 1: split `P` into `I` and `f`, the segment's word, `t = a r + b`.
pub struct ExpT;
/// exp2, stage 2: `2^f = t r + c` shifted right by `I`, and the clamp.
pub struct ExpY;

// The registers are rtl_model/brdf_explog.v's: each stage's fields, `n` until mul_n, the
// kill flags after it.

impl Stage for LogNorm {
    const KIND: StageKind = StageKind::LogNorm;
    type Part = Explog;
    #[inline(always)]
    fn eval<S: Signals>(x: &Explog, s: &mut S, _: &mut S::L) {
        let n = x.log.norm(s.d());
        s.set_flag(flag::BACK, n.back);
        s.set_flag(flag::D_CLAMPED, n.clamped);
        s.set_norm(&n);
    }
    fn logic(x: &Explog) -> StageLogic {
        x.log.cost().0
    }
    fn register_bits(x: &Explog) -> u32 {
        let f = &x.fmt;
        f.k.width() + f.r_log.width() + f.log.word_bits() + 2 + x.w_n
    }
    fn through_bits(x: &Explog) -> u32 {
        // n beside its cuts (back travels in the block's registers).
        x.w_n
    }
    fn fields(x: &Explog) -> Vec<(&'static str, u32)> {
        let (f, l) = (&x.fmt, &x.fmt.log);
        vec![
            ("k", f.k.width()),
            ("r", f.r_log.width()),
            ("a", l.w_a),
            ("b", l.w_b),
            ("c", l.w_c),
            ("back", 1),
        ]
    }
    fn values(x: &Explog, t: &Token, v: &mut Vec<u64>) {
        let (n, l) = (&t.xl.norm, &x.fmt.log);
        v.extend([
            n.k as u64,
            n.r as u64,
            bits(n.seg.a, l.w_a),
            bits(n.seg.b, l.w_b),
            bits(n.seg.c, l.w_c),
            n.back as u64,
        ])
    }
}

impl Stage for LogT {
    const KIND: StageKind = StageKind::LogT;
    type Part = Explog;
    #[inline(always)]
    fn eval<S: Signals>(x: &Explog, s: &mut S, ev: &mut S::L) {
        let t = x.log.step1(&s.norm(&x.log), ev);
        s.set_lt(t);
    }
    fn logic(x: &Explog) -> StageLogic {
        x.log.cost().1
    }
    fn register_bits(x: &Explog) -> u32 {
        let f = &x.fmt;
        f.log.t.width() + f.k.width() + f.r_log.width() + f.log.w_c + 1 + x.w_n
    }
    fn through_bits(x: &Explog) -> u32 {
        let f = &x.fmt;
        f.k.width() + f.r_log.width() + f.log.w_c + 1 + x.w_n
    }
    fn fields(x: &Explog) -> Vec<(&'static str, u32)> {
        vec![("t", x.fmt.log.t.width())]
    }
    fn values(x: &Explog, t: &Token, v: &mut Vec<u64>) {
        v.push(x.fmt.log.t.to_bits(t.xl.lt))
    }
}

impl Stage for LogL {
    const KIND: StageKind = StageKind::LogL;
    type Part = Explog;
    #[inline(always)]
    fn eval<S: Signals>(x: &Explog, s: &mut S, ev: &mut S::L) {
        let n = s.norm(&x.log);
        let l = x.log.step2(s.lt(), n.r, n.seg.c, n.k, ev);
        s.set_l(l);
    }
    fn logic(x: &Explog) -> StageLogic {
        x.log.cost().2
    }
    fn register_bits(x: &Explog) -> u32 {
        x.fmt.l.width() + 1 + x.w_n
    }
    fn through_bits(x: &Explog) -> u32 {
        x.fmt.k.width() + 1 + x.w_n
    }
    fn fields(x: &Explog) -> Vec<(&'static str, u32)> {
        vec![("l", x.fmt.l.width())]
    }
    fn values(x: &Explog, t: &Token, v: &mut Vec<u64>) {
        v.push(x.fmt.l.to_bits(t.xl.l))
    }
}

impl Stage for MulN {
    const KIND: StageKind = StageKind::MulN;
    type Part = Explog;
    #[inline(always)]
    fn eval<S: Signals>(x: &Explog, s: &mut S, ev: &mut S::L) {
        let (p, bad) = x.mul.eval(s.l(), s.n(), ev);
        s.set_p(p);
        s.set_flag(flag::N_BAD, bad);
    }
    fn logic(x: &Explog) -> StageLogic {
        x.mul.cost()
    }
    fn register_bits(x: &Explog) -> u32 {
        x.fmt.p.width() + 2
    }
    fn through_bits(_: &Explog) -> u32 {
        1
    }
    fn fields(x: &Explog) -> Vec<(&'static str, u32)> {
        vec![("p", x.fmt.p.width()), ("bad", 1)]
    }
    fn values(x: &Explog, t: &Token, v: &mut Vec<u64>) {
        v.extend([x.fmt.p.to_bits(t.xl.p), (t.flags & flag::N_BAD != 0) as u64])
    }
}

impl Stage for ExpT {
    const KIND: StageKind = StageKind::ExpT;
    type Part = Explog;
    #[inline(always)]
    fn eval<S: Signals>(x: &Explog, s: &mut S, ev: &mut S::L) {
        let sp = x.exp.split(s.p());
        let t = x.exp.step1(&sp, ev);
        s.set_flag(flag::BEYOND, sp.beyond);
        s.set_split(&sp);
        s.set_et(t);
    }
    fn logic(x: &Explog) -> StageLogic {
        x.exp.cost().0
    }
    fn register_bits(x: &Explog) -> u32 {
        let f = &x.fmt;
        f.i.width() + f.r_exp.width() + f.exp.w_c + f.exp.t.width() + 1
    }
    fn through_bits(_: &Explog) -> u32 {
        2
    }
    fn fields(x: &Explog) -> Vec<(&'static str, u32)> {
        let f = &x.fmt;
        vec![
            ("i", f.i.width()),
            ("r", f.r_exp.width()),
            ("c", f.exp.w_c),
            ("t", f.exp.t.width()),
            ("beyond", 1),
        ]
    }
    fn values(x: &Explog, t: &Token, v: &mut Vec<u64>) {
        let s = &t.xl.split;
        v.extend([
            s.i as u64,
            s.r as u64,
            bits(s.seg.c, x.fmt.exp.w_c),
            x.fmt.exp.t.to_bits(t.xl.et),
            s.beyond as u64,
        ])
    }
}

impl Stage for ExpY {
    const KIND: StageKind = StageKind::ExpY;
    type Part = Explog;
    #[inline(always)]
    fn eval<S: Signals>(x: &Explog, s: &mut S, ev: &mut S::L) {
        let sp = s.split(&x.exp);
        let y = x.exp.step2(s.et(), sp.r, sp.seg.c, sp.i, ev);
        let kill = s.any(flag::BACK | flag::BEYOND | flag::N_BAD);
        s.set_y(y);
        s.set_out(clamp(y, kill, x.fmt.out.width()));
    }
    fn logic(x: &Explog) -> StageLogic {
        let f = &x.fmt;
        x.exp.cost().1.then(clamp::cost(f.y.width(), f.out.width()))
    }
    fn register_bits(x: &Explog) -> u32 {
        x.fmt.out.width()
    }
    fn through_bits(x: &Explog) -> u32 {
        2 + x.fmt.i.width()
    }
    fn fields(x: &Explog) -> Vec<(&'static str, u32)> {
        vec![("out", x.fmt.out.width())]
    }
    fn values(_: &Explog, t: &Token, v: &mut Vec<u64>) {
        v.push(t.out as u64)
    }
}

/// The low `w` bits of `v` (two's complement), as a VCD vector shows a signed field.
fn bits(v: i64, w: u32) -> u64 {
    (v as u64) & ((1u64 << w) - 1)
}
