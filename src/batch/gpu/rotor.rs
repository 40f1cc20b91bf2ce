//! Blades stepped through their manoeuvre on the GPU (docs/gpu.md, "The rotor backend"): the host
//! side of `shaders/rotor.wgsl`. Lanes (blades of cases sharing one [`RotorModel`], Δt and t_end)
//! are packed structure-of-arrays; each dispatch gives every lane a list of step requests, and the
//! kernel works through them with the whole Newton solve on the GPU.
//!
//! The host keeps what needs f64 transcendental functions or the recursion: the initial
//! equilibrium ([`BladeLane::equilibrium`], once per lane), the prescribed inputs of every
//! requested time ([`BladeLane::inputs`], the actuation voltage), the halving schedule (the CPU's
//! recursive [`RotorTransient`] bisection, replayed as a queue of `(Δt, depth)` requests: the
//! same sequence of step sizes and times), and the final touches of each sample (degrees, the
//! tip twist's `atan2`). Metrics accumulate on the host from the per-step samples that come back
//! with each dispatch (`MetricAccumulator::add`, as on the CPU).
//!
//! [`RotorTransient`]: crate::solver::rotor_solver::RotorTransient

use super::layout::{
    self, flag, region_functions, row_major, LaneConstants, LaneControl, Layout, StateRegions,
    WorkRegions,
    ModelElement, ModelHub, RowMajor3, StateAero, StateElement, StateHub, StateRoot, StepOutput,
    StepRequest, STAGES, STAGE_IDLE,
};
use super::{shader, GpuContext, Precision};
use crate::batch::case::{BladeRun, Case};
use crate::batch::metrics::MetricAccumulator;
use crate::error::{Error, Result};
use crate::model::rotor::RotorModel;
use crate::physics::articulation::HubGeometry;
use crate::physics::beam::{NODE_DOF, VELOCITY};
use crate::physics::linalg::Vec3;
use crate::physics::ship_motion::ShipState;
use crate::records::BladeSample;
use crate::solver::beam_solver::StepStatistics;
use crate::solver::gen_alpha::{Averaging, GenAlpha};
use crate::solver::newton::NewtonOutcome;
use crate::solver::recovery::DisplacementRule;
use crate::solver::rotor_solver::{BladeLane, RotorState};
use crate::solver::rotor_system::HubInputs;
use rayon::prelude::*;
use std::collections::VecDeque;
use wgpu::util::DeviceExt;

/// The rotor kernel's module in `precision`: `shaders/rotor.wgsl` with everything it imports
/// and the layouts it reads.
pub fn rotor_source_in(precision: Precision) -> String {
    compose_rotor("rotor", precision, &rotor_layouts())
}

/// A module that imports `rotor`: composed, with the lane buffers' region functions.
fn compose_rotor(root: &str, precision: Precision, layouts: &[Layout]) -> String {
    shader::compose(root, precision, layouts) + &region_functions()
}

fn rotor_layouts() -> Vec<Layout> {
    [
        &super::aero::AERO_LAYOUTS[..],
        &[super::beam::NODE_LAYOUT, ROTOR_LAYOUT, STAGES],
        &layout::ROTOR_BLOCKS[..],
    ]
    .concat()
}

/// Newton tolerances f32 kernels use where a case asks for less (f32 cannot reach the f64
/// defaults of 1e-10 and 1e-8 on the scaled increment and residual). The default is the value
/// docs/gpu.md ("f32 mode") reports as measured to converge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F32Newton {
    /// Least tolerance on the scaled increment norm.
    pub tolerance: f64,
    /// Least tolerance on the scaled residual norm.
    pub residual_tolerance: f64,
}

impl Default for F32Newton {
    fn default() -> Self {
        F32Newton {
            tolerance: 1e-5,
            residual_tolerance: 1e-4,
        }
    }
}

/// Passes of the kernel's loop-budget sentinel (`params.w`); fewer come back when the step
/// spent the adapter's loop budget.
const SENTINEL_PASSES: u32 = 2;
/// The block-tridiagonal solve's blocks (block_tridiagonal.wgsl): the beam's nodal blocks, whose
/// off-diagonal blocks are nonzero in `VELOCITY..NODE_DOF` (lower) and `FORCE..VELOCITY`
/// (upper) only, as `BeamSystem::jacobian` sets them.
const BLOCK: usize = NODE_DOF;
const BLOCK_ENTRIES: usize = NODE_DOF * NODE_DOF;
const LOWER_COLUMNS_START: usize = VELOCITY;
const UPPER_COLUMNS_END: usize = VELOCITY;

/// The block-tridiagonal solve's block sizes (the buffers' blocks are in [`layout`]).
pub const ROTOR_LAYOUT: Layout =
    layout![BLOCK, BLOCK_ENTRIES, LOWER_COLUMNS_START, UPPER_COLUMNS_END];

