//! A rotor file turned into a [`RotorModel`], with every check that needs more than serde:
//! ranges, consistent geometry (links and blade adding up to the radius), stops in order.

use super::airfoil::build_airfoil;
use super::beam_input;
use super::rotor::{LinkSpec, RotorFile};
use super::{Check, SourceMap};
use crate::error::Result;
use crate::model::beam::{BeamModel, StructuralDamping};
use crate::model::rotor::{BladeAero, HubModel, HubStops, RotorModel};
use crate::physics::articulation::{HubGeometry, RigidLink};
use crate::physics::linalg::Vec6;
use crate::physics::stops::{Retraction, StopLaw, StopPair};

/// Tolerance on `hub offset + links + blade = radius`.
const RADIUS_TOLERANCE: f64 = 1e-3;

fn link(spec: &LinkSpec, src: &SourceMap, key: &str) -> Result<RigidLink> {
    let k = |f: &str| format!("{key}.{f}");
    src.positive(&k("length_m"), spec.length_m)?;
    src.positive(&k("radius_m"), spec.radius_m)?;
    src.positive(&k("mass_kg"), spec.mass_kg)?;
    Ok(RigidLink {
        mass_kg: spec.mass_kg,
        length_m: spec.length_m,
        radius_m: spec.radius_m,
    })
}

/// Per-element flags for a list of segment indices (`None`: every element).
fn segment_flags(
    file: &RotorFile,
    segments: Option<&[usize]>,
    src: &SourceMap,
    key: &str,
) -> Result<Vec<bool>> {
    if let Some(list) = segments {
        if let Some(bad) = list.iter().find(|&&i| i >= file.segment.len()) {
            return Err(src.error(
                key,
                format!(
                    "segment {bad} does not exist: indices are 0-based, 0 to {}",
                    file.segment.len() - 1
                ),
            ));
        }
    }
    Ok(file
        .segment
        .iter()
        .enumerate()
        .flat_map(|(i, seg)| {
            let on = segments.is_none_or(|l| l.contains(&i));
            std::iter::repeat_n(on, seg.elements)
        })
        .collect())
}

/// The largest |collective| a rotor file or a case may set, deg.
pub const MAX_COLLECTIVE_DEG: f64 = 30.0;

