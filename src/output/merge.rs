//! `bladesail merge DIR`: the parts a split sweep's shards left in `DIR/shards/` (docs/cluster.md)
//! joined into the folder one process would have written: `cases.parquet`, the kept histories
//! and the report byte for byte the same, and a manifest that says how many shards ran.
//!
//! Nothing is written unless every part is there, finished, of the same sweep (the resume
//! hash: sweep file, base case, rotor files) and split, and holds exactly its own cases; the
//! parts are locked while they are read, so a shard that is still running is refused too.

use crate::batch::shard::Shard;
use crate::error::{Error, Result};
use crate::input::sweep::case_id;
use crate::output::cases::{read_cases, write_cases};
use crate::output::lock::{is_locked, lock_output_dir, OutputLock};
use crate::output::manifest::{
    read_manifest, utc_now, write_manifest, Manifest, ShardPart, CASES_FILE, HISTORIES_FILE,
    MANIFEST_FILE, SHARDS_DIR,
};
use crate::output::parquet::{read_f64_table, write_f64_table};
use crate::output::report::{write_sweep_report, ReportSummary};
use crate::records::{CaseRow, CaseStatus};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One shard's part of a sweep's output folder, as its manifest describes it.
#[derive(Clone, Debug)]
pub struct Part {
    pub dir: PathBuf,
    /// The part's manifest, its `shard` taken out into [`Part::shard`].
    pub manifest: Manifest,
    pub shard: ShardPart,
}

/// Every part under `sweep_dir/shards/` that has a manifest, by shard index then count. A
/// folder whose manifest is not a shard's, or names another shard than its folder, is an
/// error; a part without a manifest yet (its task had not started a case) is left out.
pub fn read_parts(sweep_dir: &Path) -> Result<Vec<Part>> {
    let shards_dir = sweep_dir.join(SHARDS_DIR);
    if !shards_dir.is_dir() {
        return Ok(Vec::new());
    }
    let entries = std::fs::read_dir(&shards_dir).map_err(|e| Error::output(&shards_dir, e))?;
    let mut parts = Vec::new();
    for entry in entries {
        let dir = entry.map_err(|e| Error::output(&shards_dir, e))?.path();
        let manifest_path = dir.join(MANIFEST_FILE);
        if !dir.is_dir() || !manifest_path.exists() {
            continue;
        }
        let mut manifest = read_manifest(&manifest_path)?;
        let Some(shard) = manifest.shard.take() else {
            return Err(Error::output(
                &manifest_path,
                "is not a shard's manifest (no `shard`): only `bladesail sweep --shard` writes \
                 under shards/",
            ));
        };
        let name = Shard {
            index: shard.index,
            count: shard.count,
        }
        .folder_name();
        if dir.file_name().and_then(|n| n.to_str()) != Some(name.as_str()) {
            return Err(Error::output(
                &manifest_path,
                format!("is shard {}/{}'s, whose folder is {name}", shard.index, shard.count),
            ));
        }
        parts.push(Part {
            dir,
            manifest,
            shard,
        });
    }
    parts.sort_by_key(|p| (p.shard.count, p.shard.index));
    Ok(parts)
}

/// What a merge wrote.
#[derive(Debug, Serialize)]
pub struct MergeSummary {
    pub dir: PathBuf,
    pub sweep: String,
    pub shards: usize,
    pub cases_total: usize,
    pub cases_failed: usize,
    pub cases_path: PathBuf,
    pub histories_path: Option<PathBuf>,
    pub report: ReportSummary,
    /// What the reader should know: parts run on different backends or precisions.
    pub notes: Vec<String>,
}

impl std::fmt::Display for MergeSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} shards merged, {} cases ({} failed)",
            self.sweep, self.shards, self.cases_total, self.cases_failed
        )?;
        writeln!(f, "cases:  {}", self.cases_path.display())?;
        if let Some(h) = &self.histories_path {
            writeln!(f, "histories: {}", h.display())?;
        }
        for note in &self.notes {
            writeln!(f, "note: {note}")?;
        }
        write!(f, "{}", self.report)
    }
}

