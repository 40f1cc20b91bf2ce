//! The two backends that step lanes (`00-design.md` §2): the CPU reference (rayon over lanes,
//! [`Case::run_blade`]) and the GPU ([`crate::batch::gpu::rotor`]). Both take the same lanes and
//! return the same results, lane for lane; a lane that fails carries the CPU's error text.

use super::case::{BladeRun, Case};
use super::gpu::rotor::{run_lanes, Chunking, RotorKernel};
use super::gpu::{GpuContext, Precision};
use crate::error::{Error, Result};
use crate::solver::rotor_solver::BladeSample;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

/// One blade of one case.
#[derive(Clone, Copy, Debug)]
pub struct LaneJob<'a> {
    pub case: &'a Case,
    pub blade: usize,
}

/// What a lane gives: its metric accumulator, the samples kept every `history_every` steps
/// (and the first and last), and its step statistics.
pub type LaneResult = BladeRun;

pub trait Backend {
    /// The backend and, for the GPU, its adapter.
    fn name(&self) -> String;
    /// Every lane from its initial equilibrium to its case's t_end, in the order given.
    fn run(&self, lanes: &[LaneJob]) -> Vec<Result<LaneResult>>;
}

/// The reference: every lane on its own CPU thread (rayon), through [`Case::run_blade`].
pub struct CpuBackend;

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!("cpu ({} threads)", rayon::current_num_threads())
    }

    fn run(&self, lanes: &[LaneJob]) -> Vec<Result<LaneResult>> {
        lanes
            .par_iter()
            .map(|job| job.case.run_blade(job.blade, &|| ()))
            .collect()
    }
}

/// Lanes stepped in lockstep on a wgpu adapter with `SHADER_F64`, one dispatch per chunk of
/// steps; see `docs/gpu.md`. Everything a case prescribes runs on the GPU: manoeuvre, ship
/// motion, actuation and the aerodynamic loads in an airwake.
pub struct GpuBackend {
    ctx: GpuContext,
    kernel: RotorKernel,
    pub chunking: Chunking,
    loop_cap: Option<u64>,
}

/// Dispatches per batch on a loop-capped adapter (one stage of a step each); results come back
/// once per batch.
const CAPPED_DISPATCHES_PER_BATCH: usize = 48;

impl GpuBackend {
    /// Builds the rotor kernel on `ctx`. On an adapter that caps the loop iterations of an
    /// invocation (lavapipe: 65 535 for all loops together, see [`GpuContext::loop_iteration_limit`])
    /// each dispatch runs one stage of a step per lane (its start, one Newton pass, its end), so
    /// that the budget covers one stage; a stage that still spends it (a model of more beam
    /// elements than the budget allows, docs/gpu.md) fails its lane with that reason instead of
    /// giving garbage. The kernel is f64 where the adapter has `SHADER_F64`, f32 otherwise
    /// (docs/gpu.md, "f32 mode").
    pub fn new(ctx: GpuContext) -> Result<GpuBackend> {
        let precision = if ctx.has_shader_f64() {
            Precision::F64
        } else {
            Precision::F32
        };
        GpuBackend::in_precision(ctx, precision)
    }

    /// [`GpuBackend::new`] with the kernel in `precision` (F32 also runs on f64 adapters, to
    /// measure its error).
    pub fn in_precision(ctx: GpuContext, precision: Precision) -> Result<GpuBackend> {
        let loop_cap = ctx.loop_iteration_limit()?;
        let kernel = RotorKernel::in_precision(&ctx, precision)?;
        let mut chunking = Chunking::default();
        if loop_cap.is_some() {
            chunking = Chunking::staged(CAPPED_DISPATCHES_PER_BATCH);
        }
        Ok(GpuBackend {
            ctx,
            kernel,
            chunking,
            loop_cap,
        })
    }

    /// The adapter's cap on the loop iterations of one invocation, if it has one.
    pub fn loop_cap(&self) -> Option<u64> {
        self.loop_cap
    }

    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    pub fn kernel(&self) -> &RotorKernel {
        &self.kernel
    }

    /// The kernel, to set its f32 Newton tolerances.
    pub fn kernel_mut(&mut self) -> &mut RotorKernel {
        &mut self.kernel
    }
}

/// Lanes may share a dispatch when their rotor models are equal and they take the same Δt and
/// t_end. `RotorModel` has no `PartialEq`; its `Debug` text is a complete description, so its
/// hash (with Δt, t_end) is the key.
fn batch_key(case: &Case) -> u64 {
    let mut h = DefaultHasher::new();
    format!("{:?}", case.rotor).hash(&mut h);
    case.dt_s.to_bits().hash(&mut h);
    case.t_end_s.to_bits().hash(&mut h);
    h.finish()
}

impl Backend for GpuBackend {
    fn name(&self) -> String {
        format!("gpu: {}", self.ctx.describe())
    }

    fn run(&self, lanes: &[LaneJob]) -> Vec<Result<LaneResult>> {
        let mut keys: Vec<(*const Case, u64)> = Vec::new();
        let mut groups: Vec<(u64, Vec<usize>)> = Vec::new();
        let mut results: Vec<Option<Result<LaneResult>>> = (0..lanes.len()).map(|_| None).collect();
        for (i, job) in lanes.iter().enumerate() {
            let ptr: *const Case = job.case;
            let key = match keys.iter().find(|(p, _)| *p == ptr) {
                Some(&(_, k)) => k,
                None => {
                    let k = batch_key(job.case);
                    keys.push((ptr, k));
                    k
                }
            };
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, members)) => members.push(i),
                None => groups.push((key, vec![i])),
            }
        }
        for (_, members) in groups {
            let group: Vec<(&Case, usize)> = members
                .iter()
                .map(|&i| (lanes[i].case, lanes[i].blade))
                .collect();
            let outcomes = run_lanes(&self.ctx, &self.kernel, &group, self.chunking);
            for (i, outcome) in members.into_iter().zip(outcomes) {
                results[i] = Some(outcome);
            }
        }
        results
            .into_iter()
            .map(|r| r.expect("every lane is in a group"))
            .collect()
    }
}

