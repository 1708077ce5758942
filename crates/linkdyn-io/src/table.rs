//! Tables of named columns (numbers or text, with missing cells) and their files: CSV and
//! Parquet. A sweep's result table and a run's time series as Parquet are written here.
//!
//! CSV numbers are written with the shortest representation that reads back to the same
//! f64 (ryu; whole numbers below 1e15 as integers), so a CSV round trip is bit for bit;
//! a missing cell is empty. Parquet columns
//! are OPTIONAL DOUBLE or OPTIONAL BYTE_ARRAY (UTF8), Snappy-compressed, one row group.

use crate::IoError;
use linkdyn::output::TimeSeries;
use parquet::basic::{Compression, ConvertedType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::path::Path;
use std::sync::Arc;

/// The cells of one column.
#[derive(Clone, Debug, PartialEq)]
pub enum Cells {
    /// Numbers (f64), `None` where missing.
    Number(Vec<Option<f64>>),
    /// Text, `None` where missing.
    Text(Vec<Option<String>>),
}

impl Cells {
    fn len(&self) -> usize {
        match self {
            Cells::Number(v) => v.len(),
            Cells::Text(v) => v.len(),
        }
    }
}

/// A named column.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub cells: Cells,
}

/// Columns of equal length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<Column>,
}

impl Table {
    /// Number of rows (0 without columns).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.cells.len())
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// A run's time series as a table (every column of `timeseries.csv`).
    pub fn of_series(series: &TimeSeries) -> Table {
        Table {
            columns: series
                .columns()
                .into_iter()
                .map(|c| Column {
                    name: c.name.to_string(),
                    cells: Cells::Number(c.values.iter().map(|v| Some(*v)).collect()),
                })
                .collect(),
        }
    }
}

fn file_error(path: &Path, e: impl std::fmt::Display) -> IoError {
    IoError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Write `table` as CSV: a header of the column names, then one line per row.
pub fn write_table_csv(path: &Path, table: &Table) -> Result<(), IoError> {
    let err = |e: csv::Error| file_error(path, e);
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    w.write_record(table.columns.iter().map(|c| c.name.as_str()))
        .map_err(err)?;
    let mut buffer = ryu::Buffer::new();
    let mut record: Vec<String> = Vec::with_capacity(table.columns.len());
    for row in 0..table.rows() {
        record.clear();
        for c in &table.columns {
            record.push(match &c.cells {
                Cells::Number(v) => v[row].map_or(String::new(), |x| {
                    if x.fract() == 0.0 && x.abs() < 1e15 {
                        // Whole numbers (run indices, counts) as integers: same value.
                        format!("{}", x as i64)
                    } else if x.is_finite() {
                        buffer.format_finite(x).to_string()
                    } else {
                        x.to_string()
                    }
                }),
                Cells::Text(v) => v[row].clone().unwrap_or_default(),
            });
        }
        w.write_record(&record).map_err(err)?;
    }
    w.flush().map_err(|e| file_error(path, e))
}

/// Write `table` as Parquet.
pub fn write_table_parquet(path: &Path, table: &Table) -> Result<(), IoError> {
    let err = |e: parquet::errors::ParquetError| file_error(path, e);
    let fields = table
        .columns
        .iter()
        .map(|c| {
            let builder = match c.cells {
                Cells::Number(_) => Type::primitive_type_builder(&c.name, PhysicalType::DOUBLE),
                Cells::Text(_) => Type::primitive_type_builder(&c.name, PhysicalType::BYTE_ARRAY)
                    .with_converted_type(ConvertedType::UTF8),
            };
            builder
                .with_repetition(Repetition::OPTIONAL)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    let schema = Type::group_type_builder("linkdyn")
        .with_fields(fields)
        .build()
        .map_err(err)?;
    let file = std::fs::File::create(path).map_err(|e| file_error(path, e))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .build();
    let mut writer =
        SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props)).map_err(err)?;
    let mut group = writer.next_row_group().map_err(err)?;
    for c in &table.columns {
        let mut column = group
            .next_column()
            .map_err(err)?
            .expect("one writer per schema column");
        match &c.cells {
            Cells::Number(v) => {
                let values: Vec<f64> = v.iter().flatten().copied().collect();
                let levels: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                column
                    .typed::<DoubleType>()
                    .write_batch(&values, Some(&levels), None)
                    .map_err(err)?;
            }
            Cells::Text(v) => {
                let values: Vec<ByteArray> = v
                    .iter()
                    .flatten()
                    .map(|s| ByteArray::from(s.as_str()))
                    .collect();
                let levels: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                column
                    .typed::<ByteArrayType>()
                    .write_batch(&values, Some(&levels), None)
                    .map_err(err)?;
            }
        }
        column.close().map_err(err)?;
    }
    group.close().map_err(err)?;
    writer.close().map_err(err)?;
    Ok(())
}

/// Read a table written by [`write_table_parquet`] (for tests and merges).
pub fn read_table_parquet(path: &Path) -> Result<Table, IoError> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let err = |e: parquet::errors::ParquetError| file_error(path, e);
    let file = std::fs::File::open(path).map_err(|e| file_error(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(err)?;
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let mut columns: Vec<Column> = schema
        .columns()
        .iter()
        .map(|c| Column {
            name: c.name().to_string(),
            cells: if c.physical_type() == PhysicalType::DOUBLE {
                Cells::Number(Vec::new())
            } else {
                Cells::Text(Vec::new())
            },
        })
        .collect();
    for row in reader.get_row_iter(None).map_err(err)? {
        let row = row.map_err(err)?;
        for (k, (_, field)) in row.get_column_iter().enumerate() {
            match (&mut columns[k].cells, field) {
                (Cells::Number(v), Field::Double(x)) => v.push(Some(*x)),
                (Cells::Number(v), _) => v.push(None),
                (Cells::Text(v), Field::Str(s)) => v.push(Some(s.clone())),
                (Cells::Text(v), _) => v.push(None),
            }
        }
    }
    Ok(Table { columns })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        Table {
            columns: vec![
                Column {
                    name: "run".into(),
                    cells: Cells::Number(vec![Some(0.0), Some(1.0), Some(2.0)]),
                },
                Column {
                    name: "joint.clearance".into(),
                    cells: Cells::Number(vec![Some(1e-4), None, Some(0.1 + 0.2)]),
                },
                Column {
                    name: "status".into(),
                    cells: Cells::Text(vec![Some("ok".into()), Some("error".into()), None]),
                },
            ],
        }
    }

    /// Parquet and CSV round trips keep every value bit for bit, and missing cells.
    #[test]
    fn tables_round_trip_through_parquet_and_csv() {
        let dir = std::env::temp_dir().join(format!("linkdyn-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = sample();
        let p = dir.join("t.parquet");
        write_table_parquet(&p, &t).unwrap();
        assert_eq!(read_table_parquet(&p).unwrap(), t);
        let c = dir.join("t.csv");
        write_table_csv(&c, &t).unwrap();
        let text = std::fs::read_to_string(&c).unwrap();
        assert_eq!(
            text,
            "run,joint.clearance,status\n0,0.0001,ok\n1,,error\n2,0.30000000000000004,\n"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
