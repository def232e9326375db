//! The analytic estimate of a design: each stage's logic is its blocks' own cost
//! (`Design::stage_logic`: `DotProduct::cost`, `AngleUnit::cost`, `Rom::cost`,
//! `Horner::cost`, `clamp::cost`, ...), each stage adds the register that ends it
//! (`Design::register_bits`), and the longest stage sets the clock.
//!
//! ```text
//!   stage k:   |r(k-1)| --[ unit(s) of stage k: Block { cost, delay_ns } ]--> |r(k)|
//!   area  = sum over stages (logic + register bits) + ROM
//!   fmax  = 1 / max over stages (T_REG + delay_ns)       (times the part's timing scale)
//! ```
//!
//! The register of each stage holds what `rtl_model/brdf_unit.v` registers there (the
//! valid bit, the exponent until the ROM read, the signals the next stage needs); the ROM's
//! output register is the block RAM's own. Its read delay and the bad-address mask are on
//! the path of the stage after the read (`horner1`).

use crate::cost::{self, Cost, Ice40, Part, RomKind, cuts};
use crate::device::design::Design;
use crate::device::units::Back;
use crate::hw::clock::initiation_interval;
use serde::Serialize;

/// One stage of the estimate.
#[derive(Clone, Debug, Serialize)]
pub struct StageEstimate {
    pub stage: &'static str,
    /// Logic and register of the stage (the ROM of the reading stage included).
    pub ge: f64,
    pub ice40: Ice40,
    /// Bits of the register that ends the stage.
    pub register_bits: u32,
    /// Combinational delay from the register before to the one after (HX8K ns).
    pub path_ns: f64,
    /// The clock this stage alone would allow on the part.
    pub fmax_mhz: f64,
    /// Registers of the stage (1 + its cuts, `target_mhz`).
    pub depth: usize,
    /// A cut stage's sub-stage paths (HX8K ns), in order; empty when uncut.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sub_paths_ns: Vec<f64>,
}

/// The ROM as the estimate sees it.
#[derive(Clone, Debug, Serialize)]
pub struct RomEstimate {
    pub words: u64,
    pub word_bits: u32,
    /// Columns that are not constant over the words (synthesis keeps only these).
    pub live_bits: u32,
    pub kind: RomKind,
    pub bram: u64,
    /// GE of the ROM unit, array and address logic (not part of `ge_logic`).
    pub ge: f64,
}

/// What `chebrdf estimate` reports.
#[derive(Clone, Debug, Serialize)]
pub struct Estimate {
    pub part: Part,
    /// Everything, the ROM array included.
    pub ge: f64,
    /// Logic and registers only: comparable with Yosys's `stat -tech cmos` / 4 (the ROM is
    /// a black box there).
    pub ge_logic: f64,
    pub ice40: Ice40,
    pub latency_cycles: usize,
    pub initiation_interval: usize,
    /// The stage with the longest path.
    pub critical_stage: &'static str,
    pub critical_path_ns: f64,
    pub fmax_mhz: f64,
    /// Whether the cells fit the part (LUT4 and BRAM).
    pub fits: bool,
    pub rom: RomEstimate,
    pub stages: Vec<StageEstimate>,
}

