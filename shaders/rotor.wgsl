// One blade on its articulated hub stepped through a manoeuvre: the kernel `rotor_step`, its
// buffers, and the twins of src/solver/rotor_solver.rs (`hub_history`, `try_step`,
// `element_loads`, `converged`, the sample quantities) and src/solver/gen_alpha.rs (`history`,
// `rate`). The hub and the assembly are rotor_system.wgsl, Newton newton.wgsl, the shape
// recovery recovery.wgsl.
//
// One invocation is one lane (one blade of one case). It works through the lane's step requests
// of this batch in order — each a step of its own Δt, the host having turned the CPU's
// recursive halving into the same sequence of requests — and stops at the first one Newton
// fails (the host then halves it or fails the lane). A step is a sequence of stages (its start,
// one Newton pass per assembly, its end); an invocation runs at most `pacing.x` of them and
// leaves its place in the outputs, so that a batch can be cut into dispatches that each stay
// within a driver's loop budget (llvmpipe) and go on where the last one stopped, with no
// read-back in between. Every buffer but `model` is structure of
// arrays with the lane fastest: component c of lane l at `c·lanes + l` (requests and outputs:
// component c of request j at `(j·COMPONENTS + c)·lanes + l`). The layouts are fixed by
// src/batch/gpu/layout.rs and packed and unpacked by src/batch/gpu/rotor.rs.
// #import linalg
// #import math
// #import aero
// #import airwake
// #import beam
// #import articulation
// #import stops
// #import block_tridiagonal
// #import rotor_system
// #import newton
// #import recovery

// x: lanes, y: beam elements N, z: requests per lane, w: iterations of the loop-budget sentinel
@group(0) @binding(0) var<uniform> params: vec4<u32>;
@group(0) @binding(1) var<storage, read> model: array<real>;
@group(0) @binding(2) var<storage, read> lane_consts: array<real>;
@group(0) @binding(3) var<storage, read> requests: array<real>;
@group(0) @binding(4) var<storage, read_write> state: array<real>;
@group(0) @binding(5) var<storage, read_write> work: array<real>;
@group(0) @binding(6) var<storage, read_write> outputs: array<real>;
// Per case: the aerodynamic blocks of batch::gpu::aero (config, airfoil, section geometry,
// airwake) and the blade's loaded flags and node positions; a lane names its blocks by offset.
@group(0) @binding(9) var<storage, read> aero_data: array<real>;
// x: the most stages one invocation runs (u32 max: the whole batch).
@group(0) @binding(10) var<uniform> pacing: vec4<u32>;

var<private> lane: u32;


const REFRESH_RATIO: real = 0.1;

fn lanes() -> u32 {
    return params.x;
}

fn elements() -> u32 {
    return params.y;
}

fn blocks_count() -> u32 {
    return params.y + 1u;
}

fn work_get(c: u32) -> real {
    return work[c * params.x + lane];
}

fn work_set(c: u32, v: real) {
    work[c * params.x + lane] = v;
}

fn state_get(c: u32) -> real {
    return state[c * params.x + lane];
}

fn state_set(c: u32, v: real) {
    state[c * params.x + lane] = v;
}

fn lane_const(c: u32) -> real {
    return lane_consts[c * params.x + lane];
}

fn request(j: u32, c: u32) -> real {
    return requests[(j * REQUEST_COMPONENTS + c) * params.x + lane];
}

fn output_set(j: u32, c: u32, v: real) {
    outputs[(j * OUTPUT_COMPONENTS + c) * params.x + lane] = v;
}

// Where the lane stands in its batch (CONTROL_*), after the requests' outputs: the host reads it
// back with them, and writes it before the next batch (zero: the start of the first request).
fn control_get(c: u32) -> real {
    return outputs[(params.z * OUTPUT_COMPONENTS + c) * params.x + lane];
}

fn control_set(c: u32, v: real) {
    outputs[(params.z * OUTPUT_COMPONENTS + c) * params.x + lane] = v;
}