/// The model buffer: the hub ([`ModelHub`]), then every element ([`ModelElement`]).
pub fn model_values(rotor: &RotorModel) -> Vec<f64> {
    let hub = &rotor.hub;
    let g = &hub.geometry;
    let blade = &rotor.blade;
    let n = blade.element_count();
    let stops = hub.stops.as_ref();
    let link = |l: &crate::physics::articulation::RigidLink| [l.mass_kg, l.length_m, l.radius_m];
    let model = ModelHub {
        geometry: [
            g.flap_hinge_offset_m,
            g.flap_link_length_m,
            g.lag_link_length_m,
            g.pitch_rad,
        ],
        flap_link: link(&hub.flap_link),
        lag_link: link(&hub.lag_link),
        dampers_nms: [hub.flap_damper_nms, hub.lag_damper_nms],
        hinges_free: [flag(hub.hinges.flap_free()), flag(hub.hinges.lag_free())],
        has_stops: flag(stops.is_some()),
        stop_law: stops.map_or([0.0; 4], |s| {
            [
                s.law.stiffness_n_m,
                s.law.damping_n_s_m,
                s.law.contact_arm_m,
                flag(s.law.no_pull),
            ]
        }),
        flap_stops_rad: stops.map_or([0.0; 2], |s| [s.flap.lower_rad, s.flap.upper_rad]),
        lag_stops_rad: stops.map_or([0.0; 2], |s| [s.lag.lower_rad, s.lag.upper_rad]),
        root_section_frame: row_major(&blade.root_section_frame()),
        tip_frame: row_major(&blade.frame_at_right(n - 1)),
        tip_position_m: blade.node_position_m[n].into(),
    };
    let mut out = model.values().to_vec();
    for k in 0..n {
        let e = &blade.elements[k];
        let rate = &blade.rate_matrices[k];
        let element = ModelElement {
            length_m: e.length_m,
            compliance: row_major(&e.compliance),
            inertia: row_major(&e.inertia),
            damping: row_major(&e.damping),
            curvature: e.curvature.into(),
            frame_break: row_major(&e.frame_break),
            rate_matrix: row_major(rate),
            actuation_per_volt: rotor.actuation_per_volt[k].into(),
            step_m: (blade.node_position_m[k + 1] - blade.node_position_m[k]).into(),
        };
        out.extend_from_slice(element.values());
    }
    out
}

/// Where a case's blocks lie in `aero_data` (`shaders/rotor.wgsl`'s `LANE_AERO_*`).
#[derive(Clone, Copy, Debug, Default)]
struct AeroOffsets {
    config: usize,
    airfoil: usize,
    geometry: usize,
    airwake: usize,
    loaded: usize,
    nodes: usize,
}

/// The `aero_data` of a chunk: per case with aerodynamics its config, airfoil, section
/// geometry, airwake, loaded flags and node positions (each case once); per lane its offsets
/// (None in vacuum).
fn aero_data(
    cases: &[&Case],
    precision: Precision,
) -> Result<(Vec<f64>, Vec<Option<AeroOffsets>>)> {
    // Offsets travel as floats: f32 holds integers exactly up to 2^24.
    let max_offset = match precision {
        Precision::F64 => u32::MAX as usize,
        Precision::F32 => 1 << 24,
    };
    use super::aero::{pack_aero_config, pack_airfoil, pack_airwake, pack_section_geometry};
    // Never empty: the binding needs a buffer even when no lane has aerodynamics.
    let mut data = vec![0.0];
    let mut packed: Vec<(*const Case, AeroOffsets)> = Vec::new();
    let mut offsets = Vec::with_capacity(cases.len());
    for case in cases {
        let Some(aero) = &case.inputs.aero else {
            offsets.push(None);
            continue;
        };
        let key = *case as *const Case;
        if let Some((_, o)) = packed.iter().find(|(k, _)| *k == key) {
            offsets.push(Some(*o));
            continue;
        }
        let mut block = |values: &[f64]| {
            let at = data.len();
            data.extend_from_slice(values);
            at
        };
        let blade = &case.rotor.blade;
        let o = AeroOffsets {
            config: block(&pack_aero_config(&aero.config)),
            airfoil: block(&pack_airfoil(&aero.blade.airfoil)?),
            geometry: block(&pack_section_geometry(&aero.section)),
            airwake: block(&pack_airwake(&aero.airwake)?),
            loaded: block(
                &aero
                    .blade
                    .loaded
                    .iter()
                    .map(|l| flag(*l))
                    .collect::<Vec<_>>(),
            ),
            nodes: block(
                &blade
                    .node_position_m
                    .iter()
                    .flat_map(|p| p.iter().copied())
                    .collect::<Vec<_>>(),
            ),
        };
        if data.len() > max_offset {
            return Err(Error::Gpu(format!(
                "case {}: the aerodynamic blocks of this batch pack to {} values, more than \
                 the rotor kernel's offsets reach",
                case.name,
                data.len()
            )));
        }
        packed.push((key, o));
        offsets.push(Some(o));
    }
    Ok((data, offsets))
}

/// The lane constants of one blade: scales, Newton options (tolerances at least `least`, the
/// f32 kernel's), scheme, recovery rule, the aerodynamic blocks.
fn lane_constants(
    lane: &BladeLane,
    case: &Case,
    aero: Option<AeroOffsets>,
    least: Option<F32Newton>,
) -> LaneConstants {
    let both = |part: &dyn Fn(usize) -> [f64; NODE_DOF]| -> [f64; 2 * NODE_DOF] {
        std::array::from_fn(|i| part(i / NODE_DOF)[i % NODE_DOF])
    };
    let scales = &lane.scales;
    let newton = &case.inputs.newton;
    let scheme = GenAlpha::new(case.inputs.rho_inf, case.inputs.averaging);
    let o = aero.unwrap_or_default();
    LaneConstants {
        unknown_scale: both(&|b| scales[b].unknown.into()),
        row_scale: both(&|b| scales[b].equation.map(|e| 1.0 / e).into()),
        root_load_scale: [lane.root_load_scale.0, lane.root_load_scale.1],
        tolerance: least.map_or(newton.tolerance, |l| newton.tolerance.max(l.tolerance)),
        residual_tolerance: least.map_or(newton.residual_tolerance, |l| {
            newton.residual_tolerance.max(l.residual_tolerance)
        }),
        max_iterations: newton.max_iterations as f64,
        reuse_jacobian: flag(newton.reuse_jacobian),
        alpha_m: scheme.alpha_m,
        alpha_f: scheme.alpha_f,
        gamma: scheme.gamma,
        state_averaged: flag(scheme.averaging == Averaging::StateAveraged),
        end_node_rule: flag(case.inputs.displacement_rule == DisplacementRule::EndNode),
        aero: flag(aero.is_some()),
        aero_config: o.config as f64,
        aero_airfoil: o.airfoil as f64,
        aero_geometry: o.geometry as f64,
        aero_airwake: o.airwake as f64,
        aero_loaded: o.loaded as f64,
        aero_nodes: o.nodes as f64,
    }
}

