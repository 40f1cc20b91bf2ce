//! Thin-walled active cross-section analysis (thesis Ch. 2; docs/section.md): the classical
//! 4×4 stiffness and the 4×1 piezoelectric actuation vector of a composite blade section with
//! embedded AFC/MFC plies, closed (single or multi-cell) or open, plus its mass properties.
//!
//! Conventions (those of the beam, docs/beam.md): strains `[γ11, κ1, κ2, κ3]` (extension,
//! twist, bending about x2 = flap, bending about x3 = lead-lag), so that the axial strain is
//! `γ11 + x3 κ2 − x2 κ3`; x2 points chordwise toward the leading edge, x3 up (flap). The section
//! law is `F = S·ε − F_a`: `F_a` is the load the section carries at zero strain with a sign such
//! that the free actuation strain is `S⁻¹·F_a`.
//!
//! Entry points: [`analyze_file`] for a TOML section file (reference: `docs/section.md`) and
//! [`analyze`] for a section built in code.

pub mod contour;
pub mod laminate;
pub mod solve;
pub mod topology;

use contour::{gauss_legendre, Piece, Station};
use laminate::WallMatrices;
use serde::Serialize;
use std::collections::BTreeMap;

/// A wall: one laminate along a mid-line made of pieces that join end to end.
#[derive(Clone, Debug)]
pub struct Wall {
    pub name: String,
    pub pieces: Vec<Piece>,
    pub matrices: WallMatrices,
}

/// A closed cell: its walls with incidences σ (+1 when a wall's direction runs counter-clockwise
/// around the cell) and the area the loop encloses.
#[derive(Clone, Debug)]
pub struct Cell {
    pub name: String,
    pub walls: Vec<(usize, f64)>,
    pub area_m2: f64,
}

/// Closed sections carry cells; open sections carry the sectorial coordinate at each wall start.
#[derive(Clone, Debug)]
pub enum Topology {
    Closed(Vec<Cell>),
    Open { omega_at_start_m2: Vec<f64> },
}

/// Plies that share one applied voltage.
#[derive(Clone, Debug)]
pub struct VoltageGroup {
    pub name: String,
    pub voltage_v: f64,
}

#[derive(Clone, Debug)]
pub struct Options {
    /// Gauss points per piece of a wall.
    pub gauss_points: usize,
    /// Open sections: keep each wall's own plate bending (the strip variant, Eq. 2.89). The
    /// thesis uses it only for a single flat strip; default off.
    pub open_wall_bending: bool,
}

/// A validated section, ready to integrate.
#[derive(Clone, Debug)]
pub struct Section {
    pub title: String,
    pub walls: Vec<Wall>,
    pub topology: Topology,
    pub groups: Vec<VoltageGroup>,
    /// The drive voltage that `actuation_per_volt` is per volt of.
    pub reference_voltage_v: f64,
    pub options: Options,
}

impl Section {
    /// Calls `f(wall, station, ds, ω)` at every Gauss point; ω is the sectorial coordinate
    /// (meaningful for open sections only).
    pub fn for_each_station(&self, mut f: impl FnMut(usize, &Station, f64, f64)) {
        let rule = gauss_legendre(self.options.gauss_points);
        for (iw, wall) in self.walls.iter().enumerate() {
            let mut omega0 = match &self.topology {
                Topology::Open { omega_at_start_m2 } => omega_at_start_m2[iw],
                Topology::Closed(_) => 0.0,
            };
            for piece in &wall.pieces {
                let len = piece.length();
                for &(u, w) in &rule {
                    f(iw, &piece.at(u), w * len, omega0 + piece.swept(u));
                }
                omega0 += piece.swept(1.0);
            }
        }
    }
}

/// The Vlasov refinement of an open section (Eqs. 2.92–2.97) on `[γ11, κ1, κ2, κ3, θ″]`.
#[derive(Clone, Debug, Serialize)]
pub struct Warping {
    /// 5×5 stiffness; S55 is the warping rigidity [N·m⁴].
    pub stiffness_5x5: [[f64; 5]; 5],
    /// Actuation with the active bimoment M5 [N·m²] last, per volt of the reference voltage.
    pub actuation_5_per_volt: [f64; 5],
    pub actuation_5: [f64; 5],
}

/// One cell's enclosed area.
#[derive(Clone, Debug, Serialize)]
pub struct CellArea {
    pub name: String,
    pub enclosed_area_m2: f64,
}

