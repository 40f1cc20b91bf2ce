//! The intrinsic active beam element (Ch. 3 Eq. 3.78–3.81, Ch. 4 Eq. 4.4–4.8): the box-scheme
//! residual of one element and its analytic Jacobian.
//!
//! A node carries 15 values, all in the deformed section frame B:
//! `[F(3), M(3), V(3), Ω(3), g(3)]` — internal force and moment, inertial velocity and angular
//! velocity, and the gravity vector (our choice, as Ch. 3 leaves it open: carried along the span
//! by `g' + K~ g = 0`, so gravity loads need no orientation and the Jacobian stays block
//! tridiagonal). An element's 15 equations are, in this order, the force (3.78), moment (3.79),
//! curvature (3.80) and strain (3.81) equations and the gravity transport rows, written as
//! `A·Ẋ + B·X' + Z(X) = 0` (Eq. 4.4) and multiplied by the element length.
//!
//! Every function here has a WGSL twin of the same name in `shaders/beam.wgsl`, except BeamDyn's
//! stress damping (`element_stress_damping*`), which only beam files take and the CPU runs.

use super::linalg::{blocks, skew, Mat3, Mat6, Vec3, Vec6};
use nalgebra::{SMatrix, SVector};

/// Values per node (and equations per element).
pub const NODE_DOF: usize = 15;
pub const FORCE: usize = 0;
pub const MOMENT: usize = 3;
pub const VELOCITY: usize = 6;
pub const ANGULAR_VELOCITY: usize = 9;
pub const GRAVITY: usize = 12;
/// Equation rows of an element.
pub const ROW_FORCE: usize = 0;
pub const ROW_MOMENT: usize = 3;
pub const ROW_CURVATURE: usize = 6;
pub const ROW_STRAIN: usize = 9;
pub const ROW_GRAVITY: usize = 12;

pub type NodeValues = SVector<f64, NODE_DOF>;
pub type ElementMatrix = SMatrix<f64, NODE_DOF, NODE_DOF>;

const E1: Vec3 = Vec3::new(1.0, 0.0, 0.0);

/// What is constant in one element for all lanes of a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementConstants {
    pub length_m: f64,
    /// Flexibility `[[R, S], [Sᵀ, T]]` (Eq. 3.72), the inverse of the section stiffness.
    pub compliance: Mat6,
    /// Section inertia `[[D, Q], [Qᵀ, I]]` (Eq. 3.73–3.74), about the reference line.
    pub inertia: Mat6,
    /// Rayleigh damping `[[J, N], [B, W]] = η·inertia·compliance + δ·I₆` (Eq. 3.77).
    pub damping: Mat6,
    /// Initial twist and curvature `k` in b components (Eq. 3.3–3.4).
    pub curvature: Vec3,
    /// `C^k`: components in the right node's frame → this element's frame; the identity except at a
    /// kink of the reference line (Eq. 4.7–4.8).
    pub frame_break: Mat3,
}

/// Loads on one element at one time level, all in B.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElementLoad {
    /// Distributed applied force per unit length (aerodynamic or other follower load).
    pub force_per_length: Vec3,
    pub moment_per_length: Vec3,
    /// Actuation `[F^a; M^a]` with the section law `F = S·ε − F^a` (Table C.3 sign): the
    /// strains are `compliance·([F; M] + [F^a; M^a])`.
    pub actuation: Vec6,
    /// Its rate, which the kinematical equations (3.80–3.81) carry explicitly.
    pub actuation_rate: Vec6,
}

impl ElementLoad {
    /// `(1−w)·a + w·b`, the load at an intermediate time level.
    pub fn blend(a: &ElementLoad, b: &ElementLoad, w: f64) -> ElementLoad {
        ElementLoad {
            force_per_length: a.force_per_length * (1.0 - w) + b.force_per_length * w,
            moment_per_length: a.moment_per_length * (1.0 - w) + b.moment_per_length * w,
            actuation: a.actuation * (1.0 - w) + b.actuation * w,
            actuation_rate: a.actuation_rate * (1.0 - w) + b.actuation_rate * w,
        }
    }
}

