//! `bladesail beam FILE.toml`: one static, modal or transient beam problem.

use crate::error::Result;
use crate::input::beam::{AnalysisKind, BeamFile, GravitySpec, InitialState};
use crate::input::beam_input;
use crate::input::{Check, SourceMap};
use crate::model::beam::{BeamModel, StructuralDamping};
use crate::output::{parquet, spectrum};
use crate::physics::linalg::Vec3;
use crate::solver::beam_solver::{
    root_node, BeamProblem, BeamState, RootMotion, StepStatistics, Transient,
};
use crate::solver::beam_system::TipLoad;
use crate::solver::modal::{self, Mode};
use crate::solver::newton::NewtonOptions;
use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// History columns reserve this many samples up front and grow past it, so a long run takes
/// memory as it goes rather than all at the start.
const HISTORY_PREALLOCATION: usize = 1 << 16;
/// The most load steps of a static or steady solve.
const MAX_LOAD_STEPS: usize = 10_000;

#[derive(Debug, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum BeamReport {
    Static(StaticReport),
    Modal(ModalReport),
    Transient(TransientReport),
}

#[derive(Debug, Serialize)]
pub struct StaticReport {
    /// In the undeformed root frame.
    pub tip_displacement_m: [f64; 3],
    /// Elastic tip rotation as a rotation vector, root frame.
    pub tip_rotation_rad: [f64; 3],
    pub tip_twist_rad: f64,
    /// Load of the beam on its root, root frame.
    pub root_force_n: [f64; 3],
    pub root_moment_nm: [f64; 3],
}

#[derive(Debug, Serialize)]
pub struct ModalReport {
    pub frequencies_hz: Vec<f64>,
    pub damping_ratios: Vec<f64>,
    pub modes: Vec<Mode>,
}

#[derive(Debug, Serialize)]
pub struct TransientReport {
    pub t_end_s: f64,
    pub dt_s: f64,
    #[serde(flatten)]
    pub statistics: StepStatistics,
    pub tip_displacement_final_m: [f64; 3],
    pub tip_u3_min_m: f64,
    pub tip_u3_max_m: f64,
    /// Largest spectral peak of the tip u3 history.
    pub tip_u3_dominant_frequency_hz: Option<f64>,
    pub wall_time_s: f64,
    pub history_path: PathBuf,
}

fn arr(v: &Vec3) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// Reads, validates and runs a beam file; a transient writes `history.parquet` into `out` (or
/// `results/<name>/`).
pub fn run(path: &Path, out: Option<&Path>) -> Result<BeamReport> {
    let (file, src): (BeamFile, SourceMap) = SourceMap::load(path)?;
    run_file(path, &file, &src, out)
}

/// Validates and runs a beam file already read from `path` (which names it), e.g. with a
/// shortened `analysis.t_end_s`.
pub fn run_file(
    path: &Path,
    file: &BeamFile,
    src: &SourceMap,
    out: Option<&Path>,
) -> Result<BeamReport> {
    let problem = build_problem(file, src)?;
    let a = &file.analysis;
    match a.kind {
        AnalysisKind::Static => {
            let state = problem.steady(0.0, a.load_steps, None)?;
            Ok(BeamReport::Static(static_report(&problem, &state)))
        }
        AnalysisKind::Modal => {
            if a.modes == 0 {
                return Err(src.error("analysis.modes", "must be at least 1"));
            }
            let state = problem.steady(0.0, a.load_steps, None)?;
            let modes = modal::modes(&problem, &state, a.modes)?;
            Ok(BeamReport::Modal(ModalReport {
                frequencies_hz: modes.iter().map(|m| m.frequency_hz).collect(),
                damping_ratios: modes.iter().map(|m| m.damping_ratio).collect(),
                modes,
            }))
        }
        AnalysisKind::Transient => {
            let name = file.name.clone().unwrap_or_else(|| {
                path.file_stem()
                    .map_or("beam".into(), |s| s.to_string_lossy().into_owned())
            });
            let folder =
                out.map_or_else(|| PathBuf::from("results").join(&name), Path::to_path_buf);
            transient(file, src, &problem, &folder).map(BeamReport::Transient)
        }
    }
}

