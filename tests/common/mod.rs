//! Shared builders for the validation tests.
#![allow(dead_code)]

pub mod gpu_lanes;

use bladesail::model::beam::{kink_frame, BeamModel, ElementSpec, StructuralDamping};
use bladesail::model::section::{MassProperties, SectionConstants, Stiffness};
use bladesail::physics::linalg::{Mat3, Vec3, Vec6};

#[allow(unused_imports)]
pub use bladesail::batch::gpu_check::Lcg;

pub fn classical_section(
    ea: f64,
    gj: f64,
    ei_flap: f64,
    ei_lag: f64,
    mass: MassProperties,
) -> SectionConstants {
    let stiffness = Stiffness::Classical {
        ea,
        gj,
        ei_flap,
        ei_lag,
        ga2: None,
        ga3: None,
    };
    SectionConstants {
        compliance: stiffness.compliance().expect("positive stiffness"),
        inertia: mass.inertia_matrix(),
        actuation: Vec6::zeros(),
    }
}

/// The Epps–Chandra aluminium strip of Table C.1 (lbf, in, s): 31.5 in straight + 6 in tip
/// swept by `sweep_deg`, 1.5 in elements (21 + 4).
pub fn epps_chandra(sweep_deg: f64) -> BeamModel {
    epps_chandra_with_axial_stiffness(sweep_deg, 6.678e5)
}

/// [`epps_chandra`] with another extensional stiffness EA (lbf).
pub fn epps_chandra_with_axial_stiffness(sweep_deg: f64, ea: f64) -> BeamModel {
    let mass = MassProperties {
        mass_per_length: 1.581e-5,
        i_flap: 5.230e-9,
        i_lag: 1.318e-6,
        i_cross: 0.0,
        cg_offset: [0.0, 0.0],
    };
    let section = classical_section(ea, 333.396, 220.875, 5.56486e4, mass);
    let mut specs = Vec::new();
    for k in 0..25 {
        let kink = if k == 21 {
            kink_frame(sweep_deg.to_radians(), 0.0)
        } else {
            Mat3::identity()
        };
        specs.push(ElementSpec {
            length_m: 1.5,
            section: section.clone(),
            curvature_per_m: Vec3::zeros(),
            kink,
        });
    }
    BeamModel::new(&specs, StructuralDamping::default())
}
