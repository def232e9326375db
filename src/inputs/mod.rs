//! Where samples come from: random and hard-case workloads, CSV input files, OBJ meshes,
//! and the float 3-vector maths they and the study share (`vec3`).

pub mod obj;
pub mod source;
pub mod vec3;
pub mod workload;
