//! A study's results folder (docs/studies.md): `cases.parquet` with one row per run (a sweep's
//! cases table with the study's columns: `evaluation`, `sample`, the variables and the random
//! inputs), checkpointed as a sweep's is so that `--resume` replays the searches from it;
//! `optimum.parquet` and `searches.parquet` for `[optimize]`; `probability.parquet` for
//! `[monte_carlo]`; SHOL polars of the optimum, of its gain over the reference points and of
//! the strike probability with the risk contour; and `summary.md`.

use crate::batch::study::{GridResult, Search, StudyRun, StudySink};
use crate::error::{Error, Result};
use crate::input::sweep::Sweep;
use crate::output::cases::{axis_column, write_cases};
use crate::output::lock::{lock_output_dir, OutputLock};
use crate::output::manifest::{
    finished_cases, record_rows, remove_tables, utc_now, Manifest, CASES_FILE, HISTORIES_FILE,
    MANIFEST_FILE,
};
use crate::output::folder::Checkpoint;
use crate::output::parquet::write_batch;
use crate::output::plots::{shol_polar, PolarPoint, Threshold};
use crate::output::report::{file_safe, value_label};
use crate::records::{
    number, CaseRow, SweepRunner, STRATEGY_COLUMN, THRESHOLD_COLUMN, WIND_COLUMN, WOD_COLUMN,
};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{Field, Schema};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Value;

pub const OPTIMUM_FILE: &str = "optimum.parquet";
pub const SEARCHES_FILE: &str = "searches.parquet";
pub const PROBABILITY_FILE: &str = "probability.parquet";
pub const SUMMARY_FILE: &str = "summary.md";

pub struct StudyFolder<'a> {
    dir: PathBuf,
    sweep: &'a Sweep,
    resume: bool,
    manifest: Option<Manifest>,
    checkpoint: Checkpoint,
    /// The tables and plots written at the end.
    written: Vec<PathBuf>,
    _lock: OutputLock,
}

impl<'a> StudyFolder<'a> {
    pub fn open(dir: &Path, sweep: &'a Sweep, resume: bool) -> Result<Self> {
        Ok(StudyFolder {
            _lock: lock_output_dir(dir)?,
            dir: dir.to_path_buf(),
            sweep,
            resume,
            manifest: None,
            checkpoint: Checkpoint::default(),
            written: Vec::new(),
        })
    }

    pub fn cases_path(&self) -> PathBuf {
        self.dir.join(CASES_FILE)
    }

    /// The files the finished study wrote besides the cases table.
    pub fn written(&self) -> &[PathBuf] {
        &self.written
    }

    fn write_manifest(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()> {
        let path = self.dir.join(MANIFEST_FILE);
        match self.manifest.as_mut() {
            Some(manifest) => record_rows(&path, manifest, rows, wall_time_s),
            None => Err(Error::output(&path, "the study's rows came before its start")),
        }
    }
}

impl StudySink for StudyFolder<'_> {
    fn finished_rows(&mut self) -> Result<Vec<CaseRow>> {
        if !self.resume {
            return Ok(Vec::new());
        }
        finished_cases(&self.dir, self.sweep, None)
    }

    fn start(&mut self, runner: &SweepRunner, rows: &[CaseRow]) -> Result<()> {
        if !self.resume {
            remove_tables(
                &self.dir,
                &[CASES_FILE, HISTORIES_FILE, OPTIMUM_FILE, SEARCHES_FILE, PROBABILITY_FILE],
            )?;
        }
        let mut manifest = Manifest::start(self.sweep, runner);
        // The most runs the study may take: every search's whole budget.
        manifest.cases_total = self.sweep.case_count()
            * self.sweep.optimize.as_ref().map_or(1, |o| o.max_evaluations)
            * self.sweep.monte_carlo.as_ref().map_or(1, |m| m.samples);
        self.manifest = Some(manifest);
        self.write_manifest(rows, 0.0)
    }

    fn batch(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()> {
        if !self.checkpoint.due(false) {
            return Ok(());
        }
        write_cases(&self.cases_path(), rows)?;
        self.checkpoint.written();
        self.write_manifest(rows, wall_time_s)
    }

    fn finish(&mut self, rows: &[CaseRow], results: &[GridResult], run: &StudyRun) -> Result<()> {
        if self.checkpoint.owed() {
            write_cases(&self.cases_path(), rows)?;
        }
        self.written = write_study_report(&self.dir, self.sweep, results)?;
        if let Some(manifest) = self.manifest.as_mut() {
            manifest.cases_resumed = run.runs_resumed;
            manifest.finished_utc = Some(utc_now());
        }
        self.write_manifest(rows, run.wall_time_s)
    }
}

/// A table of TOML-valued columns (each of one kind).
fn write_table(path: &Path, columns: Vec<(String, Vec<Value>)>) -> Result<()> {
    let mut fields: Vec<Field> = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for (name, values) in &columns {
        let refs: Vec<&Value> = values.iter().collect();
        let (field, array) = axis_column(path, name, &refs)?;
        fields.push(field);
        arrays.push(array);
    }
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)
        .map_err(|e| Error::output(path, e))?;
    write_batch(path, &batch)
}