/// How a part ran: `cpu`, `gpu f64`, `gpu f32`.
fn runner(manifest: &Manifest) -> String {
    match &manifest.precision {
        Some(p) => format!("{} {p}", manifest.backend),
        None => manifest.backend.clone(),
    }
}

/// A note when the parts did not all run on one backend in one precision: their rows then
/// differ from any one process's by the backends' tolerances (docs/gpu.md).
fn mixed_runners(parts: &[Part]) -> Option<String> {
    let mut by_runner: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for part in parts {
        by_runner
            .entry(runner(&part.manifest))
            .or_default()
            .push(format!("{}/{}", part.shard.index, part.shard.count));
    }
    (by_runner.len() > 1).then(|| {
        let groups: Vec<String> = by_runner
            .iter()
            .map(|(runner, shards)| format!("{runner} (shard {})", shards.join(", ")))
            .collect();
        format!(
            "the parts ran on {}: their rows agree with one process's to the backends' \
             tolerances, not byte for byte",
            groups.join(" and ")
        )
    })
}

/// The ids of `cases`, the first ten and a count of the rest.
fn id_list(cases: &[usize], width: usize) -> String {
    let mut ids: Vec<String> = cases.iter().take(10).map(|&c| case_id(c, width)).collect();
    if cases.len() > 10 {
        ids.push(format!("and {} more", cases.len() - 10));
    }
    ids.join(", ")
}

/// The parts of one split, all of the same sweep and bladesail version (the split is the
/// version's), or the reason they are not.
pub fn one_split(sweep_dir: &Path, parts: &[Part]) -> Result<(usize, usize)> {
    let Some(first) = parts.first() else {
        return Err(Error::output(
            sweep_dir,
            format!(
                "no shard parts in {}: run `bladesail sweep FILE --shard K/N --out {}` for \
                 K = 0 … N−1 first",
                sweep_dir.join(SHARDS_DIR).display(),
                sweep_dir.display()
            ),
        ));
    };
    if let Some(other) = parts.iter().find(|p| p.shard.count != first.shard.count) {
        return Err(Error::output(
            sweep_dir,
            format!(
                "holds parts of two splits, {} (into {}) and {} (into {}): delete the folders of \
                 the split that is not wanted",
                first.dir.display(),
                first.shard.count,
                other.dir.display(),
                other.shard.count
            ),
        ));
    }
    if let Some(other) = parts.iter().find(|p| {
        p.manifest.sweep_hash != first.manifest.sweep_hash
            || p.shard.sweep_cases != first.shard.sweep_cases
    }) {
        return Err(Error::output(
            sweep_dir,
            format!(
                "shards {}/{} and {}/{} ran different sweeps (hash {} of {}, hash {} of {}): the \
                 sweep file, its base case or its rotor changed between them; rerun the older \
                 shards without --resume",
                first.shard.index,
                first.shard.count,
                other.shard.index,
                other.shard.count,
                first.manifest.sweep_hash,
                first.manifest.sweep_file.display(),
                other.manifest.sweep_hash,
                other.manifest.sweep_file.display()
            ),
        ));
    }
    if let Some(other) = parts
        .iter()
        .find(|p| p.manifest.bladesail_version != first.manifest.bladesail_version)
    {
        return Err(Error::output(
            sweep_dir,
            format!(
                "shards {}/{} and {}/{} ran on bladesail {} and {}, whose splits may differ: \
                 rerun the older shards without --resume",
                first.shard.index,
                first.shard.count,
                other.shard.index,
                other.shard.count,
                first.manifest.bladesail_version,
                other.manifest.bladesail_version
            ),
        ));
    }
    Ok((first.shard.count, first.shard.sweep_cases))
}

/// Locks a part for reading; a part a run holds is still running.
fn lock_part(part: &Part) -> Result<OutputLock> {
    if is_locked(&part.dir) {
        return Err(Error::output(
            &part.dir,
            format!(
                "shard {}/{} is still running: merge once it has finished",
                part.shard.index, part.shard.count
            ),
        ));
    }
    lock_output_dir(&part.dir)
}

