//! A sweep split into shards (`--shard K/N`), joined by `bladesail merge` into the folder one
//! process writes, byte for byte; `bladesail status` and the Slurm scripts of `bladesail slurm`.
//! The array on a real Slurm cluster is `scripts/test-slurm.sh`'s.

use super::sweep_engine::setup;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bladesail(args: &[&str], paths: &[&Path]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_bladesail"));
    command.args(args);
    for p in paths {
        command.arg(p);
    }
    command.output().unwrap()
}

fn ok(output: Output) -> String {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).unwrap()
}

fn failed(output: Output) -> String {
    assert_eq!(output.status.code(), Some(2), "{output:?}");
    String::from_utf8(output.stderr).unwrap()
}

/// Runs shard `k` of `n` of the test sweep into `dir/out`.
fn shard(dir: &Path, out: &str, k: usize, n: usize, resume: bool) -> Output {
    let spec = format!("{k}/{n}");
    let mut args = vec![
        "sweep",
        "--backend",
        "cpu",
        "--threads",
        "1",
        "--shard",
        &spec,
    ];
    if resume {
        args.push("--resume");
    }
    args.push("--out");
    bladesail(&args, &[&dir.join(out), &dir.join("sweep.toml")])
}

/// Every file under `dir` but the manifest and the lock, relative.
fn result_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            if path.is_dir() {
                if name != "shards" {
                    stack.push(path);
                }
            } else if name != "manifest.json" && name != ".bladesail.lock" {
                files.push(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    files.sort();
    files
}

fn status_json(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&ok(bladesail(&["status", "--json"], &[dir]))).unwrap()
}

const AXES: &str = r#""manoeuvre.profile" = ["engage", "disengage"]"#;

#[test]
fn three_shards_merge_to_the_single_process_folder_byte_for_byte() {
    let dir = setup("shards-merge", AXES);
    // History cases in all three shards (equal costs, disengagements ranked first: c0001 falls
    // to shard 0, c0004 to shard 1, c0010 to shard 2), so the merge joins histories of several.
    let sweep = dir.join("sweep.toml");
    let text = std::fs::read_to_string(&sweep).unwrap();
    std::fs::write(
        &sweep,
        text.replace(
            r#"histories = ["c0001"]"#,
            r#"histories = ["c0001", "c0004", "c0010"]"#,
        ),
    )
    .unwrap();
    ok(bladesail(
        &["sweep", "--backend", "cpu", "--threads", "2", "--out"],
        &[&dir.join("single"), &dir.join("sweep.toml")],
    ));
    let mut seen = Vec::new();
    for k in 0..3 {
        let text = ok(shard(&dir, "split", k, 3, false));
        assert!(text.contains(&format!("shard {k}/3")), "{text}");
        let manifest: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                dir.join(format!("split/shards/shard-{k}-of-3/manifest.json")),
            )
            .unwrap(),
        )
        .unwrap();
        let cases: Vec<u64> = serde_json::from_value(manifest["shard"]["cases"].clone()).unwrap();
        assert_eq!(cases.len(), 4, "12 cases over 3 shards: {manifest}");
        assert_eq!(manifest["cases_total"], 4);
        seen.extend(cases);
    }
    seen.sort();
    assert_eq!(
        seen,
        (0..12).collect::<Vec<u64>>(),
        "each case in one shard"
    );
    for k in 0..3 {
        let part = dir.join(format!("split/shards/shard-{k}-of-3/histories.parquet"));
        assert!(part.is_file(), "shard {k} kept a history");
    }
    assert!(
        !dir.join("split/cases.parquet").exists(),
        "a shard writes only its part"
    );

    let status = status_json(&dir.join("split"));
    assert_eq!(
        (status["done"].as_u64(), status["left"].as_u64()),
        (Some(12), Some(0))
    );
    let states: Vec<&str> = status["parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["state"].as_str().unwrap())
        .collect();
    assert_eq!(states, ["finished"; 3], "{status}");

    let merged = ok(bladesail(&["merge"], &[&dir.join("split")]));
    assert!(merged.contains("3 shards merged, 12 cases"), "{merged}");
    let files = result_files(&dir.join("single"));
    assert_eq!(files, result_files(&dir.join("split")));
    assert!(
        files.iter().any(|f| f.ends_with("histories.parquet")),
        "{files:?}"
    );
    assert!(files.iter().any(|f| f.ends_with("summary.md")), "{files:?}");
    for f in &files {
        let (a, b) = (dir.join("single").join(f), dir.join("split").join(f));
        assert!(
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
            "{} differs from the single process's",
            f.display()
        );
    }
    let status = status_json(&dir.join("split"));
    assert_eq!(
        (status["merged"].as_bool(), status["shards"].as_u64()),
        (Some(true), Some(3))
    );

    // A shard run again with --resume keeps its cases but its history case, which runs again
    // for its history (docs/sweeps.md, "Resume").
    let again = ok(shard(&dir, "split", 1, 3, true));
    assert!(again.contains("4 cases (3 resumed"), "{again}");
}

