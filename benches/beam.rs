//! Beam throughput on one core: element-Newton-iterations per second for a 25-element transient,
//! and the wall time of the NREL 5 MW spinning-blade case (`sweeps/beams/nrel5mw-spin.toml`).
//! Run with `cargo bench --bench beam`; the figures go to BENCHMARKS.md.

use bladesail::commands::beam;
use bladesail::model::beam::{kink_frame, BeamModel, ElementSpec, StructuralDamping};
use bladesail::model::section::{MassProperties, SectionConstants, Stiffness};
use bladesail::physics::linalg::{Mat3, Vec3, Vec6};
use bladesail::solver::beam_solver::{BeamProblem, RootMotion, Transient};
use bladesail::solver::beam_system::TipLoad;
use bladesail::solver::gen_alpha::Averaging;
use bladesail::solver::newton::NewtonOptions;
use bladesail::solver::recovery::DisplacementRule;
use criterion::{criterion_group, Criterion};
use std::time::Instant;

/// The Epps–Chandra strip with a 30° tip (Table C.1, in-lbf-s), under sudden gravity.
fn strip() -> BeamProblem {
    let stiffness = Stiffness::Classical {
        ea: 6.678e5,
        gj: 333.396,
        ei_flap: 220.875,
        ei_lag: 5.56486e4,
        ga2: None,
        ga3: None,
    };
    let mass = MassProperties {
        mass_per_length: 1.581e-5,
        i_flap: 5.230e-9,
        i_lag: 1.318e-6,
        i_cross: 0.0,
        cg_offset: [0.0, 0.0],
    };
    let section = SectionConstants {
        compliance: stiffness.compliance().unwrap(),
        inertia: mass.inertia_matrix(),
        actuation: Vec6::zeros(),
    };
    let specs: Vec<ElementSpec> = (0..25)
        .map(|k| ElementSpec {
            length_m: 1.5,
            section: section.clone(),
            curvature_per_m: Vec3::zeros(),
            kink: if k == 21 {
                kink_frame(30f64.to_radians(), 0.0)
            } else {
                Mat3::identity()
            },
        })
        .collect();
    BeamProblem {
        model: BeamModel::new(&specs, StructuralDamping::default()),
        root: RootMotion::default(),
        tip: TipLoad::default(),
        distributed: vec![(Vec3::zeros(), Vec3::zeros()); 25],
        gravity: Vec3::new(0.0, 0.0, -386.09),
        newton: NewtonOptions::default(),
        displacement_rule: DisplacementRule::Midpoint,
    }
}

const STEPS: usize = 200;

fn run(p: &BeamProblem) -> usize {
    let mut t = Transient::new(p, 0.15, Averaging::ZAveraged, p.rigid_state(0.0, false));
    for _ in 0..STEPS {
        t.advance(1e-3).unwrap();
    }
    t.statistics.newton_iterations
}

fn element_iterations(c: &mut Criterion) {
    let modified = strip();
    let mut full = strip();
    full.newton.reuse_jacobian = false;
    let mut group = c.benchmark_group("beam");
    group.sample_size(20);
    group.bench_function("epps_chandra_25el_200_steps_modified_newton", |b| {
        b.iter(|| run(&modified))
    });
    group.bench_function("epps_chandra_25el_200_steps_full_newton", |b| {
        b.iter(|| run(&full))
    });
    group.finish();
    for (name, p) in [("modified Newton", &modified), ("full Newton", &full)] {
        let iterations = run(p);
        let clock = Instant::now();
        let reps = 5;
        for _ in 0..reps {
            run(p);
        }
        let per_run = clock.elapsed().as_secs_f64() / reps as f64;
        println!(
            "beam ({name}): {STEPS} steps, {iterations} Newton iterations ({:.2}/step), {:.3e} element-Newton-iterations/s, {:.2} µs per element-step, on one core",
            iterations as f64 / STEPS as f64,
            (iterations * 25) as f64 / per_run,
            per_run / (STEPS * 25) as f64 * 1e6
        );
    }
}

fn nrel5mw() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/beams/nrel5mw-spin.toml"
    );
    let out = std::env::temp_dir().join("bladesail-bench-nrel5mw");
    let clock = Instant::now();
    let report = beam::run(std::path::Path::new(file), Some(&out)).expect("the NREL case runs");
    println!(
        "nrel5mw-spin: wall {:.2} s (command total {:.2} s)\n{report}",
        clock.elapsed().as_secs_f64(),
        clock.elapsed().as_secs_f64()
    );
}

criterion_group!(benches, element_iterations);

fn main() {
    benches();
    nrel5mw();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
}