/// The problem a beam file describes.
pub fn build_problem(file: &BeamFile, src: &SourceMap) -> Result<BeamProblem> {
    if let Some(name) = &file.name {
        src.plain_name("name", name)?;
    }
    let specs = beam_input::elements(&file.segment, file.beamdyn.as_ref(), src)?;
    src.non_negative("damping.eta", file.damping.eta)?;
    src.non_negative("damping.delta", file.damping.delta)?;
    let stress_mu_s = beam_input::stress_damping(&file.damping, file.beamdyn.as_ref(), src)?;
    let model = BeamModel::new(
        &specs,
        StructuralDamping {
            eta: file.damping.eta,
            delta: file.damping.delta,
            stress_mu_s,
        },
    );
    let n = model.element_count();
    let a = &file.analysis;
    src.within("analysis.rho_inf", a.rho_inf, 0.0, 1.0)?;
    src.positive("analysis.newton_tolerance", a.newton_tolerance)?;
    if a.newton_max_iterations == 0 {
        return Err(src.error("analysis.newton_max_iterations", "must be at least 1"));
    }
    if !(1..=MAX_LOAD_STEPS).contains(&a.load_steps) {
        return Err(src.error(
            "analysis.load_steps",
            format!(
                "must be an integer in [1, {MAX_LOAD_STEPS}] (got {})",
                a.load_steps
            ),
        ));
    }
    if let Some(bad) = a.history_nodes.iter().find(|&&k| k > n) {
        return Err(src.error(
            "analysis.history_nodes",
            format!("node {bad} does not exist: nodes are 0 (root) to {n} (tip)"),
        ));
    }
    let r = &file.root;
    src.within("root.rpm", r.rpm, -1e5, 1e5)?;
    src.non_negative("root.hub_offset_m", r.hub_offset_m)?;
    let l = &file.load;
    let vector = |key: &str, v: [f64; 3]| -> Result<Vec3> {
        if v.iter().all(|c| c.is_finite()) {
            Ok(Vec3::from(v))
        } else {
            Err(src.error(key, "components must be finite"))
        }
    };
    let gravity = match l.gravity {
        GravitySpec::On(true) => Vec3::new(0.0, 0.0, -9.81),
        GravitySpec::On(false) => Vec3::zeros(),
        GravitySpec::Vector(g) => vector("load.gravity", g)?,
    };
    let distributed = (
        vector("load.distributed_force_n_m", l.distributed_force_n_m)?,
        vector("load.distributed_moment_nm_m", l.distributed_moment_nm_m)?,
    );
    Ok(BeamProblem {
        model,
        root: RootMotion {
            angular_velocity_rad_s: r.rpm * std::f64::consts::PI / 30.0,
            hub_offset_m: r.hub_offset_m,
        },
        tip: TipLoad {
            force: vector("load.tip_force_n", l.tip_force_n)?,
            moment: vector("load.tip_moment_nm", l.tip_moment_nm)?,
            frame: l.tip_load_frame,
        },
        distributed: vec![distributed; n],
        gravity,
        newton: NewtonOptions {
            tolerance: a.newton_tolerance,
            max_iterations: a.newton_max_iterations,
            reuse_jacobian: a.newton_reuse_jacobian,
            ..NewtonOptions::default()
        },
        displacement_rule: a.displacement_rule,
    })
}

fn static_report(problem: &BeamProblem, state: &BeamState) -> StaticReport {
    let shape = problem.shape(state);
    let root = root_node(state);
    let c = problem.model.root_section_frame();
    StaticReport {
        tip_displacement_m: arr(&shape.tip_displacement_m()),
        tip_rotation_rad: arr(&shape.tip_rotation(&problem.model)),
        tip_twist_rad: shape.tip_twist_rad(&problem.model),
        root_force_n: arr(&(c * root.fixed_rows::<3>(0))),
        root_moment_nm: arr(&(c * root.fixed_rows::<3>(3))),
    }
}

