//! Newton's method on block-tridiagonal systems, with row and column scaling and convergence on
//! scaled norms (the unknowns differ by many orders of magnitude: forces ~1e3 N, velocities
//! ~1e2 m/s, compliances ~1e-7).

use super::block_tridiagonal::BlockTridiagonal;
use nalgebra::{SMatrix, SVector};

/// Rank of a [`Border`]: the six components of a load.
pub const BORDER_RANK: usize = 6;

/// A correction `U·Vᵀ` of the Jacobian that its tridiagonal blocks cannot hold: `U` is nonzero
/// in one block row only, `V` has a block for every block column. It is what a dead tip load
/// adds, whose tip components depend on the tip's orientation and so on every element.
#[derive(Clone, Debug, PartialEq)]
pub struct Border<const B: usize> {
    pub row_block: usize,
    pub u: SMatrix<f64, B, BORDER_RANK>,
    pub v: Vec<SMatrix<f64, B, BORDER_RANK>>,
}

/// A factored border on a factored, scaled Jacobian `J`: `W = J⁻¹U` and the LU factors of the
/// capacitance `I + VᵀW` of the Woodbury identity
/// `(J + UVᵀ)⁻¹b = J⁻¹b − W (I + VᵀW)⁻¹ Vᵀ J⁻¹b`.
struct FactoredBorder<const B: usize> {
    w: Vec<SMatrix<f64, B, BORDER_RANK>>,
    v: Vec<SMatrix<f64, B, BORDER_RANK>>,
    capacitance: nalgebra::LU<f64, nalgebra::Const<BORDER_RANK>, nalgebra::Const<BORDER_RANK>>,
}

impl<const B: usize> FactoredBorder<B> {
    /// Scales `border` as the Jacobian was (`U` by the rows, `V` by the columns) and factors it
    /// against the factored `jacobian`; `None` when the capacitance is singular.
    fn new(
        border: Border<B>,
        jacobian: &BlockTridiagonal<B>,
        row: impl Fn(usize) -> SVector<f64, B>,
        column: impl Fn(usize) -> SVector<f64, B>,
    ) -> Option<Self> {
        let n = jacobian.blocks();
        let u = SMatrix::<f64, B, BORDER_RANK>::from_fn(|i, j| {
            border.u[(i, j)] * row(border.row_block)[i]
        });
        let v: Vec<_> = (0..n)
            .map(|k| {
                SMatrix::<f64, B, BORDER_RANK>::from_fn(|i, j| border.v[k][(i, j)] * column(k)[i])
            })
            .collect();
        let mut w = vec![SMatrix::<f64, B, BORDER_RANK>::zeros(); n];
        for c in 0..BORDER_RANK {
            let mut rhs = vec![SVector::<f64, B>::zeros(); n];
            rhs[border.row_block] = u.column(c).into_owned();
            jacobian.solve_factored(&mut rhs);
            for (wk, x) in w.iter_mut().zip(rhs.iter()) {
                wk.set_column(c, x);
            }
        }
        let capacitance = nalgebra::SMatrix::<f64, BORDER_RANK, BORDER_RANK>::identity()
            + v.iter()
                .zip(w.iter())
                .map(|(vk, wk)| vk.transpose() * wk)
                .sum::<SMatrix<f64, BORDER_RANK, BORDER_RANK>>();
        let capacitance = capacitance.lu();
        capacitance
            .is_invertible()
            .then_some(FactoredBorder { w, v, capacitance })
    }

