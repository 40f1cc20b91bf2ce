//! The ship motion's input table (`[ship_motion]`: none, constant, harmonic, a measured record
//! or a synthetic sea) and the ship-motion record reader. Checked where it is read (errors name
//! the key and its allowed range, or the record's file and line) and built into
//! `physics::ship_motion::ShipMotion`.

use super::csv::line_error;
use super::{Check, SourceMap};
use crate::error::Result;
use crate::physics::linalg::Vec3;
use crate::physics::ship_motion::{
    quiescent_start, Harmonic, HeadingZero, Record, Scaling, SeaState, ShipMotion, ShipState,
    WaveSpectrum, DOF_NAMES,
};
use serde::Deserialize;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Full-to-model scaling rule of a record or synthetic sea.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScalingRule {
    #[default]
    None,
    Froude,
    Mach,
}

/// One harmonic of a linear DOF (surge, sway, heave).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearHarmonicSpec {
    pub amplitude_m: f64,
    pub frequency_hz: f64,
    #[serde(default)]
    pub phase_deg: f64,
}

/// One harmonic of an angular DOF (roll, pitch, yaw).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AngularHarmonicSpec {
    pub amplitude_deg: f64,
    pub frequency_hz: f64,
    #[serde(default)]
    pub phase_deg: f64,
}

/// Quiescent-window selection (§9.3.2): thresholds are parameters, the thesis gives none.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuiescentSpec {
    /// Length of the window the whole run must fit in, s (model time).
    pub window_s: f64,
    pub max_roll_deg: f64,
    pub max_heave_acc_m_s2: f64,
    /// Latest window start searched, s (model time); default 10 × window.
    pub search_until_s: Option<f64>,
}

fn default_scale() -> f64 {
    1.0
}

/// The `[ship_motion]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShipMotionSpec {
    None,
    Constant {
        #[serde(default)]
        surge_m: f64,
        #[serde(default)]
        sway_m: f64,
        #[serde(default)]
        heave_m: f64,
        #[serde(default)]
        roll_deg: f64,
        #[serde(default)]
        pitch_deg: f64,
        #[serde(default)]
        yaw_deg: f64,
    },
    Harmonic {
        #[serde(default)]
        surge: Vec<LinearHarmonicSpec>,
        #[serde(default)]
        sway: Vec<LinearHarmonicSpec>,
        #[serde(default)]
        heave: Vec<LinearHarmonicSpec>,
        #[serde(default)]
        roll: Vec<AngularHarmonicSpec>,
        #[serde(default)]
        pitch: Vec<AngularHarmonicSpec>,
        #[serde(default)]
        yaw: Vec<AngularHarmonicSpec>,
    },
    Record {
        file: PathBuf,
        #[serde(default)]
        scaling: ScalingRule,
        #[serde(default = "default_scale")]
        scale: f64,
        /// Source time (model scale) at simulation time 0, s.
        #[serde(default)]
        start_s: f64,
        quiescent: Option<QuiescentSpec>,
    },
    Synthetic {
        /// `<Hs>_<heading>_<speed>`, instead of the three keys below.
        name: Option<String>,
        significant_height_m: Option<f64>,
        heading_deg: Option<f64>,
        ship_speed_kn: Option<f64>,
        peak_period_s: Option<f64>,
        #[serde(default)]
        spectrum: WaveSpectrum,
        jonswap_gamma: Option<f64>,
        #[serde(default)]
        heading_zero: HeadingZero,
        components: Option<usize>,
        seed: Option<u64>,
        #[serde(default)]
        scaling: ScalingRule,
        #[serde(default = "default_scale")]
        scale: f64,
        #[serde(default)]
        start_s: f64,
        quiescent: Option<QuiescentSpec>,
    },
}

