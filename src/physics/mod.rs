//! Pure functions of one lane: the beam element, and (with their own modules) articulation,
//! aerodynamics, airwake, ship motion, speed schedules, actuation and kinematic recovery.

pub mod beam;
pub mod linalg;
pub mod actuation;
pub mod airwake;
pub mod ship_motion;
pub mod speed_schedule;
pub mod turbulence;
