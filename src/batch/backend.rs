//! The two backends that step lanes (docs/gpu.md, "The rotor backend"): the CPU reference (rayon
//! over lanes, [`Case::run_blade`]) and the GPU ([`crate::batch::gpu::rotor`]). Both take the same
//! lanes and return the same results, lane for lane; a lane that fails carries the CPU's error
//! text.

use super::case::{BladeRun, Case};
use super::gpu::rotor::{run_lanes, Chunking, RotorKernel};
use super::gpu::{AdapterChoice, AdapterPreference, GpuContext, Precision};
use crate::error::{Error, Result};
use crate::solver::rotor_solver::worst_sample_difference;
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

impl<'a> LaneJob<'a> {
    /// Every blade of every case, case by case.
    pub fn every_blade(cases: &'a [Case]) -> Vec<LaneJob<'a>> {
        cases
            .iter()
            .flat_map(|case| (0..case.rotor.blades).map(move |blade| LaneJob { case, blade }))
            .collect()
    }
}

/// What a lane gives: its metric accumulator, the samples kept every `history_every` steps
/// (and the first and last), and its step statistics.
pub type LaneResult = BladeRun;

pub trait Backend {
    /// The backend and, for the GPU, its adapter (for the benchmarks' and tests' labels).
    #[cfg(feature = "internals")]
    fn name(&self) -> String;
    /// Every lane from its initial equilibrium to its case's t_end, in the order given.
    fn run(&self, lanes: &[LaneJob]) -> Vec<Result<LaneResult>>;
}

/// The reference: every lane on its own CPU thread (rayon), through [`Case::run_blade`].
pub struct CpuBackend;

impl Backend for CpuBackend {
    #[cfg(feature = "internals")]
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

/// Lanes stepped in lockstep on a wgpu adapter, in f64 (`SHADER_F64`) or f32, one dispatch per
/// chunk of steps; see `docs/gpu.md`. Everything a case prescribes runs on the GPU: manoeuvre, ship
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
    /// invocation (lavapipe: 65 535 for all loops together, see
    /// [`GpuContext::loop_iteration_limit`]) each dispatch runs one stage of a step per lane (its start, one Newton pass, its end), so
    /// that the budget covers one stage; a stage that still spends it (a model of more beam
    /// elements than the budget allows, docs/gpu.md) fails its lane with that reason instead of
    /// giving garbage. The kernel is f64 where the adapter has `SHADER_F64`, f32 otherwise
    /// (docs/gpu.md, "f32 mode").
    pub fn new(ctx: GpuContext) -> Result<GpuBackend> {
        let precision =
            GpuPrecision::Auto.resolve(&ctx.adapter_info().name, ctx.has_shader_f64())?;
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
    #[cfg(feature = "internals")]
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
    /// Any wgpu adapter (a software one included), in the precision `--gpu-precision` gives;
    /// an error when none can run the sweep.
    Gpu,
    /// The CPU reference on all cores.
    Cpu,
}

/// Which precision the GPU rotor kernel computes in (`bladesail sweep --gpu-precision`;
/// docs/gpu.md, "f32 mode").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GpuPrecision {
    /// f64 where the adapter has `SHADER_F64`, else f32.
    #[default]
    Auto,
    /// f64 only: an adapter without `SHADER_F64` is refused.
    F64,
    /// f32, also on an adapter with f64 (consumer GPUs often run f64 at a small fraction of
    /// their f32 rate).
    F32,
}

impl GpuPrecision {
    /// How adapters are ranked for this choice: f32 needs no `SHADER_F64`, so a hardware GPU
    /// without it goes before lavapipe; otherwise f64 comes first.
    pub fn adapter_preference(self) -> AdapterPreference {
        match self {
            GpuPrecision::F32 => AdapterPreference::HardwareFirst,
            GpuPrecision::Auto | GpuPrecision::F64 => AdapterPreference::F64First,
        }
    }

