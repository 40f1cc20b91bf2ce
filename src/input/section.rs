//! Input file of `bladesail section` (reference: `docs/section.md`): materials, named laminates,
//! walls (mid-line geometry and laminate), cells, and the voltages of the active ply groups.
//! [`load`] types and validates it and builds the [`Section`] the analysis integrates.

use super::source::{Check, SourceMap};
use crate::error::{Error, Result};
use crate::section::contour::{Airfoil, Piece, Point, Surface};
use crate::section::laminate::{reduced_stiffness, wall_matrices, Ply};
use crate::section::solve::SolveError;
use crate::section::topology::{close_loop, sectorial_starts, LoopError, TreeError, WallEnds};
use crate::section::{
    analyze, Cell, Options, Section, SectionProperties, Topology, VoltageGroup, Wall,
};
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct SectionFile {
    #[serde(default)]
    pub title: String,
    pub materials: BTreeMap<String, MaterialSpec>,
    pub laminates: BTreeMap<String, LaminateSpec>,
    pub airfoil: Option<AirfoilSpec>,
    pub walls: Vec<WallSpec>,
    #[serde(default)]
    pub cells: Vec<CellSpec>,
    #[serde(default)]
    pub actuation: ActuationSpec,
    #[serde(default)]
    pub options: OptionsSpec,
}

