//! Lane-steps per second of the GPU backend against the CPU backend (rayon over all cores) on
//! the same sweep-like batch of vacuum lanes (`batch::gpu_check::speed_cases`, the batch
//! `bladesail gpu-check` times): disengagements from full speed with dynamic actuation under
//! harmonic ship roll of different amplitudes, three blades per case.
//!
//! `BLADESAIL_BENCH_LANES` lists the lane counts (default `64`; `64,1024,8192` on a real GPU),
//! `BLADESAIL_BENCH_STEPS` the steps per lane (default 100, Δt = 1 ms),
//! `BLADESAIL_BENCH_ELASTIC_ELEMENTS` the elastic blade's elements (22 as built),
//! `BLADESAIL_BENCH_OUT` a file the table is appended to, line by line as it is measured. The
//! kernel is compiled before timing. Run with `cargo bench --bench gpu_rotor`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend};
use bladesail::batch::gpu::{AdapterPreference, GpuContext};
use bladesail::batch::gpu_check::{
    speed_cases, warm_up, write_rotor_variant, LaneSpeed, LANE_SPEED_HEADER,
};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

fn main() {
    let counts: Vec<usize> = std::env::var("BLADESAIL_BENCH_LANES")
        .unwrap_or_else(|_| "64".into())
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .expect("BLADESAIL_BENCH_LANES: comma-separated counts")
        })
        .collect();
    let steps: usize = std::env::var("BLADESAIL_BENCH_STEPS")
        .map(|s| s.parse().expect("BLADESAIL_BENCH_STEPS: a count"))
        .unwrap_or(100);
    let elastic: usize = std::env::var("BLADESAIL_BENCH_ELASTIC_ELEMENTS")
        .map(|s| {
            s.parse()
                .expect("BLADESAIL_BENCH_ELASTIC_ELEMENTS: a count")
        })
        .unwrap_or(22);
    let Some(ctx) = GpuContext::new(false, AdapterPreference::F64First, None)
        .ok()
        .filter(|c| c.has_shader_f64())
    else {
        eprintln!("gpu_rotor bench: no adapter with SHADER_F64; nothing to compare");
        return;
    };
    let start = Instant::now();
    let gpu = match GpuBackend::new(ctx) {
        Ok(gpu) => gpu,
        Err(e) => {
            eprintln!("gpu_rotor bench: {e}");
            return;
        }
    };
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    let rotor = write_rotor_variant(
        &source,
        &std::env::temp_dir(),
        &format!("bladesail-bench-iatr-{elastic}"),
        elastic,
        3,
    )
    .expect("bench rotor written");
    let out = std::env::var("BLADESAIL_BENCH_OUT").ok();
    // Each line goes out as it is measured, so that a run cut short keeps the counts it
    // finished.
    let emit = |text: &str| {
        print!("{text}");
        if let Some(path) = &out {
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .and_then(|mut f| f.write_all(text.as_bytes()))
                .expect("bench output written");
        }
    };
    emit(&format!(
        "gpu_rotor bench: {steps} steps per lane, Δt = 1 ms, IATR vacuum disengagements, {elastic} elastic elements\n\
         GPU: {}\nCPU: {}\nkernel built in {:.1} s\n{LANE_SPEED_HEADER}\n",
        gpu.name(),
        CpuBackend.name(),
        start.elapsed().as_secs_f64()
    ));
    warm_up(&gpu, &rotor).expect("bench cases parse");
    for &n in &counts {
        let batch = speed_cases(&rotor, n, steps).expect("bench cases parse");
        let line = format!("{}\n", LaneSpeed::measure(&gpu, &batch, n));
        emit(&line);
    }
}
