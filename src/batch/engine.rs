//! The sweep engine (docs/sweeps.md): a sweep file expanded into cases, every case built and
//! checked before any work (and built again by the batch that runs it, so that only one batch
//! of cases is held), its blades run as lanes on all cores (rayon), results written after each
//! batch so an interrupted sweep resumes where it stopped, and the report at the end.
//! `--backend` picks the CPU reference or the GPU lockstep backend (`batch::backend`).
//!
//! The CPU backend runs each lane's generalized-α march on its own (its own Newton iterations
//! and step halving): lanes share nothing once built, so this is the lockstep engine's result
//! lane by lane, with no per-step synchronisation to pay for on the CPU. A lane that fails marks
//! its case failed, with the reason, and the batch goes on.

use super::backend::{Backend, BackendChoice, GpuPrecision, LaneJob, SweepBackend};
use super::case::{BladeRun, Case};
use super::grid::CaseSpec;
use super::metrics::MetricAccumulator;
use crate::error::{Error, Result};
use crate::input::case::CASE_SECTIONS;
use crate::input::sweep::Sweep;
use crate::output::cases::{read_cases, write_cases, CaseRow};
use crate::output::history::{write_histories, BladeHistory};
use crate::output::manifest::{
    finished_cases, utc_now, write_manifest, Manifest, CASES_FILE, HISTORIES_FILE, MANIFEST_FILE,
};
use crate::output::report::{write_report, ReportOptions, ReportRow, ReportSummary};
use crate::records::{CaseMetrics, CaseStatus};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use toml::Value;

/// Columns every cases table carries besides the axes, for the report.
pub const WIND_COLUMN: &str = "wind_kn";
pub const WOD_COLUMN: &str = "wod_deg";
pub const MANOEUVRE_COLUMN: &str = "manoeuvre";
pub const STRATEGY_COLUMN: &str = "strategy";
pub const THRESHOLD_COLUMN: &str = "strike_threshold_pct_r";
/// The strategy the comparison is made against.
pub const BASELINE_STRATEGY: &str = "none";
/// Cases per GPU batch (its lanes step in lockstep; the backend chunks them to the adapter).
const GPU_BATCH_CASES: usize = 2048;

#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub out_dir: Option<PathBuf>,
    pub resume: bool,
    /// Worker threads; default all cores.
    pub threads: Option<usize>,
    pub backend: BackendChoice,
    /// The GPU kernel's precision (ignored on the CPU).
    pub gpu_precision: GpuPrecision,
}

#[derive(Debug, Serialize)]
pub struct SweepOutcome {
    pub name: String,
    pub out_dir: PathBuf,
    pub cases_total: usize,
    /// Cases found finished by `--resume`.
    pub cases_resumed: usize,
    pub cases_failed: usize,
    pub lanes_run: usize,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// The GPU adapter, when the backend is `gpu`.
    pub adapter: Option<String>,
    /// The GPU kernel's precision, `f64` or `f32`, when the backend is `gpu`.
    pub precision: Option<String>,
    pub threads: usize,
    pub wall_time_s: f64,
    pub cases_path: PathBuf,
    pub histories_path: Option<PathBuf>,
    pub report: ReportSummary,
}

impl std::fmt::Display for SweepOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} cases ({} resumed, {} failed), {} lanes on {} in {:.1} s",
            self.name,
            self.cases_total,
            self.cases_resumed,
            self.cases_failed,
            self.lanes_run,
            match (&self.adapter, &self.precision) {
                (Some(a), Some(p)) => format!("the GPU in {p} ({a})"),
                _ => format!("{} threads", self.threads),
            },
            self.wall_time_s
        )?;
        writeln!(f, "cases:  {}", self.cases_path.display())?;
        if let Some(h) = &self.histories_path {
            writeln!(f, "histories: {}", h.display())?;
        }
        write!(f, "{}", self.report)
    }
}

