//! The cycle-accurate model at work: the datapath's stages in the clocking machinery, driven
//! by a traffic pattern of bubbles (`in_valid` low), stalls (`ce` low) and resets, and
//! checked on every cycle against the bit-true model's outputs delayed by the pipeline.
//!
//! ```text
//!   inputs --> [pending] --in_valid/in_ready--> Pipeline<&Design> --out_valid/out--> compare
//!                 |                                                                   ^
//!                 +--(accepted: its bit-true output)--> expected FIFO ----------------+
//! ```
//!
//! A source holds its input (and `in_valid`) until the pipeline takes it; a transfer in
//! either direction happens on a cycle with `ce` high. On cycles without
//! a valid input the data ports carry random codes, so that a model or an RTL that let
//! invalid data through would show it. A reset flushes the tokens in flight; their expected
//! outputs are dropped from the FIFO and counted. The pattern, the check and the clock
//! loop are `models::traffic`'s ([`Drive`]); this file gives it the samples as an iterator
//! and the bubble codes drawn for the design's ports ([`bubble_input`]), and in the
//! traffic's default order (`Order::Vectors`) the stream defines the bytes of the exported
//! vector files.

use crate::device::config::FrontEnd;
use crate::device::datapath::{Input, Token};
use crate::device::design::Design;
use crate::hw::clock::{Inputs, Outputs, Pipeline};
pub use crate::models::traffic::Traffic;
use crate::models::traffic::{Checker, Draws, Drive, Source};
use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The ports during one cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CycleRecord {
    pub cycle: u64,
    pub reset: bool,
    pub ce: bool,
    pub in_valid: bool,
    pub input: Input,
    pub in_ready: bool,
    pub out_valid: bool,
    /// The output port: the last register's code while `out_valid`, 0 otherwise.
    pub out: i64,
}

/// Drives a port model with `(input, expected output code)` pairs and checks every output:
/// [`Drive`] over the pairs, one [`CycleRecord`] a cycle, in the traffic's order.
pub struct Driver<'a, I: Iterator<Item = (Input, i64)>, P: PortModel = Pipeline<&'a Design>> {
    pub pipe: P,
    drive: Drive<Samples<'a, I>, Draws>,
}

/// The samples of an iterator; a bubble cycle's data ports carry random codes of the
/// design's port widths ([`bubble_input`]).
struct Samples<'a, I> {
    design: &'a Design,
    inputs: I,
    /// The expected code of the last sample taken from `inputs`.
    last: i64,
}

impl<I: Iterator<Item = (Input, i64)>> Source for Samples<'_, I> {
    type Data = Input;
    const ENDS: bool = true;
    fn next(&mut self) -> Option<Input> {
        let (i, e) = self.inputs.next()?;
        self.last = e;
        Some(i)
    }
    fn expected(&self, _: Input) -> i64 {
        self.last
    }
    fn bubble(&mut self, _: u64, rng: &mut Xoshiro256PlusPlus) -> Input {
        bubble_input(self.design, rng)
    }
}

/// Random codes for the data ports of a cycle without a valid input, eleven draws from
/// `rng` (the bench's lists of garbage codes are drawn so too).
pub fn bubble_input(d: &Design, rng: &mut Xoshiro256PlusPlus) -> Input {
    let f = &d.fmt;
    let mut v = [[0i64; 3]; 3];
    for row in v.iter_mut() {
        for c in row.iter_mut() {
            *c = f.vin.from_bits(rng.next_u64());
        }
    }
    Input {
        v,
        // Drawn in every mode, so that the stream of random numbers does not depend on it.
        x: {
            let bits = rng.next_u64();
            d.x_port().map_or(0, |x| x.from_bits(bits))
        },
        n: (rng.next_u64() & ((1 << d.w_n()) - 1)) as u32,
    }
}

/// What the driver steps: a port-level cycle-accurate model. The reference pipeline
/// (`clock::Pipeline<&Design>`, the default, which the waveform reads) and the fast one
/// (`models::fast::FastPipe`, which the export's fast path drives) both are.
pub trait PortModel {
    /// Cycles stepped so far.
    fn cycle(&self) -> u64;
    /// One clock: the output ports as seen during it (from the registers before the edge:
    /// `in_ready`, `out_valid`, and as `data` the last register's code, whatever
    /// `out_valid`).
    fn step_ports(&mut self, i: &Inputs<Input>) -> Outputs<i64>;
}

impl PortModel for Pipeline<&Design> {
    fn cycle(&self) -> u64 {
        self.cycle
    }
    fn step_ports(&mut self, i: &Inputs<Input>) -> Outputs<i64> {
        let token = Token {
            input: i.data,
            ..Token::default()
        };
        let o = self.step(&i.with(token));
        Outputs {
            in_ready: o.in_ready,
            out_valid: o.out_valid,
            data: o.data.out,
        }
    }
}

impl<'a, I: Iterator<Item = (Input, i64)>> Driver<'a, I> {
    /// The driver on the reference pipeline.
    pub fn new(design: &'a Design, inputs: I, traffic: Traffic) -> Self {
        Driver::with_pipe(design, Pipeline::new(design), inputs, traffic)
    }
}