fn float(v: f64) -> Value {
    Value::Float(v)
}

fn int(v: usize) -> Value {
    Value::Integer(v as i64)
}

/// The grid point's columns: `case_index`, `case_id` and its axis values.
fn grid_columns(results: &[GridResult]) -> Vec<(String, Vec<Value>)> {
    let mut columns = vec![
        ("case_index".to_string(), results.iter().map(|r| int(r.grid_index)).collect()),
        ("case_id".to_string(), results.iter().map(|r| Value::String(r.grid_id.clone())).collect()),
    ];
    if let Some(first) = results.first() {
        for (key, _) in &first.axis_values {
            let value = |r: &GridResult| {
                r.axis_values
                    .iter()
                    .find(|(k, _)| k == key)
                    .map_or(Value::Float(f64::NAN), |(_, v)| v.clone())
            };
            columns.push((key.clone(), results.iter().map(value).collect()));
        }
    }
    columns
}

/// The label of a grid point's plot group: its axis values other than the polar's wind and WOD.
fn group_label(result: &GridResult) -> String {
    let parts: Vec<String> = result
        .axis_values
        .iter()
        .filter(|(k, _)| {
            !matches!(
                k.as_str(),
                WIND_COLUMN | WOD_COLUMN | THRESHOLD_COLUMN | "environment.wind_kn" | "environment.wod_deg"
            )
        })
        // The strategy label is the searched variables' in an optimisation, not the group's.
        .filter(|(k, _)| k != STRATEGY_COLUMN)
        .map(|(_, v)| value_label(v))
        .fold(Vec::new(), |mut parts: Vec<String>, p| {
            // `manoeuvre.profile` and the report's `manoeuvre` column say the same.
            if !parts.contains(&p) {
                parts.push(p);
            }
            parts
        });
    if parts.is_empty() {
        "all".into()
    } else {
        parts.join("-")
    }
}

fn polar_value(result: &GridResult, key: &str) -> f64 {
    result
        .axis_values
        .iter()
        .find(|(k, _)| k == key)
        .and_then(|(_, v)| number(v))
        .unwrap_or(f64::NAN)
}

