//! Modal analysis about a steady state: the linearized problem `J_A·ẏ + J_G·y = 0` (with `J_A`
//! the rate Jacobian and `J_G` the steady Jacobian) as the generalized eigenproblem
//! `(λ·J_A + J_G)·y = 0`, solved through `J_G⁻¹·J_A·y = −(1/λ)·y` so that the algebraic rows
//! (shear-rigid sections, gravity transport) give the harmless eigenvalue `1/λ = 0`.

use super::beam_solver::{BeamProblem, BeamState};
use super::beam_system::BeamSystem;
use super::block_tridiagonal::BlockTridiagonal;
use super::newton::BlockSystem;
use crate::error::{Error, Result};
use crate::physics::beam::{
    ElementHistory, NodeValues, StepWeights, FORCE, NODE_DOF, ROW_GRAVITY,
};
use nalgebra::{Complex, DMatrix, DVector};

/// QR sweeps allowed per row of the reduced matrix before the modal analysis gives up.
const SCHUR_ITERATIONS_PER_ROW: usize = 100;
/// A subdiagonal entry this small against its neighbours on the diagonal deflates the QR
/// sweeps: 64 ulps rather than nalgebra's one, since the reduced matrix spans many decades
/// (the algebraic rows' zero eigenvalues beside stress damping's dense cluster of real roots)
/// and round-off can keep an entry of that cluster above one ulp for ever.
const SCHUR_TOLERANCE: f64 = 64.0 * f64::EPSILON;

/// The largest damping ratio `−Re(λ)/|λ|` of a root reported as a mode. Under stiffness-
/// proportional damping every overdamped mode leaves a real root in `[−2/μ, −1/μ]`; that dense
/// cluster of real roots comes out of the QR iteration partly as complex pairs with small,
/// spurious imaginary parts (ζ ≈ 0.9996 on the damped strip), which are not oscillations.
const OSCILLATORY_DAMPING_RATIO: f64 = 0.99;

/// One natural mode.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Mode {
    pub frequency_hz: f64,
    /// `−Re(λ)/|λ|`.
    pub damping_ratio: f64,
    /// Nodal velocity amplitude (B components, nodes 1..N), normalized to a largest entry of 1.
    pub velocity_shape: Vec<[f64; 3]>,
    /// Nodal angular-velocity amplitude, with the same normalization.
    pub angular_velocity_shape: Vec<[f64; 3]>,
}

fn dense(system: &BlockTridiagonal<NODE_DOF>) -> DMatrix<f64> {
    let n = system.blocks();
    let mut m = DMatrix::zeros(n * NODE_DOF, n * NODE_DOF);
    for k in 0..n {
        m.view_mut((k * NODE_DOF, k * NODE_DOF), (NODE_DOF, NODE_DOF))
            .copy_from(&system.diagonal[k]);
        if k > 0 {
            m.view_mut((k * NODE_DOF, (k - 1) * NODE_DOF), (NODE_DOF, NODE_DOF))
                .copy_from(&system.lower[k]);
        }
        if k + 1 < n {
            m.view_mut((k * NODE_DOF, (k + 1) * NODE_DOF), (NODE_DOF, NODE_DOF))
                .copy_from(&system.upper[k]);
        }
    }
    m
}

fn jacobian(
    problem: &BeamProblem,
    state: &BeamState,
    weights: StepWeights,
    histories: &[ElementHistory],
) -> DMatrix<f64> {
    let n = problem.model.element_count();
    let mut system = BeamSystem::new(
        &problem.model,
        state.root,
        problem.tip,
        &state.loads,
        &state.loads,
        histories,
        weights,
        &state.unknowns,
    );
    let mut residual = vec![NodeValues::zeros(); n];
    let mut jac = system.jacobian(n);
    system.assemble(&state.unknowns, &mut residual, Some(&mut jac));
    dense(&jac)
}

