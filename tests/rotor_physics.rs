//! The articulated rotor's physics checks of issue #3 ("Must show"): spin-up to the steady
//! solution, the rigid-blade coning limit, resting on the droop stop, energy conservation of the
//! free articulated blade, ship acceleration as gravity and a rolled deck, and the drop test of
//! Ch. 4 §4.6 (`02-solver.md` §3.6).

use bladesail::batch::case::Case;
use bladesail::model::rotor::RotorModel;
use bladesail::solver::rotor_solver::{energy, BladeLane, RotorState, RotorTransient};
use std::path::{Path, PathBuf};

const G: f64 = 9.80665;

/// A scratch folder for this test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-rotor-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A test rotor: the IATR's section constants (Eq. 9.2, 9.4, 9.5) on a straight 1.3 m blade,
/// Table 9.3's links, the flap hinge `offset_m` from the hub centre.
struct TestRotor {
    hinges: &'static str,
    offset_m: f64,
    collective_deg: f64,
    flap_damper_nms: f64,
    lag_damper_nms: f64,
    /// Multiplies the section stiffness (not the inertia).
    stiffness_factor: f64,
    omega_max_rad_s: f64,
    /// A `[stops]` table body, or none.
    stops: Option<&'static str>,
    /// Structural damping η = δ.
    damping: f64,
    elements: usize,
}

impl Default for TestRotor {
    fn default() -> Self {
        TestRotor {
            hinges: "flap-lag",
            offset_m: 0.0,
            collective_deg: 0.0,
            flap_damper_nms: 0.0,
            lag_damper_nms: 0.0,
            stiffness_factor: 1.0,
            omega_max_rad_s: 60.0,
            stops: None,
            damping: 0.0,
            elements: 10,
        }
    }
}

const BLADE_M: f64 = 1.3;
const LINK_M: f64 = 0.1155;

impl TestRotor {
    fn toml(&self) -> String {
        let s = self.stiffness_factor;
        let radius = self.offset_m + 2.0 * LINK_M + BLADE_M;
        let stops = self
            .stops
            .map_or(String::new(), |body| format!("[stops]\n{body}\n"));
        format!(
            r#"name = "test"
radius_m = {radius}
blades = 3
omega_max_rad_s = {omega}

[hub]
hinges = "{hinges}"
flap_hinge_offset_m = {offset}
collective_deg = {collective}
flap_damper_nms = {fd}
lag_damper_nms = {ld}
flap_link = {{ length_m = {LINK_M}, radius_m = 0.0231, mass_kg = 0.4584 }}
lag_link = {{ length_m = {LINK_M}, radius_m = 0.0231, mass_kg = 0.4584 }}

{stops}
[damping]
eta = {eta}
delta = {eta}

[[segment]]
length_m = {BLADE_M}
elements = {n}
[segment.section]
ea_n = {ea}
gj_nm2 = {gj}
ei_flap_nm2 = {eif}
ei_lag_nm2 = {eil}
mass_per_length_kg_m = 0.3969
i_flap_kg_m = 0.0184e-3
i_lag_kg_m = 0.2585e-3
"#,
            omega = self.omega_max_rad_s,
            hinges = self.hinges,
            offset = self.offset_m,
            collective = self.collective_deg,
            fd = self.flap_damper_nms,
            ld = self.lag_damper_nms,
            eta = self.damping,
            n = self.elements,
            ea = 5.1734e6 * s,
            gj = 21.0032 * s,
            eif = 245.17193 * s,
            eil = 2.593e3 * s,
        )
    }
}

/// A case around a rotor file; `rest` holds the manoeuvre, numerics and anything else.
fn case(dir: &Path, rotor_toml: &str, rest: &str) -> Case {
    let rotor = dir.join("rotor.toml");
    std::fs::write(&rotor, rotor_toml).unwrap();
    let text = format!("rotor = {:?}\n{rest}", rotor.display().to_string());
    Case::parse(&dir.join("case.toml"), &text).unwrap_or_else(|e| panic!("{e}"))
}

