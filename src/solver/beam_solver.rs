//! Steady and transient solution of one hingeless beam with prescribed root motion.

use super::beam_system::{
    node_values, element_steps, BeamSystem, LoadScales, RootValues, TipLoad,
};
use super::gen_alpha::{Averaging, ElementStep, GenAlpha};
use super::newton::{self, NewtonOptions, NewtonWorkspace, Scales};
use crate::error::Result;
use crate::model::beam::BeamModel;
use crate::physics::beam::{
    element_energy_density, ElementHistory, ElementLoad, NodeValues, StepWeights,
    ANGULAR_VELOCITY, GRAVITY, NODE_DOF, VELOCITY,
};
use crate::physics::linalg::{Mat3, Vec3};
use crate::solver::recovery::{recover_shape, DeformedShape, DisplacementRule};

/// Prescribed root motion: spinning about the root's e3 (the hub axis) through a hub centre
/// `hub_offset_m` inboard of the root.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RootMotion {
    pub angular_velocity_rad_s: f64,
    pub hub_offset_m: f64,
}

impl RootMotion {
    /// Root frame at time t: root components → components in the initial root frame.
    pub fn orientation(&self, t: f64) -> Mat3 {
        let (s, c) = (self.angular_velocity_rad_s * t).sin_cos();
        Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// `V_0 = Ω e3 × (e·e1)`, `Ω_0 = Ω e3`, `g_0 = C^{root,I} g`, in the components of the root
    /// section frame `section` (b_0 components → root components).
    pub fn values(&self, t: f64, gravity: &Vec3, section: &Mat3) -> RootValues {
        let w = self.angular_velocity_rad_s;
        let to_section = section.transpose();
        RootValues {
            velocity: to_section * Vec3::new(0.0, w * self.hub_offset_m, 0.0),
            angular_velocity: to_section * Vec3::new(0.0, 0.0, w),
            gravity: to_section * (self.orientation(t).transpose() * gravity),
        }
    }
}

/// A beam with its loads and root motion: everything a lane needs besides its state.
#[derive(Clone, Debug)]
pub struct BeamProblem {
    pub model: BeamModel,
    pub root: RootMotion,
    pub tip: TipLoad,
    /// Distributed follower loads per element (force and moment per unit length, in B).
    pub distributed: Vec<(Vec3, Vec3)>,
    /// Gravity in the initial root frame.
    pub gravity: Vec3,
    pub newton: NewtonOptions,
    pub displacement_rule: DisplacementRule,
}

/// A converged solution at one time.
#[derive(Clone, Debug)]
pub struct BeamState {
    pub time_s: f64,
    /// Nodal unknowns, block k = `[F_k, M_k, V_{k+1}, Ω_{k+1}, g_{k+1}]`.
    pub unknowns: Vec<NodeValues>,
    pub root: RootValues,
    pub tip_components: (Vec3, Vec3),
    pub elements: Vec<ElementStep>,
    pub loads: Vec<ElementLoad>,
}

impl BeamProblem {
    /// Element loads at load factor `lambda` (distributed loads and actuation scale with it).
    pub fn element_loads(&self, lambda: f64) -> Vec<ElementLoad> {
        self.model
            .actuation
            .iter()
            .zip(self.distributed.iter())
            .map(|(a, (f, m))| ElementLoad {
                force_per_length: lambda * f,
                moment_per_length: lambda * m,
                actuation: lambda * a,
                actuation_rate: Default::default(),
            })
            .collect()
    }

    pub fn scales(&self) -> Scales<NODE_DOF> {
        let tip_speed = self.root.angular_velocity_rad_s.abs()
            * (self.model.length_m() + self.root.hub_offset_m);
        LoadScales::estimate(&self.model, tip_speed, self.gravity.norm(), &self.tip)
            .scales(self.model.length_m())
    }

    /// Deformed shape of a state in the root frame.
    pub fn shape(&self, state: &BeamState) -> DeformedShape {
        let mids: Vec<NodeValues> = state.elements.iter().map(|e| e.midpoint).collect();
        recover_shape(
            &self.model,
            &mids,
            &state.loads,
            self.model.root_section_frame(),
            self.displacement_rule,
        )
    }

    /// Σ Δ·(T + U) over the elements (Eq. 4.11's energy).
    pub fn energy(&self, state: &BeamState) -> f64 {
        self.model
            .elements
            .iter()
            .zip(state.elements.iter().zip(state.loads.iter()))
            .map(|(e, (s, l))| e.length_m * element_energy_density(e, &s.midpoint, l))
            .sum()
    }

