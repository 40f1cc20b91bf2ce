//! `bladesail sweep --backend`: `auto` without a hardware GPU runs on the CPU with a one-line
//! notice and says so in the manifest; `gpu` runs IATR sweeps with the CPU's per-case metrics,
//! and refuses, before any work and with the reason, what no adapter here can run (a blade too
//! large for lavapipe's loop budget, in vacuum or in wind; no adapter); `--gpu-precision f32`
//! runs the f32 kernel, says so and records it.

use bladesail::batch::gpu::{AdapterPreference, GpuContext};
use bladesail::output::cases::read_cases;
use bladesail::CaseRow;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::common;
use common::gpu_lanes::{iatr_rotor_file, relative};

/// A folder with a two-case sweep of short one-blade IATR engagements, in vacuum or in wind.
fn setup(tag: &str, aero: bool) -> PathBuf {
    setup_with(tag, aero, 22, "\"manoeuvre.start_s\" = [0.05, 0.1]")
}

/// As [`setup`], with `elastic` elements in the elastic blade and the given sweep axes.
fn setup_with(tag: &str, aero: bool, elastic: usize, axes: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-backend-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let rotor = iatr_rotor_file(&format!("backend-{tag}"), elastic, 1);
    let environment = if aero {
        "[environment]\nmodel = \"linear\"\nwind_kn = 45.0\nwod_deg = 90.0\n"
    } else {
        ""
    };
    std::fs::write(
        dir.join("base.toml"),
        format!(
            "rotor = {:?}\n[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.1\nduration_s = 0.2\n\
             {environment}[numerics]\ndt_s = 2.0e-3\nt_end_s = 0.2\n",
            rotor.display().to_string()
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        format!("name = \"backend-test\"\nbase = \"base.toml\"\n[axes]\n{axes}\n"),
    )
    .unwrap();
    dir
}

/// `bladesail sweep --backend BACKEND` on the folder's sweep, into `dir/out`.
fn sweep(dir: &Path, backend: &str) -> Output {
    sweep_into(dir, backend, "out")
}

fn sweep_into(dir: &Path, backend: &str, out: &str) -> Output {
    sweep_with(dir, &["--backend", backend], out)
}

/// `bladesail sweep ARGS` on the folder's sweep, into `dir/out`.
fn sweep_with(dir: &Path, args: &[&str], out: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(dir.join(out))
        .arg(dir.join("sweep.toml"))
        .output()
        .expect("bladesail runs")
}

/// The sweep on `backend` into `dir/BACKEND`, which must succeed; its cases table and manifest.
fn sweep_table(dir: &Path, backend: &str) -> (Vec<CaseRow>, serde_json::Value) {
    let (cases, manifest, _) = sweep_table_with(dir, &["--backend", backend], backend);
    (cases, manifest)
}

/// `bladesail sweep ARGS` into `dir/out`, which must succeed; its cases table, manifest and
/// stderr.
fn sweep_table_with(
    dir: &Path,
    args: &[&str],
    out: &str,
) -> (Vec<CaseRow>, serde_json::Value, String) {
    let run = sweep_with(dir, args, out);
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{args:?}: {stderr}");
    let out = dir.join(out);
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    let cases = read_cases(&out.join("cases.parquet")).unwrap();
    (cases, serde_json::from_str(&manifest).unwrap(), stderr)
}

/// The sweep on `--backend gpu --gpu-precision f32` into `dir/gpu`, which must succeed and
/// record f32 in its manifest; as [`sweep_table_with`].
fn sweep_in_f32(dir: &Path) -> (Vec<CaseRow>, serde_json::Value, String) {
    let run = sweep_table_with(dir, &["--backend", "gpu", "--gpu-precision", "f32"], "gpu");
    assert_eq!(run.1["precision"], "f32", "{}", run.1);
    run
}

#[test]
fn auto_without_a_hardware_gpu_runs_on_the_cpu_with_a_notice() {
    if let Ok(ctx) = GpuContext::new(true, AdapterPreference::F64First, None) {
        eprintln!(
            "hardware adapter {}: auto may take the GPU; not checked here",
            ctx.describe()
        );
        return;
    }
    let dir = setup("auto", false);
    let run = sweep(&dir, "auto");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "auto runs: {stderr}");
    let notices: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("backend auto:"))
        .collect();
    assert_eq!(notices.len(), 1, "one notice line: {stderr}");
    assert!(notices[0].ends_with("running on the CPU"), "{}", notices[0]);
    let manifest = std::fs::read_to_string(dir.join("out/manifest.json")).unwrap();
    let manifest: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    assert_eq!(manifest["backend"], "cpu");
    assert!(manifest["adapter"].is_null());
    assert_eq!(manifest["cases_ok"], 2);
}