/// The estimate of `d` on `part` (the cuts of `d` were chosen for `d.cfg.part()`; another
/// part times the same structure).
pub fn estimate(d: &Design, part: Part) -> Estimate {
    // The paper unit's ROM (array, address check, mask) is reported apart from the logic:
    // Yosys's CMOS count sees it as a black box. The explog unit's tables are LUTs inside
    // its stages.
    let paper = match &d.back {
        Back::Paper(p) => Some((p, p.rom.cost(d.w.w_n))),
        Back::Explog(_) => None,
    };
    let rom_ge_array = paper.as_ref().map_or(0.0, |(_, (_, b))| b.cost.ge);

    let mut stages = Vec::new();
    let mut total = Cost::ZERO;
    for (&kind, cut) in d.stages.iter().zip(&d.cuts) {
        // The segments of the stage (the ROM's read delay on horner1's: `Design::stage_logic`).
        let logic = d.stage_logic(kind);
        let mut b = logic.block_on(part);
        // The ROM is read by the argument stage; its output register starts horner1's path.
        if let Some((_, (_, rom))) = &paper
            && kind.info().reads_rom
        {
            b.cost += rom.cost;
        }
        let mut bits = d.register_bits(kind);
        let mut sub_paths_ns = Vec::new();
        let mut path = part.path_ns(&b);
        if cut.depth > 1 {
            bits += cuts::added_register_bits(&logic, cut, d.through_bits(kind));
            sub_paths_ns = cuts::sub_paths(&logic, cut, part);
            path = sub_paths_ns.iter().copied().fold(0.0, f64::max);
        }
        let cost = b.cost + cost::reg(bits);
        total += cost;
        stages.push(StageEstimate {
            stage: kind.name(),
            ge: cost.ge,
            ice40: part.cells(&cost),
            register_bits: bits,
            path_ns: path,
            fmax_mhz: part.fmax_mhz(path),
            depth: cut.depth,
            sub_paths_ns,
        });
    }
    // Valid and handshake glue of the unit.
    total += cost::logic(4.0 + d.latency() as f64, 1.0).cost;
    let crit = stages
        .iter()
        .max_by(|a, b| a.path_ns.total_cmp(&b.path_ns))
        .expect("a design has stages");
    let mut ice40 = part.cells(&total);
    if let Some((p, (RomKind::Bram, _))) = &paper
        && part == Part::Ecp5
    {
        ice40.bram = cost::dp16kd_blocks(p.rom.words.len() as u64, p.rom.live_bits().iter().sum());
    }
    let (lut_cap, bram_cap) = part.capacity();
    Estimate {
        part,
        ge: total.ge,
        ge_logic: total.ge - rom_ge_array,
        ice40,
        latency_cycles: d.latency(),
        initiation_interval: initiation_interval(&d),
        critical_stage: crit.stage,
        critical_path_ns: crit.path_ns,
        fmax_mhz: part.fmax_mhz(crit.path_ns),
        fits: ice40.lut4 <= lut_cap as u64
            && ice40.bram <= bram_cap as u64
            && ice40.dsp <= part.dsp_capacity() as u64,
        rom: match &d.back {
            // The two segment tables, in LUTs.
            Back::Explog(x) => RomEstimate {
                words: (x.log.table.words.len() + x.exp.table.words.len()) as u64,
                word_bits: x.fmt.log.word_bits().max(x.fmt.exp.word_bits()),
                live_bits: x.fmt.log.word_bits() + x.fmt.exp.word_bits(),
                kind: RomKind::Lut,
                bram: 0,
                ge: 0.0,
            },
            Back::Paper(p) => RomEstimate {
                words: p.rom.words.len() as u64,
                word_bits: p.rom.word_bits(),
                live_bits: p.rom.live_bits().iter().sum(),
                kind: p.rom.cost(d.w.w_n).0,
                bram: ice40.bram,
                ge: rom_ge_array,
            },
        },
        stages,
    }
}

/// The cell counts of the part, by the names its synthesis reports them under.
fn cell_line(part: Part, c: &Ice40) -> String {
    match part {
        Part::Hx8k => format!(
            "{} SB_LUT4, {} SB_CARRY, {} SB_DFF, {} SB_RAM40_4K",
            c.lut4, c.carry, c.dff, c.bram
        ),
        Part::Up5k => format!(
            "{} SB_LUT4, {} SB_CARRY, {} SB_DFF, {} SB_RAM40_4K, {} SB_MAC16",
            c.lut4, c.carry, c.dff, c.bram, c.dsp
        ),
        Part::Ecp5 => format!(
            "{} LUT4, {} CCU2C, {} TRELLIS_FF, {} DP16KD, {} MULT18X18D",
            c.lut4, c.carry, c.dff, c.bram, c.dsp
        ),
    }
}