/// The weights that place one element in a time scheme (Eq. 4.14) or the steady problem.
///
/// The element residual is
/// `r = Δ·A·(rate·Ẋ + rate_history) + spatial·G(X_e) + residual_history` on the dynamic rows and
/// `r = G(X̄)` on the gravity rows, with `G = B·dX + Δ·Z`, `Ẋ = rate_gain·X̄ + rate_offset` and the
/// evaluation state `X_e = (1−state_average)·X̄ + state_average·X̄_prev`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepWeights {
    /// Weight of the new rate: `1 − α_m` (0 for a steady solve).
    pub rate: f64,
    /// `∂Ẋ/∂X̄ = 1/(γΔt)`.
    pub rate_gain: f64,
    /// Weight of the spatial operator: `1 − α_f` (Z-averaged), 1 (state-averaged or steady).
    pub spatial: f64,
    /// `α_f` for the state-averaged variant, 0 otherwise.
    pub state_average: f64,
}

impl StepWeights {
    /// Weights of the steady problem `B·X' + Z(X) = 0`.
    pub const STEADY: StepWeights = StepWeights {
        rate: 0.0,
        rate_gain: 0.0,
        spatial: 1.0,
        state_average: 0.0,
    };
}

/// Per-element quantities of the previous step, constant during the Newton iterations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementHistory {
    /// `Ẋ = rate_gain·X̄ + rate_offset`.
    pub rate_offset: NodeValues,
    /// `α_m·(Δ·A·Ẋ_prev + D_prev)`, `D` the stress damping (+ `α_f·G_prev` for the Z-averaged
    /// variant).
    pub residual_offset: NodeValues,
    pub midpoint_prev: NodeValues,
    pub difference_prev: NodeValues,
    /// The rate of the nodal difference of `[F; M]`, `rate_gain·dX + difference_rate_offset`
    /// (for [`element_stress_damping`]).
    pub difference_rate_offset: Vec6,
}

impl ElementHistory {
    pub fn zero() -> ElementHistory {
        ElementHistory {
            rate_offset: NodeValues::zeros(),
            residual_offset: NodeValues::zeros(),
            midpoint_prev: NodeValues::zeros(),
            difference_prev: NodeValues::zeros(),
            difference_rate_offset: Vec6::zeros(),
        }
    }
}

#[inline]
fn part(x: &NodeValues, at: usize) -> Vec3 {
    x.fixed_rows::<3>(at).into_owned()
}

/// Applies `C^k` to each of the five 3-vectors of a node.
pub fn rotate_node(c: &Mat3, x: &NodeValues) -> NodeValues {
    let mut out = NodeValues::zeros();
    for at in [FORCE, MOMENT, VELOCITY, ANGULAR_VELOCITY, GRAVITY] {
        out.fixed_rows_mut::<3>(at).copy_from(&(c * part(x, at)));
    }
    out
}

/// Strains `[γ; κ] = compliance·([F; M] + [F^a; M^a])`: Eq. 3.72 with the section law
/// `F = S·ε − F^a` of Table C.3, the sign the active-beam test of Table 4.2 fixes.
#[inline]
pub fn section_strains(e: &ElementConstants, x: &NodeValues, load: &ElementLoad) -> Vec6 {
    let fm: Vec6 = x.fixed_rows::<6>(FORCE).into_owned();
    e.compliance * (fm + load.actuation)
}