/// The rotor of `file`, with the actuator set `actuator` (default: the file's `default`).
pub fn rotor_model(
    file: &RotorFile,
    src: &SourceMap,
    name: String,
    actuator: Option<&str>,
) -> Result<(RotorModel, Option<BladeAero>)> {
    src.positive("radius_m", file.radius_m)?;
    if !(1..=12).contains(&file.blades) {
        return Err(src.error(
            "blades",
            format!("must be an integer in [1, 12] (got {})", file.blades),
        ));
    }
    src.positive("omega_max_rad_s", file.omega_max_rad_s)?;
    src.within(
        "omega_max_rad_s",
        file.omega_max_rad_s,
        0.0,
        crate::physics::speed_schedule::MAX_HUB_SPEED_RAD_S,
    )?;
    let h = &file.hub;
    src.non_negative("hub.flap_hinge_offset_m", h.flap_hinge_offset_m)?;
    src.within(
        "hub.collective_deg",
        h.collective_deg,
        -MAX_COLLECTIVE_DEG,
        MAX_COLLECTIVE_DEG,
    )?;
    src.non_negative("hub.flap_damper_nms", h.flap_damper_nms)?;
    src.non_negative("hub.lag_damper_nms", h.lag_damper_nms)?;
    let flap_link = link(&h.flap_link, src, "hub.flap_link")?;
    let lag_link = link(&h.lag_link, src, "hub.lag_link")?;

    let specs = beam_input::elements(&file.segment, None, src)?;
    if file.damping.mu != [0.0; 6] {
        return Err(src.error(
            "damping.mu",
            "BeamDyn's stress damping is for beam files: a rotor blade takes the thesis's \
             Rayleigh `eta` and `delta` (Eq. 3.76), which the GPU kernel twins",
        ));
    }
    let blade = BeamModel::new(
        &specs,
        StructuralDamping {
            eta: file.damping.eta,
            delta: file.damping.delta,
            ..Default::default()
        },
    );
    let span = h.flap_hinge_offset_m + flap_link.length_m + lag_link.length_m + blade.length_m();
    if (span - file.radius_m).abs() > RADIUS_TOLERANCE * file.radius_m {
        return Err(src.error(
            "radius_m",
            format!(
                "inconsistent geometry: flap hinge offset + flap link + lag link + blade segments = {span:.5} m, \
                 but radius_m = {} m (they must agree within {} %)",
                file.radius_m,
                100.0 * RADIUS_TOLERANCE
            ),
        ));
    }

    let stops = match &file.stops {
        None => None,
        Some(s) => {
            for (lower, upper, lk, uk) in [
                (s.droop_deg, s.flap_deg, "droop_deg", "flap_deg"),
                (s.lag_deg, s.lead_deg, "lag_deg", "lead_deg"),
            ] {
                src.within(&format!("stops.{lk}"), lower, -45.0, 45.0)?;
                src.within(&format!("stops.{uk}"), upper, -45.0, 45.0)?;
                if lower >= upper {
                    return Err(src.error(
                        &format!("stops.{lk}"),
                        format!("must be below stops.{uk} = {upper}° (got {lower}°)"),
                    ));
                }
            }
            src.positive("stops.stiffness_n_m", s.stiffness_n_m)?;
            src.non_negative("stops.damping_n_s_m", s.damping_n_s_m)?;
            let arm = s.contact_arm_m.unwrap_or(flap_link.length_m);
            src.positive("stops.contact_arm_m", arm)?;
            match s.retraction {
                Retraction::Switch { above_fraction } => {
                    src.within("stops.retraction.above_fraction", above_fraction, 0.0, 1.0)?
                }
                Retraction::Ramp {
                    from_fraction,
                    to_fraction,
                } => {
                    src.within("stops.retraction.from_fraction", from_fraction, 0.0, 1.0)?;
                    if !(to_fraction > from_fraction && to_fraction <= 1.0) {
                        return Err(src.error(
                            "stops.retraction.to_fraction",
                            format!("must be in (from_fraction = {from_fraction}, 1] (got {to_fraction})"),
                        ));
                    }
                }
                Retraction::Never => {}
            }
            Some(HubStops {
                law: StopLaw {
                    stiffness_n_m: s.stiffness_n_m,
                    damping_n_s_m: s.damping_n_s_m,
                    contact_arm_m: arm,
                    no_pull: s.no_pull,
                },
                flap: StopPair {
                    lower_rad: s.droop_deg.to_radians(),
                    upper_rad: s.flap_deg.to_radians(),
                },
                lag: StopPair {
                    lower_rad: s.lag_deg.to_radians(),
                    upper_rad: s.lead_deg.to_radians(),
                },
                retraction: s.retraction,
            })
        }
    };

    let n = blade.element_count();
    let actuation_per_volt = match &file.actuators {
        None => {
            if let Some(a) = actuator {
                return Err(src.error(
                    "actuators",
                    format!("the case asks for actuator \"{a}\" but the rotor has no [actuators]"),
                ));
            }
            vec![Vec6::zeros(); n]
        }
        Some(a) => {
            src.positive("actuators.reference_voltage_v", a.reference_voltage_v)?;
            let names: Vec<&str> = a.vectors.keys().map(String::as_str).collect();
            let chosen = actuator.unwrap_or(&a.default);
            let Some(vector) = a.vectors.get(chosen) else {
                return Err(src.error(
                    "actuators.default",
                    format!("actuator \"{chosen}\" is not one of actuators.vectors: {names:?}"),
                ));
            };
            let flags = segment_flags(file, Some(&a.segments), src, "actuators.segments")?;
            let per_volt =
                Vec6::from_row_slice(vector) * (a.law.to_beam_law() / a.reference_voltage_v);
            flags
                .iter()
                .map(|&on| if on { per_volt } else { Vec6::zeros() })
                .collect()
        }
    };

    let aero = match &file.aero {
        None => None,
        Some(a) => Some(BladeAero {
            airfoil: build_airfoil(src, "aero.airfoil", &a.airfoil)?,
            chord_m: a.airfoil.chord_m,
            loaded: segment_flags(file, a.segments.as_deref(), src, "aero.segments")?,
        }),
    };

    let model = RotorModel {
        name,
        blade,
        hub: HubModel {
            geometry: HubGeometry {
                flap_hinge_offset_m: h.flap_hinge_offset_m,
                flap_link_length_m: flap_link.length_m,
                lag_link_length_m: lag_link.length_m,
                pitch_rad: h.collective_deg.to_radians(),
            },
            hinges: h.hinges,
            flap_link,
            lag_link,
            flap_damper_nms: h.flap_damper_nms,
            lag_damper_nms: h.lag_damper_nms,
            stops,
            omega_max_rad_s: file.omega_max_rad_s,
        },
        radius_m: file.radius_m,
        blades: file.blades,
        actuation_per_volt,
    };
    Ok((model, aero))
}
