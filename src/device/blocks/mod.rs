//! The hardware blocks, one file each, named as in the block diagram and in `rtl_model/`:
//! each holds the block's arithmetic (written once, used by every model) and its cost.
//!
//! The paper unit: dot_product, reflect, angle_unit or cosine_unit, coeff_rom, horner,
//! clamp. The explog unit: dot_product, reflect, log2_unit, mul_n, exp2_unit (the last
//! two tables are each a seg_table, evaluated with horner's step), clamp.

pub mod angle_unit;
pub mod clamp;
pub mod coeff_rom;
pub mod cosine_unit;
pub mod dot_product;
pub mod exp2_unit;
pub mod horner;
pub mod log2_unit;
pub mod mul_n;
pub mod reflect;
pub mod seg_table;
