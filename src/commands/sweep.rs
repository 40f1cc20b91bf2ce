//! `bladesail sweep FILE.toml` and `bladesail report DIR`: a SHOL sweep on all cores into its
//! results folder (or one shard of it into its part of that folder), and its plots and summary
//! regenerated from the cases table alone.

use crate::batch::engine::{SweepOptions, SweepPlan, SweepProgress, SweepRun};
use crate::batch::study::{run_study, StudyRun};
use crate::error::Result;
use crate::output::folder::{report_folder, SweepFolder};
use crate::output::merge::{merge_shards, MergeSummary};
use crate::output::report::ReportSummary;
use crate::output::study::StudyFolder;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A sweep's run and the folder it left.
#[derive(Debug, Serialize)]
pub struct SweepOutcome {
    #[serde(flatten)]
    pub run: SweepRun,
    pub out_dir: PathBuf,
    pub cases_path: PathBuf,
    pub histories_path: Option<PathBuf>,
    /// `None` for a shard, whose report `bladesail merge` writes.
    pub report: Option<ReportSummary>,
}

impl std::fmt::Display for SweepOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}", self.run)?;
        writeln!(f, "cases:  {}", self.cases_path.display())?;
        if let Some(h) = &self.histories_path {
            writeln!(f, "histories: {}", h.display())?;
        }
        match &self.report {
            Some(report) => write!(f, "{report}"),
            None => write!(
                f,
                "once every shard has finished: bladesail merge {}",
                self.out_dir.display()
            ),
        }
    }
}

/// Runs a sweep file into `out` (default `results/<sweep name>/`); with `resume` the cases an
/// earlier run of the same sweep finished there are kept. With `options.shard` only that
/// shard's cases run, into its part `out/shards/shard-K-of-N/`. The folder is touched only once
/// every case checked and the backend is chosen.
pub fn run(
    file: &Path,
    out: Option<&Path>,
    resume: bool,
    options: &SweepOptions,
    progress: &dyn SweepProgress,
) -> Result<SweepOutcome> {
    run_plan(&SweepPlan::prepare(file, options)?, out, resume, progress)
}

/// What `bladesail sweep` ran: a grid, or a study over one.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum Ran {
    Grid(SweepOutcome),
    Study(StudyOutcome),
}

impl std::fmt::Display for Ran {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ran::Grid(o) => write!(f, "{o}"),
            Ran::Study(o) => write!(f, "{o}"),
        }
    }
}

/// A study's run and the files it wrote.
#[derive(Debug, Serialize)]
pub struct StudyOutcome {
    #[serde(flatten)]
    pub run: StudyRun,
    pub out_dir: PathBuf,
    pub cases_path: PathBuf,
    pub files: Vec<PathBuf>,
}

impl std::fmt::Display for StudyOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}", self.run)?;
        writeln!(f, "runs:   {}", self.cases_path.display())?;
        for file in &self.files {
            writeln!(f, "        {}", file.display())?;
        }
        Ok(())
    }
}

/// `bladesail sweep FILE`: a grid sweep as [`run`], or a study (`[optimize]`,
/// `[monte_carlo]`) into the same folder.
pub fn run_sweep_file(
    file: &Path,
    out: Option<&Path>,
    resume: bool,
    options: &SweepOptions,
    progress: &dyn SweepProgress,
) -> Result<Ran> {
    let plan = SweepPlan::prepare(file, options)?;
    if !plan.sweep().has_study() {
        return run_plan(&plan, out, resume, progress).map(Ran::Grid);
    }
    let out_dir = out_dir(plan.sweep(), out);
    let mut folder = StudyFolder::open(&out_dir, plan.sweep(), resume)?;
    let (run, _) = run_study(&plan, &mut folder, progress)?;
    Ok(Ran::Study(StudyOutcome {
        run,
        cases_path: folder.cases_path(),
        files: folder.written().to_vec(),
        out_dir,
    }))
}

/// `out`, or by default `results/<sweep name>/`.
fn out_dir(sweep: &crate::input::sweep::Sweep, out: Option<&Path>) -> PathBuf {
    out.map_or_else(|| Path::new("results").join(&sweep.name), Path::to_path_buf)
}

fn run_plan(
    plan: &SweepPlan,
    out: Option<&Path>,
    resume: bool,
    progress: &dyn SweepProgress,
) -> Result<SweepOutcome> {
    let out_dir = out_dir(plan.sweep(), out);
    let mut folder = match plan.shard() {
        None => SweepFolder::open(&out_dir, plan.sweep(), resume)?,
        Some((shard, cases)) => {
            SweepFolder::open_shard(&out_dir, plan.sweep(), resume, shard, cases)?
        }
    };
    let run = plan.run(&mut folder, progress)?;
    Ok(SweepOutcome {
        run,
        cases_path: folder.cases_path(),
        histories_path: folder.histories_path(),
        report: folder.into_report()?,
        out_dir,
    })
}

pub fn report(dir: &Path) -> Result<ReportSummary> {
    report_folder(dir)
}

/// `bladesail merge DIR`: the shards' parts joined (`output::merge`).
pub fn merge(dir: &Path) -> Result<MergeSummary> {
    merge_shards(dir)
}
