//! The intrinsic beam against the thesis's validation numbers (Ch. 4 §4.6, App. C.1).

use crate::common;

use bladesail::model::beam::{BeamModel, ElementSpec, StructuralDamping};
use bladesail::model::section::{MassProperties, SectionConstants, Stiffness};
use bladesail::physics::linalg::{Mat3, Mat6, Vec3, Vec6};
use bladesail::solver::beam_solver::{BeamProblem, RootMotion};
use bladesail::solver::beam_system::{TipLoad, TipLoadFrame};
use bladesail::solver::modal::modes;
use bladesail::solver::newton::NewtonOptions;
use bladesail::solver::recovery::DisplacementRule;

fn problem(model: BeamModel, rpm: f64, hub_offset: f64, gravity: Vec3) -> BeamProblem {
    let n = model.element_count();
    BeamProblem {
        model,
        root: RootMotion {
            angular_velocity_rad_s: rpm * std::f64::consts::PI / 30.0,
            hub_offset_m: hub_offset,
        },
        tip: TipLoad::default(),
        distributed: vec![(Vec3::zeros(), Vec3::zeros()); n],
        gravity,
        newton: NewtonOptions::default(),
        displacement_rule: DisplacementRule::Midpoint,
    }
}

/// Table C.3 active beam, L = 0.2 m (Table 4.2; the length is not printed, 0.2 m is inferred).
fn active_beam(elements: usize) -> BeamModel {
    let mut k = Mat6::zeros();
    k[(0, 0)] = 1.502594e7;
    k[(1, 1)] = 4.845361e6;
    k[(2, 2)] = 4.198040e6;
    k[(0, 4)] = 3.062168e3;
    k[(4, 0)] = 3.062168e3;
    k[(1, 3)] = -4.248526e2;
    k[(3, 1)] = -4.248526e2;
    k[(3, 3)] = 1.301767e2;
    k[(4, 4)] = 1.277672e2;
    k[(5, 5)] = 5.008097e2;
    let mut actuation = Vec6::zeros();
    actuation[0] = -2.024539e3;
    actuation[4] = -4.843369;
    uniform_beam(
        elements,
        0.2,
        Stiffness::Matrix(k),
        actuation,
        Vec3::zeros(),
    )
}

/// A uniform beam of `elements` equal elements: the `stiffness` with unit mass per length and
/// small rotary inertia, `actuation` and the initial curvature `curvature_per_m` (b components).
fn uniform_beam(
    elements: usize,
    length: f64,
    stiffness: Stiffness,
    actuation: Vec6,
    curvature_per_m: Vec3,
) -> BeamModel {
    let section = SectionConstants {
        compliance: stiffness.compliance().unwrap(),
        inertia: MassProperties {
            mass_per_length: 1.0,
            i_flap: 1e-4,
            i_lag: 1e-4,
            i_cross: 0.0,
            cg_offset: [0.0, 0.0],
        }
        .inertia_matrix(),
        actuation,
    };
    let specs: Vec<ElementSpec> = (0..elements)
        .map(|_| ElementSpec {
            length_m: length / elements as f64,
            section: section.clone(),
            curvature_per_m,
            kink: Mat3::identity(),
        })
        .collect();
    BeamModel::new(&specs, StructuralDamping::default())
}

#[test]
fn table_4_2_active_beam_static_tip_displacement() {
    // Table 4.2: DYMORE (u1, u3) = (−0.0271, 0.6969) mm; the midpoint rule is exact for the
    // uniform actuation curvature at any element count.
    for n in [10, 25] {
        let p = problem(active_beam(n), 0.0, 0.0, Vec3::zeros());
        let state = p.steady(0.0, 1, None).unwrap();
        let u = p.shape(&state).tip_displacement_m() * 1e3;
        assert!(
            (u[0] - -0.0271).abs() <= 0.01 * 0.0271,
            "u1 = {} mm (DYMORE −0.0271, Table 4.2)",
            u[0]
        );
        assert!(
            (u[2] - 0.6969).abs() <= 0.01 * 0.6969,
            "u3 = {} mm (DYMORE 0.6969, Table 4.2)",
            u[2]
        );
    }
}

