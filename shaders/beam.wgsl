// Twins of src/physics/beam.rs: the box-scheme residual of one intrinsic beam element and its
// analytic Jacobian (Ch. 3 Eq. 3.78–3.81, Ch. 4 Eq. 4.4–4.8). Same names, same arguments in the
// same order; see the Rust file for the equations. Needs shaders/linalg.wgsl before it.
//
// A node is 15 values [F, M, V, Ω, g] in the section frame B; an element's rows are force, moment,
// curvature, strain, gravity. ElementMatrix is row-major (`m[15 * row + col]`). The element is
// bilinear: only +, −, × on f64.

const NODE_DOF: u32 = 15u;
const FORCE: u32 = 0u;
const MOMENT: u32 = 3u;
const VELOCITY: u32 = 6u;
const ANGULAR_VELOCITY: u32 = 9u;
const GRAVITY: u32 = 12u;
const ROW_FORCE: u32 = 0u;
const ROW_MOMENT: u32 = 3u;
const ROW_CURVATURE: u32 = 6u;
const ROW_STRAIN: u32 = 9u;
const ROW_GRAVITY: u32 = 12u;

alias NodeValues = array<f64, 15>;
alias ElementMatrix = array<f64, 225>;

struct ElementConstants {
    length_m: f64,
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
    rate: f64,
    rate_gain: f64,
    spatial: f64,
    state_average: f64,
}

struct ElementHistory {
    rate_offset: NodeValues,
    residual_offset: NodeValues,
    midpoint_prev: NodeValues,
    difference_prev: NodeValues,
}

// (∂r/∂left, ∂r/∂right), the tuple the Rust element_jacobian returns.
struct ElementJacobian {
    left: ElementMatrix,
    right: ElementMatrix,
}

const E1: Vec3 = Vec3(1.0lf, 0.0lf, 0.0lf);

fn part(x: NodeValues, at: u32) -> Vec3 {
    var y = x;
    return Vec3(y[at], y[at + 1u], y[at + 2u]);
}

fn set_part(x: ptr<function, NodeValues>, at: u32, v: Vec3) {
    (*x)[at] = v.x;
    (*x)[at + 1u] = v.y;
    (*x)[at + 2u] = v.z;
}

// [F; M] or [V; Ω] of a node.
fn part6(x: NodeValues, at: u32) -> Vec6 {
    var y = x;
    return Vec6(y[at], y[at + 1u], y[at + 2u], y[at + 3u], y[at + 4u], y[at + 5u]);
}

fn node_add(a: NodeValues, b: NodeValues) -> NodeValues {
    var x = a;
    var y = b;
    for (var i = 0u; i < NODE_DOF; i++) {
        x[i] += y[i];
    }
    return x;
}

fn node_sub(a: NodeValues, b: NodeValues) -> NodeValues {
    var x = a;
    var y = b;
    for (var i = 0u; i < NODE_DOF; i++) {
        x[i] -= y[i];
    }
    return x;
}

fn node_scale(s: f64, a: NodeValues) -> NodeValues {
    var x = a;
    for (var i = 0u; i < NODE_DOF; i++) {
        x[i] = s * x[i];
    }
    return x;
}

fn matrix_scale(s: f64, a: ElementMatrix) -> ElementMatrix {
    var m = a;
    for (var i = 0u; i < NODE_DOF * NODE_DOF; i++) {
        m[i] = s * m[i];
    }
    return m;
}

fn matrix_add(a: ElementMatrix, b: ElementMatrix) -> ElementMatrix {
    var m = a;
    var n = b;
    for (var i = 0u; i < NODE_DOF * NODE_DOF; i++) {
        m[i] += n[i];
    }
    return m;
}

fn matrix_mul_node(a: ElementMatrix, x: NodeValues) -> NodeValues {
    var m = a;
    var v = x;
    var out: NodeValues;
    for (var r = 0u; r < NODE_DOF; r++) {
        var sum = 0.0lf;
        for (var c = 0u; c < NODE_DOF; c++) {
            sum += m[NODE_DOF * r + c] * v[c];
        }
        out[r] = sum;
    }
    return out;
}

