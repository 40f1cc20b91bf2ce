//! The sweep engine: per-case results identical to `bladesail run`, independent of the thread
//! count and of failing neighbours, resumable after a kill, readable by a plain Parquet reader.

use bladesail::output::cases::read_cases;
use bladesail::{
    BackendChoice, Case, CaseHistory, CaseRow, CaseStatus, Quiet, SweepOptions, SweepPlan,
    SweepRunner, SweepSink,
};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A folder with the (one-blade) IATR, a short engagement base case and a sweep over it.
pub(crate) fn setup(tag: &str, extra_axes: &str) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = std::env::temp_dir().join(format!("bladesail-engine-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        format!("{root}/sweeps/rotors/iatr.toml"),
        dir.join("rotor.toml"),
    )
    .unwrap();
    std::fs::write(
        dir.join("base.toml"),
        r#"
rotor = "rotor.toml"
[manoeuvre]
profile = "engage"
start_s = 0.5
duration_s = 1.0
[environment]
model = "linear"
wind_kn = 45.0
wod_deg = 90.0
[aero]
density_factor = 1.28
[numerics]
dt_s = 2.0e-3
t_end_s = 1.6
"#,
    )
    .unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        format!(
            r#"
name = "engine-test"
base = "base.toml"
[axes]
"environment.wind_kn" = [35, 60]
"environment.wod_deg" = [0, 90, 270]
{extra_axes}
[output]
histories = ["c0001"]
"#
        ),
    )
    .unwrap();
    dir
}

fn on_cpu(threads: usize) -> SweepOptions {
    SweepOptions {
        threads: Some(threads),
        backend: BackendChoice::Cpu,
        ..Default::default()
    }
}

fn sweep(dir: &Path, out: &str, threads: usize, resume: bool) -> Vec<CaseRow> {
    let outcome = bladesail::commands::sweep::run(
        &dir.join("sweep.toml"),
        Some(&dir.join(out)),
        resume,
        &on_cpu(threads),
        &Quiet,
    )
    .unwrap();
    assert!(outcome.report.unwrap().summary_md.is_file());
    read_cases(&dir.join(out).join("cases.parquet")).unwrap()
}

#[test]
fn sweep_cases_equal_single_runs_and_do_not_depend_on_threads() {
    let dir = setup("threads", "");
    let one = sweep(&dir, "one", 1, false);
    let two = sweep(&dir, "two", 2, false);
    assert_eq!(one.len(), 6);
    assert_eq!(one, two, "1 and 2 threads give the same table");
    // Case by case as `bladesail run` would: identical in f64.
    for (row, (wind, wod)) in
        one.iter()
            .zip([(35, 0), (35, 90), (35, 270), (60, 0), (60, 90), (60, 270)])
    {
        let base = std::fs::read_to_string(dir.join("base.toml")).unwrap();
        let text = base
            .replace("wind_kn = 45.0", &format!("wind_kn = {wind}"))
            .replace("wod_deg = 90.0", &format!("wod_deg = {wod}"));
        let case = Case::parse(&dir.join("single.toml"), &text).unwrap();
        let single = case.run(&|| {}).unwrap().metrics;
        assert_eq!(row.status, CaseStatus::Ok);
        assert_eq!(row.metrics, single, "case {} ({wind} kn, {wod}°)", row.id);
    }
    // The same input gives identical values run after run.
    assert_eq!(sweep(&dir, "one", 1, false), one);
    let histories = dir.join("one").join("histories.parquet");
    assert!(histories.is_file(), "the requested history is kept");
}

/// Keeps a sweep's rows in memory, as a library user's sink would.
#[derive(Default)]
struct Memory {
    runner: Option<SweepRunner>,
    rows: Vec<CaseRow>,
    histories: Vec<CaseHistory>,
    batches: usize,
    finished: bool,
}

