//! The cases table of a sweep, `results/<sweep>/cases.parquet`: one row per case with its axis
//! values, its metrics ([`CaseMetrics`], same names) and how it ended. The column layout is
//! documented in `docs/sweeps.md`.

use crate::error::{Error, Result};
use crate::output::parquet::write_batch;
use crate::records::{CaseMetrics, CaseRow, CaseStatus};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use toml::{Table, Value};

/// Field metadata key that marks an axis column and records the TOML kind of its values
/// (`integer`, `float`, `string`, `boolean`, `table`: [`Value::type_str`]), so that reading gives back the same values.
pub const AXIS_KIND: &str = "bladesail.axis";

/// How one [`CaseMetrics`] field is read and written.
enum Metric {
    F64(fn(&CaseMetrics) -> f64, fn(&mut CaseMetrics, f64)),
    U32(fn(&CaseMetrics) -> u32, fn(&mut CaseMetrics, u32)),
    Bool(fn(&CaseMetrics) -> bool, fn(&mut CaseMetrics, bool)),
}

macro_rules! metric {
    ($kind:ident, $field:ident) => {
        (
            stringify!($field),
            Metric::$kind(|m| m.$field, |m, v| m.$field = v),
        )
    };
}

/// The metric columns, in the struct's field order (a test checks that none is missing).
const METRICS: [(&str, Metric); 12] = [
    metric!(F64, tip_down_pct_r),
    metric!(F64, tip_down_time_s),
    metric!(F64, tip_up_pct_r),
    metric!(F64, tip_up_time_s),
    metric!(F64, flap_angle_max_deg),
    metric!(F64, flap_angle_min_deg),
    metric!(F64, lag_angle_max_deg),
    metric!(F64, flap_link_force_max_n),
    metric!(U32, stop_impacts),
    metric!(F64, stop_penetration_max_m),
    metric!(Bool, tunnel_strike),
    metric!(U32, worst_blade),
];

/// Writes the cases table atomically, one row per case sorted by index: `case_index`,
/// `case_id`, one column per axis key (named by the key), the metric columns, `lanes`,
/// `status` (`ok`/`failed`) and `failure_reason` (empty when ok). Every row must have the same
/// axis keys, each with one kind of value.
pub fn write_cases(path: &Path, rows: &[CaseRow]) -> Result<()> {
    let mut rows: Vec<&CaseRow> = rows.iter().collect();
    rows.sort_by_key(|r| r.index);

    let mut columns: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("case_index", DataType::UInt64, false),
            Arc::new(UInt64Array::from_iter_values(
                rows.iter().map(|r| r.index as u64),
            )),
        ),
        (
            Field::new("case_id", DataType::Utf8, false),
            Arc::new(StringArray::from_iter_values(rows.iter().map(|r| &r.id))),
        ),
    ];

    let keys: Vec<&str> = rows.first().map_or(Vec::new(), |r| {
        r.axis_values.iter().map(|(k, _)| k.as_str()).collect()
    });
    for row in &rows {
        if row.axis_values.len() != keys.len()
            || row
                .axis_values
                .iter()
                .zip(&keys)
                .any(|((k, _), key)| k != key)
        {
            return Err(Error::output(
                path,
                format!(
                    "case {} has other axis keys than case {}",
                    row.id, rows[0].id
                ),
            ));
        }
    }
    for (k, key) in keys.iter().enumerate() {
        let values: Vec<&Value> = rows.iter().map(|r| &r.axis_values[k].1).collect();
        columns.push(axis_column(path, key, &values)?);
    }

    for (name, metric) in &METRICS {
        let array: ArrayRef = match metric {
            Metric::F64(get, _) => Arc::new(Float64Array::from_iter_values(
                rows.iter().map(|r| get(&r.metrics)),
            )),
            Metric::U32(get, _) => Arc::new(UInt32Array::from_iter_values(
                rows.iter().map(|r| get(&r.metrics)),
            )),
            Metric::Bool(get, _) => Arc::new(BooleanArray::from_iter(
                rows.iter().map(|r| Some(get(&r.metrics))),
            )),
        };
        let field = Field::new(*name, array.data_type().clone(), false);
        columns.push((field, array));
    }

    columns.push((
        Field::new("lanes", DataType::UInt32, false),
        Arc::new(UInt32Array::from_iter_values(rows.iter().map(|r| r.lanes))),
    ));
    let (status, reason): (Vec<&str>, Vec<&str>) = rows
        .iter()
        .map(|r| match &r.status {
            CaseStatus::Ok => ("ok", ""),
            CaseStatus::Failed(reason) => ("failed", reason.as_str()),
        })
        .unzip();
    columns.push((
        Field::new("status", DataType::Utf8, false),
        Arc::new(StringArray::from(status)),
    ));
    columns.push((
        Field::new("failure_reason", DataType::Utf8, false),
        Arc::new(StringArray::from(reason)),
    ));

    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = columns.into_iter().unzip();
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)
        .map_err(|e| Error::output(path, e))?;
    write_batch(path, &batch)
}

