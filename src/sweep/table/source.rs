//! Where the analysis reads the instance table from: records in memory (a stopping round,
//! `reproduce`) or `instances.parquet` on disk (a sweep, a merge), the same way: in index
//! order, a run of rows at a time, only the columns asked for. Memory holds one run of rows.

use std::path::Path;

use crate::error::Result;
use crate::sweep::table::parquet::TableReader;
use crate::sweep::table::InstanceRecord;
use crate::sweep::table::{InstanceTable, Rows};
use crate::sweep::SweepPlan;

/// Rows per run when the records are in memory.
const RUN: usize = 4096;

/// The instance table, read in runs of rows.
pub trait TableSource {
    fn table(&self) -> &InstanceTable<'_>;

    /// Calls `visit` with each run of consecutive rows in index order, holding the index and
    /// group columns and those in `wanted` (the others empty).
    fn scan(&self, wanted: &[usize], visit: &mut dyn FnMut(&Rows) -> Result<()>) -> Result<()>;
}

/// Records in memory.
pub struct RecordSource<'a> {
    table: InstanceTable<'a>,
    records: &'a [InstanceRecord],
}

impl<'a> RecordSource<'a> {
    pub fn new(plan: &'a SweepPlan, records: &'a [InstanceRecord]) -> Self {
        RecordSource {
            table: InstanceTable::new(plan),
            records,
        }
    }
}

impl TableSource for RecordSource<'_> {
    fn table(&self) -> &InstanceTable<'_> {
        &self.table
    }

    fn scan(&self, wanted: &[usize], visit: &mut dyn FnMut(&Rows) -> Result<()>) -> Result<()> {
        for chunk in self.records.chunks(RUN) {
            visit(&self.table.rows_of(chunk, Some(wanted)))?;
        }
        Ok(())
    }
}

/// A table file, a row group at a time.
pub struct FileSource<'a> {
    table: InstanceTable<'a>,
    reader: TableReader,
}

impl<'a> FileSource<'a> {
    /// Opens `path`, its schema checked against `plan`'s table.
    pub fn open(plan: &'a SweepPlan, path: &Path) -> Result<Self> {
        let table = InstanceTable::new(plan);
        let reader = TableReader::open(path, &table)?;
        Ok(FileSource { table, reader })
    }

    pub fn reader(&self) -> &TableReader {
        &self.reader
    }
}

impl TableSource for FileSource<'_> {
    fn table(&self) -> &InstanceTable<'_> {
        &self.table
    }

    fn scan(&self, wanted: &[usize], visit: &mut dyn FnMut(&Rows) -> Result<()>) -> Result<()> {
        let mut columns = vec![0, 1];
        columns.extend_from_slice(wanted);
        for g in 0..self.reader.row_groups() {
            visit(&self.reader.read(g, Some(&columns))?)?;
        }
        Ok(())
    }
}

/// Every record of the table, read back (for an analysis bounded by its design, such as the
/// Sobol' indices of a sensitivity sweep).
pub fn read_records(source: &dyn TableSource) -> Result<Vec<InstanceRecord>> {
    let mut records = vec![];
    let all: Vec<usize> = (0..source.table().columns().len()).collect();
    source.scan(&all, &mut |rows| {
        records.extend((0..rows.len()).map(|i| source.table().record(rows, i)));
        Ok(())
    })?;
    Ok(records)
}
