//! The fast cycle-accurate model, `FastPipe`: the stage boundaries of `Design::stages`, a
//! compact register per stage ([`Reg`]), the valid bits in one mask, `ce`, reset and
//! `in_ready`, each stage the blocks of `Design::eval_stage` through [`super::Fast`]'s design.
//! Apart from `fast/mod.rs` (the bit-true paths) because it schedules the same blocks by
//! the clock rather than by the sample.

use super::{Fast, arg_mode, front_end, unit};
use crate::device::blocks::clamp::clamp;
use crate::device::blocks::horner::Step1;
use crate::device::blocks::reflect::Reflect;
use crate::device::datapath::{Input, flag};
use crate::device::datapath::{MAX_DEPTH, StageKind, stage_list};
use crate::device::design::Design;
use crate::device::units::{Argument, Back, Explog, Paper};
use crate::hw::clock::{Valid, initiation_interval};
use crate::models::traffic::{DriveStats, Traffic, drive_packed};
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

    /// Drives the pipeline for `cycles` cycles with the traffic `traffic` in the packed
    /// order (`traffic::drive_packed`), from memory: the source offers `samples` in order
    /// (round and round) with bubbles and holds each until it is taken, the data ports
    /// carry `garbage` codes while `in_valid` is low, and every output taken is compared
    /// with `expected` (the bit-true codes of `samples`).
    pub fn drive(
        &mut self,
        samples: &[Input],
        expected: &[u16],
        garbage: &[Input],
        traffic: &Traffic,
        cycles: u64,
    ) -> DriveStats {
        assert!(!samples.is_empty() && samples.len() == expected.len() && !garbage.is_empty());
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
        drive_packed(
            self.cycle,
            expected,
            t,
            cycles,
            |cycle, reset, ce, pending| {
                let input = match pending {
                    Some(i) => &samples[i],
                    None => &garbage[cycle as usize % garbage.len()],
                };
                let ready = self.in_ready();
                let o = self.step_mono::<FE, ARG>(reset, ce, pending.is_some(), input);
                (ready, (o.out_valid, o.out))
            },
        )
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
    /// into `o`: the blocks of `Design::eval_stage`. Overflow events are not kept: the
    /// ports do not show them. The vectors move on only where a later stage reads them
    /// (`dot_ln`, `reflect`: 72 bytes a stage otherwise, most of a stage's copying); the
    /// other registers' `v` keep whatever they held.
    #[inline(always)]
    fn stage(fast: &Fast, kind: StageKind, r: &Reg, o: &mut Reg) {
        let d = &fast.d;
        if matches!(kind, StageKind::DotLn | StageKind::Reflect) {
            o.v = r.v;
        }
        (o.n, o.flags) = (r.n, r.flags);
        (o.p0, o.p1, o.p2, o.p3) = (r.p0, r.p1, r.p2, r.p3);
        let mut ev = 0i64;
        let v = &r.v;
        let f = &d.front;
        match (kind, &d.back) {
            (StageKind::Dot, _) => o.p0 = f.dot.eval(&v[0], &v[1], &mut ev),
            (StageKind::DotLn, _) => o.p0 = f.dot.eval(&v[1], &v[0], &mut ev),
            (StageKind::Reflect, _) => {
                o.v[1] = f.reflect.eval(r.p0, &v[0], &v[1], &mut ev);
                o.flags |= flag::one(Reflect::behind(r.p0), flag::LIGHT_BEHIND);
            }
            (StageKind::DotVr, _) => {
                let behind = r.flags & flag::LIGHT_BEHIND != 0;
                o.p0 = Reflect::cull(behind, f.dot.eval(&v[2], &v[1], &mut ev));
            }
            (_, Back::Paper(p)) => paper_stage(p, kind, r, o, d.w.w_out),
            (_, Back::Explog(x)) => explog_stage(x, kind, r, o, d.w.w_out),
        }
    }
}

