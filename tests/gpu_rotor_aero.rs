//! The GPU backend steps lanes with aerodynamic loads in an airwake as the CPU reference does:
//! the IATR cut to one elastic element (it fits lavapipe's loop budget, `docs/gpu.md`), two
//! blades, engaging in the linear deterministic airwake of Ch. 9 (45 kn, WOD 90°, K = 0.25,
//! density ×1.28, Table 9.4) with the quasi-steady loads, and disengaging with the
//! Leishman–Beddoes model, 300 steps of Δt = 2 ms: every kept sample and the metrics within 1e-6
//! relative, the same steps, halvings and Newton iterations. (The case files have no turbulence
//! key, so the lanes run without it; the airwake twins check turbulence, `gpu_aero_twins.rs`.)
//! Skips without an f64 adapter unless `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob, LaneResult};
use bladesail::batch::case::Case;
use bladesail::batch::gpu::GpuContext;
use bladesail::solver::rotor_solver::BladeSample;
use std::path::Path;
use std::sync::OnceLock;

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
    let root = env!("CARGO_MANIFEST_DIR");
    let rotor = std::fs::read_to_string(format!("{root}/sweeps/rotors/iatr.toml")).unwrap();
    let small = rotor
        .replace("elements = 22", "elements = 1")
        .replace("blades = 3 ", "blades = 2 ");
    assert_ne!(small, rotor);
    let path = std::env::temp_dir().join(format!(
        "bladesail-gpu-aero-small-{}.toml",
        std::process::id()
    ));
    std::fs::write(&path, small).unwrap();
    let text = format!(
        "name = \"{name}\"\nrotor = {:?}\n{body}\
         [numerics]\ndt_s = 2.0e-3\nt_end_s = 0.6\n[output]\nhistory_every = 25\n",
        path.display().to_string()
    );
    Case::parse(Path::new("gpu_rotor_aero.toml"), &text).expect("small-blade case parses")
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
/// that quantity over the run where it passes through zero); counts equal; returns the largest
/// relative difference seen.
fn assert_lane_matches(label: &str, gpu: &LaneResult, cpu: &LaneResult) -> f64 {
    let mut worst = 0.0f64;
    let (g, c) = (&gpu.accumulator.metrics, &cpu.accumulator.metrics);
    for (what, a, b) in [
        ("tip_down_pct_r", g.tip_down_pct_r, c.tip_down_pct_r),
        ("tip_down_time_s", g.tip_down_time_s, c.tip_down_time_s),
        ("tip_up_pct_r", g.tip_up_pct_r, c.tip_up_pct_r),
        ("tip_up_time_s", g.tip_up_time_s, c.tip_up_time_s),
        (
            "flap_angle_max_deg",
            g.flap_angle_max_deg,
            c.flap_angle_max_deg,
        ),
        (
            "flap_angle_min_deg",
            g.flap_angle_min_deg,
            c.flap_angle_min_deg,
        ),
        (
            "lag_angle_max_deg",
            g.lag_angle_max_deg,
            c.lag_angle_max_deg,
        ),
        (
            "flap_link_force_max_n",
            g.flap_link_force_max_n,
            c.flap_link_force_max_n,
        ),
        (
            "stop_penetration_max_m",
            g.stop_penetration_max_m,
            c.stop_penetration_max_m,
        ),
    ] {
        close(&format!("{label} {what}"), a, b, 1e-9);
        worst = worst.max((a - b).abs() / b.abs().max(1e-9));
    }
    assert_eq!(g.stop_impacts, c.stop_impacts, "{label} stop impacts");
    assert_eq!(
        gpu.statistics, cpu.statistics,
        "{label} steps, halvings, Newton iterations"
    );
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
        for (i, ((what, a), (_, b))) in sample_values(sg)
            .into_iter()
            .zip(sample_values(sc))
            .enumerate()
        {
            close(
                &format!("{label} t = {} {what}", sc.time_s),
                a,
                b,
                scales[i],
            );
            worst = worst.max((a - b).abs() / b.abs().max(scales[i]));
        }
    }
    worst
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
#[ignore = "needs an adapter without a loop cap: lavapipe ends all loops of an invocation after 65 535 iterations together (docs/gpu.md); scripts/gpu-check.sh runs it on a hardware GPU"]
fn the_iatr_in_wind_matches_the_cpu() {
    let Some(backend) = gpu() else { return };
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    let text = format!(
        "name = \"iatr-engage-wind\"\nrotor = {:?}\n{ENGAGE}{AIRWAKE}\
         [aero]\nkind = \"quasi-steady\"\ndensity_factor = 1.28\n\
         [numerics]\ndt_s = 1.0e-3\nt_end_s = 0.3\n[output]\nhistory_every = 25\n",
        rotor.display().to_string()
    );
    let case = Case::parse(Path::new("gpu_rotor_aero.toml"), &text).expect("IATR case parses");
    lanes_match_the_cpu(backend, &[case]);
}

/// Every blade of `cases` on the GPU and the CPU: samples, metrics and counts agree.
fn lanes_match_the_cpu(backend: &GpuBackend, cases: &[Case]) {
    let lanes: Vec<LaneJob> = cases
        .iter()
        .flat_map(|c| (0..c.rotor.blades).map(move |blade| LaneJob { case: c, blade }))
        .collect();
    let cpu: Vec<LaneResult> = CpuBackend
        .run(&lanes)
        .into_iter()
        .map(|r| r.unwrap())
        .collect();
    let start = std::time::Instant::now();
    let on_gpu: Vec<LaneResult> = backend
        .run(&lanes)
        .into_iter()
        .map(|r| r.expect("the lanes run on the GPU"))
        .collect();
    eprintln!(
        "{} aero lanes × {} steps on {} in {:.1} s",
        lanes.len(),
        cases[0].steps(),
        backend.name(),
        start.elapsed().as_secs_f64()
    );
    for ((job, g), c) in lanes.iter().zip(&on_gpu).zip(&cpu) {
        let label = format!("{} blade {}", job.case.name, job.blade);
        let worst = assert_lane_matches(&label, g, c);
        eprintln!(
            "{label}: tip_down {:.6} %R (CPU {:.6}), Newton {} (CPU {}), worst relative {worst:.1e}",
            g.accumulator.metrics.tip_down_pct_r,
            c.accumulator.metrics.tip_down_pct_r,
            g.statistics.newton_iterations,
            c.statistics.newton_iterations
        );
    }
}
