//! Parquet tables, written atomically: a table goes to a temporary file that is renamed into
//! place only once complete, so an interrupted run never leaves a partial file.

use crate::error::{Error, Result};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use std::path::Path;
use std::sync::Arc;

/// Writes named f64 columns (units in the names) as one Parquet table.
pub fn write_f64_table(path: &Path, columns: &[(String, Vec<f64>)]) -> Result<()> {
    let fields: Vec<Field> = columns
        .iter()
        .map(|(name, _)| Field::new(name, DataType::Float64, false))
        .collect();
    let arrays: Vec<ArrayRef> = columns
        .iter()
        .map(|(_, values)| Arc::new(Float64Array::from(values.clone())) as ArrayRef)
        .collect();
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)
        .map_err(|e| Error::output(path, e))?;
    write_batch(path, &batch)
}

/// Writes one record batch atomically.
pub fn write_batch(path: &Path, batch: &RecordBatch) -> Result<()> {
    crate::output::atomic::write_with(path, |file| {
        let mut writer =
            ArrowWriter::try_new(file, batch.schema(), None).map_err(|e| e.to_string())?;
        writer.write(batch).map_err(|e| e.to_string())?;
        writer.close().map(|_| ()).map_err(|e| e.to_string())
    })
}

/// Reads the f64 column `name` of a table [`write_f64_table`] wrote.
pub fn read_f64_column(path: &Path, name: &str) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for batch in read_batches(path)? {
        out.extend(f64_values(path, &batch, name)?);
    }
    Ok(out)
}

/// Reads every column of a table [`write_f64_table`] wrote, in its order.
pub fn read_f64_table(path: &Path) -> Result<Vec<(String, Vec<f64>)>> {
    let batches = read_batches(path)?;
    let Some(first) = batches.first() else {
        return Ok(Vec::new());
    };
    let names: Vec<String> = first.schema().fields().iter().map(|f| f.name().clone()).collect();
    names
        .into_iter()
        .map(|name| {
            let mut values = Vec::new();
            for batch in &batches {
                values.extend(f64_values(path, batch, &name)?);
            }
            Ok((name, values))
        })
        .collect()
}

fn read_batches(path: &Path) -> Result<Vec<RecordBatch>> {
    let file = std::fs::File::open(path).map_err(|e| Error::output(path, e))?;
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.build())
        .map_err(|e| Error::output(path, e))?;
    reader
        .map(|batch| batch.map_err(|e| Error::output(path, e)))
        .collect()
}

fn f64_values<'b>(path: &Path, batch: &'b RecordBatch, name: &str) -> Result<&'b [f64]> {
    batch
        .column_by_name(name)
        .and_then(|c| c.as_any().downcast_ref::<Float64Array>())
        .map(|c| c.values().as_ref())
        .ok_or_else(|| Error::output(path, format!("no f64 column `{name}`")))
}