#[test]
fn gpu_refuses_a_sweep_no_adapter_here_can_run_before_any_work() {
    // A 40-element blade in vacuum and in wind: refused by the self-check for lavapipe's loop
    // budget (one Newton pass over 40 elements loops more than 65 535 times), or for having no
    // adapter at all.
    let cap = GpuContext::new(false, AdapterPreference::F64First, None)
        .ok()
        .map(|ctx| ctx.loop_iteration_limit().unwrap());
    if cap == Some(None) {
        eprintln!("an adapter without a loop cap: --backend gpu may run here; not checked");
        return;
    }
    let reason = match cap {
        Some(Some(_)) => "loop budget",
        _ => "no adapter",
    };
    for (tag, aero) in [("gpu-vacuum", false), ("gpu-aero", true)] {
        let dir = setup_with(tag, aero, 40, "\"manoeuvre.start_s\" = [0.05, 0.1]");
        let run = sweep(&dir, "gpu");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{tag}");
        assert!(
            stderr.contains("--backend gpu: ") && stderr.contains(reason),
            "{tag}: {stderr}"
        );
        assert!(
            !dir.join("out").exists(),
            "{tag}: no output before the refusal"
        );
    }
}

/// Sweeps of the IATR blade as built (22 elastic elements, one blade), in vacuum and in the
/// Ch. 9 linear airwake with von Kármán turbulence: engagements and disengagements with and
/// without dynamic twist, under deck roll, give the same per-case metrics on `--backend gpu` as
/// on `cpu`, within 1e-6 relative.
#[test]
fn a_sweep_gives_the_same_metrics_on_the_gpu_as_on_the_cpu() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    for wind in [false, true] {
        sweep_on_both_backends_agrees(wind);
    }
}

/// Engagements and disengagements, with and without dynamic twist.
const PROFILE_BY_STRATEGY: &str = "\"manoeuvre.profile\" = [\"engage\", \"disengage\"]\n\
                                   \"actuation.strategy\" = [\"none\", \"dynamic\"]";

/// A sweep of a blade of `elastic` elements over `axes` (by default an engagement from 0.1 s)
/// under deck roll, in vacuum or in the linear airwake with turbulence.
fn blade_sweep(tag: &str, wind: bool, elastic: usize, axes: &str) -> PathBuf {
    let dir = setup_with(tag, wind, elastic, axes);
    let base = std::fs::read_to_string(dir.join("base.toml")).unwrap();
    let mut base = base.replace("duration_s = 0.2\n", "")
        + "[ship_motion]\nsource = \"harmonic\"\nroll = [{ amplitude_deg = 3.0, frequency_hz = 0.12 }]\n";
    if wind {
        base = base.replace(
            "wod_deg = 90.0\n",
            "wod_deg = 90.0\nturbulence = { seed = 1, intensity = 0.1 }\n",
        ) + "[aero]\ndensity_factor = 1.28\n";
        assert!(base.contains("turbulence"));
    }
    std::fs::write(dir.join("base.toml"), base).unwrap();
    dir
}

