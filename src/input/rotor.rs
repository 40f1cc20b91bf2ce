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

/// The section law an `[actuators]` table's vectors are written for.
///
/// The thesis's active section law is F = S·ε + F^(a) (Eqs. 2.20 and 2.70), and Eq. 9.3 prints
/// the IATR's vectors in it: entered with that sign, +2000 V twists the blade nose-up ("in a
/// positive sense", §9.3.1), as the section analysis of the Table 9.1 layup also gives. The
/// active beam of Table C.3 reproduces Table 4.2 only with F = S·ε − F_a, the law the beam
/// element uses internally (`physics::beam`); vectors written for it say `table_c_3`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
pub enum ActuationLaw {
    /// F = S·ε + F^(a) (Eq. 2.70).
    #[default]
    #[serde(rename = "eq_2_70")]
    Eq270,
    /// F = S·ε − F_a (Table C.3 as Table 4.2 needs it).
    #[serde(rename = "table_c_3")]
    TableC3,
}

impl ActuationLaw {
    /// The factor that turns a vector written in this law into the beam's F_a of
    /// F = S·ε − F_a.
    pub fn to_beam_law(self) -> f64 {
        match self {
            ActuationLaw::Eq270 => -1.0,
            ActuationLaw::TableC3 => 1.0,
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorsSpec {
    /// The voltage the vectors below are given at (2000 V in Eq. 9.3).
    pub reference_voltage_v: f64,
    /// Segments (0-based) whose elements carry the active plies.
    pub segments: Vec<usize>,
    /// The section law the vectors are written for; default the thesis's Eq. 2.70.
    #[serde(default)]
    pub law: ActuationLaw,
    /// Named actuation vectors `[F1, F2, F3, M1, M2, M3]` at the reference voltage, in the
    /// section law `law`, e.g. `afc`, `mfc`.
    #[serde(deserialize_with = "crate::input::exact::map_of_arrays")]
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