/// The state components of a converged level whose loads came from voltage `v`, `v_dot`, of a
/// blade on a hub of `geometry` (the state buffer's layout, [`layout`]).
fn state_values(state: &RotorState, v: f64, v_dot: f64, geometry: &HubGeometry) -> Vec<f64> {
    let regions = StateRegions::of(state.elements.len());
    let mut out = vec![0.0; regions.components];
    let mut put = |at: usize, values: &[f64]| out[at..at + values.len()].copy_from_slice(values);
    for (k, block) in state.unknowns.iter().enumerate() {
        put(regions.unknowns + k * NODE_DOF, block.as_slice());
    }
    for (k, e) in state.elements.iter().enumerate() {
        let element = StateElement {
            midpoint: e.midpoint.into(),
            difference: e.difference.into(),
            rate: e.rate.into(),
            spatial: e.spatial.into(),
        };
        put(regions.elements + k * StateElement::COMPONENTS, element.values());
    }
    let hub = &state.hub;
    let step = StateHub {
        angle_rate: hub.angle_rate,
        link_state: hub.eval.link_state.into(),
        link_rate: hub.eval.link_rate.into(),
        inertia_part: hub.eval.inertia_part,
        rest: hub.eval.rest,
        voltage: [v, v_dot],
    };
    put(regions.hub, step.values());
    for (k, (aero, load)) in state.aero.iter().zip(&state.loads).enumerate() {
        let element = StateAero {
            aero: *aero,
            force_per_length: load.force_per_length.into(),
            moment_per_length: load.moment_per_length.into(),
        };
        put(regions.aero + k * StateAero::COMPONENTS, element.values());
    }
    let k = &hub.eval.kinematics;
    let root = StateRoot {
        frame: row_major(&k.root_in_ship()),
        position_m: k.root_position_in_ship(geometry).into(),
    };
    put(regions.root, root.values());
    out
}

/// The request of one step of `dt` to time `inputs.time_s`, from a level where the ship was at
/// `ship_prev` (time `t_prev`) and the air took `carried` from its translation
/// (`Airwake::carried_velocity`).
fn step_request(
    attempt: &Attempt,
    inputs: &HubInputs,
    voltage: (f64, f64),
    scheme: &GenAlpha,
    (t_prev, ship_prev, carried): (f64, &ShipState, Vec3),
) -> StepRequest {
    let dt = attempt.dt;
    let w = scheme.weights(dt);
    let c_si = ship_prev.rotation_si();
    StepRequest {
        active: 1.0,
        dt_s: dt,
        full_newton: if attempt.full_newton { 1.0 } else { 0.0 },
        time_s: inputs.time_s,
        orientation: row_major(&inputs.ship.orientation),
        ship_rate_rad_s: inputs.ship.angular_velocity.into(),
        hub_velocity_m_s: inputs.ship.hub_velocity.into(),
        gravity_m_s2: inputs.gravity.into(),
        omega_rad_s: inputs.hub.omega_rad_s,
        omega_dot_rad_s2: inputs.hub.omega_dot_rad_s2,
        psi_rad: inputs.hub.psi_rad,
        stops_engaged: inputs.stops_engaged,
        voltage: [voltage.0, voltage.1],
        weights: [w.rate, w.rate_gain, w.spatial, w.state_average],
        prev_time_s: t_prev,
        prev_rotation_si: row_major(&c_si),
        prev_attitude_rad: ship_prev.attitude_rad.into(),
        prev_carried_m_s: carried.into(),
    }
}

/// The compiled `rotor_step` pipeline. Build it once per process: lavapipe compiles it for
/// minutes.
pub struct RotorKernel {
    pipeline: wgpu::ComputePipeline,
    precision: Precision,
    /// In f32, the least Newton tolerances the lanes get.
    pub f32_newton: F32Newton,
}

impl RotorKernel {
    /// The f64 kernel.
    pub fn new(ctx: &GpuContext) -> Result<RotorKernel> {
        RotorKernel::in_precision(ctx, Precision::F64)
    }

    /// The kernel in `precision` (F32 runs on adapters without `SHADER_F64`).
    pub fn in_precision(ctx: &GpuContext, precision: Precision) -> Result<RotorKernel> {
        Ok(RotorKernel {
            pipeline: ctx.compute_pipeline_in(
                precision,
                "rotor_step",
                &rotor_source_in(precision),
                "rotor_step",
            )?,
            precision,
            f32_newton: F32Newton::default(),
        })
    }

    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// The tolerance floor of its lanes (`None` in f64).
    fn least_tolerances(&self) -> Option<F32Newton> {
        (self.precision == Precision::F32).then_some(self.f32_newton)
    }
}

/// A storage buffer the host rewrites between dispatches.
fn storage(ctx: &GpuContext, precision: Precision, label: &str, data: &[f64]) -> wgpu::Buffer {
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: &precision.encode(data),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
        })
}

/// A bind group of `buffers` at the given bindings of group 0 (kernels that use only some of a
/// module's bindings get a layout with only those).
pub(crate) fn bind(
    ctx: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    buffers: &[(u32, &wgpu::Buffer)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .map(|(binding, b)| wgpu::BindGroupEntry {
            binding: *binding,
            resource: b.as_entire_binding(),
        })
        .collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &entries,
    })
}

/// `dispatches` dispatches of `pipeline` with `group` over `lanes` threads, in one submission.
pub(crate) fn run_pipeline(
    ctx: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    group: &wgpu::BindGroup,
    lanes: usize,
    dispatches: usize,
) -> Result<()> {
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, group, &[]);
        for _ in 0..dispatches {
            pass.dispatch_workgroups((lanes as u32).div_ceil(super::WORKGROUP_SIZE), 1, 1);
        }
    }
    ctx.queue.submit([encoder.finish()]);
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(Error::Gpu(format!("dispatch: {e}"))),
        None => Ok(()),
    }
}