fn put_block(m: ptr<function, ElementMatrix>, row: u32, col: u32, blk: Mat3) {
    for (var c = 0u; c < 3u; c++) {
        for (var r = 0u; r < 3u; r++) {
            (*m)[NODE_DOF * (row + r) + col + c] = blk[c][r];
        }
    }
}

// Rows [at, at+3) of `source` into `dst`.
fn copy_rows(dst: ptr<function, ElementMatrix>, source: ElementMatrix, at: u32) {
    var m = source;
    for (var i = NODE_DOF * at; i < NODE_DOF * (at + 3u); i++) {
        (*dst)[i] = m[i];
    }
}

// Applies C^k to each of the five 3-vectors of a node.
fn rotate_node(c: Mat3, x: NodeValues) -> NodeValues {
    var out: NodeValues;
    for (var at = 0u; at < NODE_DOF; at += 3u) {
        set_part(&out, at, c * part(x, at));
    }
    return out;
}

// Strains [γ; κ] = compliance·([F; M] + [F^a; M^a]) (Eq. 3.72, Table C.3 sign).
fn section_strains(e: ElementConstants, x: NodeValues, load: ElementLoad) -> Vec6 {
    var fm = part6(x, FORCE);
    var act = load.actuation;
    for (var i = 0u; i < 6u; i++) {
        fm[i] += act[i];
    }
    return mat6_mul_vec6(e.compliance, fm);
}

// A, the constant rate matrix of Eq. 4.4.
fn element_rate_matrix(e: ElementConstants) -> ElementMatrix {
    var a: ElementMatrix;
    var damping = e.damping;
    var inertia = e.inertia;
    var compliance = e.compliance;
    for (var r = 0u; r < 6u; r++) {
        for (var c = 0u; c < 6u; c++) {
            a[NODE_DOF * (ROW_FORCE + r) + FORCE + c] = damping[6u * r + c];
            a[NODE_DOF * (ROW_FORCE + r) + VELOCITY + c] = inertia[6u * r + c];
        }
    }
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 6u; c++) {
            a[NODE_DOF * (ROW_CURVATURE + r) + FORCE + c] = compliance[6u * (3u + r) + c];
            a[NODE_DOF * (ROW_STRAIN + r) + FORCE + c] = compliance[6u * r + c];
        }
    }
    return a;
}

// Z(X̄) of Eq. 4.4 at the element midpoint, with gravity f_g = μ·g, m_g = −Q·g and the
// transport rows −K~·g.
fn element_z(e: ElementConstants, x: NodeValues, load: ElementLoad) -> NodeValues {
    let f = part(x, FORCE);
    let m = part(x, MOMENT);
    let v = part(x, VELOCITY);
    let w = part(x, ANGULAR_VELOCITY);
    let g = part(x, GRAVITY);
    let strain = section_strains(e, x, load);
    let gamma = vec6_head(strain);
    let big_k = e.curvature + vec6_tail(strain);
    let inertia = blocks(e.inertia);
    let q = inertia.upper_right;
    let ph = mat6_mul_vec6(e.inertia, part6(x, VELOCITY));
    let p = vec6_head(ph);
    let h = vec6_tail(ph);
    let mu = e.inertia[0];
    let force_load = load.force_per_length + mu * g;
    let moment_load = load.moment_per_length - q * g;
    let rate_strain = mat6_mul_vec6(e.compliance, load.actuation_rate);
    let e1g = E1 + gamma;

    var z: NodeValues;
    set_part(&z, ROW_FORCE, -cross(big_k, f) - force_load + cross(w, p));
    set_part(&z, ROW_MOMENT, -cross(big_k, m) - cross(e1g, f) - moment_load + cross(w, h) + cross(v, p));
    set_part(&z, ROW_CURVATURE, -cross(big_k, w) + vec6_tail(rate_strain));
    set_part(&z, ROW_STRAIN, -cross(big_k, v) - cross(e1g, w) + vec6_head(rate_strain));
    set_part(&z, ROW_GRAVITY, -cross(big_k, g));
    return z;
}