// The work and state buffers' regions (`work_residual()` … `work_aero()`, `state_elements()` …
// `state_root()`) are functions the host appends to this module from `WorkRegions` and
// `StateRegions` (src/batch/gpu/layout.rs).
fn state_element(k: u32) -> u32 {
    return state_elements() + STATE_ELEMENT_STRIDE * k;
}
fn state_voltage() -> u32 {
    return state_hub() + STATE_VOLTAGE;
}

fn model_mat3(at: u32) -> Mat3 {
    var m: Mat3;
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 3u; c++) {
            m[c][r] = model[at + 3u * r + c];
        }
    }
    return m;
}

fn model_vec3(at: u32) -> Vec3 {
    return Vec3(model[at], model[at + 1u], model[at + 2u]);
}

fn element_base(k: u32) -> u32 {
    return MODEL_ELEMENTS + k * ELEMENT_STRIDE;
}

fn load_element(k: u32, e: ptr<function, ElementConstants>) {
    let b = element_base(k);
    (*e).length_m = model[b + ELEMENT_LENGTH];
    for (var i = 0u; i < ELEMENT_COMPLIANCE_LEN; i++) {
        (*e).compliance[i] = model[b + ELEMENT_COMPLIANCE + i];
        (*e).inertia[i] = model[b + ELEMENT_INERTIA + i];
        (*e).damping[i] = model[b + ELEMENT_DAMPING + i];
    }
    (*e).curvature = model_vec3(b + ELEMENT_CURVATURE);
    (*e).frame_break = model_mat3(b + ELEMENT_FRAME_BREAK);
}

fn load_rate_matrix(k: u32, a: ptr<function, ElementMatrix>) {
    let b = element_base(k) + ELEMENT_RATE_MATRIX;
    for (var i = 0u; i < NODE_DOF * NODE_DOF; i++) {
        (*a)[i] = model[b + i];
    }
}

// The actuation loads of element k at voltage v and rate v̇ (F_a = V·a, Eq. 9.3).
fn element_load(k: u32, v: real, v_dot: real) -> ElementLoad {
    let b = element_base(k) + ELEMENT_ACTUATION;
    var load: ElementLoad;
    for (var i = 0u; i < 6u; i++) {
        load.actuation[i] = v * model[b + i];
        load.actuation_rate[i] = v_dot * model[b + i];
    }
    return load;
}

fn aero_u32(c: u32) -> u32 {
    return u32(lane_const(c));
}

// Whether element k carries aerodynamic loads (BladeAero::loaded, in a case with aerodynamics).
fn aero_loaded(k: u32) -> bool {
    return lane_const(LANE_AERO) != 0.0 && aero_data[aero_u32(LANE_AERO_LOADED) + k] != 0.0;
}

fn state_mat3(at: u32) -> Mat3 {
    var m: Mat3;
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 3u; c++) {
            m[c][r] = state_get(at + 3u * r + c);
        }
    }
    return m;
}

fn state_vec3(at: u32) -> Vec3 {
    return Vec3(state_get(at), state_get(at + 1u), state_get(at + 2u));
}

fn work_vec3(at: u32) -> Vec3 {
    return Vec3(work_get(at), work_get(at + 1u), work_get(at + 2u));
}

// The AeroState in the state at `at`.
fn load_aero_state(at: u32) -> AeroState {
    var v: array<real, AERO_STATE_COMPONENTS>;
    for (var i = 0u; i < AERO_STATE_COMPONENTS; i++) {
        v[i] = state_get(at + i);
    }
    return aero_state_from(v);
}

// The loads of element k at the new level: the actuation at v, v̇ and the aerodynamic load of
// this step (`BladeLane::element_loads`; zero where the element carries none).
fn level_load(k: u32, v: real, v_dot: real) -> ElementLoad {
    var load = element_load(k, v, v_dot);
    let w = work_aero() + WORK_AERO_STRIDE * k;
    load.force_per_length = work_vec3(w + WORK_AERO_LOAD);
    load.moment_per_length = work_vec3(w + WORK_AERO_LOAD + 3u);
    return load;
}

