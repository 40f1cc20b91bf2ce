// One blade on its articulated hub stepped through a manoeuvre: the twins of
// src/solver/rotor_system.rs (`evaluate_hub`, `hub_residual`, the assembly of `RotorSystem`),
// src/solver/newton.rs (`solve`, modified Newton with per-block scales), src/solver/gen_alpha.rs
// (`history`, `rate`), src/physics/recovery.rs (`recover_shape`, `cayley`) and
// src/solver/rotor_solver.rs (`hub_history`, `try_step`, `converged`, the sample quantities).
// Needs linalg.wgsl, beam.wgsl, articulation.wgsl, stops.wgsl and block_tridiagonal.wgsl before it.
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
// src/batch/gpu/rotor.rs, which packs and unpacks them.

// x: lanes, y: beam elements N, z: requests per lane, w: iterations of the loop-budget sentinel
@group(0) @binding(0) var<uniform> params: vec4<u32>;
@group(0) @binding(1) var<storage, read> model: array<f64>;
@group(0) @binding(2) var<storage, read> lane_consts: array<f64>;
@group(0) @binding(3) var<storage, read> requests: array<f64>;
@group(0) @binding(4) var<storage, read_write> state: array<f64>;
@group(0) @binding(5) var<storage, read_write> work: array<f64>;
@group(0) @binding(6) var<storage, read_write> outputs: array<f64>;
// Per case: the aerodynamic blocks of batch::gpu::aero (config, airfoil, section geometry,
// airwake) and the blade's loaded flags and node positions; a lane names its blocks by offset.
@group(0) @binding(9) var<storage, read> aero_data: array<f64>;
// x: the most stages one invocation runs (u32 max: the whole batch).
@group(0) @binding(10) var<uniform> pacing: vec4<u32>;

var<private> lane: u32;

const F64_MAX: f64 = 1.7976931348623157e308lf;
// Stands for +∞ (WGSL has no infinity literal); the host reads values ≥ BIG back as ∞.
const BIG: f64 = 1.0e300lf;

// Model (shared by all lanes): the hub, then frames, then the elements.
const MODEL_ROOT_SECTION: u32 = 24u;
const MODEL_TIP_FRAME: u32 = 33u;
const MODEL_TIP_POSITION: u32 = 42u;
const ELEMENT_RATE_MATRIX: u32 = 121u;
const ELEMENT_ACTUATION: u32 = 346u;
const ELEMENT_STEP: u32 = 352u;

// Lane constants.
const LANE_UNKNOWN: u32 = 0u; // hub block, then beam blocks (15 each)
const LANE_EQUATION: u32 = 30u;
const LANE_ROWS: u32 = 60u; // 1/equation
const LANE_ROOT_LOAD_SCALE: u32 = 90u;
const LANE_TOLERANCE: u32 = 92u;
const LANE_RESIDUAL_TOLERANCE: u32 = 93u;
const LANE_MAX_ITERATIONS: u32 = 94u;
const LANE_REUSE_JACOBIAN: u32 = 95u;
const LANE_ALPHA_M: u32 = 96u;
const LANE_ALPHA_F: u32 = 97u;
const LANE_GAMMA: u32 = 98u;
const LANE_STATE_AVERAGED: u32 = 99u;
const LANE_END_NODE_RULE: u32 = 100u;
// 1 with aerodynamics, then the offsets of the lane's blocks in aero_data.
const LANE_AERO: u32 = 101u;
const LANE_AERO_CONFIG: u32 = 102u;
const LANE_AERO_AIRFOIL: u32 = 103u;
const LANE_AERO_GEOMETRY: u32 = 104u;
const LANE_AERO_AIRWAKE: u32 = 105u;
const LANE_AERO_LOADED: u32 = 106u; // N flags
const LANE_AERO_NODES: u32 = 107u; // (N + 1) node positions

// Requests.
const REQUEST_ACTIVE: u32 = 0u;
const REQUEST_DT: u32 = 1u;
const REQUEST_TIME: u32 = 2u;
const REQUEST_ORIENTATION: u32 = 3u; // row-major
const REQUEST_SHIP_RATE: u32 = 12u;
const REQUEST_HUB_VELOCITY: u32 = 15u;
const REQUEST_GRAVITY: u32 = 18u;
const REQUEST_OMEGA: u32 = 21u;
const REQUEST_OMEGA_DOT: u32 = 22u;
const REQUEST_PSI: u32 = 23u;
const REQUEST_STOPS_ENGAGED: u32 = 24u;
const REQUEST_VOLTAGE: u32 = 25u;
const REQUEST_WEIGHTS: u32 = 27u;
// The ship at the previous level's time (the aerodynamics are explicit from it).
const REQUEST_PREV_TIME: u32 = 31u;
const REQUEST_PREV_ROTATION_SI: u32 = 32u; // row-major
const REQUEST_PREV_ATTITUDE: u32 = 41u;
const REQUEST_PREV_TRANSLATION: u32 = 44u; // C^SI·velocity

// Outputs.

const REFRESH_RATIO: f64 = 0.1lf;

fn lanes() -> u32 {
    return params.x;
}

fn elements() -> u32 {
    return params.y;
}

fn blocks_count() -> u32 {
    return params.y + 1u;
}

fn work_get(c: u32) -> f64 {
    return work[c * params.x + lane];
}

fn work_set(c: u32, v: f64) {
    work[c * params.x + lane] = v;
}

fn state_get(c: u32) -> f64 {
    return state[c * params.x + lane];
}

fn state_set(c: u32, v: f64) {
    state[c * params.x + lane] = v;
}

fn lane_const(c: u32) -> f64 {
    return lane_consts[c * params.x + lane];
}

fn request(j: u32, c: u32) -> f64 {
    return requests[(j * REQUEST_COMPONENTS + c) * params.x + lane];
}

fn output_set(j: u32, c: u32, v: f64) {
    outputs[(j * OUTPUT_COMPONENTS + c) * params.x + lane] = v;
}

// Where the lane stands in its batch (CONTROL_*), after the requests' outputs: the host reads it
// back with them, and writes it before the next batch (zero: the start of the first request).
fn control_get(c: u32) -> f64 {
    return outputs[(params.z * OUTPUT_COMPONENTS + c) * params.x + lane];
}

