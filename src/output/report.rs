//! The sweep report from an in-memory table of cases: a SHOL polar per manoeuvre × strategy for
//! the maximum downward (with the tunnel-strike threshold) and upward tip deflection, the SHOL
//! curves per manoeuvre (Keller's convention, strategies side by side, the strike ring on the
//! downward one), the strategy comparisons against the baseline strategy, and `summary.md`.

use crate::error::{Error, Result};
use crate::output::atomic::write_atomic;
use crate::output::plots::{
    matched_percent_change, percent_change, shol_curves, shol_polar, strategy_comparison,
    PolarPoint, Threshold,
};
use crate::records::{
    number, CaseMetrics, CaseRow, CaseStatus, MANOEUVRE_COLUMN, STRATEGY_COLUMN,
    THRESHOLD_COLUMN, WIND_COLUMN, WOD_COLUMN,
};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};
use toml::Value;

/// The strategy the comparison is made against.
pub const BASELINE_STRATEGY: &str = "none";

/// One case of the sweep. A case with `failed` set is drawn grey and left out of the numbers.
#[derive(Clone, Debug)]
pub struct ReportRow {
    pub case_id: String,
    pub wind_kn: f64,
    pub wod_deg: f64,
    pub manoeuvre: String,
    pub strategy: String,
    pub metrics: CaseMetrics,
    pub failed: Option<String>,
}

/// Whether an axis is one of the report's own dimensions (wind, WOD, manoeuvre, strategy) or a
/// derived column.
fn is_report_dimension(key: &str) -> bool {
    matches!(
        key,
        WIND_COLUMN
            | WOD_COLUMN
            | MANOEUVRE_COLUMN
            | STRATEGY_COLUMN
            | THRESHOLD_COLUMN
            | "environment.wind_kn"
            | "environment.wod_deg"
            | "manoeuvre.profile"
            | "actuator"
            | "actuation"
    ) || key.starts_with("actuation.")
}

/// A short text for an axis value in a plot group's name.
pub(crate) fn value_label(v: &Value) -> String {
    match v {
        // A path (a rotor file, a record) by its file's stem.
        Value::String(s) if s.contains('/') => Path::new(s)
            .file_stem()
            .map_or(s.clone(), |stem| stem.to_string_lossy().into_owned()),
        Value::String(s) => s.clone(),
        Value::Table(t) => t
            .get("file")
            .and_then(Value::as_str)
            .map(|f| {
                Path::new(f)
                    .file_stem()
                    .map_or(f.to_string(), |s| s.to_string_lossy().into_owned())
            })
            .unwrap_or_else(|| {
                t.iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(",")
            }),
        other => other.to_string(),
    }
}

/// The report's view of the cases table. Axes other than wind, WOD, manoeuvre and strategy
/// (sea record, airwake model, deck roll, Δt …) split the manoeuvre into groups of their own,
/// so each SHOL plot holds one value of each.
pub fn report_rows(rows: &[CaseRow]) -> Vec<ReportRow> {
    let mut report: Vec<ReportRow> = rows
        .iter()
        .map(|r| {
            let get = |name: &str| {
                r.axis_values
                    .iter()
                    .find(|(k, _)| k == name)
                    .map(|(_, v)| v)
            };
            let mut manoeuvre: String = get(MANOEUVRE_COLUMN)
                .and_then(Value::as_str)
                .unwrap_or("unknown")
                .into();
            for (key, value) in &r.axis_values {
                if !is_report_dimension(key) {
                    let short = key.rsplit('.').next().unwrap_or(key);
                    manoeuvre.push_str(&format!(" {short}={}", value_label(value)));
                }
            }
            ReportRow {
                case_id: r.id.clone(),
                wind_kn: get(WIND_COLUMN).and_then(number).unwrap_or(f64::NAN),
                wod_deg: get(WOD_COLUMN).and_then(number).unwrap_or(f64::NAN),
                manoeuvre,
                strategy: get(STRATEGY_COLUMN)
                    .and_then(Value::as_str)
                    .unwrap_or(BASELINE_STRATEGY)
                    .into(),
                metrics: r.metrics,
                failed: match &r.status {
                    CaseStatus::Ok => None,
                    CaseStatus::Failed(reason) => Some(reason.clone()),
                },
            }
        })
        .collect();
    split_label_collisions(rows, &mut report);
    report
}