fn scaling_of(src: &SourceMap, key: &str, rule: ScalingRule, scale: f64) -> Result<Scaling> {
    src.within(&format!("{key}.scale"), scale, 1e-4, 1.0)?;
    if rule == ScalingRule::None && scale != 1.0 {
        return Err(src.error(
            &format!("{key}.scale"),
            "is only used with scaling = \"froude\" or \"mach\"",
        ));
    }
    Ok(match rule {
        ScalingRule::None => Scaling::NONE,
        ScalingRule::Froude => Scaling::froude(scale),
        ScalingRule::Mach => Scaling::mach(scale),
    })
}

fn harmonics(
    src: &SourceMap,
    key: &str,
    terms: impl Iterator<Item = (f64, f64, f64)>,
    to_si: f64,
) -> Result<Vec<Harmonic>> {
    terms
        .enumerate()
        .map(|(i, (amp, f, ph))| {
            src.non_negative(&format!("{key}[{i}].frequency_hz"), f)?;
            if !amp.is_finite() {
                return Err(src.error(&format!("{key}[{i}]"), "amplitude must be finite"));
            }
            src.within(&format!("{key}[{i}].phase_deg"), ph, -360.0, 360.0)?;
            Ok(Harmonic {
                amplitude: amp * to_si,
                omega_rad_s: 2.0 * PI * f,
                phase_rad: ph.to_radians(),
            })
        })
        .collect()
}

