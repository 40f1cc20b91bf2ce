//! The manoeuvre's input tables: the hub-speed profile (`[manoeuvre]`) and the active-twist
//! voltage schedule (`[actuation]`). Each is checked where it is read (errors name the key and its
//! allowed range) and built into `physics::speed_schedule::SpeedSchedule` and
//! `physics::actuation::Actuation`.

use super::{Check, SourceMap};
use crate::error::Result;
use crate::physics::actuation::{
    critical_time, thesis_omega_critical, Actuation, Dynamic, PhaseReference,
};
use crate::physics::speed_schedule::{
    Manoeuvre, RotationSense, SpeedSchedule, IATR_DURATION_S, IATR_OMEGA_MAX_RAD_S, IATR_START_S,
    MAX_HUB_SPEED_RAD_S,
};
use serde::Deserialize;
use std::f64::consts::PI;

fn default_omega_max() -> f64 {
    IATR_OMEGA_MAX_RAD_S
}
fn default_start() -> f64 {
    IATR_START_S
}
fn default_duration() -> f64 {
    IATR_DURATION_S
}
fn default_rig_start() -> f64 {
    6.0
}
fn default_rig_hold_rpm() -> f64 {
    22.0 * 60.0 / (2.0 * PI)
}
fn default_rig_ramp() -> f64 {
    8.0
}
fn default_rig_hold() -> f64 {
    30.0
}

/// The `[manoeuvre]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedScheduleSpec {
    /// IATR-style engagement (Table 9.4); defaults are the IATR's.
    Engage {
        #[serde(default = "default_omega_max")]
        omega_max_rad_s: f64,
        #[serde(default = "default_start")]
        start_s: f64,
        #[serde(default = "default_duration")]
        duration_s: f64,
        #[serde(default)]
        initial_azimuth_deg: f64,
        #[serde(default)]
        rotation: RotationSense,
    },
    /// IATR-style disengagement (Table 9.4); defaults are the IATR's.
    Disengage {
        #[serde(default = "default_omega_max")]
        omega_max_rad_s: f64,
        #[serde(default = "default_start")]
        start_s: f64,
        #[serde(default = "default_duration")]
        duration_s: f64,
        #[serde(default)]
        initial_azimuth_deg: f64,
        #[serde(default)]
        rotation: RotationSense,
    },
    /// The 1/12 Froude rig (App. E.3, Ch. 6.4, Table 7.1): defaults 6 s immersion, 8 s ramps,
    /// 30 s hold at 22 rad/s (≈ 210 rpm, 33 % of full Froude speed).
    FroudeRig {
        #[serde(default = "default_rig_hold_rpm")]
        hold_speed_rpm: f64,
        #[serde(default = "default_rig_start")]
        start_s: f64,
        #[serde(default = "default_rig_ramp")]
        engage_s: f64,
        #[serde(default = "default_rig_hold")]
        hold_s: f64,
        #[serde(default = "default_rig_ramp")]
        disengage_s: f64,
        #[serde(default)]
        initial_azimuth_deg: f64,
        #[serde(default)]
        rotation: RotationSense,
    },
    /// Constant hub speed.
    Constant {
        omega_rad_s: f64,
        #[serde(default)]
        initial_azimuth_deg: f64,
        #[serde(default)]
        rotation: RotationSense,
    },
    /// User (t, Ω) points, joined linearly.
    Table {
        time_s: Vec<f64>,
        omega_rad_s: Vec<f64>,
        #[serde(default)]
        initial_azimuth_deg: f64,
        #[serde(default)]
        rotation: RotationSense,
    },
}