/// `A`, the constant rate matrix of Eq. 4.4: force and moment rows carry damping and inertia, the
/// kinematical rows the flexibility, the gravity rows nothing.
pub fn element_rate_matrix(e: &ElementConstants) -> ElementMatrix {
    let mut a = ElementMatrix::zeros();
    a.fixed_view_mut::<6, 6>(ROW_FORCE, FORCE)
        .copy_from(&e.damping);
    a.fixed_view_mut::<6, 6>(ROW_FORCE, VELOCITY)
        .copy_from(&e.inertia);
    a.fixed_view_mut::<3, 6>(ROW_CURVATURE, FORCE)
        .copy_from(&e.compliance.fixed_view::<3, 6>(3, 0));
    a.fixed_view_mut::<3, 6>(ROW_STRAIN, FORCE)
        .copy_from(&e.compliance.fixed_view::<3, 6>(0, 0));
    a
}

/// What the nonlinear terms are made of at an element midpoint: the states, strains `γ`, total
/// curvature `K = k + κ` and momenta `[P; H]` (Eq. 3.72–3.73).
struct Midpoint {
    f: Vec3,
    m: Vec3,
    v: Vec3,
    w: Vec3,
    g: Vec3,
    gamma: Vec3,
    big_k: Vec3,
    p: Vec3,
    h: Vec3,
}

impl Midpoint {
    fn new(e: &ElementConstants, x: &NodeValues, load: &ElementLoad) -> Midpoint {
        let strain = section_strains(e, x, load);
        let vw: Vec6 = x.fixed_rows::<6>(VELOCITY).into_owned();
        let ph = e.inertia * vw;
        Midpoint {
            f: part(x, FORCE),
            m: part(x, MOMENT),
            v: part(x, VELOCITY),
            w: part(x, ANGULAR_VELOCITY),
            g: part(x, GRAVITY),
            gamma: strain.fixed_rows::<3>(0).into_owned(),
            big_k: e.curvature + strain.fixed_rows::<3>(3),
            p: ph.fixed_rows::<3>(0).into_owned(),
            h: ph.fixed_rows::<3>(3).into_owned(),
        }
    }
}

/// `Z(X̄)` of Eq. 4.4 at the element midpoint, with gravity
/// `f_g = μ·g`, `m_g = μ·ξ~·g = −Q·g` and the transport rows `−K~·g`.
pub fn element_z(e: &ElementConstants, x: &NodeValues, load: &ElementLoad) -> NodeValues {
    let Midpoint {
        f,
        m,
        v,
        w,
        g,
        gamma,
        big_k,
        p,
        h,
    } = Midpoint::new(e, x, load);
    let (d, q, _, _) = blocks(&e.inertia);
    let mu = d[(0, 0)];
    let force_load = load.force_per_length + mu * g;
    let moment_load = load.moment_per_length - q * g;
    // γ̇, κ̇ carry the actuation rate with the sign of the section law (Eq. 3.80–3.81).
    let rate_strain = e.compliance * load.actuation_rate;
    let e1g = E1 + gamma;

    let mut z = NodeValues::zeros();
    z.fixed_rows_mut::<3>(ROW_FORCE)
        .copy_from(&(-big_k.cross(&f) - force_load + w.cross(&p)));
    z.fixed_rows_mut::<3>(ROW_MOMENT)
        .copy_from(&(-big_k.cross(&m) - e1g.cross(&f) - moment_load + w.cross(&h) + v.cross(&p)));
    z.fixed_rows_mut::<3>(ROW_CURVATURE)
        .copy_from(&(-big_k.cross(&w) + rate_strain.fixed_rows::<3>(3)));
    z.fixed_rows_mut::<3>(ROW_STRAIN)
        .copy_from(&(-big_k.cross(&v) - e1g.cross(&w) + rate_strain.fixed_rows::<3>(0)));
    z.fixed_rows_mut::<3>(ROW_GRAVITY)
        .copy_from(&(-big_k.cross(&g)));
    z
}

