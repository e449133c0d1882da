//! `instances.parquet`: the instance table (`report::table`) as Apache Parquet, for pandas,
//! polars, pyarrow and DuckDB, written and read by streaming. Numbers are DOUBLE (nullable: a
//! diverged instance has none), indices INT64, the spacing a UTF-8 string ("none",
//! "positions" or the metres), as in the CSV. Snappy-compressed.
//!
//! Row groups start at multiples of `ROWS_PER_GROUP` of the instance index, whatever pieces the
//! rows arrive in: a run, its resumed chunks and a merge of its shards write the same bytes.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{Compression, Type as Physical};
use parquet::column::reader::get_typed_column_reader;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::file::reader::{FileReader, RowGroupReader};
use parquet::file::serialized_reader::SerializedFileReader;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;

use crate::error::{Error, Result};
use crate::output::atomic::Pending;
use crate::sweep::table::{InstanceTable, Kind, Rows, Values};

/// Rows per row group, aligned on the instance index.
pub const ROWS_PER_GROUP: u64 = 4096;

fn err(path: &Path) -> impl Fn(parquet::errors::ParquetError) -> Error + '_ {
    move |e| Error::file(path.display(), e)
}

/// An open `instances.parquet` (or a chunk or part of one), under its temporary name until
/// `finish`. Rows must arrive in index order; they are buffered up to the next aligned
/// boundary, so at most one row group is held.
pub struct TableWriter {
    writer: SerializedFileWriter<std::fs::File>,
    kinds: Vec<Kind>,
    pending: Pending,
    buffer: Option<Rows>,
    /// The index the next row must have (None before the first).
    next: Option<i64>,
}

impl TableWriter {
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
        // Statistics per column chunk (readers' predicate pushdown), no page index: the writer
        // holds the index of every page until the footer, which at 10⁶ rods was 18 MB.
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_offset_index_disabled(true)
            .build();
        let (pending, file) = Pending::begin(path)?;
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))
            .map_err(err(&pending.tmp))?;
        Ok(TableWriter {
            writer,
            kinds: columns.into_iter().map(|(_, k)| k).collect(),
            pending,
            buffer: None,
            next: None,
        })
    }

    /// Appends consecutive rows, writing each row group as it fills.
    pub fn append(&mut self, rows: Rows) -> Result<()> {
        let Some(&first) = rows.indices().first() else {
            return Ok(());
        };
        if self.next.is_some_and(|n| n != first) {
            return Err(Error::file(
                self.pending.tmp.display(),
                format!(
                    "rows out of order: instance {first} after {}",
                    self.next.unwrap_or(0) - 1
                ),
            ));
        }
        self.next = Some(first + rows.len() as i64);
        match &mut self.buffer {
            None => self.buffer = Some(rows),
            Some(b) => {
                for (a, c) in b.columns.iter_mut().zip(rows.columns) {
                    a.append(c);
                }
            }
        }
        // Whole row groups up to the last boundary the buffer passes.
        loop {
            let buffer = self.buffer.as_mut().expect("rows buffered");
            let start = buffer.indices()[0] as u64;
            let boundary = (start / ROWS_PER_GROUP + 1) * ROWS_PER_GROUP;
            let full = (boundary - start) as usize;
            if buffer.len() < full {
                return Ok(());
            }
            let front = Rows {
                columns: buffer
                    .columns
                    .iter_mut()
                    .map(|c| c.split_front(full))
                    .collect(),
            };
            if buffer.is_empty() {
                self.buffer = None;
            }
            self.write_group(&front)?;
            if self.buffer.is_none() {
                return Ok(());
            }
        }
    }

    fn write_group(&mut self, rows: &Rows) -> Result<()> {
        let path = self.pending.tmp.clone();
        let mut group = self.writer.next_row_group().map_err(err(&path))?;
        for (values, kind) in rows.columns.iter().zip(&self.kinds) {
            let mut column = group
                .next_column()
                .map_err(err(&path))?
                .ok_or_else(|| Error::file(path.display(), "fewer columns than the schema"))?;
            match (kind, values) {
                (Kind::Int, Values::Int(v)) => {
                    column.typed::<Int64Type>().write_batch(v, None, None)
                }
                (Kind::Real, Values::Real(cells)) => {
                    let v: Vec<f64> = cells.iter().flatten().copied().collect();
                    let def: Vec<i16> = cells.iter().map(|c| c.is_some() as i16).collect();
                    column
                        .typed::<DoubleType>()
                        .write_batch(&v, Some(&def), None)
                }
                (Kind::Text, Values::Text(t)) => {
                    let v: Vec<ByteArray> = t.iter().map(|s| ByteArray::from(s.as_str())).collect();
                    column.typed::<ByteArrayType>().write_batch(&v, None, None)
                }
                _ => unreachable!("a column's values have its kind"),
            }
            .map_err(err(&path))?;
            column.close().map_err(err(&path))?;
        }
        group.close().map_err(err(&path))?;
        Ok(())
    }

    /// Writes the last row group and the footer, and renames the file onto its name.
    pub fn finish(mut self) -> Result<()> {
        if let Some(rest) = self.buffer.take() {
            self.write_group(&rest)?;
        }
        let path = self.pending.tmp.clone();
        self.writer.close().map_err(err(&path))?;
        self.pending.commit()
    }
}

