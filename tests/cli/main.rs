//! The program as a user runs it: commands, inputs and their errors, sweeps, tables, plots, validation.
//!
//! One test binary per topic, so that the crate is linked a few times rather than once per
//! subject; each module holds the tests of one subject.

mod aero_cli;
mod builtin_inputs;
mod cases_table;
mod cli_beam;
mod fuzz_inputs;
mod input_limits;
mod plots;
mod rotor_cli;
mod sweep_engine;
mod sweep_grid;
mod sweep_shards;
mod sweep_studies;
mod validate_chapter9;
mod validate_chapters;
