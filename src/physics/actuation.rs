//! Actuation voltage schedules V(t) and dV/dt for the active-twist plies
//! (Ch. 9 §9.3.1). The section's actuation vector scales linearly with the
//! voltage, F_a(V) = (V/2000 V)·F_2000 (Eq. 9.3, linear theory), so a schedule only has to give V
//! and its rate (the rate enters the beam's kinematical equations).
//!
//! Strategies:
//! * `none`: V = 0.
//! * `dc` (static, §9.3.1): `voltage_v` (2000 V in the thesis) switched on at the manoeuvre start
//!   and left on. The thesis switches it abruptly; `ramp_s` > 0 replaces the step by a linear
//!   ramp (dV/dt = V/ramp), which a solver with a finite step may prefer.
//! * `dynamic` (Eqs. 9.11/9.12): a DC offset plus a 1/rev cosine locked to the blade
//!   azimuth and the wind direction while Ω < Ω_switch, and a quarter-cosine decaying (engage) or
//!   rising (disengage) term between the switch time and the manoeuvre's end; zero before the
//!   manoeuvre and after it (Ω = 0 or Ω_max). The switch speed is A·Ω_critical with the thesis's
//!   multipliers A ∈ {0.5, 0.75, …, 2.0}.
//! * `table`: user (t, V) points joined linearly.
//!
//! Jumps of V (DC on/off at the phase boundaries, the t_critical discontinuity of Eq. 9.11) are
//! not carried as impulses in dV/dt: the rate is that of the piece the time falls in.

use super::speed_schedule::{HubState, Manoeuvre, Phase, RotationSense};
use serde::Deserialize;
use std::f64::consts::PI;

/// Voltage on the active plies and its rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Voltage {
    pub v: f64,
    pub v_dot_v_s: f64,
}

/// The wind speeds of Tables 9.6–9.9 and H.1–H.3, kn.
pub const TABLE_9_6_WIND_KN: [f64; 4] = [35.0, 45.0, 55.0, 60.0];

/// One cell of Tables 9.6–9.9 / H.1–H.3 as printed: A·Ω_critical [rad/s], the same in %Ω_max,
/// and t_critical [s] (gust factor 0.25, linear deterministic airwake).
pub type CriticalSpeedCell = (f64, f64, f64);

/// Tables 9.6–9.9 and H.1–H.3: the multiplier A, the table's name, and its cells at the wind
/// speeds of [`TABLE_9_6_WIND_KN`].
pub const CRITICAL_SPEED_TABLES: [(f64, &str, [CriticalSpeedCell; 4]); 7] = [
    (
        0.50,
        "Table 9.7",
        [
            (9.32, 5.18, 3.487),
            (10.82, 6.01, 3.526),
            (12.48, 6.93, 3.565),
            (13.32, 7.40, 3.585),
        ],
    ),
    (
        0.75,
        "Table H.1",
        [
            (13.98, 7.77, 3.599),
            (16.23, 9.02, 3.647),
            (18.72, 10.39, 3.697),
            (19.98, 11.10, 3.721),
        ],
    ),
    (
        1.00,
        "Table 9.6",
        [
            (18.64, 10.35, 3.695),
            (21.64, 12.02, 3.751),
            (24.96, 13.87, 3.810),
            (26.64, 14.80, 3.838),
        ],
    ),
    (
        1.25,
        "Table 9.8",
        [
            (23.30, 12.94, 3.781),
            (27.05, 15.03, 3.845),
            (31.20, 17.33, 3.911),
            (33.30, 18.50, 3.944),
        ],
    ),
    (
        1.50,
        "Table H.2",
        [
            (27.96, 15.53, 3.860),
            (32.46, 18.03, 3.931),
            (37.44, 20.80, 4.005),
            (39.96, 22.20, 4.041),
        ],
    ),
    (
        1.75,
        "Table H.3",
        [
            (32.62, 18.12, 3.933),
            (37.87, 21.04, 4.011),
            (43.68, 24.27, 4.093),
            (46.62, 25.90, 4.133),
        ],
    ),
    (
        2.00,
        "Table 9.9",
        [
            (37.28, 20.71, 4.003),
            (43.28, 24.04, 4.088),
            (49.92, 27.73, 4.177),
            (53.28, 29.60, 4.221),
        ],
    ),
];

