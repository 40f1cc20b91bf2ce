//! Closed sections against the thesis's Ch. 2 tables (BB1, BB2t, BB2st; Tables 2.5-2.7) and the
//! classical two-cell Bredt-Batho torsion.

use bladesail::input::section::{analyze_file, analyze_str};
use bladesail::section::SectionProperties;
use std::path::{Path, PathBuf};

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sweeps/sections")
        .join(name)
}

fn load(name: &str) -> SectionProperties {
    analyze_file(&case(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[track_caller]
fn near(what: &str, ours: f64, thesis: f64, rel: f64) {
    let d = ours / thesis - 1.0;
    assert!(
        d.abs() <= rel,
        "{what}: ours {ours:.6e}, thesis {thesis:.6e}, difference {:.3} % > {:.3} %",
        100.0 * d,
        100.0 * rel
    );
}

/// Off-diagonal terms that vanish by symmetry, relative to the diagonal they couple.
#[track_caller]
fn zero_couplings(p: &SectionProperties, what: &str) {
    let s = &p.stiffness_4x4;
    for r in 0..4 {
        for c in 0..4 {
            if r != c {
                let scale = (s[r][r] * s[c][c]).sqrt();
                assert!(
                    s[r][c].abs() < 1e-9 * scale,
                    "{what}: S{}{} = {:e}",
                    r + 1,
                    c + 1,
                    s[r][c]
                );
            }
        }
    }
}

// Thesis "Present" values (Tables 2.5-2.7); an independent prototype reproduces them to 3-4
// digits, so 0.1 %.
const TOL: f64 = 1e-3;

#[test]
fn bb1_matches_table_2_5() {
    let p = load("bb1.toml");
    let s = p.stiffness_4x4;
    near("BB1 S11 (Table 2.5: 5.518e6 N)", s[0][0], 5.518e6, TOL);
    near("BB1 S22 (Table 2.5: 5.408e1 N·m²)", s[1][1], 5.408e1, TOL);
    near("BB1 S33 (Table 2.5: 4.742e2 N·m²)", s[2][2], 4.742e2, TOL);
    near("BB1 S44 (Table 2.5: 6.291e2 N·m²)", s[3][3], 6.291e2, TOL);
    near("BB1 F1a (Table 2.5: 35.039 N)", p.actuation[0], 35.039, TOL);
    near("BB1 M1a (Table 2.5: 1.684 N·m)", p.actuation[1], 1.684, TOL);
    assert!(
        p.actuation[2].abs() < 1e-9 && p.actuation[3].abs() < 1e-9,
        "BB1 M2a, M3a = 0 by symmetry"
    );
    // BB1's extension-twist coupling is what the section is for; only S12 may be non-zero.
    for (r, c) in [(0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        assert!(
            s[r][c].abs() < 1e-9 * (s[r][r] * s[c][c]).sqrt(),
            "S{}{}",
            r + 1,
            c + 1
        );
    }
    // Per volt: the pattern (-1200, +2800) V scaled by its largest magnitude.
    assert_eq!(p.reference_voltage_v, 2800.0);
    near(
        "BB1 F1a per volt",
        p.actuation_per_volt[0] * 2800.0,
        p.actuation[0],
        1e-12,
    );
}

#[test]
fn bb2t_matches_table_2_6() {
    let p = load("bb2t.toml");
    let s = p.stiffness_4x4;
    near("BB2t S11 (Table 2.6: 9.973e5 N)", s[0][0], 9.973e5, TOL);
    near("BB2t S22 (Table 2.6: 1.634e2 N·m²)", s[1][1], 1.634e2, TOL);
    near("BB2t S33 (Table 2.6: 1.017e2 N·m²)", s[2][2], 1.017e2, TOL);
    near("BB2t S44 (Table 2.6: 9.769e1 N·m²)", s[3][3], 9.769e1, TOL);
    near(
        "BB2t M1a (Table 2.6: 2.203 N·m)",
        p.actuation[1],
        2.203,
        TOL,
    );
    zero_couplings(&p, "BB2t");
    assert!(
        p.actuation[0].abs() < 1e-9 && p.actuation[2].abs() < 1e-9 && p.actuation[3].abs() < 1e-9
    );
}

#[test]
fn bb2st_matches_table_2_7() {
    let p = load("bb2st.toml");
    let s = p.stiffness_4x4;
    near("BB2st S11 (Table 2.7: 9.973e5 N)", s[0][0], 9.973e5, TOL);
    near("BB2st S22 (Table 2.7: 2.182e2 N·m²)", s[1][1], 2.182e2, TOL);
    near("BB2st S33 (Table 2.7: 1.017e2 N·m²)", s[2][2], 1.017e2, TOL);
    near("BB2st S44 (Table 2.7: 9.769e1 N·m²)", s[3][3], 9.769e1, TOL);
    near(
        "BB2st M1a (Table 2.7: 2.709 N·m)",
        p.actuation[1],
        2.709,
        TOL,
    );
}

#[test]
fn reversing_every_wall_and_cell_order_changes_nothing() {
    // The cell orientation and the wall directions are found from the geometry: listing the
    // walls clockwise must give the same section.
    let text = std::fs::read_to_string(case("bb1.toml")).unwrap();
    let p0 = analyze_str(&case("bb1.toml"), &text).unwrap();
    let cw = text.replace(
        "walls = [\"bottom\", \"right\", \"top\", \"left\"]",
        "walls = [\"left\", \"top\", \"right\", \"bottom\"]",
    );
    assert_ne!(cw, text);
    let p1 = analyze_str(&case("bb1.toml"), &cw).unwrap();
    for r in 0..4 {
        near(
            "S diagonal",
            p1.stiffness_4x4[r][r],
            p0.stiffness_4x4[r][r],
            1e-12,
        );
    }
    near("M1a", p1.actuation[1], p0.actuation[1], 1e-12);
}

#[test]
fn two_cell_isotropic_torsion_is_bredt_batho() {
    let p = load("two_cell_isotropic.toml");
    let (e, g) = (70.0e9, 26.923076923e9);
    let (w1, w2, d, t_sk, t_web) = (0.3, 0.1, 0.08, 2.0e-3, 1.0e-3);
    // Classical two-cell torsion: 2 A_i G θ' = ∮_i q/t ds for each cell, GJ = 2 Σ q_i A_i.
    let (a1, a2) = (w1 * d, w2 * d);
    let m11 = (2.0 * w1 + d) / t_sk + d / t_web;
    let m22 = (2.0 * w2 + d) / t_sk + d / t_web;
    let m12 = -d / t_web;
    let det = m11 * m22 - m12 * m12;
    let (r1, r2) = (2.0 * a1 * g, 2.0 * a2 * g);
    let q1 = (m22 * r1 - m12 * r2) / det;
    let q2 = (m11 * r2 - m12 * r1) / det;
    let gj = 2.0 * (q1 * a1 + q2 * a2);
    near(
        "two-cell GJ vs Bredt-Batho",
        p.stiffness_4x4[1][1],
        gj,
        1e-10,
    );
    // Thin-walled EA = E Σ h L (isotropic walls: A11 − A12²/A22 = E h).
    let ea = e * (2.0 * (w1 + w2) * t_sk + 2.0 * d * t_sk + d * t_web);
    near("two-cell EA", p.stiffness_4x4[0][0], ea, 1e-10);
    assert_eq!(p.cells.len(), 2);
    near("aft cell area", p.cells[0].enclosed_area_m2, a1, 1e-12);
    near("mass", p.mass_per_length_kg_m, 2700.0 * ea / e, 1e-10);
}

#[test]
fn circular_tube_of_arcs_is_bredt_batho() {
    // A tube made of two semicircular arcs: GJ = 4A²G h/∮ds = 2π R³ G h; EI = π R³ E h.
    let (r, h, e, nu): (f64, f64, f64, f64) = (0.05, 1.0e-3, 70.0e9, 0.3);
    let g = e / (2.0 * (1.0 + nu));
    let text = format!(
        r#"
[materials.al]
e11_pa = {e}
e22_pa = {e}
g12_pa = {g}
nu12 = {nu}
[laminates.skin]
plies = [{{ material = "al", angle_deg = 0.0, thickness_m = {h} }}]
[[walls]]
name = "tube"
laminate = "skin"
start_m = [{r}, 0.0]
segments = [{{ to_m = [-{r}, 0.0], radius_m = {r} }}, {{ to_m = [{r}, 0.0], radius_m = {r} }}]
[[cells]]
name = "tube"
walls = ["tube"]
"#
    );
    let p = analyze_str(Path::new("tube.toml"), &text).unwrap();
    let pi = std::f64::consts::PI;
    near(
        "tube GJ",
        p.stiffness_4x4[1][1],
        2.0 * pi * r.powi(3) * g * h,
        1e-9,
    );
    near(
        "tube EI flap",
        p.stiffness_4x4[2][2],
        pi * r.powi(3) * e * h,
        1e-9,
    );
    near(
        "tube EI lag",
        p.stiffness_4x4[3][3],
        pi * r.powi(3) * e * h,
        1e-9,
    );
    near("tube area", p.cells[0].enclosed_area_m2, pi * r * r, 1e-12);
}
