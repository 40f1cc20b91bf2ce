//! The generalized-α beam in time: energy conservation of the implicit midpoint variant,
//! dissipation, second-order accuracy and the gravity-release frequencies of Table 4.1.

use crate::common;

use bladesail::model::beam::BeamModel;
use bladesail::physics::linalg::Vec3;
use bladesail::solver::beam_solver::{BeamProblem, RootMotion, Transient};
use bladesail::solver::beam_system::TipLoad;
use bladesail::solver::gen_alpha::Averaging;
use bladesail::solver::modal::modes;
use bladesail::solver::newton::NewtonOptions;
use bladesail::solver::recovery::DisplacementRule;

fn problem(model: BeamModel, gravity: Vec3, tip_moment: Vec3) -> BeamProblem {
    let n = model.element_count();
    BeamProblem {
        model,
        root: RootMotion::default(),
        tip: TipLoad {
            moment: tip_moment,
            ..Default::default()
        },
        distributed: vec![(Vec3::zeros(), Vec3::zeros()); n],
        gravity,
        newton: NewtonOptions::default(),
        displacement_rule: DisplacementRule::Midpoint,
    }
}

/// The Epps–Chandra strip bent by a tip moment to a tip rotation of about 0.6 rad (with a
/// lag component so that the motion is three-dimensional), then released.
fn released(free: &BeamProblem, rho_inf: f64, averaging: Averaging) -> Transient<'_> {
    let bent = problem(
        common::epps_chandra(0.0),
        Vec3::zeros(),
        Vec3::new(0.3, 3.5, 40.0),
    );
    let start = bent.steady(0.0, 4, None).unwrap();
    Transient::new(free, rho_inf, averaging, start)
}

fn free_strip() -> BeamProblem {
    problem(common::epps_chandra(0.0), Vec3::zeros(), Vec3::zeros())
}

#[test]
fn implicit_midpoint_conserves_the_discrete_energy_of_a_large_free_vibration() {
    // Eq. 4.13 with C_E = 0: state-averaged, ρ∞ = 1 (λ∞ = −1), undamped, load-free: E constant to
    // round-off (a prototype reached 1.4e-15 over 500 steps).
    let p = free_strip();
    let mut run = released(&p, 1.0, Averaging::StateAveraged);
    run.advance(1e-3).unwrap(); // the step in which the tip moment is removed does work
    let e0 = p.energy(&run.state);
    assert!(e0 > 1e-3, "the release stores energy ({e0})");
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        run.advance(1e-3).unwrap();
        worst = worst.max((p.energy(&run.state) - e0).abs() / e0);
    }
    assert!(worst < 1e-10, "relative energy drift {worst:e}");
}

#[test]
fn asymptotic_annihilation_dissipates_energy_on_average() {
    // ρ∞ = 0: bounded, and decaying on average (not per step: Ch. 4 §4.6, case 2(b)).
    let p = free_strip();
    let mut run = released(&p, 0.0, Averaging::ZAveraged);
    run.advance(1e-3).unwrap();
    let e0 = p.energy(&run.state);
    let mut energies = Vec::new();
    for _ in 0..500 {
        run.advance(1e-3).unwrap();
        energies.push(p.energy(&run.state));
    }
    let max = energies.iter().cloned().fold(0.0, f64::max);
    assert!(
        max <= e0 * (1.0 + 1e-3),
        "bounded: max {max} vs initial {e0}"
    );
    let late: f64 = energies[400..].iter().sum::<f64>() / 100.0;
    let early: f64 = energies[..100].iter().sum::<f64>() / 100.0;
    assert!(
        late < early,
        "decays on average: early mean {early}, late mean {late}"
    );
    assert!(late < e0, "loses energy overall");
}

/// Tip u3 at `t_end` under a smooth (sin²) tip flap follower pulse of 0.2 s from rest.
fn tip_flap_after(dt: f64, t_end: f64, rho_inf: f64, averaging: Averaging) -> f64 {
    let p = problem(common::epps_chandra(0.0), Vec3::zeros(), Vec3::zeros());
    let start = p.rigid_state(0.0, false);
    let pulse = |t: f64| {
        let s = (std::f64::consts::PI * (t / 0.2).min(1.0)).sin();
        TipLoad {
            force: Vec3::new(0.0, 0.0, 0.05 * s * s),
            ..Default::default()
        }
    };
    let mut run = Transient::new(&p, rho_inf, averaging, start).with_tip_schedule(pulse);
    let steps = (t_end / dt).round() as usize;
    for _ in 0..steps {
        run.advance(dt).unwrap();
    }
    p.shape(&run.state).tip_displacement_m()[2]
}