    /// The undeformed beam at rest or in rigid rotation at time t: F = M = 0, V and Ω of the
    /// rigidly moving root frame, gravity carried along the undeformed geometry.
    pub fn rigid_state(&self, t: f64, moving: bool) -> BeamState {
        let n = self.model.element_count();
        let mut root = self
            .root
            .values(t, &self.gravity, &self.model.root_section_frame());
        if !moving {
            root.velocity = Vec3::zeros();
            root.angular_velocity = Vec3::zeros();
        }
        let root_in_hub = Vec3::new(self.root.hub_offset_m, 0.0, 0.0);
        let section = self.model.root_section_frame();
        let (w, g) = (section * root.angular_velocity, section * root.gravity);
        let unknowns = (0..n)
            .map(|k| {
                // Node k+1 in element (k+1)'s frame (the tip node in the last element's frame).
                let frame = if k + 1 < n {
                    self.model.frame_at_left[k + 1]
                } else {
                    self.model.frame_at_right(k)
                };
                let r = root_in_hub + self.model.node_position_m[k + 1];
                let mut x = NodeValues::zeros();
                x.fixed_rows_mut::<3>(VELOCITY)
                    .copy_from(&(frame.transpose() * w.cross(&r)));
                x.fixed_rows_mut::<3>(ANGULAR_VELOCITY)
                    .copy_from(&(frame.transpose() * w));
                x.fixed_rows_mut::<3>(GRAVITY)
                    .copy_from(&(frame.transpose() * g));
                x
            })
            .collect();
        let loads = self.element_loads(1.0);
        self.converged_state(
            t,
            unknowns,
            root,
            (self.tip.force, self.tip.moment),
            loads,
            None,
        )
    }

    /// Packs a converged solution with its per-element step values; `rate` from the scheme, or
    /// zero (steady).
    fn converged_state(
        &self,
        t: f64,
        unknowns: Vec<NodeValues>,
        root: RootValues,
        tip_components: (Vec3, Vec3),
        loads: Vec<ElementLoad>,
        rate: Option<(&GenAlpha, f64, &[ElementStep])>,
    ) -> BeamState {
        let elements = element_steps(
            &self.model,
            &unknowns,
            &root,
            (&tip_components.0, &tip_components.1),
            &loads,
            rate,
        );
        BeamState {
            time_s: t,
            unknowns,
            root,
            tip_components,
            elements,
            loads,
        }
    }

    /// Steady solution (`Ẋ = 0`) at time t, loads (and hub speed) applied in `load_steps`
    /// equal increments; an increment whose Newton iterations fail is halved (10 times in all
    /// at most), and after each converged increment the step grows back towards its size.
    pub fn steady(
        &self,
        t: f64,
        load_steps: usize,
        start: Option<&BeamState>,
    ) -> Result<BeamState> {
        let n = self.model.element_count();
        let scales = self.scales();
        let mut y = start.map_or_else(|| vec![NodeValues::zeros(); n], |s| s.unknowns.clone());
        let histories = vec![ElementHistory::zero(); n];
        let options = NewtonOptions {
            max_iterations: self.newton.max_iterations.max(50),
            ..self.newton
        };
        let mut reached = if start.is_some() { 1.0 } else { 0.0 };
        let full_increment = 1.0 / load_steps.max(1) as f64;
        let mut increment = full_increment;
        let mut bisections = 0;
        let mut last: Option<(RootValues, (Vec3, Vec3), Vec<ElementLoad>)> = None;
        while reached < 1.0 || last.is_none() {
            let lambda = (reached + increment).min(1.0);
            let loads = self.element_loads(lambda);
            let mut root = self
                .root
                .values(t, &self.gravity, &self.model.root_section_frame());
            root.velocity *= lambda;
            root.angular_velocity *= lambda;
            root.gravity *= lambda;
            let tip = TipLoad {
                force: lambda * self.tip.force,
                moment: lambda * self.tip.moment,
                frame: self.tip.frame,
            };
            let mut trial = y.clone();
            let mut system = BeamSystem::new(
                &self.model,
                root,
                tip,
                &loads,
                &loads,
                &histories,
                StepWeights::STEADY,
                &trial,
            );
            let outcome = newton::solve(&mut system, &mut trial, &[scales], &options);
            if outcome.converged {
                y = trial;
                reached = lambda;
                last = Some((root, system.tip_components, loads));
                increment = (2.0 * increment).min(full_increment);
            } else {
                bisections += 1;
                if bisections > 10 {
                    return Err(
                        outcome.failure(t, format!("steady solve at load factor {lambda:.4}"))
                    );
                }
                increment *= 0.5;
            }
        }
        let (root, tip_components, loads) = last.expect("at least one increment converged");
        Ok(self.converged_state(t, y, root, tip_components, loads, None))
    }
}

/// Statistics of a transient run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StepStatistics {
    pub steps: usize,
    pub newton_iterations: usize,
    pub halvings: usize,
}

