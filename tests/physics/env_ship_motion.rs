//! Prescribed ship motion (Ch. 8): harmonic DOFs (Eqs. 8.1–8.3), records with
//! Froude/Mach scaling (Table 6.1), synthetic seas named like the thesis's files (Table 9.10), and
//! record errors.

use bladesail::input::ship_motion::{parse_record, ShipMotionSpec};
use bladesail::input::SourceMap;
use bladesail::physics::ship_motion::{thesis_sea_records, Scaling, SeaState, ShipMotion};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn build_in(dir: &Path, text: &str) -> bladesail::Result<ShipMotion> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Case {
        ship_motion: ShipMotionSpec,
    }
    let (case, src) = SourceMap::parse::<Case>(&dir.join("case.toml"), text)?;
    case.ship_motion.build(&src, "ship_motion")
}

#[test]
fn synthetic_wave_elevation_has_the_significant_height_and_is_reproducible() {
    for (name, tp) in [("4_030_10", None), ("6_090_15", Some(12.0))] {
        let mut state = SeaState::from_name(name).unwrap();
        if let Some(tp) = tp {
            state.peak_period_s = tp;
        }
        let sea = state.generate();
        // Hs = 4σ_η over a three-hour record sampled at 0.5 s.
        let n = 21_600;
        let var = (0..n)
            .map(|i| sea.wave_elevation_m(0.5 * i as f64).powi(2))
            .sum::<f64>()
            / n as f64;
        let hs = 4.0 * var.sqrt();
        let target = state.significant_height_m;
        assert!(
            (hs / target - 1.0).abs() < 0.05,
            "{name}: Hs = {hs:.3} m, wanted {target} m"
        );
        assert_eq!(state.generate(), sea, "same seed, same sea");
        let other = SeaState {
            seed: state.seed + 1,
            ..state.clone()
        }
        .generate();
        assert_ne!(other.elevation, sea.elevation);
    }
    // Pierson–Moskowitz default: Tp ≈ 10 s for Hs = 4 m (our estimate).
    let s = SeaState::from_name("4_000_10").unwrap();
    assert!((s.peak_period_s - 10.0).abs() < 0.1, "{}", s.peak_period_s);
}

#[test]
fn thesis_record_names_round_trip() {
    for name in ["4_000_10", "4_030_10", "4_060_10", "4_090_10", "4_045_25"] {
        let s = SeaState::from_name(name).unwrap();
        assert_eq!(s.name(), name);
    }
    let s = SeaState::from_name("4_045_25").unwrap();
    assert_eq!(
        (s.significant_height_m, s.heading_deg, s.ship_speed_kn),
        (4.0, 45.0, 25.0)
    );
    assert!(SeaState::from_name("4_045").is_none());
}

#[test]
fn committed_sea_records_equal_the_generated_ones() {
    // sweeps/sea/<name>.csv for Table 9.10 (and App. G's 4_045_25); BLADESAIL_REGENERATE=1
    // rewrites them.
    let dir = root().join("sweeps/sea");
    let regenerate = std::env::var_os("BLADESAIL_REGENERATE").is_some();
    for (name, text) in thesis_sea_records() {
        let file = dir.join(format!("{name}.csv"));
        if regenerate {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&file, &text).unwrap();
        }
        let committed =
            std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(
            committed == text,
            "{} differs from the generator (BLADESAIL_REGENERATE=1)",
            file.display()
        );
    }
}

#[test]
fn beam_seas_roll_and_head_seas_pitch() {
    let rms = |name: &str, dof: usize| {
        let m = ShipMotion::synthetic(
            &SeaState::from_name(name).unwrap().generate(),
            Scaling::NONE,
        );
        let n = 4000;
        let s = (0..n)
            .map(|i| {
                let st = m.at(0.5 * i as f64);
                let v = if dof < 3 {
                    st.position_m[dof]
                } else {
                    st.attitude_rad[dof - 3]
                };
                v * v
            })
            .sum::<f64>()
            / n as f64;
        s.sqrt()
    };
    // Roll dominates in beam seas (4_090_10), pitch in head seas (4_000_10).
    assert!(rms("4_090_10", 3) > 5.0 * rms("4_000_10", 3).max(1e-6));
    assert!(rms("4_000_10", 4) > 5.0 * rms("4_090_10", 4).max(1e-6));
    // A frigate in Hs = 4 m: roll of a few degrees in beam seas, heave of about a metre.
    let roll = rms("4_090_10", 3).to_degrees();
    assert!(roll > 1.0 && roll < 15.0, "roll RMS {roll}°");
    let heave = rms("4_000_10", 2);
    assert!(heave > 0.3 && heave < 2.0, "heave RMS {heave} m");
}