/// `∂Z/∂X̄` of Eq. 4.4's Z, plus the gravity columns and rows.
pub fn element_z_jacobian(
    e: &ElementConstants,
    x: &NodeValues,
    load: &ElementLoad,
) -> ElementMatrix {
    let Midpoint {
        f,
        m,
        v,
        w,
        g,
        gamma,
        big_k,
        p,
        h,
    } = Midpoint::new(e, x, load);
    let (r, s, st, t) = blocks(&e.compliance);
    let (d, q, qt, i) = blocks(&e.inertia);
    let (sk_k, sk_f, sk_m, sk_v, sk_w, sk_g) = (
        skew(&big_k),
        skew(&f),
        skew(&m),
        skew(&v),
        skew(&w),
        skew(&g),
    );
    let (sk_p, sk_h, sk_e) = (skew(&p), skew(&h), skew(&(E1 + gamma)));
    let mu = d[(0, 0)];

    let mut jac = ElementMatrix::zeros();
    let mut put = |row: usize, col: usize, blk: Mat3| {
        jac.fixed_view_mut::<3, 3>(row, col).copy_from(&blk);
    };
    put(ROW_FORCE, FORCE, -sk_k + sk_f * st);
    put(ROW_FORCE, MOMENT, sk_f * t);
    put(ROW_FORCE, VELOCITY, sk_w * d);
    put(ROW_FORCE, ANGULAR_VELOCITY, sk_w * q - sk_p);
    put(ROW_FORCE, GRAVITY, -mu * Mat3::identity());

    put(ROW_MOMENT, FORCE, sk_m * st - sk_e + sk_f * r);
    put(ROW_MOMENT, MOMENT, -sk_k + sk_m * t + sk_f * s);
    put(ROW_MOMENT, VELOCITY, sk_w * qt - sk_p + sk_v * d);
    put(ROW_MOMENT, ANGULAR_VELOCITY, -sk_h + sk_w * i + sk_v * q);
    put(ROW_MOMENT, GRAVITY, q);

    put(ROW_CURVATURE, FORCE, sk_w * st);
    put(ROW_CURVATURE, MOMENT, sk_w * t);
    put(ROW_CURVATURE, ANGULAR_VELOCITY, -sk_k);

    put(ROW_STRAIN, FORCE, sk_v * st + sk_w * r);
    put(ROW_STRAIN, MOMENT, sk_v * t + sk_w * s);
    put(ROW_STRAIN, VELOCITY, -sk_k);
    put(ROW_STRAIN, ANGULAR_VELOCITY, -sk_e);

    put(ROW_GRAVITY, FORCE, sk_g * st);
    put(ROW_GRAVITY, MOMENT, sk_g * t);
    put(ROW_GRAVITY, GRAVITY, -sk_k);
    jac
}

/// The unknown whose nodal difference an equation row carries: its own group, but Ω for the
/// curvature rows and V for the strain rows.
#[inline]
fn spatial_partner(row: usize) -> usize {
    match row {
        ROW_CURVATURE..ROW_STRAIN => row - ROW_CURVATURE + ANGULAR_VELOCITY,
        ROW_STRAIN..ROW_GRAVITY => row - ROW_STRAIN + VELOCITY,
        _ => row,
    }
}

/// `B·dX`: minus the nodal difference, with the curvature row taking Ω and the strain row V.
#[inline]
fn spatial_difference(d: &NodeValues) -> NodeValues {
    let mut out = -d;
    out.fixed_rows_mut::<3>(ROW_CURVATURE)
        .copy_from(&(-part(d, ANGULAR_VELOCITY)));
    out.fixed_rows_mut::<3>(ROW_STRAIN)
        .copy_from(&(-part(d, VELOCITY)));
    out
}

/// The steady (spatial) residual `G = B·(x_r − x_l) + Δ·Z(X̄)` of one element, with `x_r` already
/// in this element's frame.
pub fn element_spatial_residual(
    e: &ElementConstants,
    midpoint: &NodeValues,
    difference: &NodeValues,
    load: &ElementLoad,
) -> NodeValues {
    spatial_difference(difference) + e.length_m * element_z(e, midpoint, load)
}

