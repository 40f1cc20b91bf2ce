//! The WGSL twins of the blade-element aerodynamics (`shaders/aero.wgsl`), the airwake and its
//! turbulence (`shaders/airwake.wgsl`) and the f64 elementary functions (`shaders/math.wgsl`)
//! equal their Rust functions on random lanes (`batch::gpu_check::AeroTwinData`, the checks
//! `bladesail gpu-check` runs): loads, coefficients and `AeroState` within 1e-12 relative, the
//! math functions within a few ulp of Rust's `f64` methods. Skips without an f64 adapter unless
//! `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::gpu::aero::{
    pack_airfoil, pack_airwake, AeroTwinKernel, AIRWAKE_ONSET, AIRWAKE_TURBULENCE, GRID_COUNT,
    GRID_VALUES, TURBULENCE_DATA,
};
use bladesail::batch::gpu::GpuContext;
use bladesail::batch::gpu_check::{synthetic_airfoil_table, AeroTwinData, Agreement};
use bladesail::physics::aero::Airfoil;
use std::path::PathBuf;
use std::sync::OnceLock;

struct Fixture {
    ctx: GpuContext,
    kernel: AeroTwinKernel,
    data: AeroTwinData,
}

fn scratch(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("bladesail-gpu-aero-{tag}-{}", std::process::id()))
}

fn fixture() -> Option<&'static Fixture> {
    static FIXTURE: OnceLock<Option<Fixture>> = OnceLock::new();
    FIXTURE
        .get_or_init(|| {
            let ctx = GpuContext::for_tests()?;
            let kernel = AeroTwinKernel::new(&ctx).expect("aero_twin compiles");
            let dir = scratch("twins");
            let data = AeroTwinData::new(&dir).expect("twin inputs build");
            let _ = std::fs::remove_dir_all(&dir);
            Some(Fixture { ctx, kernel, data })
        })
        .as_ref()
}

fn checked(agreement: Agreement) {
    eprintln!("{agreement}");
    assert!(agreement.passed(), "{agreement}");
}

// Each check fails on a disagreement, on an input it did not compare, and (section loads) on a
// model × flow regime × call it did not cover.

#[test]
fn section_loads_twin_agrees_for_every_model_option_and_airfoil() {
    let Some(f) = fixture() else { return };
    let a = f.data.check_section_loads(&f.ctx, &f.kernel, 0x5eed_a3e0);
    checked(a.expect("aero_twin runs"));
}

#[test]
fn airwake_twin_agrees_for_every_model_with_and_without_turbulence() {
    let Some(f) = fixture() else { return };
    let a = f.data.check_airwake(&f.ctx, &f.kernel, 0xa1_7a4e);
    checked(a.expect("aero_twin runs"));
}

#[test]
fn static_curves_twin_agrees_over_the_circle_and_mach_range() {
    let Some(f) = fixture() else { return };
    let a = f.data.check_static_curves(&f.ctx, &f.kernel, 0xc0ef);
    checked(a.expect("aero_twin runs"));
}

#[test]
fn math_twins_agree_with_rust_std_to_a_few_ulp() {
    let Some(f) = fixture() else { return };
    let a = f.data.check_math(&f.ctx, &f.kernel, 0x3a7);
    checked(a.expect("aero_twin runs"));
}

#[test]
fn pack_airwake_packs_every_model_with_its_grid_and_turbulence() {
    let dir = scratch("pack");
    let data = AeroTwinData::new(&dir).expect("twin inputs build");
    for (name, wake) in data.airwakes() {
        let block = pack_airwake(wake).unwrap_or_else(|e| panic!("{name}: {e}"));
        let turbulence = block[AIRWAKE_TURBULENCE] as usize;
        assert_eq!(block[AIRWAKE_ONSET], wake.onset_s(), "{name}");
        if name.contains("turbulence") {
            // 3 s of 2 ms samples (the default time step).
            assert_eq!(block[turbulence + 1], 1500.0, "{name}");
            assert_eq!(
                block.len(),
                turbulence + TURBULENCE_DATA + 3 * 1500,
                "{name}"
            );
        } else {
            assert_eq!(turbulence, 0, "{name}");
        }
        if name.contains("grid") {
            let points =
                (block[GRID_COUNT] * block[GRID_COUNT + 1] * block[GRID_COUNT + 2]) as usize;
            let end = if turbulence > 0 {
                turbulence
            } else {
                block.len()
            };
            assert_eq!(end, GRID_VALUES + 3 * points, "{name}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pack_airfoil_lays_a_table_out_as_documented() {
    let t = synthetic_airfoil_table("t.csv", -180.0, 10.0, &[0.2, 0.6]).unwrap();
    let block = pack_airfoil(&t).unwrap();
    assert_eq!(block[..3], [2.0, 37.0, 2.0]);
    assert_eq!(block[4], (-180f64).to_radians(), "first α node in rad");
    assert_eq!(block.len(), 4 + 37 + 2 + 3 * 37 * 2 + 3 * 2);
    let Airfoil::Table(table) = &t else {
        unreachable!()
    };
    let last = table.properties(0.6);
    assert_eq!(
        block[block.len() - 3..],
        [
            last.forward_slope_per_rad,
            last.reverse_slope_per_rad,
            last.stall_angle_rad
        ]
    );
}
