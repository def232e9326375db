//! Test vectors for an RTL implementation of the device: the cycle-accurate model's ports,
//! cycle by cycle, as `$readmemh` files, with the coefficient ROM, the Verilog parameters of
//! the configuration and a manifest (docs/vectors.md specifies every file).
//!
//! ```text
//!   samples --quantize_input--> (input, bit-true out) --> cycle::Driver --CycleRecord--+
//!                                                          (bubbles, stalls, resets)   |
//!        +----------------------------------------------------------------------------+
//!        +--> stim.hex    reset, ce, in_valid, in_exp, in_* (one line per cycle)
//!        +--> expect.hex  in_ready, out_valid, out      (one line per cycle)
//!   Design --> rom.hex, params.vh;  counts + SHA-256 of the four --> manifest.json
//! ```
//!
//! The formats are pure functions of the design and the records (bytes out); where the bytes
//! go is decided in one place, [`StagedDir`] (over [`output::StagedDir`]): a temporary
//! directory beside the destination, renamed into place once every file is complete, so a
//! failed or killed export never leaves a half-written vector set under the user's name.

use crate::device::config::{ArgMode, Config, FrontEnd, Micro, Widths};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::device::formats::Formats;
use crate::hw::fixed_point::{Format, Overflow};
use crate::hw::waveform::Waveform;
use crate::inputs::source::SampleSource;
use crate::io::output::{self, AtomicFile};
use crate::models::cycle::{self, CycleRecord, Driver, Traffic};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The file names of a vector set.
pub const ROM_HEX: &str = "rom.hex";
pub const STIM_HEX: &str = "stim.hex";
pub const EXPECT_HEX: &str = "expect.hex";
pub const PARAMS_VH: &str = "params.vh";
pub const MANIFEST: &str = "manifest.json";

/// What `manifest.json` says it is, so that `--force` replaces only a vector set.
pub const FORMAT_NAME: &str = "chebrdf-vectors";
pub const FORMAT_VERSION: u32 = 1;

/// Default sample count of `export` (smaller than `sim`'s: every sample costs RTL time).
pub const DEFAULT_COUNT: u64 = 10_000;

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error(transparent)]
    Model(#[from] crate::Error),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{0} exists and is not a chebrdf vector set (no {MANIFEST} of format `{FORMAT_NAME}`); refusing to replace it"
    )]
    NotAVectorSet(PathBuf),
    #[error("{0} already holds a vector set; pass --force to replace it")]
    Exists(PathBuf),
    #[error("{0} exists and is not a directory")]
    NotADirectory(PathBuf),
    #[error("sample {index}: exponent n = {n} does not fit the {w_n}-bit in_exp port")]
    PortRange { index: u64, n: u32, w_n: u32 },
    /// The cycle-accurate model disagreed with the bit-true model: the vectors would be wrong.
    #[error(
        "the cycle-accurate model disagrees with the bit-true model ({mismatches} mismatches, {lost} outputs lost, {conflicts} resource conflicts); no vectors written"
    )]
    ModelDisagrees {
        mismatches: u64,
        lost: u64,
        conflicts: u64,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

type Result<T> = std::result::Result<T, ExportError>;

// ---------------------------------------------------------------------------------------
// Packed words.

/// One field of a packed word.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Field {
    pub name: String,
    pub width: u32,
    /// Bit position of the field's least significant bit in the word (bit 0 = last field).
    pub lsb: u32,
    pub signed: bool,
    pub int_bits: u32,
    pub frac_bits: u32,
}

/// A packed word: fields most significant first, written as `hex_digits` hex digits
/// (the word zero-extended to a multiple of 4 bits).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Layout {
    pub width: u32,
    pub hex_digits: u32,
    pub fields: Vec<Field>,
}

