//! Input files: serde types and their validation. Every error names the file, line and key.

pub mod airfoil;
pub mod section;
pub mod ship_motion;
pub mod source;
pub mod study;
pub mod sweep;

pub use source::{Check, SourceMap};
pub mod beam;
pub mod beam_input;
pub mod beamdyn;
pub mod case;
pub mod csv;
pub mod environment;
pub mod exact;
pub mod manoeuvre;
pub mod rotor;
pub mod rotor_input;