/// Cases that would share a plot point (same manoeuvre and strategy label, wind and WOD) while
/// differing in some axis the labels do not show (`actuation.on_s`, `actuator` under strategy
/// `none`, …): the differing axes are added to their manoeuvre label, so each SHOL group holds
/// one value of each.
fn split_label_collisions(rows: &[CaseRow], report: &mut [ReportRow]) {
    let point = |r: &ReportRow| {
        (
            r.manoeuvre.clone(),
            r.strategy.clone(),
            r.wind_kn.to_bits(),
            r.wod_deg.to_bits(),
        )
    };
    let mut seen: BTreeMap<(String, String, u64, u64), usize> = BTreeMap::new();
    let mut clashing: BTreeSet<(String, String)> = BTreeSet::new();
    for (i, r) in report.iter().enumerate() {
        if let Some(&j) = seen.get(&point(r)) {
            if rows[i].axis_values != rows[j].axis_values {
                clashing.insert((r.manoeuvre.clone(), r.strategy.clone()));
            }
        } else {
            seen.insert(point(r), i);
        }
    }
    for (manoeuvre, strategy) in clashing {
        let members: Vec<usize> = (0..report.len())
            .filter(|&i| report[i].manoeuvre == manoeuvre && report[i].strategy == strategy)
            .collect();
        let first = &rows[members[0]].axis_values;
        let differing: Vec<&str> = first
            .iter()
            .map(|(k, _)| k.as_str())
            .filter(|k| {
                !matches!(
                    *k,
                    WIND_COLUMN | WOD_COLUMN | "environment.wind_kn" | "environment.wod_deg"
                ) && members.iter().any(|&i| {
                    rows[i].axis_values.iter().find(|(key, _)| key == k)
                        != first.iter().find(|(key, _)| key == k)
                })
            })
            .collect();
        for &i in &members {
            for k in &differing {
                if let Some((_, v)) = rows[i].axis_values.iter().find(|(key, _)| key == k) {
                    let short = k.rsplit('.').next().unwrap_or(k);
                    report[i]
                        .manoeuvre
                        .push_str(&format!(" {short}={}", value_label(v)));
                }
            }
        }
    }
}

/// The report of a sweep's rows in `dir`: the strike threshold is the cases' own (every row
/// carries it), the baseline [`BASELINE_STRATEGY`].
pub fn write_sweep_report(dir: &Path, title: &str, rows: &[CaseRow]) -> Result<ReportSummary> {
    let threshold = rows
        .iter()
        .find_map(|r| {
            r.axis_values
                .iter()
                .find(|(k, _)| k == THRESHOLD_COLUMN)
                .and_then(|(_, v)| number(v))
        })
        .unwrap_or(crate::input::case::DEFAULT_STRIKE_THRESHOLD_PCT_R);
    write_report(
        dir,
        title,
        &report_rows(rows),
        &ReportOptions {
            strike_threshold_pct_r: threshold,
            baseline_strategy: BASELINE_STRATEGY.into(),
        },
    )
}

#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// A case strikes the tunnel when `tip_down_pct_r < -|strike_threshold_pct_r|`.
    pub strike_threshold_pct_r: f64,
    /// The strategy the others are compared against (percent change per grid point).
    pub baseline_strategy: String,
}

/// The files written and the headline numbers.
#[derive(Clone, Debug, Serialize)]
pub struct ReportSummary {
    pub summary_md: PathBuf,
    pub plots: Vec<PathBuf>,
    pub cases_ok: usize,
    pub cases_failed: usize,
    pub strike_threshold_pct_r: f64,
    pub baseline_strategy: String,
    pub groups: Vec<GroupSummary>,
    /// Why a comparison was not drawn (e.g. the baseline is missing for a manoeuvre).
    pub notes: Vec<String>,
}

/// One manoeuvre × strategy.
#[derive(Clone, Debug, Serialize)]
pub struct GroupSummary {
    pub manoeuvre: String,
    pub strategy: String,
    pub cases_ok: usize,
    pub cases_failed: usize,
    /// Most downward `tip_down_pct_r` over the successful cases.
    pub worst_down: Option<WorstCase>,
    /// Most upward `tip_up_pct_r` over the successful cases.
    pub worst_up: Option<WorstCase>,
    pub strike_cases: usize,
    /// Against the baseline strategy of the same manoeuvre; absent for the baseline itself.
    pub vs_baseline: Option<BaselineChange>,
}