/// One step to try: its Δt, its halving depth, and whether it is the full-Newton retry of a
/// failed modified-Newton solve (newton.rs `solve_in`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Attempt {
    dt: f64,
    depth: usize,
    full_newton: bool,
    /// Newton iterations of this step's earlier attempts (the CPU's outcome counts them all).
    earlier_iterations: usize,
}

impl Attempt {
    fn first(dt: f64, depth: usize) -> Attempt {
        Attempt {
            dt,
            depth,
            full_newton: false,
            earlier_iterations: 0,
        }
    }
}

/// One lane's host side: the CPU's halving recursion and Newton's retries as a queue of steps.
#[derive(Clone)]
struct Schedule {
    queue: VecDeque<Attempt>,
    /// Time of the last converged level.
    time_s: f64,
    /// Requested steps started so far.
    step: usize,
}

/// One request of a dispatch: its step, and what the host needs to finish its sample.
struct Planned {
    attempt: Attempt,
    /// The requested step this sub-step completes, if it is that step's last.
    completes: Option<usize>,
    inputs: HubInputs,
    voltage_v: f64,
    /// Time of the level the step starts from.
    t_prev: f64,
}

impl Schedule {
    /// The next step to try, starting requested step `step + 1` when the queue is empty.
    fn next(&mut self, steps: usize, dt: f64) -> Option<(Attempt, Option<usize>)> {
        if self.queue.is_empty() {
            if self.step == steps {
                return None;
            }
            self.step += 1;
            self.queue.push_back(Attempt::first(dt, 0));
        }
        let attempt = self.queue.pop_front()?;
        let completes = self.queue.is_empty().then_some(self.step);
        Some((attempt, completes))
    }
}

/// A lane in flight.
struct LaneRun<'c> {
    lane: BladeLane<'c>,
    case: &'c Case,
    blade: usize,
    scheme: GenAlpha,
    schedule: Schedule,
    run: BladeRun,
    planned: Vec<Planned>,
    /// Planned requests whose outputs have been taken.
    absorbed: usize,
    /// Newton failed after all halvings (the CPU's error, `Error::Convergence`), or a stage ran
    /// past the adapter's loop budget (`Error::Gpu`, from [`LaneRun::absorb`]).
    failure: Option<Error>,
}