/// `(S, J)`: the first moment about the flap hinge of the links and the blade (x along the
/// undeformed blade line from the hinge), and `J = ∫(I_zz − I_xx)` about the hinge in the flap
/// link's axes (the centrifugal stiffness of the rigid blade).
fn hinge_moments(rotor: &RotorModel) -> (f64, f64) {
    let h = &rotor.hub;
    let (l1, l2) = (h.flap_link.length_m, h.lag_link.length_m);
    let cylinder = |m: f64, r: f64, l: f64, from: f64| {
        let c = from + 0.5 * l;
        (m * c, m * (3.0 * r * r + l * l) / 12.0 + m * c * c - 0.5 * m * r * r)
    };
    let (s1, j1) = cylinder(h.flap_link.mass_kg, h.flap_link.radius_m, l1, 0.0);
    let (s2, j2) = cylinder(h.lag_link.mass_kg, h.lag_link.radius_m, l2, l1);
    let blade = &rotor.blade;
    let (mut sb, mut jb) = (0.0, 0.0);
    for k in 0..blade.element_count() {
        let (a, b) = (l1 + l2 + blade.node_arc_m[k], l1 + l2 + blade.node_arc_m[k + 1]);
        let mu = blade.mass_per_length[k];
        // The section's own I_zz − I_xx per length is −i_flap (the 3×3 inertia's 1-1 entry is
        // i_flap + i_lag, its 3-3 entry i_lag): read i_flap from the inertia matrix.
        let inertia = &blade.elements[k].inertia;
        let i_flap = inertia[(3, 3)] - inertia[(5, 5)];
        sb += mu * 0.5 * (b * b - a * a);
        jb += mu * (b * b * b - a * a * a) / 3.0 - i_flap * (b - a);
    }
    (s1 + s2 + sb, j1 + j2 + jb)
}

/// A rigid blade's coning angle at speed Ω under gravity, flap hinge at `e` from the shaft:
/// the moment balance about the hinge, `g·S·cos β = −Ω²·sin β·(J·cos β + e·S)`, i.e.
/// `tan β = −g·S / (Ω²·(J·cos β + e·S))` (small β: `β = −g·S / (Ω²·(J + e·S))`).
fn rigid_coning(s: f64, j: f64, e: f64, omega: f64) -> f64 {
    let mut beta = -G * s / (omega * omega * (j + e * s));
    for _ in 0..50 {
        beta = (-G * s / (omega * omega * (j * beta.cos() + e * s))).atan();
    }
    beta
}

#[test]
fn a_rigid_blade_cones_at_the_analytic_angle() {
    // 10 elements lump each element's mass at its midpoint (the box scheme), which underrates
    // ∫m·x² by Σ m·Δ³/12: 0.14 % in β here; 40 elements bring it to 0.01 %.
    for (elements, tolerance) in [(10, 3e-3), (40, 3e-4)] {
        let dir = scratch(&format!("rigid-{elements}"));
        let rotor = TestRotor {
            hinges: "flap",
            offset_m: 0.05,
            stiffness_factor: 1e4,
            omega_max_rad_s: 15.0,
            elements,
            ..Default::default()
        };
        let c = case(
            &dir,
            &rotor.toml(),
            "[manoeuvre]\nprofile = \"constant\"\nomega_rad_s = 15.0\n[numerics]\ndt_s = 1e-3\nt_end_s = 1.0\n",
        );
        let lane = BladeLane::new(&c.rotor, &c.inputs, 0);
        let state = lane.equilibrium(0.0).unwrap();
        let (s, j) = hinge_moments(&c.rotor);
        let expected = rigid_coning(s, j, 0.05, 15.0);
        let got = state.flap_angle_rad();
        assert!(
            ((got - expected) / expected).abs() < tolerance,
            "{elements} elements: coning {:.5}° vs rigid-blade {:.5}°",
            got.to_degrees(),
            expected.to_degrees()
        );
        // Without the hinge offset term the prediction is measurably different: the check sees it.
        let no_offset = rigid_coning(s, j, 0.0, 15.0);
        assert!(((no_offset - expected) / expected).abs() > 1e-2);
    }
}

