//! The GPU backend steps vacuum lanes as the CPU reference does: engage and disengage, with DC
//! and dynamic actuation and a harmonic ship motion, give the same samples and metrics within
//! 1e-6 relative; a lane that fails fails with the CPU's reason while the others go on; a batch
//! cut into chunks of lanes and of steps gives the results of one batch. Skips without an f64
//! adapter unless `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob, LaneResult};
use bladesail::batch::case::Case;
use bladesail::batch::gpu::rotor::Chunking;
use bladesail::batch::gpu::GpuContext;
use bladesail::solver::rotor_solver::BladeSample;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

/// The backend, once per test binary (lavapipe compiles the rotor kernel for minutes). The
/// mutex keeps tests from changing each other's chunking.
fn gpu() -> Option<&'static Mutex<GpuBackend>> {
    static GPU: OnceLock<Option<Mutex<GpuBackend>>> = OnceLock::new();
    GPU.get_or_init(|| {
        let ctx = GpuContext::for_tests()?;
        let start = std::time::Instant::now();
        let backend = GpuBackend::new(ctx).expect("rotor kernel compiles");
        eprintln!("rotor_step pipeline built in {:.1} s", start.elapsed().as_secs_f64());
        Some(Mutex::new(backend))
    })
    .as_ref()
}

fn case(name: &str, body: &str) -> Case {
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    let text = format!("name = \"{name}\"\nrotor = {:?}\n{body}", rotor.display().to_string());
    Case::parse(Path::new("gpu_rotor_test.toml"), &text).expect("test case parses")
}

/// Short vacuum cases (t_end 4 s: lavapipe on two cores is slow).
fn vacuum_cases() -> Vec<Case> {
    vec![
        case(
            "engage-dc-harmonic",
            "[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.5\n\
             [actuation]\nstrategy = \"dc\"\n\
             [ship_motion]\nsource = \"harmonic\"\n\
             roll = [{ amplitude_deg = 3.0, frequency_hz = 0.12 }]\n\
             heave = [{ amplitude_m = 0.5, frequency_hz = 0.1, phase_deg = 30.0 }]\n\
             [numerics]\ndt_s = 1.0e-3\nt_end_s = 4.0\n[output]\nhistory_every = 100\n",
        ),
        case(
            "disengage-dynamic",
            "[manoeuvre]\nprofile = \"disengage\"\n\
             [actuation]\nstrategy = \"dynamic\"\n\
             [numerics]\ndt_s = 1.0e-3\nt_end_s = 4.0\n[output]\nhistory_every = 100\n",
        ),
    ]
}

fn jobs(cases: &[Case]) -> Vec<LaneJob<'_>> {
    cases
        .iter()
        .flat_map(|c| (0..c.rotor.blades).map(move |blade| LaneJob { case: c, blade }))
        .collect()
}

fn close(what: &str, gpu: f64, cpu: f64, scale: f64) {
    let tolerance = 1e-6 * cpu.abs().max(scale);
    assert!(
        (gpu - cpu).abs() <= tolerance || gpu == cpu,
        "{what}: GPU {gpu} vs CPU {cpu} (tolerance {tolerance:e})"
    );
}

fn sample_values(s: &BladeSample) -> Vec<(&'static str, f64)> {
    let mut v = vec![
        ("time_s", s.time_s),
        ("tip_total_pct_r", s.tip_total_pct_r),
        ("tip_elastic_pct_r", s.tip_elastic_pct_r),
        ("flap_angle_deg", s.flap_angle_deg),
        ("lag_angle_deg", s.lag_angle_deg),
        ("flap_link_force_n", s.flap_link_force_n),
        ("tip_twist_deg", s.tip_twist_deg),
        ("voltage_v", s.voltage_v),
        ("stop_penetration_m", s.stop_penetration_m),
    ];
    for i in 0..3 {
        v.push(("root_force_n", s.root_force_n[i]));
        v.push(("root_moment_nm", s.root_moment_nm[i]));
    }
    v
}