fn control_set(c: u32, v: f64) {
    outputs[(params.z * OUTPUT_COMPONENTS + c) * params.x + lane] = v;
}

// Work layout (rotor.rs `WorkLayout`): y, residual, increment, element histories, the three
// Jacobian bands, pivots.
fn work_residual() -> u32 {
    return blocks_count() * NODE_DOF;
}
fn work_delta() -> u32 {
    return 2u * blocks_count() * NODE_DOF;
}
fn work_history() -> u32 {
    return 3u * blocks_count() * NODE_DOF;
}
fn work_lower() -> u32 {
    return work_history() + 30u * elements();
}
fn work_diagonal() -> u32 {
    return work_lower() + blocks_count() * BLOCK_ENTRIES;
}
fn work_upper() -> u32 {
    return work_diagonal() + blocks_count() * BLOCK_ENTRIES;
}
fn work_pivots() -> u32 {
    return work_upper() + blocks_count() * BLOCK_ENTRIES;
}
// Recovered shape: per node its frame (column-major) and displacement.
fn work_shape() -> u32 {
    return work_pivots() + blocks_count() * NODE_DOF;
}
// Per element: the aerodynamic load (6), its slope (36, row-major) and reference [V; Ω] (6),
// the advanced aerodynamic state (17).
const WORK_AERO_STRIDE: u32 = 65u;
fn work_aero() -> u32 {
    return work_shape() + 12u * blocks_count();
}

// State layout: unknowns, per element [midpoint, difference, rate, spatial], the hub step
// [angle rates 2, link state 12, link rate 12, inertia part 2, rest 2], voltage and its rate,
// per element [aerodynamic state 17, aerodynamic force and moment per length 6], the root frame
// in ship axes (row-major) and the root position in ship axes.
fn state_elements() -> u32 {
    return blocks_count() * NODE_DOF;
}
fn state_hub() -> u32 {
    return state_elements() + 60u * elements();
}
fn state_voltage() -> u32 {
    return state_hub() + 30u;
}
const STATE_AERO_STRIDE: u32 = 23u;
fn state_aero() -> u32 {
    return state_voltage() + 2u;
}
fn state_root() -> u32 {
    return state_aero() + STATE_AERO_STRIDE * elements();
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
    (*e).length_m = model[b];
    for (var i = 0u; i < 36u; i++) {
        (*e).compliance[i] = model[b + 1u + i];
        (*e).inertia[i] = model[b + 37u + i];
        (*e).damping[i] = model[b + 73u + i];
    }
    (*e).curvature = model_vec3(b + 109u);
    (*e).frame_break = model_mat3(b + 112u);
}

fn load_rate_matrix(k: u32, a: ptr<function, ElementMatrix>) {
    let b = element_base(k) + ELEMENT_RATE_MATRIX;
    for (var i = 0u; i < NODE_DOF * NODE_DOF; i++) {
        (*a)[i] = model[b + i];
    }
}

// The actuation loads of element k at voltage v and rate v̇ (F_a = V·a, Eq. 9.3).
fn element_load(k: u32, v: f64, v_dot: f64) -> ElementLoad {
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
    return lane_const(LANE_AERO) != 0.0lf && aero_data[aero_u32(LANE_AERO_LOADED) + k] != 0.0lf;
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

// The 17 AeroState fields in order, from the state at `at`.
fn load_aero_state(at: u32) -> AeroState {
    var v: array<f64, 17>;
    for (var i = 0u; i < 17u; i++) {
        v[i] = state_get(at + i);
    }
    return AeroState(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11],
        v[12], v[13], v[14], v[15], v[16]);
}

fn aero_state_values(a: AeroState) -> array<f64, 17> {
    return array<f64, 17>(a.started, a.v_flow_prev, a.w_prev, a.x_lag, a.y_lag, a.w0_prev,
        a.pitch_rate_prev, a.alpha_prev, a.cn_prev, a.d_p, a.f_prev, a.d_f, a.cv_prev, a.cn_vortex,
        a.tau_v, a.le_separated, a.fully_separated);
}

// The loads of element k at the new level: the actuation at v, v̇ and the aerodynamic load of
// this step (`BladeLane::element_loads`; zero where the element carries none).
fn level_load(k: u32, v: f64, v_dot: f64) -> ElementLoad {
    var load = element_load(k, v, v_dot);
    let w = work_aero() + WORK_AERO_STRIDE * k;
    load.force_per_length = work_vec3(w);
    load.moment_per_length = work_vec3(w + 3u);
    return load;
}

// LoadSlope::increment at the midpoint values `mid` (element k's slope in the work).
fn slope_increment(k: u32, mid: ptr<function, NodeValues>) -> Vec6 {
    let w = work_aero() + WORK_AERO_STRIDE * k;
    var out: Vec6;
    for (var r = 0u; r < 6u; r++) {
        var sum = 0.0lf;
        for (var c = 0u; c < 6u; c++) {
            sum += work_get(w + 6u + 6u * r + c) * ((*mid)[VELOCITY + c] - work_get(w + 42u + c));
        }
        out[r] = sum;
    }
    return out;
}

