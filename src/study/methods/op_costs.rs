//! The operators of each method's datapath at the nominal widths ([`Unit`], [`Stage`],
//! [`Ops`]), costed with the cost model's primitives, and the area, latency and clock of a
//! datapath at a clock period ([`Estimate`]).

use super::{Kind, N_MAX, W_ENTRY, W_ENTRY_LERP, W_N, W_NOM, W_OUT};
use crate::cost;
use serde::Serialize;

/// One arithmetic unit of a method's datapath, at its operand widths; it costs itself with
/// the cost model's primitives ([`crate::cost`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "unit")]
pub enum Unit {
    /// An `a` x `b` multiplier (a squarer when both operands are one signal), full width.
    Mul { a: u32, b: u32, signed: bool },
    /// An adder or subtractor with a `w`-bit result.
    Add { w: u32 },
    /// A `w`-bit magnitude comparator (counted with the adders).
    Cmp { w: u32 },
    /// A restoring array divider: `n`-bit quotient, `d`-bit divisor.
    Div { n: u32, d: u32 },
    /// A restoring square root of a `radicand`-bit integer, rounded.
    Sqrt { radicand: u32 },
    /// A barrel shifter of a `w`-bit value by up to `max_shift`, kept to `w_out` bits.
    Shift { w: u32, max_shift: u32, w_out: u32 },
    /// A synchronous ROM of `words` words of `width` bits.
    Rom { words: u32, width: u32 },
}

impl Unit {
    /// Area and delay from the cost model.
    pub fn block(&self) -> cost::Block {
        use cost::Operand;
        let op = |w: u32, s: bool| {
            if s {
                Operand::signed(w)
            } else {
                Operand::unsigned(w)
            }
        };
        match *self {
            Unit::Mul { a, b, signed } => cost::mul(op(a, signed), op(b, signed)),
            Unit::Add { w } => cost::add(w),
            Unit::Cmp { w } => cost::cmp(w),
            Unit::Div { n, d } => cost::div(n, d),
            Unit::Sqrt { radicand } => cost::isqrt(radicand, true),
            Unit::Shift {
                w,
                max_shift,
                w_out,
            } => cost::barrel_shift(w, max_shift, w_out),
            Unit::Rom { words, width } => cost::rom(u64::from(words), width).1,
        }
    }
}

/// One pipeline stage: steps in series, each a set of units side by side, then a register
/// of `reg_bits`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Stage {
    pub name: &'static str,
    pub steps: Vec<Vec<Unit>>,
    pub reg_bits: u32,
}

impl Stage {
    pub(super) fn new(name: &'static str, steps: Vec<Vec<Unit>>, reg_bits: u32) -> Stage {
        Stage {
            name,
            steps,
            reg_bits,
        }
    }

    /// The combinational logic of the stage (steps chained, units beside each other).
    pub fn block(&self) -> cost::Block {
        self.steps.iter().fold(cost::Block::NONE, |acc, step| {
            acc.then(
                step.iter()
                    .fold(cost::Block::NONE, |s, u| s.beside(u.block())),
            )
        })
    }
}

/// A method's datapath.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Ops {
    pub stages: Vec<Stage>,
    /// What the counts leave out, for the reader.
    pub note: &'static str,
}

/// A datapath's cost at a clock period.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// Logic, ROMs and pipeline registers.
    pub cost: cost::Cost,
    pub latency_cycles: usize,
    pub fmax_mhz: f64,
}

impl Ops {
    pub fn units(&self) -> impl Iterator<Item = &Unit> {
        self.stages.iter().flat_map(|s| s.steps.iter().flatten())
    }
    pub fn multipliers(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Mul { .. }))
            .count()
    }
    /// Adders, subtractors and comparators.
    pub fn adders(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Add { .. } | Unit::Cmp { .. }))
            .count()
    }
    pub fn dividers(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Div { .. }))
            .count()
    }
    pub fn square_roots(&self) -> usize {
        self.units()
            .filter(|u| matches!(u, Unit::Sqrt { .. }))
            .count()
    }
    pub fn rom_bits(&self) -> u64 {
        self.units()
            .map(|u| match u {
                Unit::Rom { words, width } => u64::from(*words) * u64::from(*width),
                _ => 0,
            })
            .sum()
    }
    /// Whether there is a datapath at all (`pow` is the software reference).
    pub fn is_hardware(&self) -> bool {
        !self.stages.is_empty()
    }

    /// The longest stage's combinational delay, ns.
    pub fn critical_ns(&self) -> f64 {
        self.stages
            .iter()
            .map(|s| s.block().delay_ns)
            .fold(0.0, f64::max)
    }

    /// Area, latency and clock rate when every stage is cut into as many cycles as it needs
    /// to fit `period_ns` of combinational delay (ideal retiming; each extra cut costs the
    /// stage's register again). `None` for a method without a datapath.
    pub fn estimate(&self, period_ns: f64, part: cost::Part) -> Option<Estimate> {
        if !self.is_hardware() {
            return None;
        }
        let (mut c, mut cycles, mut worst) = (cost::Cost::ZERO, 0usize, 0f64);
        for s in &self.stages {
            let b = s.block();
            let k = (b.delay_ns / period_ns).ceil().max(1.0);
            c += b.cost + cost::reg(s.reg_bits) * k;
            cycles += k as usize;
            worst = worst.max(b.delay_ns / k);
        }
        Some(Estimate {
            cost: c,
            latency_cycles: cycles,
            fmax_mhz: part.fmax_mhz(worst),
        })
    }
}

