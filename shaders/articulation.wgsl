// Twins of src/physics/articulation.rs (Ch. 3 §3.5, Eq. 3.94–3.105): the hub's link chain, the
// hinge generalized forces and the flap hinge reaction.
//
// Its sines and cosines are `sin_cos` of math.wgsl (lavapipe's f64 `sin`/`cos` return garbage).
// #import linalg
// #import math

struct HubGeometry {
    flap_hinge_offset_m: real,
    flap_link_length_m: real,
    lag_link_length_m: real,
    pitch_rad: real,
}

struct ShipFrame {
    orientation: Mat3,
    angular_velocity: Vec3,
    hub_velocity: Vec3,
}

struct HingeState {
    hub_azimuth_rad: real,
    hub_speed_rad_s: real,
    flap_hinge_angle_rad: real,
    flap_hinge_rate_rad_s: real,
    lag_hinge_angle_rad: real,
    lag_hinge_rate_rad_s: real,
}

struct LinkKinematics {
    hub_frame: Mat3,
    flap_frame: Mat3,
    lag_frame: Mat3,
    root_frame: Mat3,
    flap_link_angular_velocity: Vec3,
    flap_link_cm_velocity: Vec3,
    lag_link_angular_velocity: Vec3,
    lag_link_cm_velocity: Vec3,
    root_velocity: Vec3,
    root_angular_velocity: Vec3,
}

struct RigidLink {
    mass_kg: real,
    length_m: real,
    radius_m: real,
}

alias LinkState = array<real, 12>;

struct LinkLoads {
    root_force: Vec3,
    root_moment: Vec3,
    gravity_flap_link: Vec3,
    gravity_lag_link: Vec3,
}

// Rotation about e3 by `a` (child → parent components).
fn about_e3(a: real) -> Mat3 {
    let sc = sin_cos(a);
    return Mat3(Vec3(sc.y, sc.x, 0.0), Vec3(-sc.x, sc.y, 0.0), Vec3(0.0, 0.0, 1.0));
}

// The flap link frame for flap angle β: a rotation by −β about e2.
fn flap_rotation(beta: real) -> Mat3 {
    let sc = sin_cos(beta);
    return Mat3(Vec3(sc.y, 0.0, sc.x), Vec3(0.0, 1.0, 0.0), Vec3(-sc.x, 0.0, sc.y));
}

// Twin of physics::linalg::twist_frame: rotation by the twist about e1.
fn twist_frame(twist_rad: real) -> Mat3 {
    let sc = sin_cos(twist_rad);
    return Mat3(Vec3(1.0, 0.0, 0.0), Vec3(0.0, sc.y, sc.x), Vec3(0.0, -sc.x, sc.y));
}

// LinkKinematics::new, Eq. 3.97–3.104.
fn link_kinematics(geometry: ptr<function, HubGeometry>, ship: ptr<function, ShipFrame>, q: ptr<function, HingeState>) -> LinkKinematics {
    let e1 = Vec3(1.0, 0.0, 0.0);
    let hub_frame = about_e3((*q).hub_azimuth_rad);
    let flap_frame = flap_rotation((*q).flap_hinge_angle_rad);
    let lag_frame = about_e3((*q).lag_hinge_angle_rad);
    let root_frame = twist_frame((*geometry).pitch_rad);

    let w0 = transpose(hub_frame) * (*ship).angular_velocity + Vec3(0.0, 0.0, (*q).hub_speed_rad_s);
    let v_flap_hinge = transpose(hub_frame) * (*ship).hub_velocity + cross(w0, (*geometry).flap_hinge_offset_m * e1);
    let w1 = transpose(flap_frame) * w0 - Vec3(0.0, (*q).flap_hinge_rate_rad_s, 0.0);
    let v1_hinge = transpose(flap_frame) * v_flap_hinge;
    let r1 = (*geometry).flap_link_length_m * e1;
    let v_cm1 = v1_hinge + cross(w1, 0.5 * r1);
    let v_lag_hinge = v1_hinge + cross(w1, r1);
    let w2 = transpose(lag_frame) * w1 + Vec3(0.0, 0.0, (*q).lag_hinge_rate_rad_s);
    let v2_hinge = transpose(lag_frame) * v_lag_hinge;
    let r2 = (*geometry).lag_link_length_m * e1;
    let v_cm2 = v2_hinge + cross(w2, 0.5 * r2);
    let v_attach = v2_hinge + cross(w2, r2);
    return LinkKinematics(hub_frame, flap_frame, lag_frame, root_frame, w1, v_cm1, w2, v_cm2,
        transpose(root_frame) * v_attach, transpose(root_frame) * w2);
}

// M components → S components.
fn root_in_ship(k: ptr<function, LinkKinematics>) -> Mat3 {
    return (*k).hub_frame * (*k).flap_frame * (*k).lag_frame * (*k).root_frame;
}

// Gravity (inertial components) in the blade root frame M.
fn root_gravity(k: ptr<function, LinkKinematics>, ship: ptr<function, ShipFrame>, gravity: Vec3) -> Vec3 {
    return transpose((*ship).orientation * root_in_ship(k)) * gravity;
}

// Position of the blade root relative to the hub centre, S components.
fn root_position_in_ship(k: ptr<function, LinkKinematics>, geometry: ptr<function, HubGeometry>) -> Vec3 {
    let e1 = Vec3(1.0, 0.0, 0.0);
    return (*k).hub_frame * ((*geometry).flap_hinge_offset_m * e1
        + (*k).flap_frame * ((*geometry).flap_link_length_m * e1
            + (*k).lag_frame * ((*geometry).lag_link_length_m * e1)));
}

