//! The run manifest of a sweep, `results/<sweep>/manifest.json` (what ran, on what, how it
//! went), and resuming an interrupted sweep from its output folder.

use crate::error::{Error, Result};
use crate::input::sweep::Sweep;
use crate::output::cases::read_cases;
use crate::records::{CaseRow, CaseStatus, SweepRunner};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// The manifest's file name in a sweep's output folder.
pub const MANIFEST_FILE: &str = "manifest.json";
/// The cases table's file name in a sweep's output folder.
pub const CASES_FILE: &str = "cases.parquet";
/// The kept histories' file name in a sweep's output folder (`[output] histories`).
pub const HISTORIES_FILE: &str = "histories.parquet";
/// The folder of a split sweep's parts, `shard-K-of-N/` each, in its output folder.
pub const SHARDS_DIR: &str = "shards";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub sweep_file: PathBuf,
    /// The sweep's `name` (absent in manifests written before it was recorded).
    #[serde(default)]
    pub sweep_name: String,
    /// [`Sweep::hash`]: a resumed run must find the same.
    pub sweep_hash: String,
    pub bladesail_version: String,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// The GPU adapter's name, when the backend is `gpu`.
    pub adapter: Option<String>,
    /// The GPU kernel's precision, `f64` or `f32`, when the backend is `gpu` (absent in
    /// manifests written before it was recorded).
    #[serde(default)]
    pub precision: Option<String>,
    pub threads: usize,
    /// The cases this folder is for: the sweep's, or its shard's.
    pub cases_total: usize,
    /// Of the finished cases, those an earlier run left (`--resume`).
    #[serde(default)]
    pub cases_resumed: usize,
    pub cases_ok: usize,
    pub cases_failed: usize,
    pub wall_time_s: f64,
    /// RFC 3339, UTC (`2025-01-31T12:00:00Z`).
    pub started_utc: String,
    /// Absent while the sweep runs or after it was interrupted.
    pub finished_utc: Option<String>,
    /// In a shard's part (`--shard K/N`): which shard, and its cases.
    #[serde(default)]
    pub shard: Option<ShardPart>,
    /// In a folder `bladesail merge` wrote: how many shards it joined.
    #[serde(default)]
    pub shards_merged: Option<usize>,
    /// In a study's folder: `optimize`, `monte-carlo` or both, joined by `+` (docs/studies.md).
    #[serde(default)]
    pub study: Option<String>,
}

/// The shard a part of a sweep's output folder holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardPart {
    /// K of `--shard K/N`.
    pub index: usize,
    /// N of `--shard K/N`.
    pub count: usize,
    /// The whole sweep's case count.
    pub sweep_cases: usize,
    /// The shard's case indices, ascending.
    pub cases: Vec<usize>,
}

impl Manifest {
    /// The manifest of a sweep starting now, with no case done.
    pub fn start(sweep: &Sweep, runner: &SweepRunner) -> Self {
        Manifest {
            sweep_file: sweep.file.clone(),
            sweep_name: sweep.name.clone(),
            sweep_hash: sweep.hash.clone(),
            bladesail_version: env!("CARGO_PKG_VERSION").to_string(),
            backend: runner.backend.clone(),
            adapter: runner.adapter.clone(),
            precision: runner.precision.clone(),
            threads: runner.threads,
            cases_total: sweep.case_count(),
            cases_resumed: 0,
            cases_ok: 0,
            cases_failed: 0,
            wall_time_s: 0.0,
            started_utc: utc_now(),
            finished_utc: None,
            shard: None,
            shards_merged: None,
            study: match (&sweep.optimize, &sweep.monte_carlo) {
                (None, None) => None,
                (Some(_), None) => Some("optimize".into()),
                (None, Some(_)) => Some("monte-carlo".into()),
                (Some(_), Some(_)) => Some("optimize+monte-carlo".into()),
            },
        }
    }
}

