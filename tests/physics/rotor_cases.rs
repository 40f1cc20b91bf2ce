//! The built-in rotors' vacuum manoeuvres (issue #3): the IATR engagement and disengagement
//! complete at the fixed Δt = 1e-3 s (the thesis's steps were adaptive) and halving Δt moves
//! `tip_down_pct_r` by less than 1 % (the engagement) and 2 % (the disengagement, whose dip comes
//! on the lead-lag stop); the Froude rig's engagement runs.

use bladesail::batch::case::Case;
use std::path::Path;

fn load(name: &str) -> Case {
    Case::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("sweeps/cases")
            .join(name),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Blade 0's worst downward tip deflection at the case's Δt and at half of it.
fn tip_down_at_two_steps(name: &str) -> (f64, f64) {
    let mut case = load(name);
    let coarse = case.run_blade(0, &|| {}).unwrap();
    let requested = case.steps();
    case.dt_s *= 0.5;
    let fine = case.run_blade(0, &|| {}).unwrap();
    // Each halving of a failed step adds one step.
    assert_eq!(
        fine.statistics.steps,
        2 * requested + fine.statistics.halvings
    );
    assert_eq!(
        coarse.statistics.steps,
        requested + coarse.statistics.halvings
    );
    (
        coarse.accumulator.metrics.tip_down_pct_r,
        fine.accumulator.metrics.tip_down_pct_r,
    )
}

fn check_halving(name: &str, limit: f64) {
    let (coarse, fine) = tip_down_at_two_steps(name);
    let change = ((coarse - fine) / fine).abs();
    eprintln!(
        "{name}: tip_down_pct_r {coarse:.4} (Δt = 1e-3 s), {fine:.4} (5e-4 s): {:.3} %",
        100.0 * change
    );
    assert!(coarse < -1.0, "the blade droops: {coarse}");
    assert!(
        change < limit,
        "{name}: halving Δt changes tip_down_pct_r by {:.2} %",
        100.0 * change
    );
}

#[test]
fn iatr_engagement_converges_in_the_time_step() {
    check_halving("iatr-engage-vacuum.toml", 0.01);
}

/// The run-down's deepest dip comes with the blade on its 12° lead-lag stop, which Δt = 1e-3 s
/// resolves to 1.5 % (−2.307 against −2.342 %R at 5e-4 s), the same with full Newton (the
/// thesis's): 2 % here. Modified Newton that halves wherever it stalls refines the contact and
/// comes closer (0.7 %), by its failures, not by design.
#[test]
fn iatr_disengagement_converges_in_the_time_step() {
    check_halving("iatr-disengage-vacuum.toml", 0.02);
}

#[test]
fn the_froude_rig_engages_in_vacuum() {
    let case = load("froude12-engage-vacuum.toml");
    assert_eq!(case.rotor.blades, 2, "App. E rig: two blades");
    assert!(
        (case.rotor.radius_m - 0.82).abs() < 1e-12,
        "Table 6.2: R = 0.82 m"
    );
    let run = case.run(&|| {}).unwrap();
    let m = &run.metrics;
    eprintln!(
        "froude12: tip_down {:.2} %R, flap {:.2}…{:.2}°, {} stop impacts",
        m.tip_down_pct_r, m.flap_angle_min_deg, m.flap_angle_max_deg, m.stop_impacts
    );
    // At rest on the 8° droop stop (Table 6.2) and lifted off it at the 22 rad/s hold.
    let first = &run.blades[0].samples[0];
    assert!(
        (first.flap_angle_deg + 8.0).abs() < 2.0,
        "{}",
        first.flap_angle_deg
    );
    let last = run.blades[0].samples.last().unwrap();
    assert!(
        (last.hub_speed_rad_s - 22.0).abs() < 1e-9,
        "Table 7.1: hold at 22 rad/s"
    );
    assert!(last.flap_angle_deg > -8.0 && last.flap_angle_deg < 6.3);
}

/// The steady solution at full speed is a fixed point of the time march at a small Δt with little
/// algorithmic damping. With 11 elements on the elastic blade a flap–torsion mode grew here (the
/// coarse discretization of the Eq. 9.6 mass-centre offset); the built-in rotor's 22 elements keep
/// it steady (docs/rotor.md).
#[test]
fn flap_hinged_blade_stays_steady_at_full_speed() {
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    let text = format!(
        "rotor = {:?}\n[manoeuvre]\nprofile = \"constant\"\nomega_rad_s = 180.0\n\
         [numerics]\ndt_s = 2.5e-4\nt_end_s = 3.0\n",
        rotor.display().to_string()
    );
    let case = Case::parse(&std::env::temp_dir().join("steady-full-speed.toml"), &text).unwrap();
    let run = case.run_blade(0, &|| {}).unwrap();
    let first = run.samples[0].flap_angle_deg;
    for s in &run.samples {
        assert!(
            (s.flap_angle_deg - first).abs() < 1e-3,
            "t = {}: β = {}° (steady {first}°)",
            s.time_s,
            s.flap_angle_deg
        );
    }
}

/// The Froude rig's vacuum engagement as a case text with `extra` appended, 8 s long, every step
/// kept.
fn froude_case(extra: &str) -> bladesail::Result<Case> {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/cases/froude12-engage-vacuum.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("t_end_s = 20.0", "t_end_s = 8.0");
    Case::parse(&path, &format!("{text}{extra}"))
}

/// `output.metrics_from_s` leaves the rest before the engagement out of the metrics (the thesis
/// reads its Ch. 7 peaks from the engagement, §7.4): the peaks are the extremes of the samples
/// from then on, and a stop contact that began before it is no impact.
#[test]
fn the_metrics_window_counts_the_samples_from_its_start() {
    let whole = froude_case("\n[output]\nhistory_every = 1\n").unwrap();
    let windowed = froude_case("\n[output]\nhistory_every = 1\nmetrics_from_s = 7.0\n").unwrap();
    let (all, late) = (
        whole.run_blade(0, &|| {}).unwrap(),
        windowed.run_blade(0, &|| {}).unwrap(),
    );
    assert_eq!(all.samples, late.samples, "the window changes no sample");
    let m = &late.accumulator.metrics;
    // The step that lands on 7 s sums to a hair below it, and is in the window.
    let from = 7.0 - 1e-9;
    let kept: Vec<f64> = late
        .samples
        .iter()
        .filter(|s| s.time_s >= from)
        .map(|s| s.tip_total_pct_r)
        .collect();
    let lowest = kept.iter().copied().fold(f64::INFINITY, f64::min);
    let highest = kept.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(m.tip_down_pct_r, lowest);
    assert_eq!(m.tip_up_pct_r, highest);
    assert!(
        m.tip_down_time_s >= from && m.tip_up_time_s >= from,
        "{m:?}"
    );
    // The blade rests on the droop stop from t = 0: a contact, and the whole run's lowest tip.
    assert!(all.accumulator.metrics.stop_impacts >= 1);
    assert!(all.accumulator.metrics.tip_down_pct_r <= m.tip_down_pct_r);
    assert!(
        m.stop_impacts < all.accumulator.metrics.stop_impacts,
        "{m:?}"
    );
    let err = froude_case("\n[output]\nmetrics_from_s = 8.0\n")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("output.metrics_from_s") && err.contains("t_end_s − dt_s = 7.998]"),
        "{err}"
    );
}

