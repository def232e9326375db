//! Clocking machinery, independent of what the stages compute: a linear pipeline of
//! register stages with a valid bit each, a clock enable, a synchronous reset and an
//! input-ready handshake derived from the stages' shared resources.
//!
//! ```text
//!            in_ready                                               out_valid, out
//!   in_valid ---> [stage 0]-->|reg 0|-->[stage 1]-->|reg 1|--> ... -->|reg L-1|-->
//!   data
//! ```
//!
//! Each stage is a pure function of the register before it (a [`Kernel`]); one call of
//! [`Pipeline::step`] is one clock cycle: the outputs seen during the cycle come from the
//! registers, then the rising edge moves every token forward at once (computed from the old
//! register values, so no stage reads what another wrote in the same cycle).
//!
//! * `reset` (synchronous, priority over `ce`) clears every valid bit.
//! * `ce = 0` holds every register (back-pressure from the rest of the scene pipeline).
//! * A data register loads only when its incoming valid bit is set: bubbles leave it as it
//!   was (the RTL does the same, so waveforms compare register for register).
//! * Latency is the number of stages. The initiation interval is the largest number of
//!   stages that use one shared resource; `in_ready` is low while an accepted token is
//!   younger than that, so two tokens never need the resource in the same cycle.
//!
//! These rules (the valid bits, the busy mask behind `in_ready`, the reset that kills the
//! tokens in flight, the hold on `ce = 0`) are written once, in [`Valid`]: the reference
//! [`Pipeline`] and the fast port-level models (`models::fast::FastPipe`, `TimingPipe`)
//! all move their valid bits with [`Valid::edge`] and load a register where it says. One
//! place restates the rule on purpose: `models/fast/timing/words.rs` (`TimingPipe::drive`'s
//! fully pipelined blocks) computes 64 edges' valid bits at once as word arithmetic (a
//! reset clears them, an enabled edge shifts the take in) and hands the bits it ends with
//! back through [`Valid::shift`]; tests/fast.rs holds it equal to the edge-by-edge loop.
//! `TimingPipe` empties its ring of codes on the reset that `Valid::edge` applies, and the
//! testbench side (`models::traffic::Checker`, the Verilator harness's C++) flushes its
//! expected codes on the same reset: those are the consumers' FIFOs, not the kill.

/// The combinational content of a pipeline.
pub trait Kernel {
    /// What a pipeline register holds.
    type Token: Copy + Default;
    /// Number of stages (each followed by a register).
    fn depth(&self) -> usize;
    /// Stage `stage`'s logic, from the token in the register before it (or the input port).
    fn eval(&self, stage: usize, input: &Self::Token) -> Self::Token;
    /// [`Kernel::eval`] into a register: `*out = self.eval(stage, input)`, which a kernel
    /// whose stages write only their own fields can do with one copy and no return value
    /// (the pipeline calls this; a large token then moves once per stage, not twice).
    #[inline]
    fn eval_into(&self, stage: usize, input: &Self::Token, out: &mut Self::Token) {
        *out = self.eval(stage, input);
    }
    /// The shared hardware resource stage `stage` uses, if any.
    fn resource(&self, _stage: usize) -> Option<&'static str> {
        None
    }
}

/// Initiation interval from the structure: the most stages that use one resource.
pub fn initiation_interval<K: Kernel>(k: &K) -> usize {
    let names: Vec<_> = (0..k.depth()).filter_map(|s| k.resource(s)).collect();
    names
        .iter()
        .map(|n| names.iter().filter(|m| *m == n).count())
        .max()
        .unwrap_or(1)
        .max(1)
}

/// The valid bits of a pipeline of at most [`Valid::MAX_DEPTH`] registers (bit `i`:
/// register `i`), and the one rule that moves them on a rising edge. Every pipeline model
/// of the crate keeps its valid bits in one of these, so the models cannot disagree about
/// when a token is taken, moves, is held or is killed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Valid {
    bits: u64,
    /// The registers whose valid bit holds `in_ready` low: the first `ii - 1`.
    busy: u64,
    /// The registers that exist (`depth` low bits).
    keep: u64,
}

