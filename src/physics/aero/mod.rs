//! Two-dimensional blade-element aerodynamics (Ch. 5, App. D;
//! docs/aerodynamics.md): static airfoil curves over the full circle, and three load models
//! selectable per case — nonlinear quasi-steady, indicial unsteady (Wagner/Jones AMT with
//! optional apparent-mass loads), and Leishman–Beddoes dynamic stall.
//!
//! Frame: the deformed section frame B, e1 along the span (outboard), e2 chordwise toward the
//! leading edge, e3 = e1 × e2 (up). With the apparent wind V_app (air relative to the section,
//! at the 3/4-chord point), the angle of attack is α = atan2(V_app·e3, −V_app·e2) (Eqs
//! 5.7–5.8 [R], the reading Eq. 5.11's signs need): air moving LE → TE with an upward component
//! gives a small positive α.
//!
//! One aerodynamic station per beam element, at its midpoint (the midpoint values of Eq. 4.7). A
//! station's history lives in an [`AeroState`] (plain `f64` fields, so a GPU port can mirror it as
//! SoA arrays). The rotor calls [`section_loads`] once per station and step: with a copy of the
//! committed state inside Newton iterations, and keeps the updated state when the step is accepted.

pub mod airfoil;
pub mod dynamic_stall;
pub mod table;
pub mod unsteady;

pub use airfoil::{Airfoil, CmReverseFit, Coefficients, FitOptions};
pub use dynamic_stall::LbConstants;
pub use table::AirfoilTable;

use crate::physics::linalg::Vec3;
use airfoil::Angle;
use serde::{Deserialize, Serialize};

/// The aerodynamic load model of a case.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum AeroModel {
    /// Nonlinear quasi-steady (Model A, Eqs 5.2–5.11): static coefficients at the 3/4-chord α,
    /// reverse flow and the Mach effect on stall included. The thesis's choice in Chs 8–9.
    #[default]
    #[serde(rename = "quasi-steady")]
    QuasiSteady,
    /// Indicial unsteady (Model B, Sec. 5.3): the 3/4-chord downwash lagged by Wagner's function
    /// (Jones approximation, AMT recursion Eqs 5.19–5.22); the static curve is read at the
    /// effective angle and rotated by α − α_eff (Eqs 5.23–5.26).
    #[serde(rename = "unsteady")]
    Unsteady,
    /// Model B plus Leishman–Beddoes dynamic stall (Model C, Sec. 5.4, Table D.1), with the
    /// reverse-flow window and the switch to Model A after vortex shedding. The thesis's
    /// "unsteady model" of Ch. 7.
    #[serde(rename = "leishman-beddoes")]
    LeishmanBeddoes,
}

impl AeroModel {
    pub fn name(self) -> &'static str {
        match self {
            AeroModel::QuasiSteady => "quasi-steady",
            AeroModel::Unsteady => "unsteady",
            AeroModel::LeishmanBeddoes => "leishman-beddoes",
        }
    }
}

/// Which speed makes the dynamic pressure of lift and moment (Eq. 5.10) [U].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DynamicPressure {
    /// The full 3-D |V_app| in L, D and m (Eq. 5.10 as printed; default).
    #[default]
    Full,
    /// Sweep independence: |V_app,23| (the in-plane part) for lift, moment, Mach number and
    /// aerodynamic time; the drag keeps the full |V_app|² along V_app.
    InPlane,
}

/// Aerodynamic options of a case; `[model]` in `bladesail airfoil` files.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AeroConfig {
    pub kind: AeroModel,
    /// Multiplies the air density (Table 9.4 uses ρ_air × 1.28 in Ch. 9); default 1.
    pub density_factor: f64,
    pub dynamic_pressure: DynamicPressure,
    /// Add the apparent-mass loads of Eq. 5.27 (unsteady and L-B models only). Default off:
    /// the thesis found them negligible and its Ch. 7 "unsteady model" omits them.
    pub noncirculatory: bool,
    /// Add m3 = −y_c/4·f1, the lag moment of the spanwise drag about the reference line; the
    /// thesis omits it (default off).
    pub spanwise_drag_moment: bool,
    /// L-B constants (Table D.1 defaults).
    pub lb: LbConstants,
}

impl Default for AeroConfig {
    fn default() -> Self {
        AeroConfig {
            kind: AeroModel::QuasiSteady,
            density_factor: 1.0,
            dynamic_pressure: DynamicPressure::Full,
            noncirculatory: false,
            spanwise_drag_moment: false,
            lb: LbConstants::default(),
        }
    }
}

