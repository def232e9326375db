//! The bit-true model as other languages call it: one [`Model`] (a design and its fast
//! model) with entry points on port codes laid out as rows of integers, the form a Python
//! array or a C buffer has. The Python package (`bindings/python`, pyo3) and the C ABI
//! (`bindings/c`, the DPI-C example's library) are thin wrappers over this module and
//! nothing else, so that they follow the library whatever its internals become.
//!
//! ```text
//!   JSON config | manifest.json --Model::from_json--> Model { Design, Fast }
//!   rows of port codes (k x P, the order of Model::ports) --eval_rows--> k output codes
//!        (read in place by the fast kernel: AVX-512, AVX2 or scalar; with flags, chunks
//!        of CHUNK rows into `Input`s, one sample at a time)
//!   float vectors + exponents --quantise (half-even, saturated: the CLI's)--> rows
//! ```
//!
//! Every code is checked against its port's format before it reaches the model: a row the
//! RTL's ports could not carry is an error ([`Error::Ports`]), never a silent wrap.

use crate::device::config::{Config, FrontEnd};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::hw::fixed_point::Format;
use crate::inputs::workload::{Sample, check_field};
use crate::models::fast::{Fast, FastOut, Kernel};
use crate::models::{golden, ideal};
use crate::rtl::export::{Counts, Manifest, is_vector_manifest, params_vh};
use crate::{Error, Result};
use std::path::Path;

/// Rows converted to `Input`s per step of a batch with flags: small enough to stay in the
/// L2 cache (88 bytes a row: 88 KiB), large enough that the set-up is amortised.
pub const CHUNK: usize = 1024;

/// The RTL's input data ports in the order of the C ABI's `chebrdf_eval_rtl` (every
/// configuration's unit has all of them; the ones its mode does not read are tied to 0).
pub const RTL_PORTS: [&str; 14] = [
    "in_n_x", "in_n_y", "in_n_z", "in_h_x", "in_h_y", "in_h_z", "in_l_x", "in_l_y", "in_l_z",
    "in_v_x", "in_v_y", "in_v_z", "in_x", "in_exp",
];

/// Which vectors a row carries, in order (`Input::v` slots 0, 1, 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// `N, H` (blinn).
    Blinn,
    /// `N, L, V` (phong).
    Phong,
    /// The argument port `x` (paper unit, `arg = core`).
    Core,
}

/// A configured unit's bit-true model, ready for batches and single transactions.
#[derive(Clone, Debug)]
pub struct Model {
    design: Design,
    fast: Fast,
    shape: Shape,
}

impl Model {
    /// Validates `cfg` and compiles the fast model on the widest kernel this CPU has.
    pub fn new(cfg: &Config) -> Result<Model> {
        let design = Design::new(cfg)?;
        let fast = Fast::new(&design);
        let shape = match (design.cfg.arg, design.cfg.model) {
            _ if !design.has_vectors() => Shape::Core,
            (_, FrontEnd::Blinn) => Shape::Blinn,
            (_, FrontEnd::Phong) => Shape::Phong,
        };
        Ok(Model {
            design,
            fast,
            shape,
        })
    }

    /// The configuration in `text`: a configuration file's JSON, or an exported vector set's
    /// `manifest.json` (its `config` object). `path` names the file in errors, which are
    /// the CLI's `--config` errors (`config file PATH: ...`).
    pub fn config_from_json(text: &str, path: &Path) -> Result<Config> {
        let err = |msg: String| Error::ConfigFile {
            path: path.to_path_buf(),
            msg,
        };
        if is_vector_manifest(text) {
            return Manifest::from_json(text).map(|m| m.config).map_err(err);
        }
        Config::from_json_str(text).map_err(err)
    }

