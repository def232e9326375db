//! The G-buffer: per-pixel geometry (`N`, `L`, `V` in view space) of the procedural sphere
//! or of a triangle mesh rasterised with a z-buffer and interpolated normals, under the
//! orthographic or perspective camera.

use super::{Camera, EYE_DIST, Options, Up};
use crate::device::config::FrontEnd;
use crate::inputs::obj::Mesh;
use crate::inputs::vec3::{self, add, cross, dot, scale, sub};
use crate::inputs::workload::{Sample, sphere_light};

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