/// The midpoint value `X̄ = (x_l + C^k·x_r)/2` and the nodal difference `C^k·x_r − x_l` of
/// one element, its right node rotated into this element's frame (Eq. 4.7–4.8).
pub fn element_midpoint(
    e: &ElementConstants,
    left: &NodeValues,
    right: &NodeValues,
) -> (NodeValues, NodeValues) {
    let right = rotate_node(&e.frame_break, right);
    (0.5 * (left + right), right - left)
}

/// The element residual of the time scheme (`StepWeights`), from its two nodes as stored:
/// `left` in this element's frame, `right` in the next element's frame (rotated here by `C^k`).
/// `load` is the load at the new level and `load_eval` at the level the spatial operator is
/// evaluated at (the same for all but the state-averaged variant). `rate_matrix` is
/// [`element_rate_matrix`] of `e`, precomputed.
#[allow(clippy::too_many_arguments)]
pub fn element_residual(
    e: &ElementConstants,
    rate_matrix: &ElementMatrix,
    left: &NodeValues,
    right: &NodeValues,
    load: &ElementLoad,
    load_eval: &ElementLoad,
    weights: &StepWeights,
    history: &ElementHistory,
) -> NodeValues {
    let (midpoint, difference) = element_midpoint(e, left, right);
    let s = weights.state_average;
    let mid_eval = (1.0 - s) * midpoint + s * history.midpoint_prev;
    let diff_eval = (1.0 - s) * difference + s * history.difference_prev;
    let rate = weights.rate_gain * midpoint + history.rate_offset;

    // The gravity transport rows hold at the new level; the Z-averaged scheme (s = 0, the new
    // loads) evaluates the spatial operator there too, so one evaluation serves both.
    let transport = element_spatial_residual(e, &midpoint, &difference, load);
    let spatial = if s == 0.0 && load_eval == load {
        transport
    } else {
        element_spatial_residual(e, &mid_eval, &diff_eval, load_eval)
    };
    let mut r = e.length_m * weights.rate * (rate_matrix * rate)
        + weights.spatial * spatial
        + history.residual_offset;
    r.fixed_rows_mut::<3>(ROW_GRAVITY)
        .copy_from(&transport.fixed_rows::<3>(ROW_GRAVITY));
    r
}

/// `(∂r/∂left, ∂r/∂right)` of [`element_residual`], exact (the residual is quadratic).
#[allow(clippy::too_many_arguments)]
pub fn element_jacobian(
    e: &ElementConstants,
    rate_matrix: &ElementMatrix,
    left: &NodeValues,
    right: &NodeValues,
    load: &ElementLoad,
    load_eval: &ElementLoad,
    weights: &StepWeights,
    history: &ElementHistory,
) -> (ElementMatrix, ElementMatrix) {
    let (midpoint, _) = element_midpoint(e, left, right);
    let s = weights.state_average;
    let mid_eval = (1.0 - s) * midpoint + s * history.midpoint_prev;
    let along = weights.spatial * (1.0 - s);

    // ∂r/∂X̄ on the dynamic rows, and on the gravity rows at the new level with unit weight.
    let mut d_mid = element_z_jacobian(e, &mid_eval, load_eval) * (along * e.length_m);
    d_mid += rate_matrix * (e.length_m * weights.rate * weights.rate_gain);
    let transport = element_z_jacobian(e, &midpoint, load);
    for j in 0..NODE_DOF {
        for i in ROW_GRAVITY..NODE_DOF {
            d_mid[(i, j)] = e.length_m * transport[(i, j)];
        }
    }
    // ∂r/∂left = ½·∂r/∂X̄ − ∂r/∂dX and ∂r/∂right = (½·∂r/∂X̄ + ∂r/∂dX)·C^k, with
    // ∂r/∂dX = w·B a signed permutation (−1 on each equation's own unknown).
    let mut d_left = 0.5 * d_mid;
    let mut d_right = d_left;
    for row in 0..NODE_DOF {
        let w = if row >= ROW_GRAVITY { 1.0 } else { along };
        let col = spatial_partner(row);
        d_left[(row, col)] += w;
        d_right[(row, col)] -= w;
    }
    // The right node enters through C^k on each 3-vector.
    if e.frame_break != Mat3::identity() {
        for at in [FORCE, MOMENT, VELOCITY, ANGULAR_VELOCITY, GRAVITY] {
            let cols = d_right.fixed_columns::<3>(at) * e.frame_break;
            d_right.fixed_columns_mut::<3>(at).copy_from(&cols);
        }
    }
    (d_left, d_right)
}