/// The readable form of an estimate.
pub fn summary(d: &Design, e: &Estimate) -> String {
    let mut s = format!(
        "{}\nestimate on {} {}: {:.0} GE ({:.0} logic + {:.0} ROM array)\n\
         cells: {} {}{}\n\
         ROM: {} words x {} bits ({} live columns) in {}\n\
         pipeline: latency {} cycles, initiation interval {}\n\
         critical path: {:.1} ns in stage {} -> Fmax {}\n\n",
        crate::device::describe::short(d),
        if e.part.is_ice40() { "iCE40" } else { "ECP5" },
        e.part,
        e.ge,
        e.ge_logic,
        e.rom.ge,
        cell_line(e.part, &e.ice40),
        format_args!("({} logic cells)", e.ice40.cells()),
        if e.fits {
            String::new()
        } else {
            format!(
                "\n  (does NOT fit the {}: {} LUT4, {} BRAM and {} DSP available{})",
                e.part,
                e.part.capacity().0,
                e.part.capacity().1,
                e.part.dsp_capacity(),
                if e.ice40.dsp > e.part.dsp_capacity() as u64 {
                    format!(
                        "; the multipliers need {} DSPs (Yosys maps them all, so the netlist does not place)",
                        e.ice40.dsp
                    )
                } else {
                    String::new()
                }
            )
        },
        e.rom.words,
        e.rom.word_bits,
        e.rom.live_bits,
        match e.rom.kind {
            RomKind::Bram => "block RAM",
            RomKind::Lut => "LUTs",
        },
        e.latency_cycles,
        e.initiation_interval,
        e.critical_path_ns,
        e.critical_stage,
        if e.fmax_mhz.is_nan() {
            "- (no timing model for the part)".to_string()
        } else {
            format!("{:.1} MHz", e.fmax_mhz)
        },
    );
    s += &format!(
        "{:<11} {:>9} {:>7} {:>7} {:>6} {:>5} {:>4} {:>6} {:>9} {:>9}\n",
        "stage", "GE", "LUT4", "CARRY", "DFF", "BRAM", "DSP", "reg", "path ns", "Fmax MHz"
    );
    for st in &e.stages {
        s += &format!(
            "{:<11} {:>9.0} {:>7} {:>7} {:>6} {:>5} {:>4} {:>6} {:>9.2} {:>9.1}\n",
            st.stage,
            st.ge,
            st.ice40.lut4,
            st.ice40.carry,
            st.ice40.dff,
            st.ice40.bram,
            st.ice40.dsp,
            st.register_bits,
            st.path_ns,
            st.fmax_mhz
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::config::{ArgMode, Config, Micro};

    fn est(cfg: Config) -> Estimate {
        estimate(&Design::new(&cfg).unwrap(), Part::Hx8k)
    }

    #[test]
    fn stages_sum_to_the_total_and_latency_is_the_design_s() {
        let cfg = Config::default();
        let d = Design::new(&cfg).unwrap();
        let e = estimate(&d, Part::Hx8k);
        assert_eq!(e.latency_cycles, d.latency());
        assert_eq!(e.stages.len(), d.latency());
        let lut: u64 = e.stages.iter().map(|s| s.ice40.lut4).sum();
        // Per-stage rounding and the glue logic: a few cells apart.
        assert!((lut as i64 - e.ice40.lut4 as i64).abs() <= 5 + e.stages.len() as i64);
        assert!(e.fmax_mhz > 0.0);
        let slowest = e.stages.iter().map(|s| s.fmax_mhz).fold(f64::MAX, f64::min);
        assert!((slowest - e.fmax_mhz).abs() < 1e-9);
    }

    #[test]
    fn wider_widths_cost_more() {
        let narrow = est(Config {
            w_in: Some(12),
            w_d: Some(14),
            ..Config::default()
        });
        let wide = est(Config::default());
        assert!(wide.ice40.lut4 > narrow.ice40.lut4);
        assert!(wide.ge > narrow.ge);
    }

    #[test]
    fn shared_has_interval_two_and_fewer_multiplier_cells() {
        let p = est(Config::default());
        let s = est(Config {
            micro: Micro::Shared,
            ..Config::default()
        });
        assert_eq!((p.initiation_interval, s.initiation_interval), (1, 2));
        assert!(s.ice40.lut4 < p.ice40.lut4);
    }

    #[test]
    fn cosine_mode_drops_the_square_root() {
        let a = est(Config::default());
        let c = est(Config {
            arg: ArgMode::Cosine,
            ..Config::default()
        });
        assert!(c.ice40.carry < a.ice40.carry);
        assert!(
            c.fmax_mhz > a.fmax_mhz,
            "the square root is the slowest stage"
        );
        assert_eq!(a.critical_stage, "angle_root");
    }
}