impl LaneRun<'_> {
    /// Up to `count` requests, assuming each converges.
    fn plan(&mut self, count: usize) {
        let mut schedule = self.schedule.clone();
        self.planned.clear();
        while self.planned.len() < count {
            let Some((attempt, completes)) = schedule.next(self.case.steps(), self.case.dt_s)
            else {
                break;
            };
            let t = schedule.time_s + attempt.dt;
            let inputs = self.lane.inputs(t);
            let voltage = self.case.inputs.actuation.at(t, &inputs.hub);
            self.planned.push(Planned {
                attempt,
                completes,
                inputs,
                voltage_v: voltage.v,
                t_prev: schedule.time_s,
            });
            schedule.time_s = t;
        }
    }

    /// The planned requests, then inactive ones up to `count`.
    fn requests(&self, count: usize) -> Vec<f64> {
        let mut out = vec![0.0; count * StepRequest::COMPONENTS];
        for (j, p) in self.planned.iter().enumerate() {
            let v_dot = self
                .case
                .inputs
                .actuation
                .at(p.inputs.time_s, &p.inputs.hub)
                .v_dot_v_s;
            let ship_prev = self.case.inputs.ship.at(p.t_prev);
            let carried = self
                .case
                .inputs
                .aero
                .as_ref()
                .map_or_else(Vec3::zeros, |a| a.airwake.carried_velocity(&ship_prev));
            let request = step_request(
                &p.attempt,
                &p.inputs,
                (p.voltage_v, v_dot),
                &self.scheme,
                (p.t_prev, &ship_prev, carried),
            );
            out[j * StepRequest::COMPONENTS..(j + 1) * StepRequest::COMPONENTS]
                .copy_from_slice(request.values());
        }
        out
    }

    /// Takes the outputs of planned requests `absorbed..upto` in order (`output(j)`):
    /// converged ones advance the schedule and give samples; the first failure is halved, or
    /// fails the lane.
    fn absorb(
        &mut self,
        output: impl Fn(usize) -> StepOutput,
        upto: usize,
        precision: Precision,
    ) -> Result<()> {
        let steps = self.case.steps();
        let big = precision.big();
        let from = std::mem::replace(&mut self.absorbed, upto);
        for (j, p) in self.planned.iter().enumerate().take(upto).skip(from) {
            let next = self.schedule.next(steps, self.case.dt_s);
            debug_assert_eq!(next.map(|n| n.0), Some(p.attempt));
            let Attempt {
                dt,
                depth,
                full_newton,
                earlier_iterations,
            } = p.attempt;
            let infinite = |x: f64| if x >= big { f64::INFINITY } else { x };
            let o = output(j);
            let outcome = NewtonOutcome {
                converged: o.converged != 0.0,
                iterations: o.iterations as usize,
                residual: infinite(o.residual),
                increment: infinite(o.increment),
            };
            let t = self.schedule.time_s + dt;
            if o.sentinel != f64::from(SENTINEL_PASSES) {
                return Err(Error::Gpu(format!(
                    "case {}, blade {}: a stage of the rotor step to t = {t:.6} s (one Newton \
                     pass) ran past the adapter's loop budget (llvmpipe: 65535 loop iterations \
                     per invocation, all loops together), so its results are void; this rotor \
                     model is too large for this adapter: use a hardware GPU or the CPU backend",
                    self.case.name, self.blade
                )));
            }
            let statistics: &mut StepStatistics = &mut self.run.statistics;
            statistics.newton_iterations += outcome.iterations;
            if !outcome.converged {
                // solve_in's retries before the step is halved: a failed solve from kept
                // factors again from a fresh Jacobian (the kernel left none), a failed modified
                // solve again by full Newton.
                let retry = Attempt {
                    earlier_iterations: earlier_iterations + outcome.iterations,
                    ..p.attempt
                };
                if o.from_kept_factors != 0.0 {
                    self.schedule.queue.push_front(retry);
                    return Ok(());
                }
                if !full_newton && self.case.inputs.newton.reuse_jacobian {
                    self.schedule.queue.push_front(Attempt {
                        full_newton: true,
                        ..retry
                    });
                    return Ok(());
                }
                if depth < self.case.max_halvings {
                    statistics.halvings += 1;
                    let half = Attempt::first(0.5 * dt, depth + 1);
                    self.schedule.queue.push_front(half);
                    self.schedule.queue.push_front(half);
                    return Ok(());
                }
                let outcome = NewtonOutcome {
                    iterations: retry.earlier_iterations,
                    ..outcome
                };
                return Err(outcome.failure(t, format!("rotor step Δt = {dt:.3e} s")));
            }
            statistics.steps += 1;
            self.schedule.time_s = t;
            if let Some(step) = p.completes {
                let pct = 100.0 / self.lane.rotor.radius_m;
                let [twist_sin, twist_cos] = o.tip_twist_sin_cos;
                let sample = BladeSample {
                    time_s: t,
                    hub_speed_rad_s: p.inputs.hub.omega_rad_s,
                    azimuth_rad: p.inputs.hub.psi_rad,
                    tip_total_pct_r: pct * o.tip_total_m,
                    tip_elastic_pct_r: pct * o.tip_elastic_m,
                    flap_angle_deg: o.flap_angle_rad.to_degrees(),
                    lag_angle_deg: o.lag_angle_rad.to_degrees(),
                    flap_link_force_n: o.flap_link_force_n,
                    root_force_n: o.root_force_n,
                    root_moment_nm: o.root_moment_nm,
                    tip_twist_deg: twist_sin.atan2(twist_cos).to_degrees(),
                    voltage_v: p.voltage_v,
                    stop_penetration_m: o.stop_penetration_m,
                };
                self.run.accumulator.add(&sample);
                if step % self.case.history_every == 0 || step == steps {
                    self.run.samples.push(sample);
                }
            }
        }
        Ok(())
    }

    /// Takes a batch's outputs (`output(j)`) and the lane's place in it (`control`):
    /// the requests it finished, and the one it failed if it stopped there. Returns the place to
    /// go on from in the next batch, or `None` when the lane is done with its batch (the next
    /// plan starts from zero).
    fn take_batch(
        &mut self,
        output: impl Fn(usize) -> StepOutput,
        control: LaneControl,
        precision: Precision,
    ) -> Option<LaneControl> {
        if self.absorbed == self.planned.len() {
            return None;
        }
        let idle = control.stage == STAGE_IDLE as f64;
        let request = control.request as usize;
        // An idle lane ended its batch at request `request`: done with all, or failed there.
        let upto = if idle {
            (request + 1).min(self.planned.len())
        } else {
            request
        };
        if let Err(e) = self.absorb(output, upto, precision) {
            self.failure = Some(e);
        }
        // A lane that stopped right after its last request is done with its batch too.
        if idle || self.failure.is_some() || self.absorbed == self.planned.len() {
            self.absorbed = self.planned.len();
            return None;
        }
        Some(control)
    }

    fn finished(&self) -> bool {
        self.schedule.queue.is_empty() && self.schedule.step == self.case.steps()
    }

    fn past_loop_budget(&self) -> bool {
        matches!(self.failure, Some(Error::Gpu(_)))
    }

    /// The lane's run, or why it failed.
    fn result(self) -> Result<BladeRun> {
        match self.failure {
            Some(e) => Err(e),
            None => Ok(self.run),
        }
    }
}

/// Structure of arrays: component `c` of lane `l` at `c·lanes + l`.
fn soa<V: AsRef<[f64]>>(per_lane: &[V], components: usize) -> Vec<f64> {
    let lanes = per_lane.len();
    let mut out = vec![0.0; components * lanes];
    for (l, values) in per_lane.iter().enumerate() {
        for (c, v) in values.as_ref().iter().enumerate() {
            out[c * lanes + l] = *v;
        }
    }
    out
}

/// How a group is cut into batches and dispatches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chunking {
    /// Most lanes per dispatch (further capped by the adapter's binding limit).
    pub max_lanes: usize,
    /// Step requests per lane per batch (results come back once per batch).
    pub requests_per_batch: usize,
    /// `None`: an invocation runs through its lane's requests, one dispatch per batch.
    /// `Some(d)`: an invocation runs one stage of a step (its start, one Newton pass, its end)
    /// and a batch is `d` dispatches, so that a driver's loop budget per invocation (llvmpipe)
    /// need only cover one stage; a lane still inside its requests goes on in the next batch.
    pub staged_dispatches: Option<usize>,
}

impl Default for Chunking {
    fn default() -> Self {
        Chunking {
            max_lanes: usize::MAX,
            requests_per_batch: 200,
            staged_dispatches: None,
        }
    }
}

impl Chunking {
    /// One stage per dispatch, `dispatches` per batch, with enough requests that no lane runs
    /// out of them within a batch (a step takes at least three stages).
    pub fn staged(dispatches: usize) -> Chunking {
        Chunking {
            requests_per_batch: dispatches / 3 + 1,
            staged_dispatches: Some(dispatches),
            ..Chunking::default()
        }
    }

    fn dispatches(&self) -> usize {
        self.staged_dispatches.unwrap_or(1)
    }

    /// `pacing.x`: the stages one invocation may run.
    fn pacing(&self) -> u32 {
        if self.staged_dispatches.is_some() {
            1
        } else {
            u32::MAX
        }
    }
}

