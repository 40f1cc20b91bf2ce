//! Lane-steps per second of the GPU backend against the CPU backend (rayon over all cores) on
//! the same sweep-like batch: IATR disengagements from full speed with dynamic actuation under
//! harmonic ship roll of different amplitudes, in vacuum, three blades per case.

use super::case_on_rotor;
use crate::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob};
use crate::batch::case::Case;
use crate::error::Result;
use serde::Serialize;
use std::fmt;
use std::path::Path;
use std::time::Instant;

/// One lane count's rates.
#[derive(Clone, Debug, Serialize)]
pub struct LaneSpeed {
    pub lanes: usize,
    pub steps: usize,
    pub gpu_lane_steps_per_s: f64,
    pub cpu_lane_steps_per_s: f64,
    pub gpu_failed: usize,
    pub cpu_failed: usize,
}

impl LaneSpeed {
    pub fn ratio(&self) -> f64 {
        self.gpu_lane_steps_per_s / self.cpu_lane_steps_per_s
    }
}

/// The columns of a [`LaneSpeed`] row.
pub const LANE_SPEED_HEADER: &str = "lanes  steps  GPU lane-steps/s  CPU lane-steps/s  GPU/CPU";

impl fmt::Display for LaneSpeed {
    /// One row under [`LANE_SPEED_HEADER`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:>5}  {:>5}  {:>16.0}  {:>16.0}  {:>7.2}",
            self.lanes,
            self.steps,
            self.gpu_lane_steps_per_s,
            self.cpu_lane_steps_per_s,
            self.ratio()
        )?;
        if self.gpu_failed + self.cpu_failed > 0 {
            write!(
                f,
                "  (failed lanes: GPU {}, CPU {})",
                self.gpu_failed, self.cpu_failed
            )?;
        }
        Ok(())
    }
}

/// Runs three lanes of two steps on `gpu`: the first dispatch JIT-compiles on some drivers,
/// which a timing must not include.
pub fn warm_up(gpu: &GpuBackend, rotor: &Path) -> Result<()> {
    let cases = speed_cases(rotor, 3, 2)?;
    gpu.run(&LaneJob::every_blade(&cases));
    Ok(())
}

/// Cases for `lanes` lanes of `steps` steps of Δt = 1 ms on `rotor`, a three-blade rotor file
/// (see [`super::write_rotor_variant`]).
pub fn speed_cases(rotor: &Path, lanes: usize, steps: usize) -> Result<Vec<Case>> {
    (0..lanes.div_ceil(3))
        .map(|i| {
            let roll = 0.5 + 4.0 * (i as f64 / lanes as f64);
            let body = format!(
                "[manoeuvre]\nprofile = \"disengage\"\nstart_s = 0.0\n\
                 [actuation]\nstrategy = \"dynamic\"\n\
                 [ship_motion]\nsource = \"harmonic\"\nroll = [{{ amplitude_deg = {roll}, frequency_hz = 0.1 }}]\n\
                 [numerics]\ndt_s = 1.0e-3\nt_end_s = {}\n[output]\nhistory_every = 1000000\n",
                steps as f64 * 1e-3
            );
            case_on_rotor(rotor, &format!("speed-{i}"), &body)
        })
        .collect()
}

fn rate(backend: &dyn Backend, jobs: &[LaneJob], steps: usize) -> (f64, usize) {
    let start = Instant::now();
    let results = backend.run(jobs);
    let seconds = start.elapsed().as_secs_f64();
    let failed = results.iter().filter(|r| r.is_err()).count();
    ((jobs.len() * steps) as f64 / seconds, failed)
}

impl LaneSpeed {
    /// The first `lanes` blades of `cases` ([`speed_cases`]) on the GPU, then on the CPU.
    pub fn measure(gpu: &GpuBackend, cases: &[Case], lanes: usize) -> LaneSpeed {
        let jobs: Vec<LaneJob> = LaneJob::every_blade(cases)
            .into_iter()
            .take(lanes)
            .collect();
        let steps = cases.first().map_or(0, |c| c.steps());
        let (g, gpu_failed) = rate(gpu, &jobs, steps);
        let (c, cpu_failed) = rate(&CpuBackend, &jobs, steps);
        LaneSpeed {
            lanes: jobs.len(),
            steps,
            gpu_lane_steps_per_s: g,
            cpu_lane_steps_per_s: c,
            gpu_failed,
            cpu_failed,
        }
    }
}
