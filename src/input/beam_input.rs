//! A beam file's segments (or BeamDyn tables) turned into elements, with every check that needs
//! more than serde: ranges, positive-definite stiffness, consistent choices.

use super::beam::{BeamDynDamping, BeamDynSpec, DampingSpec, SectionSpec, SegmentSpec};
use super::beamdyn;
use super::{Check, SourceMap};
use crate::error::{Error, Result};
use crate::model::beam::{kink_frame, ElementSpec};
use crate::model::section::{MassProperties, SectionConstants, Stiffness};
use crate::physics::linalg::twist_frame;
use crate::physics::linalg::{Mat3, Mat6, Vec3, Vec6};

/// The elements root to tip, from `[[segment]]` tables or a `[beamdyn]` table.
pub fn elements(
    segments: &[SegmentSpec],
    beamdyn: Option<&BeamDynSpec>,
    src: &SourceMap,
) -> Result<Vec<ElementSpec>> {
    match (beamdyn, segments.is_empty()) {
        (Some(_), false) => Err(src.error(
            "beamdyn",
            "give either [[segment]] tables or a [beamdyn] table, not both",
        )),
        (None, true) => Err(src.error(
            "segment",
            "at least one [[segment]] table (or a [beamdyn] table) is required",
        )),
        (Some(bd), true) => beamdyn_elements(bd, src),
        (None, false) => {
            let mut out = Vec::new();
            for (i, seg) in segments.iter().enumerate() {
                let key = |k: &str| format!("segment[{i}].{k}");
                src.positive(&key("length_m"), seg.length_m)?;
                if !(1..=100_000).contains(&seg.elements) {
                    return Err(src.error(
                        &key("elements"),
                        format!("must be an integer in [1, 100000] (got {})", seg.elements),
                    ));
                }
                for (k, v) in [
                    ("sweep_deg", seg.sweep_deg),
                    ("anhedral_deg", seg.anhedral_deg),
                    ("twist_deg", seg.twist_deg),
                ] {
                    src.within(&key(k), v, -90.0, 90.0)?;
                }
                for (j, c) in seg.curvature_per_m.iter().enumerate() {
                    if !c.is_finite() {
                        return Err(src.error(
                            &key("curvature_per_m"),
                            format!("component {j} must be finite"),
                        ));
                    }
                }
                let length = seg.length_m / seg.elements as f64;
                let sections: Vec<SectionConstants> = match (&seg.section, &seg.section_table) {
                    (Some(section), None) => {
                        vec![section_constants(section, src, &key("section"))?; seg.elements]
                    }
                    (None, Some(table)) => {
                        let stations = beamdyn::read_blade(&src.resolve(table))?;
                        (0..seg.elements)
                            .map(|e| {
                                table_section(
                                    &stations,
                                    (
                                        e as f64 / seg.elements as f64,
                                        (e + 1) as f64 / seg.elements as f64,
                                    ),
                                    src,
                                    &key("section_table"),
                                )
                            })
                            .collect::<Result<_>>()?
                    }
                    (Some(_), Some(_)) => {
                        return Err(src.error(
                            &key("section_table"),
                            "give either [segment.section] or section_table, not both",
                        ))
                    }
                    (None, None) => return Err(src.error(
                        &key("section"),
                        "missing: give a [segment.section] table or section_table = \"blade.inp\"",
                    )),
                };
                let kink = kink_frame(seg.sweep_deg.to_radians(), seg.anhedral_deg.to_radians())
                    * twist_frame(seg.twist_deg.to_radians());
                for (e, section) in sections.into_iter().enumerate() {
                    out.push(ElementSpec {
                        length_m: length,
                        section,
                        curvature_per_m: Vec3::from(seg.curvature_per_m),
                        kink: if e == 0 { kink } else { Mat3::identity() },
                    });
                }
            }
            Ok(out)
        }
    }
}

