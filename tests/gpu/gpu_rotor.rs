//! The GPU backend steps vacuum lanes as the CPU reference does: engage and disengage, with DC
//! and dynamic actuation and a harmonic ship motion, give the same samples and metrics within
//! 1e-6 relative; a lane that fails fails with the CPU's reason while the others go on; a batch
//! cut into chunks of lanes and of steps gives the results of one batch. On an adapter that caps
//! the loop iterations of an invocation (lavapipe) the backend cuts every step into stages, one
//! per dispatch: the full IATR steps there, lanes that spend the budget beside others run again
//! alone, and a model too large for one stage fails with that reason. Skips without an f64
//! adapter unless `BLADESAIL_REQUIRE_GPU=1`.

use bladesail::batch::backend::{Backend, CpuBackend, GpuBackend, LaneJob, LaneResult};
use bladesail::batch::case::Case;
use bladesail::batch::gpu::rotor::Chunking;
use bladesail::batch::gpu::GpuContext;
use bladesail::batch::gpu_check::NewtonIterations;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use crate::common;
use common::gpu_lanes::{case_on, close, iatr_rotor_file, run_and_compare, small_blade_cases};

/// The backend, once per test binary (lavapipe compiles the rotor kernel for minutes). The
/// mutex keeps tests from changing each other's chunking.
fn gpu() -> Option<&'static Mutex<GpuBackend>> {
    static GPU: OnceLock<Option<Mutex<GpuBackend>>> = OnceLock::new();
    GPU.get_or_init(|| {
        let ctx = GpuContext::for_tests()?;
        let start = std::time::Instant::now();
        let backend = GpuBackend::new(ctx).expect("rotor kernel compiles");
        eprintln!(
            "rotor_step pipeline built in {:.1} s",
            start.elapsed().as_secs_f64()
        );
        Some(Mutex::new(backend))
    })
    .as_ref()
}

/// lavapipe ends every loop of a shader invocation once all of them together have run 65 535
/// iterations. The backend then runs one stage of a step (its start, one Newton pass, its end)
/// per dispatch: blades of one elastic element step as the CPU does, also cut into dispatches of
/// three lanes; a blade of 40 elements, whose Newton pass loops more than the budget allows,
/// fails with that reason instead of giving garbage.
#[test]
fn on_a_loop_capped_adapter_lanes_go_stage_by_stage_and_too_large_ones_fail_with_the_reason() {
    let Some(gpu) = gpu() else { return };
    let mut backend = gpu.lock().unwrap();
    let Some(cap) = backend.loop_cap() else {
        eprintln!(
            "no loop cap on {}: the other checks run whole steps per invocation",
            backend.name()
        );
        return;
    };
    if backend.context().adapter_info().name.contains("llvmpipe") {
        // gallivm's LP_MAX_TGSI_LOOP_ITERATIONS (Mesa src/gallium/auxiliary/gallivm/lp_bld_limits.h).
        assert_eq!(cap, 65_535, "llvmpipe's loop budget");
    }
    assert!(backend.chunking.staged_dispatches.is_some());

    let small = small_blade_cases();
    let lanes = LaneJob::every_blade(&small);
    let (on_gpu, _) = run_and_compare(&backend, &lanes, NewtonIterations::Free);

    // Cut into dispatches of three lanes: the same numbers, bit for bit.
    backend.chunking.max_lanes = 3;
    let chunked: Vec<LaneResult> = backend
        .run(&lanes)
        .into_iter()
        .map(|r| r.unwrap())
        .collect();
    backend.chunking.max_lanes = Chunking::default().max_lanes;
    for (c, g) in chunked.iter().zip(&on_gpu) {
        assert_eq!(c.accumulator, g.accumulator, "chunked batch differs");
        assert_eq!(c.samples, g.samples, "chunked batch samples differ");
        assert_eq!(c.statistics, g.statistics);
    }

    let path = iatr_rotor_file("gpu-large", 40, 1);
    let large = case_on(
        &path,
        "large",
        "[manoeuvre]\nprofile = \"disengage\"\n[numerics]\ndt_s = 1.0e-3\nt_end_s = 2.0e-3\n",
    );
    let failed = backend
        .run(&[LaneJob {
            case: &large,
            blade: 0,
        }])
        .pop()
        .unwrap();
    match failed {
        Err(e) => assert!(e.to_string().contains("loop budget"), "{e}"),
        Ok(_) => {
            panic!("a Newton pass over 40 elements cannot fit a budget of {cap} loop iterations")
        }
    }
}

