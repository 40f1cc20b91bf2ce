//! The f32 rotor kernel (docs/gpu.md, "f32 mode") against the CPU's f64 reference: the small
//! blade vacuum cases of tests/gpu_rotor.rs run in f32 on whatever adapter there is (lavapipe has
//! f64, so the test forces f32), and every metric and every kept sample must lie within the
//! relative error measured for f32 ([`F32_BOUND`]). Skips without an adapter unless
//! `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneResult};
use bladesail::batch::gpu::{GpuContext, Precision, REQUIRE_GPU_ENV};

mod common;
use common::gpu_lanes::{jobs, sample_values, small_blade_cases};

/// The worst relative error of an f32 lane's metric against the f64 CPU allowed here (measured on
/// lavapipe: 1.9e-4, lag_angle_max_deg of the disengagement; docs/gpu.md, "f32 mode").
const METRIC_BOUND: f64 = 1e-3;
/// The same for kept samples, relative to the largest |value| of each quantity over the run
/// (measured: 1.2e-3).
const SAMPLE_BOUND: f64 = 5e-3;

/// Any adapter (f32 needs no `SHADER_F64`), or `None` with a notice.
fn context() -> Option<GpuContext> {
    match GpuContext::new(false) {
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

/// Relative error of `a` against `b`, of |b| or of `scale` where b passes through zero.
fn relative(a: f64, b: f64, scale: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs().max(scale)
    }
}

/// Per metric, and over all kept samples, the relative error of `gpu` against `cpu`.
fn errors(gpu: &LaneResult, cpu: &LaneResult) -> Vec<(String, f64)> {
    let (g, c) = (&gpu.accumulator.metrics, &cpu.accumulator.metrics);
    let metrics = [
        (
            "tip_down_pct_r",
            relative(g.tip_down_pct_r, c.tip_down_pct_r, 1e-9),
        ),
        (
            "tip_down_time_s",
            relative(g.tip_down_time_s, c.tip_down_time_s, 1e-9),
        ),
        (
            "tip_up_pct_r",
            relative(g.tip_up_pct_r, c.tip_up_pct_r, 1e-9),
        ),
        (
            "tip_up_time_s",
            relative(g.tip_up_time_s, c.tip_up_time_s, 1e-9),
        ),
        (
            "flap_angle_max_deg",
            relative(g.flap_angle_max_deg, c.flap_angle_max_deg, 1e-9),
        ),
        (
            "flap_angle_min_deg",
            relative(g.flap_angle_min_deg, c.flap_angle_min_deg, 1e-9),
        ),
        (
            "lag_angle_max_deg",
            relative(g.lag_angle_max_deg, c.lag_angle_max_deg, 1e-9),
        ),
        (
            "flap_link_force_max_n",
            relative(g.flap_link_force_max_n, c.flap_link_force_max_n, 1e-9),
        ),
        (
            "stop_penetration_max_m",
            relative(g.stop_penetration_max_m, c.stop_penetration_max_m, 1e-9),
        ),
    ];
    let mut out: Vec<(String, f64)> = metrics.iter().map(|(w, e)| (w.to_string(), *e)).collect();
    // Samples: relative to the largest |value| of each quantity over the run.
    let scales: Vec<f64> = (0..sample_values(&cpu.samples[0]).len())
        .map(|i| {
            cpu.samples
                .iter()
                .map(|s| sample_values(s)[i].1.abs())
                .fold(1e-12, f64::max)
        })
        .collect();
    let mut worst_sample = (0.0f64, String::new());
    for (sg, sc) in gpu.samples.iter().zip(&cpu.samples) {
        for (i, ((what, a), (_, b))) in sample_values(sg)
            .into_iter()
            .zip(sample_values(sc))
            .enumerate()
        {
            let e = relative(a, b, scales[i]);
            if e > worst_sample.0 {
                worst_sample = (e, format!("samples ({what} at t = {} s)", sc.time_s));
            }
        }
    }
    out.push((worst_sample.1, worst_sample.0));
    out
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
    let lanes = jobs(&cases);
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
    for ((job, g), c) in lanes.iter().zip(&gpu).zip(&cpu) {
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
        for (what, e) in errors(g, c) {
            eprintln!("  {what}: relative error {e:.2e}");
            let worst = if what.starts_with("samples") {
                &mut worst_sample
            } else {
                &mut worst_metric
            };
            if e > worst.0 {
                *worst = (e, format!("{label} {what}"));
            }
        }
    }
    for (worst, bound) in [(worst_metric, METRIC_BOUND), (worst_sample, SAMPLE_BOUND)] {
        eprintln!("worst f32 relative error {:.2e} ({})", worst.0, worst.1);
        assert!(
            worst.0 < bound,
            "f32 error {:.2e} at {} exceeds {bound:e}",
            worst.0,
            worst.1
        );
    }
}

/// The derived source has no f64 left and no `lf` literal, while names ending in "lf" survive.
#[test]
fn the_f32_source_has_no_f64_left() {
    use bladesail::batch::gpu::rotor::{rotor_source, rotor_source_f32};
    use bladesail::batch::gpu::to_f32;
    let source = rotor_source_f32();
    assert!(!source.contains("f64"), "f64 left in the f32 kernel");
    assert!(!source.contains("1.0e300"), "BIG not replaced");
    assert!(source.contains("const BIG: f32 = 1.0e30f;"));
    assert!(!source.contains("e308"), "F64_MAX not replaced");
    assert_ne!(source, rotor_source());
    assert_eq!(
        to_f32("let half: f64 = 0.5lf * self_lf + 2lf; vec2<f64>(1.lf, x)"),
        "let half: f32 = 0.5f * self_lf + 2f; vec2<f32>(1.f, x)"
    );
}