/// A blade element's section, as the aerodynamics sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionGeometry {
    pub chord_m: f64,
    /// Quarter-chord point along e2 from the reference point, y_c/4 (0 for a c/4 reference line).
    pub quarter_chord_m: f64,
    /// Three-quarter-chord point along e2, y_3c/4 (−c/2 for a c/4 reference line).
    pub three_quarter_chord_m: f64,
    pub air_density_kg_m3: f64,
    /// 340 m/s when the temperature is not given (the thesis states none).
    pub speed_of_sound_m_s: f64,
}

impl SectionGeometry {
    /// A section whose reference line lies at the quarter chord.
    pub fn quarter_chord_reference(
        chord_m: f64,
        air_density_kg_m3: f64,
        speed_of_sound_m_s: f64,
    ) -> Self {
        SectionGeometry {
            chord_m,
            quarter_chord_m: 0.0,
            three_quarter_chord_m: -0.5 * chord_m,
            air_density_kg_m3,
            speed_of_sound_m_s,
        }
    }
}

/// Loads per unit span on one section, at the reference point, in B.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionLoads {
    pub force_per_length_n_m: Vec3,
    pub moment_per_length_nm_m: Vec3,
    /// 3/4-chord angle of attack, (−π, π].
    pub alpha_rad: f64,
    pub mach: f64,
    /// Coefficients of the total load (non-circulatory part included): lift along
    /// (0, sin α, cos α), drag along V_app, moment about the quarter chord; 0 when the section
    /// is below [`V_MIN_M_S`].
    pub cl: f64,
    pub cd: f64,
    pub cm: f64,
}

/// Per-station history of the unsteady models; all zero before the first call. Plain `f64`
/// fields (flags are 0/1) so that a batch can hold them as arrays.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct AeroState {
    /// 1 once the first call has set the "previous" values (the start is steady).
    pub started: f64,
    /// Flow speed at the last step (trapezoidal aerodynamic time, Eq. 5.13).
    pub v_flow_prev: f64,
    /// 3/4-chord downwash at the last step.
    pub w_prev: f64,
    /// Wagner–Jones deficiency functions X, Y (Eqs 5.19–5.20), m/s.
    pub x_lag: f64,
    pub y_lag: f64,
    /// Normal velocity at the reference axis and pitch rate at the last step (Eq. 5.27).
    pub w0_prev: f64,
    pub pitch_rate_prev: f64,
    /// L-B: 3/4-chord α at the last step (rad).
    pub alpha_prev: f64,
    /// L-B pressure lag: C_n at the last step and its deficiency D_p (Eqs 5.28–5.29).
    pub cn_prev: f64,
    pub d_p: f64,
    /// L-B boundary-layer lag: f' at the last step and its deficiency D_f (Eqs 5.32–5.33).
    pub f_prev: f64,
    pub d_f: f64,
    /// L-B vortex: C_v at the last step, the vortex lift C_N^v, and the vortex clock τ_v.
    pub cv_prev: f64,
    pub cn_vortex: f64,
    pub tau_v: f64,
    /// L-B flags (0/1): leading-edge separation has begun; the vortex has passed (Model A).
    pub le_separated: f64,
    pub fully_separated: f64,
}

/// Below this in-plane apparent-wind speed the loads are zero and the state is held (α is
/// undefined).
pub const V_MIN_M_S: f64 = 1e-3;

