//! Where samples come from: random and hard-case workloads, CSV input files, OBJ meshes.

pub mod obj;
pub mod source;
pub mod workload;
