//! Studies over a sweep's grid (docs/studies.md): a search per grid point for the decision
//! variables that minimise an objective (`[optimize]`), the strike probability over random
//! inputs (`[monte_carlo]`), or both (the robust timing: the search minimises a statistic of
//! the samples).
//!
//! Every grid point's search runs argmin's solver on its own thread, but the solver's cost
//! calls only ask: the coordinator waits until every live search has asked for its next point
//! (or finished), runs all those points' cases as lanes of one batch of the sweep's backend,
//! and answers. A study therefore costs a few batches per evaluation, not one run per
//! evaluation. The searches are deterministic, so a resumed study replays them, answering from
//! the rows an earlier run left (`StudySink::finished_rows`) until it reaches new points.

use super::engine::{SweepPlan, SweepProgress};
use super::grid::CaseSpec;
use crate::error::{Error, Result};
use crate::input::study::{Constraint, Method, MonteCarlo, Objective, Optimize, Statistic};
use crate::input::sweep::Sweep;
use crate::records::{
    CaseMetrics, CaseRow, CaseStatus, SweepRunner, STRATEGY_COLUMN, THRESHOLD_COLUMN, WIND_COLUMN,
    WOD_COLUMN,
};
use argmin::core::{CostFunction, Executor, State, TerminationReason};
use argmin::solver::brent::BrentOpt;
use argmin::solver::goldensectionsearch::GoldenSectionSearch;
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};
use std::collections::HashMap;
use std::sync::mpsc;

/// What a search sees of a point whose objective cannot be judged (a failed run): worse than
/// any real value, finite so that the solvers' arithmetic stays defined.
const FAILED_VALUE: f64 = 1e12;
/// Added, with the constraints' violation, to an infeasible point's objective.
const INFEASIBLE_PENALTY: f64 = 1e6;
/// Grid points searched at once: each search holds a thread, mostly asleep.
const SEARCHES_AT_ONCE: usize = 512;
/// The Nelder–Mead simplex's first steps from the start, as a fraction of each bound's range.
const SIMPLEX_STEP: f64 = 0.1;

/// The statistics of one grid point's samples (at its optimum, in a robust study).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampleStatistics {
    pub samples: usize,
    /// Samples whose run failed: left out of the numbers below.
    pub failed: usize,
    pub strikes: usize,
    /// strikes / (samples − failed).
    pub strike_probability: f64,
    /// Wilson score interval at the study's confidence.
    pub probability_lower: f64,
    pub probability_upper: f64,
    /// Per metric of [`SAMPLED_METRICS`].
    pub metrics: Vec<(&'static str, MetricSummary)>,
}

/// A metric over a grid point's samples. The tail and the worst are taken in the metric's bad
/// direction: for the (negative) downward deflection the 5th percentile and the minimum.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MetricSummary {
    pub mean: f64,
    /// The value 5 % of the samples are worse than.
    pub p95_tail: f64,
    pub worst: f64,
}

/// The metrics summarised over samples, and whether low values are the bad ones.
pub const SAMPLED_METRICS: [(&str, bool); 5] = [
    ("tip_down_pct_r", true),
    ("tip_up_pct_r", false),
    ("flap_angle_max_deg", false),
    ("flap_angle_min_deg", true),
    ("flap_link_force_max_n", false),
];

/// One evaluation of a search: a point and what it gave.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    pub evaluation: usize,
    pub variables: Vec<f64>,
    /// The objective (NaN when a run failed).
    pub objective: f64,
    /// How far past their limits the constraints are, summed (0 when feasible).
    pub violation: f64,
    pub feasible: bool,
    /// One of `[optimize] reference`.
    pub reference: bool,
}

/// A grid point's search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Search {
    pub evaluations: Vec<Evaluation>,
    /// The best feasible evaluation (or, with none feasible, the least infeasible).
    pub best: Option<usize>,
    /// The best reference evaluation.
    pub best_reference: Option<usize>,
    /// The solver stopped on its tolerance (not on the budget or an error).
    pub converged: bool,
    /// Why the search stopped.
    pub stop_reason: String,
}

