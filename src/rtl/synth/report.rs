//! What `chebrdf synth` reports: the measured figures beside the estimate's and their
//! ratios, per stage with `--per-stage`, the tools' wall times, and the readable table.

use crate::cost::Ice40;
use crate::cost::Part;
use crate::models::estimate::Estimate;
use serde::Serialize;

/// Wall time of each tool run, seconds.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timings {
    pub export_s: f64,
    pub yosys_ice40_s: f64,
    pub yosys_cmos_s: f64,
    pub nextpnr_s: f64,
    pub total_s: f64,
}

/// Measured / estimated, per figure (`None` where a side is missing or zero).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Ratios {
    /// LUT4 + CARRY + DFF.
    pub cells: Option<f64>,
    pub lut4: Option<f64>,
    pub carry: Option<f64>,
    pub dff: Option<f64>,
    pub bram: Option<f64>,
    pub dsp: Option<f64>,
    /// transistors / 4 against `ge_logic`.
    pub ge_logic: Option<f64>,
    pub fmax: Option<f64>,
}

/// What `chebrdf synth` reports.
#[derive(Clone, Debug, Serialize)]
pub struct SynthReport {
    pub config: String,
    pub part: Part,
    /// Cells of `brdf_unit` after `synth_ice40` (SB_DFF* of every flavour summed).
    pub ice40: Ice40,
    /// Every cell type and its count, as Yosys reports them.
    pub cells_by_type: std::collections::BTreeMap<String, u64>,
    /// Yosys's CMOS transistor estimate of `brdf_unit` (the ROM a black box).
    pub transistors: Option<u64>,
    /// `transistors / 4`: NAND2 gate equivalents.
    pub ge_logic: Option<f64>,
    /// nextpnr's Fmax of the clock; `None` when not placed (or it did not fit).
    pub fmax_mhz: Option<f64>,
    /// Why there is no Fmax, when there is none; where it comes from when it is the
    /// per-stage figure.
    pub fmax_note: Option<String>,
    /// nextpnr's Fmax of the whole unit (`fmax_mhz` unless it did not fit and the
    /// per-stage figure stands in).
    pub whole_fmax_mhz: Option<f64>,
    /// `--per-stage`: each stage placed and routed alone.
    pub per_stage: Option<Vec<StageSynth>>,
    pub estimate: Estimate,
    /// measured / estimate.
    pub ratio: Ratios,
    pub timings: Timings,
}

/// One stage of `--per-stage`: nextpnr's Fmax of the stage alone beside the estimate's.
#[derive(Clone, Debug, Serialize)]
pub struct StageSynth {
    pub stage: &'static str,
    pub fmax_mhz: Option<f64>,
    pub estimate_fmax_mhz: f64,
    /// The estimate's path of the stage (HX8K ns).
    pub estimate_path_ns: f64,
    /// Cells of the stage's logic and register (`stage_unit`).
    pub cells: Ice40,
    pub estimate_cells: Ice40,
    /// What the stage's wrapper does differently from the unit.
    pub note: Option<&'static str>,
    pub yosys_s: f64,
    pub nextpnr_s: f64,
}

/// The readable report.
pub fn summary(r: &SynthReport) -> String {
    let e = &r.estimate;
    let ratio = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    let opt = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |v| format!("{v:.p$}"));
    let part = match r.part {
        Part::Hx8k => "iCE40 hx8k (no DSPs)".to_string(),
        Part::Up5k => "iCE40 up5k (multipliers in SB_MAC16, synth_ice40 -dsp)".to_string(),
        Part::Ecp5 => "ECP5 LFE5U-25F (synth_ecp5; DSP = MULT18X18D)".to_string(),
    };
    let names = if r.part.is_ice40() {
        ["SB_LUT4", "SB_CARRY", "SB_DFF*", "SB_RAM40_4K"]
    } else {
        ["LUT4", "CCU2C", "TRELLIS_FF", "DP16KD"]
    };
    let mut s = format!(
        "{}\npart: {part}\n\n{:<22} {:>12} {:>12} {:>9}\n",
        r.config, "", "measured", "estimate", "ratio"
    );
    let mut row = |name: &str, m: String, est: String, rt: Option<f64>| {
        s += &format!("{name:<22} {m:>12} {est:>12} {:>9}\n", ratio(rt));
    };
    // The cell counts, measured beside estimated: one row each, in the report's order.
    let (m, est, q) = (&r.ice40, &e.ice40, &r.ratio);
    let counts = [
        (names[0], m.lut4, est.lut4, q.lut4),
        (names[1], m.carry, est.carry, q.carry),
        (names[2], m.dff, est.dff, q.dff),
        ("LUT4+CARRY+DFF", m.cells(), est.cells(), q.cells),
        (names[3], m.bram, est.bram, q.bram),
        ("DSP", m.dsp, est.dsp, q.dsp),
    ];
    for (name, measured, estimated, rt) in counts {
        row(name, measured.to_string(), estimated.to_string(), rt);
    }
    row(
        "GE (logic)",
        opt(r.ge_logic, 0),
        format!("{:.0}", e.ge_logic),
        r.ratio.ge_logic,
    );
    row(
        "Fmax MHz",
        opt(r.fmax_mhz, 1),
        format!("{:.1}", e.fmax_mhz),
        r.ratio.fmax,
    );
    if let Some(t) = r.transistors {
        s += &format!("transistors (CMOS, ROM excluded): {t}\n");
    }
    if let Some(n) = &r.fmax_note {
        s += &format!("Fmax: {n}\n");
    }
    if let Some(st) = &r.per_stage {
        s += &format!(
            "\nper stage, each placed alone:\n{:<11} {:>9} {:>9} {:>7} {:>9} {:>7} {:>7} {:>5} {:>4}\n",
            "stage", "Fmax MHz", "est. MHz", "ratio", "path ns", "LUT4", "est.", "DSP", "est."
        );
        for x in st {
            s += &format!(
                "{:<11} {:>9} {:>9.1} {:>7} {:>9.2} {:>7} {:>7} {:>5} {:>4}{}\n",
                x.stage,
                opt(x.fmax_mhz, 1),
                x.estimate_fmax_mhz,
                ratio(x.fmax_mhz.map(|f| f / x.estimate_fmax_mhz)),
                x.estimate_path_ns,
                x.cells.lut4,
                x.estimate_cells.lut4,
                x.cells.dsp,
                x.estimate_cells.dsp,
                x.note.map_or(String::new(), |n| format!("  ({n})")),
            );
        }
    }
    s += &format!(
        "time: export {:.1} s, yosys ice40 {:.1} s, yosys cmos {:.1} s, nextpnr {:.1} s, total {:.1} s\n",
        r.timings.export_s,
        r.timings.yosys_ice40_s,
        r.timings.yosys_cmos_s,
        r.timings.nextpnr_s,
        r.timings.total_s
    );
    s
}
