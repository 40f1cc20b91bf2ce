//! Batches of lanes and the backends that step them (docs/gpu.md, "The rotor backend").

pub mod backend;
pub mod case;
pub mod engine;
pub mod gpu;
pub mod gpu_check;
pub mod grid;
pub mod metrics;
pub mod shard;
pub mod study;