// ∂Z/∂X̄ (02-solver.md §2.4 plus the gravity columns and rows).
fn element_z_jacobian(e: ElementConstants, x: NodeValues, load: ElementLoad) -> ElementMatrix {
    let f = part(x, FORCE);
    let m = part(x, MOMENT);
    let v = part(x, VELOCITY);
    let w = part(x, ANGULAR_VELOCITY);
    let g = part(x, GRAVITY);
    let strain = section_strains(e, x, load);
    let gamma = vec6_head(strain);
    let big_k = e.curvature + vec6_tail(strain);
    let compliance = blocks(e.compliance);
    let r = compliance.upper_left;
    let s = compliance.upper_right;
    let st = compliance.lower_left;
    let t = compliance.lower_right;
    let inertia = blocks(e.inertia);
    let d = inertia.upper_left;
    let q = inertia.upper_right;
    let qt = inertia.lower_left;
    let i = inertia.lower_right;
    let ph = mat6_mul_vec6(e.inertia, part6(x, VELOCITY));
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
    let mu = e.inertia[0];
    let identity = Mat3(E1, Vec3(0.0lf, 1.0lf, 0.0lf), Vec3(0.0lf, 0.0lf, 1.0lf));

    // WGSL has no unary minus on matrices: −a + b is written b − a (the same in floating point).
    var jac: ElementMatrix;
    put_block(&jac, ROW_FORCE, FORCE, sk_f * st - sk_k);
    put_block(&jac, ROW_FORCE, MOMENT, sk_f * t);
    put_block(&jac, ROW_FORCE, VELOCITY, sk_w * d);
    put_block(&jac, ROW_FORCE, ANGULAR_VELOCITY, sk_w * q - sk_p);
    put_block(&jac, ROW_FORCE, GRAVITY, (-mu) * identity);

    put_block(&jac, ROW_MOMENT, FORCE, sk_m * st - sk_e + sk_f * r);
    put_block(&jac, ROW_MOMENT, MOMENT, sk_m * t - sk_k + sk_f * s);
    put_block(&jac, ROW_MOMENT, VELOCITY, sk_w * qt - sk_p + sk_v * d);
    put_block(&jac, ROW_MOMENT, ANGULAR_VELOCITY, sk_w * i - sk_h + sk_v * q);
    put_block(&jac, ROW_MOMENT, GRAVITY, q);

    put_block(&jac, ROW_CURVATURE, FORCE, sk_w * st);
    put_block(&jac, ROW_CURVATURE, MOMENT, sk_w * t);
    put_block(&jac, ROW_CURVATURE, ANGULAR_VELOCITY, (-1.0lf) * sk_k);

    put_block(&jac, ROW_STRAIN, FORCE, sk_v * st + sk_w * r);
    put_block(&jac, ROW_STRAIN, MOMENT, sk_v * t + sk_w * s);
    put_block(&jac, ROW_STRAIN, VELOCITY, (-1.0lf) * sk_k);
    put_block(&jac, ROW_STRAIN, ANGULAR_VELOCITY, (-1.0lf) * sk_e);

    put_block(&jac, ROW_GRAVITY, FORCE, sk_g * st);
    put_block(&jac, ROW_GRAVITY, MOMENT, sk_g * t);
    put_block(&jac, ROW_GRAVITY, GRAVITY, (-1.0lf) * sk_k);
    return jac;
}

// B·dX: minus the nodal difference, with the curvature row taking Ω and the strain row V.
fn spatial_difference(d: NodeValues) -> NodeValues {
    var out = node_scale(-1.0lf, d);
    set_part(&out, ROW_CURVATURE, -part(d, ANGULAR_VELOCITY));
    set_part(&out, ROW_STRAIN, -part(d, VELOCITY));
    return out;
}

// ∂(B·dX)/∂dX.
fn spatial_difference_matrix() -> ElementMatrix {
    var b: ElementMatrix;
    for (var i = 0u; i < NODE_DOF; i++) {
        b[NODE_DOF * i + i] = -1.0lf;
    }
    for (var k = 0u; k < 3u; k++) {
        b[NODE_DOF * (ROW_CURVATURE + k) + VELOCITY + k] = 0.0lf;
        b[NODE_DOF * (ROW_STRAIN + k) + ANGULAR_VELOCITY + k] = 0.0lf;
        b[NODE_DOF * (ROW_CURVATURE + k) + ANGULAR_VELOCITY + k] = -1.0lf;
        b[NODE_DOF * (ROW_STRAIN + k) + VELOCITY + k] = -1.0lf;
    }
    return b;
}

