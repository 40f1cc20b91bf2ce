//! `bladesail sweep FILE.toml` and `bladesail report DIR`: a SHOL sweep on all cores, and its
//! plots and summary regenerated from the cases table alone.

use crate::batch::backend::{BackendChoice, GpuPrecision};
use crate::batch::engine::{report_folder, run_sweep, SweepOptions, SweepOutcome};
use crate::commands::TerminalProgress;
use crate::error::Result;
use crate::output::report::ReportSummary;
use std::io::IsTerminal;
use std::path::Path;

pub fn run(
    file: &Path,
    out: Option<&Path>,
    resume: bool,
    threads: Option<usize>,
    backend: BackendChoice,
    gpu_precision: GpuPrecision,
) -> Result<SweepOutcome> {
    run_sweep(
        file,
        &SweepOptions {
            out_dir: out.map(Path::to_path_buf),
            resume,
            threads,
            backend,
            gpu_precision,
        },
        &TerminalProgress::new(std::io::stderr().is_terminal()),
    )
}

pub fn report(dir: &Path) -> Result<ReportSummary> {
    report_folder(dir)
}
