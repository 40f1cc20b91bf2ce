//! Sweep files: a base case and the axes whose cartesian product is the list of cases.
//! The format is documented in `docs/sweeps.md`.
//!
//! Everything that can be wrong with a sweep short of a bad case is found here, at load time, with
//! the sweep file's line and key: the expansion (`batch::grid`) then cannot fail.

use crate::error::{Error, Result};
use crate::input::source::{Check, SourceMap};
use crate::input::study::{self, MonteCarlo, MonteCarloFile, Optimize, OptimizeFile};
use serde::Deserialize;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::{Table, Value};

/// The most cases one sweep may expand to.
pub const MAX_CASES: usize = 1_000_000;

/// Integers above this magnitude would not survive the Float64 column of the cases table.
const MAX_EXACT_INT: i64 = 1 << 53;

/// A loaded and checked sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// `name` from the file, or the file stem.
    pub name: String,
    pub file: PathBuf,
    /// sha256 (hex) of the sweep file's bytes, followed by the base case file's bytes when the
    /// base is external: a resumed run checks it to refuse mixing results of different sweeps.
    pub hash: String,
    /// The base case as written (relative paths untouched).
    pub base: Table,
    /// The folder the base case's relative paths (and path-valued axis values) resolve against:
    /// the external base file's folder, or the sweep file's folder for an inline `[base]`.
    pub base_dir: PathBuf,
    /// In file order; the last axis varies fastest.
    pub axes: Vec<Axis>,
    pub output: SweepOutput,
    /// A search per grid point (`[optimize]`).
    pub optimize: Option<Optimize>,
    /// Samples per grid point (`[monte_carlo]`).
    pub monte_carlo: Option<MonteCarlo>,
}

/// One axis of the product: a single key, or a `[[zip]]` group whose keys vary together.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted paths into the case table.
    pub keys: Vec<String>,
    /// `points[i][k]` is the value of `keys[k]` at the axis's i-th point.
    pub points: Vec<Vec<Value>>,
    /// The line of the axis in the sweep file.
    pub line: Option<usize>,
}

impl Axis {
    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// The sweep file's `[output]` table.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepOutput {
    /// Ids of the cases whose time histories are kept.
    #[serde(default)]
    pub histories: Vec<String>,
    /// Sets `output.strike_threshold_pct_r` in every case (an axis on that key still wins).
    pub strike_threshold_pct_r: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: Option<String>,
    base: Value,
    #[serde(default)]
    axes: Table,
    #[serde(default)]
    zip: Vec<Table>,
    #[serde(default)]
    output: SweepOutput,
    optimize: Option<OptimizeFile>,
    monte_carlo: Option<MonteCarloFile>,
}

