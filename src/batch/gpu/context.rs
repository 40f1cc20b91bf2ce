//! The wgpu adapter, device and queue, and the few buffer and dispatch helpers every kernel uses.

use crate::{Error, Result};
use std::sync::mpsc;
use wgpu::util::DeviceExt;

/// The environment variable that turns a missing f64 adapter from a skipped GPU test into a
/// failed one (CI sets it where lavapipe or a GPU is installed).
pub const REQUIRE_GPU_ENV: &str = "BLADESAIL_REQUIRE_GPU";

/// Threads per workgroup of every kernel (the `@workgroup_size` of the WGSL entry points).
pub const WORKGROUP_SIZE: u32 = 64;

/// Loop iterations [`GpuContext::loop_iteration_limit`] asks one invocation for.
pub const LOOP_PROBE_ITERATIONS: u32 = 1 << 20;

/// The float type of a kernel's arithmetic and buffers. The host always packs and reads f64;
/// [`Precision::F32`] kernels get their buffers converted at upload and read-back, and their
/// module `alias real = f32;` (`gpu::shader`; docs/gpu.md, "f32 mode").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    F64,
    F32,
}

impl Precision {
    /// `f64` or `f32`, as the manifest and messages write it.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }

    /// The largest finite value (the kernels' `REAL_MAX`).
    pub fn max_value(self) -> f64 {
        match self {
            Precision::F64 => f64::MAX,
            Precision::F32 => f64::from(f32::MAX),
        }
    }

    /// The kernels' stand-in for +∞ (`BIG`; WGSL has no infinity literal): values at least this
    /// large come back as ∞.
    pub fn big(self) -> f64 {
        match self {
            Precision::F64 => 1.0e300,
            Precision::F32 => 1.0e30,
        }
    }

    /// Bytes of one value.
    pub fn bytes(self) -> usize {
        match self {
            Precision::F64 => 8,
            Precision::F32 => 4,
        }
    }

    /// `data` as this precision's bytes (f32: rounded to nearest).
    pub fn encode(self, data: &[f64]) -> Vec<u8> {
        match self {
            Precision::F64 => bytemuck::cast_slice(data).to_vec(),
            Precision::F32 => {
                let narrow: Vec<f32> = data.iter().map(|&x| x as f32).collect();
                bytemuck::cast_slice(&narrow).to_vec()
            }
        }
    }

    /// Values of this precision in `bytes`, widened to f64.
    pub fn decode(self, bytes: &[u8]) -> Vec<f64> {
        match self {
            Precision::F64 => {
                let mut values = vec![0.0f64; bytes.len() / 8];
                bytemuck::cast_slice_mut(&mut values).copy_from_slice(bytes);
                values
            }
            Precision::F32 => {
                let mut values = vec![0.0f32; bytes.len() / 4];
                bytemuck::cast_slice_mut(&mut values).copy_from_slice(bytes);
                values.into_iter().map(f64::from).collect()
            }
        }
    }
}

/// The loop-budget probe's module in `precision`.
pub fn loop_probe_source(precision: Precision) -> String {
    super::shader::compose("loop_probe", precision, &[])
}

/// A headless wgpu device with the adapter it came from.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    limits: wgpu::Limits,
    shader_f64: bool,
}

/// Which adapter [`GpuContext::new`] takes when several are present.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterPreference {
    /// One with `SHADER_F64` first (lavapipe before a hardware GPU without it), then hardware
    /// before software: for f64 kernels.
    F64First,
    /// Hardware before software, `SHADER_F64` only between adapters of the same kind: for f32
    /// kernels, which need no f64.
    HardwareFirst,
}

/// An adapter named on the command line (`--adapter INDEX|NAME`), for a machine with several
/// GPUs or a job scheduler that hands each task its own: its place in the list
/// `bladesail gpu-check` prints (from 0), or a part of its name, case-insensitive.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AdapterChoice {
    Index(usize),
    Name(String),
}

