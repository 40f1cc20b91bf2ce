// The CPU↔GPU twin check of articulation.wgsl, stops.wgsl, block_tridiagonal.wgsl and the hub
// functions of rotor.wgsl (appended to the rotor module; src/batch/gpu/rotor_twin.rs packs it).
// Every lane draws its own inputs from `twin_inputs` (structure of arrays, component c of lane l
// at `c·lanes + l`) and writes `twin_outputs` the same way; the block-tridiagonal system of
// three blocks lies in `work` (lower at 0, diagonal at 675, upper at 1350, pivots at 2025, the
// right-hand side at 2070) and is solved there in place. Hub constants come from `model`.

@group(0) @binding(7) var<storage, read> twin_inputs: array<f64>;
@group(0) @binding(8) var<storage, read_write> twin_outputs: array<f64>;

// Input component c of this lane.
fn ti(c: u32) -> f64 {
    return twin_inputs[c * params.x + lane];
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

fn twin_write(w: ptr<function, TwinWriter>, v: f64) {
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
    var w = TwinWriter(0u);
    let sc = sin_cos(ti(0u));
    twin_write(&w, sc.x);
    twin_write(&w, sc.y);

    var geometry = HubGeometry(ti(1u), ti(2u), ti(3u), ti(4u));
    let orientation = ti_mat3(5u);
    let ship_rate = ti_vec3(14u);
    let hub_velocity = ti_vec3(17u);
    var ship = ShipFrame(orientation, ship_rate, hub_velocity);
    var q = HingeState(ti(20u), ti(21u), ti(22u), ti(23u), ti(24u), ti(25u));
    var k = link_kinematics(&geometry, &ship, &q);
    twin_write_mat3(&w, k.hub_frame);
    twin_write_mat3(&w, k.flap_frame);
    twin_write_mat3(&w, k.lag_frame);
    twin_write_mat3(&w, k.root_frame);
    twin_write_vec3(&w, k.flap_link_angular_velocity);
    twin_write_vec3(&w, k.flap_link_cm_velocity);
    twin_write_vec3(&w, k.lag_link_angular_velocity);
    twin_write_vec3(&w, k.lag_link_cm_velocity);
    twin_write_vec3(&w, k.root_velocity);
    twin_write_vec3(&w, k.root_angular_velocity);

    var x_dot: LinkState;
    for (var i = 0u; i < 12u; i++) {
        x_dot[i] = ti(26u + i);
    }
    let root_force = ti_vec3(38u);
    let root_moment = ti_vec3(41u);
    let gravity_flap_link = ti_vec3(44u);
    let gravity_lag_link = ti_vec3(47u);
    var loads = LinkLoads(root_force, root_moment, gravity_flap_link, gravity_lag_link);
    var hub = load_hub_model();
    var rate: vec2<f64>;
    var rest: vec2<f64>;
    hinge_generalized_forces(&k, hub.flap_link, hub.lag_link, &x_dot, &loads, &rate, &rest);
    let gravity = ti_vec3(50u);
    twin_write_mat3(&w, root_in_ship(&k));
    twin_write_vec3(&w, root_gravity(&k, &ship, gravity));
    twin_write_vec3(&w, root_position_in_ship(&k, &geometry));
    twin_write(&w, rate.x);
    twin_write(&w, rate.y);
    twin_write(&w, rest.x);
    twin_write(&w, rest.y);
    twin_write_vec3(&w, flap_hinge_reaction(&k, hub.flap_link, hub.lag_link, &x_dot, &loads));

    let law = StopLaw(ti(53u), ti(54u), ti(55u), f64(lane % 2u));
    let pair = StopPair(ti(56u), ti(57u));
    let contact = stop_contact(law, pair, ti(58u), ti(59u), ti(60u));
    twin_write(&w, contact.moment_nm);
    twin_write(&w, contact.penetration_m);

    // evaluate_hub and hub_residual with the model's hub, these inputs and a random history.
    var inputs = HubInputs(0.0lf, ship, gravity, HubState(q.hub_speed_rad_s, 0.0lf, q.hub_azimuth_rad), ti(61u));
    var block: NodeValues;
    for (var i = 0u; i < NODE_DOF; i++) {
        block[i] = ti(62u + i);
    }
    var history: HubHistory;
    history.angle_rate_offset = vec2<f64>(ti(77u), ti(78u));
    for (var i = 0u; i < 12u; i++) {
        history.link_rate_offset[i] = ti(79u + i);
    }
    history.kinematic_offset = vec2<f64>(ti(91u), ti(92u));
    history.dynamic_offset = vec2<f64>(ti(93u), ti(94u));
    var weights = StepWeights(ti(95u), ti(96u), ti(97u), ti(98u));
    var eval: HubEvaluation;
    evaluate_hub(&hub, model_mat3(MODEL_ROOT_SECTION), &inputs, &history, weights.rate_gain, &block,
        root_force, root_moment, &eval);
    var residual: NodeValues;
    hub_residual(&hub, &weights, &history, &block, &eval, &residual);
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

    let solved = block_factor(0u, 675u, 1350u, 2025u, 3u);
    if solved {
        block_solve_factored(0u, 675u, 1350u, 2025u, 3u, 2070u);
    }
    twin_write(&w, select(0.0lf, 1.0lf, solved));
}