// BladeLane::element_loads, the aerodynamic part, for a step of `dt` (request j) from the
// converged level in the state: per loaded element, the shape recovered at every node, the
// midpoint frame by half a Cayley step (Eq. C.3), the section in ship axes, the airwake and ship
// translation there at the previous time, the relative velocity in the section frame, then
// `section_loads` with the element's state and the 6×6 slope by forward differences in (V, Ω).
// Writes the loads, slopes, references and advanced states to work_aero().
fn element_loads(j: u32, dt: f64) {
    let n = elements();
    for (var e = 0u; e < n; e++) {
        let w = work_aero() + WORK_AERO_STRIDE * e;
        let s = state_aero() + STATE_AERO_STRIDE * e;
        for (var i = 0u; i < 48u; i++) {
            work_set(w + i, 0.0lf);
        }
        for (var i = 0u; i < 17u; i++) {
            work_set(w + 48u + i, state_get(s + i));
        }
    }
    if lane_const(LANE_AERO) == 0.0lf {
        return;
    }
    let v_prev = state_get(state_voltage());
    let v_dot_prev = state_get(state_voltage() + 1u);
    recover_shape(model_mat3(MODEL_ROOT_SECTION), lane_const(LANE_END_NODE_RULE) != 0.0lf, v_prev,
        v_dot_prev);
    let to_ship = state_mat3(state_root());
    let root_in_ship = state_vec3(state_root() + 9u);
    var rotation_si: Mat3;
    for (var r = 0u; r < 3u; r++) {
        for (var c = 0u; c < 3u; c++) {
            rotation_si[c][r] = request(j, REQUEST_PREV_ROTATION_SI + 3u * r + c);
        }
    }
    let attitude = Vec3(request(j, REQUEST_PREV_ATTITUDE), request(j, REQUEST_PREV_ATTITUDE + 1u),
        request(j, REQUEST_PREV_ATTITUDE + 2u));
    let translation = Vec3(request(j, REQUEST_PREV_TRANSLATION),
        request(j, REQUEST_PREV_TRANSLATION + 1u), request(j, REQUEST_PREV_TRANSLATION + 2u));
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
        let sm = state_elements() + 60u * e;
        for (var i = 0u; i < NODE_DOF; i++) {
            mid[i] = state_get(sm + i);
        }
        var load = element_load(e, v_prev, v_dot_prev);
        let strain = section_strains(&el, &mid, &load);
        let big_k = el.curvature + vec6_tail(strain);
        let frame_m = shape_frame(e) * transpose(cayley(skew(big_k) * (0.5lf * el.length_m)));
        let node_left = Vec3(aero_data[nodes + 3u * e], aero_data[nodes + 3u * e + 1u],
            aero_data[nodes + 3u * e + 2u]);
        let node_right = Vec3(aero_data[nodes + 3u * e + 3u], aero_data[nodes + 3u * e + 4u],
            aero_data[nodes + 3u * e + 5u]);
        let position = 0.5lf * (node_left + shape_displacement(e) + node_right
            + shape_displacement(e + 1u));
        let point_s = root_in_ship + to_ship * position;
        let air_s = airwake_velocity(aero_u32(LANE_AERO_AIRWAKE), t_prev, point_s, rotation_si,
            attitude) + translation;
        let to_b = transpose(to_ship * frame_m);
        let v_rel = Vec3(mid[VELOCITY], mid[VELOCITY + 1u], mid[VELOCITY + 2u]) - to_b * air_s;
        let omega = Vec3(mid[ANGULAR_VELOCITY], mid[ANGULAR_VELOCITY + 1u], mid[ANGULAR_VELOCITY + 2u]);
        let before = load_aero_state(state_aero() + STATE_AERO_STRIDE * e);
        var base: Vec6;
        // One call site of section_loads: pass 0 the load (advancing the state), pass c + 1 the
        // slope's column c from a copy of the state before.
        for (var p = 0u; p < 7u; p++) {
            var v = v_rel;
            var om = omega;
            var h = 0.0lf;
            if p > 0u {
                let c = p - 1u;
                let x = select(omega, v_rel, c < 3u);
                h = 1e-6lf * (1.0lf + sqrt(x.x * x.x + x.y * x.y + x.z * x.z));
                if c < 3u {
                    v[c] += h;
                } else {
                    om[c - 3u] += h;
                }
            }
            var state = before;
            let l = section_loads(config, airfoil, geometry, v, om, &state, dt);
            let fm = array<f64, 6>(l.force_per_length_n_m.x, l.force_per_length_n_m.y,
                l.force_per_length_n_m.z, l.moment_per_length_nm_m.x, l.moment_per_length_nm_m.y,
                l.moment_per_length_nm_m.z);
            if p == 0u {
                base = fm;
                let advanced = aero_state_values(state);
                for (var i = 0u; i < 17u; i++) {
                    work_set(w + 48u + i, advanced[i]);
                }
            } else {
                for (var r = 0u; r < 6u; r++) {
                    work_set(w + 6u + 6u * r + (p - 1u), (fm[r] - base[r]) / h);
                }
            }
        }
        for (var i = 0u; i < 6u; i++) {
            work_set(w + i, base[i]);
            work_set(w + 42u + i, mid[VELOCITY + i]);
        }
    }
}

struct HubModel {
    geometry: HubGeometry,
    flap_link: RigidLink,
    lag_link: RigidLink,
    flap_damper_nms: f64,
    lag_damper_nms: f64,
    flap_free: bool,
    lag_free: bool,
    has_stops: bool,
    stop_law: StopLaw,
    flap_stops: StopPair,
    lag_stops: StopPair,
}

fn load_hub_model() -> HubModel {
    return HubModel(
        HubGeometry(model[0], model[1], model[2], model[3]),
        RigidLink(model[4], model[5], model[6]),
        RigidLink(model[7], model[8], model[9]),
        model[10], model[11],
        model[12] != 0.0lf, model[13] != 0.0lf, model[14] != 0.0lf,
        StopLaw(model[15], model[16], model[17], model[22]),
        StopPair(model[18], model[19]),
        StopPair(model[20], model[21]),
    );
}

struct HubState {
    omega_rad_s: f64,
    omega_dot_rad_s2: f64,
    psi_rad: f64,
}

struct HubInputs {
    time_s: f64,
    ship: ShipFrame,
    gravity: Vec3,
    hub: HubState,
    stops_engaged: f64,
}

struct HubHistory {
    angle_rate_offset: vec2<f64>,
    link_rate_offset: LinkState,
    kinematic_offset: vec2<f64>,
    dynamic_offset: vec2<f64>,
}

struct RootValues {
    velocity: Vec3,
    angular_velocity: Vec3,
    gravity: Vec3,
}

struct HubEvaluation {
    kinematics: LinkKinematics,
    link_state: LinkState,
    link_rate: LinkState,
    loads: LinkLoads,
    inertia_part: vec2<f64>,
    rest: vec2<f64>,
    flap_stop: StopContact,
    lag_stop: StopContact,
    root: RootValues,
}

