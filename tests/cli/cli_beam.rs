//! `bladesail beam` end to end: JSON reports, the Parquet history, and errors for bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bladesail(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn example(name: &str) -> String {
    format!("{}/sweeps/beams/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn json(args: &[&str]) -> serde_json::Value {
    let (code, stdout, stderr) = bladesail(args);
    assert_eq!(code, 0, "stderr: {stderr}");
    serde_json::from_str(&stdout).expect("one JSON object")
}

#[test]
fn static_json_reports_the_table_4_2_tip_displacement() {
    let v = json(&["beam", &example("active-beam-table-4-2.toml"), "--json"]);
    assert_eq!(v["kind"], "static");
    let u = v["tip_displacement_m"].as_array().unwrap();
    // Table 4.2, DYMORE: (u1, u3) = (−0.0271, 0.6969) mm.
    assert!((u[0].as_f64().unwrap() * 1e3 - -0.0271).abs() < 3e-4);
    assert!((u[2].as_f64().unwrap() * 1e3 - 0.6969).abs() < 7e-3);
    assert_eq!(v["root_force_n"].as_array().unwrap().len(), 3);
}

#[test]
fn modal_json_lists_ascending_frequencies() {
    let v = json(&["beam", &example("epps-chandra-750rpm-modal.toml"), "--json"]);
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 4);
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    // Table 4.1 case 1(a): 13.61 Hz, within 1 %.
    assert!((f[0] - 13.61).abs() < 0.01 * 13.61, "{}", f[0]);
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("bladesail-cli-beam-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const STRIP: &str = r#"
[[segment]]
length_m = 0.5
elements = 8
[segment.section]
ea_n = 3.0e6
gj_nm2 = 1.0
ei_flap_nm2 = 0.6
ei_lag_nm2 = 160.0
mass_per_length_kg_m = 0.11
i_flap_kg_m = 2.3e-8
i_lag_kg_m = 5.9e-6
"#;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn transient_writes_a_readable_parquet_history() {
    let dir = scratch("transient");
    let file = write(&dir, "drop.toml", &format!("{STRIP}\n[load]\ngravity = true\n[analysis]\nkind = \"transient\"\ndt_s = 2e-3\nt_end_s = 0.2\nrho_inf = 0.3\nhistory_nodes = [4]\n"));
    let out = dir.join("out");
    let v = json(&["beam", &file, "--json", "--out", out.to_str().unwrap()]);
    assert_eq!(v["kind"], "transient");
    assert_eq!(v["steps"], 100);
    let path = PathBuf::from(v["history_path"].as_str().unwrap());
    let reader =
        parquet::file::reader::SerializedFileReader::new(std::fs::File::open(&path).unwrap())
            .unwrap();
    use parquet::file::reader::FileReader;
    let meta = reader.metadata();
    assert_eq!(meta.file_metadata().num_rows(), 100);
    let names: Vec<String> = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    for col in ["time_s", "tip_u3_m", "root_f3_n", "node4_u3_m"] {
        assert!(names.iter().any(|n| n == col), "{col} in {names:?}");
    }
    // The strip sags under gravity.
    assert!(v["tip_u3_min_m"].as_f64().unwrap() < -0.01);
}

fn expect_error(name: &str, text: &str, needles: &[&str]) {
    let dir = scratch(name);
    let file = write(&dir, &format!("{name}.toml"), text);
    let (code, stdout, stderr) = bladesail(&["beam", &file]);
    assert_eq!(code, 2, "exit code for {name}; stdout {stdout}");
    assert!(
        stderr.contains(&format!("{name}.toml")),
        "names the file: {stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "`{n}` in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn bad_input_names_file_key_and_allowed_range() {
    let analysis = "\n[analysis]\nkind = \"static\"\n";
    expect_error(
        "missing_key",
        &format!("{}{analysis}", STRIP.replace("ea_n = 3.0e6\n", "")),
        &["segment[0].section.ea_n", "missing"],
    );
    expect_error(
        "negative_length",
        &format!(
            "{}{analysis}",
            STRIP.replace("length_m = 0.5", "length_m = -0.5")
        ),
        &["segment[0].length_m", "> 0", ":3"],
    );
    expect_error(
        "unknown_key",
        &format!(
            "{}{analysis}",
            STRIP.replace("elements = 8", "elements = 8\nelement_count = 3")
        ),
        &["unknown field `element_count`", ":5"],
    );
    let not_pd = r#"
[[segment]]
length_m = 1.0
elements = 2
[segment.section]
stiffness_matrix = [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,-1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]
mass_per_length_kg_m = 1.0
i_flap_kg_m = 0.0
i_lag_kg_m = 0.0
[analysis]
kind = "static"
"#;
    expect_error(
        "not_positive_definite",
        not_pd,
        &["segment[0].section.stiffness_matrix", "positive definite"],
    );
    expect_error(
        "zero_dt",
        &format!("{STRIP}\n[analysis]\nkind = \"transient\"\ndt_s = 0.0\nt_end_s = 1.0\n"),
        &["analysis.dt_s", "> 0"],
    );
    expect_error(
        "bad_rho",
        &format!("{STRIP}\n[analysis]\nkind = \"modal\"\nrho_inf = 1.5\n"),
        &["analysis.rho_inf", "[0, 1]"],
    );
}

#[test]
fn a_newton_failure_is_an_error_with_time_iterations_and_residual() {
    let dir = scratch("newton");
    let file = write(&dir, "newton.toml", &format!("{STRIP}\n[load]\ngravity = true\n[analysis]\nkind = \"transient\"\ndt_s = 1e-2\nt_end_s = 0.1\nnewton_max_iterations = 1\n"));
    let (code, _, stderr) = bladesail(&["beam", &file, "--out", dir.join("o").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("Newton iteration failed at t ="),
        "{stderr}"
    );
    assert!(
        // One modified-Newton iteration and one of its full-Newton retry.
        stderr.contains("after 2 iterations") && stderr.contains("scaled residual"),
        "{stderr}"
    );
    assert!(
        !dir.join("o").join("history.parquet").exists(),
        "no partial history"
    );
}

fn column(path: &Path, name: &str) -> Vec<f64> {
    bladesail::output::parquet::read_f64_column(path, name).expect("history column")
}

#[test]
fn the_free_vibration_example_conserves_energy_in_its_history() {
    // Eq. 4.13 (C_E = 0): implicit midpoint conserves Σ Δ(T + U) after the release step.
    let out = scratch("free-vibration");
    let v = json(&[
        "beam",
        &example("free-vibration-energy.toml"),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let energy = column(Path::new(v["history_path"].as_str().unwrap()), "energy_j");
    assert_eq!(energy.len(), 500);
    let e0 = energy[0];
    let drift = energy
        .iter()
        .map(|e| (e - e0).abs() / e0)
        .fold(0.0, f64::max);
    assert!(
        e0 > 0.0 && drift < 1e-9,
        "energy {e0} J, relative drift {drift:e}"
    );
}
