//! Newton's method on block-tridiagonal systems, with row and column scaling and convergence on
//! scaled norms (the unknowns differ by many orders of magnitude: forces ~1e3 N, velocities
//! ~1e2 m/s, compliances ~1e-7).

use super::block_tridiagonal::BlockTridiagonal;
use nalgebra::SVector;

/// A nonlinear system `r(y) = 0` whose Jacobian is block tridiagonal.
pub trait BlockSystem<const B: usize> {
    /// Residual and Jacobian at `y`.
    fn assemble(
        &mut self,
        y: &[SVector<f64, B>],
        residual: &mut [SVector<f64, B>],
        jacobian: &mut BlockTridiagonal<B>,
    );
}

/// Typical magnitudes of the unknowns of a block (column scale) and of the equations (row scale).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scales<const B: usize> {
    pub unknown: SVector<f64, B>,
    pub equation: SVector<f64, B>,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct NewtonOptions {
    /// Converged when the scaled increment is below this ...
    pub tolerance: f64,
    /// ... and the scaled residual below this (its round-off floor is higher: it sums terms as
    /// large as the largest internal load).
    pub residual_tolerance: f64,
    pub max_iterations: usize,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tolerance: 1e-10,
            residual_tolerance: 1e-8,
            max_iterations: 20,
        }
    }
}

impl NewtonOptions {
    fn met(&self, outcome: &NewtonOutcome) -> bool {
        outcome.increment <= self.tolerance && outcome.residual <= self.residual_tolerance
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonOutcome {
    pub converged: bool,
    pub iterations: usize,
    /// Scaled ∞-norms at the last iteration.
    pub residual: f64,
    pub increment: f64,
}

fn scaled_norm<const B: usize>(v: &[SVector<f64, B>], scale: &SVector<f64, B>) -> f64 {
    v.iter()
        .flat_map(|b| b.iter().zip(scale.iter()).map(|(x, s)| (x / s).abs()))
        .fold(0.0, |m: f64, x| if x.is_nan() { f64::INFINITY } else { m.max(x) })
}

/// Iterates `y ← y − J⁻¹ r` from the given `y`. The linear solve runs on the scaled system
/// `(R J C)(C⁻¹ δ) = −R r` with `R = 1/equation`, `C = unknown`.
pub fn solve<const B: usize, S: BlockSystem<B>>(
    system: &mut S,
    y: &mut [SVector<f64, B>],
    scales: &Scales<B>,
    options: &NewtonOptions,
) -> NewtonOutcome {
    let n = y.len();
    let mut residual = vec![SVector::<f64, B>::zeros(); n];
    let mut jacobian = BlockTridiagonal::<B>::zeros(n);
    let row = scales.equation.map(|s| 1.0 / s);
    let mut outcome = NewtonOutcome {
        converged: false,
        iterations: 0,
        residual: f64::INFINITY,
        increment: f64::INFINITY,
    };
    for it in 1..=options.max_iterations {
        system.assemble(y, &mut residual, &mut jacobian);
        outcome.iterations = it;
        outcome.residual = scaled_norm(&residual, &scales.equation);
        if !outcome.residual.is_finite() {
            return outcome;
        }
        if options.met(&outcome) {
            outcome.converged = true;
            return outcome;
        }
        jacobian.scale(&row, &scales.unknown);
        let mut delta: Vec<SVector<f64, B>> =
            residual.iter().map(|r| -r.component_mul(&row)).collect();
        if jacobian.solve(&mut delta).is_none() {
            outcome.increment = f64::INFINITY;
            return outcome;
        }
        outcome.increment = delta
            .iter()
            .flat_map(|d| d.iter())
            .fold(0.0, |m: f64, x| if x.is_nan() { f64::INFINITY } else { m.max(x.abs()) });
        for (yk, dk) in y.iter_mut().zip(delta.iter()) {
            *yk += dk.component_mul(&scales.unknown);
        }
        if !outcome.increment.is_finite() {
            return outcome;
        }
    }
    // One last residual at the final iterate decides convergence.
    system.assemble(y, &mut residual, &mut jacobian);
    outcome.residual = scaled_norm(&residual, &scales.equation);
    outcome.converged = options.met(&outcome);
    outcome
}
