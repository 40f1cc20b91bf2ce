//! One blade of a rotor through a manoeuvre: initial equilibrium (on the droop stops at rest, or
//! steady at speed), then generalized-α time marching of the hub and the beam together, with
//! step halving on Newton failure (Ch. 4 §4.6).

use super::beam_solver::{advance_halving, StepStatistics};
use super::beam_system::{
    node_values, element_steps, BeamSystem, LoadScales, LoadSlope, TipLoad,
};
use super::gen_alpha::{Averaging, ElementStep, GenAlpha};
use super::newton::{self, NewtonOptions, NewtonWorkspace, Scales};
use super::rotor_system::{
    evaluate_hub, root_values, HubEvaluation, HubHistory, HubInputs, RotorSystem, FLAP_ANGLE,
    FLAP_RATE, LAG_ANGLE, LAG_RATE,
};
use crate::error::Result;
use crate::model::rotor::BladeAero;
use crate::model::rotor::{Hinges, HubModel, RotorModel};
use crate::physics::actuation::Actuation;
use crate::physics::aero::{section_loads, AeroConfig, AeroState, SectionGeometry};
use crate::physics::airwake::Airwake;
use crate::physics::articulation::{flap_hinge_reaction, ShipFrame};
use crate::physics::beam::{
    element_midpoint, section_strains, ElementHistory, ElementLoad, NodeValues, StepWeights,
    ANGULAR_VELOCITY, FORCE, GRAVITY, MOMENT, NODE_DOF, VELOCITY,
};
use crate::physics::linalg::{cayley, skew, Mat6, Vec3, Vec6};
use crate::physics::ship_motion::ShipMotion;
use crate::physics::speed_schedule::SpeedSchedule;
use crate::records::BladeSample;
use crate::solver::recovery::{recover_shape, DeformedShape, DisplacementRule};

/// Everything prescribed about a case that all its blades share.
#[derive(Clone, Debug)]
pub struct RotorCase {
    pub speed: SpeedSchedule,
    pub ship: ShipMotion,
    /// Hub centre relative to the ship's motion reference point, ship axes (R_HR + R_HB of
    /// Fig. 3.5).
    pub hub_position_m: Vec3,
    pub gravity_m_s2: f64,
    pub actuation: Actuation,
    pub rho_inf: f64,
    pub averaging: Averaging,
    pub newton: NewtonOptions,
    pub displacement_rule: DisplacementRule,
    /// Aerodynamic loads in an airwake; `None`: vacuum.
    pub aero: Option<AeroCase>,
}

/// The aerodynamics of a case: the blade's sections in an airwake.
#[derive(Clone, Debug)]
pub struct AeroCase {
    pub blade: BladeAero,
    pub config: AeroConfig,
    pub airwake: Airwake,
    /// Sea-level air (the density factor of `config` multiplies it).
    pub section: SectionGeometry,
}

/// What the hub keeps from a converged level.
#[derive(Clone, Copy, Debug)]
pub struct HubStep {
    /// Scheme rates of (β, ζ).
    pub angle_rate: [f64; 2],
    pub eval: HubEvaluation,
}

/// A converged solution of one blade at one time.
#[derive(Clone, Debug)]
pub struct RotorState {
    pub time_s: f64,
    /// Block 0: the hub; blocks 1..=N: the beam (`[F_k, M_k, V_{k+1}, Ω_{k+1}, g_{k+1}]`).
    pub unknowns: Vec<NodeValues>,
    pub inputs: HubInputs,
    pub elements: Vec<ElementStep>,
    pub loads: Vec<ElementLoad>,
    pub hub: HubStep,
    /// Per-element unsteady aerodynamic states (advanced once per accepted step).
    pub aero: Vec<AeroState>,
    /// The deformed blade, recovered once per level: its sample and the next step's
    /// aerodynamics both take it.
    pub shape: DeformedShape,
}

impl RotorState {
    pub fn flap_angle_rad(&self) -> f64 {
        self.unknowns[0][FLAP_ANGLE]
    }
    pub fn lag_angle_rad(&self) -> f64 {
        self.unknowns[0][LAG_ANGLE]
    }
    /// Blade root force and moment `F_0, M_0` (b_0 components).
    pub fn root_load(&self) -> (Vec3, Vec3) {
        let b = &self.unknowns[1];
        (
            b.fixed_rows::<3>(FORCE).into_owned(),
            b.fixed_rows::<3>(MOMENT).into_owned(),
        )
    }
}

