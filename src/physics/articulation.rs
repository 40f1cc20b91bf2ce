//! Kinematics of the articulated hub (Ch. 3 §3.5, Eq. 3.97–3.104): the chain ship → hub →
//! flap link → lead-lag link → blade root, giving the inertial velocities of both links and the
//! essential boundary conditions (V, Ω, g) of the beam at its root.
//!
//! Frames: S ship (deck), R0 hub (spins about S's e3 at the hub azimuth ψ), R1 flap link (flap
//! angle β about −e2: positive β lifts the tip), R2 lead-lag link (lag angle ζ about e3: positive
//! ζ leads), M blade root (collective pitch θ about e1, nose up). The flap hinge sits
//! `flap_hinge_offset_m` out along R0's e1, the lag hinge at the end of the flap link, the blade
//! root at the end of the lag link. All velocities are inertial, in body components.

use super::linalg::{Mat3, Vec3};

/// Geometry of the hub's links (Table 9.3 for the IATR).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HubGeometry {
    /// Hub centre to flap hinge, along R0 e1.
    pub flap_hinge_offset_m: f64,
    /// Flap hinge to lag hinge, along R1 e1.
    pub flap_link_length_m: f64,
    /// Lag hinge to blade root, along R2 e1.
    pub lag_link_length_m: f64,
    /// Collective pitch at the blade attachment.
    pub pitch_rad: f64,
}

/// The motion of the ship frame S at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShipFrame {
    /// S components → inertial components.
    pub orientation: Mat3,
    /// Inertial angular velocity of S, S components.
    pub angular_velocity: Vec3,
    /// Inertial velocity of the hub centre, S components.
    pub hub_velocity: Vec3,
}

impl ShipFrame {
    #[cfg(test)]
    pub const AT_REST: ShipFrame = ShipFrame {
        orientation: Mat3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        angular_velocity: Vec3::new(0.0, 0.0, 0.0),
        hub_velocity: Vec3::new(0.0, 0.0, 0.0),
    };
}

/// Hinge angles and rates, and the hub's azimuth and speed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HingeState {
    pub hub_azimuth_rad: f64,
    pub hub_speed_rad_s: f64,
    pub flap_hinge_angle_rad: f64,
    pub flap_hinge_rate_rad_s: f64,
    pub lag_hinge_angle_rad: f64,
    pub lag_hinge_rate_rad_s: f64,
}

/// Everything the link equations and the beam root need, at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkKinematics {
    /// R0 → S, R1 → R0, R2 → R1 and M → R2 (child components → parent components).
    pub hub_frame: Mat3,
    pub flap_frame: Mat3,
    pub lag_frame: Mat3,
    pub root_frame: Mat3,
    /// Angular velocity of the flap link (R1) and velocity of its mass centre (R1 components).
    pub flap_link_angular_velocity: Vec3,
    pub flap_link_cm_velocity: Vec3,
    /// The same for the lag link (R2 components).
    pub lag_link_angular_velocity: Vec3,
    pub lag_link_cm_velocity: Vec3,
    /// Beam root boundary conditions in M components (Eq. 3.103–3.104).
    pub root_velocity: Vec3,
    pub root_angular_velocity: Vec3,
}

