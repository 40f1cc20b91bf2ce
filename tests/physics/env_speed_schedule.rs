//! Hub speed schedules (App. E.3, Table 9.4, Eq. 9.10) and the
//! Ω_critical / t_critical tables of the thesis (Tables 9.6–9.9, H.1–H.3).

use bladesail::input::manoeuvre::SpeedScheduleSpec;
use bladesail::input::SourceMap;
use bladesail::physics::actuation::{
    critical_time, thesis_omega_critical, CRITICAL_SPEED_TABLES, TABLE_9_6_WIND_KN,
};
use bladesail::physics::speed_schedule::{
    SpeedSchedule, IATR_DURATION_S, IATR_OMEGA_MAX_RAD_S, IATR_START_S,
};
use std::path::Path;

fn iatr_engage() -> SpeedSchedule {
    SpeedSchedule::engage(IATR_OMEGA_MAX_RAD_S, IATR_START_S, IATR_DURATION_S, 0.0)
}

fn iatr_disengage() -> SpeedSchedule {
    SpeedSchedule::disengage(IATR_OMEGA_MAX_RAD_S, IATR_START_S, IATR_DURATION_S, 0.0)
}

/// ψ(t) against the trapezoidal integral of Ω, and Ω̇ against the central difference of Ω.
fn check_consistency(s: &SpeedSchedule, t_end: f64, what: &str) {
    let dt = 1e-4;
    let mut psi = s.at(0.0).psi_rad;
    let mut prev = s.at(0.0).omega_rad_s;
    let steps = (t_end / dt) as usize;
    for i in 1..=steps {
        let t = i as f64 * dt;
        let st = s.at(t);
        psi += 0.5 * dt * (prev + st.omega_rad_s);
        prev = st.omega_rad_s;
        assert!(
            (st.psi_rad - psi).abs() < 1e-6 * (1.0 + psi.abs()),
            "{what}: ψ({t}) = {} but ∫Ω dt = {psi}",
            st.psi_rad
        );
        if i % 97 == 0 {
            let h = 1e-6;
            let fd = (s.at(t + h).omega_rad_s - s.at(t - h).omega_rad_s) / (2.0 * h);
            // Skip the instants where Ω̇ jumps (linear segments' ends).
            let jump = s.segments().iter().any(|g| (t - g.t0_s).abs() < 2.0 * h);
            if !jump {
                assert!(
                    (fd - st.omega_dot_rad_s2).abs() < 1e-4 * (1.0 + fd.abs()),
                    "{what}: Ω̇({t}) = {} but dΩ/dt = {fd}",
                    st.omega_dot_rad_s2
                );
            }
        }
    }
}

#[test]
fn iatr_engagement_runs_from_rest_to_omega_max_with_continuous_acceleration() {
    let s = iatr_engage();
    // Table 9.4: Ω_max = 28.650 rev/s = 180.01 rad/s, t_e = 10/3 s, t_s = 3 s.
    assert!((IATR_OMEGA_MAX_RAD_S - 180.01).abs() < 0.01);
    assert_eq!(s.at(0.0).omega_rad_s, 0.0);
    assert_eq!(s.at(IATR_START_S).omega_rad_s, 0.0);
    assert!((s.at(IATR_START_S + IATR_DURATION_S).omega_rad_s - IATR_OMEGA_MAX_RAD_S).abs() < 1e-9);
    assert_eq!(s.at(20.0).omega_rad_s, IATR_OMEGA_MAX_RAD_S);
    // Limiters retract at Ω = 0.5 Ω_max, predicted at t = 3 + t_e/2 ≈ 4.67 s (Fig. 9.14's spike).
    let mid = s.at(IATR_START_S + 0.5 * IATR_DURATION_S).omega_rad_s;
    assert!((mid / IATR_OMEGA_MAX_RAD_S - 0.5).abs() < 1e-12);
    // Ω̇ is continuous: zero at both ends of the half-cosine, as on either side of them.
    for t in [IATR_START_S, IATR_START_S + IATR_DURATION_S] {
        for dt in [-1e-7, 1e-7] {
            assert!(s.at(t + dt).omega_dot_rad_s2.abs() < 1e-3, "Ω̇ jumps at {t}");
        }
    }
    // Peak acceleration π Ω_max / (2 t_e) at mid-manoeuvre.
    let peak = s.at(IATR_START_S + 0.5 * IATR_DURATION_S).omega_dot_rad_s2;
    assert!(
        (peak - std::f64::consts::PI * IATR_OMEGA_MAX_RAD_S / (2.0 * IATR_DURATION_S)).abs() < 1e-9
    );
    check_consistency(&s, 8.0, "engage");
}

