//! The constants of a problem: beam meshes, sections, frames, the rotor and its hub (built from
//! the input by `input`).

pub mod beam;
pub mod rotor;
pub mod section;
