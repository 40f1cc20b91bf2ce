// Twins of src/physics/beam.rs: the box-scheme residual of one intrinsic beam element and its
// analytic Jacobian (Ch. 3 Eq. 3.78–3.81, Ch. 4 Eq. 4.4–4.8). Same names, same arguments in the
// same order; see the Rust file for the equations.
//
// Where the Rust takes `&T` of a struct or array, the WGSL takes `ptr<function, T>`; where it
// returns one (NodeValues, ElementMatrix, the Jacobian pair), the WGSL writes through trailing
// `out` pointers. Vectors, 3×3 matrices and scalars go by value.
//
// A node is 15 values [F, M, V, Ω, g] in the section frame B; an element's rows are force, moment,
// curvature, strain, gravity. ElementMatrix is row-major (`m[15 * row + col]`). The element is
// bilinear: only +, −, × on f64.
// #import linalg


alias NodeValues = array<real, 15>;
alias ElementMatrix = array<real, 225>;

struct ElementConstants {
    length_m: real,
    compliance: Mat6,
    inertia: Mat6,
    damping: Mat6,
    curvature: Vec3,
    frame_break: Mat3,
}

struct ElementLoad {
    force_per_length: Vec3,
    moment_per_length: Vec3,
    actuation: Vec6,
    actuation_rate: Vec6,
}

struct StepWeights {
    rate: real,
    rate_gain: real,
    spatial: real,
    state_average: real,
}

struct ElementHistory {
    rate_offset: NodeValues,
    residual_offset: NodeValues,
    midpoint_prev: NodeValues,
    difference_prev: NodeValues,
}

const E1: Vec3 = Vec3(1.0, 0.0, 0.0);

fn part(x: ptr<function, NodeValues>, at: u32) -> Vec3 {
    return Vec3((*x)[at], (*x)[at + 1u], (*x)[at + 2u]);
}

fn set_part(x: ptr<function, NodeValues>, at: u32, v: Vec3) {
    (*x)[at] = v.x;
    (*x)[at + 1u] = v.y;
    (*x)[at + 2u] = v.z;
}

// [F; M] or [V; Ω] of a node.
fn part6(x: ptr<function, NodeValues>, at: u32) -> Vec6 {
    return Vec6((*x)[at], (*x)[at + 1u], (*x)[at + 2u], (*x)[at + 3u], (*x)[at + 4u], (*x)[at + 5u]);
}

fn put_block(m: ptr<function, ElementMatrix>, row: u32, col: u32, blk: Mat3) {
    for (var c = 0u; c < 3u; c++) {
        for (var r = 0u; r < 3u; r++) {
            (*m)[NODE_DOF * (row + r) + col + c] = blk[c][r];
        }
    }
}

// Applies C^k to each of the five 3-vectors of a node.
fn rotate_node(c: Mat3, x: ptr<function, NodeValues>, out: ptr<function, NodeValues>) {
    for (var at = 0u; at < NODE_DOF; at += 3u) {
        set_part(out, at, c * part(x, at));
    }
}

// Strains [γ; κ] = compliance·([F; M] + [F^a; M^a]) (Eq. 3.72, Table C.3 sign).
fn section_strains(e: ptr<function, ElementConstants>, x: ptr<function, NodeValues>, load: ptr<function, ElementLoad>) -> Vec6 {
    var fm = part6(x, FORCE);
    for (var i = 0u; i < 6u; i++) {
        fm[i] += (*load).actuation[i];
    }
    var compliance = (*e).compliance;
    return mat6_mul_vec6(&compliance, fm);
}

// A, the constant rate matrix of Eq. 4.4.
fn element_rate_matrix(e: ptr<function, ElementConstants>, out: ptr<function, ElementMatrix>) {
    for (var k = 0u; k < NODE_DOF * NODE_DOF; k++) {
        (*out)[k] = 0.0;
    }
    for (var r = 0u; r < 6u; r++) {
        for (var c = 0u; c < 6u; c++) {
            (*out)[NODE_DOF * (ROW_FORCE + r) + FORCE + c] = (*e).damping[6u * r + c];
            (*out)[NODE_DOF * (ROW_FORCE + r) + VELOCITY + c] = (*e).inertia[6u * r + c];
        }
    }
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 6u; c++) {
            (*out)[NODE_DOF * (ROW_CURVATURE + r) + FORCE + c] = (*e).compliance[6u * (3u + r) + c];
            (*out)[NODE_DOF * (ROW_STRAIN + r) + FORCE + c] = (*e).compliance[6u * r + c];
        }
    }
}

