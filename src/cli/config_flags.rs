//! The device configuration's flags (`ConfigArgs`), shared by every command that builds a
//! design: a JSON file, then each flag over it, resolved into a `Config`.

use super::input_flags::InputArgs;
use anyhow::{Context, Result, bail};
use chebrdf::device::coeffs::Source;
use chebrdf::device::config::{ArgMode, Config, DotForm, FrontEnd, Micro, Point, Unit};
use chebrdf::hw::fixed_point::{Overflow, Rounding};
use clap::Args;
use std::path::PathBuf;

/// The device configuration, as flags over an optional JSON file.
#[derive(Args, Clone)]
pub struct ConfigArgs {
    /// A JSON configuration (keys as the flags, in snake_case); flags override it.
    #[arg(long, value_name = "FILE.json")]
    pub config: Option<PathBuf>,
    /// Unit: paper (the quadratic in the angle from a ROM word per n, the default) or explog
    /// (exp2(n log2 c) from two segment tables; meets 1 LSB at 8 bits).
    #[arg(long)]
    pub unit: Option<Unit>,
    /// Front end: blinn (N.H) or phong (V.R; 0 when the light is behind the surface, L.N <= 0).
    #[arg(long)]
    pub model: Option<FrontEnd>,
    /// Argument: angle (x = arccos d, the paper), cosine (t = 1 - d), core (x is an input).
    #[arg(long)]
    pub arg: Option<ArgMode>,
    /// Coefficient source: cheb, cheb-c1 (C = 1, the default) or law.
    #[arg(long)]
    pub coef: Option<Source>,
    /// Micro-architecture: parallel (two multipliers) or shared (one, interval 2).
    #[arg(long)]
    pub micro: Option<Micro>,
    /// Largest exponent in the ROM.
    #[arg(long)]
    pub n_max: Option<u32>,
    /// The exponents the ROM holds, N[,N...] (distinct, each in 1..=n_max): word i holds the
    /// i-th, and the in_exp port carries that material index (ceil(log2 k) bits, at least
    /// 1; an index >= k gives 0, counted as n out of range). `auto`: the distinct n of
    /// --inputs, in increasing order (an error without --inputs). Paper unit only.
    #[arg(long, value_name = "N,N,...|auto")]
    pub n_set: Option<String>,
    /// Vector component width, sQ1.(w_in-2) [default: 20; explog 23 blinn, 24 phong: the certified defaults].
    #[arg(long)]
    pub w_in: Option<u32>,
    /// Dot-product width, sQ1.(w_d-2) [default: 24; explog w_in + 1].
    #[arg(long)]
    pub w_d: Option<u32>,
    /// Argument width [default: 16; 22 in cosine mode].
    #[arg(long)]
    pub w_x: Option<u32>,
    /// Coefficient width in the ROM [default: 16].
    #[arg(long)]
    pub w_coef: Option<u32>,
    /// Output width (UNORM code) [default: 8].
    #[arg(long)]
    pub w_out: Option<u32>,
    /// Relative tolerance that defines the interval end b(n) [default: 0.02].
    #[arg(long, allow_negative_numbers = true)]
    pub tol: Option<f64>,
    /// Rounding mode of every requantisation point: trunc, half-up, half-even.
    #[arg(long)]
    pub rounding: Option<Rounding>,
    /// Explog: segments of the log2 table, a power of two [default: 32].
    #[arg(long)]
    pub log_segments: Option<u32>,
    /// Explog: fraction bits of L = log2 c [default: 23].
    #[arg(long)]
    pub log_frac: Option<u32>,
    /// Explog: fraction bits of P = n L [default: 15].
    #[arg(long)]
    pub p_frac: Option<u32>,
    /// Explog: segments of the exp2 table, a power of two [default: 16].
    #[arg(long)]
    pub exp_segments: Option<u32>,
    /// Explog: fraction bits of 2^f [default: 15].
    #[arg(long)]
    pub exp_frac: Option<u32>,
    #[arg(long, value_name = "POINT=MODE", help = round_at_help())]
    pub round_at: Vec<String>,
    /// Overflow mode of every requantisation point: saturate or wrap (events are counted).
    #[arg(long)]
    pub overflow: Option<Overflow>,
    /// Explog, blinn: how the dot product is formed: product (N.H) or distance
    /// (1 - |N - H|^2 / 2: the inputs' rounding no longer counts n times at the highlight's
    /// peak, so a narrower w_in certifies; docs/design.md section 8e) [default: product].
    #[arg(long)]
    pub dot_form: Option<DotForm>,
    /// Pipeline to this clock (MHz): every block whose estimated path is longer than a
    /// period on the part is cut into clocked sub-stages (the latency grows, the interval
    /// does not) [default: one register per stage].
    #[arg(long, value_name = "MHZ")]
    pub target_mhz: Option<f64>,
    /// The part the design is costed, timed (and --target-mhz met) on: hx8k (iCE40 ct256,
    /// no DSPs, the default), up5k (iCE40 sg48: multipliers in its eight SB_MAC16, `synth
    /// -dsp`) or ecp5 (LFE5U-25F, MULT18X18D: resource counts only, no Fmax model, no
    /// place and route: nextpnr-ecp5 is not installed).
    #[arg(long)]
    pub part: Option<chebrdf::cost::Part>,
}

