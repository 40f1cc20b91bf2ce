//! Rotor lanes on the GPU against the CPU backend: every kept sample and metric within
//! [`LANE_TOLERANCE`], the same stop impacts, steps and halvings.

use super::Agreement;
use crate::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob, LaneResult};
use crate::batch::case::Case;
use crate::error::{Error, Result};
use crate::solver::rotor_solver::worst_sample_difference;
use std::path::{Path, PathBuf};

/// A GPU lane's metrics and kept samples against its CPU twin, relative (samples to the largest
/// |value| of their quantity over the run).
pub const LANE_TOLERANCE: f64 = 1e-6;

/// Relative error of `a` against `b`: of |b|, or of `scale` where b passes through zero; ∞ for
/// NaN.
pub fn relative(a: f64, b: f64, scale: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let e = (a - b).abs() / b.abs().max(scale);
    if e.is_nan() {
        f64::INFINITY
    } else {
        e
    }
}

/// The IATR rotor file `source` (`sweeps/rotors/iatr.toml`, whose elastic blade has
/// `elements = 22` and whose hub has `blades = 1`) with `elastic` elements in its elastic blade
/// and `blades` blades, written to `dir` as `<tag>.toml`.
pub fn write_rotor_variant(
    source: &Path,
    dir: &Path,
    tag: &str,
    elastic: usize,
    blades: usize,
) -> Result<PathBuf> {
    let text = std::fs::read_to_string(source).map_err(|e| Error::output(source, e))?;
    let mut changed = text;
    for (from, to) in [
        ("elements = 22", format!("elements = {elastic}")),
        ("blades = 1 ", format!("blades = {blades} ")),
    ] {
        if !changed.contains(from) {
            return Err(Error::Input {
                file: source.to_path_buf(),
                line: None,
                key: from.split(' ').next().unwrap_or(from).into(),
                message: format!("`{from}` not found: not the IATR rotor file this variant edits"),
            });
        }
        changed = changed.replacen(from, &to, 1);
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    let path = dir.join(format!("{tag}.toml"));
    std::fs::write(&path, changed).map_err(|e| Error::output(&path, e))?;
    Ok(path)
}

/// A case named `name` on the rotor file `rotor`, the rest of its TOML in `body`.
pub fn case_on_rotor(rotor: &Path, name: &str, body: &str) -> Result<Case> {
    let text = format!(
        "name = \"{name}\"\nrotor = {:?}\n{body}",
        rotor.display().to_string()
    );
    Case::parse(Path::new("gpu-check.toml"), &text)
}

/// On `rotor` (the IATR with its elastic blade cut to one element, two blades: small enough for
/// lavapipe's loop budget per step): an engagement at rest on the droop stops with the deck
/// rolling, and a disengagement from full speed with the dynamic twist schedule, 0.6 s each.
pub fn small_blade_cases(rotor: &Path) -> Result<Vec<Case>> {
    Ok(vec![
        case_on_rotor(
            rotor,
            "small-engage-dc-harmonic",
            "[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.05\n\
             [actuation]\nstrategy = \"dc\"\n\
             [ship_motion]\nsource = \"harmonic\"\n\
             roll = [{ amplitude_deg = 3.0, frequency_hz = 0.12 }]\n\
             [numerics]\ndt_s = 2.0e-3\nt_end_s = 0.6\n[output]\nhistory_every = 25\n",
        )?,
        case_on_rotor(
            rotor,
            "small-disengage-dynamic",
            "[manoeuvre]\nprofile = \"disengage\"\nstart_s = 0.0\n\
             [actuation]\nstrategy = \"dynamic\"\n\
             [numerics]\ndt_s = 2.0e-3\nt_end_s = 0.6\n[output]\nhistory_every = 25\n",
        )?,
    ])
}

/// In the linear deterministic airwake of Ch. 9 (§9.3: 45 kn beam wind, K = 0.25, density
/// × 1.28), 0.6 s of Δt = 2 ms: `small` (see [`small_blade_cases`]) engaging with quasi-steady loads and disengaging with Leishman–Beddoes, and
/// `iatr`, the IATR as built (22 elastic elements, one blade), engaging, 0.3 s of Δt = 1 ms.
pub fn ch9_airwake_cases(small: &Path, iatr: &Path) -> Result<Vec<Case>> {
    const AIRWAKE: &str =
        "[environment]\nmodel = \"linear\"\nwind_kn = 45.0\nwod_deg = 90.0\ngust_factor = 0.25\n";
    let numerics = "[numerics]\ndt_s = 2.0e-3\nt_end_s = 0.6\n[output]\nhistory_every = 25\n";
    Ok(vec![
        case_on_rotor(
            small,
            "small-engage-quasi-steady",
            &format!(
                "[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.05\n[actuation]\nstrategy = \"dc\"\n\
                 {AIRWAKE}[aero]\nkind = \"quasi-steady\"\ndensity_factor = 1.28\n{numerics}"
            ),
        )?,
        case_on_rotor(
            small,
            "small-disengage-leishman-beddoes",
            &format!(
                "[manoeuvre]\nprofile = \"disengage\"\nstart_s = 0.0\n{AIRWAKE}\
                 [aero]\nkind = \"leishman-beddoes\"\ndensity_factor = 1.28\n{numerics}"
            ),
        )?,
        case_on_rotor(
            iatr,
            "iatr-engage-wind",
            &format!(
                "[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.05\n[actuation]\nstrategy = \"dc\"\n\
                 {AIRWAKE}[aero]\nkind = \"quasi-steady\"\ndensity_factor = 1.28\n\
                 [numerics]\ndt_s = 1.0e-3\nt_end_s = 0.3\n[output]\nhistory_every = 25\n"
            ),
        )?,
    ])
}

/// Whether the Newton iteration counts of a GPU lane and its CPU twin must be equal as well as
/// the answers: required of the Ch. 9 airwake lanes, whose loads change with every iteration;
/// the vacuum lanes compare the answers, steps and halvings only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewtonIterations {
    Equal,
    Free,
}