/// Rotation about e3 by `a` (child → parent components).
pub fn about_e3(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The flap link frame for flap angle β (tip up for β > 0): a rotation by −β about e2.
pub fn flap_rotation(beta: f64) -> Mat3 {
    let (s, c) = beta.sin_cos();
    Mat3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

impl LinkKinematics {
    /// Eq. 3.97–3.104 at one instant.
    pub fn new(geometry: &HubGeometry, ship: &ShipFrame, q: &HingeState) -> LinkKinematics {
        let e1 = Vec3::x();
        let hub_frame = about_e3(q.hub_azimuth_rad);
        let flap_frame = flap_rotation(q.flap_hinge_angle_rad);
        let lag_frame = about_e3(q.lag_hinge_angle_rad);
        let root_frame = super::linalg::twist_frame(geometry.pitch_rad);

        // Hub (R0): ship rotation plus shaft spin; flap hinge velocity (Eq. 3.101–3.102).
        let w0 =
            hub_frame.transpose() * ship.angular_velocity + Vec3::new(0.0, 0.0, q.hub_speed_rad_s);
        let v_flap_hinge = hub_frame.transpose() * ship.hub_velocity
            + w0.cross(&(geometry.flap_hinge_offset_m * e1));
        // Flap link (R1), Eq. 3.97–3.98.
        let w1 = flap_frame.transpose() * w0 - Vec3::new(0.0, q.flap_hinge_rate_rad_s, 0.0);
        let v1_hinge = flap_frame.transpose() * v_flap_hinge;
        let r1 = geometry.flap_link_length_m * e1;
        let v_cm1 = v1_hinge + w1.cross(&(0.5 * r1));
        let v_lag_hinge = v1_hinge + w1.cross(&r1);
        // Lag link (R2), Eq. 3.99–3.100.
        let w2 = lag_frame.transpose() * w1 + Vec3::new(0.0, 0.0, q.lag_hinge_rate_rad_s);
        let v2_hinge = lag_frame.transpose() * v_lag_hinge;
        let r2 = geometry.lag_link_length_m * e1;
        let v_cm2 = v2_hinge + w2.cross(&(0.5 * r2));
        let v_attach = v2_hinge + w2.cross(&r2);
        LinkKinematics {
            hub_frame,
            flap_frame,
            lag_frame,
            root_frame,
            flap_link_angular_velocity: w1,
            flap_link_cm_velocity: v_cm1,
            lag_link_angular_velocity: w2,
            lag_link_cm_velocity: v_cm2,
            root_velocity: root_frame.transpose() * v_attach,
            root_angular_velocity: root_frame.transpose() * w2,
        }
    }

    /// M components → S components.
    pub fn root_in_ship(&self) -> Mat3 {
        self.hub_frame * self.flap_frame * self.lag_frame * self.root_frame
    }

    /// Gravity (inertial components) in the blade root frame M.
    pub fn root_gravity(&self, ship: &ShipFrame, gravity: &Vec3) -> Vec3 {
        (ship.orientation * self.root_in_ship()).transpose() * gravity
    }

    /// Position of the blade root relative to the hub centre, S components.
    pub fn root_position_in_ship(&self, geometry: &HubGeometry) -> Vec3 {
        let e1 = Vec3::x();
        self.hub_frame
            * (geometry.flap_hinge_offset_m * e1
                + self.flap_frame
                    * (geometry.flap_link_length_m * e1
                        + self.lag_frame * (geometry.lag_link_length_m * e1)))
    }
}

/// A rigid link: a uniform solid cylinder along its e1 from the inboard hinge (Table 9.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidLink {
    pub mass_kg: f64,
    pub length_m: f64,
    pub radius_m: f64,
}

impl RigidLink {
    /// Principal inertia about the mass centre, in the link frame.
    pub fn inertia(&self) -> Mat3 {
        let (m, l, r) = (self.mass_kg, self.length_m, self.radius_m);
        let axial = 0.5 * m * r * r;
        let transverse = m * (3.0 * r * r + l * l) / 12.0;
        Mat3::from_diagonal(&Vec3::new(axial, transverse, transverse))
    }

    /// Inboard hinge to mass centre, in the link frame.
    pub fn mass_centre(&self) -> Vec3 {
        Vec3::new(0.5 * self.length_m, 0.0, 0.0)
    }
}

/// `X = [Ω1; V1; Ω2; V2]` of Eq. 3.94: body angular velocities and mass-centre velocities of the
/// flap link (R1 components) and the lead-lag link (R2 components), or their rates.
pub type LinkState = nalgebra::SVector<f64, 12>;

impl LinkKinematics {
    /// `X` of Eq. 3.94 from the chain.
    pub fn link_state(&self) -> LinkState {
        let mut x = LinkState::zeros();
        x.fixed_rows_mut::<3>(0)
            .copy_from(&self.flap_link_angular_velocity);
        x.fixed_rows_mut::<3>(3)
            .copy_from(&self.flap_link_cm_velocity);
        x.fixed_rows_mut::<3>(6)
            .copy_from(&self.lag_link_angular_velocity);
        x.fixed_rows_mut::<3>(9)
            .copy_from(&self.lag_link_cm_velocity);
        x
    }
}

/// Loads on the links besides inertia, in each link's own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkLoads {
    /// Force and moment the blade root exerts on the lead-lag link at the attachment (R2).
    pub root_force: Vec3,
    pub root_moment: Vec3,
    /// Gravity per unit mass in R1 and in R2.
    pub gravity_flap_link: Vec3,
    pub gravity_lag_link: Vec3,
}

/// The inertial wrench `[I·Ω̇ + Ω~IΩ; m(V̇ + Ω~V)]` of one link about its mass centre, split into
/// the part linear in the rates and the rest (Eq. 3.94's `C·Ẋ` and the gyroscopic part of `Q`).
fn inertial_wrench(
    link: &RigidLink,
    w: &Vec3,
    v: &Vec3,
    w_dot: &Vec3,
    v_dot: &Vec3,
) -> ((Vec3, Vec3), (Vec3, Vec3)) {
    let inertia = link.inertia();
    (
        (inertia * w_dot, link.mass_kg * v_dot),
        (w.cross(&(inertia * w)), link.mass_kg * w.cross(v)),
    )
}

