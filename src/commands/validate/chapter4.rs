//! `bladesail validate chapter4`: the beam's validation cases of Ch. 4 §4.6 on the built-in beam
//! files `sweeps/beams/*.toml`: the Epps–Chandra strip's first flap frequency (Table 4.1), the
//! active beam's tip under actuation (Table 4.2), and the discrete energy of a free vibration
//! (Eq. 4.13).

use super::{check, number_check, verdict, ChapterChecks, ValidateOptions};
use crate::commands::beam::{self, BeamReport};
use crate::commands::builtin_input;
use crate::error::{Error, Result};
use crate::output::atomic::write_atomic;
use crate::output::parquet::read_f64_column;
use std::path::{Path, PathBuf};

/// A variant of a built-in beam file: its name, and the lines replaced (each must be there).
struct Variant {
    name: &'static str,
    replace: &'static [(&'static str, &'static str)],
}

/// Runs the beam file `relative` (under `sweeps/beams/`), or its `variant` (written to the
/// chapter's folder), each with its own output folder.
fn run_beam(
    options: &ValidateOptions,
    relative: &str,
    variant: Option<&Variant>,
) -> Result<BeamReport> {
    let path = builtin_input(&options.sweeps_dir, &format!("beams/{relative}"))?;
    let Some(variant) = variant else {
        let out = options.out_dir.join(relative.trim_end_matches(".toml"));
        return beam::run(&path, Some(&out));
    };
    let mut text = std::fs::read_to_string(&path).map_err(|e| Error::output(&path, e))?;
    for (line, by) in variant.replace {
        if !text.lines().any(|l| l == *line) {
            return Err(Error::Input {
                file: path.clone(),
                line: None,
                key: "validate chapter4".into(),
                message: format!(
                    "the line `{line}`, which the variant `{}` replaces, is not there",
                    variant.name
                ),
            });
        }
        text = text.replacen(&format!("{line}\n"), &format!("{by}\n"), 1);
    }
    let edited: PathBuf = options.out_dir.join(format!("{}.toml", variant.name));
    write_atomic(&edited, text.as_bytes())?;
    beam::run(&edited, Some(&options.out_dir.join(variant.name)))
}

fn first_frequency(report: &BeamReport) -> f64 {
    match report {
        BeamReport::Modal(m) => m.frequencies_hz.first().copied().unwrap_or(f64::NAN),
        _ => f64::NAN,
    }
}

/// Tip (u1, u3) of a static report, in mm.
fn tip_mm(report: &BeamReport) -> (f64, f64) {
    match report {
        BeamReport::Static(s) => (1e3 * s.tip_displacement_m[0], 1e3 * s.tip_displacement_m[2]),
        _ => (f64::NAN, f64::NAN),
    }
}

/// The largest change of the discrete energy after the release step, relative to its value
/// then, and the number of steps after it.
fn energy_drift(history: &Path) -> Result<(f64, usize)> {
    let energy = read_f64_column(history, "energy_j")?;
    let after_release = energy.get(1).copied().unwrap_or(f64::NAN);
    let drift = energy
        .iter()
        .skip(1)
        .map(|e| ((e - after_release) / after_release).abs())
        .fold(0.0, f64::max);
    Ok((drift, energy.len().saturating_sub(2)))
}

/// The grid in words and the checks of Ch. 4.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let mut checks = Vec::new();

    let f = first_frequency(&run_beam(options, "epps-chandra-750rpm-modal.toml", None)?);
    checks.push(number_check(
        "1a",
        "Epps–Chandra strip, straight, 750 RPM: first flap 13.61 Hz (Table 4.1 case 1(a); \
         experiment 14.70 Hz)",
        13.61,
        f,
        0.01,
    ));
    for (id, file, sweep) in [
        ("1b", "epps-chandra-30-modal.toml", 30),
        ("1c", "epps-chandra-45-modal.toml", 45),
    ] {
        let f = first_frequency(&run_beam(options, file, None)?);
        checks.push(check(
            id,
            &format!(
                "Epps–Chandra strip, {sweep}° swept tip, 0 RPM: first flap 1.50 Hz (Table 4.1 \
                 case 1({}); experiment 1.80 Hz)",
                &id[1..]
            ),
            format!("{f:.3} Hz"),
            verdict((f - 1.50).abs() < 0.05),
            "within 0.05 Hz: the modal analysis about the gravity sag of so flexible a strip \
             sits a few hundredths of a hertz above the table (docs/beam.md)",
        ));
    }

    let (u1, u3) = tip_mm(&run_beam(options, "active-beam-table-4-2.toml", None)?);
    checks.push(number_check(
        "2-u1",
        "active beam (Table C.3) under actuation, tip u1 = −0.0271 mm (DYMORE, Table 4.2)",
        -0.0271,
        u1,
        0.01,
    ));
    checks.push(number_check(
        "2-u3",
        "the same, tip u3 = 0.6969 mm (DYMORE, Table 4.2)",
        0.6969,
        u3,
        0.01,
    ));
    let end_node = Variant {
        name: "active-beam-table-4-2-end-node",
        replace: &[
            ("elements = 10", "elements = 40"),
            ("[analysis]", "[analysis]\ndisplacement_rule = \"end-node\""),
        ],
    };
    let (u1, u3) = tip_mm(&run_beam(
        options,
        "active-beam-table-4-2.toml",
        Some(&end_node),
    )?);
    checks.push(number_check(
        "2-u1-present",
        "the same, the thesis's own u1 = −0.0272 mm (Table 4.2, \"present\"; reproduced with \
         the end-node displacement rule at 40 elements)",
        -0.0272,
        u1,
        0.01,
    ));
    checks.push(number_check(
        "2-u3-present",
        "the same, the thesis's own u3 = 0.71430 mm (Table 4.2, \"present\")",
        0.7143,
        u3,
        0.003,
    ));

    let history = match run_beam(options, "free-vibration-energy.toml", None)? {
        BeamReport::Transient(t) => t.history_path,
        _ => PathBuf::new(),
    };
    let (drift, steps) = energy_drift(&history)?;
    checks.push(check(
        "E",
        "undamped, load-free free vibration at ρ∞ = 1 with the state-averaged scheme: the \
         discrete energy is conserved (Eq. 4.13 with C_E = 0)",
        format!("largest change after the release step {drift:.1e} of its value, {steps} steps"),
        verdict(drift < 1e-9),
        "below 1e-9 (round-off)",
    ));

    Ok(ChapterChecks {
        grid: "the built-in beam files sweeps/beams/ (Epps–Chandra strip of Table C.1, active \
               beam of Table C.3)"
            .into(),
        checks,
    })
}