/// The lowest `count` oscillatory modes about `state` (a steady solution), ascending in
/// frequency; roots damped beyond [`OSCILLATORY_DAMPING_RATIO`] are left out.
pub fn modes(problem: &BeamProblem, state: &BeamState, count: usize) -> Result<Vec<Mode>> {
    let n = problem.model.element_count();
    let at_rest = vec![ElementHistory::zero(); n];
    let stiffness = jacobian(problem, state, StepWeights::STEADY, &at_rest);
    // The rate Jacobian: only the rate terms, unit gain, about rates that vanish at the state
    // (stress damping's Jacobian holds its resultant); the gravity rows carry no rate.
    let still: Vec<ElementHistory> = state
        .elements
        .iter()
        .map(|e| ElementHistory {
            rate_offset: -e.midpoint,
            difference_rate_offset: -e.difference.fixed_rows::<6>(FORCE),
            ..ElementHistory::zero()
        })
        .collect();
    let mut mass = jacobian(
        problem,
        state,
        StepWeights {
            rate: 1.0,
            rate_gain: 1.0,
            spatial: 0.0,
            state_average: 0.0,
        },
        &still,
    );
    for k in 0..n {
        mass.view_mut((k * NODE_DOF + ROW_GRAVITY, 0), (3, n * NODE_DOF))
            .fill(0.0);
    }
    let lu = stiffness.clone().lu();
    let reduced = lu.solve(&mass).ok_or_else(|| Error::Convergence {
        time_s: state.time_s,
        iterations: 0,
        residual: f64::INFINITY,
        increment: f64::INFINITY,
        context: "modal analysis: the steady Jacobian is singular".into(),
    })?;
    // nalgebra's own `complex_eigenvalues` iterates without a bound, and the reduced matrix of an
    // unloaded, non-rotating beam (exactly repeated eigenvalues) never converges.
    let size = reduced.nrows();
    let schur = nalgebra::linalg::Schur::try_new(
        reduced,
        SCHUR_TOLERANCE,
        SCHUR_ITERATIONS_PER_ROW * size,
    )
    .ok_or_else(|| Error::Convergence {
        time_s: state.time_s,
        iterations: SCHUR_ITERATIONS_PER_ROW * size,
        residual: f64::NAN,
        increment: f64::NAN,
        context: "not Newton but the modal analysis's eigenvalue (QR) iteration, which did not \
                  converge: an unloaded, non-rotating beam has repeated modes; load or spin it \
                  slightly"
            .into(),
    })?;
    let mu = schur.complex_eigenvalues();
    let largest = mu.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut lambdas: Vec<Complex<f64>> = mu
        .iter()
        .filter(|z| z.norm() > 1e-12 * largest && z.im > 1e-9 * largest)
        .map(|z| -Complex::new(1.0, 0.0) / z)
        .filter(|lambda| -lambda.re < OSCILLATORY_DAMPING_RATIO * lambda.norm())
        .collect();
    lambdas.sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
    lambdas.truncate(count);
    let stiffness_c = stiffness.map(|v| Complex::new(v, 0.0));
    let mass_c = mass.map(|v| Complex::new(v, 0.0));
    Ok(lambdas
        .into_iter()
        .map(|lambda| {
            let shape = null_vector(&(mass_c.clone() * lambda + &stiffness_c));
            mode_from(lambda, &shape, n)
        })
        .collect())
}

/// The null vector of a (numerically) singular matrix by inverse iteration from a slightly
/// shifted factorization.
fn null_vector(a: &DMatrix<Complex<f64>>) -> DVector<Complex<f64>> {
    let size = a.nrows();
    let shift = a.iter().map(|z| z.norm()).fold(0.0, f64::max) * 1e-10;
    let shifted = a + DMatrix::<Complex<f64>>::identity(size, size) * Complex::new(shift, 0.0);
    let lu = shifted.lu();
    let mut v = DVector::from_element(size, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        if let Some(next) = lu.solve(&v) {
            let norm = next.norm();
            v = next / Complex::new(norm, 0.0);
        }
    }
    v
}

fn mode_from(lambda: Complex<f64>, shape: &DVector<Complex<f64>>, n: usize) -> Mode {
    // Rotate the complex shape so that its largest velocity entry is real, then keep real parts.
    let (at, _) = (0..n)
        .flat_map(|k| (6..12).map(move |i| k * NODE_DOF + i))
        .map(|i| (i, shape[i].norm()))
        .fold((0, 0.0), |best, c| if c.1 > best.1 { c } else { best });
    let phase = shape[at].conj() / shape[at].norm().max(f64::MIN_POSITIVE);
    let real: Vec<f64> = shape.iter().map(|z| (z * phase).re).collect();
    let peak = (0..n)
        .flat_map(|k| (6..12).map(move |i| k * NODE_DOF + i))
        .map(|i| real[i].abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let pick = |k: usize, at: usize| {
        [
            real[k * NODE_DOF + at] / peak,
            real[k * NODE_DOF + at + 1] / peak,
            real[k * NODE_DOF + at + 2] / peak,
        ]
    };
    Mode {
        frequency_hz: lambda.im.abs() / (2.0 * std::f64::consts::PI),
        damping_ratio: -lambda.re / lambda.norm(),
        velocity_shape: (0..n).map(|k| pick(k, 6)).collect(),
        angular_velocity_shape: (0..n).map(|k| pick(k, 9)).collect(),
    }
}
