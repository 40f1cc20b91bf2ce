//! The GPU backend steps lanes with aerodynamic loads in an airwake as the CPU reference does:
//! the IATR cut to one elastic element, two blades, engaging in the linear deterministic airwake
//! of Ch. 9 (45 kn, WOD 90°, K = 0.25, density ×1.28, Table 9.4) with the quasi-steady loads, and
//! disengaging with the Leishman–Beddoes model, 300 steps of Δt = 2 ms; and the IATR as built
//! engaging in the same wind (`batch::gpu_check::ch9_airwake_cases`, which `bladesail gpu-check`
//! runs): every kept sample and the metrics within 1e-6 relative, the same steps, halvings and
//! Newton iterations. (Turbulence runs in
//! `sweep_backend.rs` and in the airwake twins, `gpu_aero_twins.rs`.) Skips without an f64
//! adapter unless `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob};
use bladesail::batch::case::Case;
use bladesail::batch::gpu::GpuContext;
use std::path::Path;
use std::sync::OnceLock;

use crate::common;
use bladesail::batch::gpu_check::{ch9_airwake_cases, NewtonIterations};
use common::gpu_lanes::{case_on, iatr_rotor_file, run_and_compare};

/// The backend, once per test binary (lavapipe compiles the rotor kernel for minutes).
fn gpu() -> Option<&'static GpuBackend> {
    static GPU: OnceLock<Option<GpuBackend>> = OnceLock::new();
    GPU.get_or_init(|| {
        let ctx = GpuContext::for_tests()?;
        let start = std::time::Instant::now();
        let backend = GpuBackend::new(ctx).expect("rotor kernel compiles");
        eprintln!(
            "rotor_step pipeline built in {:.1} s",
            start.elapsed().as_secs_f64()
        );
        Some(backend)
    })
    .as_ref()
}

/// The Ch. 9 airwake cases `bladesail gpu-check` runs: the small IATR engaging (quasi-steady)
/// and disengaging (Leishman–Beddoes), and the IATR as built engaging.
fn aero_cases() -> Vec<Case> {
    let small = iatr_rotor_file("gpu-aero-small", 1, 2);
    let iatr = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    ch9_airwake_cases(&small, &iatr).expect("airwake cases parse")
}

#[test]
fn aerodynamic_lanes_match_the_cpu() {
    let Some(backend) = gpu() else { return };
    let cases = aero_cases();
    assert_eq!(cases.iter().map(|c| c.rotor.blades).sum::<usize>(), 5);
    lanes_match_the_cpu(backend, &cases);
    // The wind matters: in vacuum the same engagement's flap link force peak differs.
    let vacuum = case_on(
        &iatr_rotor_file("gpu-aero-small", 1, 2),
        "small-engage-vacuum",
        "[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.05\n[actuation]\nstrategy = \"dc\"\n\
         [numerics]\ndt_s = 2.0e-3\nt_end_s = 0.6\n[output]\nhistory_every = 25\n",
    );
    let [wind, still] = [&cases[0], &vacuum].map(|case| {
        let run = CpuBackend
            .run(&[LaneJob { case, blade: 0 }])
            .pop()
            .unwrap()
            .unwrap();
        run.accumulator.metrics.flap_link_force_max_n
    });
    assert!(
        (wind - still).abs() > 1e-3 * still.abs(),
        "aerodynamics change the engagement: {wind} N in wind vs {still} N in vacuum"
    );
}

/// Every blade of `cases` on the GPU and the CPU: samples, metrics and counts agree, Newton
/// iterations too.
fn lanes_match_the_cpu(backend: &GpuBackend, cases: &[Case]) {
    run_and_compare(
        backend,
        &LaneJob::every_blade(cases),
        NewtonIterations::Equal,
    );
}