impl Layout {
    /// Lays `fields` out most significant first.
    pub fn new(fields: &[(&str, Format)]) -> Layout {
        let width: u32 = fields.iter().map(|(_, f)| f.width()).sum();
        let mut pos = width;
        let fields = fields
            .iter()
            .map(|(name, f)| {
                pos -= f.width();
                Field {
                    name: name.to_string(),
                    width: f.width(),
                    lsb: pos,
                    signed: f.signed,
                    int_bits: f.int_bits,
                    frac_bits: f.frac_bits,
                }
            })
            .collect();
        Layout {
            width,
            hex_digits: width.div_ceil(4).max(1),
            fields,
        }
    }

    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// Appends the word of `values` (bit patterns, one per field, truncated to the field's
    /// width) as hex digits and a newline.
    pub fn push_hex(&self, values: &[u64], out: &mut Vec<u8>) {
        debug_assert_eq!(values.len(), self.fields.len());
        let n = self.hex_digits as usize;
        let start = out.len();
        out.resize(start + n, 0);
        let digits = &mut out[start..];
        for (f, &v) in self.fields.iter().zip(values) {
            for i in 0..f.width {
                if (v >> i) & 1 == 1 {
                    let bit = f.lsb + i;
                    digits[n - 1 - (bit / 4) as usize] |= 1 << (bit % 4);
                }
            }
        }
        for d in digits.iter_mut() {
            *d = b"0123456789abcdef"[*d as usize];
        }
        out.push(b'\n');
    }
}

const BIT: Format = Format::unsigned(1, 0);

/// `stim.hex`: `rst`, `ce`, `in_valid`, `in_exp`, then the vector components in the port
/// order of [`cycle::signals`] (`in_n_x`, ... ) or `in_x` in core mode.
pub fn stim_layout(d: &Design) -> Layout {
    let mut names: Vec<(String, Format)> = vec![
        ("rst".into(), BIT),
        ("ce".into(), BIT),
        ("in_valid".into(), BIT),
        ("in_exp".into(), Format::unsigned(d.w_n(), 0)),
    ];
    for v in cycle::input_vectors(d) {
        for c in ["x", "y", "z"] {
            names.push((format!("in_{v}_{c}"), d.fmt.vin));
        }
    }
    if d.cfg.arg == ArgMode::Core {
        names.push(("in_x".into(), d.fmt.x));
    }
    let refs: Vec<(&str, Format)> = names.iter().map(|(n, f)| (n.as_str(), *f)).collect();
    Layout::new(&refs)
}

/// `expect.hex`: `in_ready`, `out_valid`, `out`.
pub fn expect_layout(d: &Design) -> Layout {
    Layout::new(&[("in_ready", BIT), ("out_valid", BIT), ("out", d.fmt.out)])
}

/// `rom.hex`: the word layout of [`crate::device::blocks::coeff_rom::Rom::pack`].
pub fn rom_layout(d: &Design) -> Layout {
    let r = &d.rom;
    Layout::new(&[
        ("a", r.ab),
        ("b", r.ab),
        ("c", r.c),
        ("e", r.e),
        ("x_cut", r.x),
    ])
}

/// The field values of a cycle's `stim.hex` line.
pub fn stim_values(d: &Design, r: &CycleRecord) -> Vec<u64> {
    let mut v = vec![
        r.reset as u64,
        r.ce as u64,
        r.in_valid as u64,
        r.input.n as u64,
    ];
    for i in 0..cycle::input_vectors(d).len() {
        for c in 0..3 {
            v.push(d.fmt.vin.to_bits(r.input.v[i][c]));
        }
    }
    if d.cfg.arg == ArgMode::Core {
        v.push(d.fmt.x.to_bits(r.input.x));
    }
    v
}

/// The field values of a cycle's `expect.hex` line.
pub fn expect_values(r: &CycleRecord) -> Vec<u64> {
    vec![r.in_ready as u64, r.out_valid as u64, r.out as u64]
}

