//! User airfoil tables: C_l, C_d, C_m over angle of attack and Mach number, read from CSV and
//! interpolated bilinearly.
//!
//! Format (one row per (α, Mach) point, `#` starts a comment line):
//!
//! ```text
//! alpha_deg,mach,cl,cd,cm
//! -180,0.1,0.0,0.02,0.0
//! ...
//! ```
//!
//! Rows come in blocks of one Mach number each, Mach increasing from block to block; within a
//! block α increases strictly and covers the full circle, from −180 to 180 or from 0 to 360. All
//! blocks use the same α values. Outside the Mach range the nearest block is used.

use super::airfoil::Coefficients;
use crate::error::Result;
use std::path::{Path, PathBuf};

const HEADER: [&str; 5] = ["alpha_deg", "mach", "cl", "cd", "cm"];
const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// A parsed airfoil table.
#[derive(Clone, Debug)]
pub struct AirfoilTable {
    /// The file it came from (for reports and messages).
    pub file: PathBuf,
    /// α nodes in radians, strictly increasing, last = first + 2π.
    alpha: Vec<f64>,
    /// Mach nodes, strictly increasing.
    mach: Vec<f64>,
    /// `[cl, cd, cm]` at `mach[i]`, `alpha[j]`: index `i * alpha.len() + j`.
    values: Vec<[f64; 3]>,
    /// Derived constants per Mach node.
    derived: Vec<TableProperties>,
}

/// Constants the unsteady models take from a table, per Mach number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableProperties {
    /// dC_l/dα at α = 0 (central difference over ±2°), 1/rad.
    pub forward_slope_per_rad: f64,
    /// dC_l/dα at α = 180° (central difference over ±2°), 1/rad.
    pub reverse_slope_per_rad: f64,
    /// The angle of the largest C_l in (0°, 30°] (scanned every 0.5°), rad.
    pub stall_angle_rad: f64,
}

impl AirfoilTable {
    /// Reads and checks a CSV table; errors name the file and line.
    pub fn load(path: &Path) -> Result<AirfoilTable> {
        Self::from_csv(path, &crate::spec::csv::read(path, "airfoil table")?)
    }

    /// Parses table text; `path` is used in messages.
    pub fn parse(path: &Path, text: &str) -> Result<AirfoilTable> {
        Self::from_csv(path, &crate::spec::csv::parse(path, text, "airfoil table")?)
    }

    fn from_csv(path: &Path, table: &crate::spec::csv::NumericCsv) -> Result<AirfoilTable> {
        let err = |line: usize, message: String| crate::spec::csv::line_error(path, line, message);
        let header_line = table.header_line;
        if table.columns != HEADER {
            return Err(err(
                header_line,
                format!(
                    "header must be `{}` (got `{}`)",
                    HEADER.join(","),
                    table.columns.join(",")
                ),
            ));
        }

        let mut alpha_deg: Vec<f64> = Vec::new();
        let mut mach: Vec<f64> = Vec::new();
        let mut values: Vec<[f64; 3]> = Vec::new();
        // Position in the current block's α list and the line where the block started.
        let mut in_block = 0usize;
        let mut last_line = header_line;
        for row in &table.rows {
            let line = row.line;
            last_line = line;
            let v: [f64; 5] = row.values[..]
                .try_into()
                .expect("the reader gives one value per header column");
            let [a, m, cl, cd, cm] = v;
            let new_block = mach.last().is_none_or(|&last| m != last);
            if new_block {
                if let Some(&last) = mach.last() {
                    if m < last {
                        return Err(err(
                            line,
                            format!("Mach {m} after {last}: Mach blocks must increase"),
                        ));
                    }
                    if in_block != alpha_deg.len() {
                        return Err(err(
                            line,
                            format!(
                                "the Mach {last} block has {in_block} angles, the first block {}",
                                alpha_deg.len()
                            ),
                        ));
                    }
                }
                mach.push(m);
                in_block = 0;
            }
            if mach.len() == 1 {
                if let Some(&prev) = alpha_deg.last() {
                    if a <= prev {
                        return Err(err(
                            line,
                            format!("alpha_deg {a} after {prev}: α must increase strictly"),
                        ));
                    }
                }
                alpha_deg.push(a);
            } else if alpha_deg.get(in_block) != Some(&a) {
                let expected = alpha_deg
                    .get(in_block)
                    .map_or("no further angle".to_string(), |e| format!("alpha_deg {e}"));
                return Err(err(
                    line,
                    format!("alpha_deg {a}: every Mach block must repeat the first block's angles (expected {expected})"),
                ));
            }
            in_block += 1;
            values.push([cl, cd, cm]);
        }
        if mach.is_empty() {
            return Err(err(last_line, "the table has no data rows".into()));
        }
        if in_block != alpha_deg.len() {
            return Err(err(
                last_line,
                format!(
                    "the last Mach block has {in_block} angles, the first block {}",
                    alpha_deg.len()
                ),
            ));
        }
        let first = alpha_deg[0];
        let span = alpha_deg[alpha_deg.len() - 1] - first;
        let starts_right = (first + 180.0).abs() < 1e-9 || first.abs() < 1e-9;
        if !starts_right || (span - 360.0).abs() > 1e-9 {
            return Err(err(
                last_line,
                format!(
                    "alpha_deg must cover the full circle, −180..180 or 0..360 (got {first}..{})",
                    first + span
                ),
            ));
        }
        let mut table = AirfoilTable {
            file: path.to_path_buf(),
            alpha: alpha_deg.iter().map(|a| a.to_radians()).collect(),
            mach,
            values,
            derived: Vec::new(),
        };
        table.derived = (0..table.mach.len())
            .map(|i| table.row_properties(i))
            .collect();
        Ok(table)
    }

