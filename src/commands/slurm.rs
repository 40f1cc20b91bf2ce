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

/// Where and how the array runs.
#[derive(Clone, Debug, Default)]
pub struct SlurmOptions {
    /// N, the array's size: one shard per task.
    pub tasks: usize,
    pub out: Option<PathBuf>,
    pub partition: Option<String>,
    /// Each task's time limit, as Slurm takes it (`HH:MM:SS`, `D-HH:MM:SS`, minutes).
    pub time: Option<String>,
    pub cpus_per_task: usize,
    pub gpus_per_task: Option<usize>,
    pub backend: BackendChoice,
    pub adapter: Option<AdapterChoice>,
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
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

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
    let cases = sweep.case_count();
    if options.tasks == 0 || options.tasks > cases.min(crate::batch::shard::MAX_SHARDS) {
        return Err(input_error(
            "--tasks",
            format!(
                "{} tasks for {cases} cases: give 1 to {} (one shard per task, each with a case \
                 at least)",
                options.tasks,
                cases.min(crate::batch::shard::MAX_SHARDS)
            ),
        ));
    }
    if options.cpus_per_task == 0 {
        return Err(input_error("--cpus-per-task", "must be at least 1".into()));
    }
    if options.backend == BackendChoice::Cpu && options.adapter.is_some() {
        return Err(input_error(
            "--adapter",
            "names a GPU adapter, which --backend cpu does not use".into(),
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
    let name = sbatch_value("sweep name", &format!("bladesail-{}", sweep.name))?;
    let n = options.tasks;
    let mut array = vec![
        "#!/bin/bash".to_string(),
        format!(
            "# Shard $SLURM_ARRAY_TASK_ID of {n} of the sweep {}, written by `bladesail slurm`.",
            sweep.name
        ),
        "# --resume makes a requeued or resubmitted task go on from its last finished batch."
            .into(),
        format!("#SBATCH --job-name={name}"),
        format!("#SBATCH --array=0-{}", n - 1),
        "#SBATCH --requeue".into(),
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
        format!(" --adapter '{}'", a.to_string().replace('\'', r"'\''"))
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
        )?;
        let requeue = slurm_dir.join("requeue.sh");
        crate::output::atomic::write_atomic(
            &requeue,
            requeue_script(&array_job, &merge_job, n).as_bytes(),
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
fn requeue_script(array: &str, merge: &str, n: usize) -> String {
    let every_task: Vec<String> = (0..n).map(|k| format!("{array}_{k}")).collect();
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
  until scontrol show job "{array}_$k" | grep -q 'JobState=PENDING'; do sleep 0.2; done
  scontrol update jobid="{array}_$k" StartTime=now
done
scontrol update jobid={merge} dependency=afterok:{tasks}
"#,
        last = n - 1,
        tasks = every_task.join(":")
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
        let script = requeue_script("41", "42", 3);
        assert!(script.contains(r#"scontrol requeue "41_$k""#), "{script}");
        assert!(
            script.contains(r#"scontrol update jobid="41_$k" StartTime=now"#),
            "{script}"
        );
        assert!(
            script.contains("scontrol update jobid=42 dependency=afterok:41_0:41_1:41_2\n"),
            "{script}"
        );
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
