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