impl AdapterChoice {
    /// A whole number is an index, anything else a name.
    pub fn parse(text: &str) -> std::result::Result<AdapterChoice, String> {
        let text = text.trim();
        if text.is_empty() {
            return Err("give an adapter's index (from 0) or a part of its name; \
                        `bladesail gpu-check` lists them"
                .into());
        }
        Ok(text
            .parse()
            .map_or_else(|_| AdapterChoice::Name(text.to_string()), AdapterChoice::Index))
    }

    /// The chosen one of `adapters` (in wgpu's order, the order `list_adapters` gives).
    fn pick(&self, adapters: Vec<wgpu::Adapter>) -> Result<wgpu::Adapter> {
        let names: Vec<String> = adapters
            .iter()
            .enumerate()
            .map(|(i, a)| format!("{i}: {}", a.get_info().name))
            .collect();
        let listed = if names.is_empty() {
            "none".to_string()
        } else {
            names.join(", ")
        };
        let mut matches: Vec<wgpu::Adapter> = match self {
            AdapterChoice::Index(i) => adapters.into_iter().skip(*i).take(1).collect(),
            AdapterChoice::Name(part) => {
                let part = part.to_lowercase();
                adapters
                    .into_iter()
                    .filter(|a| a.get_info().name.to_lowercase().contains(&part))
                    .collect()
            }
        };
        match (matches.len(), self) {
            (1, _) => Ok(matches.remove(0)),
            (0, AdapterChoice::Index(i)) => Err(Error::Gpu(format!(
                "--adapter {i}: no adapter of that index (adapters: {listed})"
            ))),
            (0, AdapterChoice::Name(part)) => Err(Error::Gpu(format!(
                "--adapter {part}: no adapter's name contains it (adapters: {listed})"
            ))),
            (_, _) => Err(Error::Gpu(format!(
                "--adapter {self}: several adapters match (adapters: {listed}); give its index"
            ))),
        }
    }
}

impl std::fmt::Display for AdapterChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AdapterChoice::Index(i) => write!(f, "{i}"),
            AdapterChoice::Name(name) => write!(f, "{name}"),
        }
    }
}

/// An adapter's rank under `preference` (higher is better).
fn rank(
    device_type: wgpu::DeviceType,
    shader_f64: bool,
    preference: AdapterPreference,
) -> (u8, u8) {
    let kind = match device_type {
        wgpu::DeviceType::DiscreteGpu => 4,
        wgpu::DeviceType::IntegratedGpu => 3,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 1,
        wgpu::DeviceType::Cpu => 0,
    };
    let f64 = u8::from(shader_f64);
    match preference {
        AdapterPreference::F64First => (f64, kind),
        AdapterPreference::HardwareFirst => (kind, f64),
    }
}

/// The backends bladesail asks wgpu for: Vulkan, Metal and DX12, narrowed by `WGPU_BACKEND`
/// when it is set (`from_env`).
fn compute_backends(from_env: Option<wgpu::Backends>) -> wgpu::Backends {
    let compute = wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12;
    from_env.map_or(compute, |env| env & compute)
}

/// The backends of a set by name, for messages: "Vulkan, Metal, DX12".
fn backend_names(backends: wgpu::Backends) -> String {
    let names: Vec<&str> = [
        (wgpu::Backends::VULKAN, "Vulkan"),
        (wgpu::Backends::METAL, "Metal"),
        (wgpu::Backends::DX12, "DX12"),
        (wgpu::Backends::GL, "GL"),
        (wgpu::Backends::BROWSER_WEBGPU, "WebGPU"),
    ]
    .into_iter()
    .filter(|(b, _)| backends.contains(*b))
    .map(|(_, name)| name)
    .collect();
    if names.is_empty() {
        "no backend (WGPU_BACKEND leaves none of Vulkan, Metal, DX12)".into()
    } else {
        names.join(", ")
    }
}

/// One adapter wgpu offers, as `bladesail gpu-check` lists it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AdapterSummary {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    pub shader_f64: bool,
    /// The largest storage binding, bytes.
    pub max_storage_binding_bytes: u64,
    pub max_compute_workgroups_per_dimension: u32,
}

