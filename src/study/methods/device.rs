//! The device as a comparison method: the bit-true model of a [`Design`], with its estimate
//! and its operators described as the other methods' are.

use super::op_costs::{Estimate, Ops, Stage, Unit};
use crate::cost;
use crate::device::config::ArgMode;
use crate::device::design::Design;
use crate::device::units::Back;
use crate::inputs::workload::Sample;

/// The device as a comparison method: the bit-true model of a [`Design`].
pub struct Device {
    pub design: Design,
}

impl Device {
    pub fn new(design: Design) -> Device {
        Device { design }
    }

    /// `device-<arg>-<coef>` (the paper unit), `device-explog`.
    pub fn name(&self) -> String {
        match self.design.back {
            Back::Paper(_) => format!("device-{}-{}", self.design.cfg.arg, self.design.cfg.coef),
            Back::Explog(_) => "device-explog".into(),
        }
    }

    /// The output code for a float sample (quantised to the input ports as `sim` does).
    pub fn eval_code(&self, s: &Sample) -> i64 {
        self.design.eval(&self.design.quantize_input(s)).out
    }

    /// The device's area, latency and clock from the design-level estimate
    /// ([`crate::models::estimate`]), the front end's stages left out (as for every method), each
    /// stage cut into as many cycles of `period_ns` as its path needs (as
    /// [`Ops::estimate`] does).
    pub fn estimate(&self, period_ns: f64, part: cost::Part) -> Estimate {
        let e = crate::models::estimate::estimate(&self.design, part);
        let (mut c, mut cycles, mut worst) = (cost::Cost::ZERO, 0usize, 0f64);
        for s in e
            .stages
            .iter()
            .filter(|s| !matches!(s.stage, "dot" | "dot_ln" | "reflect" | "dot_vr"))
        {
            let k = (s.path_ns / period_ns).ceil().max(1.0);
            c += cost::Cost {
                ge: s.ge,
                lut4: s.ice40.lut4 as f64,
                carry: s.ice40.carry as f64,
                dff: s.ice40.dff as f64,
                bram: s.ice40.bram as f64,
                ..cost::Cost::ZERO
            } + cost::reg(s.register_bits) * (k - 1.0);
            cycles += k as usize;
            worst = worst.max(s.path_ns / k);
        }
        Estimate {
            cost: c,
            latency_cycles: cycles,
            fmax_mhz: part.fmax_mhz(worst),
        }
    }

    /// The datapath's operators from the design's formats, the front end's dot product left
    /// out (as for every method).
    pub fn ops(&self) -> Ops {
        let d = &self.design;
        let p = match &d.back {
            Back::Explog(x) => return explog_ops(x, d.w_n()),
            Back::Paper(p) => p,
        };
        let f = &p.fmt;
        let (wx, wc) = (f.x.width(), f.ab.width());
        let rom = Unit::Rom {
            words: p.rom.n_max(),
            width: p.rom.word_bits(),
        };
        let mut stages = match d.cfg.arg {
            ArgMode::Angle => vec![
                Stage::new(
                    "angle_root",
                    vec![
                        vec![Unit::Add { w: f.u.width() }],
                        vec![
                            Unit::Sqrt {
                                radicand: 2 * f.s.frac_bits + 2,
                            },
                            Unit::Mul {
                                a: f.k.width(),
                                b: f.u.width() + 1,
                                signed: false,
                            },
                        ],
                        vec![Unit::Add { w: f.k.width() }],
                        vec![Unit::Mul {
                            a: f.k.width(),
                            b: f.u.width() + 1,
                            signed: false,
                        }],
                    ],
                    f.s.width() + f.q.width() + d.w_n() + 1,
                ),
                Stage::new(
                    "angle_x",
                    vec![
                        vec![Unit::Add { w: f.q.width() + 1 }, rom],
                        vec![Unit::Mul {
                            a: f.s.width(),
                            b: f.q.width() + 1,
                            signed: false,
                        }],
                    ],
                    wx + 1,
                ),
            ],
            ArgMode::Cosine => vec![Stage::new(
                "cosine_t",
                vec![vec![Unit::Add { w: wx }, rom]],
                wx + 1,
            )],
            ArgMode::Core => vec![Stage::new("fetch", vec![vec![rom]], wx + 1)],
        };
        let mut pre = Vec::new();
        if p.rom.reflected {
            pre.push(Unit::Add { w: wx });
        }
        let mut h1 = Vec::new();
        if !pre.is_empty() {
            h1.push(pre);
        }
        h1.push(vec![
            Unit::Cmp { w: wx },
            Unit::Shift {
                w: wx,
                max_shift: (1u32 << f.e.width()) - 1,
                w_out: f.xs.width(),
            },
        ]);
        h1.push(vec![Unit::Mul {
            a: wc,
            b: f.xs.width(),
            signed: true,
        }]);
        h1.push(vec![Unit::Add { w: f.t.width() }]);
        stages.push(Stage::new(
            "horner1",
            h1,
            f.t.width() + f.xs.width() + f.c.width() + 1,
        ));
        stages.push(Stage::new(
            "horner2",
            vec![
                vec![Unit::Mul {
                    a: f.t.width(),
                    b: f.xs.width(),
                    signed: true,
                }],
                vec![Unit::Add { w: f.y.width() }],
            ],
            d.fmt.out.width(),
        ));
        Ops {
            stages,
            note: "from the design's formats",
        }
    }
}