/// Adds lane `label`'s comparison to `agreement`: each metric and the worst kept sample within
/// [`LANE_TOLERANCE`], and equal sample, stop-impact, step and halving counts (and Newton
/// iterations with [`NewtonIterations::Equal`]).
pub fn lane_agreement(
    agreement: &mut Agreement,
    label: &str,
    gpu: &LaneResult,
    cpu: &LaneResult,
    newton: NewtonIterations,
) {
    let lane = agreement.lanes;
    agreement.lanes += 1;
    if gpu.samples.len() != cpu.samples.len() {
        agreement.fail(format!(
            "{label}: {} kept samples on the GPU, {} on the CPU",
            gpu.samples.len(),
            cpu.samples.len()
        ));
    }
    for (&(what, g), (_, c)) in gpu
        .accumulator
        .metrics
        .values()
        .iter()
        .zip(cpu.accumulator.metrics.values())
    {
        agreement.check(what, lane, g, c, 1e-9, LANE_TOLERANCE);
    }
    // The worst sample's difference is checked as a value against zero; where it fails, the
    // quantity is named with where the difference was.
    let worst = worst_sample_difference(&gpu.samples, &cpu.samples, 1e-12);
    let what = if worst.difference > LANE_TOLERANCE {
        format!("kept samples ({label}: {})", worst.describe())
    } else {
        "kept samples".into()
    };
    agreement.check(&what, lane, worst.difference, 0.0, 1.0, LANE_TOLERANCE);
    let (g, c) = (&gpu.accumulator.metrics, &cpu.accumulator.metrics);
    let (gs, cs) = (&gpu.statistics, &cpu.statistics);
    let counts = [
        (
            "stop impacts",
            g.stop_impacts as usize,
            c.stop_impacts as usize,
        ),
        ("steps", gs.steps, cs.steps),
        ("halvings", gs.halvings, cs.halvings),
        (
            "Newton iterations",
            gs.newton_iterations,
            cs.newton_iterations,
        ),
    ];
    let required = match newton {
        NewtonIterations::Equal => counts.len(),
        NewtonIterations::Free => counts.len() - 1,
    };
    for (what, a, b) in &counts[..required] {
        if a != b {
            agreement.fail(format!("{label}: {what} {a} on the GPU, {b} on the CPU"));
        }
    }
}

/// The lanes on the CPU and on `backend`, compared lane by lane ([`lane_agreement`]); a lane
/// that fails on either backend, or is missing, is a disagreement. Returns the comparison and
/// the results (GPU, CPU).
pub fn lanes_against_cpu(
    name: &str,
    backend: &GpuBackend,
    lanes: &[LaneJob],
    newton: NewtonIterations,
) -> (Agreement, Vec<Result<LaneResult>>, Vec<Result<LaneResult>>) {
    let cpu = CpuBackend.run(lanes);
    let start = std::time::Instant::now();
    let on_gpu = backend.run(lanes);
    let mut agreement = Agreement::new(name, 0);
    agreement.gpu_seconds = start.elapsed().as_secs_f64();
    if on_gpu.len() != lanes.len() || cpu.len() != lanes.len() {
        agreement.fail(format!(
            "{} lanes asked for, {} results from the GPU, {} from the CPU",
            lanes.len(),
            on_gpu.len(),
            cpu.len()
        ));
    }
    for ((job, g), c) in lanes.iter().zip(&on_gpu).zip(&cpu) {
        let label = format!("{} blade {}", job.case.name, job.blade);
        match (g, c) {
            (Ok(g), Ok(c)) => lane_agreement(&mut agreement, &label, g, c, newton),
            (Err(e), _) => agreement.fail(format!("{label}: the GPU lane failed: {e}")),
            (_, Err(e)) => agreement.fail(format!("{label}: the CPU lane failed: {e}")),
        }
    }
    (agreement, on_gpu, cpu)
}