/// Every adapter of the backends bladesail uses (`WGPU_BACKEND` narrows them), without opening
/// a device.
pub fn list_adapters() -> Vec<AdapterSummary> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    let backends = compute_backends(wgpu::Backends::from_env());
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    pollster::block_on(instance.enumerate_adapters(backends))
        .into_iter()
        .map(|a| {
            let info = a.get_info();
            let limits = a.limits();
            AdapterSummary {
                name: info.name,
                backend: format!("{:?}", info.backend),
                device_type: format!("{:?}", info.device_type),
                driver: format!("{} {}", info.driver, info.driver_info),
                shader_f64: a.features().contains(wgpu::Features::SHADER_F64),
                max_storage_binding_bytes: limits
                    .max_storage_buffer_binding_size
                    .min(limits.max_buffer_size),
                max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            }
        })
        .collect()
}

impl GpuContext {
    /// Opens the best adapter of the backends wgpu enables (`WGPU_BACKEND` narrows them) in the
    /// order of `preference`. With `require_hardware`, software adapters (lavapipe) are not
    /// considered. The device gets `SHADER_F64`
    /// when the adapter has it and the adapter's own limits (so storage bindings may be as large
    /// as the adapter allows; lavapipe caps them at 128 MiB). A `choice` opens that adapter
    /// instead, software or not.
    pub fn new(
        require_hardware: bool,
        preference: AdapterPreference,
        choice: Option<&AdapterChoice>,
    ) -> Result<GpuContext> {
        pollster::block_on(Self::open(require_hardware, preference, choice))
    }

