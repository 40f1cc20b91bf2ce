//! The cases table (`cases.parquet`), the manifest and resuming: bit-identical round trips, a
//! file that plain Parquet readers open, and refusing to resume another sweep's results.

use bladesail::input::sweep::Sweep;
use bladesail::output::cases::{read_cases, write_cases};
use bladesail::output::manifest::{
    finished_cases, read_manifest, write_manifest, Manifest, CASES_FILE, MANIFEST_FILE,
};
use bladesail::records::{CaseMetrics, CaseStatus, SweepRunner};
use bladesail::CaseRow;
use bladesail::Error;
use parquet::basic::Type as PhysicalType;
use parquet::file::reader::{FileReader, SerializedFileReader};
use std::path::PathBuf;
use toml::Value;

const SECTIONS: &[&str] = &[
    "rotor",
    "manoeuvre",
    "environment",
    "ship_motion",
    "actuation",
];

const SWEEP: &str = r#"[base]
rotor = "rotors/iatr.toml"
[base.environment]
wind_kn = 40.0
[axes]
"environment.wind_kn" = [35, 45]
"environment.gust_factor" = [1.0, 0.30000000000000004, 1e-300]
"manoeuvre.phase" = ["engage", "disengage"]
"actuation.enabled" = [true, false]
"ship_motion" = [{ roll_deg = 2.5, period_s = 8.0, note = "sea 4", harmonics = [1, 2.25], phase_rad = 2.2250738585072014e-308, heave_m = 0.30000000000000004 }]
"#;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-cases-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sweep_in(dir: &std::path::Path, text: &str) -> Sweep {
    let path = dir.join("sweep.toml");
    std::fs::write(&path, text).unwrap();
    Sweep::load(&path, SECTIONS).unwrap()
}

/// One row per case, with metrics that exercise awkward floats; every 5th case failed.
fn rows_of(sweep: &Sweep) -> Vec<CaseRow> {
    sweep
        .cases()
        .into_iter()
        .map(|case| {
            let i = case.index as f64;
            let failed = case.index % 5 == 4;
            let metrics = CaseMetrics {
                tip_down_pct_r: -0.1 * i - 1.0 / 3.0,
                tip_down_time_s: 1e-310 * (i + 1.0),
                tip_up_pct_r: std::f64::consts::PI * i,
                tip_up_time_s: -0.0,
                flap_angle_max_deg: f64::MAX / (i + 1.0),
                flap_angle_min_deg: -f64::MIN_POSITIVE,
                lag_angle_max_deg: 0.1 + 0.2,
                flap_link_force_max_n: 12_345.678_9 * i,
                stop_impacts: case.index as u32 * 7,
                stop_penetration_max_m: 2.0_f64.powi(-40) * i,
                tunnel_strike: case.index % 3 == 0,
                worst_blade: case.index as u32 % 4,
            };
            CaseRow {
                index: case.index,
                id: case.id,
                axis_values: case.axis_values,
                metrics,
                status: if failed {
                    CaseStatus::Failed(format!("Newton failed at t = {i} s, lane {}", i * 4.0))
                } else {
                    CaseStatus::Ok
                },
                lanes: 4,
            }
        })
        .collect()
}

#[test]
fn rows_round_trip_bit_identically() {
    let dir = folder("round-trip");
    let sweep = sweep_in(&dir, SWEEP);
    let rows = rows_of(&sweep);
    assert_eq!(rows.len(), 24);
    let path = dir.join(CASES_FILE);
    // Rows come in any order (batches finish out of order); the table is sorted by index.
    let mut shuffled = rows.clone();
    shuffled.reverse();
    shuffled.swap(3, 17);
    write_cases(&path, &shuffled).unwrap();
    let back = read_cases(&path).unwrap();
    assert_eq!(back, rows);
    for (a, b) in back.iter().zip(&rows) {
        let bits = |m: &CaseMetrics| {
            [
                m.tip_down_pct_r,
                m.tip_down_time_s,
                m.tip_up_pct_r,
                m.tip_up_time_s,
                m.flap_angle_max_deg,
                m.flap_angle_min_deg,
                m.lag_angle_max_deg,
                m.flap_link_force_max_n,
                m.stop_penetration_max_m,
            ]
            .map(f64::to_bits)
        };
        assert_eq!(bits(&a.metrics), bits(&b.metrics), "{}", a.id);
    }
    // -0.0 == 0.0 would hide a lost sign: the bits above keep it.
    assert_eq!(
        back[0].metrics.tip_up_time_s.to_bits(),
        (-0.0_f64).to_bits()
    );
    assert!(matches!(&back[4].status, CaseStatus::Failed(r) if r.starts_with("Newton failed")));
    // Axis values keep their TOML kinds, the table value its floats to the bit.
    assert_eq!(back[0].axis_values[0].1, Value::Integer(35));
    assert_eq!(back[4].axis_values[1].1, Value::Float(0.30000000000000004));
    assert_eq!(back[8].axis_values[1].1, Value::Float(1e-300));
    assert_eq!(back[2].axis_values[3].1, Value::Boolean(true));
    let sea = back[0].axis_values[4].1.as_table().unwrap();
    assert_eq!(
        sea["harmonics"].as_array().unwrap()[1].as_float(),
        Some(2.25)
    );
    assert_eq!(
        sea["harmonics"].as_array().unwrap()[0].as_integer(),
        Some(1)
    );
    assert_eq!(
        sea["phase_rad"].as_float().map(f64::to_bits),
        Some(2.2250738585072014e-308_f64.to_bits())
    );
    assert_eq!(
        sea["heave_m"].as_float().map(f64::to_bits),
        Some(0.30000000000000004_f64.to_bits())
    );
    assert!(!dir.join("cases.parquet.partial").exists());
}

