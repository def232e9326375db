//! The cost model: area and delay of the datapath's primitives as functions of their operand
//! widths, in NAND2 gate equivalents (GE) and in iCE40 cells, with the combinational delay
//! on an iCE40 that sets the clock rate. Nothing here knows about BRDFs: the units cost
//! themselves from their formats with these functions (`dot_product::cost`,
//! `AngleUnit::cost`, `Horner::cost`, ...), and `estimate` sums them per pipeline stage.
//!
//! # API
//!
//! * [`Cost`]: an additive area figure (`ge`, `lut4`, `carry`, `dff`, `bram`); `+`, `+=`,
//!   `*` by a count, and `Sum` over an iterator.
//! * [`Block`]: a combinational block, its [`Cost`] and its delay `delay_ns` from its inputs
//!   to its outputs. [`Block::then`] chains two blocks (areas add, delays add),
//!   [`Block::beside`] puts two side by side (areas add, the delay is the larger).
//! * Primitives, each returning a [`Block`]: [`mul`] (array multiplier of two
//!   [`Operand`]s), [`mul_const`], [`macc`] (a product plus addends, as Yosys folds them),
//!   [`add`] / [`sub`], [`cmp`], [`mux`], [`barrel_shift`], [`rom`], [`isqrt`], [`div`],
//!   [`requantize`] (rounding adder and overflow handling), [`logic`] (a few gates).
//!   Registers are [`reg`] (a [`Cost`]: they have no combinational delay).
//! * [`Part`]: the iCE40 device (`hx8k`, the default, or `up5k`): its timing scale and
//!   the register overhead, so that [`Part::fmax_mhz`] turns the longest stage's
//!   combinational delay into a clock rate.
//!
//! # Where the numbers come from
//!
//! Every constant was fitted to Yosys 0.23 `synth_ice40` (cells), `synth; abc -g cmos;
//! stat -tech cmos` (transistors) and nextpnr-ice40 0.4 (Fmax, `--hx8k`), first on each
//! primitive alone between registers, then on the whole reference RTL (docs/calibration.md
//! gives the procedure, the table and the residuals). GE are Yosys's CMOS transistor count
//! divided by 4 (a NAND2 is four transistors), so that `ge` is checkable against
//! `stat -tech cmos`; a DFF counts 16 transistors there, 4 GE.
//!
//! Choice of part. The HX8K has no DSP blocks; the UP5K has eight SB_MAC16. The default is
//! the HX8K (ct256 package), and synthesis never passes `-dsp`, on either part: multipliers
//! are LUT arrays in both the estimate and the synthesis, so the figures are comparable
//! across parts and the cell counts measure the datapath itself (on the UP5K with `-dsp`,
//! the eight DSPs would absorb the widest products and hide their width from the sweep).
//! The UP5K is slower per LUT level; its delays are the HX8K's times [`Part::timing_scale`].

pub mod estimate;

use crate::hw::fixed_point::{Format, Rounding};
use serde::Serialize;
use std::fmt;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Mul};

/// An area: gate equivalents and iCE40 cells. Fractional, because it is an estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Cost {
    /// NAND2 gate equivalents (CMOS transistors / 4).
    pub ge: f64,
    /// SB_LUT4 cells.
    pub lut4: f64,
    /// SB_CARRY cells.
    pub carry: f64,
    /// SB_DFF cells (of any enable/reset flavour).
    pub dff: f64,
    /// SB_RAM40_4K blocks (4 kbit each).
    pub bram: f64,
}

impl Cost {
    pub const ZERO: Cost = Cost {
        ge: 0.0,
        lut4: 0.0,
        carry: 0.0,
        dff: 0.0,
        bram: 0.0,
    };

    /// The three logic-cell counts the calibration compares: LUT4 + CARRY + DFF.
    pub fn cells(&self) -> f64 {
        self.lut4 + self.carry + self.dff
    }

    /// Rounded to whole cells (for display).
    pub fn rounded(&self) -> Cost {
        Cost {
            ge: self.ge.round(),
            lut4: self.lut4.round(),
            carry: self.carry.round(),
            dff: self.dff.round(),
            bram: self.bram.round(),
        }
    }
}

impl Add for Cost {
    type Output = Cost;
    fn add(self, o: Cost) -> Cost {
        Cost {
            ge: self.ge + o.ge,
            lut4: self.lut4 + o.lut4,
            carry: self.carry + o.carry,
            dff: self.dff + o.dff,
            bram: self.bram + o.bram,
        }
    }
}