#[test]
fn iatr_disengagement_mirrors_engagement() {
    let (e, d) = (iatr_engage(), iatr_disengage());
    assert_eq!(d.at(0.0).omega_rad_s, IATR_OMEGA_MAX_RAD_S);
    assert!(d.at(IATR_START_S + IATR_DURATION_S).omega_rad_s.abs() < 1e-9);
    for i in 0..=100 {
        let t = i as f64 * 0.08;
        let sum = e.at(t).omega_rad_s + d.at(t).omega_rad_s;
        assert!(
            (sum - IATR_OMEGA_MAX_RAD_S).abs() < 1e-9,
            "Ω_e + Ω_d ≠ Ω_max at {t}"
        );
    }
    check_consistency(&d, 8.0, "disengage");
}

#[test]
fn froude_rig_profile_follows_eq_e3_hold_and_eq_e4() {
    // App. E.3 / Table 7.1: hold at 22 rad/s, 8 s ramps, 30 s hold, 6 s immersion first.
    let s = SpeedSchedule::froude_rig(22.0, 6.0, 8.0, 30.0, 8.0, 0.0);
    assert_eq!(s.at(5.0).omega_rad_s, 0.0);
    // Eq. E.3 at a quarter of the engagement: 22·(0.5 − 0.5 cos(π/4)).
    let q = s.at(6.0 + 2.0).omega_rad_s;
    assert!((q - 22.0 * (0.5 - 0.5 * (std::f64::consts::PI / 4.0).cos())).abs() < 1e-12);
    assert!((s.at(14.0).omega_rad_s - 22.0).abs() < 1e-12);
    assert!((s.at(30.0).omega_rad_s - 22.0).abs() < 1e-12);
    // Eq. E.4: linear spin-down, constant deceleration 22/8 rad/s².
    assert!((s.at(44.0 + 4.0).omega_rad_s - 11.0).abs() < 1e-12);
    assert!((s.at(44.0 + 3.0).omega_dot_rad_s2 + 22.0 / 8.0).abs() < 1e-12);
    assert_eq!(s.at(60.0).omega_rad_s, 0.0);
    check_consistency(&s, 60.0, "froude_rig");
}

#[test]
fn user_table_is_piecewise_linear_and_integrated_exactly() {
    let s = SpeedSchedule::table(&[1.0, 2.0, 4.0, 5.0], &[0.0, 10.0, 10.0, 30.0], 0.5);
    assert_eq!(s.at(0.5).omega_rad_s, 0.0);
    assert!((s.at(1.5).omega_rad_s - 5.0).abs() < 1e-12);
    assert!((s.at(4.5).omega_dot_rad_s2 - 20.0).abs() < 1e-12);
    assert_eq!(s.at(9.0).omega_rad_s, 30.0);
    // ψ(5) = 0.5 + 5 + 20 + 20 = 45.5 rad.
    assert!((s.at(5.0).psi_rad - 45.5).abs() < 1e-12);
    check_consistency(&s, 7.0, "table");
}