fn sweep_on_both_backends_agrees(wind: bool) {
    let dir = blade_sweep(
        if wind {
            "gpu-vs-cpu-wind"
        } else {
            "gpu-vs-cpu"
        },
        wind,
        22,
        PROFILE_BY_STRATEGY,
    );
    let run = |backend: &str| {
        let (cases, manifest) = sweep_table(&dir, backend);
        assert_eq!(manifest["backend"], backend);
        assert_eq!(manifest["cases_ok"], 4);
        // lavapipe has f64, which `--gpu-precision auto` takes.
        let precision = if backend == "gpu" {
            "f64".into()
        } else {
            serde_json::Value::Null
        };
        assert_eq!(manifest["precision"], precision, "{backend}");
        cases
    };
    let cpu = run("cpu");
    let gpu = run("gpu");
    assert_eq!(cpu.len(), 4);
    for (c, g) in cpu.iter().zip(&gpu) {
        assert_eq!(c.id, g.id);
        assert_eq!(c.status, g.status);
        let (c, g) = (&c.metrics, &g.metrics);
        for ((what, cv), (_, gv)) in c.values().into_iter().zip(g.values()) {
            assert!(
                relative(gv, cv, 1e-9) <= 1e-6,
                "{what}: GPU {gv} vs CPU {cv}"
            );
        }
        assert_eq!(c.stop_impacts, g.stop_impacts);
        assert_eq!(c.tip_down_time_s, g.tip_down_time_s);
    }
}

/// A case whose Newton iterations cannot converge (one iteration allowed, no halving) fails on
/// the GPU as on the CPU, at the same time and iteration, while its neighbour runs.
#[test]
fn a_failing_case_fails_on_the_gpu_with_the_cpu_reason() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = setup_with(
        "gpu-fail",
        false,
        22,
        "[[zip]]\n\"numerics.newton_max_iterations\" = [20, 1]\n\"numerics.max_halvings\" = [6, 0]",
    );
    let run = |backend: &str| sweep_table(&dir, backend).0;
    let (cpu, gpu) = (run("cpu"), run("gpu"));
    assert_eq!(cpu.len(), 2);
    assert_eq!(cpu[0].status, bladesail::records::CaseStatus::Ok);
    assert_eq!(gpu[0].status, cpu[0].status);
    let reason = |row: &CaseRow| match &row.status {
        bladesail::records::CaseStatus::Failed(text) => text.clone(),
        other => panic!("case {} should fail: {other:?}", row.id),
    };
    let (c, g) = (reason(&cpu[1]), reason(&gpu[1]));
    assert!(c.contains("Newton") && c.contains("t = "), "{c}");
    eprintln!("CPU: {c}\nGPU: {g}");
    // The norms in the text may differ in their last digits; the rest must be the same.
    let head = |t: &str| t.split(" (scaled residual").next().unwrap().to_string();
    let tail = |t: &str| t.rsplit(") ").next().unwrap().to_string();
    assert_eq!(head(&g), head(&c), "GPU: {g}\nCPU: {c}");
    assert_eq!(tail(&g), tail(&c), "GPU: {g}\nCPU: {c}");
}

/// With no adapter at all (here: wgpu limited to a backend this platform lacks), `auto` runs on
/// the CPU with one notice line and `gpu` exits with a clear error before any output.
#[test]
fn with_no_adapter_auto_falls_back_and_gpu_says_so() {
    if cfg!(target_os = "macos") {
        return; // Metal exists there; the Linux/Windows CI lacks it.
    }
    let dir = setup("no-adapter", false);
    let run = |backend: &str| {
        Command::new(env!("CARGO_BIN_EXE_bladesail"))
            .env("WGPU_BACKEND", "metal")
            .args(["sweep", "--backend", backend, "--out"])
            .arg(dir.join(backend))
            .arg(dir.join("sweep.toml"))
            .output()
            .expect("bladesail runs")
    };
    let auto = run("auto");
    let stderr = String::from_utf8_lossy(&auto.stderr);
    assert!(auto.status.success(), "{stderr}");
    let notices: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("backend auto:"))
        .collect();
    assert_eq!(notices.len(), 1, "{stderr}");
    assert!(
        notices[0].contains("no hardware adapter found")
            && notices[0].ends_with("running on the CPU"),
        "{}",
        notices[0]
    );
    let gpu = run("gpu");
    let stderr = String::from_utf8_lossy(&gpu.stderr);
    assert!(!gpu.status.success());
    assert!(
        stderr.contains("--backend gpu: no adapter found"),
        "{stderr}"
    );
    assert!(!dir.join("gpu").exists(), "no output before the refusal");
}

