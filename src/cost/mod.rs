//! The cost model: area and delay of the datapath's primitives as functions of their operand
//! widths, in NAND2 gate equivalents (GE) and in iCE40 cells, with the combinational delay
//! on an iCE40 that sets the clock rate. Nothing here knows about BRDFs (the layer lies
//! below `device`): the blocks cost themselves from what they were compiled for with these
//! functions (`DotProduct::cost`, `AngleUnit::cost`, `Horner::cost`, ...), [`cuts`] cuts a
//! stage's segments to a clock, and `models::estimate` sums them per pipeline stage.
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
//! Choice of part. The HX8K (ct256) is the default and has no DSP blocks: every
//! multiplier is a LUT array. On the UP5K the multipliers go to its eight SB_MAC16 as
//! `synth_ice40 -dsp` maps them ([`dsp`]: Yosys's `mul2dsp` slicing, counted exactly), the
//! LUTs and carries they save taken off ([`Part::cells`]) and their LUT delay off the path
//! ([`Part::path_ns`]); its other delays are the HX8K's times [`Part::timing_scale`]. The
//! ECP5 (LFE5U-25F) counts LUT4, CCU2C, TRELLIS_FF, DP16KD and MULT18X18D, scaled from the
//! iCE40 figures ([`ECP5_LUT4_PER_ICE40`], [`ECP5_CCU2C_PER_CARRY`]); it has no timing
//! model (no nextpnr-ecp5 here to fit one on): its Fmax is NaN, `null` in JSON.

pub mod cuts;
pub mod dsp;
mod logic;

pub use logic::{Seg, StageLogic, chain};

use crate::hw::fixed_point::Format;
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
    /// What the multipliers of this area become on a part with 16x16 DSPs (SB_MAC16).
    #[serde(skip)]
    pub dsp16: DspAlt,
    /// ... and with 18x18 DSPs (ECP5 MULT18X18D).
    #[serde(skip)]
    pub dsp18: DspAlt,
}

/// The multipliers of an area mapped to DSP blocks by Yosys's `mul2dsp` rule
/// ([`dsp::slices`]): the blocks they take and the LUT4 and CARRY this saves (the LUT
/// array less what stays in LUTs: the adders that sum the slices, the slices too small for
/// a DSP).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DspAlt {
    pub blocks: f64,
    pub lut4_saved: f64,
    pub carry_saved: f64,
    /// The delay the largest of the multipliers saves in a DSP (its LUT array's, and the
    /// addend the DSP's accumulator takes): combined by `max`, since an area does not know
    /// which multipliers are in series (conservative where two are).
    pub ns_saved: f64,
    /// The delay (HX8K ns, before [`Part::timing_scale`]) of the path through the DSP
    /// that replaces it on the UP5K: the multiplier in its SB_MAC16 with the nets into and
    /// out of the block ([`dsp::mac16_path_ns`]); combined by `max` as `ns_saved`.
    pub ns_taken: f64,
    /// The delay (HX8K ns) the UP5K path takes after the DSPs of a split product whose
    /// slices are registered apart (`dsp::CUT_SLICES_BIT`): their sum, at the head of the
    /// segment after the cut ([`slices_apart`]); combined by `max` as `ns_saved`.
    pub ns_after: f64,
    /// The UP5K only: what this logic's fabric delay is off by in a whole placed unit
    /// beyond [`UP5K_UNIT_ROUTING`] (HX8K ns, either sign), where one block's placements
    /// showed it ([`placed_on_up5k`]). Summed along a path (and over blocks side by side,
    /// which only overstates).
    pub ns_placed: f64,
    /// The delay (HX8K ns) of the SB_MAC16's adder where a product's addend shares its
    /// segment, so that Yosys folds it into the block (`OUTPUT_SELECT` 0): charged on the
    /// UP5K with the product only (`macc_split`'s addend carries it); combined by `max`.
    pub ns_adder: f64,
}

