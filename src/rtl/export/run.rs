//! The run of an export: the options, the cycle-accurate model driven over the samples with
//! its traffic (bubbles, stalls, resets), the lines of `stim.hex` and `expect.hex` streamed
//! into the staged directory, the counts, and the one-line summary the CLI prints.

use super::layout::{
    Layout, expect_layout, expect_values, rom_hex, rom_layout, seg_hex, seg_layout, stim_layout,
    stim_values,
};
use super::manifest::{manifest_json, params_vh};
use super::staged::StagedDir;
use super::{
    EXP_ROM_HEX, EXPECT_HEX, ExportError, LOG_ROM_HEX, MANIFEST, PARAMS_VH, ROM_HEX, Result,
    STIM_HEX, check_destination, io,
};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::hw::waveform::Waveform;
use crate::inputs::source::SampleSource;
use crate::io::output::AtomicFile;
use crate::models::cycle::{self, Driver, Traffic};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where the mid-run reset pulse goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MidReset {
    /// None.
    Off,
    /// At cycle `reset_cycles + interval * samples / 3`: inside the run, since taking the
    /// samples alone needs `interval * samples` cycles.
    #[default]
    Auto,
    /// At this cycle (no pulse if the run ends before).
    At(u64),
}

impl std::str::FromStr for MidReset {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "none" | "off" => Ok(MidReset::Off),
            "auto" => Ok(MidReset::Auto),
            _ => s
                .parse()
                .map(MidReset::At)
                .map_err(|_| format!("`{s}` is not a cycle number, `auto` or `none`")),
        }
    }
}

/// What to export.
pub struct Options {
    pub samples: SampleSource,
    pub seed: u64,
    pub mid_reset: MidReset,
    /// Where the samples came from, for the manifest (`random`, `csv sha256:...`).
    pub source: String,
    /// Also write the cycle-accurate model's waveform of exactly these cycles.
    pub vcd: Option<PathBuf>,
    /// Replace an existing vector set.
    pub force: bool,
}

/// What the vectors contain (`manifest.json`, `counts`).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    pub cycles: u64,
    /// Samples offered to the device (each is accepted once).
    pub samples: u64,
    /// Outputs taken (out_valid and ce high): samples minus those flushed by a reset.
    pub outputs: u64,
    pub flushed_by_reset: u64,
    pub reset_cycles: u64,
    /// Cycles with `ce` low.
    pub stall_cycles: u64,
    /// Cycles with `in_valid` low.
    pub bubble_cycles: u64,
    /// Enabled cycles with `in_valid` high and `in_ready` low (the source waits).
    pub input_waits: u64,
    /// Overflow events of the bit-true model over all samples.
    pub saturations: u64,
    pub wraps: u64,
}

/// The summary of an export.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub dir: PathBuf,
    pub latency: usize,
    pub interval: usize,
    pub mid_reset_at: Option<u64>,
    pub counts: Counts,
    pub files: BTreeMap<String, FileInfo>,
}

/// A file of the set, as the manifest lists it.
#[derive(Clone, Debug, Serialize)]
pub struct FileInfo {
    pub sha256: String,
    pub bytes: u64,
    pub lines: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layout: Option<Layout>,
}

