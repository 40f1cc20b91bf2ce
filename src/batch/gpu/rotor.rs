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

use super::{shader_source, to_f32, wgsl_constants, GpuContext, Layout, Precision, LINALG_WGSL};
use crate::batch::case::{BladeRun, Case};
use crate::batch::gpu::beam::BEAM_WGSL;
use crate::batch::metrics::MetricAccumulator;
use crate::error::{Error, Result};
use crate::model::rotor::RotorModel;
use crate::physics::aero::AeroState;
use crate::physics::articulation::HubGeometry;
use crate::physics::beam::{NODE_DOF, VELOCITY};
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

pub const ARTICULATION_WGSL: &str = include_str!("../../../shaders/articulation.wgsl");
pub const STOPS_WGSL: &str = include_str!("../../../shaders/stops.wgsl");
pub const BLOCK_TRIDIAGONAL_WGSL: &str = include_str!("../../../shaders/block_tridiagonal.wgsl");
pub const ROTOR_WGSL: &str = include_str!("../../../shaders/rotor.wgsl");
/// The twin-check entry point `rotor_twin` (appended to [`rotor_source`]).
pub const ROTOR_TWIN_WGSL: &str = include_str!("../../../shaders/rotor_twin.wgsl");

/// The rotor kernel's module: the layout constants and every shader it needs, in dependency
/// order.
pub fn rotor_source() -> String {
    let layouts = [
        &super::aero::AERO_LAYOUTS[..],
        &[super::beam::NODE_LAYOUT, ROTOR_LAYOUT],
    ]
    .concat();
    shader_source(&[
        &wgsl_constants(&layouts),
        LINALG_WGSL,
        super::aero::MATH_WGSL,
        super::aero::AERO_WGSL,
        super::aero::AIRWAKE_WGSL,
        BEAM_WGSL,
        ARTICULATION_WGSL,
        STOPS_WGSL,
        BLOCK_TRIDIAGONAL_WGSL,
        ROTOR_WGSL,
    ])
}

/// math.wgsl's functions for f32 kernels: the WGSL built-ins (f32 ones are exact enough on every
/// adapter; math.wgsl's f64 scalings by 2^±512 do not fit f32). Spelled in f64 for [`to_f32`].
const MATH_F32_WGSL: &str = "
fn sin_cos(x: f64) -> vec2<f64> { return vec2<f64>(sin(x), cos(x)); }
fn exp_f64(x: f64) -> f64 { return exp(x); }
fn log_f64(x: f64) -> f64 { return log(x); }
fn pow_f64(x: f64, y: f64) -> f64 {
    let p = exp_f64(y * log_f64(select(x, 1.0lf, x <= 0.0lf)));
    return select(select(p, 0.0lf, x <= 0.0lf), 1.0lf, y == 0.0lf);
}
fn atan_f64(x: f64) -> f64 { return atan(x); }
fn atan2_f64(y: f64, x: f64) -> f64 {
    if y == 0.0lf {
        return select(y, 3.14159265358979lf, x < 0.0lf);
    }
    return atan2(y, x);
}
";

/// rotor.wgsl's constants beyond f32's range and their f32 values.
const F32_CONSTANTS: [(&str, &str); 2] = [
    (
        "const F64_MAX: f64 = 1.7976931348623157e308lf;",
        "const F64_MAX: f64 = 3.4028234663852886e38lf;",
    ),
    ("const BIG: f64 = 1.0e300lf;", "const BIG: f64 = 1.0e30lf;"),
];

/// The rotor kernel's module in f32 ([`Precision::F32`]): [`rotor_source`] with math.wgsl's
/// functions replaced by the built-ins ([`MATH_F32_WGSL`]), the constants beyond f32's range by
/// f32 ones ([`F32_CONSTANTS`]), then every `f64` as `f32` ([`to_f32`]).
pub fn rotor_source_f32() -> String {
    let mut source = rotor_source().replace(super::aero::MATH_WGSL, MATH_F32_WGSL);
    for (f64_line, f32_line) in F32_CONSTANTS {
        debug_assert!(source.contains(f64_line), "rotor.wgsl lacks {f64_line}");
        source = source.replace(f64_line, f32_line);
    }
    to_f32(&source)
}