impl AddAssign for Cost {
    fn add_assign(&mut self, o: Cost) {
        *self = *self + o;
    }
}

impl Mul<f64> for Cost {
    type Output = Cost;
    fn mul(self, k: f64) -> Cost {
        Cost {
            ge: self.ge * k,
            lut4: self.lut4 * k,
            carry: self.carry * k,
            dff: self.dff * k,
            bram: self.bram * k,
        }
    }
}

impl Sum for Cost {
    fn sum<I: Iterator<Item = Cost>>(it: I) -> Cost {
        it.fold(Cost::ZERO, Add::add)
    }
}

/// A combinational block: its area and its delay from inputs to outputs (ns, on the HX8K).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Block {
    pub cost: Cost,
    pub delay_ns: f64,
}

impl Block {
    pub const NONE: Block = Block {
        cost: Cost::ZERO,
        delay_ns: 0.0,
    };

    /// `self` feeding `next`: areas add, delays add less [`T_MERGE_NS`], the logic level
    /// the two share at their boundary once ABC has merged them (never less than the
    /// slower of the two).
    pub fn then(self, next: Block) -> Block {
        let delay_ns = if self.delay_ns > 0.0 && next.delay_ns > 0.0 {
            (self.delay_ns + next.delay_ns - T_MERGE_NS).max(self.delay_ns.max(next.delay_ns))
        } else {
            self.delay_ns + next.delay_ns
        };
        Block {
            cost: self.cost + next.cost,
            delay_ns,
        }
    }

    /// Two blocks in parallel: areas add, the delay is the larger.
    pub fn beside(self, other: Block) -> Block {
        Block {
            cost: self.cost + other.cost,
            delay_ns: self.delay_ns.max(other.delay_ns),
        }
    }

    /// `k` copies side by side.
    pub fn times(self, k: u32) -> Block {
        Block {
            cost: self.cost * k as f64,
            delay_ns: if k == 0 { 0.0 } else { self.delay_ns },
        }
    }
}

/// An operand of an arithmetic primitive: its width and signedness.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Operand {
    pub width: u32,
    pub signed: bool,
}

impl Operand {
    pub const fn signed(width: u32) -> Operand {
        Operand {
            width,
            signed: true,
        }
    }
    pub const fn unsigned(width: u32) -> Operand {
        Operand {
            width,
            signed: false,
        }
    }
}

impl From<Format> for Operand {
    fn from(f: Format) -> Operand {
        Operand {
            width: f.width(),
            signed: f.signed,
        }
    }
}

/// The iCE40 devices the estimate and `synth` know.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    /// iCE40 HX8K (ct256): 7680 LUT4, 32 BRAM, no DSP. The default.
    #[default]
    Hx8k,
    /// iCE40 UP5K (sg48): 5280 LUT4, 30 BRAM, 8 SB_MAC16 (not used: see the module docs).
    Up5k,
}

impl Part {
    pub const ALL: [Part; 2] = [Part::Hx8k, Part::Up5k];

