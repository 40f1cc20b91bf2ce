//! The blade-element interface: angle-of-attack convention (Eqs 5.7–5.8 [R]), load
//! resolution (Eqs 5.9–5.11), apparent-mass loads (Eq. 5.27) and the low-speed guard.

use bladesail::physics::aero::{
    section_loads, AeroConfig, AeroModel, AeroState, Airfoil, FitOptions, SectionGeometry,
};
use bladesail::physics::linalg::Vec3;

const RHO: f64 = 1.225;
const SOUND: f64 = 340.0;

fn geom(chord: f64) -> SectionGeometry {
    SectionGeometry::quarter_chord_reference(chord, RHO, SOUND)
}
fn qs() -> AeroConfig {
    AeroConfig::default()
}
fn naca0012() -> Airfoil {
    Airfoil::Naca0012(FitOptions::default())
}
fn loads(config: &AeroConfig, v_rel: Vec3, omega: Vec3) -> bladesail::physics::aero::SectionLoads {
    section_loads(
        config,
        &naca0012(),
        &geom(0.5),
        v_rel,
        omega,
        &mut AeroState::default(),
        0.0,
    )
}

/// Eqs 5.7–5.8: a section moving leading edge first (+e2) through air with a small upward
/// inflow sees a small positive α and lift mostly along +e3.
#[test]
fn forward_flow_with_upward_inflow_gives_small_positive_alpha() {
    let (speed, inflow) = (60.0, 3.0);
    // v_rel = section velocity − wind: section at +speed e2, wind +inflow e3.
    let l = loads(&qs(), Vec3::new(0.0, speed, -inflow), Vec3::zeros());
    let expected = (inflow / speed).atan();
    assert!(
        (l.alpha_rad - expected).abs() < 1e-12,
        "α = {} rad, expected {expected}",
        l.alpha_rad
    );
    assert!(l.alpha_rad > 0.0 && l.alpha_rad < 0.1);
    let mach = speed.hypot(inflow) / SOUND;
    let slope_per_deg = 0.1 / (1.0 - mach * mach).sqrt() - 0.01 * mach; // Eq. 5.2
    assert!(
        (l.cl - slope_per_deg * expected.to_degrees()).abs() < 1e-9,
        "C_l = a α (Eq. 5.3): {}",
        l.cl
    );
    let f = l.force_per_length_n_m;
    assert!(f.z > 0.0, "lift up: f3 = {}", f.z);
    assert!(
        f.z > 10.0 * f.y.abs(),
        "the force is mostly normal to the chord: {f:?}"
    );
    assert!((l.mach - speed.hypot(inflow) / SOUND).abs() < 1e-12);
}

/// α = atan2(V3, −V2) for the four cardinal apparent-wind directions.
#[test]
fn cardinal_wind_directions() {
    // Apparent wind V_app = −v_rel: LE→TE, from below, TE→LE, from above.
    for (v_app, alpha_deg) in [
        (Vec3::new(0.0, -10.0, 0.0), 0.0),
        (Vec3::new(0.0, 0.0, 10.0), 90.0),
        (Vec3::new(0.0, 10.0, 0.0), 180.0),
        (Vec3::new(0.0, 0.0, -10.0), -90.0),
    ] {
        let l = loads(&qs(), -v_app, Vec3::zeros());
        assert!(
            (l.alpha_rad.to_degrees() - alpha_deg).abs() < 1e-9,
            "{v_app:?}: α = {}",
            l.alpha_rad.to_degrees()
        );
    }
    // At α = 0 the drag lies along −e2 and the lift along +e3 (Eq. 5.11).
    let at0 = loads(&qs(), Vec3::new(0.0, 10.0, 0.0), Vec3::zeros());
    assert!(at0.force_per_length_n_m.y < 0.0 && at0.force_per_length_n_m.z.abs() < 1e-12);
    // At α = 90° the drag (C_d = 2.05) lies along +e3.
    let at90 = loads(&qs(), Vec3::new(0.0, 0.0, -10.0), Vec3::zeros());
    let q_c = 0.5 * RHO * 100.0 * 0.5;
    assert!((at90.force_per_length_n_m.z - 2.05 * q_c).abs() < 1e-9);
    // C_m(90°) < 0 (nose down), C_m(270°) > 0 (Eq. 5.6).
    assert!(at90.moment_per_length_nm_m.x < 0.0);
    let at270 = loads(&qs(), Vec3::new(0.0, 0.0, 10.0), Vec3::zeros());
    assert!(at270.moment_per_length_nm_m.x > 0.0);
}