/// Which backend a sweep runs on (`bladesail sweep --backend`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackendChoice {
    /// A hardware GPU when there is one and it passes the self-check; else the CPU, with a
    /// one-line notice saying why.
    #[default]
    Auto,
    /// Any wgpu adapter with `SHADER_F64` (a software one included); an error when none can
    /// run the sweep.
    Gpu,
    /// The CPU reference on all cores.
    Cpu,
}

/// Steps of the first case that the GPU must repeat before a sweep trusts it.
const SELF_CHECK_STEPS: usize = 20;

/// The first case's first blade for [`SELF_CHECK_STEPS`] steps on the GPU and on the CPU (the
/// reference): every sample within 1e-6 relative, or the GPU is not used. The GPU rotor kernel
/// has not been checked end to end on every driver (docs/gpu.md); this keeps a driver that
/// computes it wrongly from giving a sweep wrong numbers.
fn self_check(gpu: &GpuBackend, case: &Case) -> Result<()> {
    let mut short = case.clone();
    short.t_end_s = short.dt_s * SELF_CHECK_STEPS as f64;
    short.history_every = 1;
    let job = [LaneJob {
        case: &short,
        blade: 0,
    }];
    let Some(Ok(cpu)) = CpuBackend.run(&job).pop() else {
        // The CPU fails this case too: the sweep reports it, on either backend.
        return Ok(());
    };
    let on_gpu = gpu.run(&job).pop().expect("one lane in, one out");
    let on_gpu = on_gpu.map_err(|e| {
        Error::Gpu(format!(
            "self-check on case {}: the GPU failed where the CPU did not ({})",
            case.name,
            reason(e)
        ))
    })?;
    let values = |s: &BladeSample| {
        let mut v = vec![
            s.tip_total_pct_r,
            s.tip_elastic_pct_r,
            s.flap_angle_deg,
            s.lag_angle_deg,
            s.flap_link_force_n,
            s.tip_twist_deg,
            s.stop_penetration_m,
        ];
        v.extend(s.root_force_n.iter().chain(&s.root_moment_nm));
        v
    };
    let worst = cpu
        .samples
        .iter()
        .zip(&on_gpu.samples)
        .flat_map(|(c, g)| {
            values(c)
                .into_iter()
                .zip(values(g))
                .map(|(c, g)| (g - c).abs() / c.abs().max(1.0))
        })
        .fold(
            0.0,
            |m: f64, x| if x.is_nan() { f64::INFINITY } else { m.max(x) },
        );
    if cpu.samples.len() != on_gpu.samples.len() || worst > 1e-6 {
        return Err(Error::Gpu(format!(
            "self-check on case {}: the GPU's first {SELF_CHECK_STEPS} steps differ from the \
             CPU's (worst relative difference {worst:.1e}, {} vs {} samples)",
            case.name,
            on_gpu.samples.len(),
            cpu.samples.len()
        )));
    }
    Ok(())
}

/// The text of a GPU error without its "GPU backend:" heading.
fn reason(e: Error) -> String {
    match e {
        Error::Gpu(text) => text,
        other => other.to_string(),
    }
}

/// What a sweep's lanes run on.
pub enum SweepBackend {
    Cpu,
    Gpu(Box<GpuBackend>),
}

impl SweepBackend {
    /// The backend `choice` gives for `cases`; `Ok((backend, notice))`, the notice saying why
    /// `auto` fell back to the CPU. `gpu` fails when no adapter can run every case. A GPU is
    /// taken only after it repeats the first steps of the first case ([`self_check`]).
    pub fn select(choice: BackendChoice, cases: &[Case]) -> Result<(SweepBackend, Option<String>)> {
        let gpu = |require_hardware: bool| -> Result<GpuBackend> {
            let ctx = GpuContext::new(require_hardware)?;
            if !ctx.has_shader_f64() {
                return Err(Error::Gpu(format!(
                    "adapter {} lacks SHADER_F64",
                    ctx.adapter_info().name
                )));
            }
            let backend = GpuBackend::new(ctx)?;
            if let Some(case) = cases.first() {
                self_check(&backend, case)?;
            }
            Ok(backend)
        };
        Ok(match choice {
            BackendChoice::Cpu => (SweepBackend::Cpu, None),
            BackendChoice::Gpu => match gpu(false) {
                Ok(g) => (SweepBackend::Gpu(Box::new(g)), None),
                Err(e) => return Err(Error::Gpu(format!("--backend gpu: {}", reason(e)))),
            },
            BackendChoice::Auto => match gpu(true) {
                Ok(g) => (SweepBackend::Gpu(Box::new(g)), None),
                Err(e) => (
                    SweepBackend::Cpu,
                    Some(format!("backend auto: {}; running on the CPU", reason(e))),
                ),
            },
        })
    }

    /// `cpu` or `gpu`, as the manifest records it.
    pub fn kind(&self) -> &'static str {
        match self {
            SweepBackend::Cpu => "cpu",
            SweepBackend::Gpu(_) => "gpu",
        }
    }

    /// The GPU adapter, described.
    pub fn adapter(&self) -> Option<String> {
        match self {
            SweepBackend::Cpu => None,
            SweepBackend::Gpu(g) => Some(g.context().describe()),
        }
    }
}