// Z(X̄) of Eq. 4.4 at the element midpoint, with gravity f_g = μ·g, m_g = −Q·g and the
// transport rows −K~·g.
fn element_z(e: ptr<function, ElementConstants>, x: ptr<function, NodeValues>, load: ptr<function, ElementLoad>, out: ptr<function, NodeValues>) {
    let f = part(x, FORCE);
    let m = part(x, MOMENT);
    let v = part(x, VELOCITY);
    let w = part(x, ANGULAR_VELOCITY);
    let g = part(x, GRAVITY);
    let strain = section_strains(e, x, load);
    let gamma = vec6_head(strain);
    let big_k = (*e).curvature + vec6_tail(strain);
    var inertia = (*e).inertia;
    var compliance = (*e).compliance;
    let q = blocks(&inertia).upper_right;
    let ph = mat6_mul_vec6(&inertia, part6(x, VELOCITY));
    let p = vec6_head(ph);
    let h = vec6_tail(ph);
    let mu = inertia[0];
    let force_load = (*load).force_per_length + mu * g;
    let moment_load = (*load).moment_per_length - q * g;
    let rate_strain = mat6_mul_vec6(&compliance, (*load).actuation_rate);
    let e1g = E1 + gamma;

    set_part(out, ROW_FORCE, -cross(big_k, f) - force_load + cross(w, p));
    set_part(out, ROW_MOMENT, -cross(big_k, m) - cross(e1g, f) - moment_load + cross(w, h) + cross(v, p));
    set_part(out, ROW_CURVATURE, -cross(big_k, w) + vec6_tail(rate_strain));
    set_part(out, ROW_STRAIN, -cross(big_k, v) - cross(e1g, w) + vec6_head(rate_strain));
    set_part(out, ROW_GRAVITY, -cross(big_k, g));
}

// ∂Z/∂X̄ (Z of Eq. 4.4, plus the gravity columns and rows).
fn element_z_jacobian(e: ptr<function, ElementConstants>, x: ptr<function, NodeValues>, load: ptr<function, ElementLoad>, out: ptr<function, ElementMatrix>) {
    let f = part(x, FORCE);
    let m = part(x, MOMENT);
    let v = part(x, VELOCITY);
    let w = part(x, ANGULAR_VELOCITY);
    let g = part(x, GRAVITY);
    let strain = section_strains(e, x, load);
    let gamma = vec6_head(strain);
    let big_k = (*e).curvature + vec6_tail(strain);
    var compliance_matrix = (*e).compliance;
    var inertia_matrix = (*e).inertia;
    let compliance = blocks(&compliance_matrix);
    let r = compliance.upper_left;
    let s = compliance.upper_right;
    let st = compliance.lower_left;
    let t = compliance.lower_right;
    let inertia = blocks(&inertia_matrix);
    let d = inertia.upper_left;
    let q = inertia.upper_right;
    let qt = inertia.lower_left;
    let i = inertia.lower_right;
    let ph = mat6_mul_vec6(&inertia_matrix, part6(x, VELOCITY));
    let p = vec6_head(ph);
    let h = vec6_tail(ph);
    let sk_k = skew(big_k);
    let sk_f = skew(f);
    let sk_m = skew(m);
    let sk_v = skew(v);
    let sk_w = skew(w);
    let sk_g = skew(g);
    let sk_p = skew(p);
    let sk_h = skew(h);
    let sk_e = skew(E1 + gamma);
    let mu = inertia_matrix[0];
    let zero = Mat3();
    let identity = Mat3(E1, Vec3(0.0, 1.0, 0.0), Vec3(0.0, 0.0, 1.0));

    // WGSL has no unary minus on matrices: −a + b is written b − a (the same in floating point).
    for (var k = 0u; k < NODE_DOF * NODE_DOF; k++) {
        (*out)[k] = 0.0;
    }
    put_block(out, ROW_FORCE, FORCE, sk_f * st - sk_k);
    put_block(out, ROW_FORCE, MOMENT, sk_f * t);
    put_block(out, ROW_FORCE, VELOCITY, sk_w * d);
    put_block(out, ROW_FORCE, ANGULAR_VELOCITY, sk_w * q - sk_p);
    put_block(out, ROW_FORCE, GRAVITY, (-mu) * identity);

    put_block(out, ROW_MOMENT, FORCE, sk_m * st - sk_e + sk_f * r);
    put_block(out, ROW_MOMENT, MOMENT, sk_m * t - sk_k + sk_f * s);
    put_block(out, ROW_MOMENT, VELOCITY, sk_w * qt - sk_p + sk_v * d);
    put_block(out, ROW_MOMENT, ANGULAR_VELOCITY, sk_w * i - sk_h + sk_v * q);
    put_block(out, ROW_MOMENT, GRAVITY, q);

    put_block(out, ROW_CURVATURE, FORCE, sk_w * st);
    put_block(out, ROW_CURVATURE, MOMENT, sk_w * t);
    put_block(out, ROW_CURVATURE, ANGULAR_VELOCITY, zero - sk_k);

    put_block(out, ROW_STRAIN, FORCE, sk_v * st + sk_w * r);
    put_block(out, ROW_STRAIN, MOMENT, sk_v * t + sk_w * s);
    put_block(out, ROW_STRAIN, VELOCITY, zero - sk_k);
    put_block(out, ROW_STRAIN, ANGULAR_VELOCITY, zero - sk_e);

    put_block(out, ROW_GRAVITY, FORCE, sk_g * st);
    put_block(out, ROW_GRAVITY, MOMENT, sk_g * t);
    put_block(out, ROW_GRAVITY, GRAVITY, zero - sk_k);
}

