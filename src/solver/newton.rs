//! Newton's method on block-tridiagonal systems, with row and column scaling and convergence on
//! scaled norms (the unknowns differ by many orders of magnitude: forces ~1e3 N, velocities
//! ~1e2 m/s, compliances ~1e-7).

use super::block_tridiagonal::BlockTridiagonal;
use nalgebra::SVector;

/// A nonlinear system `r(y) = 0` whose Jacobian is block tridiagonal.
pub trait BlockSystem<const B: usize> {
    /// The residual at `y`, and the Jacobian when asked for.
    fn assemble(
        &mut self,
        y: &[SVector<f64, B>],
        residual: &mut [SVector<f64, B>],
        jacobian: Option<&mut BlockTridiagonal<B>>,
    );

    /// A new empty Jacobian with this system's block sparsity.
    fn jacobian(&self, blocks: usize) -> BlockTridiagonal<B> {
        BlockTridiagonal::zeros(blocks)
    }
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
    /// Keep the factored Jacobian while the iterations contract fast enough (modified Newton);
    /// `false`: a new Jacobian at every iteration (full Newton, as the thesis).
    pub reuse_jacobian: bool,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tolerance: 1e-10,
            residual_tolerance: 1e-8,
            max_iterations: 20,
            reuse_jacobian: true,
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

/// Modified Newton refactors when an increment is larger than this fraction of the one before.
const REFRESH_RATIO: f64 = 0.1;

impl NewtonOutcome {
    /// The error for a solve that did not converge, at time `time_s`.
    pub fn failure(&self, time_s: f64, context: String) -> crate::error::Error {
        crate::error::Error::Convergence {
            time_s,
            iterations: self.iterations,
            residual: self.residual,
            increment: self.increment,
            context,
        }
    }
}

/// The scales of block k: a slice shorter than the system repeats its last entry.
fn block_scales<const B: usize>(scales: &[Scales<B>], k: usize) -> &Scales<B> {
    &scales[k.min(scales.len() - 1)]
}

fn scaled_norm<const B: usize>(
    v: &[SVector<f64, B>],
    scales: &[Scales<B>],
    of: fn(&Scales<B>) -> &SVector<f64, B>,
) -> f64 {
    v.iter()
        .enumerate()
        .flat_map(|(k, b)| {
            let s = of(block_scales(scales, k));
            b.iter().zip(s.iter()).map(|(x, s)| (x / s).abs())
        })
        .fold(
            0.0,
            |m: f64, x| if x.is_nan() { f64::INFINITY } else { m.max(x) },
        )
}

/// Iterates `y ← y − J⁻¹ r` from the given `y`. The linear solve runs on the scaled system
/// `(R J C)(C⁻¹ δ) = −R r` with `R = 1/equation`, `C = unknown`. `scales` are per block; a
/// slice shorter than the system repeats its last entry (one entry: the same for all blocks).
pub fn solve<const B: usize, S: BlockSystem<B>>(
    system: &mut S,
    y: &mut [SVector<f64, B>],
    scales: &[Scales<B>],
    options: &NewtonOptions,
) -> NewtonOutcome {
    let n = y.len();
    let mut residual = vec![SVector::<f64, B>::zeros(); n];
    let mut jacobian = system.jacobian(n);
    let rows: Vec<SVector<f64, B>> = scales.iter().map(|s| s.equation.map(|e| 1.0 / e)).collect();
    let columns: Vec<SVector<f64, B>> = scales.iter().map(|s| s.unknown).collect();
    let row = |k: usize| rows[k.min(rows.len() - 1)];
    let mut outcome = NewtonOutcome {
        converged: false,
        iterations: 0,
        residual: f64::INFINITY,
        increment: f64::INFINITY,
    };
    let mut factored = false;
    let mut previous_increment = f64::INFINITY;
    for it in 1..=options.max_iterations {
        // A fresh Jacobian at the start, at every iteration for full Newton, and whenever the
        // last increment shrank by less than REFRESH_RATIO. It is assembled with the residual,
        // unless the last increment already met the tolerance (then likely converged).
        let stale = !factored
            || !options.reuse_jacobian
            || outcome.increment > REFRESH_RATIO * previous_increment;
        let mut assembled = stale && outcome.increment > options.tolerance;
        system.assemble(y, &mut residual, assembled.then_some(&mut jacobian));
        outcome.residual = scaled_norm(&residual, scales, |s| &s.equation);
        if !outcome.residual.is_finite() {
            return outcome;
        }
        if options.met(&outcome) {
            outcome.converged = true;
            return outcome;
        }
        outcome.iterations = it;
        if stale {
            if !assembled {
                system.assemble(y, &mut residual, Some(&mut jacobian));
                assembled = true;
            }
            jacobian.scale(&rows, &columns);
            if jacobian.factor().is_none() {
                outcome.increment = f64::INFINITY;
                return outcome;
            }
            factored = true;
        }
        let mut delta: Vec<SVector<f64, B>> = residual
            .iter()
            .enumerate()
            .map(|(k, r)| -r.component_mul(&row(k)))
            .collect();
        jacobian.solve_factored(&mut delta);
        previous_increment = if assembled {
            f64::INFINITY
        } else {
            outcome.increment
        };
        outcome.increment = delta.iter().flat_map(|d| d.iter()).fold(0.0, |m: f64, x| {
            if x.is_nan() {
                f64::INFINITY
            } else {
                m.max(x.abs())
            }
        });
        for (k, (yk, dk)) in y.iter_mut().zip(delta.iter()).enumerate() {
            *yk += dk.component_mul(&block_scales(scales, k).unknown);
        }
        if !outcome.increment.is_finite() {
            return outcome;
        }
    }
    // One last residual at the final iterate decides convergence.
    system.assemble(y, &mut residual, None);
    outcome.residual = scaled_norm(&residual, scales, |s| &s.equation);
    outcome.converged = options.met(&outcome);
    outcome
}
