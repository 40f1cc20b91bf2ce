//! The records every layer passes on: a blade's sample at one time (what the solver gives and
//! the histories hold), a case's metrics, status and row (what the sweep gives and the cases
//! table holds), and the sink a running sweep hands its rows to. They depend on no other module
//! but the error type, so the solver, the batch engine and the output writers all use them
//! without depending on each other.

use crate::error::Result;
use serde::{Deserialize, Serialize};
use toml::Value;

/// The quantities the thesis plots (Fig. 9.14, Eq. 9.8), for one blade at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeSample {
    pub time_s: f64,
    pub hub_speed_rad_s: f64,
    pub azimuth_rad: f64,
    /// Tip height above the hub plane (ship z), % R: rigid flap plus elastic deflection.
    pub tip_total_pct_r: f64,
    /// The elastic part alone.
    pub tip_elastic_pct_r: f64,
    pub flap_angle_deg: f64,
    pub lag_angle_deg: f64,
    /// Flapwise (R1 e3) component of the hub's reaction on the flap link.
    pub flap_link_force_n: f64,
    pub root_force_n: [f64; 3],
    pub root_moment_nm: [f64; 3],
    pub tip_twist_deg: f64,
    pub voltage_v: f64,
    /// Penetration of whichever stop is in contact (0 if none).
    pub stop_penetration_m: f64,
}

impl BladeSample {
    /// How many [`BladeSample::values`] there are.
    pub const VALUE_COUNT: usize = 15;

    /// The time and the plotted quantities with their names (the root load by component), to
    /// compare runs.
    pub fn values(&self) -> [(&'static str, f64); Self::VALUE_COUNT] {
        let [f1, f2, f3] = self.root_force_n;
        let [m1, m2, m3] = self.root_moment_nm;
        [
            ("time_s", self.time_s),
            ("tip_total_pct_r", self.tip_total_pct_r),
            ("tip_elastic_pct_r", self.tip_elastic_pct_r),
            ("flap_angle_deg", self.flap_angle_deg),
            ("lag_angle_deg", self.lag_angle_deg),
            ("flap_link_force_n", self.flap_link_force_n),
            ("tip_twist_deg", self.tip_twist_deg),
            ("voltage_v", self.voltage_v),
            ("stop_penetration_m", self.stop_penetration_m),
            ("root_force_n", f1),
            ("root_force_n", f2),
            ("root_force_n", f3),
            ("root_moment_nm", m1),
            ("root_moment_nm", m2),
            ("root_moment_nm", m3),
        ]
    }
}

/// Worst values over the run and over the blades of one case. Signed deflections follow the
/// thesis's plots: downward tip deflection is negative.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CaseMetrics {
    /// Minimum (most downward) total tip transverse displacement, % of the rotor radius (Eq. 9.8).
    pub tip_down_pct_r: f64,
    pub tip_down_time_s: f64,
    /// Maximum (most upward) total tip transverse displacement, %R.
    pub tip_up_pct_r: f64,
    pub tip_up_time_s: f64,
    /// Extremes of the flap hinge angle (positive up).
    pub flap_angle_max_deg: f64,
    pub flap_angle_min_deg: f64,
    /// Largest |lead-lag hinge angle|.
    pub lag_angle_max_deg: f64,
    /// Largest |transverse force| carried by the flap link.
    pub flap_link_force_max_n: f64,
    /// Contact onsets with any stop, summed over the blades.
    pub stop_impacts: u32,
    /// Deepest stop penetration at the contact point.
    pub stop_penetration_max_m: f64,
    /// `tip_down_pct_r` below minus the strike threshold.
    pub tunnel_strike: bool,
    /// The blade (0-based) that gave `tip_down_pct_r`.
    pub worst_blade: u32,
}

impl CaseMetrics {
    /// The real-valued metrics with their names (the cases table's columns), to compare runs.
    pub fn values(&self) -> [(&'static str, f64); 9] {
        [
            ("tip_down_pct_r", self.tip_down_pct_r),
            ("tip_down_time_s", self.tip_down_time_s),
            ("tip_up_pct_r", self.tip_up_pct_r),
            ("tip_up_time_s", self.tip_up_time_s),
            ("flap_angle_max_deg", self.flap_angle_max_deg),
            ("flap_angle_min_deg", self.flap_angle_min_deg),
            ("lag_angle_max_deg", self.lag_angle_max_deg),
            ("flap_link_force_max_n", self.flap_link_force_max_n),
            ("stop_penetration_max_m", self.stop_penetration_max_m),
        ]
    }
}

/// How a case ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", content = "reason", rename_all = "kebab-case")]
pub enum CaseStatus {
    Ok,
    /// The lane stopped; the reason names the time and what did not converge.
    Failed(String),
}

/// Columns every case row carries after its axes: the dimensions of the report.
pub const WIND_COLUMN: &str = "wind_kn";
pub const WOD_COLUMN: &str = "wod_deg";
pub const MANOEUVRE_COLUMN: &str = "manoeuvre";
pub const STRATEGY_COLUMN: &str = "strategy";
pub const THRESHOLD_COLUMN: &str = "strike_threshold_pct_r";

/// One case's row of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRow {
    pub index: usize,
    pub id: String,
    /// The sweep's axis values of the case (by key), then the report's columns
    /// ([`WIND_COLUMN`] …).
    pub axis_values: Vec<(String, Value)>,
    pub metrics: CaseMetrics,
    pub status: CaseStatus,
    /// Lanes the case ran as (one per blade).
    pub lanes: u32,
}

/// The kept samples of a case's blades (`[output] histories`), in blade order.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseHistory {
    pub case_index: usize,
    pub blades: Vec<Vec<BladeSample>>,
}

/// What runs a sweep, once its backend is chosen.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepRunner {
    /// `cpu` or `gpu`.
    pub backend: String,
    /// The GPU adapter, when the backend is `gpu`.
    pub adapter: Option<String>,
    /// The GPU kernel's precision, `f64` or `f32`, when the backend is `gpu`.
    pub precision: Option<String>,
    pub threads: usize,
}

/// `the GPU in f64 (NAME)` or `N threads`, as a run's summary line says what ran it.
impl std::fmt::Display for SweepRunner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (&self.adapter, &self.precision) {
            (Some(a), Some(p)) => write!(f, "the GPU in {p} ({a})"),
            _ => write!(f, "{} threads", self.threads),
        }
    }
}

/// Where a running sweep's rows go. The engine writes no file: it asks the sink for the rows
/// an earlier run finished and hands it every row after each batch, so that what is kept
/// (a results folder, `crate::SweepFolder`; memory) is the caller's choice.
pub trait SweepSink {
    /// The rows an earlier run of the same sweep finished, which this run keeps.
    fn finished_rows(&mut self) -> Result<Vec<CaseRow>>;
    /// The sweep starts on `runner`, with `rows` (from [`SweepSink::finished_rows`]) done.
    fn start(&mut self, runner: &SweepRunner, rows: &[CaseRow]) -> Result<()>;
    /// After each batch: every row so far in case order, and the kept histories so far when
    /// this batch added one; `wall_time_s` since the sweep was loaded.
    fn batch(
        &mut self,
        rows: &[CaseRow],
        histories: Option<&[CaseHistory]>,
        wall_time_s: f64,
    ) -> Result<()>;
    /// The last batch is done: every row in case order.
    fn finish(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()>;
}

/// A TOML number (float or integer) as f64.
pub fn number(value: &Value) -> Option<f64> {
    value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
}
