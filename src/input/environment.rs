//! The environment's input tables: the airwake (`[environment]`) with its gridded-airwake files
//! and its turbulence (`[environment.turbulence]`). Each is checked where it is read (errors name
//! the key and its allowed range, or a data file and line) and built into the physics objects
//! of `physics::airwake` and `physics::turbulence`.

use super::{Check, SourceMap};
use crate::error::{Error, Result};
use crate::physics::airwake::{
    AirTranslation, Airwake, AirwakeModel, Crossflow, CrossflowSpec, Grid, GustSign, GustWeight,
    StepShape, Vertical, THESIS_GUST_FACTOR,
};
use crate::physics::ship_motion::KNOT_M_S;
use crate::physics::turbulence::{Turbulence, TurbulenceParams};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Whether grid velocities are in m/s or per unit free-stream speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GridVelocity {
    /// u, v, w divided by the free-stream speed; multiplied by `wind_kn` here.
    #[default]
    Normalized,
    /// u, v, w in m/s; `wind_kn` only sets the turbulence.
    Absolute,
}

/// A `grid` airwake's file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// CSV (`.csv`) or Parquet (`.parquet`) file, relative to the case file. `{wod}` in the name
    /// is replaced by the WOD in three digits (`wake_{wod}.csv` → `wake_270.csv`), so one sweep
    /// over WOD can read one grid per direction.
    pub file: String,
    #[serde(default)]
    pub velocity: GridVelocity,
    /// The hub's position in the grid's coordinates, m (grid axes parallel to S).
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub hub_position_m: [f64; 3],
}

/// An airwake table (`[environment]` in a case file).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirwakeSpec {
    pub model: AirwakeModel,
    pub wind_kn: f64,
    #[serde(default)]
    pub wod_deg: f64,
    /// κ; default 0.25 (the thesis's only value).
    pub gust_factor: Option<f64>,
    #[serde(default)]
    pub ship_speed_kn: f64,
    pub step_shape: Option<StepShape>,
    pub gust_weight: Option<GustWeight>,
    /// `linear` and `ship_linear` only; default the literal Eq. 1.3.
    pub gust_sign: Option<GustSign>,
    pub crossflow: Option<CrossflowSpec>,
    pub grid: Option<GridSpec>,
    pub turbulence: Option<TurbulenceSpec>,
    /// s: the wind comes up from calm over this time (a half-cosine); 0 (the default, the
    /// thesis's start): in full from t = 0.
    #[serde(default)]
    pub wind_onset_s: f64,
    /// Whether the air stays in the ocean frame (default, the thesis) or translates with the
    /// ship's oscillatory motion.
    #[serde(default)]
    pub air_translation: AirTranslation,
}

/// Allowed range of κ. [U] The thesis uses 0.25 only; 0…1 keeps the vertical gust below the
/// free stream.
pub const GUST_FACTOR_RANGE: (f64, f64) = (0.0, 1.0);
/// The longest wind onset, s.
pub const WIND_ONSET_MAX_S: f64 = 1000.0;
/// Allowed wind speeds, kn.
pub const WIND_KN_RANGE: (f64, f64) = (0.0, 200.0);