fn transient(
    file: &BeamFile,
    src: &SourceMap,
    problem: &BeamProblem,
    folder: &Path,
) -> Result<TransientReport> {
    let a = &file.analysis;
    let dt = a.dt_s.ok_or_else(|| {
        src.error(
            "analysis.dt_s",
            "required for a transient analysis (a time step > 0 in seconds)",
        )
    })?;
    src.positive("analysis.dt_s", dt)?;
    let t_end = a.t_end_s.ok_or_else(|| {
        src.error(
            "analysis.t_end_s",
            "required for a transient analysis (an end time > 0 in seconds)",
        )
    })?;
    src.positive("analysis.t_end_s", t_end)?;
    let steps = (t_end / dt).round() as usize;
    if !(1..=50_000_000).contains(&steps) {
        return Err(src.error(
            "analysis.dt_s",
            format!("t_end_s/dt_s must give between 1 and 5e7 steps (got {steps})"),
        ));
    }
    crate::output::lock::check_writable(folder)?;
    let initial = a.initial_state.unwrap_or(if file.root.rpm == 0.0 {
        InitialState::Rest
    } else {
        InitialState::RigidRotation
    });
    let start = match initial {
        InitialState::Rest => problem.rigid_state(0.0, false),
        InitialState::RigidRotation => problem.rigid_state(0.0, true),
        InitialState::Steady => problem.steady(0.0, a.load_steps, None)?,
    };
    let clock = std::time::Instant::now();
    let mut run = Transient::new(problem, a.rho_inf, a.averaging, start);
    if let Some(until) = file.load.tip_load_until_s {
        src.non_negative("load.tip_load_until_s", until)?;
        let tip = problem.tip;
        run = run.with_tip_schedule(move |t| {
            if t <= until {
                tip
            } else {
                TipLoad {
                    force: Vec3::zeros(),
                    moment: Vec3::zeros(),
                    ..tip
                }
            }
        });
    }
    let mut columns: Vec<(String, Vec<f64>)> = [
        "time_s",
        "tip_u1_m",
        "tip_u2_m",
        "tip_u3_m",
        "tip_twist_rad",
        "root_f1_n",
        "root_f2_n",
        "root_f3_n",
        "root_m1_nm",
        "root_m2_nm",
        "root_m3_nm",
        "energy_j",
    ]
    .iter()
    .map(|s| {
        (
            s.to_string(),
            Vec::with_capacity(steps.min(HISTORY_PREALLOCATION)),
        )
    })
    .collect();
    for &node in &a.history_nodes {
        for c in 1..=3 {
            columns.push((
                format!("node{node}_u{c}_m"),
                Vec::with_capacity(steps.min(HISTORY_PREALLOCATION)),
            ));
        }
    }
    let c = problem.model.root_section_frame();
    let progress = indicatif::ProgressBar::new(steps as u64).with_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} t = {msg} s [{bar:30}] {pos}/{len} steps, ETA {eta}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    let tick = (steps / 200).max(1);
    for step in 0..steps {
        run.advance(dt)?;
        if step % tick == 0 {
            progress.set_position(step as u64);
            progress.set_message(format!("{:.3}", run.state.time_s));
        }
        let s = &run.state;
        let shape = problem.shape(s);
        let tip = shape.tip_displacement_m();
        let root = root_node(s);
        let (f, m) = (c * root.fixed_rows::<3>(0), c * root.fixed_rows::<3>(3));
        let mut row = vec![
            s.time_s,
            tip[0],
            tip[1],
            tip[2],
            shape.tip_twist_rad(&problem.model),
            f[0],
            f[1],
            f[2],
            m[0],
            m[1],
            m[2],
            problem.energy(s),
        ];
        for &node in &a.history_nodes {
            row.extend(shape.node_displacement_m[node].iter());
        }
        for (col, v) in columns.iter_mut().zip(row) {
            col.1.push(v);
        }
    }
    progress.finish_and_clear();
    let wall = clock.elapsed().as_secs_f64();
    let history_path = folder.join("history.parquet");
    parquet::write_f64_table(&history_path, &columns)?;
    let u3 = &columns[3].1;
    Ok(TransientReport {
        t_end_s: run.state.time_s,
        dt_s: dt,
        statistics: run.statistics,
        tip_displacement_final_m: [
            columns[1].1[steps - 1],
            columns[2].1[steps - 1],
            u3[steps - 1],
        ],
        tip_u3_min_m: u3.iter().cloned().fold(f64::INFINITY, f64::min),
        tip_u3_max_m: u3.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        tip_u3_dominant_frequency_hz: spectrum::dominant_frequency_hz(u3, dt),
        wall_time_s: wall,
        history_path,
    })
}

fn fmt3(v: &[f64; 3]) -> String {
    format!("[{:.6e}, {:.6e}, {:.6e}]", v[0], v[1], v[2])
}

impl fmt::Display for BeamReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BeamReport::Static(r) => {
                writeln!(f, "static solution")?;
                writeln!(f, "  tip displacement   {} m", fmt3(&r.tip_displacement_m))?;
                writeln!(f, "  tip rotation       {} rad", fmt3(&r.tip_rotation_rad))?;
                writeln!(f, "  tip twist          {:.6e} rad", r.tip_twist_rad)?;
                writeln!(f, "  root force         {} N", fmt3(&r.root_force_n))?;
                write!(f, "  root moment        {} N·m", fmt3(&r.root_moment_nm))
            }
            BeamReport::Modal(r) => {
                writeln!(f, "natural frequencies about the steady state")?;
                writeln!(f, "  mode   frequency (Hz)   damping ratio")?;
                for (i, (hz, z)) in r.frequencies_hz.iter().zip(&r.damping_ratios).enumerate() {
                    writeln!(f, "  {:>4}   {:>14.6}   {:>13.3e}", i + 1, hz, z)?;
                }
                Ok(())
            }
            BeamReport::Transient(r) => {
                writeln!(
                    f,
                    "transient to t = {:.4} s at Δt = {:.3e} s",
                    r.t_end_s, r.dt_s
                )?;
                writeln!(
                    f,
                    "  steps {}  Newton iterations {}  step halvings {}",
                    r.statistics.steps, r.statistics.newton_iterations, r.statistics.halvings
                )?;
                writeln!(
                    f,
                    "  tip displacement at the end {} m",
                    fmt3(&r.tip_displacement_final_m)
                )?;
                writeln!(
                    f,
                    "  tip u3 range [{:.6e}, {:.6e}] m",
                    r.tip_u3_min_m, r.tip_u3_max_m
                )?;
                if let Some(hz) = r.tip_u3_dominant_frequency_hz {
                    writeln!(f, "  tip u3 dominant frequency {hz:.4} Hz")?;
                }
                writeln!(f, "  wall time {:.2} s", r.wall_time_s)?;
                write!(f, "  history: {}", r.history_path.display())
            }
        }
    }
}
