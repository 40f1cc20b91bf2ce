//! Running lanes on the GPU and the CPU backend and comparing them, for the GPU rotor tests: the
//! comparison is `batch::gpu_check`'s, the one `bladesail gpu-check` makes.

use bladesail::batch::backend::{GpuBackend, LaneJob, LaneResult};
use bladesail::batch::case::Case;
use bladesail::batch::gpu_check::{
    case_on_rotor, lanes_against_cpu, write_rotor_variant, NewtonIterations,
};
use std::path::{Path, PathBuf};

pub use bladesail::batch::gpu_check::relative;

/// The IATR rotor file with `elastic` elements in its elastic blade and `blades` blades,
/// written to a temporary file named after `tag`.
pub fn iatr_rotor_file(tag: &str, elastic: usize, blades: usize) -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    let dir = std::env::temp_dir().join(format!("bladesail-rotors-{}", std::process::id()));
    write_rotor_variant(&source, &dir, tag, elastic, blades).expect("rotor file written")
}

/// A case named `name` on the rotor file `rotor`, the rest of its TOML in `body`.
pub fn case_on(rotor: &Path, name: &str, body: &str) -> Case {
    case_on_rotor(rotor, name, body).expect("test case parses")
}

pub fn close(what: &str, gpu: f64, cpu: f64, scale: f64) {
    let tolerance = 1e-6 * cpu.abs().max(scale);
    assert!(
        (gpu - cpu).abs() <= tolerance || gpu == cpu,
        "{what}: GPU {gpu} vs CPU {cpu} (tolerance {tolerance:e})"
    );
}

/// The lanes on the CPU and on `backend`; every lane must succeed on both and the GPU's match
/// its CPU twin ([`bladesail::batch::gpu_check::lane_agreement`]). Returns the GPU's and the
/// CPU's results.
pub fn run_and_compare(
    backend: &GpuBackend,
    lanes: &[LaneJob],
    newton: NewtonIterations,
) -> (Vec<LaneResult>, Vec<LaneResult>) {
    let (agreement, on_gpu, cpu) = lanes_against_cpu("lanes", backend, lanes, newton);
    eprintln!("{agreement}");
    assert!(agreement.passed(), "{agreement}");
    let unwrap = |runs: Vec<_>| {
        runs.into_iter()
            .map(|r: bladesail::Result<LaneResult>| r.unwrap())
            .collect()
    };
    (unwrap(on_gpu), unwrap(cpu))
}

/// The IATR with its elastic blade cut to one element (two blades): small enough for
/// lavapipe's loop budget per step.
pub fn small_blade_cases() -> Vec<Case> {
    let path = iatr_rotor_file("gpu-small", 1, 2);
    bladesail::batch::gpu_check::small_blade_cases(&path).expect("small cases parse")
}

/// How far a GPU lane is from its CPU twin, for bounds other than the f64 tolerance.
pub struct LaneErrors {
    /// Per metric, its relative error.
    pub metrics: Vec<(&'static str, f64)>,
    /// The worst kept sample's relative error (of the largest |value| of that quantity over the
    /// run), and which quantity at which time.
    pub worst_sample: (f64, String),
}

pub fn lane_errors(gpu: &LaneResult, cpu: &LaneResult) -> LaneErrors {
    let metrics = gpu
        .accumulator
        .metrics
        .values()
        .iter()
        .zip(cpu.accumulator.metrics.values())
        .map(|(&(what, a), (_, b))| (what, relative(a, b, 1e-9)))
        .collect();
    let worst =
        bladesail::solver::rotor_solver::worst_sample_difference(&gpu.samples, &cpu.samples, 1e-12);
    LaneErrors {
        metrics,
        worst_sample: (worst.difference, format!("samples ({})", worst.describe())),
    }
}
