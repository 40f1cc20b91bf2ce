//! Leishman–Beddoes dynamic stall on top of the attached unsteady model (Sec. 5.4, App. D.2),
//! with the thesis's regime logic: L-B inside the forward (|α| ≤ 20°) and reverse-flow
//! (|α − 180°| ≤ 20°) windows, the quasi-steady Model A outside them and after full vortex
//! shedding until reattachment.
//!
//! Reverse flow runs the same update on the mirrored section [I]: the section is turned upside
//! down about e1, which maps α to α_r = α − 180° and leaves the lift and drag directions and the
//! e1 moment unchanged; the aerodynamic quarter chord is then the geometric 3/4 chord, so the
//! moment about the geometric c/4 gains 0.5·C_N (consistent with C_m = 0.5 C_l in 173–187°).
//!
//! Discrete flags (LE separation, full separation) act with a one-step lag: the loads of a step
//! use the flags of the state it started from; the updated flags go into the new state. So a
//! Newton iteration on one step never sees them switch.

use super::airfoil::{Airfoil, Coefficients};
use super::AeroState;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Table D.1 constants (nominal M = 0.3, used at all Mach numbers) and the [U] choices of
/// docs/aerodynamics.md.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LbConstants {
    /// Pressure lag time constant T_p (semichords).
    pub t_p: f64,
    /// Separation-point fit constants S1, S2 (rad).
    pub s1: f64,
    pub s2: f64,
    /// Reverse-flow static-stall angle α2 (rad), replacing α1 in reverse flow.
    pub alpha2: f64,
    /// Break-angle hysteresis Δα1 (rad, Eqs D.3–D.6).
    pub d_alpha1: f64,
    /// Boundary-layer lag T_f (semichords).
    pub t_f: f64,
    /// Moment constants K0, K1, K2 and exponent m (Eq. 5.35).
    pub k0: f64,
    pub k1: f64,
    pub k2: f64,
    pub m: f64,
    /// Vortex lift decay T_v (semichords).
    pub t_v: f64,
    /// Chord-force recovery factor η (Eq. 5.36).
    pub eta: f64,
    /// Vortex passage time T_vl (semichords). Missing from Table D.1: 7 as in L-B 1989 [I].
    pub t_vl: f64,
    /// Rate of the vortex clock τ_v per semichord travelled: 1 [R]; some variants use 0.45.
    pub tau_v_rate: f64,
    /// Critical normal force C_N1 for LE separation in forward flow. `None` (default, [R]): the
    /// quasi-steady C_l at the static-stall angle α1 at the local Mach number (≈1.18 for the
    /// NACA 0012 at M = 0.3, 0.85 for the 64A010). Reverse flow always uses C_l(180° + α2) = 0.7.
    pub cn1: Option<f64>,
}

impl Default for LbConstants {
    fn default() -> Self {
        LbConstants {
            t_p: 1.7,
            s1: 0.0524,
            s2: 0.0401,
            alpha2: 0.1222,
            d_alpha1: 0.0367,
            t_f: 3.0,
            k0: 0.0025,
            k1: -0.135,
            k2: 0.04,
            m: 2.0,
            t_v: 6.0,
            eta: 0.95,
            t_vl: 7.0,
            tau_v_rate: 1.0,
            cn1: None,
        }
    }
}

/// Half-width of the forward and reverse L-B windows (App. D.2: 0–20°, 340–360°, 160–200°).
const WINDOW_RAD: f64 = 20.0 * PI / 180.0;

/// Kirchhoff separation point f(α) (Eqs 5.30–5.31), for |α| in rad and break angle α1*.
#[inline]
fn separation_point(abs_alpha: f64, alpha1: f64, lb: &LbConstants) -> f64 {
    if abs_alpha <= alpha1 {
        1.0 - 0.3 * ((abs_alpha - alpha1) / lb.s1).exp()
    } else {
        0.04 + 0.66 * ((alpha1 - abs_alpha) / lb.s2).exp()
    }
}

/// The lagged increment `d·e^{−Δs/T} + (x − x_prev)·e^{−Δs/2T}` of Eqs 5.29 and 5.33.
#[inline]
fn lag(d: f64, x: f64, x_prev: f64, ds: f64, t: f64) -> f64 {
    let half = (-0.5 * ds / t).exp();
    d * half * half + (x - x_prev) * half
}

/// Angle wrapped to (−π, π].
#[inline]
pub(crate) fn wrap_pi(a: f64) -> f64 {
    a - 2.0 * PI * ((a + PI) / (2.0 * PI)).ceil() + 2.0 * PI
}

/// What one L-B step needs from the kinematics and the attached model.
#[derive(Clone, Copy)]
pub(crate) struct LbInput {
    pub mach: f64,
    /// Geometric 3/4-chord angle of attack, (−π, π].
    pub alpha: f64,
    /// Effective angle from the AMT (Eq. 5.23), (−π, π].
    pub alpha_eff: f64,
    /// Non-circulatory normal-force coefficient (+e3); 0 when not modelled.
    pub cn_nc: f64,
    /// Step in semichords (Eq. 5.13).
    pub ds: f64,
}

