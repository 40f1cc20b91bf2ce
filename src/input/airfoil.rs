//! Input of `bladesail airfoil`: a 2-D section in prescribed pitching motion
//! (see `docs/aerodynamics.md`).

use crate::error::Result;
use crate::input::csv::NumericCsv;
use crate::input::{Check, SourceMap};
use crate::physics::aero::{AeroConfig, Airfoil, AirfoilTable, CmReverseFit, FitOptions};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The whole file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirfoilCase {
    pub airfoil: AirfoilSection,
    pub motion: Motion,
    #[serde(default)]
    pub model: AeroConfig,
}

/// The built-in airfoils.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum AirfoilName {
    #[serde(rename = "naca0012")]
    Naca0012,
    #[serde(rename = "naca64a010")]
    Naca64a010,
}

/// `[airfoil]`: a built-in curve (`name`) or a CSV table (`table`, relative to the TOML file).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirfoilSection {
    pub name: Option<AirfoilName>,
    pub table: Option<PathBuf>,
    pub chord_m: f64,
    /// Fit options of the built-in curves ([`FitOptions`]); not allowed with a table.
    pub cd0: Option<f64>,
    pub reverse_lift_end_deg: Option<f64>,
    pub cm_reverse_fit: Option<CmReverseFit>,
}

/// `[motion]`: α(t) = α_mean + α_amp sin ωt about the quarter chord in a steady stream.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    pub mach: f64,
    pub alpha_mean_deg: f64,
    pub alpha_amp_deg: f64,
    /// k = ωc/(2U).
    pub reduced_frequency: f64,
    pub cycles: u32,
    pub steps_per_cycle: u32,
    #[serde(default = "default_speed_of_sound")]
    pub speed_of_sound_m_s: f64,
    #[serde(default = "default_density")]
    pub air_density_kg_m3: f64,
}

fn default_speed_of_sound() -> f64 {
    340.0
}
fn default_density() -> f64 {
    1.225
}

impl AirfoilCase {
    /// Reads, types and checks `path`, and builds its airfoil (loading the table if any).
    pub fn load(path: &Path) -> Result<(AirfoilCase, Airfoil)> {
        let (case, map): (AirfoilCase, _) = SourceMap::load(path)?;
        let airfoil = build_airfoil(&map, "airfoil", &case.airfoil)?;
        let m = &case.motion;
        map.within("motion.mach", m.mach, 1e-3, 0.95)?;
        map.within("motion.alpha_mean_deg", m.alpha_mean_deg, -180.0, 180.0)?;
        map.within("motion.alpha_amp_deg", m.alpha_amp_deg, 0.0, 90.0)?;
        map.within("motion.reduced_frequency", m.reduced_frequency, 1e-4, 10.0)?;
        map.within("motion.cycles", f64::from(m.cycles), 1.0, 1000.0)?;
        map.within(
            "motion.steps_per_cycle",
            f64::from(m.steps_per_cycle),
            8.0,
            1e5,
        )?;
        map.positive("motion.speed_of_sound_m_s", m.speed_of_sound_m_s)?;
        map.positive("motion.air_density_kg_m3", m.air_density_kg_m3)?;
        check_aero_config(&map, "model", &case.model)?;
        Ok((case, airfoil))
    }
}

/// Checks an [`AeroConfig`] read at `prefix` (shared with other inputs that embed one).
pub fn check_aero_config(map: &SourceMap, prefix: &str, config: &AeroConfig) -> Result<()> {
    map.positive(&format!("{prefix}.density_factor"), config.density_factor)?;
    let lb = &config.lb;
    for (key, value) in [
        ("t_p", lb.t_p),
        ("s1", lb.s1),
        ("s2", lb.s2),
        ("alpha2", lb.alpha2),
        ("t_f", lb.t_f),
        ("t_v", lb.t_v),
        ("t_vl", lb.t_vl),
        ("tau_v_rate", lb.tau_v_rate),
        ("m", lb.m),
    ] {
        map.positive(&format!("{prefix}.lb.{key}"), value)?;
    }
    for (key, value) in [("d_alpha1", lb.d_alpha1), ("eta", lb.eta)] {
        map.non_negative(&format!("{prefix}.lb.{key}"), value)?;
    }
    if let Some(cn1) = lb.cn1 {
        map.positive(&format!("{prefix}.lb.cn1"), cn1)?;
    }
    Ok(())
}