#[test]
fn table_4_2_thesis_values_with_the_end_node_rule() {
    // Table 4.2 "present": (−0.0272, 0.71430) mm, reproduced by the end-node rule at 40 elements.
    let mut p = problem(active_beam(40), 0.0, 0.0, Vec3::zeros());
    p.displacement_rule = DisplacementRule::EndNode;
    let state = p.steady(0.0, 1, None).unwrap();
    let u = p.shape(&state).tip_displacement_m() * 1e3;
    assert!(
        (u[2] - 0.7143).abs() < 0.002,
        "u3 = {} mm (thesis 0.71430, Table 4.2)",
        u[2]
    );
    assert!(
        (u[0] - -0.0272).abs() < 0.0002,
        "u1 = {} mm (thesis −0.0272, Table 4.2)",
        u[0]
    );
}

#[test]
fn table_4_1_swept_tip_first_flap_frequency_from_modal_analysis() {
    // Table 4.1 cases 1(b), 1(c): first flap 1.50 Hz for 30° and 45° swept tips at 0 RPM.
    for sweep in [30.0, 45.0] {
        let p = problem(
            common::epps_chandra(sweep),
            0.0,
            0.0,
            Vec3::new(0.0, 0.0, -386.09),
        );
        let state = p.steady(0.0, 4, None).unwrap();
        let m = modes(&p, &state, 3).unwrap();
        let f = m[0].frequency_hz;
        assert!(
            (f - 1.50).abs() < 0.05,
            "sweep {sweep}°: first flap {f} Hz (thesis 1.50 Hz, Table 4.1)"
        );
    }
}

#[test]
fn table_4_1_rotating_strip_first_flap_frequency() {
    // Table 4.1 case 1(a): 13.61 Hz at 750 RPM; the experiment mounts the root at r = 2.5 in.
    let p = problem(common::epps_chandra(0.0), 750.0, 2.5, Vec3::zeros());
    let state = p.steady(0.0, 4, None).unwrap();
    let m = modes(&p, &state, 3).unwrap();
    let f = m[0].frequency_hz;
    assert!(
        (f - 13.61).abs() <= 0.01 * 13.61,
        "first flap {f} Hz (thesis 13.61 Hz, Table 4.1)"
    );
}

#[test]
fn steady_rotation_root_tension_is_the_centrifugal_force() {
    // Uniform beam at constant speed: F1(0) = μΩ²(L²/2 + e·L).
    // EA raised 1e4-fold so that the arm's lengthening by the strain (F/EA ≈ 1e-4 for the real
    // strip) drops below the 1e-6 being checked.
    let (rpm, e) = (750.0, 2.5);
    let p = problem(
        common::epps_chandra_with_axial_stiffness(0.0, 6.678e9),
        rpm,
        e,
        Vec3::zeros(),
    );
    let state = p.steady(0.0, 4, None).unwrap();
    let w = rpm * std::f64::consts::PI / 30.0;
    let l = 37.5;
    let expected = 1.581e-5 * w * w * (0.5 * l * l + e * l);
    let root = bladesail::solver::beam_solver::root_node(&state);
    assert!(
        (root[0] - expected).abs() <= 1e-6 * expected,
        "root tension {} vs {expected}",
        root[0]
    );
}

/// A uniform shear-rigid cantilever with isotropic bending stiffness `ei`.
fn uniform_cantilever(
    elements: usize,
    length: f64,
    (ea, gj, ei): (f64, f64, f64),
    curvature_per_m: Vec3,
) -> BeamModel {
    let stiffness = Stiffness::Classical {
        ea,
        gj,
        ei_flap: ei,
        ei_lag: ei,
        ga2: None,
        ga3: None,
    };
    uniform_beam(elements, length, stiffness, Vec6::zeros(), curvature_per_m)
}

