//! The Newton system of one beam: nodal unknowns root to tip, elements assembled into a
//! block-tridiagonal Jacobian (the nodal form of Eqs. 4.7–4.10).
//!
//! Block k holds `[F_k, M_k, V_{k+1}, Ω_{k+1}, g_{k+1}]`: element k touches the V, Ω, g half of
//! block k−1, all of block k and the F, M half of block k+1. The root supplies `V_0, Ω_0, g_0`
//! (essential conditions), the tip `F_N, M_N` (natural conditions).

use super::block_tridiagonal::BlockTridiagonal;
use super::gen_alpha::{ElementStep, GenAlpha};
use super::newton::{BlockSystem, Border, Scales, BORDER_RANK};
use crate::model::beam::BeamModel;
use crate::physics::beam::{
    element_jacobian, element_midpoint, element_residual, element_spatial_residual,
    element_stress_damping, element_stress_damping_jacobian, element_stress_damping_residual,
    ElementHistory,
    ElementLoad, NodeValues, StepWeights, ANGULAR_VELOCITY, FORCE, GRAVITY, MOMENT, NODE_DOF,
    ROW_CURVATURE, ROW_FORCE, ROW_GRAVITY, ROW_MOMENT, ROW_STRAIN, VELOCITY,
};
use crate::physics::linalg::{cayley, skew, Mat3, Mat6, Vec3, Vec6};

/// Essential boundary values at the root, in the root section frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RootValues {
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    pub gravity: Vec3,
}

/// How a tip load keeps its direction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TipLoadFrame {
    /// Given in the deformed tip frame B: it turns with the tip.
    #[default]
    Follower,
    /// Given in the root frame (the frame of gravity and of the recovered shape, in which the
    /// root section frame is set): a dead load. Its tip components follow the tip orientation
    /// recovered from the unknowns, and so depend on every element's curvature: that
    /// dependence enters the Newton matrix as a [`Border`] on the tip block.
    Fixed,
}

/// Concentrated loads at the tip.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TipLoad {
    pub force: Vec3,
    pub moment: Vec3,
    pub frame: TipLoadFrame,
}

/// A distributed load linearized in the element's midpoint velocities,
/// `[f; m] ≈ [f; m]_ref + slope·([V; Ω] − reference)`: the part of the element's load that
/// follows the new level within the Newton iterations (the aerodynamic damping, implicit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadSlope {
    pub reference: Vec6,
    pub slope: Mat6,
}

impl LoadSlope {
    /// The load increment at the midpoint values `mid`.
    pub fn increment(&self, mid: &NodeValues) -> Vec6 {
        let vw: Vec6 = mid.fixed_rows::<6>(VELOCITY).into_owned();
        self.slope * (vw - self.reference)
    }
}

/// One Newton problem: a beam at one time level.
pub struct BeamSystem<'a> {
    pub model: &'a BeamModel,
    pub root: RootValues,
    pub tip: TipLoad,
    /// Loads at the new level.
    pub loads: &'a [ElementLoad],
    /// Loads where the spatial operator is evaluated (state-averaged variant), else `loads`.
    pub loads_eval: &'a [ElementLoad],
    pub histories: &'a [ElementHistory],
    pub weights: StepWeights,
    /// Tip F, M in the tip frame as last assembled (updated each iteration for dead loads).
    pub tip_components: (Vec3, Vec3),
    /// Per element, the velocity-dependent part of the distributed load (None: constant loads).
    pub load_slopes: Option<&'a [Option<LoadSlope>]>,
    /// The last element's residual against the tip node's F, M, from the last assembled
    /// Jacobian: the `U` of a dead tip load's border.
    tip_columns: Option<nalgebra::SMatrix<f64, NODE_DOF, BORDER_RANK>>,
}

/// The values of node k from the unknowns and the boundary conditions.
pub fn node_values(
    y: &[NodeValues],
    root: &RootValues,
    tip_force: &Vec3,
    tip_moment: &Vec3,
    k: usize,
) -> NodeValues {
    let n = y.len();
    let mut x = NodeValues::zeros();
    if k < n {
        x.fixed_rows_mut::<6>(FORCE)
            .copy_from(&y[k].fixed_rows::<6>(FORCE));
    } else {
        x.fixed_rows_mut::<3>(FORCE).copy_from(tip_force);
        x.fixed_rows_mut::<3>(MOMENT).copy_from(tip_moment);
    }
    if k == 0 {
        x.fixed_rows_mut::<3>(VELOCITY).copy_from(&root.velocity);
        x.fixed_rows_mut::<3>(ANGULAR_VELOCITY)
            .copy_from(&root.angular_velocity);
        x.fixed_rows_mut::<3>(GRAVITY).copy_from(&root.gravity);
    } else {
        x.fixed_rows_mut::<9>(VELOCITY)
            .copy_from(&y[k - 1].fixed_rows::<9>(VELOCITY));
    }
    x
}

