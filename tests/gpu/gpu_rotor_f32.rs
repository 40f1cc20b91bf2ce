//! The f32 rotor kernel (docs/gpu.md, "f32 mode") against the CPU's f64 reference: the small
//! blade vacuum cases of tests/gpu_rotor.rs run in f32 on whatever adapter there is (lavapipe has
//! f64, so the test forces f32). The engagement must match within the relative error measured
//! for f32 ([`METRIC_BOUND`], [`SAMPLE_BOUND`]); the disengagement from full speed, where the f32
//! Newton stalls and halves steps the f64 one does not, only within the per-cent class docs/gpu.md
//! gives it ([`DISENGAGE_METRIC_BOUND`]). Skips without an adapter unless
//! `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob, LaneResult};
use bladesail::batch::gpu::{AdapterPreference, GpuContext, Precision, REQUIRE_GPU_ENV};

use crate::common;
use common::gpu_lanes::{lane_errors, small_blade_cases};

/// The worst relative error of an f32 engagement lane's metric against the f64 CPU allowed here
/// (measured on lavapipe: 2.6e-5, flap_link_force_max_n; docs/gpu.md, "f32 mode").
const METRIC_BOUND: f64 = 1e-3;
/// The same for kept samples, relative to the largest |value| of each quantity over the run
/// (measured: 4.9e-5).
const SAMPLE_BOUND: f64 = 5e-3;
/// The disengagement's metrics (measured: 7.5e-2, tip_down_pct_r, after 3 halvings the CPU
/// does not take).
const DISENGAGE_METRIC_BOUND: f64 = 0.1;

/// Any adapter (f32 needs no `SHADER_F64`), or `None` with a notice.
fn context() -> Option<GpuContext> {
    match GpuContext::new(false, AdapterPreference::HardwareFirst, None) {
        Ok(ctx) => Some(ctx),
        Err(e) if std::env::var(REQUIRE_GPU_ENV).is_ok_and(|v| v == "1") => {
            panic!("{REQUIRE_GPU_ENV}=1 but no adapter: {e}")
        }
        Err(e) => {
            eprintln!("skipping the f32 GPU test: {e}");
            None
        }
    }
}

#[test]
fn f32_small_blades_match_the_f64_cpu_within_the_measured_bound() {
    let Some(ctx) = context() else { return };
    let start = std::time::Instant::now();
    let backend = GpuBackend::in_precision(ctx, Precision::F32).expect("f32 rotor kernel compiles");
    eprintln!(
        "f32 rotor_step pipeline built in {:.1} s on {}",
        start.elapsed().as_secs_f64(),
        backend.name()
    );
    assert_eq!(backend.kernel().precision(), Precision::F32);
    let cases = small_blade_cases();
    let lanes = LaneJob::every_blade(&cases);
    let cpu: Vec<LaneResult> = CpuBackend
        .run(&lanes)
        .into_iter()
        .map(|r| r.unwrap())
        .collect();
    let gpu: Vec<LaneResult> = backend
        .run(&lanes)
        .into_iter()
        .map(|r| r.expect("the f32 lane runs"))
        .collect();
    let mut worst_metric = (0.0f64, String::new());
    let mut worst_sample = (0.0f64, String::new());
    let mut worst_disengage = (0.0f64, String::new());
    for ((job, g), c) in lanes.iter().zip(&gpu).zip(&cpu) {
        let disengage = job.case.name.contains("disengage");
        let label = format!("{} blade {}", job.case.name, job.blade);
        assert_eq!(g.samples.len(), c.samples.len(), "{label} kept samples");
        eprintln!(
            "{label}: {} steps ({} CPU), {} halvings ({} CPU), Newton {} ({} CPU)",
            g.statistics.steps,
            c.statistics.steps,
            g.statistics.halvings,
            c.statistics.halvings,
            g.statistics.newton_iterations,
            c.statistics.newton_iterations
        );
        let errors = lane_errors(g, c);
        let (sample_error, sample_at) = &errors.worst_sample;
        let note = |worst: &mut (f64, String), what: &str, e: f64| {
            eprintln!("  {what}: relative error {e:.2e}");
            if e > worst.0 {
                *worst = (e, format!("{label} {what}"));
            }
        };
        if disengage {
            for (what, e) in &errors.metrics {
                note(&mut worst_disengage, what, *e);
            }
            continue;
        }
        for (what, e) in &errors.metrics {
            note(&mut worst_metric, what, *e);
        }
        note(&mut worst_sample, sample_at, *sample_error);
    }
    assert!(
        !worst_metric.1.is_empty() && !worst_disengage.1.is_empty(),
        "both kinds ran"
    );
    for (worst, bound) in [
        (worst_metric, METRIC_BOUND),
        (worst_sample, SAMPLE_BOUND),
        (worst_disengage, DISENGAGE_METRIC_BOUND),
    ] {
        eprintln!("worst f32 relative error {:.2e} ({})", worst.0, worst.1);
        assert!(
            worst.0 < bound,
            "f32 error {:.2e} at {} exceeds {bound:e}",
            worst.0,
            worst.1
        );
    }
}
