//! Output to disk: atomic files and folders (`output`), plots (`plot`) and
//! progress bars (`progress`).

pub mod output;
pub mod plot;
pub mod progress;
