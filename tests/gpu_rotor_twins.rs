//! The WGSL twins of the hub (`shaders/articulation.wgsl`, `stops.wgsl`, the hub functions of
//! `rotor.wgsl`) and of the block-Thomas solve (`block_tridiagonal.wgsl`) equal their Rust
//! functions on random inputs within 1e-12 relative. Skips without an f64 adapter unless
//! `BLADESAIL_REQUIRE_GPU=1`.

mod common;

use bladesail::batch::case::Case;
use bladesail::batch::gpu::rotor::{model_values, RotorTwinKernel, TWIN_INPUTS, TWIN_WORK};
use bladesail::batch::gpu::GpuContext;
use bladesail::physics::articulation::{
    flap_hinge_reaction, hinge_generalized_forces, HingeState, HubGeometry, LinkKinematics,
    LinkLoads, LinkState, ShipFrame,
};
use bladesail::physics::beam::{ElementMatrix, NodeValues, StepWeights};
use bladesail::physics::linalg::{Mat3, Vec3};
use bladesail::physics::speed_schedule::HubState;
use bladesail::physics::stops::{stop_contact, StopLaw, StopPair};
use bladesail::solver::block_tridiagonal::BlockTridiagonal;
use bladesail::solver::rotor_system::{evaluate_hub, hub_residual, HubHistory, HubInputs};
use common::Lcg;
use std::path::Path;

fn push_mat3(out: &mut Vec<f64>, m: &Mat3) {
    for r in 0..3 {
        for c in 0..3 {
            out.push(m[(r, c)]);
        }
    }
}

/// |gpu − cpu| ≤ 1e-12·max(|cpu|, scale) for each entry; returns the worst relative error.
fn agree(what: &str, gpu: &[f64], cpu: &[f64], scale: f64) -> f64 {
    assert_eq!(gpu.len(), cpu.len(), "{what}");
    let mut worst = 0.0f64;
    for (i, (g, c)) in gpu.iter().zip(cpu).enumerate() {
        let s = c.abs().max(scale).max(f64::MIN_POSITIVE);
        let e = (g - c).abs() / s;
        assert!(
            e <= 1e-12,
            "{what}[{i}]: GPU {g} vs CPU {c} (relative {e:e})"
        );
        worst = worst.max(e);
    }
    worst
}

