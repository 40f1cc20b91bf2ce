//! Pure functions of one lane: the beam element, articulation, aerodynamics, airwake, ship
//! motion, speed schedules and actuation.

pub mod actuation;
pub mod aero;
pub mod airwake;
pub mod articulation;
pub mod beam;
pub mod linalg;
pub mod ship_motion;
pub mod speed_schedule;
pub mod stops;
pub mod turbulence;
