//! Open sections against the thesis's Ch. 2 tables: the active I-beam (Tables 2.11-2.16) and the
//! passive isotropic C-channel (Tables 2.8-2.10).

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

/// The same file with the AFC electrode spacing changed.
fn with_electrode_spacing(name: &str, spacing_m: &str) -> SectionProperties {
    let text = std::fs::read_to_string(case(name)).unwrap();
    let changed = text.replace(
        "electrode_spacing_m = 1.143e-3",
        &format!("electrode_spacing_m = {spacing_m}"),
    );
    assert_ne!(changed, text);
    analyze_str(&case(name), &changed).unwrap()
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

#[test]
fn active_ibeam_stiffness_matches_table_2_14() {
    let p = load("ibeam_1.toml");
    let s = p.stiffness_4x4;
    // Thesis "Present" (Table 2.14); the thesis reports 0.06-1.5 % from UM/VABS, we sit closer.
    near("I-beam S11 (Table 2.14: 2.183e8 N)", s[0][0], 2.183e8, 1e-3);
    near(
        "I-beam S22 (Table 2.14: 2.017e2 N·m²)",
        s[1][1],
        2.017e2,
        1e-3,
    );
    near(
        "I-beam S33 (Table 2.14: 4.233e5 N·m²)",
        s[2][2],
        4.233e5,
        1e-3,
    );
    near(
        "I-beam S44 (Table 2.14: 9.912e4 N·m²)",
        s[3][3],
        9.912e4,
        1e-3,
    );
    // Vlasov warping rigidity: thesis 2.879e2, UM/VABS 2.828e2 (1.83 % apart, Table 2.14).
    let w = p
        .warping
        .as_ref()
        .expect("open sections carry the Vlasov terms");
    near(
        "I-beam S55 (Table 2.14: 2.879e2 N·m⁴)",
        w.stiffness_5x5[4][4],
        2.879e2,
        0.02,
    );
    near(
        "I-beam S55 vs UM/VABS (Table 2.14: 2.828e2 N·m⁴)",
        w.stiffness_5x5[4][4],
        2.828e2,
        0.005,
    );
    for (r, c) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        assert!(
            s[r][c].abs() < 1e-9 * (s[r][r] * s[c][c]).sqrt(),
            "S{}{} = 0 by symmetry",
            r + 1,
            c + 1
        );
    }
}

#[test]
fn active_ibeam_1_extension_actuation() {
    let p = load("ibeam_1.toml");
    // Table 2.14 prints F1a = 2.338e4 N (UM/VABS 2.341e4). With Table 2.2's inputs (d_e = 1.143 mm)
    // the relaxed flange force E·d111·(V/d_e)·(AF area) is 22.5 kN: both thesis codes sit 3.9 %
    // above the stated inputs (Tables 2.14–2.16, [U]); d_e ≈ 1.10 mm reproduces them.
    let estimate = 42.2e9 * 381e-12 * (2000.0 / 1.143e-3) * (8.0 * 1e-3 * 0.05) * 2.0;
    near(
        "I-beam (I) F1a vs E·d·E·A estimate",
        p.actuation[0],
        estimate,
        0.005,
    );
    near(
        "I-beam (I) F1a (Table 2.14: 2.338e4 N), known 3.9 % input gap",
        p.actuation[0],
        2.338e4,
        0.045,
    );
    let p110 = with_electrode_spacing("ibeam_1.toml", "1.10e-3");
    near(
        "I-beam (I) F1a at d_e = 1.10 mm (Table 2.14: 2.338e4 N)",
        p110.actuation[0],
        2.338e4,
        0.003,
    );
    for k in 1..4 {
        assert!(
            p.actuation[k].abs() < 1e-9 * p.actuation[0],
            "M{k}a = 0 (Table 2.14)"
        );
    }
    let w = p.warping.unwrap();
    assert!(
        w.actuation_5[4].abs() < 1e-9 * p.actuation[0],
        "bimoment of (I) is 0 (Table 2.14)"
    );
}

#[test]
fn active_ibeam_2_bimoment() {
    let p = load("ibeam_2.toml");
    for k in 0..4 {
        assert!(
            p.actuation[k].abs() < 1e-6,
            "F1a, M1a-M3a = 0 for (II) (Table 2.15), got {}",
            p.actuation[k]
        );
    }
    let m5 = p.warping.as_ref().unwrap().actuation_5[4].abs();
    // Table 2.15: |M5a| = 31.577 N·m² (UM/VABS 31.115); the same 3.9 % input gap as F1a.
    near(
        "I-beam (II) |M5a| (Table 2.15: 31.577 N·m²)",
        m5,
        31.577,
        0.05,
    );
    let m5_110 = with_electrode_spacing("ibeam_2.toml", "1.10e-3")
        .warping
        .unwrap()
        .actuation_5[4]
        .abs();
    near(
        "I-beam (II) |M5a| at d_e = 1.10 mm (Table 2.15: 31.577 N·m²)",
        m5_110,
        31.577,
        0.02,
    );
}

// in, lbf conversions for Table 2.9 (the file is SI).
const LB: f64 = 4.4482216152605;
const IN: f64 = 0.0254;

