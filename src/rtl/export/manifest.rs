//! `manifest.json`, the description of a vector set: the configuration, the derived widths
//! and formats, traffic, counts and the SHA-256 of every file (docs/vectors.md, "manifest").
//!
//! [`Manifest`] is the file's one definition, written by `export` and read back by whoever
//! takes a set (`cosim --unit`, the tests): its sections are types of their own, mirroring
//! the JSON key for key, rather than the device's internal structs, so that reworking those
//! cannot change the file unnoticed (the round-trip test in tests/export.rs reads every
//! exported manifest and writes it again byte for byte).

use super::layout::PaperPart;
use super::set::{Counts, FileInfo, Options, Summary};
use super::{ExportError, FORMAT_NAME, FORMAT_VERSION, MANIFEST, io};
use crate::device::blocks::seg_table::SegLayout;
use crate::device::config::{Config, ExplogWidths, Unit, Widths};
use crate::device::design::Design;
use crate::device::formats::{Formats, PaperFormats};
use crate::device::units::ExplogFormats;
use crate::hw::fixed_point::Format;
use crate::models::cycle::Traffic;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// `manifest.json`, key for key in the order written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT_NAME`]: what makes a directory a vector set (`export --force` replaces only one).
    pub format: String,
    pub format_version: u32,
    pub crate_version: String,
    /// The configuration as given (keys as `--config` takes them), the settings of the
    /// set's unit only ([`set_config`]).
    #[serde(with = "set_config")]
    pub config: Config,
    pub widths: WidthsInfo,
    /// The paper unit's signal formats; absent in the explog unit's sets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formats: Option<FormatsInfo>,
    /// The explog unit's widths and formats; absent in the paper unit's sets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explog: Option<ExplogInfo>,
    /// The exponent set (`--n-set`): the ROM's words in index order, index -> n; absent in
    /// a full-range set, whose `in_exp` carries n itself.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n_set: Option<Vec<SetEntry>>,
    /// The ROM words hold the quadratic in `u = x_cut - x` (cosine mode); paper sets only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rom_reflected: Option<bool>,
    /// The angle unit's constants; paper sets only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<AngleInfo>,
    pub latency: usize,
    pub interval: usize,
    /// Where the stages are cut (`target_mhz`, even where no stage needs a cut); absent
    /// without `target_mhz`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cuts: Option<Vec<CutInfo>>,
    pub seed: u64,
    /// Where the samples came from (`random`, `csv PATH`).
    pub inputs: String,
    /// Directed samples after those (docs/vectors.md, "The directed part"); absent when
    /// the export has none (`--no-directed`, `--inputs`, the sphere and hard workloads).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub directed: Option<u64>,
    /// How a regression set (`export --regression`) was chosen and what it keeps; absent
    /// in every other set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regression: Option<RegressionInfo>,
    pub traffic: TrafficInfo,
    pub counts: Counts,
    /// Every other file of the set by name.
    pub files: BTreeMap<String, FileInfo>,
}

/// A regression set's choice (`export --regression`, src/rtl/regression.rs): the cycles and
/// samples beside the full set's, the kills kept of the full set's, the coverage of both.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegressionInfo {
    pub method: String,
    pub mutants: usize,
    pub mutate_seed: u64,
    pub killed_full: usize,
    pub killed: usize,
    pub full_cycles: u64,
    pub full_samples: u64,
    pub cycles: u64,
    pub samples: u64,
    /// Line points hit and toggle bits toggled, of the full set and of this one; null
    /// unless the coverage was kept (`--regression-coverage`), which measures them.
    pub lines_hit_full: Option<usize>,
    pub lines_hit: Option<usize>,
    pub toggled_full: Option<usize>,
    pub toggled: Option<usize>,
}