/// The per-case metrics of a sweep in f32 against the CPU's: within the bound
/// tests/gpu_rotor_f32.rs holds f32 metrics to (measured on lavapipe: 1.9e-4 at worst; docs/gpu.md,
/// "f32 mode").
const F32_METRIC_BOUND: f64 = 1e-3;

/// `--backend gpu --gpu-precision f32` (the f32 kernel, here on lavapipe, which has f64) on four
/// small-blade engagements in vacuum under deck roll (with and without dynamic twist, from 0.05
/// and 0.1 s): every per-case metric within [`F32_METRIC_BOUND`] of `--backend cpu`, the f32
/// line on stderr, `precision: "f32"` in the manifest; on the CPU the option is ignored.
/// Disengagements from full speed are left out: f32 misses them by up to 6e-2 (docs/gpu.md,
/// "f32 mode").
#[test]
fn a_sweep_in_f32_gives_the_cpu_metrics_within_the_f32_bound() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = blade_sweep(
        "gpu-f32",
        false,
        1,
        "\"actuation.strategy\" = [\"none\", \"dynamic\"]\n\"manoeuvre.start_s\" = [0.05, 0.1]",
    );
    let (cpu, manifest, stderr) =
        sweep_table_with(&dir, &["--backend", "cpu", "--gpu-precision", "f32"], "cpu");
    assert_eq!(manifest["backend"], "cpu");
    assert!(manifest["precision"].is_null(), "{manifest}");
    assert!(!stderr.contains("GPU in f32"), "{stderr}");
    let (gpu, manifest, stderr) = sweep_in_f32(&dir);
    assert_eq!(manifest["backend"], "gpu");
    assert_eq!(manifest["cases_ok"], 4);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("GPU in f32: "))
        .collect();
    assert_eq!(lines.len(), 1, "one f32 line: {stderr}");
    assert!(
        lines[0].contains("~3e-5 relative on engagements")
            && lines[0].contains("(docs/gpu.md, \"f32 mode\")"),
        "{}",
        lines[0]
    );
    assert_eq!(cpu.len(), 4);
    let mut worst = (0.0f64, String::new());
    for (c, g) in cpu.iter().zip(&gpu) {
        assert_eq!(c.id, g.id);
        assert_eq!(c.status, g.status);
        let (cm, gm) = (&c.metrics, &g.metrics);
        for ((what, cv), (_, gv)) in cm.values().into_iter().zip(gm.values()) {
            let e = relative(gv, cv, 1e-9);
            eprintln!("{} {what}: f32 {gv} vs CPU {cv} (relative {e:.1e})", c.id);
            if e > worst.0 {
                worst = (e, format!("{} {what}", c.id));
            }
        }
        assert_eq!(cm.stop_impacts, gm.stop_impacts, "{} stop impacts", c.id);
    }
    eprintln!("worst f32 metric error {:.2e} ({})", worst.0, worst.1);
    assert!(
        worst.0 <= F32_METRIC_BOUND,
        "f32 metric error {:.2e} at {} exceeds {F32_METRIC_BOUND:e}",
        worst.0,
        worst.1
    );
}

/// `--gpu-precision` takes auto, f64 or f32 only: anything else is clap's usage error (exit
/// status 2) naming the values, before any work.
#[test]
fn gpu_precision_rejects_an_unknown_value() {
    let dir = setup("bad-precision", false);
    let run = sweep_with(&dir, &["--gpu-precision", "f16"], "out");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("invalid value 'f16' for '--gpu-precision")
            && stderr.contains("[possible values: auto, f64, f32]"),
        "{stderr}"
    );
    assert!(!dir.join("out").exists());
}

