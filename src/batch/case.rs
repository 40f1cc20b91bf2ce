//! One case, loaded and run: the rotor, its prescribed inputs and numerics from a case file, and
//! the march of every blade through the manoeuvre, with the plotted histories and the metrics.

use super::metrics::MetricAccumulator;
use crate::error::Result;
use crate::input::airfoil::check_aero_config;
use crate::input::case::CaseFile;
use crate::input::manoeuvre::ActuationContext;
use crate::input::rotor::RotorFile;
use crate::input::rotor_input::{rotor_model, MAX_COLLECTIVE_DEG};
use crate::input::{Check, SourceMap};
use crate::model::rotor::RotorModel;
use crate::physics::actuation::Actuation;
use crate::physics::aero::SectionGeometry;
use crate::physics::linalg::Vec3;
use crate::physics::ship_motion::ShipMotion;
use crate::physics::speed_schedule::{RotationSense, SpeedSchedule};
use crate::records::{BladeSample, CaseMetrics};
use crate::solver::beam_solver::StepStatistics;
use crate::solver::newton::NewtonOptions;
use crate::solver::rotor_solver::{AeroCase, BladeLane, RotorCase, RotorState, RotorTransient};
use rayon::prelude::*;
use std::path::Path;

/// The most steps one case may take: 10⁸, 28 hours of the IATR's 1 ms steps, whose history at
/// the default every-10th step already takes about 1 GB.
pub const MAX_CASE_STEPS: f64 = 1e8;

/// ISA sea-level air; the case's `aero.density_factor` multiplies it (×1.28 in Ch. 9).
pub const SEA_LEVEL_DENSITY_KG_M3: f64 = 1.225;
/// The speed of sound when no temperature is given (the thesis states none).
pub const SPEED_OF_SOUND_M_S: f64 = 340.0;

/// A case ready to run.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    /// The actuator the case drives: its `actuator`, or the rotor's `actuators.default`.
    pub actuator: Option<String>,
    pub rotor: RotorModel,
    pub inputs: RotorCase,
    pub dt_s: f64,
    pub t_end_s: f64,
    pub max_halvings: usize,
    pub history_every: usize,
    pub strike_threshold_pct_r: f64,
    /// The metrics count the samples from this time on.
    pub metrics_from_s: f64,
    /// Each blade held at this flap angle and let go at t = 0; `None`: the equilibrium start.
    pub release_flap_angle_rad: Option<f64>,
}

/// One blade's run.
#[derive(Clone, Debug)]
pub struct BladeRun {
    pub samples: Vec<BladeSample>,
    pub statistics: StepStatistics,
    pub accumulator: MetricAccumulator,
}

/// All blades of a case.
#[derive(Clone, Debug)]
pub struct CaseRun {
    pub metrics: CaseMetrics,
    pub blades: Vec<BladeRun>,
}

impl Case {
    /// Reads and checks a case file and the rotor file it names.
    pub fn load(path: &Path) -> Result<Case> {
        Case::parse(path, &crate::input::source::read_input(path, "case file")?)
    }

    /// A case from its text; `path` names it in errors and anchors its relative paths.
    pub fn parse(path: &Path, text: &str) -> Result<Case> {
        let (file, src): (CaseFile, SourceMap) = SourceMap::parse(path, text)?;
        Case::build(path, file, src)
    }

    /// A case from its table (a sweep's case); `path` names it in errors and anchors its
    /// relative paths.
    pub fn from_table(path: &Path, table: toml::Table) -> Result<Case> {
        let (file, src): (CaseFile, SourceMap) = SourceMap::from_table(path, table)?;
        Case::build(path, file, src)
    }