/// The sectional constants of a `[segment.section]` table at `key`.
pub fn section_constants(s: &SectionSpec, src: &SourceMap, key: &str) -> Result<SectionConstants> {
    let k = |name: &str| format!("{key}.{name}");
    if let Some(from) = &s.from {
        return section_from_file(s, src, key, &src.resolve(from));
    }
    let classical = [
        ("ea_n", s.ea_n),
        ("gj_nm2", s.gj_nm2),
        ("ei_flap_nm2", s.ei_flap_nm2),
        ("ei_lag_nm2", s.ei_lag_nm2),
    ];
    let given = [
        s.stiffness_matrix.is_some(),
        s.classical_stiffness_matrix.is_some(),
    ];
    if given == [true, true] {
        return Err(src.error(
            &k("classical_stiffness_matrix"),
            "give either `stiffness_matrix` (6×6) or `classical_stiffness_matrix` (4×4), not both",
        ));
    }
    let stiffness = match s
        .stiffness_matrix
        .map(|m| Stiffness::Matrix(Mat6::from_fn(|r, c| m[r][c])))
        .or(s
            .classical_stiffness_matrix
            .map(|m| Stiffness::Reduced(nalgebra::Matrix4::from_fn(|r, c| m[r][c]))))
    {
        Some(matrix) => {
            if let Some((name, _)) = classical
                .iter()
                .chain([("ga2_n", s.ga2_n), ("ga3_n", s.ga3_n)].iter())
                .find(|(_, v)| v.is_some())
            {
                return Err(src.error(
                    &k(name),
                    "give either a stiffness matrix or the classical stiffnesses, not both",
                ));
            }
            matrix
        }
        None => {
            for (name, v) in classical {
                match v {
                    None => return Err(src.error(&k(name), "missing: give `from` (a section file), `stiffness_matrix` (6×6) or all of ea_n, gj_nm2, ei_flap_nm2, ei_lag_nm2")),
                    Some(v) => src.positive(&k(name), v)?,
                }
            }
            for (name, v) in [("ga2_n", s.ga2_n), ("ga3_n", s.ga3_n)] {
                if let Some(v) = v {
                    src.positive(&k(name), v)?;
                }
            }
            Stiffness::Classical {
                ea: s.ea_n.unwrap_or_default(),
                gj: s.gj_nm2.unwrap_or_default(),
                ei_flap: s.ei_flap_nm2.unwrap_or_default(),
                ei_lag: s.ei_lag_nm2.unwrap_or_default(),
                ga2: s.ga2_n,
                ga3: s.ga3_n,
            }
        }
    };
    let scale = s.scale.unwrap_or(1.0);
    src.positive(&k("scale"), scale)?;
    let compliance = stiffness.compliance().ok_or_else(|| {
        src.error(
            &k(if given[1] {
                "classical_stiffness_matrix"
            } else {
                "stiffness_matrix"
            }),
            "must be symmetric positive definite",
        )
    })? / scale;
    let required = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| src.error(&k(name), "missing (kg/m or kg·m, ≥ 0)"))
    };
    let mass_per_length = required("mass_per_length_kg_m", s.mass_per_length_kg_m)?;
    src.positive(&k("mass_per_length_kg_m"), mass_per_length)?;
    let i_flap = required("i_flap_kg_m", s.i_flap_kg_m)?;
    let i_lag = required("i_lag_kg_m", s.i_lag_kg_m)?;
    src.non_negative(&k("i_flap_kg_m"), i_flap)?;
    src.non_negative(&k("i_lag_kg_m"), i_lag)?;
    let cg_offset = s.cg_offset_m.unwrap_or_default();
    let actuation = s.actuation.unwrap_or_default();
    for (name, values) in [
        ("cg_offset_m", &cg_offset[..]),
        ("actuation", &actuation[..]),
    ] {
        if values.iter().any(|v| !v.is_finite()) {
            return Err(src.error(&k(name), "components must be finite"));
        }
    }
    let mass = MassProperties {
        mass_per_length,
        i_flap,
        i_lag,
        i_cross: s.i_cross_kg_m.unwrap_or_default(),
        cg_offset,
    };
    Ok(SectionConstants {
        compliance,
        inertia: mass.inertia_matrix() * scale,
        actuation: Vec6::from_row_slice(&actuation),
    })
}

