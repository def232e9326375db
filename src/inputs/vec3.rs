//! Float 3-vector maths for the inputs and the study (workloads, OBJ meshes, renders, the
//! report's sample sets): vectors are plain `[f64; 3]`. Each operation is written in one
//! order of operations, so that every caller rounds alike and the generated samples stay
//! bit for bit what they were. (The device's fixed-point dot product is a hardware block,
//! `device::blocks::dot_product`, and is not this.)

/// A float 3-vector.
pub type Vec3 = [f64; 3];

/// `a . b`, summed left to right.
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale(a: Vec3, k: f64) -> Vec3 {
    a.map(|c| c * k)
}

pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a / |a|`, as `a` times the reciprocal of its length (a zero vector gives NaNs).
pub fn normalize(a: Vec3) -> Vec3 {
    scale(a, 1.0 / dot(a, a).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basics() {
        let (x, y) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(cross(x, y), [0.0, 0.0, 1.0]);
        assert_eq!(dot(add(x, y), sub(x, y)), 0.0);
        assert_eq!(normalize([3.0, 0.0, 4.0]), scale([3.0, 0.0, 4.0], 0.2));
    }
}