impl SpeedScheduleSpec {
    /// Checks ranges (errors name `key`.field and the allowed range) and builds the schedule.
    /// `key` is the table's path in the file, e.g. `manoeuvre`.
    pub fn build(&self, src: &SourceMap, key: &str) -> Result<SpeedSchedule> {
        let k = |f: &str| format!("{key}.{f}");
        let schedule = match self {
            SpeedScheduleSpec::Engage {
                omega_max_rad_s,
                start_s,
                duration_s,
                initial_azimuth_deg,
                rotation,
            }
            | SpeedScheduleSpec::Disengage {
                omega_max_rad_s,
                start_s,
                duration_s,
                initial_azimuth_deg,
                rotation,
            } => {
                src.positive(&k("omega_max_rad_s"), *omega_max_rad_s)?;
                src.within(
                    &k("omega_max_rad_s"),
                    *omega_max_rad_s,
                    0.0,
                    MAX_HUB_SPEED_RAD_S,
                )?;
                src.non_negative(&k("start_s"), *start_s)?;
                src.positive(&k("duration_s"), *duration_s)?;
                src.within(
                    &k("initial_azimuth_deg"),
                    *initial_azimuth_deg,
                    -360.0,
                    360.0,
                )?;
                let psi0 = initial_azimuth_deg.to_radians();
                let s = if matches!(self, SpeedScheduleSpec::Engage { .. }) {
                    SpeedSchedule::engage(*omega_max_rad_s, *start_s, *duration_s, psi0)
                } else {
                    SpeedSchedule::disengage(*omega_max_rad_s, *start_s, *duration_s, psi0)
                };
                s.with_rotation(*rotation)
            }
            SpeedScheduleSpec::FroudeRig {
                hold_speed_rpm,
                start_s,
                engage_s,
                hold_s,
                disengage_s,
                initial_azimuth_deg,
                rotation,
            } => {
                src.positive(&k("hold_speed_rpm"), *hold_speed_rpm)?;
                src.within(
                    &k("hold_speed_rpm"),
                    *hold_speed_rpm,
                    0.0,
                    MAX_HUB_SPEED_RAD_S * 60.0 / (2.0 * PI),
                )?;
                src.non_negative(&k("start_s"), *start_s)?;
                src.positive(&k("engage_s"), *engage_s)?;
                src.non_negative(&k("hold_s"), *hold_s)?;
                src.positive(&k("disengage_s"), *disengage_s)?;
                src.within(
                    &k("initial_azimuth_deg"),
                    *initial_azimuth_deg,
                    -360.0,
                    360.0,
                )?;
                SpeedSchedule::froude_rig(
                    hold_speed_rpm * 2.0 * PI / 60.0,
                    *start_s,
                    *engage_s,
                    *hold_s,
                    *disengage_s,
                    initial_azimuth_deg.to_radians(),
                )
                .with_rotation(*rotation)
            }
            SpeedScheduleSpec::Constant {
                omega_rad_s,
                initial_azimuth_deg,
                rotation,
            } => {
                src.within(&k("omega_rad_s"), *omega_rad_s, 0.0, MAX_HUB_SPEED_RAD_S)?;
                src.within(
                    &k("initial_azimuth_deg"),
                    *initial_azimuth_deg,
                    -360.0,
                    360.0,
                )?;
                SpeedSchedule::constant(*omega_rad_s, initial_azimuth_deg.to_radians())
                    .with_rotation(*rotation)
            }
            SpeedScheduleSpec::Table {
                time_s,
                omega_rad_s,
                initial_azimuth_deg,
                rotation,
            } => {
                if time_s.is_empty() || time_s.len() != omega_rad_s.len() {
                    return Err(src.error(
                        &k("omega_rad_s"),
                        format!(
                            "needs as many values as `time_s` and at least one (got {} times, {} speeds)",
                            time_s.len(),
                            omega_rad_s.len()
                        ),
                    ));
                }
                src.non_negative(&format!("{key}.time_s[0]"), time_s[0])?;
                for i in 1..time_s.len() {
                    if time_s[i].partial_cmp(&time_s[i - 1]) != Some(std::cmp::Ordering::Greater) {
                        return Err(src.error(
                            &format!("{key}.time_s[{i}]"),
                            format!(
                                "times must increase (got {} after {})",
                                time_s[i],
                                time_s[i - 1]
                            ),
                        ));
                    }
                }
                for (i, w) in omega_rad_s.iter().enumerate() {
                    src.within(
                        &format!("{key}.omega_rad_s[{i}]"),
                        *w,
                        0.0,
                        MAX_HUB_SPEED_RAD_S,
                    )?;
                }
                src.within(
                    &k("initial_azimuth_deg"),
                    *initial_azimuth_deg,
                    -360.0,
                    360.0,
                )?;
                SpeedSchedule::table(time_s, omega_rad_s, initial_azimuth_deg.to_radians())
                    .with_rotation(*rotation)
            }
        };
        Ok(schedule)
    }
}