/// Ω_critical (rad/s) at `wind_kn`: Table 9.6 (A = 1) at a tabulated wind speed; elsewhere the
/// fit Ω_c² = 159.8 + 0.1528·V_kn² (rad/s)², which passes the four table values within
/// 0.025 rad/s. Eq. 9.9 itself cannot be re-derived: its compression-load form, lift slope and
/// twist reference are not in the thesis (docs/validation/chapter-9.md, "Ω_critical").
pub fn thesis_omega_critical(wind_kn: f64) -> f64 {
    let table_9_6 = &CRITICAL_SPEED_TABLES[2].2;
    TABLE_9_6_WIND_KN
        .iter()
        .position(|&v| (v - wind_kn).abs() < 1e-9)
        .map(|i| table_9_6[i].0)
        .unwrap_or_else(|| (159.8 + 0.1528 * wind_kn * wind_kn).sqrt())
}

/// The time the schedule's manoeuvre passes `multiplier`·Ω_critical — t_critical of
/// Tables 9.6–9.9/H.1–H.3 for engagement, t_d,critical = 2t_s + t_d − t_critical (Eq. 9.10) for
/// disengagement.
pub fn critical_time(manoeuvre: &Manoeuvre, omega_critical_rad_s: f64, multiplier: f64) -> f64 {
    manoeuvre.time_at_speed(multiplier * omega_critical_rad_s)
}

/// A validated actuation schedule.
#[derive(Debug, Clone, PartialEq)]
pub enum Actuation {
    None,
    Dc {
        voltage_v: f64,
        on_s: f64,
        ramp_s: f64,
        off_s: f64,
    },
    Dynamic(Dynamic),
    Table {
        time_s: Vec<f64>,
        voltage_v: Vec<f64>,
    },
}

/// The dynamic strategy of Eqs. 9.11/9.12, with its switch time resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamic {
    pub phase: Phase,
    pub dc_offset_v: f64,
    pub amplitude_v: f64,
    /// Manoeuvre start t_s and end t_s + t_e, s.
    pub start_s: f64,
    pub end_s: f64,
    /// Switch time between the azimuthal and the slow part, s (t_critical or t_d,critical).
    pub switch_s: f64,
    /// The blade azimuth (in the rotor's sense) at which the azimuthal part peaks, rad.
    pub peak_azimuth_rad: f64,
}

/// Where the dynamic strategy's azimuthal part puts its positive-twist peak.
///
/// §9.3.1 and Fig. 9.24 mean positive twist (more lift) over the maximum downward gust,
/// station (c), and negative twist over the maximum upward gust, station (a). Eqs. 9.11/9.12
/// print the phase as cos(ψ(t) + ψ_wind + π), which peaks at ψ = π − ψ_wind, the leeward disc
/// edge; with the literal Eq. 1.3 gust ([`super::airwake::GustSign`]) that edge has the
/// *upward* gust, so the printed phase contradicts the text it implements. The text's intent
/// is the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseReference {
    /// The peak follows the case's airwake: the azimuth of its most downward mean gust on the
    /// disc edge ([`super::airwake::Airwake::downwash_azimuth`]).
    #[default]
    Downwash,
    /// cos(ψ + ψ_wind + π) as printed in Eq. 9.11: the peak at the leeward edge.
    #[serde(rename = "literal_eq_9_11")]
    LiteralEq911,
}