/// The angle unit at the nominal widths, as the device builds it (`angle_unit`): stage 1
/// `u = 1 - d`, `s = sqrt(2u)` beside `p = k1 + k2 (2u)`, `q = p (2u)`; stage 2
/// `x = s (1 + q)`, with `extra` units (a ROM read) beside.
fn angle_unit_stages(extra: Vec<Unit>) -> Vec<Stage> {
    let w = W_NOM;
    let (fd, fk) = (w + 6, w + 3);
    let mut last = vec![Unit::Add { w: w + 2 }];
    last.extend(extra);
    vec![
        Stage::new(
            "angle_root",
            vec![
                vec![Unit::Add { w: fd }],
                vec![
                    Unit::Sqrt { radicand: 2 * w },
                    Unit::Mul {
                        a: fk,
                        b: fd + 1,
                        signed: false,
                    },
                ],
                vec![Unit::Add { w: fk }],
                vec![Unit::Mul {
                    a: fk,
                    b: fd + 1,
                    signed: false,
                }],
            ],
            w + 1 + w + 1 + W_N + 1,
        ),
        Stage::new(
            "angle_x",
            vec![
                last,
                vec![Unit::Mul {
                    a: w + 1,
                    b: w + 2,
                    signed: false,
                }],
            ],
            w + W_N + 1,
        ),
    ]
}

/// Horner's two steps `t = A x' + B`, `y = t x' + C` with the cut comparator and the per-n
/// shift, at the nominal widths; `pre` units (a subtraction `x - x_k`) ahead of the shift.
fn horner_stages(pre: Vec<Unit>) -> Vec<Stage> {
    let w = W_NOM;
    let mut first: Vec<Vec<Unit>> = Vec::new();
    if !pre.is_empty() {
        first.push(pre);
    }
    first.push(vec![
        Unit::Cmp { w },
        Unit::Shift {
            w,
            max_shift: 8,
            w_out: w + 2,
        },
    ]);
    first.push(vec![Unit::Mul {
        a: w,
        b: w + 2,
        signed: true,
    }]);
    first.push(vec![Unit::Add { w: w + 4 }]);
    vec![
        Stage::new("horner1", first, w + 4 + w + 2 + w + 1),
        Stage::new(
            "horner2",
            vec![
                vec![Unit::Mul {
                    a: w + 4,
                    b: w + 2,
                    signed: true,
                }],
                vec![Unit::Add { w: w + 4 }],
            ],
            W_OUT,
        ),
    ]
}

