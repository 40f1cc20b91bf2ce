//! Bad section input: clear errors naming the file, the key (with its line) and what is allowed,
//! through the library and through the CLI (exit code 2).

use bladesail::input::section::analyze_str;
use bladesail::Error;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bb1() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/sections/bb1.toml"))
        .unwrap()
}

/// The input error for `text`, with its key and line.
fn input_error(text: &str) -> (String, Option<usize>, String, String) {
    match analyze_str(Path::new("bad_section.toml"), text) {
        Err(e @ Error::Input { .. }) => {
            let shown = e.to_string();
            let Error::Input {
                key, line, message, ..
            } = e
            else {
                unreachable!()
            };
            (key, line, message, shown)
        }
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("bad input was accepted"),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in text")
        + 1
}

const CELL: &str = "walls = [\"bottom\", \"right\", \"top\", \"left\"]";

#[test]
fn open_contour_declared_closed() {
    let text = bb1().replace(CELL, "walls = [\"bottom\", \"right\", \"top\"]");
    let (key, line, message, shown) = input_error(&text);
    assert_eq!(key, "cells[0].walls");
    assert_eq!(
        line,
        Some(line_of(&text, "walls = [\"bottom\", \"right\", \"top\"]"))
    );
    assert!(
        message.contains("declared closed but its contour is open"),
        "{message}"
    );
    assert!(
        message.contains("leave out [[cells]]"),
        "says what is allowed: {message}"
    );
    assert!(shown.starts_with("bad_section.toml:"), "{shown}");
}

#[test]
fn cell_walls_out_of_order() {
    let text = bb1().replace(CELL, "walls = [\"bottom\", \"top\", \"right\", \"left\"]");
    let (key, _, message, _) = input_error(&text);
    assert_eq!(key, "cells[0].walls[1]");
    assert!(message.contains("in order around it"), "{message}");
}

#[test]
fn ply_with_zero_thickness() {
    let text = bb1().replace(
        "{ material = \"afc\", angle_deg = 45.0, group = \"afc_plus45\" }",
        "{ material = \"afc\", angle_deg = 45.0, group = \"afc_plus45\", thickness_m = 0.0 }",
    );
    let (key, line, message, _) = input_error(&text);
    assert_eq!(key, "laminates.skin.plies[1].thickness_m");
    assert_eq!(line, Some(line_of(&text, "thickness_m = 0.0")));
    assert!(message.contains("> 0"), "{message}");
}

#[test]
fn unknown_material() {
    let text = bb1().replace(
        "{ material = \"as4\", angle_deg = 0.0, count = 4 }",
        "{ material = \"as5\", angle_deg = 0.0, count = 4 }",
    );
    let (key, line, message, _) = input_error(&text);
    assert_eq!(key, "laminates.side.plies[0].material");
    assert_eq!(line, Some(line_of(&text, "\"as5\"")));
    assert!(message.contains("unknown material `as5`"), "{message}");
    assert!(
        message.contains("`afc`, `as4`"),
        "lists the defined materials: {message}"
    );
}

#[test]
fn other_bad_inputs_name_their_keys() {
    let cases = [
        (
            bb1().replace("afc_minus45 = 2800.0", "afc_minus = 2800.0"),
            "laminates.skin.plies[2].group",
        ),
        (
            bb1().replace("laminate = \"side\"", "laminate = \"sides\""),
            "walls[1].laminate",
        ),
        (
            bb1().replace("e22_pa = 9.8e9", "e22_pa = -9.8e9"),
            "materials.as4.e22_pa",
        ),
        (
            bb1().replace(
                "segments = [{ to_m = [0.012246, 0.012246] }]",
                "segments = [{ to_m = [0.012246, 0.012246], radius_m = 0.001 }]",
            ),
            "walls[1].segments[0].radius_m",
        ),
        (
            bb1().replace(
                CELL,
                "walls = [\"bottom\", \"right\", \"top\", \"left\", \"left\"]",
            ),
            "cells[0].walls[4]",
        ),
    ];
    for (text, want) in cases {
        let (key, line, message, _) = input_error(&text);
        assert_eq!(key, want, "{message}");
        assert!(line.is_some(), "{key} has a line");
    }
}

#[test]
fn unknown_key_is_rejected_with_its_line() {
    let text = bb1().replace("nu12 = 0.30", "nu12 = 0.30\npoisson = 0.3");
    let (_, line, message, _) = input_error(&text);
    assert_eq!(line, Some(line_of(&text, "poisson")));
    assert!(message.contains("poisson"), "{message}");
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-section-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn cli_reports_an_open_cell_with_exit_code_2() {
    let text = bb1().replace(CELL, "walls = [\"bottom\", \"right\", \"top\"]");
    let path = temp_file("open_cell.toml", &text);
    let out = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .arg("section")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = line_of(&text, "walls = [\"bottom\", \"right\", \"top\"]");
    assert!(
        stderr.contains(&format!("open_cell.toml:{line}: key `cells[0].walls`")),
        "{stderr}"
    );
    assert!(stderr.contains("contour is open"), "{stderr}");
}

#[test]
fn cli_reports_unknown_material_and_prints_json_for_good_input() {
    let text = bb1().replace(
        "{ material = \"as4\", angle_deg = 0.0, count = 4 }",
        "{ material = \"steel\", angle_deg = 0.0, count = 4 }",
    );
    let path = temp_file("unknown_material.toml", &text);
    let out = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .arg("section")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("unknown material `steel`"), "{stderr}");
    assert!(
        stderr.contains("laminates.side.plies[0].material"),
        "{stderr}"
    );

    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/sections/bb1.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args(["section", "--json"])
        .arg(&good)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ea = v["stiffness_4x4"][0][0].as_f64().unwrap();
    assert!(
        (ea / 5.518e6 - 1.0).abs() < 1e-3,
        "BB1 EA through the CLI (Table 2.5: 5.518e6 N)"
    );
    assert!(v["mass_per_length_kg_m"].is_number());
}
