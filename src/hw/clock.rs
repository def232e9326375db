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

/// The input ports for one cycle.
#[derive(Clone, Copy, Debug, Default)]
pub struct Inputs<T> {
    pub reset: bool,
    pub ce: bool,
    pub in_valid: bool,
    pub data: T,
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
    valid: Vec<bool>,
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
            valid: vec![false; depth],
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
        !self.valid[..self.ii - 1].iter().any(|&v| v)
    }

    /// The outputs during the current cycle.
    pub fn outputs(&self) -> Outputs<K::Token> {
        let last = self.regs.len() - 1;
        Outputs {
            in_ready: self.in_ready(),
            out_valid: self.valid[last],
            data: self.regs[last],
        }
    }

    /// Register `i` and its valid bit (for waveforms).
    pub fn register(&self, i: usize) -> (&K::Token, bool) {
        (&self.regs[i], self.valid[i])
    }

    /// One clock cycle: returns the outputs seen during it, then applies the rising edge.
    pub fn step(&mut self, inp: &Inputs<K::Token>) -> Outputs<K::Token> {
        let out = self.outputs();
        self.cycle += 1;
        if inp.reset {
            self.valid.iter_mut().for_each(|v| *v = false);
            return out;
        }
        if !inp.ce {
            return out;
        }
        let ready = out.in_ready;
        if inp.in_valid && !ready {
            self.dropped += 1;
        }
        self.check_sharing();
        // From the last stage back, so each reads its predecessor's old value.
        for i in (1..self.regs.len()).rev() {
            if self.valid[i - 1] {
                let (before, from) = self.regs.split_at_mut(i);
                self.kernel.eval_into(i, &before[i - 1], &mut from[0]);
            }
            self.valid[i] = self.valid[i - 1];
        }
        let take = inp.in_valid && ready;
        if take {
            self.kernel.eval_into(0, &inp.data, &mut self.regs[0]);
        }
        self.valid[0] = take;
        out
    }

    /// Stage `i` is busy this cycle when the register before it holds a valid token.
    fn check_sharing(&mut self) {
        if self.ii == 1 {
            return;
        }
        let busy: Vec<&'static str> = (1..self.regs.len())
            .filter(|&i| self.valid[i - 1])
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
