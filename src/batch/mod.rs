//! Batches of lanes and the backends that step them (`00-design.md` §2).

pub mod backend;
pub mod case;
pub mod engine;
pub mod gpu;
pub mod grid;
pub mod metrics;
