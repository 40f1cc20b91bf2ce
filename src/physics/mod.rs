//! Pure functions of one lane: the beam element, and (with their own modules) articulation,
//! aerodynamics, airwake, ship motion, speed schedules, actuation and kinematic recovery.

pub mod aero;
pub mod beam;
pub mod linalg;
