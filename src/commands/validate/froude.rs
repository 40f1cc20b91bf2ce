//! The Froude rotor's built-in sweeps (`sweeps/froude-*.toml`, thesis Chs. 7–8) as `validate`
//! runs them, and the peaks its checks read from their results.

use super::{run_sweep_file, ValidateOptions};
use crate::commands::builtin_input;
use crate::error::{Error, Result};
use crate::output::cases::read_cases;
use crate::output::parquet::read_f64_column;
use crate::records::{CaseStatus, WIND_COLUMN};
use std::path::Path;
use toml::Value;

/// One knot in m/s: the sweeps give the tunnel's nominal speeds in knots.
const M_S_PER_KN: f64 = 1852.0 / 3600.0;

/// An axis of a built-in sweep cut to some of its values (by position) for `--quick`; in a zip
/// group, every key of the group is cut alike.
pub(super) struct Cut {
    pub key: &'static str,
    pub keep: &'static [usize],
}

/// One finished case of a Froude sweep: its settings and its peaks over the metrics window.
#[derive(Clone, Debug)]
pub(super) struct Run {
    pub collective_deg: f64,
    /// The nominal tunnel speed, m/s, to the nearest 0.1 (the sweeps give it in knots).
    pub wind_m_s: f64,
    pub axes: Vec<(String, Value)>,
    pub down: f64,
    /// When the downward peak came, s.
    pub down_time_s: f64,
    pub up: f64,
    /// The elastic part's downward peak over the window, where the sweep keeps the case's
    /// history; NaN otherwise.
    pub elastic_down: f64,
}

impl Run {
    /// An axis value as a number (NaN when absent or not a number).
    pub fn number(&self, key: &str) -> f64 {
        self.axes
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| value_number(v))
            .unwrap_or(f64::NAN)
    }
}

