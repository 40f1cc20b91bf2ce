//! The sweep engine (docs/sweeps.md): a sweep file expanded into cases, every case built and
//! checked before any work (and built again by the batch that runs it, so that only one batch
//! of cases is held), its blades run as lanes on all cores (rayon), and the rows handed to a
//! [`SweepSink`] after each batch (the results folder is `output::folder`'s; the engine writes
//! no file and prints nothing). `--backend` picks the CPU reference or the GPU lockstep backend
//! (`batch::backend`).
//!
//! The CPU backend runs each lane's generalized-α march on its own (its own Newton iterations
//! and step halving): lanes share nothing once built, so this is the lockstep engine's result
//! lane by lane, with no per-step synchronisation to pay for on the CPU. A lane that fails marks
//! its case failed, with the reason, and the batch goes on.

use super::backend::{Backend, BackendChoice, GpuPrecision, LaneJob, SweepBackend};
use super::gpu::AdapterChoice;
use super::case::{BladeRun, Case};
use super::grid::CaseSpec;
use super::metrics::MetricAccumulator;
use super::shard::{self, CaseCost, Shard};
use crate::error::{Error, Result};
use crate::input::case::CASE_SECTIONS;
use crate::input::sweep::Sweep;
use crate::records::{
    number, CaseHistory, CaseMetrics, CaseRow, CaseStatus, SweepRunner, SweepSink,
    MANOEUVRE_COLUMN, STRATEGY_COLUMN, THRESHOLD_COLUMN, WIND_COLUMN, WOD_COLUMN,
};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
use toml::Value;

/// Cases per GPU batch (its lanes step in lockstep; the backend chunks them to the adapter).
const GPU_BATCH_CASES: usize = 2048;

#[derive(Clone, Debug, Default)]
pub struct SweepOptions {
    /// Worker threads; default all cores.
    pub threads: Option<usize>,
    pub backend: BackendChoice,
    /// The GPU kernel's precision (ignored on the CPU).
    pub gpu_precision: GpuPrecision,
    /// The GPU adapter to open instead of the best ranked one (`--adapter`).
    pub adapter: Option<AdapterChoice>,
    /// Run only this shard's cases (`--shard K/N`).
    pub shard: Option<Shard>,
}

/// How a sweep ran; its rows went to the sink.
#[derive(Debug, Serialize)]
pub struct SweepRun {
    pub name: String,
    /// The shard that ran, when the sweep was split.
    pub shard: Option<Shard>,
    /// The cases this run covers: the sweep's, or its shard's.
    pub cases_total: usize,
    /// Cases the sink had finished (`--resume`).
    pub cases_resumed: usize,
    pub cases_failed: usize,
    pub lanes_run: usize,
    #[serde(flatten)]
    pub runner: SweepRunner,
    /// Since the sweep was prepared (loading and checking its cases included).
    pub wall_time_s: f64,
}

impl std::fmt::Display for SweepRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}{}: {} cases ({} resumed, {} failed), {} lanes on {} in {:.1} s",
            self.name,
            self.shard.map_or(String::new(), |s| format!(" shard {s}")),
            self.cases_total,
            self.cases_resumed,
            self.cases_failed,
            self.lanes_run,
            self.runner,
            self.wall_time_s
        )
    }
}

/// A case of the sweep, built from its table; relative paths resolve against the base's folder.
pub fn build_case(sweep: &Sweep, spec: &CaseSpec) -> Result<Case> {
    let path = sweep.base_dir.join(format!("{}.toml", spec.id));
    let mut case = Case::from_table(&path, spec.table.clone())?;
    case.name = format!("{}/{}", sweep.name, spec.id);
    Ok(case)
}

