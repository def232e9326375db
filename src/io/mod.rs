//! Output to disk: atomic files and folders (`output`), and plots (`plot`).

pub mod output;
pub mod plot;
