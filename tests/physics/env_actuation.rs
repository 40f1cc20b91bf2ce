//! Actuation voltage schedules (Ch. 9 §9.3.1): static DC, the dynamic strategy
//! of Eqs. 9.11/9.12 and its lock to the airwake's most downward gust.

use bladesail::input::manoeuvre::{ActuationContext, ActuationSpec, SpeedScheduleSpec};
use bladesail::input::SourceMap;
use bladesail::physics::actuation::{Actuation, Voltage};
use bladesail::physics::airwake::{Airwake, AirwakeModel, GustSign, StepShape};
use bladesail::physics::ship_motion::{ShipState, KNOT_M_S};
use bladesail::physics::speed_schedule::{RotationSense, SpeedSchedule};
use std::f64::consts::PI;
use std::path::Path;

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    manoeuvre: SpeedScheduleSpec,
    actuation: ActuationSpec,
}

/// The IATR radius, m (Fig. 9.2).
const R: f64 = 1.53972;

/// The linear airwake of Eq. 1.3 in the sign `sign`.
fn linear(wind_kn: f64, wod_deg: f64, sign: GustSign) -> Airwake {
    Airwake::deck(
        AirwakeModel::Linear,
        wind_kn * KNOT_M_S,
        wod_deg,
        0.25,
        R,
        StepShape::default(),
        sign,
    )
}

/// The schedule and actuation of `text` in the linear airwake of the thesis's sign.
fn build(text: &str, wind_kn: f64, wod_deg: f64) -> bladesail::Result<(SpeedSchedule, Actuation)> {
    build_in(
        text,
        wind_kn,
        wod_deg,
        Some(linear(wind_kn, wod_deg, GustSign::default())),
    )
}

fn build_in(
    text: &str,
    wind_kn: f64,
    wod_deg: f64,
    wake: Option<Airwake>,
) -> bladesail::Result<(SpeedSchedule, Actuation)> {
    let (case, src) = SourceMap::parse::<Case>(Path::new("case.toml"), text)?;
    let schedule = case.manoeuvre.build(&src, "manoeuvre")?;
    let ctx = ActuationContext {
        schedule: &schedule,
        wind_kn,
        wod_deg,
        downwash_azimuth_rad: wake.map(|w| w.downwash_azimuth(schedule.rotation())),
    };
    let act = case.actuation.build(&src, "actuation", &ctx)?;
    Ok((schedule, act))
}

fn voltage(s: &SpeedSchedule, a: &Actuation, t: f64) -> Voltage {
    a.at(t, &s.at(t))
}

#[test]
fn static_dc_is_2000_v_from_the_manoeuvre_start() {
    // §9.3.1: a constant 2000 V switched on at the start of the phase.
    let (s, a) = build(
        "[manoeuvre]\nprofile = \"engage\"\n[actuation]\nstrategy = \"dc\"\n",
        45.0,
        270.0,
    )
    .unwrap();
    assert_eq!(voltage(&s, &a, 2.999).v, 0.0);
    assert_eq!(voltage(&s, &a, 3.0).v, 2000.0);
    assert_eq!(voltage(&s, &a, 9.0).v, 2000.0);
    let (s, a) = build(
        "[manoeuvre]\nprofile = \"engage\"\n[actuation]\nstrategy = \"dc\"\nramp_s = 0.5\noff_s = 8\n",
        45.0,
        270.0,
    )
    .unwrap();
    let mid = voltage(&s, &a, 3.25);
    assert!((mid.v - 1000.0).abs() < 1e-9 && (mid.v_dot_v_s - 4000.0).abs() < 1e-9);
    assert_eq!(voltage(&s, &a, 8.0).v, 0.0);
}