/// Blades `(case, blade index)` of cases that share one rotor model, Δt and t_end, from their
/// equilibria to t_end. Results are in the order of `lanes`.
pub fn run_lanes(
    ctx: &GpuContext,
    kernel: &RotorKernel,
    lanes: &[(&Case, usize)],
    chunking: Chunking,
) -> Vec<Result<BladeRun>> {
    let mut results: Vec<Option<Result<BladeRun>>> = (0..lanes.len()).map(|_| None).collect();
    let Some(&(first, _)) = lanes.first() else {
        return Vec::new();
    };
    let n = first.rotor.blade.element_count();
    let per_lane = WorkRegions::of(n).components.max(
        chunking.requests_per_batch * StepRequest::COMPONENTS.max(StepOutput::COMPONENTS)
            + LaneControl::COMPONENTS,
    );
    let max_lanes = ctx.max_lanes(per_lane).min(chunking.max_lanes).max(1);
    let model = ctx.upload_in(kernel.precision, "rotor model", &model_values(&first.rotor));
    let indices: Vec<usize> = (0..lanes.len()).collect();
    let mut alone = Vec::new();
    for chunk in indices.chunks(max_lanes) {
        let started: Vec<_> = chunk
            .par_iter()
            .map(|&i| (i, start_lane(lanes[i].0, lanes[i].1)))
            .collect();
        let mut running = Vec::new();
        for (i, start) in started {
            match start {
                Err(e) => results[i] = Some(Err(e)),
                Ok((state, run)) => running.push((i, state, run)),
            }
        }
        if running.is_empty() {
            continue;
        }
        if let Err(e) = run_chunk(ctx, kernel, &model, n, &mut running, chunking) {
            for (i, _, _) in &running {
                results[*i] = Some(Err(Error::Gpu(e.to_string())));
            }
            continue;
        }
        let shared = running.len() > 1;
        for (i, _, lane) in running {
            // llvmpipe counts its loop budget per SIMD vector, over the paths of all its lanes
            // (docs/gpu.md, "lavapipe"): a lane that ran out beside lanes in other stages runs
            // again alone, where only its own loops count.
            if shared && lane.past_loop_budget() {
                alone.push(i);
                continue;
            }
            results[i] = Some(lane.result());
        }
    }
    for i in alone {
        results[i] = run_lanes(ctx, kernel, &lanes[i..=i], chunking).pop();
    }
    results
        .into_iter()
        .map(|r| r.expect("every lane has a result"))
        .collect()
}

/// Blade `blade` of `case` at its equilibrium: its packed state and its host side.
fn start_lane(case: &Case, blade: usize) -> Result<(Vec<f64>, LaneRun<'_>)> {
    let lane = BladeLane::new(&case.rotor, &case.inputs, blade);
    let initial = case.initial_state(&lane)?;
    let mut run = BladeRun {
        samples: Vec::new(),
        statistics: StepStatistics::default(),
        accumulator: MetricAccumulator::from_time(case.metrics_from_s),
    };
    let first_sample = lane.sample(&initial);
    run.accumulator.add(&first_sample);
    run.samples.push(first_sample);
    let voltage = case.inputs.actuation.at(0.0, &initial.inputs.hub);
    let state = state_values(
        &initial,
        voltage.v,
        voltage.v_dot_v_s,
        &case.rotor.hub.geometry,
    );
    Ok((
        state,
        LaneRun {
            scheme: GenAlpha::new(case.inputs.rho_inf, case.inputs.averaging),
            lane,
            case,
            blade,
            schedule: Schedule {
                queue: VecDeque::new(),
                time_s: initial.time_s,
                step: 0,
            },
            run,
            planned: Vec::new(),
            absorbed: 0,
            failure: None,
        },
    ))
}

/// The twin check of the assembly and the Newton solve: one lane run as [`run_lanes`] runs it,
/// and its work memory at the end (`y`, residual, increment, element histories, the scaled and
/// factored Jacobian bands, pivots; offsets as [`WorkRegions`]). With
/// `t_end = Δt`, no halvings and `max_iterations` cut short, it holds the first step's Newton
/// state after that many iterations.
#[cfg(feature = "internals")]
pub fn lane_work(
    ctx: &GpuContext,
    kernel: &RotorKernel,
    chunking: Chunking,
    case: &Case,
    blade: usize,
) -> Result<(Result<BladeRun>, Vec<f64>)> {
    let n = case.rotor.blade.element_count();
    let model = ctx.upload_in(kernel.precision, "rotor model", &model_values(&case.rotor));
    let (state, run) = start_lane(case, blade)?;
    let mut running = vec![(0, state, run)];
    let work = run_chunk(ctx, kernel, &model, n, &mut running, chunking)?;
    let work = ctx.read_in(kernel.precision, &work)?;
    let (_, _, lane) = running.pop().expect("one lane");
    Ok((lane.result(), work))
}

type Running<'c> = Vec<(usize, Vec<f64>, LaneRun<'c>)>;

