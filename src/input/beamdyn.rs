//! Reading BeamDyn input files (OpenFAST): the primary file's key points and initial twist, and
//! the blade file's stations of 6×6 stiffness and mass matrices, so that blades people already
//! have run unchanged.

use crate::error::{Error, Result};
use crate::physics::linalg::{Mat6, Vec6};
use std::path::{Path, PathBuf};

/// The reference line and blade file of a BeamDyn primary input file.
#[derive(Clone, Debug)]
pub struct BeamDynPrimary {
    /// Key points `(x, y, z, initial twist in degrees)`.
    pub key_points: Vec<[f64; 4]>,
    pub blade_file: PathBuf,
}

/// One station of a BeamDyn blade file, in BeamDyn's section frame (x flapwise normal, y
/// chordwise, z along the reference line).
#[derive(Clone, Debug)]
pub struct BeamDynStation {
    pub eta: f64,
    pub stiffness: Mat6,
    pub mass: Mat6,
}

fn err(file: &Path, line: Option<usize>, message: impl Into<String>) -> Error {
    Error::Input {
        file: file.to_path_buf(),
        line,
        key: String::new(),
        message: message.into(),
    }
}

fn read(path: &Path) -> Result<String> {
    super::source::read_input(path, "file")
}

fn numbers(path: &Path, line_no: usize, line: &str, count: usize) -> Result<Vec<f64>> {
    let values: Vec<f64> = line
        .split_whitespace()
        .take(count)
        .map(|t| t.parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            err(
                path,
                Some(line_no),
                format!("expected {count} numbers, found `{}`", line.trim()),
            )
        })?;
    if values.len() < count || values.iter().any(|v| !v.is_finite()) {
        return Err(err(
            path,
            Some(line_no),
            format!("expected {count} finite numbers, found `{}`", line.trim()),
        ));
    }
    Ok(values)
}

pub fn read_primary(path: &Path) -> Result<BeamDynPrimary> {
    let text = read(path)?;
    let lines: Vec<&str> = text.lines().collect();
    let kp_line = lines
        .iter()
        .position(|l| l.contains("kp_total"))
        .ok_or_else(|| {
            err(
                path,
                None,
                "no `kp_total` line (is this a BeamDyn primary file?)",
            )
        })?;
    let kp_total = numbers(path, kp_line + 1, lines[kp_line], 1)?[0] as usize;
    // member line, then two header lines, then the key points.
    let first = kp_line + 4;
    let mut key_points = Vec::with_capacity(kp_total);
    for i in first..first + kp_total {
        let line = lines
            .get(i)
            .ok_or_else(|| err(path, Some(i + 1), "file ends inside the key points"))?;
        let v = numbers(path, i + 1, line, 4)?;
        key_points.push([v[0], v[1], v[2], v[3]]);
    }
    let blade_line = lines
        .iter()
        .position(|l| l.contains("BldFile"))
        .ok_or_else(|| err(path, None, "no `BldFile` line"))?;
    let name = lines[blade_line].split('"').nth(1).ok_or_else(|| {
        err(
            path,
            Some(blade_line + 1),
            "BldFile must be a quoted file name",
        )
    })?;
    let blade_file = path.parent().unwrap_or_else(|| Path::new(".")).join(name);
    Ok(BeamDynPrimary {
        key_points,
        blade_file,
    })
}

/// The blade file's stiffness-proportional damping `mu1 … mu6` (`damp_type = 1`) in BeamDyn's
/// section order, or none (`damp_type = 0`, or no such line); modal damping (`damp_type = 2`) has no
/// counterpart here.
pub fn read_blade_damping(path: &Path) -> Result<Option<[f64; 6]>> {
    let text = read(path)?;
    let lines: Vec<&str> = text.lines().collect();
    // A blade file without the line (BeamDyn itself requires it) is undamped.
    let Some(kind_line) = lines.iter().position(|l| l.contains("damp_type")) else {
        return Ok(None);
    };
    let kind = numbers(path, kind_line + 1, lines[kind_line], 1)?[0];
    match kind {
        0.0 => Ok(None),
        1.0 => {
            // The coefficients follow their names' and units' lines.
            let names = lines
                .iter()
                .position(|l| l.split_whitespace().next() == Some("mu1"))
                .ok_or_else(|| err(path, None, "no `mu1 … mu6` line after `damp_type = 1`"))?;
            let at = names + 2;
            let line = lines.get(at).copied().unwrap_or("");
            let mu = numbers(path, at + 1, line, 6)?;
            if mu.iter().any(|&m| m < 0.0) {
                return Err(err(path, Some(at + 1), "mu1 … mu6 must not be negative"));
            }
            Ok(Some([mu[0], mu[1], mu[2], mu[3], mu[4], mu[5]]))
        }
        2.0 => Err(err(
            path,
            Some(kind_line + 1),
            "damp_type = 2 (modal damping) is not supported: use 1 (stiffness-proportional) or 0",
        )),
        other => Err(err(
            path,
            Some(kind_line + 1),
            format!("damp_type must be 0, 1 or 2 (got {other})"),
        )),
    }
}

