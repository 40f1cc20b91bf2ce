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

/// An engagement in still air on a deck that rises at a constant 3 m/s (no acceleration), with
/// the air in the ocean frame or carried along with the ship's translation.
fn rising_deck_engagement(air_translation: Option<&str>, heave_rate_m_s: f64) -> f64 {
    let rotor = rotor_with(1);
    let dir = rotor.parent().unwrap().to_path_buf();
    let file = format!("rising-{heave_rate_m_s}.csv");
    let mut csv = String::from(
        "t,surge,sway,heave,roll,pitch,yaw,surge_rate,sway_rate,heave_rate,roll_rate,pitch_rate,yaw_rate\n",
    );
    for i in 0..=30 {
        let t = 0.1 * i as f64;
        csv += &format!(
            "{t},0,0,{},0,0,0,0,0,{heave_rate_m_s},0,0,0\n",
            heave_rate_m_s * t
        );
    }
    std::fs::write(dir.join(&file), csv).unwrap();
    let translation =
        air_translation.map_or(String::new(), |a| format!("air_translation = \"{a}\"\n"));
    let text = format!(
        r#"
rotor = "{}"
[manoeuvre]
profile = "engage"
start_s = 0.2
[environment]
model = "horizontal"
wind_kn = 0.0
{translation}[ship_motion]
source = "record"
file = "{file}"
[aero]
density_factor = 1.28
[numerics]
dt_s = 1.0e-3
t_end_s = 2.5
"#,
        rotor.display()
    );
    let case = Case::parse(&dir.join("rising.toml"), &text).unwrap_or_else(|e| panic!("{e}"));
    case.run(&|| {}).unwrap().metrics.tip_down_pct_r
}

#[test]
fn a_rising_deck_in_still_air_blows_down_on_the_blade() {
    // Eq. 5.7 subtracts the section's inertial velocity, which holds the ship's heave rate
    // (Eq. 3.102), from a wind fixed in the ocean frame (Eq. 9.13): a deck rising at 3 m/s
    // through still air sees a 3 m/s downdraft, which bends the blade further down. Carried
    // along with the ship, the air cancels that rate and the blade sees what it sees on a
    // still deck.
    let still = rising_deck_engagement(None, 0.0);
    let ocean = rising_deck_engagement(None, 3.0);
    let carried = rising_deck_engagement(Some("with_ship"), 3.0);
    assert_eq!(
        rising_deck_engagement(Some("ocean"), 3.0),
        ocean,
        "ocean is the default"
    );
    assert!(
        (carried - still).abs() <= 1e-9 * still.abs(),
        "carried air: {carried} vs still deck {still}"
    );
    assert!(
        ocean < still - 0.05,
        "the downdraft bends the tip down: {ocean} vs still deck {still} (tip_down_pct_r)"
    );
}
