//! Input specifications turned into constants: sections, meshes, frames.

pub mod beam;
pub mod section;
