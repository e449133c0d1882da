//! `instances.parquet`: the instance table (`report::table`) as Apache Parquet, written by
//! streaming, one row group per batch of records, Snappy-compressed, for pandas, polars,
//! pyarrow and DuckDB. Numbers are DOUBLE (nullable: a diverged instance has none), indices
//! INT64, the spacing a UTF-8 string ("none", "positions" or the metres), as in the CSV.

use std::path::Path;
use std::sync::Arc;

use parquet::basic::Compression;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;

use crate::error::{Error, Result};
use crate::report::atomic::Pending;
use crate::report::table::{Cell, InstanceTable, Kind};
use crate::sweep::run::InstanceRecord;

/// Rows per row group when a whole table is written at once.
pub const ROWS_PER_GROUP: usize = 4096;

/// An open `instances.parquet`, under its temporary name until `finish`.
pub struct ParquetWriter {
    writer: SerializedFileWriter<std::fs::File>,
    kinds: Vec<Kind>,
    pending: Pending,
}

fn err(path: &Path) -> impl Fn(parquet::errors::ParquetError) -> Error + '_ {
    move |e| Error::file(path.display(), e)
}

impl ParquetWriter {
    /// Opens the file with the table's schema.
    pub fn create(path: &Path, table: &InstanceTable) -> Result<Self> {
        let columns = table.columns();
        let fields: Vec<String> = columns
            .iter()
            .map(|(name, kind)| match kind {
                Kind::Int => format!("REQUIRED INT64 {name};"),
                Kind::Real => format!("OPTIONAL DOUBLE {name};"),
                Kind::Text => format!("REQUIRED BYTE_ARRAY {name} (UTF8);"),
            })
            .collect();
        let schema = parse_message_type(&format!("message instances {{ {} }}", fields.join(" ")))
            .map_err(err(path))?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .build();
        let (pending, file) = Pending::begin(path)?;
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))
            .map_err(err(&pending.tmp))?;
        Ok(ParquetWriter {
            writer,
            kinds: columns.into_iter().map(|(_, k)| k).collect(),
            pending,
        })
    }

    /// Appends `records` as one row group, column by column.
    pub fn write(&mut self, table: &InstanceTable, records: &[InstanceRecord]) -> Result<()> {
        let path = self.pending.tmp.clone();
        let rows: Vec<Vec<Cell>> = records.iter().map(|r| table.row(r)).collect();
        let mut group = self.writer.next_row_group().map_err(err(&path))?;
        for (c, kind) in self.kinds.iter().enumerate() {
            let mut column = group
                .next_column()
                .map_err(err(&path))?
                .ok_or_else(|| Error::file(path.display(), "fewer columns than the schema"))?;
            let cells = rows.iter().map(|row| &row[c]);
            match kind {
                Kind::Int => {
                    let v: Vec<i64> = cells
                        .map(|cell| match cell {
                            Cell::Int(i) => *i,
                            _ => unreachable!("an Int column holds Int cells"),
                        })
                        .collect();
                    column.typed::<Int64Type>().write_batch(&v, None, None)
                }
                Kind::Real => {
                    let (mut v, mut def) = (vec![], vec![]);
                    for cell in cells {
                        match cell {
                            Cell::Real(Some(x)) => {
                                v.push(*x);
                                def.push(1);
                            }
                            _ => def.push(0),
                        }
                    }
                    column
                        .typed::<DoubleType>()
                        .write_batch(&v, Some(&def), None)
                }
                Kind::Text => {
                    let v: Vec<ByteArray> = cells
                        .map(|cell| match cell {
                            Cell::Text(t) => ByteArray::from(t.as_str()),
                            _ => unreachable!("a Text column holds Text cells"),
                        })
                        .collect();
                    column.typed::<ByteArrayType>().write_batch(&v, None, None)
                }
            }
            .map_err(err(&path))?;
            column.close().map_err(err(&path))?;
        }
        group.close().map_err(err(&path))?;
        Ok(())
    }

    /// Writes the footer and renames the file onto its name.
    pub fn finish(self) -> Result<()> {
        let path = self.pending.tmp.clone();
        self.writer.close().map_err(err(&path))?;
        self.pending.commit()
    }
}

/// The whole table at once, `ROWS_PER_GROUP` rows per row group.
pub fn write_instances_parquet(
    path: &Path,
    plan: &crate::sweep::SweepPlan,
    records: &[InstanceRecord],
) -> Result<()> {
    let table = InstanceTable::new(plan);
    let mut w = ParquetWriter::create(path, &table)?;
    for chunk in records.chunks(ROWS_PER_GROUP) {
        w.write(&table, chunk)?;
    }
    w.finish()
}
