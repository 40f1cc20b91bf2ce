// Twins of src/solver/recovery.rs (`recover_shape`, App. C Eq. C.2–C.8) and of the Cayley map
// of src/physics/linalg.rs: every node's deformed frame and displacement into the lane's work.
// Part of the rotor kernel.

// The Cayley map (I + W/2)⁻¹(I − W/2) of a skew W, in closed form:
// ((1 − |a|²)·I − 2·a~ + 2·a·aᵀ)/(1 + |a|²) with a~ = W/2.
fn cayley(w: Mat3) -> Mat3 {
    let a = 0.5 * Vec3(w[1][2], w[2][0], w[0][1]);
    let aa = dot(a, a);
    let identity = Mat3(Vec3(1.0, 0.0, 0.0), Vec3(0.0, 1.0, 0.0), Vec3(0.0, 0.0, 1.0));
    let outer = Mat3(a * a.x, a * a.y, a * a.z);
    return (1.0 / (1.0 + aa)) * ((1.0 - aa) * identity - 2.0 * skew(a) + 2.0 * outer);
}

// recover_shape (Eq. C.2–C.8): every node's deformed frame and displacement into work_shape(),
// from the element midpoints in the state and the loads at voltage v.
fn recover_shape(root_frame: Mat3, end_node_rule: bool, v: real, v_dot: real) {
    var frame = root_frame;
    var u = Vec3(0.0, 0.0, 0.0);
    shape_set(0u, frame, u);
    for (var k = 0u; k < elements(); k++) {
        var e: ElementConstants;
        load_element(k, &e);
        if k > 0u {
            frame = frame * model_mat3(element_base(k - 1u) + ELEMENT_FRAME_BREAK);
        }
        var mid: NodeValues;
        let s = state_element(k) + STATE_MIDPOINT;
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
            carrying = frame * transpose(cayley(skew(big_k) * (0.5 * e.length_m)));
        }
        let r0_step = model_vec3(element_base(k) + ELEMENT_STEP);
        u += carrying * (E1 + gamma) * e.length_m - r0_step;
        frame = frame * step;
        shape_set(k + 1u, frame, u);
    }
}

fn shape_set(node: u32, frame: Mat3, u: Vec3) {
    let at = work_shape() + WORK_SHAPE_STRIDE * node;
    for (var c = 0u; c < 3u; c++) {
        for (var r = 0u; r < 3u; r++) {
            work_set(at + WORK_SHAPE_FRAME + 3u * c + r, frame[c][r]);
        }
        work_set(at + WORK_SHAPE_DISPLACEMENT + c, u[c]);
    }
}

fn shape_frame(node: u32) -> Mat3 {
    let at = work_shape() + WORK_SHAPE_STRIDE * node + WORK_SHAPE_FRAME;
    return Mat3(work_vec3(at), work_vec3(at + 3u), work_vec3(at + 6u));
}

fn shape_displacement(node: u32) -> Vec3 {
    return work_vec3(work_shape() + WORK_SHAPE_STRIDE * node + WORK_SHAPE_DISPLACEMENT);
}