/// Where two runs' kept samples differ most ([`worst_sample_difference`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleDifference {
    /// Relative to the quantity's scale over the reference run; ∞ for NaN.
    pub difference: f64,
    /// The quantity ([`BladeSample::values`]).
    pub quantity: &'static str,
    pub time_s: f64,
}

impl SampleDifference {
    /// `quantity at t = … s`.
    pub fn describe(&self) -> String {
        format!("{} at t = {:.3} s", self.quantity, self.time_s)
    }
}

/// The largest difference between `run`'s samples and `reference`'s, taken in order, each
/// quantity relative to its largest |value| over the reference run (at least `floor`): rounding
/// scales with a quantity's size over the run, not with its value at one sample (a root force
/// passing through zero).
pub fn worst_sample_difference(
    run: &[BladeSample],
    reference: &[BladeSample],
    floor: f64,
) -> SampleDifference {
    let mut scales = [floor; BladeSample::VALUE_COUNT];
    for s in reference {
        for (scale, (_, v)) in scales.iter_mut().zip(s.values()) {
            *scale = scale.max(v.abs());
        }
    }
    let mut worst = SampleDifference {
        difference: 0.0,
        quantity: "time_s",
        time_s: reference.first().map_or(0.0, |s| s.time_s),
    };
    for (a, b) in run.iter().zip(reference) {
        for (((quantity, x), (_, y)), scale) in a.values().into_iter().zip(b.values()).zip(scales) {
            let difference = match (x - y).abs() / scale {
                _ if x == y => 0.0,
                d if d.is_nan() => f64::INFINITY,
                d => d,
            };
            if difference > worst.difference {
                worst = SampleDifference {
                    difference,
                    quantity,
                    time_s: b.time_s,
                };
            }
        }
    }
    worst
}

/// The loads of one level and what the aerodynamics keeps.
#[derive(Clone, Debug)]
pub struct ElementLoads {
    pub loads: Vec<ElementLoad>,
    pub aero: Vec<AeroState>,
    pub slopes: Vec<Option<LoadSlope>>,
}

/// One blade of a case.
pub struct BladeLane<'a> {
    pub rotor: &'a RotorModel,
    pub case: &'a RotorCase,
    pub azimuth_offset_rad: f64,
    pub scales: [Scales<NODE_DOF>; 2],
    pub root_load_scale: (f64, f64),
    pub hub_unknown_scale: NodeValues,
}

impl<'a> BladeLane<'a> {
    /// Blade `index` of `rotor.blades`, at azimuth offset 2π·index/Nb.
    pub fn new(rotor: &'a RotorModel, case: &'a RotorCase, index: usize) -> Self {
        let omega_max = rotor.hub.omega_max_rad_s;
        let loads = LoadScales::estimate(
            &rotor.blade,
            omega_max * rotor.radius_m,
            case.gravity_m_s2,
            &TipLoad::default(),
        );
        let length = rotor.blade.length_m();
        let beam = loads.scales(length);
        let mut unknown = beam.unknown;
        let mut equation = beam.equation;
        for (at, angle, rate) in [(FLAP_ANGLE, 0.01, 1.0), (LAG_ANGLE, 0.01, 1.0)] {
            unknown[at] = angle;
            unknown[at + 2] = rate;
            // The angle rows are rate relations (rad/s), the rate rows hinge moments.
            equation[at] = rate;
            equation[at + 2] = loads.moment_nm;
        }
        for at in 4..6 {
            unknown[at] = 1.0;
            equation[at] = 1.0;
        }
        // The constraint rows carry their unknowns' units.
        for at in VELOCITY..NODE_DOF {
            equation[at] = unknown[at];
        }
        BladeLane {
            rotor,
            case,
            azimuth_offset_rad: 2.0 * std::f64::consts::PI * index as f64 / rotor.blades as f64,
            scales: [Scales { unknown, equation }, beam],
            root_load_scale: (loads.force_n, loads.moment_nm),
            hub_unknown_scale: unknown,
        }
    }
}