pub(super) fn ops_of(kind: Kind) -> Ops {
    let w = W_NOM;
    let mul = |a, b| Unit::Mul {
        a,
        b,
        signed: false,
    };
    match kind {
        Kind::Pow => Ops {
            stages: Vec::new(),
            note: "the f64 reference; not a datapath",
        },
        Kind::Exp2Log2 => {
            // One f32 special-function unit op: a 64-entry table of (26 + 16 + 10)-bit
            // quadratic coefficients indexed by the top mantissa bits, then c0 + c1 dx + c2 dx^2.
            let sfu = |table: &'static str, poly: &'static str| {
                vec![
                    Stage::new(
                        table,
                        vec![vec![Unit::Rom {
                            words: 64,
                            width: 52,
                        }]],
                        52 + 17,
                    ),
                    Stage::new(
                        poly,
                        vec![
                            vec![mul(17, 17), mul(16, 17)],
                            vec![Unit::Add { w: 26 }],
                            vec![Unit::Add { w: 26 }],
                        ],
                        26,
                    ),
                ]
            };
            // The fixed-point cosine to float: a leading-zero count and a normalising shift.
            let mut stages = vec![Stage::new(
                "to_float",
                vec![
                    vec![Unit::Cmp { w: w + 8 }],
                    vec![Unit::Shift {
                        w: w + 8,
                        max_shift: w + 7,
                        w_out: 24,
                    }],
                ],
                24 + 5 + W_N,
            )];
            stages.extend(sfu("log2_table", "log2_poly"));
            stages.push(Stage::new("times_n", vec![vec![mul(26, W_N)]], 32));
            stages.extend(sfu("exp2_table", "exp2_poly"));
            stages.push(Stage::new(
                "to_fixed",
                vec![vec![Unit::Shift {
                    w: 24,
                    max_shift: 31,
                    w_out: W_OUT + 1,
                }]],
                W_OUT,
            ));
            Ops {
                stages,
                note: "fixed to float, two f32 special-function ops (log2, exp2), n times the logarithm, float to fixed",
            }
        }
        Kind::Schlick => Ops {
            stages: vec![
                Stage::new(
                    "denominator",
                    vec![
                        vec![Unit::Add { w }],
                        vec![mul(W_N, w)],
                        vec![Unit::Add { w: w + W_N }],
                    ],
                    w + W_N + w,
                ),
                Stage::new(
                    "divide",
                    vec![vec![Unit::Div {
                        n: W_OUT + 2,
                        d: w + 4,
                    }]],
                    W_OUT + 2,
                ),
            ],
            note: "c / (n (1 - c) + c): a 10-bit quotient",
        },
        Kind::Lyon(k) => {
            let mut stages = vec![Stage::new(
                "scale",
                vec![
                    vec![Unit::Add { w }],
                    vec![mul(W_N, w)],
                    vec![Unit::Add { w }],
                ],
                w,
            )];
            for _ in 0..k {
                stages.push(Stage::new("square", vec![vec![mul(w, w)]], w));
            }
            Ops {
                stages,
                note: "n / 2^k is a shift; one squarer per doubling",
            }
        }
        Kind::KuijkBlake => {
            let mut stages = angle_unit_stages(vec![Unit::Rom {
                words: N_MAX,
                width: 4 * w,
            }]);
            stages.push(Stage::new(
                "select",
                vec![vec![Unit::Cmp { w }, Unit::Cmp { w }, Unit::Add { w }]],
                w + 2 * w + 2,
            ));
            stages.push(Stage::new("square", vec![vec![mul(w, w)]], w + 2 * w + 2));
            stages.push(Stage::new(
                "scale",
                vec![vec![mul(w, w)], vec![Unit::Add { w }]],
                W_OUT,
            ));
            Ops {
                stages,
                note: "the device's angle unit; a ROM of a, b, 1/(ab), 1/(b(b-a)) per n",
            }
        }
        Kind::Table { entries, lerp } => {
            let bits = if lerp { W_ENTRY_LERP } else { W_ENTRY };
            let index_bits = 32 - (entries - 1).leading_zeros();
            let index = Stage::new(
                "index",
                vec![
                    vec![
                        Unit::Add { w },
                        Unit::Rom {
                            words: N_MAX,
                            width: 4,
                        },
                    ],
                    vec![Unit::Shift {
                        w,
                        max_shift: 15,
                        w_out: index_bits + 8,
                    }],
                ],
                index_bits + 8 + W_N,
            );
            // With interpolation each word holds an entry and its difference to the next,
            // so one read gives both.
            let width = if lerp { 2 * bits } else { bits };
            let mut stages = vec![
                index,
                Stage::new(
                    "read",
                    vec![vec![Unit::Rom {
                        words: N_MAX * entries,
                        width,
                    }]],
                    width + 8,
                ),
            ];
            if lerp {
                stages.push(Stage::new(
                    "lerp",
                    vec![vec![mul(8, bits)], vec![Unit::Add { w: bits + 1 }]],
                    W_OUT,
                ));
            }
            Ops {
                stages,
                note: if lerp {
                    "t = 1 - c shifted by a per-n exponent; each word holds y_j and y_(j+1) - y_j"
                } else {
                    "t = 1 - c shifted by a per-n exponent"
                },
            }
        }
        Kind::MinimaxQuad | Kind::MinimaxQuadConcave => {
            let mut stages = angle_unit_stages(vec![Unit::Rom {
                words: N_MAX,
                width: 3 * w + 4 + w,
            }]);
            stages.extend(horner_stages(Vec::new()));
            Ops {
                stages,
                note: "the device's datapath (angle mode) with other coefficients",
            }
        }
        Kind::Piecewise(s) => {
            let mut stages = angle_unit_stages(vec![Unit::Rom {
                words: N_MAX,
                width: (s - 1) * w,
            }]);
            stages.push(Stage::new(
                "select",
                vec![(1..s).map(|_| Unit::Cmp { w }).collect()],
                w + W_N + 3,
            ));
            stages.push(Stage::new(
                "rom",
                vec![vec![Unit::Rom {
                    words: N_MAX * s,
                    width: 4 * w + 4,
                }]],
                w + 4 * w + 4,
            ));
            stages.extend(horner_stages(vec![Unit::Add { w }]));
            Ops {
                stages,
                note: "comparators against per-n breakpoints pick the segment; Horner in x - x_k",
            }
        }
    }
}
