//! The cost model's primitives: the timing constants of the HX8K (nextpnr-ice40 0.4) and one
//! function per hardware primitive (register, adder, comparator, mux, multiplier, shifter,
//! ROM, square root, divider, requantiser), each a [`Block`] from its operand widths. Apart
//! from `mod.rs` (the types they return and the part) because these are the fitted numbers
//! docs/calibration.md tunes, and they change together.

use super::{Block, Cost, DspAlt, Operand, dsp};
use crate::hw::fixed_point::{Format, Rounding};
use serde::Serialize;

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
    let (ra, rb) = dsp::rtl_operands(a, b);
    let delay_ns = 0.8 + 1.69 * wa.min(wb).log2() + 0.17 * (wa + wb);
    let mut b = Block {
        cost: Cost {
            ge,
            lut4: lut,
            carry,
            dsp16: dsp_alt(&dsp::MAC16, ra, rb, lut, carry),
            dsp18: dsp_alt(&dsp::MULT18, ra, rb, lut, carry),
            ..Cost::ZERO
        },
        delay_ns,
    };
    if b.cost.dsp16.blocks > 0.0 {
        b.cost.dsp16.ns_saved = delay_ns;
    }
    b
}

/// [`mul`] whose RTL product Yosys sees as `rtl_a` x `rtl_b` signed bits kept to `rtl_y`
/// (where the RTL does not narrow the operands to the formats' widths, e.g. the shared
/// Horner multiplier's muxed operand): the LUT array as [`mul`], the DSP slicing of the
/// RTL's widths.
pub fn mul_rtl(a: Operand, b: Operand, rtl_a: u32, rtl_b: u32, rtl_y: u32) -> Block {
    let mut m = mul(a, b);
    let (lut, carry) = (m.cost.lut4, m.cost.carry);
    m.cost.dsp16 = dsp_alt_y(&dsp::MAC16, rtl_a, rtl_b, rtl_y, lut, carry);
    m.cost.dsp18 = dsp_alt_y(&dsp::MULT18, rtl_a, rtl_b, rtl_y, lut, carry);
    if m.cost.dsp16.blocks > 0.0 {
        m.cost.dsp16.ns_saved = m.delay_ns;
    }
    m
}

/// LUT4 of a soft (LUT-array) signed product of `a` x `b` bits, as [`mul`] counts it.
fn soft_lut4(a: u32, b: u32) -> f64 {
    let (wa, wb) = (a.max(1) as f64, b.max(1) as f64);
    if wa.min(wb) <= 1.0 {
        return wa.max(wb);
    }
    let ab = wa * wb;
    (3.2 * ab - 3.2 * (wa + wb) + 21.0).max(ab)
}

/// The DSP mapping of an `a` x `b` product (RTL widths) whose LUT array costs `lut`
/// LUT4 and `carry` SB_CARRY: the blocks of [`dsp::slices`]; what stays in LUTs is a
/// carry-chain adder over the bits above one block when it is split (one LUT4 and one
/// CARRY per bit), and the slices too small for a DSP as soft products. Fitted on single
/// products (`synth_ice40 -dsp`: 20x20 72 LUT4 27 CARRY, modelled 71 and 24; 24x24 32 and
/// 31, modelled 32 and 32).
fn dsp_alt(rule: &dsp::DspRule, a: u32, b: u32, lut: f64, carry: f64) -> DspAlt {
    dsp_alt_y(rule, a, b, a + b, lut, carry)
}

/// [`dsp_alt`] of a product kept to `y` bits.
fn dsp_alt_y(rule: &dsp::DspRule, a: u32, b: u32, y: u32, lut: f64, carry: f64) -> DspAlt {
    let sl = dsp::slices_y(rule, a, b, y);
    let blocks = sl.iter().filter(|s| s.dsp).count();
    if blocks == 0 {
        return DspAlt::ZERO;
    }
    let adder = if sl.len() > 1 {
        y.min(a + b).saturating_sub(rule.max_a) as f64
    } else {
        0.0
    };
    let soft: f64 = sl
        .iter()
        .filter(|s| !s.dsp)
        .map(|s| soft_lut4(s.a, s.b))
        .sum();
    DspAlt {
        blocks: blocks as f64,
        lut4_saved: lut - adder - soft,
        carry_saved: carry - adder,
        ns_saved: 0.0,
        ns_after: 0.0,
        ns_placed: 0.0,
        ns_adder: 0.0,
        // Through the block, and where the product is split, the carry chain over the
        // bits above one block that sums the slices.
        ns_taken: if sl.len() > 1 {
            dsp::mac16_path_ns() + T_LUT_NS + adder * T_CARRY_NS
        } else {
            dsp::mac16_path_ns()
        },
    }
}