/// A case of the sweep, built from its table; relative paths resolve against the base's folder.
pub fn build_case(sweep: &Sweep, spec: &CaseSpec) -> Result<Case> {
    let path = sweep.base_dir.join(format!("{}.toml", spec.id));
    let mut case = Case::from_table(&path, spec.table.clone())?;
    case.name = format!("{}/{}", sweep.name, spec.id);
    Ok(case)
}

fn table_value<'a>(table: &'a toml::Table, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut value = table.get(parts.next()?)?;
    for p in parts {
        value = value.as_table()?.get(p)?;
    }
    Some(value)
}

fn number(v: Option<&Value>) -> Option<f64> {
    v.and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
}

/// The actuation strategy of a case in a few words: `none`, `dc-afc`, `dc-mfc-1000v`,
/// `dynamic-afc-x1.25`, `table-afc`.
pub fn strategy_label(table: &toml::Table, actuator: Option<&str>) -> String {
    let strategy = table_value(table, "actuation.strategy")
        .and_then(Value::as_str)
        .unwrap_or("none");
    if strategy == "none" {
        return "none".into();
    }
    let actuator = actuator.unwrap_or("none");
    match strategy {
        "dc" => match number(table_value(table, "actuation.voltage_v")) {
            Some(v) if v != 2000.0 => format!("dc-{actuator}-{v}v"),
            _ => format!("dc-{actuator}"),
        },
        "dynamic" => {
            let m = number(table_value(table, "actuation.switch_multiplier")).unwrap_or(1.0);
            format!("dynamic-{actuator}-x{m}")
        }
        other => format!("{other}-{actuator}"),
    }
}

/// The report's columns of a case, from its table.
fn derived_columns(spec: &CaseSpec, case: &Case) -> Vec<(String, Value)> {
    let t = &spec.table;
    vec![
        (
            WIND_COLUMN.into(),
            Value::Float(number(table_value(t, "environment.wind_kn")).unwrap_or(0.0)),
        ),
        (
            WOD_COLUMN.into(),
            Value::Float(number(table_value(t, "environment.wod_deg")).unwrap_or(0.0)),
        ),
        (
            MANOEUVRE_COLUMN.into(),
            Value::String(
                table_value(t, "manoeuvre.profile")
                    .and_then(Value::as_str)
                    .unwrap_or("unknown")
                    .into(),
            ),
        ),
        (
            STRATEGY_COLUMN.into(),
            Value::String(strategy_label(t, case.actuator.as_deref())),
        ),
        (
            THRESHOLD_COLUMN.into(),
            Value::Float(case.strike_threshold_pct_r),
        ),
    ]
}

/// Metrics of a failed case: nothing to report.
fn failed_metrics() -> CaseMetrics {
    CaseMetrics {
        tip_down_pct_r: f64::NAN,
        tip_down_time_s: f64::NAN,
        tip_up_pct_r: f64::NAN,
        tip_up_time_s: f64::NAN,
        flap_angle_max_deg: f64::NAN,
        flap_angle_min_deg: f64::NAN,
        lag_angle_max_deg: f64::NAN,
        flap_link_force_max_n: f64::NAN,
        stop_penetration_max_m: f64::NAN,
        ..Default::default()
    }
}

/// The row of a case from its blades' runs (in blade order).
fn case_row(
    spec: &CaseSpec,
    case: &Case,
    blades: Vec<Result<BladeRun>>,
) -> (CaseRow, Vec<BladeRun>) {
    let lanes = blades.len() as u32;
    let mut axis_values = spec.axis_values.clone();
    axis_values.extend(derived_columns(spec, case));
    let failure = blades
        .iter()
        .enumerate()
        .find_map(|(b, r)| r.as_ref().err().map(|e| format!("blade {b}: {e}")));
    let (metrics, status, runs) = match failure {
        Some(reason) => (failed_metrics(), CaseStatus::Failed(reason), Vec::new()),
        None => {
            let runs: Vec<BladeRun> = blades.into_iter().map(|r| r.expect("checked")).collect();
            let metrics = MetricAccumulator::worst(
                runs.iter().map(|b| &b.accumulator),
                case.strike_threshold_pct_r,
            );
            (metrics, CaseStatus::Ok, runs)
        }
    };
    (
        CaseRow {
            index: spec.index,
            id: spec.id.clone(),
            axis_values,
            metrics,
            status,
            lanes,
        },
        runs,
    )
}