/// The kernel source of `precision`.
pub fn rotor_source_in(precision: Precision) -> String {
    match precision {
        Precision::F64 => rotor_source(),
        Precision::F32 => rotor_source_f32(),
    }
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

// Layouts: those the host and rotor.wgsl share reach the shader through [`ROTOR_LAYOUT`]; the
// shader-internal offsets of the model and state blocks are declared in rotor.wgsl alone.
const MODEL_ELEMENTS: usize = 45;
const ELEMENT_STRIDE: usize = 355;
const LANE_COMPONENTS: usize = 108;
pub(crate) const REQUEST_COMPONENTS: usize = 47;
pub(crate) const OUTPUT_COMPONENTS: usize = 19;
const OUTPUT_SAMPLE: usize = 4;
const OUTPUT_SENTINEL: usize = 18;
/// Passes of the kernel's loop-budget sentinel (`params.w`); fewer come back when the step
/// spent the adapter's loop budget.
const SENTINEL_PASSES: u32 = 2;
/// Values ≥ this come back from the kernel as +∞ (WGSL has no infinity literal): rotor.wgsl's
/// `BIG` of each precision.
fn big(precision: Precision) -> f64 {
    match precision {
        Precision::F64 => 1.0e300,
        Precision::F32 => 1.0e30,
    }
}

/// f64 components per lane of the state buffer for a beam of `n` elements.
fn state_components(n: usize) -> usize {
    (n + 1) * NODE_DOF + 60 * n + 32 + 23 * n + 12
}

/// f64 components per lane of the work buffer: y, residual, increment, histories, the three
/// Jacobian bands, pivots, the recovered shape (12 per node), the aerodynamic loads, slopes,
/// references and advanced states (65 per element).
pub(crate) fn work_components(n: usize) -> usize {
    let blocks = n + 1;
    3 * blocks * NODE_DOF
        + 30 * n
        + 3 * blocks * NODE_DOF * NODE_DOF
        + blocks * NODE_DOF
        + 12 * blocks
        + 65 * n
}

/// Per lane after the requests' outputs: the stage, the request and the Newton solve's
/// progress (rotor.wgsl's `CONTROL_*`); all zero is the start of the batch's first request.
const CONTROL_COMPONENTS: usize = 12;
const CONTROL_STAGE: usize = 0;
const CONTROL_REQUEST: usize = 1;
/// The stage of a lane with nothing left to do in its batch.
const STAGE_IDLE: usize = 3;

/// The block-tridiagonal solve's blocks (block_tridiagonal.wgsl): the beam's nodal blocks, whose
/// off-diagonal blocks are nonzero in `VELOCITY..NODE_DOF` (lower) and `FORCE..VELOCITY`
/// (upper) only, as `BeamSystem::jacobian` sets them.
const BLOCK: usize = NODE_DOF;
const BLOCK_ENTRIES: usize = NODE_DOF * NODE_DOF;
const LOWER_COLUMNS_START: usize = VELOCITY;
const UPPER_COLUMNS_END: usize = VELOCITY;

/// The rotor kernel's buffer offsets that the host packs and reads by.
pub const ROTOR_LAYOUT: Layout = layout![
    MODEL_ELEMENTS,
    ELEMENT_STRIDE,
    REQUEST_COMPONENTS,
    OUTPUT_COMPONENTS,
    OUTPUT_SAMPLE,
    OUTPUT_SENTINEL,
    CONTROL_STAGE,
    CONTROL_REQUEST,
    STAGE_IDLE,
    BLOCK,
    BLOCK_ENTRIES,
    LOWER_COLUMNS_START,
    UPPER_COLUMNS_END,
];

fn push_row_major<const R: usize, const C: usize>(
    out: &mut Vec<f64>,
    m: &nalgebra::SMatrix<f64, R, C>,
) {
    for r in 0..R {
        for c in 0..C {
            out.push(m[(r, c)]);
        }
    }
}

/// The model buffer: hub, root section frame, undeformed tip frame and position, then per
/// element its constants, rate matrix, actuation per volt and reference-line step.
pub fn model_values(rotor: &RotorModel) -> Vec<f64> {
    let hub = &rotor.hub;
    let g = &hub.geometry;
    let blade = &rotor.blade;
    let mut out = vec![
        g.flap_hinge_offset_m,
        g.flap_link_length_m,
        g.lag_link_length_m,
        g.pitch_rad,
        hub.flap_link.mass_kg,
        hub.flap_link.length_m,
        hub.flap_link.radius_m,
        hub.lag_link.mass_kg,
        hub.lag_link.length_m,
        hub.lag_link.radius_m,
        hub.flap_damper_nms,
        hub.lag_damper_nms,
        f64::from(u8::from(hub.hinges.flap_free())),
        f64::from(u8::from(hub.hinges.lag_free())),
        f64::from(u8::from(hub.stops.is_some())),
    ];
    let stops = hub.stops.as_ref();
    out.extend(stops.map_or([0.0; 7], |s| {
        [
            s.law.stiffness_n_m,
            s.law.damping_n_s_m,
            s.law.contact_arm_m,
            s.flap.lower_rad,
            s.flap.upper_rad,
            s.lag.lower_rad,
            s.lag.upper_rad,
        ]
    }));
    out.push(stops.map_or(0.0, |s| f64::from(u8::from(s.law.no_pull))));
    out.push(0.0);
    push_row_major(&mut out, &blade.root_section_frame());
    let n = blade.element_count();
    push_row_major(&mut out, &blade.frame_at_right(n - 1));
    out.extend(blade.node_position_m[n].iter());
    debug_assert_eq!(out.len(), MODEL_ELEMENTS);
    for k in 0..n {
        let e = &blade.elements[k];
        out.push(e.length_m);
        push_row_major(&mut out, &e.compliance);
        push_row_major(&mut out, &e.inertia);
        push_row_major(&mut out, &e.damping);
        out.extend(e.curvature.iter());
        push_row_major(&mut out, &e.frame_break);
        push_row_major(&mut out, &blade.rate_matrices[k]);
        out.extend(rotor.actuation_per_volt[k].iter());
        out.extend((blade.node_position_m[k + 1] - blade.node_position_m[k]).iter());
    }
    debug_assert_eq!(out.len(), MODEL_ELEMENTS + n * ELEMENT_STRIDE);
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
                    .map(|l| f64::from(u8::from(*l)))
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

/// The lane-constant components of one blade: scales, Newton options (tolerances at least
/// `least`, the f32 kernel's), scheme, recovery rule, the aerodynamic blocks.
fn lane_constants(
    lane: &BladeLane,
    case: &Case,
    aero: Option<AeroOffsets>,
    least: Option<F32Newton>,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(LANE_COMPONENTS);
    for s in &lane.scales {
        out.extend(s.unknown.iter());
    }
    for s in &lane.scales {
        out.extend(s.equation.iter());
    }
    for s in &lane.scales {
        out.extend(s.equation.map(|e| 1.0 / e).iter());
    }
    let newton = &case.inputs.newton;
    let scheme = GenAlpha::new(case.inputs.rho_inf, case.inputs.averaging);
    out.extend([
        lane.root_load_scale.0,
        lane.root_load_scale.1,
        least.map_or(newton.tolerance, |l| newton.tolerance.max(l.tolerance)),
        least.map_or(newton.residual_tolerance, |l| {
            newton.residual_tolerance.max(l.residual_tolerance)
        }),
        newton.max_iterations as f64,
        f64::from(u8::from(newton.reuse_jacobian)),
        scheme.alpha_m,
        scheme.alpha_f,
        scheme.gamma,
        f64::from(u8::from(scheme.averaging == Averaging::StateAveraged)),
        f64::from(u8::from(
            case.inputs.displacement_rule == DisplacementRule::EndNode,
        )),
    ]);
    let o = aero.unwrap_or_default();
    out.push(f64::from(u8::from(aero.is_some())));
    out.extend(
        [
            o.config, o.airfoil, o.geometry, o.airwake, o.loaded, o.nodes,
        ]
        .map(|x| x as f64),
    );
    debug_assert_eq!(out.len(), LANE_COMPONENTS);
    out
}

/// The state components of a converged level whose loads came from voltage `v`, `v_dot`, of a
/// blade on a hub of `geometry`.
fn state_values(state: &RotorState, v: f64, v_dot: f64, geometry: &HubGeometry) -> Vec<f64> {
    let mut out = Vec::new();
    for block in &state.unknowns {
        out.extend(block.iter());
    }
    for e in &state.elements {
        for node in [&e.midpoint, &e.difference, &e.rate, &e.spatial] {
            out.extend(node.iter());
        }
    }
    let hub = &state.hub;
    out.extend(hub.angle_rate);
    out.extend(hub.eval.link_state.iter());
    out.extend(hub.eval.link_rate.iter());
    out.extend(hub.eval.inertia_part);
    out.extend(hub.eval.rest);
    out.extend([v, v_dot]);
    for (aero, load) in state.aero.iter().zip(&state.loads) {
        out.extend(bytemuck::cast_slice::<AeroState, f64>(
            std::slice::from_ref(aero),
        ));
        out.extend(load.force_per_length.iter());
        out.extend(load.moment_per_length.iter());
    }
    let k = &hub.eval.kinematics;
    push_row_major(&mut out, &k.root_in_ship());
    out.extend(k.root_position_in_ship(geometry).iter());
    out
}

/// The request components of one step of `dt` to time `inputs.time_s`, from a level where the
/// ship was at `ship_prev` (time `t_prev`).
fn request_values(
    dt: f64,
    inputs: &HubInputs,
    voltage: (f64, f64),
    scheme: &GenAlpha,
    (t_prev, ship_prev): (f64, &ShipState),
) -> Vec<f64> {
    let mut out = vec![1.0, dt, inputs.time_s];
    push_row_major(&mut out, &inputs.ship.orientation);
    out.extend(inputs.ship.angular_velocity.iter());
    out.extend(inputs.ship.hub_velocity.iter());
    out.extend(inputs.gravity.iter());
    out.extend([
        inputs.hub.omega_rad_s,
        inputs.hub.omega_dot_rad_s2,
        inputs.hub.psi_rad,
        inputs.stops_engaged,
        voltage.0,
        voltage.1,
    ]);
    let w = scheme.weights(dt);
    out.extend([w.rate, w.rate_gain, w.spatial, w.state_average]);
    out.push(t_prev);
    let c_si = ship_prev.rotation_si();
    push_row_major(&mut out, &c_si);
    out.extend(ship_prev.attitude_rad.iter());
    out.extend((c_si * ship_prev.velocity_m_s).iter());
    debug_assert_eq!(out.len(), REQUEST_COMPONENTS);
    out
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

/// One lane's host side: the CPU's halving recursion as a queue of `(Δt, depth)` steps.
#[derive(Clone)]
struct Schedule {
    queue: VecDeque<(f64, usize)>,
    /// Time of the last converged level.
    time_s: f64,
    /// Requested steps started so far.
    step: usize,
}

/// One request of a dispatch: its step, and what the host needs to finish its sample.
struct Planned {
    dt: f64,
    depth: usize,
    /// The requested step this sub-step completes, if it is that step's last.
    completes: Option<usize>,
    inputs: HubInputs,
    voltage_v: f64,
    /// Time of the level the step starts from.
    t_prev: f64,
}

impl Schedule {
    /// The next step to try, starting requested step `step + 1` when the queue is empty.
    fn next(&mut self, steps: usize, dt: f64) -> Option<(f64, usize, Option<usize>)> {
        if self.queue.is_empty() {
            if self.step == steps {
                return None;
            }
            self.step += 1;
            self.queue.push_back((dt, 0));
        }
        let (h, depth) = self.queue.pop_front()?;
        let completes = self.queue.is_empty().then_some(self.step);
        Some((h, depth, completes))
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
            let Some((dt, depth, completes)) = schedule.next(self.case.steps(), self.case.dt_s)
            else {
                break;
            };
            let t = schedule.time_s + dt;
            let inputs = self.lane.inputs(t);
            let voltage = self.case.inputs.actuation.at(t, &inputs.hub);
            self.planned.push(Planned {
                dt,
                depth,
                completes,
                inputs,
                voltage_v: voltage.v,
                t_prev: schedule.time_s,
            });
            schedule.time_s = t;
        }
    }

    fn requests(&self, count: usize) -> Vec<f64> {
        let mut out = vec![0.0; count * REQUEST_COMPONENTS];
        for (j, p) in self.planned.iter().enumerate() {
            let v_dot = self
                .case
                .inputs
                .actuation
                .at(p.inputs.time_s, &p.inputs.hub)
                .v_dot_v_s;
            let ship_prev = self.case.inputs.ship.at(p.t_prev);
            let values = request_values(
                p.dt,
                &p.inputs,
                (p.voltage_v, v_dot),
                &self.scheme,
                (p.t_prev, &ship_prev),
            );
            out[j * REQUEST_COMPONENTS..(j + 1) * REQUEST_COMPONENTS].copy_from_slice(&values);
        }
        out
    }

    /// Takes the outputs of planned requests `absorbed..upto` in order (`output(j, c)`):
    /// converged ones advance the schedule and give samples; the first failure is halved, or
    /// fails the lane.
    fn absorb(
        &mut self,
        output: impl Fn(usize, usize) -> f64,
        upto: usize,
        precision: Precision,
    ) -> Result<()> {
        let steps = self.case.steps();
        let big = big(precision);
        let from = std::mem::replace(&mut self.absorbed, upto);
        for (j, p) in self.planned.iter().enumerate().take(upto).skip(from) {
            let next = self.schedule.next(steps, self.case.dt_s);
            debug_assert_eq!(next.map(|n| n.0), Some(p.dt));
            let infinite = |x: f64| if x >= big { f64::INFINITY } else { x };
            let outcome = NewtonOutcome {
                converged: output(j, 3) != 0.0,
                iterations: output(j, 0) as usize,
                residual: infinite(output(j, 1)),
                increment: infinite(output(j, 2)),
            };
            let t = self.schedule.time_s + p.dt;
            if output(j, OUTPUT_SENTINEL) != f64::from(SENTINEL_PASSES) {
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
                if p.depth < self.case.max_halvings {
                    statistics.halvings += 1;
                    let half = 0.5 * p.dt;
                    self.schedule.queue.push_front((half, p.depth + 1));
                    self.schedule.queue.push_front((half, p.depth + 1));
                    return Ok(());
                }
                return Err(outcome.failure(t, format!("rotor step Δt = {:.3e} s", p.dt)));
            }
            statistics.steps += 1;
            self.schedule.time_s = t;
            if let Some(step) = p.completes {
                let s = |i: usize| output(j, OUTPUT_SAMPLE + i);
                let pct = 100.0 / self.lane.rotor.radius_m;
                let sample = BladeSample {
                    time_s: t,
                    hub_speed_rad_s: p.inputs.hub.omega_rad_s,
                    azimuth_rad: p.inputs.hub.psi_rad,
                    tip_total_pct_r: pct * s(0),
                    tip_elastic_pct_r: pct * s(1),
                    flap_angle_deg: s(2).to_degrees(),
                    lag_angle_deg: s(3).to_degrees(),
                    flap_link_force_n: s(4),
                    root_force_n: [s(5), s(6), s(7)],
                    root_moment_nm: [s(8), s(9), s(10)],
                    tip_twist_deg: s(11).atan2(s(12)).to_degrees(),
                    voltage_v: p.voltage_v,
                    stop_penetration_m: s(13),
                };
                self.run.accumulator.add(&sample);
                if step % self.case.history_every == 0 || step == steps {
                    self.run.samples.push(sample);
                }
            }
        }
        Ok(())
    }

    /// Takes a batch's outputs (`output(j, c)`) and the lane's place in it (`control(c)`):
    /// the requests it finished, and the one it failed if it stopped there. Returns the place to
    /// go on from in the next batch, or `None` when the lane is done with its batch (the next
    /// plan starts from zero).
    fn take_batch(
        &mut self,
        output: impl Fn(usize, usize) -> f64,
        control: impl Fn(usize) -> f64,
        precision: Precision,
    ) -> Option<Vec<f64>> {
        if self.absorbed == self.planned.len() {
            return None;
        }
        let idle = control(CONTROL_STAGE) == STAGE_IDLE as f64;
        let request = control(CONTROL_REQUEST) as usize;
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
        Some((0..CONTROL_COMPONENTS).map(control).collect())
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
fn soa(per_lane: &[Vec<f64>], components: usize) -> Vec<f64> {
    let lanes = per_lane.len();
    let mut out = vec![0.0; components * lanes];
    for (l, values) in per_lane.iter().enumerate() {
        for (c, v) in values.iter().enumerate() {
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
    let per_lane = work_components(n).max(
        chunking.requests_per_batch * REQUEST_COMPONENTS.max(OUTPUT_COMPONENTS)
            + CONTROL_COMPONENTS,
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
    let initial = lane.equilibrium(0.0)?;
    let mut run = BladeRun {
        samples: Vec::new(),
        statistics: StepStatistics::default(),
        accumulator: MetricAccumulator::default(),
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
/// factored Jacobian bands, pivots; offsets as `shaders/rotor.wgsl`'s `work_*`). With
/// `t_end = Δt`, no halvings and `max_iterations` cut short, it holds the first step's Newton
/// state after that many iterations.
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
    let constants: Vec<Vec<f64>> = running
        .iter()
        .zip(offsets)
        .map(|((_, _, r), o)| lane_constants(&r.lane, r.case, o, least))
        .collect();
    let aero = ctx.upload_in(precision, "rotor aero data", &aero_values);
    let states: Vec<Vec<f64>> = running.iter().map(|(_, s, _)| s.clone()).collect();
    let params = ctx.upload_params(
        "rotor params",
        [lanes as u32, n as u32, count as u32, SENTINEL_PASSES],
    );
    let pacing = ctx.upload_params("rotor pacing", [chunking.pacing(), 0, 0, 0]);
    let lane_buffer = ctx.upload_in(precision, "rotor lanes", &soa(&constants, LANE_COMPONENTS));
    let state = storage(
        ctx,
        precision,
        "rotor state",
        &soa(&states, state_components(n)),
    );
    let work = storage(
        ctx,
        precision,
        "rotor work",
        &vec![0.0; work_components(n) * lanes],
    );
    let requests = storage(
        ctx,
        precision,
        "rotor requests",
        &vec![0.0; count * REQUEST_COMPONENTS * lanes],
    );
    let outputs = ctx.output_in(
        precision,
        "rotor outputs",
        (count * OUTPUT_COMPONENTS + CONTROL_COMPONENTS) * lanes,
    );
    let control_at = count * OUTPUT_COMPONENTS * lanes;
    let mut control = vec![0.0; CONTROL_COMPONENTS * lanes];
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
            &precision.encode(&soa(&packed, count * REQUEST_COMPONENTS)),
        );
        ctx.queue.write_buffer(
            &outputs,
            (control_at * precision.bytes()) as u64,
            &precision.encode(&control),
        );
        run_pipeline(ctx, &kernel.pipeline, &group, lanes, chunking.dispatches())?;
        let out = ctx.read_in(precision, &outputs)?;
        let places: Vec<Option<Vec<f64>>> = running
            .par_iter_mut()
            .enumerate()
            .map(|(l, (_, _, run))| {
                run.take_batch(
                    |j, c| out[(j * OUTPUT_COMPONENTS + c) * lanes + l],
                    |c| out[control_at + c * lanes + l],
                    precision,
                )
            })
            .collect();
        for (l, place) in places.into_iter().enumerate() {
            for c in 0..CONTROL_COMPONENTS {
                control[c * lanes + l] = place.as_ref().map_or(0.0, |p| p[c]);
            }
        }
    }
}

/// f64 components per lane of the twin check's inputs and outputs (`shaders/rotor_twin.wgsl`).
pub const TWIN_INPUTS: usize = 99;
pub const TWIN_OUTPUTS: usize = 108;
/// Work components the twin check's three-block system takes (bands, pivots, right-hand side).
pub const TWIN_WORK: usize = 2070 + 45;

/// The compiled `rotor_twin` pipeline: the articulation, stop, hub and block-tridiagonal twins
/// on per-lane random inputs.
pub struct RotorTwinKernel {
    pipeline: wgpu::ComputePipeline,
}

/// Per lane, the twin outputs and the work values after the solve.
pub type TwinOutputs = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// The `rotor_twin` module: the rotor kernel's with the twin entry point.
pub fn rotor_twin_source() -> String {
    shader_source(&[&rotor_source(), ROTOR_TWIN_WGSL])
}

impl RotorTwinKernel {
    pub fn new(ctx: &GpuContext) -> Result<RotorTwinKernel> {
        Ok(RotorTwinKernel {
            pipeline: ctx.compute_pipeline("rotor_twin", &rotor_twin_source(), "rotor_twin")?,
        })
    }

    /// Runs the twins: per lane its [`TWIN_INPUTS`] inputs and its [`TWIN_WORK`] work values
    /// (the system to solve); returns per lane the [`TWIN_OUTPUTS`] outputs and the work after
    /// the solve. `model` is [`model_values`] of the rotor whose hub the hub twins use.
    pub fn evaluate(
        &self,
        ctx: &GpuContext,
        model: &[f64],
        inputs: &[Vec<f64>],
        work: &[Vec<f64>],
    ) -> Result<TwinOutputs> {
        let lanes = inputs.len();
        let params = ctx.upload_params("twin params", [lanes as u32, 0, 0, 0]);
        let model = ctx.upload_f64("twin model", model);
        let input = ctx.upload_f64("twin inputs", &soa(inputs, TWIN_INPUTS));
        let work_buffer = storage(ctx, Precision::F64, "twin work", &soa(work, TWIN_WORK));
        let output = ctx.output_f64("twin outputs", TWIN_OUTPUTS * lanes);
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
        let unpack = |soa: Vec<f64>, components: usize| -> Vec<Vec<f64>> {
            (0..lanes)
                .map(|l| (0..components).map(|c| soa[c * lanes + l]).collect())
                .collect()
        };
        Ok((
            unpack(ctx.read_f64(&output)?, TWIN_OUTPUTS),
            unpack(ctx.read_f64(&work_buffer)?, TWIN_WORK),
        ))
    }
}