/// `rom.hex`: one word per n = 1..=n_max, the bits of `Rom::pack` (A first).
pub fn rom_hex(d: &Design) -> Vec<u8> {
    let layout = rom_layout(d);
    let mut out = Vec::new();
    for w in &d.rom.words {
        let bits = d.rom.pack(w);
        // The packed bit vector, MSB first, back into one value per field.
        let mut pos = 0usize;
        let values: Vec<u64> = layout
            .fields
            .iter()
            .map(|f| {
                let mut v = 0u64;
                for b in &bits[pos..pos + f.width as usize] {
                    v = (v << 1) | *b as u64;
                }
                pos += f.width as usize;
                v
            })
            .collect();
        layout.push_hex(&values, &mut out);
    }
    out
}

// ---------------------------------------------------------------------------------------
// The run.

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

#[derive(Serialize)]
struct TrafficInfo {
    p_ce: f64,
    p_valid: f64,
    reset_cycles: u64,
    mid_reset_at: Option<u64>,
    /// Length of the mid-run reset pulse in cycles.
    mid_reset_len: u64,
    seed: u64,
}

#[derive(Serialize)]
struct AngleInfo {
    /// The angle unit's constants as raw codes of format `k`.
    k1: i64,
    k2: i64,
}

#[derive(Serialize)]
struct Manifest<'a> {
    format: &'static str,
    format_version: u32,
    crate_version: &'static str,
    config: &'a Config,
    widths: &'a Widths,
    formats: &'a Formats,
    /// The ROM words hold the quadratic in `u = x_cut - x` (cosine mode).
    rom_reflected: bool,
    angle: AngleInfo,
    latency: usize,
    interval: usize,
    seed: u64,
    inputs: &'a str,
    traffic: TrafficInfo,
    counts: &'a Counts,
    files: &'a BTreeMap<String, FileInfo>,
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
    files.insert(
        ROM_HEX.to_string(),
        stage.write(ROM_HEX, &rom_hex(d), Some(rom_layout(d)))?,
    );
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

/// `manifest.json`: pretty JSON with a final newline.
fn manifest_json(d: &Design, opts: &Options, traffic: &Traffic, s: &Summary) -> Vec<u8> {
    let m = Manifest {
        format: FORMAT_NAME,
        format_version: FORMAT_VERSION,
        crate_version: env!("CARGO_PKG_VERSION"),
        config: &d.cfg,
        widths: &d.w,
        formats: &d.fmt,
        rom_reflected: d.rom.reflected,
        angle: AngleInfo {
            k1: d.angle.k1,
            k2: d.angle.k2,
        },
        latency: s.latency,
        interval: s.interval,
        seed: opts.seed,
        inputs: &opts.source,
        traffic: TrafficInfo {
            p_ce: traffic.p_ce,
            p_valid: traffic.p_valid,
            reset_cycles: traffic.reset_cycles,
            mid_reset_at: traffic.mid_reset_at,
            mid_reset_len: 2,
            seed: traffic.seed,
        },
        counts: &s.counts,
        files: &s.files,
    };
    let mut v = serde_json::to_vec_pretty(&m).expect("manifest serialises");
    v.push(b'\n');
    v
}