impl Valid {
    /// The most registers one mask holds.
    pub const MAX_DEPTH: usize = 64;

    /// Every valid bit clear (the power-up state), for `depth` registers and initiation
    /// interval `ii`.
    pub fn new(depth: usize, ii: usize) -> Valid {
        assert!((1..=Self::MAX_DEPTH).contains(&depth), "depth {depth}");
        assert!((1..=depth.max(1)).contains(&ii), "interval {ii}");
        Valid {
            bits: 0,
            busy: (1u64 << (ii - 1)) - 1,
            keep: u64::MAX >> (64 - depth),
        }
    }

    /// `in_ready`: no valid token in the first `ii - 1` registers.
    #[inline(always)]
    pub fn in_ready(&self) -> bool {
        self.bits & self.busy == 0
    }

    /// Whether `in_ready` can ever be low (an initiation interval above 1).
    #[inline(always)]
    pub fn can_stall(&self) -> bool {
        self.busy != 0
    }

    /// Register `i`'s valid bit.
    #[inline(always)]
    pub fn get(&self, i: usize) -> bool {
        self.bits >> i & 1 == 1
    }

    /// The last register's valid bit (`out_valid`).
    #[inline(always)]
    pub fn last(&self) -> bool {
        // The bits lie within `keep`: above `keep >> 1` only with the top one set.
        self.bits > self.keep >> 1
    }

    /// The valid bits, register 0 at bit 0.
    #[inline(always)]
    pub fn bits(&self) -> u64 {
        self.bits
    }

    /// One rising edge: a synchronous `reset` (priority over `ce`) clears every valid bit,
    /// killing the tokens in flight (the data registers keep what they hold); `ce = 0`
    /// holds every bit; otherwise the input is taken when `in_valid` and `in_ready`, and
    /// every valid bit moves one register on. Returns the registers that load on this
    /// edge: bit 0 where the input is taken, bit `i` where register `i` takes register
    /// `i - 1`'s token (a register loads only from a valid predecessor, so these are the
    /// new valid bits; 0 on a reset or a held edge).
    #[inline(always)]
    pub fn edge(&mut self, reset: bool, ce: bool, in_valid: bool) -> u64 {
        if reset {
            self.bits = 0;
            return 0;
        }
        if !ce {
            return 0;
        }
        let take = in_valid && self.in_ready();
        self.shift(take)
    }

    /// The enabled edge of [`Valid::edge`], `take` whether the input is taken (the caller
    /// has checked `in_ready`): the loads, which are the new valid bits.
    #[inline(always)]
    pub fn shift(&mut self, take: bool) -> u64 {
        self.bits = ((self.bits << 1) | take as u64) & self.keep;
        self.bits
    }

    /// [`Valid::shift`] where `ce` is high, a hold where it is low, without a branch (for
    /// loops that run many edges from masks): the loads, 0 on a held edge.
    #[inline(always)]
    pub fn shift_if(&mut self, ce: bool, take: bool) -> u64 {
        let shifted = ((self.bits << 1) | take as u64) & self.keep;
        self.bits = if ce { shifted } else { self.bits };
        if ce { shifted } else { 0 }
    }
}

/// The input ports for one cycle.
#[derive(Clone, Copy, Debug, Default)]
pub struct Inputs<T> {
    pub reset: bool,
    pub ce: bool,
    pub in_valid: bool,
    pub data: T,
}

impl<T> Inputs<T> {
    /// The same control inputs with other data (a model whose register token wraps the
    /// port's data).
    #[inline(always)]
    pub fn with<U>(&self, data: U) -> Inputs<U> {
        Inputs {
            reset: self.reset,
            ce: self.ce,
            in_valid: self.in_valid,
            data,
        }
    }
}