// Hub block entries.
const FLAP_ANGLE: u32 = 0u;
const LAG_ANGLE: u32 = 1u;
const FLAP_RATE: u32 = 2u;
const LAG_RATE: u32 = 3u;

fn hinge_state(block: ptr<function, NodeValues>, hub: HubState) -> HingeState {
    return HingeState(hub.psi_rad, hub.omega_rad_s, (*block)[FLAP_ANGLE], (*block)[FLAP_RATE],
        (*block)[LAG_ANGLE], (*block)[LAG_RATE]);
}

// evaluate_hub; the Rust's `blade` enters only through its root section frame `section`.
fn evaluate_hub(
    hub: ptr<function, HubModel>,
    section: Mat3,
    inputs: ptr<function, HubInputs>,
    history: ptr<function, HubHistory>,
    rate_gain: f64,
    block: ptr<function, NodeValues>,
    root_force: Vec3,
    root_moment: Vec3,
    out: ptr<function, HubEvaluation>,
) {
    var q = hinge_state(block, (*inputs).hub);
    var geometry = (*hub).geometry;
    var ship = (*inputs).ship;
    var k = link_kinematics(&geometry, &ship, &q);
    var x: LinkState;
    link_state(&k, &x);
    var rate: LinkState;
    for (var i = 0u; i < 12u; i++) {
        rate[i] = rate_gain * x[i] + (*history).link_rate_offset[i];
    }
    let to_lag_link = k.root_frame * section;
    let to_flap_link = transpose(ship.orientation * k.hub_frame * k.flap_frame);
    let gravity_flap_link = to_flap_link * (*inputs).gravity;
    var loads = LinkLoads(to_lag_link * root_force, to_lag_link * root_moment, gravity_flap_link,
        transpose(k.lag_frame) * gravity_flap_link);
    var inertia_part: vec2<f64>;
    var rest: vec2<f64>;
    hinge_generalized_forces(&k, (*hub).flap_link, (*hub).lag_link, &rate, &loads, &inertia_part, &rest);
    var flap_stop = StopContact(0.0lf, 0.0lf);
    var lag_stop = StopContact(0.0lf, 0.0lf);
    if (*hub).has_stops {
        flap_stop = stop_contact((*hub).stop_law, (*hub).flap_stops, q.flap_hinge_angle_rad,
            q.flap_hinge_rate_rad_s, (*inputs).stops_engaged);
        lag_stop = stop_contact((*hub).stop_law, (*hub).lag_stops, q.lag_hinge_angle_rad,
            q.lag_hinge_rate_rad_s, (*inputs).stops_engaged);
    }
    rest[0] += (*hub).flap_damper_nms * q.flap_hinge_rate_rad_s - flap_stop.moment_nm;
    rest[1] += (*hub).lag_damper_nms * q.lag_hinge_rate_rad_s - lag_stop.moment_nm;
    let to_section = transpose(section);
    let root = RootValues(to_section * k.root_velocity, to_section * k.root_angular_velocity,
        to_section * root_gravity(&k, &ship, (*inputs).gravity));
    *out = HubEvaluation(k, x, rate, loads, inertia_part, rest, flap_stop, lag_stop, root);
}

// The 15 hub rows; a locked hinge's rows hold its angle and rate at zero.
fn hub_residual(
    hub: ptr<function, HubModel>,
    weights: ptr<function, StepWeights>,
    history: ptr<function, HubHistory>,
    block: ptr<function, NodeValues>,
    eval: ptr<function, HubEvaluation>,
    out: ptr<function, NodeValues>,
) {
    let spatial = (*weights).spatial - (*weights).state_average;
    let free = vec2<bool>((*hub).flap_free, (*hub).lag_free);
    for (var j = 0u; j < 2u; j++) {
        let angle = j;
        let rate = j + 2u;
        if free[j] {
            let angle_rate = (*weights).rate_gain * (*block)[angle] + (*history).angle_rate_offset[j];
            (*out)[angle] = (*weights).rate * angle_rate + (*history).kinematic_offset[j] - spatial * (*block)[rate];
            (*out)[rate] = (*weights).rate * (*eval).inertia_part[j] + spatial * (*eval).rest[j]
                + (*history).dynamic_offset[j];
        } else {
            (*out)[angle] = (*block)[angle];
            (*out)[rate] = (*block)[rate];
        }
    }
    (*out)[4] = (*block)[4];
    (*out)[5] = (*block)[5];
    set_part(out, VELOCITY, part(block, VELOCITY) - (*eval).root.velocity);
    set_part(out, ANGULAR_VELOCITY, part(block, ANGULAR_VELOCITY) - (*eval).root.angular_velocity);
    set_part(out, GRAVITY, part(block, GRAVITY) - (*eval).root.gravity);
}

// Everything one time level of one lane holds fixed over its Newton iterations.
struct RotorLevel {
    hub: HubModel,
    section: Mat3,
    inputs: HubInputs,
    history: HubHistory,
    weights: StepWeights,
    voltage: f64,
    voltage_rate: f64,
    // The loads where the spatial operator is evaluated: (1 − w)·old + w·new (w = 1 for the
    // Z-averaged scheme).
    voltage_prev: f64,
    voltage_rate_prev: f64,
    blend: f64,
    state_averaged: bool,
}

// RotorSystem::hub_rows: the hub rows at `block` with the blade root load of `root`.
fn hub_rows(level: ptr<function, RotorLevel>, block: ptr<function, NodeValues>, root: ptr<function, NodeValues>, out: ptr<function, NodeValues>) {
    var hub = (*level).hub;
    var inputs = (*level).inputs;
    var history = (*level).history;
    var weights = (*level).weights;
    var eval: HubEvaluation;
    evaluate_hub(&hub, (*level).section, &inputs, &history, weights.rate_gain, block,
        part(root, FORCE), part(root, MOMENT), &eval);
    hub_residual(&hub, &weights, &history, block, &eval, out);
}

fn load_work_node(at: u32, out: ptr<function, NodeValues>) {
    for (var i = 0u; i < NODE_DOF; i++) {
        (*out)[i] = work_get(at + i);
    }
}

