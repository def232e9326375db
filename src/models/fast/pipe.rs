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
use crate::hw::clock::initiation_interval;
use crate::models::cycle::Traffic;
/// A pipeline register of [`FastPipe`]: what the stages after it need, in a few slots.
///
/// | after stage | `v` | `p0` | `p1` | `p2` |
/// |---|---|---|---|---|
/// | dot | inputs | d | | |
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
/// (the word is a function of the address), in fewer bytes.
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
/// `Design::stages`, one [`Reg`] per stage, the valid bits in a mask. One [`FastPipe::step`]
/// is one clock, with the semantics of `clock::Pipeline::step` (outputs from the registers,
/// then the edge: synchronous reset clears the valid bits, `ce = 0` holds everything, a
/// register loads only when its incoming valid bit is set, `in_ready` is low while an
/// accepted token is younger than the initiation interval). Resource conflicts are not
/// counted: the reference pipeline checks those.
#[derive(Clone, Debug)]
pub struct FastPipe {
    fast: Fast,
    depth: usize,
    regs: [Reg; MAX_DEPTH],
    valid: u32,
    /// Valid bits that hold `in_ready` low: the first `ii - 1` registers.
    busy_mask: u32,
    /// A cut design's further registers (`Design::registers` beyond one per stage), as a
    /// delay line after the last stage: the ports see the same (see `tail_step`).
    tail: Tail,
    pub cycle: u64,
}

/// The registers a cut design has beyond one per stage. At the ports, a token's extra
/// cycles inside cut stages are the same as extra registers after the last stage: every
/// register moves on the same enabled edges, reset clears every valid bit, and `in_ready`
/// reads the first register only, which the cuts do not move.
#[derive(Clone, Debug)]
struct Tail {
    len: usize,
    valid: u64,
    /// Codes, register 0 first (the one after the last stage).
    codes: Vec<i64>,
}

/// What [`FastPipe::drive`] saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DriveStats {
    pub cycles: u64,
    pub accepted: u64,
    pub compared: u64,
    pub mismatches: u64,
    pub flushed: u64,
    /// Expected outputs still in flight at the end.
    pub in_flight: u64,
}

impl FastPipe {
    pub fn new(d: &Design) -> FastPipe {
        let ii = initiation_interval(&d);
        FastPipe {
            fast: Fast::new(d),
            depth: d.stages.len(),
            regs: [Reg::default(); MAX_DEPTH],
            valid: 0,
            busy_mask: (1u32 << (ii - 1)) - 1,
            tail: Tail {
                len: d.latency() - d.stages.len(),
                valid: 0,
                codes: vec![0; d.latency() - d.stages.len()],
            },
            cycle: 0,
        }
    }

    pub fn latency(&self) -> usize {
        self.depth + self.tail.len
    }

    /// `in_ready` during the current cycle.
    #[inline]
    pub fn in_ready(&self) -> bool {
        self.valid & self.busy_mask == 0
    }

    /// The outputs during the current cycle.
    #[inline]
    pub fn outputs(&self) -> PipeOut {
        let last = self.depth - 1;
        if self.tail.len > 0 {
            let t = self.tail.len - 1;
            return PipeOut {
                in_ready: self.in_ready(),
                out_valid: self.tail.valid >> t & 1 == 1,
                out: self.tail.codes[t],
            };
        }
        PipeOut {
            in_ready: self.in_ready(),
            out_valid: self.valid >> last & 1 == 1,
            out: self.regs[last].p0,
        }
    }

    /// The tail's enabled edge, from the last stage's register before the edge.
    #[inline(always)]
    fn tail_step(&mut self) {
        let t = &mut self.tail;
        let last = self.depth - 1;
        for j in (1..t.len).rev() {
            if t.valid >> (j - 1) & 1 == 1 {
                t.codes[j] = t.codes[j - 1];
            }
        }
        let v = self.valid >> last & 1;
        if v == 1 {
            t.codes[0] = self.regs[last].p0;
        }
        t.valid = ((t.valid << 1) | v as u64) & ((1u64 << t.len) - 1);
    }

    /// Register `i` and its valid bit.
    pub fn register(&self, i: usize) -> (&Reg, bool) {
        (&self.regs[i], self.valid >> i & 1 == 1)
    }

    /// One clock cycle; returns the outputs seen during it.
    pub fn step(&mut self, reset: bool, ce: bool, in_valid: bool, input: &Input) -> PipeOut {
        dispatch!(self.fast, |FE, ARG| self
            .step_mono::<FE, ARG>(reset, ce, in_valid, input))
    }

