//! Case files: one rotor through one manoeuvre in one environment (`bladesail run`; the base of
//! a sweep). See `docs/run.md` for every key.

use super::environment::AirwakeSpec;
use super::manoeuvre::{ActuationSpec, SpeedScheduleSpec};
use super::ship_motion::ShipMotionSpec;
use crate::physics::aero::AeroConfig;
use crate::solver::gen_alpha::Averaging;
use crate::solver::recovery::DisplacementRule;
use serde::Deserialize;
use std::path::PathBuf;

/// The top-level sections a case file may have (a sweep's axis keys start with one of them).
pub const CASE_SECTIONS: [&str; 13] = [
    "name",
    "rotor",
    "actuator",
    "hub",
    "manoeuvre",
    "environment",
    "aero",
    "ship_motion",
    "actuation",
    "ship",
    "release",
    "numerics",
    "output",
];

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// Output folder `results/<name>/` (default: the file stem).
    pub name: Option<String>,
    /// A rotor file (`sweeps/rotors/*.toml`), relative to this file.
    pub rotor: PathBuf,
    /// The rotor's actuator set (`[actuators.vectors]` key, e.g. "afc" or "mfc").
    pub actuator: Option<String>,
    /// Settings of this case's hub that replace the rotor file's.
    #[serde(default)]
    pub hub: HubSettings,
    pub manoeuvre: SpeedScheduleSpec,
    /// The airwake; absent: vacuum (no aerodynamic loads).
    pub environment: Option<AirwakeSpec>,
    /// Aerodynamic model of the blade sections (with `[environment]`).
    pub aero: Option<AeroConfig>,
    pub ship_motion: Option<ShipMotionSpec>,
    pub actuation: Option<ActuationSpec>,
    #[serde(default)]
    pub ship: ShipSpec,
    /// The blade held at a flap angle and let go at t = 0; absent: the equilibrium start.
    pub release: Option<ReleaseSpec>,
    pub numerics: NumericsSpec,
    #[serde(default)]
    pub output: OutputSpec,
}

/// The hub settings a case may change without a rotor file of its own: the collective is set by
/// hand between runs on the Froude rig's hub (thesis §6.3.3), so a sweep takes it as an axis.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubSettings {
    /// Replaces the rotor file's `hub.collective_deg`.
    pub collective_deg: Option<f64>,
}

/// The drop tests' start: the rotor at rest, each blade held at `flap_angle_deg` on its flap
/// hinge until t = 0 (thesis Ch. 4 §4.6 from 9.7°; §7.2 from the flap stop).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReleaseSpec {
    pub flap_angle_deg: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShipSpec {
    /// Hub centre relative to the ship's motion reference point, ship axes (x bow, y port, z up).
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub hub_position_m: [f64; 3],
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: f64,
}

impl Default for ShipSpec {
    fn default() -> Self {
        ShipSpec {
            hub_position_m: [0.0; 3],
            gravity_m_s2: default_gravity(),
        }
    }
}

fn default_gravity() -> f64 {
    crate::physics::ship_motion::G_M_S2
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Fixed time step (the thesis's was adaptive).
    pub dt_s: f64,
    pub t_end_s: f64,
    #[serde(default = "default_rho_inf")]
    pub rho_inf: f64,
    #[serde(default)]
    pub averaging: Averaging,
    #[serde(default = "default_tolerance")]
    pub newton_tolerance: f64,
    #[serde(default = "default_iterations")]
    pub newton_max_iterations: usize,
    #[serde(default = "default_true")]
    pub newton_reuse_jacobian: bool,
    /// Bisections of a step allowed where Newton fails.
    #[serde(default = "default_halvings")]
    pub max_halvings: usize,
    #[serde(default)]
    pub displacement_rule: DisplacementRule,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Tunnel-strike threshold on the downward tip deflection, %R. [U] The thesis draws the
    /// H-46 marker without a value (Fig. H.14); 20 %R is an estimate.
    #[serde(default = "default_strike")]
    pub strike_threshold_pct_r: f64,
    /// Keep every n-th step in the history.
    #[serde(default = "default_every")]
    pub history_every: usize,
    /// The case metrics count the samples from this time on (the thesis's Ch. 7 extremes are
    /// the engagement's, not the rest's before it).
    #[serde(default)]
    pub metrics_from_s: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            strike_threshold_pct_r: default_strike(),
            history_every: default_every(),
            metrics_from_s: 0.0,
        }
    }
}

fn default_rho_inf() -> f64 {
    0.5
}
fn default_tolerance() -> f64 {
    1e-8
}
fn default_iterations() -> usize {
    20
}
fn default_true() -> bool {
    true
}
fn default_halvings() -> usize {
    6
}
/// [U] The thesis draws the H-46 tunnel-strike marker without a value (Fig. H.14).
pub const DEFAULT_STRIKE_THRESHOLD_PCT_R: f64 = 20.0;

fn default_strike() -> f64 {
    DEFAULT_STRIKE_THRESHOLD_PCT_R
}
fn default_every() -> usize {
    10
}