fn value_number(v: &Value) -> Option<f64> {
    match v {
        Value::Integer(i) => Some(*i as f64),
        Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// Runs the built-in sweep `sweeps/<file>` (cut by `cuts` with `--quick`) into
/// `<out>/<stem>/`, resuming what an earlier run of the same grid finished; its finished
/// cases. `window_start_s` is the base case's `output.metrics_from_s`, for the elastic peaks.
pub(super) fn run_sweep(
    options: &ValidateOptions,
    file: &str,
    cuts: &[Cut],
    window_start_s: f64,
) -> Result<Vec<Run>> {
    let source = builtin_input(&options.sweeps_dir, file)?;
    let stem = file.trim_end_matches(".toml");
    let dir = options.out_dir.join(stem);
    std::fs::create_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
    let text = std::fs::read_to_string(&source).map_err(|e| Error::output(&source, e))?;
    let mut sweep: toml::Table = toml::from_str(&text).map_err(|e| Error::Input {
        file: source.clone(),
        line: None,
        key: "validate".into(),
        message: e.to_string(),
    })?;
    let base = sweep
        .get("base")
        .and_then(Value::as_str)
        .ok_or_else(|| Error::Input {
            file: source.clone(),
            line: None,
            key: "base".into(),
            message: "a built-in Froude sweep names its base case".into(),
        })?;
    // The written sweep lies in the output folder: its base is named absolutely.
    let base = builtin_input(&options.sweeps_dir, base)?;
    let base = std::fs::canonicalize(&base).map_err(|e| Error::output(&base, e))?;
    let base_collective_deg = crate::batch::case::Case::load(&base)?
        .rotor
        .hub
        .geometry
        .pitch_rad
        .to_degrees();
    let base_line = format!("base = {}", Value::String(base.display().to_string()));
    let cut = options.quick && !cuts.is_empty();
    let body = if cut {
        // Cut through the table; its keys come out sorted, so the case ids differ from the
        // built-in file's (these sweeps keep no history by id).
        sweep.insert("base".into(), Value::String(base.display().to_string()));
        for c in cuts {
            cut_axis(&mut sweep, c, &source)?;
        }
        toml::to_string(&sweep).map_err(|e| Error::output(&source, e))?
    } else {
        // The file as it is, axes in its order, with the base named absolutely.
        text.lines()
            .map(|l| {
                if l.starts_with("base =") {
                    base_line.as_str()
                } else {
                    l
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let written = dir.join("sweep.toml");
    let header = format!(
        "# Written by `bladesail validate` from sweeps/{file}{}.\n",
        if cut { ", cut for --quick" } else { "" }
    );
    crate::output::atomic::write_atomic(&written, format!("{header}{body}\n").as_bytes())?;
    let outcome = run_sweep_file(&written, &dir.join("results"), options)?;
    let elastic = match &outcome.histories_path {
        Some(histories) => elastic_downward_peaks(histories, window_start_s)?,
        None => Vec::new(),
    };
    Ok(read_cases(&outcome.cases_path)?
        .into_iter()
        .filter(|row| row.status == CaseStatus::Ok)
        .map(|row| {
            let number = |key: &str| {
                row.axis_values
                    .iter()
                    .find(|(k, _)| k == key)
                    .and_then(|(_, v)| value_number(v))
            };
            let wind_kn = number(WIND_COLUMN).unwrap_or(0.0);
            Run {
                collective_deg: number("hub.collective_deg").unwrap_or(base_collective_deg),
                down_time_s: row.metrics.tip_down_time_s,
                wind_m_s: (10.0 * wind_kn * M_S_PER_KN).round() / 10.0,
                down: row.metrics.tip_down_pct_r,
                up: row.metrics.tip_up_pct_r,
                elastic_down: elastic.get(row.index).copied().unwrap_or(f64::NAN),
                axes: row.axis_values,
            }
        })
        .collect())
}

/// Keeps the values `cut.keep` of the axis `cut.key` (in `[axes]` or a `[[zip]]` group).
fn cut_axis(sweep: &mut toml::Table, cut: &Cut, source: &Path) -> Result<()> {
    let error = |message: &str| Error::Input {
        file: source.to_path_buf(),
        line: None,
        key: cut.key.into(),
        message: format!("validate's --quick cut: {message}"),
    };
    let keep = |values: &Value| -> Result<Value> {
        let list = values
            .as_array()
            .ok_or_else(|| error("the axis is not a list"))?;
        cut.keep
            .iter()
            .map(|&i| {
                list.get(i)
                    .cloned()
                    .ok_or_else(|| error(&format!("the axis has no value {i}")))
            })
            .collect::<Result<Vec<_>>>()
            .map(Value::Array)
    };
    if let Some(axes) = sweep.get_mut("axes").and_then(Value::as_table_mut) {
        if let Some(values) = axes.get(cut.key) {
            let kept = keep(values)?;
            axes.insert(cut.key.into(), kept);
            return Ok(());
        }
    }
    if let Some(zips) = sweep.get_mut("zip").and_then(Value::as_array_mut) {
        for group in zips.iter_mut().filter_map(Value::as_table_mut) {
            if group.contains_key(cut.key) {
                for (_, values) in group.iter_mut() {
                    *values = keep(values)?;
                }
                return Ok(());
            }
        }
    }
    Err(error("the sweep has no such axis"))
}

/// The most negative elastic tip height of each case over `t ≥ window_start_s`, by case index
/// (NaN for a case without history), from a sweep's `histories.parquet`.
fn elastic_downward_peaks(path: &Path, window_start_s: f64) -> Result<Vec<f64>> {
    let case = read_f64_column(path, "case_index")?;
    let time = read_f64_column(path, "time_s")?;
    let elastic = read_f64_column(path, "tip_elastic_pct_r")?;
    let cases = case.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
    let mut peaks = vec![f64::NAN; cases];
    for ((&c, &t), &e) in case.iter().zip(&time).zip(&elastic) {
        if t >= window_start_s {
            let peak = &mut peaks[c as usize];
            *peak = if peak.is_nan() { e } else { peak.min(e) };
        }
    }
    Ok(peaks)
}

/// The run with `collective_deg` and `wind_m_s` among `runs` that also pass `also`.
pub(super) fn find(
    runs: &[Run],
    collective_deg: f64,
    wind_m_s: f64,
    also: impl Fn(&Run) -> bool,
) -> Option<&Run> {
    runs.iter().find(|r| {
        (r.collective_deg - collective_deg).abs() < 1e-9
            && (r.wind_m_s - wind_m_s).abs() < 1e-6
            && also(r)
    })
}

/// The distinct values of `f` over `runs`, ascending.
pub(super) fn distinct(runs: &[Run], f: impl Fn(&Run) -> f64) -> Vec<f64> {
    let mut values: Vec<f64> = runs.iter().map(f).filter(|v| v.is_finite()).collect();
    values.sort_by(f64::total_cmp);
    values.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    values
}

/// Strictly increasing.
pub(super) fn increasing(values: &[f64]) -> bool {
    values.windows(2).all(|w| w[1] > w[0])
}

/// `values` as `a/b/c` to one decimal.
pub(super) fn slashed(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:.1}"))
        .collect::<Vec<_>>()
        .join("/")
}

/// The base case's metrics window, from the case file the sweep names.
pub(super) fn window_start_s(options: &ValidateOptions, case: &str) -> Result<f64> {
    let path = builtin_input(&options.sweeps_dir, case)?;
    Ok(crate::batch::case::Case::load(&path)?.metrics_from_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep() -> toml::Table {
        toml::from_str(
            "[axes]\n\"environment.wind_kn\" = [4, 6, 8]\n\
             [[zip]]\n\"hub.collective_deg\" = [0, 4, 8]\n\"numerics.t_end_s\" = [10, 12, 16]\n",
        )
        .unwrap()
    }

    #[test]
    fn a_cut_keeps_the_values_it_names_and_cuts_a_zip_group_alike() {
        let mut s = sweep();
        let source = Path::new("s.toml");
        cut_axis(
            &mut s,
            &Cut {
                key: "environment.wind_kn",
                keep: &[0, 2],
            },
            source,
        )
        .unwrap();
        cut_axis(
            &mut s,
            &Cut {
                key: "hub.collective_deg",
                keep: &[2],
            },
            source,
        )
        .unwrap();
        assert_eq!(s["axes"]["environment.wind_kn"].to_string(), "[4, 8]");
        let group = &s["zip"][0];
        assert_eq!(group["hub.collective_deg"].to_string(), "[8]");
        assert_eq!(group["numerics.t_end_s"].to_string(), "[16]");
    }

    #[test]
    fn a_cut_past_the_axis_or_of_no_axis_is_an_error() {
        let source = Path::new("s.toml");
        for (key, keep, needle) in [
            ("environment.wind_kn", &[3usize][..], "no value 3"),
            ("ship_motion", &[0usize][..], "no such axis"),
        ] {
            let err = cut_axis(&mut sweep(), &Cut { key, keep }, source)
                .unwrap_err()
                .to_string();
            assert!(err.contains(needle), "{err}");
        }
    }
}