/// A grid point's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridResult {
    pub grid_index: usize,
    pub grid_id: String,
    /// The grid point's axis values and the report's columns (wind, WOD, manoeuvre, …).
    pub axis_values: Vec<(String, toml::Value)>,
    pub search: Option<Search>,
    pub statistics: Option<SampleStatistics>,
}

impl GridResult {
    /// The search's best evaluation.
    pub fn best(&self) -> Option<&Evaluation> {
        let s = self.search.as_ref()?;
        s.best.map(|b| &s.evaluations[b])
    }

    /// The best of the reference evaluations.
    pub fn best_reference(&self) -> Option<&Evaluation> {
        let s = self.search.as_ref()?;
        s.best_reference.map(|b| &s.evaluations[b])
    }
}

/// Where a running study's rows go; the results folder is `output::study`'s.
pub trait StudySink {
    /// The rows of runs an earlier run of the same study finished.
    fn finished_rows(&mut self) -> Result<Vec<CaseRow>>;
    fn start(&mut self, runner: &SweepRunner, rows: &[CaseRow]) -> Result<()>;
    /// After each batch: every run's row so far, in the order they ran (the table sorts them).
    fn batch(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()>;
    /// Every run's row and every grid point's result.
    fn finish(&mut self, rows: &[CaseRow], results: &[GridResult], run: &StudyRun) -> Result<()>;
}

/// How a study ran.
#[derive(Debug, Serialize)]
pub struct StudyRun {
    pub name: String,
    pub grid_points: usize,
    /// Case runs (a candidate with Monte Carlo is one run per sample).
    pub runs: usize,
    pub runs_resumed: usize,
    pub runs_failed: usize,
    /// Batches the coordinator ran (each a lockstep step of every live search).
    pub batches: usize,
    #[serde(flatten)]
    pub runner: SweepRunner,
    pub wall_time_s: f64,
}

impl std::fmt::Display for StudyRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {} grid points, {} runs ({} resumed, {} failed) in {} batches on {} in {:.1} s",
            self.name,
            self.grid_points,
            self.runs,
            self.runs_resumed,
            self.runs_failed,
            self.batches,
            self.runner,
            self.wall_time_s
        )
    }
}

