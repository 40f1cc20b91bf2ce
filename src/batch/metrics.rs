//! The per-case results of one manoeuvre ([`CaseMetrics`]) gathered from a blade's samples.

use crate::records::{BladeSample, CaseMetrics};

/// A sample this close before the window's start is in it: the step times are sums of steps
/// (and of halved ones), so the step that lands on the start may fall just short of it.
const WINDOW_TOLERANCE_S: f64 = 1e-9;

/// Running extremes of one blade's samples from `window_start_s` on, as [`CaseMetrics`] of
/// that blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricAccumulator {
    pub metrics: CaseMetrics,
    /// Samples before this time are not counted: the thesis reads its Ch. 7 extremes from the
    /// engagement alone, not from the rest before it (§7.4).
    window_start_s: f64,
    in_contact: bool,
}

impl Default for MetricAccumulator {
    fn default() -> Self {
        MetricAccumulator::from_time(0.0)
    }
}

impl MetricAccumulator {
    /// An accumulator that counts the samples at `window_start_s` and after.
    pub fn from_time(window_start_s: f64) -> Self {
        MetricAccumulator {
            metrics: CaseMetrics {
                tip_down_pct_r: f64::INFINITY,
                tip_up_pct_r: f64::NEG_INFINITY,
                flap_angle_max_deg: f64::NEG_INFINITY,
                flap_angle_min_deg: f64::INFINITY,
                ..Default::default()
            },
            window_start_s,
            in_contact: false,
        }
    }

    /// Counts `s` if it lies in the window. A contact that began before the window is not an
    /// impact in it.
    pub fn add(&mut self, s: &BladeSample) {
        let contact = s.stop_penetration_m > 0.0;
        if s.time_s < self.window_start_s - WINDOW_TOLERANCE_S {
            self.in_contact = contact;
            return;
        }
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