impl BladeLane<'_> {
    /// The prescribed motion of this blade's hub at time t.
    pub fn inputs(&self, t: f64) -> HubInputs {
        let ship = self.case.ship.at(t);
        let c_si = ship.rotation_si();
        let w_s = ship.angular_velocity_s();
        let mut hub = self.case.speed.at(t);
        hub.psi_rad += self.azimuth_offset_rad;
        let stops_engaged = self.rotor.hub.stops.as_ref().map_or(0.0, |s| {
            s.retraction
                .engaged(hub.omega_rad_s, self.rotor.hub.omega_max_rad_s)
        });
        HubInputs {
            time_s: t,
            ship: ShipFrame {
                orientation: c_si.transpose(),
                angular_velocity: w_s,
                // Eq. 3.102: the hub centre moves with the ship's reference point and turns
                // about it.
                hub_velocity: c_si * ship.velocity_m_s + w_s.cross(&self.case.hub_position_m),
            },
            gravity: Vec3::new(0.0, 0.0, -self.case.gravity_m_s2),
            hub,
            stops_engaged,
        }
    }

    /// Element loads at the new level `inputs`: the actuation of the active plies at this
    /// blade's voltage (`F_a = V·a`, linear in V, Eq. 9.3) and its rate, and the aerodynamic
    /// loads of a step `dt` from the converged level `prev`. The aerodynamic loads are taken
    /// explicitly from `prev` (section velocities and the recovered orientation and position;
    /// the intrinsic state holds no orientation), so they lag the structure
    /// by one step, except for their dependence on the section's own velocities: that is
    /// linearized ([`LoadSlope`], by forward differences) and follows the new level inside the
    /// Newton iterations, so the aerodynamic damping is implicit (explicit damping is unstable
    /// at full speed with Δt = 1 ms). Returns the loads, the advanced aerodynamic states and the
    /// slopes.
    pub fn element_loads(
        &self,
        inputs: &HubInputs,
        prev: Option<(&RotorState, f64)>,
    ) -> ElementLoads {
        let voltage = self.case.actuation.at(inputs.time_s, &inputs.hub);
        let mut loads: Vec<ElementLoad> = self
            .rotor
            .actuation_per_volt
            .iter()
            .map(|a| ElementLoad {
                actuation: voltage.v * a,
                actuation_rate: voltage.v_dot_v_s * a,
                ..Default::default()
            })
            .collect();
        let n = loads.len();
        let mut slopes = vec![None; n];
        let (Some(aero), Some((prev, dt))) = (&self.case.aero, prev) else {
            let states = prev.map_or_else(|| vec![AeroState::default(); n], |p| p.0.aero.clone());
            return ElementLoads {
                loads,
                aero: states,
                slopes,
            };
        };
        let blade = &self.rotor.blade;
        let shape = &prev.shape;
        let k = &prev.hub.eval.kinematics;
        let ship = self.case.ship.at(prev.time_s);
        let to_ship = k.root_in_ship();
        let root_in_ship = k.root_position_in_ship(&self.rotor.hub.geometry);
        // The air's share of the ship's translation (none in the ocean frame, `airwake.rs`).
        let carried = aero.airwake.carried_velocity(&ship);
        let mut states = prev.aero.clone();
        for e in 0..n {
            if !aero.blade.loaded[e] {
                continue;
            }
            let element = &blade.elements[e];
            let mid = &prev.elements[e].midpoint;
            let strain = section_strains(element, mid, &prev.loads[e]);
            let big_k = element.curvature + strain.fixed_rows::<3>(3);
            // B at the midpoint: half a Cayley step from the left node (Eq. C.3).
            let frame_m = shape.node_frame[e]
                * cayley(&(skew(&big_k) * (0.5 * element.length_m))).transpose();
            let position_m = 0.5
                * (blade.node_position_m[e]
                    + shape.node_displacement_m[e]
                    + blade.node_position_m[e + 1]
                    + shape.node_displacement_m[e + 1]);
            let point_s = root_in_ship + to_ship * position_m;
            let air_s = aero.airwake.velocity(prev.time_s, &point_s, &ship) + carried;
            let to_b = (to_ship * frame_m).transpose();
            let v_rel = mid.fixed_rows::<3>(VELOCITY).into_owned() - to_b * air_s;
            let omega = mid.fixed_rows::<3>(ANGULAR_VELOCITY).into_owned();
            let before = states[e];
            let at = |v: Vec3, w: Vec3, state: &mut AeroState| -> Vec6 {
                let l = section_loads(
                    &aero.config,
                    &aero.blade.airfoil,
                    &aero.section,
                    v,
                    w,
                    state,
                    dt,
                );
                let mut fm = Vec6::zeros();
                fm.fixed_rows_mut::<3>(0).copy_from(&l.force_per_length_n_m);
                fm.fixed_rows_mut::<3>(3)
                    .copy_from(&l.moment_per_length_nm_m);
                fm
            };
            let base = at(v_rel, omega, &mut states[e]);
            let mut slope = Mat6::zeros();
            // Forward differences: the slope only steers Newton and makes the damping
            // implicit; its O(h) error is the Jacobian's, not the solution's.
            for c in 0..6 {
                let h = 1e-6 * (1.0 + if c < 3 { v_rel.norm() } else { omega.norm() });
                let (mut v, mut w) = (v_rel, omega);
                if c < 3 {
                    v[c] += h;
                } else {
                    w[c - 3] += h;
                }
                let column = (at(v, w, &mut before.clone()) - base) / h;
                slope.set_column(c, &column);
            }
            loads[e].force_per_length = base.fixed_rows::<3>(0).into_owned();
            loads[e].moment_per_length = base.fixed_rows::<3>(3).into_owned();
            slopes[e] = Some(LoadSlope {
                reference: mid.fixed_rows::<6>(VELOCITY).into_owned(),
                slope,
            });
        }
        ElementLoads {
            loads,
            aero: states,
            slopes,
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn system<'s>(
        &'s self,
        hub: &'s HubModel,
        inputs: HubInputs,
        history: HubHistory,
        weights: StepWeights,
        loads: &'s [ElementLoad],
        loads_eval: &'s [ElementLoad],
        histories: &'s [ElementHistory],
        y: &[NodeValues],
    ) -> RotorSystem<'s> {
        RotorSystem {
            hub,
            inputs,
            history,
            beam: BeamSystem::new(
                &self.rotor.blade,
                root_values(&y[0]),
                TipLoad::default(),
                loads,
                loads_eval,
                histories,
                weights,
                &y[1..],
            ),
            hub_unknown_scale: self.hub_unknown_scale,
            root_load_scale: self.root_load_scale,
        }
    }

    /// Packs a converged level; `previous` is the level before (None for an equilibrium).
    #[allow(clippy::too_many_arguments)]
    fn converged(
        &self,
        hub: &HubModel,
        unknowns: Vec<NodeValues>,
        inputs: HubInputs,
        loads: Vec<ElementLoad>,
        aero: Vec<AeroState>,
        history: &HubHistory,
        weights: &StepWeights,
        previous: Option<(&GenAlpha, f64, &RotorState)>,
    ) -> RotorState {
        let root = root_values(&unknowns[0]);
        let zero = Vec3::zeros();
        let elements = element_steps(
            &self.rotor.blade,
            &unknowns[1..],
            &root,
            (&zero, &zero),
            &loads,
            previous.map(|(scheme, dt, prev)| (scheme, dt, prev.elements.as_slice())),
        );
        let (f0, m0) = (
            unknowns[1].fixed_rows::<3>(FORCE).into_owned(),
            unknowns[1].fixed_rows::<3>(MOMENT).into_owned(),
        );
        let eval = evaluate_hub(
            hub,
            &self.rotor.blade,
            &inputs,
            history,
            weights.rate_gain,
            &unknowns[0],
            &f0,
            &m0,
        );
        let angle_rate = [(FLAP_ANGLE, 0), (LAG_ANGLE, 1)]
            .map(|(at, j)| weights.rate_gain * unknowns[0][at] + history.angle_rate_offset[j]);
        let blade = &self.rotor.blade;
        let mids: Vec<NodeValues> = elements.iter().map(|e| e.midpoint).collect();
        let shape = recover_shape(
            blade,
            &mids,
            &loads,
            blade.root_section_frame(),
            self.case.displacement_rule,
        );
        RotorState {
            time_s: inputs.time_s,
            unknowns,
            inputs,
            elements,
            loads,
            hub: HubStep { angle_rate, eval },
            aero,
            shape,
        }
    }

    /// A first guess at equilibrium: the undeformed blade moving rigidly with its root, with
    /// the centrifugal tension of that motion, and the hinges at `flap_angle_rad`, 0.
    fn rigid_guess(&self, inputs: &HubInputs, flap_angle_rad: f64) -> Vec<NodeValues> {
        let blade = &self.rotor.blade;
        let n = blade.element_count();
        let mut hub_block = NodeValues::zeros();
        hub_block[FLAP_ANGLE] = flap_angle_rad;
        let eval = evaluate_hub(
            &self.rotor.hub,
            blade,
            inputs,
            &HubHistory::default(),
            0.0,
            &hub_block,
            &Vec3::zeros(),
            &Vec3::zeros(),
        );
        for (at, v) in [
            (VELOCITY, eval.root.velocity),
            (ANGULAR_VELOCITY, eval.root.angular_velocity),
            (GRAVITY, eval.root.gravity),
        ] {
            hub_block.fixed_rows_mut::<3>(at).copy_from(&v);
        }
        let section = blade.root_section_frame();
        let (v0, w0, g0) = (
            section * eval.root.velocity,
            section * eval.root.angular_velocity,
            section * eval.root.gravity,
        );
        let omega2 = inputs.hub.omega_rad_s.powi(2);
        let r0 = self.rotor.root_radius_m();
        let mut out = vec![hub_block];
        for k in 0..n {
            let frame = if k + 1 < n {
                blade.frame_at_left[k + 1]
            } else {
                blade.frame_at_right(k)
            };
            let r = blade.node_position_m[k + 1];
            // Tension at node k from the elements outboard of it.
            let tension: f64 = (k..n)
                .map(|j| {
                    let mid = 0.5 * (blade.node_arc_m[j] + blade.node_arc_m[j + 1]);
                    blade.mass_per_length[j] * blade.elements[j].length_m * omega2 * (r0 + mid)
                })
                .sum();
            let mut x = NodeValues::zeros();
            x[FORCE] = tension;
            x.fixed_rows_mut::<3>(VELOCITY)
                .copy_from(&(frame.transpose() * (v0 + w0.cross(&r))));
            x.fixed_rows_mut::<3>(ANGULAR_VELOCITY)
                .copy_from(&(frame.transpose() * w0));
            x.fixed_rows_mut::<3>(GRAVITY)
                .copy_from(&(frame.transpose() * g0));
            out.push(x);
        }
        out
    }

    /// The equilibrium (`Ẋ = 0`) at time t. At rest the lag hinge is held at zero (it has no
    /// restoring moment there) and the flap hinge starts in contact with the droop stop.
    pub fn equilibrium(&self, t: f64) -> Result<RotorState> {
        let inputs = self.inputs(t);
        let mut hub = self.rotor.hub.clone();
        let at_rest = inputs.hub.omega_rad_s.abs() < 1e-9;
        if at_rest && hub.hinges == Hinges::FlapLag {
            hub.hinges = Hinges::Flap;
        }
        // Resting on the droop stop: the penetration the blade's weight moment about the hinge
        // would give, so that Newton starts in contact.
        let on_droop_stop = match (&hub.stops, hub.hinges.flap_free()) {
            (Some(stops), true) if inputs.stops_engaged > 0.0 => {
                let weight_moment = self.weight_moment(&inputs);
                let k_rot = inputs.stops_engaged
                    * stops.law.stiffness_n_m
                    * stops.law.contact_arm_m.powi(2);
                Some(stops.flap.lower_rad - weight_moment / k_rot.max(f64::MIN_POSITIVE))
            }
            _ => None,
        };
        let start_flap = on_droop_stop.filter(|_| at_rest).unwrap_or(0.0);
        let (y, loads, aero) =
            match self.solve_steady(&hub, &inputs, start_flap, "rotor equilibrium") {
                // A slow spin (the Froude rig below about 10 rad/s) leaves the blade on its
                // droop stop, which Newton does not reach from a level hinge.
                Err(level) => match on_droop_stop.filter(|_| !at_rest) {
                    Some(start) => self
                        .solve_steady(&hub, &inputs, start, "rotor equilibrium")
                        .map_err(|_| level)?,
                    None => return Err(level),
                },
                solved => solved?,
            };
        let weights = StepWeights::STEADY;
        Ok(self.converged(
            &hub,
            y,
            inputs,
            loads,
            aero,
            &HubHistory::default(),
            &weights,
            None,
        ))
    }

    /// The equilibrium at time t with the flap hinge held at `flap_angle_rad` (the lag hinge
    /// locked at zero): the drop tests' blade held up and let go (Ch. 4 §4.6's "static
    /// configuration at 9.7°", §7.2's release from the flap stop), solved as a static problem.
    /// The hold is a stiff two-sided stop centred on the angle, replacing the hub's stops for
    /// the solve; the state returned is evaluated with the real hub, so a transient started
    /// from it is the release.
    pub fn held_equilibrium(&self, t: f64, flap_angle_rad: f64) -> Result<RotorState> {
        use crate::model::rotor::HubStops;
        use crate::physics::stops::{Retraction, StopLaw, StopPair};
        let mut inputs = self.inputs(t);
        let real = &self.rotor.hub;
        let arm = real.geometry.flap_link_length_m.max(1e-3);
        let mut held = real.clone();
        if held.hinges == Hinges::FlapLag {
            held.hinges = Hinges::Flap;
        }
        // A rotational stiffness k·r² of 1e9 N·m/rad: 1e-9 rad per N·m of hinge moment.
        let stiffness = 1e9 / (arm * arm);
        held.stops = Some(HubStops {
            law: StopLaw {
                stiffness_n_m: stiffness,
                damping_n_s_m: 0.0,
                contact_arm_m: arm,
                no_pull: false,
            },
            flap: StopPair {
                lower_rad: flap_angle_rad,
                upper_rad: flap_angle_rad,
            },
            lag: StopPair {
                lower_rad: 0.0,
                upper_rad: 0.0,
            },
            retraction: Retraction::Never,
        });
        let real_engaged = inputs.stops_engaged;
        inputs.stops_engaged = 1.0;
        let (y, loads, aero) = self.solve_steady(
            &held,
            &inputs,
            flap_angle_rad,
            "rotor equilibrium with the flap hinge held",
        )?;
        inputs.stops_engaged = real_engaged;
        let weights = StepWeights::STEADY;
        Ok(self.converged(
            real,
            y,
            inputs,
            loads,
            aero,
            &HubHistory::default(),
            &weights,
            None,
        ))
    }

    /// Newton on the steady equations of `hub` at `inputs`, from the rigid guess with the flap
    /// hinge at `start_flap`, in vacuum (Ch. 9: "brought to static equilibrium under gravity in
    /// vacuum"): the unknowns, loads and aerodynamic states.
    fn solve_steady(
        &self,
        hub: &HubModel,
        inputs: &HubInputs,
        start_flap: f64,
        context: &str,
    ) -> Result<(Vec<NodeValues>, Vec<ElementLoad>, Vec<AeroState>)> {
        let mut y = self.rigid_guess(inputs, start_flap);
        let ElementLoads { loads, aero, .. } = self.element_loads(inputs, None);
        let histories = vec![ElementHistory::zero(); loads.len()];
        let options = NewtonOptions {
            max_iterations: self.case.newton.max_iterations.max(50),
            ..self.case.newton
        };
        let outcome = {
            let mut system = self.system(
                hub,
                *inputs,
                HubHistory::default(),
                StepWeights::STEADY,
                &loads,
                &loads,
                &histories,
                &y,
            );
            newton::solve(&mut system, &mut y, &self.scales, &options)
        };
        if !outcome.converged {
            return Err(outcome.failure(inputs.time_s, context.into()));
        }
        Ok((y, loads, aero))
    }

    /// The blade's and links' weight moment about the flap hinge (positive: droops the blade).
    fn weight_moment(&self, inputs: &HubInputs) -> f64 {
        let g = inputs.gravity.norm();
        let blade = &self.rotor.blade;
        let h = &self.rotor.hub;
        let links = h.flap_link.mass_kg * 0.5 * h.flap_link.length_m
            + h.lag_link.mass_kg * (h.flap_link.length_m + 0.5 * h.lag_link.length_m);
        let beam: f64 = (0..blade.element_count())
            .map(|j| {
                let mid = 0.5 * (blade.node_arc_m[j] + blade.node_arc_m[j + 1]);
                blade.mass_per_length[j]
                    * blade.elements[j].length_m
                    * (h.flap_link.length_m + h.lag_link.length_m + mid)
            })
            .sum();
        g * (links + beam)
    }

    /// The history of the hub rows for a step of `dt` from `prev` (gen-α, Z-averaged form).
    fn hub_history(&self, scheme: &GenAlpha, dt: f64, prev: &RotorState) -> HubHistory {
        let gain = 1.0 / (scheme.gamma * dt);
        let carry = dt * (1.0 - scheme.gamma);
        let block = &prev.unknowns[0];
        let eval = &prev.hub.eval;
        let s = [block[FLAP_ANGLE], block[LAG_ANGLE]];
        let u = [block[FLAP_RATE], block[LAG_RATE]];
        HubHistory {
            angle_rate_offset: [0, 1].map(|j| -(s[j] + carry * prev.hub.angle_rate[j]) * gain),
            link_rate_offset: -(eval.link_state + carry * eval.link_rate) * gain,
            kinematic_offset: [0, 1]
                .map(|j| scheme.alpha_m * prev.hub.angle_rate[j] - scheme.alpha_f * u[j]),
            dynamic_offset: [0, 1]
                .map(|j| scheme.alpha_m * eval.inertia_part[j] + scheme.alpha_f * eval.rest[j]),
        }
    }

    /// The plotted quantities of a state.
    pub fn sample(&self, state: &RotorState) -> BladeSample {
        let blade = &self.rotor.blade;
        let shape = &state.shape;
        let k = &state.hub.eval.kinematics;
        let to_ship = k.root_in_ship();
        let tip_undeformed = *blade.node_position_m.last().expect("a beam has nodes");
        let elastic = to_ship * shape.tip_displacement_m();
        let total =
            k.root_position_in_ship(&self.rotor.hub.geometry) + to_ship * tip_undeformed + elastic;
        let (f0, m0) = state.root_load();
        let reaction = flap_hinge_reaction(
            k,
            &self.rotor.hub.flap_link,
            &self.rotor.hub.lag_link,
            &state.hub.eval.link_rate,
            &state.hub.eval.loads,
        );
        let pct = 100.0 / self.rotor.radius_m;
        BladeSample {
            time_s: state.time_s,
            hub_speed_rad_s: state.inputs.hub.omega_rad_s,
            azimuth_rad: state.inputs.hub.psi_rad,
            tip_total_pct_r: pct * total.z,
            tip_elastic_pct_r: pct * elastic.z,
            flap_angle_deg: state.flap_angle_rad().to_degrees(),
            lag_angle_deg: state.lag_angle_rad().to_degrees(),
            flap_link_force_n: reaction.z,
            root_force_n: f0.into(),
            root_moment_nm: m0.into(),
            tip_twist_deg: shape.tip_twist_rad(blade).to_degrees(),
            voltage_v: self.case.actuation.at(state.time_s, &state.inputs.hub).v,
            stop_penetration_m: state
                .hub
                .eval
                .flap_stop
                .penetration_m
                .max(state.hub.eval.lag_stop.penetration_m),
        }
    }
}