#[test]
fn merge_names_the_missing_shard_and_its_cases_and_writes_nothing() {
    let dir = setup("shards-missing", AXES);
    ok(shard(&dir, "split", 0, 3, false));
    ok(shard(&dir, "split", 2, 3, false));
    let status = status_json(&dir.join("split"));
    let part = &status["parts"][1];
    assert_eq!(part["state"], "not_started", "{status}");
    assert_eq!(
        part["left"], 4,
        "the unlisted cases fall to the absent shard: {status}"
    );
    assert_eq!(status["left"], 4);

    let error = failed(bladesail(&["merge"], &[&dir.join("split")]));
    assert!(error.contains("no part of shard 1/3"), "{error}");
    assert!(error.contains("--shard 1/3"), "says how to run it: {error}");
    let listed: Vec<String> = serde_json::from_str::<serde_json::Value>(
        &std::fs::read_to_string(dir.join("split/shards/shard-0-of-3/manifest.json")).unwrap(),
    )
    .unwrap()["shard"]["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| format!("c{:04}", c.as_u64().unwrap()))
        .collect();
    let named = (0..12)
        .map(|i| format!("c{i:04}"))
        .filter(|id| error.contains(id.as_str()))
        .count();
    assert_eq!(named, 4, "names the 4 cases not run: {error}");
    assert!(
        listed.iter().all(|id| !error.contains(id.as_str())),
        "{error}"
    );
    assert!(!dir.join("split/cases.parquet").exists());
    assert!(!dir.join("split/summary.md").exists());
}

#[test]
fn merge_refuses_parts_of_another_sweep_and_rows_in_the_wrong_part() {
    let dir = setup("shards-mixed", AXES);
    for k in 0..2 {
        ok(shard(&dir, "split", k, 2, false));
    }
    // A case of shard 0 copied into shard 1's table: in two parts, and not shard 1's.
    let table = |k: usize| dir.join(format!("split/shards/shard-{k}-of-2/cases.parquet"));
    let own = std::fs::read(table(1)).unwrap();
    std::fs::copy(table(0), table(1)).unwrap();
    let error = failed(bladesail(&["merge"], &[&dir.join("split")]));
    assert!(error.contains("which is not one of its cases"), "{error}");
    assert!(
        error.contains("has not finished"),
        "its own cases are gone: {error}"
    );
    std::fs::write(table(1), own).unwrap();

    // The sweep file changed before shard 1 ran again: another hash.
    let sweep = dir.join("sweep.toml");
    let text = std::fs::read_to_string(&sweep).unwrap();
    std::fs::write(&sweep, format!("# edited\n{text}")).unwrap();
    let resumed = failed(shard(&dir, "split", 1, 2, true));
    assert!(
        resumed.contains("another version of the sweep"),
        "{resumed}"
    );
    ok(shard(&dir, "split", 1, 2, false));
    let error = failed(bladesail(&["merge"], &[&dir.join("split")]));
    assert!(error.contains("ran different sweeps"), "{error}");

    // A second split beside the first.
    ok(shard(&dir, "split", 0, 3, false));
    let error = failed(bladesail(&["merge"], &[&dir.join("split")]));
    assert!(error.contains("two splits"), "{error}");
}

#[test]
fn status_of_an_unsplit_sweep_and_of_no_sweep() {
    let dir = setup("shards-status", "");
    ok(bladesail(
        &["sweep", "--backend", "cpu", "--threads", "1", "--out"],
        &[&dir.join("single"), &dir.join("sweep.toml")],
    ));
    let text = ok(bladesail(&["status"], &[&dir.join("single")]));
    assert!(
        text.starts_with("engine-test: 6 of 6 cases done (0 failed), 0 left"),
        "{text}"
    );
    let error = failed(bladesail(&["status"], &[&dir]));
    assert!(error.contains("holds no sweep"), "{error}");
}

#[test]
fn bad_shard_and_adapter_arguments_are_refused() {
    let dir = setup("shards-args", "");
    for bad in ["3/3", "1", "x/2"] {
        let out = bladesail(&["sweep", "--shard", bad], &[&dir.join("sweep.toml")]);
        let error = failed(out);
        assert!(error.contains("0 ≤ K < N"), "{bad}: {error}");
    }
    let out = bladesail(
        &["sweep", "--backend", "cpu", "--adapter", "0", "--out"],
        &[&dir.join("out"), &dir.join("sweep.toml")],
    );
    let error = failed(out);
    assert!(error.contains("--backend cpu does not use"), "{error}");
    assert!(!dir.join("out/cases.parquet").exists());
}

#[test]
fn slurm_writes_an_array_of_shards_and_a_merge_job() {
    let dir = setup("shards-slurm", AXES);
    let out = dir.join("cluster");
    let text = ok(bladesail(
        &[
            "slurm",
            "--tasks",
            "4",
            "--cpus-per-task",
            "2",
            "--partition",
            "compute",
            "--time",
            "01:30:00",
            "--out",
        ],
        &[&out, &dir.join("sweep.toml")],
    ));
    assert!(text.contains("12 cases in 4 array tasks"), "{text}");
    let array = std::fs::read_to_string(out.join("slurm/array.sh")).unwrap();
    for line in [
        "#SBATCH --array=0-3",
        "#SBATCH --requeue",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=compute",
        "#SBATCH --time=01:30:00",
        "--shard \"${SLURM_ARRAY_TASK_ID}/4\" --resume --threads \"${SLURM_CPUS_PER_TASK:-2}\"",
    ] {
        assert!(array.contains(line), "{line} not in\n{array}");
    }
    assert!(
        array.contains(&dir.join("sweep.toml").display().to_string()),
        "absolute sweep path"
    );
    let merge = std::fs::read_to_string(out.join("slurm/merge.sh")).unwrap();
    assert!(
        merge.contains(&format!("merge '{}'", out.display())),
        "{merge}"
    );

    let sweep = dir.join("sweep.toml");
    for (args, said) in [
        (vec!["slurm", "--tasks", "13"], "13 tasks for 12 cases"),
        (vec!["slurm", "--tasks", "0"], "0 tasks for 12 cases"),
        (
            vec!["slurm", "--tasks", "2", "--time", "1 h"],
            "not a Slurm time",
        ),
        (
            vec!["slurm", "--tasks", "2", "--partition", "a b"],
            "#SBATCH",
        ),
    ] {
        let error = failed(bladesail(&args, &[&sweep]));
        assert!(error.contains(said), "{args:?}: {error}");
    }
}
