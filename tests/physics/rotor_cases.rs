//! The built-in rotors' vacuum manoeuvres (issue #3): the IATR engagement and disengagement
//! complete at the fixed Δt = 1e-3 s (the thesis's steps were adaptive) and halving Δt moves
//! `tip_down_pct_r` by less than 1 %; the Froude rig's engagement runs.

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

fn check_halving(name: &str) {
    let (coarse, fine) = tip_down_at_two_steps(name);
    let change = ((coarse - fine) / fine).abs();
    eprintln!(
        "{name}: tip_down_pct_r {coarse:.4} (Δt = 1e-3 s), {fine:.4} (5e-4 s): {:.3} %",
        100.0 * change
    );
    assert!(coarse < -1.0, "the blade droops: {coarse}");
    assert!(
        change < 0.01,
        "{name}: halving Δt changes tip_down_pct_r by {:.2} %",
        100.0 * change
    );
}

#[test]
fn iatr_engagement_converges_in_the_time_step() {
    check_halving("iatr-engage-vacuum.toml");
}

#[test]
fn iatr_disengagement_converges_in_the_time_step() {
    check_halving("iatr-disengage-vacuum.toml");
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
