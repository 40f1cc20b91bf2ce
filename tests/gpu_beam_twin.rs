//! The WGSL beam element (`shaders/beam.wgsl`) equals its Rust twin (`physics::beam`) on random
//! elements: curvature, kinks, actuation and its rate, gravity states, coupled compliance, CG
//! offset, and the three weight sets (steady, Z-averaged, state-averaged). Skips without an f64
//! adapter unless `BLADESAIL_REQUIRE_GPU=1`.

mod common;

use bladesail::batch::gpu::beam::{BeamTwinKernel, ElementInput, BEAM_TWIN_WGSL, BEAM_WGSL};
use bladesail::batch::gpu::{GpuContext, LINALG_WGSL};
use bladesail::model::beam::kink_frame;
use bladesail::model::section::{damping_matrix, MassProperties};
use bladesail::physics::beam::{
    element_jacobian, element_rate_matrix, element_residual, ElementConstants, ElementHistory,
    ElementLoad, ElementMatrix, NodeValues, StepWeights, NODE_DOF,
};
use bladesail::physics::linalg::{Mat3, Mat6, Vec3, Vec6};
use common::Lcg;
use std::sync::OnceLock;

/// The context and the compiled kernel, once per test binary (lavapipe compiles for seconds).
fn gpu() -> Option<&'static (GpuContext, BeamTwinKernel)> {
    static GPU: OnceLock<Option<(GpuContext, BeamTwinKernel)>> = OnceLock::new();
    GPU.get_or_init(|| {
        let ctx = GpuContext::for_tests()?;
        let start = std::time::Instant::now();
        let kernel = BeamTwinKernel::new(&ctx).expect("beam_twin compiles");
        eprintln!(
            "beam_twin pipeline built in {:.1} s",
            start.elapsed().as_secs_f64()
        );
        Some((ctx, kernel))
    })
    .as_ref()
}

fn random_constants(rng: &mut Lcg, straight: bool) -> ElementConstants {
    // A symmetric positive definite coupled stiffness → coupled compliance.
    let a = Mat6::from_fn(|_, _| rng.next());
    let stiffness = a * a.transpose() + Mat6::from_diagonal(&Vec6::from_element(3.0));
    let compliance = stiffness.try_inverse().unwrap();
    let mass = MassProperties {
        mass_per_length: 1.0 + 0.5 * rng.next(),
        i_flap: 0.02 + 0.01 * rng.next(),
        i_lag: 0.3 + 0.1 * rng.next(),
        i_cross: 0.01 * rng.next(),
        cg_offset: [0.05 * rng.next(), 0.02 * rng.next()],
    };
    let inertia = mass.inertia_matrix();
    let (curvature, frame_break) = if straight {
        (Vec3::zeros(), Mat3::identity())
    } else {
        (
            Vec3::new(0.3 * rng.next(), 0.2 * rng.next(), 0.1 * rng.next()),
            kink_frame(0.5 * rng.next(), 0.3 * rng.next()),
        )
    };
    ElementConstants {
        length_m: 0.2 + 0.3 * (1.0 + rng.next()),
        compliance,
        inertia,
        damping: damping_matrix(&inertia, &compliance, 0.004 * (1.0 + rng.next()), 0.003),
        curvature,
        frame_break,
    }
}

fn random_node(rng: &mut Lcg) -> NodeValues {
    NodeValues::from_fn(|_, _| rng.next())
}

/// Weight set `kind % 3`: steady, Z-averaged step, state-averaged step (as tests/beam_jacobian.rs).
fn random_weights(rng: &mut Lcg, kind: usize) -> StepWeights {
    match kind % 3 {
        0 => StepWeights::STEADY,
        1 => StepWeights {
            rate: 1.5 + 0.3 * rng.next(),
            rate_gain: 80.0 * (1.5 + rng.next()),
            spatial: 0.77 + 0.1 * rng.next(),
            state_average: 0.0,
        },
        _ => StepWeights {
            rate: 0.8 + 0.2 * rng.next(),
            rate_gain: 120.0 * (1.5 + rng.next()),
            spatial: 1.0,
            state_average: 0.23 + 0.1 * rng.next(),
        },
    }
}