impl DspAlt {
    pub const ZERO: DspAlt = DspAlt {
        blocks: 0.0,
        lut4_saved: 0.0,
        carry_saved: 0.0,
        ns_saved: 0.0,
        ns_taken: 0.0,
        ns_after: 0.0,
        ns_placed: 0.0,
        ns_adder: 0.0,
    };
    fn add(self, o: DspAlt) -> DspAlt {
        DspAlt {
            blocks: self.blocks + o.blocks,
            lut4_saved: self.lut4_saved + o.lut4_saved,
            carry_saved: self.carry_saved + o.carry_saved,
            ns_saved: self.ns_saved.max(o.ns_saved),
            ns_taken: self.ns_taken.max(o.ns_taken),
            ns_after: self.ns_after.max(o.ns_after),
            ns_placed: self.ns_placed + o.ns_placed,
            ns_adder: self.ns_adder.max(o.ns_adder),
        }
    }
    fn scale(self, k: f64) -> DspAlt {
        DspAlt {
            blocks: self.blocks * k,
            lut4_saved: self.lut4_saved * k,
            carry_saved: self.carry_saved * k,
            ns_saved: if k > 0.0 { self.ns_saved } else { 0.0 },
            ns_taken: if k > 0.0 { self.ns_taken } else { 0.0 },
            ns_after: if k > 0.0 { self.ns_after } else { 0.0 },
            ns_placed: if k > 0.0 { self.ns_placed } else { 0.0 },
            ns_adder: if k > 0.0 { self.ns_adder } else { 0.0 },
        }
    }
}

impl Cost {
    pub const ZERO: Cost = Cost {
        ge: 0.0,
        lut4: 0.0,
        carry: 0.0,
        dff: 0.0,
        bram: 0.0,
        dsp16: DspAlt::ZERO,
        dsp18: DspAlt::ZERO,
    };

    /// The three logic-cell counts the calibration compares: LUT4 + CARRY + DFF.
    pub fn cells(&self) -> f64 {
        self.lut4 + self.carry + self.dff
    }

    /// `self` with the DSP blocks of `n` copies of `of`'s multipliers (where an area was
    /// scaled by a fitted factor, the blocks stay whole).
    pub fn with_dsp_blocks_of(mut self, of: Cost, n: f64) -> Cost {
        self.dsp16.blocks = of.dsp16.blocks * n;
        self.dsp18.blocks = of.dsp18.blocks * n;
        self
    }

    /// `self` with no DSP alternative: logic Yosys does not see as a `$mul` (a product
    /// written out as its partial products, as the distance form's squares are), which
    /// `synth_ice40 -dsp` and `synth_ecp5` leave in LUTs.
    pub fn in_luts_only(mut self) -> Cost {
        self.dsp16 = DspAlt::ZERO;
        self.dsp18 = DspAlt::ZERO;
        self
    }