/// The constants computed by the cross-section analysis of `path` (Ch. 2): the classical 4×4
/// stiffness, the actuation at the file's applied voltages and the mass properties.
fn section_from_file(
    s: &SectionSpec,
    src: &SourceMap,
    key: &str,
    path: &std::path::Path,
) -> Result<SectionConstants> {
    let given = [
        ("stiffness_matrix", s.stiffness_matrix.is_some()),
        (
            "classical_stiffness_matrix",
            s.classical_stiffness_matrix.is_some(),
        ),
        ("scale", s.scale.is_some()),
        ("ea_n", s.ea_n.is_some()),
        ("gj_nm2", s.gj_nm2.is_some()),
        ("ei_flap_nm2", s.ei_flap_nm2.is_some()),
        ("ei_lag_nm2", s.ei_lag_nm2.is_some()),
        ("ga2_n", s.ga2_n.is_some()),
        ("ga3_n", s.ga3_n.is_some()),
        ("mass_per_length_kg_m", s.mass_per_length_kg_m.is_some()),
        ("i_flap_kg_m", s.i_flap_kg_m.is_some()),
        ("i_lag_kg_m", s.i_lag_kg_m.is_some()),
        ("i_cross_kg_m", s.i_cross_kg_m.is_some()),
        ("cg_offset_m", s.cg_offset_m.is_some()),
        ("actuation", s.actuation.is_some()),
    ];
    if let Some((name, _)) = given.iter().find(|(_, present)| *present) {
        return Err(src.error(
            &format!("{key}.{name}"),
            "not allowed together with `from`: the section file gives it",
        ));
    }
    let p = super::section::analyze_file(path)?;
    if p.mass_per_length_kg_m.is_nan() || p.mass_per_length_kg_m <= 0.0 {
        return Err(src.error(
            &format!("{key}.from"),
            format!(
                "{}: the section has no mass (give its materials a density)",
                path.display()
            ),
        ));
    }
    let k4 = nalgebra::Matrix4::from_fn(|r, c| p.stiffness_4x4[r][c]);
    let compliance = Stiffness::Reduced(k4).compliance().ok_or_else(|| {
        src.error(
            &format!("{key}.from"),
            format!(
                "{}: the computed stiffness is not positive definite",
                path.display()
            ),
        )
    })?;
    let mass = MassProperties {
        mass_per_length: p.mass_per_length_kg_m,
        i_flap: p.i_flap_kg_m,
        i_lag: p.i_lag_kg_m,
        i_cross: p.i_cross_kg_m,
        cg_offset: p.cg_offset_m,
    };
    let a = p.actuation;
    Ok(SectionConstants {
        compliance,
        inertia: mass.inertia_matrix(),
        actuation: Vec6::new(a[0], 0.0, 0.0, a[1], a[2], a[3]),
    })
}

