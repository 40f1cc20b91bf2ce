//! Model B (Sec. 5.3): Wagner step response (Eqs 5.16–5.22) and harmonic pitching against
//! Theodorsen and the Jones approximation (Eqs 5.16–5.17).

use bladesail::commands::airfoil::{indicial_step, oscillate};
use bladesail::input::airfoil::Motion;
use bladesail::physics::aero::unsteady::wagner;
use bladesail::physics::aero::{AeroConfig, AeroModel, Airfoil, FitOptions};
use std::f64::consts::PI;

fn naca0012() -> Airfoil {
    Airfoil::Naca0012(FitOptions::default())
}
fn unsteady(noncirculatory: bool) -> AeroConfig {
    AeroConfig {
        kind: AeroModel::Unsteady,
        noncirculatory,
        ..AeroConfig::default()
    }
}

/// C_l/(aα) after a step in α at constant speed, sampled every `ds` semichords up to `s_end`.
fn step_response(ds: f64, s_end: f64) -> Vec<(f64, f64)> {
    indicial_step(
        &naca0012(),
        &unsteady(false),
        1.0,
        50.0,
        2f64.to_radians(),
        ds,
        s_end,
    )
}

/// The response is Wagner's φ(s) = 1 − 0.165e^{−0.0455s} − 0.335e^{−0.3s}
/// (Eq. 5.17): 0.5 at s = 0⁺, 0.879 at s = 10, → 1; insensitive to Δs.
#[test]
fn wagner_step_starts_at_half_and_tends_to_one() {
    let fine = step_response(0.02, 200.0);
    assert!(
        (fine[0].1 - 0.5).abs() < 0.01,
        "φ(0⁺) = {} (Eq. 5.17: 0.5)",
        fine[0].1
    );
    let at = |r: &[(f64, f64)], s: f64| r.iter().find(|p| (p.0 - s).abs() < 1e-9).unwrap().1;
    assert!(
        (at(&fine, 10.0) - 0.879).abs() < 3e-3,
        "φ(10) = {} (Eq. 5.17: 0.879)",
        at(&fine, 10.0)
    );
    assert!((at(&fine, 10.0) - wagner(10.0)).abs() < 3e-3);
    assert!(
        fine.last().unwrap().1 > 0.995,
        "φ(200) = {}",
        fine.last().unwrap().1
    );
    assert!(
        fine.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-12),
        "monotone rise"
    );
    let coarse = step_response(0.2, 10.0);
    assert!(
        (at(&coarse, 10.0) - at(&fine, 10.0)).abs() < 2e-3,
        "Δs refinement changes φ(10) by {}",
        at(&coarse, 10.0) - at(&fine, 10.0)
    );
}

// --- Theodorsen's function C(k) = H1(k)/(H1(k) + i H0(k)), H_n = J_n − i Y_n (small-k series). ---

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

fn bessel_small(x: f64) -> (f64, f64, f64, f64) {
    let h = x / 2.0;
    let (mut j0, mut j1, mut y0s, mut y1s) = (0.0, 0.0, 0.0, 0.0);
    let (mut fact_m, mut harmonic) = (1.0, 0.0);
    for m in 0..20 {
        if m > 0 {
            fact_m *= m as f64;
            harmonic += 1.0 / m as f64;
        }
        let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
        let t0 = sign * h.powi(2 * m) / (fact_m * fact_m);
        let t1 = sign * h.powi(2 * m + 1) / (fact_m * fact_m * (m + 1) as f64);
        j0 += t0;
        j1 += t1;
        y0s -= t0 * harmonic; // Σ (−1)^{m+1} H_m (x/2)^{2m}/(m!)²
                              // ψ(m+1) + ψ(m+2) = −2γ + H_m + H_{m+1}
        y1s += t1 * (-2.0 * EULER_GAMMA + 2.0 * harmonic + 1.0 / (m + 1) as f64);
    }
    let log_term = (h.ln() + EULER_GAMMA) * 2.0 / PI;
    let y0 = log_term * j0 + 2.0 / PI * y0s;
    let y1 = -2.0 / (PI * x) + 2.0 / PI * h.ln() * j1 - y1s / PI;
    (j0, j1, y0, y1)
}

fn cmul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}
fn cdiv(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}

fn theodorsen(k: f64) -> (f64, f64) {
    let (j0, j1, y0, y1) = bessel_small(k);
    let h1 = (j1, -y1);
    let h0 = (j0, -y0);
    // H1 + i H0 = (j1 + y0) + i (j0 − y1)
    cdiv(h1, (h1.0 - h0.1, h1.1 + h0.0))
}

