//! The WGSL twins of the hub (`shaders/articulation.wgsl`, `stops.wgsl`, the hub functions of
//! `rotor.wgsl`) and of the block-Thomas solve (`block_tridiagonal.wgsl`) equal their Rust
//! functions on random inputs within 1e-12 relative (`batch::gpu_check::hub_and_block_solve`,
//! the check `bladesail gpu-check` runs). Skips without an f64 adapter unless
//! `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::case::Case;
use bladesail::batch::gpu::rotor::RotorTwinKernel;
use bladesail::batch::gpu::GpuContext;
use bladesail::batch::gpu_check::{hub_and_block_solve, HUB_TWIN_QUANTITIES, HUB_TWIN_TOLERANCE};
use std::path::Path;

#[test]
fn hub_and_block_solve_twins_agree() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let kernel = RotorTwinKernel::new(&ctx).expect("rotor_twin compiles");
    let case = Case::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/cases/iatr-engage-vacuum.toml"),
    )
    .expect("IATR case loads");
    let agreement = hub_and_block_solve(&ctx, &kernel, &case.rotor, 256, 2024).expect("twins run");
    eprintln!("{agreement}");
    // Every quantity compared, within the tolerance.
    assert!(agreement.passed(), "{agreement}");
    assert_eq!(agreement.quantities.len(), HUB_TWIN_QUANTITIES.len());
    for q in &agreement.quantities {
        assert!(
            q.worst_relative <= HUB_TWIN_TOLERANCE,
            "{}: {:e}",
            q.what,
            q.worst_relative
        );
    }
}