/// BeamDyn's stiffness-proportional damping (BeamDyn theory manual, dissipative forces:
/// `F^d = μ·S·ε̇`, `μ` diagonal): with the section law `ε = C·([F; M] + [F^a; M^a])` (Eq. 3.72,
/// Table C.3) the damping resultants are `[F^d; M^d] = μ ⊙ ([Ḟ; Ṁ] + [Ḟ^a; Ṁ^a])`, rates in B.
/// They add to the internal force and moment of the equilibrium equations (3.78–3.79), whose
/// rows gain `−μ ⊙ [dḞ; dṀ]` and `Δ·(−K~·F^d)`, `Δ·(−K~·M^d − (e₁ + γ)~·F^d)`; the kinematical
/// rows keep the elastic strains. `rate` is the midpoint's rate and
/// `difference_rate` the rate of the nodal difference of `[F; M]`.
pub fn element_stress_damping(
    e: &ElementConstants,
    mu: &Vec6,
    midpoint: &NodeValues,
    rate: &NodeValues,
    difference_rate: &Vec6,
    load: &ElementLoad,
) -> NodeValues {
    let strain = section_strains(e, midpoint, load);
    let gamma: Vec3 = strain.fixed_rows::<3>(0).into_owned();
    let big_k: Vec3 = e.curvature + strain.fixed_rows::<3>(3);
    let resultant = mu.component_mul(&(rate.fixed_rows::<6>(FORCE) + load.actuation_rate));
    let (f_d, m_d) = (
        resultant.fixed_rows::<3>(0).into_owned(),
        resultant.fixed_rows::<3>(3).into_owned(),
    );
    let along = -mu.component_mul(difference_rate);
    let mut g = NodeValues::zeros();
    g.fixed_rows_mut::<3>(ROW_FORCE).copy_from(
        &(along.fixed_rows::<3>(0) - e.length_m * big_k.cross(&f_d)),
    );
    g.fixed_rows_mut::<3>(ROW_MOMENT).copy_from(
        &(along.fixed_rows::<3>(3)
            - e.length_m * (big_k.cross(&m_d) + (E1 + gamma).cross(&f_d))),
    );
    g
}

/// The midpoint, its rate and the rate of the nodal difference of `[F; M]` of one element in a
/// step: `rate_gain·(·) + offset` of the history.
fn stress_damping_rates(
    e: &ElementConstants,
    left: &NodeValues,
    right: &NodeValues,
    weights: &StepWeights,
    history: &ElementHistory,
) -> (NodeValues, NodeValues, Vec6) {
    let (midpoint, difference) = element_midpoint(e, left, right);
    let rate = weights.rate_gain * midpoint + history.rate_offset;
    let difference_rate =
        weights.rate_gain * difference.fixed_rows::<6>(FORCE) + history.difference_rate_offset;
    (midpoint, rate, difference_rate)
}

/// [`element_stress_damping`] as a step's residual carries it: a rate term, so with the rate
/// term's weight `1 − α_m` (the history's residual offset holds the previous level's part at
/// `α_m`, as for `A·Ẋ`) and its rates from the nodes.
#[allow(clippy::too_many_arguments)]
pub fn element_stress_damping_residual(
    e: &ElementConstants,
    mu: &Vec6,
    left: &NodeValues,
    right: &NodeValues,
    load: &ElementLoad,
    weights: &StepWeights,
    history: &ElementHistory,
) -> NodeValues {
    let (midpoint, rate, difference_rate) = stress_damping_rates(e, left, right, weights, history);
    weights.rate * element_stress_damping(e, mu, &midpoint, &rate, &difference_rate, load)
}