/// Eq. 5.11, component form with the skew angle Φ, against the vector form used in the code.
#[test]
fn force_resolution_matches_eq_5_11() {
    let g = SectionGeometry {
        chord_m: 0.4,
        quarter_chord_m: 0.03,
        three_quarter_chord_m: -0.17,
        air_density_kg_m3: RHO,
        speed_of_sound_m_s: SOUND,
    };
    let af = naca0012();
    for v_rel in [
        Vec3::new(4.0, 30.0, -5.0),
        Vec3::new(-12.0, -20.0, 8.0),
        Vec3::new(2.0, 5.0, -40.0),
    ] {
        let l = section_loads(
            &qs(),
            &af,
            &g,
            v_rel,
            Vec3::zeros(),
            &mut AeroState::default(),
            0.0,
        );
        let v = -v_rel;
        let vm = v.norm();
        let (sin_phi, cos_phi) = (-v.x / vm, v.y.hypot(v.z) / vm);
        let (sa, ca) = l.alpha_rad.sin_cos();
        let c = af.coefficients(l.alpha_rad, l.mach);
        let q = 0.5 * RHO * vm * vm;
        let (lift, drag, m) = (
            q * g.chord_m * c.cl,
            q * g.chord_m * c.cd,
            q * g.chord_m * g.chord_m * c.cm,
        );
        let f = Vec3::new(
            -drag * sin_phi,
            lift * sa - drag * cos_phi * ca,
            lift * ca + drag * cos_phi * sa,
        );
        assert!(
            (l.force_per_length_n_m - f).norm() < 1e-9 * f.norm(),
            "{:?} vs Eq. 5.11 {f:?}",
            l.force_per_length_n_m
        );
        let m1 = m + g.quarter_chord_m * f.z;
        assert!((l.moment_per_length_nm_m.x - m1).abs() < 1e-9 * m1.abs().max(1.0));
        assert!(
            (l.cl - c.cl).abs() < 1e-12
                && (l.cd - c.cd).abs() < 1e-12
                && (l.cm - c.cm).abs() < 1e-12
        );
    }
}

/// The rotation of the section moves its 3/4-chord point: pitching up (Ω1 > 0) raises α by
/// atan(Ω1·c/2 / V) (Eqs 5.7–5.8).
#[test]
fn pitch_rate_enters_through_the_three_quarter_chord_point() {
    let (speed, rate) = (40.0, 2.0);
    let l = loads(&qs(), Vec3::new(0.0, speed, 0.0), Vec3::new(rate, 0.0, 0.0));
    assert!((l.alpha_rad - (rate * 0.25 / speed).atan()).abs() < 1e-12);
}

/// Below V_min the loads are zero and the state is held.
#[test]
fn still_air_gives_zero_loads_and_holds_the_state() {
    let mut config = qs();
    config.kind = AeroModel::LeishmanBeddoes;
    let mut state = AeroState::default();
    let l = section_loads(
        &config,
        &naca0012(),
        &geom(0.5),
        Vec3::new(3.0, 1e-5, 0.0),
        Vec3::zeros(),
        &mut state,
        0.01,
    );
    assert_eq!(l.force_per_length_n_m, Vec3::zeros());
    assert!(l.cl == 0.0 && l.cd == 0.0);
    assert_eq!(state, AeroState::default());
}