    /// Rounded to whole cells (for display).
    pub fn rounded(&self) -> Cost {
        Cost {
            ge: self.ge.round(),
            lut4: self.lut4.round(),
            carry: self.carry.round(),
            dff: self.dff.round(),
            bram: self.bram.round(),
            ..*self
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
            dsp16: self.dsp16.add(o.dsp16),
            dsp18: self.dsp18.add(o.dsp18),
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
            dsp16: self.dsp16.scale(k),
            dsp18: self.dsp18.scale(k),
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

/// iCE40 cell counts (rounded to whole cells).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Ice40 {
    pub lut4: u64,
    pub carry: u64,
    pub dff: u64,
    pub bram: u64,
    /// DSP blocks (SB_MAC16 on the UP5K, MULT18X18D on the ECP5; 0 on the HX8K).
    pub dsp: u64,
}

impl Ice40 {
    pub fn of(c: &Cost) -> Ice40 {
        Ice40 {
            lut4: c.lut4.round() as u64,
            carry: c.carry.round() as u64,
            dff: c.dff.round() as u64,
            bram: c.bram.round() as u64,
            dsp: 0,
        }
    }
    /// LUT4 + CARRY + DFF, the figure the calibration compares.
    pub fn cells(&self) -> u64 {
        self.lut4 + self.carry + self.dff
    }
}

/// The devices the estimate and `synth` know.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    /// iCE40 HX8K (ct256): 7680 LUT4, 32 BRAM, no DSP. The default.
    #[default]
    Hx8k,
    /// iCE40 UP5K (sg48): 5280 LUT4, 30 BRAM, 8 SB_MAC16 (multipliers mapped to them,
    /// `synth_ice40 -dsp`).
    Up5k,
    /// Lattice ECP5 LFE5U-25F: 24 288 LUT4, 56 DP16KD, 28 MULT18X18D (`synth_ecp5`;
    /// resource counts only: no nextpnr-ecp5 is packaged here, and no timing model).
    Ecp5,
}

/// What a whole placed UP5K unit adds to its fabric's delays ([`Part::path_ns`]): the
/// factor on the LUT and carry part of every path, fitted with the per-block corrections
/// ([`placed_on_up5k`]) on four units placed whole (nextpnr-ice40 0.4, each one's SDF read
/// register to register; `tests/calibration.rs`'s `PLACED_UP5K`, docs/calibration.md "The
/// UP5K placed whole"): each unit's estimated longest path at or above its placed one (the
/// teapot unit at 40 MHz's cuts, its dot product's sum 24.86 ns placed, sets it), and that
/// unit still cut for 40 MHz. Fitted, not a bound: a margin over a few placements.
pub const UP5K_UNIT_ROUTING: f64 = 1.08;

/// `b` with `ns` (HX8K ns, either sign) more on the UP5K only ([`DspAlt::ns_placed`]):
/// where a block's delay in whole placed units is off its fit by more than
/// [`UP5K_UNIT_ROUTING`] says. The HX8K's and the ECP5's paths are `b`'s.
pub fn placed_on_up5k(mut b: Block, ns: f64) -> Block {
    b.cost.dsp16.ns_placed += ns;
    b
}

/// ECP5 LUT4 per iCE40 LUT4 of the same logic (the multipliers already in DSPs): ABC
/// maps to the same 4-input LUTs, but the ECP5's slice muxes (PFUMX, L6MUX21) absorb part
/// of the wide multiplexers. Fitted on the default configuration and the explog unit
/// (docs/calibration.md, "ECP5").
pub const ECP5_LUT4_PER_ICE40: f64 = 0.845;
/// ECP5 CCU2C per SB_CARRY: a CCU2C holds two carry bits.
pub const ECP5_CCU2C_PER_CARRY: f64 = 0.705;

impl Part {
    pub const ALL: [Part; 3] = [Part::Hx8k, Part::Up5k, Part::Ecp5];

    pub const fn name(&self) -> &'static str {
        match self {
            Part::Hx8k => "hx8k",
            Part::Up5k => "up5k",
            Part::Ecp5 => "ecp5",
        }
    }

    /// Whether the part is an iCE40 (placed with nextpnr-ice40).
    pub const fn is_ice40(&self) -> bool {
        matches!(self, Part::Hx8k | Part::Up5k)
    }

    /// nextpnr-ice40 flags selecting the device and package (the ECP5 has none here).
    pub const fn nextpnr_args(&self) -> [&'static str; 3] {
        match self {
            Part::Hx8k => ["--hx8k", "--package", "ct256"],
            Part::Up5k | Part::Ecp5 => ["--up5k", "--package", "sg48"],
        }
    }

    /// Capacity: (LUT4, BRAM) of the device.
    pub const fn capacity(&self) -> (u32, u32) {
        match self {
            Part::Hx8k => (7680, 32),
            Part::Up5k => (5280, 30),
            Part::Ecp5 => (24288, 56),
        }
    }

    /// DSP blocks of the device.
    pub const fn dsp_capacity(&self) -> u32 {
        match self {
            Part::Hx8k => 0,
            Part::Up5k => 8,
            Part::Ecp5 => 28,
        }
    }

    /// Delay of the part relative to the HX8K, measured with nextpnr on the same netlists
    /// (a 16-bit comparator, an 8x8 multiplier, a 16-bit square root: 2.5, 2.7, 2.5). The
    /// ECP5 has no measured figure (no nextpnr-ecp5 here): NaN, reported as no Fmax.
    pub const fn timing_scale(&self) -> f64 {
        match self {
            Part::Hx8k => 1.0,
            Part::Up5k => 2.55,
            Part::Ecp5 => f64::NAN,
        }
    }