impl AirwakeSpec {
    /// Checks every key (errors name `key`.field and its allowed range, or a data file and
    /// line), reads grid files, generates turbulence, and builds the airwake for a rotor of
    /// radius `rotor_radius_m`. `key` is the table's path in the file, e.g. `environment`.
    pub fn build(&self, src: &SourceMap, key: &str, rotor_radius_m: f64) -> Result<Airwake> {
        let k = |f: &str| format!("{key}.{f}");
        let m = self.model;
        src.within(
            &k("wind_kn"),
            self.wind_kn,
            WIND_KN_RANGE.0,
            WIND_KN_RANGE.1,
        )?;
        src.within(&k("wod_deg"), self.wod_deg, 0.0, 360.0)?;
        src.within(&k("ship_speed_kn"), self.ship_speed_kn, 0.0, 60.0)?;
        src.within(&k("wind_onset_s"), self.wind_onset_s, 0.0, WIND_ONSET_MAX_S)?;
        if !(rotor_radius_m.is_finite() && rotor_radius_m > 0.0) {
            return Err(src.error(
                key,
                format!("rotor radius must be > 0 (got {rotor_radius_m})"),
            ));
        }
        let only = |present: bool, field: &str, models: &str| -> Result<()> {
            if present {
                Err(src.error(
                    &k(field),
                    format!("is not used by model = \"{}\" (only by {models})", m.name()),
                ))
            } else {
                Ok(())
            }
        };
        // A grid is the air relative to the deck as measured or computed, the ship's speed in
        // it already; Airwake::velocity adds none to it.
        only(
            self.ship_speed_kn != 0.0 && m == AirwakeModel::Grid,
            "ship_speed_kn",
            "horizontal, constant, step, linear, ship_linear, crossflow",
        )?;
        only(
            self.gust_factor.is_some() && !m.uses_gust_factor(),
            "gust_factor",
            "constant, step, linear, ship_linear",
        )?;
        only(
            self.step_shape.is_some() && m != AirwakeModel::Step,
            "step_shape",
            "step",
        )?;
        only(
            self.gust_weight.is_some() && m != AirwakeModel::ShipLinear,
            "gust_weight",
            "ship_linear",
        )?;
        only(
            self.gust_sign.is_some()
                && !matches!(m, AirwakeModel::Linear | AirwakeModel::ShipLinear),
            "gust_sign",
            "linear, ship_linear",
        )?;
        only(
            self.crossflow.is_some() && m != AirwakeModel::Crossflow,
            "crossflow",
            "crossflow",
        )?;
        only(
            self.grid.is_some() && m != AirwakeModel::Grid,
            "grid",
            "grid",
        )?;
        let kappa = self.gust_factor.unwrap_or(THESIS_GUST_FACTOR);
        src.within(
            &k("gust_factor"),
            kappa,
            GUST_FACTOR_RANGE.0,
            GUST_FACTOR_RANGE.1,
        )?;
        let v = self.wind_kn * KNOT_M_S;
        let wod = self.wod_deg.to_radians();
        let mut wake = match m {
            AirwakeModel::Horizontal
            | AirwakeModel::Constant
            | AirwakeModel::Step
            | AirwakeModel::Linear => Airwake::deck(
                m,
                v,
                self.wod_deg,
                kappa,
                rotor_radius_m,
                self.step_shape.unwrap_or_default(),
                self.gust_sign.unwrap_or_default(),
            ),
            AirwakeModel::ShipLinear => Airwake::with_vertical(
                m,
                v,
                wod,
                rotor_radius_m,
                Vertical::ShipLinear {
                    kappa,
                    sign: self.gust_sign.unwrap_or_default(),
                    weight: self.gust_weight.unwrap_or_default(),
                },
            ),
            AirwakeModel::Crossflow => {
                let p = self.crossflow.clone().unwrap_or_default();
                let ck = |f: &str| format!("{key}.crossflow.{f}");
                src.within(&ck("length_scale_m"), p.length_scale_m, 1e-3, 1e3)?;
                src.within(&ck("deck_half_width_m"), p.deck_half_width_m, 0.0, 1e3)?;
                src.within(&ck("hub_height_m"), p.hub_height_m, 0.0, 1e3)?;
                src.within(&ck("hub_offset_m"), p.hub_offset_m, -1e3, 1e3)?;
                src.within(&ck("deck_roll_deg"), p.deck_roll_deg, -30.0, 30.0)?;
                for (f, x) in [
                    ("upwash_level", p.upwash_level),
                    ("upwash_gain_per_deg", p.upwash_gain_per_deg),
                    ("downwash_gain_per_deg", p.downwash_gain_per_deg),
                    ("deficit_level", p.deficit_level),
                    ("deficit_gain_per_deg", p.deficit_gain_per_deg),
                    ("bubble_growth", p.bubble_growth),
                ] {
                    src.within(&ck(f), x, 0.0, 2.0)?;
                }
                for (f, x) in [
                    ("bubble_thickness", p.bubble_thickness),
                    ("upwash_decay", p.upwash_decay),
                    ("upwash_peak_height", p.upwash_peak_height),
                ] {
                    src.within(&ck(f), x, 1e-3, 100.0)?;
                }
                Airwake::with_vertical(
                    m,
                    v,
                    wod,
                    rotor_radius_m,
                    Vertical::Crossflow(Crossflow::new(p)),
                )
            }
            AirwakeModel::Grid => {
                let g = self.grid.as_ref().ok_or_else(|| {
                    src.error(
                        &k("grid"),
                        "model = \"grid\" needs a `grid` table with `file`",
                    )
                })?;
                for (a, x) in g.hub_position_m.iter().enumerate() {
                    src.within(&format!("{key}.grid.hub_position_m[{a}]"), *x, -1e4, 1e4)?;
                }
                let file: PathBuf = src.resolve(Path::new(&grid_file_for(&g.file, self.wod_deg)));
                let scale = match g.velocity {
                    GridVelocity::Normalized => v,
                    GridVelocity::Absolute => 1.0,
                };
                let grid = read_grid(&file, scale, g.hub_position_m)?;
                Airwake::with_vertical(m, v, wod, rotor_radius_m, Vertical::Grid(grid))
            }
        };
        wake = wake
            .with_ship_speed(self.ship_speed_kn * KNOT_M_S)
            .with_onset(self.wind_onset_s)
            .with_air_translation(self.air_translation);
        if let Some(t) = &self.turbulence {
            wake = wake.with_turbulence(t.build(src, &k("turbulence"), v)?);
        }
        Ok(wake)
    }
}

