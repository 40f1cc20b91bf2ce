//! `bladesail airfoil` end to end: the example files run, `--json` carries the documented keys,
//! and bad input exits with code 2 and a message naming the file and key (or line).

use std::path::{Path, PathBuf};
use std::process::Command;

fn bladesail(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sweeps/airfoils")
        .join(name)
        .display()
        .to_string()
}

fn write(name: &str, text: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn example_files_run_and_json_has_the_documented_keys() {
    for name in [
        "naca0012_attached_k0.1.toml",
        "naca0012_fig5_4_attached.toml",
        "naca0012_fig5_6_dynamic_stall.toml",
        "naca64a010_froude_quasi_steady.toml",
        "flat_plate_table.toml",
    ] {
        let out = bladesail(&["airfoil", &example(name), "--json"]);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON report");
        for key in ["alpha_deg", "cl", "cd", "cm"] {
            let arr = v[key]
                .as_array()
                .unwrap_or_else(|| panic!("{name}: `{key}` array"));
            assert_eq!(
                arr.len() as u64,
                v["steps_per_cycle"].as_u64().unwrap(),
                "{name}: one cycle in `{key}`"
            );
        }
        for key in ["cl_max", "cl_min", "cd_max", "cm_min"] {
            assert!(v[key].as_f64().unwrap().is_finite(), "{name}: `{key}`");
        }
        assert!(v.get("cl1_amp_ratio").is_some() && v.get("cl1_phase_deg").is_some());
    }
    let out = bladesail(&["airfoil", &example("naca0012_attached_k0.1.toml"), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ratio = v["cl1_amp_ratio"]
        .as_f64()
        .expect("attached case has a harmonic ratio");
    assert!(
        ratio > 0.7 && ratio < 1.0,
        "lift deficiency at k = 0.1: {ratio}"
    );
    let stall = bladesail(&[
        "airfoil",
        &example("naca0012_fig5_6_dynamic_stall.toml"),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&stall.stdout).unwrap();
    assert!(
        v["cl1_amp_ratio"].is_null(),
        "no harmonic comparison through stall"
    );
}

#[test]
fn text_output_is_a_short_summary() {
    let out = bladesail(&["airfoil", &example("naca0012_attached_k0.1.toml")]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("naca0012") && text.contains("amplitude ratio"),
        "{text}"
    );
    assert!(text.lines().count() <= 4, "{text}");
}

const GOOD: &str = r#"
[airfoil]
name = "naca0012"
chord_m = 0.5

[motion]
mach = 0.2
alpha_mean_deg = 0.0
alpha_amp_deg = 2.0
reduced_frequency = 0.1
cycles = 2
steps_per_cycle = 90

[model]
kind = "unsteady"
"#;

fn failure(name: &str, text: &str) -> String {
    let path = write(name, text);
    let out = bladesail(&["airfoil", path.to_str().unwrap()]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{name}: exit code 2 on bad input"
    );
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains(name),
        "{name}: the message names the file: {stderr}"
    );
    stderr
}

#[test]
fn bad_keys_and_values_name_the_file_and_key() {
    let e = failure(
        "aero_cli_unknown.toml",
        &GOOD.replace("cycles = 2", "cycles = 2\nspeed_kn = 3"),
    );
    assert!(
        e.contains("speed_kn") && e.contains(":12"),
        "unknown key with its line: {e}"
    );
    let e = failure(
        "aero_cli_kind.toml",
        &GOOD.replace("\"unsteady\"", "\"potential\""),
    );
    assert!(
        e.contains("potential") && e.contains("leishman-beddoes"),
        "allowed kinds listed: {e}"
    );
    let e = failure(
        "aero_cli_range.toml",
        &GOOD.replace("mach = 0.2", "mach = 1.5"),
    );
    assert!(e.contains("motion.mach") && e.contains(":7"), "{e}");
    let e = failure(
        "aero_cli_both.toml",
        &GOOD.replace("chord_m = 0.5", "chord_m = 0.5\ntable = \"x.csv\""),
    );
    assert!(e.contains("exactly one"), "{e}");
    let e = failure(
        "aero_cli_lb.toml",
        &format!("{GOOD}\n[model.lb]\nt_vl = -1.0\n"),
    );
    assert!(e.contains("model.lb.t_vl"), "{e}");
}

#[test]
fn bad_table_referenced_from_toml_names_the_csv_and_line() {
    write(
        "aero_cli_bad.csv",
        "alpha_deg,mach,cl,cd,cm\n-180,0.1,0,0,0\n0,0.1,nan,0,0\n180,0.1,0,0,0\n",
    );
    let toml = GOOD.replace("name = \"naca0012\"", "table = \"aero_cli_bad.csv\"");
    let path = write("aero_cli_table.toml", &toml);
    let out = bladesail(&["airfoil", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("aero_cli_bad.csv:3"),
        "CSV file and line: {stderr}"
    );
}