/// llvmpipe keeps the loop budget per SIMD vector and runs every lane's path under masks, so
/// lanes in different stages add their loops up. A blade of 26 elastic elements (27 beam
/// blocks) fits alone (a Newton pass ≈ 58 000 passes, docs/gpu.md) but not beside a lane at a
/// step's start (≈ 66 000 together): an engagement and a disengagement side by side spend it once
/// their Newton iteration counts part, and the backend runs such lanes again alone, so both match
/// the CPU.
#[test]
fn lanes_that_spend_the_loop_budget_beside_others_run_again_alone() {
    let Some(gpu) = gpu() else { return };
    let backend = gpu.lock().unwrap();
    if backend.loop_cap().is_none() {
        eprintln!("no loop cap on {}: nothing to share", backend.name());
        return;
    }
    let path = iatr_rotor_file("gpu-shared-budget", 26, 1);
    let numerics = "[numerics]\ndt_s = 1.0e-3\nt_end_s = 0.1\n[output]\nhistory_every = 10\n";
    let cases = [
        case_on(
            &path,
            "engage-26",
            &format!("[manoeuvre]\nprofile = \"engage\"\n{numerics}"),
        ),
        case_on(
            &path,
            "disengage-26",
            &format!(
                "[manoeuvre]\nprofile = \"disengage\"\nstart_s = 0.0\n\
                 [actuation]\nstrategy = \"dynamic\"\n{numerics}"
            ),
        ),
    ];
    let (on_gpu, _) = run_and_compare(
        &backend,
        &LaneJob::every_blade(&cases),
        NewtonIterations::Free,
    );
    assert_ne!(
        on_gpu[0].statistics.newton_iterations, on_gpu[1].statistics.newton_iterations,
        "the lanes' Newton iterations part, so they meet in different stages"
    );
}

fn case(name: &str, body: &str) -> Case {
    let rotor = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/rotors/iatr.toml");
    case_on(&rotor, name, body)
}

/// Short vacuum cases (t_end 4 s: lavapipe on two cores is slow).
fn vacuum_cases() -> Vec<Case> {
    vec![
        case(
            "engage-dc-harmonic",
            "[manoeuvre]\nprofile = \"engage\"\nstart_s = 0.5\n\
             [actuation]\nstrategy = \"dc\"\n\
             [ship_motion]\nsource = \"harmonic\"\n\
             roll = [{ amplitude_deg = 3.0, frequency_hz = 0.12 }]\n\
             heave = [{ amplitude_m = 0.5, frequency_hz = 0.1, phase_deg = 30.0 }]\n\
             [numerics]\ndt_s = 1.0e-3\nt_end_s = 4.0\n[output]\nhistory_every = 100\n",
        ),
        case(
            "disengage-dynamic",
            "[manoeuvre]\nprofile = \"disengage\"\n\
             [actuation]\nstrategy = \"dynamic\"\n\
             [numerics]\ndt_s = 1.0e-3\nt_end_s = 4.0\n[output]\nhistory_every = 100\n",
        ),
    ]
}

#[test]
fn vacuum_lanes_match_the_cpu_and_chunking_changes_nothing() {
    let Some(gpu) = gpu() else { return };
    let cases = vacuum_cases();
    let lanes = LaneJob::every_blade(&cases);
    let mut backend = gpu.lock().unwrap();
    run_and_compare(&backend, &lanes, NewtonIterations::Free);

    // The first 0.5 s (the engagement's first halvings included) cut other ways: fewer lanes per
    // dispatch and fewer requests per batch, and one stage per dispatch in batches of 7
    // dispatches, so that lanes stop inside a step, inside its Newton solve, and go on in the
    // next batch. The same numbers, bit for bit.
    let short: Vec<Case> = cases
        .iter()
        .map(|c| Case {
            t_end_s: 0.5,
            ..c.clone()
        })
        .collect();
    let lanes = LaneJob::every_blade(&short);
    let default = backend.chunking;
    let whole: Vec<LaneResult> = backend
        .run(&lanes)
        .into_iter()
        .map(|r| r.unwrap())
        .collect();
    for chunking in [
        Chunking {
            max_lanes: 4,
            requests_per_batch: 37,
            ..default
        },
        Chunking {
            max_lanes: 4,
            ..Chunking::staged(7)
        },
    ] {
        backend.chunking = chunking;
        let chunked: Vec<LaneResult> = backend
            .run(&lanes)
            .into_iter()
            .map(|r| r.unwrap())
            .collect();
        for (g, c) in chunked.iter().zip(&whole) {
            assert_eq!(g.accumulator, c.accumulator, "{chunking:?}: metrics differ");
            assert_eq!(g.samples, c.samples, "{chunking:?}: samples differ");
            assert_eq!(g.statistics, c.statistics, "{chunking:?}");
        }
    }
    backend.chunking = default;
}

