//! The `bladesail` command line: parse arguments, call the library, print.

use bladesail::commands;
use clap::{Parser, Subcommand};
use serde::Serialize;
use std::fmt::Display;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "bladesail",
    version,
    about = "Blade sailing of ship-borne helicopter rotors"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// One rotor engagement or disengagement (a case file: rotor, manoeuvre, environment,
    /// numerics), every blade; history, plots and metrics. Input reference: docs/run.md.
    Run {
        file: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Folder for the history and plots (default: results/<name>/).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A sweep (SHOL grid × manoeuvres × strategies …) on all cores: cases.parquet, plots,
    /// summary.md and manifest.json in results/<sweep>/. Input reference: docs/sweeps.md.
    Sweep {
        file: PathBuf,
        /// Output folder (default: results/<sweep name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Skip the cases an interrupted run of the same sweep file already finished.
        #[arg(long)]
        resume: bool,
        /// Worker threads, 1 or more (default: all cores).
        #[arg(long, value_parser = thread_count)]
        threads: Option<usize>,
        /// auto: a hardware GPU that passes a self-check on the first case, else the CPU (with
        /// a notice); gpu: any adapter (lavapipe included), or an error; cpu: the reference on
        /// all cores.
        #[arg(long, value_enum, default_value_t)]
        backend: bladesail::BackendChoice,
        /// The GPU kernel's precision; f32 is for screening: per-case metrics within ~3e-5
        /// relative of the CPU's on engagements, up to ~6e-2 on disengagements (docs/gpu.md,
        /// "f32 mode"). Ignored with --backend cpu.
        #[arg(long, value_enum, default_value_t)]
        gpu_precision: bladesail::GpuPrecision,
        /// The GPU adapter to use: its index in `bladesail gpu-check`'s list (from 0) or a part
        /// of its name; for machines with several GPUs.
        #[arg(long, value_parser = bladesail::AdapterChoice::parse)]
        adapter: Option<bladesail::AdapterChoice>,
        /// Run only shard K of N (K from 0, as $SLURM_ARRAY_TASK_ID) into OUT/shards/
        /// shard-K-of-N/; `bladesail merge OUT` joins the parts. Reference: docs/cluster.md.
        #[arg(long, value_parser = bladesail::Shard::parse)]
        shard: Option<bladesail::Shard>,
        /// Print the outcome as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Join the parts the shards of a split sweep left in DIR/shards/ into DIR: the same
    /// cases.parquet, histories, plots and summary.md one process writes. Reference:
    /// docs/cluster.md.
    Merge {
        /// The sweep's output folder (the shards' --out).
        dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// How far a sweep has come: cases done, failed and left per shard, which shards run,
    /// and an ETA.
    Status {
        /// The sweep's output folder.
        dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Write (and with --submit, submit through sbatch) a Slurm job array that runs a sweep
    /// as N shards, and a merge job that runs once every task succeeded. Reference:
    /// docs/cluster.md.
    Slurm {
        file: PathBuf,
        #[command(flatten)]
        options: commands::slurm::SlurmOptions,
        #[arg(long)]
        json: bool,
    },
    /// Run the thesis's checkable statements, chapter by chapter, on the built-in inputs and judge
    /// each from bladesail's own output: a table (thesis, bladesail, verdict) per chapter as
    /// text, Markdown and JSON; exit 1 when a statement is not reproduced. Reference:
    /// docs/validation/.
    Validate {
        /// Chapters: chapter2, chapter4 … chapter9 (or 2, 4, 5, 6, 7, 8, 9), or all.
        #[arg(required = true)]
        chapters: Vec<String>,
        /// Chapter 9: WOD every 45° instead of every 15° (about a third of the time); chapters
        /// 7 and 8: the duration and the roll grids cut to a few collectives.
        #[arg(long)]
        quick: bool,
        /// A repository root: copy each chapter's table to its docs/validation/ and rewrite the
        /// README's validation block from every table there.
        #[arg(long)]
        publish: Option<PathBuf>,
        /// Output folder (default: results/validate-<chapter>/ for one chapter, results/validate/
        /// with a folder per chapter for several); a rerun resumes the sweeps of chapters 7–9
        /// where they ran the same grid, and starts them afresh over another.
        #[arg(long)]
        out: Option<PathBuf>,
        /// The repository's sweeps/ folder (the built-in rotor and cases).
        #[arg(long, default_value = "sweeps")]
        sweeps: PathBuf,
        /// Worker threads, 1 or more (default: all cores).
        #[arg(long, value_parser = thread_count)]
        threads: Option<usize>,
        #[arg(long)]
        json: bool,
    },
    /// Does this machine's GPU give the CPU's answers, and how fast? Lists the adapters, runs
    /// the WGSL twins and rotor lanes against the CPU with the tests' tolerances, lane-steps/s
    /// on both backends and the IATR SHOL sweep on both; exit 1 on any disagreement.
    /// Reference: docs/gpu.md, "gpu-check".
    GpuCheck {
        /// 64 and 256 lanes of 20 steps and iatr-shol-quick.toml (instead of 64/1 024/8 192
        /// lanes of 100 steps and iatr-shol.toml).
        #[arg(long)]
        quick: bool,
        /// Output folder for gpu-check.json and the sweeps (default: results/gpu-check/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The repository's sweeps/ folder (the IATR rotor, its cases and sweeps).
        #[arg(long, default_value = "sweeps")]
        sweeps: PathBuf,
        /// The sweep timed on both backends (default: iatr-shol.toml, or iatr-shol-quick.toml
        /// with --quick, in the sweeps folder).
        #[arg(long)]
        sweep: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Regenerate a sweep's plots and summary.md from its cases.parquet.
    Report {
        /// The sweep's output folder, e.g. results/iatr-shol-quick.
        dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Run one beam problem (static, modal or transient) from a TOML file.
    Beam {
        file: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Folder for the transient history (default: results/<name>/).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Stiffness, actuation and mass constants of a thin-walled active composite section
    /// (closed multi-cell or open; thesis Ch. 2). Input reference: docs/section.md.
    Section {
        /// Section file (TOML), e.g. sweeps/sections/bb1.toml.
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Pitch a 2-D airfoil section about its quarter chord (oscillating-airfoil test of the
    /// aerodynamic models) and report the last cycle. Input reference: docs/aerodynamics.md.
    Airfoil {
        /// The case file (TOML: [airfoil], [motion], [model]).
        file: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// `--threads`: a whole number of at least 1.
fn thread_count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!(
            "`{text}` is not a thread count: give a whole number ≥ 1"
        )),
    }
}

/// Prints a command's report on stdout. A reader that went away (`| head`) ends the output
/// quietly; any other write error (a full disk) is an error.
fn emit<R: Serialize + Display>(report: R, json: bool) -> bladesail::Result<()> {
    use std::io::Write;
    let text = if json {
        serde_json::to_string_pretty(&report).map_err(|e| bladesail::Error::output("stdout", e))?
    } else {
        report.to_string()
    };
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(bladesail::Error::output("stdout", e))
        }
        _ => Ok(()),
    }
}

fn main() -> ExitCode {
    // Mesa's implicit Vulkan layer VK_LAYER_MESA_device_select connects to a Wayland display to
    // order GPUs for presenting, which compute never does; where no desktop session runs,
    // libwayland then prints "XDG_RUNTIME_DIR is invalid" twice before any output. The layer's
    // own switch turns it off; set here, before any thread starts, unless the user set it.
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    let cli = Cli::parse();
    // A check that ran and disagreed exits 1; an error that stopped a command exits 2.
    let mut checks_failed = false;
    let outcome = match cli.command {
        Command::Beam { file, json, out } => {
            commands::beam::run(&file, out.as_deref()).and_then(|r| emit(r, json))
        }
        Command::Run { file, json, out } => {
            commands::run::run(&file, out.as_deref()).and_then(|r| emit(r, json))
        }
        Command::Sweep {
            file,
            out,
            resume,
            threads,
            backend,
            gpu_precision,
            adapter,
            shard,
            json,
        } => commands::sweep::run_sweep_file(
            &file,
            out.as_deref(),
            resume,
            &bladesail::SweepOptions {
                threads,
                backend,
                gpu_precision,
                adapter,
                shard,
            },
            &commands::TerminalProgress::new(std::io::stderr().is_terminal()),
        )
        .and_then(|r| emit(r, json)),
        Command::Report { dir, json } => commands::sweep::report(&dir).and_then(|r| emit(r, json)),
        Command::Merge { dir, json } => commands::sweep::merge(&dir).and_then(|r| emit(r, json)),
        Command::Status { dir, json } => commands::status::run(&dir).and_then(|r| emit(r, json)),
        Command::Slurm {
            file,
            options,
            json,
        } => commands::slurm::run(&file, &options).and_then(|r| emit(r, json)),
        Command::Validate {
            chapters,
            quick,
            out,
            sweeps,
            threads,
            json,
            publish,
        } => commands::validate::select(&chapters)
            .and_then(|chosen| {
                let out_dir = out.unwrap_or_else(|| match chosen.as_slice() {
                    [one] => PathBuf::from(format!("results/validate-{}", one.name())),
                    _ => PathBuf::from("results/validate"),
                });
                commands::validate::run(
                    &chosen,
                    &commands::validate::ValidateOptions {
                        out_dir,
                        sweeps_dir: sweeps,
                        quick,
                        threads,
                        show_progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
                        publish,
                    },
                )
            })
            .and_then(|r| {
                checks_failed = !r.passed();
                emit(r, json)
            }),
        Command::GpuCheck {
            quick,
            out,
            sweeps,
            sweep,
            json,
        } => commands::gpu_check::run(&commands::gpu_check::GpuCheckOptions {
            sweeps_dir: sweeps,
            out_dir: out.unwrap_or_else(|| PathBuf::from("results/gpu-check")),
            quick,
            sweep,
        })
        .and_then(|r| {
            checks_failed = !r.passed;
            emit(r, json)
        }),
        Command::Section { file, json } => {
            commands::section::run(&file).and_then(|r| emit(r, json))
        }
        Command::Airfoil { file, json } => {
            commands::airfoil::run(&file).and_then(|r| emit(r, json))
        }
    };
    match outcome {
        Ok(()) if checks_failed => ExitCode::from(1),
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
