// The CPU↔GPU twin check of articulation.wgsl, stops.wgsl, block_tridiagonal.wgsl and the hub
// functions of rotor_system.wgsl (it imports the rotor module; src/batch/gpu/rotor.rs and
// src/batch/gpu_check/hub.rs pack it).
// Every lane draws its own inputs from `twin_inputs` (structure of arrays, component c of lane l
// at `c·lanes + l`, laid out as rotor.rs's `HubTwinIn`) and writes `twin_outputs` the same way
// (`HubTwinOut`); the block-tridiagonal system of three blocks lies in `work` (at
// `HUB_TWIN_WORK_*`) and is solved there in place. Hub constants come from `model`.
// #import rotor

@group(0) @binding(7) var<storage, read> twin_inputs: array<real>;
@group(0) @binding(8) var<storage, read_write> twin_outputs: array<real>;

// Input component c of this lane.
fn ti(c: u32) -> real {
    return twin_inputs[c * params.x + lane];
}

fn ti_vec2(c: u32) -> vec2<real> {
    return vec2<real>(ti(c), ti(c + 1u));
}

fn ti_vec3(c: u32) -> Vec3 {
    return Vec3(ti(c), ti(c + 1u), ti(c + 2u));
}

// Row-major from component c.
fn ti_mat3(c: u32) -> Mat3 {
    var m: Mat3;
    for (var row = 0u; row < 3u; row++) {
        for (var col = 0u; col < 3u; col++) {
            m[col][row] = ti(c + 3u * row + col);
        }
    }
    return m;
}

struct TwinWriter {
    next: u32,
}

fn twin_write(w: ptr<function, TwinWriter>, v: real) {
    twin_outputs[(*w).next * params.x + lane] = v;
    (*w).next += 1u;
}

fn twin_write_vec3(w: ptr<function, TwinWriter>, v: Vec3) {
    twin_write(w, v.x);
    twin_write(w, v.y);
    twin_write(w, v.z);
}

fn twin_write_mat3(w: ptr<function, TwinWriter>, m: Mat3) {
    for (var row = 0u; row < 3u; row++) {
        for (var col = 0u; col < 3u; col++) {
            twin_write(w, m[col][row]);
        }
    }
}