fn link_state_part(x: ptr<function, LinkState>, at: u32) -> Vec3 {
    return Vec3((*x)[at], (*x)[at + 1u], (*x)[at + 2u]);
}

// X = [Ω1; V1; Ω2; V2] of Eq. 3.94 from the chain.
fn link_state(k: ptr<function, LinkKinematics>, out: ptr<function, LinkState>) {
    var parts = array<Vec3, 4>((*k).flap_link_angular_velocity, (*k).flap_link_cm_velocity,
        (*k).lag_link_angular_velocity, (*k).lag_link_cm_velocity);
    for (var p = 0u; p < 4u; p++) {
        (*out)[3u * p] = parts[p].x;
        (*out)[3u * p + 1u] = parts[p].y;
        (*out)[3u * p + 2u] = parts[p].z;
    }
}

fn link_inertia(link: RigidLink) -> Vec3 {
    let m = link.mass_kg;
    let l = link.length_m;
    let r = link.radius_m;
    return Vec3(0.5 * m * r * r, m * (3.0 * r * r + l * l) / 12.0, m * (3.0 * r * r + l * l) / 12.0);
}

fn link_mass_centre(link: RigidLink) -> Vec3 {
    return Vec3(0.5 * link.length_m, 0.0, 0.0);
}

// Σ ∂·C·Ẋ and the rest of the flap and lag hinge equations (Kane's form of Eq. 3.94), written
// through `rate` and `rest`; the inertial wrench and the partial velocities inline.
fn hinge_generalized_forces(
    k: ptr<function, LinkKinematics>,
    flap_link: RigidLink,
    lag_link: RigidLink,
    x_dot: ptr<function, LinkState>,
    loads: ptr<function, LinkLoads>,
    rate: ptr<function, vec2<real>>,
    rest: ptr<function, vec2<real>>,
) {
    // inertial_wrench of both links: (I·Ω̇, m·V̇) and (Ω×IΩ, m·Ω×V).
    let i1 = link_inertia(flap_link);
    let w1 = (*k).flap_link_angular_velocity;
    let rate1_m = i1 * link_state_part(x_dot, 0u);
    let rate1_f = flap_link.mass_kg * link_state_part(x_dot, 3u);
    let gyro1_m = cross(w1, i1 * w1);
    let gyro1_f = flap_link.mass_kg * cross(w1, (*k).flap_link_cm_velocity);
    let i2 = link_inertia(lag_link);
    let w2 = (*k).lag_link_angular_velocity;
    let rate2_m = i2 * link_state_part(x_dot, 6u);
    let rate2_f = lag_link.mass_kg * link_state_part(x_dot, 9u);
    let gyro2_m = cross(w2, i2 * w2);
    let gyro2_f = lag_link.mass_kg * cross(w2, (*k).lag_link_cm_velocity);

    let applied1_f = flap_link.mass_kg * (*loads).gravity_flap_link;
    let arm = Vec3(lag_link.length_m, 0.0, 0.0) - link_mass_centre(lag_link);
    let applied2_m = (*loads).root_moment + cross(arm, (*loads).root_force);
    let applied2_f = lag_link.mass_kg * (*loads).gravity_lag_link + (*loads).root_force;

    // partial_velocities.
    let to_lag = transpose((*k).lag_frame);
    let flap_axis = Vec3(0.0, -1.0, 0.0);
    let flap_in_lag = to_lag * flap_axis;
    let lag_hinge_in_r1 = Vec3(flap_link.length_m, 0.0, 0.0);
    let e3 = Vec3(0.0, 0.0, 1.0);
    let zero = Vec3(0.0, 0.0, 0.0);
    var p: array<array<Vec3, 4>, 2>;
    p[0] = array<Vec3, 4>(flap_axis, cross(flap_axis, link_mass_centre(flap_link)), flap_in_lag,
        to_lag * cross(flap_axis, lag_hinge_in_r1) + cross(flap_in_lag, link_mass_centre(lag_link)));
    p[1] = array<Vec3, 4>(zero, zero, e3, cross(e3, link_mass_centre(lag_link)));
    for (var q = 0u; q < 2u; q++) {
        (*rate)[q] = dot(p[q][0], rate1_m) + dot(p[q][1], rate1_f) + dot(p[q][2], rate2_m) + dot(p[q][3], rate2_f);
        (*rest)[q] = dot(p[q][0], gyro1_m - zero) + dot(p[q][1], gyro1_f - applied1_f)
            + dot(p[q][2], gyro2_m - applied2_m) + dot(p[q][3], gyro2_f - applied2_f);
    }
}

// The hub's reaction on the flap link at the flap hinge (R1 components), Eq. 3.105.
fn flap_hinge_reaction(
    k: ptr<function, LinkKinematics>,
    flap_link: RigidLink,
    lag_link: RigidLink,
    x_dot: ptr<function, LinkState>,
    loads: ptr<function, LinkLoads>,
) -> Vec3 {
    let momentum1 = flap_link.mass_kg * (link_state_part(x_dot, 3u)
        + cross((*k).flap_link_angular_velocity, (*k).flap_link_cm_velocity));
    let momentum2 = lag_link.mass_kg * (link_state_part(x_dot, 9u)
        + cross((*k).lag_link_angular_velocity, (*k).lag_link_cm_velocity));
    let lag_hinge = momentum2 - lag_link.mass_kg * (*loads).gravity_lag_link - (*loads).root_force;
    return momentum1 - flap_link.mass_kg * (*loads).gravity_flap_link + (*k).lag_frame * lag_hinge;
}
