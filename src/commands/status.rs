//! `bladesail status DIR`: how far a sweep in its output folder has come, shard by shard when it
//! was split (docs/cluster.md): cases done, failed and left, whether each part's run is alive
//! (it holds its folder's lock), and an ETA from each part's own pace.

use crate::error::{Error, Result};
use crate::output::lock::is_locked;
use crate::output::manifest::{read_manifest, Manifest, MANIFEST_FILE};
use crate::output::merge::{one_split, read_parts};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How a part (or an unsplit sweep) stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PartState {
    Finished,
    /// A process holds the folder's lock.
    Running,
    /// Not finished and no process on it: interrupted, killed or waiting for a requeue.
    Stopped,
    /// No manifest yet: its task has not started.
    NotStarted,
}

impl std::fmt::Display for PartState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PartState::Finished => "finished",
            PartState::Running => "running",
            PartState::Stopped => "stopped",
            PartState::NotStarted => "not started",
        })
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct PartStatus {
    /// `K/N`, or `all` for an unsplit sweep.
    pub shard: String,
    pub state: PartState,
    pub cases: usize,
    pub done: usize,
    pub failed: usize,
    pub left: usize,
    /// Wall seconds per case this part's current run has taken, once it has run one.
    pub seconds_per_case: Option<f64>,
    /// Seconds until a running part finishes at its pace.
    pub eta_s: Option<f64>,
    /// Seconds since its manifest was last written.
    pub updated_s_ago: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SweepStatus {
    pub dir: PathBuf,
    pub sweep: String,
    /// N when the sweep was split.
    pub shards: Option<usize>,
    /// The shards are merged into `dir` (`bladesail merge`).
    pub merged: bool,
    pub cases: usize,
    pub done: usize,
    pub failed: usize,
    pub left: usize,
    /// Until the last part finishes, if every part left runs at once at the pace seen so far.
    pub eta_s: Option<f64>,
    pub parts: Vec<PartStatus>,
}

fn part_status(shard: String, dir: &Path, manifest: &Manifest) -> PartStatus {
    let done = manifest.cases_ok + manifest.cases_failed;
    let left = manifest.cases_total.saturating_sub(done);
    let state = if manifest.finished_utc.is_some() && left == 0 {
        PartState::Finished
    } else if is_locked(dir) {
        PartState::Running
    } else {
        PartState::Stopped
    };
    let ran = done.saturating_sub(manifest.cases_resumed);
    let seconds_per_case = (ran > 0).then(|| manifest.wall_time_s / ran as f64);
    let updated_s_ago = std::fs::metadata(dir.join(MANIFEST_FILE))
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .map(|d| d.as_secs_f64());
    PartStatus {
        shard,
        state,
        cases: manifest.cases_total,
        done,
        failed: manifest.cases_failed,
        left,
        seconds_per_case,
        eta_s: match state {
            PartState::Running => seconds_per_case.map(|s| s * left as f64),
            _ => None,
        },
        updated_s_ago,
    }
}

/// The status of the sweep whose output folder is `dir`.
pub fn run(dir: &Path) -> Result<SweepStatus> {
    let parts = read_parts(dir)?;
    let top = dir.join(MANIFEST_FILE);
    let top = top.exists().then(|| read_manifest(&top)).transpose()?;
    let merged = top.as_ref().is_some_and(|m| m.shards_merged.is_some());
    if parts.is_empty() || merged {
        let Some(manifest) = top else {
            return Err(Error::output(
                dir,
                "holds no sweep: no manifest.json and no shards/ parts (is it a sweep's --out?)",
            ));
        };
        let part = part_status("all".into(), dir, &manifest);
        return Ok(SweepStatus {
            dir: dir.to_path_buf(),
            sweep: manifest.sweep_name,
            shards: manifest.shards_merged,
            merged,
            cases: part.cases,
            done: part.done,
            failed: part.failed,
            left: part.left,
            eta_s: part.eta_s,
            parts: vec![part],
        });
    }
    let (count, total) = one_split(dir, &parts)?;
    let mut by_index: Vec<Option<&crate::output::merge::Part>> = vec![None; count];
    for part in &parts {
        by_index[part.shard.index] = Some(part);
    }
    let mut statuses: Vec<PartStatus> = (0..count)
        .map(|k| match by_index[k] {
            Some(p) => part_status(format!("{k}/{count}"), &p.dir, &p.manifest),
            None => PartStatus {
                shard: format!("{k}/{count}"),
                state: PartState::NotStarted,
                cases: 0,
                done: 0,
                failed: 0,
                left: 0,
                seconds_per_case: None,
                eta_s: None,
                updated_s_ago: None,
            },
        })
        .collect();
    // A part not started has the cases no present part lists, shared out among the absent.
    let listed: usize = parts.iter().map(|p| p.shard.cases.len()).sum();
    let absent = statuses
        .iter()
        .filter(|s| s.state == PartState::NotStarted)
        .count();
    let paces: Vec<f64> = statuses.iter().filter_map(|s| s.seconds_per_case).collect();
    let pace = (!paces.is_empty()).then(|| paces.iter().sum::<f64>() / paces.len() as f64);
    for (i, s) in statuses
        .iter_mut()
        .filter(|s| s.state == PartState::NotStarted)
        .enumerate()
    {
        let unlisted = total.saturating_sub(listed);
        s.cases = unlisted / absent + usize::from(i < unlisted % absent);
        s.left = s.cases;
        s.eta_s = pace.map(|p| p * s.cases as f64);
    }
    let sum = |f: fn(&PartStatus) -> usize| statuses.iter().map(f).sum::<usize>();
    let (done, failed, left) = (sum(|s| s.done), sum(|s| s.failed), sum(|s| s.left));
    let eta_s = (left > 0)
        .then(|| {
            statuses
                .iter()
                .filter(|s| s.left > 0)
                .map(|s| s.eta_s)
                .collect::<Option<Vec<f64>>>()
        })
        .flatten()
        .map(|etas| etas.into_iter().fold(0.0, f64::max));
    Ok(SweepStatus {
        dir: dir.to_path_buf(),
        sweep: parts[0].manifest.sweep_name.clone(),
        shards: Some(count),
        merged: false,
        cases: total,
        done,
        failed,
        left,
        eta_s,
        parts: statuses,
    })
}

/// `37 s`, `4.2 min`, `3.1 h`.
fn duration(seconds: f64) -> String {
    if seconds < 90.0 {
        format!("{seconds:.0} s")
    } else if seconds < 5400.0 {
        format!("{:.1} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

impl std::fmt::Display for SweepStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let split = match (self.shards, self.merged) {
            (Some(n), true) => format!(" ({n} shards, merged)"),
            (Some(n), false) => format!(" ({n} shards)"),
            (None, _) => String::new(),
        };
        write!(
            f,
            "{}{split}: {} of {} cases done ({} failed), {} left",
            self.sweep, self.done, self.cases, self.failed, self.left
        )?;
        match (self.left, self.eta_s) {
            (0, _) if self.shards.is_some() && !self.merged => write!(
                f,
                "; every shard finished: bladesail merge {}",
                self.dir.display()
            )?,
            (0, _) => {}
            (_, Some(eta)) => write!(f, "; ETA {} if every part left runs at once", duration(eta))?,
            (_, None) => write!(f, "; no ETA: a part is stopped or none has finished a case")?,
        }
        write!(
            f,
            "\n{:<10} {:<12} {:>6} {:>6} {:>6} {:>8} {:>9} {:>12}",
            "shard", "state", "done", "failed", "left", "s/case", "ETA", "updated"
        )?;
        for p in &self.parts {
            let or_dash = |v: Option<String>| v.unwrap_or_else(|| "-".into());
            write!(
                f,
                "\n{:<10} {:<12} {:>6} {:>6} {:>6} {:>8} {:>9} {:>12}",
                p.shard,
                p.state.to_string(),
                p.done,
                p.failed,
                p.left,
                or_dash(p.seconds_per_case.map(|s| format!("{s:.1}"))),
                or_dash(p.eta_s.map(duration)),
                or_dash(p.updated_s_ago.map(|s| format!("{} ago", duration(s)))),
            )?;
        }
        if self.parts.iter().any(|p| p.state == PartState::Stopped) {
            write!(
                f,
                "\na stopped shard goes on from its last batch with `bladesail sweep FILE --shard \
                 K/N --out {} --resume` (or a requeue of its array task)",
                self.dir.display()
            )?;
        }
        Ok(())
    }
}
