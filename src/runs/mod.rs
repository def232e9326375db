//! Runs of a design on samples: `certify` (the proven error bound over every input), `sim` (errors against ideal and algorithm), `verify`
//! (exhaustive and model-agreement checks), `sweep` (width grids, Pareto front, target), and
//! the error accumulator they and the report share (`metrics`), and the thread pool of the
//! whole-design runs (`pool`).

pub mod certify;
pub mod metrics;
pub mod pool;
pub mod sim;
pub mod sweep;
pub mod verify;
