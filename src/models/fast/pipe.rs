//! The fast cycle-accurate model, `FastPipe`: the stage boundaries of `Design::stages`, a
//! compact register per stage ([`Reg`]), the valid bits in one mask, `ce`, reset and
//! `in_ready`, each stage its one description (`device::stage::Stage::eval`, which the
//! reference `Design::eval_stage` runs too) on the compact registers.
//! Apart from `fast/mod.rs` (the bit-true paths) because it schedules the same blocks by
//! the clock rather than by the sample.

use super::{Fast, arg_mode, front_end, unit};
use crate::device::blocks::angle_unit::Root;
use crate::device::blocks::coeff_rom::{Rom, Word};
use crate::device::blocks::exp2_unit::{Exp2Unit, Split};
use crate::device::blocks::horner::Step1;
use crate::device::blocks::log2_unit::{Log2Unit, Norm};
use crate::device::datapath::{Input, flag};
use crate::device::datapath::{MAX_DEPTH, StageKind, stage_list};
use crate::device::design::Design;
use crate::device::stage::{Signals, Stage};
use crate::device::units::with_stage;
use crate::hw::clock::{Inputs, Outputs, Valid, initiation_interval};
use crate::models::traffic::{Draw, DriveStats, Feed, Order, Round, Traffic, drive};
/// A pipeline register of [`FastPipe`]: what the stages after it need, in a few slots.
///
/// | after stage | `v` | `p0` | `p1` | `p2` |
/// |---|---|---|---|---|
/// | dot | | d | | |
/// | dot_ln | inputs | ln | | |
/// | reflect | `v[1]` = R (and in `flags`, `LIGHT_BEHIND`) | | | |
/// | dot_vr | | d | | |
/// | angle_root | | s | q | |
/// | angle_x, cosine_t, fetch | | x | | |
/// | horner1 | | x' | | t |
/// | horner2 | | out | | |
/// | log_norm | | k | r | segment |
/// | log_t | | k | r | segment | and `p3` = t
/// | log_l, mul_n | | L, P | | |
/// | exp_t | | I | r | segment | and `p3` = t
/// | exp_y | | out | | |
///
/// The ROM word is read again from `n` where a stage needs it: the same register contents
/// (the word is a function of the address), in fewer bytes. `v` is moved on only while a
/// later stage reads it (to `dot_vr`); elsewhere it holds a stale value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reg {
    pub v: [[i64; 3]; 3],
    pub n: u32,
    pub flags: u8,
    pub p0: i64,
    pub p1: i64,
    pub p2: i64,
    pub p3: i64,
}

impl Reg {
    /// The input port values as the register before stage 0 sees them.
    pub fn from_input(i: &Input) -> Reg {
        Reg {
            v: i.v,
            n: i.n,
            flags: 0,
            p0: i.x,
            p1: 0,
            p2: 0,
            p3: 0,
        }
    }
}

/// The output ports of a [`FastPipe`] cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PipeOut {
    pub in_ready: bool,
    pub out_valid: bool,
    /// The last register's output code (stale unless `out_valid`, as the RTL's register is).
    pub out: i64,
}

impl PipeOut {
    /// As the ports of `hw::clock` (`data`: the output code).
    #[inline(always)]
    pub fn ports(self) -> Outputs<i64> {
        Outputs {
            in_ready: self.in_ready,
            out_valid: self.out_valid,
            data: self.out,
        }
    }
}

/// The cycle-accurate model with the fast stage functions: the stage boundaries of
/// `Design::stages`, one [`Reg`] per stage. One [`FastPipe::step`] is one clock, with the
/// semantics of `clock::Pipeline::step`, from the same rule ([`Valid::edge`]: outputs from
/// the registers, then the edge). Resource conflicts are not counted: the reference
/// pipeline checks those.
#[derive(Clone, Debug)]
pub struct FastPipe {
    fast: Fast,
    depth: usize,
    regs: [Reg; MAX_DEPTH],
    /// The valid bits of every register: the stages' (`0..depth`), then the tail's.
    valid: Valid,
    /// A cut design's further registers (`Design::registers` beyond one per stage), as a
    /// delay line after the last stage, the codes register 0 first. At the ports, a token's
    /// extra cycles inside cut stages are the same as extra registers after the last stage:
    /// every register moves on the same enabled edges, reset clears every valid bit, and
    /// `in_ready` reads the first `ii - 1` valid bits, which in any order of the registers
    /// are the takes of the last `ii - 1` enabled edges.
    tail: Vec<i64>,
    pub cycle: u64,
}