/// The output ports during one cycle (all driven from registers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outputs<T> {
    pub in_ready: bool,
    pub out_valid: bool,
    /// The last register's token (meaningful only with `out_valid`).
    pub data: T,
}

/// A pipeline of `K::depth()` register stages.
#[derive(Clone, Debug)]
pub struct Pipeline<K: Kernel> {
    pub kernel: K,
    regs: Vec<K::Token>,
    valid: Valid,
    ii: usize,
    /// Cycles stepped so far.
    pub cycle: u64,
    /// Enabled cycles with `in_valid` high while `in_ready` was low: the input was not taken
    /// (a source holds it and offers it again).
    pub dropped: u64,
    /// Cycles in which two valid tokens used one shared resource (must stay 0).
    pub conflicts: u64,
}

impl<K: Kernel> Pipeline<K> {
    /// A pipeline in its power-up state: every valid bit clear.
    pub fn new(kernel: K) -> Self {
        let depth = kernel.depth();
        let ii = initiation_interval(&kernel);
        Pipeline {
            kernel,
            regs: vec![K::Token::default(); depth],
            valid: Valid::new(depth, ii),
            ii,
            cycle: 0,
            dropped: 0,
            conflicts: 0,
        }
    }

    pub fn latency(&self) -> usize {
        self.regs.len()
    }

    pub fn initiation_interval(&self) -> usize {
        self.ii
    }

    /// `in_ready`: no accepted token is younger than the initiation interval.
    pub fn in_ready(&self) -> bool {
        self.valid.in_ready()
    }

    /// The outputs during the current cycle.
    pub fn outputs(&self) -> Outputs<K::Token> {
        let last = self.regs.len() - 1;
        Outputs {
            in_ready: self.in_ready(),
            out_valid: self.valid.last(),
            data: self.regs[last],
        }
    }

    /// Register `i` and its valid bit (for waveforms).
    pub fn register(&self, i: usize) -> (&K::Token, bool) {
        (&self.regs[i], self.valid.get(i))
    }

    /// One clock cycle: returns the outputs seen during it, then applies the rising edge.
    pub fn step(&mut self, inp: &Inputs<K::Token>) -> Outputs<K::Token> {
        let out = self.outputs();
        self.cycle += 1;
        if !inp.reset && inp.ce {
            self.dropped += (inp.in_valid && !out.in_ready) as u64;
            self.check_sharing();
        }
        let load = self.valid.edge(inp.reset, inp.ce, inp.in_valid);
        // From the last stage back, so each reads its predecessor's old value.
        for i in (1..self.regs.len()).rev() {
            if load >> i & 1 == 1 {
                let (before, from) = self.regs.split_at_mut(i);
                self.kernel.eval_into(i, &before[i - 1], &mut from[0]);
            }
        }
        if load & 1 == 1 {
            self.kernel.eval_into(0, &inp.data, &mut self.regs[0]);
        }
        out
    }

