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
        let root_frame = crate::model::beam::twist_frame(geometry.pitch_rad);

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
