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

use crate::device::config::{ArgMode, FrontEnd};
use crate::device::design::Design;
use crate::inputs::obj::{Mesh, ObjError};
use crate::inputs::vec3::{self, add, cross, dot, scale, sub};
use crate::inputs::workload::{Sample, sphere_light};
use crate::io::plot::{DrawError, Rgb, heat};
use crate::models::ideal::ideal;
use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};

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

/// The geometry seen at one pixel, in view space (unit vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geom {
    pub n: [f64; 3],
    pub l: [f64; 3],
    pub v: [f64; 3],
}

impl Geom {
    /// The device's input sample for exponent `n`.
    pub fn sample(&self, front: FrontEnd, exp: u32) -> Sample {
        match front {
            FrontEnd::Blinn => Sample::Blinn {
                n: self.n,
                h: normalize(add(self.l, self.v)),
                exp,
            },
            FrontEnd::Phong => Sample::Phong {
                n: self.n,
                l: self.l,
                v: self.v,
                exp,
            },
        }
    }
}

/// Per-pixel geometry, row-major, top row first; `None` is background.
#[derive(Clone, Debug, PartialEq)]
pub struct GBuffer {
    pub width: u32,
    pub height: u32,
    pub px: Vec<Option<Geom>>,
}

/// [`vec3::normalize`], but a zero vector (a degenerate face's normal) stays zero rather
/// than turning into NaNs.
fn normalize(a: [f64; 3]) -> [f64; 3] {
    if dot(a, a) > 0.0 {
        vec3::normalize(a)
    } else {
        a
    }
}

/// Half-width of the screen window: the unit ball fills 1 / 1.05 of the frame.
const WINDOW: f64 = 1.05;

/// Screen scale of the perspective camera: the unit ball's silhouette fills the window.
fn persp_k() -> f64 {
    (EYE_DIST * EYE_DIST - 1.0).sqrt()
}

/// The screen position of pixel `(i, j)`'s centre in `[-WINDOW, WINDOW]^2`, y up.
fn screen(i: u32, j: u32, size: u32) -> (f64, f64) {
    let s = f64::from(size);
    (
        ((f64::from(i) + 0.5) / s * 2.0 - 1.0) * WINDOW,
        (1.0 - (f64::from(j) + 0.5) / s * 2.0) * WINDOW,
    )
}

/// Facing the viewer: a normal pointing away from `v` is flipped (two-sided lighting).
fn facing(n: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    if dot(n, v) < 0.0 { scale(n, -1.0) } else { n }
}

/// The unit sphere at the origin, by ray casting.
pub fn sphere_gbuffer(size: u32, camera: Camera) -> GBuffer {
    let l = sphere_light();
    let mut px = Vec::with_capacity((size * size) as usize);
    for j in 0..size {
        for i in 0..size {
            let (sx, sy) = screen(i, j, size);
            let g = match camera {
                Camera::Ortho => {
                    let r2 = sx * sx + sy * sy;
                    (r2 < 1.0).then(|| Geom {
                        n: [sx, sy, (1.0 - r2).sqrt()],
                        l,
                        v: [0.0, 0.0, 1.0],
                    })
                }
                Camera::Perspective => {
                    let eye = [0.0, 0.0, EYE_DIST];
                    let dir = normalize([sx / persp_k(), sy / persp_k(), -1.0]);
                    // |eye + t dir|^2 = 1
                    let b = dot(eye, dir);
                    let c = dot(eye, eye) - 1.0;
                    let disc = b * b - c;
                    (disc > 0.0).then(|| {
                        let t = -b - disc.sqrt();
                        let p = add(eye, scale(dir, t));
                        Geom {
                            n: normalize(p),
                            l,
                            v: scale(dir, -1.0),
                        }
                    })
                }
            };
            px.push(g);
        }
    }
    GBuffer {
        width: size,
        height: size,
        px,
    }
}