// B·dX: minus the nodal difference, with the curvature row taking Ω and the strain row V.
fn spatial_difference(d: ptr<function, NodeValues>, out: ptr<function, NodeValues>) {
    for (var i = 0u; i < NODE_DOF; i++) {
        (*out)[i] = -(*d)[i];
    }
    set_part(out, ROW_CURVATURE, -part(d, ANGULAR_VELOCITY));
    set_part(out, ROW_STRAIN, -part(d, VELOCITY));
}

// ∂(B·dX)/∂dX.
fn spatial_difference_matrix(out: ptr<function, ElementMatrix>) {
    for (var k = 0u; k < NODE_DOF * NODE_DOF; k++) {
        (*out)[k] = 0.0;
    }
    for (var i = 0u; i < NODE_DOF; i++) {
        (*out)[NODE_DOF * i + i] = -1.0;
    }
    for (var k = 0u; k < 3u; k++) {
        (*out)[NODE_DOF * (ROW_CURVATURE + k) + VELOCITY + k] = 0.0;
        (*out)[NODE_DOF * (ROW_STRAIN + k) + ANGULAR_VELOCITY + k] = 0.0;
        (*out)[NODE_DOF * (ROW_CURVATURE + k) + ANGULAR_VELOCITY + k] = -1.0;
        (*out)[NODE_DOF * (ROW_STRAIN + k) + VELOCITY + k] = -1.0;
    }
}

// G = B·(x_r − x_l) + Δ·Z(X̄), with x_r already in this element's frame.
fn element_spatial_residual(
    e: ptr<function, ElementConstants>,
    midpoint: ptr<function, NodeValues>,
    difference: ptr<function, NodeValues>,
    load: ptr<function, ElementLoad>,
    out: ptr<function, NodeValues>,
) {
    var z: NodeValues;
    element_z(e, midpoint, load, &z);
    spatial_difference(difference, out);
    for (var i = 0u; i < NODE_DOF; i++) {
        (*out)[i] += (*e).length_m * z[i];
    }
}

// The midpoint value and the nodal difference of one element, its right node rotated into
// this element's frame (Eq. 4.7–4.8).
fn element_midpoint(
    e: ptr<function, ElementConstants>,
    left: ptr<function, NodeValues>,
    right: ptr<function, NodeValues>,
    midpoint: ptr<function, NodeValues>,
    difference: ptr<function, NodeValues>,
) {
    var right_local: NodeValues;
    rotate_node((*e).frame_break, right, &right_local);
    for (var i = 0u; i < NODE_DOF; i++) {
        (*midpoint)[i] = 0.5 * ((*left)[i] + right_local[i]);
        (*difference)[i] = right_local[i] - (*left)[i];
    }
}

// ElementLoad's ==, written out: llvmpipe counts every loop pass against its loop budget.
fn same_vec6(a: Vec6, b: Vec6) -> bool {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2] && a[3] == b[3] && a[4] == b[4]
        && a[5] == b[5];
}

fn same_load(a: ptr<function, ElementLoad>, b: ptr<function, ElementLoad>) -> bool {
    return all((*a).force_per_length == (*b).force_per_length)
        && all((*a).moment_per_length == (*b).moment_per_length)
        && same_vec6((*a).actuation, (*b).actuation)
        && same_vec6((*a).actuation_rate, (*b).actuation_rate);
}