#[test]
fn at_rest_the_blade_sits_on_the_droop_stop_by_its_weight() {
    let root = env!("CARGO_MANIFEST_DIR");
    let c = Case::load(&Path::new(root).join("sweeps/cases/iatr-engage-vacuum.toml")).unwrap();
    let stops = c.rotor.hub.stops.unwrap();
    let k_rot = stops.law.stiffness_n_m * stops.law.contact_arm_m.powi(2);
    let (s, _) = hinge_moments(&c.rotor);
    for blade in 0..c.rotor.blades {
        let lane = BladeLane::new(&c.rotor, &c.inputs, blade);
        let state = lane.equilibrium(0.0).unwrap();
        let beta = state.flap_angle_rad();
        // The weight moment of links and blade about the flap hinge, with the arm shortened by
        // cos β (the elastic sag changes it only at second order in the slope).
        let predicted = G * s * beta.cos() / k_rot;
        let penetration = stops.flap.lower_rad - beta;
        assert!(
            ((penetration - predicted) / predicted).abs() < 2e-3,
            "blade {blade}: droop − β = {penetration:.4e} rad, weight/stiffness predicts {predicted:.4e}"
        );
        let sample = lane.sample(&state);
        assert!(
            (sample.stop_penetration_m - stops.law.contact_arm_m * penetration).abs() < 1e-12,
            "penetration at the contact point is r·(droop − β)"
        );
        assert_eq!(state.lag_angle_rad(), 0.0, "lag held at zero at rest");
    }
}

/// Marches `lane` from `state` by `dt` to `t_end`, calling `each` after every step.
fn march<'l, 'a>(
    lane: &'l BladeLane<'a>,
    state: RotorState,
    dt: f64,
    t_end: f64,
    mut each: impl FnMut(&RotorTransient<'l, 'a>),
) -> RotorState {
    let mut transient = RotorTransient::new(lane, state);
    let steps = ((t_end - transient.state.time_s) / dt).round() as usize;
    for _ in 0..steps {
        transient
            .advance(dt)
            .unwrap_or_else(|e| panic!("at t = {}: {e}", transient.state.time_s));
        each(&transient);
    }
    transient.state
}

#[test]
fn a_spin_up_from_rest_ends_in_the_steady_solution() {
    let dir = scratch("spinup");
    let rotor = TestRotor {
        flap_damper_nms: 20.0,
        lag_damper_nms: 20.0,
        damping: 1e-3,
        stops: Some(
            "droop_deg = -1.0\nflap_deg = 1.0\nlag_deg = -12.0\nlead_deg = 12.0\nstiffness_n_m = 1e7\n",
        ),
        ..Default::default()
    };
    let c = case(
        &dir,
        &rotor.toml(),
        "[manoeuvre]\nprofile = \"engage\"\nomega_max_rad_s = 60.0\nstart_s = 0.5\nduration_s = 2.0\n\
         [numerics]\ndt_s = 1e-3\nt_end_s = 6.0\nrho_inf = 0.0\n",
    );
    let lane = BladeLane::new(&c.rotor, &c.inputs, 0);
    let start = lane.equilibrium(0.0).unwrap();
    assert!(lane.steady_residual(&start) < 1e-6);
    let end = march(&lane, start, 1e-3, 6.0, |_| {});
    let steady = lane.equilibrium(end.time_s).unwrap();
    let residual = lane.steady_residual(&end);
    let (f_end, m_end) = end.root_load();
    let (f_steady, m_steady) = steady.root_load();
    eprintln!(
        "spin-up: steady residual {residual:.2e}; β {:.6}° vs {:.6}°, ζ {:.2e}° vs {:.2e}°; \
         |ΔF0| {:.2e} N of {:.1} N, |ΔM0| {:.2e} N·m",
        end.flap_angle_rad().to_degrees(),
        steady.flap_angle_rad().to_degrees(),
        end.lag_angle_rad().to_degrees(),
        steady.lag_angle_rad().to_degrees(),
        (f_end - f_steady).norm(),
        f_steady.norm(),
        (m_end - m_steady).norm(),
    );
    assert!(residual < 1e-5, "steady residual at the end {residual:.2e}");
    assert!((end.flap_angle_rad() - steady.flap_angle_rad()).abs() < 1e-6);
    assert!((end.lag_angle_rad() - steady.lag_angle_rad()).abs() < 1e-6);
    assert!((f_end - f_steady).norm() < 1e-5 * f_steady.norm());
    assert!((m_end - m_steady).norm() < 1e-4);
    // The state at rest is far from the steady one: the check is not trivially met.
    let rest = lane.equilibrium(0.0).unwrap();
    assert!(lane.steady_residual(&RotorState { inputs: end.inputs, ..rest }) > 1e-2);
}