    pub const fn name(&self) -> &'static str {
        match self {
            Part::Hx8k => "hx8k",
            Part::Up5k => "up5k",
        }
    }

    /// nextpnr-ice40 flags selecting the device and package.
    pub const fn nextpnr_args(&self) -> [&'static str; 3] {
        match self {
            Part::Hx8k => ["--hx8k", "--package", "ct256"],
            Part::Up5k => ["--up5k", "--package", "sg48"],
        }
    }

    /// Capacity: (LUT4, BRAM) of the device.
    pub const fn capacity(&self) -> (u32, u32) {
        match self {
            Part::Hx8k => (7680, 32),
            Part::Up5k => (5280, 30),
        }
    }

    /// Delay of the part relative to the HX8K, measured with nextpnr on the same netlists
    /// (a 16-bit comparator, an 8x8 multiplier, a 16-bit square root: 2.5, 2.7, 2.5).
    pub const fn timing_scale(&self) -> f64 {
        match self {
            Part::Hx8k => 1.0,
            Part::Up5k => 2.55,
        }
    }

    /// The clock rate a stage of combinational delay `comb_ns` (HX8K ns) allows:
    /// clock-to-out, setup and the last net added, scaled to the part.
    pub fn fmax_mhz(&self, comb_ns: f64) -> f64 {
        1000.0 / ((comb_ns + T_REG_NS) * self.timing_scale())
    }
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Part {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "hx8k" => Ok(Part::Hx8k),
            "up5k" => Ok(Part::Up5k),
            _ => Err(format!("unknown part `{s}` (expected hx8k or up5k)")),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Timing constants (HX8K, nextpnr-ice40 0.4). A register-to-register path is
// T_REG + the blocks' delays.

/// Clock-to-out, setup and the final net of a register-to-register path.
pub const T_REG_NS: f64 = 1.2;
/// One LUT level and the net after it.
pub const T_LUT_NS: f64 = 1.0;
/// One SB_CARRY step of a carry chain.
pub const T_CARRY_NS: f64 = 0.15;

/// What chaining two blocks saves: their boundary LUT levels merge (fitted on the
/// calibration table, docs/calibration.md).
pub const T_MERGE_NS: f64 = 1.5;

/// GE of one register bit (16 transistors).
pub const GE_DFF: f64 = 4.0;

/// `w` register bits.
pub fn reg(w: u32) -> Cost {
    Cost {
        ge: GE_DFF * w as f64,
        dff: w as f64,
        ..Cost::ZERO
    }
}

/// A carry-chain adder or subtractor of `w` result bits: one LUT4 and one SB_CARRY per bit
/// (Yosys maps `$alu` so), about 8.3 GE per bit in CMOS.
pub fn add(w: u32) -> Block {
    let w = w as f64;
    Block {
        cost: Cost {
            ge: 8.3 * w,
            lut4: w + 1.0,
            carry: w,
            ..Cost::ZERO
        },
        delay_ns: 0.76 + T_CARRY_NS * w,
    }
}

/// A subtractor: the same as an adder.
pub fn sub(w: u32) -> Block {
    add(w)
}

/// A magnitude comparator of two `w`-bit values (`a >= b`): a subtractor's carry chain with
/// the difference unused, and a second LUT per bit that Yosys spends on the operands.
pub fn cmp(w: u32) -> Block {
    let w = w as f64;
    Block {
        cost: Cost {
            ge: 6.0 * w,
            lut4: 2.0 * w,
            carry: w,
            ..Cost::ZERO
        },
        delay_ns: 1.64 + T_CARRY_NS * w,
    }
}

/// Comparison of a `w`-bit value against a constant: a LUT tree, no carry chain.
pub fn cmp_const(w: u32) -> Block {
    let luts = (w as f64 / 3.0).ceil();
    Block {
        cost: Cost {
            ge: 2.0 * w as f64,
            lut4: luts,
            ..Cost::ZERO
        },
        delay_ns: T_LUT_NS * levels(w, 4),
    }
}

/// A `ways`-to-1 multiplexer of `w` bits (3 GE per 2:1 bit; a LUT4 holds a 2:1 bit, and a
/// 4:1 bit takes two or three LUT4s).
pub fn mux(w: u32, ways: u32) -> Block {
    let ways = ways.max(2) as f64;
    let per_bit = ways - 1.0;
    Block {
        cost: Cost {
            ge: 3.0 * w as f64 * per_bit,
            lut4: w as f64 * per_bit * if ways > 2.0 { 0.75 } else { 1.0 },
            ..Cost::ZERO
        },
        // A LUT level per 2:1 step; a wide select net adds fan-out delay (measured 1.4 ns
        // at 8 bits, 2.7 ns at 48).
        delay_ns: (1.2 + 0.025 * w as f64) * ways.log2().ceil(),
    }
}

/// `a & b`-style glue logic of `luts` LUT4s and `levels` levels.
pub fn logic(luts: f64, levels: f64) -> Block {
    Block {
        cost: Cost {
            ge: 3.0 * luts,
            lut4: luts,
            ..Cost::ZERO
        },
        delay_ns: T_LUT_NS * levels,
    }
}

/// LUT4 levels of a tree reducing `n` inputs with `fan_in`-input LUTs.
fn levels(n: u32, fan_in: u32) -> f64 {
    let mut l: f64 = 0.0;
    let mut n = n.max(1);
    while n > 1 {
        n = n.div_ceil(fan_in);
        l += 1.0;
    }
    l.max(1.0)
}

/// Variable multiplier of `a` by `b`, full width. Yosys 0.23 `synth_ice40` (no `-dsp`)
/// builds the partial products and their compression in LUTs (ABC), and only the final
/// adder on a carry chain: LUT4 ~ 3.2 ab - 3.2 (a + b) + 21 for signed operands, 12% fewer
/// for unsigned ones (fitted on 4x4 to 24x24, residuals within 5% from 6x6 up); the delay
/// grows with the tree depth (log2 of the narrower operand) and the final adder.
pub fn mul(a: Operand, b: Operand) -> Block {
    let (wa, wb) = (a.width.max(1) as f64, b.width.max(1) as f64);
    // A 1-bit operand is an AND array.
    if wa.min(wb) <= 1.0 {
        return logic(wa.max(wb), 1.0);
    }
    let sign = match (a.signed, b.signed) {
        (true, true) => 1.0,
        (false, false) => 0.88,
        _ => 0.94,
    };
    let ab = wa * wb;
    let lut = ((3.2 * ab - 3.2 * (wa + wb) + 21.0) * sign).max(ab);
    let carry = (wa + wb - 8.0).max(2.0);
    // 0.88: the whole-design fit of docs/calibration.md (ABC shares more in context).
    let ge = 0.88 * ((11.7 * ab - 9.9 * (wa + wb) + 34.0) * sign).max(6.0 * ab);
    Block {
        cost: Cost {
            ge,
            lut4: lut,
            carry,
            ..Cost::ZERO
        },
        delay_ns: 0.8 + 1.69 * wa.min(wb).log2() + 0.17 * (wa + wb),
    }
}

/// Multiplier by a constant `k` of a `w`-bit operand. Yosys's `maccmap` makes one
/// partial product per one bit of `k` (no signed-digit recoding) and compresses them in
/// LUTs like a variable product's, with the final adder on a carry chain.
pub fn mul_const(w: u32, k: u64) -> Block {
    let ones = k.count_ones();
    if ones <= 1 {
        return Block::NONE; // a shift
    }
    let width = w + 64 - k.leading_zeros();
    let terms = (ones - 1) as f64;
    Block {
        cost: Cost {
            ge: 16.0 * terms * w as f64,
            lut4: 2.0 * terms * w as f64,
            carry: width as f64,
            ..Cost::ZERO
        },
        delay_ns: T_LUT_NS * levels(ones, 3) + add(width).delay_ns,
    }
}

/// Nonzero digits of `k` in canonical signed-digit form.
pub fn csd_digits(mut k: u64) -> u32 {
    let mut n = 0;
    while k != 0 {
        if k & 1 == 1 {
            n += 1;
            // A run of ones ...0111 becomes ..100(-1): subtract or add to clear it.
            if k & 2 == 2 {
                k = k.wrapping_add(1);
            } else {
                k -= 1;
            }
        }
        k >>= 1;
    }
    n
}

/// A product plus `addends` further terms of `w_sum` bits, as Yosys's `alumacc` folds
/// `a * b + c` into one `$macc`: the addend enters the product's compression tree, which
/// has room for it, and adds a level. Fitted on the calibration table: the parallel Horner
/// stages (a product and a shifted addend each) come out at 0.95 of the bare product's
/// LUT4s, where the shared one (a bare product and carry-chain adders) matches the model.
pub fn macc(a: Operand, b: Operand, addends: u32, w_sum: u32) -> Block {
    let m = mul(a, b);
    let extra = addends as f64;
    let _ = w_sum;
    let mut cost = m.cost * 0.95;
    cost.ge = m.cost.ge + 2.0 * extra * w_sum as f64;
    Block {
        cost,
        delay_ns: m.delay_ns + T_LUT_NS * extra,
    }
}

/// A left barrel shifter `x << e` of a `w`-bit value by `0..=max_shift`, result kept to
/// `w_out` bits: one 2:1 mux level per bit of the shift amount.
pub fn barrel_shift(w: u32, max_shift: u32, w_out: u32) -> Block {
    if max_shift == 0 {
        return Block::NONE;
    }
    let stages = 32 - max_shift.leading_zeros();
    let bits = w_out.min(w + max_shift) as f64;
    Block {
        cost: Cost {
            ge: 1.85 * bits * stages as f64,
            lut4: bits * stages as f64 * 0.8 + 0.6 * (1u64 << stages.min(20)) as f64,
            ..Cost::ZERO
        },
        // Two mux levels fit one LUT4 level.
        delay_ns: T_LUT_NS * (stages as f64 / 2.0).ceil() + 0.8,
    }
}

/// How a ROM maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RomKind {
    /// SB_RAM40_4K blocks (synchronous read: the block's output register is the stage's).
    Bram,
    /// LUT4s (16 words per LUT per bit, and a mux tree) followed by DFFs.
    Lut,
}

