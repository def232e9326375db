//! The hardware blocks, one file each, named as in the block diagram and in `rtl_model/`:
//! each holds the block's arithmetic (written once, used by every model) and its cost.

pub mod angle_unit;
pub mod clamp;
pub mod coeff_rom;
pub mod cosine_unit;
pub mod dot_product;
pub mod horner;
pub mod reflect;