impl FastPipe {
    pub fn new(d: &Design) -> FastPipe {
        let ii = initiation_interval(&d);
        FastPipe {
            fast: Fast::new(d),
            depth: d.stages.len(),
            regs: [Reg::default(); MAX_DEPTH],
            valid: Valid::new(d.latency(), ii),
            tail: vec![0; d.latency() - d.stages.len()],
            cycle: 0,
        }
    }

    pub fn latency(&self) -> usize {
        self.depth + self.tail.len()
    }

    /// `in_ready` during the current cycle.
    #[inline]
    pub fn in_ready(&self) -> bool {
        self.valid.in_ready()
    }

    /// The outputs during the current cycle.
    #[inline]
    pub fn outputs(&self) -> PipeOut {
        PipeOut {
            in_ready: self.in_ready(),
            out_valid: self.valid.last(),
            out: match self.tail.last() {
                Some(&c) => c,
                None => self.regs[self.depth - 1].p0,
            },
        }
    }

    /// The tail's loads of an edge (`load`, from [`Valid::edge`]), from the last stage's
    /// register before the edge.
    #[inline(always)]
    fn tail_step(&mut self, load: u64) {
        let load = load >> self.depth;
        for j in (1..self.tail.len()).rev() {
            if load >> j & 1 == 1 {
                self.tail[j] = self.tail[j - 1];
            }
        }
        if load & 1 == 1 {
            self.tail[0] = self.regs[self.depth - 1].p0;
        }
    }

    /// Register `i` and its valid bit.
    pub fn register(&self, i: usize) -> (&Reg, bool) {
        (&self.regs[i], self.valid.get(i))
    }

    /// One clock cycle; returns the outputs seen during it.
    pub fn step(&mut self, reset: bool, ce: bool, in_valid: bool, input: &Input) -> PipeOut {
        dispatch!(self.fast, |FE, ARG| self
            .step_mono::<FE, ARG>(reset, ce, in_valid, input))
    }

    /// Drives the pipeline for `cycles` cycles with the traffic `traffic`, in its order
    /// (`traffic::drive`), from memory: the source offers the feed's samples
    /// in order (round and round) with bubbles and holds each until it is taken, the data
    /// ports carry its garbage codes while `in_valid` is low, and every output taken is
    /// compared with its expected codes (the bit-true codes of the samples).
    pub fn drive(&mut self, feed: &Feed, traffic: &Traffic, cycles: u64) -> DriveStats {
        // The lengths checked before the dispatch, as the loop's bounds (`Feed::parts`).
        let (samples, expected, garbage) = feed.parts();
        dispatch!(self.fast, |FE, ARG| self.drive_mono::<FE, ARG>(
            samples, expected, garbage, traffic, cycles
        ))
    }

    #[inline(always)]
    fn drive_mono<const FE: u8, const ARG: u8>(
        &mut self,
        samples: &[Input],
        expected: &[u16],
        garbage: &[Input],
        t: &Traffic,
        cycles: u64,
    ) -> DriveStats {
        // The order as a type, each with its own loop (`traffic::drive`).
        match t.order {
            Order::Vectors => {
                self.drive_in::<FE, ARG, _>(samples, expected, garbage, t, t.bernoulli(), cycles)
            }
            Order::Packed => {
                self.drive_in::<FE, ARG, _>(samples, expected, garbage, t, t.packed(), cycles)
            }
        }
    }

    #[inline(always)]
    fn drive_in<const FE: u8, const ARG: u8, D: Draw>(
        &mut self,
        samples: &[Input],
        expected: &[u16],
        garbage: &[Input],
        t: &Traffic,
        draw: D,
        cycles: u64,
    ) -> DriveStats {
        let source = Round::new(expected, garbage.len());
        drive(self.cycle, source, t, draw, cycles, |_, i| {
            let input = if i.in_valid {
                &samples[i.data]
            } else {
                &garbage[i.data]
            };
            self.step_mono::<FE, ARG>(i.reset, i.ce, i.in_valid, input)
                .ports()
        })
    }

