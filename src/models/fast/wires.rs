//! The bit-true paths' signal layout, [`Wires`]: every signal a local lane value, no
//! register between the stages, so that the stages' own descriptions
//! (`device::stage::Stage::eval`), run back to back by `Fast::run`, compile to the blocks'
//! code in registers, as a chain of the blocks written out by hand would.
//!
//! ```text
//!   Ports --Wires::new--> [stage 0 eval] --> [stage 1 eval] --> ... --> out, flags()
//!                          each reads and writes fields of one Wires (a local: the
//!                          optimiser keeps its live fields in registers, drops the rest)
//! ```
//!
//! Two choices keep it as cheap as the hand chain was:
//!
//! * Each flag is kept as its own mask (`set_flag`), so a kill (`Signals::any`) is the OR
//!   of masks, not a compare of flag bits read back; the flags as lane values are built
//!   only where a caller reads them ([`Wires::flags`]).
//! * Table words (the ROM word, the segments' coefficients) are kept as read, never read
//!   again from their address (`rom`, `norm`, `split` ignore their block).

use super::Ports;
use crate::device::blocks::angle_unit::Root;
use crate::device::blocks::coeff_rom::{Rom, Word};
use crate::device::blocks::exp2_unit::{Exp2Unit, Split};
use crate::device::blocks::horner::Step1;
use crate::device::blocks::log2_unit::{Log2Unit, Norm};
use crate::device::blocks::seg_table::Seg;
use crate::device::datapath::flag;
use crate::device::stage::Signals;
use crate::hw::lane::Lane;

/// Number of flags (`datapath::flag`: one bit each, `LIGHT_BEHIND` the highest).
const FLAGS: usize = flag::LIGHT_BEHIND.trailing_zeros() as usize + 1;

/// Every signal of one sample (`L = i64`) or of a batch of samples in lanes, each in its
/// own field; no stage reads a field no stage before it wrote (the zeros of
/// [`Wires::new`] are never seen).
#[derive(Clone, Copy, Debug)]
pub(super) struct Wires<L: Lane> {
    ports: Ports<L>,
    /// Flag bit `k` (`1 << k`) as a mask.
    flags: [L::Mask; FLAGS],
    ln: L,
    mirror: [L; 3],
    d: L,
    root: Root<L>,
    x: L,
    rom: Word<L>,
    step1: Step1<L>,
    out: L,
    norm: Norm<L>,
    lt: L,
    l: L,
    p: L,
    split: Split<L>,
    et: L,
}

impl<L: Lane> Wires<L> {
    /// The signals before the first stage: the ports, every other field zero. Written
    /// out field by field rather than derived: a derived `Default` was not inlined into
    /// the kernels' target features, and the batch path ran at a third of its speed
    /// (callgrind: 3.5x the instructions, most in `Wires::default`).
    #[inline(always)]
    pub(super) fn new(p: &Ports<L>) -> Wires<L> {
        let z = L::splat(0);
        let m = L::Mask::default();
        let seg = Seg { a: z, b: z, c: z };
        Wires {
            ports: *p,
            flags: [m; FLAGS],
            ln: z,
            mirror: [z; 3],
            d: z,
            root: Root {
                s: z,
                q: z,
                back: m,
                clamped: m,
            },
            x: z,
            rom: Word {
                a: z,
                b: z,
                c: z,
                e: z,
                x_cut: z,
            },
            step1: Step1 {
                xs: z,
                t: z,
                beyond: m,
            },
            out: z,
            norm: Norm {
                k: z,
                r: z,
                seg,
                idx: z,
                back: m,
                clamped: m,
            },
            lt: z,
            l: z,
            p: z,
            split: Split {
                i: z,
                r: z,
                seg,
                idx: z,
                beyond: m,
            },
            et: z,
        }
    }

    /// The output code (after the last stage).
    #[inline(always)]
    pub(super) fn out(&self) -> L {
        self.out
    }
}

