//! One descriptor per stage kind: the [`Stage`] trait, which each stage kind implements
//! once, beside the part of the design that owns its blocks (`front.rs`: dot, dot_ln,
//! reflect, dot_vr; `units/paper.rs`; `units/explog.rs`). A stage says what it computes
//! (over any lane type, on any register layout: [`Signals`]), what logic it costs, how many
//! bits its register and its pass-through fields hold, and what the waveform shows of it;
//! its name, owner, cut masks and RTL modules are its row of `datapath::STAGES`.
//!
//! ```text
//!   Stage::eval --> Design::eval / clock::Pipeline<&Design> (Signals = Token)
//!              \--> FastPipe (Signals = its compact registers, models::fast::pipe)
//!              \--> Fast::path, every kernel (Signals = local lane values, fast::wires)
//!   Stage::logic, register_bits, through_bits --> models::estimate, cost::cuts
//!   Stage::fields, values --> the VCD (models::cycle)
//! ```
//!
//! A stage is found from its kind in one place, `units::with_stage!`, the match that lists
//! every kind with its type and its part.

use crate::cost::StageLogic;
use crate::device::blocks::angle_unit::Root;
use crate::device::blocks::coeff_rom::{Rom, Word};
use crate::device::blocks::exp2_unit::{Exp2Unit, Split};
use crate::device::blocks::horner::Step1;
use crate::device::blocks::log2_unit::{Log2Unit, Norm};
use crate::device::datapath::{StageKind, Token, flag};
use crate::hw::lane::Lane;

/// The signals a stage reads and writes, whatever holds them: the reference [`Token`]
/// (every signal in its own field), a register that keeps only what later stages read
/// (the fast pipeline's, where signals whose lives do not overlap share a slot, and a
/// table word is read again from its address), or local lane values (the fast whole
/// path's, with each flag a mask). A stage reads every input before it
/// writes an output, so a layout may give an input and an output one slot. Getters that
/// take a block may re-read a table with it; a layout that stores the value ignores it.
pub trait Signals {
    type L: Lane;
    /// Input vector `i` (blinn: N, H; phong: N, L, V), format `vin`.
    fn vector(&self, i: usize) -> [Self::L; 3];
    /// The exponent port.
    fn n(&self) -> Self::L;
    /// Core mode's argument port.
    fn x_port(&self) -> Self::L;
    /// The flags so far (`datapath::flag`), in lanes.
    fn flags(&self) -> Self::L;
    /// Sets flag `bit` (one of `datapath::flag`) in the lanes where `m` holds. One flag a
    /// call, as a mask: a layout that keeps each flag as its mask reads it back in
    /// [`Signals::any`] without a compare.
    fn set_flag(&mut self, bit: u8, m: <Self::L as Lane>::Mask);
    /// Phong: `L . N`.
    fn ln(&self) -> Self::L;
    fn set_ln(&mut self, v: Self::L);
    /// Phong: the mirror vector `R`.
    fn mirror(&self) -> [Self::L; 3];
    fn set_mirror(&mut self, r: [Self::L; 3]);
    /// The dot product's `d`.
    fn d(&self) -> Self::L;
    fn set_d(&mut self, v: Self::L);
    /// The angle unit's first stage.
    fn root(&self) -> Root<Self::L>;
    fn set_root(&mut self, r: &Root<Self::L>);
    /// The argument `x` (angle or t).
    fn x(&self) -> Self::L;
    fn set_x(&mut self, v: Self::L);
    /// The ROM word of `n`.
    fn rom(&self, rom: &Rom) -> Word<Self::L>;
    /// The ROM read that ends the argument's stages: the word of `n`, and `N_BAD` where
    /// `n` has none. A layout that reads the word again where it is used may skip it (the
    /// paper unit reports `N_BAD`; its zero word, not the flag, zeroes the output).
    fn load_rom(&mut self, rom: &Rom);
    /// Horner step 1.
    fn step1(&self) -> Step1<Self::L>;
    fn set_step1(&mut self, s: &Step1<Self::L>);
    /// Horner step 2 or exp2, before the clamp.
    fn set_y(&mut self, v: Self::L);
    /// The output code.
    fn set_out(&mut self, v: Self::L);
    /// Explog: stage log_norm's outputs.
    fn norm(&self, log: &Log2Unit) -> Norm<Self::L>;
    fn set_norm(&mut self, n: &Norm<Self::L>);
    /// Explog: the log table's Horner step 1.
    fn lt(&self) -> Self::L;
    fn set_lt(&mut self, v: Self::L);
    /// Explog: `L = log2 c`.
    fn l(&self) -> Self::L;
    fn set_l(&mut self, v: Self::L);
    /// Explog: `P = n L`.
    fn p(&self) -> Self::L;
    fn set_p(&mut self, v: Self::L);
    /// Explog: stage exp_t's split of `P`.
    fn split(&self, exp: &Exp2Unit) -> Split<Self::L>;
    fn set_split(&mut self, s: &Split<Self::L>);
    /// Explog: the exp table's Horner step 1.
    fn et(&self) -> Self::L;
    fn set_et(&mut self, v: Self::L);