#[test]
fn dynamic_engagement_follows_eq_9_11() {
    let (s, a) = build(
        "[manoeuvre]\nprofile = \"engage\"\n[actuation]\nstrategy = \"dynamic\"\n",
        35.0,
        270.0,
    )
    .unwrap();
    let Actuation::Dynamic(d) = &a else {
        panic!("not dynamic")
    };
    // t_critical at 35 kn, A = 1: 3.695 s (Table 9.6); the first part lasts ≈ 20 % of t_e.
    assert!((d.switch_s - 3.695).abs() <= 0.001);
    assert!(((d.switch_s - 3.0) / (10.0 / 3.0) - 0.208).abs() < 0.005);
    // Zero when Ω = 0 or Ω_max.
    assert_eq!(voltage(&s, &a, 2.0).v, 0.0);
    assert_eq!(voltage(&s, &a, 7.0).v, 0.0);
    // First part, by default positive twist over the downwash: F_1200 + F_2000 cos(ψ + ψ_wind),
    // which with the literal Eq. 1.3 gust is Eq. 9.11 without its +π.
    for t in [3.2, 3.4, 3.6] {
        let hub = s.at(t);
        let expect = 1200.0 + 2000.0 * (hub.psi_rad + 270f64.to_radians()).cos();
        assert!((a.at(t, &hub).v - expect).abs() < 1e-6);
    }
    // As printed, F_1200 + F_2000 cos(ψ + ψ_wind + π), with the counter-clockwise sense.
    let (_, printed) = build(
        "[manoeuvre]\nprofile = \"engage\"\n[actuation]\nstrategy = \"dynamic\"\nphase_reference = \"literal_eq_9_11\"\n",
        35.0,
        270.0,
    )
    .unwrap();
    for t in [3.2, 3.4, 3.6] {
        let hub = s.at(t);
        let expect = 1200.0 + 2000.0 * (hub.psi_rad + 270f64.to_radians() + PI).cos();
        assert!((printed.at(t, &hub).v - expect).abs() < 1e-9);
    }
    // Second part: peak 3200 V at t_critical, quarter-cosine down to the 1200 V offset at 19/3 s.
    assert!((voltage(&s, &a, d.switch_s).v - 3200.0).abs() < 1e-9);
    assert!((voltage(&s, &a, 19.0 / 3.0 - 1e-9).v - 1200.0).abs() < 1e-4);
    check_rate(&s, &a, &[3.1, 3.5, 4.0, 5.0, 6.0]);
}

#[test]
fn dynamic_disengagement_follows_eq_9_12() {
    let (s, a) = build("[manoeuvre]\nprofile = \"disengage\"\n[actuation]\nstrategy = \"dynamic\"\nswitch_multiplier = 1.0\n", 45.0, 90.0).unwrap();
    let Actuation::Dynamic(d) = &a else {
        panic!("not dynamic")
    };
    // t_d,crit = 28/3 − t_crit = 28/3 − 3.751 s (Table 9.6 at 45 kn).
    assert!((d.switch_s - (28.0 / 3.0 - 3.751)).abs() <= 0.001);
    // Early phase: rises from the offset at t_s to 3200 V at t_d,crit.
    assert!((voltage(&s, &a, 3.0 + 1e-9).v - 1200.0).abs() < 1e-4);
    assert!((voltage(&s, &a, d.switch_s - 1e-9).v - 3200.0).abs() < 1e-4);
    // Late phase: azimuthal, positive twist over the downwash (the windward edge).
    let t = 6.0;
    let hub = s.at(t);
    assert!((a.at(t, &hub).v - (1200.0 + 2000.0 * (hub.psi_rad + PI / 2.0).cos())).abs() < 1e-6);
    check_rate(&s, &a, &[3.5, 5.0, 5.9, 6.2]);
}

fn check_rate(s: &SpeedSchedule, a: &Actuation, times: &[f64]) {
    for &t in times {
        let h = 1e-6;
        let fd = (voltage(s, a, t + h).v - voltage(s, a, t - h).v) / (2.0 * h);
        let an = voltage(s, a, t).v_dot_v_s;
        assert!(
            (fd - an).abs() < 1e-3 * (1.0 + an.abs()),
            "dV/dt at {t}: {an} vs {fd}"
        );
    }
}