// node_values of the beam (node k) in the hub-bordered numbering: F, M from block k + 1 (zero
// at the tip), V, Ω, g from block k (block 0 is the hub's, holding the root values).
fn node_values(k: u32, out: ptr<function, NodeValues>) {
    for (var i = 0u; i < VELOCITY; i++) {
        (*out)[i] = select(0.0lf, work_get((k + 1u) * NODE_DOF + i), k < elements());
    }
    for (var i = VELOCITY; i < NODE_DOF; i++) {
        (*out)[i] = work_get(k * NODE_DOF + i);
    }
}

fn blended_load(level: ptr<function, RotorLevel>, k: u32) -> ElementLoad {
    let new_load = level_load(k, (*level).voltage, (*level).voltage_rate);
    if !(*level).state_averaged {
        return new_load;
    }
    var old = element_load(k, (*level).voltage_prev, (*level).voltage_rate_prev);
    let a = state_aero() + STATE_AERO_STRIDE * k + 17u;
    old.force_per_length = state_vec3(a);
    old.moment_per_length = state_vec3(a + 3u);
    let w = (*level).blend;
    var out: ElementLoad;
    out.force_per_length = old.force_per_length * (1.0lf - w) + new_load.force_per_length * w;
    out.moment_per_length = old.moment_per_length * (1.0lf - w) + new_load.moment_per_length * w;
    for (var i = 0u; i < 6u; i++) {
        out.actuation[i] = old.actuation[i] * (1.0lf - w) + new_load.actuation[i] * w;
        out.actuation_rate[i] = old.actuation_rate[i] * (1.0lf - w) + new_load.actuation_rate[i] * w;
    }
    return out;
}

fn load_history(k: u32, out: ptr<function, ElementHistory>) {
    let h = work_history() + 30u * k;
    let s = state_elements() + 60u * k;
    for (var i = 0u; i < NODE_DOF; i++) {
        (*out).rate_offset[i] = work_get(h + i);
        (*out).residual_offset[i] = work_get(h + NODE_DOF + i);
        (*out).midpoint_prev[i] = state_get(s + i);
        (*out).difference_prev[i] = state_get(s + NODE_DOF + i);
    }
}

fn jacobian_set(band: u32, block: u32, row: u32, col: u32, v: f64) {
    work_set(band + block * BLOCK_ENTRIES + col * BLOCK + row, v);
}

// RotorSystem::assemble: the residual into work_residual(), and with `jacobian` the three bands.
fn assemble(level: ptr<function, RotorLevel>, jacobian: bool) {
    let n = elements();
    var weights = (*level).weights;
    var left: NodeValues;
    node_values(0u, &left);
    for (var k = 0u; k < n; k++) {
        var right: NodeValues;
        node_values(k + 1u, &right);
        var e: ElementConstants;
        load_element(k, &e);
        var a: ElementMatrix;
        load_rate_matrix(k, &a);
        var load = level_load(k, (*level).voltage, (*level).voltage_rate);
        var load_eval = blended_load(level, k);
        var history: ElementHistory;
        load_history(k, &history);
        var r: NodeValues;
        element_residual(&e, &a, &left, &right, &load, &load_eval, &weights, &history, &r);
        // The aerodynamic load's slope enters the force and moment rows as −Δ·w·[f; m] (Eq.
        // 4.4's Z) with the weight of the new level (BeamSystem::assemble_blocks).
        let loaded = aero_loaded(k);
        let load_weight = e.length_m * weights.spatial * (1.0lf - weights.state_average);
        if loaded {
            var mid: NodeValues;
            var diff: NodeValues;
            element_midpoint(&e, &left, &right, &mid, &diff);
            let extra = slope_increment(k, &mid);
            for (var i = 0u; i < 6u; i++) {
                r[i] -= extra[i] * load_weight;
            }
        }
        let b = k + 1u;
        for (var i = 0u; i < NODE_DOF; i++) {
            work_set(work_residual() + b * NODE_DOF + i, r[i]);
        }
        if jacobian {
            var d_left: ElementMatrix;
            var d_right: ElementMatrix;
            element_jacobian(&e, &a, &left, &right, &load, &load_eval, &weights, &history, &d_left, &d_right);
            if loaded {
                // The right node enters the midpoint through C^k.
                let wa = work_aero() + WORK_AERO_STRIDE * k + 6u;
                for (var row = 0u; row < 6u; row++) {
                    var half: Vec6;
                    for (var c = 0u; c < 6u; c++) {
                        half[c] = work_get(wa + 6u * row + c) * (0.5lf * load_weight);
                        d_left[NODE_DOF * row + VELOCITY + c] -= half[c];
                    }
                    for (var c = 0u; c < 6u; c++) {
                        let at = c - c % 3u;
                        let j = c % 3u;
                        var rotated = 0.0lf;
                        for (var m = 0u; m < 3u; m++) {
                            rotated += half[at + m] * e.frame_break[j][m];
                        }
                        d_right[NODE_DOF * row + VELOCITY + c] -= rotated;
                    }
                }
            }
            for (var row = 0u; row < NODE_DOF; row++) {
                for (var col = 0u; col < NODE_DOF; col++) {
                    let dl = d_left[NODE_DOF * row + col];
                    let dr = d_right[NODE_DOF * row + col];
                    if col < VELOCITY {
                        jacobian_set(work_diagonal(), b, row, col, dl);
                        if k + 1u < n {
                            jacobian_set(work_upper(), b, row, col, dr);
                        }
                    } else {
                        jacobian_set(work_diagonal(), b, row, col, dr);
                        jacobian_set(work_lower(), b, row, col, dl);
                    }
                }
            }
        }
        left = right;
    }
    var y0: NodeValues;
    load_work_node(0u, &y0);
    var y1: NodeValues;
    load_work_node(NODE_DOF, &y1);
    var r0: NodeValues;
    hub_rows(level, &y0, &y1, &r0);
    for (var i = 0u; i < NODE_DOF; i++) {
        work_set(work_residual() + i, r0[i]);
    }
    if !jacobian {
        return;
    }
    // The hub rows by central differences over the hinge columns and the root load; the
    // constraint and padding rows are the identity on their own unknowns.
    for (var c = 0u; c < NODE_DOF; c++) {
        for (var row = 0u; row < NODE_DOF; row++) {
            jacobian_set(work_diagonal(), 0u, row, c, 0.0lf);
            jacobian_set(work_upper(), 0u, row, c, 0.0lf);
        }
    }
    // One call site of hub_rows (Mesa inlines every call): evaluation 2c + 1 is column c's
    // plus side, 2c + 2 its minus side; columns 0..4 are the hinge unknowns of block 0 (diagonal
    // block), 4..10 the root load F, M of block 1 (upper block).
    var r_plus: NodeValues;
    for (var e = 0u; e < 20u; e++) {
        let column = e / 2u;
        let on_root = column >= 4u;
        let c = select(column, column - 4u, on_root);
        var scale = lane_const(LANE_UNKNOWN + c);
        if on_root {
            scale = select(lane_const(LANE_ROOT_LOAD_SCALE + 1u), lane_const(LANE_ROOT_LOAD_SCALE), c < MOMENT);
        }
        var hub_block = y0;
        var root_block = y1;
        let h = 1e-6lf * (abs(select(y0[c], y1[c], on_root)) + scale);
        let step = select(-h, h, e % 2u == 0u);
        if on_root {
            root_block[c] += step;
        } else {
            hub_block[c] += step;
        }
        var r: NodeValues;
        hub_rows(level, &hub_block, &root_block, &r);
        if e % 2u == 0u {
            r_plus = r;
        } else {
            let band = select(work_diagonal(), work_upper(), on_root);
            for (var row = 0u; row < NODE_DOF; row++) {
                jacobian_set(band, 0u, row, c, (r_plus[row] - r[row]) / (2.0lf * h));
            }
        }
    }
    for (var c = 4u; c < NODE_DOF; c++) {
        jacobian_set(work_diagonal(), 0u, c, c, 1.0lf);
    }
}