/// Joins the parts under `sweep_dir/shards/` into `sweep_dir` (module docs).
pub fn merge_shards(sweep_dir: &Path) -> Result<MergeSummary> {
    if !sweep_dir.is_dir() {
        return Err(Error::output(sweep_dir, "no such folder"));
    }
    let _lock = lock_output_dir(sweep_dir)?;
    let parts = read_parts(sweep_dir)?;
    let (count, total) = one_split(sweep_dir, &parts)?;
    let width = crate::input::sweep::id_width(total);
    let first = &parts[0].manifest;
    let rerun = |index: usize| {
        format!(
            "bladesail sweep {} --shard {index}/{count} --out {} --resume",
            first.sweep_file.display(),
            sweep_dir.display()
        )
    };
    let mut problems: Vec<String> = Vec::new();
    let mut owner: Vec<Option<usize>> = vec![None; total];
    for part in &parts {
        for &case in &part.shard.cases {
            match owner.get_mut(case) {
                Some(slot @ None) => *slot = Some(part.shard.index),
                _ => problems.push(format!(
                    "shard {}/{count} lists case {}, which another shard or no case of the sweep \
                     has",
                    part.shard.index,
                    case_id(case, width)
                )),
            }
        }
    }
    let mut present = vec![false; count];
    for part in &parts {
        present[part.shard.index] = true;
    }
    let absent: Vec<usize> = (0..count).filter(|&k| !present[k]).collect();
    let unowned: Vec<usize> = (0..total).filter(|&c| owner[c].is_none()).collect();
    if !absent.is_empty() {
        // Which absent shard a case belongs to only that shard's own run computes.
        let shards: Vec<String> = absent.iter().map(|k| format!("{k}/{count}")).collect();
        let runs: Vec<String> = absent.iter().take(10).map(|&k| rerun(k)).collect();
        problems.push(format!(
            "no part of shard{} {} (its task has not run): cases {} not run; run `{}`",
            if absent.len() > 1 { "s" } else { "" },
            shards.join(", "),
            id_list(&unowned, width),
            runs.join("`, `")
        ));
    } else if !unowned.is_empty() {
        problems.push(format!(
            "cases {} are in no shard's list, though every shard has a part: were the parts \
             edited?",
            id_list(&unowned, width)
        ));
    }

    let mut rows: BTreeMap<usize, CaseRow> = BTreeMap::new();
    for part in &parts {
        let k = part.shard.index;
        let _lock = lock_part(part)?;
        let cases_path = part.dir.join(CASES_FILE);
        let part_rows = if cases_path.exists() {
            read_cases(&cases_path)?
        } else {
            Vec::new()
        };
        for row in part_rows {
            if owner.get(row.index).copied().flatten() != Some(k) {
                problems.push(format!(
                    "shard {k}/{count} holds case {}, which is not one of its cases",
                    row.id
                ));
            } else {
                match rows.entry(row.index) {
                    std::collections::btree_map::Entry::Occupied(_) => problems.push(format!(
                        "case {} is in shard {k}/{count}'s table twice",
                        row.id
                    )),
                    std::collections::btree_map::Entry::Vacant(slot) => {
                        slot.insert(row);
                    }
                }
            }
        }
        let missing: Vec<usize> = part
            .shard
            .cases
            .iter()
            .copied()
            .filter(|c| !rows.contains_key(c))
            .collect();
        if !missing.is_empty() || part.manifest.finished_utc.is_none() {
            problems.push(format!(
                "shard {k}/{count} has not finished: {} of its {} cases done{}; run `{}`",
                part.shard.cases.len() - missing.len(),
                part.shard.cases.len(),
                if missing.is_empty() {
                    String::new()
                } else {
                    format!(", {} missing", id_list(&missing, width))
                },
                rerun(k)
            ));
        }
    }
    if !problems.is_empty() {
        return Err(Error::output(
            sweep_dir,
            format!("cannot merge its shards:\n  - {}", problems.join("\n  - ")),
        ));
    }

    let rows: Vec<CaseRow> = rows.into_values().collect();
    let cases_path = sweep_dir.join(CASES_FILE);
    write_cases(&cases_path, &rows)?;
    let histories_path = merge_histories(sweep_dir, &parts)?;
    let report = write_sweep_report(sweep_dir, &first.sweep_name, &rows)?;
    let cases_failed = rows
        .iter()
        .filter(|r| matches!(r.status, CaseStatus::Failed(_)))
        .count();
    write_manifest(
        &sweep_dir.join(MANIFEST_FILE),
        &merged_manifest(&parts, total, cases_failed),
    )?;
    Ok(MergeSummary {
        dir: sweep_dir.to_path_buf(),
        sweep: first.sweep_name.clone(),
        shards: count,
        cases_total: total,
        cases_failed,
        cases_path,
        histories_path,
        report,
        notes: mixed_runners(&parts).into_iter().collect(),
    })
}

