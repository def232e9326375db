//! Scene renders: the device on the specular term of a lit scene, beside the ideal `cos^n`.
//!
//! ```text
//!   scene (sphere | mesh) --[raster: z-buffer, interpolated normals]--> G-buffer (N, L, V per pixel)
//!        G-buffer, n --+--[ideal cos^n]--------------> shade --> reference.png
//!                      +--[device bit-true model]-----> shade --> device.png
//!                                                  |diff| --> diff.png, summary
//! ```
//!
//! * Scenes: the procedural unit sphere (exact per-pixel normals, no file needed) or a
//!   triangle mesh from an OBJ file ([`crate::inputs::obj`]), centred and scaled to the unit ball,
//!   rotated so that its `up` axis points up, seen from `azimuth` / `elevation`.
//! * Camera: orthographic (viewer direction `V = (0, 0, 1)` everywhere) or perspective (eye
//!   at distance 3 on the view axis; `V` per pixel). The light is directional and fixed in
//!   view space: `L = normalize(1, 1, 2)`, the `sphere` workload's light.
//! * Shading, per channel: `albedo (ka + kd max(0, N.L)) + ks S`, clamped to `[0, 1]` and
//!   written as an 8-bit code (no transfer curve), with `S` the specular factor: `cos^n` for
//!   the reference, the device's output code over its full scale for the device image. `S`
//!   is gated by `N.L > 0` (no highlight on the unlit side) in both. `ks = 1` so the specular
//!   error reaches the image unscaled wherever the sum does not saturate.
//! * Front end: `blinn` feeds the device `N` and `H = normalize(L + V)`, `phong` feeds `N, L, V`
//!   (the config's `model`). Faces are lit on both sides: a normal facing away from the
//!   viewer is flipped, since OBJ winding is not reliable.
//!
//! The summary of each exponent: max and mean absolute difference of the two images in 8-bit
//! LSB (mean over the object's pixels), the share of object pixels more than 1 LSB apart, the
//! same for the specular term alone, the CIEDE2000 colour difference (`empfindung`, sRGB to
//! Lab D65; 1.0 is about one just-noticeable difference), and where the worst pixel lies
//! relative to the fit interval `b(n)` and the device's cut.
//!
//! The folder: `raster` (the G-buffers of the sphere and of a mesh), `shot` (one exponent's
//! images and figures), `output` (the strip, the summary, the files); this file holds the
//! options and the render itself.

mod output;
mod raster;
mod samples;
mod shot;

pub use samples::{lit_samples, material_rows, samples_csv};

pub use output::{files, run, strip, summary_text};
pub use raster::{GBuffer, Geom, mesh_gbuffer, sphere_gbuffer};
pub use shot::{Shot, Summary, Worst, shoot};

use crate::device::config::ArgMode;
use crate::device::design::Design;
use crate::inputs::obj::ObjError;
use crate::io::plot::DrawError;
use serde::Serialize;
use std::fmt;
use std::path::PathBuf;

/// What can go wrong in a render.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Obj(#[from] ObjError),
    #[error(transparent)]
    Device(#[from] crate::Error),
    #[error(transparent)]
    Draw(#[from] DrawError),
    #[error("{0}")]
    Usage(String),
}

/// The scene to draw.
#[derive(Clone, Debug, PartialEq)]
pub enum Scene {
    Sphere,
    Obj(PathBuf),
}

impl std::str::FromStr for Scene {
    type Err = String;
    fn from_str(s: &str) -> Result<Scene, String> {
        if s == "sphere" {
            Ok(Scene::Sphere)
        } else if s.to_ascii_lowercase().ends_with(".obj") {
            Ok(Scene::Obj(PathBuf::from(s)))
        } else {
            Err(format!(
                "unknown scene `{s}` (expected `sphere` or a FILE.obj)"
            ))
        }
    }
}

impl Scene {
    /// `sphere`, or the file's stem.
    pub fn name(&self) -> String {
        match self {
            Scene::Sphere => "sphere".into(),
            Scene::Obj(p) => p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "mesh".into()),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Camera {
    Ortho,
    Perspective,
}

impl std::str::FromStr for Camera {
    type Err = String;
    fn from_str(s: &str) -> Result<Camera, String> {
        match s {
            "ortho" => Ok(Camera::Ortho),
            "perspective" => Ok(Camera::Perspective),
            _ => Err(format!(
                "unknown camera `{s}` (expected ortho or perspective)"
            )),
        }
    }
}

impl fmt::Display for Camera {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Camera::Ortho => "ortho",
            Camera::Perspective => "perspective",
        })
    }
}

