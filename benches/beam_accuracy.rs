//! Accuracy per cost of the beam core on the NREL 5 MW spinning blade
//! (`sweeps/beams/nrel5mw-spin.toml`, 30 s at Δt = 2 ms): the case at several element counts,
//! each run's tip-displacement history against the finest run's, and its wall time on one core.
//!
//! The error of a run is the RMS over the 30 s of |u(t) − u_ref(t)| (the tip displacement
//! vector in the root frame) divided by the RMS of |u_ref(t)|. `BLADESAIL_BENCH_ELEMENTS` lists
//! the element counts (default `6,12,24,48,96`), `BLADESAIL_BENCH_REFERENCE` the reference's
//! (default 192). Run with `cargo bench --bench beam_accuracy`; the curve goes to BENCHMARKS.md.

use bladesail::commands::beam::{run_file, BeamReport};
use bladesail::input::beam::BeamFile;
use bladesail::input::SourceMap;
use bladesail::output::parquet::read_f64_column;
use std::path::{Path, PathBuf};

const CASE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/sweeps/beams/nrel5mw-spin.toml"
);

fn counts(var: &str, default: &str) -> Vec<usize> {
    std::env::var(var)
        .unwrap_or_else(|_| default.into())
        .split(',')
        .map(|s| s.trim().parse().unwrap_or_else(|_| panic!("{var}: counts")))
        .collect()
}

/// The tip displacement history (u1, u2, u3 per sample) and the wall time of the case with
/// `elements` elements.
fn run(elements: usize) -> (Vec<[f64; 3]>, f64) {
    let text = std::fs::read_to_string(CASE).expect("the NREL case");
    assert!(
        text.contains("elements = 24"),
        "the case sets its element count"
    );
    let text = text.replacen("elements = 24", &format!("elements = {elements}"), 1);
    let path = Path::new(CASE);
    let (file, src): (BeamFile, SourceMap) = SourceMap::parse(path, &text).expect("case parses");
    let out: PathBuf = std::env::temp_dir().join(format!("bladesail-bench-accuracy-{elements}"));
    let BeamReport::Transient(report) = run_file(path, &file, &src, Some(&out)).expect("runs")
    else {
        panic!("the NREL case is a transient")
    };
    let column = |c: &str| read_f64_column(&report.history_path, c).expect("tip history");
    let (u1, u2, u3) = (column("tip_u1_m"), column("tip_u2_m"), column("tip_u3_m"));
    let tip = (0..u1.len()).map(|i| [u1[i], u2[i], u3[i]]).collect();
    let _ = std::fs::remove_dir_all(&out);
    (tip, report.wall_time_s)
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    (sum / n.max(1) as f64).sqrt()
}

fn main() {
    let elements = counts("BLADESAIL_BENCH_ELEMENTS", "6,12,24,48,96");
    let reference_elements = counts("BLADESAIL_BENCH_REFERENCE", "192")[0];
    let (reference, reference_s) = run(reference_elements);
    let norm = |u: &[f64; 3]| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    let scale = rms(reference.iter().map(norm));
    println!(
        "beam_accuracy: nrel5mw-spin, 30 s at Δt = 2 ms, one core; reference {reference_elements} \
         elements ({reference_s:.1} s), RMS |u_ref| = {scale:.4} m\n\
         elements   wall s   tip RMS error vs reference"
    );
    for n in elements {
        let (tip, wall) = run(n);
        assert_eq!(tip.len(), reference.len(), "same samples");
        let error = rms(tip
            .iter()
            .zip(&reference)
            .map(|(a, b)| norm(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]])))
            / scale;
        println!("{n:>8}   {wall:>6.2}   {:>6.2} %", 100.0 * error);
    }
}