// Scale entry of block k: the hub's (block 0) or the beam's.
fn scale_of(which: u32, k: u32, i: u32) -> f64 {
    return lane_const(which + select(NODE_DOF, 0u, k == 0u) + i);
}

// scaled_norm of the residual with the equation scales (NaN counts as ∞).
fn residual_norm() -> f64 {
    var m = 0.0lf;
    for (var k = 0u; k < blocks_count(); k++) {
        for (var i = 0u; i < NODE_DOF; i++) {
            let x = abs(work_get(work_residual() + k * NODE_DOF + i) / scale_of(LANE_EQUATION, k, i));
            if !(x <= F64_MAX) {
                m = BIG;
            } else {
                m = min(max(m, x), BIG);
            }
        }
    }
    return m;
}

// BlockTridiagonal::scale with R = 1/equation, C = unknown.
fn scale_jacobian() {
    let nb = blocks_count();
    for (var k = 0u; k < nb; k++) {
        for (var c = 0u; c < NODE_DOF; c++) {
            for (var r = 0u; r < NODE_DOF; r++) {
                let row = scale_of(LANE_ROWS, k, r);
                let at = k * BLOCK_ENTRIES + c * BLOCK + r;
                work_set(work_diagonal() + at, work_get(work_diagonal() + at) * (row * scale_of(LANE_UNKNOWN, k, c)));
                if k > 0u {
                    work_set(work_lower() + at, work_get(work_lower() + at) * (row * scale_of(LANE_UNKNOWN, k - 1u, c)));
                }
                if k + 1u < nb {
                    work_set(work_upper() + at, work_get(work_upper() + at) * (row * scale_of(LANE_UNKNOWN, k + 1u, c)));
                }
            }
        }
    }
}

struct NewtonOutcome {
    converged: bool,
    iterations: u32,
    residual: f64,
    increment: f64,
}

fn newton_met(o: NewtonOutcome) -> bool {
    return o.increment <= lane_const(LANE_TOLERANCE) && o.residual <= lane_const(LANE_RESIDUAL_TOLERANCE);
}

// newton::solve between two assemblies. `phase` 0 is an iteration's first assembly, 1 the
// Jacobian the iteration then needs, 2 the final residual.
struct NewtonProgress {
    outcome: NewtonOutcome,
    factored: bool,
    previous_increment: f64,
    it: u32,
    phase: u32,
    stale: bool,
    assembled: bool,
}

fn newton_start() -> NewtonProgress {
    let max_iterations = u32(lane_const(LANE_MAX_ITERATIONS));
    return NewtonProgress(NewtonOutcome(false, 0u, BIG, BIG), false, BIG, 1u,
        select(0u, 2u, max_iterations < 1u), false, false);
}

