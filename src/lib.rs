//! bladesail: blade sailing of ship-borne helicopter rotors.
//!
//! Data flow: input files ([`input`]) are validated and
//! turned into constant models ([`model`]); the pure per-lane physics ([`physics`]) is stepped by
//! the solvers ([`solver`]); [`commands`] ties them into the CLI's jobs and [`output`] writes
//! results.

pub mod batch;
pub mod commands;
pub mod error;
pub mod input;
pub mod model;
pub mod output;
pub mod physics;
pub mod records;
pub mod section;
pub mod solver;

pub use error::{Error, Result};