fn vmax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn hub_and_block_solve_twins_agree() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let start = std::time::Instant::now();
    let kernel = RotorTwinKernel::new(&ctx).expect("rotor_twin compiles");
    eprintln!(
        "rotor_twin pipeline built in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    let case = Case::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/cases/iatr-engage-vacuum.toml"),
    )
    .expect("IATR case loads");
    let rotor = &case.rotor;
    let hub = &rotor.hub;
    let stops = hub.stops.expect("the IATR hub has stops");
    let mut rng = Lcg(2024);
    let lanes = 256;
    let mut inputs = Vec::new();
    let mut works = Vec::new();
    let mut expected = Vec::new();
    for l in 0..lanes {
        let mut x = Vec::with_capacity(TWIN_INPUTS);
        let mut want = Vec::new();
        // sin_cos: small hinge angles, tiny ones (a lag hinge after one Newton step from zero),
        // and azimuths of a long run.
        let angle = match l % 4 {
            0 => 0.5 * rng.next(),
            1 => 1e-8 * rng.next(),
            _ => 2000.0 * rng.next(),
        };
        x.push(angle);
        let (s, c) = angle.sin_cos();
        want.extend([s, c]);
        let geometry = HubGeometry {
            flap_hinge_offset_m: 0.1 * (1.0 + rng.next()),
            flap_link_length_m: 0.1 * (1.5 + rng.next()),
            lag_link_length_m: 0.1 * (1.5 + rng.next()),
            pitch_rad: 0.2 * rng.next(),
        };
        x.extend([
            geometry.flap_hinge_offset_m,
            geometry.flap_link_length_m,
            geometry.lag_link_length_m,
            geometry.pitch_rad,
        ]);
        let orientation = nalgebra::Rotation3::from_euler_angles(
            0.2 * rng.next(),
            0.2 * rng.next(),
            3.0 * rng.next(),
        )
        .into_inner();
        let ship = ShipFrame {
            orientation,
            angular_velocity: Vec3::new(0.3 * rng.next(), 0.3 * rng.next(), 0.1 * rng.next()),
            hub_velocity: Vec3::new(5.0 * rng.next(), 5.0 * rng.next(), rng.next()),
        };
        push_mat3(&mut x, &ship.orientation);
        x.extend(ship.angular_velocity.iter());
        x.extend(ship.hub_velocity.iter());
        let q = HingeState {
            hub_azimuth_rad: 500.0 * (1.0 + rng.next()),
            hub_speed_rad_s: 90.0 * (1.0 + rng.next()),
            flap_hinge_angle_rad: 0.1 * rng.next(),
            flap_hinge_rate_rad_s: 2.0 * rng.next(),
            lag_hinge_angle_rad: 0.1 * rng.next(),
            lag_hinge_rate_rad_s: 2.0 * rng.next(),
        };
        x.extend([
            q.hub_azimuth_rad,
            q.hub_speed_rad_s,
            q.flap_hinge_angle_rad,
            q.flap_hinge_rate_rad_s,
            q.lag_hinge_angle_rad,
            q.lag_hinge_rate_rad_s,
        ]);
        let k = LinkKinematics::new(&geometry, &ship, &q);
        for m in [&k.hub_frame, &k.flap_frame, &k.lag_frame, &k.root_frame] {
            push_mat3(&mut want, m);
        }
        for v in [
            &k.flap_link_angular_velocity,
            &k.flap_link_cm_velocity,
            &k.lag_link_angular_velocity,
            &k.lag_link_cm_velocity,
            &k.root_velocity,
            &k.root_angular_velocity,
        ] {
            want.extend(v.iter());
        }
        let x_dot = LinkState::from_fn(|_, _| 100.0 * rng.next());
        x.extend(x_dot.iter());
        let random3 =
            |rng: &mut Lcg, s: f64| Vec3::new(s * rng.next(), s * rng.next(), s * rng.next());
        let loads = LinkLoads {
            root_force: random3(&mut rng, 5e4),
            root_moment: random3(&mut rng, 1e3),
            gravity_flap_link: random3(&mut rng, 10.0),
            gravity_lag_link: random3(&mut rng, 10.0),
        };
        for v in [
            &loads.root_force,
            &loads.root_moment,
            &loads.gravity_flap_link,
            &loads.gravity_lag_link,
        ] {
            x.extend(v.iter());
        }
        let gravity = random3(&mut rng, 10.0);
        x.extend(gravity.iter());
        push_mat3(&mut want, &k.root_in_ship());
        want.extend(k.root_gravity(&ship, &gravity).iter());
        want.extend(k.root_position_in_ship(&geometry).iter());
        let (rate, rest) =
            hinge_generalized_forces(&k, &hub.flap_link, &hub.lag_link, &x_dot, &loads);
        want.extend(rate);
        want.extend(rest);
        want.extend(flap_hinge_reaction(&k, &hub.flap_link, &hub.lag_link, &x_dot, &loads).iter());

        let law = StopLaw {
            stiffness_n_m: 1e7 * (1.0 + rng.next()),
            damping_n_s_m: if l % 3 == 0 {
                0.0
            } else {
                1e4 * (1.0 + rng.next())
            },
            contact_arm_m: 0.1 * (1.5 + rng.next()),
            // The shader draws the same: odd lanes clamp.
            no_pull: l % 2 == 1,
        };
        let pair = StopPair {
            lower_rad: -0.02 + 0.01 * rng.next(),
            upper_rad: 0.02 + 0.01 * rng.next(),
        };
        let (stop_angle, stop_rate, engaged) =
            (0.04 * rng.next(), rng.next(), [0.0, 0.5, 1.0][l % 3]);
        x.extend([
            law.stiffness_n_m,
            law.damping_n_s_m,
            law.contact_arm_m,
            pair.lower_rad,
            pair.upper_rad,
        ]);
        x.extend([stop_angle, stop_rate, engaged]);
        let contact = stop_contact(&law, &pair, stop_angle, stop_rate, engaged);
        want.extend([contact.moment_nm, contact.penetration_m]);

        // evaluate_hub and hub_residual with the IATR hub, near its stops.
        let stops_engaged = [0.0, 1.0][l % 2];
        x.push(stops_engaged);
        let inputs_hub = HubInputs {
            time_s: 0.0,
            ship,
            gravity,
            hub: HubState {
                omega_rad_s: q.hub_speed_rad_s,
                omega_dot_rad_s2: 0.0,
                psi_rad: q.hub_azimuth_rad,
            },
            stops_engaged,
        };
        let mut block = NodeValues::from_fn(|_, _| 10.0 * rng.next());
        block[0] = stops.flap.lower_rad + 0.02 * rng.next();
        block[1] = stops.lag.upper_rad + 0.05 * rng.next();
        x.extend(block.iter());
        let history = HubHistory {
            angle_rate_offset: [rng.next(), rng.next()],
            link_rate_offset: LinkState::from_fn(|_, _| 50.0 * rng.next()),
            kinematic_offset: [rng.next(), rng.next()],
            dynamic_offset: [100.0 * rng.next(), 100.0 * rng.next()],
        };
        x.extend(history.angle_rate_offset);
        x.extend(history.link_rate_offset.iter());
        x.extend(history.kinematic_offset);
        x.extend(history.dynamic_offset);
        let weights = if l % 4 == 0 {
            StepWeights::STEADY
        } else {
            StepWeights {
                rate: 1.5,
                rate_gain: 800.0 * (1.5 + rng.next()),
                spatial: 0.8,
                state_average: 0.2 * ((l % 2) as f64),
            }
        };
        x.extend([
            weights.rate,
            weights.rate_gain,
            weights.spatial,
            weights.state_average,
        ]);
        assert_eq!(x.len(), TWIN_INPUTS);
        let eval = evaluate_hub(
            hub,
            &rotor.blade,
            &inputs_hub,
            &history,
            weights.rate_gain,
            &block,
            &loads.root_force,
            &loads.root_moment,
        );
        let residual = hub_residual(hub, &weights, &history, &block, &eval);
        want.extend(eval.root.velocity.iter());
        want.extend(eval.root.angular_velocity.iter());
        want.extend(eval.root.gravity.iter());
        want.extend(eval.inertia_part);
        want.extend(eval.rest);
        want.extend(residual.iter());
        want.push(1.0);
        inputs.push(x);

        // A three-block system with the rotor's sparsity.
        let mut system = BlockTridiagonal::<15>::with_sparsity(3, 6..15, 0..6);
        for b in 0..3 {
            system.diagonal[b] = ElementMatrix::from_fn(|_, _| rng.next());
            system.lower[b] = ElementMatrix::from_fn(|_, c| if c >= 6 { rng.next() } else { 0.0 });
            system.upper[b] = ElementMatrix::from_fn(|_, c| if c < 6 { rng.next() } else { 0.0 });
        }
        let rhs: Vec<NodeValues> = (0..3)
            .map(|_| NodeValues::from_fn(|_, _| rng.next()))
            .collect();
        let mut w = vec![0.0; TWIN_WORK];
        for b in 0..3 {
            for (band, m) in [
                (0, &system.lower[b]),
                (675, &system.diagonal[b]),
                (1350, &system.upper[b]),
            ] {
                w[band + 225 * b..band + 225 * (b + 1)].copy_from_slice(m.as_slice());
            }
            w[2070 + 15 * b..2070 + 15 * (b + 1)].copy_from_slice(rhs[b].as_slice());
        }
        works.push(w);
        let mut solution = rhs.clone();
        system
            .solve(&mut solution)
            .expect("random system is regular");
        expected.push((want, solution));
    }
    let (outputs, work_after) = kernel
        .evaluate(&ctx, &model_values(rotor), &inputs, &works)
        .expect("twins run");
    let mut worst = [0.0f64; 7];
    for (l, ((out, work), (want, solution))) in
        outputs.iter().zip(&work_after).zip(&expected).enumerate()
    {
        let at = |a: usize, b: usize| (&out[a..b], &want[a..b]);
        let (g, c) = at(0, 2);
        worst[0] = worst[0].max(agree(
            &format!("lane {l} sin_cos({})", inputs[l][0]),
            g,
            c,
            1.0,
        ));
        for (i, (a, b, what)) in [
            (2, 38, "link matrices"),
            (38, 56, "link velocities"),
            (56, 71, "root frame, gravity, position"),
        ]
        .into_iter()
        .enumerate()
        {
            let (g, c) = at(a, b);
            worst[1 + i.min(1)] =
                worst[1 + i.min(1)].max(agree(&format!("lane {l} {what}"), g, c, vmax(c)));
        }
        let (g, c) = at(71, 78);
        worst[3] = worst[3].max(agree(
            &format!("lane {l} hinge forces and reaction"),
            g,
            c,
            vmax(c),
        ));
        let (g, c) = at(78, 80);
        worst[4] = worst[4].max(agree(&format!("lane {l} stop contact"), g, c, vmax(c)));
        let (g, c) = at(80, 108);
        worst[5] = worst[5].max(agree(
            &format!("lane {l} evaluate_hub, hub_residual"),
            g,
            c,
            vmax(&c[13..28]).max(vmax(&c[..13])),
        ));
        let x: Vec<f64> = solution.iter().flat_map(|b| b.iter().copied()).collect();
        worst[6] = worst[6].max(agree(
            &format!("lane {l} block solve"),
            &work[2070..2115],
            &x,
            vmax(&x),
        ));
    }
    eprintln!(
        "worst relative: sin_cos {:.1e}, kinematics {:.1e} / {:.1e}, hinge {:.1e}, stops {:.1e}, hub {:.1e}, block solve {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6]
    );
}