/// The `q` quantile of `values` (sorted ascending, finite, not empty), interpolating linearly
/// between order statistics (Hyndman & Fan's type 7, numpy's default).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The Wilson score interval of `successes` in `trials` at two-sided `confidence` (Wilson
/// 1927): unlike the normal approximation it stays in [0, 1] and is not empty at 0 or n
/// successes, which is where a SHOL's cells mostly lie.
pub fn wilson_interval(successes: usize, trials: usize, confidence: f64) -> (f64, f64) {
    if trials == 0 {
        return (0.0, 1.0);
    }
    let z = Normal::standard().inverse_cdf(0.5 + confidence / 2.0);
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2n = z * z / n;
    let centre = (p + z2n / 2.0) / (1.0 + z2n);
    let half = z / (1.0 + z2n) * (p * (1.0 - p) / n + z2n / (4.0 * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The statistics of one grid point's sample rows.
pub fn sample_statistics(rows: &[&CaseRow], mc: &MonteCarlo) -> SampleStatistics {
    let ok: Vec<&CaseMetrics> = rows
        .iter()
        .filter(|r| r.status == CaseStatus::Ok)
        .map(|r| &r.metrics)
        .collect();
    let strikes = ok.iter().filter(|m| m.tunnel_strike).count();
    let (lower, upper) = wilson_interval(strikes, ok.len(), mc.confidence);
    let metrics = SAMPLED_METRICS
        .iter()
        .map(|&(name, low_is_bad)| {
            let expr = crate::input::study::MetricExpr { metric: name, abs: false };
            let mut values: Vec<f64> = ok.iter().map(|m| expr.value(m)).collect();
            values.sort_by(f64::total_cmp);
            if values.is_empty() {
                let nan = f64::NAN;
                return (name, MetricSummary { mean: nan, p95_tail: nan, worst: nan });
            }
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let (p95_tail, worst) = if low_is_bad {
                (quantile(&values, 0.05), values[0])
            } else {
                (quantile(&values, 0.95), values[values.len() - 1])
            };
            (name, MetricSummary { mean, p95_tail, worst })
        })
        .collect();
    SampleStatistics {
        samples: rows.len(),
        failed: rows.len() - ok.len(),
        strikes,
        strike_probability: if ok.is_empty() {
            f64::NAN
        } else {
            strikes as f64 / ok.len() as f64
        },
        probability_lower: lower,
        probability_upper: upper,
        metrics,
    }
}

/// An objective's value over one candidate's rows (one row, or its samples). Failed samples are
/// left out, as [`sample_statistics`] leaves them out; NaN when every run failed, since a search
/// cannot weigh a point it does not know.
pub fn objective_value(objective: &Objective, rows: &[&CaseRow]) -> f64 {
    let rows: Vec<&CaseRow> = rows.iter().copied().filter(|r| r.status == CaseStatus::Ok).collect();
    if rows.is_empty() {
        return f64::NAN;
    }
    match objective {
        Objective::Case(expr) => expr.value(&rows[0].metrics),
        Objective::StrikeProbability => {
            rows.iter().filter(|r| r.metrics.tunnel_strike).count() as f64 / rows.len() as f64
        }
        Objective::Sampled(stat, expr) => {
            let mut values: Vec<f64> = rows.iter().map(|r| expr.value(&r.metrics)).collect();
            values.sort_by(f64::total_cmp);
            match stat {
                Statistic::Mean => values.iter().sum::<f64>() / values.len() as f64,
                Statistic::P95 => quantile(&values, 0.95),
                Statistic::Max => values[values.len() - 1],
            }
        }
    }
}

/// What the search minimises: the objective, plus a penalty where a constraint fails that
/// grows with the objective's own size, so that it outweighs any feasible value of that scale.
fn search_value(objective: f64, violation: f64) -> f64 {
    if !objective.is_finite() || !violation.is_finite() {
        FAILED_VALUE
    } else if violation > 0.0 {
        objective + INFEASIBLE_PENALTY * (1.0 + objective.abs()) * (1.0 + violation)
    } else {
        objective
    }
}

fn violation(constraints: &[Constraint], rows: &[&CaseRow]) -> f64 {
    constraints
        .iter()
        .map(|c| c.violation(objective_value(&c.objective, rows)))
        .sum()
}

/// A search's request: the points whose values it needs, and where to send them.
struct Ask {
    search: usize,
    points: Vec<Vec<f64>>,
    reply: mpsc::Sender<Vec<f64>>,
}

enum Message {
    Ask(Ask),
    Done {
        search: usize,
        converged: bool,
        reason: String,
    },
}

/// The cost function a search's solver sees: each call asks the coordinator and waits. A
/// point asked again (the simplex revisits its vertices) is answered from `known` without asking.
struct Candidates {
    search: usize,
    asks: mpsc::Sender<Message>,
    bounds: Vec<(f64, f64)>,
    known: std::cell::RefCell<HashMap<Vec<u64>, f64>>,
}

/// The reason a search stops when its next points would pass `max_evaluations`.
const BUDGET_SPENT: &str = "evaluation budget spent";

impl Candidates {
    fn values(&self, points: Vec<Vec<f64>>) -> std::result::Result<Vec<f64>, argmin::core::Error> {
        let key = |p: &[f64]| p.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        let fresh: Vec<Vec<f64>> = {
            let known = self.known.borrow();
            let mut fresh: Vec<Vec<f64>> = Vec::new();
            for p in &points {
                if !known.contains_key(&key(p)) && !fresh.contains(p) {
                    fresh.push(p.clone());
                }
            }
            fresh
        };
        if !fresh.is_empty() {
            let (reply, answer) = mpsc::channel();
            self.asks
                .send(Message::Ask(Ask {
                    search: self.search,
                    points: fresh.clone(),
                    reply,
                }))
                .map_err(|_| argmin::core::Error::msg("the study stopped"))?;
            // An empty answer: the budget is spent; no answer: the study stopped.
            let values = answer
                .recv()
                .map_err(|_| argmin::core::Error::msg("the study stopped"))?;
            if values.len() != fresh.len() {
                return Err(argmin::core::Error::msg(BUDGET_SPENT));
            }
            let mut known = self.known.borrow_mut();
            for (p, v) in fresh.iter().zip(values) {
                known.insert(key(p), v);
            }
        }
        let known = self.known.borrow();
        Ok(points.iter().map(|p| known[&key(p)]).collect())
    }

    /// A point outside the bounds is evaluated at the nearest point inside and penalised by
    /// its distance from it, so that the simplex walks back in.
    fn bounded_value(&self, point: &[f64]) -> std::result::Result<f64, argmin::core::Error> {
        let inside: Vec<f64> = point
            .iter()
            .zip(&self.bounds)
            .map(|(x, (lo, hi))| x.clamp(*lo, *hi))
            .collect();
        let outside: f64 = point
            .iter()
            .zip(&inside)
            .zip(&self.bounds)
            .map(|((x, c), (lo, hi))| (x - c).abs() / (hi - lo))
            .sum();
        let value = self.values(vec![inside])?[0];
        Ok(if outside > 0.0 {
            value + INFEASIBLE_PENALTY * (1.0 + value.abs()) * (1.0 + outside)
        } else {
            value
        })
    }
}

/// One variable, searched in the coordinate u with x = origin + u·width.
struct ScalarProblem<'a> {
    candidates: &'a Candidates,
    origin: f64,
    width: f64,
}

impl CostFunction for ScalarProblem<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, u: &f64) -> std::result::Result<f64, argmin::core::Error> {
        self.candidates.bounded_value(&[self.origin + u * self.width])
    }
}