// LoadSlope::increment at the midpoint values `mid` (element k's slope in the work).
fn slope_increment(k: u32, mid: ptr<function, NodeValues>) -> Vec6 {
    let w = work_aero() + WORK_AERO_STRIDE * k;
    var out: Vec6;
    for (var r = 0u; r < 6u; r++) {
        var sum: real = 0.0;
        for (var c = 0u; c < 6u; c++) {
            sum += work_get(w + WORK_AERO_SLOPE + 6u * r + c)
                * ((*mid)[VELOCITY + c] - work_get(w + WORK_AERO_REFERENCE + c));
        }
        out[r] = sum;
    }
    return out;
}

// BladeLane::element_loads, the aerodynamic part, for a step of `dt` (request j) from the
// converged level in the state: per loaded element, the shape recovered at every node, the
// midpoint frame by half a Cayley step (Eq. C.3), the section in ship axes, the airwake there
// (plus the air's share of the ship's translation) at the previous time, the relative velocity in the section frame, then
// `section_loads` with the element's state and the 6×6 slope by forward differences in (V, Ω).
// Writes the loads, slopes, references and advanced states to work_aero().
fn element_loads(j: u32, dt: real) {
    let n = elements();
    for (var e = 0u; e < n; e++) {
        let w = work_aero() + WORK_AERO_STRIDE * e;
        let s = state_aero() + STATE_AERO_STRIDE * e;
        for (var i = 0u; i < WORK_AERO_ADVANCED; i++) {
            work_set(w + i, 0.0);
        }
        for (var i = 0u; i < WORK_AERO_ADVANCED_LEN; i++) {
            work_set(w + WORK_AERO_ADVANCED + i, state_get(s + STATE_AERO_STATE + i));
        }
    }
    if lane_const(LANE_AERO) == 0.0 {
        return;
    }
    let v_prev = state_get(state_voltage());
    let v_dot_prev = state_get(state_voltage() + 1u);
    recover_shape(model_mat3(MODEL_ROOT_SECTION), lane_const(LANE_END_NODE_RULE) != 0.0, v_prev,
        v_dot_prev);
    let to_ship = state_mat3(state_root() + STATE_ROOT_FRAME);
    let root_in_ship = state_vec3(state_root() + STATE_ROOT_POSITION);
    var rotation_si: Mat3;
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 3u; c++) {
            rotation_si[c][r] = request(j, REQUEST_PREV_ROTATION_SI + 3u * r + c);
        }
    }
    let attitude = Vec3(request(j, REQUEST_PREV_ATTITUDE), request(j, REQUEST_PREV_ATTITUDE + 1u),
        request(j, REQUEST_PREV_ATTITUDE + 2u));
    let carried = Vec3(request(j, REQUEST_PREV_CARRIED), request(j, REQUEST_PREV_CARRIED + 1u),
        request(j, REQUEST_PREV_CARRIED + 2u));
    let t_prev = request(j, REQUEST_PREV_TIME);
    let config = aero_u32(LANE_AERO_CONFIG);
    let airfoil = aero_u32(LANE_AERO_AIRFOIL);
    let geometry = load_section_geometry(aero_u32(LANE_AERO_GEOMETRY));
    let nodes = aero_u32(LANE_AERO_NODES);
    for (var e = 0u; e < n; e++) {
        if !aero_loaded(e) {
            continue;
        }
        let w = work_aero() + WORK_AERO_STRIDE * e;
        var el: ElementConstants;
        load_element(e, &el);
        var mid: NodeValues;
        let sm = state_element(e) + STATE_MIDPOINT;
        for (var i = 0u; i < NODE_DOF; i++) {
            mid[i] = state_get(sm + i);
        }
        var load = element_load(e, v_prev, v_dot_prev);
        let strain = section_strains(&el, &mid, &load);
        let big_k = el.curvature + vec6_tail(strain);
        let frame_m = shape_frame(e) * transpose(cayley(skew(big_k) * (0.5 * el.length_m)));
        let node_left = Vec3(aero_data[nodes + 3u * e], aero_data[nodes + 3u * e + 1u],
            aero_data[nodes + 3u * e + 2u]);
        let node_right = Vec3(aero_data[nodes + 3u * e + 3u], aero_data[nodes + 3u * e + 4u],
            aero_data[nodes + 3u * e + 5u]);
        let position = 0.5 * (node_left + shape_displacement(e) + node_right
            + shape_displacement(e + 1u));
        let point_s = root_in_ship + to_ship * position;
        let air_s = airwake_velocity(aero_u32(LANE_AERO_AIRWAKE), t_prev, point_s, rotation_si,
            attitude) + carried;
        let to_b = transpose(to_ship * frame_m);
        let v_rel = Vec3(mid[VELOCITY], mid[VELOCITY + 1u], mid[VELOCITY + 2u]) - to_b * air_s;
        let omega = Vec3(mid[ANGULAR_VELOCITY], mid[ANGULAR_VELOCITY + 1u], mid[ANGULAR_VELOCITY + 2u]);
        let before = load_aero_state(state_aero() + STATE_AERO_STRIDE * e + STATE_AERO_STATE);
        var base: Vec6;
        // One call site of section_loads: pass 0 the load (advancing the state), pass c + 1 the
        // slope's column c from a copy of the state before.
        for (var p = 0u; p < 7u; p++) {
            var v = v_rel;
            var om = omega;
            var h: real = 0.0;
            if p > 0u {
                let c = p - 1u;
                let x = select(omega, v_rel, c < 3u);
                h = 1e-6 * (1.0 + sqrt(x.x * x.x + x.y * x.y + x.z * x.z));
                if c < 3u {
                    v[c] += h;
                } else {
                    om[c - 3u] += h;
                }
            }
            var state = before;
            let l = section_loads(config, airfoil, geometry, v, om, &state, dt);
            let fm = array<real, 6>(l.force_per_length_n_m.x, l.force_per_length_n_m.y,
                l.force_per_length_n_m.z, l.moment_per_length_nm_m.x, l.moment_per_length_nm_m.y,
                l.moment_per_length_nm_m.z);
            if p == 0u {
                base = fm;
                let advanced = aero_state_values(state);
                for (var i = 0u; i < WORK_AERO_ADVANCED_LEN; i++) {
                    work_set(w + WORK_AERO_ADVANCED + i, advanced[i]);
                }
            } else {
                for (var r = 0u; r < 6u; r++) {
                    work_set(w + WORK_AERO_SLOPE + 6u * r + (p - 1u), (fm[r] - base[r]) / h);
                }
            }
        }
        for (var i = 0u; i < 6u; i++) {
            work_set(w + WORK_AERO_LOAD + i, base[i]);
            work_set(w + WORK_AERO_REFERENCE + i, mid[VELOCITY + i]);
        }
    }
}