/// The column of one axis key: numbers as Float64 (integers promoted), strings as Utf8, booleans
/// as Boolean, tables as Utf8 JSON text.
pub(crate) fn axis_column(path: &Path, key: &str, values: &[&Value]) -> Result<(Field, ArrayRef)> {
    let kind = values.first().map_or("float", |v| v.type_str());
    let mismatch = |v: &Value| {
        Error::output(
            path,
            format!(
                "axis `{key}` mixes {kind} and {} values (got {v})",
                v.type_str()
            ),
        )
    };
    let array: ArrayRef = match kind {
        "integer" | "float" => {
            let numbers = values
                .iter()
                .map(|v| match (kind, v) {
                    ("integer", Value::Integer(i)) => Ok(*i as f64),
                    ("float", Value::Float(x)) => Ok(*x),
                    _ => Err(mismatch(v)),
                })
                .collect::<Result<Vec<f64>>>()?;
            Arc::new(Float64Array::from(numbers))
        }
        "string" => {
            let texts = values
                .iter()
                .map(|v| v.as_str().ok_or_else(|| mismatch(v)))
                .collect::<Result<Vec<&str>>>()?;
            Arc::new(StringArray::from(texts))
        }
        "boolean" => {
            let flags = values
                .iter()
                .map(|v| v.as_bool().ok_or_else(|| mismatch(v)))
                .collect::<Result<Vec<bool>>>()?;
            Arc::new(BooleanArray::from(flags))
        }
        "table" => {
            let texts = values
                .iter()
                .map(|v| match v {
                    Value::Table(t) => serde_json::to_string(t).map_err(|e| Error::output(path, e)),
                    _ => Err(mismatch(v)),
                })
                .collect::<Result<Vec<String>>>()?;
            Arc::new(StringArray::from(texts))
        }
        other => {
            return Err(Error::output(
                path,
                format!("axis `{key}`: {other} values cannot be stored"),
            ))
        }
    };
    let field = Field::new(key, array.data_type().clone(), false)
        .with_metadata(HashMap::from([(AXIS_KIND.to_string(), kind.to_string())]));
    Ok((field, array))
}

/// Reads a table written by [`write_cases`] back into rows (in file order, which is index order).
pub fn read_cases(path: &Path) -> Result<Vec<CaseRow>> {
    let file = std::fs::File::open(path).map_err(|e| Error::output(path, e))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.build())
        .map_err(|e| Error::output(path, e))?;
    let mut rows = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| Error::output(path, e))?;
        read_batch(path, &batch, &mut rows)?;
    }
    Ok(rows)
}