/// Whether an axis is one of the report's own dimensions (wind, WOD, manoeuvre, strategy) or a
/// derived column.
fn is_report_dimension(key: &str) -> bool {
    matches!(
        key,
        WIND_COLUMN
            | WOD_COLUMN
            | MANOEUVRE_COLUMN
            | STRATEGY_COLUMN
            | THRESHOLD_COLUMN
            | "environment.wind_kn"
            | "environment.wod_deg"
            | "manoeuvre.profile"
            | "actuator"
            | "actuation"
    ) || key.starts_with("actuation.")
}

/// A short text for an axis value in a plot group's name.
fn value_label(v: &Value) -> String {
    match v {
        // A path (a rotor file, a record) by its file's stem.
        Value::String(s) if s.contains('/') => Path::new(s)
            .file_stem()
            .map_or(s.clone(), |stem| stem.to_string_lossy().into_owned()),
        Value::String(s) => s.clone(),
        Value::Table(t) => t
            .get("file")
            .and_then(Value::as_str)
            .map(|f| {
                Path::new(f)
                    .file_stem()
                    .map_or(f.to_string(), |s| s.to_string_lossy().into_owned())
            })
            .unwrap_or_else(|| {
                t.iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(",")
            }),
        other => other.to_string(),
    }
}

/// The report's view of the cases table. Axes other than wind, WOD, manoeuvre and strategy
/// (sea record, airwake model, deck roll, Δt …) split the manoeuvre into groups of their own,
/// so each SHOL plot holds one value of each.
pub fn report_rows(rows: &[CaseRow]) -> Vec<ReportRow> {
    let mut report: Vec<ReportRow> = rows
        .iter()
        .map(|r| {
            let get = |name: &str| {
                r.axis_values
                    .iter()
                    .find(|(k, _)| k == name)
                    .map(|(_, v)| v)
            };
            let mut manoeuvre: String = get(MANOEUVRE_COLUMN)
                .and_then(Value::as_str)
                .unwrap_or("unknown")
                .into();
            for (key, value) in &r.axis_values {
                if !is_report_dimension(key) {
                    let short = key.rsplit('.').next().unwrap_or(key);
                    manoeuvre.push_str(&format!(" {short}={}", value_label(value)));
                }
            }
            ReportRow {
                case_id: r.id.clone(),
                wind_kn: number(get(WIND_COLUMN)).unwrap_or(f64::NAN),
                wod_deg: number(get(WOD_COLUMN)).unwrap_or(f64::NAN),
                manoeuvre,
                strategy: get(STRATEGY_COLUMN)
                    .and_then(Value::as_str)
                    .unwrap_or(BASELINE_STRATEGY)
                    .into(),
                metrics: r.metrics,
                failed: match &r.status {
                    CaseStatus::Ok => None,
                    CaseStatus::Failed(reason) => Some(reason.clone()),
                },
            }
        })
        .collect();
    split_label_collisions(rows, &mut report);
    report
}

