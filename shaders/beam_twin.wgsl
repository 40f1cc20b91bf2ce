// The CPU↔GPU twin check of shaders/beam.wgsl: every lane is an independent element with its own
// constants, nodes, loads, weights and history; it writes element_residual and element_jacobian.
// Layout (src/batch/gpu/beam.rs packs it): structure
// of arrays, component k of lane l at `k * lanes + l`, components in the order the entry point
// `beam_twin` reads them; outputs are the 15 residual rows, then ∂r/∂left and ∂r/∂right row-major.
// #import linalg
// #import beam

@group(0) @binding(0) var<uniform> params: vec4<u32>; // x: lanes
@group(0) @binding(1) var<storage, read> twin_inputs: array<real>;
@group(0) @binding(2) var<storage, read_write> twin_outputs: array<real>;

// A cursor over the components of one lane.
struct Reader {
    lane: u32,
    next: u32,
}

fn read_f64(r: ptr<function, Reader>) -> real {
    let value = twin_inputs[(*r).next * params.x + (*r).lane];
    (*r).next += 1u;
    return value;
}

fn read_vec3(r: ptr<function, Reader>) -> Vec3 {
    let x = read_f64(r);
    let y = read_f64(r);
    let z = read_f64(r);
    return Vec3(x, y, z);
}

fn read_vec6(r: ptr<function, Reader>) -> Vec6 {
    var out: Vec6;
    for (var i = 0u; i < 6u; i++) {
        out[i] = read_f64(r);
    }
    return out;
}

fn read_mat6(r: ptr<function, Reader>) -> Mat6 {
    var out: Mat6;
    for (var i = 0u; i < 36u; i++) {
        out[i] = read_f64(r);
    }
    return out;
}

// Row-major on input, like every matrix this file reads.
fn read_mat3(r: ptr<function, Reader>) -> Mat3 {
    var out: Mat3;
    for (var row = 0u; row < 3u; row++) {
        for (var col = 0u; col < 3u; col++) {
            out[col][row] = read_f64(r);
        }
    }
    return out;
}

fn read_node(r: ptr<function, Reader>) -> NodeValues {
    var out: NodeValues;
    for (var i = 0u; i < NODE_DOF; i++) {
        out[i] = read_f64(r);
    }
    return out;
}

fn read_load(r: ptr<function, Reader>) -> ElementLoad {
    let force = read_vec3(r);
    let moment = read_vec3(r);
    let actuation = read_vec6(r);
    let actuation_rate = read_vec6(r);
    return ElementLoad(force, moment, actuation, actuation_rate);
}

fn write_output(lane: u32, component: u32, value: real) {
    twin_outputs[component * params.x + lane] = value;
}

@compute @workgroup_size(64)
fn beam_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let lane = id.x;
    if lane >= params.x {
        return;
    }
    var r = Reader(lane, 0u);
    let length_m = read_f64(&r);
    let compliance = read_mat6(&r);
    let inertia = read_mat6(&r);
    let damping = read_mat6(&r);
    let curvature = read_vec3(&r);
    let frame_break = read_mat3(&r);
    var e = ElementConstants(length_m, compliance, inertia, damping, curvature, frame_break);
    var left = read_node(&r);
    var right = read_node(&r);
    var load = read_load(&r);
    var load_eval = read_load(&r);
    let rate = read_f64(&r);
    let rate_gain = read_f64(&r);
    let spatial = read_f64(&r);
    let state_average = read_f64(&r);
    var weights = StepWeights(rate, rate_gain, spatial, state_average);
    let rate_offset = read_node(&r);
    let residual_offset = read_node(&r);
    let midpoint_prev = read_node(&r);
    let difference_prev = read_node(&r);
    var history = ElementHistory(rate_offset, residual_offset, midpoint_prev, difference_prev);

    var rate_matrix: ElementMatrix;
    element_rate_matrix(&e, &rate_matrix);
    var residual: NodeValues;
    element_residual(&e, &rate_matrix, &left, &right, &load, &load_eval, &weights, &history, &residual);
    var d_left: ElementMatrix;
    var d_right: ElementMatrix;
    element_jacobian(&e, &rate_matrix, &left, &right, &load, &load_eval, &weights, &history, &d_left, &d_right);
    for (var i = 0u; i < NODE_DOF; i++) {
        write_output(lane, i, residual[i]);
    }
    for (var k = 0u; k < NODE_DOF * NODE_DOF; k++) {
        write_output(lane, NODE_DOF + k, d_left[k]);
        write_output(lane, NODE_DOF + NODE_DOF * NODE_DOF + k, d_right[k]);
    }
}