fn read_batch(path: &Path, batch: &RecordBatch, rows: &mut Vec<CaseRow>) -> Result<()> {
    let bad = |message: String| Error::output(path, message);
    let column = |name: &str| {
        batch
            .column_by_name(name)
            .ok_or_else(|| bad(format!("no column `{name}`: not a bladesail cases table")))
    };
    let wrong_type = |name: &str| bad(format!("column `{name}` has an unexpected type"));
    let u64_column = |name: &str| {
        column(name)?
            .as_primitive_opt::<UInt64Type>()
            .ok_or_else(|| wrong_type(name))
    };
    let u32_column = |name: &str| {
        column(name)?
            .as_primitive_opt::<UInt32Type>()
            .ok_or_else(|| wrong_type(name))
    };
    let f64_column = |name: &str| {
        column(name)?
            .as_primitive_opt::<Float64Type>()
            .ok_or_else(|| wrong_type(name))
    };
    let bool_column = |name: &str| {
        column(name)?
            .as_boolean_opt()
            .ok_or_else(|| wrong_type(name))
    };
    let str_column = |name: &str| {
        column(name)?
            .as_string_opt::<i32>()
            .ok_or_else(|| wrong_type(name))
    };

    let index = u64_column("case_index")?;
    let id = str_column("case_id")?;
    let lanes = u32_column("lanes")?;
    let status = str_column("status")?;
    let reason = str_column("failure_reason")?;
    let schema = batch.schema();
    let axes: Vec<(&str, &str)> = schema
        .fields()
        .iter()
        .filter_map(|f| {
            f.metadata()
                .get(AXIS_KIND)
                .map(|kind| (f.name().as_str(), kind.as_str()))
        })
        .collect();

    // A null reads as NaN in a float metric (the value of a failed case) and is an error
    // anywhere else, rather than the 0 arrow keeps under it.
    let null_in = |name: &str, r: usize| -> Result<()> {
        if column(name)?.is_null(r) {
            Err(bad(format!("column `{name}`, row {r}: null")))
        } else {
            Ok(())
        }
    };
    for r in 0..batch.num_rows() {
        for name in ["case_index", "case_id", "lanes", "status"] {
            null_in(name, r)?;
        }
        for (key, _) in &axes {
            null_in(key, r)?;
        }
        let mut axis_values = Vec::with_capacity(axes.len());
        for (key, kind) in &axes {
            let value = match *kind {
                "integer" => Value::Integer(f64_column(key)?.value(r) as i64),
                "float" => Value::Float(f64_column(key)?.value(r)),
                "string" => Value::String(str_column(key)?.value(r).to_string()),
                "boolean" => Value::Boolean(bool_column(key)?.value(r)),
                "table" => Value::Table(
                    serde_json::from_str::<Table>(str_column(key)?.value(r))
                        .map_err(|e| bad(format!("column `{key}`, row {r}: {e}")))?,
                ),
                other => return Err(bad(format!("column `{key}`: unknown axis kind `{other}`"))),
            };
            axis_values.push((key.to_string(), value));
        }
        let mut metrics = CaseMetrics::default();
        for (name, metric) in &METRICS {
            match metric {
                Metric::F64(_, set) => {
                    let values = f64_column(name)?;
                    set(
                        &mut metrics,
                        if values.is_null(r) {
                            f64::NAN
                        } else {
                            values.value(r)
                        },
                    )
                }
                Metric::U32(_, set) => {
                    null_in(name, r)?;
                    set(&mut metrics, u32_column(name)?.value(r))
                }
                Metric::Bool(_, set) => {
                    null_in(name, r)?;
                    set(&mut metrics, bool_column(name)?.value(r))
                }
            }
        }
        let status = match status.value(r) {
            "ok" => CaseStatus::Ok,
            "failed" => CaseStatus::Failed(reason.value(r).to_string()),
            other => return Err(bad(format!("row {r}: unknown status `{other}`"))),
        };
        rows.push(CaseRow {
            index: index.value(r) as usize,
            id: id.value(r).to_string(),
            axis_values,
            metrics,
            status,
            lanes: lanes.value(r),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every CaseMetrics field has a column of the same name, in field order.
    #[test]
    fn metric_columns_cover_case_metrics() {
        let json = serde_json::to_value(CaseMetrics::default()).unwrap();
        let mut fields: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut columns: Vec<&str> = METRICS.iter().map(|(n, _)| *n).collect();
        fields.sort_unstable();
        columns.sort_unstable();
        assert_eq!(fields, columns);
    }
}