// ------------------------------------------------------------------------------------------
// Gridded airwake files

/// Where a grid point came from, for messages: a CSV line or a Parquet row.
#[derive(Debug, Clone, Copy)]
enum Origin {
    Line(usize),
    Row(usize),
}

fn grid_error(file: &Path, at: Option<Origin>, message: impl std::fmt::Display) -> Error {
    let (line, message) = match at {
        Some(Origin::Line(l)) => (Some(l), message.to_string()),
        Some(Origin::Row(r)) => (None, format!("row {r}: {message}")),
        None => (None, message.to_string()),
    };
    Error::Input {
        file: file.to_path_buf(),
        line,
        key: String::new(),
        message,
    }
}

const GRID_COLUMNS: [&str; 6] = ["x", "y", "z", "u", "v", "w"];

/// Which grid column a header names: `x`/`x_m`, …, `u`/`u_m_s`, ….
fn grid_column(name: &str) -> Option<usize> {
    let name = name.trim().to_ascii_lowercase();
    GRID_COLUMNS.iter().enumerate().find_map(|(c, base)| {
        let unit = if c < 3 { "_m" } else { "_m_s" };
        (name == *base || name == format!("{base}{unit}")).then_some(c)
    })
}

fn read_grid_csv(path: &Path, text: &str) -> Result<Vec<(Origin, [f64; 6])>> {
    let table = crate::input::csv::parse(path, text, "airwake grid")?;
    let at_header = Some(Origin::Line(table.header_line));
    let mut cols = Vec::new();
    for name in &table.columns {
        let c = grid_column(name).ok_or_else(|| {
            grid_error(
                path,
                at_header,
                format!("unknown column `{name}`; expected x, y, z, u, v, w"),
            )
        })?;
        if cols.contains(&c) {
            return Err(grid_error(
                path,
                at_header,
                format!("column `{name}` given twice"),
            ));
        }
        cols.push(c);
    }
    if cols.len() != 6 {
        return Err(grid_error(
            path,
            at_header,
            "the header must name the six columns x, y, z, u, v, w",
        ));
    }
    Ok(table
        .rows
        .iter()
        .map(|r| {
            let mut row = [0.0; 6];
            for (&x, &c) in r.values.iter().zip(&cols) {
                row[c] = x;
            }
            (Origin::Line(r.line), row)
        })
        .collect())
}