/// The model-to-view rotation: `up` to +y, then the view from `azimuth` about the vertical
/// and `elevation` above the horizon. Returns the three rows.
fn view_rotation(up: Up, azimuth_deg: f64, elevation_deg: f64) -> [[f64; 3]; 3] {
    // Proper rotations taking the up axis to +y.
    let to_y: [[f64; 3]; 3] = match up {
        Up::Y => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        Up::Z => [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
        Up::X => [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    // The eye direction in the y-up frame, and the camera basis (z toward the eye).
    let zc = [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()];
    let xc = normalize(cross([0.0, 1.0, 0.0], zc));
    let yc = cross(zc, xc);
    let mul = |r: [f64; 3]| -> [f64; 3] {
        std::array::from_fn(|k| r[0] * to_y[0][k] + r[1] * to_y[1][k] + r[2] * to_y[2][k])
    };
    [mul(xc), mul(yc), mul(zc)]
}

/// A mesh rasterised with a z-buffer: per-pixel barycentric interpolation of the corner
/// normals (perspective-correct), sampled at pixel centres.
pub fn mesh_gbuffer(mesh: &Mesh, opts: &Options) -> GBuffer {
    let size = opts.size;
    let camera = opts.camera();
    // Positions divided by the largest coordinate first (the picture does not change): the
    // squared distances below neither overflow for coordinates past 1e154 nor underflow
    // for tiny ones, which fitted such meshes to nothing.
    let fit = mesh
        .positions
        .iter()
        .flatten()
        .fold(0.0f64, |m, c| m.max(c.abs()));
    let fit = if fit > 0.0 { fit } else { 1.0 };
    let positions: Vec<[f64; 3]> = mesh.positions.iter().map(|p| p.map(|c| c / fit)).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
    let radius = positions
        .iter()
        .map(|p| dot(sub(*p, centre), sub(*p, centre)).sqrt())
        .fold(0.0, f64::max)
        .max(1e-300);
    let rot = view_rotation(opts.up, opts.azimuth_deg, opts.elevation_deg);
    let apply = |v: [f64; 3]| [dot(rot[0], v), dot(rot[1], v), dot(rot[2], v)];
    let pos: Vec<[f64; 3]> = positions
        .iter()
        .map(|p| apply(scale(sub(*p, centre), 1.0 / radius)))
        .collect();
    let nrm: Vec<[f64; 3]> = mesh.normals.iter().map(|n| apply(*n)).collect();
    let s = f64::from(size);
    // Screen position in pixels, and w (1 for ortho; the eye distance along -z for perspective).
    let project = |p: [f64; 3]| -> (f64, f64, f64) {
        let (sx, sy, w) = match camera {
            Camera::Ortho => (p[0], p[1], 1.0),
            Camera::Perspective => {
                let w = EYE_DIST - p[2];
                (p[0] * persp_k() / w, p[1] * persp_k() / w, w)
            }
        };
        (
            (sx / WINDOW + 1.0) * 0.5 * s,
            (1.0 - sy / WINDOW) * 0.5 * s,
            w,
        )
    };
    let l = sphere_light();
    let mut depth = vec![f64::INFINITY; (size * size) as usize];
    let mut px: Vec<Option<Geom>> = vec![None; (size * size) as usize];
    for t in &mesh.triangles {
        let p = t.map(|c| pos[c.v]);
        let q = p.map(project);
        let area = (q[1].0 - q[0].0) * (q[2].1 - q[0].1) - (q[2].0 - q[0].0) * (q[1].1 - q[0].1);
        if area == 0.0 || q.iter().any(|v| v.2 <= 0.0) {
            continue;
        }
        let x0 = q
            .iter()
            .map(|v| v.0)
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0) as u32;
        let x1 = (q
            .iter()
            .map(|v| v.0)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(s) as u32)
            .min(size);
        let y0 = q
            .iter()
            .map(|v| v.1)
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0) as u32;
        let y1 = (q
            .iter()
            .map(|v| v.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(s) as u32)
            .min(size);
        for j in y0..y1 {
            for i in x0..x1 {
                let (x, y) = (f64::from(i) + 0.5, f64::from(j) + 0.5);
                let edge = |a: (f64, f64, f64), b: (f64, f64, f64)| {
                    (b.0 - a.0) * (y - a.1) - (x - a.0) * (b.1 - a.1)
                };
                let b0 = edge(q[1], q[2]) / area;
                let b1 = edge(q[2], q[0]) / area;
                let b2 = edge(q[0], q[1]) / area;
                if b0 < 0.0 || b1 < 0.0 || b2 < 0.0 {
                    continue;
                }
                // Perspective-correct weights: b_k / w_k, renormalised.
                let wk = [b0 / q[0].2, b1 / q[1].2, b2 / q[2].2];
                let sum = wk[0] + wk[1] + wk[2];
                let wk = wk.map(|v| v / sum);
                let at = (j * size + i) as usize;
                let z = match camera {
                    Camera::Ortho => -(wk[0] * p[0][2] + wk[1] * p[1][2] + wk[2] * p[2][2]),
                    Camera::Perspective => 1.0 / sum,
                };
                if z >= depth[at] {
                    continue;
                }
                depth[at] = z;
                let mix = |v: [[f64; 3]; 3]| -> [f64; 3] {
                    std::array::from_fn(|k| wk[0] * v[0][k] + wk[1] * v[1][k] + wk[2] * v[2][k])
                };
                let view = match camera {
                    Camera::Ortho => [0.0, 0.0, 1.0],
                    Camera::Perspective => normalize(sub([0.0, 0.0, EYE_DIST], mix(p))),
                };
                let n = normalize(mix(t.map(|c| nrm[c.n])));
                px[at] = Some(Geom {
                    n: facing(n, view),
                    l,
                    v: view,
                });
            }
        }
    }
    GBuffer {
        width: size,
        height: size,
        px,
    }
}

/// Where the worst pixel is.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Worst {
    pub x: u32,
    pub y: u32,
    /// The specular angle there (`N.H` or `V.R`), degrees.
    pub gamma_deg: f64,
    /// Ideal and device specular factor there, in 8-bit LSB.
    pub ideal_lsb: f64,
    pub device_lsb: f64,
}

/// The figures of one exponent.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    pub n: u32,
    /// Pixels covered by the object.
    pub pixels: u64,
    /// Object pixels whose ideal specular factor is at least half an 8-bit LSB (the whole
    /// visible highlight).
    pub highlight_pixels: u64,
    /// Final images: max and mean (over object pixels) of `max_channel |device - reference|`.
    pub image_max_abs_lsb: u32,
    pub image_mean_abs_lsb: f64,
    /// Object pixels more than 1 LSB apart in the final images, and their share.
    pub image_pixels_over_1lsb: u64,
    pub image_share_over_1lsb: f64,
    /// The specular factor alone, `|device code - 255 cos^n|` scaled to 8 bits.
    pub spec_max_abs_lsb: f64,
    pub spec_mean_abs_lsb: f64,
    pub spec_pixels_over_1lsb: u64,
    /// Object pixels where the ideal is at least 1 LSB but the device outputs 0 (past its cut).
    pub cut_while_visible_pixels: u64,
    /// CIEDE2000 between the two images over object pixels: max, mean, share above 1.0.
    pub ciede2000_max: f64,
    pub ciede2000_mean: f64,
    pub ciede2000_share_over_1: f64,
    pub worst: Option<Worst>,
    /// The fit interval end `b(n)` and the device's cut, as angles in degrees.
    pub fit_end_deg: f64,
    pub cut_deg: f64,
}

