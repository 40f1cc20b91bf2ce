//! Lane-steps per second of the GPU backend against the CPU backend (rayon over all cores) on
//! the same sweep-like batch of vacuum lanes: disengagements from full speed with dynamic
//! actuation under harmonic ship motions of different amplitudes, one case per three lanes.
//!
//! `BLADESAIL_BENCH_LANES` lists the lane counts (default `64`; `64,1024,8192` on a real GPU),
//! `BLADESAIL_BENCH_STEPS` the steps per lane (default 100, Δt = 1 ms),
//! `BLADESAIL_BENCH_ELASTIC_ELEMENTS` the elastic blade's elements (22 as built),
//! `BLADESAIL_BENCH_OUT` a file the table is appended to, line by line as it is measured. The
//! kernel is compiled before timing. Run with `cargo bench --bench gpu_rotor`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob};
use bladesail::batch::case::Case;
use bladesail::batch::gpu::{AdapterPreference, GpuContext};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// The IATR with `elastic` elements in its elastic blade (22 as built), written where the
/// cases can read it.
fn rotor_file(elastic: usize) -> std::path::PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/sweeps/rotors/iatr.toml"))
        .expect("the IATR rotor file");
    let path = std::env::temp_dir().join(format!("bladesail-bench-iatr-{elastic}.toml"));
    std::fs::write(
        &path,
        text.replace("elements = 22", &format!("elements = {elastic}")),
    )
    .expect("bench rotor written");
    path
}

fn cases(lanes: usize, steps: usize, elastic: usize) -> Vec<Case> {
    let rotor = rotor_file(elastic);
    (0..lanes.div_ceil(3))
        .map(|i| {
            let roll = 0.5 + 4.0 * (i as f64 / lanes as f64);
            let text = format!(
                "name = \"bench-{i}\"\nrotor = {:?}\n[manoeuvre]\nprofile = \"disengage\"\nstart_s = 0.0\n\
                 [actuation]\nstrategy = \"dynamic\"\n\
                 [ship_motion]\nsource = \"harmonic\"\nroll = [{{ amplitude_deg = {roll}, frequency_hz = 0.1 }}]\n\
                 [numerics]\ndt_s = 1.0e-3\nt_end_s = {}\n[output]\nhistory_every = 1000000\n",
                rotor.display().to_string(),
                steps as f64 * 1e-3
            );
            Case::parse(Path::new("bench.toml"), &text).expect("bench case parses")
        })
        .collect()
}

fn lane_steps_per_s(backend: &dyn Backend, jobs: &[LaneJob], steps: usize) -> (f64, usize) {
    let start = Instant::now();
    let results = backend.run(jobs);
    let seconds = start.elapsed().as_secs_f64();
    let failed = results.iter().filter(|r| r.is_err()).count();
    ((jobs.len() * steps) as f64 / seconds, failed)
}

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
    let Some(ctx) = GpuContext::new(false, AdapterPreference::F64First)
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
    let out = std::env::var("BLADESAIL_BENCH_OUT").ok();
    // Each line goes out as it is measured, so that a run cut short (gpu-check.sh's timeout)
    // keeps the counts it finished.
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
         GPU: {}\nCPU: {}\nkernel built in {:.1} s\n\
         lanes   GPU lane-steps/s   CPU lane-steps/s   GPU/CPU\n",
        gpu.name(),
        CpuBackend.name(),
        start.elapsed().as_secs_f64()
    ));
    // The first dispatch JIT-compiles on some drivers: warm up outside the timing.
    let warm = cases(3, 2, elastic);
    let warm_jobs: Vec<LaneJob> = (0..3)
        .map(|b| LaneJob {
            case: &warm[0],
            blade: b,
        })
        .collect();
    gpu.run(&warm_jobs);
    for &n in &counts {
        let batch = cases(n, steps, elastic);
        let jobs: Vec<LaneJob> = LaneJob::every_blade(&batch).into_iter().take(n).collect();
        let (g, gf) = lane_steps_per_s(&gpu, &jobs, steps);
        let (c, cf) = lane_steps_per_s(&CpuBackend, &jobs, steps);
        let line = format!(
            "{n:>5}   {g:>16.0}   {c:>16.0}   {:>7.2}{}\n",
            g / c,
            if gf + cf > 0 {
                format!("  (failed lanes: GPU {gf}, CPU {cf})")
            } else {
                String::new()
            }
        );
        emit(&line);
    }
}