fn load_inputs(j: u32) -> HubInputs {
    var orientation: Mat3;
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 3u; c++) {
            orientation[c][r] = request(j, REQUEST_ORIENTATION + 3u * r + c);
        }
    }
    var vec_at = array<u32, 3>(REQUEST_SHIP_RATE, REQUEST_HUB_VELOCITY, REQUEST_GRAVITY);
    var v: array<Vec3, 3>;
    for (var p = 0u; p < 3u; p++) {
        v[p] = Vec3(request(j, vec_at[p]), request(j, vec_at[p] + 1u), request(j, vec_at[p] + 2u));
    }
    return HubInputs(request(j, REQUEST_TIME), ShipFrame(orientation, v[0], v[1]), v[2],
        HubState(request(j, REQUEST_OMEGA), request(j, REQUEST_OMEGA_DOT), request(j, REQUEST_PSI)),
        request(j, REQUEST_STOPS_ENGAGED));
}

// Everything request j's level holds fixed over its Newton iterations (the hub's history
// included: it depends on the converged level in the state only).
fn load_level(j: u32) -> RotorLevel {
    let dt = request(j, REQUEST_DT);
    let alpha_m = lane_const(LANE_ALPHA_M);
    let alpha_f = lane_const(LANE_ALPHA_F);
    let gamma = lane_const(LANE_GAMMA);
    var level: RotorLevel;
    level.hub = load_hub_model();
    level.section = model_mat3(MODEL_ROOT_SECTION);
    level.inputs = load_inputs(j);
    level.weights = StepWeights(request(j, REQUEST_WEIGHTS), request(j, REQUEST_WEIGHTS + 1u),
        request(j, REQUEST_WEIGHTS + 2u), request(j, REQUEST_WEIGHTS + 3u));
    level.voltage = request(j, REQUEST_VOLTAGE);
    level.voltage_rate = request(j, REQUEST_VOLTAGE + 1u);
    level.voltage_prev = state_get(state_voltage());
    level.voltage_rate_prev = state_get(state_voltage() + 1u);
    level.blend = 1.0 - alpha_f;
    level.state_averaged = lane_const(LANE_STATE_AVERAGED) != 0.0;
    // hub_history.
    let hs = state_hub();
    let carry = dt * (1.0 - gamma);
    let gain = 1.0 / (gamma * dt);
    for (var q = 0u; q < 2u; q++) {
        let angle_rate = state_get(hs + STATE_HUB_ANGLE_RATE + q);
        level.history.angle_rate_offset[q] = -(state_get(q) + carry * angle_rate) * gain;
        level.history.kinematic_offset[q] = alpha_m * angle_rate - alpha_f * state_get(2u + q);
        level.history.dynamic_offset[q] = alpha_m * state_get(hs + STATE_HUB_INERTIA_PART + q)
            + alpha_f * state_get(hs + STATE_HUB_REST + q);
    }
    for (var i = 0u; i < STATE_HUB_LINK_STATE_LEN; i++) {
        level.history.link_rate_offset[i] = -(state_get(hs + STATE_HUB_LINK_STATE + i)
            + carry * state_get(hs + STATE_HUB_LINK_RATE + i)) * gain;
    }
    return level;
}