    /// The clock rate a stage of combinational delay `comb_ns` (HX8K ns) allows:
    /// clock-to-out, setup and the last net added, scaled to the part.
    pub fn fmax_mhz(&self, comb_ns: f64) -> f64 {
        1000.0 / ((comb_ns + T_REG_NS) * self.timing_scale())
    }

    /// The combinational delay of a block on the part, in HX8K ns (before
    /// [`Part::timing_scale`]): on the UP5K a multiplier in a SB_MAC16 has its LUT array's
    /// delay replaced by the block's (iCEcube2's multiplier delay and the nets to and from
    /// the DSP column, [`dsp::mac16_path_ns`]; docs/calibration.md "SB_MAC16 timing"), and
    /// a split product's slices summed after them where they are registered apart. What
    /// stays in the fabric is charged [`UP5K_UNIT_ROUTING`] times its delay, and the
    /// corrections of the blocks placed whole ([`DspAlt::ns_placed`]): the segments' delays
    /// were mostly fitted alone between registers, and a whole placed unit is slower
    /// (docs/calibration.md "The UP5K placed whole").
    pub fn path_ns(&self, b: &Block) -> f64 {
        match self {
            Part::Up5k => {
                let a = b.cost.dsp16;
                let (fabric, dsp) = if a.ns_saved > 0.0 || a.ns_after > 0.0 {
                    // The block's adder only with the product in the same run.
                    let adder = if a.ns_saved > 0.0 { a.ns_adder } else { 0.0 };
                    let dsp = a.ns_taken + a.ns_after + adder;
                    ((b.delay_ns - a.ns_saved).max(0.0), dsp)
                } else {
                    (b.delay_ns, 0.0)
                };
                (UP5K_UNIT_ROUTING * fabric + a.ns_placed).max(0.0) + dsp
            }
            Part::Hx8k | Part::Ecp5 => b.delay_ns,
        }
    }

    /// The part's cells of an area: on the HX8K the LUT arrays as they are; on the UP5K
    /// the multipliers in SB_MAC16 (the LUTs and carries they save taken off); on the
    /// ECP5 in MULT18X18D, and LUT4, CCU2C, TRELLIS_FF in the `lut4`, `carry`, `dff`
    /// fields (`bram` stays the 4 kbit count: [`dp16kd_blocks`] counts the ROM's).
    pub fn cells(&self, c: &Cost) -> Ice40 {
        let mut e = Ice40::of(c);
        match self {
            Part::Hx8k => {}
            Part::Up5k => {
                let a = c.dsp16;
                e.lut4 = (c.lut4 - a.lut4_saved).max(0.0).round() as u64;
                e.carry = (c.carry - a.carry_saved).max(0.0).round() as u64;
                e.dsp = a.blocks.round() as u64;
            }
            Part::Ecp5 => {
                let a = c.dsp18;
                e.lut4 = ((c.lut4 - a.lut4_saved).max(0.0) * ECP5_LUT4_PER_ICE40).round() as u64;
                e.carry =
                    ((c.carry - a.carry_saved).max(0.0) * ECP5_CCU2C_PER_CARRY).round() as u64;
                e.dsp = a.blocks.round() as u64;
            }
        }
        e
    }
}

/// ECP5 DP16KD blocks (18 kbit) holding `words` x `width`, over the block's shapes
/// 16384x1, 8192x2, 4096x4, 2048x9, 1024x18, 512x36.
pub fn dp16kd_blocks(words: u64, width: u32) -> u64 {
    [
        (16384u64, 1u64),
        (8192, 2),
        (4096, 4),
        (2048, 9),
        (1024, 18),
        (512, 36),
    ]
    .iter()
    .map(|&(d, w)| words.div_ceil(d) * (width as u64).div_ceil(w))
    .min()
    .unwrap_or(0)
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
            "ecp5" => Ok(Part::Ecp5),
            _ => Err(format!("unknown part `{s}` (expected hx8k, up5k or ecp5)")),
        }
    }
}

// The primitives and the timing constants they are fitted with: `primitives.rs`.
mod primitives;
pub use primitives::*;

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