// One pass of newton::solve on the lane's work memory: one assembly and what follows it up to
// the next (the factorization, the solve and the update). True when the solve has ended, with
// its outcome in `p`. Written around one call of `assemble` (Mesa inlines every call, and the
// assembly is most of the kernel).
fn newton_pass(level: ptr<function, RotorLevel>, p: ptr<function, NewtonProgress>) -> bool {
    let nb = blocks_count();
    let max_iterations = u32(lane_const(LANE_MAX_ITERATIONS));
    let reuse = lane_const(LANE_REUSE_JACOBIAN) != 0.0lf;
    let tolerance = lane_const(LANE_TOLERANCE);
    if (*p).phase == 0u {
        (*p).stale = !(*p).factored || !reuse
            || ((*p).previous_increment < BIG
                && (*p).outcome.increment > REFRESH_RATIO * (*p).previous_increment);
        (*p).assembled = (*p).stale && (*p).outcome.increment > tolerance;
    }
    assemble(level, (*p).phase == 1u || ((*p).phase == 0u && (*p).assembled));
    if (*p).phase == 2u {
        (*p).outcome.residual = residual_norm();
        (*p).outcome.converged = newton_met((*p).outcome);
        return true;
    }
    if (*p).phase == 0u {
        (*p).outcome.residual = residual_norm();
        if !((*p).outcome.residual < BIG) {
            return true;
        }
        if newton_met((*p).outcome) {
            (*p).outcome.converged = true;
            return true;
        }
        (*p).outcome.iterations = (*p).it;
        if (*p).stale && !(*p).assembled {
            (*p).phase = 1u;
            (*p).assembled = true;
            return false;
        }
    }
    (*p).phase = 0u;
    if (*p).stale {
        scale_jacobian();
        if !block_factor(work_lower(), work_diagonal(), work_upper(), work_pivots(), nb) {
            (*p).outcome.increment = BIG;
            return true;
        }
        (*p).factored = true;
    }
    for (var k = 0u; k < nb; k++) {
        for (var i = 0u; i < NODE_DOF; i++) {
            work_set(work_delta() + k * NODE_DOF + i,
                -(work_get(work_residual() + k * NODE_DOF + i) * scale_of(LANE_ROWS, k, i)));
        }
    }
    block_solve_factored(work_lower(), work_diagonal(), work_upper(), work_pivots(), nb, work_delta());
    (*p).previous_increment = select((*p).outcome.increment, BIG, (*p).assembled);
    var increment = 0.0lf;
    for (var k = 0u; k < nb; k++) {
        for (var i = 0u; i < NODE_DOF; i++) {
            let d = work_get(work_delta() + k * NODE_DOF + i);
            if !(abs(d) <= F64_MAX) {
                increment = BIG;
            } else {
                increment = min(max(increment, abs(d)), BIG);
            }
            work_set(k * NODE_DOF + i, work_get(k * NODE_DOF + i) + d * scale_of(LANE_UNKNOWN, k, i));
        }
    }
    (*p).outcome.increment = increment;
    if !(increment < BIG) {
        return true;
    }
    (*p).it += 1u;
    if (*p).it > max_iterations {
        (*p).phase = 2u;
    }
    return false;
}

// Control components (control_get).
const CONTROL_PROGRESS: u32 = 2u; // 10 values, NewtonProgress's fields in order

const STAGE_START: u32 = 0u;
const STAGE_NEWTON: u32 = 1u;
const STAGE_END: u32 = 2u;
// Nothing left in this batch: the requests are done, or one failed.

fn flag(b: bool) -> f64 {
    return select(0.0lf, 1.0lf, b);
}

fn save_progress(p: NewtonProgress) {
    var v = array<f64, 10>(flag(p.outcome.converged), f64(p.outcome.iterations), p.outcome.residual,
        p.outcome.increment, flag(p.factored), p.previous_increment, f64(p.it), f64(p.phase),
        flag(p.stale), flag(p.assembled));
    for (var i = 0u; i < 10u; i++) {
        control_set(CONTROL_PROGRESS + i, v[i]);
    }
}

fn load_progress() -> NewtonProgress {
    var v: array<f64, 10>;
    for (var i = 0u; i < 10u; i++) {
        v[i] = control_get(CONTROL_PROGRESS + i);
    }
    return NewtonProgress(NewtonOutcome(v[0] != 0.0lf, u32(v[1]), v[2], v[3]), v[4] != 0.0lf, v[5],
        u32(v[6]), u32(v[7]), v[8] != 0.0lf, v[9] != 0.0lf);
}

// The Cayley map (I + W/2)⁻¹(I − W/2) of a skew W, in closed form:
// ((1 − |a|²)·I − 2·a~ + 2·a·aᵀ)/(1 + |a|²) with a~ = W/2.
fn cayley(w: Mat3) -> Mat3 {
    let a = 0.5lf * Vec3(w[1][2], w[2][0], w[0][1]);
    let aa = dot(a, a);
    let identity = Mat3(Vec3(1.0lf, 0.0lf, 0.0lf), Vec3(0.0lf, 1.0lf, 0.0lf), Vec3(0.0lf, 0.0lf, 1.0lf));
    let outer = Mat3(a * a.x, a * a.y, a * a.z);
    return (1.0lf / (1.0lf + aa)) * ((1.0lf - aa) * identity - 2.0lf * skew(a) + 2.0lf * outer);
}

// recover_shape (Eq. C.2–C.8): every node's deformed frame and displacement into work_shape(),
// from the element midpoints in the state and the loads at voltage v.
fn recover_shape(root_frame: Mat3, end_node_rule: bool, v: f64, v_dot: f64) {
    var frame = root_frame;
    var u = Vec3(0.0lf, 0.0lf, 0.0lf);
    shape_set(0u, frame, u);
    for (var k = 0u; k < elements(); k++) {
        var e: ElementConstants;
        load_element(k, &e);
        if k > 0u {
            frame = frame * model_mat3(element_base(k - 1u) + 112u);
        }
        var mid: NodeValues;
        let s = state_elements() + 60u * k;
        for (var i = 0u; i < NODE_DOF; i++) {
            mid[i] = state_get(s + i);
        }
        var load = element_load(k, v, v_dot);
        let strain = section_strains(&e, &mid, &load);
        let gamma = vec6_head(strain);
        let big_k = e.curvature + vec6_tail(strain);
        let step = transpose(cayley(skew(big_k) * e.length_m));
        var carrying = frame * step;
        if !end_node_rule {
            carrying = frame * transpose(cayley(skew(big_k) * (0.5lf * e.length_m)));
        }
        let r0_step = model_vec3(element_base(k) + ELEMENT_STEP);
        u += carrying * (E1 + gamma) * e.length_m - r0_step;
        frame = frame * step;
        shape_set(k + 1u, frame, u);
    }
}

fn shape_set(node: u32, frame: Mat3, u: Vec3) {
    let at = work_shape() + 12u * node;
    for (var c = 0u; c < 3u; c++) {
        for (var r = 0u; r < 3u; r++) {
            work_set(at + 3u * c + r, frame[c][r]);
        }
        work_set(at + 9u + c, u[c]);
    }
}

fn shape_frame(node: u32) -> Mat3 {
    let at = work_shape() + 12u * node;
    return Mat3(work_vec3(at), work_vec3(at + 3u), work_vec3(at + 6u));
}

