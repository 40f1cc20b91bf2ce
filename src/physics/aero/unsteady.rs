//! Attached-flow unsteady aerodynamics (Sec. 5.3): the shed-wake lag of the circulatory lift by
//! the Arbitrary Motion Theorem with the Jones approximation of Wagner's function, and the
//! non-circulatory (apparent-mass) loads of Eq. 5.27.

use super::AeroState;

/// Eqs 5.16–5.17: Jones's approximation φ(s) = 1 − A1 e^{−b1 s} − A2 e^{−b2 s}.
pub const WAGNER_A1: f64 = 0.165;
pub const WAGNER_B1: f64 = 0.0455;
pub const WAGNER_A2: f64 = 0.335;
pub const WAGNER_B2: f64 = 0.3;

/// Wagner's indicial lift function (Jones approximation, Eq. 5.17).
pub fn wagner(s: f64) -> f64 {
    1.0 - WAGNER_A1 * (-WAGNER_B1 * s).exp() - WAGNER_A2 * (-WAGNER_B2 * s).exp()
}

/// One deficiency-function update of Eqs 5.19–5.20: exact exponential decay over Δs and a
/// Simpson-weighted input increment.
#[inline]
fn deficiency(previous: f64, amplitude: f64, rate: f64, ds: f64, dw: f64) -> f64 {
    let half = (-0.5 * rate * ds).exp();
    let full = half * half;
    previous * full + amplitude * dw / 6.0 * (1.0 + 4.0 * half + full)
}

/// Advances the Wagner–Jones deficiency functions X, Y of `state` by one step and returns the
/// effective angle of attack α_eff (rad).
///
/// * `v_flow`: the flow speed at this step; `ds`: the step in semichords (Eq. 5.13).
/// * `sin_alpha`, `cos_alpha`: the 3/4-chord angle of attack. The downwash is
///   w = V sin α (Eq. 5.14 with the 3/4-chord angle, so no separate α̇ term).
///
/// Eq. 5.23 gives α_eff = asin(w_eff/V); the form used here, atan2(w_eff, V cos α), is the same
/// for attached forward flow to O(α²·lag) and stays continuous through 90° and in reverse flow
/// (there α_eff lies near 180°) [I].
pub(crate) fn effective_angle(
    state: &mut AeroState,
    v_flow: f64,
    sin_alpha: f64,
    cos_alpha: f64,
    ds: f64,
) -> f64 {
    let w = v_flow * sin_alpha;
    // Eq. 5.21 in its direct-difference form Δw = w_j − w_{j−1}.
    let dw = w - state.w_prev;
    state.x_lag = deficiency(state.x_lag, WAGNER_A1, WAGNER_B1, ds, dw);
    state.y_lag = deficiency(state.y_lag, WAGNER_A2, WAGNER_B2, ds, dw);
    state.w_prev = w;
    // Eq. 5.22
    let w_eff = w - state.x_lag - state.y_lag;
    w_eff.atan2(v_flow * cos_alpha)
}

/// Inputs of the non-circulatory loads, all in the section frame B.
pub(crate) struct ApparentMassInput {
    pub rho: f64,
    pub chord_m: f64,
    /// Theodorsen's a_h: reference axis aft of mid-chord in semichords.
    pub a_h: f64,
    /// Normal velocity of the air relative to the reference axis, w0 = V sin α0 (+e3).
    pub w0: f64,
    /// Chordwise air speed relative to the reference axis, LE → TE positive.
    pub u: f64,
    /// Pitch rate θ̇ = Ω·e1 (nose-up positive).
    pub pitch_rate: f64,
    pub dt_s: f64,
}

/// Eq. 5.27 ([R] grouping): apparent-mass normal force per length (+e3) and quarter-chord moment
/// per length (nose-up +), with ẇ0 and θ̈ as backward differences over the step. Updates the
/// previous values in `state`; returns zero on the first call (no history yet).
pub(crate) fn apparent_mass(state: &mut AeroState, inp: &ApparentMassInput) -> (f64, f64) {
    let started = state.started > 0.5 && inp.dt_s > 0.0;
    let (w0_dot, theta_ddot) = if started {
        (
            (inp.w0 - state.w0_prev) / inp.dt_s,
            (inp.pitch_rate - state.pitch_rate_prev) / inp.dt_s,
        )
    } else {
        (0.0, 0.0)
    };
    state.w0_prev = inp.w0;
    state.pitch_rate_prev = inp.pitch_rate;
    let b = 0.5 * inp.chord_m;
    let pi_rho = std::f64::consts::PI * inp.rho;
    let lift = pi_rho * b * b * (w0_dot - b * inp.a_h * theta_ddot);
    let moment = -pi_rho
        * b
        * b
        * b
        * (0.5 * w0_dot + 0.5 * inp.u * inp.pitch_rate + b * (0.125 - 0.5 * inp.a_h) * theta_ddot);
    (lift, moment)
}