// The start of RotorTransient::try_step for request j: the element histories, the converged
// level as Newton's first guess, the loads of the step.
fn start_step(j: u32) {
    let n = elements();
    let nb = blocks_count();
    let dt = request(j, REQUEST_DT);
    let alpha_m = lane_const(LANE_ALPHA_M);
    let alpha_f = lane_const(LANE_ALPHA_F);
    let gamma = lane_const(LANE_GAMMA);
    let state_averaged = lane_const(LANE_STATE_AVERAGED) != 0.0;
    // GenAlpha::history of every element.
    let carry = dt * (1.0 - gamma);
    for (var k = 0u; k < n; k++) {
        let s = state_element(k);
        var a: ElementMatrix;
        load_rate_matrix(k, &a);
        let weight = alpha_m * model[element_base(k) + ELEMENT_LENGTH];
        let h = work_history() + WORK_HISTORY_STRIDE * k;
        for (var r = 0u; r < NODE_DOF; r++) {
            var a_rate: real = 0.0;
            for (var c = 0u; c < NODE_DOF; c++) {
                a_rate += a[NODE_DOF * r + c] * state_get(s + STATE_RATE + c);
            }
            var offset = weight * a_rate;
            if !state_averaged {
                offset += alpha_f * state_get(s + STATE_SPATIAL + r);
            }
            work_set(h + WORK_RESIDUAL_OFFSET + r, select(offset, 0.0, r >= ROW_GRAVITY));
            work_set(h + WORK_RATE_OFFSET + r,
                -(state_get(s + STATE_MIDPOINT + r) + carry * state_get(s + STATE_RATE + r)) / (gamma * dt));
        }
    }
    for (var c = 0u; c < nb * NODE_DOF; c++) {
        work_set(c, state_get(c));
    }
    element_loads(j, dt);
}