impl<'a> BeamSystem<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &'a BeamModel,
        root: RootValues,
        tip: TipLoad,
        loads: &'a [ElementLoad],
        loads_eval: &'a [ElementLoad],
        histories: &'a [ElementHistory],
        weights: StepWeights,
        y: &[NodeValues],
    ) -> Self {
        let mut system = BeamSystem {
            model,
            root,
            tip,
            loads,
            loads_eval,
            histories,
            weights,
            tip_components: (tip.force, tip.moment),
            load_slopes: None,
            tip_columns: None,
        };
        system.update_tip_components(y);
        system
    }

    /// For a dead load, the tip components in the tip frame recovered from `y`. The last
    /// element's curvature depends on them in turn, so they are iterated to their fixed point
    /// (it contracts by about one element's share of the tip rotation per pass).
    fn update_tip_components(&mut self, y: &[NodeValues]) {
        if self.tip.frame != TipLoadFrame::Fixed {
            return;
        }
        const PASSES: usize = 50;
        let size = self.tip.force.norm() + self.tip.moment.norm() / self.model.length_m();
        for _ in 0..PASSES {
            let c = tip_frame(self.model, y, &self.root, self.loads, self.tip_components);
            let next = (
                c.transpose() * self.tip.force,
                c.transpose() * self.tip.moment,
            );
            let change = (next.0 - self.tip_components.0).norm()
                + (next.1 - self.tip_components.1).norm() / self.model.length_m();
            self.tip_components = next;
            // A NaN change ends the passes too: Newton's residual check reports it.
            if change.is_nan() || change <= 1e-15 * size {
                break;
            }
        }
    }

    /// A dead tip load's border: `U` is the last element's residual against the tip F, M and
    /// `Vᵀ = d(tip components)/dy` through the tip frame's dependence on each element's
    /// curvature (`t = Cᵀ·[F; M]_root`, `C = A_k R_k S_k` with `R_k` element k's rotation,
    /// Eq. C.3), solved for the tip node's own share: `(I − ∂t/∂t_N)⁻¹ ∂t/∂y`.
    #[allow(clippy::needless_range_loop)] // element k pairs entries of several arrays
    fn dead_tip_border(&self, y: &[NodeValues]) -> Option<Border<NODE_DOF>> {
        type Mat6x3 = nalgebra::SMatrix<f64, 6, 3>;
        if self.tip.frame != TipLoadFrame::Fixed
            || (self.tip.force == Vec3::zeros() && self.tip.moment == Vec3::zeros())
        {
            return None;
        }
        let u = self.tip_columns?;
        let model = self.model;
        let n = model.element_count();
        let rotation = |k: usize, big_k: &Vec3| element_rotation(model, k, big_k);
        let curvatures = element_curvatures(model, y, &self.root, self.loads, self.tip_components);
        // Prefix A_k (before element k's rotation) and suffix S_k (after it).
        let mut prefix = Vec::with_capacity(n);
        let mut frame = model.root_section_frame();
        for k in 0..n {
            if k > 0 {
                frame *= model.elements[k - 1].frame_break;
            }
            prefix.push(frame);
            frame *= rotation(k, &curvatures[k]);
        }
        let mut suffix = vec![Mat3::identity(); n];
        for k in (0..n.saturating_sub(1)).rev() {
            suffix[k] =
                model.elements[k].frame_break * rotation(k + 1, &curvatures[k + 1]) * suffix[k + 1];
        }
        // dt/dK_k by central differences of R_k alone (error ~ (h·Δ)² ≈ 1e-12).
        let d_tip_d_curvature: Vec<Mat6x3> = (0..n)
            .map(|k| {
                let h = 1e-6 / model.elements[k].length_m;
                let (pf, pm) = (
                    prefix[k].transpose() * self.tip.force,
                    prefix[k].transpose() * self.tip.moment,
                );
                let mut g = Mat6x3::zeros();
                for i in 0..3 {
                    let mut step = Vec3::zeros();
                    step[i] = h;
                    let dr = (rotation(k, &(curvatures[k] + step))
                        - rotation(k, &(curvatures[k] - step)))
                        / (2.0 * h);
                    let s = suffix[k].transpose() * dr.transpose();
                    g.fixed_view_mut::<3, 1>(0, i).copy_from(&(s * pf));
                    g.fixed_view_mut::<3, 1>(3, i).copy_from(&(s * pm));
                }
                g
            })
            .collect();
        // dt/d[F; M] of node j: half through element j (its left node), half through element
        // j−1 (its right node, turned by C^{j−1}).
        let node_share = |j: usize| -> Mat6 {
            let mut d = Mat6::zeros();
            if j < n {
                let q = model.elements[j]
                    .compliance
                    .fixed_view::<3, 6>(3, 0)
                    .into_owned();
                d += 0.5 * d_tip_d_curvature[j] * q;
            }
            if j > 0 {
                let e = &model.elements[j - 1];
                let q = e.compliance.fixed_view::<3, 6>(3, 0).into_owned();
                let mut turn = Mat6::zeros();
                turn.fixed_view_mut::<3, 3>(0, 0).copy_from(&e.frame_break);
                turn.fixed_view_mut::<3, 3>(3, 3).copy_from(&e.frame_break);
                d += 0.5 * d_tip_d_curvature[j - 1] * q * turn;
            }
            d
        };
        let own = (Mat6::identity() - node_share(n)).try_inverse()?;
        let v = (0..n)
            .map(|j| {
                let mut vj = nalgebra::SMatrix::<f64, NODE_DOF, BORDER_RANK>::zeros();
                vj.fixed_rows_mut::<6>(FORCE)
                    .copy_from(&(own * node_share(j)).transpose());
                vj
            })
            .collect();
        Some(Border {
            row_block: n - 1,
            u,
            v,
        })
    }
}