/// The model axis that points up on screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Up {
    X,
    Y,
    Z,
}

impl std::str::FromStr for Up {
    type Err = String;
    fn from_str(s: &str) -> Result<Up, String> {
        match s {
            "x" => Ok(Up::X),
            "y" => Ok(Up::Y),
            "z" => Ok(Up::Z),
            _ => Err(format!("unknown axis `{s}` (expected x, y or z)")),
        }
    }
}

/// Shading constants.
pub const ALBEDO: [f64; 3] = [0.25, 0.42, 0.85];
pub const KA: f64 = 0.08;
pub const KD: f64 = 0.5;
pub const KS: f64 = 1.0;
/// Distance of the perspective eye from the centre of the unit ball.
pub const EYE_DIST: f64 = 3.0;
/// Heat-map full scale in LSB (square-root scale below it).
pub const HEAT_FULL_LSB: f64 = 64.0;

/// What to render.
#[derive(Clone, Debug)]
pub struct Options {
    pub scene: Scene,
    pub ns: Vec<u32>,
    /// Image width and height in pixels.
    pub size: u32,
    /// Default: ortho for the sphere, perspective for a mesh.
    pub camera: Option<Camera>,
    pub up: Up,
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
}

impl Options {
    pub fn new(scene: Scene, ns: Vec<u32>) -> Options {
        Options {
            scene,
            ns,
            size: 256,
            camera: None,
            up: Up::Y,
            azimuth_deg: 30.0,
            elevation_deg: 20.0,
        }
    }

    pub fn camera(&self) -> Camera {
        self.camera.unwrap_or(match self.scene {
            Scene::Sphere => Camera::Ortho,
            Scene::Obj(_) => Camera::Perspective,
        })
    }
}

/// A finished render.
pub struct Render {
    pub scene: String,
    pub camera: Camera,
    pub config: String,
    pub shots: Vec<Shot>,
    pub elapsed_s: f64,
}

/// Builds the G-buffer of the scene.
pub fn gbuffer(opts: &Options) -> Result<GBuffer, RenderError> {
    Ok(match &opts.scene {
        Scene::Sphere => sphere_gbuffer(opts.size, opts.camera()),
        Scene::Obj(p) => mesh_gbuffer(&crate::inputs::obj::load(p)?, opts),
    })
}

/// Renders every exponent of `opts` with the device `d`.
pub fn render(d: &Design, opts: &Options) -> Result<Render, RenderError> {
    let start = std::time::Instant::now();
    if d.cfg.arg == ArgMode::Core {
        return Err(RenderError::Usage(
            "render needs the vector front end: use --arg angle or --arg cosine (core mode takes x, not vectors)".into(),
        ));
    }
    if opts.ns.is_empty() {
        return Err(RenderError::Usage("--n needs at least one exponent".into()));
    }
    if let Some(&n) = opts.ns.iter().find(|&&n| d.word_index(n).is_none()) {
        return Err(RenderError::Usage(match &d.cfg.n_set {
            Some(set) => format!("--n {n} is not in the device's n set {set:?}"),
            None => format!("--n {n} is outside the device's range 1..={}", d.cfg.n_max),
        }));
    }
    if !(16..=2048).contains(&opts.size) {
        return Err(RenderError::Usage(format!(
            "--size {} is outside 16..=2048",
            opts.size
        )));
    }
    for (flag, v) in [
        ("--azimuth", opts.azimuth_deg),
        ("--elevation", opts.elevation_deg),
    ] {
        if !v.is_finite() {
            return Err(RenderError::Usage(format!(
                "{flag} {v} is not a finite number of degrees"
            )));
        }
    }
    let g = gbuffer(opts)?;
    let shots = opts.ns.iter().map(|&n| shoot(d, &g, n)).collect();
    Ok(Render {
        scene: opts.scene.name(),
        camera: opts.camera(),
        config: crate::device::describe::short(d),
        shots,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
