//! The WGSL twins of the hub (`shaders/articulation.wgsl`, `stops.wgsl`, the hub functions of
//! `rotor_system.wgsl`) and of the block-Thomas solve (`block_tridiagonal.wgsl`) against their Rust
//! functions on random inputs: link kinematics, hinge forces and reaction, stop contact,
//! `evaluate_hub` and `hub_residual` of a real hub near its stops, and a three-block solve
//! with the rotor's sparsity.

use super::{Agreement, Lcg};
use crate::batch::gpu::rotor::{
    model_values, HubTwinIn, HubTwinOut, RotorTwinKernel, HUB_TWIN_BLOCKS, HUB_TWIN_WORK,
    HUB_TWIN_WORK_DIAGONAL, HUB_TWIN_WORK_LOWER, HUB_TWIN_WORK_RHS, HUB_TWIN_WORK_UPPER,
};
use crate::batch::gpu::GpuContext;
use crate::error::{Error, Result};
use crate::model::rotor::RotorModel;
use crate::physics::articulation::{
    flap_hinge_reaction, hinge_generalized_forces, HingeState, HubGeometry, LinkKinematics,
    LinkLoads, LinkState, ShipFrame,
};
use crate::physics::beam::{ElementMatrix, NodeValues, StepWeights};
use crate::physics::linalg::{Mat3, Vec3};
use crate::physics::speed_schedule::HubState;
use crate::physics::stops::{stop_contact, StopLaw, StopPair};
use crate::solver::block_tridiagonal::BlockTridiagonal;
use crate::solver::rotor_system::{evaluate_hub, hub_residual, HubHistory, HubInputs};

/// Each entry within 1e-12 of `max(|cpu|, the quantity's largest |cpu| in its lane)`.
pub const HUB_TWIN_TOLERANCE: f64 = 1e-12;

/// What the hub twins compare, each over every lane.
pub const HUB_TWIN_QUANTITIES: [&str; 8] = [
    "sin_cos",
    "link matrices",
    "link velocities",
    "root frame, gravity, position",
    "hinge forces and reaction",
    "stop contact",
    "evaluate_hub, hub_residual",
    "block solve",
];

fn push_mat3(out: &mut Vec<f64>, m: &Mat3) {
    for r in 0..3 {
        for c in 0..3 {
            out.push(m[(r, c)]);
        }
    }
}