/// The explog unit's operators, stage by stage, from its formats (the front end left out).
fn explog_ops(x: &crate::device::units::Explog, w_n: u32) -> Ops {
    let f = &x.fmt;
    let table = |l: &crate::device::blocks::seg_table::SegLayout| Unit::Rom {
        words: 1 << l.seg_bits,
        width: l.word_bits(),
    };
    let mul = |a: u32, b: u32| Unit::Mul { a, b, signed: true };
    let (lg, ex) = (&f.log, &f.exp);
    let w_m = f.c.width();
    let stages = vec![
        Stage::new(
            "log_norm",
            vec![
                vec![Unit::Cmp { w: w_m + 1 }],
                vec![Unit::Shift {
                    w: w_m,
                    max_shift: f.c.frac_bits,
                    w_out: w_m,
                }],
                vec![table(lg)],
            ],
            f.k.width() + f.r_log.width() + lg.word_bits() + 2 + w_n,
        ),
        Stage::new(
            "log_t",
            vec![
                vec![mul(lg.w_a, lg.fr + 1)],
                vec![Unit::Add { w: lg.t.width() }],
            ],
            lg.t.width() + f.k.width() + f.r_log.width() + lg.w_c + 1 + w_n,
        ),
        Stage::new(
            "log_l",
            vec![
                vec![mul(lg.t.width(), lg.fr + 1)],
                vec![Unit::Add { w: lg.y.width() }],
                vec![Unit::Add { w: f.l.width() }],
            ],
            f.l.width() + 1 + w_n,
        ),
        Stage::new(
            "mul_n",
            vec![
                vec![mul(f.l.width(), w_n + 1)],
                vec![Unit::Cmp {
                    w: f.l.width() + w_n,
                }],
            ],
            f.p.width() + 2,
        ),
        Stage::new(
            "exp_t",
            vec![
                vec![table(ex), Unit::Cmp { w: f.i.width() }],
                vec![mul(ex.w_a, ex.fr + 1)],
                vec![Unit::Add { w: ex.t.width() }],
            ],
            f.i.width() + f.r_exp.width() + ex.w_c + ex.t.width() + 1,
        ),
        Stage::new(
            "exp_y",
            vec![
                vec![mul(ex.t.width(), ex.fr + 1)],
                vec![Unit::Add { w: ex.y.width() }],
                vec![Unit::Shift {
                    w: ex.y.width(),
                    max_shift: f.i.max_raw() as u32,
                    w_out: ex.y.width() + f.i.max_raw() as u32,
                }],
            ],
            f.out.width(),
        ),
    ];
    Ops {
        stages,
        note: "from the design's formats",
    }
}