/// The smallest number of 4 kbit blocks that hold `words` x `width`, over the block's four
/// shapes 256x16, 512x8, 1024x4, 2048x2 (as Yosys's `memory_libmap` picks them).
pub fn bram_blocks(words: u64, width: u32) -> u64 {
    [(256u64, 16u64), (512, 8), (1024, 4), (2048, 2)]
        .iter()
        .map(|&(d, w)| words.div_ceil(d) * (width as u64).div_ceil(w))
        .min()
        .unwrap_or(0)
}

/// Where Yosys 0.23 puts a ROM of `words` words: block RAM from 128 words up (seen at 128
/// and 256 words; 64 and 32 words stayed in LUTs).
pub fn rom_kind(words: u64) -> RomKind {
    if words > 64 {
        RomKind::Bram
    } else {
        RomKind::Lut
    }
}

/// GE of a ROM array of `bits` bits: 0.5 GE per bit, a mask-programmed ROM's density (an
/// SRAM would take about three times that). `stat -tech cmos` does not see inside a block
/// RAM, so this figure is not checked against synthesis.
pub fn rom_array_ge(bits: f64) -> f64 {
    0.5 * bits
}

/// A synchronous-read ROM of `words` x `width` bits, output registered. In block RAM the
/// register is the block's own; in LUTs it is `width` DFFs (counted here), after a
/// `words / 16`-input mux tree per bit (7.7 LUT4 per bit at 64 words, 3.3 at 32).
pub fn rom(words: u64, width: u32) -> (RomKind, Block) {
    let kind = rom_kind(words);
    let w = width as f64;
    let b = match kind {
        RomKind::Bram => Block {
            cost: Cost {
                ge: rom_array_ge((words * width as u64) as f64),
                bram: bram_blocks(words, width) as f64,
                ..Cost::ZERO
            },
            // Clock-to-out of the block's read port is slower than a DFF's.
            delay_ns: 2.0,
        },
        RomKind::Lut => {
            let per_bit = words.div_ceil(16) as f64 * 1.9;
            Block {
                cost: Cost {
                    ge: 2.0 * per_bit * w * 4.0,
                    lut4: per_bit * w,
                    ..Cost::ZERO
                } + reg(width),
                delay_ns: T_LUT_NS * (1.0 + levels(words.div_ceil(16) as u32, 4)),
            }
        }
    };
    (kind, b)
}

