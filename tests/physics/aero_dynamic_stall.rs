//! Model C (Leishman–Beddoes, Sec. 5.4, Table D.1): dynamic-stall hysteresis and the attached
//! and reverse-flow limits.

use bladesail::commands::airfoil::{oscillate, AirfoilReport};
use bladesail::input::airfoil::Motion;
use bladesail::physics::aero::{
    section_loads, AeroConfig, AeroModel, AeroState, Airfoil, FitOptions, SectionGeometry,
};
use bladesail::physics::linalg::Vec3;

fn lb() -> AeroConfig {
    AeroConfig {
        kind: AeroModel::LeishmanBeddoes,
        ..AeroConfig::default()
    }
}

fn cycle(airfoil: &Airfoil, mean: f64, amp: f64, k: f64, mach: f64) -> AirfoilReport {
    let motion = Motion {
        mach,
        alpha_mean_deg: mean,
        alpha_amp_deg: amp,
        reduced_frequency: k,
        cycles: 4,
        steps_per_cycle: 720,
        speed_of_sound_m_s: 340.0,
        air_density_kg_m3: 1.225,
    };
    oscillate(airfoil, &lb(), 0.5, &motion)
}

/// Fig. 5.6: NACA 0012, α = 10.3° + 8.1° sin ωt, k = 0.075, M = 0.379. The
/// normal force overshoots the static maximum, the moment breaks nose-down near maximum α, and
/// the downstroke carries less normal force than the upstroke (a hysteresis loop).
#[test]
fn deep_stall_cycle_overshoots_the_static_maximum_with_hysteresis() {
    let r = cycle(
        &Airfoil::Naca0012(FitOptions::default()),
        10.3,
        8.1,
        0.075,
        0.379,
    );
    assert!(
        r.cn_max > 1.1 * r.cn_static_max,
        "peak C_n {} must exceed the static maximum {} (Fig. 5.6)",
        r.cn_max,
        r.cn_static_max
    );
    // Smoke-test range of a reconstruction with Table D.1's constants: C_N,max ≈ 1.4–1.6,
    // C_M,min ≈ −0.1…−0.2.
    assert!((1.2..2.2).contains(&r.cn_max), "C_n,max = {}", r.cn_max);
    // Loop: ∮ C_n dα over the cycle, and upstroke vs downstroke at the same α.
    let area = r.loop_area();
    assert!(area > 0.01, "clockwise hysteresis loop, area {area}");
    for deg in [12.0, 14.0, 15.0] {
        let (up, down) = r.cn_on_strokes(deg);
        assert!(up > down + 0.05, "C_n at {deg}°: up {up} down {down}");
    }
}

/// The nose-down moment break of Fig. 5.6 depends on C_N1 (Eqs 5.28–5.29): with the
/// L-B 1989 value C_N1 = 1.45 the vortex travels over the chord before the switch to Model A and
/// C_m drops to ≈ −0.2 (smoke-test range −0.1 … −0.2); with the default (static C_l at α1, 1.10 at
/// M = 0.379) it stays near the static value.
#[test]
fn moment_break_with_the_lb_1989_critical_normal_force() {
    let motion = Motion {
        mach: 0.379,
        alpha_mean_deg: 10.3,
        alpha_amp_deg: 8.1,
        reduced_frequency: 0.075,
        cycles: 4,
        steps_per_cycle: 720,
        speed_of_sound_m_s: 340.0,
        air_density_kg_m3: 1.225,
    };
    let airfoil = Airfoil::Naca0012(FitOptions::default());
    let mut config = lb();
    config.lb.cn1 = Some(1.45);
    let strong = oscillate(&airfoil, &config, 0.5, &motion);
    let default = oscillate(&airfoil, &lb(), 0.5, &motion);
    assert!(
        (-0.25..-0.1).contains(&strong.cm_min),
        "C_m,min = {} with C_N1 = 1.45",
        strong.cm_min
    );
    let static_min = airfoil.coefficients(18.4f64.to_radians(), 0.379).cm;
    assert!(
        default.cm_min < static_min + 0.01,
        "default C_m,min {} vs static {static_min}",
        default.cm_min
    );
}

/// Fig. 5.4: NACA 0012, α = 2.1° + 8.2° sin ωt, k = 0.074, M = 0.383, attached:
/// C_n within ±10 % of the reconstruction's −0.53 … 0.96, with a thin loop.
#[test]
fn attached_cycle_of_fig_5_4() {
    let r = cycle(
        &Airfoil::Naca0012(FitOptions::default()),
        2.1,
        8.2,
        0.074,
        0.383,
    );
    let cn_min = r.cn.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        (r.cn_max - 0.96).abs() < 0.096,
        "C_n,max = {} (reconstruction: 0.96 ± 10 %)",
        r.cn_max
    );
    assert!(
        (cn_min + 0.53).abs() < 0.053,
        "C_n,min = {cn_min} (reconstruction: −0.53 ± 10 %)"
    );
}

fn steady(config: &AeroConfig, airfoil: &Airfoil, alpha_deg: f64) -> (f64, f64) {
    let g = SectionGeometry::quarter_chord_reference(0.5, 1.225, 340.0);
    let a = alpha_deg.to_radians();
    let v = Vec3::new(0.0, 80.0 * a.cos(), -80.0 * a.sin());
    let mut state = AeroState::default();
    let mut l = section_loads(config, airfoil, &g, v, Vec3::zeros(), &mut state, 0.0);
    for _ in 0..2000 {
        l = section_loads(config, airfoil, &g, v, Vec3::zeros(), &mut state, 1e-3);
    }
    (l.cl, l.cm)
}

/// Held at a small angle, L-B settles on the static attached curve, forward and in reverse flow
/// (mirrored section, α2 = 7°, slope 0.1/deg; C_m = 0.5 C_l about c/4 as in Eq. 5.6).
#[test]
fn steady_attached_limits_forward_and_reverse() {
    for airfoil in [
        Airfoil::Naca0012(FitOptions::default()),
        Airfoil::Naca64a010(FitOptions::default()),
    ] {
        for deg in [3.0, -4.0, 183.0, 177.0] {
            let (cl, cm) = steady(&lb(), &airfoil, deg);
            let (qs, _) = steady(&AeroConfig::default(), &airfoil, deg);
            assert!(
                (cl - qs).abs() < 0.06 * qs.abs(),
                "{}: C_l({deg}°) L-B {cl} vs static {qs}",
                airfoil.name()
            );
            if deg > 90.0 {
                assert!(
                    (cm - 0.5 * cl).abs() < 0.02 * cl.abs() + 2e-3,
                    "reverse C_m = {cm}, C_l = {cl}"
                );
            }
        }
    }
}

/// Outside the L-B windows (20°–160°) the model is the quasi-steady Model A.
#[test]
fn deep_stall_outside_the_windows_is_quasi_steady() {
    let airfoil = Airfoil::Naca0012(FitOptions::default());
    for deg in [45.0, 90.0, 135.0, -60.0] {
        let (cl, cm) = steady(&lb(), &airfoil, deg);
        let (qs, qs_m) = steady(&AeroConfig::default(), &airfoil, deg);
        assert!(
            (cl - qs).abs() < 1e-9 && (cm - qs_m).abs() < 1e-9,
            "{deg}°: {cl} vs {qs}"
        );
    }
}