    /// The kernel precision this choice gives on an adapter with (or without) `SHADER_F64`;
    /// an error for f64 where the adapter lacks it.
    pub fn resolve(self, adapter: &str, has_shader_f64: bool) -> Result<Precision> {
        match (self, has_shader_f64) {
            (GpuPrecision::F32, _) | (GpuPrecision::Auto, false) => Ok(Precision::F32),
            (GpuPrecision::Auto | GpuPrecision::F64, true) => Ok(Precision::F64),
            (GpuPrecision::F64, false) => Err(Error::Gpu(format!(
                "adapter {adapter} lacks SHADER_F64, which --gpu-precision f64 requires \
                 (--gpu-precision auto or f32 runs it in f32)"
            ))),
        }
    }
}

/// The worst relative error of a per-case metric of the f32 kernel against the f64 CPU on
/// engagements (the rotor starting at rest), as measured on lavapipe with the IATR cut to one
/// elastic element: 3.2e-5 (`stop_penetration_max_m`, tests/gpu/sweep_backend.rs; docs/gpu.md,
/// "f32 mode"). A sweep in f32 says so on stderr.
pub const F32_METRIC_ERROR_ENGAGE: f64 = 3e-5;

/// The same on disengagements (the rotor at full speed): 1.6e-4 to 1.9e-4 in the case measured
/// first (tests/gpu/gpu_rotor_f32.rs), up to 6.4e-2 (`flap_angle_max_deg`) in others, where the f32
/// Newton iterations fail on steps the CPU's converge on (docs/gpu.md, "f32 mode").
pub const F32_METRIC_ERROR_DISENGAGE: f64 = 6e-2;

/// Steps of the first case that the GPU must repeat before a sweep trusts it.
const SELF_CHECK_STEPS: usize = 20;

/// How closely an f64 kernel must repeat the CPU in the self-check: rounding differences only.
pub const SELF_CHECK_F64: f64 = 1e-6;

/// How closely the f32 kernel must repeat the CPU in the self-check. The worst kept sample of
/// the f32 kernel measured against the f64 CPU (tests/gpu/gpu_rotor_f32.rs, lavapipe, IATR cut to
/// one elastic element, relative to the largest |value| of the quantity over the run) was
/// 1.2e-3; 5e-3 is that test's bound for samples (docs/gpu.md, "f32 mode"). A driver that
/// computes the kernel wrongly misses by far more.
pub const SELF_CHECK_F32: f64 = 5e-3;

/// The self-check's tolerance for a kernel in `precision`.
pub fn self_check_tolerance(precision: Precision) -> f64 {
    match precision {
        Precision::F64 => SELF_CHECK_F64,
        Precision::F32 => SELF_CHECK_F32,
    }
}

/// The first case's first blade for [`SELF_CHECK_STEPS`] steps on the GPU and on the CPU (the
/// reference): every sample within [`self_check_tolerance`] of the kernel's precision,
/// relative to the largest |value| of its quantity over those steps (at least 1), or the GPU
/// is not used. The GPU rotor kernel has not been checked end to end on every driver
/// (docs/gpu.md); this keeps a driver that computes it wrongly from giving a sweep wrong
/// numbers.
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
    let worst = worst_sample_difference(&on_gpu.samples, &cpu.samples, 1.0);
    let precision = gpu.kernel().precision();
    let tolerance = self_check_tolerance(precision);
    if cpu.samples.len() != on_gpu.samples.len() || worst.difference > tolerance {
        return Err(Error::Gpu(format!(
            "self-check on case {}: the GPU's first {SELF_CHECK_STEPS} steps in {} differ from \
             the CPU's (worst relative difference {:.1e} in {}, allowed {tolerance:.0e}; {} vs {} \
             samples)",
            case.name,
            precision.name(),
            worst.difference,
            worst.describe(),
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

/// `--adapter` names a GPU: with `--backend cpu` it is a contradiction, refused.
pub fn check_adapter_choice(choice: BackendChoice, adapter: Option<&AdapterChoice>) -> Result<()> {
    match (choice, adapter) {
        (BackendChoice::Cpu, Some(a)) => Err(Error::Gpu(format!(
            "--adapter {a} names a GPU adapter, which --backend cpu does not use: leave one of \
             them out"
        ))),
        _ => Ok(()),
    }
}

/// What a sweep's lanes run on.
pub enum SweepBackend {
    Cpu,
    Gpu(Box<GpuBackend>),
}

impl SweepBackend {
    /// The backend `choice` gives for `cases`, its GPU kernel in `precision`; `Ok((backend,
    /// notice))`, the notice saying why `auto` fell back to the CPU. `gpu` fails when no adapter
    /// can run every case. A GPU is taken only after it repeats the first steps of the first
    /// case ([`self_check`]). `precision` is ignored on the CPU.
    pub fn select(
        choice: BackendChoice,
        precision: GpuPrecision,
        adapter: Option<&AdapterChoice>,
        cases: &[Case],
    ) -> Result<(SweepBackend, Option<String>)> {
        let gpu = |require_hardware: bool| -> Result<GpuBackend> {
            let ctx = GpuContext::new(require_hardware, precision.adapter_preference(), adapter)?;
            let precision = precision.resolve(&ctx.adapter_info().name, ctx.has_shader_f64())?;
            let backend = GpuBackend::in_precision(ctx, precision)?;
            if let Some(case) = cases.first() {
                self_check(&backend, case)?;
            }
            Ok(backend)
        };
        check_adapter_choice(choice, adapter)?;
        Ok(match choice {
            BackendChoice::Cpu => (SweepBackend::Cpu, None),
            // A named adapter asks for that GPU: no quiet fallback to the CPU.
            BackendChoice::Gpu | BackendChoice::Auto if adapter.is_some() => match gpu(false) {
                Ok(g) => (SweepBackend::Gpu(Box::new(g)), None),
                Err(e) => return Err(Error::Gpu(reason(e))),
            },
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

    /// The GPU kernel's precision, `f64` or `f32` ([`Precision::name`]); `None` on the CPU.
    pub fn precision(&self) -> Option<&'static str> {
        match self {
            SweepBackend::Cpu => None,
            SweepBackend::Gpu(g) => Some(g.kernel().precision().name()),
        }
    }

    /// The line a sweep prints when its kernel runs in f32, with the error measured for it.
    pub fn precision_notice(&self) -> Option<String> {
        match self {
            SweepBackend::Gpu(g) if g.kernel().precision() == Precision::F32 => Some(format!(
                "GPU in f32: per-case metrics differ from the f64 CPU reference by up to \
                 ~{F32_METRIC_ERROR_ENGAGE:.0e} relative on engagements and \
                 ~{F32_METRIC_ERROR_DISENGAGE:.0e} on disengagements (docs/gpu.md, \"f32 mode\")"
            )),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gpu_precision_resolves_by_the_adapter() {
        assert_eq!(
            GpuPrecision::Auto.resolve("a", true).unwrap(),
            Precision::F64
        );
        assert_eq!(
            GpuPrecision::Auto.resolve("a", false).unwrap(),
            Precision::F32
        );
        assert_eq!(
            GpuPrecision::F32.resolve("a", true).unwrap(),
            Precision::F32
        );
        assert_eq!(
            GpuPrecision::F32.resolve("a", false).unwrap(),
            Precision::F32
        );
        assert_eq!(
            GpuPrecision::F64.resolve("a", true).unwrap(),
            Precision::F64
        );
        let refused = GpuPrecision::F64.resolve("Apple M2", false).unwrap_err();
        let text = refused.to_string();
        assert!(
            text.contains("Apple M2 lacks SHADER_F64") && text.contains("--gpu-precision f64"),
            "{text}"
        );
    }
}