/// An orthotropic ply material in its fibre frame (1 = fibre, 2 = transverse in-plane).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub e11_pa: f64,
    pub e22_pa: f64,
    pub g12_pa: f64,
    pub nu12: f64,
    #[serde(default)]
    pub density_kg_m3: f64,
    /// Default thickness of a ply of this material.
    pub ply_thickness_m: Option<f64>,
    /// Piezoelectric strain coefficients (fibre-axial, transverse, shear per field along the fibre).
    #[serde(default)]
    pub d111_m_v: f64,
    #[serde(default)]
    pub d122_m_v: f64,
    #[serde(default)]
    pub d112_m_v: f64,
    /// Interdigitated-electrode spacing d_e: the field is E1 = V/d_e (Eq. 2.98).
    pub electrode_spacing_m: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct LaminateSpec {
    /// Plies from ζ = −h/2 to ζ = +h/2 (ζ along the wall normal n = τ × b1).
    pub plies: Vec<PlySpec>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct PlySpec {
    pub material: String,
    pub angle_deg: f64,
    pub thickness_m: Option<f64>,
    /// Repeats the ply (`[(45E)3]` is one entry with `count = 3`).
    #[serde(default = "one")]
    pub count: usize,
    /// The voltage group (a key of `[actuation.groups_v]`) that drives this ply.
    pub group: Option<String>,
}

fn one() -> usize {
    1
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct AirfoilSpec {
    /// NACA 4-digit designation, e.g. "0012".
    pub naca: String,
    pub chord_m: f64,
    /// Leading-edge position; the chord runs from it along −x2.
    #[serde(deserialize_with = "crate::input::exact::array")]
    pub leading_edge_m: [f64; 2],
}

/// A point on the `[airfoil]`.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub struct AirfoilPointSpec {
    pub surface: Surface,
    pub x_c: f64,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    pub name: String,
    pub laminate: String,
    #[serde(default, deserialize_with = "crate::input::exact::option_array")]
    pub start_m: Option<[f64; 2]>,
    pub start: Option<AirfoilPointSpec>,
    #[serde(default)]
    pub segments: Vec<SegmentSpec>,
    pub airfoil: Option<AirfoilWallSpec>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    #[serde(default, deserialize_with = "crate::input::exact::option_array")]
    pub to_m: Option<[f64; 2]>,
    pub to: Option<AirfoilPointSpec>,
    /// Circular arc of this signed radius (> 0: turning counter-clockwise); straight if absent.
    pub radius_m: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct AirfoilWallSpec {
    pub surface: Surface,
    pub from_x_c: f64,
    pub to_x_c: f64,
    #[serde(default = "default_pieces")]
    pub pieces: usize,
}

/// The most plies one laminate entry may repeat: a wall of 1000 plies is already metres thick.
const MAX_PLY_COUNT: usize = 1000;
/// The most straight pieces an airfoil wall may be cut into.
const MAX_PIECES: usize = 100_000;

fn default_pieces() -> usize {
    100
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    pub name: String,
    /// Wall names in order around the cell.
    pub walls: Vec<String>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub struct ActuationSpec {
    #[serde(default)]
    pub groups_v: BTreeMap<String, f64>,
    /// The drive voltage `actuation_per_volt` refers to; default the largest |group voltage|.
    pub reference_voltage_v: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct OptionsSpec {
    #[serde(default = "default_gauss")]
    pub gauss_points: usize,
    #[serde(default)]
    pub open_wall_bending: bool,
}

fn default_gauss() -> usize {
    8
}

impl Default for OptionsSpec {
    fn default() -> Self {
        OptionsSpec {
            gauss_points: default_gauss(),
            open_wall_bending: false,
        }
    }
}

/// Reads, types and validates a section file.
pub fn load(path: &Path) -> Result<(Section, SourceMap)> {
    let (file, map) = SourceMap::load::<SectionFile>(path)?;
    let section = build(&file, &map)?;
    Ok((section, map))
}

/// [`load`] on text already in memory.
#[cfg(feature = "internals")]
pub fn parse(path: &Path, text: &str) -> Result<(Section, SourceMap)> {
    let (file, map) = SourceMap::parse::<SectionFile>(path, text)?;
    let section = build(&file, &map)?;
    Ok((section, map))
}

/// The input error for a section that could not be solved.
pub fn solve_error(map: &SourceMap, section: &Section, e: SolveError) -> Error {
    match e {
        SolveError::SingularWall(i) => map.error(
            &format!("walls[{i}].laminate"),
            format!(
                "the laminate of wall `{}` has a singular shear/hoop stiffness; \
                 every ply needs E22 > 0 and G12 > 0",
                section.walls[i].name
            ),
        ),
        SolveError::SingularCells => map.error(
            "cells",
            "the cells' compatibility constraints are singular: a cell whose walls lie on one line?",
        ),
    }
}

fn names<'a>(keys: impl Iterator<Item = &'a String>) -> String {
    let v: Vec<String> = keys.map(|k| format!("`{k}`")).collect();
    if v.is_empty() {
        "(none defined)".into()
    } else {
        v.join(", ")
    }
}

fn build(file: &SectionFile, map: &SourceMap) -> Result<Section> {
    for (name, m) in &file.materials {
        check_material(map, &format!("materials.{name}"), m)?;
    }
    let groups = check_groups(file, map)?;
    let airfoil = match &file.airfoil {
        None => None,
        Some(a) => {
            map.positive("airfoil.chord_m", a.chord_m)?;
            let le = Point::new(a.leading_edge_m[0], a.leading_edge_m[1]);
            Some(Airfoil::naca(&a.naca, a.chord_m, le).ok_or_else(|| {
                map.error(
                    "airfoil.naca",
                    format!(
                        "`{}` is not a NACA 4-digit designation (e.g. \"0012\", \"2412\")",
                        a.naca
                    ),
                )
            })?)
        }
    };
    let options = &file.options;
    if !(1..=32).contains(&options.gauss_points) {
        return Err(map.error(
            "options.gauss_points",
            format!("must lie in 1..=32 (got {})", options.gauss_points),
        ));
    }
    if file.walls.is_empty() {
        return Err(map.error("walls", "a section needs at least one [[walls]] entry"));
    }
    let mut used_groups = vec![false; groups.len()];
    let mut walls = Vec::new();
    for (i, w) in file.walls.iter().enumerate() {
        let key = format!("walls[{i}]");
        if file.walls[..i].iter().any(|o| o.name == w.name) {
            return Err(map.error(
                &format!("{key}.name"),
                format!("wall name `{}` is used twice", w.name),
            ));
        }
        let lam = file.laminates.get(&w.laminate).ok_or_else(|| {
            map.error(
                &format!("{key}.laminate"),
                format!(
                    "unknown laminate `{}`; defined laminates: {}",
                    w.laminate,
                    names(file.laminates.keys())
                ),
            )
        })?;
        let plies = plies(file, map, &w.laminate, lam, &groups, &mut used_groups)?;
        let pieces = geometry(map, &key, w, airfoil.as_ref())?;
        walls.push(Wall {
            name: w.name.clone(),
            pieces,
            matrices: wall_matrices(&plies, groups.len()),
        });
    }
    for ((name, _), used) in file.actuation.groups_v.iter().zip(&used_groups) {
        if !used {
            return Err(map.error(
                &format!("actuation.groups_v.{name}"),
                format!("voltage group `{name}` drives no ply; name it in a ply's `group`"),
            ));
        }
    }
    let topology = topology(file, map, &walls)?;
    let reference_voltage_v = match file.actuation.reference_voltage_v {
        Some(v) => {
            if !v.is_finite() || v == 0.0 {
                return Err(map.error(
                    "actuation.reference_voltage_v",
                    format!("must be a finite non-zero voltage (got {v})"),
                ));
            }
            v
        }
        None => groups.iter().map(|g| g.voltage_v.abs()).fold(0.0, f64::max),
    };
    Ok(Section {
        title: file.title.clone(),
        walls,
        topology,
        groups,
        reference_voltage_v,
        options: Options {
            gauss_points: options.gauss_points,
            open_wall_bending: options.open_wall_bending,
        },
    })
}

fn check_material(map: &SourceMap, key: &str, m: &MaterialSpec) -> Result<()> {
    map.positive(&format!("{key}.e11_pa"), m.e11_pa)?;
    map.positive(&format!("{key}.e22_pa"), m.e22_pa)?;
    map.positive(&format!("{key}.g12_pa"), m.g12_pa)?;
    let bound = (m.e11_pa / m.e22_pa).sqrt();
    if !(m.nu12.is_finite() && m.nu12.abs() < bound) {
        return Err(map.error(
            &format!("{key}.nu12"),
            format!(
                "must satisfy |nu12| < sqrt(e11_pa/e22_pa) = {bound:.4} for a positive-definite ply (got {})",
                m.nu12
            ),
        ));
    }
    map.non_negative(&format!("{key}.density_kg_m3"), m.density_kg_m3)?;
    if let Some(t) = m.ply_thickness_m {
        map.positive(&format!("{key}.ply_thickness_m"), t)?;
    }
    for (k, d) in [
        ("d111_m_v", m.d111_m_v),
        ("d122_m_v", m.d122_m_v),
        ("d112_m_v", m.d112_m_v),
    ] {
        if !d.is_finite() {
            return Err(map.error(&format!("{key}.{k}"), format!("must be finite (got {d})")));
        }
    }
    if let Some(d) = m.electrode_spacing_m {
        map.positive(&format!("{key}.electrode_spacing_m"), d)?;
    }
    Ok(())
}

fn check_groups(file: &SectionFile, map: &SourceMap) -> Result<Vec<VoltageGroup>> {
    file.actuation
        .groups_v
        .iter()
        .map(|(name, &v)| {
            if !v.is_finite() {
                return Err(map.error(
                    &format!("actuation.groups_v.{name}"),
                    format!("must be finite (got {v})"),
                ));
            }
            Ok(VoltageGroup {
                name: name.clone(),
                voltage_v: v,
            })
        })
        .collect()
}

fn plies(
    file: &SectionFile,
    map: &SourceMap,
    lam_name: &str,
    lam: &LaminateSpec,
    groups: &[VoltageGroup],
    used_groups: &mut [bool],
) -> Result<Vec<Ply>> {
    if lam.plies.is_empty() {
        return Err(map.error(
            &format!("laminates.{lam_name}.plies"),
            "a laminate needs at least one ply",
        ));
    }
    let mut out = Vec::new();
    for (j, p) in lam.plies.iter().enumerate() {
        let key = format!("laminates.{lam_name}.plies[{j}]");
        let m = file.materials.get(&p.material).ok_or_else(|| {
            map.error(
                &format!("{key}.material"),
                format!(
                    "unknown material `{}`; defined materials: {}",
                    p.material,
                    names(file.materials.keys())
                ),
            )
        })?;
        let thickness_m = match (p.thickness_m, m.ply_thickness_m) {
            (Some(t), _) => {
                map.positive(&format!("{key}.thickness_m"), t)?;
                t
            }
            (None, Some(t)) => t,
            (None, None) => {
                return Err(map.error(
                    &format!("{key}.thickness_m"),
                    format!(
                        "ply has no thickness: give `thickness_m` (> 0) here or `ply_thickness_m` in [materials.{}]",
                        p.material
                    ),
                ))
            }
        };
        if !p.angle_deg.is_finite() {
            return Err(map.error(
                &format!("{key}.angle_deg"),
                "must be a finite angle in degrees",
            ));
        }
        if !(1..=MAX_PLY_COUNT).contains(&p.count) {
            return Err(map.error(
                &format!("{key}.count"),
                format!(
                    "must be an integer in [1, {MAX_PLY_COUNT}] (got {})",
                    p.count
                ),
            ));
        }
        let (group, strain_per_volt) = match &p.group {
            None => (None, Vector3::zeros()),
            Some(g) => {
                let gi = groups.iter().position(|x| &x.name == g).ok_or_else(|| {
                    map.error(
                        &format!("{key}.group"),
                        format!(
                            "unknown voltage group `{g}`; defined in [actuation.groups_v]: {}",
                            names(file.actuation.groups_v.keys())
                        ),
                    )
                })?;
                let de = m.electrode_spacing_m.ok_or_else(|| {
                    map.error(
                        &format!("{key}.group"),
                        format!(
                            "material `{}` is not piezoelectric: give it `electrode_spacing_m` and d coefficients, \
                             or drop the ply's `group`",
                            p.material
                        ),
                    )
                })?;
                used_groups[gi] = true;
                (
                    Some(gi),
                    Vector3::new(m.d111_m_v, m.d122_m_v, 2.0 * m.d112_m_v) / de,
                )
            }
        };
        let ply = Ply {
            q_fibre: reduced_stiffness(m.e11_pa, m.e22_pa, m.g12_pa, m.nu12),
            angle_rad: p.angle_deg.to_radians(),
            thickness_m,
            density_kg_m3: m.density_kg_m3,
            strain_per_volt,
            group,
        };
        out.extend(std::iter::repeat_n(ply, p.count));
    }
    Ok(out)
}

fn airfoil_point(
    map: &SourceMap,
    key: &str,
    foil: Option<&Airfoil>,
    p: &AirfoilPointSpec,
) -> Result<Point> {
    let foil = foil.ok_or_else(|| {
        map.error(
            key,
            "an airfoil point needs an [airfoil] table (naca, chord_m, leading_edge_m)",
        )
    })?;
    map.within(&format!("{key}.x_c"), p.x_c, 0.0, 1.0)?;
    Ok(foil.point(p.surface, p.x_c))
}

fn point(
    map: &SourceMap,
    key: &str,
    coords: Option<[f64; 2]>,
    on_foil: Option<&AirfoilPointSpec>,
    foil: Option<&Airfoil>,
) -> Result<Point> {
    match (coords, on_foil) {
        (Some(c), None) => {
            if c.iter().all(|v| v.is_finite()) {
                Ok(Point::new(c[0], c[1]))
            } else {
                Err(map.error(&format!("{key}_m"), "coordinates must be finite"))
            }
        }
        (None, Some(p)) => airfoil_point(map, key, foil, p),
        _ => Err(map.error(
            key,
            format!(
                "give exactly one of `{k}_m = [x2, x3]` or `{k} = {{ surface = \"upper\"|\"lower\", x_c = … }}`",
                k = key.rsplit('.').next().unwrap_or(key)
            ),
        )),
    }
}

fn geometry(
    map: &SourceMap,
    key: &str,
    w: &WallSpec,
    foil: Option<&Airfoil>,
) -> Result<Vec<Piece>> {
    if let Some(a) = &w.airfoil {
        if w.start_m.is_some() || w.start.is_some() || !w.segments.is_empty() {
            return Err(map.error(
                &format!("{key}.airfoil"),
                "a wall is either `airfoil = {…}` or `start_m`/`start` with `segments`, not both",
            ));
        }
        let k = format!("{key}.airfoil");
        let foil = foil.ok_or_else(|| map.error(&k, "an airfoil wall needs an [airfoil] table"))?;
        map.within(&format!("{k}.from_x_c"), a.from_x_c, 0.0, 1.0)?;
        map.within(&format!("{k}.to_x_c"), a.to_x_c, 0.0, 1.0)?;
        if a.from_x_c == a.to_x_c {
            return Err(map.error(&k, "from_x_c and to_x_c must differ"));
        }
        if !(1..=MAX_PIECES).contains(&a.pieces) {
            return Err(map.error(
                &format!("{k}.pieces"),
                format!("must be an integer in [1, {MAX_PIECES}] (got {})", a.pieces),
            ));
        }
        return Ok(foil.surface(a.surface, a.from_x_c, a.to_x_c, a.pieces));
    }
    if w.segments.is_empty() {
        return Err(map.error(
            key,
            "a wall needs its mid-line: `start_m` (or `start`) with `segments = [{ to_m = [x2, x3] }, …]`, \
             or `airfoil = { surface, from_x_c, to_x_c }`",
        ));
    }
    let mut at = point(
        map,
        &format!("{key}.start"),
        w.start_m,
        w.start.as_ref(),
        foil,
    )?;
    let mut pieces = Vec::new();
    for (j, s) in w.segments.iter().enumerate() {
        let k = format!("{key}.segments[{j}]");
        let to = point(map, &format!("{k}.to"), s.to_m, s.to.as_ref(), foil)?;
        if (to - at).norm() == 0.0 {
            return Err(map.error(&k, "segment has zero length (it ends where it starts)"));
        }
        let piece = match s.radius_m {
            None => Piece::Line { from: at, to },
            Some(r) => Piece::arc(at, to, r).map_err(|chord| {
                map.error(
                    &format!("{k}.radius_m"),
                    format!(
                        "|radius_m| must be ≥ half the chord {:.6e} m of the arc (got {r}); > 0 turns counter-clockwise",
                        chord / 2.0
                    ),
                )
            })?,
        };
        pieces.push(piece);
        at = to;
    }
    Ok(pieces)
}

fn topology(file: &SectionFile, map: &SourceMap, walls: &[Wall]) -> Result<Topology> {
    let ends: Vec<WallEnds> = walls.iter().map(|w| WallEnds::of(&w.pieces)).collect();
    let extent = ends.iter().flat_map(|e| [e.start, e.end]).fold(
        (Point::repeat(f64::MAX), Point::repeat(f64::MIN)),
        |(lo, hi), p| (lo.inf(&p), hi.sup(&p)),
    );
    let tol = 1e-6 * (extent.1 - extent.0).norm().max(1e-3);
    let fmt = |p: Point| format!("({:.6e}, {:.6e}) m", p[0], p[1]);
    if file.cells.is_empty() {
        // ω bridges gaps up to the thickest wall: a web modelled with its clear height still
        // carries ω into the flanges (docs/section.md, [U]).
        let bridge_m = walls
            .iter()
            .map(|w| w.matrices.thickness_m)
            .fold(tol, f64::max);
        return match sectorial_starts(&ends, tol, bridge_m) {
            Ok(omega) => Ok(Topology::Open {
                omega_at_start_m2: omega,
            }),
            Err(TreeError::Loop(ws)) => Err(map.error(
                "walls",
                format!(
                    "walls {} close a loop but no [[cells]] are declared; list them as a cell \
                     (an open section's walls must form branches without loops)",
                    names(ws.iter().map(|&i| &walls[i].name))
                ),
            )),
        };
    }
    let mut cells = Vec::new();
    let mut incidences: Vec<Vec<(usize, f64)>> = vec![Vec::new(); walls.len()];
    for (ic, c) in file.cells.iter().enumerate() {
        let key = format!("cells[{ic}]");
        if c.walls.is_empty() {
            return Err(map.error(&format!("{key}.walls"), "a cell needs at least one wall"));
        }
        let mut idx = Vec::new();
        for (j, name) in c.walls.iter().enumerate() {
            let i = walls.iter().position(|w| &w.name == name).ok_or_else(|| {
                map.error(
                    &format!("{key}.walls[{j}]"),
                    format!(
                        "unknown wall `{name}`; defined walls: {}",
                        names(walls.iter().map(|w| &w.name))
                    ),
                )
            })?;
            if idx.contains(&i) {
                return Err(map.error(
                    &format!("{key}.walls[{j}]"),
                    format!("wall `{name}` is listed twice"),
                ));
            }
            idx.push(i);
        }
        let refs: Vec<&WallEnds> = idx.iter().map(|&i| &ends[i]).collect();
        let lp = close_loop(&refs, tol).map_err(|e| match e {
            LoopError::Gap { position, at, gap_m } => map.error(
                &format!("{key}.walls[{position}]"),
                format!(
                    "cell `{}` is not a closed loop: wall `{}` does not start or end where the previous wall ends \
                     at {} (nearest end {gap_m:.3e} m away); list a cell's walls in order around it, each sharing \
                     an end with the next",
                    c.name, c.walls[position], fmt(at)
                ),
            ),
            LoopError::NotClosed { from, to } => map.error(
                &format!("{key}.walls"),
                format!(
                    "cell `{}` is declared closed but its contour is open: it ends at {} and starts at {} \
                     (gap {:.3e} m); close the loop with another wall, or leave out [[cells]] for an open section",
                    c.name,
                    fmt(from),
                    fmt(to),
                    (from - to).norm()
                ),
            ),
            LoopError::Degenerate => map.error(
                &format!("{key}.walls"),
                format!("cell `{}` encloses no area", c.name),
            ),
        })?;
        for (&i, &s) in idx.iter().zip(&lp.incidence) {
            incidences[i].push((ic, s));
        }
        cells.push(Cell {
            name: c.name.clone(),
            walls: idx.into_iter().zip(lp.incidence).collect(),
            area_m2: lp.area_m2,
        });
    }
    for (i, inc) in incidences.iter().enumerate() {
        let name = &walls[i].name;
        match inc.as_slice() {
            [] => {
                return Err(map.error(
                    &format!("walls[{i}]"),
                    format!(
                        "wall `{name}` belongs to no cell; a closed section's walls must all bound a cell \
                         (mixed open/closed sections are not supported)"
                    ),
                ))
            }
            [_] => {}
            [(_, sa), (_, sb)] if sa * sb < 0.0 => {}
            [(a, _), (b, _)] => {
                return Err(map.error(
                    &format!("cells[{b}].walls"),
                    format!(
                        "cells `{}` and `{}` both run around shared wall `{name}` in the same sense: \
                         adjacent cells must lie on opposite sides of it (do the cells overlap?)",
                        file.cells[*a].name, file.cells[*b].name
                    ),
                ))
            }
            _ => {
                return Err(map.error(
                    &format!("walls[{i}]"),
                    format!("wall `{name}` bounds more than two cells"),
                ))
            }
        }
    }
    Ok(Topology::Closed(cells))
}

/// Reads, validates and analyses a section file; errors name the file, line and key.
pub fn analyze_file(path: &Path) -> Result<SectionProperties> {
    let (section, map) = load(path)?;
    analyze(&section).map_err(|e| solve_error(&map, &section, e))
}

/// [`analyze_file`] on text already in memory (`path` names it in messages).
#[cfg(feature = "internals")]
pub fn analyze_str(path: &Path, text: &str) -> Result<SectionProperties> {
    let (section, map) = parse(path, text)?;
    analyze(&section).map_err(|e| solve_error(&map, &section, e))
}