// G = B·(x_r − x_l) + Δ·Z(X̄), with x_r already in this element's frame.
fn element_spatial_residual(e: ElementConstants, midpoint: NodeValues, difference: NodeValues, load: ElementLoad) -> NodeValues {
    return node_add(spatial_difference(difference), node_scale(e.length_m, element_z(e, midpoint, load)));
}

// The element residual of the time scheme (StepWeights), from its two nodes as stored.
fn element_residual(
    e: ElementConstants,
    rate_matrix: ElementMatrix,
    left: NodeValues,
    right: NodeValues,
    load: ElementLoad,
    load_eval: ElementLoad,
    weights: StepWeights,
    history: ElementHistory,
) -> NodeValues {
    let right_local = rotate_node(e.frame_break, right);
    let midpoint = node_scale(0.5lf, node_add(left, right_local));
    let difference = node_sub(right_local, left);
    let s = weights.state_average;
    let mid_eval = node_add(node_scale(1.0lf - s, midpoint), node_scale(s, history.midpoint_prev));
    let diff_eval = node_add(node_scale(1.0lf - s, difference), node_scale(s, history.difference_prev));
    let rate = node_add(node_scale(weights.rate_gain, midpoint), history.rate_offset);

    var r = node_add(
        node_add(
            node_scale(e.length_m * weights.rate, matrix_mul_node(rate_matrix, rate)),
            node_scale(weights.spatial, element_spatial_residual(e, mid_eval, diff_eval, load_eval)),
        ),
        history.residual_offset,
    );
    let transport = element_spatial_residual(e, midpoint, difference, load);
    set_part(&r, ROW_GRAVITY, part(transport, ROW_GRAVITY));
    return r;
}

// (∂r/∂left, ∂r/∂right) of element_residual, exact (the residual is quadratic).
fn element_jacobian(
    e: ElementConstants,
    rate_matrix: ElementMatrix,
    left: NodeValues,
    right: NodeValues,
    load: ElementLoad,
    load_eval: ElementLoad,
    weights: StepWeights,
    history: ElementHistory,
) -> ElementJacobian {
    let right_local = rotate_node(e.frame_break, right);
    let midpoint = node_scale(0.5lf, node_add(left, right_local));
    let s = weights.state_average;
    let mid_eval = node_add(node_scale(1.0lf - s, midpoint), node_scale(s, history.midpoint_prev));
    let along = weights.spatial * (1.0lf - s);

    // ∂r/∂X̄ and ∂r/∂dX on the dynamic rows ...
    var d_mid = matrix_add(
        matrix_scale(e.length_m * weights.rate * weights.rate_gain, rate_matrix),
        matrix_scale(along * e.length_m, element_z_jacobian(e, mid_eval, load_eval)),
    );
    let b = spatial_difference_matrix();
    var d_diff = matrix_scale(along, b);
    // ... and on the gravity rows, evaluated at the new level with unit weight.
    let transport = matrix_scale(e.length_m, element_z_jacobian(e, midpoint, load));
    copy_rows(&d_mid, transport, ROW_GRAVITY);
    copy_rows(&d_diff, b, ROW_GRAVITY);

    var jac: ElementJacobian;
    for (var k = 0u; k < NODE_DOF * NODE_DOF; k++) {
        jac.left[k] = 0.5lf * d_mid[k] - d_diff[k];
        jac.right[k] = 0.5lf * d_mid[k] + d_diff[k];
    }
    // The right node enters through C^k on each 3-vector.
    for (var row = 0u; row < NODE_DOF; row++) {
        for (var at = 0u; at < NODE_DOF; at += 3u) {
            let k = NODE_DOF * row + at;
            let cols = Vec3(jac.right[k], jac.right[k + 1u], jac.right[k + 2u]) * e.frame_break;
            jac.right[k] = cols.x;
            jac.right[k + 1u] = cols.y;
            jac.right[k + 2u] = cols.z;
        }
    }
    return jac;
}