impl ShipMotionSpec {
    /// Checks ranges, reads files (paths relative to the case file), and builds the motion.
    /// Errors name `key`.field and the allowed range, or the data file and line.
    pub fn build(&self, src: &SourceMap, key: &str) -> Result<ShipMotion> {
        let k = |f: &str| format!("{key}.{f}");
        let (motion, start, quiescent) = match self {
            ShipMotionSpec::None => return Ok(ShipMotion::still()),
            ShipMotionSpec::Constant {
                surge_m,
                sway_m,
                heave_m,
                roll_deg,
                pitch_deg,
                yaw_deg,
            } => {
                for (name, v, lim) in [
                    ("surge_m", surge_m, 1e3),
                    ("sway_m", sway_m, 1e3),
                    ("heave_m", heave_m, 1e3),
                    ("roll_deg", roll_deg, 90.0),
                    ("pitch_deg", pitch_deg, 90.0),
                    ("yaw_deg", yaw_deg, 360.0),
                ] {
                    src.within(&k(name), *v, -lim, lim)?;
                }
                return Ok(ShipMotion::fixed(ShipState {
                    position_m: Vec3::new(*surge_m, *sway_m, *heave_m),
                    attitude_rad: Vec3::new(
                        roll_deg.to_radians(),
                        pitch_deg.to_radians(),
                        yaw_deg.to_radians(),
                    ),
                    ..Default::default()
                }));
            }
            ShipMotionSpec::Harmonic {
                surge,
                sway,
                heave,
                roll,
                pitch,
                yaw,
            } => {
                let lin = |name: &str, v: &[LinearHarmonicSpec]| {
                    harmonics(
                        src,
                        &k(name),
                        v.iter()
                            .map(|h| (h.amplitude_m, h.frequency_hz, h.phase_deg)),
                        1.0,
                    )
                };
                let ang = |name: &str, v: &[AngularHarmonicSpec]| {
                    harmonics(
                        src,
                        &k(name),
                        v.iter()
                            .map(|h| (h.amplitude_deg, h.frequency_hz, h.phase_deg)),
                        PI / 180.0,
                    )
                };
                return Ok(ShipMotion::harmonic([
                    lin("surge", surge)?,
                    lin("sway", sway)?,
                    lin("heave", heave)?,
                    ang("roll", roll)?,
                    ang("pitch", pitch)?,
                    ang("yaw", yaw)?,
                ]));
            }
            ShipMotionSpec::Record {
                file,
                scaling,
                scale,
                start_s,
                quiescent,
            } => {
                let sc = scaling_of(src, key, *scaling, *scale)?;
                let record = read_record(&src.resolve(file))?;
                (ShipMotion::record(record, sc), *start_s, quiescent)
            }
            ShipMotionSpec::Synthetic {
                name,
                significant_height_m,
                heading_deg,
                ship_speed_kn,
                peak_period_s,
                spectrum,
                jonswap_gamma,
                heading_zero,
                components,
                seed,
                scaling,
                scale,
                start_s,
                quiescent,
            } => {
                let sc = scaling_of(src, key, *scaling, *scale)?;
                let mut sea = match name {
                    Some(n) => {
                        if significant_height_m.is_some()
                            || heading_deg.is_some()
                            || ship_speed_kn.is_some()
                        {
                            return Err(src.error(
                                &k("name"),
                                "give either `name` or significant_height_m/heading_deg/ship_speed_kn, not both",
                            ));
                        }
                        SeaState::from_name(n).ok_or_else(|| {
                            src.error(
                                &k("name"),
                                format!("`{n}` is not `<Hs m>_<heading deg>_<speed kn>` (e.g. 4_030_10)"),
                            )
                        })?
                    }
                    None => {
                        let need = |v: &Option<f64>, f: &str| {
                            v.ok_or_else(|| src.error(&k(f), "missing (or give `name`)"))
                        };
                        SeaState::new(
                            need(significant_height_m, "significant_height_m")?,
                            need(heading_deg, "heading_deg")?,
                            need(ship_speed_kn, "ship_speed_kn")?,
                        )
                    }
                };
                src.within(
                    &k("significant_height_m"),
                    sea.significant_height_m,
                    0.01,
                    20.0,
                )?;
                src.within(&k("heading_deg"), sea.heading_deg, -360.0, 360.0)?;
                src.within(&k("ship_speed_kn"), sea.ship_speed_kn, 0.0, 50.0)?;
                if let Some(tp) = peak_period_s {
                    src.within(&k("peak_period_s"), *tp, 1.0, 30.0)?;
                    sea.peak_period_s = *tp;
                }
                sea.spectrum = *spectrum;
                if let Some(g) = jonswap_gamma {
                    if *spectrum != WaveSpectrum::Jonswap {
                        return Err(src.error(
                            &k("jonswap_gamma"),
                            "is only used with spectrum = \"jonswap\"",
                        ));
                    }
                    src.within(&k("jonswap_gamma"), *g, 1.0, 10.0)?;
                    sea.jonswap_gamma = *g;
                }
                sea.heading_zero = *heading_zero;
                if let Some(c) = components {
                    src.within(&k("components"), *c as f64, 1.0, 10000.0)?;
                    sea.components = *c;
                }
                if let Some(s) = seed {
                    sea.seed = *s;
                }
                (
                    ShipMotion::synthetic(&sea.generate(), sc),
                    *start_s,
                    quiescent,
                )
            }
        };
        src.non_negative(&k("start_s"), start)?;
        let Some(q) = quiescent else {
            return Ok(motion.starting_at(start));
        };
        let qk = |f: &str| format!("{key}.quiescent.{f}");
        src.positive(&qk("window_s"), q.window_s)?;
        src.within(&qk("max_roll_deg"), q.max_roll_deg, 0.0, 90.0)?;
        src.non_negative(&qk("max_heave_acc_m_s2"), q.max_heave_acc_m_s2)?;
        let until = q.search_until_s.unwrap_or(start + 10.0 * q.window_s);
        src.within(&qk("search_until_s"), until, start, f64::MAX)?;
        let step = q.window_s / 200.0;
        let found = quiescent_start(
            &motion,
            start,
            until,
            q.window_s,
            step,
            q.max_roll_deg.to_radians(),
            q.max_heave_acc_m_s2,
        )
        .ok_or_else(|| {
            src.error(
                &format!("{key}.quiescent"),
                format!(
                    "no {} s window with |roll| ≤ {}° and |heave acceleration| ≤ {} m/s² starts in [{start}, {until}] s",
                    q.window_s, q.max_roll_deg, q.max_heave_acc_m_s2
                ),
            )
        })?;
        Ok(motion.starting_at(found))
    }
}