/// Restoring square root of a `radicand`-bit unsigned integer as `rtl_model/brdf_isqrt.v`
/// unrolls it: `H = radicand / 2` iterations, each an `(H + 2)`-bit comparison and
/// subtraction and a restore mux (Yosys trims little of the constant-zero upper bits of the
/// early iterations: 1.68 SB_CARRY and 3.2 SB_LUT4 per iteration bit, measured at H = 16),
/// and with `round` the correction `r + (rem > r)`. Combinational (one pipeline stage): the
/// delay is the sum of the iterations', a carry chain and about three LUT levels and nets
/// each (measured 5.7 ns per 18-bit iteration).
pub fn isqrt(radicand: u32, round: bool) -> Block {
    let h = radicand.div_ceil(2).max(1);
    let bits = (h * (h + 2)) as f64;
    let mut b = Block {
        cost: Cost {
            ge: 6.0 * bits,
            lut4: 2.7 * bits,
            carry: 1.5 * bits,
            ..Cost::ZERO
        },
        delay_ns: h as f64 * (3.0 + T_CARRY_NS * (h + 2) as f64),
    };
    if round {
        b = b.then(cmp(h + 2)).then(add(h));
    }
    b
}

/// Restoring array divider, `n`-bit dividend by `d`-bit divisor to an `n`-bit quotient:
/// `n` iterations, each a `(d + 1)`-bit trial subtraction and a restore mux.
pub fn div(n: u32, d: u32) -> Block {
    let step = sub(d + 1).then(mux(d, 2));
    Block {
        cost: step.cost * n as f64,
        delay_ns: n as f64 * (T_CARRY_NS * (d + 1) as f64 + T_LUT_NS),
    }
}

