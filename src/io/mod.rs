//! Output to disk: atomic files and folders (`output`), plots (`plot`) and
//! progress bars (`progress`); and the clean stop on Ctrl-C (`interrupt`).

pub mod interrupt;
pub mod output;
pub mod plot;
pub mod progress;