/// The airfoil of an `[airfoil]`-like table at `prefix`; a table path is resolved against the
/// input file's folder.
pub fn build_airfoil(map: &SourceMap, prefix: &str, section: &AirfoilSection) -> Result<Airfoil> {
    map.positive(&format!("{prefix}.chord_m"), section.chord_m)?;
    let has_fit_options = section.cd0.is_some()
        || section.reverse_lift_end_deg.is_some()
        || section.cm_reverse_fit.is_some();
    match (&section.name, &section.table) {
        (Some(name), None) => {
            let defaults = FitOptions::default();
            let options = FitOptions {
                cd0: section.cd0.unwrap_or(defaults.cd0),
                reverse_lift_end_deg: section
                    .reverse_lift_end_deg
                    .unwrap_or(defaults.reverse_lift_end_deg),
                cm_reverse_fit: section.cm_reverse_fit.unwrap_or(defaults.cm_reverse_fit),
            };
            map.non_negative(&format!("{prefix}.cd0"), options.cd0)?;
            map.within(
                &format!("{prefix}.reverse_lift_end_deg"),
                options.reverse_lift_end_deg,
                187.0,
                210.0,
            )?;
            Ok(match name {
                AirfoilName::Naca0012 => Airfoil::Naca0012(options),
                AirfoilName::Naca64a010 => Airfoil::Naca64a010(options),
            })
        }
        (None, Some(table)) => {
            if has_fit_options {
                return Err(map.error(
                    &format!("{prefix}.table"),
                    "cd0, reverse_lift_end_deg and cm_reverse_fit apply to the built-in curves only",
                ));
            }
            Ok(Airfoil::Table(Arc::new(read_airfoil_table(
                &map.resolve(table),
            )?)))
        }
        _ => Err(map.error(
            prefix,
            "give exactly one of `name` (\"naca0012\" | \"naca64a010\") and `table` (a CSV path)",
        )),
    }
}

// ------------------------------------------------------------------------------------------
// Airfoil tables
//
// One row per (α, Mach) point, `#` starts a comment line:
//
//     alpha_deg,mach,cl,cd,cm
//     -180,0.1,0.0,0.02,0.0
//     ...
//
// Rows come in blocks of one Mach number each, Mach increasing from block to block; within a
// block α increases strictly and covers the full circle, from −180 to 180 or from 0 to 360. All
// blocks use the same α values.

const HEADER: [&str; 5] = ["alpha_deg", "mach", "cl", "cd", "cm"];

/// Reads and checks an airfoil table (CSV `alpha_deg,mach,cl,cd,cm`, Mach blocks of the same α
/// nodes over the full circle); errors name the file and line.
pub fn read_airfoil_table(path: &Path) -> Result<AirfoilTable> {
    airfoil_table(path, &super::csv::read(path, "airfoil table")?)
}

/// [`read_airfoil_table`] on text already in memory (`path` names it in errors).
pub fn parse_airfoil_table(path: &Path, text: &str) -> Result<AirfoilTable> {
    airfoil_table(path, &super::csv::parse(path, text, "airfoil table")?)
}

fn airfoil_table(path: &Path, table: &NumericCsv) -> Result<AirfoilTable> {
    let err = |line: usize, message: String| super::csv::line_error(path, line, message);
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
    Ok(AirfoilTable::new(
        path.to_path_buf(),
        alpha_deg.iter().map(|a| a.to_radians()).collect(),
        mach,
        values,
    ))
}