#[allow(clippy::needless_range_loop)] // element k pairs nodes k and k+1 of several arrays
/// Deformed tip frame (B components → root-frame components: the frame the root section frame
/// is given in, as gravity and the recovered shape are) from the current unknowns, by the
/// Cayley recursion of Eq. C.3 with `tip` as the tip node's F, M.
fn tip_frame(
    model: &BeamModel,
    y: &[NodeValues],
    root: &RootValues,
    loads: &[ElementLoad],
    tip: (Vec3, Vec3),
) -> Mat3 {
    let mut frame = model.root_section_frame();
    for (k, big_k) in element_curvatures(model, y, root, loads, tip)
        .iter()
        .enumerate()
    {
        if k > 0 {
            frame *= model.elements[k - 1].frame_break;
        }
        frame *= element_rotation(model, k, big_k);
    }
    frame
}

/// Each element's total curvature `K = k + κ` at its midpoint, from the unknowns with `tip` as
/// the tip node's F, M.
fn element_curvatures(
    model: &BeamModel,
    y: &[NodeValues],
    root: &RootValues,
    loads: &[ElementLoad],
    tip: (Vec3, Vec3),
) -> Vec<Vec3> {
    (0..model.element_count())
        .map(|k| {
            let left = node_values(y, root, &tip.0, &tip.1, k);
            let right = node_values(y, root, &tip.0, &tip.1, k + 1);
            let e = &model.elements[k];
            let (mid, _) = element_midpoint(e, &left, &right);
            let strain = crate::physics::beam::section_strains(e, &mid, &loads[k]);
            e.curvature + strain.fixed_rows::<3>(3)
        })
        .collect()
}

/// Element k's rotation over its length at total curvature `big_k` (the Cayley step of Eq.
/// C.3): its right end's frame in its left end's.
fn element_rotation(model: &BeamModel, k: usize, big_k: &Vec3) -> Mat3 {
    cayley(&(skew(big_k) * model.elements[k].length_m)).transpose()
}