fn random_input(rng: &mut Lcg, lane: usize) -> ElementInput {
    let load = ElementLoad {
        force_per_length: Vec3::new(rng.next(), rng.next(), rng.next()),
        moment_per_length: Vec3::new(rng.next(), rng.next(), rng.next()),
        actuation: Vec6::from_fn(|_, _| 0.3 * rng.next()),
        actuation_rate: Vec6::from_fn(|_, _| rng.next()),
    };
    let load_eval = ElementLoad {
        actuation: load.actuation * 0.7,
        ..load
    };
    ElementInput {
        constants: random_constants(rng, lane.is_multiple_of(7)),
        left: random_node(rng),
        right: random_node(rng),
        load,
        load_eval,
        weights: random_weights(rng, lane),
        history: ElementHistory {
            rate_offset: random_node(rng),
            residual_offset: random_node(rng),
            midpoint_prev: random_node(rng),
            difference_prev: random_node(rng),
        },
    }
}

/// Largest `|gpu − cpu| / max(1, |cpu|)` over the entries.
fn worst_relative(gpu: &[f64], cpu: &[f64]) -> f64 {
    gpu.iter()
        .zip(cpu)
        .map(|(g, c)| (g - c).abs() / c.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// Per entry, relative to `max(1, |CPU value|)` (entries are O(1)–O(100) here, so this is the
/// relative error of the larger ones and the absolute error of the small ones).
const TOLERANCE: f64 = 1e-12;

fn compare(lanes: usize, seed: u64) {
    let Some((ctx, kernel)) = gpu() else { return };
    let mut rng = Lcg(seed);
    let inputs: Vec<ElementInput> = (0..lanes).map(|l| random_input(&mut rng, l)).collect();
    let start = std::time::Instant::now();
    let outputs = kernel.evaluate(ctx, &inputs).expect("beam_twin runs");
    eprintln!(
        "{lanes} elements evaluated on the GPU in {:.2} s",
        start.elapsed().as_secs_f64()
    );
    assert_eq!(outputs.len(), lanes);
    let (mut worst_r, mut worst_j) = (0.0f64, 0.0f64);
    for (lane, (x, out)) in inputs.iter().zip(&outputs).enumerate() {
        let e = &x.constants;
        let a = element_rate_matrix(e);
        let args = (
            &x.left,
            &x.right,
            &x.load,
            &x.load_eval,
            &x.weights,
            &x.history,
        );
        let r = element_residual(e, &a, args.0, args.1, args.2, args.3, args.4, args.5);
        let (dl, dr) = element_jacobian(e, &a, args.0, args.1, args.2, args.3, args.4, args.5);
        let err_r = worst_relative(out.residual.as_slice(), r.as_slice());
        let err_j = worst_relative(out.d_left.as_slice(), dl.as_slice())
            .max(worst_relative(out.d_right.as_slice(), dr.as_slice()));
        assert!(
            err_r <= TOLERANCE,
            "lane {lane} ({:?}): residual differs by {err_r:e}\nGPU {:?}\nCPU {:?}",
            x.weights,
            out.residual.as_slice(),
            r.as_slice()
        );
        assert!(
            err_j <= TOLERANCE,
            "lane {lane} ({:?}): Jacobian differs by {err_j:e}{}",
            x.weights,
            first_difference(&out.d_left, &dl, &out.d_right, &dr)
        );
        worst_r = worst_r.max(err_r);
        worst_j = worst_j.max(err_j);
    }
    eprintln!("{lanes} elements: worst residual {worst_r:.2e}, worst Jacobian {worst_j:.2e}");
}

fn first_difference(
    gl: &ElementMatrix,
    cl: &ElementMatrix,
    gr: &ElementMatrix,
    cr: &ElementMatrix,
) -> String {
    for (name, g, c) in [("left", gl, cl), ("right", gr, cr)] {
        for i in 0..NODE_DOF {
            for j in 0..NODE_DOF {
                if (g[(i, j)] - c[(i, j)]).abs() > TOLERANCE * c[(i, j)].abs().max(1.0) {
                    return format!(
                        ": first at ∂r/∂{name} ({i},{j}): GPU {} CPU {}",
                        g[(i, j)],
                        c[(i, j)]
                    );
                }
            }
        }
    }
    String::new()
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
    for (name, source) in [
        ("linalg", LINALG_WGSL),
        ("beam", BEAM_WGSL),
        ("beam_twin", BEAM_TWIN_WGSL),
    ] {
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