/// Time marching of one blade.
pub struct RotorTransient<'l, 'a> {
    pub lane: &'l BladeLane<'a>,
    pub scheme: GenAlpha,
    pub state: RotorState,
    pub statistics: StepStatistics,
    /// Bisections allowed inside one requested step.
    pub max_halvings: usize,
    /// The step's buffers and the factored Jacobian the next step starts from.
    newton: NewtonWorkspace<NODE_DOF>,
}

impl<'l, 'a> RotorTransient<'l, 'a> {
    pub fn new(lane: &'l BladeLane<'a>, initial: RotorState) -> Self {
        RotorTransient {
            lane,
            scheme: GenAlpha::new(lane.case.rho_inf, lane.case.averaging),
            state: initial,
            statistics: StepStatistics::default(),
            max_halvings: 6,
            newton: NewtonWorkspace::default(),
        }
    }

    /// Advances by `dt`, halving the step where Newton fails.
    pub fn advance(&mut self, dt: f64) -> Result<()> {
        let max = self.max_halvings;
        let halvings = advance_halving(dt, max, &mut |h| self.try_step(h))?;
        self.statistics.halvings += halvings;
        Ok(())
    }

    fn try_step(&mut self, dt: f64) -> Result<()> {
        let lane = self.lane;
        let t = self.state.time_s + dt;
        let inputs = lane.inputs(t);
        let ElementLoads {
            mut loads,
            aero,
            slopes,
        } = lane.element_loads(&inputs, Some((&self.state, dt)));
        let loads_eval = self.scheme.evaluation_loads(&self.state.loads, &loads);
        let blade = &lane.rotor.blade;
        let histories = self.scheme.histories(dt, blade, &self.state.elements);
        let history = lane.hub_history(&self.scheme, dt, &self.state);
        let weights = self.scheme.weights(dt);
        let mut y = self.state.unknowns.clone();
        let hub = &lane.rotor.hub;
        let outcome = {
            let mut system = lane.system(
                hub,
                inputs,
                history,
                weights,
                &loads,
                &loads_eval,
                &histories,
                &y,
            );
            system.beam.load_slopes = Some(&slopes);
            self.newton.prepare_step(dt);
            newton::solve_in(&mut self.newton, &mut system, &mut y, &lane.scales, &lane.case.newton)
        };
        self.statistics.newton_iterations += outcome.iterations;
        if !outcome.converged {
            return Err(outcome.failure(t, format!("rotor step Δt = {dt:.3e} s")));
        }
        // The converged level keeps the loads at its own velocities.
        let root = root_values(&y[0]);
        let zero = Vec3::zeros();
        for (k, slope) in slopes.iter().enumerate() {
            if let Some(slope) = slope {
                let left = node_values(&y[1..], &root, &zero, &zero, k);
                let right = node_values(&y[1..], &root, &zero, &zero, k + 1);
                let (mid, _) = element_midpoint(&blade.elements[k], &left, &right);
                let extra = slope.increment(&mid);
                loads[k].force_per_length += extra.fixed_rows::<3>(0);
                loads[k].moment_per_length += extra.fixed_rows::<3>(3);
            }
        }
        let state = lane.converged(
            hub,
            y,
            inputs,
            loads,
            aero,
            &history,
            &weights,
            Some((&self.scheme, dt, &self.state)),
        );
        self.state = state;
        self.statistics.steps += 1;
        Ok(())
    }
}