#[test]
fn isotropic_channel_matches_table_2_9() {
    let p = load("channel_isotropic.toml");
    let s = p.stiffness_4x4;
    near(
        "C-channel S11 (Table 2.9: 3.016e11 lb)",
        s[0][0] / LB,
        3.016e11,
        1e-3,
    );
    near(
        "C-channel S22 (Table 2.9: 1.547e11 lb·in²)",
        s[1][1] / (LB * IN * IN),
        1.547e11,
        1e-3,
    );
    // Thesis 1.216e13, UM/VABS 1.220e13 (0.3 % apart).
    near(
        "C-channel S33 (Table 2.9: 1.216e13 lb·in²)",
        s[2][2] / (LB * IN * IN),
        1.216e13,
        0.01,
    );
    // The thesis's own S44 (2.769e13) is 16 % above UM/VABS and ours (Tables 2.9-2.10); UM/VABS
    // is the target.
    near(
        "C-channel S44 vs UM/VABS (Table 2.9: 2.340e13 lb·in²)",
        s[3][3] / (LB * IN * IN),
        2.340e13,
        0.01,
    );
    let w = p.warping.unwrap();
    // Vlasov terms, pole at the centroid, ω = 0 at the web corner nearest it (docs/section.md):
    // S55 sits on the thesis's "Present" (6.736e15; UM/VABS 5.549e15), S45 on UM/VABS
    // (3.299e14; the thesis's own 4.372e14 is 32 % off UM/VABS, Table 2.10).
    near(
        "C-channel S55 (Table 2.9: 6.736e15 lb·in⁴)",
        w.stiffness_5x5[4][4] / (LB * IN.powi(4)),
        6.736e15,
        0.01,
    );
    near(
        "C-channel S45 vs UM/VABS (Table 2.9: 3.299e14 lb·in³)",
        w.stiffness_5x5[3][4] / (LB * IN.powi(3)),
        3.299e14,
        0.01,
    );
    assert!(
        p.tension_centre_m[1].abs() < 1e-9,
        "reference at the centroid"
    );
}

#[test]
fn active_channel_matches_table_2_14_and_2_16() {
    let p = load("channel_active.toml");
    let s = p.stiffness_4x4;
    // Thesis "Present" (Table 2.16) with the thesis's reported difference to UM/VABS.
    near(
        "C-channel S11 (Table 2.16: 1.880e8 N, exact vs UM/VABS)",
        s[0][0],
        1.880e8,
        1e-3,
    );
    near(
        "C-channel S22 (Table 2.16: 2.711e2 N·m², 2.42 % vs UM/VABS)",
        s[1][1],
        2.711e2,
        1e-3,
    );
    near(
        "C-channel S33 (Table 2.16: 2.269e5 N·m², 15.47 % vs UM/VABS)",
        s[2][2],
        2.269e5,
        0.02,
    );
    near(
        "C-channel S44 (Table 2.16: 4.385e5 N·m², 0.17 % vs UM/VABS)",
        s[3][3],
        4.385e5,
        1e-3,
    );
    // M3a: Table 2.16 prints -9.377e2 N·m; the 3.9 % electrode-spacing gap of the I-beam again.
    near(
        "C-channel M3a (Table 2.16: -9.377e2 N·m)",
        p.actuation[3],
        -9.377e2,
        0.045,
    );
    for k in 0..3 {
        assert!(
            p.actuation[k].abs() < 1e-9,
            "F1a, M1a, M2a = 0 (Table 2.16)"
        );
    }
    // S13 is the extension-flap coupling of the tension-centre offset: thesis 1.962e6 and UM/VABS
    // 6.300e5 disagree by 211 % (Table 2.16); ours lies between them.
    assert!(s[0][2] > 6.3e5 && s[0][2] < 1.962e6, "S13 = {:e}", s[0][2]);
}

#[test]
fn slit_tube_is_open_and_twists_by_plate_twisting() {
    // A circular tube of two arcs with a 0.1 mm slit (narrower than the 1 mm wall): open, so
    // GJ = G h³ L / 3 instead of Bredt-Batho's 2π R³ G h.
    let (r, h, e, nu): (f64, f64, f64, f64) = (0.05, 1.0e-3, 70.0e9, 0.3);
    let g = e / (2.0 * (1.0 + nu));
    let half = (0.05e-3 / r).asin();
    let (c, s) = (r * half.cos(), r * half.sin());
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
name = "slit_tube"
laminate = "skin"
start_m = [{c}, {s}]
segments = [{{ to_m = [-{r}, 0.0], radius_m = {r} }}, {{ to_m = [{c}, -{s}], radius_m = {r} }}]
"#
    );
    let p = analyze_str(Path::new("slit_tube.toml"), &text).unwrap();
    let length = r * (2.0 * std::f64::consts::PI - 2.0 * half);
    near(
        "slit tube GJ = G h³ L / 3",
        p.stiffness_4x4[1][1],
        g * h.powi(3) * length / 3.0,
        1e-9,
    );
    assert_eq!(p.kind, "open");
}