/// Cases that would share a plot point (same manoeuvre and strategy label, wind and WOD) while
/// differing in some axis the labels do not show (`actuation.on_s`, `actuator` under strategy
/// `none`, …): the differing axes are added to their manoeuvre label, so each SHOL group holds
/// one value of each.
fn split_label_collisions(rows: &[CaseRow], report: &mut [ReportRow]) {
    let point = |r: &ReportRow| {
        (
            r.manoeuvre.clone(),
            r.strategy.clone(),
            r.wind_kn.to_bits(),
            r.wod_deg.to_bits(),
        )
    };
    let mut seen: BTreeMap<(String, String, u64, u64), usize> = BTreeMap::new();
    let mut clashing: BTreeSet<(String, String)> = BTreeSet::new();
    for (i, r) in report.iter().enumerate() {
        if let Some(&j) = seen.get(&point(r)) {
            if rows[i].axis_values != rows[j].axis_values {
                clashing.insert((r.manoeuvre.clone(), r.strategy.clone()));
            }
        } else {
            seen.insert(point(r), i);
        }
    }
    for (manoeuvre, strategy) in clashing {
        let members: Vec<usize> = (0..report.len())
            .filter(|&i| report[i].manoeuvre == manoeuvre && report[i].strategy == strategy)
            .collect();
        let first = &rows[members[0]].axis_values;
        let differing: Vec<&str> = first
            .iter()
            .map(|(k, _)| k.as_str())
            .filter(|k| {
                !matches!(
                    *k,
                    WIND_COLUMN | WOD_COLUMN | "environment.wind_kn" | "environment.wod_deg"
                ) && members.iter().any(|&i| {
                    rows[i].axis_values.iter().find(|(key, _)| key == k)
                        != first.iter().find(|(key, _)| key == k)
                })
            })
            .collect();
        for &i in &members {
            for k in &differing {
                if let Some((_, v)) = rows[i].axis_values.iter().find(|(key, _)| key == k) {
                    let short = k.rsplit('.').next().unwrap_or(k);
                    report[i]
                        .manoeuvre
                        .push_str(&format!(" {short}={}", value_label(v)));
                }
            }
        }
    }
}

/// Writes the kept histories so far (`(case index, blade runs)`), one row per sample.
fn write_history_file(path: &Path, histories: &[(usize, Vec<BladeRun>)]) -> Result<()> {
    let list: Vec<BladeHistory> = histories
        .iter()
        .flat_map(|(i, runs)| {
            runs.iter().enumerate().map(move |(blade, r)| BladeHistory {
                case_index: *i,
                blade,
                samples: &r.samples,
            })
        })
        .collect();
    write_histories(path, &list)
}

/// Regenerates the plots and the summary of a sweep folder from its cases table.
pub fn report_folder(dir: &Path) -> Result<ReportSummary> {
    let rows = read_cases(&dir.join(CASES_FILE))?;
    let threshold = rows
        .iter()
        .find_map(|r| {
            r.axis_values
                .iter()
                .find(|(k, _)| k == THRESHOLD_COLUMN)
                .and_then(|(_, v)| number(Some(v)))
        })
        .unwrap_or(crate::input::case::DEFAULT_STRIKE_THRESHOLD_PCT_R);
    let title = dir
        .file_name()
        .map_or("sweep".into(), |n| n.to_string_lossy().into_owned());
    write_report(
        dir,
        &title,
        &report_rows(&rows),
        &ReportOptions {
            strike_threshold_pct_r: threshold,
            baseline_strategy: BASELINE_STRATEGY.into(),
        },
    )
}

/// What the engine needs of a case before it builds it for its batch.
#[derive(Clone, Copy, Debug)]
struct CaseSize {
    blades: usize,
    steps: usize,
}

/// What a running sweep tells whoever runs it: notices (the backend it chose and why) and its
/// progress. The engine prints nothing itself; the command decides what reaches the terminal.
pub trait SweepProgress: Sync {
    /// A line for the user: a fallback's reason, the adapter, a precision's caveat.
    fn notice(&self, _line: &str) {}
    /// The work ahead, in lane-steps of the cases left to run.
    fn start(&self, _lane_steps: u64) {}
    /// Lane-steps done, from any worker thread.
    fn advance(&self, _lane_steps: u64) {}
    /// Cases finished so far (resumed ones included) of `total`, `failed` of them failed.
    fn cases(&self, _done: usize, _total: usize, _failed: usize) {}
    /// The last case is written.
    fn finish(&self) {}
}

/// A sweep that reports nothing while it runs.
pub struct Quiet;

