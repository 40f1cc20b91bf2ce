//! The conventions that decide the Ch. 9 results, each checked on its own on the built-in IATR:
//! the sign of the actuation (Eq. 9.3 in the law of Eq. 2.70), what a vertical gust does to the
//! blade, and the one-blade model (Fig. 9.6). The airwake's own sign (Eq. 1.3) and the dynamic
//! strategy's phase are checked in `env_airwake` and `env_actuation`.

use bladesail::batch::case::Case;
use bladesail::records::BladeSample;
use std::path::Path;

fn iatr() -> String {
    format!("{}/sweeps/rotors/iatr.toml", env!("CARGO_MANIFEST_DIR"))
}

/// The samples of the first blade of the IATR case whose TOML (after `rotor`) is `body`.
fn run(body: &str) -> Vec<BladeSample> {
    let text = format!("rotor = {:?}\n{body}", iatr());
    let case = Case::parse(Path::new("ch9_conventions.toml"), &text).expect("case parses");
    let mut run = case.run(&|| {}).expect("case runs");
    run.blades.swap_remove(0).samples
}

fn at(samples: &[BladeSample], t: f64) -> &BladeSample {
    samples
        .iter()
        .min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs()))
        .unwrap()
}

#[test]
fn the_built_in_iatr_is_one_blade() {
    // Fig. 9.6: the generic IATR system is one blade on the hub.
    let case = Case::parse(
        Path::new("one.toml"),
        &format!(
            "rotor = {:?}\n[manoeuvre]\nprofile = \"engage\"\n[numerics]\ndt_s = 1.0e-3\nt_end_s = 0.01\n",
            iatr()
        ),
    )
    .unwrap();
    assert_eq!(case.rotor.blades, 1);
}

#[test]
fn plus_2000_v_twists_the_iatr_blade_nose_up() {
    // §9.3.1: the actuation twists the blade "in a positive sense". Eq. 9.3's MFC vector in the
    // section law F = S·ε + F^(a) (Eq. 2.70) with Eq. 9.2's stiffness gives a free twist rate of
    // +0.02333 rad/m, +1.50° over the 1.12301 m elastic blade (+1.13° for AFC).
    for (actuator, free_deg) in [("mfc", 1.50), ("afc", 1.13)] {
        let s = run(&format!(
            "actuator = \"{actuator}\"\n[manoeuvre]\nprofile = \"engage\"\n\
             [actuation]\nstrategy = \"dc\"\nvoltage_v = 2000.0\non_s = 0.5\n\
             [numerics]\ndt_s = 1.0e-3\nt_end_s = 2.0\n"
        ));
        let (before, on) = (at(&s, 0.4).tip_twist_deg, at(&s, 1.9).tip_twist_deg);
        let twist = on - before;
        assert!(
            twist > 0.0 && (twist - free_deg).abs() < 0.05 * free_deg,
            "{actuator}: +2000 V twists the tip by {twist:+.4}° (free twist +{free_deg}°)"
        );
        // Reversing the voltage reverses the twist (linear piezo law).
        let s = run(&format!(
            "actuator = \"{actuator}\"\n[manoeuvre]\nprofile = \"engage\"\n\
             [actuation]\nstrategy = \"dc\"\nvoltage_v = -2000.0\non_s = 0.5\n\
             [numerics]\ndt_s = 1.0e-3\nt_end_s = 2.0\n"
        ));
        let reversed = at(&s, 1.9).tip_twist_deg - at(&s, 0.4).tip_twist_deg;
        assert!(
            (reversed + twist).abs() < 1e-3 * twist,
            "{reversed} vs {twist}"
        );
    }
}

/// The blade's flap angle and tip height at full speed (t = 9.5 s, Ω_max since 6.33 s) in a
/// deck airwake `environment` with the actuation `actuation`.
fn full_speed(environment: &str, actuation: &str) -> (f64, f64) {
    let s = run(&format!(
        "actuator = \"mfc\"\n[manoeuvre]\nprofile = \"engage\"\n[environment]\n{environment}\n\
         [aero]\nkind = \"quasi-steady\"\ndensity_factor = 1.28\n[actuation]\n{actuation}\n\
         [numerics]\ndt_s = 1.0e-3\nt_end_s = 9.5\n"
    ));
    let last = s.last().unwrap();
    (last.flap_angle_deg, last.tip_total_pct_r)
}

#[test]
fn nose_up_twist_adds_lift_and_an_upward_gust_lifts_the_blade() {
    let still = "model = \"horizontal\"\nwind_kn = 0.0";
    let (flap, tip) = full_speed(still, "strategy = \"none\"");
    // +2000 V DC (nose-up, above) raises the spinning blade: more lift outboard (§9.3.1).
    let (flap_dc, tip_dc) = full_speed(still, "strategy = \"dc\"");
    assert!(
        flap_dc > flap + 0.3 && tip_dc > tip + 1.0,
        "DC: flap {flap:.3} → {flap_dc:.3}°, tip {tip:.3} → {tip_dc:.3} %R"
    );
    // A uniform upward gust of 0.25 V at 30 kn raises the angle of attack and the blade with it.
    let (flap_up, tip_up) = full_speed(
        "model = \"constant\"\nwind_kn = 30.0\ngust_factor = 0.25",
        "strategy = \"none\"",
    );
    let (flap_level, tip_level) = full_speed(
        "model = \"horizontal\"\nwind_kn = 30.0",
        "strategy = \"none\"",
    );
    assert!(
        flap_up > flap_level && tip_up > tip_level,
        "upward gust: flap {flap_level:.3} → {flap_up:.3}°, tip {tip_level:.3} → {tip_up:.3} %R"
    );
}
