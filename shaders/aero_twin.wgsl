// The CPU↔GPU twin check of math.wgsl, aero.wgsl and airwake.wgsl (src/batch/gpu/aero.rs,
// `AeroTwinKernel`). Every lane reads its inputs from `aero_twin_inputs` (structure of arrays,
// component c of lane l at `c·lanes + l`, laid out as aero.rs's `AeroTwinIn`) and writes
// `aero_twin_outputs` the same way (`AeroTwinOut`). Airfoils, load-model options and airwakes
// are blocks of `aero_data`; a lane names its blocks by their offsets.
// #import aero
// #import airwake

@group(0) @binding(0) var<uniform> aero_twin_params: vec4<u32>; // x: lanes
@group(0) @binding(1) var<storage, read> aero_data: array<real>;
@group(0) @binding(2) var<storage, read> aero_twin_inputs: array<real>;
@group(0) @binding(3) var<storage, read_write> aero_twin_outputs: array<real>;

var<private> aero_twin_lane: u32;

fn twin_in(c: u32) -> real {
    return aero_twin_inputs[c * aero_twin_params.x + aero_twin_lane];
}

fn twin_in_vec3(c: u32) -> Vec3 {
    return Vec3(twin_in(c), twin_in(c + 1u), twin_in(c + 2u));
}

fn twin_out(c: u32, v: real) {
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
    // section_loads.
    let airfoil = u32(twin_in(AERO_TWIN_IN_AIRFOIL));
    let config = u32(twin_in(AERO_TWIN_IN_CONFIG));
    let g = AERO_TWIN_IN_GEOMETRY;
    let geom = SectionGeometry(twin_in(g), twin_in(g + 1u), twin_in(g + 2u), twin_in(g + 3u),
        twin_in(g + 4u));
    var state_in: array<real, AERO_STATE_COMPONENTS>;
    for (var i = 0u; i < AERO_STATE_COMPONENTS; i++) {
        state_in[i] = twin_in(AERO_TWIN_IN_STATE + i);
    }
    var state = aero_state_from(state_in);
    let loads = section_loads(config, airfoil, geom, twin_in_vec3(AERO_TWIN_IN_V_REL),
        twin_in_vec3(AERO_TWIN_IN_OMEGA), &state, twin_in(AERO_TWIN_IN_DT));
    twin_out_vec3(AERO_TWIN_OUT_FORCE, loads.force_per_length_n_m);
    twin_out_vec3(AERO_TWIN_OUT_MOMENT, loads.moment_per_length_nm_m);
    twin_out(AERO_TWIN_OUT_ALPHA, loads.alpha_rad);
    twin_out(AERO_TWIN_OUT_MACH, loads.mach);
    twin_out(AERO_TWIN_OUT_CL, loads.cl);
    twin_out(AERO_TWIN_OUT_CD, loads.cd);
    twin_out(AERO_TWIN_OUT_CM, loads.cm);
    let state_out = aero_state_values(state);
    for (var i = 0u; i < AERO_STATE_COMPONENTS; i++) {
        twin_out(AERO_TWIN_OUT_STATE + i, state_out[i]);
    }

    // airwake_velocity.
    var rotation: Mat3;
    for (var row = 0u; row < 3u; row++) {
        for (var col = 0u; col < 3u; col++) {
            rotation[col][row] = twin_in(AERO_TWIN_IN_ROTATION_SI + 3u * row + col);
        }
    }
    twin_out_vec3(AERO_TWIN_OUT_AIRWAKE, airwake_velocity(u32(twin_in(AERO_TWIN_IN_AIRWAKE)),
        twin_in(AERO_TWIN_IN_TIME), twin_in_vec3(AERO_TWIN_IN_POINT), rotation,
        twin_in_vec3(AERO_TWIN_IN_ATTITUDE)));

    // math.wgsl and the static curves on their own.
    twin_out(AERO_TWIN_OUT_EXP, exp_f64(twin_in(AERO_TWIN_IN_EXP)));
    twin_out(AERO_TWIN_OUT_LOG, log_f64(twin_in(AERO_TWIN_IN_LOG)));
    twin_out(AERO_TWIN_OUT_POW, pow_f64(twin_in(AERO_TWIN_IN_POW), twin_in(AERO_TWIN_IN_POW + 1u)));
    twin_out(AERO_TWIN_OUT_ATAN2, atan2_f64(twin_in(AERO_TWIN_IN_ATAN2),
        twin_in(AERO_TWIN_IN_ATAN2 + 1u)));
    let sc = sin_cos(twin_in(AERO_TWIN_IN_SIN_COS));
    twin_out(AERO_TWIN_OUT_SIN_COS, sc.x);
    twin_out(AERO_TWIN_OUT_SIN_COS + 1u, sc.y);
    twin_out(AERO_TWIN_OUT_SQRT, sqrt(twin_in(AERO_TWIN_IN_SQRT)));
    let c = airfoil_coefficients(airfoil, twin_in(AERO_TWIN_IN_ALPHA), twin_in(AERO_TWIN_IN_MACH));
    twin_out(AERO_TWIN_OUT_COEFFICIENTS, c.cl);
    twin_out(AERO_TWIN_OUT_COEFFICIENTS + 1u, c.cd);
    twin_out(AERO_TWIN_OUT_COEFFICIENTS + 2u, c.cm);
}
