//! The articulated rotor's physics checks of issue #3 ("Must show"): spin-up to the steady
//! solution, the rigid-blade coning limit, resting on the droop stop, energy conservation of the
//! free articulated blade, ship acceleration as gravity and a rolled deck, and the drop test of
//! Ch. 4 §4.6 (Fig. 4.11).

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
        (
            m * c,
            m * (3.0 * r * r + l * l) / 12.0 + m * c * c - 0.5 * m * r * r,
        )
    };
    let (s1, j1) = cylinder(h.flap_link.mass_kg, h.flap_link.radius_m, l1, 0.0);
    let (s2, j2) = cylinder(h.lag_link.mass_kg, h.lag_link.radius_m, l2, l1);
    let blade = &rotor.blade;
    let (mut sb, mut jb) = (0.0, 0.0);
    for k in 0..blade.element_count() {
        let (a, b) = (
            l1 + l2 + blade.node_arc_m[k],
            l1 + l2 + blade.node_arc_m[k + 1],
        );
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
    assert!(
        lane.steady_residual(&RotorState {
            inputs: end.inputs,
            ..rest
        }) > 1e-2
    );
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
    assert!(
        drift[2].1 < -10.0 * drift[0].0,
        "ρ∞ = 0.5 dissipates: {:.2e}",
        drift[2].1
    );
}

/// The IATR (`sweeps/rotors/iatr.toml`) engaging from rest on its droop stops; `extra` adds
/// case tables.
fn iatr_case(dir: &Path, extra: &str, gravity: f64) -> Case {
    iatr_case_at(dir, extra, gravity, 0.0)
}

