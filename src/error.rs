//! One error type for the whole engine: bad input names its file, line and key; numerical
//! failures name the time, iteration count and residual; nothing panics on user input.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An input file is unreadable, malformed, or holds a value outside its allowed range.
    #[error("{}{}: {}{}", .file.display(), line_suffix(*.line), key_prefix(.key), .message)]
    Input {
        file: PathBuf,
        line: Option<usize>,
        key: String,
        message: String,
    },
    /// Newton's method did not converge within its iteration limit (after all step halvings).
    #[error(
        "Newton iteration failed at t = {time_s:.6} s after {iterations} iterations \
         (scaled residual {residual:.3e}, scaled increment {increment:.3e}){}", context_suffix(.context)
    )]
    Convergence {
        time_s: f64,
        iterations: usize,
        residual: f64,
        increment: f64,
        context: String,
    },
    /// Writing results failed; nothing partial is left behind.
    #[error("{}: {message}", .path.display())]
    Output { path: PathBuf, message: String },
    /// No usable GPU adapter, or a device error.
    #[error("GPU backend: {0}")]
    Gpu(String),
}

fn line_suffix(line: Option<usize>) -> String {
    line.map(|l| format!(":{l}")).unwrap_or_default()
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() {
        String::new()
    } else {
        format!("key `{key}`: ")
    }
}

fn context_suffix(context: &str) -> String {
    if context.is_empty() {
        String::new()
    } else {
        format!(" [{context}]")
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub fn output(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Error::Output {
            path: path.into(),
            message: message.to_string(),
        }
    }
}
