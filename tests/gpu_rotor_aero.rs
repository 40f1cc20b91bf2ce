//! The GPU backend steps lanes with aerodynamic loads in an airwake as the CPU reference does:
//! the IATR cut to one elastic element, two blades, engaging in the linear deterministic airwake
//! of Ch. 9 (45 kn, WOD 90°, K = 0.25, density ×1.28, Table 9.4) with the quasi-steady loads, and
//! disengaging with the Leishman–Beddoes model, 300 steps of Δt = 2 ms; and the IATR as built,
//! three blades, engaging in the same wind: every kept sample and the metrics within 1e-6
//! relative, the same steps, halvings and Newton iterations. (Turbulence runs in
//! `sweep_backend.rs` and in the airwake twins, `gpu_aero_twins.rs`.) Skips without an f64
//! adapter unless `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob};
use bladesail::batch::case::Case;
use bladesail::batch::gpu::GpuContext;
use std::path::Path;
use std::sync::OnceLock;

mod common;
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

/// The IATR with its elastic blade cut to one element and two blades, 300 steps of 2 ms;
/// `body` holds the manoeuvre, actuation, environment and aerodynamics.
fn small_case(name: &str, body: &str) -> Case {
    let path = iatr_rotor_file("gpu-aero-small", 1, 2);
    case_on(
        &path,
        name,
        &format!("{body}[numerics]\ndt_s = 2.0e-3\nt_end_s = 0.6\n[output]\nhistory_every = 25\n"),
    )
}

/// The linear deterministic airwake of Ch. 9 (§9.3: 45 kn beam wind, K = 0.25).
const AIRWAKE: &str =
    "[environment]\nmodel = \"linear\"\nwind_kn = 45.0\nwod_deg = 90.0\ngust_factor = 0.25\n";
const ENGAGE: &str = "[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.05\n\
                      [actuation]\nstrategy = \"dc\"\n";

fn aero_cases() -> Vec<Case> {
    vec![
        small_case(
            "small-engage-quasi-steady",
            &format!("{ENGAGE}{AIRWAKE}[aero]\nkind = \"quasi-steady\"\ndensity_factor = 1.28\n"),
        ),
        small_case(
            "small-disengage-leishman-beddoes",
            &format!(
                "[manoeuvre]\nprofile = \"disengage\"\nstart_s = 0.0\n{AIRWAKE}\
                 [aero]\nkind = \"leishman-beddoes\"\ndensity_factor = 1.28\n"
            ),
        ),
    ]
}

#[test]
fn aerodynamic_lanes_match_the_cpu() {
    let Some(backend) = gpu() else { return };
    let cases = aero_cases();
    assert_eq!(cases.iter().map(|c| c.rotor.blades).sum::<usize>(), 4);
    lanes_match_the_cpu(backend, &cases);
    // The wind matters: in vacuum the same engagement's flap link force peak differs.
    let vacuum = small_case("small-engage-vacuum", ENGAGE);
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

/// The IATR as built (22 elastic elements, three blades) engaging in the Ch. 9 airwake, 0.3 s at
/// Δt = 1 ms.
#[test]
fn the_iatr_in_wind_matches_the_cpu() {
    let Some(backend) = gpu() else { return };
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    let case = case_on(
        &rotor,
        "iatr-engage-wind",
        &format!(
            "{ENGAGE}{AIRWAKE}[aero]\nkind = \"quasi-steady\"\ndensity_factor = 1.28\n\
             [numerics]\ndt_s = 1.0e-3\nt_end_s = 0.3\n[output]\nhistory_every = 25\n"
        ),
    );
    lanes_match_the_cpu(backend, &[case]);
}

/// Every blade of `cases` on the GPU and the CPU: samples, metrics and counts agree.
fn lanes_match_the_cpu(backend: &GpuBackend, cases: &[Case]) {
    let lanes = LaneJob::every_blade(cases);
    let (on_gpu, cpu) = run_and_compare(backend, &lanes);
    for ((g, c), job) in on_gpu.iter().zip(&cpu).zip(&lanes) {
        assert_eq!(
            g.statistics.newton_iterations, c.statistics.newton_iterations,
            "{} blade {}: Newton iterations",
            job.case.name, job.blade
        );
    }
}
