//! The WGSL beam element (`shaders/beam.wgsl`) against `physics::beam` on random elements:
//! curvature, kinks, actuation and its rate, coupled compliance, CG offset, and the three weight
//! sets (steady, Z-averaged, state-averaged).

use super::{Agreement, Lcg};
use crate::batch::gpu::beam::{BeamTwinKernel, ElementInput};
use crate::batch::gpu::GpuContext;
use crate::error::Result;
use crate::model::beam::kink_frame;
use crate::model::section::{damping_matrix, MassProperties};
use crate::physics::beam::{
    element_jacobian, element_rate_matrix, element_residual, ElementConstants, ElementHistory,
    ElementLoad, NodeValues, StepWeights,
};
use crate::physics::linalg::{Mat3, Mat6, Vec3, Vec6};

/// Per entry, relative to `max(1, |CPU value|)`: the entries are O(1)–O(100), so this is the
/// relative error of the larger ones and the absolute error of the small ones.
pub const BEAM_TWIN_TOLERANCE: f64 = 1e-12;

fn random_constants(rng: &mut Lcg, straight: bool) -> ElementConstants {
    // A symmetric positive definite coupled stiffness → coupled compliance.
    let a = Mat6::from_fn(|_, _| rng.next());
    let stiffness = a * a.transpose() + Mat6::from_diagonal(&Vec6::from_element(3.0));
    let compliance = stiffness
        .try_inverse()
        .unwrap_or_else(|| Mat6::from_diagonal(&Vec6::from_element(1.0 / 3.0)));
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

/// Weight set `kind % 3`: steady, Z-averaged step, state-averaged step.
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
            // The kernels' beams take no stress damping.
            difference_rate_offset: Vec6::zeros(),
        },
    }
}

/// `lanes` random elements (seeded by `seed`) through the WGSL element and `physics::beam`:
/// the residual and both Jacobian blocks within [`BEAM_TWIN_TOLERANCE`].
pub fn beam_element(
    ctx: &GpuContext,
    kernel: &BeamTwinKernel,
    lanes: usize,
    seed: u64,
) -> Result<Agreement> {
    let mut rng = Lcg(seed);
    let inputs: Vec<ElementInput> = (0..lanes).map(|l| random_input(&mut rng, l)).collect();
    let start = std::time::Instant::now();
    let outputs = kernel.evaluate(ctx, &inputs)?;
    let mut agreement = Agreement::new("beam element (beam.wgsl)", lanes);
    agreement.gpu_seconds = start.elapsed().as_secs_f64();
    if outputs.len() != lanes {
        agreement.fail(format!("{} of {lanes} lanes came back", outputs.len()));
    }
    for (lane, (x, out)) in inputs.iter().zip(&outputs).enumerate() {
        let e = &x.constants;
        let a = element_rate_matrix(e);
        let (l, r, load, eval, w, h) = (
            &x.left,
            &x.right,
            &x.load,
            &x.load_eval,
            &x.weights,
            &x.history,
        );
        let residual = element_residual(e, &a, l, r, load, eval, w, h);
        let (d_left, d_right) = element_jacobian(e, &a, l, r, load, eval, w, h);
        let tol = BEAM_TWIN_TOLERANCE;
        agreement.check_all(
            "residual",
            lane,
            out.residual.as_slice(),
            residual.as_slice(),
            1.0,
            tol,
        );
        agreement.check_all(
            "∂r/∂left",
            lane,
            out.d_left.as_slice(),
            d_left.as_slice(),
            1.0,
            tol,
        );
        agreement.check_all(
            "∂r/∂right",
            lane,
            out.d_right.as_slice(),
            d_right.as_slice(),
            1.0,
            tol,
        );
    }
    agreement.require_quantities(&["residual", "∂r/∂left", "∂r/∂right"]);
    Ok(agreement)
}
