//! `bladesail run` end to end, and bad rotor/case input: every error names the file, the line,
//! the key and what is allowed (issue #3).

use bladesail::batch::case::Case;
use bladesail::Error;
use parquet::file::reader::{FileReader, SerializedFileReader};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("bladesail-rotorcli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The IATR rotor file with `from` replaced by `to` (which must occur).
fn iatr_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(root().join("sweeps/rotors/iatr.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

const CASE_REST: &str =
    "[manoeuvre]\nprofile = \"engage\"\n[numerics]\ndt_s = 1e-3\nt_end_s = 1.0\n";

/// The error of loading a case around `rotor` (text) with `case_rest`.
fn error_of(name: &str, rotor: &str, case_rest: &str) -> (Error, PathBuf, PathBuf) {
    let dir = scratch(name);
    let rotor_path = dir.join("rotor.toml");
    std::fs::write(&rotor_path, rotor).unwrap();
    let case_path = dir.join("case.toml");
    let text = format!("rotor = \"rotor.toml\"\n{case_rest}");
    std::fs::write(&case_path, &text).unwrap();
    let err = Case::load(&case_path).expect_err("bad input is refused");
    (err, rotor_path, case_path)
}

/// `err` is an input error in `file`, with a line, at `key` (unless empty), whose message holds
/// `words`.
fn assert_names(err: &Error, file: &Path, key: &str, words: &[&str]) {
    let text = err.to_string();
    match err {
        Error::Input {
            file: f,
            line,
            key: k,
            message,
        } => {
            assert_eq!(f, file, "{text}");
            assert!(line.is_some(), "a line: {text}");
            assert!(
                k.contains(key) || message.contains(key),
                "key {key}: {text}"
            );
            for w in words {
                assert!(text.contains(w), "{w:?} in {text}");
            }
        }
        other => panic!("not an input error: {other}"),
    }
}

#[test]
fn bad_rotor_files_name_file_line_key_and_range() {
    let cases: [(&str, &str, &str, &str, &[&str]); 5] = [
        (
            "flap_link = { length_m = 0.1155,",
            "flap_link = { length_m = -0.1155,",
            "hub.flap_link.length_m",
            "negative-link",
            &["-0.1155"],
        ),
        (
            "droop_deg = -1.0",
            "droop_deg = 2.0",
            "stops.droop_deg",
            "stop-order",
            &["stops.flap_deg"],
        ),
        (
            "radius_m = 1.53972",
            "radius_m = 1.2",
            "radius_m",
            "geometry",
            &["inconsistent geometry", "1.2"],
        ),
        (
            "blades = 1 ",
            "blades = 0 ",
            "blades",
            "blades",
            &["[1, 12]"],
        ),
        // A serde error: it names the file and the line (the key's), not the key.
        (
            "hinges = \"flap-lag\"",
            "hinges = \"gimbal\"",
            "",
            "hinge-kind",
            &["gimbal", "flap-lag", "none"],
        ),
    ];
    for (from, to, key, name, words) in cases {
        let (err, rotor, _) = error_of(name, &iatr_with(from, to), CASE_REST);
        assert_names(&err, &rotor, key, words);
    }
}

#[test]
fn bad_case_files_name_file_line_key_and_range() {
    let iatr = std::fs::read_to_string(root().join("sweeps/rotors/iatr.toml")).unwrap();
    let (err, _, case) = error_of(
        "dt",
        &iatr,
        "[manoeuvre]\nprofile = \"engage\"\n[numerics]\ndt_s = 0.0\nt_end_s = 1.0\n",
    );
    assert_names(&err, &case, "numerics.dt_s", &["0"]);
    // A missing rotor file.
    let dir = scratch("missing");
    let case = dir.join("case.toml");
    std::fs::write(&case, format!("rotor = \"nowhere.toml\"\n{CASE_REST}")).unwrap();
    let err = Case::load(&case).expect_err("no rotor file");
    assert_names(&err, &case, "rotor", &["nowhere.toml"]);
}

#[test]
fn a_newton_failure_ends_with_an_error_and_leaves_no_files() {
    let dir = scratch("newton");
    let case = dir.join("case.toml");
    let rotor = root().join("sweeps/rotors/iatr.toml");
    std::fs::write(
        &case,
        format!(
            "rotor = {:?}\n[manoeuvre]\nprofile = \"engage\"\n[numerics]\ndt_s = 50.0\nt_end_s = 100.0\nmax_halvings = 0\nnewton_max_iterations = 2\n",
            rotor.display().to_string()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        !run.status.success(),
        "a 50 s step in two iterations fails: {stderr}"
    );
    assert!(stderr.contains("Newton"), "{stderr}");
    let left: Vec<_> = std::fs::read_dir(&out).map_or(Vec::new(), |d| d.collect());
    assert!(left.is_empty(), "no partial files: {left:?}");
}

#[test]
fn run_writes_history_plots_and_metrics() {
    let dir = scratch("run");
    let out = dir.join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args([
            "run",
            root()
                .join("sweeps/cases/iatr-engage-vacuum.toml")
                .to_str()
                .unwrap(),
            "--json",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    for key in [
        "tip_down_pct_r",
        "tip_up_pct_r",
        "flap_angle_max_deg",
        "lag_angle_max_deg",
        "flap_link_force_max_n",
    ] {
        assert!(
            json[key].as_f64().is_some_and(f64::is_finite),
            "{key} in {json}"
        );
    }
    assert!(
        json["stop_impacts"].as_u64().is_some_and(|n| n > 0),
        "{json}"
    );
    // Resting on the droop stop at −1° (Table 9.4) at the start: the lowest flap angle.
    assert!((json["flap_angle_min_deg"].as_f64().unwrap() + 1.0).abs() < 0.05);
    let reader =
        SerializedFileReader::new(std::fs::File::open(out.join("history.parquet")).unwrap())
            .unwrap();
    let meta = reader.metadata();
    let columns: Vec<String> = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    for c in [
        "blade",
        "time_s",
        "tip_total_pct_r",
        "tip_elastic_pct_r",
        "flap_angle_deg",
        "lag_angle_deg",
        "flap_link_force_n",
        "root_force_3_n",
        "root_moment_2_nm",
        "tip_twist_deg",
        "stop_penetration_m",
    ] {
        assert!(columns.iter().any(|n| n == c), "{c} in {columns:?}");
    }
    // One blade (Fig. 9.6), 10 s at Δt = 1e-3 s kept every 10th step, plus the first sample.
    assert_eq!(meta.file_metadata().num_rows(), 1001);
    let png = std::fs::read(out.join("histories.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}
