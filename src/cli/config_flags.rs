//! The device configuration's flags (`ConfigArgs`), shared by every command that builds a
//! design: a JSON file, then each flag over it, resolved into a `Config`. The flags are the
//! configuration table's (`device/config/settings.rs`): its rows make the struct of flags
//! (`ConfigFlags`: the help lines and their order) and the setting of each over the file.

use super::input_flags::InputArgs;
use anyhow::{Context, Result, bail};
use chebrdf::device::config::{Config, ConfigFlags, Point, Unit};
use clap::Args;
use std::path::PathBuf;

/// The device configuration, as flags over an optional JSON file: `--config`, the
/// table's flags (`device/config/settings.rs`, its `flag` column) and `--round-at` (the
/// table of points), which are written here.
#[derive(Args, Clone)]
pub struct ConfigArgs {
    /// A JSON configuration (keys as the flags, in snake_case); flags override it.
    #[arg(long, value_name = "FILE.json", display_order = 0)]
    pub config: Option<PathBuf>,
    // One flag per setting of the table, each at the table's place in `--help`.
    #[command(flatten)]
    pub flags: ConfigFlags,
    #[arg(long, value_name = "POINT=MODE", help = round_at_help(), display_order = ROUND_AT_ORDER)]
    pub round_at: Vec<String>,
}

/// `--round-at`'s place in `--help`, among the table's flags (after `--exp-frac`).
const ROUND_AT_ORDER: usize = 20;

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
        match self.flags.n_set.as_deref().map(str::trim) {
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
        self.flags.set_over(&mut c);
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
    /// file's and `--round-at` (the table's points) is a setting.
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

    /// The table's places in `--help` are those of a list: each once, none missing (a
    /// repeated place would leave clap to order the two by name).
    #[test]
    fn the_flags_places_in_help_are_a_list() {
        let cmd = ConfigArgs::augment_args(clap::Command::new("t"));
        let mut places: Vec<usize> = cmd.get_arguments().map(|a| a.get_display_order()).collect();
        places.sort();
        let want: Vec<usize> = (0..places.len()).collect();
        assert_eq!(places, want);
    }
}
