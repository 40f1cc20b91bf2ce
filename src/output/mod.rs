//! Results: Parquet histories and tables, spectra, plots, reports.

pub mod cases;
pub mod manifest;
pub mod parquet;
pub mod spectrum;
