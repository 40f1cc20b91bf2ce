//! The first-order generalized-α scheme of Ch. 4 §4.5 (Eq. 4.14–4.17).

use crate::model::beam::BeamModel;
use crate::physics::beam::{
    ElementHistory, ElementLoad, ElementMatrix, NodeValues, StepWeights, FORCE, ROW_GRAVITY,
};
use crate::physics::linalg::Vec6;
use nalgebra::SVector;

/// Where the nonlinear term is evaluated (Ch. 4 §4.5 [U]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Averaging {
    /// Thesis Eq. 4.14 as printed: `(1−α_f)·Z(X^j) + α_f·Z(X^{j−1})`; at ρ∞ = 1 the trapezoidal
    /// rule.
    #[default]
    ZAveraged,
    /// `Z((1−α_f)·X^j + α_f·X^{j−1})` (Jansen–Whiting–Hulbert); at ρ∞ = 1 the implicit midpoint
    /// rule, which conserves the discrete energy of the undamped beam.
    StateAveraged,
}

/// Parameters of the scheme from the spectral radius at infinity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenAlpha {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub gamma: f64,
    pub averaging: Averaging,
}

impl GenAlpha {
    /// Eq. 4.16 with the eigenvalue at infinity `λ∞ = −ρ∞`, `ρ∞ ∈ [0, 1]`.
    pub fn new(rho_inf: f64, averaging: Averaging) -> GenAlpha {
        let lambda = -rho_inf;
        let alpha_m = (3.0 * lambda + 1.0) / (2.0 * (lambda - 1.0));
        let alpha_f = lambda / (lambda - 1.0);
        GenAlpha {
            alpha_m,
            alpha_f,
            gamma: 0.5 - alpha_m + alpha_f,
            averaging,
        }
    }

    pub fn weights(&self, dt: f64) -> StepWeights {
        let (spatial, state_average) = match self.averaging {
            Averaging::ZAveraged => (1.0 - self.alpha_f, 0.0),
            Averaging::StateAveraged => (1.0, self.alpha_f),
        };
        StepWeights {
            rate: 1.0 - self.alpha_m,
            rate_gain: 1.0 / (self.gamma * dt),
            spatial,
            state_average,
        }
    }

    /// Eq. 4.15 solved for the new rate: `Ẋ^j = (X^j − X^{j−1} − Δt(1−γ)Ẋ^{j−1})/(γΔt)`; with
    /// `X^j = 0`, the offset a step's rate adds to `X^j/(γΔt)`.
    fn newmark_rate<const D: usize>(
        &self,
        dt: f64,
        x: &SVector<f64, D>,
        prev: &SVector<f64, D>,
        prev_rate: &SVector<f64, D>,
    ) -> SVector<f64, D> {
        (x - prev - dt * (1.0 - self.gamma) * prev_rate) / (self.gamma * dt)
    }

    /// The new rate of an element's midpoint (Eq. 4.15).
    pub fn rate(&self, dt: f64, midpoint: &NodeValues, prev: &ElementStep) -> NodeValues {
        self.newmark_rate(dt, midpoint, &prev.midpoint, &prev.rate)
    }

    /// [`GenAlpha::rate`] of the nodal difference of `[F; M]`.
    pub fn difference_rate(&self, dt: f64, difference: &NodeValues, prev: &ElementStep) -> Vec6 {
        self.newmark_rate(
            dt,
            &difference.fixed_rows::<6>(FORCE).into_owned(),
            &prev.difference.fixed_rows::<6>(FORCE).into_owned(),
            &prev.difference_rate,
        )
    }

    /// The parts of Eq. 4.14 that belong to the previous level, for one element.
    pub fn history(
        &self,
        dt: f64,
        length_m: f64,
        rate_matrix: &ElementMatrix,
        prev: &ElementStep,
    ) -> ElementHistory {
        // Stress damping is a rate term too: weighted as `A·Ẋ` is, not as the spatial operator,
        // so that the rates enter in the combination the scheme makes second-order accurate.
        let mut residual_offset = self.alpha_m * length_m * (rate_matrix * prev.rate)
            + self.alpha_m * prev.stress_damping;
        if self.averaging == Averaging::ZAveraged {
            residual_offset += self.alpha_f * prev.spatial;
        }
        // The gravity transport rows hold at the new level alone.
        residual_offset.fixed_rows_mut::<3>(ROW_GRAVITY).fill(0.0);
        ElementHistory {
            rate_offset: self.newmark_rate(dt, &NodeValues::zeros(), &prev.midpoint, &prev.rate),
            residual_offset,
            midpoint_prev: prev.midpoint,
            difference_prev: prev.difference,
            difference_rate_offset: self.newmark_rate(
                dt,
                &Vec6::zeros(),
                &prev.difference.fixed_rows::<6>(FORCE).into_owned(),
                &prev.difference_rate,
            ),
        }
    }
}

impl GenAlpha {
    /// [`GenAlpha::history`] of every element of `model` for a step of `dt` from `prev`.
    pub fn histories(
        &self,
        dt: f64,
        model: &BeamModel,
        prev: &[ElementStep],
    ) -> Vec<ElementHistory> {
        model
            .elements
            .iter()
            .zip(model.rate_matrices.iter())
            .zip(prev.iter())
            .map(|((e, a), p)| self.history(dt, e.length_m, a, p))
            .collect()
    }

    /// The loads where the spatial operator is evaluated: the new ones (Z-averaged), or the
    /// blend at `1 − α_f` of the old and new levels (state-averaged).
    pub fn evaluation_loads(&self, old: &[ElementLoad], new: &[ElementLoad]) -> Vec<ElementLoad> {
        match self.averaging {
            Averaging::ZAveraged => new.to_vec(),
            Averaging::StateAveraged => old
                .iter()
                .zip(new.iter())
                .map(|(o, n)| ElementLoad::blend(o, n, 1.0 - self.alpha_f))
                .collect(),
        }
    }
}

/// What one element keeps from an accepted step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementStep {
    pub midpoint: NodeValues,
    pub difference: NodeValues,
    pub rate: NodeValues,
    /// The rate of the nodal difference of `[F; M]` (stress damping's, `element_stress_damping`).
    pub difference_rate: Vec6,
    /// `G = B·dX + Δ·Z` at that level.
    pub spatial: NodeValues,
    /// `element_stress_damping` at that level (zero without it).
    pub stress_damping: NodeValues,
}