/// `params.vh`: `localparam`s to include inside a module (the testbench passes them on to
/// `brdf_unit`). Every number the RTL needs, from the design's formats.
pub fn params_vh(d: &Design, counts: &Counts) -> String {
    let f = &d.fmt;
    let c = &d.cfg;
    let r = &c.rounding;
    let stim = stim_layout(d);
    let exp = expect_layout(d);
    let rom = rom_layout(d);
    let mut s = String::new();
    let mut p = |name: &str, v: i64, what: &str| {
        let _ = if what.is_empty() {
            writeln!(s, "localparam integer {name:<16} = {v:>10};")
        } else {
            writeln!(s, "localparam integer {name:<16} = {v:>10};  // {what}")
        };
    };
    p("ARG_ANGLE", 0, "mode codes");
    p("ARG_COSINE", 1, "");
    p("ARG_CORE", 2, "");
    p("MODEL_BLINN", 0, "front-end codes");
    p("MODEL_PHONG", 1, "");
    p("MICRO_PARALLEL", 0, "micro-architecture codes");
    p("MICRO_SHARED", 1, "");
    p("ROUND_TRUNC", 0, "rounding codes (Rounding::code)");
    p("ROUND_HALF_UP", 1, "");
    p("ROUND_HALF_EVEN", 2, "");
    p("OVF_SATURATE", 0, "overflow codes");
    p("OVF_WRAP", 1, "");
    let arg = match c.arg {
        ArgMode::Angle => 0,
        ArgMode::Cosine => 1,
        ArgMode::Core => 2,
    };
    let model = match c.model {
        FrontEnd::Blinn => 0,
        FrontEnd::Phong => 1,
    };
    let micro = match c.micro {
        Micro::Parallel => 0,
        Micro::Shared => 1,
    };
    p("ARG", arg, c.arg.name());
    p("MODEL", model, c.model.name());
    p("MICRO", micro, c.micro.name());
    p("N_MAX", c.n_max as i64, "largest exponent in the ROM");
    p("W_N", d.w_n() as i64, "in_exp port width");
    let mut pf = |name: &str, x: &Format| {
        let _ = writeln!(
            s,
            "localparam integer W_{name:<14} = {:>10};  // {x}",
            x.width()
        );
        let _ = writeln!(s, "localparam integer F_{name:<14} = {:>10};", x.frac_bits);
    };
    pf("IN", &f.vin);
    pf("D", &f.d);
    pf("U", &f.u);
    pf("S", &f.s);
    pf("K", &f.k);
    pf("Q", &f.q);
    pf("X", &f.x);
    pf("XS", &f.xs);
    pf("AB", &f.ab);
    pf("C", &f.c);
    pf("E", &f.e);
    pf("T", &f.t);
    pf("Y", &f.y);
    pf("OUT", &f.out);
    let mut p = |name: &str, v: i64, what: &str| {
        let _ = if what.is_empty() {
            writeln!(s, "localparam integer {name:<16} = {v:>10};")
        } else {
            writeln!(s, "localparam integer {name:<16} = {v:>10};  // {what}")
        };
    };
    p("C_SIGNED", f.c.signed as i64, "ROM field C is signed");
    p(
        "REFLECTED",
        d.rom.reflected as i64,
        "Horner variable u = x_cut - x (cosine mode)",
    );
    for (name, mode) in [
        ("R_DOT", r.dot),
        ("R_REFLECT", r.reflect),
        ("R_SQRT", r.sqrt),
        ("R_POLY", r.poly),
        ("R_X", r.x),
        ("R_T", r.t),
        ("R_OUT", r.out),
    ] {
        p(name, mode.code() as i64, mode.name());
    }
    p(
        "OVF",
        match c.overflow {
            Overflow::Saturate => 0,
            Overflow::Wrap => 1,
        },
        c.overflow.name(),
    );
    p("K1", d.angle.k1, "angle unit constant k1, format k");
    p("K2", d.angle.k2, "angle unit constant k2, format k");
    p(
        "ROM_W",
        rom.width as i64,
        "ROM word bits: a | b | c | e | x_cut",
    );
    p(
        "ROM_DIGITS",
        rom.hex_digits as i64,
        "hex digits per rom.hex line",
    );
    p("LATENCY", d.latency() as i64, "cycles from input to output");
    p(
        "INTERVAL",
        crate::hw::clock::initiation_interval(&d) as i64,
        "initiation interval",
    );
    p(
        "CYCLES",
        counts.cycles as i64,
        "lines of stim.hex and expect.hex",
    );
    p("SAMPLES", counts.samples as i64, "samples offered");
    p(
        "OUTPUTS",
        counts.outputs as i64,
        "outputs taken (flushed ones excluded)",
    );
    p("STIM_W", stim.width as i64, "stim.hex word bits");
    p(
        "STIM_DIGITS",
        stim.hex_digits as i64,
        "hex digits per stim.hex line",
    );
    p("EXPECT_W", exp.width as i64, "expect.hex word bits");
    p(
        "EXPECT_DIGITS",
        exp.hex_digits as i64,
        "hex digits per expect.hex line",
    );
    // Field positions; the testbench reads absent fields from position 0 and ignores them.
    for port in [
        "rst", "ce", "in_valid", "in_exp", "in_n_x", "in_n_y", "in_n_z", "in_h_x", "in_h_y",
        "in_h_z", "in_l_x", "in_l_y", "in_l_z", "in_v_x", "in_v_y", "in_v_z", "in_x",
    ] {
        let field = stim.field(port);
        let up = port.to_uppercase();
        p(
            &format!("HAS_{up}"),
            field.is_some() as i64,
            "field present in stim.hex",
        );
        p(
            &format!("POS_{up}"),
            field.map_or(0, |f| f.lsb) as i64,
            "its lsb in the stim word",
        );
    }
    for port in ["in_ready", "out_valid", "out"] {
        let f = exp.field(port).expect("expect field");
        p(
            &format!("POS_{}", port.to_uppercase()),
            f.lsb as i64,
            "its lsb in the expect word",
        );
    }
    let mut head = format!(
        "// params.vh: the configuration of a chebrdf vector set (docs/vectors.md).\n\
         // Generated by chebrdf {} export; include it inside a module.\n\
         // {}\n",
        env!("CARGO_PKG_VERSION"),
        describe(d)
    );
    head.push_str(&s);
    head
}