impl<'a, I: Iterator<Item = (Input, i64)>, P: PortModel> Driver<'a, I, P> {
    /// The driver on another port-level model of `design`.
    pub fn with_pipe(design: &'a Design, pipe: P, inputs: I, traffic: Traffic) -> Self {
        let source = Samples {
            design,
            inputs,
            last: 0,
        };
        Driver {
            pipe,
            drive: Drive::new(source, &traffic, Draws::of(&traffic)),
        }
    }

    /// The outputs checked against the bit-true codes: compared, mismatches, flushed,
    /// accepted.
    pub fn check(&self) -> &Checker {
        &self.drive.check
    }
}

impl<I: Iterator<Item = (Input, i64)>, P: PortModel> Iterator for Driver<'_, I, P> {
    type Item = CycleRecord;

    /// Runs one cycle; `None` once every input has been taken and every output checked.
    fn next(&mut self) -> Option<CycleRecord> {
        let cycle = self.pipe.cycle();
        let pipe = &mut self.pipe;
        let p = self.drive.cycle(cycle, |i| pipe.step_ports(i))?;
        Some(CycleRecord {
            cycle,
            reset: p.reset,
            ce: p.ce,
            in_valid: p.in_valid,
            input: p.data,
            in_ready: p.in_ready,
            out_valid: p.out_valid,
            out: p.out,
        })
    }
}

/// The names and widths of the signals the waveform records: the ports (named as in
/// `rtl_model/brdf_unit.v`) and each stage's register.
pub fn signals(d: &Design) -> Vec<(String, u32)> {
    let f = &d.fmt;
    let mut s: Vec<(String, u32)> = ["rst", "ce", "in_valid", "in_ready"]
        .iter()
        .map(|n| (n.to_string(), 1))
        .collect();
    s.push(("in_exp".into(), d.w_n()));
    for v in input_vectors(d) {
        for c in ["x", "y", "z"] {
            s.push((format!("in_{v}_{c}"), f.vin.width()));
        }
    }
    if let Some(x) = d.x_port() {
        s.push(("in_x".into(), x.width()));
    }
    s.push(("out_valid".into(), 1));
    s.push(("out".into(), f.out.width()));
    for (k, cut) in d.stages.iter().zip(&d.cuts) {
        let st = k.name();
        // A cut stage's registers before its last: their valid bits (the data there is
        // the block's partial results in the RTL, which the model does not form);
        // angle_root's, up to w_s + 1 of them, as one vector (bit k - 1: c<k>).
        if k.info().cut_valids_as_vector && cut.depth > 1 {
            s.push((format!("{st}_c_valid"), cut.depth as u32 - 1));
        } else {
            for c in 1..cut.depth {
                s.push((format!("{st}_c{c}_valid"), 1));
            }
        }
        s.push((format!("{st}_valid"), 1));
        for (field, w) in d.stage_fields(*k) {
            s.push((format!("{st}_{field}"), w));
        }
    }
    s
}

/// The vector ports a configuration uses.
pub fn input_vectors(d: &Design) -> &'static [&'static str] {
    match d.cfg.model {
        _ if !d.has_vectors() => &[],
        FrontEnd::Blinn => &["n", "h"],
        FrontEnd::Phong => &["n", "l", "v"],
    }
}

/// The values of [`signals`] during a cycle: `regs` is [`register_values`] taken before the
/// cycle's rising edge (that is, before the `Driver` step that produced `r`).
pub fn values(d: &Design, regs: &[u64], r: &CycleRecord) -> Vec<u64> {
    let mut v = vec![
        r.reset as u64,
        r.ce as u64,
        r.in_valid as u64,
        r.in_ready as u64,
    ];
    v.push(r.input.n as u64);
    let vin = d.fmt.vin;
    for i in 0..input_vectors(d).len() {
        for c in 0..3 {
            v.push(vin.to_bits(r.input.v[i][c]));
        }
    }
    if let Some(x) = d.x_port() {
        v.push(x.to_bits(r.input.x));
    }
    v.push(r.out_valid as u64);
    v.push(r.out as u64);
    v.extend_from_slice(regs);
    v
}

/// The stage registers' values, in the order of [`signals`].
pub fn register_values(d: &Design, pipe: &Pipeline<&Design>) -> Vec<u64> {
    let mut v = Vec::new();
    let mut vector = 0u64;
    for (i, &(stage, last)) in d.registers.iter().enumerate() {
        let (t, valid) = pipe.register(i);
        if d.stages[stage].info().cut_valids_as_vector && d.cuts[stage].depth > 1 {
            // The c_valid vector, then the last register's bit.
            let k = i - d
                .registers
                .iter()
                .position(|r| r.0 == stage)
                .expect("a register");
            if !last {
                vector |= (valid as u64) << k;
                continue;
            }
            v.push(vector);
        }
        v.push(valid as u64);
        if !last {
            continue;
        }
        d.stage_values(d.stages[stage], t, &mut v);
    }
    v
}