/// What the analysis gives: the beam's section constants about the reference point.
#[derive(Clone, Debug, Serialize)]
pub struct SectionProperties {
    pub title: String,
    /// "closed" or "open".
    pub kind: &'static str,
    pub cells: Vec<CellArea>,
    /// Classical stiffness on `[γ11, κ1, κ2, κ3]` (N, N·m, N·m²).
    pub stiffness_4x4: [[f64; 4]; 4],
    /// `F_a` per volt of `reference_voltage_v` (N/V, N·m/V), with every group scaled alike.
    pub actuation_per_volt: [f64; 4],
    /// `F_a` at the applied voltages `[F1 N, M1 N·m, M2 N·m, M3 N·m]`.
    pub actuation: [f64; 4],
    pub reference_voltage_v: f64,
    /// `F_a` for one volt on each group alone.
    pub actuation_per_volt_by_group: BTreeMap<String, [f64; 4]>,
    pub applied_voltage_v: BTreeMap<String, f64>,
    pub mass_per_length_kg_m: f64,
    /// Mass centre `(x2, x3)`; zero when no material has a density.
    pub cg_offset_m: [f64; 2],
    /// `⟨ρ x3²⟩` about the reference point (flap).
    pub i_flap_kg_m: f64,
    /// `⟨ρ x2²⟩` about the reference point (lead-lag).
    pub i_lag_kg_m: f64,
    /// `⟨ρ x2 x3⟩` about the reference point.
    pub i_cross_kg_m: f64,
    /// The same second moments about the mass centre.
    pub i_flap_cg_kg_m: f64,
    pub i_lag_cg_kg_m: f64,
    /// Tension centre `(−S14/S11, S13/S11)`.
    pub tension_centre_m: [f64; 2],
    /// Open sections only.
    pub warping: Option<Warping>,
}

/// Analyses a validated section.
pub fn analyze(section: &Section) -> std::result::Result<SectionProperties, solve::SolveError> {
    let sol = solve::solve(section)?;
    let s = sol.stiffness;
    let v_ref = section.reference_voltage_v;
    let applied: solve::Vector5 = section
        .groups
        .iter()
        .zip(&sol.actuation_per_volt)
        .map(|(g, f)| f * g.voltage_v)
        .fold(solve::Vector5::zeros(), |a, b| a + b);
    let per_volt = if v_ref != 0.0 {
        applied / v_ref
    } else {
        applied * 0.0
    };
    let four = |v: &solve::Vector5| [v[0], v[1], v[2], v[3]];
    let mass = mass_properties(section);
    let (kind, cells) = match &section.topology {
        Topology::Closed(cells) => (
            "closed",
            cells
                .iter()
                .map(|c| CellArea {
                    name: c.name.clone(),
                    enclosed_area_m2: c.area_m2,
                })
                .collect(),
        ),
        Topology::Open { .. } => ("open", Vec::new()),
    };
    let warping = matches!(section.topology, Topology::Open { .. }).then(|| Warping {
        stiffness_5x5: std::array::from_fn(|r| std::array::from_fn(|c| s[(r, c)])),
        actuation_5_per_volt: per_volt.into(),
        actuation_5: applied.into(),
    });
    Ok(SectionProperties {
        title: section.title.clone(),
        kind,
        cells,
        stiffness_4x4: std::array::from_fn(|r| std::array::from_fn(|c| s[(r, c)])),
        actuation_per_volt: four(&per_volt),
        actuation: four(&applied),
        reference_voltage_v: v_ref,
        actuation_per_volt_by_group: section
            .groups
            .iter()
            .zip(&sol.actuation_per_volt)
            .map(|(g, f)| (g.name.clone(), four(f)))
            .collect(),
        applied_voltage_v: section
            .groups
            .iter()
            .map(|g| (g.name.clone(), g.voltage_v))
            .collect(),
        mass_per_length_kg_m: mass.mass,
        cg_offset_m: mass.centre,
        i_flap_kg_m: mass.i33,
        i_lag_kg_m: mass.i22,
        i_cross_kg_m: mass.i23,
        i_flap_cg_kg_m: mass.i33 - mass.mass * mass.centre[1].powi(2),
        i_lag_cg_kg_m: mass.i22 - mass.mass * mass.centre[0].powi(2),
        tension_centre_m: [-s[(0, 3)] / s[(0, 0)], s[(0, 2)] / s[(0, 0)]],
        warping,
    })
}

struct Mass {
    mass: f64,
    centre: [f64; 2],
    /// ⟨ρ x2²⟩, ⟨ρ x3²⟩, ⟨ρ x2 x3⟩ about the reference point.
    i22: f64,
    i33: f64,
    i23: f64,
}

/// Mass per length and its moments (Eqs. 9.4–9.6), with each wall's density spread
/// through its thickness along n (point x + ζ n).
fn mass_properties(section: &Section) -> Mass {
    let (mut m, mut m2, mut m3, mut i22, mut i33, mut i23) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    section.for_each_station(|iw, st, ds, _| {
        let [mu0, mu1, mu2] = section.walls[iw].matrices.density_moments;
        let (x, n) = (st.x, st.normal);
        m += mu0 * ds;
        m2 += (mu0 * x[0] + mu1 * n[0]) * ds;
        m3 += (mu0 * x[1] + mu1 * n[1]) * ds;
        i22 += (mu0 * x[0] * x[0] + 2.0 * mu1 * x[0] * n[0] + mu2 * n[0] * n[0]) * ds;
        i33 += (mu0 * x[1] * x[1] + 2.0 * mu1 * x[1] * n[1] + mu2 * n[1] * n[1]) * ds;
        i23 += (mu0 * x[0] * x[1] + mu1 * (x[0] * n[1] + x[1] * n[0]) + mu2 * n[0] * n[1]) * ds;
    });
    let centre = if m > 0.0 {
        [m2 / m, m3 / m]
    } else {
        [0.0, 0.0]
    };
    Mass {
        mass: m,
        centre,
        i22,
        i33,
        i23,
    }
}