/// The section of a BeamDyn station table over `[eta0, eta1]`, in bladesail's section axes: the
/// compliance and the mass matrix averaged over the element (3-point Gauss–Legendre on each
/// piece between stations, where the tables are linear), so that an element spanning a change
/// of properties is as flexible and as heavy as that stretch of blade. A sample at the
/// midpoint alone misses what lies between the stations it does not fall on, and refinement
/// does not converge monotonically.
fn table_section(
    stations: &[beamdyn::BeamDynStation],
    (eta0, eta1): (f64, f64),
    src: &SourceMap,
    key: &str,
) -> Result<SectionConstants> {
    const GAUSS: [(f64, f64); 3] = [
        (-0.774_596_669_241_483_4, 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        (0.774_596_669_241_483_4, 5.0 / 9.0),
    ];
    let mut breaks = vec![eta0];
    breaks.extend(
        stations
            .iter()
            .map(|s| s.eta)
            .filter(|&e| e > eta0 && e < eta1),
    );
    breaks.push(eta1);
    let (mut compliance, mut mass) = (Mat6::zeros(), Mat6::zeros());
    for piece in breaks.windows(2) {
        let (a, b) = (piece[0], piece[1]);
        for (x, w) in GAUSS {
            let eta = 0.5 * (a + b) + 0.5 * (b - a) * x;
            let weight = 0.5 * (b - a) * w / (eta1 - eta0);
            let (stiff, m) = beamdyn::interpolate(stations, eta);
            let c = Stiffness::Matrix(beamdyn::to_bladesail_frame(&stiff))
                .compliance()
                .ok_or_else(|| {
                    src.error(
                        key,
                        format!(
                            "the blade file's stiffness at η = {eta:.4} is not positive definite"
                        ),
                    )
                })?;
            compliance += weight * c;
            mass += weight * beamdyn::to_bladesail_frame(&m);
        }
    }
    Ok(SectionConstants {
        compliance,
        inertia: mass,
        actuation: Vec6::zeros(),
    })
}

/// Largest stress-damping coefficient accepted, s: `ζ = μ·ω/2` is 1 already at ω = 0.2 rad/s.
const MAX_STRESS_MU_S: f64 = 10.0;

/// BeamDyn's stiffness-proportional damping `μ` of a beam file in our section order: its
/// `damping.mu`, or the BeamDyn blade file's `mu1 … mu6` (`[beamdyn] damping = "blade-file"`,
/// the default), not both.
pub fn stress_damping(
    damping: &DampingSpec,
    beamdyn: Option<&BeamDynSpec>,
    src: &SourceMap,
) -> Result<Vec6> {
    for (i, &mu) in damping.mu.iter().enumerate() {
        src.within(&format!("damping.mu[{i}]"), mu, 0.0, MAX_STRESS_MU_S)?;
    }
    let given = Vec6::from(damping.mu);
    let Some(bd) = beamdyn.filter(|bd| bd.damping == BeamDynDamping::BladeFile) else {
        return Ok(given);
    };
    let primary = beamdyn::read_primary(&src.resolve(&bd.primary))?;
    let Some(mu) = beamdyn::read_blade_damping(&primary.blade_file)? else {
        return Ok(given);
    };
    if given != Vec6::zeros() {
        return Err(src.error(
            "damping.mu",
            format!(
                "not allowed together with the damping of the BeamDyn blade file {}: remove it \
                 or set `beamdyn.damping = \"none\"`",
                primary.blade_file.display()
            ),
        ));
    }
    if let Some(big) = mu.iter().find(|&&m| m > MAX_STRESS_MU_S) {
        return Err(Error::Input {
            file: primary.blade_file.clone(),
            line: None,
            key: "mu1 … mu6".into(),
            message: format!("{big} s is above the largest stress damping accepted, {MAX_STRESS_MU_S} s"),
        });
    }
    Ok(beamdyn::damping_to_bladesail(mu))
}

fn beamdyn_elements(bd: &super::beam::BeamDynSpec, src: &SourceMap) -> Result<Vec<ElementSpec>> {
    if !(1..=100_000).contains(&bd.elements) {
        return Err(src.error(
            "beamdyn.elements",
            format!("must be an integer in [1, 100000] (got {})", bd.elements),
        ));
    }
    let primary_path = src.resolve(&bd.primary);
    let primary = beamdyn::read_primary(&primary_path)?;
    let stations = beamdyn::read_blade(&primary.blade_file)?;
    let kp = &primary.key_points;
    if kp.len() < 2 || kp.iter().any(|p| p[0].abs() > 1e-9 || p[1].abs() > 1e-9) {
        return Err(src.error(
            "beamdyn.primary",
            "only straight reference lines along z (kp_xr = kp_yr = 0) are supported",
        ));
    }
    let length = kp.last().map(|p| p[2]).unwrap_or(0.0) - kp[0][2];
    // BeamDyn negates the file's `initial_twist` as it reads it (BeamDyn_IO) and turns the
    // section frame by that angle about the reference line, z, which is our b1 (the axes map of
    // `beamdyn::to_bladesail_frame` is a proper rotation): the section frame is turned by
    // −initial_twist about b1.
    let twist_at = |s: f64| -> f64 {
        let z = kp[0][2] + s;
        let hi = kp
            .iter()
            .position(|p| p[2] >= z)
            .unwrap_or(kp.len() - 1)
            .max(1);
        let (a, b) = (kp[hi - 1], kp[hi]);
        let w = ((z - a[2]) / (b[2] - a[2])).clamp(0.0, 1.0);
        -(a[3] * (1.0 - w) + b[3] * w).to_radians()
    };
    let n = bd.elements;
    let dx = length / n as f64;
    (0..n)
        .map(|k| {
            let twist_rate = (twist_at((k + 1) as f64 * dx) - twist_at(k as f64 * dx)) / dx;
            Ok(ElementSpec {
                length_m: dx,
                section: table_section(
                    &stations,
                    (k as f64 * dx / length, (k + 1) as f64 * dx / length),
                    src,
                    "beamdyn.primary",
                )?,
                curvature_per_m: Vec3::new(twist_rate, 0.0, 0.0),
                kink: if k == 0 {
                    twist_frame(twist_at(0.0))
                } else {
                    Mat3::identity()
                },
            })
        })
        .collect()
}
