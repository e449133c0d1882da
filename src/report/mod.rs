//! Output files: JSON summaries, CSV tables and SVG plots, each written atomically.

pub mod atomic;
pub mod html;
pub mod manifest;
pub mod optimize;
pub mod outdir;
pub mod pages;
pub mod parquet;
pub mod plot;
pub mod results;
pub mod sensitivity;
pub mod summary;
pub mod table;
