//! The jobs behind the CLI's subcommands: each reads its input file, runs, and returns a report
//! that prints as text or serializes to JSON.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

pub mod airfoil;
pub mod beam;
pub mod gpu_check;
pub mod run;
pub mod section;
pub mod sweep;
pub mod validate;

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