    async fn open(
        require_hardware: bool,
        preference: AdapterPreference,
        choice: Option<&AdapterChoice>,
    ) -> Result<GpuContext> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        // Only the backends that run WGSL compute with storage buffers: GL would probe a
        // display (and print `XDG_RUNTIME_DIR is invalid` on a headless machine), the noop and
        // browser backends have no device here. `WGPU_BACKEND` narrows the set further.
        let backends = compute_backends(wgpu::Backends::from_env());
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapters = instance.enumerate_adapters(backends).await;
        let adapter = match choice {
            Some(choice) => choice.pick(adapters)?,
            None => adapters
            .into_iter()
            .filter(|a| !require_hardware || a.get_info().device_type != wgpu::DeviceType::Cpu)
            .max_by_key(|a| {
                let f64 = a.features().contains(wgpu::Features::SHADER_F64);
                rank(a.get_info().device_type, f64, preference)
            })
            .ok_or_else(|| {
                Error::Gpu(if require_hardware {
                    format!("no hardware adapter found on {}", backend_names(backends))
                } else {
                    format!(
                        "no adapter found on {} (install a Vulkan driver, e.g. \
                         mesa-vulkan-drivers for lavapipe)",
                        backend_names(backends)
                    )
                })
            })?,
        };
        let info = adapter.get_info();
        let shader_f64 = adapter.features().contains(wgpu::Features::SHADER_F64);
        let limits = adapter.limits();
        let required_features = if shader_f64 {
            wgpu::Features::SHADER_F64
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("bladesail"),
                required_features,
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| Error::Gpu(format!("cannot open a device on {}: {e}", info.name)))?;
        Ok(GpuContext {
            device,
            queue,
            info,
            limits,
            shader_f64,
        })
    }

    /// The context GPU tests run on, or `None` (with a printed notice) when this machine has no
    /// adapter with `SHADER_F64`. With `BLADESAIL_REQUIRE_GPU=1` a missing adapter panics, so
    /// that CI cannot pass by skipping. The notices go straight to stderr, past the test
    /// harness's capture, so a skip is visible in `cargo test` output.
    pub fn for_tests() -> Option<GpuContext> {
        use std::io::Write;
        let notice = |line: String| {
            let _ = writeln!(std::io::stderr(), "{line}");
        };
        let required = std::env::var(REQUIRE_GPU_ENV).is_ok_and(|v| v == "1");
        let failure = match GpuContext::new(false, AdapterPreference::F64First, None) {
            Ok(ctx) if ctx.shader_f64 => {
                notice(format!("GPU tests on {}", ctx.describe()));
                return Some(ctx);
            }
            Ok(ctx) => format!("adapter {} lacks SHADER_F64", ctx.describe()),
            Err(e) => e.to_string(),
        };
        if required {
            panic!("{REQUIRE_GPU_ENV}=1 but no usable GPU: {failure}");
        }
        notice(format!(
            "skipping GPU test: {failure} (set {REQUIRE_GPU_ENV}=1 to make this a failure)"
        ));
        None
    }

    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// Adapter name, backend, device type and driver, whether it has f64, and the largest
    /// storage binding.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {} {}; shader-f64 {}; storage binding ≤ {} MiB)",
            self.info.name,
            self.info.backend,
            self.info.device_type,
            self.info.driver,
            self.info.driver_info,
            if self.shader_f64 { "yes" } else { "no" },
            self.max_binding_bytes() >> 20
        )
    }

    /// Whether the device has `SHADER_F64` (every bladesail kernel needs it).
    pub fn has_shader_f64(&self) -> bool {
        self.shader_f64
    }

    pub fn limits(&self) -> &wgpu::Limits {
        &self.limits
    }

    /// The largest storage binding in bytes: batches are chunked so no buffer exceeds it.
    pub fn max_binding_bytes(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    /// The most lanes one dispatch may hold when each lane has `values_per_lane` f64s in its
    /// largest buffer.
    pub fn max_lanes(&self, values_per_lane: usize) -> usize {
        let by_binding = self.max_binding_bytes() / (8 * values_per_lane as u64);
        let by_dispatch =
            u64::from(self.limits.max_compute_workgroups_per_dimension) * u64::from(WORKGROUP_SIZE);
        by_binding.min(by_dispatch).max(1) as usize
    }

    /// Compiles `source` and builds the compute pipeline of its entry point `entry` with the
    /// layout the shader implies. Build each pipeline once and reuse it: drivers compile at
    /// creation (lavapipe takes tens of seconds for the beam kernels).
    pub fn compute_pipeline(
        &self,
        label: &str,
        source: &str,
        entry: &str,
    ) -> Result<wgpu::ComputePipeline> {
        self.compute_pipeline_in(Precision::F64, label, source, entry)
    }

    /// [`GpuContext::compute_pipeline`] of a kernel in `precision` (F32 needs no `SHADER_F64`).
    pub fn compute_pipeline_in(
        &self,
        precision: Precision,
        label: &str,
        source: &str,
        entry: &str,
    ) -> Result<wgpu::ComputePipeline> {
        if precision == Precision::F64 && !self.shader_f64 {
            return Err(Error::Gpu(format!(
                "{label}: adapter {} lacks SHADER_F64",
                self.info.name
            )));
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        let pipeline = self
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(Error::Gpu(format!("{label}: {e}"))),
            None => Ok(pipeline),
        }
    }

    /// The number of loop iterations one shader invocation may run in all, when the driver
    /// caps it (`None`: no cap below [`LOOP_PROBE_ITERATIONS`]). llvmpipe (lavapipe) ends every
    /// loop of an invocation, silently, once all its loops together have run 65 535 iterations
    /// (gallivm's `LP_MAX_TGSI_LOOP_ITERATIONS`); a kernel past that budget computes garbage.
    pub fn loop_iteration_limit(&self) -> Result<Option<u64>> {
        // Counts to 2^20 are exact in f32 too: adapters without f64 run the f32 twin.
        let precision = if self.shader_f64 {
            Precision::F64
        } else {
            Precision::F32
        };
        let source = loop_probe_source(precision);
        let pipeline = self.compute_pipeline_in(precision, "loop_probe", &source, "loop_probe")?;
        let params = self.upload_params("loop probe", [LOOP_PROBE_ITERATIONS, 0, 0, 0]);
        let completed = self.output_in(precision, "loop probe count", 1);
        self.dispatch(&pipeline, &[&params, &completed], 1)?;
        let count = self.read_in(precision, &completed)?[0] as u64;
        Ok((count < u64::from(LOOP_PROBE_ITERATIONS)).then_some(count))
    }

    /// A read-only storage buffer holding `data`.
    pub fn upload_f64(&self, label: &str, data: &[f64]) -> wgpu::Buffer {
        self.upload_in(Precision::F64, label, data)
    }

    /// A read-only storage buffer holding `data` in `precision`.
    pub fn upload_in(&self, precision: Precision, label: &str, data: &[f64]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: &precision.encode(data),
                usage: wgpu::BufferUsages::STORAGE,
            })
    }

    /// A uniform buffer of four `u32` (kernel parameters such as the lane count).
    pub fn upload_params(&self, label: &str, params: [u32; 4]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&params),
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }

    /// A zeroed read-write storage buffer of `len` f64s that can be read back.
    pub fn output_f64(&self, label: &str, len: usize) -> wgpu::Buffer {
        self.output_in(Precision::F64, label, len)
    }

    /// A zeroed read-write storage buffer of `len` values of `precision` that can be read back.
    pub fn output_in(&self, precision: Precision, label: &str, len: usize) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (precision.bytes() * len) as u64,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Runs `pipeline` over `lanes` threads with `buffers[i]` bound at `@group(0) @binding(i)`.
    pub fn dispatch(
        &self,
        pipeline: &wgpu::ComputePipeline,
        buffers: &[&wgpu::Buffer],
        lanes: usize,
    ) -> Result<()> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups((lanes as u32).div_ceil(WORKGROUP_SIZE), 1, 1);
        }
        self.queue.submit([encoder.finish()]);
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(Error::Gpu(format!("dispatch: {e}"))),
            None => Ok(()),
        }
    }

    /// Copies a storage buffer of f64s back to the host (waits for the queue).
    pub fn read_f64(&self, buffer: &wgpu::Buffer) -> Result<Vec<f64>> {
        self.read_in(Precision::F64, buffer)
    }

    /// Copies a storage buffer of `precision` values back to the host, widened to f64.
    pub fn read_in(&self, precision: Precision, buffer: &wgpu::Buffer) -> Result<Vec<f64>> {
        let size = buffer.size();
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = sender.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Gpu(format!("waiting for the device: {e}")))?;
        receiver
            .recv()
            .map_err(|e| Error::Gpu(format!("readback: {e}")))?
            .map_err(|e| Error::Gpu(format!("readback: {e}")))?;
        let values = {
            let view = staging
                .get_mapped_range(..)
                .map_err(|e| Error::Gpu(format!("readback: {e}")))?;
            precision.decode(&view)
        };
        staging.unmap();
        Ok(values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::DeviceType::{Cpu, DiscreteGpu, IntegratedGpu};

    #[test]
    fn f64_kernels_prefer_f64_and_f32_kernels_prefer_hardware() {
        // lavapipe (software, f64) against a discrete GPU without f64.
        let lavapipe = |p| rank(Cpu, true, p);
        let discrete_f32 = |p| rank(DiscreteGpu, false, p);
        assert!(lavapipe(AdapterPreference::F64First) > discrete_f32(AdapterPreference::F64First));
        assert!(
            discrete_f32(AdapterPreference::HardwareFirst)
                > lavapipe(AdapterPreference::HardwareFirst)
        );
        // Between equals, the other criterion decides.
        for p in [
            AdapterPreference::F64First,
            AdapterPreference::HardwareFirst,
        ] {
            assert!(rank(DiscreteGpu, true, p) > rank(DiscreteGpu, false, p));
            assert!(rank(DiscreteGpu, true, p) > rank(IntegratedGpu, true, p));
        }
    }

    #[test]
    fn only_compute_backends_are_asked_for() {
        use wgpu::Backends;
        let compute = compute_backends(None);
        assert_eq!(compute, Backends::VULKAN | Backends::METAL | Backends::DX12);
        assert!(!compute.intersects(Backends::GL | Backends::BROWSER_WEBGPU | Backends::NOOP));
        // WGPU_BACKEND narrows the set; a GL-only request leaves nothing to probe.
        assert_eq!(
            compute_backends(Some(Backends::VULKAN | Backends::GL)),
            Backends::VULKAN
        );
        assert!(compute_backends(Some(Backends::GL)).is_empty());
        assert_eq!(
            backend_names(Backends::VULKAN | Backends::METAL | Backends::DX12),
            "Vulkan, Metal, DX12"
        );
    }
}