impl<L: Lane> Signals for Wires<L> {
    type L = L;
    #[inline(always)]
    fn vector(&self, i: usize) -> [L; 3] {
        self.ports.v[i]
    }
    #[inline(always)]
    fn n(&self) -> L {
        self.ports.n
    }
    #[inline(always)]
    fn x_port(&self) -> L {
        self.ports.x
    }
    /// The flags as lane values, built from the masks (only the callers that report the
    /// flags read them; the stages' kills read [`Signals::any`]).
    #[inline(always)]
    fn flags(&self) -> L {
        let mut f = L::splat(0);
        for (k, &m) in self.flags.iter().enumerate() {
            f = f | flag::lanes::<L>(m, 1 << k);
        }
        f
    }
    #[inline(always)]
    fn set_flag(&mut self, bit: u8, m: L::Mask) {
        let k = bit.trailing_zeros() as usize;
        self.flags[k] = self.flags[k] | m;
    }
    /// The OR of the masks of `bits` (a constant at every call: the loop folds to the ORs).
    #[inline(always)]
    fn any(&self, bits: u8) -> L::Mask {
        let mut m = L::Mask::default();
        for (k, &f) in self.flags.iter().enumerate() {
            if bits >> k & 1 == 1 {
                m = m | f;
            }
        }
        m
    }
    #[inline(always)]
    fn ln(&self) -> L {
        self.ln
    }
    #[inline(always)]
    fn set_ln(&mut self, v: L) {
        self.ln = v;
    }
    #[inline(always)]
    fn mirror(&self) -> [L; 3] {
        self.mirror
    }
    #[inline(always)]
    fn set_mirror(&mut self, r: [L; 3]) {
        self.mirror = r;
    }
    #[inline(always)]
    fn d(&self) -> L {
        self.d
    }
    #[inline(always)]
    fn set_d(&mut self, v: L) {
        self.d = v;
    }
    #[inline(always)]
    fn root(&self) -> Root<L> {
        self.root
    }
    #[inline(always)]
    fn set_root(&mut self, r: &Root<L>) {
        self.root = *r;
    }
    #[inline(always)]
    fn x(&self) -> L {
        self.x
    }
    #[inline(always)]
    fn set_x(&mut self, v: L) {
        self.x = v;
    }
    #[inline(always)]
    fn rom(&self, _: &Rom) -> Word<L> {
        self.rom
    }
    #[inline(always)]
    fn load_rom(&mut self, rom: &Rom) {
        let (word, bad) = rom.read_lanes(self.ports.n);
        self.rom = word;
        self.set_flag(flag::N_BAD, bad);
    }
    #[inline(always)]
    fn step1(&self) -> Step1<L> {
        self.step1
    }
    #[inline(always)]
    fn set_step1(&mut self, s: &Step1<L>) {
        self.step1 = *s;
    }
    /// Not kept: only the reference token shows `y` (the VCD).
    #[inline(always)]
    fn set_y(&mut self, _: L) {}
    #[inline(always)]
    fn set_out(&mut self, v: L) {
        self.out = v;
    }
    #[inline(always)]
    fn norm(&self, _: &Log2Unit) -> Norm<L> {
        self.norm
    }
    #[inline(always)]
    fn set_norm(&mut self, n: &Norm<L>) {
        self.norm = *n;
    }
    #[inline(always)]
    fn lt(&self) -> L {
        self.lt
    }
    #[inline(always)]
    fn set_lt(&mut self, v: L) {
        self.lt = v;
    }
    #[inline(always)]
    fn l(&self) -> L {
        self.l
    }
    #[inline(always)]
    fn set_l(&mut self, v: L) {
        self.l = v;
    }
    #[inline(always)]
    fn p(&self) -> L {
        self.p
    }
    #[inline(always)]
    fn set_p(&mut self, v: L) {
        self.p = v;
    }
    #[inline(always)]
    fn split(&self, _: &Exp2Unit) -> Split<L> {
        self.split
    }
    #[inline(always)]
    fn set_split(&mut self, s: &Split<L>) {
        self.split = *s;
    }
    #[inline(always)]
    fn et(&self) -> L {
        self.et
    }
    #[inline(always)]
    fn set_et(&mut self, v: L) {
        self.et = v;
    }
}