impl Sweep {
    /// Reads and checks a sweep file. `allowed_sections` are the top-level keys of a case table;
    /// an axis key must start with one of them.
    pub fn load(path: &Path, allowed_sections: &[&str]) -> Result<Sweep> {
        let (text, bytes) = read_text(path).map_err(|message| Error::Input {
            file: path.to_path_buf(),
            line: None,
            key: String::new(),
            message,
        })?;
        let (raw, map): (SweepFile, SourceMap) = SourceMap::parse(path, &text)?;
        let mut hasher = Sha256::new();
        hasher.update(&bytes);

        let (base, base_dir) = match raw.base {
            Value::String(rel) => {
                let base_path = map.resolve(Path::new(&rel));
                let (base_text, base_bytes) = read_text(&base_path).map_err(|e| {
                    map.error("base", format!("base case `{}`: {e}", base_path.display()))
                })?;
                hasher.update(&base_bytes);
                let (table, _): (Table, _) = SourceMap::parse(&base_path, &base_text)?;
                (table, folder_of(&base_path))
            }
            Value::Table(table) => (table, folder_of(path)),
            other => {
                return Err(map.error(
                    "base",
                    format!(
                        "must be a case file path (a string) or an inline [base] table (got a {})",
                        other.type_str()
                    ),
                ))
            }
        };

        let order = axis_offsets(&text);
        // (file offset, axis, source-map path of each key)
        let mut found: Vec<(usize, Axis, Vec<String>)> = Vec::new();
        for (key, value) in &raw.axes {
            let at = format!("axes.{key}");
            let points = axis_values(&map, &at, value)?
                .into_iter()
                .map(|v| vec![v])
                .collect();
            let axis = Axis {
                keys: vec![key.clone()],
                points,
                line: map.line(&at),
            };
            found.push((order.axis(key), axis, vec![at]));
        }
        for (g, group) in raw.zip.iter().enumerate() {
            let at = format!("zip[{g}]");
            let (axis, paths) = zip_axis(&map, &at, group, order.zips.get(g))?;
            let offset = order.zips.get(g).map_or(usize::MAX, |(o, _)| *o);
            found.push((offset, axis, paths));
        }
        found.sort_by_key(|(offset, _, _)| *offset);
        for (_, axis, paths) in &found {
            check_distinct(&map, axis, &paths[0])?;
        }
        check_keys(&map, &found, &base, allowed_sections)?;
        let axes: Vec<Axis> = found.into_iter().map(|(_, a, _)| a).collect();
        let count = checked_count(&map, &axes)?;

        if let Some(threshold) = raw.output.strike_threshold_pct_r {
            map.positive("output.strike_threshold_pct_r", threshold)?;
        }
        let width = id_width(count);
        for (i, id) in raw.output.histories.iter().enumerate() {
            let known = id
                .strip_prefix('c')
                .filter(|digits| digits.len() == width)
                .and_then(|digits| digits.parse::<usize>().ok())
                .is_some_and(|index| index < count);
            if !known {
                return Err(map.error(
                    &format!("output.histories[{i}]"),
                    format!(
                        "no case `{id}` in this sweep: ids run from {} to {}",
                        case_id(0, width),
                        case_id(count - 1, width)
                    ),
                ));
            }
        }

        // A study's keys (its variables, its random inputs) are set on every grid point's case:
        // settable on the base and on no axis, and each on one study key only.
        let study_keys = std::cell::RefCell::new(Vec::<String>::new());
        let settable = |key: &str, at: &str| -> Result<()> {
            let segments: Vec<&str> = key.split('.').collect();
            if segments.iter().any(|s| s.is_empty()) || !allowed_sections.contains(&segments[0]) {
                return Err(map.error(
                    at,
                    format!(
                        "`{key}` is not a key of a case section: a dotted path starting with one of {}",
                        allowed_sections.join(", ")
                    ),
                ));
            }
            if let Some(axis) = axes.iter().flat_map(|a| &a.keys).find(|k| overlaps(key, k)) {
                return Err(map.error(
                    at,
                    format!("`{axis}` is swept on an axis: a study key may not be swept too"),
                ));
            }
            if let Some(other) = study_keys.borrow().iter().find(|k| overlaps(key, k)) {
                return Err(map.error(at, format!("`{other}` is already a study key")));
            }
            check_settable(&map, at, &segments, &base)?;
            study_keys.borrow_mut().push(key.to_string());
            Ok(())
        };
        let monte_carlo = raw
            .monte_carlo
            .as_ref()
            .map(|mc| study::monte_carlo(&map, mc, &settable))
            .transpose()?;
        let optimize = raw
            .optimize
            .as_ref()
            .map(|opt| study::optimize(&map, opt, monte_carlo.is_some(), &settable))
            .transpose()?;
        let runs = count
            .saturating_mul(optimize.as_ref().map_or(1, |o| o.max_evaluations))
            .saturating_mul(monte_carlo.as_ref().map_or(1, |m| m.samples));
        if runs > study::MAX_RUNS {
            return Err(map.error(
                if optimize.is_some() { "optimize.max_evaluations" } else { "monte_carlo.samples" },
                format!(
                    "the study may take {runs} runs ({count} grid points × evaluations × samples): \
                     at most {} are allowed",
                    study::MAX_RUNS
                ),
            ));
        }
        if (optimize.is_some() || monte_carlo.is_some()) && !raw.output.histories.is_empty() {
            return Err(map.error(
                "output.histories",
                "a sweep with [optimize] or [monte_carlo] keeps no histories: run the case you \
                 want to see as a sweep of its own",
            ));
        }

        if let Some(name) = &raw.name {
            map.plain_name("name", name)?;
        }
        let name = raw.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "sweep".to_string())
        });
        // The rotor files the cases read (the base's and any `rotor` axis's) are part of what a
        // resumed sweep must find unchanged.
        let rotors = base
            .get("rotor")
            .into_iter()
            .chain(axes.iter().flat_map(|a| {
                a.keys
                    .iter()
                    .position(|k| k == "rotor")
                    .into_iter()
                    .flat_map(move |i| a.points.iter().map(move |p| &p[i]))
            }));
        for rotor in rotors.filter_map(Value::as_str) {
            if let Ok(bytes) = std::fs::read(base_dir.join(rotor)) {
                hasher.update(&bytes);
            }
        }
        let hash = hasher
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        Ok(Sweep {
            name,
            file: path.to_path_buf(),
            hash,
            base,
            base_dir,
            axes,
            output: raw.output,
            optimize,
            monte_carlo,
        })
    }

    /// The number of cases: the product of the axis lengths (1 with no axes: the base alone).
    pub fn case_count(&self) -> usize {
        self.axes.iter().map(Axis::len).product()
    }

    /// The digits of the zero-padded index in case ids.
    pub fn id_width(&self) -> usize {
        id_width(self.case_count())
    }
}