/// Dispatches one chunk of lanes (each with its packed initial state) until each has finished or
/// failed; returns the work buffer.
fn run_chunk(
    ctx: &GpuContext,
    kernel: &RotorKernel,
    model: &wgpu::Buffer,
    n: usize,
    running: &mut Running<'_>,
    chunking: Chunking,
) -> Result<wgpu::Buffer> {
    let lanes = running.len();
    let count = chunking.requests_per_batch;
    let cases: Vec<&Case> = running.iter().map(|(_, _, r)| r.case).collect();
    let precision = kernel.precision;
    let (aero_values, offsets) = aero_data(&cases, precision)?;
    let least = kernel.least_tolerances();
    let constants: Vec<LaneConstants> = running
        .iter()
        .zip(offsets)
        .map(|((_, _, r), o)| lane_constants(&r.lane, r.case, o, least))
        .collect();
    let constants: Vec<&[f64]> = constants.iter().map(LaneConstants::values).collect();
    let aero = ctx.upload_in(precision, "rotor aero data", &aero_values);
    let states: Vec<Vec<f64>> = running.iter().map(|(_, s, _)| s.clone()).collect();
    let params = ctx.upload_params(
        "rotor params",
        [lanes as u32, n as u32, count as u32, SENTINEL_PASSES],
    );
    let pacing = ctx.upload_params("rotor pacing", [chunking.pacing(), 0, 0, 0]);
    let lane_buffer = ctx.upload_in(
        precision,
        "rotor lanes",
        &soa(&constants, LaneConstants::COMPONENTS),
    );
    let state = storage(
        ctx,
        precision,
        "rotor state",
        &soa(&states, StateRegions::of(n).components),
    );
    let work = storage(
        ctx,
        precision,
        "rotor work",
        &vec![0.0; WorkRegions::of(n).components * lanes],
    );
    let requests = storage(
        ctx,
        precision,
        "rotor requests",
        &vec![0.0; count * StepRequest::COMPONENTS * lanes],
    );
    let outputs = ctx.output_in(
        precision,
        "rotor outputs",
        (count * StepOutput::COMPONENTS + LaneControl::COMPONENTS) * lanes,
    );
    let control_at = count * StepOutput::COMPONENTS * lanes;
    let mut control = vec![0.0; LaneControl::COMPONENTS * lanes];
    let group = bind(
        ctx,
        &kernel.pipeline,
        &[
            (0, &params),
            (1, model),
            (2, &lane_buffer),
            (3, &requests),
            (4, &state),
            (5, &work),
            (6, &outputs),
            (9, &aero),
            (10, &pacing),
        ],
    );
    // The host's share of a batch (inputs at every requested time, samples and metrics) runs on
    // all cores, a lane per task, so that it keeps up with the GPU.
    loop {
        let packed: Vec<Vec<f64>> = running
            .par_iter_mut()
            .map(|(_, _, run)| {
                if run.absorbed == run.planned.len() {
                    run.planned.clear();
                    run.absorbed = 0;
                    if run.failure.is_none() && !run.finished() {
                        run.plan(count);
                    }
                }
                run.requests(count)
            })
            .collect();
        if running
            .iter()
            .all(|(_, _, run)| run.absorbed == run.planned.len())
        {
            return Ok(work);
        }
        ctx.queue.write_buffer(
            &requests,
            0,
            &precision.encode(&soa(&packed, count * StepRequest::COMPONENTS)),
        );
        ctx.queue.write_buffer(
            &outputs,
            (control_at * precision.bytes()) as u64,
            &precision.encode(&control),
        );
        run_pipeline(ctx, &kernel.pipeline, &group, lanes, chunking.dispatches())?;
        let out = ctx.read_in(precision, &outputs)?;
        let places: Vec<Option<LaneControl>> = running
            .par_iter_mut()
            .enumerate()
            .map(|(l, (_, _, run))| {
                let output = |j: usize| {
                    let at = j * StepOutput::COMPONENTS * lanes;
                    StepOutput::from_components(|c| out[at + c * lanes + l])
                };
                let place = LaneControl::from_components(|c| out[control_at + c * lanes + l]);
                run.take_batch(output, place, precision)
            })
            .collect();
        for (l, place) in places.into_iter().enumerate() {
            let values = place
                .as_ref()
                .map_or(&[0.0; LaneControl::COMPONENTS][..], |p| p.values());
            for (c, v) in values.iter().enumerate() {
                control[c * lanes + l] = *v;
            }
        }
    }
}

gpu_block! {
    /// One lane of the hub twin check (`shaders/rotor_twin.wgsl`): the arguments of the
    /// articulation, stop and hub functions it calls.
    pub struct HubTwinIn => HUB_TWIN_IN_COMPONENTS {
        /// `sin_cos`'s argument.
        angle_rad: f64 => HUB_TWIN_IN_ANGLE,
        /// `HubGeometry` in field order.
        geometry: [f64; 4] => HUB_TWIN_IN_GEOMETRY,
        /// `ShipFrame`: orientation, angular velocity, hub velocity.
        orientation: RowMajor3 => HUB_TWIN_IN_ORIENTATION,
        ship_rate_rad_s: [f64; 3] => HUB_TWIN_IN_SHIP_RATE,
        hub_velocity_m_s: [f64; 3] => HUB_TWIN_IN_HUB_VELOCITY,
        /// `HingeState` in field order.
        hinge: [f64; 6] => HUB_TWIN_IN_HINGE,
        link_rate: [f64; 12] => HUB_TWIN_IN_LINK_RATE,
        /// `LinkLoads` in field order.
        link_loads: [f64; 12] => HUB_TWIN_IN_LINK_LOADS,
        gravity_m_s2: [f64; 3] => HUB_TWIN_IN_GRAVITY,
        /// `StopLaw` less `no_pull` (odd lanes), `StopPair`, then the stop angle, rate and
        /// engagement.
        stop_law: [f64; 3] => HUB_TWIN_IN_STOP_LAW,
        stop_pair: [f64; 2] => HUB_TWIN_IN_STOP_PAIR,
        stop_contact: [f64; 3] => HUB_TWIN_IN_STOP_CONTACT,
        stops_engaged: f64 => HUB_TWIN_IN_STOPS_ENGAGED,
        /// The hub's nodal block, `HubHistory` field by field, `StepWeights` in field order.
        block: [f64; NODE_DOF] => HUB_TWIN_IN_BLOCK,
        angle_rate_offset: [f64; 2] => HUB_TWIN_IN_ANGLE_RATE_OFFSET,
        link_rate_offset: [f64; 12] => HUB_TWIN_IN_LINK_RATE_OFFSET,
        kinematic_offset: [f64; 2] => HUB_TWIN_IN_KINEMATIC_OFFSET,
        dynamic_offset: [f64; 2] => HUB_TWIN_IN_DYNAMIC_OFFSET,
        weights: [f64; 4] => HUB_TWIN_IN_WEIGHTS,
    }
}

