//! Reading TOML input files so that every error can point at the file, line and key.
//!
//! `serde` does the typing (`deny_unknown_fields` everywhere); [`SourceMap`] keeps the spans of
//! the parsed document so that checks made after deserialization (ranges, consistency) can still
//! report the line of the offending key.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};

/// A parsed input file: its path, its text, and the line of every key path in it.
pub struct SourceMap {
    pub file: PathBuf,
    lines: Vec<(String, usize)>,
}

/// The largest magnitude of any number in an input file: far above any physical value in SI
/// units (stiffnesses ~1e10 N, moduli ~1e11 Pa), and low enough that the product of a few stays
/// finite.
pub const MAX_INPUT_MAGNITUDE: f64 = 1e20;

/// The text of the input file at `path`; `what` names it in the error ("cannot read {what}: …").
pub fn read_input(path: &Path, what: &str) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::Input {
        file: path.to_path_buf(),
        line: None,
        key: String::new(),
        message: format!("cannot read {what}: {e}"),
    })
}

impl SourceMap {
    /// Reads and types `path`. Unknown keys, missing keys and wrong types come back as
    /// [`Error::Input`] with the line the TOML parser points at.
    pub fn load<T: DeserializeOwned>(path: &Path) -> Result<(T, SourceMap)> {
        Self::parse(path, &read_input(path, "file")?)
    }

    /// Like [`SourceMap::load`] on text already in memory (`path` is used in messages and to
    /// resolve relative paths inside the file).
    pub fn parse<T: DeserializeOwned>(path: &Path, text: &str) -> Result<(T, SourceMap)> {
        let mut lines = Vec::new();
        // No input takes an infinite or undefined number (TOML's `inf`, `nan`), nor one so
        // large that products of a few inputs overflow (keys with a physical range check it
        // where they are read; this bound is for every other).
        let mut out_of_bounds: Option<(String, usize, String)> = None;
        if let Ok(table) = DeTable::parse(text) {
            walk(text, "", table.get_ref(), &mut |key, line, value| {
                lines.push((key.to_string(), line));
                if let DeValue::Float(f) = value {
                    let written = f.to_string();
                    let message = if written.contains("inf") || written.contains("nan") {
                        Some(not_finite(&written))
                    } else {
                        written
                            .replace('_', "")
                            .parse::<f64>()
                            .ok()
                            .filter(|v| v.abs() > MAX_INPUT_MAGNITUDE)
                            .map(|_| beyond_any_input(&written))
                    };
                    if let (None, Some(message)) = (&out_of_bounds, message) {
                        out_of_bounds = Some((key.to_string(), line, message));
                    }
                }
            });
        }
        if let Some((key, line, message)) = out_of_bounds {
            return Err(Error::Input {
                file: path.to_path_buf(),
                line: Some(line),
                key,
                message,
            });
        }
        let value: T = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| line_of_offset(text, s.start));
            // The deepest key written on the error's line names what was wrong.
            let key = line
                .and_then(|l| {
                    lines
                        .iter()
                        .filter(|(_, at)| *at == l)
                        .max_by_key(|(k, _)| k.len())
                })
                .map_or_else(String::new, |(k, _)| list_key(k).to_string());
            Error::Input {
                file: path.to_path_buf(),
                line,
                key,
                message: e.message().trim().to_string(),
            }
        })?;
        Ok((
            value,
            SourceMap {
                file: path.to_path_buf(),
                lines,
            },
        ))
    }

    /// Types a table already in memory as [`SourceMap::parse`] types a file's text: a sweep's
    /// case, its base file with the axis values set, with no TOML written and read again.
    /// `path` names it in messages and anchors its relative paths. The map has no lines (a
    /// sweep points an error at a swept key to that axis's line in the sweep file).
    pub fn from_table<T: DeserializeOwned>(
        path: &Path,
        table: toml::Table,
    ) -> Result<(T, SourceMap)> {
        let map = SourceMap {
            file: path.to_path_buf(),
            lines: Vec::new(),
        };
        let table = toml::Value::Table(table);
        if let Some((key, message)) = first_out_of_bounds("", &table) {
            return Err(map.error(&key, message));
        }
        let value = T::deserialize(table).map_err(|e| {
            // toml names the key on the message's last line ("… \nin `environment.wind_kn`"),
            // for an unknown field its table only: the field is the message's first name.
            let text = e.to_string();
            let (message, table_key) = match text.trim_end().rsplit_once("\nin `") {
                Some((message, key)) => (message.trim(), key.trim_end_matches('`')),
                None => (text.trim(), ""),
            };
            let unknown = message
                .strip_prefix("unknown field `")
                .and_then(|rest| rest.split_once('`'))
                .map(|(field, _)| field);
            let key = match (unknown, table_key) {
                (Some(field), "") => field.to_string(),
                (Some(field), table) => format!("{table}.{field}"),
                (None, key) => list_key(key).to_string(),
            };
            Error::Input {
                file: path.to_path_buf(),
                line: None,
                key,
                message: message.to_string(),
            }
        })?;
        Ok((value, map))
    }

    /// The 1-based line of a key path such as `segment[1].section.ea_n`, or of its nearest
    /// enclosing table when the key itself is absent.
    pub fn line(&self, key: &str) -> Option<usize> {
        let mut probe = key.to_string();
        loop {
            if let Some((_, l)) = self.lines.iter().find(|(k, _)| *k == probe) {
                return Some(*l);
            }
            match probe.rfind(['.', '[']) {
                Some(cut) => probe.truncate(cut),
                None => return None,
            }
        }
    }

    /// An input error at `key` with the key's line.
    pub fn error(&self, key: &str, message: impl std::fmt::Display) -> Error {
        Error::Input {
            file: self.file.clone(),
            line: self.line(key),
            key: key.to_string(),
            message: message.to_string(),
        }
    }

    /// A path written inside the file, resolved against the file's folder.
    pub fn resolve(&self, relative: &Path) -> PathBuf {
        if relative.is_absolute() {
            relative.to_path_buf()
        } else {
            self.file
                .parent()
                .unwrap_or_else(|| Path::new("."))
                .join(relative)
        }
    }
}

fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

fn not_finite(written: &str) -> String {
    format!("must be a finite number (got {written})")
}

fn beyond_any_input(written: &str) -> String {
    format!(
        "{written} is beyond any input this program takes (|x| ≤ {MAX_INPUT_MAGNITUDE:e} in SI \
         units)"
    )
}

/// The first number under `value` (at key path `path`) that no input takes, with the reason.
fn first_out_of_bounds(path: &str, value: &toml::Value) -> Option<(String, String)> {
    match value {
        // Written as TOML writes it (`nan`, `inf`, `1e21` as `1e21`), like the text path.
        toml::Value::Float(f) if !f.is_finite() => {
            Some((path.to_string(), not_finite(&value.to_string())))
        }
        toml::Value::Float(f) if f.abs() > MAX_INPUT_MAGNITUDE => {
            Some((path.to_string(), beyond_any_input(&value.to_string())))
        }
        toml::Value::Table(t) => t.iter().find_map(|(k, v)| {
            let key = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            first_out_of_bounds(&key, v)
        }),
        toml::Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, v)| first_out_of_bounds(&format!("{path}[{i}]"), v)),
        _ => None,
    }
}

/// Calls `visit(path, line, value)` for every key and list item under `table`, depth first.
fn walk(
    text: &str,
    prefix: &str,
    table: &DeTable<'_>,
    visit: &mut dyn FnMut(&str, usize, &DeValue<'_>),
) {
    for (k, v) in table.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        visit(&path, line_of_offset(text, k.span().start), v.get_ref());
        walk_value(text, &path, v.get_ref(), visit);
    }
}

fn walk_value(
    text: &str,
    path: &str,
    value: &DeValue<'_>,
    visit: &mut dyn FnMut(&str, usize, &DeValue<'_>),
) {
    match value {
        DeValue::Table(t) => walk(text, path, t, visit),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                let p = format!("{path}[{i}]");
                visit(&p, line_of_offset(text, item.span().start), item.get_ref());
                walk_value(text, &p, item.get_ref(), visit);
            }
        }
        _ => {}
    }
}

/// Range checks shared by all input types: each returns the error for `key` if `value` is out of
/// its allowed range.
pub trait Check {
    fn positive(&self, key: &str, value: f64) -> Result<()>;
    fn non_negative(&self, key: &str, value: f64) -> Result<()>;
    fn within(&self, key: &str, value: f64, lo: f64, hi: f64) -> Result<()>;
    /// A name that becomes a folder (`results/<name>`): letters, digits, `-`, `_` and `.`,
    /// not starting with `.`, so it cannot leave `results/`.
    fn plain_name(&self, key: &str, name: &str) -> Result<()>;
}

impl Check for SourceMap {
    fn positive(&self, key: &str, value: f64) -> Result<()> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("must be a finite number > 0 (got {value})")))
        }
    }
    fn non_negative(&self, key: &str, value: f64) -> Result<()> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("must be a finite number ≥ 0 (got {value})")))
        }
    }
    fn plain_name(&self, key: &str, name: &str) -> Result<()> {
        let plain = !name.is_empty()
            && name.len() <= 100
            && !name.starts_with('.')
            && name
                .chars()
                .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.'));
        if plain {
            Ok(())
        } else {
            Err(self.error(
                key,
                format!(
                    "must be a plain name of at most 100 letters, digits, `-`, `_` or `.`, not \
                     starting with `.` (got {name:?}): it names the folder under results/"
                ),
            ))
        }
    }
    fn within(&self, key: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
        if value.is_finite() && value >= lo && value <= hi {
            Ok(())
        } else {
            Err(self.error(key, format!("must lie in [{lo}, {hi}] (got {value})")))
        }
    }
}

/// A key path without the list indices it ends in: `segment[0].curvature_per_m[3]` is
/// `segment[0].curvature_per_m`.
fn list_key(key: &str) -> &str {
    let mut key = key;
    while let Some(open) = key.strip_suffix(']').and_then(|k| k.rfind('[')) {
        if !key[open + 1..key.len() - 1]
            .bytes()
            .all(|b| b.is_ascii_digit())
        {
            break;
        }
        key = &key[..open];
    }
    key
}
