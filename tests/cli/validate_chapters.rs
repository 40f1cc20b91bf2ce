//! `bladesail validate` over several chapters: each chapter's table in its own folder, one
//! summary, the exit code 1 while a statement is not reproduced, and the rows of Ch. 2 and 4
//! with the thesis's numbers.

use bladesail::commands::validate::{readme_block, README_BEGIN, README_END};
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

#[test]
fn chapters_five_and_six_check_the_airfoil_models_and_the_froude_blade() {
    let out = scratch("5-6");
    let (code, json) = validate(&["5", "6"], &out);
    assert_eq!(
        code,
        Some(1),
        "Table 6.2's frequency is not reproduced: {json}"
    );
    let chapters = json["chapters"].as_array().unwrap();
    let (five, six) = (&chapters[0], &chapters[1]);
    // Eq. 5.3: C_l = 1.15 sin 2α past stall; Eq. 5.17: φ(10) = 0.8787.
    for id in [
        "A-lift-45",
        "A-drag-90",
        "D1-stall",
        "B-step-10",
        "B-harmonic",
        "5.6-overshoot",
    ] {
        assert_eq!(row(five, id)["verdict"], "reproduced", "{}", row(five, id));
    }
    // Fig. 5.6's moment break needs a C_N1 that Table D.1 does not give.
    let moment = row(five, "5.6-moment-break");
    assert_eq!(moment["verdict"], "not-reproduced", "{moment}");
    for plot in ["fig5_4_attached.png", "fig5_6_dynamic_stall.png"] {
        assert!(out.join("chapter5").join(plot).is_file(), "{plot}");
    }
    // Table 6.2: 0.137 kg and a 0.12 m sag; its 1.04 Hz is above no blade with that sag.
    assert_eq!(row(six, "6.2-mass")["verdict"], "reproduced");
    assert_eq!(row(six, "6.2-sag")["verdict"], "reproduced");
    let f1 = row(six, "6.2-f1");
    assert_eq!(f1["verdict"], "not-reproduced");
    assert!(
        f1["bladesail"].as_str().unwrap().starts_with("1.83"),
        "{f1}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// The README's validation block between its two marker lines.
fn readme_block_of(text: &str) -> &str {
    let begin = text.find(README_BEGIN).expect("begin marker") + README_BEGIN.len();
    let end = text.find(README_END).expect("end marker");
    text[begin..end].trim_start_matches('\n')
}

#[test]
fn the_readme_block_is_written_from_the_published_tables() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert_eq!(
        readme_block_of(&readme),
        readme_block(root).unwrap(),
        "README.md's validation block is stale: run `bladesail validate all --publish .`"
    );
}

#[test]
fn publish_copies_the_tables_and_rewrites_the_readme_block() {
    let root = scratch("publish");
    std::fs::create_dir_all(&root).unwrap();
    let readme = format!("# x\n\n{README_BEGIN}\nold\n{README_END}\n\nafter\n");
    std::fs::write(root.join("README.md"), &readme).unwrap();
    let out = root.join("out");
    let run = run_validate(&["6", "--publish", root.to_str().unwrap()], &out);
    assert_eq!(
        run.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let table = std::fs::read_to_string(root.join("docs/validation/chapter-6-table.md")).unwrap();
    assert_eq!(
        table,
        std::fs::read_to_string(out.join("chapter-6.md")).unwrap()
    );
    let text = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(
        text.starts_with("# x\n\n") && text.ends_with("\n\nafter\n"),
        "{text}"
    );
    assert!(!text.contains("old"));
    // Table 6.2: mass and sag reproduced, the frequency not.
    assert!(
        readme_block_of(&text).contains(
            "| 6 | the Froude-scaled blade as built (Table 6.2) | 2 | 1 | 0 | \
             [docs/validation/chapter-6-table.md](docs/validation/chapter-6-table.md) |"
        ),
        "{text}"
    );

    // A README without the block is refused before any table is copied.
    std::fs::write(root.join("README.md"), "# no block\n").unwrap();
    std::fs::remove_dir_all(root.join("docs")).unwrap();
    let run = run_validate(&["6", "--publish", root.to_str().unwrap()], &out);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no block between"));
    assert!(!root.join("docs").exists());
    let _ = std::fs::remove_dir_all(&root);
}

/// The Froude rotor's built-in sweeps as `validate 7 8 --quick` cuts them: the tunnel and
/// platform trends judged on bladesail's runs, the experiment-only rows not checkable.
#[test]
fn chapters_seven_and_eight_judge_the_froude_rotor_on_its_own_runs() {
    let out = scratch("7-8");
    let (code, json) = validate(&["7", "8", "--quick"], &out);
    assert_eq!(code, Some(1), "{json}");
    let chapters = json["chapters"].as_array().unwrap();
    let (seven, eight) = (&chapters[0], &chapters[1]);
    assert!(seven["grid"].as_str().unwrap().contains("cut"), "{seven}");
    // §7.4 E4: on the 0° deck |down| > |up| in every one of Table 7.3's 18 runs.
    let e4 = row(seven, "E4");
    assert_eq!(e4["verdict"], "reproduced", "{e4}");
    assert!(
        e4["bladesail"].as_str().unwrap().contains("18 of 18"),
        "{e4}"
    );
    for id in ["S1", "S4", "S7"] {
        assert_eq!(row(seven, id)["verdict"], "not-checkable", "{id}");
    }
    // §7.2's drop test: still air's loads change the blade's response (its residual ringing).
    let v0 = row(seven, "V0");
    assert_eq!(v0["verdict"], "reproduced", "{v0}");
    // A statement bladesail does not reproduce says what was found about why.
    let e3 = row(seven, "E3");
    assert_eq!(e3["verdict"], "not-reproduced", "{e3}");
    assert!(e3["note"].as_str().unwrap().contains("Found: "), "{e3}");
    // §8.3 M1 and M2 at 0° collective, all six hub speeds and eight roll frequencies.
    for id in ["M1", "M2"] {
        assert_eq!(
            row(eight, id)["verdict"],
            "reproduced",
            "{}",
            row(eight, id)
        );
    }
    assert!(row(eight, "M1")["bladesail"]
        .as_str()
        .unwrap()
        .contains("of 8 (collective, roll frequency)"));
    assert!(out
        .join("chapter7/froude-tunnel-deck0/results/cases.parquet")
        .is_file());
    assert!(out
        .join("chapter8/froude-platform-roll/sweep.toml")
        .is_file());
    let _ = std::fs::remove_dir_all(&out);
}
