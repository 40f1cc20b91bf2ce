// Twins of src/solver/rotor_system.rs: the hub's model as the kernel loads it, `hinge_state`,
// `evaluate_hub`, `hub_residual` and the hub's rows, and `RotorSystem::assemble` of the
// hub-bordered beam (residual and the Jacobian's three bands in the lane's work). Part of the
// rotor kernel: it reads the buffers through rotor.wgsl's accessors.

struct HubModel {
    geometry: HubGeometry,
    flap_link: RigidLink,
    lag_link: RigidLink,
    flap_damper_nms: real,
    lag_damper_nms: real,
    flap_free: bool,
    lag_free: bool,
    has_stops: bool,
    stop_law: StopLaw,
    flap_stops: StopPair,
    lag_stops: StopPair,
}

fn model_link(at: u32) -> RigidLink {
    return RigidLink(model[at], model[at + 1u], model[at + 2u]);
}

fn model_stop_pair(at: u32) -> StopPair {
    return StopPair(model[at], model[at + 1u]);
}

fn load_hub_model() -> HubModel {
    let g = MODEL_HUB_GEOMETRY;
    let law = MODEL_STOP_LAW;
    return HubModel(
        HubGeometry(model[g], model[g + 1u], model[g + 2u], model[g + 3u]),
        model_link(MODEL_FLAP_LINK),
        model_link(MODEL_LAG_LINK),
        model[MODEL_DAMPERS], model[MODEL_DAMPERS + 1u],
        model[MODEL_HINGES_FREE] != 0.0, model[MODEL_HINGES_FREE + 1u] != 0.0,
        model[MODEL_HAS_STOPS] != 0.0,
        StopLaw(model[law], model[law + 1u], model[law + 2u], model[law + 3u]),
        model_stop_pair(MODEL_FLAP_STOPS),
        model_stop_pair(MODEL_LAG_STOPS),
    );
}

struct HubState {
    omega_rad_s: real,
    omega_dot_rad_s2: real,
    psi_rad: real,
}

struct HubInputs {
    time_s: real,
    ship: ShipFrame,
    gravity: Vec3,
    hub: HubState,
    stops_engaged: real,
}

struct HubHistory {
    angle_rate_offset: vec2<real>,
    link_rate_offset: LinkState,
    kinematic_offset: vec2<real>,
    dynamic_offset: vec2<real>,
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
    inertia_part: vec2<real>,
    rest: vec2<real>,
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
    rate_gain: real,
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
    var inertia_part: vec2<real>;
    var rest: vec2<real>;
    hinge_generalized_forces(&k, (*hub).flap_link, (*hub).lag_link, &rate, &loads, &inertia_part, &rest);
    var flap_stop = StopContact(0.0, 0.0);
    var lag_stop = StopContact(0.0, 0.0);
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
    voltage: real,
    voltage_rate: real,
    // The loads where the spatial operator is evaluated: (1 − w)·old + w·new (w = 1 for the
    // Z-averaged scheme).
    voltage_prev: real,
    voltage_rate_prev: real,
    blend: real,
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
        (*out)[i] = select(0.0, work_get((k + 1u) * NODE_DOF + i), k < elements());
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
    let a = state_aero() + STATE_AERO_STRIDE * k;
    old.force_per_length = state_vec3(a + STATE_AERO_FORCE);
    old.moment_per_length = state_vec3(a + STATE_AERO_MOMENT);
    let w = (*level).blend;
    var out: ElementLoad;
    out.force_per_length = old.force_per_length * (1.0 - w) + new_load.force_per_length * w;
    out.moment_per_length = old.moment_per_length * (1.0 - w) + new_load.moment_per_length * w;
    for (var i = 0u; i < 6u; i++) {
        out.actuation[i] = old.actuation[i] * (1.0 - w) + new_load.actuation[i] * w;
        out.actuation_rate[i] = old.actuation_rate[i] * (1.0 - w) + new_load.actuation_rate[i] * w;
    }
    return out;
}

fn load_history(k: u32, out: ptr<function, ElementHistory>) {
    let h = work_history() + WORK_HISTORY_STRIDE * k;
    let s = state_element(k);
    for (var i = 0u; i < NODE_DOF; i++) {
        (*out).rate_offset[i] = work_get(h + WORK_RATE_OFFSET + i);
        (*out).residual_offset[i] = work_get(h + WORK_RESIDUAL_OFFSET + i);
        (*out).midpoint_prev[i] = state_get(s + STATE_MIDPOINT + i);
        (*out).difference_prev[i] = state_get(s + STATE_DIFFERENCE + i);
    }
}

fn jacobian_set(band: u32, block: u32, row: u32, col: u32, v: real) {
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
        let load_weight = e.length_m * weights.spatial * (1.0 - weights.state_average);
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
                let wa = work_aero() + WORK_AERO_STRIDE * k + WORK_AERO_SLOPE;
                for (var row = 0u; row < 6u; row++) {
                    var half: Vec6;
                    for (var c = 0u; c < 6u; c++) {
                        half[c] = work_get(wa + 6u * row + c) * (0.5 * load_weight);
                        d_left[NODE_DOF * row + VELOCITY + c] -= half[c];
                    }
                    for (var c = 0u; c < 6u; c++) {
                        let at = c - c % 3u;
                        let j = c % 3u;
                        var rotated: real = 0.0;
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
            jacobian_set(work_diagonal(), 0u, row, c, 0.0);
            jacobian_set(work_upper(), 0u, row, c, 0.0);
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
        let h = 1e-6 * (abs(select(y0[c], y1[c], on_root)) + scale);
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
                jacobian_set(band, 0u, row, c, (r_plus[row] - r[row]) / (2.0 * h));
            }
        }
    }
    for (var c = 4u; c < NODE_DOF; c++) {
        jacobian_set(work_diagonal(), 0u, c, c, 1.0);
    }
}