// The end of RotorTransient::try_step once request j's Newton solve converged: the state
// becomes the new level (RotorLane::converged) and the sample quantities are written.
fn end_step(j: u32, level: RotorLevel) {
    let n = elements();
    let nb = blocks_count();
    let dt = request(j, REQUEST_DT);
    let gamma = lane_const(LANE_GAMMA);
    let carry = dt * (1.0 - gamma);
    let hs = state_hub();
    // converged(): element steps at the new level (spatial residuals with the new loads).
    var left: NodeValues;
    node_values(0u, &left);
    for (var k = 0u; k < n; k++) {
        var right: NodeValues;
        node_values(k + 1u, &right);
        var e: ElementConstants;
        load_element(k, &e);
        var mid: NodeValues;
        var diff: NodeValues;
        element_midpoint(&e, &left, &right, &mid, &diff);
        // The converged level keeps the aerodynamic loads at its own velocities.
        var load = level_load(k, level.voltage, level.voltage_rate);
        let wa = work_aero() + WORK_AERO_STRIDE * k;
        if aero_loaded(k) {
            let extra = slope_increment(k, &mid);
            load.force_per_length += Vec3(extra[0], extra[1], extra[2]);
            load.moment_per_length += Vec3(extra[3], extra[4], extra[5]);
        }
        let sa = state_aero() + STATE_AERO_STRIDE * k;
        for (var i = 0u; i < STATE_AERO_STATE_LEN; i++) {
            state_set(sa + STATE_AERO_STATE + i, work_get(wa + WORK_AERO_ADVANCED + i));
        }
        for (var i = 0u; i < 3u; i++) {
            state_set(sa + STATE_AERO_FORCE + i, load.force_per_length[i]);
            state_set(sa + STATE_AERO_MOMENT + i, load.moment_per_length[i]);
        }
        var spatial: NodeValues;
        element_spatial_residual(&e, &mid, &diff, &load, &spatial);
        let s = state_element(k);
        for (var i = 0u; i < NODE_DOF; i++) {
            let rate = (mid[i] - state_get(s + STATE_MIDPOINT + i)
                - carry * state_get(s + STATE_RATE + i)) / (gamma * dt);
            state_set(s + STATE_MIDPOINT + i, mid[i]);
            state_set(s + STATE_DIFFERENCE + i, diff[i]);
            state_set(s + STATE_RATE + i, rate);
            state_set(s + STATE_SPATIAL + i, spatial[i]);
        }
        left = right;
    }
    var y0: NodeValues;
    load_work_node(0u, &y0);
    var y1: NodeValues;
    load_work_node(NODE_DOF, &y1);
    var eval: HubEvaluation;
    var hub = level.hub;
    var inputs = level.inputs;
    var history = level.history;
    evaluate_hub(&hub, level.section, &inputs, &history, level.weights.rate_gain, &y0,
        part(&y1, FORCE), part(&y1, MOMENT), &eval);
    for (var q = 0u; q < 2u; q++) {
        state_set(hs + STATE_HUB_ANGLE_RATE + q,
            level.weights.rate_gain * y0[q] + level.history.angle_rate_offset[q]);
        state_set(hs + STATE_HUB_INERTIA_PART + q, eval.inertia_part[q]);
        state_set(hs + STATE_HUB_REST + q, eval.rest[q]);
    }
    for (var i = 0u; i < STATE_HUB_LINK_STATE_LEN; i++) {
        state_set(hs + STATE_HUB_LINK_STATE + i, eval.link_state[i]);
        state_set(hs + STATE_HUB_LINK_RATE + i, eval.link_rate[i]);
    }
    state_set(state_voltage(), level.voltage);
    state_set(state_voltage() + 1u, level.voltage_rate);
    for (var c = 0u; c < nb * NODE_DOF; c++) {
        state_set(c, work_get(c));
    }

    // The sample (BladeLane::sample, less what the host adds: time, hub speed and azimuth,
    // degrees, the twist's atan2 and the voltage).
    recover_shape(level.section, lane_const(LANE_END_NODE_RULE) != 0.0, level.voltage,
        level.voltage_rate);
    let tip_frame = shape_frame(n);
    let tip_displacement = shape_displacement(n);
    var k = eval.kinematics;
    let to_ship = root_in_ship(&k);
    let elastic = to_ship * tip_displacement;
    var geometry = hub.geometry;
    let root_position = root_position_in_ship(&k, &geometry);
    // What the next step's aerodynamics take from this level.
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 3u; c++) {
            state_set(state_root() + STATE_ROOT_FRAME + 3u * r + c, to_ship[c][r]);
        }
        state_set(state_root() + STATE_ROOT_POSITION + r, root_position[r]);
    }
    let total = root_position + to_ship * model_vec3(MODEL_TIP_POSITION) + elastic;
    var link_rate = eval.link_rate;
    var loads = eval.loads;
    let reaction = flap_hinge_reaction(&k, hub.flap_link, hub.lag_link, &link_rate, &loads);
    let c_bb = transpose(tip_frame) * model_mat3(MODEL_TIP_FRAME);
    output_set(j, OUTPUT_TIP_TOTAL, total.z);
    output_set(j, OUTPUT_TIP_ELASTIC, elastic.z);
    output_set(j, OUTPUT_FLAP_ANGLE, y0[FLAP_ANGLE]);
    output_set(j, OUTPUT_LAG_ANGLE, y0[LAG_ANGLE]);
    output_set(j, OUTPUT_FLAP_LINK_FORCE, reaction.z);
    for (var i = 0u; i < 3u; i++) {
        output_set(j, OUTPUT_ROOT_FORCE + i, y1[FORCE + i]);
        output_set(j, OUTPUT_ROOT_MOMENT + i, y1[MOMENT + i]);
    }
    output_set(j, OUTPUT_TIP_TWIST, c_bb[2][1]);
    output_set(j, OUTPUT_TIP_TWIST + 1u, c_bb[2][2]);
    output_set(j, OUTPUT_STOP_PENETRATION, max(eval.flap_stop.penetration_m,
        eval.lag_stop.penetration_m));
}