struct VectorProblem<'a>(&'a Candidates);

impl CostFunction for VectorProblem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        self.0.bounded_value(x)
    }
}

/// One grid point's search, on its thread: the reference points in one request (or, without
/// any, the bounds' centre), then the method. Returns whether it converged and why it stopped.
fn run_search(problem: &Candidates, optimize: &Optimize) -> (bool, String) {
    let centre: Vec<f64> = problem.bounds.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect();
    let first = if optimize.reference.is_empty() {
        vec![centre.clone()]
    } else {
        optimize.reference.clone()
    };
    let values = match problem.values(first.clone()) {
        Ok(v) => v,
        Err(e) => return (false, e.to_string()),
    };
    // The best reference point (the first listed of equals); with every one failed nothing
    // tells where to look, and the search takes the whole bounds.
    let all_failed = values.iter().all(|v| *v >= FAILED_VALUE);
    let best = (!optimize.reference.is_empty() && !all_failed)
        .then(|| {
            (0..values.len())
                .min_by(|&a, &b| values[a].total_cmp(&values[b]))
                .map(|i| first[i].clone())
        })
        .flatten();
    let budget = optimize.max_evaluations.saturating_sub(first.len()) as u64;
    if budget == 0 {
        return (false, BUDGET_SPENT.into());
    }
    let (lo, hi) = problem.bounds[0];
    let outcome: std::result::Result<Option<TerminationReason>, argmin::core::Error> = match optimize.method
    {
        Method::Brent | Method::GoldenSection => {
            // The bracket around the best reference point: up to its neighbours among the
            // reference points (the bounds beyond the outermost).
            let (a, b) = match &best {
                None => (lo, hi),
                Some(x) => {
                    let x = x[0];
                    let points = optimize.reference.iter().map(|p| p[0]);
                    (
                        points.clone().filter(|&v| v < x).fold(lo, f64::max),
                        points.filter(|&v| v > x).fold(hi, f64::min),
                    )
                }
            };
            if b - a <= optimize.tolerance {
                return (true, "the reference points bracket the optimum within the tolerance".into());
            }
            if optimize.method == Method::Brent {
                // Brent starts at its own golden-section point of the bracket and stops when
                // the bracket is within 4t of its best point.
                let solver = BrentOpt::new(a, b).set_tolerance(f64::EPSILON.sqrt() * 1e-3, optimize.tolerance / 4.0);
                Executor::new(ScalarProblem { candidates: problem, origin: 0.0, width: 1.0 }, solver)
                    .configure(|s| s.max_iters(budget))
                    .run()
                    .map(|r| r.state().get_termination_reason().cloned())
            } else {
                // argmin's golden section stops on a width relative to |x|, which never comes
                // near an optimum at 0: it searches u ∈ [1, 2] (x = a + (u − 1)·(b − a)), where
                // |x₁| + |x₂| ≈ 3, so that the width in x is `tolerance`.
                let width = b - a;
                let relative = optimize.tolerance / (3.0 * width);
                let start = best.as_ref().map_or(1.5, |x| 1.0 + (x[0] - a) / width);
                match GoldenSectionSearch::new(1.0, 2.0).and_then(|g| g.with_tolerance(relative)) {
                    Err(e) => Err(e),
                    Ok(solver) => Executor::new(ScalarProblem { candidates: problem, origin: a - width, width }, solver)
                        .configure(|s| s.param(start.clamp(1.0, 2.0)).max_iters(budget))
                        .run()
                        .map(|r| r.state().get_termination_reason().cloned()),
                }
            }
        }
        Method::NelderMead => {
            let start = best.unwrap_or(centre);
            let mut simplex = vec![start.clone()];
            for (d, (lo, hi)) in problem.bounds.iter().enumerate() {
                let mut vertex = start.clone();
                let step = SIMPLEX_STEP * (hi - lo);
                vertex[d] = if vertex[d] + step <= *hi { vertex[d] + step } else { vertex[d] - step };
                simplex.push(vertex);
            }
            // argmin's Nelder–Mead cannot stop while it evaluates its first simplex: the
            // simplex is asked for here, in one request, so that its start never has to.
            if let Err(e) = problem.values(simplex.clone()) {
                return (false, e.to_string());
            }
            match NelderMead::new(simplex).with_sd_tolerance(optimize.tolerance) {
                Err(e) => Err(e),
                Ok(solver) => Executor::new(VectorProblem(problem), solver)
                    .configure(|s| s.max_iters(optimize.max_evaluations as u64))
                    .run()
                    .map(|r| r.state().get_termination_reason().cloned()),
            }
        }
    };
    match outcome {
        Ok(Some(TerminationReason::SolverConverged | TerminationReason::TargetCostReached)) => {
            (true, "converged".into())
        }
        Ok(Some(reason)) => (false, reason.text().to_string()),
        Ok(None) => (false, "not terminated".into()),
        Err(e) => (false, e.to_string()),
    }
}

