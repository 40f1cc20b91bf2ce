//! The GPU's self-check: every WGSL twin against its Rust function on random inputs, rotor
//! lanes against the CPU backend, and lane-steps per second on both backends.
//!
//! `bladesail gpu-check` and the GPU tests (`tests/gpu_*.rs`) call these same functions, so a
//! user's check on their own GPU is the test suite's check, with the same inputs and the same
//! tolerances. Each check returns an [`Agreement`]: per quantity its worst relative difference
//! and tolerance, and the disagreements; errors of the device itself (a kernel that does not
//! compile, a dispatch that fails) are `Err`.

mod aero;
mod beam;
mod hub;
mod lanes;
mod speed;

pub use aero::AeroTwinData;
pub use beam::beam_element;
pub use hub::hub_and_block_solve;
pub use lanes::{
    case_on_rotor, ch9_airwake_cases, lanes_against_cpu, relative, small_blade_cases,
    write_rotor_variant, NewtonIterations,
};
// The twin tests' own inputs and tolerances.
#[cfg(feature = "internals")]
pub use {
    aero::{synthetic_airfoil_table, AERO_TWIN_LANES},
    beam::BEAM_TWIN_TOLERANCE,
    hub::{HUB_TWIN_QUANTITIES, HUB_TWIN_TOLERANCE},
    lanes::{lane_agreement, LANE_TOLERANCE},
};
pub use speed::{speed_cases, warm_up, LaneSpeed, LANE_SPEED_HEADER};

use serde::Serialize;
use std::fmt;

/// A small deterministic generator of random inputs.
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [-1, 1). Not an `Iterator`: the stream never ends.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * 0.5 * (self.next() + 1.0)
    }
}

/// One quantity's worst difference over the lanes: the lane where it came closest to its
/// tolerance (which may vary by lane).
#[derive(Clone, Debug, Serialize)]
pub struct Quantity {
    pub what: String,
    /// `|gpu − cpu| / max(scale, |cpu|)` there.
    pub worst_relative: f64,
    /// The tolerance of that lane.
    pub tolerance: f64,
    /// The values where the worst difference was seen.
    pub gpu: f64,
    pub cpu: f64,
}

/// The disagreements kept for a message; the rest are counted.
const KEPT_FAILURES: usize = 40;

/// How far a GPU twin is from its CPU function.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Agreement {
    pub name: String,
    /// Lanes compared.
    pub lanes: usize,
    pub quantities: Vec<Quantity>,
    /// The first disagreements, each with its lane and values.
    pub failures: Vec<String>,
    pub failure_count: usize,
    /// What the random lanes covered (e.g. model × flow regime), with counts.
    pub coverage: Vec<(String, usize)>,
    /// Wall time of the GPU evaluation, s.
    pub gpu_seconds: f64,
}

impl Agreement {
    pub fn new(name: &str, lanes: usize) -> Agreement {
        Agreement {
            name: name.into(),
            lanes,
            ..Agreement::default()
        }
    }

    /// Checks `gpu` against `cpu` within `tolerance · max(scale, |cpu|)` ([`relative`]); NaN
    /// always fails.
    pub fn check(
        &mut self,
        what: &str,
        lane: usize,
        gpu: f64,
        cpu: f64,
        scale: f64,
        tolerance: f64,
    ) {
        let e = relative(gpu, cpu, scale.max(f64::MIN_POSITIVE));
        if e > tolerance {
            self.fail(format!(
                "{what}, lane {lane}: GPU {gpu:e} vs CPU {cpu:e} (relative {e:e} > {tolerance:e})"
            ));
        }
        let worse = |q: &Quantity| e / tolerance > q.worst_relative / q.tolerance;
        match self.quantities.iter_mut().find(|q| q.what == what) {
            Some(q) if worse(q) => {
                q.worst_relative = e;
                q.tolerance = tolerance;
                q.gpu = gpu;
                q.cpu = cpu;
            }
            Some(_) => {}
            None => self.quantities.push(Quantity {
                what: what.into(),
                worst_relative: e,
                tolerance,
                gpu,
                cpu,
            }),
        }
    }

    /// Entry by entry, [`Agreement::check`] over two slices of the same length.
    pub fn check_all(
        &mut self,
        what: &str,
        lane: usize,
        gpu: &[f64],
        cpu: &[f64],
        scale: f64,
        tolerance: f64,
    ) {
        if gpu.len() != cpu.len() {
            self.fail(format!(
                "{what}, lane {lane}: {} values on the GPU, {} on the CPU",
                gpu.len(),
                cpu.len()
            ));
            return;
        }
        for (g, c) in gpu.iter().zip(cpu) {
            self.check(what, lane, *g, *c, scale, tolerance);
        }
    }

    /// A disagreement that is not a value (a count, a missing lane).
    pub fn fail(&mut self, message: String) {
        if self.failures.len() < KEPT_FAILURES {
            self.failures.push(message);
        }
        self.failure_count += 1;
    }

    /// No disagreement, and something was compared.
    pub fn passed(&self) -> bool {
        self.failure_count == 0 && self.lanes > 0 && !self.quantities.is_empty()
    }

    /// Fails unless every one of `expected` was checked.
    pub fn require_quantities(&mut self, expected: &[&str]) {
        for what in expected {
            if self.worst(what).is_none() {
                self.fail(format!("{what} was not compared"));
            }
        }
    }

    /// The worst relative difference of `what`, if it was checked.
    pub fn worst(&self, what: &str) -> Option<f64> {
        self.quantities
            .iter()
            .find(|q| q.what == what)
            .map(|q| q.worst_relative)
    }
}

impl fmt::Display for Agreement {
    /// The outcome, the quantity closest to its tolerance, what the lanes covered, and the
    /// disagreements; every quantity is in the JSON report.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {} lanes, {} quantities, {} ({:.2} s on the GPU)",
            self.name,
            self.lanes,
            self.quantities.len(),
            if self.passed() {
                "agrees".to_string()
            } else if self.failure_count == 0 {
                "nothing compared".to_string()
            } else {
                format!("{} disagreements", self.failure_count)
            },
            self.gpu_seconds
        )?;
        let closest = self.quantities.iter().max_by(|a, b| {
            (a.worst_relative / a.tolerance).total_cmp(&(b.worst_relative / b.tolerance))
        });
        if let Some(q) = closest {
            writeln!(
                f,
                "  closest to its tolerance: {} {:.2e} of {:.0e} (GPU {:e}, CPU {:e})",
                q.what, q.worst_relative, q.tolerance, q.gpu, q.cpu
            )?;
        }
        if !self.coverage.is_empty() {
            writeln!(f, "  covered: {} cases of the inputs", self.coverage.len())?;
        }
        for m in &self.failures {
            writeln!(f, "  FAILED {m}")?;
        }
        if self.failure_count > self.failures.len() {
            writeln!(
                f,
                "  … and {} more",
                self.failure_count - self.failures.len()
            )?;
        }
        Ok(())
    }
}