// Verification helpers (issue #3's "Must show" checks).

impl BladeLane<'_> {
    /// The largest scaled residual of the steady (`Ẋ = 0`) equations at `state` (each row over
    /// its equation scale, as Newton measures it): small when the state is a steady solution.
    #[cfg(feature = "internals")]
    pub fn steady_residual(&self, state: &RotorState) -> f64 {
        use super::newton::BlockSystem;
        let histories = vec![ElementHistory::zero(); state.loads.len()];
        let mut system = self.system(
            &self.rotor.hub,
            state.inputs,
            HubHistory::default(),
            StepWeights::STEADY,
            &state.loads,
            &state.loads,
            &histories,
            &state.unknowns,
        );
        let mut residual = vec![NodeValues::zeros(); state.unknowns.len()];
        system.assemble(&state.unknowns, &mut residual, None);
        residual
            .iter()
            .enumerate()
            .flat_map(|(k, r)| {
                let scale = &self.scales[k.min(1)].equation;
                r.iter()
                    .zip(scale.iter())
                    .map(|(x, s)| (x / s).abs())
                    .collect::<Vec<_>>()
            })
            .fold(0.0, f64::max)
    }
}

/// The mechanical energy of one blade and its links (inertial frame): the beam's kinetic and
/// strain energy `Σ Δ·½(XᵀA X)` at the element midpoints (`crate::physics::beam::
/// element_energy_density`) plus the links' `½ΩᵀIΩ + ½m|V|²`. Gravity's potential is not in it.
#[cfg(feature = "internals")]
pub fn energy(rotor: &RotorModel, state: &RotorState) -> f64 {
    let beam: f64 = rotor
        .blade
        .elements
        .iter()
        .zip(state.elements.iter())
        .zip(state.loads.iter())
        .map(|((e, step), load)| {
            e.length_m * crate::physics::beam::element_energy_density(e, &step.midpoint, load)
        })
        .sum();
    let x = &state.hub.eval.link_state;
    let part = |at: usize| -> Vec3 { x.fixed_rows::<3>(at).into_owned() };
    let link = |l: &crate::physics::articulation::RigidLink, w: Vec3, v: Vec3| {
        0.5 * w.dot(&(l.inertia() * w)) + 0.5 * l.mass_kg * v.norm_squared()
    };
    beam + link(&rotor.hub.flap_link, part(0), part(3))
        + link(&rotor.hub.lag_link, part(6), part(9))
}