fn with_dead_tip_force(mut p: BeamProblem, force: Vec3) -> BeamProblem {
    p.tip = TipLoad {
        force,
        moment: Vec3::zeros(),
        frame: TipLoadFrame::Fixed,
    };
    p
}

#[test]
fn mattiasson_elastica_under_a_dead_tip_load() {
    // Mattiasson (1981), Int. J. Numer. Meth. Eng. 17: the inextensible elastica under a tip
    // load of fixed direction, normal to the undeformed beam; (u/L, w/L, θ) for PL²/EI = 1, 2,
    // 5, 10. A slender beam (EA/EI = 1e8 m⁻²), 20 elements, five load steps.
    let published = [
        (1.0, 0.05643, 0.30172, 0.46135),
        (2.0, 0.16064, 0.49346, 0.78175),
        (5.0, 0.38763, 0.71379, 1.21537),
        (10.0, 0.55500, 0.81061, 1.43029),
    ];
    for (load, u_l, w_l, theta) in published {
        let model = uniform_cantilever(20, 1.0, (1e8, 1.0, 1.0), Vec3::zeros());
        let p = with_dead_tip_force(
            problem(model, 0.0, 0.0, Vec3::zeros()),
            Vec3::new(0.0, 0.0, -load),
        );
        let state = p
            .steady(0.0, 5, None)
            .unwrap_or_else(|e| panic!("PL²/EI = {load}: {e}"));
        let shape = p.shape(&state);
        let u = shape.tip_displacement_m();
        let rotation = shape.tip_rotation(&p.model);
        let close = |got: f64, want: f64| (got - want).abs() <= 2e-3 * want;
        assert!(
            close(-u[0], u_l) && close(-u[2], w_l) && close(rotation[1], theta),
            "PL²/EI = {load}: u/L {}, w/L {}, θ {} (Mattiasson {u_l}, {w_l}, {theta})",
            -u[0],
            -u[2],
            rotation[1]
        );
    }
}

#[test]
fn bathe_bolourchi_45_degree_bend_under_an_out_of_plane_dead_load() {
    // Bathe & Bolourchi (1979), Int. J. Numer. Meth. Eng. 14: a 45° arc of radius 100 in the
    // x–y plane, 1 in × 1 in section, E = 1e7, ν = 0, tip load 600 along z of fixed direction.
    // Tip position (47.23, 15.79, 53.37) (Simo & Vu-Quoc 1986, Comput. Methods Appl. Mech. Eng.
    // 58, converged). Units are the benchmark's (in, lbf); the torsion constant is taken as
    // I₂ + I₃ = 1/6, as the benchmark is usually run (with the Saint-Venant 0.1406 the tip
    // moves 1.4 % less along y).
    let (e, g) = (1e7, 0.5e7);
    let (radius, elements) = (100.0, 16);
    let length = radius * std::f64::consts::FRAC_PI_4;
    let model = uniform_cantilever(
        elements,
        length,
        (e, g / 6.0, e / 12.0),
        Vec3::new(0.0, 0.0, 1.0 / radius),
    );
    let undeformed_tip = *model.node_position_m.last().unwrap();
    assert!(
        (undeformed_tip - Vec3::new(70.711, 29.289, 0.0)).norm() < 1e-2,
        "undeformed tip {undeformed_tip:?}"
    );
    let p = with_dead_tip_force(
        problem(model, 0.0, 0.0, Vec3::zeros()),
        Vec3::new(0.0, 0.0, 600.0),
    );
    let state = p.steady(0.0, 6, None).unwrap();
    let tip = undeformed_tip + p.shape(&state).tip_displacement_m();
    let published = Vec3::new(47.23, 15.79, 53.37);
    for i in 0..3 {
        assert!(
            (tip[i] - published[i]).abs() <= 0.01 * published[i],
            "tip position {tip:?} (Simo & Vu-Quoc {published:?})"
        );
    }
}