/// BeamDyn's `mu1 … mu6` (force then moment components along its `[x, y, z]`) in our section
/// order `[b1, b2, b3] = [z, −y, x]` for forces and moments alike, by the [`AXES`] that turn the
/// matrices (a diagonal keeps no sign).
pub fn damping_to_bladesail(mu: [f64; 6]) -> Vec6 {
    let mut ours = Vec6::zeros();
    for (axis, theirs, _) in AXES {
        ours[axis] = mu[theirs];
        ours[axis + 3] = mu[theirs + 3];
    }
    ours
}

pub fn read_blade(path: &Path) -> Result<Vec<BeamDynStation>> {
    let text = read(path)?;
    let lines: Vec<&str> = text.lines().collect();
    let count_line = lines
        .iter()
        .position(|l| l.contains("station_total"))
        .ok_or_else(|| {
            err(
                path,
                None,
                "no `station_total` line (is this a BeamDyn blade file?)",
            )
        })?;
    let stations = numbers(path, count_line + 1, lines[count_line], 1)?[0] as usize;
    let start = lines
        .iter()
        .position(|l| l.contains("Distributed Properties"))
        .ok_or_else(|| err(path, None, "no `Distributed Properties` section"))?;
    // Numeric lines after the section header: per station, η then 6 + 6 matrix rows.
    let rows: Vec<(usize, &str)> = lines
        .iter()
        .enumerate()
        .skip(start + 1)
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| (i + 1, *l))
        .collect();
    let mut out = Vec::with_capacity(stations);
    for s in 0..stations {
        let base = s * 13;
        let at = |j: usize| {
            rows.get(base + j)
                .copied()
                .ok_or_else(|| err(path, None, format!("file ends inside station {}", s + 1)))
        };
        let (ln, eta_line) = at(0)?;
        let eta = numbers(path, ln, eta_line, 1)?[0];
        let matrix = |offset: usize| -> Result<Mat6> {
            let mut m = Mat6::zeros();
            for r in 0..6 {
                let (ln, line) = at(offset + r)?;
                let v = numbers(path, ln, line, 6)?;
                for c in 0..6 {
                    m[(r, c)] = v[c];
                }
            }
            Ok(m)
        };
        let stiffness = matrix(1)?;
        let mass = matrix(7)?;
        if let Some(prev) = out.last().map(|p: &BeamDynStation| p.eta) {
            if eta <= prev {
                return Err(err(
                    path,
                    Some(ln),
                    format!("station η must increase (got {eta} after {prev})"),
                ));
            }
        }
        out.push(BeamDynStation {
            eta,
            stiffness,
            mass,
        });
    }
    Ok(out)
}

/// BeamDyn's section order `[x, y, z]` (x flapwise normal, y chordwise, z axial) to ours
/// `[b1, b2, b3] = [z, −y, x]`, for both the force and the moment triples: (our axis, BeamDyn's,
/// sign).
const AXES: [(usize, usize, f64); 3] = [(0, 2, 1.0), (1, 1, -1.0), (2, 0, 1.0)];

/// A BeamDyn 6×6 section matrix in our axes ([`AXES`]).
pub fn to_bladesail_frame(m: &Mat6) -> Mat6 {
    let mut t = Mat6::zeros();
    for (ours, theirs, sign) in AXES {
        t[(ours, theirs)] = sign;
        t[(ours + 3, theirs + 3)] = sign;
    }
    t * m * t.transpose()
}

/// Linear interpolation of the station matrices at `eta`.
pub fn interpolate(stations: &[BeamDynStation], eta: f64) -> (Mat6, Mat6) {
    let hi = stations
        .iter()
        .position(|s| s.eta >= eta)
        .unwrap_or(stations.len() - 1)
        .max(1);
    let (a, b) = (&stations[hi - 1], &stations[hi]);
    let w = ((eta - a.eta) / (b.eta - a.eta)).clamp(0.0, 1.0);
    (
        a.stiffness * (1.0 - w) + b.stiffness * w,
        a.mass * (1.0 - w) + b.mass * w,
    )
}