    /// `δ ← δ − W (I + VᵀW)⁻¹ Vᵀ δ` for `δ = J⁻¹b`.
    fn correct(&self, delta: &mut [SVector<f64, B>]) {
        let projected: SVector<f64, BORDER_RANK> = self
            .v
            .iter()
            .zip(delta.iter())
            .map(|(vk, dk)| vk.transpose() * dk)
            .sum();
        let Some(z) = self.capacitance.solve(&projected) else {
            return;
        };
        for (dk, wk) in delta.iter_mut().zip(self.w.iter()) {
            *dk -= wk * z;
        }
    }
}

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

    /// The part of the Jacobian at `y` outside its blocks, if any; asked right after `assemble`
    /// built the Jacobian at the same `y`.
    fn border(&mut self, _y: &[SVector<f64, B>]) -> Option<Border<B>> {
        None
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
    /// Keep the factored Jacobian while the iterations contract fast enough (modified Newton),
    /// also from one time step to the next where the solves share a [`NewtonWorkspace`];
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

/// The largest `|x|` over the blocks; NaN counts as ∞. Written for the compiler to vectorize
/// (a compare-and-select maximum, NaN tracked apart), as it runs once or twice per iteration.
fn max_abs<const B: usize>(blocks: impl Iterator<Item = SVector<f64, B>>) -> f64 {
    let (mut m, mut nan) = (0.0f64, false);
    for b in blocks {
        for x in b.iter() {
            let a = x.abs();
            nan |= a.is_nan();
            m = if a > m { a } else { m };
        }
    }
    if nan {
        f64::INFINITY
    } else {
        m
    }
}

/// The scaled ∞-norm of the residual `v`: entry i of block k times `rows[k][i]`, the reciprocal
/// of its equation scale (a slice shorter than the system repeats its last entry).
fn scaled_norm<const B: usize>(v: &[SVector<f64, B>], rows: &[SVector<f64, B>]) -> f64 {
    max_abs(
        v.iter()
            .enumerate()
            .map(|(k, b)| b.component_mul(&rows[k.min(rows.len() - 1)])),
    )
}

/// What Newton keeps between the solves of one system: its buffers, and the factored Jacobian
/// of the last solve, which the next solve starts from when the options reuse Jacobians (the
/// time steps of one lane: the Jacobian changes little over a step, and a stale one is refreshed
/// by the same contraction test as within a solve). A workspace serves one system layout and one
/// set of scales.
pub struct NewtonWorkspace<const B: usize> {
    residual: Vec<SVector<f64, B>>,
    delta: Vec<SVector<f64, B>>,
    /// The first guess of a solve that starts from kept factors, for its retry.
    first_guess: Vec<SVector<f64, B>>,
    jacobian: Option<BlockTridiagonal<B>>,
    border: Option<FactoredBorder<B>>,
    factored: bool,
    /// The time step the factors were made for ([`NewtonWorkspace::prepare_step`]).
    factors_dt: f64,
}

impl<const B: usize> Default for NewtonWorkspace<B> {
    fn default() -> Self {
        NewtonWorkspace {
            residual: Vec::new(),
            delta: Vec::new(),
            first_guess: Vec::new(),
            jacobian: None,
            border: None,
            factored: false,
            factors_dt: 0.0,
        }
    }
}

impl<const B: usize> NewtonWorkspace<B> {
    /// Readies the workspace for a time step of `dt`: factors made for another step size are
    /// dropped, as the rate terms of the Jacobian scale with 1/Δt.
    pub fn prepare_step(&mut self, dt: f64) {
        if self.factors_dt != dt {
            self.factored = false;
        }
        self.factors_dt = dt;
    }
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
    solve_in(&mut NewtonWorkspace::default(), system, y, scales, options)
}

/// [`solve`] in `workspace`, starting from its factored Jacobian if it holds one and the
/// options reuse Jacobians. Modified Newton can stall where full Newton converges (a stop
/// contact that switches within the step), the more so from factors kept from an earlier step,
/// so a failed modified solve is retried from its first guess: with a fresh Jacobian if it
/// started from kept factors, then with full Newton (the thesis's); only then does the caller
/// halve the step. The outcome counts every attempt's iterations. A solve that
/// does not converge, or converges by full Newton, leaves no factors behind.
pub fn solve_in<const B: usize, S: BlockSystem<B>>(
    workspace: &mut NewtonWorkspace<B>,
    system: &mut S,
    y: &mut [SVector<f64, B>],
    scales: &[Scales<B>],
    options: &NewtonOptions,
) -> NewtonOutcome {
    let full = NewtonOptions {
        reuse_jacobian: false,
        ..*options
    };
    let from_kept_factors = workspace.factored && options.reuse_jacobian;
    if options.reuse_jacobian {
        workspace.first_guess.clear();
        workspace.first_guess.extend_from_slice(y);
    }
    let mut outcome = iterate(workspace, system, y, scales, options);
    let mut last = options;
    for (applies, retry) in [
        (from_kept_factors, options),
        (options.reuse_jacobian, &full),
    ] {
        if outcome.converged || !applies {
            continue;
        }
        y.copy_from_slice(&workspace.first_guess);
        workspace.factored = false;
        let before = outcome.iterations;
        outcome = iterate(workspace, system, y, scales, retry);
        outcome.iterations += before;
        last = retry;
    }
    workspace.factored &= outcome.converged && last.reuse_jacobian;
    outcome
}

/// One attempt of Newton's iterations in `workspace`, from its factors if it holds any.
fn iterate<const B: usize, S: BlockSystem<B>>(
    workspace: &mut NewtonWorkspace<B>,
    system: &mut S,
    y: &mut [SVector<f64, B>],
    scales: &[Scales<B>],
    options: &NewtonOptions,
) -> NewtonOutcome {
    let n = y.len();
    let NewtonWorkspace {
        residual,
        delta,
        jacobian,
        border,
        factored,
        ..
    } = workspace;
    residual.resize(n, SVector::zeros());
    delta.resize(n, SVector::zeros());
    let jacobian = match jacobian {
        Some(j) if j.blocks() == n => j,
        _ => {
            *factored = false;
            jacobian.insert(system.jacobian(n))
        }
    };
    let rows: Vec<SVector<f64, B>> = scales.iter().map(|s| s.equation.map(|e| 1.0 / e)).collect();
    let columns: Vec<SVector<f64, B>> = scales.iter().map(|s| s.unknown).collect();
    let row = |k: usize| rows[k.min(rows.len() - 1)];
    let mut outcome = NewtonOutcome {
        converged: false,
        iterations: 0,
        residual: f64::INFINITY,
        increment: f64::INFINITY,
    };
    let mut previous_increment = f64::INFINITY;
    for it in 1..=options.max_iterations {
        // A fresh Jacobian when none is factored, at every iteration for full Newton, and
        // whenever the last increment shrank by less than REFRESH_RATIO. It is assembled with
        // the residual, unless the last increment already met the tolerance (then likely
        // converged).
        let stale = !*factored
            || !options.reuse_jacobian
            || outcome.increment > REFRESH_RATIO * previous_increment;
        let mut assembled = stale && outcome.increment > options.tolerance;
        system.assemble(y, residual, assembled.then_some(&mut *jacobian));
        outcome.residual = scaled_norm(residual, &rows);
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
                system.assemble(y, residual, Some(&mut *jacobian));
                assembled = true;
            }
            *factored = false;
            let unfactored_border = system.border(y);
            jacobian.scale(&rows, &columns);
            if jacobian.factor().is_none() {
                outcome.increment = f64::INFINITY;
                return outcome;
            }
            *border = match unfactored_border {
                Some(b) => match FactoredBorder::new(b, jacobian, row, |k| {
                    columns[k.min(columns.len() - 1)]
                }) {
                    Some(f) => Some(f),
                    None => {
                        outcome.increment = f64::INFINITY;
                        return outcome;
                    }
                },
                None => None,
            };
            *factored = true;
        }
        for (k, (d, r)) in delta.iter_mut().zip(residual.iter()).enumerate() {
            *d = -r.component_mul(&row(k));
        }
        jacobian.solve_factored(delta);
        if let Some(b) = border {
            b.correct(delta);
        }
        previous_increment = if assembled {
            f64::INFINITY
        } else {
            outcome.increment
        };
        outcome.increment = max_abs(delta.iter().copied());
        for (k, (yk, dk)) in y.iter_mut().zip(delta.iter()).enumerate() {
            *yk += dk.component_mul(&block_scales(scales, k).unknown);
        }
        if !outcome.increment.is_finite() {
            return outcome;
        }
    }
    // One last residual at the final iterate decides convergence.
    system.assemble(y, residual, None);
    outcome.residual = scaled_norm(residual, &rows);
    outcome.converged = options.met(&outcome);
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `r(y) = y³ − c`, one block of one unknown.
    struct Cubic {
        c: f64,
    }

    impl BlockSystem<1> for Cubic {
        fn assemble(
            &mut self,
            y: &[SVector<f64, 1>],
            residual: &mut [SVector<f64, 1>],
            jacobian: Option<&mut BlockTridiagonal<1>>,
        ) {
            residual[0][0] = y[0][0].powi(3) - self.c;
            if let Some(j) = jacobian {
                j.diagonal[0][(0, 0)] = 3.0 * y[0][0].powi(2);
            }
        }
    }

    const UNIT: [Scales<1>; 1] = [Scales {
        unknown: SVector::<f64, 1>::new(1.0),
        equation: SVector::<f64, 1>::new(1.0),
    }];

    /// Factors kept from a solve near y = 0.1 (slope 0.03) throw the next solve, from y = 10
    /// towards y = 2, far off; the retry from a fresh Jacobian converges to the root.
    #[test]
    fn a_solve_that_fails_from_kept_factors_is_retried_from_a_fresh_jacobian() {
        let options = NewtonOptions::default();
        let mut workspace = NewtonWorkspace::default();
        let mut y = [SVector::<f64, 1>::new(1.0)];
        let near_zero = solve_in(&mut workspace, &mut Cubic { c: 1e-3 }, &mut y, &UNIT, &options);
        assert!(near_zero.converged && (y[0][0] - 0.1).abs() < 1e-9);
        assert!(workspace.factored, "a converged modified solve keeps its factors");

        // The premise: from those factors alone the iterations do not converge.
        let mut kept = NewtonWorkspace {
            jacobian: workspace.jacobian.clone(),
            factored: true,
            ..Default::default()
        };
        let mut y_kept = [SVector::<f64, 1>::new(10.0)];
        let alone = iterate(&mut kept, &mut Cubic { c: 8.0 }, &mut y_kept, &UNIT, &options);
        assert!(!alone.converged, "{alone:?}");

        let mut y = [SVector::<f64, 1>::new(10.0)];
        let outcome = solve_in(&mut workspace, &mut Cubic { c: 8.0 }, &mut y, &UNIT, &options);
        assert!(outcome.converged, "{outcome:?}");
        assert!((y[0][0] - 2.0).abs() < 1e-9, "{}", y[0][0]);
        assert!(outcome.iterations > alone.iterations, "both attempts are counted");
    }
}