/// One line naming the configuration (every setting, so that a params.vh tells its config).
pub fn describe(d: &Design) -> String {
    let c = &d.cfg;
    let w = &d.w;
    let r = &c.rounding;
    format!(
        "config: model={} arg={} coef={} micro={} n_max={} tol={} w_in={} w_d={} w_x={} w_coef={} w_out={} overflow={} rounding: dot={} reflect={} sqrt={} poly={} x={} t={} out={}",
        c.model,
        c.arg,
        c.coef,
        c.micro,
        c.n_max,
        c.tol,
        w.w_in,
        w.w_d,
        w.w_x,
        w.w_coef,
        w.w_out,
        c.overflow,
        r.dot,
        r.reflect,
        r.sqrt,
        r.poly,
        r.x,
        r.t,
        r.out
    )
}

/// Refuses a destination that is a file, a directory that is not a vector set, or (without
/// `--force`) an existing vector set. An empty directory is as good as none.
pub fn check_destination(out: &Path, force: bool) -> Result<()> {
    let meta = match std::fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io(out)(e)),
    };
    if !meta.is_dir() {
        return Err(ExportError::NotADirectory(out.to_path_buf()));
    }
    if std::fs::read_dir(out).map_err(io(out))?.next().is_none() {
        return Ok(());
    }
    if !is_vector_set(out) {
        return Err(ExportError::NotAVectorSet(out.to_path_buf()));
    }
    if !force {
        return Err(ExportError::Exists(out.to_path_buf()));
    }
    Ok(())
}

/// Whether `dir` holds a `manifest.json` of this format.
pub fn is_vector_set(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(MANIFEST)).is_ok_and(|text| is_vector_manifest(&text))
}

/// Whether `text` is a `manifest.json` of this format (the fuzz target calls this).
pub fn is_vector_manifest(text: &str) -> bool {
    let Ok(v) = serde_json::from_str::<serde_json::Value>(text) else {
        return false;
    };
    v.get("format").and_then(|f| f.as_str()) == Some(FORMAT_NAME)
}

// ---------------------------------------------------------------------------------------
// Where the bytes go.

/// The vector set being written: an [`output::StagedDir`] named `.NAME.partial-*` until
/// it is complete, with the export's own policy on what it may replace and its errors.
pub struct StagedDir(output::StagedDir);

