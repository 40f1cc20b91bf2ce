//! The `bladesail` command line: parse arguments, call the library, print.

use bladesail::commands;
use clap::{Parser, Subcommand};
use serde::Serialize;
use std::fmt::Display;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "bladesail", version, about = "Blade sailing of ship-borne helicopter rotors")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Pitch a 2-D airfoil section about its quarter chord (oscillating-airfoil test of the
    /// aerodynamic models) and report the last cycle.
    Airfoil {
        /// The case file (TOML: [airfoil], [motion], [model]).
        file: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
}

fn emit<R: Serialize + Display>(report: R, json: bool) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("reports serialize to JSON")
        );
    } else {
        println!("{report}");
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome: bladesail::Result<()> = match cli.command {
        Command::Airfoil { file, json } => commands::airfoil::run(&file).map(|r| emit(r, json)),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