#[test]
fn second_order_accuracy_in_time_on_a_nonlinear_transient() {
    // Second order (Fig. 4.9): error ratio ≈ 4 per halving of Δt (tip deflection ≈ 10 % of the
    // length: geometrically nonlinear).
    for (rho, averaging) in [(0.5, Averaging::ZAveraged), (0.5, Averaging::StateAveraged)] {
        let t_end = 0.2;
        let reference = tip_flap_after(1.25e-4, t_end, rho, averaging);
        assert!(reference.abs() > 1.0, "a large deflection ({reference} in)");
        let errors: Vec<f64> = [4e-3, 2e-3, 1e-3]
            .iter()
            .map(|&dt| (tip_flap_after(dt, t_end, rho, averaging) - reference).abs())
            .collect();
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (3.0..5.5).contains(&ratio),
                "{averaging:?}: error ratio {ratio} (errors {errors:?})"
            );
        }
    }
}

#[test]
fn table_4_1_swept_tip_gravity_release_frequency_from_the_fft() {
    // Table 4.1 cases 1(b), 1(c): 1.50 Hz for 30° and 45° tips, λ∞ = −0.15, FFT of u3 at the
    // 10th element after gravity is switched on suddenly.
    for sweep in [30.0, 45.0] {
        let p = problem(
            common::epps_chandra(sweep),
            Vec3::new(0.0, 0.0, -386.09),
            Vec3::zeros(),
        );
        let start = p.rigid_state(0.0, false);
        let mut run = Transient::new(&p, 0.15, Averaging::ZAveraged, start);
        let dt = 5e-3;
        let mut u3 = Vec::new();
        for _ in 0..2000 {
            run.advance(dt).unwrap();
            u3.push(p.shape(&run.state).node_displacement_m[10][2]);
        }
        let f = bladesail::output::spectrum::dominant_frequency_hz(&u3, dt).unwrap();
        assert!(
            (f - 1.50).abs() < 0.05,
            "sweep {sweep}°: FFT peak {f} Hz (thesis 1.50 Hz, Table 4.1)"
        );
        // and it agrees with the modal analysis about the static sag
        let sag = p.steady(0.0, 4, None).unwrap();
        let modal = modes(&p, &sag, 1).unwrap()[0].frequency_hz;
        assert!((f - modal).abs() < 0.05, "FFT {f} Hz vs modal {modal} Hz");
    }
}

#[test]
fn the_modal_analysis_of_a_beam_at_rest_ends() {
    // The unloaded, non-rotating straight strip has exactly repeated eigenvalues, on which an
    // unbounded QR iteration never ends: it must end, with its modes or a reason.
    let p = free_strip();
    let rest = p.steady(0.0, 1, None).unwrap();
    match modes(&p, &rest, 2) {
        Ok(found) => assert!(
            (found[0].frequency_hz - 1.50).abs() < 0.2,
            "{:?}",
            found.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
        ),
        Err(e) => assert!(e.to_string().contains("load or spin it"), "{e}"),
    }
    // A faint load parts the modes: the first is then the strip's first bending mode.
    let faint = problem(
        common::epps_chandra(0.0),
        Vec3::new(0.0, 0.0, -1e-6),
        Vec3::zeros(),
    );
    let rest = faint.steady(0.0, 1, None).unwrap();
    let found = modes(&faint, &rest, 1).unwrap();
    assert!(
        found[0].frequency_hz > 0.5 && found[0].frequency_hz < 3.0,
        "{found:?}"
    );
}

/// Gravity small enough that its prestress changes no frequency to 1e-7, but which parts the
/// modes of the beam at rest (whose exactly repeated eigenvalues the modal analysis refuses).
const FAINT_GRAVITY: Vec3 = Vec3::new(0.0, 0.0, -1e-6);

/// The Epps–Chandra strip with the 30° swept tip under [`FAINT_GRAVITY`].
fn free_swept_strip() -> BeamProblem {
    problem(common::epps_chandra(30.0), FAINT_GRAVITY, Vec3::zeros())
}