/// `(∂r/∂left, ∂r/∂right)` of [`element_stress_damping_residual`], exact.
#[allow(clippy::too_many_arguments)]
pub fn element_stress_damping_jacobian(
    e: &ElementConstants,
    mu: &Vec6,
    left: &NodeValues,
    right: &NodeValues,
    load: &ElementLoad,
    weights: &StepWeights,
    history: &ElementHistory,
) -> (ElementMatrix, ElementMatrix) {
    let (midpoint, rate, _) = stress_damping_rates(e, left, right, weights, history);
    let gain = weights.rate_gain;
    let strain = section_strains(e, &midpoint, load);
    let gamma: Vec3 = strain.fixed_rows::<3>(0).into_owned();
    let big_k: Vec3 = e.curvature + strain.fixed_rows::<3>(3);
    let resultant = mu.component_mul(&(rate.fixed_rows::<6>(FORCE) + load.actuation_rate));
    let (sk_fd, sk_md) = (
        skew(&resultant.fixed_rows::<3>(0).into_owned()),
        skew(&resultant.fixed_rows::<3>(3).into_owned()),
    );
    let (r, s, st, t) = blocks(&e.compliance);
    let (sk_k, sk_e) = (skew(&big_k), skew(&(E1 + gamma)));
    let gain_f = Mat3::from_diagonal(&mu.fixed_rows::<3>(0)) * gain;
    let gain_m = Mat3::from_diagonal(&mu.fixed_rows::<3>(3)) * gain;
    // ∂/∂X̄ (the midpoint's rate follows it with `gain`), times ½ for either node.
    let mut d_left = ElementMatrix::zeros();
    let half = 0.5 * weights.rate * e.length_m;
    let mut put = |row: usize, col: usize, blk: Mat3| {
        d_left
            .fixed_view_mut::<3, 3>(row, col)
            .copy_from(&(half * blk));
    };
    put(ROW_FORCE, FORCE, -sk_k * gain_f + sk_fd * st);
    put(ROW_FORCE, MOMENT, sk_fd * t);
    put(ROW_MOMENT, FORCE, sk_md * st + sk_fd * r - sk_e * gain_f);
    put(ROW_MOMENT, MOMENT, -sk_k * gain_m + sk_md * t + sk_fd * s);
    let mut d_right = d_left;
    // ∂/∂dX: −gain·μ on each equation's own F or M; dX = C^k·x_r − x_l.
    for i in 0..6 {
        let d = weights.rate * gain * mu[i];
        d_left[(ROW_FORCE + i, FORCE + i)] += d;
        d_right[(ROW_FORCE + i, FORCE + i)] -= d;
    }
    for at in [FORCE, MOMENT] {
        let cols = d_right.fixed_columns::<3>(at) * e.frame_break;
        d_right.fixed_columns_mut::<3>(at).copy_from(&cols);
    }
    (d_left, d_right)
}

/// Kinetic plus strain energy per unit length at an element midpoint (Eq. 3.82, with actuation):
/// `½[V;Ω]ᵀ·inertia·[V;Ω] + ½([F;M]+F^a)ᵀ·compliance·([F;M]+F^a)`.
pub fn element_energy_density(e: &ElementConstants, x: &NodeValues, load: &ElementLoad) -> f64 {
    let vw: Vec6 = x.fixed_rows::<6>(VELOCITY).into_owned();
    let fm: Vec6 = x.fixed_rows::<6>(FORCE).into_owned() + load.actuation;
    0.5 * vw.dot(&(e.inertia * vw)) + 0.5 * fm.dot(&(e.compliance * fm))
}