fn read_grid_parquet(path: &Path) -> Result<Vec<(Origin, [f64; 6])>> {
    use arrow_array::{Array, Float32Array, Float64Array};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let fail = |m: String| grid_error(path, None, m);
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot open: {e}")))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.build())
        .map_err(|e| fail(format!("not a readable Parquet file: {e}")))?;
    let mut rows = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| fail(format!("cannot read: {e}")))?;
        let base = rows.len();
        let mut cols: Vec<Vec<Option<f64>>> = Vec::with_capacity(6);
        for name in GRID_COLUMNS {
            let arr = ["", "_m", "_m_s"]
                .iter()
                .find_map(|u| batch.column_by_name(&format!("{name}{u}")))
                .ok_or_else(|| {
                    fail(format!(
                        "missing column `{name}`; expected x, y, z, u, v, w"
                    ))
                })?;
            let vals: Vec<Option<f64>> =
                if let Some(a) = arr.as_any().downcast_ref::<Float64Array>() {
                    (0..a.len())
                        .map(|i| a.is_valid(i).then(|| a.value(i)))
                        .collect()
                } else if let Some(a) = arr.as_any().downcast_ref::<Float32Array>() {
                    (0..a.len())
                        .map(|i| a.is_valid(i).then(|| a.value(i) as f64))
                        .collect()
                } else {
                    return Err(fail(format!(
                        "column `{name}` must be Float64 or Float32 (is {})",
                        arr.data_type()
                    )));
                };
            cols.push(vals);
        }
        for r in 0..batch.num_rows() {
            let at = Some(Origin::Row(base + r + 1));
            let mut row = [0.0; 6];
            for (c, (col, slot)) in cols.iter().zip(row.iter_mut()).enumerate() {
                match col[r] {
                    Some(x) if x.is_finite() => *slot = x,
                    other => {
                        return Err(grid_error(
                            path,
                            at,
                            format!(
                                "column `{}`: missing or non-finite value {other:?}",
                                GRID_COLUMNS[c]
                            ),
                        ))
                    }
                }
            }
            rows.push((Origin::Row(base + r + 1), row));
        }
    }
    Ok(rows)
}

/// Reads a gridded airwake (CSV, or Parquet when the name ends in `.parquet`): columns x, y, z
/// (m) and u, v, w (m/s or normalized), one row per grid point in any order, on a regular grid
/// (uniform spacing per axis, every point exactly once). Errors name the file and line (or row).
/// Velocities are multiplied by `scale`; `hub` is the hub position in grid coordinates.
pub fn read_grid(path: &Path, scale: f64, hub: [f64; 3]) -> Result<Grid> {
    let rows = if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
    {
        read_grid_parquet(path)?
    } else {
        read_grid_csv(
            path,
            &crate::input::source::read_input(path, "airwake grid")?,
        )?
    };
    grid_from_rows(path, &rows, scale, hub)
}

fn grid_from_rows(
    path: &Path,
    rows: &[(Origin, [f64; 6])],
    scale: f64,
    hub: [f64; 3],
) -> Result<Grid> {
    if rows.is_empty() {
        return Err(grid_error(path, None, "the airwake grid has no points"));
    }
    let mut origin = [0.0; 3];
    let mut spacing = [1.0; 3];
    let mut count = [1usize; 3];
    for a in 0..3 {
        let mut xs: Vec<f64> = rows.iter().map(|(_, r)| r[a]).collect();
        xs.sort_by(f64::total_cmp);
        let span = xs[xs.len() - 1] - xs[0];
        let tol = 1e-6 * span.max(1e-3);
        xs.dedup_by(|b, a| (*b - *a).abs() <= tol);
        origin[a] = xs[0];
        count[a] = xs.len();
        if xs.len() > 1 {
            spacing[a] = span / (xs.len() - 1) as f64;
            if let Some(w) = xs
                .windows(2)
                .find(|w| ((w[1] - w[0]) - spacing[a]).abs() > 1e-6 * spacing[a].max(1e-3) + tol)
            {
                return Err(grid_error(
                    path,
                    None,
                    format!(
                        "{} coordinates are not uniformly spaced (step {} between {} and {}, expected {})",
                        GRID_COLUMNS[a], w[1] - w[0], w[0], w[1], spacing[a]
                    ),
                ));
            }
        }
    }
    // Every point exactly once: a grid of far more points than rows (a diagonal line of points
    // spans a cube) cannot be complete, and is refused before its arrays are allocated; a
    // nearly complete one is checked point by point below.
    let total = count[0]
        .checked_mul(count[1])
        .and_then(|n| n.checked_mul(count[2]))
        .unwrap_or(usize::MAX);
    if total > rows.len().saturating_mul(2).max(1 << 20) {
        return Err(grid_error(
            path,
            None,
            format!(
                "{} rows for a {} × {} × {} grid ({} points): a regular grid needs every point \
                 exactly once",
                rows.len(),
                count[0],
                count[1],
                count[2],
                if total == usize::MAX {
                    "too many".to_string()
                } else {
                    total.to_string()
                }
            ),
        ));
    }
    let mut values = vec![[f64::NAN; 3]; total];
    let mut seen = vec![false; total];
    for (at, r) in rows {
        let mut id = [0usize; 3];
        for a in 0..3 {
            id[a] = ((r[a] - origin[a]) / spacing[a]).round() as usize;
        }
        let flat = (id[0] * count[1] + id[1]) * count[2] + id[2];
        if seen[flat] {
            return Err(grid_error(
                path,
                Some(*at),
                format!("grid point ({}, {}, {}) given twice", r[0], r[1], r[2]),
            ));
        }
        seen[flat] = true;
        values[flat] = [r[3] * scale, r[4] * scale, r[5] * scale];
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        let (i, j, k) = (
            missing / (count[1] * count[2]),
            (missing / count[2]) % count[1],
            missing % count[2],
        );
        return Err(grid_error(
            path,
            None,
            format!(
                "the grid is {}×{}×{} but point ({}, {}, {}) is missing",
                count[0],
                count[1],
                count[2],
                origin[0] + i as f64 * spacing[0],
                origin[1] + j as f64 * spacing[1],
                origin[2] + k as f64 * spacing[2]
            ),
        ));
    }
    Ok(Grid::new(
        origin,
        spacing.map(|s| 1.0 / s),
        count,
        values,
        hub,
    ))
}

