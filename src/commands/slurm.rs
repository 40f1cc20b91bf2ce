//! `bladesail slurm FILE --tasks N`: a sweep as a Slurm job array (docs/cluster.md). Writes two
//! batch scripts into `OUT/slurm/`: the array, whose task K runs `bladesail sweep FILE --shard
//! K/N --resume` (so a requeued or resubmitted task goes on from its last batch), and the merge,
//! which joins the parts once every task has succeeded. With `submit` both go to `sbatch`, the
//! merge with an `afterok` dependency on the array, and a third script, `requeue.sh K…`, is
//! written for the ids they got: Slurm's `afterok` on a whole array can never be satisfied once
//! one of its tasks ended cancelled or failed, even after that task is requeued and succeeds, so
//! the script requeues the tasks and points the merge job at every task one by one, which Slurm
//! does evaluate afresh.

use crate::batch::backend::BackendChoice;
use crate::batch::engine::{SweepOptions, SweepPlan};
use crate::batch::gpu::AdapterChoice;
use crate::error::{Error, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Where and how the array runs (the `bladesail slurm` options).
#[derive(Clone, Debug, clap::Args)]
pub struct SlurmOptions {
    /// Array tasks, one shard each.
    #[arg(long)]
    pub tasks: usize,
    /// Output folder (default: results/<sweep name>/); the scripts go to its slurm/.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub partition: Option<String>,
    /// Each task's time limit (HH:MM:SS, D-HH:MM:SS or minutes).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task; each shard runs that many threads.
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// GPUs per task (Slurm's --gpus-per-task); pair with --backend gpu or auto.
    #[arg(long)]
    pub gpus_per_task: Option<usize>,
    /// The shards' --backend.
    #[arg(long, value_enum, default_value_t)]
    pub backend: BackendChoice,
    /// The shards' --adapter.
    #[arg(long, value_parser = AdapterChoice::parse)]
    pub adapter: Option<AdapterChoice>,
    /// Submit both scripts with sbatch (else only write them).
    #[arg(long)]
    pub submit: bool,
}

/// The scripts written, and the job ids when they were submitted.
#[derive(Debug, Serialize)]
pub struct SlurmJob {
    pub sweep: String,
    pub tasks: usize,
    pub cases: usize,
    pub out_dir: PathBuf,
    pub array_script: PathBuf,
    pub merge_script: PathBuf,
    pub array_job: Option<String>,
    pub merge_job: Option<String>,
    /// Written once submitted: requeues array tasks and mends the merge job's dependency.
    pub requeue_script: Option<PathBuf>,
}

impl std::fmt::Display for SlurmJob {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} cases in {} array tasks",
            self.sweep, self.cases, self.tasks
        )?;
        writeln!(f, "array: {}", self.array_script.display())?;
        writeln!(f, "merge: {}", self.merge_script.display())?;
        match (&self.array_job, &self.merge_job, &self.requeue_script) {
            (Some(array), Some(merge), Some(requeue)) => write!(
                f,
                "submitted: array job {array}, merge job {merge} (after every task succeeded)\n\
                 progress: bladesail status {}\n\
                 a task cancelled, failed or to be rerun: {} K [K …]",
                self.out_dir.display(),
                requeue.display()
            ),
            _ => write!(
                f,
                "submit: sbatch --parsable {} and then sbatch --dependency=afterok:<array job id> \
                 {}",
                self.array_script.display(),
                self.merge_script.display()
            ),
        }
    }
}