#[derive(Clone, Debug, Serialize)]
pub struct WorstCase {
    pub case_id: String,
    pub wind_kn: f64,
    pub wod_deg: f64,
    pub value_pct_r: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct BaselineChange {
    pub tip_down: Option<ChangeStats>,
    pub tip_up: Option<ChangeStats>,
}

/// Percent changes (`plots::percent_change`) over the grid points both strategies completed.
#[derive(Clone, Debug, Serialize)]
pub struct ChangeStats {
    pub matched_points: usize,
    pub mean_pct: f64,
    /// Largest reduction (most negative change).
    pub min_pct: f64,
    /// Largest increase.
    pub max_pct: f64,
    /// Change of the envelope: the worst value over the grid against the baseline's worst.
    pub envelope_pct: f64,
}

/// Which deflection a plot or a number is about.
#[derive(Clone, Copy)]
enum Deflection {
    Down,
    Up,
}

impl Deflection {
    const BOTH: [Deflection; 2] = [Deflection::Down, Deflection::Up];

    fn column(self) -> &'static str {
        match self {
            Deflection::Down => "tip_down_pct_r",
            Deflection::Up => "tip_up_pct_r",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Deflection::Down => "max downward tip deflection [%R]",
            Deflection::Up => "max upward tip deflection [%R]",
        }
    }

    /// The value of a successful case; NaN for a failed one (drawn grey).
    fn value(self, row: &ReportRow) -> f64 {
        if row.failed.is_some() {
            return f64::NAN;
        }
        match self {
            Deflection::Down => row.metrics.tip_down_pct_r,
            Deflection::Up => row.metrics.tip_up_pct_r,
        }
    }

    /// The more severe of two values: lower for downward, higher for upward.
    fn worse(self, a: f64, b: f64) -> bool {
        match self {
            Deflection::Down => a < b,
            Deflection::Up => a > b,
        }
    }

    fn points(self, rows: &[&ReportRow]) -> Vec<PolarPoint> {
        rows.iter()
            .map(|r| PolarPoint {
                wind_kn: r.wind_kn,
                wod_deg: r.wod_deg,
                value: self.value(r),
            })
            .collect()
    }

    fn worst(self, rows: &[&ReportRow]) -> Option<WorstCase> {
        rows.iter()
            .filter(|r| self.value(r).is_finite())
            .reduce(|a, b| {
                if self.worse(self.value(b), self.value(a)) {
                    b
                } else {
                    a
                }
            })
            .map(|r| WorstCase {
                case_id: r.case_id.clone(),
                wind_kn: r.wind_kn,
                wod_deg: r.wod_deg,
                value_pct_r: self.value(r),
            })
    }
}

/// How many distinct (wind, WOD) points `group` covers.
fn grid_points(group: &[&ReportRow]) -> usize {
    let mut points: Vec<(f64, f64)> = group.iter().map(|r| (r.wind_kn, r.wod_deg)).collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    points.dedup_by(|a, b| a.0.total_cmp(&b.0).is_eq() && a.1.total_cmp(&b.1).is_eq());
    points.len()
}