/// Eq. 5.27: for pure pitch about c/4 at constant V,
/// L^nc = πρb²(Vθ̇ + bθ̈/2) and M^nc = −πρb³(Vθ̇ + 3bθ̈/8).
#[test]
fn apparent_mass_loads_of_pure_pitch() {
    let mut config = qs();
    config.kind = AeroModel::Unsteady;
    config.noncirculatory = true;
    let mut with_nc = AeroState::default();
    let mut without = AeroState::default();
    let plain = AeroConfig {
        noncirculatory: false,
        ..config
    };
    let (chord, speed, dt) = (0.5, 50.0, 1e-5);
    let b = 0.5 * chord;
    // θ(t) = θ̈0 t²/2 + θ̇0 t around θ = 0: constant θ̈.
    let (rate0, accel) = (3.0, 200.0);
    let af = naca0012();
    let g = geom(chord);
    let mut last = (Vec3::zeros(), Vec3::zeros());
    for j in 0..3 {
        let t = j as f64 * dt;
        let theta = rate0 * t + 0.5 * accel * t * t;
        let rate = rate0 + accel * t;
        let v_rel = Vec3::new(0.0, speed * theta.cos(), -speed * theta.sin());
        let om = Vec3::new(rate, 0.0, 0.0);
        let step = if j == 0 { 0.0 } else { dt };
        let a = section_loads(&config, &af, &g, v_rel, om, &mut with_nc, step);
        let p = section_loads(&plain, &af, &g, v_rel, om, &mut without, step);
        last = (
            a.force_per_length_n_m - p.force_per_length_n_m,
            a.moment_per_length_nm_m - p.moment_per_length_nm_m,
        );
        if j == 2 {
            let rate_now = rate;
            let pi_rho = std::f64::consts::PI * RHO;
            let lift = pi_rho * b * b * (speed * rate_now + 0.5 * b * accel);
            let moment = -pi_rho * b * b * b * (speed * rate_now + 0.375 * b * accel);
            assert!(
                (last.0.z - lift).abs() < 2e-3 * lift.abs(),
                "L^nc = {} vs {lift}",
                last.0.z
            );
            assert!(
                (last.1.x - moment).abs() < 2e-3 * moment.abs(),
                "M^nc = {} vs {moment}",
                last.1.x
            );
        }
    }
    assert!(last.0.z != 0.0);
}

/// Reverse flow: the 173–187° line gives positive C_l for α slightly above 180° and its moment
/// C_m = 0.5 C_l about the quarter chord (Eq. 5.6).
#[test]
fn reverse_flow_through_section_loads() {
    // Section moving trailing edge first (−e2) with air coming down onto it.
    let l = loads(
        &qs(),
        Vec3::new(0.0, -30.0, 30.0 * 5f64.to_radians().tan()),
        Vec3::zeros(),
    );
    let deg = l.alpha_rad.to_degrees();
    assert!((deg + 175.0).abs() < 1e-9, "α = {deg}° (≡ 185°)");
    assert!((l.cl - 0.5).abs() < 1e-9 && (l.cm - 0.25).abs() < 1e-9);
}

/// `density_factor` scales every load (Table 9.4 uses 1.28); `dynamic_pressure = "in-plane"`
/// takes lift from |V_app,23|² while the full option uses |V_app|² (Eq. 5.10 as printed).
#[test]
fn density_factor_and_dynamic_pressure_options() {
    use bladesail::physics::aero::DynamicPressure;
    let v_rel = Vec3::new(-20.0, 40.0, -2.0); // spanwise flow along +e1 relative to the section
    let base = loads(&qs(), v_rel, Vec3::zeros());
    let dense = loads(
        &AeroConfig {
            density_factor: 1.28,
            ..qs()
        },
        v_rel,
        Vec3::zeros(),
    );
    assert!((dense.force_per_length_n_m - 1.28 * base.force_per_length_n_m).norm() < 1e-9);
    let in_plane = loads(
        &AeroConfig {
            dynamic_pressure: DynamicPressure::InPlane,
            ..qs()
        },
        v_rel,
        Vec3::zeros(),
    );
    let lift = |l: &bladesail::physics::aero::SectionLoads| {
        let (s, c) = l.alpha_rad.sin_cos();
        l.force_per_length_n_m.dot(&Vec3::new(0.0, s, c))
    };
    let (v2, v23) = (v_rel.norm_squared(), v_rel.y.hypot(v_rel.z).powi(2));
    assert!(
        (base.alpha_rad - in_plane.alpha_rad).abs() < 1e-12,
        "α is an in-plane angle"
    );
    let ratio = lift(&in_plane) / lift(&base);
    let mach_effect = in_plane.cl / base.cl; // the slope a(M) also sees the smaller Mach number
    assert!(
        (ratio - v23 / v2 * mach_effect).abs() < 1e-9,
        "lift ratio {ratio}"
    );
    assert!(in_plane.mach < base.mach);
}
