//! Host-side analysis in f64: fits, statistics and the spacing study.

pub mod fit;
pub mod spacing;
pub mod stats;
