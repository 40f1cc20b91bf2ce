//! bladesail: blade sailing of ship-borne helicopter rotors.
//!
//! Data flow (docs/architecture.md): input files are validated and turned into constant models;
//! the pure per-lane physics is stepped by the solvers; the batch engine runs a sweep's cases
//! as lanes on the CPU or the GPU and hands their rows to a sink; the output writes the results
//! folder; [`commands`] are the CLI's jobs.
//!
//! The face is what a user drives: a sweep ([`SweepPlan`] into a [`SweepFolder`] or any
//! [`SweepSink`]), one case ([`Case`]), a cross-section ([`analyze_section_file`]), the records
//! they give, and the CLI's jobs. The modules
//! behind it are public only with the `internals` feature, for the twin tests and benchmarks
//! that reach into the kernels; they are not a stable API.
//!
//! A sweep into its results folder, as `bladesail sweep` runs it:
//!
//! ```no_run
//! use bladesail::{Quiet, SweepFolder, SweepOptions, SweepPlan};
//! use std::path::Path;
//!
//! let plan = SweepPlan::prepare(
//!     Path::new("sweeps/iatr-shol-quick.toml"),
//!     &SweepOptions::default(),
//! )?;
//! let mut folder = SweepFolder::open(Path::new("results/quick"), plan.sweep(), false)?;
//! let run = plan.run(&mut folder, &Quiet)?;
//! println!("{run}: {}", folder.cases_path().display());
//! # Ok::<(), bladesail::Error>(())
//! ```

/// The modules behind the face.
macro_rules! internal_modules {
    ($($name:ident),* $(,)?) => {$(
        #[cfg(feature = "internals")]
        #[doc(hidden)]
        pub mod $name;
        #[cfg(not(feature = "internals"))]
        mod $name;
    )*};
}

internal_modules!(batch, input, model, output, physics, records, section, solver);

pub mod commands;
mod error;

pub use batch::backend::{BackendChoice, GpuPrecision};
pub use batch::case::{BladeRun, Case, CaseRun};
pub use batch::engine::{Quiet, SweepOptions, SweepPlan, SweepProgress, SweepRun};
pub use batch::gpu::AdapterChoice;
pub use batch::shard::Shard;
pub use error::{Error, Result};
pub use input::section::analyze_file as analyze_section_file;
pub use input::sweep::Sweep;
pub use output::folder::{report_folder, SweepFolder};
pub use output::report::ReportSummary;
pub use records::{
    BladeSample, CaseHistory, CaseMetrics, CaseRow, CaseStatus, SweepRunner, SweepSink,
};
pub use section::SectionProperties;