/// One exponent's images and figures.
pub struct Shot {
    pub reference: Rgb,
    pub device: Rgb,
    pub diff: Rgb,
    pub summary: Summary,
}

/// Converts a ROM entry's argument (angle, or `t = 1 - cos`) to an angle in degrees.
fn arg_to_deg(arg: ArgMode, x: f64) -> f64 {
    match arg {
        ArgMode::Cosine => (1.0 - x).clamp(-1.0, 1.0).acos().to_degrees(),
        ArgMode::Angle | ArgMode::Core => x.to_degrees(),
    }
}

fn shade(g: &Geom, spec: f64) -> [u8; 3] {
    let diffuse = KA + KD * dot(g.n, g.l).max(0.0);
    std::array::from_fn(|k| {
        ((ALBEDO[k] * diffuse + KS * spec).clamp(0.0, 1.0) * 255.0).round() as u8
    })
}

/// The specular angle of a pixel's sample, for the summary.
fn gamma_of(s: &Sample) -> f64 {
    crate::models::ideal::cos_gamma(s).map_or(90.0, |c| c.clamp(-1.0, 1.0).acos().to_degrees())
}

/// Shades the G-buffer for exponent `n` with the ideal term and with the device.
pub fn shoot(d: &Design, g: &GBuffer, n: u32) -> Shot {
    let (w, h) = (g.width, g.height);
    let bg = (24, 24, 28);
    let mut reference = Rgb::new(w, h, bg);
    let mut device = Rgb::new(w, h, bg);
    let mut diff = Rgb::new(w, h, (96, 96, 96));
    let full = d.fmt.full_scale();
    let mut s = Summary {
        n,
        pixels: 0,
        highlight_pixels: 0,
        image_max_abs_lsb: 0,
        image_mean_abs_lsb: 0.0,
        image_pixels_over_1lsb: 0,
        image_share_over_1lsb: 0.0,
        spec_max_abs_lsb: 0.0,
        spec_mean_abs_lsb: 0.0,
        spec_pixels_over_1lsb: 0,
        cut_while_visible_pixels: 0,
        ciede2000_max: 0.0,
        ciede2000_mean: 0.0,
        ciede2000_share_over_1: 0.0,
        worst: None,
        fit_end_deg: 0.0,
        cut_deg: 0.0,
    };
    if let Some(e) = (n as usize)
        .checked_sub(1)
        .and_then(|i| d.rom.entries.get(i))
    {
        s.fit_end_deg = arg_to_deg(d.cfg.arg, e.x_end);
        s.cut_deg = arg_to_deg(d.cfg.arg, e.x_cut);
    }
    let (mut sum_img, mut sum_spec, mut sum_de, mut de_over) = (0u64, 0.0, 0.0, 0u64);
    let mut worst_spec = -1.0;
    for j in 0..h {
        for i in 0..w {
            let Some(geo) = g.px[(j * w + i) as usize] else {
                continue;
            };
            s.pixels += 1;
            let sample = geo.sample(d.cfg.model, n);
            let lit = dot(geo.n, geo.l) > 0.0;
            let id = if lit { ideal(&sample) } else { 0.0 };
            let code = if lit {
                d.eval(&d.quantize_input(&sample)).out
            } else {
                0
            };
            let dev = code as f64 / full;
            let (cr, cd) = (shade(&geo, id), shade(&geo, dev));
            reference.set(i, j, cr);
            device.set(i, j, cd);
            let dimg = (0..3)
                .map(|k| cr[k].abs_diff(cd[k]) as u32)
                .max()
                .unwrap_or(0);
            let dspec = (dev - id).abs() * 255.0;
            s.image_max_abs_lsb = s.image_max_abs_lsb.max(dimg);
            sum_img += u64::from(dimg);
            s.image_pixels_over_1lsb += u64::from(dimg > 1);
            sum_spec += dspec;
            s.spec_pixels_over_1lsb += u64::from(dspec > 1.0);
            s.highlight_pixels += u64::from(id * 255.0 >= 0.5);
            s.cut_while_visible_pixels += u64::from(code == 0 && id * 255.0 >= 1.0);
            if dspec > worst_spec {
                worst_spec = dspec;
                s.worst = Some(Worst {
                    x: i,
                    y: j,
                    gamma_deg: gamma_of(&sample),
                    ideal_lsb: id * 255.0,
                    device_lsb: dev * 255.0,
                });
            }
            let de = if dimg == 0 {
                0.0
            } else {
                let rgb8 = |c: [u8; 3]| rgb::RGB8::new(c[0], c[1], c[2]);
                f64::from(empfindung::cie00::diff(rgb8(cr), rgb8(cd)))
            };
            s.ciede2000_max = s.ciede2000_max.max(de);
            sum_de += de;
            de_over += u64::from(de > 1.0);
            diff.set(i, j, heat((f64::from(dimg) / HEAT_FULL_LSB).sqrt()));
        }
    }
    if s.pixels > 0 {
        let p = s.pixels as f64;
        s.image_mean_abs_lsb = sum_img as f64 / p;
        s.image_share_over_1lsb = s.image_pixels_over_1lsb as f64 / p;
        s.spec_mean_abs_lsb = sum_spec / p;
        s.ciede2000_mean = sum_de / p;
        s.ciede2000_share_over_1 = de_over as f64 / p;
    }
    s.spec_max_abs_lsb = worst_spec.max(0.0);
    Shot {
        reference,
        device,
        diff,
        summary: s,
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
    if let Some(&n) = opts.ns.iter().find(|&&n| n == 0 || n > d.cfg.n_max) {
        return Err(RenderError::Usage(format!(
            "--n {n} is outside the device's range 1..={}",
            d.cfg.n_max
        )));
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
        config: crate::runs::sim::describe(d),
        shots,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

/// The strip: one column per exponent (reference, device, difference from top to bottom),
/// captioned.
pub fn strip(r: &Render) -> Result<Rgb, DrawError> {
    let Some(first) = r.shots.first() else {
        return Ok(Rgb::new(1, 1, (255, 255, 255)));
    };
    let (tw, th) = (first.reference.width, first.reference.height);
    let (gap, head, left) = (4u32, 40u32, 0u32);
    let cols = r.shots.len() as u32;
    let w = left + cols * tw + (cols + 1) * gap;
    let h = head + 3 * th + 4 * gap;
    let mut img = Rgb::new(w, h, (255, 255, 255));
    for (c, shot) in r.shots.iter().enumerate() {
        let x = left + gap + c as u32 * (tw + gap);
        for (row, tile) in [&shot.reference, &shot.device, &shot.diff]
            .into_iter()
            .enumerate()
        {
            img.blit(tile, x, head + gap + row as u32 * (th + gap));
        }
        let s = &shot.summary;
        img.text(&format!("n = {}", s.n), x as i32 + 4, 3, 16, (0, 0, 0))?;
        img.text(
            &format!(
                "max {} LSB, {:.1}% > 1 LSB",
                s.image_max_abs_lsb,
                100.0 * s.image_share_over_1lsb
            ),
            x as i32 + 4,
            22,
            12,
            (60, 60, 60),
        )?;
        for (row, name) in ["ideal cos^n", "device", "|difference|"].iter().enumerate() {
            img.text(
                name,
                x as i32 + 4,
                (head + gap + row as u32 * (th + gap) + 3) as i32,
                12,
                (235, 235, 235),
            )?;
        }
    }
    Ok(img)
}

/// The readable summary.
pub fn summary_text(r: &Render) -> String {
    let mut t = format!(
        "scene {} ({} camera), {}\n\
         difference of the final 8-bit images (ks = {KS}); means over the object's pixels; heat map: sqrt scale, {HEAT_FULL_LSB} LSB = white\n",
        r.scene, r.camera, r.config
    );
    t += &format!(
        "{:>5} {:>7} {:>9} {:>8} {:>9} {:>8} {:>9} {:>9} {:>8} {:>8} {:>7} {:>7}  {}\n",
        "n",
        "pixels",
        "highlight",
        "max LSB",
        "mean LSB",
        ">1 LSB",
        "spec max",
        "cut+vis",
        "dE00 max",
        "dE00 avg",
        "b(n)",
        "cut",
        "worst pixel"
    );
    for s in r.shots.iter().map(|s| &s.summary) {
        let worst = s.worst.as_ref().map_or(String::from("-"), |w| {
            format!(
                "({}, {}) at {:.2} deg: ideal {:.1}, device {:.1} LSB",
                w.x, w.y, w.gamma_deg, w.ideal_lsb, w.device_lsb
            )
        });
        t += &format!(
            "{:>5} {:>7} {:>9} {:>8} {:>9.3} {:>7.2}% {:>9.2} {:>9} {:>8.2} {:>8.4} {:>6.2}° {:>6.2}°  {}\n",
            s.n,
            s.pixels,
            s.highlight_pixels,
            s.image_max_abs_lsb,
            s.image_mean_abs_lsb,
            100.0 * s.image_share_over_1lsb,
            s.spec_max_abs_lsb,
            s.cut_while_visible_pixels,
            s.ciede2000_max,
            s.ciede2000_mean,
            s.fit_end_deg,
            s.cut_deg,
            worst
        );
    }
    t += &format!("time: {:.2} s\n", r.elapsed_s);
    t
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    scene: &'a str,
    camera: Camera,
    config: &'a str,
    ks: f64,
    elapsed_s: f64,
    shots: Vec<&'a Summary>,
}

/// The output directory's files: per exponent `n<N>_reference.png`, `n<N>_device.png`,
/// `n<N>_diff.png`, then `strip.png`, `summary.txt` and `summary.json`.
pub fn files(r: &Render) -> Result<Vec<(String, Vec<u8>)>, RenderError> {
    let mut out = Vec::new();
    let png = |img: &Rgb, what: &str| {
        img.png().map_err(|msg| DrawError {
            what: what.to_string(),
            msg,
        })
    };
    for s in &r.shots {
        let n = s.summary.n;
        out.push((
            format!("n{n}_reference.png"),
            png(&s.reference, "reference")?,
        ));
        out.push((format!("n{n}_device.png"), png(&s.device, "device")?));
        out.push((format!("n{n}_diff.png"), png(&s.diff, "difference")?));
    }
    out.push(("strip.png".into(), png(&strip(r)?, "strip")?));
    out.push(("summary.txt".into(), summary_text(r).into_bytes()));
    let json = SummaryJson {
        scene: &r.scene,
        camera: r.camera,
        config: &r.config,
        ks: KS,
        elapsed_s: r.elapsed_s,
        shots: r.shots.iter().map(|s| &s.summary).collect(),
    };
    let mut j = serde_json::to_vec_pretty(&json).expect("plain data serialises");
    j.push(b'\n');
    out.push(("summary.json".into(), j));
    Ok(out)
}

/// Renders and writes the output directory atomically ([`crate::io::plot::write_dir`]).
pub fn run(d: &Design, opts: &Options, out: &Path) -> Result<Render, RenderError> {
    let r = render(d, opts)?;
    crate::io::plot::write_dir(out, &files(&r)?, "summary.json")?;
    Ok(r)
}