impl BeamSystem<'_> {
    /// Residual and Jacobian of the beam's elements into blocks `offset..offset + N` of a larger
    /// system. With `offset > 0` the root values `V_0, Ω_0, g_0` are unknowns of block
    /// `offset − 1` (an articulated hub), so element 0's left-node columns go to `lower[offset]`.
    #[allow(clippy::needless_range_loop)] // element k pairs nodes k and k+1 of several arrays
    pub fn assemble_blocks(
        &mut self,
        y: &[NodeValues],
        residual: &mut [NodeValues],
        mut jacobian: Option<&mut BlockTridiagonal<NODE_DOF>>,
        offset: usize,
    ) {
        let n = y.len();
        self.update_tip_components(y);
        let (tip_force, tip_moment) = self.tip_components;
        let mut left = node_values(y, &self.root, &tip_force, &tip_moment, 0);
        for k in 0..n {
            let right = node_values(y, &self.root, &tip_force, &tip_moment, k + 1);
            let e = &self.model.elements[k];
            let a = &self.model.rate_matrices[k];
            let (load, load_eval, history) =
                (&self.loads[k], &self.loads_eval[k], &self.histories[k]);
            residual[k] =
                element_residual(e, a, &left, &right, load, load_eval, &self.weights, history);
            let slope = self.load_slopes.and_then(|s| s[k]);
            // The load enters the force and moment rows as −Δ·w·[f; m] (Eq. 4.4's Z), with the
            // weight of the new level.
            let load_weight =
                e.length_m * self.weights.spatial * (1.0 - self.weights.state_average);
            if let Some(slope) = &slope {
                let (mid, _) = element_midpoint(&self.model.elements[k], &left, &right);
                let extra = slope.increment(&mid) * load_weight;
                let mut rows = residual[k].fixed_rows_mut::<6>(FORCE);
                rows -= extra;
            }
            let mu = self.model.stress_damping.as_ref();
            if let Some(mu) = mu {
                residual[k] += element_stress_damping_residual(
                    e,
                    mu,
                    &left,
                    &right,
                    load,
                    &self.weights,
                    history,
                );
            }
            if let Some(jac) = jacobian.as_deref_mut() {
                let (mut d_left, mut d_right) =
                    element_jacobian(e, a, &left, &right, load, load_eval, &self.weights, history);
                if let Some(mu) = mu {
                    let (l, r) = element_stress_damping_jacobian(
                        e,
                        mu,
                        &left,
                        &right,
                        load,
                        &self.weights,
                        history,
                    );
                    d_left += l;
                    d_right += r;
                }
                if let Some(slope) = &slope {
                    let half = slope.slope * (0.5 * load_weight);
                    let mut l = d_left.fixed_view_mut::<6, 6>(FORCE, VELOCITY);
                    l -= half;
                    // The right node enters the midpoint through C^k.
                    let mut rotated = half;
                    for at in [0, 3] {
                        let cols = half.fixed_columns::<3>(at) * e.frame_break;
                        rotated.fixed_columns_mut::<3>(at).copy_from(&cols);
                    }
                    let mut r = d_right.fixed_view_mut::<6, 6>(FORCE, VELOCITY);
                    r -= rotated;
                }
                let b = k + offset;
                let diag = &mut jac.diagonal[b];
                diag.fixed_columns_mut::<6>(FORCE)
                    .copy_from(&d_left.fixed_columns::<6>(FORCE));
                diag.fixed_columns_mut::<9>(VELOCITY)
                    .copy_from(&d_right.fixed_columns::<9>(VELOCITY));
                if b > 0 {
                    jac.lower[b]
                        .fixed_columns_mut::<9>(VELOCITY)
                        .copy_from(&d_left.fixed_columns::<9>(VELOCITY));
                }
                if k + 1 < n {
                    jac.upper[b]
                        .fixed_columns_mut::<6>(FORCE)
                        .copy_from(&d_right.fixed_columns::<6>(FORCE));
                } else {
                    self.tip_columns = Some(d_right.fixed_columns::<6>(FORCE).into_owned());
                }
            }
            left = right;
        }
    }
}

impl BlockSystem<NODE_DOF> for BeamSystem<'_> {
    fn assemble(
        &mut self,
        y: &[NodeValues],
        residual: &mut [NodeValues],
        jacobian: Option<&mut BlockTridiagonal<NODE_DOF>>,
    ) {
        self.assemble_blocks(y, residual, jacobian, 0);
    }

    fn border(&mut self, y: &[NodeValues]) -> Option<Border<NODE_DOF>> {
        self.dead_tip_border(y)
    }

    /// Element k couples to block k−1 through its left node's V, Ω, g and to block k+1 through
    /// its right node's F, M.
    fn jacobian(&self, blocks: usize) -> BlockTridiagonal<NODE_DOF> {
        BlockTridiagonal::with_sparsity(blocks, VELOCITY..NODE_DOF, FORCE..VELOCITY)
    }
}