/// [`free_swept_strip`] with BeamDyn's stiffness-proportional damping `μ`, the same on every
/// section component (shear too: at the swept tip's frame break the axial force of one element
/// is partly shear in the other's frame): the damping is then `μ` times the stiffness, so every
/// mode has `ζ_n = μ·ω_n/2` (`λ² + μω²λ + ω² = 0`).
fn stress_damped_strip(mu_s: f64) -> BeamProblem {
    let mut model = common::epps_chandra(30.0);
    model.stress_damping = Some(bladesail::physics::linalg::Vec6::repeat(mu_s));
    problem(model, FAINT_GRAVITY, Vec3::zeros())
}

#[test]
fn stress_damping_gives_each_mode_mu_omega_over_two() {
    let undamped = free_swept_strip();
    let rest = undamped.steady(0.0, 1, None).unwrap();
    let free = modes(&undamped, &rest, 3).unwrap();
    let omega_1 = 2.0 * std::f64::consts::PI * free[0].frequency_hz;
    // ζ₁ = 2 %.
    let mu_s = 0.04 / omega_1;
    let damped = stress_damped_strip(mu_s);
    let rest = damped.steady(0.0, 1, None).unwrap();
    let modes_damped = modes(&damped, &rest, 3).unwrap();
    for (f, d) in free.iter().zip(&modes_damped) {
        let omega = 2.0 * std::f64::consts::PI * f.frequency_hz;
        let zeta = mu_s * omega / 2.0;
        assert!(
            (d.damping_ratio - zeta).abs() < 1e-6 * (1.0 + zeta),
            "{} Hz: ζ {} against μω/2 = {zeta}",
            f.frequency_hz,
            d.damping_ratio
        );
        // The damped frequency ω·√(1 − ζ²).
        let damped_hz = f.frequency_hz * (1.0 - zeta * zeta).sqrt();
        assert!(
            (d.frequency_hz - damped_hz).abs() < 1e-6 * damped_hz,
            "{} Hz against {damped_hz} Hz",
            d.frequency_hz
        );
    }
    assert!(free[0].damping_ratio.abs() < 1e-9, "undamped without μ");
}

#[test]
fn a_stress_damped_release_loses_energy_at_mu_omega_squared() {
    // A small tip moment about the flap axis (linear range) bends the strip mostly into its
    // first mode; released, that mode's energy falls as exp(−2ζ₁ω₁t) = exp(−μω₁²t), the higher
    // modes (ζ ∝ ω) much faster: six periods let them die out (mode 2 keeps e^−27 of its
    // energy), four more are measured. At ρ∞ = 1 the scheme itself dissipates nothing, which
    // the undamped strip shows over the same window.
    let undamped = free_swept_strip();
    let rest = undamped.steady(0.0, 1, None).unwrap();
    let f1 = modes(&undamped, &rest, 1).unwrap()[0].frequency_hz;
    let omega_1 = 2.0 * std::f64::consts::PI * f1;
    let period = 1.0 / f1;
    // ζ₁ = 1 %.
    let mu_s = 0.02 / omega_1;
    let damped = stress_damped_strip(mu_s);
    let bent = problem(
        common::epps_chandra(30.0),
        FAINT_GRAVITY,
        Vec3::new(0.0, 0.05, 0.0),
    );
    let steps_per_period = 200;
    let dt = period / steps_per_period as f64;
    let decay_rate = |p: &BeamProblem| {
        let start = bent.steady(0.0, 1, None).unwrap();
        let mut run = Transient::new(p, 1.0, Averaging::ZAveraged, start);
        let mut energy_after = |periods: usize| {
            for _ in 0..periods * steps_per_period {
                run.advance(dt).unwrap();
            }
            p.energy(&run.state)
        };
        let settled = energy_after(6);
        let later = energy_after(4);
        (settled / later).ln() / (4.0 * period)
    };
    let expected = mu_s * omega_1 * omega_1;
    let numerical = decay_rate(&undamped);
    assert!(
        numerical.abs() < 1e-3 * expected,
        "the undamped strip's energy changes at {numerical} 1/s"
    );
    let rate = decay_rate(&damped);
    assert!(
        (rate - expected).abs() < 0.01 * expected,
        "energy decay rate {rate} 1/s against μω₁² = {expected} 1/s"
    );
}
