//! Results: Parquet histories and tables, spectra, plots, reports.

pub mod parquet;
pub mod spectrum;