/// A set's `config` key: the configuration as the set's unit has it. A paper set writes
/// [`Config`] as it is (its bytes as they always were); an explog set writes the explog
/// unit's own keys, [`Config::explog_keys`]. Both read back as a [`Config`].
mod set_config {
    use crate::device::config::{Config, Unit};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(c: &Config, s: S) -> Result<S::Ok, S::Error> {
        match c.unit {
            Unit::Paper => c.serialize(s),
            Unit::Explog => c.explog_keys().serialize(s),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Config, D::Error> {
        Config::deserialize(d)
    }
}

/// The widths after the mode's defaults (`Config::widths`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WidthsInfo {
    pub w_in: u32,
    pub w_d: u32,
    /// The `in_x` port's width (the paper unit's argument; tied off in the explog unit).
    pub w_x: u32,
    /// The paper unit's coefficient width; absent in the explog unit's sets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w_coef: Option<u32>,
    pub w_out: u32,
    /// The `in_exp` port's width.
    pub w_n: u32,
}

/// The format of every paper-unit signal (docs/design.md, "Signal formats").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormatsInfo {
    pub vin: Format,
    pub d: Format,
    /// The paper unit's own signals (`u` .. `y`), as the device holds them: their keys
    /// stand between `d` and `out`.
    #[serde(flatten)]
    pub paper: PaperFormats,
    pub out: Format,
}

/// The explog unit's own widths and formats (explog sets only).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplogInfo {
    pub widths: ExplogWidthsInfo,
    pub formats: ExplogFormatsInfo,
    /// The largest integer part of `-P` with a visible output (`w_out + 1`).
    pub i_max: u32,
}

/// The explog widths after defaults (`Config::explog_widths`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplogWidthsInfo {
    pub log_segments: u32,
    pub log_frac: u32,
    pub p_frac: u32,
    pub exp_segments: u32,
    pub exp_frac: u32,
}

/// The explog unit's signals (docs/design.md, "The explog unit"), after the front end's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplogFormatsInfo {
    /// The vector components (the front end's, as the paper unit's `formats.vin`).
    pub vin: Format,
    /// The dot products.
    pub d: Format,
    pub c: Format,
    pub k: Format,
    pub r_log: Format,
    pub log: SegInfo,
    pub l: Format,
    pub p: Format,
    pub r_exp: Format,
    pub exp: SegInfo,
    pub i: Format,
    pub y: Format,
    pub out: Format,
}

/// One segment table's word layout and the formats of its two Horner steps: the
/// device's own [`SegLayout`], its fields the manifest's keys.
pub type SegInfo = SegLayout;

/// One word of an exponent set's ROM: the `in_exp` code and the exponent it stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetEntry {
    pub index: u32,
    pub n: u32,
}

/// The angle unit's constants as raw codes of format `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AngleInfo {
    pub k1: i64,
    pub k2: i64,
}

/// One stage's cuts, as params.vh's `CUT_*` and `DEPTH_*` carry them.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CutInfo {
    pub stage: String,
    pub depth: usize,
    pub masks: Vec<u64>,
}

/// The traffic the vectors were driven with (`models::cycle::Traffic`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrafficInfo {
    pub p_ce: f64,
    pub p_valid: f64,
    pub reset_cycles: u64,
    pub mid_reset_at: Option<u64>,
    /// Length of the mid-run reset pulse in cycles.
    pub mid_reset_len: u64,
    pub seed: u64,
}