/// One L-B step: the section coefficients about the geometric quarter chord; advances `state`.
pub(crate) fn step(
    airfoil: &Airfoil,
    lb: &LbConstants,
    input: &LbInput,
    state: &mut AeroState,
) -> Coefficients {
    let LbInput {
        mach,
        alpha,
        alpha_eff,
        cn_nc,
        ds,
    } = *input;
    let first = state.started < 0.5;
    let reverse = alpha.abs() > 0.5 * PI;
    // Reduced (mirrored) angles in [−π/2, π/2].
    let to_reduced = |a: f64| if reverse { wrap_pi(a - PI) } else { a };
    let alpha_r = to_reduced(alpha);
    let alpha_e = to_reduced(alpha_eff);
    let alpha_r_prev = if first {
        alpha_r
    } else {
        to_reduced(state.alpha_prev)
    };
    let (slope, alpha1, cn1) = if reverse {
        let a2 = lb.alpha2;
        (
            airfoil.reverse_slope_per_rad(mach),
            a2,
            airfoil.coefficients(PI + a2, mach).cl,
        )
    } else {
        let a1 = airfoil.stall_angle_rad(mach);
        (
            airfoil.attached_slope_per_rad(mach),
            a1,
            lb.cn1.unwrap_or_else(|| airfoil.coefficients(a1, mach).cl),
        )
    };
    let nc = if reverse { -cn_nc } else { cn_nc };

    // Eqs 5.28–5.29: lagged normal force, LE separation criterion.
    let cn_c = slope * alpha_e;
    let cn = cn_c + nc;
    let cn_prev = if first { cn } else { state.cn_prev };
    state.d_p = lag(state.d_p, cn, cn_prev, ds, lb.t_p);
    state.cn_prev = cn;
    let cn_lag = cn - state.d_p;

    // Eqs 5.30–5.33, D.3–D.6: TE separation with break-angle hysteresis when unloading.
    let unloading = alpha_r.abs() < alpha_r_prev.abs();
    let f_now = separation_point(alpha_r.abs(), alpha1, lb);
    let d_alpha1 = if unloading {
        lb.d_alpha1 * (1.0 - f_now).max(0.0).sqrt().sqrt()
    } else {
        0.0
    };
    let f_prime = separation_point((cn_lag / slope).abs(), alpha1 - d_alpha1, lb);
    let f_prev = if first { f_prime } else { state.f_prev };
    state.d_f = lag(state.d_f, f_prime, f_prev, ds, lb.t_f);
    state.f_prev = f_prime;
    let f2 = (f_prime - state.d_f).clamp(0.0, 1.0);
    let sf = f2.sqrt();

    // Eqs 5.34–5.36: separated-flow normal, chord and moment coefficients.
    let cn_f = slope * 0.25 * (1.0 + sf) * (1.0 + sf) * alpha_e;
    let cc_f = lb.eta * slope * alpha_e * alpha_e * sf;
    let cm_f = (lb.k0 + lb.k1 * (1.0 - f2) + lb.k2 * (PI * f2.powf(lb.m)).sin()) * cn_f;

    // Eqs 5.37–5.42: LE vortex lift, accumulated until the vortex has passed the trailing edge.
    let cv = cn_c * (1.0 - 0.25 * (1.0 + sf) * (1.0 + sf));
    let cv_prev = if first { cv } else { state.cv_prev };
    state.cn_vortex = if state.tau_v < lb.t_vl {
        lag(state.cn_vortex, cv, cv_prev, ds, lb.t_v)
    } else {
        lag(state.cn_vortex, 0.0, 0.0, ds, lb.t_v)
    };
    state.cv_prev = cv;
    let cp_v = 0.2 * (1.0 - (PI * (state.tau_v / lb.t_vl).min(1.0)).cos());
    let cn_total = cn_f + state.cn_vortex;
    let cm_total = cm_f - cp_v * state.cn_vortex;

    let le_old = state.le_separated > 0.5;
    let full_old = state.fully_separated > 0.5;
    let in_window = alpha_r.abs() <= WINDOW_RAD;
    let coefficients = if in_window && !full_old {
        // Eqs 5.43–5.45 in the (mirrored) section; viscous drag from the static curve at the
        // window centre (C_d0 forward, 0.01 in reverse flow for the fits) [I].
        let (sin_r, cos_r) = alpha_r.sin_cos();
        let centre = if reverse { PI } else { 0.0 };
        Coefficients {
            cl: cn_total * cos_r + cc_f * sin_r,
            cd: cn_total * sin_r - cc_f * cos_r + airfoil.coefficients(centre, mach).cd,
            cm: cm_total + if reverse { 0.5 * cn_total } else { 0.0 },
        }
    } else {
        airfoil.coefficients(alpha, mach)
    };

    // Flag updates for the next step (the regime state machine, App. D.2).
    let mut tau = if le_old {
        state.tau_v + lb.tau_v_rate * ds
    } else {
        state.tau_v
    };
    let mut le = le_old;
    if !le_old && cn_lag.abs() > cn1 {
        le = true;
        tau = 0.0;
    }
    let mut full = full_old || (le && tau >= lb.t_vl);
    if (le || full) && cn_lag.abs() < cn1 && unloading {
        le = false;
        full = false;
        tau = 0.0;
        state.cn_vortex = 0.0;
    }
    state.tau_v = tau;
    state.le_separated = f64::from(u8::from(le));
    state.fully_separated = f64::from(u8::from(full));
    state.alpha_prev = alpha;
    coefficients
}