impl SweepSink for Memory {
    fn finished_rows(&mut self) -> bladesail::Result<Vec<CaseRow>> {
        Ok(Vec::new())
    }
    fn start(&mut self, runner: &SweepRunner, rows: &[CaseRow]) -> bladesail::Result<()> {
        assert!(rows.is_empty());
        self.runner = Some(runner.clone());
        Ok(())
    }
    fn batch(
        &mut self,
        rows: &[CaseRow],
        histories: Option<&[CaseHistory]>,
        _wall_time_s: f64,
    ) -> bladesail::Result<()> {
        assert!(rows.len() > self.rows.len(), "each batch adds rows");
        self.rows = rows.to_vec();
        if let Some(h) = histories {
            self.histories = h.to_vec();
        }
        self.batches += 1;
        Ok(())
    }
    fn finish(&mut self, rows: &[CaseRow], _wall_time_s: f64) -> bladesail::Result<()> {
        assert_eq!(rows, self.rows.as_slice());
        self.finished = true;
        Ok(())
    }
}

fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(files_under(&path));
        } else {
            files.push(path);
        }
    }
    files.sort();
    files
}

#[test]
fn the_engine_hands_its_rows_to_the_sink_and_writes_no_file() {
    let dir = setup("sink", "");
    let inputs = files_under(&dir);
    let plan = SweepPlan::prepare(&dir.join("sweep.toml"), &on_cpu(2)).unwrap();
    let mut memory = Memory::default();
    let run = plan.run(&mut memory, &Quiet).unwrap();
    assert_eq!(files_under(&dir), inputs, "the engine wrote a file");
    assert_eq!((run.cases_total, run.cases_failed), (6, 0));
    assert_eq!(
        memory.runner.as_ref().map(|r| r.backend.as_str()),
        Some("cpu")
    );
    // 6 cases on 2 threads, 4 per batch.
    assert_eq!(memory.batches, 2);
    assert!(memory.finished);
    // The kept history is case c0001's one blade: 800 steps of 2 ms, every 10th and the first.
    assert_eq!(memory.histories.len(), 1);
    assert_eq!(memory.histories[0].case_index, 1);
    assert_eq!(memory.histories[0].blades.len(), 1);
    assert_eq!(memory.histories[0].blades[0].len(), 81);
    // The rows are those the results folder keeps.
    assert_eq!(memory.rows, sweep(&dir, "folder", 2, false));
}

/// Records what a sweep reports while it runs.
#[derive(Default)]
struct Recorder {
    total: std::sync::atomic::AtomicU64,
    advanced: std::sync::atomic::AtomicU64,
    cases: std::sync::Mutex<Vec<(usize, usize, usize)>>,
    finished: std::sync::atomic::AtomicBool,
}

impl bladesail::SweepProgress for Recorder {
    fn start(&self, lane_steps: u64) {
        self.total
            .store(lane_steps, std::sync::atomic::Ordering::SeqCst);
    }
    fn advance(&self, lane_steps: u64) {
        self.advanced
            .fetch_add(lane_steps, std::sync::atomic::Ordering::SeqCst);
    }
    fn cases(&self, done: usize, total: usize, failed: usize) {
        self.cases.lock().unwrap().push((done, total, failed));
    }
    fn finish(&self) {
        self.finished
            .store(true, std::sync::atomic::Ordering::SeqCst);
    }
}

#[test]
fn the_progress_a_sweep_reports_adds_up_to_its_work() {
    use std::sync::atomic::Ordering::SeqCst;
    let dir = setup("progress", "");
    let recorder = Recorder::default();
    bladesail::commands::sweep::run(
        &dir.join("sweep.toml"),
        Some(&dir.join("out")),
        false,
        &on_cpu(2),
        &recorder,
    )
    .unwrap();
    // 6 cases of one blade, 1.6 s at 2 ms: 800 lane-steps each.
    assert_eq!(recorder.total.load(SeqCst), 6 * 800);
    assert_eq!(recorder.advanced.load(SeqCst), 6 * 800);
    let cases = recorder.cases.lock().unwrap();
    assert_eq!(cases.last(), Some(&(6, 6, 0)));
    assert!(cases.windows(2).all(|w| w[0].0 < w[1].0), "{cases:?}");
    assert!(recorder.finished.load(SeqCst));
}

