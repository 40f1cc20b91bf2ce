//! Results: Parquet histories and tables, spectra, plots, reports.

pub mod spectrum;