/// One search's bookkeeping on the coordinator's side.
#[derive(Default)]
struct SearchLog {
    evaluations: Vec<Evaluation>,
    /// Row indices of each evaluation's runs.
    rows: Vec<Vec<usize>>,
    converged: bool,
    stop_reason: String,
}

/// Runs a study sweep: every grid point's search (or its samples alone), in lockstep batches.
pub fn run_study(
    plan: &SweepPlan,
    sink: &mut dyn StudySink,
    progress: &dyn SweepProgress,
) -> Result<(StudyRun, Vec<GridResult>)> {
    let sweep = plan.sweep();
    let grid_points = sweep.case_count();
    let samples = sweep.monte_carlo.as_ref().map_or(1, |mc| mc.samples);
    let evaluations = sweep.optimize.as_ref().map_or(1, |o| o.max_evaluations);
    let stride = evaluations * samples;

    let mut finished: HashMap<usize, CaseRow> = sink
        .finished_rows()?
        .into_iter()
        .map(|r| (r.index, r))
        .collect();
    let runner = plan.runner();
    let mut rows: Vec<CaseRow> = Vec::new();
    sink.start(&runner, &rows)?;
    let lane_steps = plan.lane_steps();
    progress.start(lane_steps.iter().sum::<u64>().saturating_mul(stride as u64));

    let mut study = Coordinator {
        plan,
        sweep,
        sink,
        progress,
        rows: &mut rows,
        finished: &mut finished,
        stride,
        samples,
        position: HashMap::new(),
        grids: HashMap::new(),
        resumed: 0,
        failed: 0,
        batches: 0,
    };
    let mut logs: Vec<SearchLog> = (0..grid_points).map(|_| SearchLog::default()).collect();
    match &sweep.optimize {
        None => {
            // Samples alone: every grid point's runs, in batches.
            let all: Vec<(usize, Vec<f64>)> = (0..grid_points).map(|g| (g, Vec::new())).collect();
            for chunk in all.chunks(plan.batch_cases().div_ceil(samples).max(1)) {
                study.evaluate(chunk, &mut logs)?;
            }
        }
        Some(optimize) => {
            for wave in (0..grid_points).collect::<Vec<_>>().chunks(SEARCHES_AT_ONCE) {
                study.search_wave(wave, optimize, &mut logs)?;
            }
        }
    }
    let Coordinator {
        resumed,
        failed,
        batches,
        ..
    } = study;
    progress.finish();

    let by_index: HashMap<usize, &CaseRow> = rows.iter().map(|r| (r.index, r)).collect();
    let results: Vec<GridResult> = logs
        .into_iter()
        .enumerate()
        .map(|(g, log)| grid_result(sweep, g, log, &by_index))
        .collect();
    let run = StudyRun {
        name: sweep.name.clone(),
        grid_points,
        runs: rows.len(),
        runs_resumed: resumed,
        runs_failed: failed,
        batches,
        runner,
        wall_time_s: plan.elapsed_s(),
    };
    sink.finish(&rows, &results, &run)?;
    Ok((run, results))
}

