//! A rotor as the solver sees it: the blade beam, the hub's links, hinges, dampers and stops —
//! everything that is the same for every lane (blade × case) of a batch.

use super::beam::BeamModel;
use crate::physics::aero::Airfoil;
use crate::physics::articulation::{HubGeometry, RigidLink};
use crate::physics::linalg::Vec6;
use crate::physics::stops::{Retraction, StopLaw, StopPair};
use serde::{Deserialize, Serialize};

/// Which hinges the hub has (Ch. 3 §3.5: Eq. 3.106 fully articulated, Eq. 3.109 flap-only, and
/// the cantilevered hingeless rotor of Fig. 3.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hinges {
    #[default]
    FlapLag,
    Flap,
    /// Hingeless: both links locked, the blade cantilevered from the hub through them.
    None,
}

impl Hinges {
    pub fn flap_free(self) -> bool {
        self != Hinges::None
    }
    pub fn lag_free(self) -> bool {
        self == Hinges::FlapLag
    }
}

/// The blade's aerodynamic description.
#[derive(Clone, Debug)]
pub struct BladeAero {
    pub airfoil: Airfoil,
    pub chord_m: f64,
    /// Which elements carry aerodynamic loads.
    pub loaded: Vec<bool>,
}

/// The stops of a hub.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HubStops {
    pub law: StopLaw,
    /// Droop (lower) and flap (upper) stop angles.
    pub flap: StopPair,
    /// Lag (lower) and lead (upper) stop angles.
    pub lag: StopPair,
    pub retraction: Retraction,
}

/// The articulated hub of one blade.
#[derive(Clone, Debug, PartialEq)]
pub struct HubModel {
    pub geometry: HubGeometry,
    pub hinges: Hinges,
    pub flap_link: RigidLink,
    pub lag_link: RigidLink,
    /// Viscous hinge dampers on the relative hinge rates (the [U] sign of Eq. 3.94 read as
    /// dissipative).
    pub flap_damper_nms: f64,
    pub lag_damper_nms: f64,
    pub stops: Option<HubStops>,
    /// Ω_max, the speed the stop retraction refers to.
    pub omega_max_rad_s: f64,
}

/// A rotor: identical blades on identical hubs.
#[derive(Clone, Debug)]
pub struct RotorModel {
    pub name: String,
    pub blade: BeamModel,
    pub hub: HubModel,
    /// Radius R, the normaliser of `%R` (hub centre to blade tip).
    pub radius_m: f64,
    pub blades: usize,
    /// Actuation vector per volt of each element (`F_a = V·a`, Eq. 9.3 scaled linearly).
    pub actuation_per_volt: Vec<Vec6>,
}

impl RotorModel {
    /// Hub centre to blade root along the undeformed links.
    pub fn root_radius_m(&self) -> f64 {
        let g = &self.hub.geometry;
        g.flap_hinge_offset_m + g.flap_link_length_m + g.lag_link_length_m
    }
}