fn shape_displacement(node: u32) -> Vec3 {
    return work_vec3(work_shape() + 12u * node + 9u);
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
    level.blend = 1.0lf - alpha_f;
    level.state_averaged = lane_const(LANE_STATE_AVERAGED) != 0.0lf;
    // hub_history.
    let hs = state_hub();
    let carry = dt * (1.0lf - gamma);
    let gain = 1.0lf / (gamma * dt);
    for (var q = 0u; q < 2u; q++) {
        let angle_rate = state_get(hs + q);
        level.history.angle_rate_offset[q] = -(state_get(q) + carry * angle_rate) * gain;
        level.history.kinematic_offset[q] = alpha_m * angle_rate - alpha_f * state_get(2u + q);
        level.history.dynamic_offset[q] = alpha_m * state_get(hs + 26u + q) + alpha_f * state_get(hs + 28u + q);
    }
    for (var i = 0u; i < 12u; i++) {
        level.history.link_rate_offset[i] = -(state_get(hs + 2u + i) + carry * state_get(hs + 14u + i)) * gain;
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
    let state_averaged = lane_const(LANE_STATE_AVERAGED) != 0.0lf;
    // GenAlpha::history of every element.
    let carry = dt * (1.0lf - gamma);
    for (var k = 0u; k < n; k++) {
        let s = state_elements() + 60u * k;
        var a: ElementMatrix;
        load_rate_matrix(k, &a);
        let weight = alpha_m * model[element_base(k)];
        let h = work_history() + 30u * k;
        for (var r = 0u; r < NODE_DOF; r++) {
            var a_rate = 0.0lf;
            for (var c = 0u; c < NODE_DOF; c++) {
                a_rate += a[NODE_DOF * r + c] * state_get(s + 30u + c);
            }
            var offset = weight * a_rate;
            if !state_averaged {
                offset += alpha_f * state_get(s + 45u + r);
            }
            work_set(h + NODE_DOF + r, select(offset, 0.0lf, r >= ROW_GRAVITY));
            work_set(h + r, -(state_get(s + r) + carry * state_get(s + 30u + r)) / (gamma * dt));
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
    let carry = dt * (1.0lf - gamma);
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
        for (var i = 0u; i < 17u; i++) {
            state_set(sa + i, work_get(wa + 48u + i));
        }
        for (var i = 0u; i < 3u; i++) {
            state_set(sa + 17u + i, load.force_per_length[i]);
            state_set(sa + 20u + i, load.moment_per_length[i]);
        }
        var spatial: NodeValues;
        element_spatial_residual(&e, &mid, &diff, &load, &spatial);
        let s = state_elements() + 60u * k;
        for (var i = 0u; i < NODE_DOF; i++) {
            let rate = (mid[i] - state_get(s + i) - carry * state_get(s + 30u + i)) / (gamma * dt);
            state_set(s + i, mid[i]);
            state_set(s + NODE_DOF + i, diff[i]);
            state_set(s + 30u + i, rate);
            state_set(s + 45u + i, spatial[i]);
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
        state_set(hs + q, level.weights.rate_gain * y0[q] + level.history.angle_rate_offset[q]);
        state_set(hs + 26u + q, eval.inertia_part[q]);
        state_set(hs + 28u + q, eval.rest[q]);
    }
    for (var i = 0u; i < 12u; i++) {
        state_set(hs + 2u + i, eval.link_state[i]);
        state_set(hs + 14u + i, eval.link_rate[i]);
    }
    state_set(state_voltage(), level.voltage);
    state_set(state_voltage() + 1u, level.voltage_rate);
    for (var c = 0u; c < nb * NODE_DOF; c++) {
        state_set(c, work_get(c));
    }

    // The sample (BladeLane::sample, less what the host adds: time, hub speed and azimuth,
    // degrees, the twist's atan2 and the voltage).
    recover_shape(level.section, lane_const(LANE_END_NODE_RULE) != 0.0lf, level.voltage,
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
            state_set(state_root() + 3u * r + c, to_ship[c][r]);
        }
        state_set(state_root() + 9u + r, root_position[r]);
    }
    let total = root_position + to_ship * model_vec3(MODEL_TIP_POSITION) + elastic;
    var link_rate = eval.link_rate;
    var loads = eval.loads;
    let reaction = flap_hinge_reaction(&k, hub.flap_link, hub.lag_link, &link_rate, &loads);
    let c_bb = transpose(tip_frame) * model_mat3(MODEL_TIP_FRAME);
    var sample = array<f64, 14>(total.z, elastic.z, y0[FLAP_ANGLE], y0[LAG_ANGLE], reaction.z,
        y1[0], y1[1], y1[2], y1[3], y1[4], y1[5], c_bb[2][1], c_bb[2][2],
        max(eval.flap_stop.penetration_m, eval.lag_stop.penetration_m));
    for (var i = 0u; i < 14u; i++) {
        output_set(j, OUTPUT_SAMPLE + i, sample[i]);
    }
}

// Newton's outcome for request j (the host halves the step or fails the lane when it did not
// converge).
fn output_outcome(j: u32, o: NewtonOutcome) {
    output_set(j, 0u, f64(o.iterations));
    output_set(j, 1u, o.residual);
    output_set(j, 2u, o.increment);
    output_set(j, 3u, flag(o.converged));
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
            if j >= params.z || request(j, REQUEST_ACTIVE) == 0.0lf {
                stage = STAGE_IDLE;
                break;
            }
            output_set(j, OUTPUT_SENTINEL, f64(params.w));
        }
        if level_of != j {
            level = load_level(j);
            level_of = j;
        }
        if stage == STAGE_START {
            start_step(j);
            progress = newton_start();
            stage = STAGE_NEWTON;
        } else if stage == STAGE_NEWTON {
            if newton_pass(&level, &progress) {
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
        var sentinel = 0.0lf;
        for (var i = 0u; i < params.w; i++) {
            sentinel += 1.0lf;
        }
        if sentinel != f64(params.w) {
            output_set(at, OUTPUT_SENTINEL, sentinel);
            stage = STAGE_IDLE;
            break;
        }
        if stage == STAGE_IDLE {
            break;
        }
    }
    control_set(CONTROL_STAGE, f64(stage));
    control_set(CONTROL_REQUEST, f64(j));
    save_progress(progress);
}