/// A table file open for reading, its schema checked against the sweep's.
pub struct TableReader {
    reader: SerializedFileReader<std::fs::File>,
    kinds: Vec<Kind>,
    pub path: PathBuf,
}

impl TableReader {
    /// Opens `path` and checks that its columns are `table`'s, by name and type.
    pub fn open(path: &Path, table: &InstanceTable) -> Result<Self> {
        let file = std::fs::File::open(path).map_err(|e| Error::file(path.display(), e))?;
        let reader = SerializedFileReader::new(file).map_err(|e| {
            Error::file(path.display(), format!("not a readable Parquet file: {e}"))
        })?;
        let columns = table.columns();
        let schema = reader.metadata().file_metadata().schema_descr();
        let found: Vec<(String, Physical)> = schema
            .columns()
            .iter()
            .map(|c| (c.name().to_string(), c.physical_type()))
            .collect();
        let expected: Vec<(String, Physical)> = columns
            .iter()
            .map(|(n, k)| {
                let t = match k {
                    Kind::Int => Physical::INT64,
                    Kind::Real => Physical::DOUBLE,
                    Kind::Text => Physical::BYTE_ARRAY,
                };
                (n.clone(), t)
            })
            .collect();
        if found != expected {
            let at = found.iter().zip(&expected).position(|(f, e)| f != e);
            let why = match at {
                Some(i) => format!(
                    "column {} is {} ({:?}) where this sweep's instance table has {} ({:?})",
                    i + 1,
                    found[i].0,
                    found[i].1,
                    expected[i].0,
                    expected[i].1
                ),
                None => format!(
                    "it has {} columns, this sweep's instance table {}",
                    found.len(),
                    expected.len()
                ),
            };
            return Err(Error::file(path.display(), format!("refused: {why}")));
        }
        Ok(TableReader {
            reader,
            kinds: columns.into_iter().map(|(_, k)| k).collect(),
            path: path.to_path_buf(),
        })
    }

    pub fn num_rows(&self) -> u64 {
        self.reader.metadata().file_metadata().num_rows().max(0) as u64
    }

    pub fn row_groups(&self) -> usize {
        self.reader.num_row_groups()
    }

    /// Row group `g`: the columns in `wanted` (positions in the table; every other column is
    /// left empty, not decoded).
    pub fn read(&self, g: usize, wanted: Option<&[usize]>) -> Result<Rows> {
        let path = &self.path;
        let group = self.reader.get_row_group(g).map_err(err(path))?;
        let n = group.metadata().num_rows().max(0) as usize;
        let mut columns = Vec::with_capacity(self.kinds.len());
        for (c, kind) in self.kinds.iter().enumerate() {
            if wanted.is_some_and(|w| !w.contains(&c)) {
                columns.push(Values::empty(*kind));
                continue;
            }
            columns.push(read_column(&*group, c, *kind, n).map_err(err(path))?);
        }
        Ok(Rows { columns })
    }
}

/// One column of one row group, `n` rows.
fn read_column(
    group: &dyn RowGroupReader,
    c: usize,
    kind: Kind,
    n: usize,
) -> parquet::errors::Result<Values> {
    let short = || {
        parquet::errors::ParquetError::General(format!("column {c}: fewer rows than the row group"))
    };
    let column = group.get_column_reader(c)?;
    Ok(match kind {
        Kind::Int => {
            let mut v = Vec::with_capacity(n);
            let mut r = get_typed_column_reader::<Int64Type>(column);
            let (rows, _, _) = r.read_records(n, None, None, &mut v)?;
            if rows != n || v.len() != n {
                return Err(short());
            }
            Values::Int(v)
        }
        Kind::Real => {
            let (mut v, mut def) = (Vec::with_capacity(n), Vec::with_capacity(n));
            let mut r = get_typed_column_reader::<DoubleType>(column);
            let (rows, _, _) = r.read_records(n, Some(&mut def), None, &mut v)?;
            if rows != n || def.len() != n {
                return Err(short());
            }
            let mut values = v.into_iter();
            let cells = def
                .iter()
                .map(|&d| if d > 0 { values.next() } else { None })
                .collect();
            Values::Real(cells)
        }
        Kind::Text => {
            let mut v = Vec::with_capacity(n);
            let mut r = get_typed_column_reader::<ByteArrayType>(column);
            let (rows, _, _) = r.read_records(n, None, None, &mut v)?;
            if rows != n || v.len() != n {
                return Err(short());
            }
            let text = v
                .iter()
                .map(|b| b.as_utf8().map(str::to_string))
                .collect::<parquet::errors::Result<Vec<String>>>()?;
            Values::Text(text)
        }
    })
}