#[test]
fn records_reproduce_the_synthetic_motion_and_scale_like_froude_and_mach() {
    let sea = SeaState::from_name("4_045_25").unwrap().generate();
    let exact = ShipMotion::synthetic(&sea, Scaling::NONE);
    let text = sea.record_csv(60.0, 0.2);
    let record = parse_record(Path::new("4_045_25.csv"), &text).unwrap();
    let from_file = ShipMotion::record(record.clone(), Scaling::NONE);
    for t in [3.05, 17.77, 42.1] {
        let (a, b) = (exact.at(t), from_file.at(t));
        assert!(
            (a.position_m - b.position_m).norm() < 2e-3,
            "{t}: {} vs {}",
            a.position_m,
            b.position_m
        );
        assert!((a.attitude_rad - b.attitude_rad).norm() < 2e-4);
        assert!((a.velocity_m_s - b.velocity_m_s).norm() < 2e-2);
        assert!((a.attitude_rate_rad_s - b.attitude_rate_rad_s).norm() < 2e-3);
    }
    // Without the rate columns the natural spline's slopes stand in for them.
    let no_rates: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(',').take(7).collect::<Vec<_>>().join(","))
        .collect::<Vec<_>>()
        .join("\n");
    let spline = ShipMotion::record(
        parse_record(Path::new("x.csv"), &no_rates).unwrap(),
        Scaling::NONE,
    );
    let (a, b) = (exact.at(30.3), spline.at(30.3));
    assert!((a.velocity_m_s - b.velocity_m_s).norm() < 0.05 * (1.0 + a.velocity_m_s.norm()));
    assert!(
        (a.attitude_rate_rad_s - b.attitude_rate_rad_s).norm()
            < 0.05 * (1e-3 + a.attitude_rate_rad_s.norm())
    );
    assert!(
        (a.acceleration_m_s2 - b.acceleration_m_s2).norm()
            < 0.2 * (0.1 + a.acceleration_m_s2.norm())
    );

    // Table 3.3: Froude n = 1/12 — time √n, length n, velocity √n, acceleration 1, angular rate
    // 1/√n; Mach n = 1/6 — time n, velocity 1, acceleration 1/n, angular rate 1/n.
    for (sc, n) in [
        (Scaling::froude(1.0 / 12.0), 1.0 / 12.0),
        (Scaling::mach(1.0 / 6.0), 1.0 / 6.0),
    ] {
        let model = ShipMotion::record(record.clone(), sc);
        let full = from_file.at(20.0);
        let m = model.at(20.0 * sc.time);
        let ratio = |a: f64, b: f64| a / b;
        assert!((ratio(m.position_m[2], full.position_m[2]) - n).abs() < 1e-9);
        assert!((ratio(m.velocity_m_s[2], full.velocity_m_s[2]) - n / sc.time).abs() < 1e-9);
        assert!(
            (ratio(m.acceleration_m_s2[2], full.acceleration_m_s2[2]) - n / sc.time.powi(2)).abs()
                < 1e-6
        );
        assert!((m.attitude_rad[0] - full.attitude_rad[0]).abs() < 1e-12);
        assert!(
            (ratio(m.attitude_rate_rad_s[0], full.attitude_rate_rad_s[0]) - 1.0 / sc.time).abs()
                < 1e-9
        );
    }
    assert!((Scaling::mach(1.0 / 6.0).time - 1.0 / 6.0).abs() < 1e-15);
    assert!((Scaling::froude(1.0 / 12.0).time - (1.0f64 / 12.0).sqrt()).abs() < 1e-15);
}

#[test]
fn harmonic_roll_follows_eqs_8_1_to_8_3() {
    // Ch. 8 sub-phase I: 5° roll at 0.45 Hz.
    let m = build_in(
        Path::new("."),
        "[ship_motion]\nsource = \"harmonic\"\nroll = [{ amplitude_deg = 5.0, frequency_hz = 0.45 }]\n",
    )
    .unwrap();
    let (a, w) = (5f64.to_radians(), 2.0 * PI * 0.45);
    for t in [0.1, 0.7, 2.3] {
        let s = m.at(t);
        assert!((s.attitude_rad[0] - a * (w * t).sin()).abs() < 1e-12);
        assert!((s.attitude_rate_rad_s[0] - a * w * (w * t).cos()).abs() < 1e-12);
        assert!((s.attitude_acc_rad_s2[0] + a * w * w * (w * t).sin()).abs() < 1e-12);
        assert_eq!(s.position_m.norm(), 0.0);
    }
}