fn grid_result(
    sweep: &Sweep,
    g: usize,
    log: SearchLog,
    rows: &HashMap<usize, &CaseRow>,
) -> GridResult {
    let grid = sweep.case(g);
    let rows_of = |e: usize| -> Vec<&CaseRow> {
        log.rows
            .get(e)
            .map(|r| r.iter().filter_map(|i| rows.get(i).copied()).collect())
            .unwrap_or_default()
    };
    let axis_values = rows_of(0)
        .first()
        .map_or_else(|| grid.axis_values.clone(), |r| grid_columns(sweep, &grid, r));
    let search = sweep.optimize.as_ref().map(|_| {
        // Feasible points by their objective, then the others by how far they miss the
        // constraints, then the failed ones.
        let better = |a: &Evaluation, b: &Evaluation| {
            let key = |e: &Evaluation| {
                let rank = if e.feasible { 0 } else if e.objective.is_finite() { 1 } else { 2 };
                (rank, if e.feasible { e.objective } else { e.violation })
            };
            let (ka, kb) = (key(a), key(b));
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        };
        let best = (0..log.evaluations.len())
            .min_by(|&a, &b| better(&log.evaluations[a], &log.evaluations[b]));
        let best_reference = (0..log.evaluations.len())
            .filter(|&e| log.evaluations[e].reference)
            .min_by(|&a, &b| better(&log.evaluations[a], &log.evaluations[b]));
        Search {
            evaluations: log.evaluations.clone(),
            best,
            best_reference,
            converged: log.converged,
            stop_reason: log.stop_reason.clone(),
        }
    });
    let statistics = sweep.monte_carlo.as_ref().map(|mc| {
        let at = search.as_ref().map_or(Some(0), |s| s.best);
        sample_statistics(&at.map(rows_of).unwrap_or_default(), mc)
    });
    GridResult {
        grid_index: g,
        grid_id: grid.id,
        axis_values,
        search,
        statistics,
    }
}

/// A grid point's columns from its first run's row: its axes and the report's columns, less
/// what the study sets per run. A report column computed from a study key is the grid point's
/// own value where it has one (wind, WOD: the polar's place), NaN where it has none (a drawn
/// strike threshold), and left out for the strategy label, which names the searched values.
fn grid_columns(sweep: &Sweep, grid: &CaseSpec, run: &CaseRow) -> Vec<(String, toml::Value)> {
    let study_keys: Vec<&str> = study_columns(sweep);
    let studied = |source: &str| study_keys.iter().any(|k| k.starts_with(source));
    run.axis_values
        .iter()
        .filter(|(k, _)| !study_keys.contains(&k.as_str()))
        .filter(|(k, _)| !(k == STRATEGY_COLUMN && (studied("actuat"))))
        .map(|(k, v)| {
            let source = match k.as_str() {
                WIND_COLUMN => "environment.wind_kn",
                WOD_COLUMN => "environment.wod_deg",
                THRESHOLD_COLUMN => "output.strike_threshold_pct_r",
                _ => return (k.clone(), v.clone()),
            };
            if !studied(source) {
                return (k.clone(), v.clone());
            }
            let own = crate::batch::engine::table_value(&grid.table, source)
                .and_then(crate::records::number)
                .unwrap_or(f64::NAN);
            (k.clone(), toml::Value::Float(own))
        })
        .collect()
}

