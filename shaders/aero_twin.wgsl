// The CPU↔GPU twin check of math.wgsl, aero.wgsl and airwake.wgsl (src/batch/gpu/aero.rs,
// `AeroTwinKernel`). Every lane reads its inputs from `aero_twin_inputs` (structure of arrays,
// component c of lane l at `c·lanes + l`, in the order of aero.rs's `TWIN_INPUT_*`) and writes
// `aero_twin_outputs` the same way. Airfoils, load-model options and airwakes are blocks of
// `aero_data`; a lane names its blocks by their offsets.

@group(0) @binding(0) var<uniform> aero_twin_params: vec4<u32>; // x: lanes
@group(0) @binding(1) var<storage, read> aero_data: array<f64>;
@group(0) @binding(2) var<storage, read> aero_twin_inputs: array<f64>;
@group(0) @binding(3) var<storage, read_write> aero_twin_outputs: array<f64>;

var<private> aero_twin_lane: u32;

fn twin_in(c: u32) -> f64 {
    return aero_twin_inputs[c * aero_twin_params.x + aero_twin_lane];
}

fn twin_in_vec3(c: u32) -> Vec3 {
    return Vec3(twin_in(c), twin_in(c + 1u), twin_in(c + 2u));
}

fn twin_out(c: u32, v: f64) {
    aero_twin_outputs[c * aero_twin_params.x + aero_twin_lane] = v;
}

fn twin_out_vec3(c: u32, v: Vec3) {
    twin_out(c, v.x);
    twin_out(c + 1u, v.y);
    twin_out(c + 2u, v.z);
}

@compute @workgroup_size(64)
fn aero_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    aero_twin_lane = id.x;
    if aero_twin_lane >= aero_twin_params.x {
        return;
    }
    // section_loads: airfoil, config, geometry (5), v_rel_b, omega_b, state (17), dt.
    let airfoil = u32(twin_in(0u));
    let config = u32(twin_in(1u));
    let geom = SectionGeometry(twin_in(2u), twin_in(3u), twin_in(4u), twin_in(5u), twin_in(6u));
    var state = AeroState(twin_in(13u), twin_in(14u), twin_in(15u), twin_in(16u), twin_in(17u),
        twin_in(18u), twin_in(19u), twin_in(20u), twin_in(21u), twin_in(22u), twin_in(23u),
        twin_in(24u), twin_in(25u), twin_in(26u), twin_in(27u), twin_in(28u), twin_in(29u));
    let loads = section_loads(config, airfoil, geom, twin_in_vec3(7u), twin_in_vec3(10u), &state, twin_in(30u));
    twin_out_vec3(0u, loads.force_per_length_n_m);
    twin_out_vec3(3u, loads.moment_per_length_nm_m);
    twin_out(6u, loads.alpha_rad);
    twin_out(7u, loads.mach);
    twin_out(8u, loads.cl);
    twin_out(9u, loads.cd);
    twin_out(10u, loads.cm);
    twin_out(11u, state.started);
    twin_out(12u, state.v_flow_prev);
    twin_out(13u, state.w_prev);
    twin_out(14u, state.x_lag);
    twin_out(15u, state.y_lag);
    twin_out(16u, state.w0_prev);
    twin_out(17u, state.pitch_rate_prev);
    twin_out(18u, state.alpha_prev);
    twin_out(19u, state.cn_prev);
    twin_out(20u, state.d_p);
    twin_out(21u, state.f_prev);
    twin_out(22u, state.d_f);
    twin_out(23u, state.cv_prev);
    twin_out(24u, state.cn_vortex);
    twin_out(25u, state.tau_v);
    twin_out(26u, state.le_separated);
    twin_out(27u, state.fully_separated);

    // airwake_velocity: airwake, t, point, C^SI (row-major), attitude.
    var rotation: Mat3;
    for (var row = 0u; row < 3u; row++) {
        for (var col = 0u; col < 3u; col++) {
            rotation[col][row] = twin_in(36u + 3u * row + col);
        }
    }
    twin_out_vec3(28u, airwake_velocity(u32(twin_in(31u)), twin_in(32u), twin_in_vec3(33u), rotation, twin_in_vec3(45u)));

    // math.wgsl and the static curves on their own.
    twin_out(31u, exp_f64(twin_in(48u)));
    twin_out(32u, log_f64(twin_in(49u)));
    twin_out(33u, pow_f64(twin_in(50u), twin_in(51u)));
    twin_out(34u, atan2_f64(twin_in(52u), twin_in(53u)));
    let sc = sin_cos(twin_in(54u));
    twin_out(35u, sc.x);
    twin_out(36u, sc.y);
    twin_out(37u, sqrt(twin_in(55u)));
    let c = airfoil_coefficients(airfoil, twin_in(56u), twin_in(57u));
    twin_out(38u, c.cl);
    twin_out(39u, c.cd);
    twin_out(40u, c.cm);
}
