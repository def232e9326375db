//! Runs of a design on samples: `sim` (errors against ideal and algorithm), `verify`
//! (exhaustive and model-agreement checks), `sweep` (width grids, Pareto front, target), and
//! the error accumulator they and the report share (`metrics`).

pub mod metrics;
pub mod sim;
pub mod sweep;
pub mod verify;