/// Writes the study's tables, plots and summary; returns the files.
pub fn write_study_report(dir: &Path, sweep: &Sweep, results: &[GridResult]) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let mut summary = format!("# {}\n\n", sweep.name);
    // Groups in first-seen order.
    let mut groups: Vec<(String, Vec<&GridResult>)> = Vec::new();
    for r in results {
        let label = group_label(r);
        match groups.iter_mut().find(|(l, _)| *l == label) {
            Some((_, list)) => list.push(r),
            None => groups.push((label, vec![r])),
        }
    }
    let points = |list: &[&GridResult], value: &dyn Fn(&GridResult) -> f64| -> Vec<PolarPoint> {
        list.iter()
            .map(|r| PolarPoint {
                wind_kn: polar_value(r, WIND_COLUMN),
                wod_deg: polar_value(r, WOD_COLUMN),
                value: value(r),
            })
            .collect()
    };

    if let Some(opt) = &sweep.optimize {
        let best = GridResult::best;
        let reference = GridResult::best_reference;
        let objective = |r: &GridResult| best(r).map_or(f64::NAN, |e| e.objective);
        let reference_objective = |r: &GridResult| reference(r).map_or(f64::NAN, |e| e.objective);
        // Only between feasible points: a constraint-breaking reference is no rule to beat.
        let gain = |r: &GridResult| match (best(r), reference(r)) {
            (Some(o), Some(t)) if o.feasible && t.feasible => t.objective - o.objective,
            _ => f64::NAN,
        };
        let mut columns = grid_columns(results);
        for (v, var) in opt.variables.iter().enumerate() {
            columns.push((
                format!("best.{}", var.key),
                results.iter().map(|r| float(best(r).map_or(f64::NAN, |e| e.variables[v]))).collect(),
            ));
        }
        columns.push(("objective".into(), results.iter().map(|r| float(objective(r))).collect()));
        columns.push((
            "feasible".into(),
            results.iter().map(|r| Value::Boolean(best(r).is_some_and(|e| e.feasible))).collect(),
        ));
        if !opt.reference.is_empty() {
            for (v, var) in opt.variables.iter().enumerate() {
                columns.push((
                    format!("reference.{}", var.key),
                    results.iter().map(|r| float(reference(r).map_or(f64::NAN, |e| e.variables[v]))).collect(),
                ));
            }
            columns.push((
                "reference_objective".into(),
                results.iter().map(|r| float(reference_objective(r))).collect(),
            ));
            columns.push(("gain".into(), results.iter().map(|r| float(gain(r))).collect()));
        }
        fn search(r: &GridResult) -> &Search {
            r.search.as_ref().expect("an optimize study searches")
        }
        columns.push(("evaluations".into(), results.iter().map(|r| int(search(r).evaluations.len())).collect()));
        columns.push(("converged".into(), results.iter().map(|r| Value::Boolean(search(r).converged)).collect()));
        columns.push((
            "stop_reason".into(),
            results.iter().map(|r| Value::String(search(r).stop_reason.clone())).collect(),
        ));
        if sweep.monte_carlo.is_some() {
            columns.extend(statistics_columns(results));
        }
        let path = dir.join(OPTIMUM_FILE);
        write_table(&path, columns)?;
        written.push(path);

        // Every evaluation of every search.
        let evaluations: Vec<(&GridResult, &crate::batch::study::Evaluation)> = results
            .iter()
            .flat_map(|r| search(r).evaluations.iter().map(move |e| (r, e)))
            .collect();
        let mut columns = vec![
            ("case_index".to_string(), evaluations.iter().map(|(r, _)| int(r.grid_index)).collect()),
            ("case_id".to_string(), evaluations.iter().map(|(r, _)| Value::String(r.grid_id.clone())).collect()),
            ("evaluation".to_string(), evaluations.iter().map(|(_, e)| int(e.evaluation)).collect()),
        ];
        for (v, var) in opt.variables.iter().enumerate() {
            columns.push((var.key.clone(), evaluations.iter().map(|(_, e)| float(e.variables[v])).collect()));
        }
        columns.push(("objective".into(), evaluations.iter().map(|(_, e)| float(e.objective)).collect()));
        columns.push(("violation".into(), evaluations.iter().map(|(_, e)| float(e.violation)).collect()));
        columns.push(("feasible".into(), evaluations.iter().map(|(_, e)| Value::Boolean(e.feasible)).collect()));
        columns.push(("reference".into(), evaluations.iter().map(|(_, e)| Value::Boolean(e.reference)).collect()));
        let path = dir.join(SEARCHES_FILE);
        if !evaluations.is_empty() {
            write_table(&path, columns)?;
            written.push(path);
        }

        let _ = writeln!(
            summary,
            "Minimise `{}`{} over {} by {} ({} evaluations at most per grid point{}).\n",
            opt.objective,
            if opt.constraints.is_empty() {
                String::new()
            } else {
                format!(
                    " subject to {}",
                    opt.constraints.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ")
                )
            },
            opt.variables
                .iter()
                .map(|v| format!("`{}` in [{}, {}]", v.key, v.lower, v.upper))
                .collect::<Vec<_>>()
                .join(", "),
            opt.method.name(),
            opt.max_evaluations,
            if opt.reference.is_empty() {
                String::new()
            } else {
                format!(", the {} reference points first", opt.reference.len())
            },
        );
        for (label, list) in &groups {
            for (v, var) in opt.variables.iter().enumerate() {
                let stem = dir.join(format!("optimum_{}_{}", file_safe(label), file_safe(&var.key)));
                written.extend(shol_polar(
                    &stem,
                    &format!("best {} ({label})", short_key(&var.key)),
                    &points(list, &|r| best(r).map_or(f64::NAN, |e| e.variables[v])),
                    &var.key,
                    None,
                )?);
            }
            let stem = dir.join(format!("objective_{}", file_safe(label)));
            written.extend(shol_polar(
                &stem,
                &format!("{} at the optimum ({label})", opt.objective),
                &points(list, &objective),
                &opt.objective.to_string(),
                None,
            )?);
            if !opt.reference.is_empty() {
                let stem = dir.join(format!("gain_{}", file_safe(label)));
                written.extend(shol_polar(
                    &stem,
                    &format!("gain over the reference points ({label})"),
                    &points(list, &gain),
                    &format!("reference − optimum of {}", opt.objective),
                    None,
                )?);
            }
        }
        let _ = writeln!(
            summary,
            "| case | wind [kn] | WOD [°] | group | best | objective | reference | gain | evaluations | converged |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for (label, list) in &groups {
            for r in list {
                let s = search(r);
                let _ = writeln!(
                    summary,
                    "| {} | {} | {} | {label} | {} | {:.3} | {} | {:.3} | {} | {} |",
                    r.grid_id,
                    polar_value(r, WIND_COLUMN),
                    polar_value(r, WOD_COLUMN),
                    best(r).map_or("—".into(), |e| point(&e.variables)),
                    objective(r),
                    reference(r).map_or("—".into(), |e| format!("{} → {:.3}", point(&e.variables), e.objective)),
                    gain(r),
                    s.evaluations.len(),
                    if s.converged { "yes".to_string() } else { s.stop_reason.clone() },
                );
            }
        }
        summary.push('\n');
    }

    if let Some(mc) = &sweep.monte_carlo {
        if sweep.optimize.is_none() {
            let mut columns = grid_columns(results);
            columns.extend(statistics_columns(results));
            let path = dir.join(PROBABILITY_FILE);
            write_table(&path, columns)?;
            written.push(path);
        }
        let probability = |r: &GridResult| r.statistics.as_ref().map_or(f64::NAN, |s| s.strike_probability);
        for (label, list) in &groups {
            let stem = dir.join(format!("strike-probability_{}", file_safe(label)));
            written.extend(shol_polar(
                &stem,
                &format!("strike probability, {} samples ({label})", mc.samples),
                &points(list, &probability),
                &format!("strike probability (above {} outlined)", mc.risk),
                Some(Threshold { level: mc.risk, unsafe_below: false }),
            )?);
        }
        let _ = writeln!(
            summary,
            "{} samples per grid point{} over {}; Wilson interval at {} % confidence; cells above a \
             strike probability of {} are outlined on the plots.\n\n| case | wind [kn] | WOD [°] | group | strikes | probability | interval | P95 tip down [%R] |\n|---|---|---|---|---|---|---|---|",
            mc.samples,
            if sweep.optimize.is_some() { " at each grid point's optimum" } else { "" },
            mc.draws.iter().map(|d| format!("`{}`", d.key)).collect::<Vec<_>>().join(", "),
            100.0 * mc.confidence,
            mc.risk,
        );
        for (label, list) in &groups {
            for r in list {
                if let Some(s) = &r.statistics {
                    let _ = writeln!(
                        summary,
                        "| {} | {} | {} | {label} | {}/{} | {:.3} | [{:.3}, {:.3}] | {:.2} |",
                        r.grid_id,
                        polar_value(r, WIND_COLUMN),
                        polar_value(r, WOD_COLUMN),
                        s.strikes,
                        s.samples - s.failed,
                        s.strike_probability,
                        s.probability_lower,
                        s.probability_upper,
                        s.metrics
                            .iter()
                            .find(|(name, _)| *name == "tip_down_pct_r")
                            .map_or(f64::NAN, |(_, m)| m.p95_tail),
                    );
                }
            }
        }
    }
    let path = dir.join(SUMMARY_FILE);
    crate::output::atomic::write_atomic(&path, summary.as_bytes())?;
    written.push(path);
    Ok(written)
}