fn vmax(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `lanes` random hub states (seeded by `seed`) on `rotor`'s hub, which must have stops,
/// through the hub and block-solve twins.
pub fn hub_and_block_solve(
    ctx: &GpuContext,
    kernel: &RotorTwinKernel,
    rotor: &RotorModel,
    lanes: usize,
    seed: u64,
) -> Result<Agreement> {
    let hub = &rotor.hub;
    let stops = hub
        .stops
        .ok_or_else(|| Error::Gpu("the hub twin needs a rotor with stops".into()))?;
    let mut inputs = Vec::new();
    let mut works = Vec::new();
    let mut expected = Vec::new();
    let mut rng = Lcg(seed);
    for l in 0..lanes {
        // Inputs and expected outputs in the field order of HubTwinIn and HubTwinOut.
        let mut x = Vec::with_capacity(HubTwinIn::COMPONENTS);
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
        // Whether the system below factors: the GPU's flag is compared with the CPU's solve.
        want.push(f64::NAN);
        inputs.push(x);

        // A three-block system with the rotor's sparsity.
        let mut system = BlockTridiagonal::<15>::with_sparsity(HUB_TWIN_BLOCKS, 6..15, 0..6);
        for b in 0..HUB_TWIN_BLOCKS {
            system.diagonal[b] = ElementMatrix::from_fn(|_, _| rng.next());
            system.lower[b] = ElementMatrix::from_fn(|_, c| if c >= 6 { rng.next() } else { 0.0 });
            system.upper[b] = ElementMatrix::from_fn(|_, c| if c < 6 { rng.next() } else { 0.0 });
        }
        let rhs: Vec<NodeValues> = (0..HUB_TWIN_BLOCKS)
            .map(|_| NodeValues::from_fn(|_, _| rng.next()))
            .collect();
        let mut w = vec![0.0; HUB_TWIN_WORK];
        let (entries, dof) = (ElementMatrix::zeros().len(), NodeValues::zeros().len());
        for b in 0..HUB_TWIN_BLOCKS {
            for (band, m) in [
                (HUB_TWIN_WORK_LOWER, &system.lower[b]),
                (HUB_TWIN_WORK_DIAGONAL, &system.diagonal[b]),
                (HUB_TWIN_WORK_UPPER, &system.upper[b]),
            ] {
                w[band + entries * b..band + entries * (b + 1)].copy_from_slice(m.as_slice());
            }
            let at = HUB_TWIN_WORK_RHS + dof * b;
            w[at..at + dof].copy_from_slice(rhs[b].as_slice());
        }
        works.push(w);
        let mut solution = rhs.clone();
        // A random system that happens to be singular is checked against NaN, which fails.
        let solved = system.solve(&mut solution).is_some();
        if !solved {
            solution = vec![NodeValues::from_element(f64::NAN); HUB_TWIN_BLOCKS];
        }
        *want.last_mut().expect("the solved flag") = f64::from(u8::from(solved));
        expected.push((want, solution));
    }
    let mut agreement = Agreement::new("hub, stops and block solve (rotor_system.wgsl)", lanes);
    let packed: Vec<Option<HubTwinIn>> = inputs.iter().map(|x| HubTwinIn::from_values(x)).collect();
    let wanted: Vec<Option<HubTwinOut>> = expected
        .iter()
        .map(|(want, _)| HubTwinOut::from_values(want))
        .collect();
    if let Some(l) = packed.iter().position(Option::is_none) {
        agreement.fail(format!(
            "lane {l}: {} inputs packed, the twin reads {}",
            inputs[l].len(),
            HubTwinIn::COMPONENTS
        ));
        return Ok(agreement);
    }
    if let Some(l) = wanted.iter().position(Option::is_none) {
        agreement.fail(format!(
            "lane {l}: {} outputs expected, the twin writes {}",
            expected[l].0.len(),
            HubTwinOut::COMPONENTS
        ));
        return Ok(agreement);
    }
    let packed: Vec<HubTwinIn> = packed.into_iter().flatten().collect();
    let start = std::time::Instant::now();
    let (outputs, work_after) = kernel.evaluate(ctx, &model_values(rotor), &packed, &works)?;
    agreement.gpu_seconds = start.elapsed().as_secs_f64();
    if outputs.len() != lanes || work_after.len() != lanes {
        agreement.fail(format!("{} of {lanes} lanes came back", outputs.len()));
    }
    let tol = HUB_TWIN_TOLERANCE;
    for (l, ((g, work), (c, (_, solution)))) in outputs
        .iter()
        .zip(&work_after)
        .zip(wanted.iter().flatten().zip(&expected))
        .enumerate()
    {
        if work.len() < HUB_TWIN_WORK {
            agreement.fail(format!("lane {l}: short work"));
            continue;
        }
        agreement.check_all("sin_cos", l, &g.sin_cos, &c.sin_cos, 1.0, tol);
        for (what, g, c) in [
            ("link matrices", &g.link_frames[..], &c.link_frames[..]),
            ("link velocities", &g.link_velocities, &c.link_velocities),
            ("root frame, gravity, position", &g.root, &c.root),
            (
                "hinge forces and reaction",
                &g.hinge_forces,
                &c.hinge_forces,
            ),
            ("stop contact", &g.stop_contact, &c.stop_contact),
            ("evaluate_hub, hub_residual", &g.hub, &c.hub),
        ] {
            agreement.check_all(what, l, g, c, vmax(c), tol);
        }
        let x: Vec<f64> = solution.iter().flat_map(|b| b.iter().copied()).collect();
        let gpu = &work[HUB_TWIN_WORK_RHS..HUB_TWIN_WORK];
        agreement.check_all("block solve", l, gpu, &x, vmax(&x), tol);
        agreement.check_all("block solve", l, &[g.solved], &[c.solved], 1.0, tol);
    }
    agreement.require_quantities(&HUB_TWIN_QUANTITIES);
    Ok(agreement)
}