gpu_block! {
    /// What one lane of the hub twin check returns, a field per quantity compared.
    pub struct HubTwinOut => HUB_TWIN_OUT_COMPONENTS {
        sin_cos: [f64; 2] => HUB_TWIN_OUT_SIN_COS,
        /// Hub, flap, lag and root frames, row-major.
        link_frames: [f64; 36] => HUB_TWIN_OUT_LINK_FRAMES,
        /// Angular and centre-of-mass velocities of the flap and lag links, the root's velocity
        /// and angular velocity.
        link_velocities: [f64; 18] => HUB_TWIN_OUT_LINK_VELOCITIES,
        /// The root frame in ship axes (row-major), the gravity at the root, the root position.
        root: [f64; 15] => HUB_TWIN_OUT_ROOT,
        /// The hinges' rate and rest forces, the flap hinge reaction.
        hinge_forces: [f64; 7] => HUB_TWIN_OUT_HINGE_FORCES,
        /// Moment and penetration.
        stop_contact: [f64; 2] => HUB_TWIN_OUT_STOP_CONTACT,
        /// `evaluate_hub`'s root values, inertia part and rest, then `hub_residual`.
        hub: [f64; 13 + NODE_DOF] => HUB_TWIN_OUT_HUB,
        /// 1 when the three-block system factored.
        solved: f64 => HUB_TWIN_OUT_SOLVED,
    }
}

/// The hub twin check's three-block system in its work: the lower, diagonal and upper bands
/// (column-major nodal blocks), the pivots, the right-hand side (solved in place).
pub const HUB_TWIN_BLOCKS: usize = 3;
pub const HUB_TWIN_WORK_LOWER: usize = 0;
pub const HUB_TWIN_WORK_DIAGONAL: usize = HUB_TWIN_BLOCKS * BLOCK_ENTRIES;
pub const HUB_TWIN_WORK_UPPER: usize = 2 * HUB_TWIN_BLOCKS * BLOCK_ENTRIES;
pub const HUB_TWIN_WORK_PIVOTS: usize = 3 * HUB_TWIN_BLOCKS * BLOCK_ENTRIES;
pub const HUB_TWIN_WORK_RHS: usize = HUB_TWIN_WORK_PIVOTS + HUB_TWIN_BLOCKS * BLOCK;
pub const HUB_TWIN_WORK: usize = HUB_TWIN_WORK_RHS + HUB_TWIN_BLOCKS * BLOCK;
const HUB_TWIN_WORK_LAYOUT: Layout = layout![
    HUB_TWIN_BLOCKS,
    HUB_TWIN_WORK_LOWER,
    HUB_TWIN_WORK_DIAGONAL,
    HUB_TWIN_WORK_UPPER,
    HUB_TWIN_WORK_PIVOTS,
    HUB_TWIN_WORK_RHS,
];

/// The compiled `rotor_twin` pipeline: the articulation, stop, hub and block-tridiagonal twins
/// on per-lane random inputs.
pub struct RotorTwinKernel {
    pipeline: wgpu::ComputePipeline,
}

/// Per lane, the twin outputs and the work values after the solve.
pub type TwinOutputs = (Vec<HubTwinOut>, Vec<Vec<f64>>);

/// The `rotor_twin` module: the rotor kernel's with the twin entry point.
pub fn rotor_twin_source() -> String {
    let layouts = [
        &rotor_layouts()[..],
        &[HubTwinIn::LAYOUT, HubTwinOut::LAYOUT, HUB_TWIN_WORK_LAYOUT],
    ]
    .concat();
    compose_rotor("rotor_twin", Precision::F64, &layouts)
}

impl RotorTwinKernel {
    pub fn new(ctx: &GpuContext) -> Result<RotorTwinKernel> {
        Ok(RotorTwinKernel {
            pipeline: ctx.compute_pipeline("rotor_twin", &rotor_twin_source(), "rotor_twin")?,
        })
    }

    /// Runs the twins: per lane its inputs and its [`HUB_TWIN_WORK`] work values (the system
    /// to solve); returns per lane the outputs and the work after the solve. `model` is
    /// [`model_values`] of the rotor whose hub the hub twins use.
    pub fn evaluate(
        &self,
        ctx: &GpuContext,
        model: &[f64],
        inputs: &[HubTwinIn],
        work: &[Vec<f64>],
    ) -> Result<TwinOutputs> {
        let lanes = inputs.len();
        let params = ctx.upload_params("twin params", [lanes as u32, 0, 0, 0]);
        let model = ctx.upload_f64("twin model", model);
        let inputs: Vec<&[f64]> = inputs.iter().map(HubTwinIn::values).collect();
        let input = ctx.upload_f64("twin inputs", &soa(&inputs, HubTwinIn::COMPONENTS));
        let work_buffer = storage(ctx, Precision::F64, "twin work", &soa(work, HUB_TWIN_WORK));
        let output = ctx.output_f64("twin outputs", HubTwinOut::COMPONENTS * lanes);
        let group = bind(
            ctx,
            &self.pipeline,
            &[
                (0, &params),
                (1, &model),
                (5, &work_buffer),
                (7, &input),
                (8, &output),
            ],
        );
        run_pipeline(ctx, &self.pipeline, &group, lanes, 1)?;
        let out = ctx.read_f64(&output)?;
        let outputs = (0..lanes)
            .map(|l| HubTwinOut::from_components(|c| out[c * lanes + l]))
            .collect();
        let work = ctx.read_f64(&work_buffer)?;
        let work = (0..lanes)
            .map(|l| (0..HUB_TWIN_WORK).map(|c| work[c * lanes + l]).collect())
            .collect();
        Ok((outputs, work))
    }
}