/// The last part of a dotted key, for a plot's title.
fn short_key(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// A point's variables to four decimals.
fn point(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.4}")).collect();
    parts.join(", ")
}

fn statistics_columns(results: &[GridResult]) -> Vec<(String, Vec<Value>)> {
    let stat = |r: &GridResult| r.statistics.clone().expect("a Monte Carlo study has statistics");
    let stats: Vec<_> = results.iter().map(stat).collect();
    let mut columns = vec![
        ("samples".to_string(), stats.iter().map(|s| int(s.samples)).collect()),
        ("samples_failed".to_string(), stats.iter().map(|s| int(s.failed)).collect()),
        ("strikes".to_string(), stats.iter().map(|s| int(s.strikes)).collect()),
        ("strike_probability".to_string(), stats.iter().map(|s| float(s.strike_probability)).collect()),
        ("probability_lower".to_string(), stats.iter().map(|s| float(s.probability_lower)).collect()),
        ("probability_upper".to_string(), stats.iter().map(|s| float(s.probability_upper)).collect()),
    ];
    if let Some(first) = stats.first() {
        for (m, (name, _)) in first.metrics.iter().enumerate() {
            columns.push((format!("{name}_mean"), stats.iter().map(|s| float(s.metrics[m].1.mean)).collect()));
            columns.push((
                format!("{name}_p95_tail"),
                stats.iter().map(|s| float(s.metrics[m].1.p95_tail)).collect(),
            ));
            columns.push((format!("{name}_worst"), stats.iter().map(|s| float(s.metrics[m].1.worst)).collect()));
        }
    }
    columns
}