// The element residual of the time scheme (StepWeights), from its two nodes as stored.
fn element_residual(
    e: ptr<function, ElementConstants>,
    rate_matrix: ptr<function, ElementMatrix>,
    left: ptr<function, NodeValues>,
    right: ptr<function, NodeValues>,
    load: ptr<function, ElementLoad>,
    load_eval: ptr<function, ElementLoad>,
    weights: ptr<function, StepWeights>,
    history: ptr<function, ElementHistory>,
    out: ptr<function, NodeValues>,
) {
    var midpoint: NodeValues;
    var difference: NodeValues;
    element_midpoint(e, left, right, &midpoint, &difference);
    let s = (*weights).state_average;
    var mid_eval: NodeValues;
    var diff_eval: NodeValues;
    var rate: NodeValues;
    for (var i = 0u; i < NODE_DOF; i++) {
        mid_eval[i] = (1.0 - s) * midpoint[i] + s * (*history).midpoint_prev[i];
        diff_eval[i] = (1.0 - s) * difference[i] + s * (*history).difference_prev[i];
        rate[i] = (*weights).rate_gain * midpoint[i] + (*history).rate_offset[i];
    }

    var transport: NodeValues;
    element_spatial_residual(e, &midpoint, &difference, load, &transport);
    var spatial = transport;
    if !(s == 0.0 && same_load(load, load_eval)) {
        element_spatial_residual(e, &mid_eval, &diff_eval, load_eval, &spatial);
    }
    let rate_weight = (*e).length_m * (*weights).rate;
    for (var r = 0u; r < NODE_DOF; r++) {
        var a_rate: real = 0.0;
        for (var c = 0u; c < NODE_DOF; c++) {
            a_rate += (*rate_matrix)[NODE_DOF * r + c] * rate[c];
        }
        (*out)[r] = rate_weight * a_rate + (*weights).spatial * spatial[r] + (*history).residual_offset[r];
    }
    set_part(out, ROW_GRAVITY, part(&transport, ROW_GRAVITY));
}

// (∂r/∂left, ∂r/∂right) of element_residual, exact (the residual is quadratic).
fn element_jacobian(
    e: ptr<function, ElementConstants>,
    rate_matrix: ptr<function, ElementMatrix>,
    left: ptr<function, NodeValues>,
    right: ptr<function, NodeValues>,
    load: ptr<function, ElementLoad>,
    load_eval: ptr<function, ElementLoad>,
    weights: ptr<function, StepWeights>,
    history: ptr<function, ElementHistory>,
    d_left: ptr<function, ElementMatrix>,
    d_right: ptr<function, ElementMatrix>,
) {
    var midpoint: NodeValues;
    var difference: NodeValues;
    element_midpoint(e, left, right, &midpoint, &difference);
    let s = (*weights).state_average;
    var mid_eval: NodeValues;
    for (var i = 0u; i < NODE_DOF; i++) {
        mid_eval[i] = (1.0 - s) * midpoint[i] + s * (*history).midpoint_prev[i];
    }
    let along = (*weights).spatial * (1.0 - s);

    // ∂r/∂X̄ and ∂r/∂dX on the dynamic rows, and on the gravity rows evaluated at the new level
    // with unit weight: one pass per row band rather than the Rust's matrix sums (fewer 15×15
    // temporaries for lavapipe's compiler), the same values.
    var z_eval: ElementMatrix;
    element_z_jacobian(e, &mid_eval, load_eval, &z_eval);
    var z_new: ElementMatrix;
    element_z_jacobian(e, &midpoint, load, &z_new);
    var b: ElementMatrix;
    spatial_difference_matrix(&b);
    let rate_weight = (*e).length_m * (*weights).rate * (*weights).rate_gain;
    let z_weight = along * (*e).length_m;
    for (var k = 0u; k < NODE_DOF * ROW_GRAVITY; k++) {
        let d_mid = rate_weight * (*rate_matrix)[k] + z_weight * z_eval[k];
        let d_diff = along * b[k];
        (*d_left)[k] = 0.5 * d_mid - d_diff;
        (*d_right)[k] = 0.5 * d_mid + d_diff;
    }
    for (var k = NODE_DOF * ROW_GRAVITY; k < NODE_DOF * NODE_DOF; k++) {
        let d_mid = (*e).length_m * z_new[k];
        (*d_left)[k] = 0.5 * d_mid - b[k];
        (*d_right)[k] = 0.5 * d_mid + b[k];
    }
    // The right node enters through C^k on each 3-vector: each row triple times C.
    let c = (*e).frame_break;
    for (var k = 0u; k < NODE_DOF * NODE_DOF; k += 3u) {
        let row = Vec3((*d_right)[k], (*d_right)[k + 1u], (*d_right)[k + 2u]);
        (*d_right)[k] = dot(row, c[0]);
        (*d_right)[k + 1u] = dot(row, c[1]);
        (*d_right)[k + 2u] = dot(row, c[2]);
    }
}
