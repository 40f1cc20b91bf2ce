//! The WGSL backend against the CPU reference (twins, lanes, f32, sweeps, gpu-check). Skips without an f64 adapter unless `BLADESAIL_REQUIRE_GPU=1`.
//!
//! One test binary per topic, so that the crate is linked a few times rather than once per
//! subject; each module holds the tests of one subject.

#[path = "../common/mod.rs"]
mod common;

mod gpu_aero_twins;
mod gpu_beam_twin;
mod gpu_rotor;
mod gpu_rotor_aero;
mod gpu_rotor_f32;
mod gpu_rotor_twins;
mod gpu_self_check;
mod sweep_backend;
