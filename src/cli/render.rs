//! `chebrdf render`: a lit scene with the device on the specular term and the ideal cos^n
//! beside it.

use super::config_flags::ConfigArgs;
use anyhow::{Result, bail};
use chebrdf::device::design::Design;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// The scene: `sphere` (procedural, no file) or a Wavefront FILE.obj.
    #[arg(long, default_value = "sphere", value_name = "sphere|FILE.obj")]
    pub scene: chebrdf::study::render::Scene,
    /// Specular exponents, comma-separated (one column of the strip each) [default: the
    /// --exponents].
    #[arg(
        long,
        value_delimiter = ',',
        required_unless_present = "exponents",
        value_name = "N[,N...]"
    )]
    pub n: Vec<u32>,
    /// Materials for --samples: the object's screen extent is cut into one horizontal band
    /// per exponent, of equal height, the first at the top.
    #[arg(long, value_delimiter = ',', value_name = "N[,N...]")]
    pub exponents: Vec<u32>,
    /// Write the device inputs (N, H, n; phong: N, L, V, n) of every lit pixel (N.L > 0) to
    /// FILE.csv in the --inputs format: with --exponents one row per pixel at its band's
    /// exponent, otherwise one per pixel for each --n.
    #[arg(long, value_name = "FILE.csv")]
    pub samples: Option<PathBuf>,
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Camera: ortho or perspective [default: ortho for the sphere, perspective for a mesh].
    #[arg(long)]
    pub camera: Option<chebrdf::study::render::Camera>,
    /// The mesh axis that points up on screen: x, y or z.
    #[arg(long, default_value = "y")]
    pub up: chebrdf::study::render::Up,
    /// View direction: degrees about the up axis.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub azimuth: f64,
    /// View direction: degrees above the horizon.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub elevation: f64,
    /// Print the summary as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// The output directory (written atomically; an earlier render there is replaced).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

impl RenderArgs {
    pub fn options(&self) -> chebrdf::study::render::Options {
        chebrdf::study::render::Options {
            size: self.size,
            camera: self.camera,
            up: self.up,
            azimuth_deg: self.azimuth,
            elevation_deg: self.elevation,
            ..chebrdf::study::render::Options::new(
                self.scene.clone(),
                if self.n.is_empty() {
                    self.exponents.clone()
                } else {
                    self.n.clone()
                },
            )
        }
    }
}

pub fn run(a: RenderArgs) -> Result<()> {
    let design = Design::new(&a.config.resolve()?)?;
    let opts = a.options();
    if let Some(&n) = a
        .exponents
        .iter()
        .find(|&&n| design.word_index(n).is_none())
    {
        bail!(
            "--exponents {n} is not an exponent the device holds (1..={}, or its --n-set)",
            design.cfg.n_max
        );
    }
    let r = chebrdf::study::render::run(&design, &opts, &a.out)?;
    if let Some(path) = &a.samples {
        let g = chebrdf::study::render::gbuffer(&opts)?;
        let materials = (!a.exponents.is_empty()).then_some(a.exponents.as_slice());
        let v = chebrdf::study::render::lit_samples(&g, design.cfg.model, materials, &opts.ns);
        let csv = chebrdf::study::render::samples_csv(&v, design.cfg.model, design.cfg.arg);
        chebrdf::io::output::write_atomic(path, &csv)?;
        eprintln!("wrote {} ({} lit-pixel samples)", path.display(), v.len());
    }
    if a.json {
        let shots: Vec<_> = r.shots.iter().map(|s| &s.summary).collect();
        println!("{}", serde_json::to_string_pretty(&shots)?);
    } else {
        print!("{}", chebrdf::study::render::summary_text(&r));
    }
    Ok(())
}