/// The columns a study adds to a run's row ([`Sweep::candidate`]).
pub fn study_columns(sweep: &Sweep) -> Vec<&str> {
    let mut keys = Vec::new();
    if let Some(opt) = &sweep.optimize {
        keys.push("evaluation");
        keys.extend(opt.variables.iter().map(|v| v.key.as_str()));
    }
    if let Some(mc) = &sweep.monte_carlo {
        keys.push("sample");
        keys.extend(mc.draws.iter().map(|d| d.key.as_str()));
    }
    keys
}

struct Coordinator<'a> {
    plan: &'a SweepPlan,
    sweep: &'a Sweep,
    sink: &'a mut dyn StudySink,
    progress: &'a dyn SweepProgress,
    rows: &'a mut Vec<CaseRow>,
    finished: &'a mut HashMap<usize, CaseRow>,
    stride: usize,
    samples: usize,
    /// Where each run's row is in `rows`, by its index.
    position: HashMap<usize, usize>,
    /// Grid points' cases, built once.
    grids: HashMap<usize, CaseSpec>,
    resumed: usize,
    failed: usize,
    batches: usize,
}

impl Coordinator<'_> {
    /// Runs the candidates (grid point, variables) as one batch (chunked to the backend),
    /// each with its samples, appending an evaluation to each one's log; rows an earlier run
    /// left are taken instead of running. Returns each candidate's search value.
    fn evaluate(&mut self, candidates: &[(usize, Vec<f64>)], logs: &mut [SearchLog]) -> Result<Vec<f64>> {
        let mut specs: Vec<CaseSpec> = Vec::new();
        let mut row_lists: Vec<Vec<usize>> = Vec::new();
        // A search may ask for several points at once (its reference points).
        let mut asked: HashMap<usize, usize> = HashMap::new();
        for (g, values) in candidates {
            let earlier = asked.entry(*g).or_default();
            let e = logs[*g].evaluations.len() + *earlier;
            *earlier += 1;
            if e * self.samples >= self.stride {
                return Err(Error::output(&self.sweep.file, format!("grid point {g} asked past its evaluation budget")));
            }
            let grid = self
                .grids
                .entry(*g)
                .or_insert_with(|| self.sweep.case(*g))
                .clone();
            let mut list = Vec::new();
            for s in 0..self.samples {
                let row = g * self.stride + e * self.samples + s;
                let spec = self.sweep.candidate(&grid, row, e, values, s, None);
                match self.finished.remove(&row) {
                    Some(done) if done.axis_values.starts_with(&spec.axis_values) => {
                        self.resumed += 1;
                        self.push_row(done);
                    }
                    Some(_) => {
                        return Err(Error::output(
                            &self.sweep.file,
                            format!(
                                "the resumed run {} is not the point this search asks for: the \
                                 folder holds another study's runs; run without --resume",
                                spec.id
                            ),
                        ))
                    }
                    None => specs.push(spec),
                }
                list.push(row);
            }
            row_lists.push(list);
        }
        for chunk in specs.chunks(self.plan.batch_cases()) {
            for (row, _runs) in self.plan.run_batch(chunk, self.progress)? {
                self.push_row(row);
            }
            self.batches += 1;
            self.sink.batch(self.rows, self.plan.elapsed_s())?;
        }
        let mut values = Vec::with_capacity(candidates.len());
        for ((g, point), list) in candidates.iter().zip(row_lists) {
            let rows: Vec<&CaseRow> = list.iter().map(|i| &self.rows[self.position[i]]).collect();
            let (objective, violation) = match &self.sweep.optimize {
                Some(opt) => (objective_value(&opt.objective, &rows), violation(&opt.constraints, &rows)),
                None => (f64::NAN, 0.0),
            };
            let log = &mut logs[*g];
            let evaluation = log.evaluations.len();
            let reference = self
                .sweep
                .optimize
                .as_ref()
                .is_some_and(|o| evaluation < o.reference.len());
            log.evaluations.push(Evaluation {
                evaluation,
                variables: point.clone(),
                objective,
                violation,
                feasible: objective.is_finite() && violation == 0.0,
                reference,
            });
            log.rows.push(list);
            values.push(search_value(objective, violation));
        }
        // Of the most runs the study may take: searches that converge early take fewer.
        let budget = self.sweep.case_count() * self.stride;
        self.progress.cases(self.rows.len(), budget, self.failed);
        Ok(values)
    }

    /// Rows are kept in the order they came (the table is written sorted); `position` finds
    /// them, so that neither costs more as the study grows.
    fn push_row(&mut self, row: CaseRow) {
        if matches!(row.status, CaseStatus::Failed(_)) {
            self.failed += 1;
        }
        self.position.insert(row.index, self.rows.len());
        self.rows.push(row);
    }

    /// Runs the searches of `wave`'s grid points in lockstep until all have stopped.
    fn search_wave(&mut self, wave: &[usize], optimize: &Optimize, logs: &mut [SearchLog]) -> Result<()> {
        let bounds: Vec<(f64, f64)> = optimize.variables.iter().map(|v| (v.lower, v.upper)).collect();
        let (asks, inbox) = mpsc::channel::<Message>();
        std::thread::scope(|scope| -> Result<()> {
            // Dropped when the coordinator returns, even on an error, so that a search that asks
            // afterwards is told the study stopped instead of waiting for an answer.
            let inbox = inbox;
            for &g in wave {
                let problem = Candidates {
                    search: g,
                    asks: asks.clone(),
                    bounds: bounds.clone(),
                    known: Default::default(),
                };
                std::thread::Builder::new()
                    .name(format!("search-{g}"))
                    .spawn_scoped(scope, move || {
                        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            run_search(&problem, optimize)
                        }))
                        .unwrap_or_else(|_| (false, "the search panicked".into()));
                        let _ = problem.asks.send(Message::Done {
                            search: g,
                            converged: outcome.0,
                            reason: outcome.1,
                        });
                    })
                    .map_err(|e| Error::output(&self.sweep.file, format!("cannot start a search thread: {e}")))?;
            }
            drop(asks);
            let mut live = wave.len();
            while live > 0 {
                let mut pending: Vec<Ask> = Vec::new();
                while pending.len() < live {
                    match inbox.recv() {
                        Ok(Message::Ask(ask)) => pending.push(ask),
                        Ok(Message::Done { search, converged, reason }) => {
                            live -= 1;
                            logs[search].converged = converged;
                            logs[search].stop_reason = reason;
                        }
                        Err(_) => {
                            return Err(Error::output(&self.sweep.file, "a search thread stopped without a word"))
                        }
                    }
                }
                if pending.is_empty() {
                    break;
                }
                // Every point asked is new (the searches answer revisits themselves); a request
                // that would pass the budget is answered with nothing, which ends its search.
                let mut candidates: Vec<(usize, Vec<f64>)> = Vec::new();
                let mut answers: Vec<(mpsc::Sender<Vec<f64>>, std::ops::Range<usize>)> = Vec::new();
                for ask in pending {
                    if logs[ask.search].evaluations.len() + ask.points.len() > optimize.max_evaluations {
                        let _ = ask.reply.send(Vec::new());
                        continue;
                    }
                    let at = candidates.len();
                    candidates.extend(ask.points.into_iter().map(|p| (ask.search, p)));
                    answers.push((ask.reply, at..candidates.len()));
                }
                let values = self.evaluate(&candidates, logs)?;
                for (reply, range) in answers {
                    let _ = reply.send(values[range].to_vec());
                }
            }
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_published_values() {
        // Newcombe (1998), Statistics in Medicine 17, Table I: 81/263 at 95 % gives
        // 0.2553–0.3662 for the Wilson score interval.
        let (lo, hi) = wilson_interval(81, 263, 0.95);
        assert!((lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4, "{lo} {hi}");
        // 0 of 10: [0, 0.2775].
        let (lo, hi) = wilson_interval(0, 10, 0.95);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 5e-4, "{lo} {hi}");
    }

    #[test]
    fn quantile_interpolates_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 0.95), 4.8);
        assert_eq!(quantile(&v, 0.0), 1.0);
    }

    #[test]
    fn penalties_order_points() {
        assert!(search_value(5.0, 0.0) < search_value(1.0, 0.5));
        assert!(search_value(1.0, 0.5) < search_value(f64::NAN, 0.0));
    }
}
