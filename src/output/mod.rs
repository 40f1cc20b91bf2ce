//! Results: Parquet histories and tables, spectra, plots, reports.

pub mod atomic;
pub mod cases;
pub mod folder;
pub mod history;
pub mod lock;
pub mod manifest;
pub mod merge;
pub mod parquet;
pub mod plots;
pub mod report;
pub mod spectrum;
pub mod study;