/// The one-blade IATR case with the blade starting at `initial_azimuth_deg`.
fn iatr_case_at(dir: &Path, extra: &str, gravity: f64, initial_azimuth_deg: f64) -> Case {
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    let text = format!(
        "rotor = {:?}\n[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.3\n\
         initial_azimuth_deg = {initial_azimuth_deg}\n[ship]\ngravity_m_s2 = {gravity}\n\
         [numerics]\ndt_s = 1e-3\nt_end_s = 2.0\n{extra}",
        rotor.display().to_string()
    );
    Case::parse(&dir.join("case.toml"), &text).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_constant_upward_ship_acceleration_acts_as_more_gravity() {
    let dir = scratch("heave");
    let a = 0.5 * G;
    // heave = a·t²/2 with its rate a·t: the record's cubic Hermite pieces are exact for it.
    let mut csv = String::from(
        "t,surge,sway,heave,roll,pitch,yaw,surge_rate,sway_rate,heave_rate,roll_rate,pitch_rate,yaw_rate\n",
    );
    for i in 0..=40 {
        let t = 0.1 * i as f64;
        csv += &format!("{t},0,0,{},0,0,0,0,0,{},0,0,0\n", 0.5 * a * t * t, a * t);
    }
    std::fs::write(dir.join("heave.csv"), csv).unwrap();
    let heaving = iatr_case(
        &dir,
        "[ship_motion]\nsource = \"record\"\nfile = \"heave.csv\"\n",
        G,
    );
    let heavier = iatr_case(&dir, "", G + a);
    let lane_a = BladeLane::new(&heaving.rotor, &heaving.inputs, 0);
    let lane_b = BladeLane::new(&heavier.rotor, &heavier.inputs, 0);
    // Both start from rest on the stops under g and feel g + a from t = 0+ (the ship starts
    // accelerating; the other's gravity steps up).
    let start = lane_a.equilibrium(0.0).unwrap();
    let history = |lane: &BladeLane| {
        let mut out = Vec::new();
        march(lane, start.clone(), 1e-3, 2.0, |t| {
            out.push(lane.sample(&t.state))
        });
        out
    };
    let (ha, hb) = (history(&lane_a), history(&lane_b));
    // Largest differences before the blade starts rattling on its stops (t < 1.1 s) and over
    // the whole run. The two start-ups differ by O(a·Δt): the scheme's rates start at zero, so
    // the record's growing inertial velocity enters through them while the gravity step does
    // not. That excites an undamped elastic flap vibration of ~0.07 mm at the tip (the IATR
    // has no structural damping), and the stop contacts after 1.1 s amplify the difference.
    let worst = |until: f64, get: fn(&bladesail::records::BladeSample) -> f64| {
        ha.iter()
            .zip(hb.iter())
            .filter(|(x, _)| x.time_s < until)
            .fold((0.0f64, 0.0f64), |(d, r), (x, y)| {
                (d.max((get(x) - get(y)).abs()), r.max(get(y).abs()))
            })
    };
    let (flap_early, flap_range) = worst(1.1, |s| s.flap_angle_deg);
    let (tip_early, tip_range) = worst(1.1, |s| s.tip_total_pct_r);
    let (flap_all, _) = worst(f64::INFINITY, |s| s.flap_angle_deg);
    let (tip_all, _) = worst(f64::INFINITY, |s| s.tip_total_pct_r);
    eprintln!(
        "heave a = {a:.3} m/s² vs gravity g + a: max |Δβ| {flap_early:.2e}° before 1.1 s, \
         {flap_all:.2e}° to 2 s (of {flap_range:.3}°); max |Δtip| {tip_early:.2e} / {tip_all:.2e} %R \
         (of {tip_range:.3} %R)"
    );
    assert!(flap_early < 2e-4 * flap_range && tip_early < 3e-3 * tip_range);
    assert!(flap_all < 1e-2 * flap_range && tip_all < 1e-2 * tip_range);
    // The extra weight is visible: the tip hangs lower than under g alone.
    let still = iatr_case(&dir, "", G);
    let lane_g = BladeLane::new(&still.rotor, &still.inputs, 0);
    let g_tip = lane_g
        .sample(&lane_g.equilibrium(0.0).unwrap())
        .tip_total_pct_r;
    assert!(
        hb[200].tip_total_pct_r < g_tip - 0.1,
        "{} vs {g_tip}",
        hb[200].tip_total_pct_r
    );
}

#[test]
fn a_rolled_deck_tilts_the_rest_state_as_the_geometry_predicts() {
    // At rest on the droop stops the stop carries the weight moment about the flap hinge,
    // S·(−g_S·n) with n the flap link's normal: rolling the deck by φ turns g_S = C^{SI}(0,0,−g)
    // = (0, −g·sin φ, −g·cos φ), so for a blade at azimuth ψ and flap angle β,
    // −g_S·n = g·(cos φ·cos β − sin φ·sin β·sin ψ).
    let dir = scratch("roll");
    let roll = 10f64.to_radians();
    let level = iatr_case(&dir, "", G);
    let droop = level.rotor.hub.stops.unwrap().flap.lower_rad;
    let lane = BladeLane::new(&level.rotor, &level.inputs, 0);
    let beta_level = lane.equilibrium(0.0).unwrap().flap_angle_rad();
    let pen_level = droop - beta_level;
    let mut pens = Vec::new();
    // The one blade at the three azimuths of a three-bladed hub.
    for initial_azimuth_deg in [0.0, 120.0, 240.0] {
        let rolled = iatr_case_at(
            &dir,
            "[ship_motion]\nsource = \"constant\"\nroll_deg = 10.0\n",
            G,
            initial_azimuth_deg,
        );
        let lane = BladeLane::new(&rolled.rotor, &rolled.inputs, 0);
        let state = lane.equilibrium(0.0).unwrap();
        let (beta, psi) = (state.flap_angle_rad(), state.inputs.hub.psi_rad);
        let predicted = pen_level * (roll.cos() * beta.cos() - roll.sin() * beta.sin() * psi.sin())
            / beta_level.cos();
        let pen = droop - beta;
        eprintln!(
            "roll 10°, ψ = {:.0}°: droop − β = {pen:.6e} rad, predicted {predicted:.6e} (level {pen_level:.6e})",
            psi.to_degrees()
        );
        assert!(((pen - predicted) / (pen_level - predicted)).abs() < 0.05);
        pens.push((psi, pen));
    }
    // The azimuth term (sin β·sin φ ≈ 3e-3 of the moment) is resolved: the blade at ψ = 120°
    // and at ψ = 240° differ by the predicted amount.
    let diff = pens[1].1 - pens[2].1;
    let predicted = -pen_level * roll.sin() * droop.sin() * (pens[1].0.sin() - pens[2].0.sin());
    assert!(
        ((diff - predicted) / predicted).abs() < 0.1,
        "{diff:.3e} vs {predicted:.3e}"
    );
}

/// The drop-test rotor of Ch. 4 §4.6: the Table C.2 aluminium blade (1 m, 10 elements) on a
/// flap hinge. The thesis gives no hinge offset, link or stop data: a 2 cm flap link at the
/// shaft (a 10 g cylinder; the lag link is locked), droop stop at 0°, a stiff stop
/// (1e7 N/m at 2 cm: k·r² = 4000 N·m/rad) without damping, as the thesis's "arbitrarily high"
/// stiffness and c = 0.
const DROP_ROTOR: &str = r#"name = "drop-test"
radius_m = 1.04
blades = 1
omega_max_rad_s = 10.0

[hub]
hinges = "flap"
flap_link = { length_m = 0.02, radius_m = 0.005, mass_kg = 0.01 }
lag_link = { length_m = 0.02, radius_m = 0.005, mass_kg = 0.01 }

[stops]
droop_deg = 0.0
flap_deg = 30.0
lag_deg = -10.0
lead_deg = 10.0
stiffness_n_m = 1.0e7
retraction = { kind = "never" }

[[segment]]
length_m = 1.0
elements = 10
[segment.section]
ea_n = 6.359e6
gj_nm2 = 11.096
ei_flap_nm2 = 7.379
ei_lag_nm2 = 1.206e5
mass_per_length_kg_m = 0.25
i_flap_kg_m = 6.601e-8
i_lag_kg_m = 1.079e-3
"#;

#[test]
fn the_drop_test_falls_onto_the_droop_stop_and_rebounds() {
    let dir = scratch("drop");
    // λ∞ = −0.3 (ρ∞ = 0.7), Δt = 1e-4 s (Ch. 4 §4.6).
    let c = case(
        &dir,
        DROP_ROTOR,
        "[manoeuvre]\nprofile = \"constant\"\nomega_rad_s = 0.0\n\
         [numerics]\ndt_s = 1e-4\nt_end_s = 0.6\nrho_inf = 0.7\n",
    );
    let lane = BladeLane::new(&c.rotor, &c.inputs, 0);
    let start_angle = 9.7f64.to_radians();
    let start = lane.held_equilibrium(0.0, start_angle).unwrap();
    assert!((start.flap_angle_rad() - start_angle).abs() < 1e-8);
    let start_tip = lane.sample(&start).tip_elastic_pct_r;
    // A rigid blade released at 9.7° reaches 0° after t with J·β̈ = −g·S·cos β.
    let (s, j) = hinge_moments(&c.rotor);
    let (mut beta, mut rate, mut t_rigid) = (start_angle, 0.0, 0.0);
    while beta > 0.0 {
        rate -= 1e-6 * G * s * beta.cos() / j;
        beta += 1e-6 * rate;
        t_rigid += 1e-6;
    }
    let mut contact: Option<f64> = None;
    let mut rebound = f64::NEG_INFINITY;
    let mut deepest: f64 = 0.0;
    march(&lane, start, 1e-4, 0.6, |t| {
        let sample = lane.sample(&t.state);
        if sample.stop_penetration_m > 0.0 && contact.is_none() {
            contact = Some(sample.time_s);
        }
        if contact.is_some() {
            rebound = rebound.max(sample.flap_angle_deg);
            deepest = deepest.max(sample.stop_penetration_m);
        }
    });
    let contact = contact.expect("the blade reaches the droop stop");
    eprintln!(
        "drop test: tip sag held {start_tip:.2} %R; first contact at {contact:.4} s (rigid blade \
         {t_rigid:.4} s); deepest penetration {deepest:.2e} m; highest flap angle after contact \
         {rebound:.3}°"
    );
    // The elastic blade reaches the stop earlier than a rigid one (0.124 s against 0.155 s):
    // released, its held sag springs back and speeds the hinge down. Within 30 %.
    assert!(contact > 0.7 * t_rigid && contact < 1.3 * t_rigid);
    assert!(
        rebound > 0.5,
        "the hinge comes back up off the stop: {rebound:.3}°"
    );
    assert!(rebound < 9.7, "no energy is created: {rebound:.3}°");
}
