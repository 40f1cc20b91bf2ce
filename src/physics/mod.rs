//! Pure functions of one lane: the beam element, articulation, aerodynamics, airwake, ship
//! motion, speed schedules, actuation and kinematic recovery.

pub mod actuation;
pub mod aero;
pub mod airwake;
pub mod articulation;
pub mod beam;
pub mod linalg;
pub mod recovery;
pub mod ship_motion;
pub mod speed_schedule;
pub mod stops;
pub mod turbulence;