/// The grid file for a WOD: `{wod}` replaced by the WOD in three digits.
pub fn grid_file_for(template: &str, wod_deg: f64) -> String {
    template.replace(
        "{wod}",
        &format!("{:03}", wod_deg.round().rem_euclid(360.0) as i64),
    )
}

// ------------------------------------------------------------------------------------------
// Turbulence

fn default_intensity() -> f64 {
    0.15
}
fn default_length_scale() -> f64 {
    1.0
}
fn default_time_step() -> f64 {
    0.002
}
fn default_duration() -> f64 {
    40.0
}
fn default_true() -> bool {
    true
}

/// An `[environment.turbulence]` table. Placeholder defaults: σ/V∞ = 0.15 in the wake,
/// L of the order of the hangar height (1 m at the IATR's 1/6 scale).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurbulenceSpec {
    pub seed: u64,
    /// σ/V∞ for all three components (used where the per-component keys are absent).
    #[serde(default = "default_intensity")]
    pub intensity: f64,
    pub intensity_u: Option<f64>,
    pub intensity_v: Option<f64>,
    pub intensity_w: Option<f64>,
    #[serde(default = "default_length_scale")]
    pub length_scale_m: f64,
    #[serde(default = "default_time_step")]
    pub time_step_s: f64,
    /// Length of the generated (periodic) record, s.
    #[serde(default = "default_duration")]
    pub duration_s: f64,
    #[serde(default = "default_true")]
    pub normalize_variance: bool,
}

impl TurbulenceSpec {
    /// Checks ranges (errors name `key`.field and the range) and generates the history for a
    /// free stream of `wind_m_s`.
    pub fn build(&self, src: &SourceMap, key: &str, wind_m_s: f64) -> Result<Turbulence> {
        let k = |f: &str| format!("{key}.{f}");
        src.within(&k("intensity"), self.intensity, 0.0, 1.0)?;
        let mut sigma = [0.0; 3];
        for (c, (name, v)) in [
            ("intensity_u", self.intensity_u),
            ("intensity_v", self.intensity_v),
            ("intensity_w", self.intensity_w),
        ]
        .into_iter()
        .enumerate()
        {
            let i = v.unwrap_or(self.intensity);
            src.within(&k(name), i, 0.0, 1.0)?;
            sigma[c] = i * wind_m_s;
        }
        src.within(&k("length_scale_m"), self.length_scale_m, 1e-3, 1e3)?;
        src.within(&k("time_step_s"), self.time_step_s, 1e-5, 0.1)?;
        let samples = (self.duration_s / self.time_step_s).round();
        if !(64.0..=2e7).contains(&samples) {
            return Err(src.error(
                &k("duration_s"),
                format!(
                    "must hold 64 to 2·10⁷ time steps of {} s (got {})",
                    self.time_step_s, self.duration_s
                ),
            ));
        }
        Ok(Turbulence::generate(&TurbulenceParams {
            sigma_m_s: sigma,
            length_scale_m: self.length_scale_m,
            mean_speed_m_s: wind_m_s,
            time_step_s: self.time_step_s,
            samples: samples as usize,
            seed: self.seed,
            normalize_variance: self.normalize_variance,
        }))
    }
}