/// The parts' kept histories in one table, in case order (a case's rows keep their blade and
/// time order), as one process writes them.
fn merge_histories(sweep_dir: &Path, parts: &[Part]) -> Result<Option<PathBuf>> {
    let mut merged: Vec<(String, Vec<f64>)> = Vec::new();
    for part in parts {
        let path = part.dir.join(HISTORIES_FILE);
        if !path.exists() {
            continue;
        }
        let table = read_f64_table(&path)?;
        if merged.is_empty() {
            merged = table.iter().map(|(n, _)| (n.clone(), Vec::new())).collect();
        }
        let same = table.len() == merged.len()
            && table.iter().zip(&merged).all(|((a, _), (b, _))| a == b);
        if !same {
            return Err(Error::output(
                &path,
                "has other columns than the other shards' histories: were they written by \
                 another bladesail version?",
            ));
        }
        for ((_, into), (_, from)) in merged.iter_mut().zip(table) {
            into.extend(from);
        }
    }
    let Some(case_column) = merged.first().map(|(_, v)| v.clone()) else {
        return Ok(None);
    };
    let mut order: Vec<usize> = (0..case_column.len()).collect();
    order.sort_by(|&a, &b| case_column[a].total_cmp(&case_column[b]));
    for (_, values) in &mut merged {
        *values = order.iter().map(|&i| values[i]).collect();
    }
    let path = sweep_dir.join(HISTORIES_FILE);
    write_f64_table(&path, &merged)?;
    Ok(Some(path))
}

/// The manifest of the merged folder: the sweep's, with what ran each part summed up.
fn merged_manifest(parts: &[Part], total: usize, failed: usize) -> Manifest {
    let manifests: Vec<&Manifest> = parts.iter().map(|p| &p.manifest).collect();
    let first = manifests[0];
    let agreed = |get: fn(&Manifest) -> Option<String>| {
        let value = get(first);
        manifests
            .iter()
            .all(|m| get(m) == value)
            .then_some(value)
            .flatten()
    };
    let mixed = manifests.iter().any(|m| runner(m) != runner(first));
    Manifest {
        backend: agreed(|m| Some(m.backend.clone())).unwrap_or_else(|| "mixed".into()),
        adapter: agreed(|m| m.adapter.clone()),
        precision: if mixed {
            Some("mixed".into())
        } else {
            first.precision.clone()
        },
        threads: manifests.iter().map(|m| m.threads).sum(),
        cases_total: total,
        cases_resumed: 0,
        cases_ok: total - failed,
        cases_failed: failed,
        // The longest part: the array's time with every task running at once.
        wall_time_s: manifests.iter().map(|m| m.wall_time_s).fold(0.0, f64::max),
        started_utc: manifests
            .iter()
            .map(|m| m.started_utc.clone())
            .min()
            .unwrap_or_default(),
        finished_utc: Some(utc_now()),
        shard: None,
        shards_merged: Some(parts.len()),
        ..first.clone()
    }
}