    /// Where any of the flags `bits` is set.
    #[inline(always)]
    fn any(&self, bits: u8) -> <Self::L as Lane>::Mask {
        (self.flags() & Self::L::splat(bits as i64)).ne(Self::L::splat(0))
    }
}

/// One stage kind, written once: what every model, the estimate, the cut chooser and the
/// waveform know of it beyond its `datapath::STAGES` row.
pub trait Stage {
    /// The kind (its row of `datapath::STAGES`).
    const KIND: StageKind;
    /// The part of the design that holds its blocks and formats.
    type Part;
    /// The stage's logic on signals `s`, overflow events added to `ev`.
    fn eval<S: Signals>(p: &Self::Part, s: &mut S, ev: &mut S::L);
    /// Its logic as cost segments (`cost::cuts`, `models::estimate`).
    fn logic(p: &Self::Part) -> StageLogic;
    /// Bits of the register that ends it, beside its valid bit (the RTL's `<stage>_*`).
    fn register_bits(p: &Self::Part) -> u32;
    /// Bits of the fields that pass through it untouched (the RTL's side registers).
    fn through_bits(p: &Self::Part) -> u32;
    /// The data fields of its register, with their widths (the VCD's names).
    fn fields(p: &Self::Part) -> Vec<(&'static str, u32)>;
    /// The values of [`Stage::fields`] in token `t`, as bits, appended to `v`.
    fn values(p: &Self::Part, t: &Token, v: &mut Vec<u64>);
}

/// The reference token holds every signal in its own field.
impl Signals for Token {
    type L = i64;
    #[inline(always)]
    fn vector(&self, i: usize) -> [i64; 3] {
        self.input.v[i]
    }
    #[inline(always)]
    fn n(&self) -> i64 {
        self.input.n as i64
    }
    #[inline(always)]
    fn x_port(&self) -> i64 {
        self.input.x
    }
    #[inline(always)]
    fn flags(&self) -> i64 {
        self.flags as i64
    }
    #[inline(always)]
    fn set_flag(&mut self, bit: u8, m: bool) {
        self.flags |= flag::one(m, bit);
    }
    #[inline(always)]
    fn ln(&self) -> i64 {
        self.ln
    }
    #[inline(always)]
    fn set_ln(&mut self, v: i64) {
        self.ln = v;
    }
    #[inline(always)]
    fn mirror(&self) -> [i64; 3] {
        self.r
    }
    #[inline(always)]
    fn set_mirror(&mut self, r: [i64; 3]) {
        self.r = r;
    }
    #[inline(always)]
    fn d(&self) -> i64 {
        self.d
    }
    #[inline(always)]
    fn set_d(&mut self, v: i64) {
        self.d = v;
    }
    #[inline(always)]
    fn root(&self) -> Root<i64> {
        self.root
    }
    #[inline(always)]
    fn set_root(&mut self, r: &Root<i64>) {
        self.root = *r;
    }
    #[inline(always)]
    fn x(&self) -> i64 {
        self.x
    }
    #[inline(always)]
    fn set_x(&mut self, v: i64) {
        self.x = v;
    }
    #[inline(always)]
    fn rom(&self, _: &Rom) -> Word<i64> {
        self.rom
    }
    #[inline(always)]
    fn load_rom(&mut self, rom: &Rom) {
        let (word, bad) = rom.read_lanes(self.n());
        self.rom = word;
        self.set_flag(flag::N_BAD, bad);
    }
    #[inline(always)]
    fn step1(&self) -> Step1<i64> {
        self.step1
    }
    #[inline(always)]
    fn set_step1(&mut self, s: &Step1<i64>) {
        self.step1 = *s;
    }
    #[inline(always)]
    fn set_y(&mut self, v: i64) {
        self.y = v;
    }
    #[inline(always)]
    fn set_out(&mut self, v: i64) {
        self.out = v;
    }
    #[inline(always)]
    fn norm(&self, _: &Log2Unit) -> Norm<i64> {
        self.xl.norm
    }
    #[inline(always)]
    fn set_norm(&mut self, n: &Norm<i64>) {
        self.xl.norm = *n;
    }
    #[inline(always)]
    fn lt(&self) -> i64 {
        self.xl.lt
    }
    #[inline(always)]
    fn set_lt(&mut self, v: i64) {
        self.xl.lt = v;
    }
    #[inline(always)]
    fn l(&self) -> i64 {
        self.xl.l
    }
    #[inline(always)]
    fn set_l(&mut self, v: i64) {
        self.xl.l = v;
    }
    #[inline(always)]
    fn p(&self) -> i64 {
        self.xl.p
    }
    #[inline(always)]
    fn set_p(&mut self, v: i64) {
        self.xl.p = v;
    }
    #[inline(always)]
    fn split(&self, _: &Exp2Unit) -> Split<i64> {
        self.xl.split
    }
    #[inline(always)]
    fn set_split(&mut self, s: &Split<i64>) {
        self.xl.split = *s;
    }
    #[inline(always)]
    fn et(&self) -> i64 {
        self.xl.et
    }
    #[inline(always)]
    fn set_et(&mut self, v: i64) {
        self.xl.et = v;
    }
}
