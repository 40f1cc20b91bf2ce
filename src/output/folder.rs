//! A sweep's results folder, `results/<sweep>/`: the sink that keeps a running sweep's rows.
//! It is locked from its opening to its drop; after a batch `cases.parquet` (and the kept
//! histories) and `manifest.json` are written atomically, so that an interrupted sweep leaves a
//! folder `--resume` goes on from; at the end the report and the plots. Each write rewrites the
//! whole table, whose cost grows with the rows, so a batch that ends within
//! [`CHECKPOINT_INTERVAL`] of the last write is kept for the next one (a batch that adds a
//! history is always written). A shard of a split
//! sweep writes the same files but the report into its part, `shards/shard-K-of-N/`, which
//! `bladesail merge` joins (`output::merge`).

use crate::batch::shard::Shard;
use crate::error::{Error, Result};
use crate::input::sweep::Sweep;
use crate::output::cases::{read_cases, write_cases};
use crate::output::history::{write_histories, BladeHistory};
use crate::output::lock::{lock_output_dir, OutputLock};
use crate::output::manifest::{
    finished_cases, record_rows, remove_tables, utc_now, Manifest, ShardPart, CASES_FILE,
    HISTORIES_FILE, MANIFEST_FILE, SHARDS_DIR,
};
use crate::output::report::{write_sweep_report, ReportSummary};
use crate::records::{CaseHistory, CaseRow, SweepRunner, SweepSink};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The least time between two writes of a running sweep's table: what a kill may lose beyond
/// the batch in flight.
pub const CHECKPOINT_INTERVAL: Duration = Duration::from_secs(5);

/// When a running table was last written and whether rows came since: a batch's rows are
/// written at most every [`CHECKPOINT_INTERVAL`], and the last ones at the finish.
#[derive(Debug, Default)]
pub struct Checkpoint {
    /// `None` before the first write.
    at: Option<Instant>,
    unwritten: bool,
}

impl Checkpoint {
    /// Whether this batch's rows are written now (always with `force`); if not, they are owed.
    pub fn due(&mut self, force: bool) -> bool {
        let recent = self.at.is_some_and(|at| at.elapsed() < CHECKPOINT_INTERVAL);
        self.unwritten |= recent && !force;
        force || !recent
    }

    /// The table was just written.
    pub fn written(&mut self) {
        self.at = Some(Instant::now());
        self.unwritten = false;
    }

    /// Whether the finish must write the table: rows are owed, or it was never written.
    pub fn owed(&self) -> bool {
        self.unwritten || self.at.is_none()
    }
}

pub struct SweepFolder<'a> {
    dir: PathBuf,
    sweep: &'a Sweep,
    resume: bool,
    manifest: Option<Manifest>,
    /// The shard this folder is the part of, when the sweep is split.
    part: Option<ShardPart>,
    histories_written: bool,
    checkpoint: Checkpoint,
    report: Option<ReportSummary>,
    _lock: OutputLock,
}

impl<'a> SweepFolder<'a> {
    /// Locks `dir` (made if missing) for `sweep`; with `resume` the rows an earlier run of
    /// the same sweep left there are kept.
    pub fn open(dir: &Path, sweep: &'a Sweep, resume: bool) -> Result<Self> {
        Ok(SweepFolder {
            _lock: lock_output_dir(dir)?,
            dir: dir.to_path_buf(),
            sweep,
            resume,
            manifest: None,
            part: None,
            histories_written: false,
            checkpoint: Checkpoint::default(),
            report: None,
        })
    }

    /// Locks the part of shard `shard` (with its `cases`, ascending) in the sweep's output
    /// folder `sweep_dir`: `sweep_dir/shards/shard-K-of-N/`, which no other shard writes.
    pub fn open_shard(
        sweep_dir: &Path,
        sweep: &'a Sweep,
        resume: bool,
        shard: Shard,
        cases: &[usize],
    ) -> Result<Self> {
        let dir = shard_dir(sweep_dir, shard);
        let mut folder = Self::open(&dir, sweep, resume)?;
        folder.part = Some(ShardPart {
            index: shard.index,
            count: shard.count,
            sweep_cases: sweep.case_count(),
            cases: cases.to_vec(),
        });
        Ok(folder)
    }