/// Partial angular velocities and partial mass-centre velocities of both links with respect to
/// the flap rate β̇ and the lag rate ζ̇ (body components): `[(∂Ω1, ∂V1, ∂Ω2, ∂V2); 2]`.
fn partial_velocities(
    k: &LinkKinematics,
    flap_link: &RigidLink,
    lag_link: &RigidLink,
) -> [[Vec3; 4]; 2] {
    let to_lag = k.lag_frame.transpose();
    let flap_axis = -Vec3::y(); // β turns about −e2 of R1
    let flap_in_lag = to_lag * flap_axis;
    let lag_hinge_in_r1 = Vec3::new(flap_link.length_m, 0.0, 0.0);
    [
        [
            flap_axis,
            flap_axis.cross(&flap_link.mass_centre()),
            flap_in_lag,
            to_lag * flap_axis.cross(&lag_hinge_in_r1) + flap_in_lag.cross(&lag_link.mass_centre()),
        ],
        [
            Vec3::zeros(),
            Vec3::zeros(),
            Vec3::z(),
            Vec3::z().cross(&lag_link.mass_centre()),
        ],
    ]
}

/// Generalized forces of the flap and lag hinge coordinates: Eq. 3.94 projected on the partial
/// velocities of both links (Kane's form of the moment equations about the hinge axes, in which
/// the joint reactions drop out). Returns `(rate part, rest)`: the rate part is linear in the link
/// rates `x_dot` (`Σ ∂·C·Ẋ`), the rest holds the gyroscopic terms minus the applied loads
/// (gravity and the blade root load). Hinge springs, stops and dampers are added by the caller as
/// generalized moments.
pub fn hinge_generalized_forces(
    k: &LinkKinematics,
    flap_link: &RigidLink,
    lag_link: &RigidLink,
    x_dot: &LinkState,
    loads: &LinkLoads,
) -> ([f64; 2], [f64; 2]) {
    let part = |x: &LinkState, at: usize| -> Vec3 { x.fixed_rows::<3>(at).into_owned() };
    let (rate1, gyro1) = inertial_wrench(
        flap_link,
        &k.flap_link_angular_velocity,
        &k.flap_link_cm_velocity,
        &part(x_dot, 0),
        &part(x_dot, 3),
    );
    let (rate2, gyro2) = inertial_wrench(
        lag_link,
        &k.lag_link_angular_velocity,
        &k.lag_link_cm_velocity,
        &part(x_dot, 6),
        &part(x_dot, 9),
    );
    // Applied loads about each mass centre: gravity, and on the lag link the blade root load at
    // the attachment (the link's outboard end).
    let applied1 = (Vec3::zeros(), flap_link.mass_kg * loads.gravity_flap_link);
    let arm = Vec3::new(lag_link.length_m, 0.0, 0.0) - lag_link.mass_centre();
    let applied2 = (
        loads.root_moment + arm.cross(&loads.root_force),
        lag_link.mass_kg * loads.gravity_lag_link + loads.root_force,
    );
    let partials = partial_velocities(k, flap_link, lag_link);
    let mut rate = [0.0; 2];
    let mut rest = [0.0; 2];
    for (q, p) in partials.iter().enumerate() {
        rate[q] = p[0].dot(&rate1.0) + p[1].dot(&rate1.1) + p[2].dot(&rate2.0) + p[3].dot(&rate2.1);
        rest[q] = p[0].dot(&(gyro1.0 - applied1.0))
            + p[1].dot(&(gyro1.1 - applied1.1))
            + p[2].dot(&(gyro2.0 - applied2.0))
            + p[3].dot(&(gyro2.1 - applied2.1));
    }
    (rate, rest)
}