/// Writes the polars and comparisons into `dir/plots/` and the summary into `dir/summary.md`.
pub fn write_report(
    dir: &Path,
    title: &str,
    rows: &[ReportRow],
    options: &ReportOptions,
) -> Result<ReportSummary> {
    let strike = Threshold {
        level: -options.strike_threshold_pct_r.abs(),
        unsafe_below: true,
    };
    let plots_dir = dir.join("plots");
    let mut groups: BTreeMap<(&str, &str), Vec<&ReportRow>> = BTreeMap::new();
    for row in rows {
        groups
            .entry((row.manoeuvre.as_str(), row.strategy.as_str()))
            .or_default()
            .push(row);
    }
    let mut stems = Stems::default();
    let mut plots = Vec::new();
    let mut notes = Vec::new();
    let mut summaries = Vec::new();
    // A polar of one cell says nothing: a group at one wind and WOD (a sweep over collective,
    // hub speed or roll) gets its table row without one.
    let spans = |g: &[&ReportRow]| grid_points(g) > 1;
    let drawn = |span: bool| -> &[Deflection] {
        if span {
            &Deflection::BOTH
        } else {
            &[]
        }
    };
    if groups.values().any(|g| !spans(g)) {
        notes.push(
            "no SHOL plots for the (manoeuvre, strategy) groups of a single (wind, WOD) point"
                .into(),
        );
    }

    for (&(manoeuvre, strategy), group) in &groups {
        for &d in drawn(spans(group)) {
            let stem = stems.claim(&plots_dir, &["shol", manoeuvre, strategy, d.column()])?;
            let threshold = matches!(d, Deflection::Down).then_some(strike);
            let title = format!("{title}: {manoeuvre}, {strategy}");
            plots.extend(shol_polar(
                &stem,
                &title,
                &d.points(group),
                d.label(),
                threshold,
            )?);
        }
        let baseline = groups.get(&(manoeuvre, options.baseline_strategy.as_str()));
        let vs_baseline = match baseline {
            Some(base) if strategy != options.baseline_strategy => Some(BaselineChange {
                tip_down: change_stats(Deflection::Down, base, group),
                tip_up: change_stats(Deflection::Up, base, group),
            }),
            _ => None,
        };
        let ok = group.iter().filter(|r| r.failed.is_none()).count();
        summaries.push(GroupSummary {
            manoeuvre: manoeuvre.to_string(),
            strategy: strategy.to_string(),
            cases_ok: ok,
            cases_failed: group.len() - ok,
            worst_down: Deflection::Down.worst(group),
            worst_up: Deflection::Up.worst(group),
            strike_cases: group
                .iter()
                .filter(|r| strike.is_unsafe(Deflection::Down.value(r)))
                .count(),
            vs_baseline,
        });
    }

    let manoeuvres: BTreeSet<&str> = groups.keys().map(|k| k.0).collect();
    for &manoeuvre in &manoeuvres {
        // The baseline's panel first, then the strategies, side by side as in App. H.
        let mut panels: Vec<(&str, &Vec<&ReportRow>)> = groups
            .iter()
            .filter(|(k, _)| k.0 == manoeuvre)
            .map(|(k, g)| (k.1, g))
            .collect();
        panels.sort_by_key(|(name, _)| *name != options.baseline_strategy);
        for &d in drawn(panels.iter().any(|(_, g)| spans(g))) {
            let stem = stems.claim(&plots_dir, &["shol-curves", manoeuvre, d.column()])?;
            let ring = matches!(d, Deflection::Down).then_some(options.strike_threshold_pct_r);
            plots.extend(shol_curves(
                &stem,
                &format!("{title}: {manoeuvre}, SHOL"),
                &panels
                    .iter()
                    .map(|(name, g)| (name.to_string(), d.points(g)))
                    .collect::<Vec<_>>(),
                d.label(),
                ring,
            )?);
        }
    }
    for manoeuvre in manoeuvres {
        let others: Vec<(&str, &Vec<&ReportRow>)> = groups
            .iter()
            .filter(|(k, _)| k.0 == manoeuvre && k.1 != options.baseline_strategy)
            .map(|(k, g)| (k.1, g))
            .collect();
        let Some(base) = groups.get(&(manoeuvre, options.baseline_strategy.as_str())) else {
            if others.len() > 1 {
                notes.push(format!(
                    "manoeuvre `{manoeuvre}` has no case with the baseline strategy `{}`, so its \
                     strategies are not compared",
                    options.baseline_strategy
                ));
            }
            continue;
        };
        if others.is_empty() {
            continue;
        }
        for &d in drawn(spans(base)) {
            let stem = stems.claim(&plots_dir, &["compare", manoeuvre, d.column()])?;
            let strategies: Vec<(String, Vec<PolarPoint>)> = others
                .iter()
                .map(|(name, g)| (name.to_string(), d.points(g)))
                .collect();
            let title = format!(
                "{title}: {manoeuvre}, change against `{}`",
                options.baseline_strategy
            );
            plots.extend(strategy_comparison(
                &stem,
                &title,
                &d.points(base),
                &strategies,
                d.label(),
            )?);
        }
    }

    let cases_failed = rows.iter().filter(|r| r.failed.is_some()).count();
    let summary = ReportSummary {
        summary_md: dir.join("summary.md"),
        plots,
        cases_ok: rows.len() - cases_failed,
        cases_failed,
        strike_threshold_pct_r: options.strike_threshold_pct_r.abs(),
        baseline_strategy: options.baseline_strategy.clone(),
        groups: summaries,
        notes,
    };
    let markdown = summary.markdown(title, dir, rows);
    write_atomic(&summary.summary_md, markdown.as_bytes())?;
    Ok(summary)
}