#[test]
fn azimuthal_part_peaks_where_the_airwake_gust_is_most_downward() {
    // §9.3.1 / Fig. 9.24: positive twist over the maximum downward gust, station (c) — for
    // every WOD, either sense of rotation and either gust sign.
    for rotation in [RotationSense::Ccw, RotationSense::Cw] {
        for wod in (0..24).map(|i| i as f64 * 15.0) {
            let rot = if rotation == RotationSense::Ccw {
                "ccw"
            } else {
                "cw"
            };
            let text = |extra: &str| {
                format!("[manoeuvre]\nprofile = \"engage\"\nrotation = \"{rot}\"\n[actuation]\nstrategy = \"dynamic\"\n{extra}")
            };
            // Where V and the gust of `wake` peak over the azimuth, 0.05° apart.
            let peaks = |a: &Actuation, s: &SpeedSchedule, wake: &Airwake| {
                let mut hub = s.at(3.2);
                let (mut best_v, mut best_up, mut best_down) =
                    ((0.0, f64::MIN), (0.0, f64::MIN), (0.0, f64::MAX));
                for i in 0..7200 {
                    let psi = i as f64 * PI / 3600.0;
                    hub.psi_rad = psi;
                    let v = a.at(3.2, &hub).v;
                    let gust = wake
                        .velocity_at_blade(0.0, psi, 1.5, rotation, &ShipState::default())
                        .z;
                    if v > best_v.1 {
                        best_v = (psi, v);
                    }
                    if gust > best_up.1 {
                        best_up = (psi, gust);
                    }
                    if gust < best_down.1 {
                        best_down = (psi, gust);
                    }
                }
                (best_v.0, best_up.0, best_down.0)
            };
            let apart = |a: f64, b: f64| {
                let d = (a - b).rem_euclid(2.0 * PI);
                d.min(2.0 * PI - d)
            };
            for sign in [GustSign::LiteralEq13, GustSign::CliffEdge] {
                let wake = linear(60.0, wod, sign);
                let (s, a) = build_in(&text(""), 60.0, wod, Some(wake.clone())).unwrap();
                let (v, _, down) = peaks(&a, &s, &wake);
                assert!(
                    apart(v, down) < 2e-3,
                    "{rot} WOD {wod} {sign:?}: V peaks at {v} but the downwash at {down}"
                );
            }
            // Eq. 9.11 as printed peaks at the leeward edge: under the literal gust's upwash.
            let wake = linear(60.0, wod, GustSign::LiteralEq13);
            let (s, a) = build_in(
                &text("phase_reference = \"literal_eq_9_11\"\n"),
                60.0,
                wod,
                Some(wake.clone()),
            )
            .unwrap();
            let (v, up, _) = peaks(&a, &s, &wake);
            assert!(
                apart(v, up) < 2e-3,
                "{rot} WOD {wod}: literal Eq. 9.11 at {v}, upwash at {up}"
            );
            // In vacuum the windward edge (the downwash of Eq. 1.3) stands in.
            let (s, a) = build_in(&text(""), 60.0, wod, None).unwrap();
            let (v, _, down) = peaks(&a, &s, &wake);
            assert!(
                apart(v, down) < 2e-3,
                "{rot} WOD {wod}: vacuum peak at {v}, windward {down}"
            );
        }
    }
}

#[test]
fn bad_actuation_input_names_the_key() {
    let e = build("[manoeuvre]\nprofile = \"engage\"\n[actuation]\nstrategy = \"dynamic\"\nswitch_multiplier = 7.0\n", 60.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("actuation.switch_multiplier") && e.contains("case.toml:5"),
        "{e}"
    );
    let e = build(
        "[manoeuvre]\nprofile = \"froude_rig\"\n[actuation]\nstrategy = \"dynamic\"\n",
        60.0,
        0.0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("actuation.strategy") && e.contains("engage"),
        "{e}"
    );
    let e = build(
        "[manoeuvre]\nprofile = \"engage\"\n[actuation]\nstrategy = \"dc\"\nvoltage_v = 1e5\n",
        60.0,
        0.0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("actuation.voltage_v") && e.contains("6400"),
        "{e}"
    );
}