/// A requantisation point as `rtl_model/brdf_requant.v` builds it: a signed `in_w`-bit value
/// shifted right by `shift` bits (left when negative) with `rounding`, then fitted to `out`.
/// The working width `EW` keeps the input, a carry bit and two guard bits; rounding to
/// nearest is a carry chain over the `EW - shift` kept bits (the constant half-LSB enters
/// at the lowest kept bit; half-even adds the kept LSB and subtracts one: a three-input sum
/// in the same chain, with a LUT per bit more). Saturation is a range check over the bits
/// above the output (a LUT tree) and a 2:1 mux per output bit, muxing in the limit; wrap is
/// free. Fitted on the six requantisation points of the default configuration (carries
/// exact, LUT4 within 2).
pub fn requantize(in_w: u32, shift: i32, out: Format, rounding: Rounding, saturate: bool) -> Block {
    let rs = shift.max(0) as u32;
    let ls = (-shift).max(0) as u32;
    let w0 = in_w.max(rs + 1) + 1 + ls;
    let ew = w0.max(out.width() + 1) + 1;
    let kept = ew - rs;
    let mut b = Block::NONE;
    if rs > 0 && rounding != Rounding::Trunc {
        let chain = kept.saturating_sub(2).max(1);
        b = b.then(Block {
            cost: Cost {
                ge: 6.5 * chain as f64,
                lut4: chain as f64,
                carry: chain as f64,
                ..Cost::ZERO
            },
            delay_ns: 0.76 + T_CARRY_NS * chain as f64,
        });
        if rounding == Rounding::HalfEven {
            b.cost.lut4 += chain as f64;
            b.cost.ge += 4.0 * chain as f64;
            b.delay_ns += T_LUT_NS;
        }
    }
    let high = ew.saturating_sub(out.width());
    if saturate && high > 0 {
        let range = (high as f64 / 3.0).ceil();
        b = b.then(Block {
            cost: Cost {
                ge: 3.0 * (out.width() as f64 + range),
                lut4: out.width() as f64 + range,
                ..Cost::ZERO
            },
            delay_ns: T_LUT_NS * (levels(high, 4) + 1.0),
        });
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn costs_add_up() {
        let a = add(8).cost;
        let b = reg(4);
        let s: Cost = [a, b, a].into_iter().sum();
        assert_eq!(s.lut4, 2.0 * a.lut4);
        assert_eq!(s.dff, 4.0);
        assert_eq!((a * 3.0).carry, 24.0);
    }

    #[test]
    fn blocks_chain_and_sit_side_by_side() {
        let (a, b) = (add(8), mul(Operand::signed(8), Operand::signed(8)));
        // Chained: the delays add, less the merged boundary level, never below the slower.
        let chained = a.then(b).delay_ns;
        assert_eq!(chained, a.delay_ns + b.delay_ns - T_MERGE_NS);
        assert!(chained >= a.delay_ns.max(b.delay_ns));
        assert_eq!(Block::NONE.then(a).delay_ns, a.delay_ns);
        assert_eq!(a.beside(b).delay_ns, b.delay_ns);
        assert_eq!(a.beside(b).cost, a.cost + b.cost);
    }

    #[test]
    fn multiplier_grows_with_the_product_of_widths() {
        let m = |a, b| mul(Operand::signed(a), Operand::signed(b)).cost.lut4;
        assert!(m(16, 16) > 3.5 * m(8, 8));
        assert!((m(12, 20) - m(20, 12)).abs() < 1e-9);
        let u = mul(Operand::unsigned(16), Operand::unsigned(16)).cost.lut4;
        assert!(u < m(16, 16));
    }

    #[test]
    fn csd_counts_signed_digits() {
        assert_eq!(csd_digits(0), 0);
        assert_eq!(csd_digits(8), 1);
        assert_eq!(csd_digits(7), 2); // 8 - 1
        assert_eq!(csd_digits(5), 2);
        assert_eq!(csd_digits(0b1011_0111), 4); // 256 - 64 - 8 - 1
    }

    #[test]
    fn bram_picks_the_best_shape() {
        // 1000 x 70: 1024x4 -> 18 blocks (256x16 would take 4 x 5 = 20).
        assert_eq!(bram_blocks(1000, 70), 18);
        assert_eq!(bram_blocks(256, 60), 4);
        assert_eq!(bram_blocks(128, 70), 5);
    }

    #[test]
    fn fmax_falls_with_delay_and_on_the_slower_part() {
        assert!(Part::Hx8k.fmax_mhz(5.0) > Part::Hx8k.fmax_mhz(10.0));
        assert!(Part::Up5k.fmax_mhz(5.0) < Part::Hx8k.fmax_mhz(5.0));
    }

    #[test]
    fn square_root_and_divider_scale_with_width() {
        assert!(isqrt(32, true).cost.lut4 > 3.0 * isqrt(16, true).cost.lut4);
        assert!(isqrt(32, false).delay_ns > isqrt(16, false).delay_ns);
        assert!(div(16, 16).cost.carry > div(8, 8).cost.carry * 3.0);
    }
}
