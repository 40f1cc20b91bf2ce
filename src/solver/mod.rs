//! Solvers: generalized-α time integration, Newton on block-tridiagonal systems, steady solves,
//! modal analysis, and the recovery of a solved beam's shape.

pub mod beam_solver;
pub mod beam_system;
pub mod block_tridiagonal;
pub mod gen_alpha;
pub mod modal;
pub mod newton;
pub mod recovery;
pub mod rotor_solver;
pub mod rotor_system;
