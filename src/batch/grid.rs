//! Expanding a sweep into its cases: the cartesian product of its axes in file order, the last
//! axis varying fastest (docs/sweeps.md).

use crate::error::{Error, Result};
use crate::input::sweep::{case_id, Sweep};
use rayon::prelude::*;
use toml::{Table, Value};

/// One case of a sweep: the base case with the axis values of its grid point set.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    /// Position in the product, from 0.
    pub index: usize,
    /// `c` and the zero-padded index (`c0003`): stable for a given sweep file.
    pub id: String,
    /// Every swept key with its value here, in axis order (zip keys in their file order).
    pub axis_values: Vec<(String, Value)>,
    /// The full case table.
    pub table: Table,
}

impl Sweep {
    /// All cases, in index order.
    pub fn cases(&self) -> Vec<CaseSpec> {
        (0..self.case_count()).map(|i| self.case(i)).collect()
    }

    /// The case at `index` (`index < case_count()`): the base, then the sweep's
    /// `output.strike_threshold_pct_r` if it has one, then the axis values.
    pub fn case(&self, index: usize) -> CaseSpec {
        let mut points = vec![0; self.axes.len()];
        let mut rest = index;
        for (point, axis) in points.iter_mut().zip(&self.axes).rev() {
            *point = rest % axis.len();
            rest /= axis.len();
        }
        let mut table = self.base.clone();
        if let Some(threshold) = self.output.strike_threshold_pct_r {
            set_key(
                &mut table,
                "output.strike_threshold_pct_r",
                Value::Float(threshold),
            );
        }
        let mut axis_values = Vec::new();
        for (axis, &point) in self.axes.iter().zip(&points) {
            for (key, value) in axis.keys.iter().zip(&axis.points[point]) {
                set_key(&mut table, key, value.clone());
                axis_values.push((key.clone(), value.clone()));
            }
        }
        CaseSpec {
            index,
            id: case_id(index, self.id_width()),
            axis_values,
            table,
        }
    }

    /// Runs `check` (typically: deserialize and validate the case) on every case before any
    /// work starts. The first failing case, in index order, comes back as an input error of the
    /// sweep file that names the case id and its axis values and keeps `check`'s message; when
    /// that message is about a swept key, it points at that axis's line.
    pub fn validate(&self, check: impl Fn(&CaseSpec) -> Result<()> + Sync) -> Result<()> {
        let failure = (0..self.case_count()).into_par_iter().find_map_first(|i| {
            let case = self.case(i);
            check(&case).err().map(|e| (case, e))
        });
        match failure {
            None => Ok(()),
            Some((case, inner)) => Err(self.case_error(&case, &inner)),
        }
    }

    fn case_error(&self, case: &CaseSpec, inner: &Error) -> Error {
        let values: Vec<String> = case
            .axis_values
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        let swept = match inner {
            Error::Input { key, .. } => self
                .axes
                .iter()
                .find_map(|a| a.keys.iter().find(|k| key_within(key, k)).map(|k| (a, k))),
            _ => None,
        };
        Error::Input {
            file: self.file.clone(),
            line: swept.and_then(|(axis, _)| axis.line),
            key: swept.map(|(_, k)| k.clone()).unwrap_or_default(),
            message: format!("case {} ({}): {inner}", case.id, values.join(", ")),
        }
    }
}

/// Whether the error key `key` (a case-table path) is `swept` or lies inside it.
fn key_within(key: &str, swept: &str) -> bool {
    key.strip_prefix(swept)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
}

/// Sets a dotted key, creating the tables on its way (the loader has checked that they are
/// tables or absent).
fn set_key(table: &mut Table, key: &str, value: Value) {
    let mut segments: Vec<&str> = key.split('.').collect();
    let leaf = segments.pop().unwrap_or(key);
    let mut current = table;
    for segment in segments {
        if !matches!(current.get(segment), Some(Value::Table(_))) {
            current.insert(segment.to_string(), Value::Table(Table::new()));
        }
        current = match current.get_mut(segment) {
            Some(Value::Table(sub)) => sub,
            _ => unreachable!("inserted above"),
        };
    }
    current.insert(leaf.to_string(), value);
}
