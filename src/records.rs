//! The records every layer passes on: a blade's sample at one time (what the solver gives and
//! the histories hold) and a case's metrics and status (what the sweep gives and the cases
//! table holds). They depend on nothing, so the solver, the batch engine and the output
//! writers all use them without depending on each other.

use serde::{Deserialize, Serialize};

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