/// The reaction force the hub exerts on the flap link at the flap hinge (R1 components): Newton's
/// law of both links with the blade root load (Eq. 3.94's force rows, the joint reaction
/// `F_R1` of Eq. 3.105 recovered after the solve).
pub fn flap_hinge_reaction(
    k: &LinkKinematics,
    flap_link: &RigidLink,
    lag_link: &RigidLink,
    x_dot: &LinkState,
    loads: &LinkLoads,
) -> Vec3 {
    let part = |x: &LinkState, at: usize| -> Vec3 { x.fixed_rows::<3>(at).into_owned() };
    let momentum1 = flap_link.mass_kg
        * (part(x_dot, 3) + k.flap_link_angular_velocity.cross(&k.flap_link_cm_velocity));
    let momentum2 = lag_link.mass_kg
        * (part(x_dot, 9) + k.lag_link_angular_velocity.cross(&k.lag_link_cm_velocity));
    // Link 2: F_R2 + m2·g + F_root = m2·a2; link 1: F_R1 − C^{R1R2}F_R2 + m1·g = m1·a1.
    let lag_hinge = momentum2 - lag_link.mass_kg * loads.gravity_lag_link - loads.root_force;
    momentum1 - flap_link.mass_kg * loads.gravity_flap_link + k.lag_frame * lag_hinge
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inertial position of the blade root and the orientation of M, for a ship that
    /// translates and turns uniformly about a fixed axis.
    fn pose(g: &HubGeometry, q0: &HingeState, ship_w: Vec3, ship_v: Vec3, t: f64) -> (Vec3, Mat3) {
        let q = HingeState {
            hub_azimuth_rad: q0.hub_azimuth_rad + q0.hub_speed_rad_s * t,
            flap_hinge_angle_rad: q0.flap_hinge_angle_rad + q0.flap_hinge_rate_rad_s * t,
            lag_hinge_angle_rad: q0.lag_hinge_angle_rad + q0.lag_hinge_rate_rad_s * t,
            ..*q0
        };
        let angle = ship_w.norm() * t;
        let ship_orientation =
            nalgebra::Rotation3::from_scaled_axis(ship_w.normalize() * angle).into_inner();
        let k = LinkKinematics::new(g, &ShipFrame::AT_REST, &q);
        // The hub centre moves with `ship_v` (inertial) and the ship turns about it.
        let position = ship_v * t + ship_orientation * k.root_position_in_ship(g);
        (position, ship_orientation * k.root_in_ship())
    }

    #[test]
    fn root_velocities_equal_the_time_derivatives_of_the_chain() {
        let g = HubGeometry {
            flap_hinge_offset_m: 0.05,
            flap_link_length_m: 0.1155,
            lag_link_length_m: 0.1155,
            pitch_rad: 0.05,
        };
        let q = HingeState {
            hub_azimuth_rad: 0.7,
            hub_speed_rad_s: 12.0,
            flap_hinge_angle_rad: 0.2,
            flap_hinge_rate_rad_s: -1.3,
            lag_hinge_angle_rad: -0.1,
            lag_hinge_rate_rad_s: 0.8,
        };
        let ship_w = Vec3::new(0.3, -0.2, 0.1);
        let ship_v = Vec3::new(2.0, -1.0, 0.5);
        let ship = ShipFrame {
            orientation: Mat3::identity(),
            angular_velocity: ship_w,
            hub_velocity: ship_v,
        };
        let k = LinkKinematics::new(&g, &ship, &q);
        let h = 1e-6;
        let (p_plus, c_plus) = pose(&g, &q, ship_w, ship_v, h);
        let (p_minus, c_minus) = pose(&g, &q, ship_w, ship_v, -h);
        let (_, c0) = pose(&g, &q, ship_w, ship_v, 0.0);
        let velocity = (p_plus - p_minus) / (2.0 * h);
        // Ċ = C·ω~ for C: M → I, so ω~ = Cᵀ·Ċ.
        let w_skew = c0.transpose() * (c_plus - c_minus) / (2.0 * h);
        let w = Vec3::new(w_skew[(2, 1)], w_skew[(0, 2)], w_skew[(1, 0)]);
        assert!(
            (c0.transpose() * velocity - k.root_velocity).norm() < 1e-7,
            "{} vs {}",
            c0.transpose() * velocity,
            k.root_velocity
        );
        assert!(
            (w - k.root_angular_velocity).norm() < 1e-7,
            "{w} vs {}",
            k.root_angular_velocity
        );
    }

    #[test]
    fn a_spinning_hub_moves_the_root_toward_the_leading_edge() {
        let g = HubGeometry {
            flap_hinge_offset_m: 0.0,
            flap_link_length_m: 0.1,
            lag_link_length_m: 0.1,
            pitch_rad: 0.0,
        };
        let q = HingeState {
            hub_speed_rad_s: 10.0,
            ..Default::default()
        };
        let k = LinkKinematics::new(&g, &ShipFrame::AT_REST, &q);
        assert!((k.root_velocity - Vec3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
        assert!((k.root_angular_velocity - Vec3::new(0.0, 0.0, 10.0)).norm() < 1e-12);
        let up = LinkKinematics::new(
            &g,
            &ShipFrame::AT_REST,
            &HingeState {
                flap_hinge_angle_rad: 0.1,
                ..q
            },
        );
        assert!(
            up.root_position_in_ship(&g)[2] > 0.0,
            "positive flap lifts the root"
        );
    }
}
