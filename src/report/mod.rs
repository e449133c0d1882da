//! Output files: JSON summaries, CSV tables and SVG plots, each written atomically.

pub mod html;
pub mod optimize;
pub mod pages;
pub mod results;
pub(crate) mod sensitivity;
pub mod summary;

// The SVG plots live under `low_level`; here by their short path.
pub(crate) use crate::low_level::plot;
