//! Studies over a sweep's grid (docs/studies.md): the strike probability of `[monte_carlo]`
//! against a probability known by construction, and the optimum of `[optimize]` against a
//! brute-force scan of the same variable.

use bladesail::output::cases::read_cases;
use bladesail::CaseStatus;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bladesail(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> String {
    let out = bladesail(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn folder(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-study-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    std::fs::copy(
        format!("{root}/sweeps/rotors/iatr.toml"),
        dir.join("rotor.toml"),
    )
    .unwrap();
    dir
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A few steps of the IATR at rest on its droop stops in vacuum: every run gives the same
/// downward tip deflection d.
const AT_REST: &str = r#"
rotor = "rotor.toml"
[manoeuvre]
profile = "engage"
[numerics]
dt_s = 2.0e-3
t_end_s = 0.01
"#;

/// With the strike threshold drawn uniformly from [a, b) and every run's tip at d, a strike
/// (d < −threshold) has probability p = (|d| − a)/(b − a) by construction. Disjoint blocks of
/// N samples give independent estimates, whose RMS error must follow √(p(1 − p)/N): 1/√N.
#[test]
fn strike_probability_converges_as_one_over_root_n() {
    let dir = folder("mc");
    std::fs::write(dir.join("base.toml"), AT_REST).unwrap();
    std::fs::write(dir.join("one.toml"), "base = \"base.toml\"\n").unwrap();
    ok(&[
        "sweep",
        "--backend",
        "cpu",
        "--out",
        path(&dir.join("one")),
        path(&dir.join("one.toml")),
    ]);
    let d = read_cases(&dir.join("one/cases.parquet")).unwrap()[0]
        .metrics
        .tip_down_pct_r;
    assert!(d < -0.1, "the blade rests below the hub: tip {d} %R");
    let (a, b) = (0.7 * d.abs(), 1.7 * d.abs());
    let p = (d.abs() - a) / (b - a);

    const SAMPLES: usize = 256;
    let mut estimates: Vec<Vec<f64>> = vec![Vec::new(); 3];
    let blocks = [16, 64, 256];
    let mut covered = 0;
    let mut intervals = 0;
    for seed in 1..=4 {
        std::fs::write(
            dir.join("mc.toml"),
            format!(
                "base = \"base.toml\"\n[monte_carlo]\nsamples = {SAMPLES}\nseed = {seed}\n\
                 [monte_carlo.draw]\n\"output.strike_threshold_pct_r\" = [{a}, {b}]\n"
            ),
        )
        .unwrap();
        let out = dir.join(format!("mc{seed}"));
        ok(&[
            "sweep",
            "--backend",
            "cpu",
            "--out",
            path(&out),
            path(&dir.join("mc.toml")),
        ]);
        let rows = read_cases(&out.join("cases.parquet")).unwrap();
        assert_eq!(rows.len(), SAMPLES);
        assert!(rows
            .iter()
            .all(|r| r.status == CaseStatus::Ok && r.metrics.tip_down_pct_r == d));
        let strikes: Vec<bool> = rows.iter().map(|r| r.metrics.tunnel_strike).collect();
        for (k, &n) in blocks.iter().enumerate() {
            for block in strikes.chunks(n) {
                let hits = block.iter().filter(|s| **s).count();
                estimates[k].push(hits as f64 / n as f64);
                if n == 16 {
                    let (lo, hi) = bladesail::batch::study::wilson_interval(hits, n, 0.95);
                    intervals += 1;
                    covered += usize::from(lo <= p && p <= hi);
                }
            }
        }
        // The study's own table says the same of the whole run.
        let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
        let total = strikes.iter().filter(|s| **s).count();
        assert!(
            summary.contains(&format!("| {total}/{SAMPLES} |")),
            "{summary}"
        );
    }
    let rms: Vec<f64> = estimates
        .iter()
        .map(|e| (e.iter().map(|x| (x - p).powi(2)).sum::<f64>() / e.len() as f64).sqrt())
        .collect();
    for (k, &n) in blocks.iter().enumerate() {
        let theory = (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (0.6..1.5).contains(&(rms[k] / theory)),
            "N = {n}: RMS error {:.4} against √(p(1−p)/N) = {theory:.4} (p = {p:.3}, {} blocks)",
            rms[k],
            estimates[k].len()
        );
    }
    // Sixteen times the samples, a quarter of the error.
    let ratio = rms[0] / rms[2];
    assert!(
        (2.5..6.5).contains(&ratio),
        "RMS(16)/RMS(256) = {ratio:.2}, 1/√N gives 4"
    );
    let coverage = covered as f64 / intervals as f64;
    assert!(
        coverage >= 0.88,
        "the 95 % Wilson interval covers p in {coverage:.2} of the blocks"
    );
}

/// The dynamic strategy (Eqs. 9.11/9.12) on the IATR at 60 kn: the optimiser's switch
/// multiplier at each WOD of the ring is at least as good as the best of the thesis's tabulated
/// multipliers (Tables 9.6–9.9: A = 0.5 … 2.0), and as good as a brute-force scan of A over
/// the same bounds at a spacing of 0.125, within what the objective changes over one spacing
/// around the scan's best point. Three WODs where A matters (at the head and tail winds the
/// largest deflection does not depend on it), cut at 7 s: the deflection's peak comes in the
/// run-up (3 to 6.33 s).
#[test]
fn optimum_switch_beats_the_tabulated_multipliers_and_a_fine_scan() {
    let dir = folder("opt");
    let root = env!("CARGO_MANIFEST_DIR");
    let base = std::fs::read_to_string(format!("{root}/sweeps/cases/iatr-engage.toml"))
        .unwrap()
        .replace("../rotors/iatr.toml", "rotor.toml")
        .replace("t_end_s = 10.0", "t_end_s = 7.0");
    std::fs::write(dir.join("base.toml"), base).unwrap();
    let ring = r#"
[axes]
"environment.wind_kn" = [60]
"environment.wod_deg" = [90, 165, 210]
"actuator" = ["mfc"]
"actuation.strategy" = ["dynamic"]
"#;
    std::fs::write(
        dir.join("optimize.toml"),
        format!(
            "base = \"base.toml\"\n{ring}\n[optimize]\nminimize = \"abs(tip_down_pct_r)\"\n\
             max_evaluations = 14\ntolerance = 0.02\n\
             reference = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]\n\
             [[optimize.variable]]\nkey = \"actuation.switch_multiplier\"\nbounds = [0.25, 2.5]\n"
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("scan.toml"),
        format!(
            "base = \"base.toml\"\n{ring}\"actuation.switch_multiplier\" = \
             {{ from = 0.25, to = 2.5, step = 0.125 }}\n"
        ),
    )
    .unwrap();
    let opt_dir = dir.join("opt");
    ok(&[
        "sweep",
        "--backend",
        "cpu",
        "--out",
        path(&opt_dir),
        path(&dir.join("optimize.toml")),
    ]);
    ok(&[
        "sweep",
        "--backend",
        "cpu",
        "--out",
        path(&dir.join("scan")),
        path(&dir.join("scan.toml")),
    ]);

    let optimum = opt_dir.join("optimum.parquet");
    let column = |name: &str| bladesail::output::parquet::read_f64_column(&optimum, name).unwrap();
    let (wods, best, objective, reference) = (
        column("environment.wod_deg"),
        column("best.actuation.switch_multiplier"),
        column("objective"),
        column("reference_objective"),
    );
    let scan = read_cases(&dir.join("scan/cases.parquet")).unwrap();
    let mut improved = 0;
    for (k, &wod) in wods.iter().enumerate() {
        // The scan's points at this WOD, in A order (A is the sweep's fastest axis).
        let points: Vec<(f64, f64)> = scan
            .iter()
            .filter(|r| {
                r.axis_values.iter().any(|(key, v)| {
                    key == "environment.wod_deg"
                        && v.as_float().or(v.as_integer().map(|i| i as f64)) == Some(wod)
                })
            })
            .map(|r| {
                let a = r
                    .axis_values
                    .iter()
                    .find(|(key, _)| key == "actuation.switch_multiplier")
                    .unwrap()
                    .1
                    .as_float()
                    .unwrap();
                (a, r.metrics.tip_down_pct_r.abs())
            })
            .collect();
        assert_eq!(points.len(), 19);
        let i = (0..points.len())
            .min_by(|&a, &b| points[a].1.total_cmp(&points[b].1))
            .unwrap();
        let spread = [i.saturating_sub(1), (i + 1).min(points.len() - 1)]
            .iter()
            .map(|&j| (points[j].1 - points[i].1).abs())
            .fold(0.0, f64::max);
        let tabulated = points
            .iter()
            .filter(|(a, _)| {
                [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
                    .iter()
                    .any(|t| (t - a).abs() < 1e-9)
            })
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (reference[k] - tabulated).abs() < 1e-9,
            "WOD {wod}: the study's best tabulated A gives {} %R, the scan's {tabulated} %R",
            reference[k]
        );
        assert!(
            objective[k] <= tabulated,
            "WOD {wod}: optimum A = {} gives {} %R, worse than the best tabulated A's {tabulated} %R",
            best[k],
            objective[k]
        );
        assert!(
            objective[k] <= points[i].1 + spread,
            "WOD {wod}: optimum A = {} gives {} %R; the scan's best is A = {} with {} %R (±{spread} over one spacing)",
            best[k],
            objective[k],
            points[i].0,
            points[i].1
        );
        improved += usize::from(objective[k] < tabulated - 1e-6);
    }
    assert!(
        improved >= 1,
        "the search improves on the tabulated multipliers somewhere on the ring"
    );
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ok(args)).unwrap()
}

/// The robust timing (a search over a statistic of the samples) runs every candidate's samples,
/// reports the statistics at the optimum, and resumes: a finished folder replays every run from
/// its table, and one cut short reruns only the runs it lost, to the same files.
#[test]
fn robust_study_runs_every_sample_and_resumes_to_the_same_files() {
    let dir = folder("robust");
    std::fs::write(dir.join("base.toml"), AT_REST).unwrap();
    std::fs::write(
        dir.join("robust.toml"),
        r#"base = "base.toml"
[optimize]
minimize = "p95(abs(tip_down_pct_r))"
subject_to = ["strike_probability < 0.9"]
method = "golden-section"
max_evaluations = 6
reference = [-2.0, 2.0]
[[optimize.variable]]
key = "hub.collective_deg"
bounds = [-4.0, 4.0]
[monte_carlo]
samples = 8
[monte_carlo.draw]
"output.strike_threshold_pct_r" = [0.5, 8.0]
"#,
    )
    .unwrap();
    let out = dir.join("out");
    let file = dir.join("robust.toml");
    let run = |resume: bool| {
        let mut args = vec!["sweep", "--backend", "cpu", "--json", "--out", path(&out)];
        if resume {
            args.push("--resume");
        }
        args.push(path(&file));
        json(&args)
    };
    let first = run(false);
    let runs = first["runs"].as_u64().unwrap() as usize;
    let rows = read_cases(&out.join("cases.parquet")).unwrap();
    assert_eq!(rows.len(), runs);
    assert_eq!(runs % 8, 0, "every candidate runs its 8 samples");
    let evaluations =
        bladesail::output::parquet::read_f64_column(&out.join("optimum.parquet"), "evaluations")
            .unwrap();
    assert_eq!(evaluations[0] as usize * 8, runs);
    let probability = bladesail::output::parquet::read_f64_column(
        &out.join("optimum.parquet"),
        "strike_probability",
    )
    .unwrap();
    assert!(
        (0.0..0.9).contains(&probability[0]),
        "the constraint holds at the optimum: {probability:?}"
    );
    let files = ["optimum.parquet", "searches.parquet", "summary.md"];
    let read = |f: &str| std::fs::read(out.join(f)).unwrap();
    let before: Vec<Vec<u8>> = files.iter().map(|f| read(f)).collect();

    let again = run(true);
    assert_eq!(again["runs_resumed"].as_u64(), Some(runs as u64), "{again}");
    assert!(files.iter().zip(&before).all(|(f, b)| read(f) == *b));

    let report = bladesail(&["report", path(&out)]);
    assert_eq!(report.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&report.stderr).contains("holds a study (optimize+monte-carlo)")
    );

    // Cut the table short, as a kill between checkpoints leaves it.
    bladesail::output::cases::write_cases(&out.join("cases.parquet"), &rows[..runs / 2]).unwrap();
    let resumed = run(true);
    assert_eq!(
        resumed["runs_resumed"].as_u64(),
        Some((runs / 2) as u64),
        "{resumed}"
    );
    assert_eq!(resumed["runs"].as_u64(), Some(runs as u64));
    assert!(files.iter().zip(&before).all(|(f, b)| read(f) == *b));
}

/// A study's mistakes are named with the file, the key and what is allowed, before any run.
#[test]
fn study_inputs_are_checked_with_their_keys() {
    let dir = folder("bad");
    std::fs::write(dir.join("base.toml"), AT_REST).unwrap();
    let variable = "[[optimize.variable]]\nkey = \"hub.collective_deg\"\nbounds = [-4.0, 4.0]\n";
    let cases: [(&str, String, &str); 9] = [
        ("simplex", "[optimize]\nminimize = \"tip_up_pct_r\"\nmethod = \"nelder-mead\"\nmax_evaluations = 2\n[[optimize.variable]]\nkey = \"hub.collective_deg\"\nbounds = [-4.0, 4.0]\n[[optimize.variable]]\nkey = \"numerics.dt_s\"\nbounds = [1.0e-3, 2.0e-3]\n".into(), "nelder-mead needs at least 3"),
        // A draw whose range holds values no case takes is refused before any run, not at the
        // sample that draws one.
        ("extremes", "[monte_carlo]\nsamples = 4\n[monte_carlo.draw]\n\"output.strike_threshold_pct_r\" = [-0.5, 8.0]\n".into(), "strike_threshold_pct_r"),
        ("bounds", "[optimize]\nminimize = \"tip_up_pct_r\"\n[[optimize.variable]]\nkey = \"hub.collective_deg\"\nbounds = [4.0, -4.0]\n".into(), "lower < upper"),
        ("metric", format!("[optimize]\nminimize = \"abs(tip_sideways)\"\n{variable}"), "allowed are tip_down_pct_r"),
        ("sampled", format!("[optimize]\nminimize = \"strike_probability\"\n{variable}"), "needs a [monte_carlo] table"),
        ("swept", format!("[axes]\n\"hub.collective_deg\" = [0.0, 1.0]\n[optimize]\nminimize = \"tip_up_pct_r\"\n{variable}"), "is swept on an axis"),
        ("reference", format!("[optimize]\nminimize = \"tip_up_pct_r\"\nreference = [9.0]\n{variable}"), "outside its bounds"),
        ("samples", "[monte_carlo]\nsamples = 0\n[monte_carlo.draw]\n\"manoeuvre.initial_azimuth_deg\" = [0.0, 360.0]\n".into(), "must lie in 1…100000"),
        ("draw", "[monte_carlo]\nsamples = 4\n[monte_carlo.draw]\n\"manoeuvre.initial_azimuth_deg\" = \"uniform\"\n".into(), "\"seed\""),
    ];
    for (tag, body, expected) in cases {
        let file = dir.join(format!("{tag}.toml"));
        std::fs::write(&file, format!("base = \"base.toml\"\n{body}")).unwrap();
        let out = bladesail(&[
            "sweep",
            "--backend",
            "cpu",
            "--out",
            path(&dir.join(tag)),
            path(&file),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{tag}: {stderr}");
        assert!(
            stderr.contains(expected) && stderr.contains(&format!("{tag}.toml")),
            "{tag}: {stderr}"
        );
        assert!(
            !dir.join(tag).exists(),
            "{tag}: a refused study leaves no folder"
        );
    }
    std::fs::write(
        dir.join("shard.toml"),
        "base = \"base.toml\"\n[monte_carlo]\nsamples = 4\n[monte_carlo.draw]\n\"manoeuvre.initial_azimuth_deg\" = [0.0, 360.0]\n",
    )
    .unwrap();
    let out = bladesail(&[
        "sweep",
        "--shard",
        "0/2",
        "--out",
        path(&dir.join("s")),
        path(&dir.join("shard.toml")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--shard splits plain grids only"));
    let out = bladesail(&[
        "slurm",
        "--tasks",
        "2",
        "--out",
        path(&dir.join("s")),
        path(&dir.join("shard.toml")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("splits plain grids only"));
    assert!(!dir.join("s").exists());
}
