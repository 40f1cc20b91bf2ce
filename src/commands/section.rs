//! `bladesail section FILE.toml [--json]`: the stiffness, actuation and mass constants of a
//! thin-walled active cross-section (thesis Ch. 2).

use crate::error::Result;
use crate::input::section::analyze_file;
use crate::section::SectionProperties;
use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// The analysed section and the file it came from.
#[derive(Serialize)]
pub struct SectionReport {
    pub file: PathBuf,
    #[serde(flatten)]
    pub properties: SectionProperties,
}

pub fn run(file: &Path) -> Result<SectionReport> {
    Ok(SectionReport {
        file: file.to_path_buf(),
        properties: analyze_file(file)?,
    })
}

const STRAINS: [&str; 4] = ["γ11", "κ1", "κ2", "κ3"];
const LOADS: [&str; 4] = ["F1 [N]", "M1 [N·m]", "M2 [N·m]", "M3 [N·m]"];

impl fmt::Display for SectionReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.properties;
        writeln!(f, "section: {}", self.file.display())?;
        if !p.title.is_empty() {
            writeln!(f, "  {}", p.title)?;
        }
        write!(f, "  {} section", p.kind)?;
        for c in &p.cells {
            write!(
                f,
                "; cell `{}` encloses {:.6e} m²",
                c.name, c.enclosed_area_m2
            )?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "\nstiffness on [γ11, κ1 (twist), κ2 (flap), κ3 (lag)]  (N, N·m, N·m²)"
        )?;
        write!(f, "{:>8}", "")?;
        for s in STRAINS {
            write!(f, "{s:>14}")?;
        }
        writeln!(f)?;
        for (row, name) in p.stiffness_4x4.iter().zip(STRAINS) {
            write!(f, "{name:>8}")?;
            for v in row {
                write!(f, "{v:>14.5e}")?;
            }
            writeln!(f)?;
        }
        writeln!(
            f,
            "\nactuation F_a (section law F = S·ε − F_a), reference voltage {} V",
            p.reference_voltage_v
        )?;
        writeln!(f, "{:>10}{:>16}{:>16}", "", "applied", "per volt")?;
        for ((load, applied), per_volt) in LOADS.iter().zip(p.actuation).zip(p.actuation_per_volt) {
            writeln!(f, "{load:>10}{applied:>16.6e}{per_volt:>16.6e}")?;
        }
        for (g, v) in &p.applied_voltage_v {
            writeln!(f, "  group `{g}` at {v} V")?;
        }
        if let Some(w) = &p.warping {
            writeln!(
                f,
                "\nVlasov warping (pole at the reference point): S55 = {:.5e} N·m⁴, S45 = {:.5e} N·m³, \
                 S35 = {:.5e} N·m³, bimoment M5 = {:.5e} N·m²",
                w.stiffness_5x5[4][4], w.stiffness_5x5[3][4], w.stiffness_5x5[2][4], w.actuation_5[4]
            )?;
        }
        writeln!(
            f,
            "\ntension centre (x2, x3) = ({:.6e}, {:.6e}) m",
            p.tension_centre_m[0], p.tension_centre_m[1]
        )?;
        writeln!(f, "mass per length = {:.6e} kg/m", p.mass_per_length_kg_m)?;
        writeln!(
            f,
            "mass centre (x2, x3) = ({:.6e}, {:.6e}) m",
            p.cg_offset_m[0], p.cg_offset_m[1]
        )?;
        writeln!(
            f,
            "inertia about the reference: I_flap = {:.6e}, I_lag = {:.6e}, I_cross = {:.6e} kg·m",
            p.i_flap_kg_m, p.i_lag_kg_m, p.i_cross_kg_m
        )?;
        write!(
            f,
            "inertia about the mass centre: I_flap = {:.6e}, I_lag = {:.6e} kg·m",
            p.i_flap_cg_kg_m, p.i_lag_cg_kg_m
        )
    }
}