/// Counts `rows` (every finished case, ok or failed) and the time into `manifest` and writes it
/// to `path`.
pub fn record_rows(path: &Path, manifest: &mut Manifest, rows: &[CaseRow], wall_time_s: f64) -> Result<()> {
    let failed = rows.iter().filter(|r| r.status != CaseStatus::Ok).count();
    manifest.cases_ok = rows.len() - failed;
    manifest.cases_failed = failed;
    manifest.wall_time_s = wall_time_s;
    write_manifest(path, manifest)
}

/// Deletes `files` of `dir` where they exist: a fresh run's manifest must not vouch for an
/// earlier run's tables, which, killed before its first write, it would resume as its own.
pub fn remove_tables(dir: &Path, files: &[&str]) -> Result<()> {
    for file in files {
        let path = dir.join(file);
        if path.exists() {
            std::fs::remove_file(&path).map_err(|e| Error::output(&path, e))?;
        }
    }
    Ok(())
}

/// Writes the manifest as pretty JSON through a temporary file renamed into place.
pub fn write_manifest(path: &Path, manifest: &Manifest) -> Result<()> {
    let text = serde_json::to_string_pretty(manifest).map_err(|e| Error::output(path, e))?;
    crate::output::atomic::write_atomic(path, (text + "\n").as_bytes())
}

pub fn read_manifest(path: &Path) -> Result<Manifest> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::output(path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::output(path, format!("not a manifest: {e}")))
}

/// The cases an earlier run of the same sweep left in `out_dir` (ok and failed alike), for
/// `--resume` to skip; `part` is the shard the folder must be the part of, if any. Nothing
/// there gives no rows; a manifest of another sweep (different hash: the sweep, its base case
/// or a rotor file changed) or of another shard's cases is an error, since mixing their rows
/// would give a table that no sweep file describes.
pub fn finished_cases(
    out_dir: &Path,
    sweep: &Sweep,
    part: Option<&ShardPart>,
) -> Result<Vec<CaseRow>> {
    let manifest_path = out_dir.join(MANIFEST_FILE);
    if !manifest_path.exists() {
        return Ok(Vec::new());
    }
    let manifest = read_manifest(&manifest_path)?;
    if manifest.sweep_hash != sweep.hash {
        return Err(Error::output(
            &manifest_path,
            format!(
                "was written by another version of the sweep, its base case or its rotor file \
                 (hash {} there, {} for {} now): delete {} or run without --resume",
                manifest.sweep_hash,
                sweep.hash,
                sweep.file.display(),
                out_dir.display()
            ),
        ));
    }
    if let Some(part) = part {
        if manifest.shard.as_ref().map(|p| &p.cases) != Some(&part.cases) {
            return Err(Error::output(
                &manifest_path,
                format!(
                    "holds other cases than shard {}/{} of this sweep has now: delete {} or run \
                     without --resume",
                    part.index,
                    part.count,
                    out_dir.display()
                ),
            ));
        }
    }
    let cases_path = out_dir.join(CASES_FILE);
    if !cases_path.exists() {
        return Ok(Vec::new());
    }
    read_cases(&cases_path)
}

/// The current time as RFC 3339 UTC, to the second.
pub fn utc_now() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    format_utc(secs)
}

fn format_utc(unix_s: u64) -> String {
    let (days, rem) = (unix_s / 86_400, unix_s % 86_400);
    let (year, month, day) = civil_from_days(days as i64);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Proleptic Gregorian date of a day count from 1970-01-01 (H. Hinnant's `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_formatting_matches_known_dates() {
        assert_eq!(format_utc(0), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century leap year) 12:34:56 UTC
        assert_eq!(format_utc(951_827_696), "2000-02-29T12:34:56Z");
        // 2024-12-31 23:59:59 UTC
        assert_eq!(format_utc(1_735_689_599), "2024-12-31T23:59:59Z");
    }
}
