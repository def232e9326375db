//! Flows that chain the other layers for a user's goal: `design` (from a requirement to a
//! verified RTL package: a search with the estimate, judged by the certified bound,
//! confirmed by synthesis, written with its vectors and a co-simulation Makefile). It sits
//! below `rtl` and `study` because it uses them all.

pub mod design;