/// A file of a staged directory, hashed as it is written.
pub struct StagedFile {
    path: PathBuf,
    w: BufWriter<File>,
    hash: Sha256,
    bytes: u64,
    lines: u64,
}

impl StagedFile {
    pub fn write(&mut self, b: &[u8]) -> Result<()> {
        self.hash.update(b);
        self.bytes += b.len() as u64;
        self.lines += b.iter().filter(|&&c| c == b'\n').count() as u64;
        self.w.write_all(b).map_err(io(&self.path))
    }

    /// Flushes and syncs; the file's entry for the manifest.
    pub fn finish(self, layout: Option<Layout>) -> Result<FileInfo> {
        let f = self
            .w
            .into_inner()
            .map_err(|e| io(&self.path)(e.into_error()))?;
        f.sync_all().map_err(io(&self.path))?;
        Ok(FileInfo {
            sha256: hex(&self.hash.finalize()),
            bytes: self.bytes,
            lines: self.lines,
            layout,
        })
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

impl StagedDir {
    pub fn new(dest: &Path) -> Result<StagedDir> {
        let parent = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "vectors".into());
        if !parent.is_dir() {
            let what = if parent.exists() {
                "is not a directory"
            } else {
                "does not exist"
            };
            return Err(io(dest)(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("the parent directory {} {what}", parent.display()),
            )));
        }
        output::StagedDir::new(dest, &format!(".{name}.partial-"))
            .map(StagedDir)
            .map_err(staged)
    }

    /// Starts a file of the set (streamed).
    pub fn create(&self, name: &str) -> Result<StagedFile> {
        let path = self.0.path().join(name);
        let f = self.0.create(name).map_err(io(&path))?;
        Ok(StagedFile {
            path,
            w: BufWriter::new(f),
            hash: Sha256::new(),
            bytes: 0,
            lines: 0,
        })
    }

    /// Writes a whole file of the set.
    pub fn write(&self, name: &str, bytes: &[u8], layout: Option<Layout>) -> Result<FileInfo> {
        let mut f = self.create(name)?;
        f.write(bytes)?;
        f.finish(layout)
    }

    /// Puts the set in place ([`output::StagedDir::commit`]); with `replace` (`--force`) an
    /// existing vector set is replaced. Without it, losing a race to another export (the
    /// destination appeared meanwhile) is [`ExportError::Exists`].
    pub fn commit(self, replace: bool) -> Result<()> {
        let dest = self.0.dest().to_path_buf();
        // Checked again: the destination may have appeared while the set was made.
        check_destination(&dest, replace)?;
        self.0.commit(replace).map_err(|e| {
            if e.taken && is_vector_set(&dest) {
                ExportError::Exists(dest)
            } else {
                staged(e)
            }
        })
    }
}

fn staged(e: output::StageError) -> ExportError {
    ExportError::Io {
        path: e.path,
        source: e.source,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_packs_fields_msb_first_and_pads_to_hex_digits() {
        let l = Layout::new(&[
            ("a", Format::unsigned(1, 0)),
            ("b", Format::signed(1, 2)),
            ("c", Format::unsigned(0, 2)),
        ]);
        assert_eq!(l.width, 7);
        assert_eq!(l.hex_digits, 2);
        assert_eq!(l.field("b").unwrap().lsb, 2);
        let mut out = Vec::new();
        // a=1, b=-1 (0b1111 in 4 bits), c=0b10 -> 1 1111 10 = 0x7e
        l.push_hex(&[1, Format::signed(1, 2).to_bits(-1), 2], &mut out);
        assert_eq!(out, b"7e\n");
    }

    #[test]
    fn mid_reset_parses() {
        assert_eq!("none".parse::<MidReset>(), Ok(MidReset::Off));
        assert_eq!("auto".parse::<MidReset>(), Ok(MidReset::Auto));
        assert_eq!("17".parse::<MidReset>(), Ok(MidReset::At(17)));
        assert!("x".parse::<MidReset>().is_err());
    }
}
