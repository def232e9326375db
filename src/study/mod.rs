//! The study around the device: other methods of computing `cos^n` (`methods`), the
//! speed-against-error report (`report`) and renders of scenes (`render`).

pub mod methods;
pub mod render;
pub mod report;
