//! The physics and solvers against the thesis, closed forms and peers: beams, aerodynamics, environment, sections, the rotor.
//!
//! One test binary per topic, so that the crate is linked a few times rather than once per
//! subject; each module holds the tests of one subject.

#[path = "../common/mod.rs"]
mod common;

mod aero_airfoils;
mod aero_dynamic_stall;
mod aero_section;
mod aero_unsteady;
mod beam_beamdyn;
mod beam_jacobian;
mod beam_section_from;
mod beam_transient;
mod beam_validation;
mod ch9_conventions;
mod env_actuation;
mod env_airwake;
mod env_ship_motion;
mod env_speed_schedule;
mod env_turbulence;
mod rotor_aero;
mod rotor_cases;
mod rotor_physics;
mod section_closed;
mod section_errors;
mod section_iatr;
mod section_open;