impl SweepProgress for Quiet {}

/// Runs a sweep file, telling `progress` how it goes.
pub fn run_sweep(
    path: &Path,
    options: &SweepOptions,
    progress: &dyn SweepProgress,
) -> Result<SweepOutcome> {
    let started = std::time::Instant::now();
    let sweep = Sweep::load(path, &CASE_SECTIONS)?;
    // Every case is built once by the validation, before any work, and only its size is kept:
    // a batch builds its cases again when it runs them, so that a sweep holds one batch of
    // cases at a time however many it has.
    let sizes: Vec<std::sync::OnceLock<CaseSize>> = (0..sweep.case_count())
        .map(|_| Default::default())
        .collect();
    sweep.validate(|spec| {
        let case = build_case(&sweep, spec)?;
        let _ = sizes[spec.index].set(CaseSize {
            blades: case.rotor.blades,
            steps: case.steps(),
        });
        Ok(())
    })?;
    let sizes: Vec<CaseSize> = sizes
        .into_iter()
        .map(|c| c.into_inner().expect("validation built every case"))
        .collect();
    let first_case = match sweep.case_count() {
        0 => None,
        _ => Some(build_case(&sweep, &sweep.case(0))?),
    };
    let out_dir = options
        .out_dir
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&sweep.name));
    let threads = options.threads.unwrap_or_else(rayon::current_num_threads);
    if threads == 0 {
        return Err(Error::output(
            &out_dir,
            "the thread count must be at least 1",
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::output(&out_dir, format!("cannot start {threads} threads: {e}")))?;
    let (backend, notice) = SweepBackend::select(
        options.backend,
        options.gpu_precision,
        first_case.as_slice(),
    )?;
    // The folder is touched only once the sweep can run: locked before anything in it is read.
    let _lock = crate::output::lock::lock_output_dir(&out_dir)?;
    let mut rows: BTreeMap<usize, CaseRow> = if options.resume {
        finished_cases(&out_dir, &sweep)?
            .into_iter()
            .map(|r| (r.index, r))
            .collect()
    } else {
        BTreeMap::new()
    };
    // Histories are not in the cases table: a resumed sweep runs its history cases again
    // (deterministic, so their rows come out the same) rather than lose their histories.
    let keep: std::collections::HashSet<&str> =
        sweep.output.histories.iter().map(String::as_str).collect();
    rows.retain(|_, r| !keep.contains(r.id.as_str()));
    let resumed = rows.len();
    if let Some(notice) = notice {
        progress.notice(&notice);
    }
    if let Some(adapter) = backend.adapter() {
        progress.notice(&format!("GPU backend on {adapter}"));
    }
    if let Some(notice) = backend.precision_notice() {
        progress.notice(&notice);
    }
    let mut manifest = Manifest::start(
        &sweep,
        backend.kind(),
        backend.adapter(),
        backend.precision(),
        threads,
    );
    let manifest_path = out_dir.join(MANIFEST_FILE);
    let cases_path = out_dir.join(CASES_FILE);
    let failed_before = rows
        .values()
        .filter(|r| matches!(r.status, CaseStatus::Failed(_)))
        .count();
    manifest.cases_ok = resumed - failed_before;
    manifest.cases_failed = failed_before;
    write_manifest(&manifest_path, &manifest)?;

    let todo: Vec<usize> = (0..sizes.len()).filter(|i| !rows.contains_key(i)).collect();
    let lanes_total: usize = todo.iter().map(|&i| sizes[i].blades).sum();
    let steps_total: u64 = todo
        .iter()
        .map(|&i| (sizes[i].steps * sizes[i].blades) as u64)
        .sum();
    progress.start(steps_total);
    let mut histories: Vec<(usize, Vec<BladeRun>)> = Vec::new();
    let histories_path = out_dir.join(HISTORIES_FILE);
    let mut failed = failed_before;
    let mut done = resumed;
    // Batches of cases with at least two lanes per thread (on the GPU: up to GPU_BATCH_CASES
    // cases in lockstep); results are written after each.
    let batch = match backend {
        SweepBackend::Cpu => (2 * threads).max(1),
        SweepBackend::Gpu(_) => GPU_BATCH_CASES,
    };
    for chunk in todo.chunks(batch) {
        let specs: Vec<CaseSpec> = chunk.iter().map(|&i| sweep.case(i)).collect();
        let cases: Vec<Case> = pool.install(|| {
            specs
                .par_iter()
                .map(|spec| build_case(&sweep, spec))
                .collect::<Result<_>>()
        })?;
        let lanes: Vec<(usize, usize)> = cases
            .iter()
            .enumerate()
            .flat_map(|(i, case)| (0..case.rotor.blades).map(move |b| (i, b)))
            .collect();
        let results: Vec<Result<BladeRun>> = match &backend {
            SweepBackend::Cpu => pool.install(|| {
                lanes
                    .par_iter()
                    .map(|&(i, b)| cases[i].run_blade(b, &|| progress.advance(1)))
                    .collect()
            }),
            SweepBackend::Gpu(gpu) => {
                let jobs: Vec<LaneJob> = lanes
                    .iter()
                    .map(|&(i, blade)| LaneJob {
                        case: &cases[i],
                        blade,
                    })
                    .collect();
                let results = gpu.run(&jobs);
                progress.advance(lanes.iter().map(|&(i, _)| cases[i].steps() as u64).sum());
                results
            }
        };
        let mut results = results.into_iter();
        let mut histories_changed = false;
        for ((&i, spec), case) in chunk.iter().zip(&specs).zip(&cases) {
            let blades: Vec<Result<BladeRun>> = results.by_ref().take(case.rotor.blades).collect();
            let (row, runs) = case_row(spec, case, blades);
            if matches!(row.status, CaseStatus::Failed(_)) {
                failed += 1;
            }
            if keep.contains(row.id.as_str()) && !runs.is_empty() {
                histories.push((i, runs));
                histories_changed = true;
            }
            rows.insert(i, row);
            done += 1;
        }
        progress.cases(done, sizes.len(), failed);
        let table: Vec<CaseRow> = rows.values().cloned().collect();
        if histories_changed {
            write_history_file(&histories_path, &histories)?;
        }
        write_cases(&cases_path, &table)?;
        manifest.cases_ok = done - failed;
        manifest.cases_failed = failed;
        manifest.wall_time_s = started.elapsed().as_secs_f64();
        write_manifest(&manifest_path, &manifest)?;
    }
    progress.finish();
    let table: Vec<CaseRow> = rows.values().cloned().collect();
    if todo.is_empty() {
        write_cases(&cases_path, &table)?;
    }
    let histories_path = (!histories.is_empty()).then_some(histories_path);
    let threshold = first_case
        .as_ref()
        .map_or(crate::input::case::DEFAULT_STRIKE_THRESHOLD_PCT_R, |c| {
            c.strike_threshold_pct_r
        });
    let report = write_report(
        &out_dir,
        &sweep.name,
        &report_rows(&table),
        &ReportOptions {
            strike_threshold_pct_r: threshold,
            baseline_strategy: BASELINE_STRATEGY.into(),
        },
    )?;
    manifest.cases_ok = table.len() - failed;
    manifest.cases_failed = failed;
    manifest.wall_time_s = started.elapsed().as_secs_f64();
    manifest.finished_utc = Some(utc_now());
    write_manifest(&manifest_path, &manifest)?;
    Ok(SweepOutcome {
        name: sweep.name.clone(),
        out_dir,
        cases_total: sizes.len(),
        cases_resumed: resumed,
        cases_failed: failed,
        lanes_run: lanes_total,
        backend: backend.kind().into(),
        adapter: backend.adapter(),
        precision: backend.precision().map(String::from),
        threads,
        wall_time_s: manifest.wall_time_s,
        cases_path,
        histories_path,
        report,
    })
}
