//! Output files: JSON summaries, CSV tables and SVG plots, each written atomically.

pub mod html;
pub mod optimize;
pub mod pages;
pub mod plot;
pub mod results;
pub mod sensitivity;
pub mod summary;