#[test]
fn a_failing_lane_is_reported_and_leaves_the_others_unchanged() {
    let dir = setup("fail", "");
    let reference = sweep(&dir, "ok", 2, false);
    // One case made to fail: a huge step with one Newton iteration and no halving.
    let dir_bad = setup(
        "fail-bad",
        r#"[[zip]]
"numerics.dt_s" = [2.0e-3, 0.4]
"numerics.newton_max_iterations" = [20, 1]
"numerics.max_halvings" = [6, 0]"#,
    );
    let with_bad = sweep(&dir_bad, "out", 2, false);
    assert_eq!(with_bad.len(), 12);
    for row in &with_bad {
        let bad = row
            .axis_values
            .iter()
            .any(|(k, v)| k == "numerics.dt_s" && v.as_float() == Some(0.4));
        match (&row.status, bad) {
            (CaseStatus::Failed(reason), true) => {
                assert!(
                    reason.contains("blade 0") && reason.contains("t = "),
                    "{reason}"
                );
                assert!(row.metrics.tip_down_pct_r.is_nan());
            }
            (CaseStatus::Ok, false) => {
                let wind = &row.axis_values[0].1;
                let wod = &row.axis_values[1].1;
                let same = reference
                    .iter()
                    .find(|r| &r.axis_values[0].1 == wind && &r.axis_values[1].1 == wod)
                    .unwrap();
                assert_eq!(row.metrics, same.metrics, "{}", row.id);
            }
            (status, bad) => panic!("{}: {status:?} with bad = {bad}", row.id),
        }
    }
}

#[test]
fn a_killed_sweep_resumes_to_the_same_table() {
    let dir = setup("resume", r#""manoeuvre.profile" = ["engage", "disengage"]"#);
    let uninterrupted = sweep(&dir, "full", 1, false);
    let out = dir.join("killed");
    let bin = env!("CARGO_BIN_EXE_bladesail");
    let mut child = Command::new(bin)
        .args(["sweep", "--threads", "1", "--out"])
        .arg(&out)
        .arg(dir.join("sweep.toml"))
        .spawn()
        .unwrap();
    let cases = out.join("cases.parquet");
    let started = std::time::Instant::now();
    while !cases.is_file() && started.elapsed().as_secs() < 300 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let partial = read_cases(&cases).unwrap();
    assert!(
        !partial.is_empty() && partial.len() < uninterrupted.len(),
        "killed after {} of {} cases",
        partial.len(),
        uninterrupted.len()
    );
    // The history case c0001 ran in the first batch: its histories were written with it.
    let histories = |folder: &str| {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let file = std::fs::File::open(dir.join(folder).join("histories.parquet"))
            .unwrap_or_else(|e| panic!("{folder}/histories.parquet: {e}"));
        SerializedFileReader::new(file)
            .unwrap()
            .metadata()
            .file_metadata()
            .num_rows()
    };
    assert!(histories("killed") > 0, "checkpointed with its batch");
    let resumed = sweep(&dir, "killed", 1, true);
    assert_eq!(
        histories("killed"),
        histories("full"),
        "kept through --resume"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("killed/manifest.json")).unwrap())
            .unwrap();
    let ok = resumed
        .iter()
        .filter(|r| matches!(r.status, CaseStatus::Ok))
        .count();
    assert_eq!(manifest["cases_ok"], ok, "{manifest}");
    // Compared as printed, so that the NaN metrics of a failed case compare equal; f64's Debug
    // form round-trips, so any other difference shows.
    assert_eq!(format!("{resumed:#?}"), format!("{uninterrupted:#?}"));
}

#[test]
fn the_cases_table_opens_in_a_plain_parquet_reader() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let dir = setup("reader", "");
    sweep(&dir, "out", 2, false);
    let file = std::fs::File::open(dir.join("out").join("cases.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let meta = reader.metadata();
    assert_eq!(meta.file_metadata().num_rows(), 6);
    let names: Vec<String> = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    for expected in [
        "case_id",
        "environment.wind_kn",
        "environment.wod_deg",
        "wind_kn",
        "strategy",
        "tip_down_pct_r",
        "tip_up_pct_r",
        "flap_angle_max_deg",
        "lag_angle_max_deg",
        "flap_link_force_max_n",
        "stop_impacts",
        "tunnel_strike",
        "status",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} in {names:?}"
        );
    }
}
