//! Input specifications turned into constants: sections, meshes, frames.

pub mod beam;
pub mod beam_input;
pub mod beamdyn;
pub mod rotor;
pub mod rotor_input;
pub mod section;