/// A word for the shell, in single quotes.
fn shell_word(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

fn quoted(path: &Path) -> String {
    shell_word(&path.display().to_string())
}

/// The most tasks whose merge job `requeue.sh` can point at one by one: the dependency is one
/// argument of ≈ 14 bytes per task, and Linux caps an argument at 128 KiB.
const MAX_TASKS_LISTED: usize = 5000;

/// A value for an `#SBATCH` line, which Slurm reads without shell quoting.
fn sbatch_value(key: &str, value: &str) -> Result<String> {
    if value.is_empty()
        || value
            .chars()
            .any(|c| c.is_whitespace() || c == '%' || c == '#')
    {
        return Err(Error::Input {
            file: PathBuf::new(),
            line: None,
            key: format!("--{key}"),
            message: format!(
                "`{value}` cannot go on an #SBATCH line (no spaces, `%` or `#`, not empty)"
            ),
        });
    }
    Ok(value.to_string())
}

/// An absolute form of `path`, which need not exist yet.
fn absolute(path: &Path) -> Result<PathBuf> {
    std::path::absolute(path).map_err(|e| Error::output(path, e))
}

/// Writes (and with `submit`, submits) the job array of a sweep file (module docs). The sweep
/// is loaded and every case checked first, so that a bad case stops here and not in N tasks.
pub fn run(file: &Path, options: &SlurmOptions) -> Result<SlurmJob> {
    let input_error = |key: &str, message: String| Error::Input {
        file: file.to_path_buf(),
        line: None,
        key: key.into(),
        message,
    };
    let plan = SweepPlan::prepare(
        file,
        &SweepOptions {
            threads: Some(1),
            backend: BackendChoice::Cpu,
            ..Default::default()
        },
    )?;
    let sweep = plan.sweep();
    if sweep.has_study() {
        return Err(crate::error::Error::output(
            file,
            "is a study ([optimize] or [monte_carlo]), which runs in one process: a job array \
             splits plain grids only (split the grid into sweep files, one job each)",
        ));
    }
    let cases = sweep.case_count();
    let max_tasks = cases.min(crate::batch::shard::MAX_SHARDS);
    if options.tasks == 0 || options.tasks > max_tasks {
        return Err(input_error(
            "--tasks",
            format!(
                "{} tasks for {cases} cases: give 1 to {max_tasks} (one shard per task, each \
                 with a case at least)",
                options.tasks
            ),
        ));
    }
    if options.cpus_per_task == 0 {
        return Err(input_error("--cpus-per-task", "must be at least 1".into()));
    }
    crate::batch::backend::check_adapter_choice(options.backend, options.adapter.as_ref())?;
    if options.gpus_per_task == Some(0) {
        return Err(input_error(
            "--gpus-per-task",
            "must be at least 1 (leave it out for CPU nodes)".into(),
        ));
    }
    let out_dir = absolute(
        &options
            .out
            .clone()
            .unwrap_or_else(|| Path::new("results").join(&sweep.name)),
    )?;
    let slurm_dir = out_dir.join("slurm");
    std::fs::create_dir_all(&slurm_dir).map_err(|e| Error::output(&slurm_dir, e))?;
    let logs = sbatch_value("out", &slurm_dir.display().to_string())?;
    let binary = std::env::current_exe().map_err(|e| Error::output("bladesail", e))?;
    let sweep_file = absolute(file)?;

    let mut common = Vec::new();
    if let Some(p) = &options.partition {
        common.push(format!(
            "#SBATCH --partition={}",
            sbatch_value("partition", p)?
        ));
    }
    if let Some(t) = &options.time {
        let valid = t
            .chars()
            .all(|c| c.is_ascii_digit() || c == ':' || c == '-');
        if !valid || t.is_empty() {
            return Err(input_error(
                "--time",
                format!("`{t}` is not a Slurm time: give HH:MM:SS, D-HH:MM:SS or minutes"),
            ));
        }
        common.push(format!("#SBATCH --time={t}"));
    }
    let name: String = format!("bladesail-{}", sweep.name)
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let n = options.tasks;
    let mut array = vec![
        "#!/bin/bash".to_string(),
        format!(
            "# Shard $SLURM_ARRAY_TASK_ID of {n} of the sweep {}, written by `bladesail slurm`.",
            sweep.name
        ),
        "# --resume makes a requeued or resubmitted task keep the cases its part holds.".into(),
        format!("#SBATCH --job-name={name}"),
        format!("#SBATCH --array=0-{}", n - 1),
        "#SBATCH --requeue".into(),
        // A requeued task's log follows its first run's instead of replacing it.
        "#SBATCH --open-mode=append".into(),
        "#SBATCH --ntasks=1".into(),
        format!("#SBATCH --cpus-per-task={}", options.cpus_per_task),
    ];
    if let Some(g) = options.gpus_per_task {
        array.push(format!("#SBATCH --gpus-per-task={g}"));
    }
    array.extend(common.iter().cloned());
    array.push(format!("#SBATCH --output={logs}/shard-%a.out"));
    array.push("set -euo pipefail".into());
    let backend = match options.backend {
        BackendChoice::Auto => "auto",
        BackendChoice::Cpu => "cpu",
        BackendChoice::Gpu => "gpu",
    };
    let adapter = options.adapter.as_ref().map_or(String::new(), |a| {
        format!(" --adapter {}", shell_word(&a.to_string()))
    });
    array.push(format!(
        "exec {} sweep {} --out {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --resume --threads \
         \"${{SLURM_CPUS_PER_TASK:-{}}}\" --backend {backend}{adapter}",
        quoted(&binary),
        quoted(&sweep_file),
        quoted(&out_dir),
        options.cpus_per_task
    ));
    let mut merge = vec![
        "#!/bin/bash".to_string(),
        format!(
            "# Joins the {n} shards of the sweep {}, written by `bladesail slurm`.",
            sweep.name
        ),
        format!("#SBATCH --job-name={name}-merge"),
        "#SBATCH --ntasks=1".into(),
        "#SBATCH --cpus-per-task=1".into(),
    ];
    merge.extend(common);
    merge.push(format!("#SBATCH --output={logs}/merge.out"));
    merge.push("set -euo pipefail".into());
    merge.push(format!(
        "exec {} merge {}",
        quoted(&binary),
        quoted(&out_dir)
    ));

    let array_script = slurm_dir.join("array.sh");
    let merge_script = slurm_dir.join("merge.sh");
    crate::output::atomic::write_atomic(&array_script, (array.join("\n") + "\n").as_bytes())?;
    crate::output::atomic::write_atomic(&merge_script, (merge.join("\n") + "\n").as_bytes())?;

    let (array_job, merge_job, requeue_script) = if options.submit {
        let array_job = sbatch(&[], &array_script)?;
        let merge_job = sbatch(
            &[format!("--dependency=afterok:{array_job}")],
            &merge_script,
        )
        .map_err(|e| {
            Error::output(
                &merge_script,
                format!(
                    "array job {array_job} is submitted, its merge job is not ({e}): submit \
                         it with sbatch --dependency=afterok:{array_job} {}",
                    merge_script.display()
                ),
            )
        })?;
        let requeue = slurm_dir.join("requeue.sh");
        crate::output::atomic::write_atomic(
            &requeue,
            requeue_script(&array_job, &merge_job, n, &merge_script).as_bytes(),
        )?;
        make_executable(&requeue)?;
        (Some(array_job), Some(merge_job), Some(requeue))
    } else {
        (None, None, None)
    };
    Ok(SlurmJob {
        sweep: sweep.name.clone(),
        tasks: n,
        cases,
        out_dir,
        array_script,
        merge_script,
        array_job,
        merge_job,
        requeue_script,
    })
}

/// `requeue.sh K…` for array job `array` of `n` tasks and its merge job `merge` (module docs).
fn requeue_script(array: &str, merge: &str, n: usize, merge_script: &Path) -> String {
    let mend = if n <= MAX_TASKS_LISTED {
        let every_task: Vec<String> = (0..n).map(|k| format!("{array}_{k}")).collect();
        let dependency = format!("afterok:{}", every_task.join(":"));
        format!(
            r#"# A merge job Slurm has cancelled for its dependency (kill_invalid_depend) is submitted again.
if scontrol show job {merge} 2>/dev/null | grep -q 'JobState=PENDING'; then
  scontrol update jobid={merge} dependency={dependency}
else
  sbatch --parsable --dependency={dependency} {script}
fi"#,
            script = quoted(merge_script)
        )
    } else {
        format!(
            r#"# {n} tasks are too many to list in one dependency: merge by hand once they are done.
echo "once every task has finished: bladesail merge (the sweep's --out), or scancel {merge} and sbatch {script}""#,
            script = quoted(merge_script)
        )
    };
    format!(
        r#"#!/bin/bash
# Requeues tasks of the array job {array} (running, cancelled, failed or done) and points the merge
# job {merge} at every task: an `afterok` on the whole array stays unsatisfiable once a task ended
# cancelled or failed, even after that task reruns and succeeds. Written by `bladesail slurm
# --submit`. Each task resumes its part (--resume). Usage: requeue.sh K [K …]
set -euo pipefail
[ $# -ge 1 ] || {{ echo "usage: $0 K [K …] (array task indices, 0 to {last})" >&2; exit 2; }}
for k in "$@"; do scontrol requeue "{array}_$k"; done
for k in "$@"; do
  # Slurm holds a requeued job back for about two minutes; a task that resumes its part needs no
  # such wait, and the hold can only be lifted once the task is pending again.
  for ((i = 0; i < 600; i++)); do
    scontrol show job "{array}_$k" | grep -q 'JobState=PENDING' && break
    sleep 0.2
  done
  scontrol update jobid="{array}_$k" StartTime=now ||
    echo "task $k: not pending after 2 minutes; it starts when Slurm's hold ends" >&2
done
{mend}
"#,
        last = n - 1,
    )
}

#[cfg(unix)]
fn make_executable(path: &Path) -> Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .map_err(|e| Error::output(path, e))
}

#[cfg(not(unix))]
fn make_executable(_path: &Path) -> Result<()> {
    Ok(())
}

/// Submits a script with `sbatch --parsable`; the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String> {
    let output = std::process::Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .map_err(|e| {
            Error::output(
                script,
                format!(
                    "cannot run sbatch ({e}): is this a Slurm login node? The script is written; \
                     submit it from one"
                ),
            )
        })?;
    if !output.status.success() {
        return Err(Error::output(
            script,
            format!(
                "sbatch refused it: {}",
                String::from_utf8_lossy(&output.stderr).trim()
            ),
        ));
    }
    // `--parsable` prints `id` or `id;cluster`.
    let text = String::from_utf8_lossy(&output.stdout);
    text.trim()
        .split(';')
        .next()
        .filter(|id| !id.is_empty() && id.chars().all(|c| c.is_ascii_digit()))
        .map(String::from)
        .ok_or_else(|| {
            Error::output(
                script,
                format!("sbatch printed no job id: `{}`", text.trim()),
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_requeue_script_mends_the_merge_job_with_every_task() {
        let script = requeue_script("41", "42", 3, Path::new("/m/merge.sh"));
        assert!(script.contains(r#"scontrol requeue "41_$k""#), "{script}");
        assert!(
            script.contains(r#"scontrol update jobid="41_$k" StartTime=now"#),
            "{script}"
        );
        assert!(
            script.contains("scontrol update jobid=42 dependency=afterok:41_0:41_1:41_2\n"),
            "{script}"
        );
        assert!(
            script.contains("sbatch --parsable --dependency=afterok:41_0:41_1:41_2 '/m/merge.sh'"),
            "{script}"
        );
        let many = requeue_script("41", "42", MAX_TASKS_LISTED + 1, Path::new("/m/merge.sh"));
        assert!(!many.contains("dependency=afterok"), "{many}");
        assert!(many.contains("merge by hand"), "{many}");
        assert!(script.contains("0 to 2"), "{script}");
    }

    #[test]
    fn paths_are_single_quoted_for_the_shell() {
        assert_eq!(quoted(Path::new("/a b/it's")), r"'/a b/it'\''s'");
        assert!(sbatch_value("out", "/a b").is_err());
        assert!(sbatch_value("out", "/a%b").is_err());
        assert_eq!(sbatch_value("partition", "gpu").unwrap(), "gpu");
    }
}