#[test]
fn omega_critical_and_t_critical_reproduce_all_28_table_entries() {
    let mv = iatr_engage().manoeuvre_info().unwrap();
    let mut checked = 0;
    for (a, table, cells) in CRITICAL_SPEED_TABLES {
        for (wind, (omega, pct, t_crit)) in TABLE_9_6_WIND_KN.iter().zip(cells) {
            let oc = thesis_omega_critical(*wind);
            let w = a * oc;
            assert!(
                (w - omega).abs() < 0.006,
                "{table} {wind} kn: Ω = {w:.3}, thesis {omega}"
            );
            let p = 100.0 * w / IATR_OMEGA_MAX_RAD_S;
            assert!(
                (p - pct).abs() < 0.011,
                "{table} {wind} kn: {p:.3} %Ω_max, thesis {pct}"
            );
            let t = critical_time(&mv, oc, a);
            assert!(
                (t - t_crit).abs() <= 0.001 + 1e-9,
                "{table} {wind} kn: t_crit = {t:.4} s, thesis {t_crit}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 28);
}

#[test]
fn disengagement_switch_time_is_28_thirds_minus_t_critical() {
    // Eq. 9.10 as reconstructed [R]: t_d,crit = 2 t_s + t_d − t_crit; implied values at
    // A = 1: 5.638, 5.582, 5.523, 5.495 s.
    let e = iatr_engage().manoeuvre_info().unwrap();
    let d = iatr_disengage().manoeuvre_info().unwrap();
    for (wind, expect) in [(35.0, 5.638), (45.0, 5.582), (55.0, 5.523), (60.0, 5.495)] {
        let oc = thesis_omega_critical(wind);
        let td = critical_time(&d, oc, 1.0);
        assert!((td - (28.0 / 3.0 - critical_time(&e, oc, 1.0))).abs() < 1e-12);
        assert!(
            (td - expect).abs() <= 0.001 + 1e-9,
            "{wind} kn: {td:.4} vs {expect}"
        );
        // The schedule itself passes Ω_critical there.
        assert!((iatr_disengage().at(td).omega_rad_s - oc).abs() < 1e-9);
    }
}

#[test]
fn omega_critical_fit_is_close_to_the_table_between_and_beyond_it() {
    // The fit Ω_c² = 159.8 + 0.1528 V² passes the Table 9.6 values within 0.025 rad/s.
    for (wind, oc) in [(35.0, 18.64), (45.0, 21.64), (55.0, 24.96), (60.0, 26.64)] {
        let fit = (159.8f64 + 0.1528 * wind * wind).sqrt();
        assert!((fit - oc).abs() < 0.025);
        assert!((thesis_omega_critical(wind + 1e-6) - fit).abs() < 1e-6);
    }
    // Table 9.5: 10 % of Ω_max is a 2.865 Hz hub frequency.
    assert!((0.1 * IATR_OMEGA_MAX_RAD_S / (2.0 * std::f64::consts::PI) - 2.865).abs() < 1e-3);
}

fn parse_manoeuvre(text: &str) -> bladesail::Result<SpeedSchedule> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Case {
        manoeuvre: SpeedScheduleSpec,
    }
    let (case, src) = SourceMap::parse::<Case>(Path::new("case.toml"), text)?;
    case.manoeuvre.build(&src, "manoeuvre")
}

#[test]
fn manoeuvre_table_defaults_to_the_iatr_and_rejects_bad_values() {
    let s = parse_manoeuvre("[manoeuvre]\nprofile = \"engage\"\n").unwrap();
    assert_eq!(s, iatr_engage());
    let e = parse_manoeuvre("[manoeuvre]\nprofile = \"engage\"\nduration_s = -1\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("case.toml:3") && e.contains("manoeuvre.duration_s") && e.contains("> 0"),
        "{e}"
    );
    let e = parse_manoeuvre(
        "[manoeuvre]\nprofile = \"table\"\ntime_s = [0, 2, 1]\nomega_rad_s = [0, 1, 2]\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("manoeuvre.time_s[2]") && e.contains("increase"),
        "{e}"
    );
    let e = parse_manoeuvre("[manoeuvre]\nprofile = \"spin\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("case.toml") && e.contains("spin") && e.contains("engage"),
        "{e}"
    );
    let e = parse_manoeuvre("[manoeuvre]\nprofile = \"engage\"\nomega_max = 3\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("omega_max"), "{e}");
}