/// Runs the cycle-accurate model on `opts.samples` and writes the vector set to `out`.
pub fn export(d: &Design, opts: &Options, out: &Path) -> Result<Summary> {
    check_destination(out, opts.force)?;
    let stage = StagedDir::new(out)?;

    let (samples_total, mut iter) = opts.samples.open(d.cfg.model, d.cfg.arg, d.cfg.n_max)?;
    let ii = crate::hw::clock::initiation_interval(&d) as u64;
    let mut traffic = Traffic::random(opts.seed);
    traffic.mid_reset_at = match opts.mid_reset {
        MidReset::Off => None,
        MidReset::Auto => Some(traffic.reset_cycles + ii * samples_total / 3),
        MidReset::At(c) => Some(c),
    };

    let mut counts = Counts::default();
    let mut port_err: Option<ExportError> = None;
    let n_limit = 1u64 << d.w_n();
    let feed = std::iter::from_fn(|| {
        let s = iter.next()?;
        let input: Input = d.quantize_input(&s);
        if input.n as u64 >= n_limit && port_err.is_none() {
            port_err = Some(ExportError::PortRange {
                index: counts.samples,
                n: input.n,
                w_n: d.w_n(),
            });
        }
        let tok = d.eval(&input);
        counts.samples += 1;
        counts.saturations += tok.events.saturations as u64;
        counts.wraps += tok.events.wraps as u64;
        Some((input, tok.out))
    });
    let mut driver = Driver::new(d, feed, traffic);

    let stim_l = stim_layout(d);
    let exp_l = expect_layout(d);
    let mut stim = stage.create(STIM_HEX)?;
    let mut expect = stage.create(EXPECT_HEX)?;
    let mut vcd_file = match &opts.vcd {
        Some(p) => Some(AtomicFile::create(p)?),
        None => None,
    };
    let mut wave = match vcd_file.as_mut() {
        Some(f) => Some(
            Waveform::new(f.writer(), "brdf_unit", &cycle::signals(d))
                .map_err(io(opts.vcd.as_deref().unwrap_or(out)))?,
        ),
        None => None,
    };
    let (mut stim_buf, mut exp_buf) = (Vec::with_capacity(1 << 16), Vec::with_capacity(1 << 16));
    let (mut stalls, mut bubbles, mut resets, mut waits) = (0u64, 0u64, 0u64, 0u64);
    loop {
        let regs = if wave.is_some() {
            cycle::register_values(d, &driver.pipe)
        } else {
            Vec::new()
        };
        let Some(rec) = driver.next() else { break };
        stalls += !rec.ce as u64;
        bubbles += !rec.in_valid as u64;
        resets += rec.reset as u64;
        waits += (!rec.reset && rec.ce && rec.in_valid && !rec.in_ready) as u64;
        stim_l.push_hex(&stim_values(d, &rec), &mut stim_buf);
        exp_l.push_hex(&expect_values(&rec), &mut exp_buf);
        if stim_buf.len() >= 1 << 16 {
            stim.write(&stim_buf)?;
            expect.write(&exp_buf)?;
            stim_buf.clear();
            exp_buf.clear();
        }
        if let Some(w) = wave.as_mut() {
            w.sample(&cycle::values(d, &regs, &rec))
                .map_err(io(opts.vcd.as_deref().unwrap_or(out)))?;
        }
    }
    stim.write(&stim_buf)?;
    expect.write(&exp_buf)?;
    let (mism, compared, flushed) = (driver.mismatches, driver.compared, driver.flushed);
    let (cycles, conflicts) = (driver.pipe.cycle, driver.pipe.conflicts);
    drop(driver);
    if let Some(e) = port_err {
        return Err(e);
    }
    let lost = counts.samples.saturating_sub(compared + flushed);
    if mism != 0 || lost != 0 || conflicts != 0 {
        return Err(ExportError::ModelDisagrees {
            mismatches: mism,
            lost,
            conflicts,
        });
    }
    counts.cycles = cycles;
    counts.outputs = compared;
    counts.flushed_by_reset = flushed;
    counts.reset_cycles = resets;
    counts.stall_cycles = stalls;
    counts.bubble_cycles = bubbles;
    counts.input_waits = waits;

    let mut files = BTreeMap::new();
    files.insert(STIM_HEX.to_string(), stim.finish(Some(stim_l))?);
    files.insert(EXPECT_HEX.to_string(), expect.finish(Some(exp_l))?);
    match &d.explog {
        // The explog unit has no per-n ROM: its two segment tables instead.
        Some(x) => {
            for (name, t) in [(LOG_ROM_HEX, &x.log.table), (EXP_ROM_HEX, &x.exp.table)] {
                let info = stage.write(name, &seg_hex(t), Some(seg_layout(&t.layout)))?;
                files.insert(name.to_string(), info);
            }
        }
        None => {
            files.insert(
                ROM_HEX.to_string(),
                stage.write(ROM_HEX, &rom_hex(d), Some(rom_layout(d)))?,
            );
        }
    }
    files.insert(
        PARAMS_VH.to_string(),
        stage.write(PARAMS_VH, params_vh(d, &counts).as_bytes(), None)?,
    );

    let summary = Summary {
        dir: out.to_path_buf(),
        latency: d.latency(),
        interval: ii as usize,
        mid_reset_at: traffic.mid_reset_at,
        counts,
        files,
    };
    let manifest = manifest_json(d, opts, &traffic, &summary);
    stage.write(MANIFEST, &manifest, None)?;

    if let Some(w) = wave {
        w.finish().map_err(io(opts.vcd.as_deref().unwrap_or(out)))?;
    }
    stage.commit(opts.force)?;
    if let Some(f) = vcd_file {
        f.commit()?;
    }
    Ok(summary)
}

/// The readable summary `export` prints.
pub fn summary_text(s: &Summary) -> String {
    let c = &s.counts;
    let reset = match s.mid_reset_at {
        Some(m) if m < c.cycles => {
            format!("mid-run reset at cycle {m} flushed {}", c.flushed_by_reset)
        }
        Some(m) => format!("mid-run reset at cycle {m} lies past the end: none"),
        None => "no mid-run reset".into(),
    };
    format!(
        "wrote {dir}: {cyc} cycles, {n} samples, {out} outputs; {reset}; {st} stall, {bu} bubble cycles; latency {lat}, interval {ii}; saturations {sat}, wraps {wr}",
        dir = s.dir.display(),
        cyc = c.cycles,
        n = c.samples,
        out = c.outputs,
        st = c.stall_cycles,
        bu = c.bubble_cycles,
        lat = s.latency,
        ii = s.interval,
        sat = c.saturations,
        wr = c.wraps,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mid_reset_parses() {
        assert_eq!("none".parse::<MidReset>(), Ok(MidReset::Off));
        assert_eq!("auto".parse::<MidReset>(), Ok(MidReset::Auto));
        assert_eq!("17".parse::<MidReset>(), Ok(MidReset::At(17)));
        assert!("x".parse::<MidReset>().is_err());
    }
}