/// The first step's Newton solve cut after 0 to 4 iterations, and whole (no halving): the GPU's
/// outcome at each cut is the CPU's (an assembly, a Jacobian and a solve at a time, on a real
/// IATR lane state). Norms below the Newton tolerances are round-off and need only both be small.
#[test]
fn first_step_newton_iterations_match_the_cpu() {
    use bladesail::Error::Convergence;
    let Some(gpu) = gpu() else { return };
    let backend = gpu.lock().unwrap();
    for cut in [0, 1, 2, 3, 4, 20] {
        let mut c = vacuum_cases().swap_remove(0);
        c.t_end_s = c.dt_s;
        c.max_halvings = 0;
        c.inputs.newton.max_iterations = cut;
        let newton = c.inputs.newton;
        let lanes = [LaneJob { case: &c, blade: 0 }];
        let cpu = CpuBackend.run(&lanes).pop().unwrap();
        let on_gpu = backend.run(&lanes).pop().unwrap();
        let norm = |what: &str, g: f64, c: f64, floor: f64| {
            if g.is_infinite() || c.is_infinite() {
                assert_eq!(g, c, "{what} at cut {cut}");
            } else if g.max(c) > floor {
                close(&format!("{what} at cut {cut}"), g, c, floor);
            }
        };
        match (&cpu, &on_gpu) {
            (
                Err(Convergence {
                    iterations: ci,
                    residual: cr,
                    increment: cd,
                    ..
                }),
                Err(Convergence {
                    iterations: gi,
                    residual: gr,
                    increment: gd,
                    ..
                }),
            ) => {
                eprintln!("cut {cut}: CPU ({ci}, {cr:e}, {cd:e}) GPU ({gi}, {gr:e}, {gd:e})");
                assert_eq!(gi, ci, "iterations at cut {cut}");
                norm("residual", *gr, *cr, newton.residual_tolerance);
                norm("increment", *gd, *cd, newton.tolerance);
            }
            (Ok(c), Ok(g)) => assert_eq!(g.statistics, c.statistics, "cut {cut}"),
            (c, g) => panic!(
                "cut {cut}: CPU {:?}, GPU {:?}",
                c.as_ref().err(),
                g.as_ref().err()
            ),
        }
    }
}