/// The aerodynamic loads on one section over one step of length `dt_s` ending now.
///
/// * `v_rel_b`: velocity of the section reference point relative to the air, in B (section
///   velocity minus wind velocity, both in B).
/// * `omega_b`: section angular velocity in B.
/// * `state`: the station's history at the start of the step; on return, at its end. A first
///   call on a zero state initialises it to steady flow (use `dt_s = 0` there).
///
/// Kinematics (Eqs 5.7–5.8 [R]): V_app = −(v_rel + Ω × y_3c/4) at the 3/4 chord;
/// α = atan2(V_app·e3, −V_app·e2). Loads (Eqs 5.9–5.11): coefficients at that α, forces at the
/// quarter chord, f = L (0, sin α, cos α) + D V_app/|V_app|, m1 = m_c/4 + y_c/4·f3. In the unsteady
/// models the AMT downwash is V sin α at the 3/4 chord, with no separate α̇ term (§5.3), and the
/// apparent-mass pitch rate is Ω·e1.
pub fn section_loads(
    config: &AeroConfig,
    airfoil: &Airfoil,
    geom: &SectionGeometry,
    v_rel_b: Vec3,
    omega_b: Vec3,
    state: &mut AeroState,
    dt_s: f64,
) -> SectionLoads {
    let y34 = Vec3::new(0.0, geom.three_quarter_chord_m, 0.0);
    let v_app = -(v_rel_b + omega_b.cross(&y34));
    let v23 = v_app.y.hypot(v_app.z);
    if v23 < V_MIN_M_S {
        return SectionLoads::default();
    }
    let v_full = v_app.norm();
    let alpha = Angle {
        rad: v_app.z.atan2(-v_app.y),
        sin: v_app.z / v23,
        cos: -v_app.y / v23,
    };
    let v_flow = match config.dynamic_pressure {
        DynamicPressure::Full => v_full,
        DynamicPressure::InPlane => v23,
    };
    let mach = v_flow / geom.speed_of_sound_m_s;
    let rho = geom.air_density_kg_m3 * config.density_factor;
    let c = geom.chord_m;
    let first = state.started < 0.5;
    let ds = if first {
        0.0
    } else {
        (v_flow + state.v_flow_prev) * dt_s / c
    };

    let (coefficients, nc_lift, nc_moment) = match config.kind {
        AeroModel::QuasiSteady => (airfoil.coefficients_at(alpha, mach), 0.0, 0.0),
        AeroModel::Unsteady | AeroModel::LeishmanBeddoes => {
            if first {
                state.w_prev = v_flow * alpha.sin;
            }
            let alpha_eff = unsteady::effective_angle(state, v_flow, alpha.sin, alpha.cos, ds);
            let (nc_lift, nc_moment) = if config.noncirculatory {
                unsteady::apparent_mass(
                    state,
                    &unsteady::ApparentMassInput {
                        rho,
                        chord_m: c,
                        a_h: (geom.quarter_chord_m + geom.three_quarter_chord_m) / c,
                        w0: -v_rel_b.z,
                        u: v_rel_b.y,
                        pitch_rate: omega_b.x,
                        dt_s,
                    },
                )
            } else {
                (0.0, 0.0)
            };
            let coefficients = if config.kind == AeroModel::Unsteady {
                effective_flow_coefficients(airfoil, alpha, alpha_eff, mach)
            } else {
                let q_lift = 0.5 * rho * v_flow * v_flow;
                dynamic_stall::step(
                    airfoil,
                    &config.lb,
                    &dynamic_stall::LbInput {
                        mach,
                        alpha: alpha.rad,
                        alpha_eff,
                        cn_nc: nc_lift / (q_lift * c),
                        ds,
                    },
                    state,
                )
            };
            (coefficients, nc_lift, nc_moment)
        }
    };
    state.v_flow_prev = v_flow;
    state.started = 1.0;

    // Eq. 5.10
    let q_lift = 0.5 * rho * v_flow * v_flow;
    let q_drag = 0.5 * rho * v_full * v_full;
    let lift_dir = Vec3::new(0.0, alpha.sin, alpha.cos);
    let drag_dir = v_app / v_full;
    // Eq. 5.11 in vector form, plus the apparent-mass normal force.
    let mut force =
        q_lift * c * coefficients.cl * lift_dir + q_drag * c * coefficients.cd * drag_dir;
    force.z += nc_lift;
    let y4 = geom.quarter_chord_m;
    let m_c4 = q_lift * c * c * coefficients.cm + nc_moment;
    let moment = Vec3::new(
        m_c4 + y4 * force.z,
        0.0,
        if config.spanwise_drag_moment {
            -y4 * force.x
        } else {
            0.0
        },
    );
    SectionLoads {
        force_per_length_n_m: force,
        moment_per_length_nm_m: moment,
        alpha_rad: alpha.rad,
        mach,
        cl: force.dot(&lift_dir) / (q_lift * c),
        cd: force.dot(&drag_dir) / (q_drag * c),
        cm: m_c4 / (q_lift * c * c),
    }
}

/// Model B coefficients (Eqs 5.24–5.26): the static curve read at α_eff gives the loads in the
/// effective-flow frame; rotating them by α − α_eff into the geometric wind frame turns part of
/// the lift into the lag-induced drag. In the linear range this is C_l = a α_eff cos(α − α_eff),
/// C_d,ind = a α_eff sin(α − α_eff) of Eqs 5.24–5.26, with the static viscous drag added [I].
fn effective_flow_coefficients(
    airfoil: &Airfoil,
    alpha: Angle,
    alpha_eff: f64,
    mach: f64,
) -> Coefficients {
    let e = airfoil.coefficients(alpha_eff, mach);
    let (s, c) = (alpha.rad - alpha_eff).sin_cos();
    Coefficients {
        cl: e.cl * c - e.cd * s,
        cd: e.cd * c + e.cl * s,
        cm: e.cm,
    }
}