/// Takes a step of `dt` by `step`; where it fails, two steps of `dt/2` in its place, and so on
/// down to `dt/2^max_halvings` (the thesis's rule, Ch. 4 §4.6, Fig. 4.6). Returns the number of
/// halvings; the error is the last failure's.
pub fn advance_halving(
    dt: f64,
    max_halvings: usize,
    step: &mut dyn FnMut(f64) -> Result<()>,
) -> Result<usize> {
    match step(dt) {
        Ok(()) => Ok(0),
        Err(_) if max_halvings > 0 => {
            let first = advance_halving(0.5 * dt, max_halvings - 1, step)?;
            let second = advance_halving(0.5 * dt, max_halvings - 1, step)?;
            Ok(1 + first + second)
        }
        Err(e) => Err(e),
    }
}

/// Time marching of one beam by the first-order generalized-α scheme, with step halving on
/// Newton failure (Ch. 4 §4.6, Fig. 4.6).
pub struct Transient<'p> {
    pub problem: &'p BeamProblem,
    pub scheme: GenAlpha,
    pub state: BeamState,
    pub statistics: StepStatistics,
    /// Bisections allowed inside one requested step.
    pub max_halvings: usize,
    /// A time-dependent tip load in place of the problem's constant one.
    tip_schedule: Option<Box<dyn Fn(f64) -> TipLoad + 'p>>,
    scales: Scales<NODE_DOF>,
    /// The step's buffers and the factored Jacobian the next step starts from.
    newton: NewtonWorkspace<NODE_DOF>,
}

impl<'p> Transient<'p> {
    pub fn new(
        problem: &'p BeamProblem,
        rho_inf: f64,
        averaging: Averaging,
        initial: BeamState,
    ) -> Self {
        Transient {
            problem,
            scheme: GenAlpha::new(rho_inf, averaging),
            state: initial,
            statistics: StepStatistics::default(),
            max_halvings: 6,
            tip_schedule: None,
            scales: problem.scales(),
            newton: NewtonWorkspace::default(),
        }
    }

    /// Replaces the problem's constant tip load by `tip(t)`.
    pub fn with_tip_schedule(mut self, tip: impl Fn(f64) -> TipLoad + 'p) -> Self {
        self.tip_schedule = Some(Box::new(tip));
        self
    }

    /// Advances by `dt`, halving the step where Newton fails.
    pub fn advance(&mut self, dt: f64) -> Result<()> {
        let max = self.max_halvings;
        let halvings = advance_halving(dt, max, &mut |h| self.try_step(h))?;
        self.statistics.halvings += halvings;
        Ok(())
    }

    fn try_step(&mut self, dt: f64) -> Result<()> {
        let p = self.problem;
        let t = self.state.time_s + dt;
        let root = p.root.values(t, &p.gravity, &p.model.root_section_frame());
        let tip = self.tip_schedule.as_ref().map_or(p.tip, |f| f(t));
        let loads = self.state.loads.clone();
        let loads_eval = self.scheme.evaluation_loads(&self.state.loads, &loads);
        let histories = self.scheme.histories(dt, &p.model, &self.state.elements);
        let weights = self.scheme.weights(dt);
        let mut y = self.state.unknowns.clone();
        let mut system = BeamSystem::new(
            &p.model,
            root,
            tip,
            &loads,
            &loads_eval,
            &histories,
            weights,
            &y,
        );
        self.newton.prepare_step(dt);
        let outcome = newton::solve_in(
            &mut self.newton,
            &mut system,
            &mut y,
            &[self.scales],
            &p.newton,
        );
        self.statistics.newton_iterations += outcome.iterations;
        if !outcome.converged {
            return Err(outcome.failure(t, format!("transient step Δt = {dt:.3e} s")));
        }
        let tip_components = system.tip_components;
        let prev = std::mem::take(&mut self.state.elements);
        self.state = p.converged_state(
            t,
            y,
            root,
            tip_components,
            loads,
            Some((&self.scheme, dt, &prev)),
        );
        self.statistics.steps += 1;
        Ok(())
    }
}

/// The root node's values of a state (in the root frame).
pub fn root_node(state: &BeamState) -> NodeValues {
    node_values(
        &state.unknowns,
        &state.root,
        &state.tip_components.0,
        &state.tip_components.1,
        0,
    )
}