impl Dynamic {
    /// The leeward disc edge, where Eq. 9.11's printed cos(ψ + ψ_wind + π) peaks: the wind
    /// blows toward ŵ = (−cos ψ_WOD, sin ψ_WOD) in S, so the leeward edge is at
    /// ψ = π − s·ψ_WOD with s the rotation sign (Eq. 9.11 is s = +1).
    pub fn leeward_azimuth(wod_rad: f64, rotation: RotationSense) -> f64 {
        PI - rotation.sign() * wod_rad
    }

    /// The windward disc edge ψ = −s·ψ_WOD, where the literal Eq. 1.3 gust is most downward:
    /// the downwash azimuth of a case with no airwake to ask.
    pub fn windward_azimuth(wod_rad: f64, rotation: RotationSense) -> f64 {
        -rotation.sign() * wod_rad
    }

    fn at(&self, t_s: f64, hub: &HubState) -> Voltage {
        let active = t_s > self.start_s && t_s < self.end_s;
        if !active {
            return Voltage::default();
        }
        let azimuthal = match self.phase {
            Phase::Engage => t_s < self.switch_s,
            Phase::Disengage => t_s >= self.switch_s,
        };
        if azimuthal {
            // Eq. 9.11/9.12 first part: F_1200 + F_2000·cos(ψ(t) + ψ_wind + π).
            let (s, c) = (hub.psi_rad - self.peak_azimuth_rad).sin_cos();
            Voltage {
                v: self.dc_offset_v + self.amplitude_v * c,
                v_dot_v_s: -self.amplitude_v * s * hub.omega_rad_s,
            }
        } else {
            // Second part: a quarter-cosine, at its peak at the switch time and zero at the far
            // end of the manoeuvre — cos(π(t − t_c)/(2(t_end − t_c))) on engagement,
            // cos(π(t − t_dc)/(2(t_dc − t_s))) on disengagement.
            let span = match self.phase {
                Phase::Engage => self.end_s - self.switch_s,
                Phase::Disengage => self.switch_s - self.start_s,
            };
            let rate = 0.5 * PI / span.max(f64::MIN_POSITIVE);
            let (s, c) = (rate * (t_s - self.switch_s)).sin_cos();
            Voltage {
                v: self.dc_offset_v + self.amplitude_v * c,
                v_dot_v_s: -self.amplitude_v * rate * s,
            }
        }
    }
}

impl Actuation {
    /// V and dV/dt at `t_s`; `hub` is the hub state at that time (its ψ locks the dynamic
    /// strategy to the blade azimuth — pass the blade's own azimuth for blade k of Nb).
    pub fn at(&self, t_s: f64, hub: &HubState) -> Voltage {
        match self {
            Actuation::None => Voltage::default(),
            Actuation::Dc {
                voltage_v,
                on_s,
                ramp_s,
                off_s,
            } => {
                if t_s < *on_s || t_s >= *off_s {
                    return Voltage::default();
                }
                let ramping = t_s < on_s + ramp_s;
                if ramping {
                    Voltage {
                        v: voltage_v * (t_s - on_s) / ramp_s,
                        v_dot_v_s: voltage_v / ramp_s,
                    }
                } else {
                    Voltage {
                        v: *voltage_v,
                        v_dot_v_s: 0.0,
                    }
                }
            }
            Actuation::Dynamic(d) => d.at(t_s, hub),
            Actuation::Table { time_s, voltage_v } => {
                let n = time_s.len();
                let i = time_s.partition_point(|&ti| ti <= t_s);
                if i == 0 || i == n {
                    let v = if i == 0 {
                        voltage_v[0]
                    } else {
                        voltage_v[n - 1]
                    };
                    return Voltage { v, v_dot_v_s: 0.0 };
                }
                let (t0, t1, v0, v1) = (time_s[i - 1], time_s[i], voltage_v[i - 1], voltage_v[i]);
                let slope = (v1 - v0) / (t1 - t0);
                Voltage {
                    v: v0 + slope * (t_s - t0),
                    v_dot_v_s: slope,
                }
            }
        }
    }
}
