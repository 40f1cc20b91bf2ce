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

/// Running extremes of one blade's samples, as [`CaseMetrics`] of that blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricAccumulator {
    pub metrics: CaseMetrics,
    in_contact: bool,
}

impl Default for MetricAccumulator {
    fn default() -> Self {
        MetricAccumulator {
            metrics: CaseMetrics {
                tip_down_pct_r: f64::INFINITY,
                tip_up_pct_r: f64::NEG_INFINITY,
                flap_angle_max_deg: f64::NEG_INFINITY,
                flap_angle_min_deg: f64::INFINITY,
                ..Default::default()
            },
            in_contact: false,
        }
    }
}

impl MetricAccumulator {
    pub fn add(&mut self, s: &crate::solver::rotor_solver::BladeSample) {
        let m = &mut self.metrics;
        if s.tip_total_pct_r < m.tip_down_pct_r {
            m.tip_down_pct_r = s.tip_total_pct_r;
            m.tip_down_time_s = s.time_s;
        }
        if s.tip_total_pct_r > m.tip_up_pct_r {
            m.tip_up_pct_r = s.tip_total_pct_r;
            m.tip_up_time_s = s.time_s;
        }
        m.flap_angle_max_deg = m.flap_angle_max_deg.max(s.flap_angle_deg);
        m.flap_angle_min_deg = m.flap_angle_min_deg.min(s.flap_angle_deg);
        m.lag_angle_max_deg = m.lag_angle_max_deg.max(s.lag_angle_deg.abs());
        m.flap_link_force_max_n = m.flap_link_force_max_n.max(s.flap_link_force_n.abs());
        let contact = s.stop_penetration_m > 0.0;
        if contact && !self.in_contact {
            m.stop_impacts += 1;
        }
        self.in_contact = contact;
        m.stop_penetration_max_m = m.stop_penetration_max_m.max(s.stop_penetration_m);
    }

    /// The case metrics: the worst over the blades (most downward / upward tip, largest
    /// angles and forces, impacts summed).
    pub fn worst<'a>(
        blades: impl Iterator<Item = &'a MetricAccumulator>,
        strike_threshold_pct_r: f64,
    ) -> CaseMetrics {
        let mut m = MetricAccumulator::default().metrics;
        for (b, blade) in blades.enumerate() {
            let a = &blade.metrics;
            if a.tip_down_pct_r < m.tip_down_pct_r {
                m.tip_down_pct_r = a.tip_down_pct_r;
                m.tip_down_time_s = a.tip_down_time_s;
                m.worst_blade = b as u32;
            }
            if a.tip_up_pct_r > m.tip_up_pct_r {
                m.tip_up_pct_r = a.tip_up_pct_r;
                m.tip_up_time_s = a.tip_up_time_s;
            }
            m.flap_angle_max_deg = m.flap_angle_max_deg.max(a.flap_angle_max_deg);
            m.flap_angle_min_deg = m.flap_angle_min_deg.min(a.flap_angle_min_deg);
            m.lag_angle_max_deg = m.lag_angle_max_deg.max(a.lag_angle_max_deg);
            m.flap_link_force_max_n = m.flap_link_force_max_n.max(a.flap_link_force_max_n);
            m.stop_impacts += a.stop_impacts;
            m.stop_penetration_max_m = m.stop_penetration_max_m.max(a.stop_penetration_max_m);
        }
        m.tunnel_strike = m.tip_down_pct_r < -strike_threshold_pct_r;
        m
    }
}