    #[inline(always)]
    fn step_mono<const FE: u8, const ARG: u8>(
        &mut self,
        reset: bool,
        ce: bool,
        in_valid: bool,
        input: &Input,
    ) -> PipeOut {
        let (stages, depth) = const { stage_list(unit(ARG), front_end(FE), arg_mode(ARG)) };
        let out = self.outputs();
        self.cycle += 1;
        let load = self.valid.edge(reset, ce, in_valid);
        if load == 0 {
            return out;
        }
        if !self.tail.is_empty() {
            self.tail_step(load);
        }
        // From the last stage back, so each reads its predecessor's old value (in place:
        // the register before is borrowed, not copied). Unrolled by the macro, not left to
        // the optimiser: each position's kind is then a constant and its stage compiles to
        // its own blocks' code; as a loop (which LLVM kept once the body grew) every stage
        // went through a jump table on the kind (+6 % instructions a clock, callgrind).
        macro_rules! positions {
            ($($i:literal)+) => {$(
                if $i < depth && load >> $i & 1 == 1 {
                    let (before, from) = self.regs.split_at_mut($i);
                    Self::stage(&self.fast, stages[$i], &before[$i - 1], &mut from[0]);
                }
            )+};
        }
        const _: () = assert!(MAX_DEPTH == 9, "positions! lists 1..MAX_DEPTH");
        positions!(8 7 6 5 4 3 2 1);
        if load & 1 == 1 {
            Self::stage(
                &self.fast,
                stages[0],
                &Reg::from_input(input),
                &mut self.regs[0],
            );
        }
        out
    }

    /// One stage's logic on the compact register (see [`Reg`] for the slots), from `r`
    /// into `o`: the stage's one description (`device::stage::Stage::eval`) on the
    /// register layout of [`Moving`]. Overflow events are not kept: the ports do not show
    /// them. The vectors move on only where a later stage reads them (`dot_ln`, `reflect`:
    /// 72 bytes a stage otherwise, most of a stage's copying); the other registers' `v`
    /// keep whatever they held.
    #[inline(always)]
    fn stage(fast: &Fast, kind: StageKind, r: &Reg, o: &mut Reg) {
        let d = &fast.d;
        if matches!(kind, StageKind::DotLn | StageKind::Reflect) {
            o.v = r.v;
        }
        (o.n, o.flags) = (r.n, r.flags);
        (o.p0, o.p1, o.p2, o.p3) = (r.p0, r.p1, r.p2, r.p3);
        let mut s = Moving { r, o };
        let mut ev = 0i64;
        with_stage!(kind, &d.front, &d.back, |S, p| S::eval(p, &mut s, &mut ev));
    }
}

/// A stage's view of two registers: it reads the one before it (`r`) and writes its own
/// (`o`, which holds `r`'s contents already), in [`Reg`]'s slots. A signal that shares a
/// slot with another is read before the stage writes (the `Signals` contract); table words
/// are read again from their address (`n`, a segment index).
struct Moving<'a> {
    r: &'a Reg,
    o: &'a mut Reg,
}

