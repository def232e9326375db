//! A Wavefront OBJ loader for the scene renders: positions, normals and faces.
//!
//! Read: `v x y z [w]`, `vn x y z`, `vt ...` (checked, then unused), and `f` with corners in
//! any of the forms `v`, `v/vt`, `v//vn`, `v/vt/vn`; indices are 1-based, or negative to
//! count back from the last element defined before the face. A face with more than three
//! corners is split into a fan of triangles (exact for the convex polygons OBJ writers
//! produce). Other statements (`o`, `g`, `s`, `usemtl`, `mtllib`, `l`, ...) and comments
//! are skipped.
//!
//! Normals. Corners without a `vn` get a computed vertex normal: the sum of the (area
//! weighted) normals of the faces around the vertex, with vertices at the same position
//! welded first, so the seams an exporter leaves between texture charts do not show as
//! creases. Face winding is not trusted: the renderer lights both sides.
//!
//! Errors name the line and what is wrong: a malformed number, a face with fewer than three
//! corners, an index of 0 or out of range, a zero-length normal, or a file without faces.

use crate::inputs::vec3::{cross, sub};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What can go wrong reading an OBJ file.
#[derive(Debug, thiserror::Error)]
pub enum ObjError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A malformed statement.
    #[error("line {line}: {msg}")]
    Syntax { line: usize, msg: String },
    /// An index that names no element.
    #[error("line {line}: {what} index {index} is out of range (the file has {count})")]
    Index {
        line: usize,
        what: &'static str,
        index: i64,
        count: usize,
    },
    /// Nothing to draw.
    #[error("the file has no faces")]
    NoFaces,
    /// Any of the above, in a named file.
    #[error("{path}: {source}")]
    File {
        path: PathBuf,
        #[source]
        source: Box<ObjError>,
    },
}

/// One triangle corner: indices into [`Mesh::positions`] and [`Mesh::normals`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Corner {
    pub v: usize,
    pub n: usize,
}

/// A triangle mesh with a normal at every corner.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f64; 3]>,
    /// Unit normals: the file's, then the computed ones.
    pub normals: Vec<[f64; 3]>,
    pub triangles: Vec<[Corner; 3]>,
    /// How many normals were computed (0 when the file gave every corner one).
    pub computed_normals: usize,
}

impl Mesh {
    /// The axis-aligned bounding box `(min, max)`.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

/// Reads and parses an OBJ file.
pub fn load(path: &Path) -> Result<Mesh, ObjError> {
    let text = std::fs::read_to_string(path).map_err(|source| ObjError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text).map_err(|e| ObjError::File {
        path: path.to_path_buf(),
        source: Box::new(e),
    })
}

fn syntax(line: usize, msg: impl Into<String>) -> ObjError {
    ObjError::Syntax {
        line,
        msg: msg.into(),
    }
}

fn numbers<const K: usize>(line: usize, what: &str, args: &[&str]) -> Result<[f64; K], ObjError> {
    if args.len() < K {
        return Err(syntax(
            line,
            format!("`{what}` needs {K} numbers, found {}", args.len()),
        ));
    }
    let mut out = [0.0; K];
    for (o, a) in out.iter_mut().zip(args) {
        *o = a
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| syntax(line, format!("`{a}` is not a finite number in `{what}`")))?;
    }
    Ok(out)
}

/// Resolves a 1-based or negative OBJ index against the `count` elements defined so far.
fn resolve(line: usize, what: &'static str, s: &str, count: usize) -> Result<usize, ObjError> {
    let index: i64 = s
        .parse()
        .map_err(|_| syntax(line, format!("`{s}` is not an integer {what} index")))?;
    let bad = || ObjError::Index {
        line,
        what,
        index,
        count,
    };
    let i = match index {
        0 => return Err(bad()),
        i if i > 0 => (i - 1) as usize,
        i => count
            .checked_sub(i.unsigned_abs() as usize)
            .ok_or_else(bad)?,
    };
    if i >= count {
        return Err(bad());
    }
    Ok(i)
}

