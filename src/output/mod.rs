//! Where runs write: files written atomically (never half a file under its final name) and
//! output folders a run owns (locked, cleared of an earlier run's outputs at start), and the
//! JSON form of numbers that may be NaN.

pub mod atomic;
pub(crate) mod json;
pub mod outdir;
