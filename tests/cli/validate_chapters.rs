//! `bladesail validate` over several chapters: each chapter's table in its own folder, one
//! summary, the exit code 1 while a statement is not reproduced, and the rows of Ch. 2 and 4
//! with the thesis's numbers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-validate-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `bladesail validate ARGS --out OUT` from the repository's root.
fn run_validate(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("validate")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// [`run_validate`] with `--json`: its exit code and JSON.
fn validate(args: &[&str], out: &Path) -> (Option<i32>, serde_json::Value) {
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let run = run_validate(&with_json, out);
    let json = serde_json::from_slice(&run.stdout).unwrap_or(serde_json::Value::Null);
    (run.status.code(), json)
}

fn row<'a>(chapter: &'a serde_json::Value, id: &str) -> &'a serde_json::Value {
    chapter["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == id)
        .unwrap_or_else(|| panic!("no row {id}"))
}

#[test]
fn chapters_two_and_four_write_their_tables_and_a_summary() {
    let out = scratch("2-4");
    let (code, json) = validate(&["4", "chapter2", "2"], &out);
    // IATR GJ (Eq. 9.2) is the documented discrepancy, so the command says a check failed.
    assert_eq!(code, Some(1), "{json}");
    let chapters = json["chapters"].as_array().unwrap();
    let names: Vec<&str> = chapters
        .iter()
        .map(|c| c["chapter"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["chapter2", "chapter4"],
        "each once, in the thesis's order"
    );
    for (name, number) in [("chapter2", 2), ("chapter4", 4)] {
        let table = out.join(name).join(format!("chapter-{number}.md"));
        let text = std::fs::read_to_string(&table).unwrap();
        assert!(
            text.contains("| id | thesis | bladesail | verdict |"),
            "{text}"
        );
        assert!(out
            .join(name)
            .join(format!("chapter-{number}.json"))
            .is_file());
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        summary.contains("[chapter2/chapter-2.md](chapter2/chapter-2.md)"),
        "{summary}"
    );

    let (two, four) = (&chapters[0], &chapters[1]);
    // Table 2.5: BB1 S11 = 5.518e6 N, within 0.1 %.
    assert_eq!(row(two, "BB1-S11")["verdict"], "reproduced");
    // Eq. 9.2 prints GJ = 21.0 N·m²; the layup of Table 9.1 gives about 142.
    let gj = row(two, "IATR-S22");
    assert_eq!(gj["verdict"], "not-reproduced", "{gj}");
    assert!(
        gj["bladesail"].as_str().unwrap().starts_with("142."),
        "{gj}"
    );
    // Table 4.1 (1a) 13.61 Hz, (1b) 1.50 Hz; Table 4.2 DYMORE u3 = 0.6969 mm; Eq. 4.13.
    assert_eq!(four["not_reproduced"], 0, "{four}");
    assert_eq!(four["reproduced"], 8, "{four}");
    assert!(row(four, "1a")["bladesail"]
        .as_str()
        .unwrap()
        .starts_with("13.5"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_single_chapter_fills_its_folder_and_passes_when_every_row_is_reproduced() {
    let out = scratch("4");
    let (code, json) = validate(&["chapter4"], &out);
    assert_eq!(code, Some(0), "{json}");
    assert!(out.join("chapter-4.md").is_file());
    assert!(
        !out.join("summary.md").exists(),
        "no summary for one chapter"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_unknown_chapter_is_refused_with_the_known_ones() {
    let out = scratch("unknown");
    let run = run_validate(&["chapter3"], &out);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("unknown chapter `chapter3`") && stderr.contains("chapter9, or all"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn a_chapter_that_cannot_run_leaves_no_table_of_its_run() {
    // A sweeps folder with the sections but no beams: chapter 2 runs, chapter 4 cannot, and
    // neither table nor the summary is written.
    let root = scratch("partial");
    let sweeps = root.join("sweeps");
    std::fs::create_dir_all(sweeps.join("sections")).unwrap();
    let builtin = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/sections");
    for entry in std::fs::read_dir(&builtin).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(
            &path,
            sweeps.join("sections").join(path.file_name().unwrap()),
        )
        .unwrap();
    }
    let out = root.join("out");
    let run = run_validate(&["2", "4", "--sweeps", sweeps.to_str().unwrap()], &out);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("epps-chandra-750rpm-modal.toml"),
        "{stderr}"
    );
    assert!(!out.join("chapter2/chapter-2.md").exists());
    assert!(!out.join("summary.md").exists());
    let _ = std::fs::remove_dir_all(&root);
}