/// A case sets the hub's collective in place of its rotor file's (the Froude rig's bolt
/// setting, §6.3.3), inside the rotor file's range.
#[test]
fn a_case_sets_the_collective_of_its_hub() {
    let pitched = froude_case("\n[hub]\ncollective_deg = -4.0\n").unwrap();
    assert!((pitched.rotor.hub.geometry.pitch_rad - (-4f64).to_radians()).abs() < 1e-15);
    assert_eq!(froude_case("").unwrap().rotor.hub.geometry.pitch_rad, 0.0);
    let err = froude_case("\n[hub]\ncollective_deg = 31.0\n")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("froude12-engage-vacuum.toml") && err.contains("hub.collective_deg"),
        "{err}"
    );
}

/// `[release] flap_angle_deg`: the drop test of §7.2 starts with the blade held at the flap
/// stop (6.3°, Table 6.2) and falls onto the droop stop (−8°); a release needs a rotor at rest.
#[test]
fn a_released_blade_falls_from_its_angle_onto_the_droop_stop() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/cases/froude12-drop.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("t_end_s = 4.0", "t_end_s = 1.0");
    let case = Case::parse(&path, &text).unwrap();
    let run = case.run_blade(0, &|| {}).unwrap();
    let first = &run.samples[0];
    assert!(
        (first.flap_angle_deg - 6.3).abs() < 1e-6,
        "{}",
        first.flap_angle_deg
    );
    assert!(
        run.samples
            .iter()
            .any(|s| s.stop_penetration_m > 0.0 && s.flap_angle_deg < -7.0),
        "the blade reaches the droop stop within 1 s"
    );
    for (bad, needle) in [
        ("flap_angle_deg = 6.3", "flap_angle_deg = 7.0"),
        ("omega_rad_s = 0.0", "omega_rad_s = 5.0"),
    ] {
        let err = Case::parse(&path, &text.replace(bad, needle))
            .unwrap_err()
            .to_string();
        assert!(err.contains("release.flap_angle_deg"), "{err}");
    }
}

/// A slow constant spin of the Froude rig starts from its steady state on the droop stop: below
/// about 11.5 rad/s the centrifugal moment cannot lift the blade off it (the equilibrium solve
/// reaches the contact from the stop's side when a level hinge does not converge), and the run
/// stays there.
#[test]
fn a_slow_constant_spin_starts_on_the_droop_stop() {
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/froude12.toml");
    for (omega, on_stop) in [(5.0, true), (22.0, false)] {
        let text = format!(
            "rotor = {:?}\n[manoeuvre]\nprofile = \"constant\"\nomega_rad_s = {omega}\n\
             [numerics]\ndt_s = 2e-3\nt_end_s = 0.1\n",
            rotor.display().to_string()
        );
        let case = Case::parse(&std::env::temp_dir().join("froude-spin.toml"), &text).unwrap();
        let run = case.run_blade(0, &|| {}).unwrap();
        let first = run.samples[0].flap_angle_deg;
        assert_eq!(
            first < -8.0,
            on_stop,
            "Ω = {omega}: flap {first}° (droop stop −8°)"
        );
        for s in &run.samples {
            assert!(
                (s.flap_angle_deg - first).abs() < 1e-6,
                "Ω = {omega}: steady"
            );
        }
    }
}
