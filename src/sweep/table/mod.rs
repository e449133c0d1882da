//! The sweep's data: one row per instance (what was drawn, what it reported), its columns,
//! its Parquet file, the manifest that names a shard's file, the sources analyses read rows
//! from, and the merge of shards' files into one run's.

pub mod columns;
pub mod manifest;
pub(crate) mod merge;
pub mod parquet;
pub mod record;
pub mod source;

pub use columns::{Column, InstanceTable, Kind, Rows, Values};
pub use record::InstanceRecord;