// ------------------------------------------------------------------------------------------
// Ship-motion records

/// Which DOF channel a record header names (`t`/`t_s`, `roll`/`roll_rad`, `roll_rate`/
/// `roll_rate_rad_s`, …): 0 = time, 1..=6 the DOFs, 7..=12 their rates.
fn record_column(name: &str) -> Option<usize> {
    let name = name.trim().to_ascii_lowercase();
    if name == "t" || name == "t_s" || name == "time_s" {
        return Some(0);
    }
    DOF_NAMES.iter().enumerate().find_map(|(k, dof)| {
        let (unit, rate_unit) = if k < 3 {
            ("m", "m_s")
        } else {
            ("rad", "rad_s")
        };
        if name == *dof || name == format!("{dof}_{unit}") {
            Some(1 + k)
        } else if name == format!("{dof}_rate") || name == format!("{dof}_rate_{rate_unit}") {
            Some(7 + k)
        } else {
            None
        }
    })
}

/// Reads a ship-motion record CSV: an optional run of `#` comment lines, a header naming the
/// columns, then one row per sample. Errors (unknown or missing column, ragged row, unparsable or
/// non-finite number, non-increasing time) name the file and line.
pub fn read_record(path: &Path) -> Result<Record> {
    let table = crate::input::csv::read(path, "ship-motion record")?;
    record_from_table(path, &table)
}

/// [`read_record`] on text already in memory (`path` names it in errors).
#[cfg(feature = "internals")]
pub fn parse_record(path: &Path, text: &str) -> Result<Record> {
    let table = crate::input::csv::parse(path, text, "ship-motion record")?;
    record_from_table(path, &table)
}

fn record_from_table(path: &Path, table: &crate::input::csv::NumericCsv) -> Result<Record> {
    let hline = table.header_line;
    let mut columns = Vec::new();
    for name in &table.columns {
        let col = record_column(name).ok_or_else(|| {
            line_error(
                path,
                hline,
                format!(
                    "unknown column `{name}`; expected t_s, {} and optionally their `_rate` columns",
                    DOF_NAMES.join(", ")
                ),
            )
        })?;
        if columns.contains(&col) {
            return Err(line_error(
                path,
                hline,
                format!("column `{name}` given twice"),
            ));
        }
        columns.push(col);
    }
    for required in 0..7 {
        if !columns.contains(&required) {
            let name = if required == 0 {
                "t_s"
            } else {
                DOF_NAMES[required - 1]
            };
            return Err(line_error(path, hline, format!("missing column `{name}`")));
        }
    }
    let rates = columns.iter().filter(|&&c| c >= 7).count();
    if rates != 0 && rates != 6 {
        return Err(line_error(
            path,
            hline,
            format!("give all six rate columns or none (got {rates})"),
        ));
    }
    let mut data: Vec<Vec<f64>> = vec![Vec::new(); 13];
    for row in &table.rows {
        for (&x, &col) in row.values.iter().zip(&columns) {
            data[col].push(x);
        }
        let t = &data[0];
        if t.len() > 1
            && t[t.len() - 1].partial_cmp(&t[t.len() - 2]) != Some(std::cmp::Ordering::Greater)
        {
            return Err(line_error(
                path,
                row.line,
                format!(
                    "time must increase (got {} after {})",
                    t[t.len() - 1],
                    t[t.len() - 2]
                ),
            ));
        }
    }
    if data[0].len() < 2 {
        return Err(line_error(
            path,
            hline,
            "a record needs at least two samples",
        ));
    }
    let time = std::mem::take(&mut data[0]);
    let value: [Vec<f64>; 6] = std::array::from_fn(|k| std::mem::take(&mut data[1 + k]));
    let rate = (rates == 6).then(|| std::array::from_fn(|k| std::mem::take(&mut data[7 + k])));
    Ok(Record::new(time, value, rate))
}