/// A paper-unit stage of [`FastPipe::stage`].
#[inline(always)]
fn paper_stage(p: &Paper, kind: StageKind, r: &Reg, o: &mut Reg, w_out: u32) {
    let mut ev = 0i64;
    match (kind, &p.arg) {
        (StageKind::AngleRoot, Argument::Angle(a)) => {
            let root = a.root(r.p0, &mut ev);
            o.flags |= flag::one(root.back, flag::BACK);
            o.p0 = root.s;
            o.p1 = root.q;
        }
        (StageKind::AngleX, Argument::Angle(a)) => o.p0 = a.angle(r.p0, r.p1, &mut ev),
        (StageKind::CosineT, Argument::Cosine(c)) => {
            let c = c.eval(r.p0, &mut ev);
            o.flags |= flag::one(c.back, flag::BACK);
            o.p0 = c.t;
        }
        (StageKind::Horner1, _) => {
            let (w, _) = p.rom.read_lanes(r.n as i64);
            let s1 = p.horner.step1(r.p0, &w, &mut ev);
            o.flags |= flag::one(s1.beyond, flag::BEYOND);
            o.p0 = s1.xs;
            o.p2 = s1.t;
        }
        (StageKind::Horner2, _) => {
            let (w, _) = p.rom.read_lanes(r.n as i64);
            let s1 = Step1 {
                xs: r.p0,
                t: r.p2,
                beyond: false,
            };
            let y = p.horner.step2(&s1, w.c, &mut ev);
            let kill = r.flags & (flag::BACK | flag::BEYOND) != 0;
            o.p0 = clamp(y, kill, w_out);
        }
        // Fetch: the port's x is already in p0.
        _ => {}
    }
}

/// An explog-unit stage of [`FastPipe::stage`].
#[inline(always)]
fn explog_stage(x: &Explog, kind: StageKind, r: &Reg, o: &mut Reg, w_out: u32) {
    let mut ev = 0i64;
    match kind {
        StageKind::LogNorm => {
            let nm = x.log.norm(r.p0);
            o.flags |= flag::one(nm.back, flag::BACK);
            (o.p0, o.p1, o.p2) = (nm.k, nm.r, nm.idx);
        }
        StageKind::LogT => {
            let nm = x.log.reread(r.p0, r.p1, r.p2);
            o.p3 = x.log.step1(&nm, &mut ev);
        }
        StageKind::LogL => {
            let c = x.log.table.read(r.p2).c;
            o.p0 = x.log.step2(r.p3, r.p1, c, r.p0, &mut ev);
        }
        StageKind::MulN => {
            let (p, bad) = x.mul.eval(r.p0, r.n as i64, &mut ev);
            o.flags |= flag::one(bad, flag::N_BAD);
            o.p0 = p;
        }
        StageKind::ExpT => {
            let s = x.exp.split(r.p0);
            o.flags |= flag::one(s.beyond, flag::BEYOND);
            o.p3 = x.exp.step1(&s, &mut ev);
            (o.p0, o.p1, o.p2) = (s.i, s.r, s.idx);
        }
        StageKind::ExpY => {
            let c = x.exp.table.read(r.p2).c;
            let y = x.exp.step2(r.p3, r.p1, c, r.p0, &mut ev);
            let kill = r.flags & (flag::BACK | flag::BEYOND | flag::N_BAD) != 0;
            o.p0 = clamp(y, kill, w_out);
        }
        _ => {}
    }
}

/// `cycle::Driver` runs on the fast pipeline as on the reference one (the export's fast path).
impl crate::models::cycle::PortModel for FastPipe {
    fn cycle(&self) -> u64 {
        self.cycle
    }
    fn in_ready(&self) -> bool {
        FastPipe::in_ready(self)
    }
    fn step_ports(
        &mut self,
        reset: bool,
        ce: bool,
        in_valid: bool,
        input: &Input,
    ) -> (bool, bool, i64) {
        let o = self.step(reset, ce, in_valid, input);
        (o.in_ready, o.out_valid, o.out)
    }
}