#[test]
fn record_and_synthetic_sources_from_a_case_file() {
    let dir = root().join("sweeps");
    let rec = build_in(
        &dir,
        "[ship_motion]\nsource = \"record\"\nfile = \"sea/4_030_10.csv\"\nscaling = \"mach\"\nscale = 0.16666666666666667\nstart_s = 5\n",
    )
    .unwrap();
    let syn = build_in(
        &dir,
        "[ship_motion]\nsource = \"synthetic\"\nname = \"4_030_10\"\nscaling = \"mach\"\nscale = 0.16666666666666667\nstart_s = 5\n",
    )
    .unwrap();
    for t in [0.0, 1.3, 4.0] {
        let (a, b) = (rec.at(t), syn.at(t));
        assert!(
            (a.position_m - b.position_m).norm() < 1e-3,
            "{t}: {} vs {}",
            a.position_m,
            b.position_m
        );
        assert!((a.attitude_rad - b.attitude_rad).norm() < 1e-4);
    }
    // A quiescent window: the selected start keeps |roll| and |heave acceleration| in bounds.
    let q = build_in(
        &dir,
        "[ship_motion]\nsource = \"synthetic\"\nname = \"4_030_10\"\nscaling = \"mach\"\nscale = 0.16666666666666667\n[ship_motion.quiescent]\nwindow_s = 4\nmax_roll_deg = 2\nmax_heave_acc_m_s2 = 12\nsearch_until_s = 60\n",
    )
    .unwrap();
    for i in 0..=80 {
        let s = q.at(0.05 * i as f64);
        assert!(
            s.acceleration_m_s2[2].abs() <= 12.5,
            "heave acceleration {}",
            s.acceleration_m_s2[2]
        );
        assert!(
            s.attitude_rad[0].abs().to_degrees() <= 2.1,
            "roll {} at {}",
            s.attitude_rad[0].to_degrees(),
            0.05 * i as f64
        );
    }
    let e = build_in(
        &dir,
        "[ship_motion]\nsource = \"synthetic\"\nname = \"4_090_10\"\n[ship_motion.quiescent]\nwindow_s = 30\nmax_roll_deg = 0.01\nmax_heave_acc_m_s2 = 0.001\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("ship_motion.quiescent") && e.contains("no 30 s window"),
        "{e}"
    );
    let e = build_in(
        &dir,
        "[ship_motion]\nsource = \"synthetic\"\nname = \"4-030-10\"\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("ship_motion.name") && e.contains("4_030_10"),
        "{e}"
    );
    let e = build_in(
        &dir,
        "[ship_motion]\nsource = \"record\"\nfile = \"sea/4_030_10.csv\"\nscale = 0.5\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("ship_motion.scale"), "{e}");
}

#[test]
fn bad_records_name_the_file_and_line() {
    let header = "# comment\nt_s,surge_m,sway_m,heave_m,roll_rad,pitch_rad,yaw_rad\n";
    let err = |body: &str| {
        parse_record(Path::new("sea/bad.csv"), &format!("{header}{body}"))
            .unwrap_err()
            .to_string()
    };
    let e = err("0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n");
    assert!(
        e.contains("sea/bad.csv:5") && e.contains("time must increase"),
        "{e}"
    );
    let e = err("0,0,0,0,0,0,0\n0.1,0,0,NaN,0,0,0\n");
    assert!(
        e.contains("sea/bad.csv:4") && e.contains("`heave_m` must be a finite number"),
        "{e}"
    );
    let e = err("0,0,0,0,0,0,0\n0.1,0,0,0,0,0\n");
    assert!(e.contains("sea/bad.csv:4") && e.contains("found 6"), "{e}");
    let e = err("0,0,0,0,0,0,zero\n");
    assert!(e.contains("sea/bad.csv:3") && e.contains("`zero`"), "{e}");
    let e = parse_record(
        Path::new("r.csv"),
        "t,surge,sway,heave,roll,pitch\n0,0,0,0,0,0\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("r.csv:1") && e.contains("missing column `yaw`"),
        "{e}"
    );
    let e = parse_record(
        Path::new("r.csv"),
        "t,surge,sway,heave,roll,pitch,yaw,roll_rate\n0,0,0,0,0,0,0,0\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("all six rate columns"), "{e}");
    // Through a case file: the record's own path and line.
    let dir = std::env::temp_dir().join(format!("bladesail-env-sea-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("r.csv"),
        format!("{header}0,0,0,0,0,0,0\n-1,0,0,0,0,0,0\n"),
    )
    .unwrap();
    let e = build_in(
        &dir,
        "[ship_motion]\nsource = \"record\"\nfile = \"r.csv\"\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("r.csv:4") && e.contains("time must increase"),
        "{e}"
    );
}

#[test]
fn a_record_s_end_samples_carry_its_rates() {
    // A deck rising at 2 m/s from t = 0 to 1 s: at its first and last samples the ship moves
    // as recorded (an equilibrium at t = 0 moves with it, so the run starts without a jump in
    // the hub's velocity); outside the record the end pose is held at rest.
    let dir = std::env::temp_dir().join(format!("bladesail-env-ends-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from(
        "t,surge,sway,heave,roll,pitch,yaw,surge_rate,sway_rate,heave_rate,roll_rate,pitch_rate,yaw_rate\n",
    );
    for i in 0..=10 {
        let t = 0.1 * i as f64;
        csv += &format!("{t},0,0,{},0,0,0,0,0,2,0,0,0\n", 2.0 * t);
    }
    std::fs::write(dir.join("rising.csv"), csv).unwrap();
    let motion = build_in(
        &dir,
        "[ship_motion]\nsource = \"record\"\nfile = \"rising.csv\"\n",
    )
    .unwrap();
    for t in [0.0, 0.55, 1.0] {
        let heave_rate = motion.at(t).velocity_m_s[2];
        assert!((heave_rate - 2.0).abs() < 1e-12, "t = {t}: {heave_rate}");
    }
    let after = motion.at(1.5);
    assert_eq!(after.velocity_m_s[2], 0.0);
    assert!((after.position_m[2] - 2.0).abs() < 1e-12);
}