@compute @workgroup_size(64)
fn rotor_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    lane = id.x;
    if lane >= params.x {
        return;
    }
    var w = TwinWriter(HUB_TWIN_OUT_SIN_COS);
    let sc = sin_cos(ti(HUB_TWIN_IN_ANGLE));
    twin_write(&w, sc.x);
    twin_write(&w, sc.y);

    let g = HUB_TWIN_IN_GEOMETRY;
    var geometry = HubGeometry(ti(g), ti(g + 1u), ti(g + 2u), ti(g + 3u));
    let orientation = ti_mat3(HUB_TWIN_IN_ORIENTATION);
    let ship_rate = ti_vec3(HUB_TWIN_IN_SHIP_RATE);
    let hub_velocity = ti_vec3(HUB_TWIN_IN_HUB_VELOCITY);
    var ship = ShipFrame(orientation, ship_rate, hub_velocity);
    let h = HUB_TWIN_IN_HINGE;
    var q = HingeState(ti(h), ti(h + 1u), ti(h + 2u), ti(h + 3u), ti(h + 4u), ti(h + 5u));
    var k = link_kinematics(&geometry, &ship, &q);
    w.next = HUB_TWIN_OUT_LINK_FRAMES;
    twin_write_mat3(&w, k.hub_frame);
    twin_write_mat3(&w, k.flap_frame);
    twin_write_mat3(&w, k.lag_frame);
    twin_write_mat3(&w, k.root_frame);
    w.next = HUB_TWIN_OUT_LINK_VELOCITIES;
    twin_write_vec3(&w, k.flap_link_angular_velocity);
    twin_write_vec3(&w, k.flap_link_cm_velocity);
    twin_write_vec3(&w, k.lag_link_angular_velocity);
    twin_write_vec3(&w, k.lag_link_cm_velocity);
    twin_write_vec3(&w, k.root_velocity);
    twin_write_vec3(&w, k.root_angular_velocity);

    var x_dot: LinkState;
    for (var i = 0u; i < HUB_TWIN_IN_LINK_RATE_LEN; i++) {
        x_dot[i] = ti(HUB_TWIN_IN_LINK_RATE + i);
    }
    let root_force = ti_vec3(HUB_TWIN_IN_LINK_LOADS);
    let root_moment = ti_vec3(HUB_TWIN_IN_LINK_LOADS + 3u);
    let gravity_flap_link = ti_vec3(HUB_TWIN_IN_LINK_LOADS + 6u);
    let gravity_lag_link = ti_vec3(HUB_TWIN_IN_LINK_LOADS + 9u);
    var loads = LinkLoads(root_force, root_moment, gravity_flap_link, gravity_lag_link);
    var hub = load_hub_model();
    var rate: vec2<real>;
    var rest: vec2<real>;
    hinge_generalized_forces(&k, hub.flap_link, hub.lag_link, &x_dot, &loads, &rate, &rest);
    let gravity = ti_vec3(HUB_TWIN_IN_GRAVITY);
    w.next = HUB_TWIN_OUT_ROOT;
    twin_write_mat3(&w, root_in_ship(&k));
    twin_write_vec3(&w, root_gravity(&k, &ship, gravity));
    twin_write_vec3(&w, root_position_in_ship(&k, &geometry));
    w.next = HUB_TWIN_OUT_HINGE_FORCES;
    twin_write(&w, rate.x);
    twin_write(&w, rate.y);
    twin_write(&w, rest.x);
    twin_write(&w, rest.y);
    twin_write_vec3(&w, flap_hinge_reaction(&k, hub.flap_link, hub.lag_link, &x_dot, &loads));

    let sl = HUB_TWIN_IN_STOP_LAW;
    let law = StopLaw(ti(sl), ti(sl + 1u), ti(sl + 2u), real(lane % 2u));
    let pair = StopPair(ti(HUB_TWIN_IN_STOP_PAIR), ti(HUB_TWIN_IN_STOP_PAIR + 1u));
    let sc_at = HUB_TWIN_IN_STOP_CONTACT;
    let contact = stop_contact(law, pair, ti(sc_at), ti(sc_at + 1u), ti(sc_at + 2u));
    w.next = HUB_TWIN_OUT_STOP_CONTACT;
    twin_write(&w, contact.moment_nm);
    twin_write(&w, contact.penetration_m);

    // evaluate_hub and hub_residual with the model's hub, these inputs and a random history.
    var inputs = HubInputs(0.0, ship, gravity, HubState(q.hub_speed_rad_s, 0.0, q.hub_azimuth_rad),
        ti(HUB_TWIN_IN_STOPS_ENGAGED));
    var block: NodeValues;
    for (var i = 0u; i < NODE_DOF; i++) {
        block[i] = ti(HUB_TWIN_IN_BLOCK + i);
    }
    var history: HubHistory;
    history.angle_rate_offset = ti_vec2(HUB_TWIN_IN_ANGLE_RATE_OFFSET);
    for (var i = 0u; i < HUB_TWIN_IN_LINK_RATE_OFFSET_LEN; i++) {
        history.link_rate_offset[i] = ti(HUB_TWIN_IN_LINK_RATE_OFFSET + i);
    }
    history.kinematic_offset = ti_vec2(HUB_TWIN_IN_KINEMATIC_OFFSET);
    history.dynamic_offset = ti_vec2(HUB_TWIN_IN_DYNAMIC_OFFSET);
    let sw = HUB_TWIN_IN_WEIGHTS;
    var weights = StepWeights(ti(sw), ti(sw + 1u), ti(sw + 2u), ti(sw + 3u));
    var eval: HubEvaluation;
    evaluate_hub(&hub, model_mat3(MODEL_ROOT_SECTION), &inputs, &history, weights.rate_gain, &block,
        root_force, root_moment, &eval);
    var residual: NodeValues;
    hub_residual(&hub, &weights, &history, &block, &eval, &residual);
    w.next = HUB_TWIN_OUT_HUB;
    twin_write_vec3(&w, eval.root.velocity);
    twin_write_vec3(&w, eval.root.angular_velocity);
    twin_write_vec3(&w, eval.root.gravity);
    twin_write(&w, eval.inertia_part.x);
    twin_write(&w, eval.inertia_part.y);
    twin_write(&w, eval.rest.x);
    twin_write(&w, eval.rest.y);
    for (var i = 0u; i < NODE_DOF; i++) {
        twin_write(&w, residual[i]);
    }

    let solved = block_factor(HUB_TWIN_WORK_LOWER, HUB_TWIN_WORK_DIAGONAL, HUB_TWIN_WORK_UPPER,
        HUB_TWIN_WORK_PIVOTS, HUB_TWIN_BLOCKS);
    if solved {
        block_solve_factored(HUB_TWIN_WORK_LOWER, HUB_TWIN_WORK_DIAGONAL, HUB_TWIN_WORK_UPPER,
            HUB_TWIN_WORK_PIVOTS, HUB_TWIN_BLOCKS, HUB_TWIN_WORK_RHS);
    }
    w.next = HUB_TWIN_OUT_SOLVED;
    twin_write(&w, select(real(0.0), 1.0, solved));
}