/// A product `m` ([`mul`], [`macc_split`]'s product) of `rtl_a` x `rtl_b` RTL bits whose
/// cut register, on the UP5K, holds its two SB_MAC16 slices apart ([`dsp::slices_apart`],
/// `dsp::CUT_SLICES_BIT`): `m`'s path through the DSPs loses the slices' sum, and the
/// block returned (no area, no HX8K delay) carries it, [`DspAlt::ns_after`] =
/// [`dsp::T_SLICES_SUM_NS`] (placed: Yosys folds the sum into the adder after it), to be
/// put at the head of the segment after the cut. Chained uncut, the two give the DSPs'
/// path and that sum (Yosys then sums in the second block's adder: a guess either way).
/// A product the RTL does not take apart: `m` unchanged and [`Block::NONE`].
pub fn slices_apart(m: &mut Block, rtl_a: u32, rtl_b: u32) -> Block {
    let a = m.cost.dsp16;
    if !dsp::slices_apart(rtl_a, rtl_b) || a.blocks == 0.0 {
        return Block::NONE;
    }
    // The slices' carry chain (dsp_alt_y's) leaves the DSPs' path; after the register the
    // sum costs its placed figure.
    m.cost.dsp16.ns_taken = dsp::mac16_path_ns();
    let mut b = Block::NONE;
    b.cost.dsp16.ns_after = dsp::T_SLICES_SUM_NS;
    b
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
    // In a DSP the constant is an operand of its significant bits (Yosys's `wreduce`
    // drops the trailing zeros).
    let kbits = 64 - (k >> k.trailing_zeros()).leading_zeros();
    let (lut, carry) = (2.0 * terms * w as f64, width as f64);
    Block {
        cost: Cost {
            ge: 16.0 * terms * w as f64,
            lut4: lut,
            carry,
            dsp16: dsp_alt(&dsp::MAC16, kbits, w, lut, carry),
            dsp18: dsp_alt(&dsp::MULT18, kbits, w, lut, carry),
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
    // The same multiplier's DSP blocks (the LUTs they save scale with the array's).
    cost.dsp16.blocks = m.cost.dsp16.blocks;
    cost.dsp18.blocks = m.cost.dsp18.blocks;
    // The SB_MAC16's adder takes the addend as well.
    if cost.dsp16.blocks > 0.0 {
        cost.dsp16.ns_saved += T_LUT_NS * extra;
    }
    Block {
        cost,
        delay_ns: m.delay_ns + T_LUT_NS * extra,
    }
}

/// [`macc`] as two segments a pipeline register may go between: the product (with the
/// whole `$macc`'s area) and the level its addends add. Chained, they are [`macc`] (and on
/// the UP5K the block's adder, `DspAlt::ns_adder`).
pub fn macc_split(a: Operand, b: Operand, addends: u32, w_sum: u32) -> (Block, Block) {
    let m = macc(a, b, addends, w_sum);
    let p = mul(a, b).delay_ns;
    let mut add = Block {
        cost: Cost::ZERO,
        delay_ns: m.delay_ns - p + T_MERGE_NS,
    };
    // On the UP5K, the addend in the product's sub-stage goes through the SB_MAC16's adder
    // (placed: `synth`'s timing copy shows `OUTPUT_SELECT` 0 on exactly those blocks).
    if m.cost.dsp16.blocks > 0.0 {
        add.cost.dsp16.ns_adder = dsp::T_MAC16_ADD_NS / super::Part::Up5k.timing_scale();
    }
    (
        Block {
            cost: m.cost,
            delay_ns: p,
        },
        add,
    )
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

/// The LUT levels and nets of one square-root iteration beside its carry chain: 3.6 ns,
/// fitted on the default unit's `angle_root` placed alone uncut (8.9 MHz) and cut into
/// 3, 4, 6 and 6 sub-stages (17.8, 29.5, 41.1, 43.3 MHz at 20, 30, 40 and 50 MHz
/// targets); 3.0 before, which left every angle-mode row 7-11 % optimistic.
pub const T_ISQRT_STEP_NS: f64 = 3.6;

/// One step of the log2 unit's normaliser (`rtl_model/brdf_log2.v`: the zero test of `m`'s
/// top `s` bits, the 2:1 shift mux over `m` with that test's fan-out, `k + s`) as a
/// segment of its own, before [`Block::then`] takes the merged level off at each boundary:
/// fitted on the teapot unit's log_norm (`fd` 19, five steps) placed alone between
/// registers with a register after the clamp and before the table read (the five steps
/// one sub-stage): 96.3 MHz on the HX8K, 30.9 MHz on the UP5K (12.7 HX8K ns at its 2.55
/// scale; 5 x 3.5 - 4 x 1.5 = 11.5). The UP5K's figure is fitted, the HX8K's (9.2 ns
/// less its register) is then 1.25x high (docs/calibration.md, "log_norm"). 2.2 ns per
/// step at most before (a compare and a mux, merged), about half the placed path.
pub const T_NORM_STEP_NS: f64 = 3.5;

/// What each segment of log_norm (the clamp, each normaliser step, the table read) takes
/// more in a whole placed UP5K unit than [`T_NORM_STEP_NS`]'s fit alone and
/// `UP5K_UNIT_ROUTING` give (`placed_on_up5k`): its sub-stages were placed 0.2-1.7 HX8K ns
/// over that in the units of docs/calibration.md "The UP5K placed whole" (five sub-stages
/// of two to four segments); the most per segment, in the narrow unit's steps and read.
/// Fitted, not a bound.
pub const T_NORM_PLACED_UP5K_NS: f64 = 0.45;

/// What the distance form's squares segment (the row groups' 3:2 levels and the square's
/// carry chain, `CUT_DOT` bit 0) takes less in a whole placed UP5K unit than its fit alone
/// with `UP5K_UNIT_ROUTING` (`placed_on_up5k`): placed whole 22.2-23.7 ns against 23.2
/// alone, the one segment the whole unit does not slow (docs/calibration.md "The UP5K
/// placed whole"). Fitted, not a bound.
pub const T_SQUARES_PLACED_UP5K_NS: f64 = -0.6;

/// What the distance form's sum (its two 3:2 compressor levels and carry chain, `CUT_DOT`
/// bit 3's segment) takes more in a whole placed UP5K unit than its fit with
/// `UP5K_UNIT_ROUTING` (`placed_on_up5k`, charged on the chain, so on the sum whole and on
/// the chain when bit 4 parts them): placed whole in the teapot unit at 40 MHz's cuts
/// 24.2-25.2 ns over eight placements (seeds 1-3) and 25.71 ns in the design search's
/// teapot answer (seed 1), against 25.0 estimated without it (docs/calibration.md "The
/// UP5K placed whole"). Fitted on the worst, not a bound.
pub const T_DOT_SUM_PLACED_UP5K_NS: f64 = 0.3;

/// Restoring square root of a `radicand`-bit unsigned integer as `rtl_model/brdf_isqrt.v`
/// unrolls it: `H = radicand / 2` iterations, each an `(H + 2)`-bit comparison and
/// subtraction and a restore mux (Yosys trims little of the constant-zero upper bits of the
/// early iterations: 1.68 SB_CARRY and 3.2 SB_LUT4 per iteration bit, measured at H = 16),
/// and with `round` the correction `r + (rem > r)`. Combinational (one pipeline stage): the
/// delay is the sum of the iterations', a carry chain and about three LUT levels and nets
/// each (6.3 ns per 18-bit iteration, `T_ISQRT_STEP_NS`).
pub fn isqrt(radicand: u32, round: bool) -> Block {
    let (step, h, rounding) = isqrt_steps(radicand, round);
    let b = Block {
        cost: step.cost * h as f64,
        delay_ns: step.delay_ns * h as f64,
    };
    b.then(rounding)
}

/// [`isqrt`] as the places a pipeline register can go between: one iteration (of `h`)
/// and the rounding correction after them (`Block::NONE` without rounding).
pub fn isqrt_steps(radicand: u32, round: bool) -> (Block, u32, Block) {
    let h = radicand.div_ceil(2).max(1);
    let bits = (h + 2) as f64;
    let step = Block {
        cost: Cost {
            ge: 6.0 * bits,
            lut4: 2.7 * bits,
            carry: 1.5 * bits,
            ..Cost::ZERO
        },
        delay_ns: T_ISQRT_STEP_NS + T_CARRY_NS * (h + 2) as f64,
    };
    let rounding = if round {
        cmp(h + 2).then(add(h))
    } else {
        Block::NONE
    };
    (step, h, rounding)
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