impl Manifest {
    /// The manifest of the set `export` wrote for `d` with `opts`, driven with `traffic`.
    pub(super) fn new(d: &Design, opts: &Options, traffic: &Traffic, s: &Summary) -> Manifest {
        let pp = PaperPart::of(d);
        Manifest {
            format: FORMAT_NAME.into(),
            format_version: FORMAT_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            config: d.cfg.clone(),
            widths: WidthsInfo::new(&d.w, pp.is_some()),
            formats: pp.as_ref().map(|p| FormatsInfo::new(&d.fmt, &p.fmt)),
            explog: d.back.explog().map(|x| ExplogInfo {
                widths: ExplogWidthsInfo::new(&x.w),
                formats: ExplogFormatsInfo::new(&d.fmt, &x.fmt),
                i_max: x.exp.i_max,
            }),
            n_set: d.cfg.n_set.as_ref().map(|set| {
                set.iter()
                    .enumerate()
                    .map(|(i, &n)| SetEntry { index: i as u32, n })
                    .collect()
            }),
            rom_reflected: pp.as_ref().map(|p| p.reflected),
            angle: pp.as_ref().map(|p| AngleInfo {
                k1: p.k.0,
                k2: p.k.1,
            }),
            latency: s.latency,
            interval: s.interval,
            cuts: super::has_cuts(d).then(|| {
                d.stages
                    .iter()
                    .zip(&d.cuts)
                    .enumerate()
                    .map(|(i, (k, c))| CutInfo {
                        stage: k.name().into(),
                        depth: c.depth,
                        masks: d.rtl_masks(i),
                    })
                    .collect()
            }),
            seed: opts.seed,
            inputs: opts.source.clone(),
            directed: None,
            regression: None,
            traffic: TrafficInfo {
                p_ce: traffic.p_ce,
                p_valid: traffic.p_valid,
                reset_cycles: traffic.reset_cycles,
                mid_reset_at: traffic.mid_reset_at,
                mid_reset_len: 2,
                seed: traffic.seed,
            },
            counts: s.counts.clone(),
            files: s.files.clone(),
        }
    }

    /// The file's bytes: pretty JSON with a final newline.
    pub fn to_json(&self) -> Vec<u8> {
        let mut v = serde_json::to_vec_pretty(self).expect("manifest serialises");
        v.push(b'\n');
        v
    }

    /// Parses the text of a `manifest.json`; the error says what is wrong with it.
    pub fn from_json(text: &str) -> std::result::Result<Manifest, String> {
        let m: Manifest = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if m.format != FORMAT_NAME {
            return Err(format!(
                "format `{}` is not `{FORMAT_NAME}`: not a chebrdf vector set",
                m.format
            ));
        }
        if m.format_version != FORMAT_VERSION {
            return Err(format!(
                "format version {} (this chebrdf reads {FORMAT_VERSION})",
                m.format_version
            ));
        }
        Ok(m)
    }

    /// Reads `dir/manifest.json`.
    pub fn read(dir: &Path) -> std::result::Result<Manifest, ExportError> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        Manifest::from_json(&text).map_err(|reason| ExportError::BadManifest { path, reason })
    }

    /// The unit the set is of.
    pub fn unit(&self) -> Unit {
        self.config.unit
    }
}

impl WidthsInfo {
    /// The widths; `w_coef` only where the unit has it (`paper`).
    fn new(w: &Widths, paper: bool) -> WidthsInfo {
        WidthsInfo {
            w_in: w.w_in,
            w_d: w.w_d,
            w_x: w.w_x,
            w_coef: paper.then_some(w.w_coef),
            w_out: w.w_out,
            w_n: w.w_n,
        }
    }
}

impl FormatsInfo {
    fn new(sh: &Formats, f: &PaperFormats) -> FormatsInfo {
        FormatsInfo {
            vin: sh.vin,
            d: sh.d,
            paper: *f,
            out: sh.out,
        }
    }
}

impl ExplogWidthsInfo {
    fn new(w: &ExplogWidths) -> ExplogWidthsInfo {
        ExplogWidthsInfo {
            log_segments: w.log_segments,
            log_frac: w.log_frac,
            p_frac: w.p_frac,
            exp_segments: w.exp_segments,
            exp_frac: w.exp_frac,
        }
    }
}

impl ExplogFormatsInfo {
    fn new(sh: &Formats, f: &ExplogFormats) -> ExplogFormatsInfo {
        ExplogFormatsInfo {
            vin: sh.vin,
            d: sh.d,
            c: f.c,
            k: f.k,
            r_log: f.r_log,
            log: f.log,
            l: f.l,
            p: f.p,
            r_exp: f.r_exp,
            exp: f.exp,
            i: f.i,
            y: f.y,
            out: f.out,
        }
    }
}