/// f32 lanes of an engagement and a disengagement in one dispatch: lavapipe counts its loop
/// budget per SIMD vector, and while the kernel ran whole steps per invocation the two ran past
/// it together (each alone ran); stage by stage both run. Their metrics are the f32 mode's
/// (docs/gpu.md, "f32 mode"), so only the status is checked.
#[test]
fn f32_lanes_of_different_manoeuvres_run_side_by_side() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = blade_sweep(
        "gpu-f32-mixed",
        false,
        1,
        "\"manoeuvre.profile\" = [\"engage\", \"disengage\"]\n\"actuation.strategy\" = [\"dynamic\"]",
    );
    let (cases, manifest, stderr) = sweep_in_f32(&dir);
    assert_eq!(manifest["cases_ok"], 2, "{stderr}");
    for case in &cases {
        assert_eq!(
            case.status,
            bladesail::records::CaseStatus::Ok,
            "{}",
            case.id
        );
    }
}

/// `--adapter` opens the adapter it names (by a part of its name, here the one the tests use)
/// for a shard of a sweep, records it, and refuses a name no adapter has, listing them.
#[test]
fn adapter_by_name_runs_a_shard_and_an_unknown_name_is_refused() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let name = ctx.adapter_info().name.clone();
    let dir = setup("adapter", false);
    let run = sweep_with(
        &dir,
        &["--backend", "gpu", "--adapter", &name, "--shard", "1/2"],
        "split",
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let part = dir.join("split/shards/shard-1-of-2");
    let cases = read_cases(&part.join("cases.parquet")).unwrap();
    assert_eq!(cases.len(), 1, "one of the two cases");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(part.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["backend"], "gpu", "{manifest}");
    assert!(
        manifest["adapter"].as_str().unwrap().contains(&name),
        "{manifest}"
    );

    let run = sweep_with(
        &dir,
        &["--backend", "gpu", "--adapter", "no-such-gpu"],
        "none",
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        stderr.contains("--adapter no-such-gpu: no adapter's name contains it")
            && stderr.contains(&format!(": {name}")),
        "{stderr}"
    );
    assert!(!dir.join("none").exists(), "no output before the refusal");
}

/// A study runs its batches on the GPU as a grid does: a Monte Carlo over the initial azimuth
/// and the turbulence seed of a blade in wind gives every sample the CPU's metrics, within 1e-6
/// relative, and the same strike count per grid point (docs/studies.md).
#[test]
fn a_monte_carlo_study_gives_the_cpu_samples_on_the_gpu() {
    if GpuContext::for_tests().is_none() {
        return;
    }
    let dir = blade_sweep(
        "study",
        true,
        22,
        "\"manoeuvre.profile\" = [\"engage\", \"disengage\"]",
    );
    let sweep = std::fs::read_to_string(dir.join("sweep.toml")).unwrap()
        + "[monte_carlo]\nsamples = 3\n[monte_carlo.draw]\n\
           \"manoeuvre.initial_azimuth_deg\" = [0.0, 360.0]\n\
           \"environment.turbulence.seed\" = \"seed\"\n\
           \"output.strike_threshold_pct_r\" = [0.5, 3.0]\n";
    std::fs::write(dir.join("sweep.toml"), sweep).unwrap();
    let cpu = sweep_table(&dir, "cpu").0;
    let (gpu, manifest) = sweep_table(&dir, "gpu");
    assert_eq!(manifest["study"], "monte-carlo");
    assert_eq!(cpu.len(), 6);
    for (c, g) in cpu.iter().zip(&gpu) {
        assert_eq!(
            (&c.id, &c.axis_values, &c.status),
            (&g.id, &g.axis_values, &g.status)
        );
        for ((what, cv), (_, gv)) in c.metrics.values().into_iter().zip(g.metrics.values()) {
            assert!(
                relative(gv, cv, 1e-9) <= 1e-6,
                "{} {what}: GPU {gv} vs CPU {cv}",
                c.id
            );
        }
        assert_eq!(c.metrics.tunnel_strike, g.metrics.tunnel_strike, "{}", c.id);
    }
    let strikes = |backend: &str| {
        bladesail::output::parquet::read_f64_column(
            &dir.join(backend).join("probability.parquet"),
            "strikes",
        )
        .unwrap()
    };
    assert_eq!(strikes("cpu"), strikes("gpu"));
}
