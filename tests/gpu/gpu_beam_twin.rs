//! The WGSL beam element (`shaders/beam.wgsl`) equals its Rust twin (`physics::beam`) on random
//! elements (`batch::gpu_check::beam_element`, the check `bladesail gpu-check` runs): curvature,
//! kinks, actuation and its rate, gravity states, coupled compliance, CG offset, and the three
//! weight sets. Skips without an f64 adapter unless `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::gpu::beam::BeamTwinKernel;
use bladesail::batch::gpu::shader::FILES;
use bladesail::batch::gpu::GpuContext;
use bladesail::batch::gpu_check::{beam_element, BEAM_TWIN_TOLERANCE};
use std::sync::OnceLock;

/// The context and the compiled kernel, once per test binary (lavapipe compiles for seconds).
fn gpu() -> Option<&'static (GpuContext, BeamTwinKernel)> {
    static GPU: OnceLock<Option<(GpuContext, BeamTwinKernel)>> = OnceLock::new();
    GPU.get_or_init(|| {
        let ctx = GpuContext::for_tests()?;
        let kernel = BeamTwinKernel::new(&ctx).expect("beam_twin compiles");
        Some((ctx, kernel))
    })
    .as_ref()
}

fn compare(lanes: usize, seed: u64) {
    let Some((ctx, kernel)) = gpu() else { return };
    let agreement = beam_element(ctx, kernel, lanes, seed).expect("beam_twin runs");
    eprintln!("{agreement}");
    assert!(agreement.passed(), "{agreement}");
    let worst = agreement.worst("residual").expect("checked");
    assert!(worst <= BEAM_TWIN_TOLERANCE, "residual: {worst:e}");
}

#[test]
fn gpu_element_residual_and_jacobian_equal_cpu_on_4099_random_elements() {
    // Not a multiple of the workgroup size, so the kernel's lane guard is exercised too.
    compare(4099, 2024);
    compare(256, 2025);
}

#[test]
fn gpu_element_equals_cpu_for_a_single_element() {
    compare(1, 5);
}

#[test]
fn beam_shaders_call_no_transcendental_functions() {
    // lavapipe's f64 sin/cos/exp/log/pow return garbage without an error (docs/gpu.md, "f64").
    let beam_files = FILES
        .iter()
        .filter(|(name, _)| ["linalg", "beam", "beam_twin"].contains(name));
    assert_eq!(beam_files.clone().count(), 3);
    for (name, source) in beam_files {
        for f in [
            "sin(", "cos(", "tan(", "exp(", "exp2(", "log(", "log2(", "pow(", "sqrt(", "atan",
            "sinh(", "cosh(",
        ] {
            let called = source
                .match_indices(f)
                .any(|(at, _)| !source[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_'));
            assert!(!called, "{name}.wgsl calls {f}");
        }
    }
}