/// What every element keeps of a converged state: its midpoint and nodal difference, their
/// rates from the scheme (`previous`: the scheme, Δt and the previous level's steps; none for a
/// steady state, whose rates are zero), the spatial residual `G = B·dX + Δ·Z` (the Z-averaged
/// history of the next step) and stress damping's part.
pub fn element_steps(
    model: &BeamModel,
    y: &[NodeValues],
    root: &RootValues,
    tip: (&Vec3, &Vec3),
    loads: &[ElementLoad],
    previous: Option<(&GenAlpha, f64, &[ElementStep])>,
) -> Vec<ElementStep> {
    (0..model.element_count())
        .map(|k| {
            let e = &model.elements[k];
            let left = node_values(y, root, tip.0, tip.1, k);
            let right = node_values(y, root, tip.0, tip.1, k + 1);
            let (midpoint, difference) = element_midpoint(e, &left, &right);
            let spatial = element_spatial_residual(e, &midpoint, &difference, &loads[k]);
            let (rate, difference_rate) = match previous {
                Some((scheme, dt, prev)) => (
                    scheme.rate(dt, &midpoint, &prev[k]),
                    scheme.difference_rate(dt, &difference, &prev[k]),
                ),
                None => (NodeValues::zeros(), Vec6::zeros()),
            };
            let stress_damping = model.stress_damping.map_or(NodeValues::zeros(), |mu| {
                element_stress_damping(e, &mu, &midpoint, &rate, &difference_rate, &loads[k])
            });
            ElementStep {
                midpoint,
                difference,
                rate,
                difference_rate,
                spatial,
                stress_damping,
            }
        })
        .collect()
}

/// Characteristic magnitudes of the unknowns of a beam, from its properties and the expected
/// loads: speeds from the hub motion and gravity, forces and moments from the loads with floors
/// from the section stiffness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadScales {
    pub speed_m_s: f64,
    pub force_n: f64,
    pub moment_nm: f64,
    pub gravity_m_s2: f64,
}

impl LoadScales {
    pub fn estimate(
        model: &BeamModel,
        max_tip_speed_m_s: f64,
        gravity: f64,
        tip: &TipLoad,
    ) -> LoadScales {
        let length = model.length_m();
        let mu = model.mass_per_length.iter().cloned().fold(0.0, f64::max);
        let speed = max_tip_speed_m_s
            .max((gravity * length).sqrt())
            .max(0.1 * length);
        let bending = model
            .elements
            .iter()
            .map(|e| {
                1.0 / e.compliance[(4, 4)]
                    .max(e.compliance[(5, 5)])
                    .max(f64::MIN_POSITIVE)
            })
            .fold(f64::INFINITY, f64::min);
        let actuation_force = model
            .actuation
            .iter()
            .map(|a| a.fixed_rows::<3>(0).amax())
            .fold(0.0, f64::max);
        let actuation_moment = model
            .actuation
            .iter()
            .map(|a| a.fixed_rows::<3>(3).amax())
            .fold(0.0, f64::max);
        let force = (mu * gravity * length)
            .max(mu * max_tip_speed_m_s * max_tip_speed_m_s)
            .max(tip.force.amax())
            .max(tip.moment.amax() / length)
            .max(actuation_force)
            .max(actuation_moment / length)
            .max(1e-3 * bending / (length * length));
        LoadScales {
            speed_m_s: speed,
            force_n: force,
            moment_nm: force * length,
            gravity_m_s2: gravity.max(1.0),
        }
    }

    /// Column and row scales of a 15-value block.
    pub fn scales(&self, length_m: f64) -> Scales<NODE_DOF> {
        let mut unknown = NodeValues::zeros();
        let mut equation = NodeValues::zeros();
        let groups = [
            (FORCE, ROW_FORCE, self.force_n),
            (MOMENT, ROW_MOMENT, self.moment_nm),
            (VELOCITY, ROW_STRAIN, self.speed_m_s),
            (ANGULAR_VELOCITY, ROW_CURVATURE, self.speed_m_s / length_m),
            (GRAVITY, ROW_GRAVITY, self.gravity_m_s2),
        ];
        for (col, row, s) in groups {
            unknown.fixed_rows_mut::<3>(col).fill(s);
            equation.fixed_rows_mut::<3>(row).fill(s);
        }
        Scales { unknown, equation }
    }
}