/// `--round-at`'s help: each unit's points, from their table (`device::config::Point`).
fn round_at_help() -> String {
    let units: Vec<String> = Unit::ALL
        .iter()
        .map(|&u| {
            let names: Vec<&str> = Point::of(u).into_iter().map(Point::name).collect();
            format!("{u}: {}", names.join(", "))
        })
        .collect();
    format!(
        "Rounding mode of one point, POINT=MODE ({}); repeatable",
        units.join("; ")
    )
}

impl ConfigArgs {
    /// The configuration: the file (or the defaults), then each flag given.
    pub fn resolve(&self) -> Result<Config> {
        self.resolve_with(None)
    }

    /// [`ConfigArgs::resolve`], with the inputs CSV that `--n-set auto` takes its set from
    /// (`None`: the command has no inputs, and `auto` is an error).
    pub fn resolve_with(&self, inputs: Option<&InputArgs>) -> Result<Config> {
        let mut c = self.resolve_flags()?;
        match self.n_set.as_deref().map(str::trim) {
            None => {}
            Some("auto") => {
                let Some(path) = inputs.and_then(|i| i.inputs.as_deref()) else {
                    bail!(
                        "--n-set auto takes the set from the distinct n of --inputs FILE.csv, and this run has none (give the exponents, e.g. --n-set 8,32,128,512)"
                    );
                };
                let count = inputs.and_then(|i| i.count);
                let set = chebrdf::inputs::source::distinct_exponents(
                    path, c.model, c.arg, c.n_max, count,
                )?;
                c.n_set = Some(set);
            }
            Some(list) => {
                c.n_set =
                    Some(chebrdf::device::config::parse_n_set(list).map_err(anyhow::Error::msg)?);
            }
        }
        if let Some(set) = &c.n_set {
            chebrdf::device::config::check_n_set(set, c.n_max)?;
        }
        Ok(c)
    }

    fn resolve_flags(&self) -> Result<Config> {
        let mut c = match &self.config {
            Some(p) => Config::from_json_file(p)?,
            None => Config::default(),
        };
        macro_rules! set {
            ($($f:ident),*) => { $( if let Some(v) = self.$f { c.$f = v; } )* };
        }
        set!(
            unit, model, arg, coef, micro, n_max, tol, overflow, dot_form
        );
        macro_rules! set_opt {
            ($($f:ident),*) => { $( if self.$f.is_some() { c.$f = self.$f; } )* };
        }
        set_opt!(w_in, w_d, w_x, w_coef);
        set_opt!(log_segments, log_frac, p_frac, exp_segments, exp_frac);
        set_opt!(target_mhz, part);
        if let Some(v) = self.w_out {
            c.w_out = v;
        }
        if let Some(r) = self.rounding {
            c.rounding = chebrdf::device::config::RoundingPoints::all(r);
        }
        for spec in &self.round_at {
            let (point, mode) = spec
                .split_once('=')
                .with_context(|| format!("--round-at `{spec}` is not of the form POINT=MODE"))?;
            let point = chebrdf::device::param::Param::round_at(point).with_context(|| {
                format!(
                    "--round-at: unknown point `{point}` (expected one of: {})",
                    chebrdf::device::config::RoundingPoints::NAMES.join(", ")
                )
            })?;
            point
                .apply(&mut c, mode)
                .map_err(|e| anyhow::anyhow!("--round-at `{spec}`: {e}"))?;
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use chebrdf::device::param::Param;

    /// Every setting of the configuration's table has its flag, and every flag but the
    /// file's and `--round-at` (the table's points) is a setting: a new row without its
    /// flag fails here.
    #[test]
    fn every_setting_has_its_flag() {
        let cmd = ConfigArgs::augment_args(clap::Command::new("t"));
        let mut flags: Vec<String> = cmd
            .get_arguments()
            .map(|a| a.get_id().to_string())
            .filter(|id| id != "config" && id != "round_at")
            .collect();
        let mut settings: Vec<String> = Param::TABLE.iter().map(|p| p.name().into()).collect();
        flags.sort();
        settings.sort();
        assert_eq!(flags, settings);
    }
}