    /// [`Model::config_from_json`] of a file, then [`Model::new`].
    pub fn from_json_file(path: &Path) -> Result<Model> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::ConfigFile {
            path: path.to_path_buf(),
            msg: format!("cannot read it: {e}"),
        })?;
        Model::new(&Model::config_from_json(&text, path)?)
    }

    /// The same model on kernel `k` (`Auto`: the widest this CPU has).
    pub fn with_kernel(mut self, k: Kernel) -> Result<Model> {
        self.fast = self.fast.with_kernel(k).map_err(Error::Config)?;
        Ok(self)
    }

    pub fn design(&self) -> &Design {
        &self.design
    }

    pub fn config(&self) -> &Config {
        &self.design.cfg
    }

    pub fn shape(&self) -> Shape {
        self.shape
    }

    /// The kernel batches run on.
    pub fn kernel(&self) -> Kernel {
        self.fast.kernel()
    }

    /// Cycles from an input transfer to its output.
    pub fn latency(&self) -> usize {
        self.design.latency()
    }

    /// Cycles between two accepted inputs at full rate (1 parallel, 2 shared).
    pub fn interval(&self) -> usize {
        crate::hw::clock::initiation_interval(&&self.design)
    }

    /// The input ports a row holds, in order (named as in `rtl_model/brdf_unit.v`): the
    /// vectors' components, or `in_x`, then `in_exp`.
    pub fn ports(&self) -> &'static [&'static str] {
        match self.shape {
            Shape::Blinn => &[
                "in_n_x", "in_n_y", "in_n_z", "in_h_x", "in_h_y", "in_h_z", "in_exp",
            ],
            Shape::Phong => &[
                "in_n_x", "in_n_y", "in_n_z", "in_l_x", "in_l_y", "in_l_z", "in_v_x", "in_v_y",
                "in_v_z", "in_exp",
            ],
            Shape::Core => &["in_x", "in_exp"],
        }
    }

    /// The float columns of [`Model::quantise`] (the `--inputs` CSV's header but `n`).
    pub fn vectors(&self) -> usize {
        match self.shape {
            Shape::Blinn => 2,
            Shape::Phong => 3,
            Shape::Core => 0,
        }
    }

    /// Width of the output code.
    pub fn w_out(&self) -> u32 {
        self.design.w.w_out
    }

    /// The format of port `i` of a row (`in_exp`: unsigned, `w_n` bits).
    fn port_format(&self, i: usize) -> Format {
        let p = self.ports().len();
        if i + 1 == p {
            Format::unsigned(self.design.w_n(), 0)
        } else if let Some(x) = self.design.x_port() {
            x
        } else {
            self.design.fmt.vin
        }
    }

    /// The `Input` of one row of port codes (in the order of [`Model::ports`]).
    pub fn input(&self, row: &[i64]) -> Result<Input> {
        let p = self.ports().len();
        if row.len() != p {
            return Err(Error::Ports(format!(
                "a row holds {} codes, expected {p} ({})",
                row.len(),
                self.ports().join(", ")
            )));
        }
        for (i, &c) in row.iter().enumerate() {
            let f = self.port_format(i);
            if !f.contains(c) {
                return Err(Error::Ports(format!(
                    "{} = {c} is outside its format {f} ({}..={})",
                    self.ports()[i],
                    f.min_raw(),
                    f.max_raw()
                )));
            }
        }
        let mut inp = Input {
            n: row[p - 1] as u32,
            ..Input::default()
        };
        match self.shape {
            Shape::Core => inp.x = row[0],
            _ => {
                for (k, v) in row[..p - 1].chunks_exact(3).enumerate() {
                    inp.v[k] = [v[0], v[1], v[2]];
                }
            }
        }
        Ok(inp)
    }

    /// The `Input` of the RTL's 14 data ports ([`RTL_PORTS`]): the ones this mode reads are
    /// checked and used, the others ignored (the RTL ignores them too).
    pub fn input_rtl(&self, ports: &[i64; 14]) -> Result<Input> {
        let pick: Vec<i64> = self
            .ports()
            .iter()
            .map(|name| {
                ports[RTL_PORTS
                    .iter()
                    .position(|p| p == name)
                    .expect("an RTL port")]
            })
            .collect();
        self.input(&pick)
    }

    /// One transaction: output code, overflow events and flags (`datapath::flag`).
    pub fn eval_input(&self, inp: &Input) -> FastOut {
        self.fast.eval(inp)
    }

    /// One row of port codes through the model.
    pub fn eval_row(&self, row: &[i64]) -> Result<FastOut> {
        Ok(self.fast.eval(&self.input(row)?))
    }

    /// The rows of `codes` (row-major, [`Model::ports`] codes a row) into `out`, one code a
    /// row, on the fast kernel, which reads the rows in place (`Fast::eval_rows`); with
    /// `flags`, each row's flags too (the one-sample path, which forms them, over chunks of
    /// [`CHUNK`] `Input`s). Nothing is written past the first bad row, which is the error.
    pub fn eval_rows(
        &self,
        codes: &[i64],
        out: &mut [u16],
        flags: Option<&mut [u8]>,
    ) -> Result<()> {
        let p = self.ports().len();
        self.check_rows(codes, out.len())?;
        let Some(fl) = flags else {
            debug_assert_eq!(
                self.fast.row_ports(),
                p,
                "Model::ports is Fast's row layout"
            );
            return self
                .fast
                .eval_rows(codes, out)
                .or_else(|i| self.input(&codes[i * p..(i + 1) * p]).map(|_| ()));
        };
        let mut buf: Vec<Input> = Vec::with_capacity(CHUNK.min(out.len()));
        let mut outs: Vec<FastOut> = Vec::new();
        for ((rows, o), fl) in codes
            .chunks(CHUNK * p)
            .zip(out.chunks_mut(CHUNK))
            .zip(fl.chunks_mut(CHUNK))
        {
            self.fill(rows, &mut buf)?;
            outs.resize(buf.len(), FastOut::default());
            self.fast.eval_batch(&buf, &mut outs);
            for ((o, f), r) in o.iter_mut().zip(fl).zip(&outs) {
                *o = r.out as u16;
                *f = r.flags;
            }
        }
        Ok(())
    }

    /// `buf` = the `Input`s of `rows` ([`Model::input`] of each, in one pass that checks
    /// the ranges with two compares a code; the first bad row is reported by `input`).
    fn fill(&self, rows: &[i64], buf: &mut Vec<Input>) -> Result<()> {
        buf.clear();
        let p = self.ports().len();
        let f = self.design.x_port().unwrap_or(self.design.fmt.vin);
        let (lo, hi) = (f.min_raw(), f.max_raw());
        let n_max = (1u64 << self.design.w_n()) - 1;
        let ok = |row: &[i64]| {
            row[..p - 1].iter().all(|&c| c >= lo && c <= hi) && (row[p - 1] as u64) <= n_max
        };
        for row in rows.chunks_exact(p) {
            if !ok(row) {
                return self.input(row).map(|_| ());
            }
            let n = row[p - 1] as u32;
            buf.push(match self.shape {
                Shape::Blinn => Input {
                    v: [[row[0], row[1], row[2]], [row[3], row[4], row[5]], [0; 3]],
                    x: 0,
                    n,
                },
                Shape::Phong => Input {
                    v: [
                        [row[0], row[1], row[2]],
                        [row[3], row[4], row[5]],
                        [row[6], row[7], row[8]],
                    ],
                    x: 0,
                    n,
                },
                Shape::Core => Input {
                    v: [[0; 3]; 3],
                    x: row[0],
                    n,
                },
            });
        }
        Ok(())
    }

    /// The float golden model (the datapath recomputed in reals) on rows of port codes.
    pub fn golden_rows(&self, codes: &[i64], out: &mut [u16]) -> Result<()> {
        let p = self.ports().len();
        self.check_rows(codes, out.len())?;
        for (row, o) in codes.chunks_exact(p).zip(out.iter_mut()) {
            *o = golden::eval(&self.design, &self.input(row)?) as u16;
        }
        Ok(())
    }

    fn check_rows(&self, codes: &[i64], k: usize) -> Result<()> {
        let p = self.ports().len();
        if codes.len() != k * p {
            return Err(Error::Ports(format!(
                "{} codes for {k} rows of {p} ({})",
                codes.len(),
                self.ports().join(", ")
            )));
        }
        Ok(())
    }

    /// The float sample of row `i` of `vecs` (`vectors()` arrays of `3 k` floats, row-major)
    /// with exponent `n`, checked as an `--inputs` CSV row is (`column nx: ...`).
    pub fn sample(
        &self,
        vecs: &[&[f64]],
        x: Option<&[f64]>,
        exps: &[i64],
        i: usize,
    ) -> Result<Sample> {
        let c = &self.design.cfg;
        let bad = |col: &str, v: String, m: String| {
            Error::Ports(format!("row {i}, column `{col}`: `{v}` {m}"))
        };
        let n = exps[i];
        check_field("n", n as f64, c.n_max, c.n_set.as_deref(), false)
            .map_err(|m| bad("n", n.to_string(), m))?;
        let exp = n as u32;
        let names = ["n", "h", "l", "v"];
        let mut v3 = [[0.0; 3]; 3];
        for (k, a) in vecs.iter().enumerate() {
            let name = match (self.shape, k) {
                (Shape::Phong, 1) => names[2],
                (Shape::Phong, 2) => names[3],
                _ => names[k],
            };
            for (j, axis) in ["x", "y", "z"].iter().enumerate() {
                let (v, col) = (a[3 * i + j], format!("{name}{axis}"));
                check_field(&col, v, c.n_max, None, false)
                    .map_err(|m| bad(&col, v.to_string(), m))?;
                v3[k][j] = v;
            }
        }
        Ok(match self.shape {
            Shape::Blinn => Sample::Blinn {
                n: v3[0],
                h: v3[1],
                exp,
            },
            Shape::Phong => Sample::Phong {
                n: v3[0],
                l: v3[1],
                v: v3[2],
                exp,
            },
            Shape::Core => {
                let xv = x.map_or(0.0, |x| x[i]);
                check_field("x", xv, c.n_max, None, false)
                    .map_err(|m| bad("x", xv.to_string(), m))?;
                Sample::Core { x: xv, exp }
            }
        })
    }

    /// Port codes of float samples, quantised as the CLI quantises `--inputs` rows (every
    /// component rounded half-even and saturated to the input format; `in_exp` the
    /// exponent's code): `vecs` holds [`Model::vectors`] arrays of `3 k` floats (`N, H` or
    /// `N, L, V`, row-major), `x` the angles in core mode; `out` gets `k` rows.
    pub fn quantise(
        &self,
        vecs: &[&[f64]],
        x: Option<&[f64]>,
        exps: &[i64],
        out: &mut [i64],
    ) -> Result<()> {
        let k = exps.len();
        let p = self.ports().len();
        let want = self.vectors();
        if vecs.len() != want || vecs.iter().any(|v| v.len() != 3 * k) {
            return Err(Error::Ports(format!(
                "{} takes {want} arrays of shape ({k}, 3) beside the {k} exponents",
                self.describe_inputs()
            )));
        }
        if self.shape == Shape::Core && x.is_none_or(|x| x.len() != k) {
            return Err(Error::Ports(format!(
                "core mode takes the {k} angles x beside the {k} exponents"
            )));
        }
        self.check_rows(out, k)?;
        for (i, row) in out.chunks_exact_mut(p).enumerate() {
            let inp = self.design.quantize_input(&self.sample(vecs, x, exps, i)?);
            row[p - 1] = inp.n as i64;
            match self.shape {
                Shape::Core => row[0] = inp.x,
                _ => {
                    for (k, v) in row[..p - 1].chunks_exact_mut(3).enumerate() {
                        v.copy_from_slice(&inp.v[k]);
                    }
                }
            }
        }
        Ok(())
    }

    /// Ideal `cos^n` (f64 from the float inputs, no quantisation) of the same samples.
    pub fn ideal(
        &self,
        vecs: &[&[f64]],
        x: Option<&[f64]>,
        exps: &[i64],
        out: &mut [f64],
    ) -> Result<()> {
        for (i, o) in out.iter_mut().enumerate() {
            *o = ideal::ideal(&self.sample(vecs, x, exps, i)?);
        }
        Ok(())
    }

    /// What the float entry points take, in words.
    fn describe_inputs(&self) -> &'static str {
        match self.shape {
            Shape::Blinn => "blinn: normals, halves",
            Shape::Phong => "phong: normals, lights, views",
            Shape::Core => "core mode",
        }
    }

    /// The `localparam`s of the unit's `params.vh` (docs/vectors.md), by name, in file
    /// order; those that count a vector set's lines (`CYCLES`, `SAMPLES`, `OUTPUTS`) are
    /// left out, since a unit has none.
    pub fn params(&self) -> Vec<(String, i64)> {
        let text = params_vh(&self.design, &Counts::default());
        text.lines()
            .filter_map(|l| {
                let rest = l.strip_prefix("localparam integer ")?;
                let (name, value) = rest.split_once('=')?;
                let value = value.split(';').next()?.trim().parse().ok()?;
                let name = name.trim();
                (!matches!(name, "CYCLES" | "SAMPLES" | "OUTPUTS"))
                    .then(|| (name.to_string(), value))
            })
            .collect()
    }

    /// The `` `define``s of the unit's `params.vh` (`CHEBRDF_EXPLOG`, `CHEBRDF_CUTS`, ...).
    pub fn defines(&self) -> Vec<String> {
        params_vh(&self.design, &Counts::default())
            .lines()
            .filter_map(|l| l.strip_prefix("`define ").map(|d| d.trim().to_string()))
            .collect()
    }
}

#[cfg(test)]
mod tests;