/// The first step after two (modified) Newton iterations: the GPU's work memory (the scaled,
/// factored Jacobian bands of the first iteration, the unknowns and the residual) against the
/// CPU's `RotorSystem` on the same lane.
#[test]
fn first_step_jacobian_and_update_match_the_cpu() {
    use bladesail::batch::gpu::layout::WorkRegions;
    use bladesail::physics::beam::{NodeValues, NODE_DOF};
    use bladesail::solver::beam_system::{BeamSystem, TipLoad};
    use bladesail::solver::gen_alpha::{Averaging, GenAlpha};
    use bladesail::solver::newton::{self, BlockSystem, NewtonOptions};
    use bladesail::solver::rotor_solver::BladeLane;
    use bladesail::solver::rotor_system::root_values;
    use bladesail::solver::rotor_system::{HubHistory, RotorSystem};
    let Some(gpu) = gpu() else { return };
    let backend = gpu.lock().unwrap();
    let mut c = vacuum_cases().swap_remove(0);
    c.t_end_s = c.dt_s;
    c.max_halvings = 0;
    c.inputs.newton.max_iterations = 2;
    let (_, work) = bladesail::batch::gpu::rotor::lane_work(
        backend.context(),
        backend.kernel(),
        backend.chunking,
        &c,
        0,
    )
    .expect("lane runs");

    let lane = BladeLane::new(&c.rotor, &c.inputs, 0);
    let prev = lane.equilibrium(0.0).expect("equilibrium");
    let dt = c.dt_s;
    let scheme = GenAlpha::new(c.inputs.rho_inf, c.inputs.averaging);
    assert_eq!(scheme.averaging, Averaging::ZAveraged);
    let inputs = lane.inputs(dt);
    let loads = lane.element_loads(&inputs, Some((&prev, dt))).loads;
    let blade = &c.rotor.blade;
    let histories: Vec<_> = (0..blade.element_count())
        .map(|k| {
            scheme.history(
                dt,
                blade.elements[k].length_m,
                &blade.rate_matrices[k],
                &prev.elements[k],
            )
        })
        .collect();
    let gain = 1.0 / (scheme.gamma * dt);
    let carry = dt * (1.0 - scheme.gamma);
    let (b0, eval) = (&prev.unknowns[0], &prev.hub.eval);
    let history = HubHistory {
        angle_rate_offset: [0, 1].map(|j| -(b0[j] + carry * prev.hub.angle_rate[j]) * gain),
        link_rate_offset: -(eval.link_state + carry * eval.link_rate) * gain,
        kinematic_offset: [0, 1]
            .map(|j| scheme.alpha_m * prev.hub.angle_rate[j] - scheme.alpha_f * b0[j + 2]),
        dynamic_offset: [0, 1]
            .map(|j| scheme.alpha_m * eval.inertia_part[j] + scheme.alpha_f * eval.rest[j]),
    };
    let y0 = prev.unknowns.clone();
    let mut system = RotorSystem {
        hub: &c.rotor.hub,
        inputs,
        history,
        beam: BeamSystem::new(
            blade,
            root_values(&y0[0]),
            TipLoad::default(),
            &loads,
            &loads,
            &histories,
            scheme.weights(dt),
            &y0[1..],
        ),
        hub_unknown_scale: lane.hub_unknown_scale,
        root_load_scale: lane.root_load_scale,
    };
    let nb = y0.len();
    let mut jac = system.jacobian(nb);
    let mut residual = vec![NodeValues::zeros(); nb];
    system.assemble(&y0, &mut residual, Some(&mut jac));
    let rows: Vec<NodeValues> = lane
        .scales
        .iter()
        .map(|s| s.equation.map(|e| 1.0 / e))
        .collect();
    let cols: Vec<NodeValues> = lane.scales.iter().map(|s| s.unknown).collect();
    jac.scale(&rows, &cols);
    jac.factor().expect("factors");
    let mut y1 = y0.clone();
    let options = NewtonOptions {
        max_iterations: 2,
        ..c.inputs.newton
    };
    let cpu_outcome = newton::solve(&mut system, &mut y1, &lane.scales, &options);
    assert!(
        cpu_outcome.converged,
        "the CPU converges in two iterations: {cpu_outcome:?}"
    );

    let regions = WorkRegions::of(nb - 1);
    let block = NODE_DOF * NODE_DOF;
    let band = |at: usize, k: usize| &work[at + k * block..at + (k + 1) * block];
    let worst = |a: &[f64], b: &[f64]| {
        let m = b.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs() / m)
            .fold(0.0, f64::max)
    };
    let mut bad = Vec::new();
    for k in 0..nb {
        let lower_err = if k > 0 {
            worst(band(regions.lower, k), jac.lower[k].as_slice())
        } else {
            0.0
        };
        let diag_err = worst(band(regions.diagonal, k), jac.diagonal[k].as_slice());
        let upper_err = if k + 1 < nb {
            worst(band(regions.upper, k), jac.upper[k].as_slice())
        } else {
            0.0
        };
        let y_err = worst(&work[k * NODE_DOF..(k + 1) * NODE_DOF], y1[k].as_slice());
        if lower_err.max(diag_err).max(upper_err).max(y_err) > 1e-9 {
            bad.push(format!("block {k}: lower {lower_err:.1e} diagonal (LU) {diag_err:.1e} upper {upper_err:.1e} y {y_err:.1e}"));
        }
    }
    let mut r1 = vec![NodeValues::zeros(); nb];
    system.assemble(&y1, &mut r1, None);
    for k in 0..nb {
        let s = &lane.scales[k.min(1)].equation;
        for i in 0..NODE_DOF {
            let (g, c) = (
                work[regions.residual + k * NODE_DOF + i] / s[i],
                r1[k][i] / s[i],
            );
            if (g - c).abs() > 1e-9 {
                bad.push(format!("residual block {k} row {i}: GPU {g:e} CPU {c:e} (scaled); chain GPU {:e} CPU {:e}",
                    y1[k][i] - g * s[i], y1[k][i] - c * s[i]));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "GPU work differs from the CPU:\n{}",
        bad.join("\n")
    );
}
