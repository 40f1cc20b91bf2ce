//! The jobs behind the CLI's subcommands: each reads its input file, runs, and returns a report
//! that prints as text or serializes to JSON.

use crate::batch::engine::SweepProgress;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

pub mod airfoil;
pub mod beam;
pub mod gpu_check;
pub mod run;
pub mod section;
pub mod slurm;
pub mod status;
pub mod sweep;
pub mod validate;

/// A sweep's progress on stderr: a bar with the cases done and an ETA where stderr is a terminal
/// (`visible`), nothing where it is not; notices are printed either way.
pub struct TerminalProgress {
    bar: indicatif::ProgressBar,
}

impl TerminalProgress {
    pub fn new(visible: bool) -> TerminalProgress {
        let bar = if visible {
            indicatif::ProgressBar::new(0)
        } else {
            indicatif::ProgressBar::hidden()
        };
        let style = indicatif::ProgressStyle::with_template(
            "{spinner} [{bar:30}] {percent:>3}% {msg}, ETA {eta}",
        )
        .expect("a valid template")
        .progress_chars("=> ");
        TerminalProgress {
            bar: bar.with_style(style),
        }
    }
}

impl SweepProgress for TerminalProgress {
    fn notice(&self, line: &str) {
        self.bar.suspend(|| eprintln!("{line}"));
    }
    fn start(&self, lane_steps: u64) {
        self.bar.set_length(lane_steps);
    }
    fn advance(&self, lane_steps: u64) {
        self.bar.inc(lane_steps);
    }
    fn cases(&self, done: usize, total: usize, failed: usize) {
        self.bar
            .set_message(format!("{done}/{total} cases, {failed} failed"));
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// `sweeps_dir/relative`, a built-in input of the repository's `sweeps/` folder, which `--sweeps`
/// names; an error that says so when it is not there.
fn builtin_input(sweeps_dir: &Path, relative: &str) -> Result<PathBuf> {
    let path = sweeps_dir.join(relative);
    if path.is_file() {
        Ok(path)
    } else {
        Err(Error::Input {
            file: path,
            line: None,
            key: "--sweeps".into(),
            message: "not found: --sweeps must name the repository's sweeps/ folder".into(),
        })
    }
}