// ------------------------------------------------------------------------------------------
// Actuation

/// What an actuation schedule needs from the rest of the case to be built.
#[derive(Debug, Clone, Copy)]
pub struct ActuationContext<'a> {
    pub schedule: &'a SpeedSchedule,
    pub wind_kn: f64,
    pub wod_deg: f64,
    /// The case airwake's downwash azimuth ([`super::airwake::Airwake::downwash_azimuth`]),
    /// rad; `None` in vacuum, where the windward edge of Eq. 1.3 stands in.
    pub downwash_azimuth_rad: Option<f64>,
}

fn default_dc_voltage() -> f64 {
    2000.0
}
/// The dynamic strategy's DC offset and cosine amplitude, V: F_1200 and F_2000 of Eqs. 9.11/9.12
/// read as 1200 V DC plus a 2000 V cosine (−800…+3200 V).
pub const DYNAMIC_DC_OFFSET_V: f64 = 1200.0;
pub const DYNAMIC_AMPLITUDE_V: f64 = 2000.0;

fn default_dc_offset() -> f64 {
    DYNAMIC_DC_OFFSET_V
}
fn default_amplitude() -> f64 {
    DYNAMIC_AMPLITUDE_V
}
fn default_multiplier() -> f64 {
    1.0
}

/// The largest voltage magnitude accepted, V: twice the −800…+3200 V range of the thesis's
/// dynamic signal; beyond it the linear piezo model is meaningless (depoling).
pub const MAX_VOLTAGE_V: f64 = 6400.0;

/// The `[actuation]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "strategy", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActuationSpec {
    None,
    Dc {
        #[serde(default = "default_dc_voltage")]
        voltage_v: f64,
        /// Switch-on time, s; default the manoeuvre start.
        on_s: Option<f64>,
        #[serde(default)]
        ramp_s: f64,
        /// Switch-off time, s; default never. [U] the thesis does not say.
        off_s: Option<f64>,
    },
    Dynamic {
        #[serde(default = "default_dc_offset")]
        dc_offset_v: f64,
        #[serde(default = "default_amplitude")]
        amplitude_v: f64,
        /// A in A·Ω_critical.
        #[serde(default = "default_multiplier")]
        switch_multiplier: f64,
        /// Ω_critical, rad/s; default [`thesis_omega_critical`] at the case's wind speed.
        omega_critical_rad_s: Option<f64>,
        /// Where the azimuthal part peaks before `phase_offset_deg` is added.
        #[serde(default)]
        phase_reference: PhaseReference,
        /// Added to the azimuthal part's peak azimuth, deg.
        #[serde(default)]
        phase_offset_deg: f64,
    },
    Table {
        time_s: Vec<f64>,
        voltage_v: Vec<f64>,
    },
}

