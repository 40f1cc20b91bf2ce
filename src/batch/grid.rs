//! Expanding a sweep into its cases: the cartesian product of its axes in file order, the last
//! axis varying fastest (docs/sweeps.md).

use crate::error::{Error, Result};
use crate::input::study::DrawKind;
use crate::input::sweep::{case_id, Sweep};
use sha2::{Digest, Sha256};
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

    /// A run of a study at grid point `grid` (a case of [`Sweep::case`]): the decision
    /// variables set to `values` (in `[optimize]`'s order; none without one) and, with
    /// `[monte_carlo]`, the random inputs of sample `sample`, or every draw at `fixed` ∈ [0, 1)
    /// where given (the probes of a range's ends). `row` is its unique index in the study's
    /// evaluations table and `evaluation` the search's count; the id is `c0003-e007-s0012` (the
    /// parts a study has). The axis values gain `evaluation`, `sample`, the variables and the
    /// draws, so that each row says what ran.
    pub fn candidate(
        &self,
        grid: &CaseSpec,
        row: usize,
        evaluation: usize,
        values: &[f64],
        sample: usize,
        fixed: Option<f64>,
    ) -> CaseSpec {
        let mut spec = grid.clone();
        spec.index = row;
        if let Some(optimize) = &self.optimize {
            spec.id.push_str(&format!("-e{evaluation:03}"));
            spec.axis_values
                .push(("evaluation".into(), Value::Integer(evaluation as i64)));
            for (variable, &value) in optimize.variables.iter().zip(values) {
                set_key(&mut spec.table, &variable.key, Value::Float(value));
                spec.axis_values
                    .push((variable.key.clone(), Value::Float(value)));
            }
        }
        if let Some(mc) = &self.monte_carlo {
            spec.id.push_str(&format!("-s{sample:04}"));
            spec.axis_values
                .push(("sample".into(), Value::Integer(sample as i64)));
            for draw in &mc.draws {
                let u = fixed.unwrap_or_else(|| uniform_draw(mc.seed, &grid.id, &draw.key, sample));
                let value = match draw.kind {
                    DrawKind::Seed => Value::Integer((u * 4_294_967_296.0) as i64),
                    DrawKind::Uniform { lower, upper } => Value::Float(lower + u * (upper - lower)),
                };
                set_key(&mut spec.table, &draw.key, value.clone());
                spec.axis_values.push((draw.key.clone(), value));
            }
        }
        spec
    }

    /// Whether the sweep runs a study (`[optimize]`, `[monte_carlo]`) over its grid.
    pub fn has_study(&self) -> bool {
        self.optimize.is_some() || self.monte_carlo.is_some()
    }

    /// The runs that check a grid point before any work: the point itself, or for a study the
    /// variables at their lower bounds with every draw at its lowest value, and at their upper
    /// bounds with every draw at its highest, so that no sample can hold a value no case takes.
    pub fn probes(&self, grid: &CaseSpec) -> Vec<CaseSpec> {
        if !self.has_study() {
            return vec![grid.clone()];
        }
        let (lower, upper): (Vec<f64>, Vec<f64>) = self
            .optimize
            .iter()
            .flat_map(|o| &o.variables)
            .map(|v| (v.lower, v.upper))
            .unzip();
        let highest = 1.0 - f64::EPSILON / 2.0;
        vec![
            self.candidate(grid, grid.index, 0, &lower, 0, Some(0.0)),
            self.candidate(grid, grid.index, 0, &upper, 0, Some(highest)),
        ]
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

/// A number in [0, 1) fixed by the study's seed, the grid point's id, the input's key and the
/// sample: the first 53 bits of their SHA-256. A sample's inputs do not depend on how many
/// samples run, so a longer study extends a shorter one, and every grid point has its own.
pub fn uniform_draw(seed: u64, grid_id: &str, key: &str, sample: usize) -> f64 {
    let digest = Sha256::digest(format!("{seed}/{grid_id}/{key}/{sample}").as_bytes());
    let bits = u64::from_be_bytes(digest[..8].try_into().expect("8 bytes"));
    (bits >> 11) as f64 / (1u64 << 53) as f64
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