impl Signals for Moving<'_> {
    type L = i64;
    #[inline(always)]
    fn vector(&self, i: usize) -> [i64; 3] {
        self.r.v[i]
    }
    #[inline(always)]
    fn n(&self) -> i64 {
        self.r.n as i64
    }
    #[inline(always)]
    fn x_port(&self) -> i64 {
        self.r.p0
    }
    #[inline(always)]
    fn flags(&self) -> i64 {
        self.r.flags as i64
    }
    /// All but `D_CLAMPED`, which no stage's kill reads and no port shows (it is only
    /// reported): masked here, so the stages' code for it folds away.
    #[inline(always)]
    fn set_flag(&mut self, bit: u8, m: bool) {
        if bit != flag::D_CLAMPED {
            self.o.flags |= flag::one(m, bit);
        }
    }
    #[inline(always)]
    fn ln(&self) -> i64 {
        self.r.p0
    }
    #[inline(always)]
    fn set_ln(&mut self, v: i64) {
        self.o.p0 = v;
    }
    #[inline(always)]
    fn mirror(&self) -> [i64; 3] {
        self.r.v[1]
    }
    #[inline(always)]
    fn set_mirror(&mut self, r: [i64; 3]) {
        self.o.v[1] = r;
    }
    #[inline(always)]
    fn d(&self) -> i64 {
        self.r.p0
    }
    #[inline(always)]
    fn set_d(&mut self, v: i64) {
        self.o.p0 = v;
    }
    #[inline(always)]
    fn root(&self) -> Root<i64> {
        Root {
            s: self.r.p0,
            q: self.r.p1,
            ..Root::default()
        }
    }
    #[inline(always)]
    fn set_root(&mut self, r: &Root<i64>) {
        (self.o.p0, self.o.p1) = (r.s, r.q);
    }
    #[inline(always)]
    fn x(&self) -> i64 {
        self.r.p0
    }
    #[inline(always)]
    fn set_x(&mut self, v: i64) {
        self.o.p0 = v;
    }
    #[inline(always)]
    fn rom(&self, rom: &Rom) -> Word<i64> {
        rom.read_lanes(self.r.n as i64).0
    }
    /// The word is read again at horner1 and horner2 (`rom`); `N_BAD` no port shows.
    #[inline(always)]
    fn load_rom(&mut self, _: &Rom) {}
    #[inline(always)]
    fn step1(&self) -> Step1<i64> {
        Step1 {
            xs: self.r.p0,
            t: self.r.p2,
            beyond: false,
        }
    }
    #[inline(always)]
    fn set_step1(&mut self, s: &Step1<i64>) {
        (self.o.p0, self.o.p2) = (s.xs, s.t);
    }
    #[inline(always)]
    fn set_y(&mut self, _: i64) {}
    #[inline(always)]
    fn set_out(&mut self, v: i64) {
        self.o.p0 = v;
    }
    #[inline(always)]
    fn norm(&self, log: &Log2Unit) -> Norm<i64> {
        log.reread(self.r.p0, self.r.p1, self.r.p2)
    }
    #[inline(always)]
    fn set_norm(&mut self, n: &Norm<i64>) {
        (self.o.p0, self.o.p1, self.o.p2) = (n.k, n.r, n.idx);
    }
    #[inline(always)]
    fn lt(&self) -> i64 {
        self.r.p3
    }
    #[inline(always)]
    fn set_lt(&mut self, v: i64) {
        self.o.p3 = v;
    }
    #[inline(always)]
    fn l(&self) -> i64 {
        self.r.p0
    }
    #[inline(always)]
    fn set_l(&mut self, v: i64) {
        self.o.p0 = v;
    }
    #[inline(always)]
    fn p(&self) -> i64 {
        self.r.p0
    }
    #[inline(always)]
    fn set_p(&mut self, v: i64) {
        self.o.p0 = v;
    }
    #[inline(always)]
    fn split(&self, exp: &Exp2Unit) -> Split<i64> {
        Split {
            i: self.r.p0,
            r: self.r.p1,
            seg: exp.table.read(self.r.p2),
            idx: self.r.p2,
            beyond: false,
        }
    }
    #[inline(always)]
    fn set_split(&mut self, s: &Split<i64>) {
        (self.o.p0, self.o.p1, self.o.p2) = (s.i, s.r, s.idx);
    }
    #[inline(always)]
    fn et(&self) -> i64 {
        self.r.p3
    }
    #[inline(always)]
    fn set_et(&mut self, v: i64) {
        self.o.p3 = v;
    }
}

/// `cycle::Driver` runs on the fast pipeline as on the reference one (the export's fast path).
impl crate::models::cycle::PortModel for FastPipe {
    fn cycle(&self) -> u64 {
        self.cycle
    }
    fn step_ports(&mut self, i: &Inputs<Input>) -> Outputs<i64> {
        self.step(i.reset, i.ce, i.in_valid, &i.data).ports()
    }
}