    /// Drives the pipeline for `cycles` cycles with the traffic `traffic` (its own draw of
    /// the random stream: `ce` and the source's offer from one 64-bit draw a cycle, which the
    /// bench's Verilator harness reproduces), from memory: the source offers `samples` in
    /// order (round and round) with bubbles and holds each until it is taken, the data ports
    /// carry `garbage` codes while `in_valid` is low, and every output taken (`out_valid` and
    /// `ce`) is compared with `expected` (the bit-true codes of `samples`) through a FIFO that
    /// a reset flushes.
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
        drive_ports(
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
                (
                    ready,
                    self.step_mono::<FE, ARG>(reset, ce, pending.is_some(), input),
                )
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
        if reset {
            self.valid = 0;
            self.tail.valid = 0;
            return out;
        }
        if !ce {
            return out;
        }
        if self.tail.len > 0 {
            self.tail_step();
        }
        // From the last stage back, so each reads its predecessor's old value.
        for i in (1..depth).rev() {
            if self.valid >> (i - 1) & 1 == 1 {
                let prev = self.regs[i - 1];
                self.regs[i] = self.stage(stages[i], &prev);
            }
        }
        let take = in_valid && out.in_ready;
        if take {
            self.regs[0] = self.stage(stages[0], &Reg::from_input(input));
        }
        self.valid = ((self.valid << 1) | take as u32) & ((1u32 << depth) - 1);
        out
    }

    /// One stage's logic on the compact register (see [`Reg`] for the slots): the blocks
    /// of `Design::eval_stage`. Overflow events are not kept: the ports do not show them.
    #[inline(always)]
    fn stage(&self, kind: StageKind, r: &Reg) -> Reg {
        let d = &self.fast.d;
        let mut o = *r;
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
            (_, Back::Paper(p)) => paper_stage(p, kind, r, &mut o, d.w.w_out),
            (_, Back::Explog(x)) => explog_stage(x, kind, r, &mut o, d.w.w_out),
        }
        o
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

/// The driving loop of the fast port-level models (`FastPipe::drive`, `TimingPipe::drive`):
/// the traffic of `t` drawn from its own stream (`ce` and the source's offer from one
/// 64-bit draw a cycle, which the bench's Verilator harness reproduces), the source
/// offering sample indices `0, 1, ...` round and round over `expected.len()` and holding
/// each until it is taken, and every output taken (`out_valid` and `ce`) compared with the
/// expected code through a FIFO that a reset flushes. `cycle` is called once per clock with
/// the clock's number (counting from `start`, the model's own count), `reset`, `ce` and the
/// offered index, and returns the model's `in_ready` before the edge and the outputs seen
/// during the cycle.
#[inline(always)]
pub(super) fn drive_ports(
    start: u64,
    expected: &[u16],
    t: &Traffic,
    cycles: u64,
    mut cycle: impl FnMut(u64, bool, bool, Option<usize>) -> (bool, PipeOut),
) -> DriveStats {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(t.seed ^ Traffic::SALT);
    let thr = |p: f64| (p.clamp(0.0, 1.0) * 4_294_967_296.0) as u64;
    let (ce_thr, valid_thr) = (thr(t.p_ce), thr(t.p_valid));
    let (mid, mid_end) = match t.mid_reset_at {
        Some(m) => (m, m + 2),
        None => (u64::MAX, u64::MAX),
    };
    // In flight: at most one per register plus the one taken this cycle.
    const FIFO: usize = 16;
    let mut fifo = [0u16; FIFO];
    let (mut head, mut len) = (0usize, 0usize);
    let mut st = DriveStats::default();
    let mut pending: Option<usize> = None;
    let mut next = 0usize;
    for c in start..start + cycles {
        let r = rng.next_u64();
        if pending.is_none() && (r >> 32) < valid_thr {
            pending = Some(next);
            next += 1;
            if next == expected.len() {
                next = 0;
            }
        }
        let reset = c < t.reset_cycles || (c >= mid && c < mid_end);
        let ce = (r & 0xffff_ffff) < ce_thr;
        let (ready, o) = cycle(c, reset, ce, pending);
        let accepted = !reset && ce && pending.is_some() && ready;
        if o.out_valid && ce {
            st.compared += 1;
            if len == 0 || fifo[head] as i64 != o.out {
                st.mismatches += 1;
            }
            if len > 0 {
                head = (head + 1) % FIFO;
                len -= 1;
            }
        }
        if reset {
            st.flushed += len as u64;
            len = 0;
        }
        if accepted {
            let i = pending.take().expect("in_valid");
            fifo[(head + len) % FIFO] = expected[i];
            len += 1;
            st.accepted += 1;
        }
    }
    st.cycles = cycles;
    st.in_flight = len as u64;
    st
}