fn jones(k: f64) -> (f64, f64) {
    let term = |a: f64, b: f64| {
        let (re, im) = cdiv((0.0, k), (b, k));
        (a * re, a * im)
    };
    let (t1, t2) = (term(0.165, 0.0455), term(0.335, 0.3));
    (1.0 - t1.0 - t2.0, -t1.1 - t2.1)
}

#[test]
fn theodorsen_function_reference_values() {
    let (j0, j1, y0, y1) = bessel_small(0.1);
    assert!((j0 - 0.997_502).abs() < 1e-6 && (j1 - 0.049_938).abs() < 1e-6);
    assert!((y0 + 1.534_238).abs() < 1e-5 && (y1 + 6.458_951).abs() < 1e-5);
    // Exact Theodorsen 0.870 − 0.156i and Jones (Eq. 5.17) 0.861 − 0.152i at k = 0.074.
    let c = theodorsen(0.074);
    assert!(
        (c.0 - 0.870).abs() < 2e-3 && (c.1 + 0.156).abs() < 2e-3,
        "C(0.074) = {c:?}"
    );
    let j = jones(0.074);
    assert!(
        (j.0 - 0.861).abs() < 2e-3 && (j.1 + 0.152).abs() < 2e-3,
        "Jones C(0.074) = {j:?}"
    );
}

fn pitching(k: f64, noncirculatory: bool) -> (f64, f64, f64) {
    let motion = Motion {
        mach: 0.2,
        alpha_mean_deg: 0.0,
        alpha_amp_deg: 2.0,
        reduced_frequency: k,
        cycles: 6,
        steps_per_cycle: 720,
        speed_of_sound_m_s: 340.0,
        air_density_kg_m3: 1.225,
    };
    let af = naca0012();
    let r = oscillate(&af, &unsteady(noncirculatory), 0.5, &motion);
    (
        r.cl1_amp_ratio.expect("attached flow"),
        r.cl1_phase_deg.expect("attached flow"),
        af.attached_slope_per_rad(0.2),
    )
}

/// First-harmonic lift over the quasi-steady lift a·θ for pitch about c/4 (a_h = −½):
/// Theodorsen H = C(k)(1 + ik) + π(ik − k²/2)/a with the apparent-mass terms,
/// C(k)(1 + ik) without.
fn expected(c: (f64, f64), k: f64, a: f64, noncirculatory: bool) -> (f64, f64) {
    let circ = cmul(c, (1.0, k));
    if noncirculatory {
        (circ.0 - PI * k * k / 2.0 / a, circ.1 + PI * k / a)
    } else {
        circ
    }
}

fn compare(
    k: f64,
    noncirculatory: bool,
    reference: (f64, f64),
    amp_tol: f64,
    phase_tol_deg: f64,
    what: &str,
) {
    let (ratio, phase, a) = pitching(k, noncirculatory);
    let h = expected(reference, k, a, noncirculatory);
    let (amp_ref, phase_ref) = (h.0.hypot(h.1), h.1.atan2(h.0).to_degrees());
    assert!(
        (ratio / amp_ref - 1.0).abs() < amp_tol,
        "{what}, k = {k}: |C_l1|/|C_l,qs| = {ratio}, reference {amp_ref}"
    );
    assert!(
        (phase - phase_ref).abs() < phase_tol_deg,
        "{what}, k = {k}: phase {phase}°, reference {phase_ref}°"
    );
}

/// The brief's target: harmonic pitching at k = 0.1 matches Theodorsen's lift (exact C(k), with
/// apparent mass) within 3 % in magnitude and within 3 % of a radian (1.7°) in phase; the Jones
/// approximation itself differs from the exact C(k) by 0.5 % and 0.6° here.
#[test]
fn harmonic_pitching_at_k_0_1_matches_theodorsen() {
    compare(
        0.1,
        true,
        theodorsen(0.1),
        0.03,
        0.03f64.to_degrees(),
        "exact Theodorsen",
    );
    compare(
        0.1,
        false,
        theodorsen(0.1),
        0.03,
        0.03f64.to_degrees(),
        "exact Theodorsen, circulatory",
    );
}

/// The AMT recursion reproduces the transfer function of its own indicial function (Jones
/// C(k)) closely: that checks the discretisation, not the approximation.
#[test]
fn harmonic_pitching_matches_the_jones_transfer_function() {
    for k in [0.074, 0.1, 0.3] {
        compare(k, false, jones(k), 0.005, 0.3, "Jones C(k)");
        compare(
            k,
            true,
            jones(k),
            0.005,
            0.3,
            "Jones C(k) with apparent mass",
        );
    }
}
