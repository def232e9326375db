//! The models of a design: ideal `cos^n` and the float algorithm (`ideal`), the float golden
//! model that rounds where the device does (`golden`, independent on purpose), the
//! cycle-accurate port-level model (`cycle`) and the fast bit-true and cycle-accurate
//! evaluators (`fast`), and the traffic they are driven with (`traffic`: the pattern, the
//! check of the outputs, the fast models' driver).

pub mod cycle;
pub mod estimate;
pub mod fast;
pub mod golden;
pub mod ideal;
pub mod traffic;
