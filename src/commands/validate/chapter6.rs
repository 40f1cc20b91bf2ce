//! `bladesail validate chapter6`: the built-in Froude blade (`sweeps/rotors/froude12.toml`)
//! against the relaxed, as-built column of the thesis's Table 6.2: its mass, its static tip
//! deflection under gravity and its first flap frequency, the blade clamped at its root.
//!
//! The blade's distributions are in Figs. E.3/E.4 only; the file's uniform blade takes its mass
//! and its flap stiffness from Table 6.2's mass and sag. Table 6.2's frequency cannot come with
//! that sag on any blade (the row says why), so it is reported as not reproduced.

use super::{check, number_check, verdict, ChapterChecks, ValidateOptions};
use crate::commands::builtin_input;
use crate::error::Result;
use crate::input::rotor::RotorFile;
use crate::input::rotor_input::rotor_model;
use crate::input::SourceMap;
use crate::physics::linalg::Vec3;
use crate::solver::beam_solver::{BeamProblem, RootMotion};
use crate::solver::beam_system::TipLoad;
use crate::solver::modal;
use crate::solver::newton::NewtonOptions;
use crate::solver::recovery::DisplacementRule;
use std::f64::consts::PI;

/// Standard gravity, as the thesis's sag was measured.
const G_M_S2: f64 = 9.81;
/// Gravity load steps of the static solve of so flexible a blade.
const LOAD_STEPS: usize = 10;

/// The grid in words and the checks of Ch. 6.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let path = builtin_input(&options.sweeps_dir, "rotors/froude12.toml")?;
    let (file, src): (RotorFile, SourceMap) = SourceMap::load(&path)?;
    let (rotor, _) = rotor_model(&file, &src, "froude12".into(), None)?;
    let blade = rotor.blade;
    let mass_kg: f64 = blade
        .mass_per_length
        .iter()
        .zip(&blade.elements)
        .map(|(m, e)| m * e.length_m)
        .sum();
    let n = blade.element_count();
    let problem = BeamProblem {
        model: blade,
        root: RootMotion::default(),
        tip: TipLoad::default(),
        distributed: vec![(Vec3::zeros(), Vec3::zeros()); n],
        gravity: Vec3::new(0.0, 0.0, -G_M_S2),
        newton: NewtonOptions::default(),
        displacement_rule: DisplacementRule::default(),
    };
    let state = problem.steady(0.0, LOAD_STEPS, None)?;
    let sag_m = -problem.shape(&state).tip_displacement_m().z;
    let f1_hz = modal::modes(&problem, &state, 1)?
        .first()
        .map_or(f64::NAN, |m| m.frequency_hz);
    let bound_hz = (G_M_S2 / sag_m).sqrt() / (2.0 * PI);

    let checks = vec![
        number_check(
            "6.2-mass",
            "blade mass 0.137 kg (Table 6.2, relaxed)",
            0.137,
            mass_kg,
            0.01,
        ),
        number_check(
            "6.2-sag",
            "static tip deflection 0.12 m (Table 6.2, relaxed), the blade clamped at its root",
            0.12,
            sag_m,
            0.05,
        ),
        check(
            "6.2-f1",
            "first flap frequency 1.04 Hz (Table 6.2, relaxed)",
            format!(
                "{f1_hz:.3} Hz about the sag, clamped; {:+.0} %",
                100.0 * (f1_hz / 1.04 - 1.0)
            ),
            verdict((f1_hz / 1.04 - 1.0).abs() < 0.05),
            &format!(
                "within 5 %. Found: no blade has both of Table 6.2's relaxed values: gravity loads every mass and \
                 the flexibility is positive, so f1 ≥ √(g/δ_tip)/2π, {bound_hz:.2} Hz for this \
                 sag; the table's other two columns pair sag and frequency as a uniform \
                 cantilever does. The file keeps the sag (sweeps/rotors/froude12.toml)"
            ),
        ),
    ];
    Ok(ChapterChecks {
        grid: "the built-in Froude blade sweeps/rotors/froude12.toml, clamped at its root, \
               under gravity"
            .into(),
        checks,
    })
}
