//! The analytic element Jacobian equals finite differences, with
//! curvature, a kink, actuation, gravity states, a CG offset and coupled 6×6 flexibility.

use crate::common;

use bladesail::model::beam::kink_frame;
use bladesail::physics::beam::{
    element_jacobian, element_rate_matrix, element_residual, element_stress_damping_jacobian,
    element_stress_damping_residual, ElementConstants, ElementHistory, ElementLoad, NodeValues,
    StepWeights, NODE_DOF,
};
use bladesail::physics::linalg::{Mat6, Vec3, Vec6};
use common::Lcg;

fn random_element(rng: &mut Lcg) -> ElementConstants {
    // A symmetric positive definite coupled stiffness → coupled compliance.
    let a = Mat6::from_fn(|_, _| rng.next());
    let stiffness = a * a.transpose() + Mat6::from_diagonal(&Vec6::from_element(3.0));
    let compliance = stiffness.try_inverse().unwrap();
    let mass = bladesail::model::section::MassProperties {
        mass_per_length: 1.3,
        i_flap: 0.02,
        i_lag: 0.3,
        i_cross: 0.01,
        cg_offset: [0.05, -0.02],
    };
    let inertia = mass.inertia_matrix();
    ElementConstants {
        length_m: 0.37,
        compliance,
        inertia,
        damping: bladesail::model::section::damping_matrix(&inertia, &compliance, 0.004, 0.003),
        curvature: Vec3::new(0.3 * rng.next(), 0.2 * rng.next(), 0.1 * rng.next()),
        frame_break: kink_frame(0.4, 0.2),
    }
}

fn check(weights: StepWeights, seed: u64) {
    let mut rng = Lcg(seed);
    let e = random_element(&mut rng);
    let a = element_rate_matrix(&e);
    let left = NodeValues::from_fn(|_, _| rng.next());
    let right = NodeValues::from_fn(|_, _| rng.next());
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
    let history = ElementHistory {
        rate_offset: NodeValues::from_fn(|_, _| rng.next()),
        residual_offset: NodeValues::from_fn(|_, _| rng.next()),
        midpoint_prev: NodeValues::from_fn(|_, _| rng.next()),
        difference_prev: NodeValues::from_fn(|_, _| rng.next()),
        difference_rate_offset: Vec6::from_fn(|_, _| rng.next()),
    };
    let (d_left, d_right) =
        element_jacobian(&e, &a, &left, &right, &load, &load_eval, &weights, &history);
    compare(
        (d_left, d_right),
        |l, r| element_residual(&e, &a, l, r, &load, &load_eval, &weights, &history),
        (left, right),
    );
}

/// The analytic `(∂r/∂left, ∂r/∂right)` against central differences of `residual`.
fn compare(
    (d_left, d_right): (
        bladesail::physics::beam::ElementMatrix,
        bladesail::physics::beam::ElementMatrix,
    ),
    residual: impl Fn(&NodeValues, &NodeValues) -> NodeValues,
    (left, right): (NodeValues, NodeValues),
) {
    let h = 1e-6;
    for (which, analytic) in [(0, d_left), (1, d_right)] {
        for j in 0..NODE_DOF {
            let mut plus = [left, right];
            let mut minus = [left, right];
            plus[which][j] += h;
            minus[which][j] -= h;
            let fd = (residual(&plus[0], &plus[1]) - residual(&minus[0], &minus[1])) / (2.0 * h);
            for i in 0..NODE_DOF {
                let err = (fd[i] - analytic[(i, j)]).abs();
                let scale = 1.0 + analytic[(i, j)].abs();
                assert!(
                    err <= 1e-6 * scale,
                    "node {which} entry ({i},{j}): analytic {} vs FD {}",
                    analytic[(i, j)],
                    fd[i]
                );
            }
        }
    }
}

#[test]
fn steady_jacobian_matches_finite_differences() {
    check(StepWeights::STEADY, 7);
}

#[test]
fn z_averaged_step_jacobian_matches_finite_differences() {
    check(
        StepWeights {
            rate: 1.5,
            rate_gain: 80.0,
            spatial: 0.77,
            state_average: 0.0,
        },
        11,
    );
}

#[test]
fn state_averaged_step_jacobian_matches_finite_differences() {
    check(
        StepWeights {
            rate: 0.8,
            rate_gain: 120.0,
            spatial: 1.0,
            state_average: 0.23,
        },
        13,
    );
}

/// BeamDyn's stress damping (`element_stress_damping`) in a Z-averaged step: its Jacobian,
/// through the midpoint's and the nodal difference's rates, equals finite differences.
#[test]
fn stress_damping_jacobian_matches_finite_differences() {
    let mut rng = Lcg(17);
    let e = random_element(&mut rng);
    let mu = Vec6::from_fn(|_, _| 0.01 * (1.0 + rng.next()));
    let left = NodeValues::from_fn(|_, _| rng.next());
    let right = NodeValues::from_fn(|_, _| rng.next());
    let load = ElementLoad {
        force_per_length: Vec3::zeros(),
        moment_per_length: Vec3::zeros(),
        actuation: Vec6::from_fn(|_, _| 0.3 * rng.next()),
        actuation_rate: Vec6::from_fn(|_, _| rng.next()),
    };
    let weights = StepWeights {
        rate: 1.5,
        rate_gain: 80.0,
        spatial: 0.77,
        state_average: 0.0,
    };
    let history = ElementHistory {
        rate_offset: NodeValues::from_fn(|_, _| rng.next()),
        residual_offset: NodeValues::zeros(),
        midpoint_prev: NodeValues::zeros(),
        difference_prev: NodeValues::zeros(),
        difference_rate_offset: Vec6::from_fn(|_, _| rng.next()),
    };
    let analytic =
        element_stress_damping_jacobian(&e, &mu, &left, &right, &load, &weights, &history);
    assert!(analytic.0.norm() > 1.0, "the damping acts");
    compare(
        analytic,
        |l, r| element_stress_damping_residual(&e, &mu, l, r, &load, &weights, &history),
        (left, right),
    );
}