/// Parses OBJ text.
pub fn parse(text: &str) -> Result<Mesh, ObjError> {
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut normals: Vec<[f64; 3]> = Vec::new();
    let mut texcoords = 0usize;
    // Corners: position index, optional normal index.
    let mut triangles: Vec<[(usize, Option<usize>); 3]> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let body = raw.split('#').next().unwrap_or("");
        let mut it = body.split_whitespace();
        let Some(tag) = it.next() else { continue };
        let args: Vec<&str> = it.collect();
        match tag {
            "v" => positions.push(numbers::<3>(line, "v", &args)?),
            "vn" => {
                let v = numbers::<3>(line, "vn", &args)?;
                let Some(n) = unit(v) else {
                    return Err(syntax(line, "zero-length normal `vn 0 0 0`"));
                };
                normals.push(n);
            }
            "vt" => {
                numbers::<1>(line, "vt", &args)?;
                texcoords += 1;
            }
            "f" => {
                if args.len() < 3 {
                    return Err(syntax(
                        line,
                        format!("a face needs at least 3 corners, found {}", args.len()),
                    ));
                }
                let mut corners = Vec::with_capacity(args.len());
                for a in &args {
                    let parts: Vec<&str> = a.split('/').collect();
                    if parts.len() > 3 || parts[0].is_empty() {
                        return Err(syntax(
                            line,
                            format!("`{a}` is not a face corner (v, v/vt, v//vn or v/vt/vn)"),
                        ));
                    }
                    let v = resolve(line, "vertex", parts[0], positions.len())?;
                    if let Some(t) = parts.get(1).filter(|t| !t.is_empty()) {
                        resolve(line, "texture coordinate", t, texcoords)?;
                    }
                    let n = match parts.get(2) {
                        Some(s) if !s.is_empty() => {
                            Some(resolve(line, "normal", s, normals.len())?)
                        }
                        Some(_) => {
                            return Err(syntax(line, format!("`{a}` has an empty normal index")));
                        }
                        None => None,
                    };
                    corners.push((v, n));
                }
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if triangles.is_empty() {
        return Err(ObjError::NoFaces);
    }

    // Computed normals, one per welded position, for corners that have none.
    let mut computed_normals = 0;
    let mut computed: HashMap<usize, usize> = HashMap::new();
    if triangles.iter().flatten().any(|c| c.1.is_none()) {
        let mut weld: HashMap<[u64; 3], usize> = HashMap::new();
        let group: Vec<usize> = positions
            .iter()
            .map(|p| {
                let next = weld.len();
                *weld.entry(p.map(f64::to_bits)).or_insert(next)
            })
            .collect();
        // Positions scaled into [-1, 1] first: the face normals' products cannot overflow,
        // and a uniform scale keeps their directions and relative (area) weights.
        let scale = positions
            .iter()
            .flatten()
            .fold(0.0f64, |m, c| m.max(c.abs()));
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let mut acc = vec![[0.0f64; 3]; weld.len()];
        for t in &triangles {
            let [a, b, c] = t.map(|c| positions[c.0].map(|x| x / scale));
            let (e1, e2) = (sub(b, a), sub(c, a));
            let fnrm = cross(e1, e2);
            for c in t {
                let g = &mut acc[group[c.0]];
                for k in 0..3 {
                    g[k] += fnrm[k];
                }
            }
        }
        let base = normals.len();
        for a in &acc {
            // A vertex only on degenerate faces has no direction; any unit vector will do.
            normals.push(unit(*a).unwrap_or([0.0, 0.0, 1.0]));
        }
        computed_normals = acc.len();
        for (v, g) in group.iter().enumerate() {
            computed.insert(v, base + g);
        }
    }
    let triangles = triangles
        .into_iter()
        .map(|t| {
            t.map(|(v, n)| Corner {
                v,
                n: n.unwrap_or_else(|| computed[&v]),
            })
        })
        .collect();
    Ok(Mesh {
        positions,
        normals,
        triangles,
        computed_normals,
    })
}

/// `v / |v|`, computed on `v` divided by its largest component so that the squares neither
/// overflow (components above 1e154) nor underflow (below 1e-154); `None` for a zero or
/// non-finite `v`.
fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let m = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if m == 0.0 || !m.is_finite() {
        return None;
    }
    let s = v.map(|c| c / m);
    let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Some(s.map(|c| c / len))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_with_normals_and_negative_indices() {
        let m = parse(
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 2\nvt 0 0\nf -4/1/1 -3/1/1 -2/1/1 -1/1/1\n",
        )
        .unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.computed_normals, 0);
        assert_eq!(m.normals, vec![[0.0, 0.0, 1.0]]);
        assert_eq!(m.triangles[1].map(|c| c.v), [0, 2, 3]);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap_err();
        assert!(
            matches!(
                e,
                ObjError::Index {
                    line: 3,
                    index: 3,
                    count: 2,
                    ..
                }
            ),
            "{e}"
        );
        let e = parse("v 0 0 x\n").unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("`x`"), "{e}");
        assert!(matches!(parse("v 0 0 0\n"), Err(ObjError::NoFaces)));
        assert!(parse("v 0 0 0\nv 1 0 0\nf 1 2\n").is_err());
        assert!(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").is_err());
        assert!(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2 3\n").is_err());
    }
}