/// The value at a dotted key of a case table, if it is there.
pub fn table_value<'a>(table: &'a toml::Table, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut value = table.get(parts.next()?)?;
    for p in parts {
        value = value.as_table()?.get(p)?;
    }
    Some(value)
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
        "dc" => match table_value(table, "actuation.voltage_v").and_then(number) {
            Some(v) if v != 2000.0 => format!("dc-{actuator}-{v}v"),
            _ => format!("dc-{actuator}"),
        },
        "dynamic" => {
            let m = table_value(table, "actuation.switch_multiplier").and_then(number).unwrap_or(1.0);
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
            Value::Float(table_value(t, "environment.wind_kn").and_then(number).unwrap_or(0.0)),
        ),
        (
            WOD_COLUMN.into(),
            Value::Float(table_value(t, "environment.wod_deg").and_then(number).unwrap_or(0.0)),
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

/// What the engine needs of a case before it builds it for its batch.
#[derive(Clone, Debug)]
struct CaseSize {
    blades: usize,
    steps: usize,
    manoeuvre: String,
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

/// A sweep ready to run: loaded, every case built and checked, its backend chosen. Preparing
/// touches no file, so a sweep that cannot run leaves its output folder as it was.
pub struct SweepPlan {
    sweep: Sweep,
    sizes: Vec<CaseSize>,
    /// The cases to run, in index order: all, or the shard's.
    selected: Vec<usize>,
    shard: Option<Shard>,
    backend: SweepBackend,
    /// Why the backend is not the one asked for, when it is not.
    backend_notice: Option<String>,
    pool: rayon::ThreadPool,
    threads: usize,
    started: std::time::Instant,
}

impl SweepPlan {
    /// Loads a sweep file, builds every case once to check it (keeping only its size: a batch
    /// builds its cases again when it runs them, so that a sweep holds one batch of cases at a
    /// time however many it has) and picks the backend on the first case.
    pub fn prepare(path: &Path, options: &SweepOptions) -> Result<SweepPlan> {
        let started = std::time::Instant::now();
        let sweep = Sweep::load(path, &CASE_SECTIONS)?;
        let sizes: Vec<std::sync::OnceLock<CaseSize>> = (0..sweep.case_count())
            .map(|_| Default::default())
            .collect();
        if options.shard.is_some() && sweep.has_study() {
            return Err(Error::output(
                path,
                "a sweep with [optimize] or [monte_carlo] runs in one process: --shard splits \
                 plain grids only",
            ));
        }
        sweep.validate(|spec| {
            let probes = sweep.probes(spec);
            for probe in &probes[1..] {
                build_case(&sweep, probe)?;
            }
            let case = build_case(&sweep, &probes[0])?;
            let _ = sizes[spec.index].set(CaseSize {
                blades: case.rotor.blades,
                steps: case.steps(),
                manoeuvre: table_value(&spec.table, "manoeuvre.profile")
                    .and_then(Value::as_str)
                    .unwrap_or_default()
                    .to_string(),
            });
            Ok(())
        })?;
        let sizes: Vec<CaseSize> = sizes
            .into_iter()
            .map(|c| c.into_inner().expect("validation built every case"))
            .collect();
        let selected: Vec<usize> = match options.shard {
            None => (0..sizes.len()).collect(),
            Some(shard) => shard::cases_of(
                &sizes
                    .iter()
                    .map(|s| CaseCost {
                        lane_steps: (s.blades * s.steps) as u64,
                        manoeuvre: s.manoeuvre.clone(),
                    })
                    .collect::<Vec<_>>(),
                shard,
            ),
        };
        let first_case = match selected.first() {
            None => None,
            Some(&i) => Some(build_case(&sweep, &sweep.probes(&sweep.case(i))[0])?),
        };
        let threads = options.threads.unwrap_or_else(rayon::current_num_threads);
        if threads == 0 {
            return Err(Error::output(path, "the thread count must be at least 1"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::output(path, format!("cannot start {threads} threads: {e}")))?;
        let (backend, backend_notice) = SweepBackend::select(
            options.backend,
            options.gpu_precision,
            options.adapter.as_ref(),
            first_case.as_slice(),
        )?;
        Ok(SweepPlan {
            sweep,
            sizes,
            selected,
            shard: options.shard,
            backend,
            backend_notice,
            pool,
            threads,
            started,
        })
    }

    /// Seconds since the sweep was prepared (loading and checking its cases included).
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Each case's lane-steps (blades × steps), in case order.
    pub fn lane_steps(&self) -> Vec<u64> {
        self.sizes.iter().map(|s| (s.blades * s.steps) as u64).collect()
    }

    /// The sweep as loaded.
    pub fn sweep(&self) -> &Sweep {
        &self.sweep
    }

    /// The shard this plan runs, with its cases in index order; `None` for the whole sweep.
    pub fn shard(&self) -> Option<(Shard, &[usize])> {
        self.shard.map(|s| (s, self.selected.as_slice()))
    }

    /// What will run the sweep.
    pub fn runner(&self) -> SweepRunner {
        SweepRunner {
            backend: self.backend.kind().into(),
            adapter: self.backend.adapter(),
            precision: self.backend.precision().map(String::from),
            threads: self.threads,
        }
    }

    /// Cases per batch: at least two lanes per thread on the CPU, up to [`GPU_BATCH_CASES`] in
    /// lockstep on the GPU. The sink gets the rows after each.
    pub fn batch_cases(&self) -> usize {
        match self.backend {
            SweepBackend::Cpu => (2 * self.threads).max(1),
            SweepBackend::Gpu(_) => GPU_BATCH_CASES,
        }
    }

    /// Runs `specs` (cases of this sweep, or a study's runs of them) as one batch: their blades
    /// as lanes on the pool or in lockstep on the GPU. Returns each case's row and its blades'
    /// runs, in `specs` order; a case whose lane failed has a failed row and no runs.
    pub fn run_batch(
        &self,
        specs: &[CaseSpec],
        progress: &dyn SweepProgress,
    ) -> Result<Vec<(CaseRow, Vec<BladeRun>)>> {
        let sweep = &self.sweep;
        let cases: Vec<Case> = self.pool.install(|| {
            specs
                .par_iter()
                .map(|spec| build_case(sweep, spec))
                .collect::<Result<_>>()
        })?;
        let lanes: Vec<(usize, usize)> = cases
            .iter()
            .enumerate()
            .flat_map(|(i, case)| (0..case.rotor.blades).map(move |b| (i, b)))
            .collect();
        let results: Vec<Result<BladeRun>> = match &self.backend {
            SweepBackend::Cpu => self.pool.install(|| {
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
        Ok(specs
            .iter()
            .zip(&cases)
            .map(|(spec, case)| {
                let blades: Vec<Result<BladeRun>> =
                    results.by_ref().take(case.rotor.blades).collect();
                case_row(spec, case, blades)
            })
            .collect())
    }

    /// Runs the cases `sink` has not finished, batch by batch, handing it every row after each
    /// batch and telling `progress` how it goes.
    pub fn run(&self, sink: &mut dyn SweepSink, progress: &dyn SweepProgress) -> Result<SweepRun> {
        let sweep = &self.sweep;
        if sweep.has_study() {
            return Err(Error::output(
                &sweep.file,
                "is a study ([optimize] or [monte_carlo]): run it with batch::study::run_study",
            ));
        }
        let sizes = &self.sizes;
        let is_selected = |i: usize| self.selected.binary_search(&i).is_ok();
        // In case order, handed to the sink as they are: the batches' rows come in index order,
        // so each lands at (or near) the end.
        let mut rows: Vec<CaseRow> = sink
            .finished_rows()?
            .into_iter()
            .filter(|r| is_selected(r.index))
            .collect();
        rows.sort_by_key(|r| r.index);
        rows.dedup_by_key(|r| r.index);
        // Histories are not in the cases table: a resumed sweep runs its history cases again
        // (deterministic, so their rows come out the same) rather than lose their histories.
        let keep: std::collections::HashSet<&str> =
            sweep.output.histories.iter().map(String::as_str).collect();
        rows.retain(|r| !keep.contains(r.id.as_str()));
        let resumed = rows.len();
        if let Some(notice) = &self.backend_notice {
            progress.notice(notice);
        }
        if let Some(adapter) = self.backend.adapter() {
            progress.notice(&format!("GPU backend on {adapter}"));
        }
        if let Some(notice) = self.backend.precision_notice() {
            progress.notice(&notice);
        }
        let runner = self.runner();
        sink.start(&runner, &rows)?;
        let mut failed = rows
            .iter()
            .filter(|r| matches!(r.status, CaseStatus::Failed(_)))
            .count();

        let todo: Vec<usize> = self
            .selected
            .iter()
            .copied()
            .filter(|&i| rows.binary_search_by_key(&i, |r| r.index).is_err())
            .collect();
        let lanes_total: usize = todo.iter().map(|&i| sizes[i].blades).sum();
        let steps_total: u64 = todo
            .iter()
            .map(|&i| (sizes[i].steps * sizes[i].blades) as u64)
            .sum();
        progress.start(steps_total);
        let mut histories: Vec<CaseHistory> = Vec::new();
        let mut done = resumed;
        for chunk in todo.chunks(self.batch_cases()) {
            let specs: Vec<CaseSpec> = chunk.iter().map(|&i| sweep.case(i)).collect();
            let mut histories_changed = false;
            for (row, runs) in self.run_batch(&specs, progress)? {
                let i = row.index;
                if matches!(row.status, CaseStatus::Failed(_)) {
                    failed += 1;
                }
                if keep.contains(row.id.as_str()) && !runs.is_empty() {
                    histories.push(CaseHistory {
                        case_index: i,
                        blades: runs.into_iter().map(|r| r.samples).collect(),
                    });
                    histories_changed = true;
                }
                let at = rows.partition_point(|r| r.index < i);
                rows.insert(at, row);
                done += 1;
            }
            progress.cases(done, self.selected.len(), failed);
            sink.batch(
                &rows,
                histories_changed.then_some(histories.as_slice()),
                self.started.elapsed().as_secs_f64(),
            )?;
        }
        progress.finish();
        let wall_time_s = self.started.elapsed().as_secs_f64();
        sink.finish(&rows, wall_time_s)?;
        Ok(SweepRun {
            name: sweep.name.clone(),
            shard: self.shard,
            cases_total: self.selected.len(),
            cases_resumed: resumed,
            cases_failed: failed,
            lanes_run: lanes_total,
            runner,
            wall_time_s,
        })
    }
}
