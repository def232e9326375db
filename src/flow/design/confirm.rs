//! The finalists through Yosys and nextpnr (`rtl::synth`): the whole unit placed when the
//! estimate says it fits the part or nearly (`Candidate::near_fit`), each stage placed
//! alone otherwise (as `synth --per-stage` does), and the figures the choice uses.

use super::{Candidate, Requirement, Result};
use crate::device::design::Design;
use crate::rtl::synth::{self, Options};
use serde::Serialize;

/// A finalist's synthesised figures.
#[derive(Clone, Debug, Serialize)]
pub struct Synthesised {
    /// LUT4 + CARRY + DFF as Yosys maps them.
    pub cells: u64,
    pub lut4: u64,
    pub carry: u64,
    pub dff: u64,
    pub bram: u64,
    pub dsp: u64,
    /// Placed and routed (the whole unit, or the slowest stage placed alone).
    pub fmax_mhz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fmax_note: Option<String>,
    /// Whether the stages were placed one by one (the whole unit did not fit).
    pub per_stage: bool,
    /// Whether the synthesised cells fit the part.
    pub fits: bool,
    pub seconds: f64,
}

/// Synthesises `c` for the requirement's part.
pub fn confirm(c: &Candidate, r: &Requirement, seed: u64) -> Result<Synthesised> {
    let d = Design::new(&c.config)?;
    let mut o = Options::new(r.part);
    o.transistors = false;
    o.seed = seed;
    // Placed for the clock it must meet: nextpnr's timing-driven placement then works for it.
    o.freq_mhz = r.target_mhz;
    // nextpnr places only what fits: a unit over the part's LUTs is placed stage by stage,
    // unless it is near enough for the placement to decide (`Candidate::near_fit`).
    o.per_stage = c.fails.contains(&super::Limit::Fit) && !c.near_fit(r);
    // The ECP5 has no nextpnr here: resource counts only.
    o.place_and_route = r.part.is_ice40();
    let s = synth::synth(&d, &o)?;
    let (lut_cap, bram_cap) = r.part.capacity();
    Ok(Synthesised {
        cells: s.ice40.cells(),
        lut4: s.ice40.lut4,
        carry: s.ice40.carry,
        dff: s.ice40.dff,
        bram: s.ice40.bram,
        dsp: s.ice40.dsp,
        fmax_mhz: s.fmax_mhz,
        fmax_note: s.fmax_note,
        per_stage: o.per_stage,
        fits: s.ice40.lut4 <= lut_cap as u64
            && s.ice40.bram <= bram_cap as u64
            && s.ice40.dsp <= r.part.dsp_capacity() as u64,
        seconds: s.timings.total_s,
    })
}
