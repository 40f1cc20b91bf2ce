//! Bad input and faults end in a clear error before any work, never a hang, a panic or lost
//! results: the run length, two sweeps into one folder, the thread count, a closed stdout.

use bladesail::commands::sweep::SweepOutcome;
use bladesail::output::lock::lock_output_dir;
use bladesail::{BackendChoice, Case, Error, Quiet, SweepOptions};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-limits-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep file run into `out` on one CPU thread.
fn one_thread(sweep: &Path, out: &Path, resume: bool) -> bladesail::Result<SweepOutcome> {
    let options = SweepOptions {
        threads: Some(1),
        backend: BackendChoice::Cpu,
        ..Default::default()
    };
    bladesail::commands::sweep::run(sweep, Some(out), resume, &options, &Quiet)
}

/// A short engagement of the rotor file `rotor` (its text), written into `dir`.
fn case_on_rotor(dir: &Path, rotor: &str) -> bladesail::Result<Case> {
    std::fs::write(dir.join("rotor.toml"), rotor).unwrap();
    let text = "rotor = \"rotor.toml\"\n[manoeuvre]\nprofile = \"engage\"\n\
                [numerics]\ndt_s = 1e-3\nt_end_s = 0.01\n";
    Case::parse(&dir.join("case.toml"), text)
}

fn case_with(numerics: &str) -> bladesail::Result<Case> {
    let text = format!(
        "rotor = {:?}\n[manoeuvre]\nprofile = \"engage\"\n[numerics]\n{numerics}\n",
        root().join("sweeps/rotors/iatr.toml").display().to_string()
    );
    Case::parse(Path::new("limits.toml"), &text)
}

#[test]
fn the_run_length_is_finite_bounded_and_a_whole_number_of_steps() {
    for (t_end, expect) in [
        ("inf", "must be a finite number"),
        ("nan", "must be a finite number"),
        ("-1.0", "finite number > 0"),
        ("1e300", "|x| ≤ 1e20"),
        ("1e12", "at most 1e8"),
        ("0.05", "whole number of steps"),
        ("0.02", "at least two steps"),
    ] {
        let numerics = format!("dt_s = 0.02\nt_end_s = {t_end}");
        match case_with(&numerics) {
            Err(Error::Input { key, message, .. }) => {
                assert_eq!(key, "numerics.t_end_s", "{t_end}: {message}");
                assert!(message.contains(expect), "{t_end}: {message}");
            }
            other => panic!("t_end_s = {t_end}: {other:?}"),
        }
    }
    let nearest = case_with("dt_s = 0.02\nt_end_s = 0.05")
        .unwrap_err()
        .to_string();
    assert!(
        nearest.contains("0.04") && nearest.contains("0.06"),
        "{nearest}"
    );
    // 10 s of 1 ms steps is 10⁴ steps, ending at 10 s.
    let case = case_with("dt_s = 1.0e-3\nt_end_s = 10.0").unwrap();
    assert_eq!(case.steps(), 10_000);
}

#[test]
fn a_second_sweep_into_a_locked_folder_is_refused_before_it_writes() {
    let out = scratch("lock");
    let held = lock_output_dir(&out).unwrap();
    let sweep = root().join("sweeps/iatr-shol-quick.toml");
    match one_thread(&sweep, &out, false) {
        Err(Error::Output { path, message }) => {
            assert_eq!(path, out);
            assert!(message.contains("another bladesail run"), "{message}");
        }
        Err(other) => panic!("{other}"),
        Ok(_) => panic!("the second sweep ran"),
    }
    let written: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        written,
        vec![".bladesail.lock".to_string()],
        "nothing else written"
    );
    // Released with its guard (and by the system when a process ends, killed or not). A test
    // beside this one that starts a process can share the lock's open file between its fork and
    // exec for an instant, so the release is awaited briefly rather than required at once.
    drop(held);
    let mut again = lock_output_dir(&out);
    for _ in 0..100 {
        if again.is_ok() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
        again = lock_output_dir(&out);
    }
    assert!(again.is_ok(), "{again:?}");
}