    /// Stage `i` is busy this cycle when the register before it holds a valid token.
    fn check_sharing(&mut self) {
        if self.ii == 1 {
            return;
        }
        let busy: Vec<&'static str> = (1..self.regs.len())
            .filter(|&i| self.valid.get(i - 1))
            .filter_map(|i| self.kernel.resource(i))
            .collect();
        if busy.iter().enumerate().any(|(i, a)| busy[..i].contains(a)) {
            self.conflicts += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each stage adds its index + 1; stages 1 and 2 share a resource.
    struct Adder {
        depth: usize,
        shared: bool,
    }
    impl Kernel for Adder {
        type Token = u64;
        fn depth(&self) -> usize {
            self.depth
        }
        fn eval(&self, stage: usize, t: &u64) -> u64 {
            t * 10 + stage as u64 + 1
        }
        fn resource(&self, stage: usize) -> Option<&'static str> {
            (self.shared && (stage == 1 || stage == 2)).then_some("mul")
        }
    }

    fn run(p: &mut Pipeline<Adder>, ins: &[Inputs<u64>]) -> Vec<Outputs<u64>> {
        ins.iter().map(|i| p.step(i)).collect()
    }

    fn valid(v: u64) -> Inputs<u64> {
        Inputs {
            reset: false,
            ce: true,
            in_valid: true,
            data: v,
        }
    }

    #[test]
    fn first_valid_output_appears_after_depth_cycles() {
        let mut p = Pipeline::new(Adder {
            depth: 3,
            shared: false,
        });
        let mut ins = vec![valid(7)];
        ins.extend(
            std::iter::repeat_n(Inputs::default(), 5).map(|mut i: Inputs<u64>| {
                i.ce = true;
                i
            }),
        );
        let outs = run(&mut p, &ins);
        let first = outs.iter().position(|o| o.out_valid).unwrap();
        assert_eq!(first, 3);
        assert_eq!(outs[3].data, 7123);
        assert_eq!(outs.iter().filter(|o| o.out_valid).count(), 1);
    }

    #[test]
    fn clock_enable_holds_and_reset_clears() {
        let mut p = Pipeline::new(Adder {
            depth: 2,
            shared: false,
        });
        p.step(&valid(1));
        let hold = Inputs {
            ce: false,
            ..valid(9)
        };
        for _ in 0..4 {
            let o = p.step(&hold);
            assert!(!o.out_valid);
        }
        let o = p.step(&Inputs {
            in_valid: false,
            ..valid(0)
        });
        assert!(!o.out_valid);
        assert!(p.outputs().out_valid && p.outputs().data == 112);
        p.step(&Inputs {
            reset: true,
            ..valid(5)
        });
        assert!(!p.outputs().out_valid);
        assert!(!p.register(0).1);
    }

    /// [`Valid::edge`] against the rule written out on a vector of bits (reset clears,
    /// `ce = 0` holds, a take needs `in_ready`, every bit moves one on), on a pseudo-random
    /// sequence of ports, for each depth and interval; `shift_if` is the same enabled edge.
    #[test]
    fn the_valid_rule_equals_the_rule_on_a_vector_of_bits() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for depth in [1, 2, 5, 48, 64] {
            for ii in [1, 2, 3].into_iter().filter(|&i| i <= depth) {
                let mut v = Valid::new(depth, ii);
                let mut w = v;
                let mut bits = vec![false; depth];
                for _ in 0..2000 {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    let (reset, ce, in_valid) = (x & 31 == 0, x & 6 != 0, x & 8 != 0);
                    let ready = !bits[..ii - 1].iter().any(|&b| b);
                    assert_eq!(v.in_ready(), ready);
                    let load = v.edge(reset, ce, in_valid);
                    if reset {
                        bits.iter_mut().for_each(|b| *b = false);
                        w = v;
                    } else {
                        let got = w.shift_if(ce, ce && in_valid && w.in_ready());
                        assert_eq!(got, load);
                        if ce {
                            bits.rotate_right(1);
                            bits[0] = in_valid && ready;
                        }
                    }
                    let want: u64 = bits.iter().enumerate().map(|(i, &b)| (b as u64) << i).sum();
                    assert_eq!(v.bits(), want);
                    assert_eq!(load, if reset || !ce { 0 } else { want });
                    assert_eq!(w, v);
                    assert_eq!(v.last(), bits[depth - 1]);
                }
            }
        }
    }

    #[test]
    fn shared_resource_gives_interval_two_and_no_conflicts() {
        let mut p = Pipeline::new(Adder {
            depth: 4,
            shared: true,
        });
        assert_eq!(p.initiation_interval(), 2);
        let mut accepted = 0;
        for c in 0..100u64 {
            let ready = p.in_ready();
            p.step(&valid(c));
            accepted += ready as u32;
        }
        assert_eq!(accepted, 50);
        assert_eq!(p.dropped, 50);
        assert_eq!(p.conflicts, 0);
        let q = Pipeline::new(Adder {
            depth: 4,
            shared: false,
        });
        assert_eq!(q.initiation_interval(), 1);
    }
}