fn change_stats(d: Deflection, base: &[&ReportRow], group: &[&ReportRow]) -> Option<ChangeStats> {
    let changes: Vec<f64> = matched_percent_change(&d.points(base), &d.points(group))
        .into_iter()
        .map(|p| p.value)
        .filter(|v| v.is_finite())
        .collect();
    if changes.is_empty() {
        return None;
    }
    let envelope = match (d.worst(base), d.worst(group)) {
        (Some(b), Some(s)) => percent_change(b.value_pct_r, s.value_pct_r),
        _ => f64::NAN,
    };
    Some(ChangeStats {
        matched_points: changes.len(),
        mean_pct: changes.iter().sum::<f64>() / changes.len() as f64,
        min_pct: changes.iter().copied().fold(f64::INFINITY, f64::min),
        max_pct: changes.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        envelope_pct: envelope,
    })
}

/// Plot file stems from names; two names that map to one file are an error, not an overwrite.
#[derive(Default)]
struct Stems(BTreeSet<PathBuf>);

impl Stems {
    fn claim(&mut self, dir: &Path, parts: &[&str]) -> Result<PathBuf> {
        let name: Vec<String> = parts.iter().map(|p| file_safe(p)).collect();
        let stem = dir.join(name.join("_"));
        if !self.0.insert(stem.clone()) {
            return Err(Error::output(
                &stem,
                format!(
                    "two manoeuvre/strategy names map to the same plot file (names: {})",
                    parts.join(", ")
                ),
            ));
        }
        Ok(stem)
    }
}

/// The longest part of a plot's file name: a manoeuvre given as a whole table on a sweep axis
/// names itself by that table, and a file name is limited to 255 bytes.
const MAX_NAME_PART: usize = 60;

/// `name` with every character a file name might not take replaced by `-`; a name longer than
/// [`MAX_NAME_PART`] is cut and ends in the FNV-1a hash of the whole, so that names that differ
/// only past the cut stay apart.
pub(crate) fn file_safe(name: &str) -> String {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    if safe.is_empty() {
        "unnamed".into()
    } else if safe.len() > MAX_NAME_PART {
        let hash = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
        format!("{}-{hash:016x}", &safe[..MAX_NAME_PART - 17])
    } else {
        safe
    }
}


fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.1}")
    } else {
        "–".into()
    }
}

