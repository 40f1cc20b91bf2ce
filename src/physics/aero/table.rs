//! User airfoil tables: C_l, C_d, C_m over angle of attack and Mach number (read by
//! `input::airfoil::read_airfoil_table`, which gives the file format), interpolated bilinearly.
//! Outside the Mach range the nearest Mach node is used.

use super::airfoil::Coefficients;
use std::path::PathBuf;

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
    /// A table read from `file`: α nodes over the full circle (rad, increasing, the last = the
    /// first + 2π), increasing Mach nodes, and `[cl, cd, cm]` per (Mach, α) with α fastest.
    pub fn new(file: PathBuf, alpha_rad: Vec<f64>, mach: Vec<f64>, values: Vec<[f64; 3]>) -> Self {
        let mut table = AirfoilTable {
            file,
            alpha: alpha_rad,
            mach,
            values,
            derived: Vec::new(),
        };
        table.derived = (0..table.mach.len())
            .map(|i| table.row_properties(i))
            .collect();
        table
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
