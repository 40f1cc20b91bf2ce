//! Rotor files (`sweeps/rotors/*.toml`): the blade as beam segments, the hub's links, hinges,
//! dampers and stops, the actuators (see `docs/rotor.md` for every key).

use super::beam::{DampingSpec, SegmentSpec};
use crate::model::rotor::Hinges;
use crate::physics::stops::Retraction;
use serde::Deserialize;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorFile {
    pub name: Option<String>,
    /// Hub centre to blade tip, the normaliser of %R.
    pub radius_m: f64,
    pub blades: usize,
    /// Ω_max (stop retraction refers to it; manoeuvres default to it).
    pub omega_max_rad_s: f64,
    pub hub: HubSpec,
    pub stops: Option<StopsSpec>,
    #[serde(default)]
    pub actuators: Option<ActuatorsSpec>,
    /// The blade root to tip, beginning at the blade attachment at the end of the lag link.
    pub segment: Vec<SegmentSpec>,
    #[serde(default)]
    pub damping: DampingSpec,
    pub aero: Option<BladeAeroSpec>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    pub length_m: f64,
    pub radius_m: f64,
    pub mass_kg: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubSpec {
    #[serde(default)]
    pub hinges: Hinges,
    /// Hub centre to the flap hinge.
    #[serde(default)]
    pub flap_hinge_offset_m: f64,
    /// Collective pitch at the blade attachment (nose up).
    #[serde(default)]
    pub collective_deg: f64,
    pub flap_link: LinkSpec,
    pub lag_link: LinkSpec,
    #[serde(default)]
    pub flap_damper_nms: f64,
    #[serde(default)]
    pub lag_damper_nms: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopsSpec {
    pub droop_deg: f64,
    pub flap_deg: f64,
    pub lag_deg: f64,
    pub lead_deg: f64,
    pub stiffness_n_m: f64,
    #[serde(default)]
    pub damping_n_s_m: f64,
    /// Hinge to contact point; default the flap link's length. [U] Not in the thesis.
    pub contact_arm_m: Option<f64>,
    #[serde(default)]
    pub retraction: Retraction,
    /// Clamp the contact force at zero (a stop cannot pull). [U] Default off (Eq. 3.110).
    #[serde(default)]
    pub no_pull: bool,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorsSpec {
    /// The voltage the vectors below are given at (2000 V in Eq. 9.3).
    pub reference_voltage_v: f64,
    /// Segments (0-based) whose elements carry the active plies.
    pub segments: Vec<usize>,
    /// Named actuation vectors `[F1, F2, F3, M1, M2, M3]` at the reference voltage (section law
    /// `F = S·ε − F_a`), e.g. `afc`, `mfc`.
    pub vectors: std::collections::BTreeMap<String, [f64; 6]>,
    /// The set used when a case names none.
    pub default: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeAeroSpec {
    /// The blade's airfoil and chord, as in `bladesail airfoil`'s `[airfoil]`.
    pub airfoil: super::airfoil::AirfoilSection,
    /// Segments (0-based) that carry aerodynamic loads; default all.
    pub segments: Option<Vec<usize>>,
}