    /// The α nodes, rad: strictly increasing over the full circle, the last = the first + 2π.
    pub fn alpha_nodes_rad(&self) -> &[f64] {
        &self.alpha
    }

    /// The Mach nodes (dimensionless), strictly increasing.
    pub fn mach_nodes(&self) -> &[f64] {
        &self.mach
    }

    /// `[cl, cd, cm]` (dimensionless) at Mach node `i` and α node `j`, at index
    /// `i * alpha_nodes_rad().len() + j` (α fastest).
    pub fn values(&self) -> &[[f64; 3]] {
        &self.values
    }

    /// The constants the unsteady models take from the table, one per Mach node (slopes in
    /// 1/rad, stall angle in rad); [`AirfoilTable::properties`] interpolates them.
    pub fn node_properties(&self) -> &[TableProperties] {
        &self.derived
    }

    /// Bilinear interpolation in α (wrapped into the table's range) and Mach (clamped).
    pub fn coefficients(&self, alpha_rad: f64, mach: f64) -> Coefficients {
        let (im, tm) = bracket(&self.mach, mach);
        let lo = self.at_row(im, alpha_rad);
        if tm == 0.0 {
            return lo;
        }
        let hi = self.at_row(im + 1, alpha_rad);
        Coefficients {
            cl: lo.cl + tm * (hi.cl - lo.cl),
            cd: lo.cd + tm * (hi.cd - lo.cd),
            cm: lo.cm + tm * (hi.cm - lo.cm),
        }
    }

    /// The derived constants at `mach`, linear in Mach between nodes.
    pub fn properties(&self, mach: f64) -> TableProperties {
        let (im, tm) = bracket(&self.mach, mach);
        let lo = self.derived[im];
        if tm == 0.0 {
            return lo;
        }
        let hi = self.derived[im + 1];
        let lerp = |a: f64, b: f64| a + tm * (b - a);
        TableProperties {
            forward_slope_per_rad: lerp(lo.forward_slope_per_rad, hi.forward_slope_per_rad),
            reverse_slope_per_rad: lerp(lo.reverse_slope_per_rad, hi.reverse_slope_per_rad),
            stall_angle_rad: lerp(lo.stall_angle_rad, hi.stall_angle_rad),
        }
    }

    fn at_row(&self, im: usize, alpha_rad: f64) -> Coefficients {
        let a0 = self.alpha[0];
        let a = a0 + (alpha_rad - a0).rem_euclid(TWO_PI);
        let (ia, t) = bracket(&self.alpha, a);
        let row = &self.values[im * self.alpha.len()..(im + 1) * self.alpha.len()];
        let (p, q) = (row[ia], row.get(ia + 1).copied().unwrap_or(row[ia]));
        Coefficients {
            cl: p[0] + t * (q[0] - p[0]),
            cd: p[1] + t * (q[1] - p[1]),
            cm: p[2] + t * (q[2] - p[2]),
        }
    }

    fn row_properties(&self, im: usize) -> TableProperties {
        let d = 2f64.to_radians();
        let cl = |a: f64| self.at_row(im, a).cl;
        let slope_at = |a: f64| (cl(a + d) - cl(a - d)) / (2.0 * d);
        let stall_angle_rad = (1..=60)
            .map(|k| (0.5 * k as f64).to_radians())
            .fold((0.0, f64::NEG_INFINITY), |best, a| {
                let c = cl(a);
                if c > best.1 {
                    (a, c)
                } else {
                    best
                }
            })
            .0;
        TableProperties {
            forward_slope_per_rad: slope_at(0.0),
            reverse_slope_per_rad: slope_at(std::f64::consts::PI),
            stall_angle_rad,
        }
    }
}

/// The interval `[i, i+1]` of sorted `nodes` holding `x` and the fraction within it; outside the
/// range the end node with fraction 0.
#[inline]
fn bracket(nodes: &[f64], x: f64) -> (usize, f64) {
    let n = nodes.len();
    if n < 2 || x <= nodes[0] {
        return (0, 0.0);
    }
    if x >= nodes[n - 1] {
        return (n - 1, 0.0);
    }
    let i = nodes.partition_point(|&v| v <= x) - 1;
    (i, (x - nodes[i]) / (nodes[i + 1] - nodes[i]))
}