    pub fn cases_path(&self) -> PathBuf {
        self.dir.join(CASES_FILE)
    }

    /// The histories file, once one was written.
    pub fn histories_path(&self) -> Option<PathBuf> {
        self.histories_written
            .then(|| self.dir.join(HISTORIES_FILE))
    }

    /// The report, once the sweep finished; `None` for a shard's part, whose report is the
    /// merge's.
    pub fn into_report(self) -> Result<Option<ReportSummary>> {
        match (self.report, self.part) {
            (Some(report), _) => Ok(Some(report)),
            (None, Some(_)) => Ok(None),
            (None, None) => Err(Error::output(
                self.dir,
                "the sweep did not finish: no report was written",
            )),
        }
    }

    fn write_manifest(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()> {
        let path = self.dir.join(MANIFEST_FILE);
        match self.manifest.as_mut() {
            Some(manifest) => record_rows(&path, manifest, rows, wall_time_s),
            None => Err(Error::output(
                &path,
                "the sweep's rows came before its start (SweepSink::start)",
            )),
        }
    }
}

impl SweepSink for SweepFolder<'_> {
    fn finished_rows(&mut self) -> Result<Vec<CaseRow>> {
        if !self.resume {
            return Ok(Vec::new());
        }
        finished_cases(&self.dir, self.sweep, self.part.as_ref())
    }

    fn start(&mut self, runner: &SweepRunner, rows: &[CaseRow]) -> Result<()> {
        if !self.resume {
            remove_tables(&self.dir, &[CASES_FILE, HISTORIES_FILE])?;
        }
        let mut manifest = Manifest::start(self.sweep, runner);
        manifest.cases_resumed = rows.len();
        if let Some(part) = &self.part {
            manifest.cases_total = part.cases.len();
            manifest.shard = Some(part.clone());
        }
        self.manifest = Some(manifest);
        self.write_manifest(rows, 0.0)
    }

    fn batch(
        &mut self,
        rows: &[CaseRow],
        histories: Option<&[CaseHistory]>,
        wall_time_s: f64,
    ) -> Result<()> {
        if !self.checkpoint.due(histories.is_some()) {
            return Ok(());
        }
        if let Some(histories) = histories {
            let list: Vec<BladeHistory> = histories
                .iter()
                .flat_map(|h| {
                    h.blades
                        .iter()
                        .enumerate()
                        .map(move |(blade, samples)| BladeHistory {
                            case_index: h.case_index,
                            blade,
                            samples,
                        })
                })
                .collect();
            write_histories(&self.dir.join(HISTORIES_FILE), &list)?;
            self.histories_written = true;
        }
        write_cases(&self.cases_path(), rows)?;
        self.checkpoint.written();
        self.write_manifest(rows, wall_time_s)
    }

    fn finish(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()> {
        if self.checkpoint.owed() {
            write_cases(&self.cases_path(), rows)?;
        }
        if self.part.is_none() {
            self.report = Some(write_sweep_report(&self.dir, &self.sweep.name, rows)?);
        }
        if let Some(manifest) = self.manifest.as_mut() {
            manifest.finished_utc = Some(utc_now());
        }
        self.write_manifest(rows, wall_time_s)
    }
}

/// The part of shard `shard` in the sweep's output folder `sweep_dir`.
pub fn shard_dir(sweep_dir: &Path, shard: Shard) -> PathBuf {
    sweep_dir.join(SHARDS_DIR).join(shard.folder_name())
}

/// Regenerates the plots and the summary of a sweep folder from its cases table.
pub fn report_folder(dir: &Path) -> Result<ReportSummary> {
    let manifest_path = dir.join(MANIFEST_FILE);
    if manifest_path.exists() {
        if let Some(study) = crate::output::manifest::read_manifest(&manifest_path)?.study {
            return Err(Error::output(
                dir,
                format!(
                    "holds a study ({study}): its tables, plots and summary come from its sweep \
                     file, so run `bladesail sweep FILE --resume --out {}`, which takes every run \
                     from cases.parquet and writes them again",
                    dir.display()
                ),
            ));
        }
    }
    let rows = read_cases(&dir.join(CASES_FILE))?;
    let title = dir
        .file_name()
        .map_or("sweep".into(), |n| n.to_string_lossy().into_owned());
    write_sweep_report(dir, &title, &rows)
}