impl ActuationSpec {
    /// Checks ranges (errors name `key`.field and the allowed range) and builds the schedule.
    pub fn build(
        &self,
        src: &SourceMap,
        key: &str,
        ctx: &ActuationContext<'_>,
    ) -> Result<Actuation> {
        let k = |f: &str| format!("{key}.{f}");
        let m = MAX_VOLTAGE_V;
        Ok(match self {
            ActuationSpec::None => Actuation::None,
            ActuationSpec::Dc {
                voltage_v,
                on_s,
                ramp_s,
                off_s,
            } => {
                src.within(&k("voltage_v"), *voltage_v, -m, m)?;
                src.non_negative(&k("ramp_s"), *ramp_s)?;
                let start = ctx
                    .schedule
                    .manoeuvre_info()
                    .map(|mv| mv.start_s)
                    .unwrap_or(0.0);
                let on = on_s.unwrap_or(start);
                src.non_negative(&k("on_s"), on)?;
                let off = off_s.unwrap_or(f64::INFINITY);
                if off.partial_cmp(&(on + ramp_s)) != Some(std::cmp::Ordering::Greater) {
                    return Err(src.error(
                        &k("off_s"),
                        format!(
                            "must be later than on_s + ramp_s = {} s (got {off})",
                            on + ramp_s
                        ),
                    ));
                }
                Actuation::Dc {
                    voltage_v: *voltage_v,
                    on_s: on,
                    ramp_s: *ramp_s,
                    off_s: off,
                }
            }
            ActuationSpec::Dynamic {
                dc_offset_v,
                amplitude_v,
                switch_multiplier,
                omega_critical_rad_s,
                phase_reference,
                phase_offset_deg,
            } => {
                src.within(&k("dc_offset_v"), *dc_offset_v, -m, m)?;
                src.within(&k("amplitude_v"), *amplitude_v, 0.0, m)?;
                src.positive(&k("switch_multiplier"), *switch_multiplier)?;
                src.within(&k("phase_offset_deg"), *phase_offset_deg, -360.0, 360.0)?;
                let Some(mv) = ctx.schedule.manoeuvre_info() else {
                    return Err(src.error(
                        &k("strategy"),
                        "`dynamic` actuation is locked to a half-cosine manoeuvre: the \
                         manoeuvre's profile must be `engage` or `disengage`",
                    ));
                };
                let omega_c = match omega_critical_rad_s {
                    Some(w) => {
                        src.positive(&k("omega_critical_rad_s"), *w)?;
                        *w
                    }
                    None => thesis_omega_critical(ctx.wind_kn),
                };
                let switch = multiplier_check(
                    src,
                    &k("switch_multiplier"),
                    *switch_multiplier,
                    omega_c,
                    &mv,
                )?;
                let wod = ctx.wod_deg.to_radians();
                Actuation::Dynamic(Dynamic {
                    phase: mv.phase,
                    dc_offset_v: *dc_offset_v,
                    amplitude_v: *amplitude_v,
                    start_s: mv.start_s,
                    end_s: mv.end_s(),
                    switch_s: switch,
                    peak_azimuth_rad: phase_offset_deg.to_radians()
                        + match phase_reference {
                            PhaseReference::Downwash => {
                                ctx.downwash_azimuth_rad.unwrap_or_else(|| {
                                    Dynamic::windward_azimuth(wod, ctx.schedule.rotation())
                                })
                            }
                            PhaseReference::LiteralEq911 => {
                                Dynamic::leeward_azimuth(wod, ctx.schedule.rotation())
                            }
                        },
                })
            }
            ActuationSpec::Table { time_s, voltage_v } => {
                if time_s.is_empty() || time_s.len() != voltage_v.len() {
                    return Err(src.error(
                        &k("voltage_v"),
                        format!(
                            "needs as many values as `time_s` and at least one (got {} times, {} voltages)",
                            time_s.len(),
                            voltage_v.len()
                        ),
                    ));
                }
                for i in 1..time_s.len() {
                    if time_s[i].partial_cmp(&time_s[i - 1]) != Some(std::cmp::Ordering::Greater) {
                        return Err(src.error(
                            &format!("{key}.time_s[{i}]"),
                            format!(
                                "times must increase (got {} after {})",
                                time_s[i],
                                time_s[i - 1]
                            ),
                        ));
                    }
                }
                for (i, v) in voltage_v.iter().enumerate() {
                    src.within(&format!("{key}.voltage_v[{i}]"), *v, -m, m)?;
                }
                Actuation::Table {
                    time_s: time_s.clone(),
                    voltage_v: voltage_v.clone(),
                }
            }
        })
    }
}

/// The switch time for A·Ω_critical; A·Ω_critical must be reached within the manoeuvre.
fn multiplier_check(
    src: &SourceMap,
    key: &str,
    multiplier: f64,
    omega_critical: f64,
    mv: &Manoeuvre,
) -> Result<f64> {
    let limit = mv.omega_max_rad_s / omega_critical;
    if multiplier * omega_critical >= mv.omega_max_rad_s {
        return Err(src.error(
            key,
            format!(
                "A·Ω_critical must stay below Ω_max = {:.3} rad/s: A < {limit:.3} (got {multiplier}, Ω_critical = {omega_critical:.3} rad/s)",
                mv.omega_max_rad_s
            ),
        ));
    }
    Ok(critical_time(mv, omega_critical, multiplier))
}