#[test]
fn a_free_articulated_blade_conserves_energy_with_the_energy_conserving_scheme() {
    let dir = scratch("energy");
    let rotor = TestRotor {
        collective_deg: 10.0,
        offset_m: 0.3,
        ..Default::default()
    };
    // A short hub kick (0 → 20 rad/s → 0 over 0.1 s) sets the blade turning about its hinges
    // and vibrating; afterwards the hub is at rest and no load acts: no gravity, no dampers, no
    // stops, no structural damping.
    let rest = "[manoeuvre]\nprofile = \"table\"\ntime_s = [0.0, 0.05, 0.1, 10.0]\n\
                omega_rad_s = [0.0, 20.0, 0.0, 0.0]\n[ship]\ngravity_m_s2 = 0.0\n";
    let mut drift = Vec::new();
    for (dt, rho) in [(1e-3, 1.0), (5e-4, 1.0), (1e-3, 0.5)] {
        let c = case(
            &dir,
            &rotor.toml(),
            &format!(
                "{rest}[numerics]\ndt_s = {dt}\nt_end_s = 1.0\nrho_inf = {rho}\naveraging = \"state-averaged\"\n"
            ),
        );
        let lane = BladeLane::new(&c.rotor, &c.inputs, 0);
        let start = lane.held_equilibrium(0.0, 0.0).unwrap();
        let kicked = march(&lane, start, dt, 0.1, |_| {});
        let e0 = energy(&c.rotor, &kicked);
        let lag0 = kicked.lag_angle_rad();
        let mut worst: f64 = 0.0;
        let end = march(&lane, kicked, dt, 1.0, |t| {
            worst = worst.max((energy(&c.rotor, &t.state) - e0).abs() / e0);
        });
        let e_end = energy(&c.rotor, &end);
        eprintln!(
            "Δt = {dt}, ρ∞ = {rho}: E(0.1 s) = {e0:.5e} J, max |ΔE|/E = {worst:.2e}, \
             E(1 s)/E(0.1 s) − 1 = {:.2e}; ζ {:.1}° → {:.1}°, β(1 s) = {:.2}°",
            e_end / e0 - 1.0,
            lag0.to_degrees(),
            end.lag_angle_rad().to_degrees(),
            end.flap_angle_rad().to_degrees(),
        );
        // The blade swings about the lag hinge by ~120° and flaps: a nonlinear check.
        assert!((end.lag_angle_rad() - lag0).abs() > 1.0 && end.flap_angle_rad().abs() > 1e-3);
        drift.push((worst, e_end / e0 - 1.0));
    }
    // The beam rows of the state-averaged scheme at ρ∞ = 1 are the implicit midpoint rule
    // (energy conserving to round-off for the beam alone); the hub rows are trapezoidal
    // (Z-averaged form), whose energy error is O(Δt²): 1.6e-4 at Δt = 1e-3, 3.6e-5 at 5e-4.
    assert!(drift[0].0 < 3e-4, "Δt = 1e-3: max drift {:.2e}", drift[0].0);
    assert!(
        drift[0].0 / drift[1].0 > 3.0,
        "second order: {:.2e} → {:.2e}",
        drift[0].0,
        drift[1].0
    );
    // ρ∞ < 1 dissipates.
    assert!(drift[2].1 < -10.0 * drift[0].0, "ρ∞ = 0.5 dissipates: {:.2e}", drift[2].1);
}