#[test]
fn nan_metrics_of_failed_cases_survive() {
    let dir = folder("nan");
    let sweep = sweep_in(&dir, SWEEP);
    let mut rows = rows_of(&sweep);
    let payload = f64::from_bits(0x7ff8_0000_0000_1234);
    rows[4].metrics.tip_down_pct_r = payload;
    let path = dir.join(CASES_FILE);
    write_cases(&path, &rows).unwrap();
    let back = read_cases(&path).unwrap();
    assert_eq!(back[4].metrics.tip_down_pct_r.to_bits(), payload.to_bits());
}

#[test]
fn plain_parquet_reader_sees_the_columns() {
    let dir = folder("plain");
    let sweep = sweep_in(&dir, SWEEP);
    let path = dir.join(CASES_FILE);
    write_cases(&path, &rows_of(&sweep)).unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
    let meta = reader.metadata().file_metadata();
    assert_eq!(meta.num_rows(), 24);
    let columns: Vec<(String, PhysicalType)> = meta
        .schema_descr()
        .columns()
        .iter()
        .map(|c| (c.name().to_string(), c.physical_type()))
        .collect();
    let names: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "case_index",
            "case_id",
            "environment.wind_kn",
            "environment.gust_factor",
            "manoeuvre.phase",
            "actuation.enabled",
            "ship_motion",
            "tip_down_pct_r",
            "tip_down_time_s",
            "tip_up_pct_r",
            "tip_up_time_s",
            "flap_angle_max_deg",
            "flap_angle_min_deg",
            "lag_angle_max_deg",
            "flap_link_force_max_n",
            "stop_impacts",
            "stop_penetration_max_m",
            "tunnel_strike",
            "worst_blade",
            "lanes",
            "status",
            "failure_reason",
        ]
    );
    let kind = |name: &str| columns.iter().find(|(n, _)| n == name).unwrap().1;
    assert_eq!(
        kind("environment.wind_kn"),
        PhysicalType::DOUBLE,
        "integers promoted"
    );
    assert_eq!(kind("manoeuvre.phase"), PhysicalType::BYTE_ARRAY);
    assert_eq!(kind("actuation.enabled"), PhysicalType::BOOLEAN);
    assert_eq!(kind("ship_motion"), PhysicalType::BYTE_ARRAY);
    assert_eq!(kind("stop_impacts"), PhysicalType::INT32);

    // The table value is JSON text; the status column reads "ok"/"failed".
    let mut rows = reader.get_row_iter(None).unwrap();
    let first = rows.next().unwrap().unwrap().to_string();
    assert!(first.contains(r#""roll_deg":2.5"#), "{first}");
    assert!(first.contains(r#"status: "ok""#), "{first}");
    assert!(first.contains(r#"failure_reason: """#), "{first}");
}

#[test]
fn empty_tables_and_inconsistent_rows() {
    let dir = folder("edge");
    let path = dir.join(CASES_FILE);
    write_cases(&path, &[]).unwrap();
    assert!(read_cases(&path).unwrap().is_empty());

    let sweep = sweep_in(&dir, SWEEP);
    let mut rows = rows_of(&sweep);
    rows[3].axis_values[1].1 = Value::String("1.0".into());
    let Err(Error::Output { message, .. }) = write_cases(&path, &rows) else {
        panic!("mixed kinds in one axis column were written")
    };
    assert!(message.contains("environment.gust_factor"), "{message}");
    rows[3].axis_values.pop();
    assert!(matches!(
        write_cases(&path, &rows),
        Err(Error::Output { .. })
    ));
    assert!(
        read_cases(&path).unwrap().is_empty(),
        "a failed write leaves the previous table in place"
    );
}

#[test]
fn manifest_round_trips() {
    let dir = folder("manifest");
    let sweep = sweep_in(&dir, SWEEP);
    let mut manifest = Manifest::start(
        &sweep,
        &SweepRunner {
            backend: "gpu".into(),
            adapter: Some("NVIDIA H100".into()),
            precision: Some("f64".into()),
            threads: 16,
        },
    );
    assert_eq!(manifest.cases_total, 24);
    assert_eq!(manifest.bladesail_version, env!("CARGO_PKG_VERSION"));
    assert_eq!(manifest.started_utc.len(), "2025-01-31T12:00:00Z".len());
    manifest.cases_ok = 19;
    manifest.cases_failed = 5;
    manifest.wall_time_s = 0.1 + 0.2;
    manifest.finished_utc = Some("2030-01-01T00:00:00Z".into());
    let path = dir.join(MANIFEST_FILE);
    write_manifest(&path, &manifest).unwrap();
    assert_eq!(read_manifest(&path).unwrap(), manifest);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"sweep_hash\""), "{text}");
    assert!(!dir.join("manifest.json.partial").exists());
}

#[test]
fn resume_returns_finished_rows_of_the_same_sweep_only() {
    let dir = folder("resume");
    let out = dir.join("results");
    let sweep = sweep_in(&dir, SWEEP);
    assert!(
        finished_cases(&out, &sweep, None).unwrap().is_empty(),
        "nothing there yet"
    );

    write_manifest(
        &out.join(MANIFEST_FILE),
        &Manifest::start(
            &sweep,
            &SweepRunner {
                backend: "cpu".into(),
                adapter: None,
                precision: None,
                threads: 2,
            },
        ),
    )
    .unwrap();
    assert!(
        finished_cases(&out, &sweep, None).unwrap().is_empty(),
        "killed before the first batch"
    );

    let done: Vec<CaseRow> = rows_of(&sweep).into_iter().take(10).collect();
    write_cases(&out.join(CASES_FILE), &done).unwrap();
    assert_eq!(finished_cases(&out, &sweep, None).unwrap(), done);

    // The sweep file changed: its results must not be mixed with the old ones.
    let changed = sweep_in(&dir, &SWEEP.replace("[35, 45]", "[35, 45, 55]"));
    assert_ne!(changed.hash, sweep.hash);
    let Err(e) = finished_cases(&out, &changed, None) else {
        panic!("resumed the results of another sweep")
    };
    let shown = e.to_string();
    assert!(
        shown.contains(&out.display().to_string()) && shown.contains("--resume"),
        "{shown}"
    );
}

/// `path`'s table with column `name` replaced by `values` (None = null).
fn with_nulls(path: &std::path::Path, name: &str, nulls_at: &[usize]) {
    use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, UInt32Array};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use std::sync::Arc;
    let file = std::fs::File::open(path).unwrap();
    let batch: RecordBatch = ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let i = batch.schema().index_of(name).unwrap();
    let old = batch.column(i);
    let column: ArrayRef = if let Some(f) = old.as_any().downcast_ref::<Float64Array>() {
        Arc::new(Float64Array::from_iter(
            (0..f.len()).map(|r| (!nulls_at.contains(&r)).then(|| f.value(r))),
        ))
    } else {
        let u = old.as_any().downcast_ref::<UInt32Array>().unwrap();
        Arc::new(UInt32Array::from_iter(
            (0..u.len()).map(|r| (!nulls_at.contains(&r)).then(|| u.value(r))),
        ))
    };
    let mut columns = batch.columns().to_vec();
    columns[i] = column;
    let schema = batch.schema();
    let fields: Vec<_> = schema
        .fields()
        .iter()
        .map(|f| {
            if f.name() == name {
                Arc::new(f.as_ref().clone().with_nullable(true))
            } else {
                f.clone()
            }
        })
        .collect();
    let schema = Arc::new(arrow_schema::Schema::new_with_metadata(
        fields,
        schema.metadata().clone(),
    ));
    let batch = RecordBatch::try_new(schema, columns).unwrap();
    let mut writer = parquet::arrow::ArrowWriter::try_new(
        std::fs::File::create(path).unwrap(),
        batch.schema(),
        None,
    )
    .unwrap();
    writer.write(&batch).unwrap();
    writer.close().unwrap();
}

#[test]
fn a_null_metric_reads_as_nan_and_a_null_count_is_an_error() {
    let dir = folder("nulls");
    let sweep = sweep_in(&dir, SWEEP);
    let path = dir.join(CASES_FILE);
    write_cases(&path, &rows_of(&sweep)).unwrap();
    with_nulls(&path, "tip_down_pct_r", &[2]);
    let back = read_cases(&path).unwrap();
    assert!(back[2].metrics.tip_down_pct_r.is_nan(), "not 0.00");
    assert!(back[1].metrics.tip_down_pct_r.is_finite());
    with_nulls(&path, "stop_impacts", &[3]);
    match read_cases(&path) {
        Err(Error::Output { message, .. }) => {
            assert!(
                message.contains("stop_impacts") && message.contains("null"),
                "{message}"
            )
        }
        other => panic!("{:?}", other.map(|r| r.len())),
    }
}