#[test]
fn a_thread_count_of_zero_is_refused() {
    let out = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args(["sweep", "--threads", "0"])
        .arg(root().join("sweeps/iatr-shol-quick.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--threads") && stderr.contains("≥ 1"),
        "{stderr}"
    );
}

#[test]
fn a_reader_that_goes_away_ends_the_output_quietly() {
    // `bladesail section … | head -c 1`: the pipe closes after the first byte.
    let mut child = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .arg("section")
        .arg(root().join("sweeps/sections/iatr_mfc.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(status.code(), Some(0), "{stderr}");
}

/// A short IATR engagement base case (0.05 s) in `dir`, with `[actuation]` `actuation`.
fn short_base(dir: &Path, actuation: &str) {
    std::fs::write(
        dir.join("base.toml"),
        format!(
            "rotor = {:?}\n[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.02\nduration_s = 0.1\n\
             [environment]\nmodel = \"linear\"\nwind_kn = 35.0\nwod_deg = 0.0\n\
             [actuation]\n{actuation}\n[numerics]\ndt_s = 1.0e-3\nt_end_s = 0.05\n",
            root().join("sweeps/rotors/iatr.toml").display().to_string()
        ),
    )
    .unwrap();
}

fn sweep_in(dir: &Path, axes: &str) -> bladesail::Result<SweepOutcome> {
    std::fs::write(
        dir.join("sweep.toml"),
        format!(
            "name = \"t\"\nbase = \"base.toml\"\n[axes]\n\"environment.wod_deg\" = [0, 90]\n{axes}"
        ),
    )
    .unwrap();
    one_thread(&dir.join("sweep.toml"), &dir.join("out"), false)
}

#[test]
fn every_axis_that_varies_gets_its_own_plot_group() {
    // Keys the strategy label does not show: the switch-on time, and the actuator under `none`.
    for (tag, actuation, axis) in [
        (
            "on",
            "strategy = \"dc\"",
            "\"actuation.on_s\" = [0.01, 0.02]",
        ),
        (
            "actuator",
            "strategy = \"none\"",
            "\"actuator\" = [\"mfc\", \"afc\"]",
        ),
    ] {
        let dir = scratch(&format!("groups-{tag}"));
        short_base(&dir, actuation);
        let outcome = sweep_in(&dir, axis).unwrap_or_else(|e| panic!("{tag}: {e}"));
        let groups: Vec<String> = outcome
            .report
            .expect("a whole sweep's report")
            .groups
            .iter()
            .map(|g| format!("{} / {}", g.manoeuvre, g.strategy))
            .collect();
        assert_eq!(groups.len(), 2, "{tag}: {groups:?}");
        assert_ne!(groups[0], groups[1], "{tag}");
    }
}

#[test]
fn a_repeated_axis_value_is_refused_before_any_case_runs() {
    let dir = scratch("repeat");
    short_base(&dir, "strategy = \"none\"");
    match sweep_in(&dir, "\"environment.wind_kn\" = [35, 35]") {
        Err(Error::Input { key, message, .. }) => {
            assert_eq!(key, "axes.environment.wind_kn");
            assert!(message.contains("values 1 and 2 are the same"), "{message}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
    assert!(!dir.join("out").exists(), "nothing written");
}

#[test]
fn a_list_of_the_wrong_length_is_an_error_naming_its_key() {
    let dir = scratch("lengths");
    let beam = std::fs::read_to_string(root().join("sweeps/beams/steady-rotation.toml")).unwrap();
    for (tag, find, replace, key, got, expected) in [
        (
            "curvature",
            "length_m = 0.8001\n",
            "length_m = 0.8001\ncurvature_per_m = [0.0, 0.0, 0.0, 99.0]\n",
            "segment[0].curvature_per_m",
            4,
            3,
        ),
        (
            "tip force",
            "[analysis]",
            "[load]\ntip_force_n = [0.0, 0.0, 1.0, 99.0]\n[analysis]",
            "load.tip_force_n",
            4,
            3,
        ),
        (
            "short",
            "length_m = 0.8001\n",
            "length_m = 0.8001\ncurvature_per_m = [0.0, 0.1]\n",
            "segment[0].curvature_per_m",
            2,
            3,
        ),
    ] {
        let path = dir.join("beam.toml");
        std::fs::write(&path, beam.replacen(find, replace, 1)).unwrap();
        match bladesail::commands::beam::run(&path, Some(&dir.join("out"))) {
            Err(Error::Input {
                key: k, message, ..
            }) => {
                assert_eq!(k, key, "{tag}: {message}");
                assert!(
                    message.contains(&format!("invalid length {got}"))
                        && message.contains(&format!("exactly {expected}")),
                    "{tag}: {message}"
                );
            }
            other => panic!("{tag}: {:?}", other.map(|_| ())),
        }
    }
    // An actuator vector of 7 in a rotor file.
    let rotor = std::fs::read_to_string(root().join("sweeps/rotors/iatr.toml"))
        .unwrap()
        .replace(
            "vectors.mfc = [81.1139, 0.0, 0.0, -0.4905, -0.0019, -0.7093]",
            "vectors.mfc = [81.1139, 0.0, 0.0, -0.4905, -0.0019, -0.7093, 1.0]",
        );
    match case_on_rotor(&dir, &rotor) {
        Err(Error::Input { key, message, .. }) => {
            assert_eq!(key, "actuators.vectors.mfc", "{message}");
            assert!(message.contains("invalid length 7"), "{message}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn a_value_of_neither_allowed_form_names_both_forms() {
    // `load.gravity` is a switch or a vector: the error says so rather than serde's
    // "did not match any variant of untagged enum".
    let dir = scratch("gravity");
    let beam = std::fs::read_to_string(root().join("sweeps/beams/steady-rotation.toml")).unwrap();
    let path = dir.join("beam.toml");
    std::fs::write(
        &path,
        beam.replacen("[analysis]", "[load]\ngravity = \"yes\"\n[analysis]", 1),
    )
    .unwrap();
    match bladesail::commands::beam::run(&path, Some(&dir.join("out"))) {
        Err(Error::Input { key, message, .. }) => {
            assert_eq!(key, "load.gravity", "{message}");
            assert!(
                message.contains("expected true, false or a vector [x, y, z] in m/s²")
                    && !message.contains("untagged"),
                "{message}"
            );
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn no_input_takes_an_infinite_or_undefined_number() {
    let dir = scratch("finite");
    let rotor = std::fs::read_to_string(root().join("sweeps/rotors/iatr.toml")).unwrap();
    for (tag, find, replace, key) in [
        (
            "damper",
            "lag_damper_nms = 50.0",
            "lag_damper_nms = inf",
            "hub.lag_damper_nms",
        ),
        (
            "vector",
            "vectors.mfc = [81.1139, 0.0,",
            "vectors.mfc = [81.1139, nan,",
            "actuators.vectors.mfc[1]",
        ),
        (
            "speed",
            "omega_max_rad_s = 180.0",
            "omega_max_rad_s = -inf",
            "omega_max_rad_s",
        ),
    ] {
        match case_on_rotor(&dir, &rotor.replacen(find, replace, 1)) {
            Err(Error::Input {
                file,
                key: k,
                message,
                ..
            }) => {
                assert_eq!(k, key, "{tag}: {message}");
                assert!(file.ends_with("rotor.toml"), "{tag}: {}", file.display());
                assert!(message.contains("finite"), "{tag}: {message}");
            }
            other => panic!("{tag}: {:?}", other.map(|_| ())),
        }
    }
}

#[test]
fn no_input_takes_a_number_beyond_any_physical_value() {
    // A key without a physical range of its own (a density) still cannot be 1e300.
    let dir = scratch("magnitude");
    let rotor = std::fs::read_to_string(root().join("sweeps/rotors/iatr.toml"))
        .unwrap()
        .replacen(
            "mass_per_length_kg_m = 0.3969           # Eq. 9.5",
            "mass_per_length_kg_m = 1e300",
            1,
        );
    match case_on_rotor(&dir, &rotor) {
        Err(Error::Input {
            key, message, line, ..
        }) => {
            assert_eq!(key, "segment[0].section.mass_per_length_kg_m", "{message}");
            assert!(line.is_some(), "{message}");
            assert!(message.contains("|x| ≤ 1e20"), "{message}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn an_absurd_hub_speed_is_refused() {
    let dir = scratch("speed");
    let rotor = std::fs::read_to_string(root().join("sweeps/rotors/iatr.toml"))
        .unwrap()
        .replacen("omega_max_rad_s = 180.0", "omega_max_rad_s = 1e6", 1);
    match case_on_rotor(&dir, &rotor) {
        Err(Error::Input { key, message, .. }) => {
            assert_eq!(key, "omega_max_rad_s", "{message}");
            assert!(message.contains("10000"), "{message}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn sizes_are_bounded_before_anything_is_allocated() {
    let dir = scratch("sizes");
    for (tag, file, find, replace, key) in [
        (
            "plies",
            "bb1.toml",
            "angle_deg = 0.0, count = 4 }",
            "angle_deg = 0.0, count = 4000000000 }",
            "count",
        ),
        (
            "pieces",
            "iatr_afc.toml",
            "pieces = 80 }",
            "pieces = 2000000000 }",
            "pieces",
        ),
    ] {
        let text = std::fs::read_to_string(root().join("sweeps/sections").join(file))
            .unwrap()
            .replacen(find, replace, 1);
        let path = dir.join(file);
        std::fs::write(&path, text).unwrap();
        match bladesail::input::section::analyze_file(&path) {
            Err(Error::Input {
                key: k, message, ..
            }) => {
                assert!(k.ends_with(key), "{tag}: {k}: {message}");
                assert!(
                    message.contains("must be an integer in [1, "),
                    "{tag}: {message}"
                );
            }
            other => panic!("{tag}: {:?}", other.map(|_| ())),
        }
    }
    // 1500 points on the diagonal of a 1500³ grid (3.4e9 points): refused as incomplete
    // without allocating the grid.
    let mut csv = String::from("x_m,y_m,z_m,u,v,w\n");
    for i in 0..1500 {
        let c = i as f64 * 0.1;
        csv += &format!("{c},{c},{c},1,0,0\n");
    }
    let grid = dir.join("diagonal.csv");
    std::fs::write(&grid, csv).unwrap();
    let message = bladesail::input::environment::read_grid(&grid, 1.0, [0.0; 3])
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("1500 rows for a 1500 × 1500 × 1500 grid"),
        "{message}"
    );
}

#[test]
fn a_name_cannot_leave_results_and_a_planted_link_is_not_written_through() {
    for name in ["../../x", "/x", ".hidden", "a b"] {
        let text = format!(
            "name = {name:?}\nrotor = {:?}\n[manoeuvre]\nprofile = \"engage\"\n[numerics]\ndt_s = 1e-3\nt_end_s = 0.01\n",
            root().join("sweeps/rotors/iatr.toml").display().to_string()
        );
        match Case::parse(Path::new("named.toml"), &text) {
            Err(Error::Input { key, message, .. }) => {
                assert_eq!(key, "name", "{name}: {message}");
                assert!(message.contains("plain name"), "{name}: {message}");
            }
            other => panic!("{name}: {:?}", other.map(|_| ())),
        }
    }
    // A link planted at the temporary name is replaced, not followed.
    let dir = scratch("link");
    let target = dir.join("victim.txt");
    std::fs::write(&target, "keep").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(&target, dir.join("out.txt.partial")).unwrap();
    bladesail::output::atomic::write_atomic(&dir.join("out.txt"), b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    assert_eq!(std::fs::read_to_string(dir.join("out.txt")).unwrap(), "new");
    assert!(!dir.join("out.txt.partial").exists());
}

#[test]
fn run_checks_its_output_folder_before_the_simulation() {
    let dir = scratch("unwritable");
    // A file where the output folder should be.
    std::fs::write(dir.join("out"), "a file").unwrap();
    let case = root().join("sweeps/cases/iatr-engage-vacuum.toml");
    let started = std::time::Instant::now();
    let err = bladesail::commands::run::run(&case, Some(&dir.join("out"))).unwrap_err();
    assert!(matches!(err, Error::Output { .. }), "{err}");
    assert!(
        started.elapsed().as_secs_f64() < 5.0,
        "refused before the 10 s run"
    );
}

#[test]
fn the_strategy_label_names_the_actuator_the_rotor_defaults_to() {
    // The IATR's `actuators.default` is "afc"; a case that names none drives it.
    let dir = scratch("label");
    short_base(&dir, "strategy = \"dc\"");
    let outcome = sweep_in(&dir, "").unwrap();
    let labels: Vec<&str> = outcome
        .report
        .as_ref()
        .expect("a whole sweep's report")
        .groups
        .iter()
        .map(|g| g.strategy.as_str())
        .collect();
    assert_eq!(labels, vec!["dc-afc"]);
}

#[test]
fn resume_refuses_a_rotor_file_edited_since_the_kill() {
    let dir = scratch("rotor-hash");
    std::fs::copy(
        root().join("sweeps/rotors/iatr.toml"),
        dir.join("rotor.toml"),
    )
    .unwrap();
    short_base(&dir, "strategy = \"none\"");
    let base = std::fs::read_to_string(dir.join("base.toml")).unwrap();
    let rotor_line = base.lines().next().unwrap().to_string();
    std::fs::write(
        dir.join("base.toml"),
        base.replacen(&rotor_line, "rotor = \"rotor.toml\"", 1),
    )
    .unwrap();
    sweep_in(&dir, "").unwrap();
    let rotor = std::fs::read_to_string(dir.join("rotor.toml")).unwrap();
    std::fs::write(
        dir.join("rotor.toml"),
        rotor.replacen("lag_damper_nms = 50.0", "lag_damper_nms = 60.0", 1),
    )
    .unwrap();
    let resumed = one_thread(&dir.join("sweep.toml"), &dir.join("out"), true);
    match resumed {
        Err(Error::Output { message, .. }) => assert!(message.contains("rotor file"), "{message}"),
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn a_sweep_starts_without_display_server_noise() {
    // With Mesa's Vulkan drivers installed (lavapipe in CI) and no desktop session, the GPU
    // probe must not make libwayland print "XDG_RUNTIME_DIR is invalid".
    let dir = scratch("quiet");
    short_base(&dir, "strategy = \"none\"");
    std::fs::write(
        dir.join("sweep.toml"),
        "name = \"quiet\"\nbase = \"base.toml\"\n[axes]\n\"environment.wod_deg\" = [0, 90]\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args(["sweep", "--threads", "1", "--out"])
        .arg(dir.join("out"))
        .arg(dir.join("sweep.toml"))
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
}

#[test]
fn a_rotor_blade_refuses_beamdyns_stress_damping() {
    // The GPU kernel twins the thesis's Rayleigh damping only; a rotor that asked for BeamDyn's
    // μ would run differently on the two backends.
    let dir = scratch("rotor-mu");
    let rotor = std::fs::read_to_string(root().join("sweeps/rotors/iatr.toml")).unwrap()
        + "\n[damping]\nmu = [0.0, 0.0, 0.0, 0.0, 0.001, 0.0]\n";
    match case_on_rotor(&dir, &rotor) {
        Err(Error::Input { key, message, .. }) => {
            assert_eq!(key, "damping.mu", "{message}");
            assert!(message.contains("beam files"), "{message}");
        }
        other => panic!("{:?}", other.map(|c| c.name)),
    }
}