impl ReportSummary {
    fn markdown(&self, title: &str, dir: &Path, rows: &[ReportRow]) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# {title}\n");
        let _ = writeln!(
            md,
            "{} cases: {} ok, {} failed. Tunnel strike: `tip_down_pct_r` < −{} %R. Baseline \
             strategy: `{}`.\n",
            self.cases_ok + self.cases_failed,
            self.cases_ok,
            self.cases_failed,
            self.strike_threshold_pct_r,
            self.baseline_strategy
        );
        let _ = writeln!(md, "## Worst cases\n");
        let _ = writeln!(
            md,
            "| manoeuvre | strategy | ok | failed | worst tip_down_pct_r | wind [kn] | WOD [deg] \
             | case | worst tip_up_pct_r | strike cases |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
        for g in &self.groups {
            let (down, wind, wod, case) = match &g.worst_down {
                Some(w) => (
                    format!("{:.2}", w.value_pct_r),
                    format!("{}", w.wind_kn),
                    format!("{}", w.wod_deg),
                    format!("`{}`", w.case_id),
                ),
                None => ("–".into(), "–".into(), "–".into(), "–".into()),
            };
            let up = g
                .worst_up
                .as_ref()
                .map_or("–".into(), |w| format!("{:.2}", w.value_pct_r));
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {down} | {wind} | {wod} | {case} | {up} | {} |",
                g.manoeuvre, g.strategy, g.cases_ok, g.cases_failed, g.strike_cases
            );
        }
        if self.groups.iter().any(|g| g.vs_baseline.is_some()) {
            let _ = writeln!(
                md,
                "\n## Change against the baseline `{}`\n\nPercent change per grid point, \
                 100 (strategy − baseline) / baseline: negative = smaller deflection. Envelope = \
                 worst over the grid against the baseline's worst.\n",
                self.baseline_strategy
            );
            let _ = writeln!(
                md,
                "| manoeuvre | strategy | deflection | points | mean [%] | min [%] | max [%] \
                 | envelope [%] |"
            );
            let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
            for g in &self.groups {
                let Some(change) = &g.vs_baseline else {
                    continue;
                };
                for (column, stats) in [
                    ("tip_down_pct_r", &change.tip_down),
                    ("tip_up_pct_r", &change.tip_up),
                ] {
                    let cells = stats.as_ref().map_or("0 | – | – | – | –".into(), |s| {
                        format!(
                            "{} | {} | {} | {} | {}",
                            s.matched_points,
                            pct(s.mean_pct),
                            pct(s.min_pct),
                            pct(s.max_pct),
                            pct(s.envelope_pct)
                        )
                    });
                    let _ = writeln!(
                        md,
                        "| {} | {} | {column} | {cells} |",
                        g.manoeuvre, g.strategy
                    );
                }
            }
        }
        for note in &self.notes {
            let _ = writeln!(md, "\nNote: {note}");
        }
        let failed: Vec<&ReportRow> = rows.iter().filter(|r| r.failed.is_some()).collect();
        if !failed.is_empty() {
            let _ = writeln!(md, "\n## Failed cases\n");
            for r in failed {
                let _ = writeln!(
                    md,
                    "- `{}` ({}, {}, {} kn, WOD {}°): {}",
                    r.case_id,
                    r.manoeuvre,
                    r.strategy,
                    r.wind_kn,
                    r.wod_deg,
                    r.failed.as_deref().unwrap_or_default()
                );
            }
        }
        let _ = writeln!(md, "\n## Plots\n");
        for plot in &self.plots {
            let link = plot.strip_prefix(dir).unwrap_or(plot).display().to_string();
            let _ = writeln!(md, "- [{link}]({link})");
        }
        md
    }
}

impl fmt::Display for ReportSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} cases: {} ok, {} failed (strike below −{} %R)",
            self.cases_ok + self.cases_failed,
            self.cases_ok,
            self.cases_failed,
            self.strike_threshold_pct_r
        )?;
        for g in &self.groups {
            write!(f, "  {} / {}:", g.manoeuvre, g.strategy)?;
            match &g.worst_down {
                Some(w) => write!(
                    f,
                    " worst down {:.2} %R at {} kn, WOD {}° (`{}`)",
                    w.value_pct_r, w.wind_kn, w.wod_deg, w.case_id
                )?,
                None => write!(f, " no successful case")?,
            }
            write!(f, ", {} strike cases", g.strike_cases)?;
            if let Some(s) = g.vs_baseline.as_ref().and_then(|c| c.tip_down.as_ref()) {
                write!(
                    f,
                    ", down vs `{}`: mean {} %, max {} %",
                    self.baseline_strategy,
                    pct(s.mean_pct),
                    pct(s.max_pct)
                )?;
            }
            writeln!(f)?;
        }
        for note in &self.notes {
            writeln!(f, "  note: {note}")?;
        }
        writeln!(f, "summary: {}", self.summary_md.display())?;
        write!(f, "plots: {} files in {}", self.plots.len(), {
            self.summary_md
                .parent()
                .map(|d| d.join("plots").display().to_string())
                .unwrap_or_default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_names_make_short_distinct_file_names() {
        assert_eq!(file_safe("engage"), "engage");
        assert_eq!(file_safe("a b/c"), "a-b-c");
        let table = |hold: u32| {
            format!("{{ profile = \"froude-rig\", engage_s = 8.0, hold_speed_rpm = {hold}, hold_s = 30.0 }}")
        };
        let (a, b) = (file_safe(&table(100)), file_safe(&table(200)));
        assert_eq!(a.len(), MAX_NAME_PART);
        assert_ne!(a, b, "names that differ past the cut stay apart");
        assert!(a.starts_with("--profile----froude-rig"), "{a}");
    }
}
