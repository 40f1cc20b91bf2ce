//! A sweep's results folder, `results/<sweep>/`: the sink that keeps a running sweep's rows.
//! It is locked from its opening to its drop; after each batch `cases.parquet` (and the kept
//! histories) and `manifest.json` are written atomically, so that an interrupted sweep leaves a
//! folder `--resume` goes on from; at the end the report and the plots.

use crate::error::{Error, Result};
use crate::input::sweep::Sweep;
use crate::output::cases::{read_cases, write_cases};
use crate::output::history::{write_histories, BladeHistory};
use crate::output::lock::{lock_output_dir, OutputLock};
use crate::output::manifest::{
    finished_cases, utc_now, write_manifest, Manifest, CASES_FILE, HISTORIES_FILE, MANIFEST_FILE,
};
use crate::output::report::{write_sweep_report, ReportSummary};
use crate::records::{CaseHistory, CaseRow, CaseStatus, SweepRunner, SweepSink};
use std::path::{Path, PathBuf};

pub struct SweepFolder<'a> {
    dir: PathBuf,
    sweep: &'a Sweep,
    resume: bool,
    manifest: Option<Manifest>,
    histories_written: bool,
    cases_written: bool,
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
            histories_written: false,
            cases_written: false,
            report: None,
        })
    }

    pub fn cases_path(&self) -> PathBuf {
        self.dir.join(CASES_FILE)
    }

    /// The histories file, once one was written.
    pub fn histories_path(&self) -> Option<PathBuf> {
        self.histories_written
            .then(|| self.dir.join(HISTORIES_FILE))
    }

    /// The report, once the sweep finished.
    pub fn into_report(self) -> Result<ReportSummary> {
        let dir = self.dir;
        self.report
            .ok_or_else(|| Error::output(dir, "the sweep did not finish: no report was written"))
    }

    fn write_manifest(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()> {
        let failed = rows
            .iter()
            .filter(|r| matches!(r.status, CaseStatus::Failed(_)))
            .count();
        let path = self.dir.join(MANIFEST_FILE);
        let Some(manifest) = self.manifest.as_mut() else {
            return Err(Error::output(
                &path,
                "the sweep's rows came before its start (SweepSink::start)",
            ));
        };
        manifest.cases_ok = rows.len() - failed;
        manifest.cases_failed = failed;
        manifest.wall_time_s = wall_time_s;
        write_manifest(&path, manifest)
    }
}

impl SweepSink for SweepFolder<'_> {
    fn finished_rows(&mut self) -> Result<Vec<CaseRow>> {
        if self.resume {
            finished_cases(&self.dir, self.sweep)
        } else {
            Ok(Vec::new())
        }
    }

    fn start(&mut self, runner: &SweepRunner, rows: &[CaseRow]) -> Result<()> {
        self.manifest = Some(Manifest::start(
            self.sweep,
            &runner.backend,
            runner.adapter.clone(),
            runner.precision.as_deref(),
            runner.threads,
        ));
        self.write_manifest(rows, 0.0)
    }

    fn batch(
        &mut self,
        rows: &[CaseRow],
        histories: Option<&[CaseHistory]>,
        wall_time_s: f64,
    ) -> Result<()> {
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
        self.cases_written = true;
        self.write_manifest(rows, wall_time_s)
    }

    fn finish(&mut self, rows: &[CaseRow], wall_time_s: f64) -> Result<()> {
        if !self.cases_written {
            write_cases(&self.cases_path(), rows)?;
        }
        self.report = Some(write_sweep_report(&self.dir, &self.sweep.name, rows)?);
        if let Some(manifest) = self.manifest.as_mut() {
            manifest.finished_utc = Some(utc_now());
        }
        self.write_manifest(rows, wall_time_s)
    }
}

/// Regenerates the plots and the summary of a sweep folder from its cases table.
pub fn report_folder(dir: &Path) -> Result<ReportSummary> {
    let rows = read_cases(&dir.join(CASES_FILE))?;
    let title = dir
        .file_name()
        .map_or("sweep".into(), |n| n.to_string_lossy().into_owned());
    write_sweep_report(dir, &title, &rows)
}