    /// The case of a typed case file.
    fn build(path: &Path, file: CaseFile, src: SourceMap) -> Result<Case> {
        if let Some(name) = &file.name {
            src.plain_name("name", name)?;
        }
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("case".into(), |s| s.to_string_lossy().into_owned())
        });
        let rotor_path = src.resolve(&file.rotor);
        if !rotor_path.is_file() {
            return Err(src.error(
                "rotor",
                format!("no rotor file at {}", rotor_path.display()),
            ));
        }
        let (mut rotor_file, rotor_src): (RotorFile, SourceMap) = SourceMap::load(&rotor_path)?;
        if let Some(collective_deg) = file.hub.collective_deg {
            src.within(
                "hub.collective_deg",
                collective_deg,
                -MAX_COLLECTIVE_DEG,
                MAX_COLLECTIVE_DEG,
            )?;
            rotor_file.hub.collective_deg = collective_deg;
        }
        let rotor_name = rotor_file.name.clone().unwrap_or_else(|| "rotor".into());
        let actuator = file
            .actuator
            .clone()
            .or_else(|| rotor_file.actuators.as_ref().map(|a| a.default.clone()));
        let (rotor, blade_aero) = rotor_model(
            &rotor_file,
            &rotor_src,
            rotor_name,
            file.actuator.as_deref(),
        )?;

        let speed = file.manoeuvre.build(&src, "manoeuvre")?;
        if speed.rotation() == RotationSense::Cw {
            return Err(src.error(
                "manoeuvre.rotation",
                "only \"ccw\" rotors are modelled (the blade frame has e3 up); a clockwise \
                 rotor's results are the counter-clockwise ones at WOD 360° − ψ",
            ));
        }
        let ship = match &file.ship_motion {
            Some(spec) => spec.build(&src, "ship_motion")?,
            None => ShipMotion::still(),
        };
        let (wind_kn, wod_deg) = file
            .environment
            .as_ref()
            .map_or((0.0, 0.0), |e| (e.wind_kn, e.wod_deg));
        let aero = match (&file.environment, blade_aero) {
            (None, _) => {
                if file.aero.is_some() {
                    return Err(src.error(
                        "aero",
                        "an [aero] model needs an [environment] (without one the case is in vacuum)",
                    ));
                }
                None
            }
            (Some(_), None) => {
                return Err(src.error(
                    "environment",
                    format!(
                        "the rotor file {} has no [aero] table (airfoil, chord), so it cannot fly in an airwake",
                        rotor_path.display()
                    ),
                ))
            }
            (Some(environment), Some(blade)) => {
                let config = file.aero.unwrap_or_default();
                check_aero_config(&src, "aero", &config)?;
                Some(AeroCase {
                    airwake: environment.build(&src, "environment", rotor.radius_m)?,
                    section: SectionGeometry::quarter_chord_reference(
                        blade.chord_m,
                        SEA_LEVEL_DENSITY_KG_M3,
                        SPEED_OF_SOUND_M_S,
                    ),
                    blade,
                    config,
                })
            }
        };
        let actuation = match &file.actuation {
            Some(spec) => spec.build(
                &src,
                "actuation",
                &ActuationContext {
                    schedule: &speed,
                    wind_kn,
                    wod_deg,
                    downwash_azimuth_rad: aero
                        .as_ref()
                        .map(|a| a.airwake.downwash_azimuth(speed.rotation())),
                },
            )?,
            None => Actuation::None,
        };
        let n = &file.numerics;
        src.positive("numerics.dt_s", n.dt_s)?;
        src.positive("numerics.t_end_s", n.t_end_s)?;
        let steps = n.t_end_s / n.dt_s;
        if steps < 1.5 {
            return Err(src.error(
                "numerics.t_end_s",
                format!(
                    "must be at least two steps of numerics.dt_s = {} s (got {})",
                    n.dt_s, n.t_end_s
                ),
            ));
        }
        if steps > MAX_CASE_STEPS {
            return Err(src.error(
                "numerics.t_end_s",
                format!(
                    "is {steps:.3e} steps of numerics.dt_s = {} s; a case takes at most \
                     {MAX_CASE_STEPS:.0e}",
                    n.dt_s
                ),
            ));
        }
        // The run ends at t_end_s exactly: every step is dt_s long.
        if (steps - steps.round()).abs() > 1e-6 * steps {
            let (below, above) = (steps.floor() * n.dt_s, steps.ceil() * n.dt_s);
            return Err(src.error(
                "numerics.t_end_s",
                format!(
                    "must be a whole number of steps of numerics.dt_s = {} s (got {}; the \
                     nearest are {below} and {above})",
                    n.dt_s, n.t_end_s
                ),
            ));
        }
        src.within("numerics.rho_inf", n.rho_inf, 0.0, 1.0)?;
        src.within("numerics.newton_tolerance", n.newton_tolerance, 1e-14, 1e-2)?;
        src.within(
            "numerics.newton_max_iterations",
            n.newton_max_iterations as f64,
            1.0,
            1000.0,
        )?;
        src.within("numerics.max_halvings", n.max_halvings as f64, 0.0, 20.0)?;
        src.within("ship.gravity_m_s2", file.ship.gravity_m_s2, 0.0, 100.0)?;
        src.positive(
            "output.strike_threshold_pct_r",
            file.output.strike_threshold_pct_r,
        )?;
        src.within(
            "output.history_every",
            file.output.history_every as f64,
            1.0,
            1e6,
        )?;
        let metrics_from_s = file.output.metrics_from_s;
        let last_step_s = n.t_end_s - n.dt_s;
        if !(0.0..=last_step_s).contains(&metrics_from_s) {
            return Err(src.error(
                "output.metrics_from_s",
                format!(
                    "must be in [0, numerics.t_end_s − dt_s = {last_step_s}] s, so that the \
                     metrics count at least two samples (got {metrics_from_s})"
                ),
            ));
        }
        let release_flap_angle_rad = match &file.release {
            None => None,
            Some(r) => Some(check_release(&src, &rotor, &speed, r.flap_angle_deg)?),
        };
        Ok(Case {
            name,
            actuator,
            rotor,
            inputs: RotorCase {
                speed,
                ship,
                hub_position_m: Vec3::from(file.ship.hub_position_m),
                gravity_m_s2: file.ship.gravity_m_s2,
                actuation,
                rho_inf: n.rho_inf,
                averaging: n.averaging,
                newton: NewtonOptions {
                    tolerance: n.newton_tolerance,
                    residual_tolerance: n.newton_tolerance.max(1e-8),
                    max_iterations: n.newton_max_iterations,
                    reuse_jacobian: n.newton_reuse_jacobian,
                },
                displacement_rule: n.displacement_rule,
                aero,
            },
            dt_s: n.dt_s,
            t_end_s: n.t_end_s,
            max_halvings: n.max_halvings,
            history_every: file.output.history_every,
            strike_threshold_pct_r: file.output.strike_threshold_pct_r,
            metrics_from_s,
            release_flap_angle_rad,
        })
    }

    /// Blade `lane`'s state at t = 0: held at the release angle and let go, or the equilibrium
    /// (at rest on the droop stops, or the steady spin).
    pub fn initial_state(&self, lane: &BladeLane) -> Result<RotorState> {
        match self.release_flap_angle_rad {
            Some(angle) => lane.held_equilibrium(0.0, angle),
            None => lane.equilibrium(0.0),
        }
    }

    /// Steps in the run.
    pub fn steps(&self) -> usize {
        (self.t_end_s / self.dt_s).round() as usize
    }

    /// Blade `index` from its initial equilibrium to `t_end_s`; `on_step` is told each step.
    pub fn run_blade(&self, index: usize, on_step: &(dyn Fn() + Sync)) -> Result<BladeRun> {
        let lane = BladeLane::new(&self.rotor, &self.inputs, index);
        let initial = self.initial_state(&lane)?;
        let mut transient = RotorTransient::new(&lane, initial);
        transient.max_halvings = self.max_halvings;
        let mut accumulator = MetricAccumulator::from_time(self.metrics_from_s);
        let first = lane.sample(&transient.state);
        accumulator.add(&first);
        let mut samples = vec![first];
        let steps = self.steps();
        for step in 1..=steps {
            transient.advance(self.dt_s)?;
            let sample = lane.sample(&transient.state);
            accumulator.add(&sample);
            if step % self.history_every == 0 || step == steps {
                samples.push(sample);
            }
            on_step();
        }
        Ok(BladeRun {
            samples,
            statistics: transient.statistics,
            accumulator,
        })
    }

    /// Every blade (in parallel), and the case metrics: the worst over the blades.
    pub fn run(&self, on_step: &(dyn Fn() + Sync)) -> Result<CaseRun> {
        let blades: Vec<BladeRun> = (0..self.rotor.blades)
            .into_par_iter()
            .map(|b| self.run_blade(b, on_step))
            .collect::<Result<_>>()?;
        let metrics = MetricAccumulator::worst(
            blades.iter().map(|b| &b.accumulator),
            self.strike_threshold_pct_r,
        );
        Ok(CaseRun { metrics, blades })
    }
}

/// The release angle of `[release] flap_angle_deg`, in rad: a blade let go from rest, on a flap
/// hinge, between its stops.
fn check_release(
    src: &SourceMap,
    rotor: &RotorModel,
    speed: &SpeedSchedule,
    flap_angle_deg: f64,
) -> Result<f64> {
    let key = "release.flap_angle_deg";
    if speed.at(0.0).omega_rad_s != 0.0 {
        return Err(src.error(
            key,
            "a blade is let go from rest: the hub speed at t = 0 must be 0",
        ));
    }
    if !rotor.hub.hinges.flap_free() {
        return Err(src.error(key, "the rotor has no flap hinge to let go about"));
    }
    let (lo, hi) = rotor.hub.stops.as_ref().map_or((-30.0, 30.0), |s| {
        (s.flap.lower_rad.to_degrees(), s.flap.upper_rad.to_degrees())
    });
    src.within(key, flap_angle_deg, lo, hi)?;
    Ok(flap_angle_deg.to_radians())
}