/// `c` followed by the index padded to `width` digits.
pub fn case_id(index: usize, width: usize) -> String {
    format!("c{index:0width$}")
}

/// Ids have at least 4 digits, more when the count needs them, so that they sort as text.
pub fn id_width(count: usize) -> usize {
    count.saturating_sub(1).max(1).to_string().len().max(4)
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The file's text and bytes, or why it cannot be read.
fn read_text(path: &Path) -> std::result::Result<(String, Vec<u8>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read file: {e}"))?;
    let text = String::from_utf8(bytes.clone()).map_err(|e| format!("not UTF-8 text: {e}"))?;
    Ok((text, bytes))
}

/// Byte offsets of the axis keys and of the zip groups and their keys, so that axes follow file
/// order (`toml::Table` sorts its keys).
#[derive(Default)]
struct AxisOffsets {
    axes: Vec<(String, usize)>,
    zips: Vec<(usize, Vec<(String, usize)>)>,
}

impl AxisOffsets {
    /// The offset of a key of `[axes]`; a key the span lookup missed goes last, in map order.
    fn axis(&self, key: &str) -> usize {
        offset_of(&self.axes, key)
    }
}

fn offset_of(keys: &[(String, usize)], key: &str) -> usize {
    keys.iter()
        .find(|(k, _)| k == key)
        .map_or(usize::MAX, |(_, o)| *o)
}

fn key_offsets(table: &DeTable<'_>) -> Vec<(String, usize)> {
    table
        .iter()
        .map(|(k, _)| (k.get_ref().to_string(), k.span().start))
        .collect()
}

fn axis_offsets(text: &str) -> AxisOffsets {
    let mut out = AxisOffsets::default();
    let Ok(doc) = DeTable::parse(text) else {
        return out;
    };
    for (key, value) in doc.get_ref().iter() {
        match (key.get_ref().as_ref(), value.get_ref()) {
            ("axes", DeValue::Table(axes)) => out.axes = key_offsets(axes),
            ("zip", DeValue::Array(groups)) => {
                out.zips = groups
                    .iter()
                    .map(|g| {
                        let keys = match g.get_ref() {
                            DeValue::Table(t) => key_offsets(t),
                            _ => Vec::new(),
                        };
                        (g.span().start, keys)
                    })
                    .collect();
            }
            _ => {}
        }
    }
    out
}

/// One `[[zip]]` group: its keys in file order, all with the same number of values. Returns the
/// axis and the source-map path of each key.
fn zip_axis(
    map: &SourceMap,
    at: &str,
    group: &Table,
    offsets: Option<&(usize, Vec<(String, usize)>)>,
) -> Result<(Axis, Vec<String>)> {
    if group.is_empty() {
        return Err(map.error(at, "a zip group needs at least one key"));
    }
    let mut columns: Vec<(usize, String, String, Vec<Value>)> = Vec::new();
    for (key, value) in group {
        let key_at = format!("{at}.{key}");
        let values = axis_values(map, &key_at, value)?;
        let offset = offsets.map_or(usize::MAX, |(_, keys)| offset_of(keys, key));
        columns.push((offset, key.clone(), key_at, values));
    }
    columns.sort_by_key(|(offset, _, _, _)| *offset);
    let (_, first_key, _, first) = &columns[0];
    for (_, _, key_at, values) in &columns[1..] {
        if values.len() != first.len() {
            return Err(map.error(
                key_at,
                format!(
                    "has {} values but `{first_key}` has {}: all keys of a zip group need the \
                     same number of values",
                    values.len(),
                    first.len()
                ),
            ));
        }
    }
    let points = (0..first.len())
        .map(|i| columns.iter().map(|(_, _, _, v)| v[i].clone()).collect())
        .collect();
    let axis = Axis {
        keys: columns.iter().map(|(_, k, _, _)| k.clone()).collect(),
        points,
        line: map.line(at),
    };
    Ok((axis, columns.into_iter().map(|(_, _, p, _)| p).collect()))
}

/// Two equal points of one axis would be two runs of the same case: refused, with the point.
fn check_distinct(map: &SourceMap, axis: &Axis, at: &str) -> Result<()> {
    for (i, point) in axis.points.iter().enumerate() {
        if let Some(j) = axis.points[..i].iter().position(|p| p == point) {
            let shown: Vec<String> = axis
                .keys
                .iter()
                .zip(point)
                .map(|(k, v)| format!("{k} = {v}"))
                .collect();
            return Err(map.error(
                at,
                format!(
                    "values {} and {} are the same ({}): each case of a sweep must differ",
                    j + 1,
                    i + 1,
                    shown.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// The values of one key: a non-empty list, or an inclusive range `{from, to, step}`. Mixed
/// integers and floats become floats, so that a key has one kind of value.
fn axis_values(map: &SourceMap, at: &str, value: &Value) -> Result<Vec<Value>> {
    let values = match value {
        Value::Array(items) => {
            if items.is_empty() {
                return Err(map.error(at, "must hold at least one value"));
            }
            for (i, item) in items.iter().enumerate() {
                check_value(map, &format!("{at}[{i}]"), item, false)?;
            }
            items.clone()
        }
        Value::Table(range) => range_values(map, at, range)?,
        other => {
            return Err(map.error(
                at,
                format!(
                    "must be a list of values or a range {{ from, to, step }} (got a {})",
                    other.type_str()
                ),
            ))
        }
    };
    let kinds: Vec<&str> = values.iter().map(value_kind).collect();
    if kinds.iter().any(|k| *k != kinds[0]) {
        return Err(map.error(
            at,
            format!(
                "all values of one key must be of one kind: number, string, boolean or table \
                 (got {})",
                kinds.join(", ")
            ),
        ));
    }
    if values.iter().any(Value::is_float) {
        return Ok(values
            .into_iter()
            .map(|v| match v {
                Value::Integer(i) => Value::Float(i as f64),
                v => v,
            })
            .collect());
    }
    Ok(values)
}

fn value_kind(value: &Value) -> &'static str {
    match value {
        Value::Integer(_) | Value::Float(_) => "number",
        other => other.type_str(),
    }
}

/// An axis value is a number, string, boolean or table (`nested`: a value inside a table, which
/// may also be a list). Numbers are finite: they go to Parquet and, inside tables, to JSON text.
fn check_value(map: &SourceMap, at: &str, value: &Value, nested: bool) -> Result<()> {
    match value {
        Value::Integer(i) if i.unsigned_abs() > MAX_EXACT_INT as u64 => {
            Err(map.error(at, format!("integers must lie within ±2^53 (got {i})")))
        }
        Value::Float(f) if !f.is_finite() => {
            Err(map.error(at, format!("must be a finite number (got {f})")))
        }
        Value::Datetime(_) => Err(map.error(at, "dates and times cannot be axis values")),
        Value::Array(_) if !nested => Err(map.error(
            at,
            "an axis value is a number, string, boolean or table, not a list",
        )),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| check_value(map, &format!("{at}[{i}]"), v, true)),
        Value::Table(table) => table
            .iter()
            .try_for_each(|(k, v)| check_value(map, &format!("{at}.{k}"), v, true)),
        _ => Ok(()),
    }
}

/// The values of a range: `from + i·step` for `i = 0, 1, ...` while within `to + 1e-9·step`.
fn range_values(map: &SourceMap, at: &str, range: &Table) -> Result<Vec<Value>> {
    let allowed = ["from", "to", "step"];
    if let Some(extra) = range.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(map.error(
            &format!("{at}.{extra}"),
            "a range has exactly the keys from, to and step (a dotted key in [axes] must be \
             quoted: \"environment.wind_kn\" = [...])",
        ));
    }
    let number = |name: &str| -> Result<&Value> {
        match range.get(name) {
            Some(v @ (Value::Integer(_) | Value::Float(_))) => Ok(v),
            Some(v) => Err(map.error(
                &format!("{at}.{name}"),
                format!("must be a number (got a {})", v.type_str()),
            )),
            None => Err(map.error(
                at,
                format!("a range needs `{name}`: write {{ from = A, to = B, step = S }}"),
            )),
        }
    };
    let (from, to, step) = (number("from")?, number("to")?, number("step")?);
    let as_f64 = |v: &Value| match v {
        Value::Integer(i) => *i as f64,
        Value::Float(x) => *x,
        _ => f64::NAN,
    };
    let (f, t, s) = (as_f64(from), as_f64(to), as_f64(step));
    for (name, v) in [("from", from), ("to", to)] {
        check_value(map, &format!("{at}.{name}"), v, false)?;
    }
    map.positive(&format!("{at}.step"), s)?;
    let steps = (t - f) / s + 1e-9;
    if steps < 0.0 {
        return Err(map.error(
            &format!("{at}.to"),
            format!("must be ≥ from = {f} (got {t})"),
        ));
    }
    if steps >= MAX_CASES as f64 {
        return Err(map.error(
            &format!("{at}.step"),
            format!(
                "gives more than {MAX_CASES} values from {f} to {t}: use a step ≥ {}",
                (t - f) / (MAX_CASES as f64 - 1.0)
            ),
        ));
    }
    let n = steps.floor() as usize + 1;
    let values = match (from, step) {
        (Value::Integer(f), Value::Integer(s)) if to.is_integer() => {
            (0..n).map(|i| Value::Integer(f + s * i as i64)).collect()
        }
        _ => (0..n).map(|i| Value::Float(f + s * i as f64)).collect(),
    };
    Ok(values)
}

/// Each key starts with a case section, is swept on one axis only (no key inside another), and
/// can be set on the base: its parent table exists there, or its whole section is absent (an
/// optional section the sweep adds).
fn check_keys(
    map: &SourceMap,
    axes: &[(usize, Axis, Vec<String>)],
    base: &Table,
    allowed_sections: &[&str],
) -> Result<()> {
    let mut seen: Vec<(&str, &str)> = Vec::new();
    for (_, axis, paths) in axes {
        for (key, at) in axis.keys.iter().zip(paths) {
            let segments: Vec<&str> = key.split('.').collect();
            if segments.iter().any(|s| s.is_empty()) {
                return Err(map.error(at, "a key is a dotted path such as \"environment.wind_kn\""));
            }
            if !allowed_sections.contains(&segments[0]) {
                return Err(map.error(
                    at,
                    format!(
                        "`{}` is not a case section: allowed are {}",
                        segments[0],
                        allowed_sections.join(", ")
                    ),
                ));
            }
            if let Some((other, other_at)) = seen.iter().find(|(other, _)| overlaps(key, other)) {
                let where_ = map
                    .line(other_at)
                    .map(|l| format!(" at line {l}"))
                    .unwrap_or_default();
                return Err(map.error(
                    at,
                    format!(
                        "`{other}` is already swept{where_}: a key (or a table and a key inside \
                         it) may vary on one axis only"
                    ),
                ));
            }
            check_settable(map, at, &segments, base)?;
            seen.push((key, at));
        }
    }
    Ok(())
}

fn overlaps(a: &str, b: &str) -> bool {
    let inside = |long: &str, short: &str| {
        long.strip_prefix(short)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with('.'))
    };
    inside(a, b) || inside(b, a)
}

fn check_settable(map: &SourceMap, at: &str, segments: &[&str], base: &Table) -> Result<()> {
    let mut table = base;
    for (depth, segment) in segments[..segments.len() - 1].iter().enumerate() {
        let prefix = segments[..=depth].join(".");
        match table.get(*segment) {
            Some(Value::Table(sub)) => table = sub,
            Some(other) => {
                return Err(map.error(
                    at,
                    format!(
                        "`{prefix}` is a {} in the base case, not a table: sweep `{prefix}` \
                         itself instead",
                        other.type_str()
                    ),
                ))
            }
            None if depth == 0 => return Ok(()),
            None => {
                return Err(map.error(
                    at,
                    format!(
                        "`{prefix}` is not in the base case: an axis sets a key of a table the \
                         base has, or of a whole section the base omits (sweep `{prefix}` with \
                         table values to add it)"
                    ),
                ))
            }
        }
    }
    Ok(())
}

fn checked_count(map: &SourceMap, axes: &[Axis]) -> Result<usize> {
    let mut count: usize = 1;
    for axis in axes {
        count = count.saturating_mul(axis.len());
    }
    if count > MAX_CASES {
        let sizes: Vec<String> = axes.iter().map(|a| a.len().to_string()).collect();
        let at = if map.line("axes").is_some() {
            "axes"
        } else {
            "zip"
        };
        return Err(map.error(
            at,
            format!(
                "the axes give {} cases: at most {MAX_CASES} are allowed",
                sizes.join(" × ")
            ),
        ));
    }
    Ok(count)
}
