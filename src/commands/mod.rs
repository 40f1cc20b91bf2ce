//! The jobs behind the CLI's subcommands: each reads its input file, runs, and returns a report
//! that prints as text or serializes to JSON.

pub mod airfoil;
pub mod beam;
pub mod gpu_check;
pub mod run;
pub mod section;
pub mod sweep;
pub mod validate;
