//! Rotor throughput on one core: lane-steps per second for the IATR engagement in vacuum
//! (`sweeps/cases/iatr-engage-vacuum.toml`, one blade, Δt = 1e-3 s, 10 s). Run with
//! `RAYON_NUM_THREADS=1 cargo bench --bench rotor`; the figures go to BENCHMARKS.md.

use bladesail::batch::case::Case;
use std::path::Path;
use std::time::Instant;

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/cases/iatr-engage-vacuum.toml");
    let case = Case::load(&path).expect("the built-in case loads");
    let mut best = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..3 {
        let started = Instant::now();
        let run = case.run_blade(0, &|| {}).expect("the engagement runs");
        best = best.min(started.elapsed().as_secs_f64());
        steps = run.statistics.steps;
    }
    println!(
        "iatr-engage-vacuum, one blade: {steps} steps in {best:.3} s (best of 3): {:.0} lane-steps/s",
        steps as f64 / best
    );
}