// Newton's outcome for request j (the host halves the step or fails the lane when it did not
// converge).
fn output_outcome(j: u32, o: NewtonOutcome) {
    output_set(j, OUTPUT_ITERATIONS, real(o.iterations));
    output_set(j, OUTPUT_RESIDUAL, o.residual);
    output_set(j, OUTPUT_INCREMENT, o.increment);
    output_set(j, OUTPUT_CONVERGED, flag(o.converged));
}

@compute @workgroup_size(64)
fn rotor_step(@builtin(global_invocation_id) id: vec3<u32>) {
    lane = id.x;
    if lane >= params.x {
        return;
    }
    var stage = u32(control_get(CONTROL_STAGE));
    var j = u32(control_get(CONTROL_REQUEST));
    if stage == STAGE_IDLE {
        return;
    }
    var progress = load_progress();
    // A request's level is fixed over its stages (only end_step changes the state it is made
    // of), so it is loaded once per request and invocation; `level_of` names the request
    // (params.z: none yet).
    var level: RotorLevel;
    var level_of = params.z;
    for (var done = 0u; done < pacing.x; done++) {
        let at = j;
        if stage == STAGE_START {
            if j >= params.z || request(j, REQUEST_ACTIVE) == 0.0 {
                stage = STAGE_IDLE;
                break;
            }
            output_set(j, OUTPUT_SENTINEL, real(params.w));
        }
        if level_of != j {
            level = load_level(j);
            level_of = j;
        }
        // Modified Newton as the lane asks, unless this request is the full-Newton retry.
        let reuse = lane_const(LANE_REUSE_JACOBIAN) != 0.0 && request(j, REQUEST_FULL_NEWTON) == 0.0;
        if stage == STAGE_START {
            start_step(j);
            progress = newton_start(request(j, REQUEST_DT));
            output_set(j, OUTPUT_FROM_KEPT_FACTORS, flag(progress.factored && reuse));
            stage = STAGE_NEWTON;
        } else if stage == STAGE_NEWTON {
            if newton_pass(&level, &progress, reuse) {
                newton_end(progress, reuse, request(j, REQUEST_DT));
                output_outcome(j, progress.outcome);
                stage = select(STAGE_IDLE, STAGE_END, progress.outcome.converged);
            }
        } else {
            end_step(j, level);
            j += 1u;
            stage = STAGE_START;
        }
        // A driver that caps the loop iterations of an invocation (llvmpipe: 65 535 for all
        // loops together) ends every later loop after one pass once the budget is spent; a
        // sentinel loop of params.w passes (not a constant: it must stay a loop) then comes
        // back short, and the host fails the lane instead of taking garbage.
        var sentinel: real = 0.0;
        for (var i = 0u; i < params.w; i++) {
            sentinel += 1.0;
        }
        if sentinel != real(params.w) {
            output_set(at, OUTPUT_SENTINEL, sentinel);
            stage = STAGE_IDLE;
            break;
        }
        if stage == STAGE_IDLE {
            break;
        }
    }
    control_set(CONTROL_STAGE, real(stage));
    control_set(CONTROL_REQUEST, real(j));
    save_progress(progress);
}