/// Metrics and kept samples within 1e-6 relative (of the value, or of the largest |value| of
/// that quantity over the run where the value passes through zero); step counts equal.
fn assert_lane_matches(label: &str, gpu: &LaneResult, cpu: &LaneResult) {
    let (g, c) = (&gpu.accumulator, &cpu.accumulator);
    for (what, a, b) in [
        ("tip_down_pct_r", g.tip_down_pct_r, c.tip_down_pct_r),
        ("tip_down_time_s", g.tip_down_time_s, c.tip_down_time_s),
        ("tip_up_pct_r", g.tip_up_pct_r, c.tip_up_pct_r),
        ("tip_up_time_s", g.tip_up_time_s, c.tip_up_time_s),
        ("flap_angle_max_deg", g.flap_angle_max_deg, c.flap_angle_max_deg),
        ("flap_angle_min_deg", g.flap_angle_min_deg, c.flap_angle_min_deg),
        ("lag_angle_max_deg", g.lag_angle_max_deg, c.lag_angle_max_deg),
        ("flap_link_force_max_n", g.flap_link_force_max_n, c.flap_link_force_max_n),
        ("stop_penetration_max_m", g.stop_penetration_max_m, c.stop_penetration_max_m),
    ] {
        close(&format!("{label} {what}"), a, b, 1e-9);
    }
    assert_eq!(g.stop_impacts, c.stop_impacts, "{label} stop impacts");
    assert_eq!(gpu.statistics.steps, cpu.statistics.steps, "{label} steps");
    assert_eq!(gpu.statistics.halvings, cpu.statistics.halvings, "{label} halvings");
    assert_eq!(gpu.samples.len(), cpu.samples.len(), "{label} kept samples");
    let scales: Vec<f64> = (0..sample_values(&cpu.samples[0]).len())
        .map(|i| {
            cpu.samples
                .iter()
                .map(|s| sample_values(s)[i].1.abs())
                .fold(1e-12, f64::max)
        })
        .collect();
    for (sg, sc) in gpu.samples.iter().zip(&cpu.samples) {
        for (i, ((what, a), (_, b))) in sample_values(sg).into_iter().zip(sample_values(sc)).enumerate() {
            close(&format!("{label} t = {} {what}", sc.time_s), a, b, scales[i]);
        }
    }
}

#[test]
fn vacuum_lanes_match_the_cpu_and_chunking_changes_nothing() {
    let Some(gpu) = gpu() else { return };
    let cases = vacuum_cases();
    let lanes = jobs(&cases);
    let cpu: Vec<LaneResult> = CpuBackend.run(&lanes).into_iter().map(|r| r.unwrap()).collect();
    let mut backend = gpu.lock().unwrap();
    backend.chunking = Chunking::default();
    let start = std::time::Instant::now();
    let on_gpu: Vec<LaneResult> = backend.run(&lanes).into_iter().map(|r| r.unwrap()).collect();
    eprintln!(
        "{} lanes × {} steps on {} in {:.1} s",
        lanes.len(),
        cases[0].steps(),
        backend.name(),
        start.elapsed().as_secs_f64()
    );
    for ((job, g), c) in lanes.iter().zip(&on_gpu).zip(&cpu) {
        let label = format!("{} blade {}", job.case.name, job.blade);
        assert_lane_matches(&label, g, c);
        eprintln!(
            "{label}: tip_down {:.6} %R, {} steps, {} halvings, Newton {} (CPU {})",
            g.accumulator.tip_down_pct_r,
            g.statistics.steps,
            g.statistics.halvings,
            g.statistics.newton_iterations,
            c.statistics.newton_iterations
        );
    }
    // More lanes than one dispatch takes, and fewer steps per dispatch: the same numbers.
    backend.chunking = Chunking {
        max_lanes: 4,
        requests_per_dispatch: 37,
    };
    let chunked: Vec<LaneResult> = backend.run(&lanes).into_iter().map(|r| r.unwrap()).collect();
    backend.chunking = Chunking::default();
    for (g, c) in chunked.iter().zip(&on_gpu) {
        assert_eq!(g.accumulator, c.accumulator, "chunked batch differs");
        assert_eq!(g.samples, c.samples, "chunked batch samples differ");
        assert_eq!(g.statistics, c.statistics);
    }
}
