//! Per-case results of one manoeuvre (thesis Eq. 9.8 and Ch. 9's SHOL quantities): what the
//! single-case run prints and what the sweep writes, one row per case, under the same names.

use serde::{Deserialize, Serialize};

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

/// How a case ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", content = "reason", rename_all = "kebab-case")]
pub enum CaseStatus {
    Ok,
    /// The lane stopped; the reason names the time and what did not converge.
    Failed(String),
}
