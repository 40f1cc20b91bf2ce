//! The IATR in the linear deterministic airwake (Ch. 9 §9.3): blade sailing grows with wind
//! speed, and the quasi-steady and unsteady aerodynamics compare as Ch. 7 reports.

use bladesail::batch::case::Case;
use std::path::PathBuf;

/// The built-in IATR with `blades` blades, in a temporary folder.
fn rotor_with(blades: usize) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/sweeps/rotors/iatr.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("bladesail-rotor-aero-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("iatr-{blades}.toml"));
    std::fs::write(
        &path,
        text.replace("blades = 1 ", &format!("blades = {blades} ")),
    )
    .unwrap();
    path
}

/// `tip_down_pct_r` of an engagement in a 90° beam wind, worst over the blades.
fn engagement(wind_kn: f64, aero_kind: &str, blades: usize) -> f64 {
    let rotor = rotor_with(blades);
    let text = format!(
        r#"
rotor = "{}"
[manoeuvre]
profile = "engage"
[environment]
model = "linear"
wind_kn = {wind_kn}
wod_deg = 90.0
gust_factor = 0.25
[aero]
kind = "{aero_kind}"
density_factor = 1.28
[numerics]
dt_s = 1.0e-3
t_end_s = 5.5
"#,
        rotor.display()
    );
    let case = Case::parse(&rotor.with_file_name("case.toml"), &text).unwrap();
    case.run(&|| {}).unwrap().metrics.tip_down_pct_r
}

#[test]
fn downward_tip_deflection_grows_with_wind_speed() {
    // Ch. 9 §9.3 (Figs. 9.16–9.17): the maximum downward deflection of the engagement grows
    // with the wind speed over 35–60 kn in a beam wind.
    let down: Vec<f64> = [35.0, 45.0, 55.0, 60.0]
        .iter()
        .map(|&w| engagement(w, "quasi-steady", 1))
        .collect();
    for pair in down.windows(2) {
        assert!(pair[1] < pair[0], "tip_down_pct_r by wind: {down:?}");
    }
    // It sails: well beyond the −2 %R of the blade resting on its droop stops in still air.
    assert!(down[1] < -5.0, "45 kn: {}", down[1]);
}

#[test]
fn quasi_steady_sails_slightly_more_than_unsteady() {
    // Ch. 7 §7.3 (S2): the quasi-steady model slightly over-predicts the maximum downward
    // deflection of the unsteady models (indicial, and indicial with L-B dynamic stall).
    let quasi = engagement(45.0, "quasi-steady", 3);
    for kind in ["unsteady", "leishman-beddoes"] {
        let unsteady = engagement(45.0, kind, 3);
        eprintln!("45 kn tip_down_pct_r: quasi-steady {quasi:.2}, {kind} {unsteady:.2}");
        assert!(
            quasi < unsteady,
            "quasi-steady {quasi} vs {kind} {unsteady}"
        );
        assert!(
            (quasi - unsteady).abs() < 0.2 * quasi.abs(),
            "slightly: {quasi} vs {kind} {unsteady}"
        );
    }
}
