//! The IATR blade section (thesis Ch. 9, Tables 9.1-9.2, Eqs. 9.2-9.6).

use bladesail::analyze_section_file as analyze_file;
use bladesail::section::SectionProperties;
use std::path::Path;

fn load(name: &str) -> SectionProperties {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sweeps/sections")
        .join(name);
    analyze_file(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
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
fn iatr_axial_bending_and_mass_match_eqs_9_2_to_9_6() {
    let p = load("iatr_afc.toml");
    let s = p.stiffness_4x4;
    near("IATR EA (Eq. 9.2: 5.1734e6 N)", s[0][0], 5.1734e6, 0.02);
    near("IATR S14 (Eq. 9.2: -2.841e4 N·m)", s[0][3], -2.841e4, 0.02);
    near(
        "IATR tension centre x2 (Eq. 9.2: 2.841e4/5.1734e6 m)",
        p.tension_centre_m[0],
        2.841e4 / 5.1734e6,
        0.02,
    );
    near(
        "IATR EI flap S33 (Eq. 9.2: 245.17 N·m²)",
        s[2][2],
        245.17193,
        0.02,
    );
    near(
        "IATR EI lag S44 (Eq. 9.2: 2593 N·m²)",
        s[3][3],
        2.593e3,
        0.02,
    );
    near(
        "IATR mass (Eq. 9.5: 0.3969 kg/m)",
        p.mass_per_length_kg_m,
        0.3969,
        0.02,
    );
    near(
        "IATR mass centre x2 (Eq. 9.6: 0.0025 m)",
        p.cg_offset_m[0],
        0.0025,
        0.02,
    );
    assert!(
        p.cg_offset_m[1].abs() < 1e-6,
        "symmetric airfoil: mass centre on the chord"
    );
    // Eq. 9.4: diag(i2 + i3, i2, i3) = (0.2769, 0.0184, 0.2585) × 10⁻³ kg·m.
    near(
        "IATR i2 = I_flap (Eq. 9.4: 0.0184e-3 kg·m)",
        p.i_flap_kg_m,
        0.0184e-3,
        0.02,
    );
    near(
        "IATR i3 = I_lag (Eq. 9.4: 0.2585e-3 kg·m)",
        p.i_lag_kg_m,
        0.2585e-3,
        0.02,
    );
    near(
        "IATR i1 (Eq. 9.4: 0.2769e-3 kg·m)",
        p.i_flap_kg_m + p.i_lag_kg_m,
        0.2769e-3,
        0.02,
    );
    near(
        "IATR i3 about the mass centre (Eq. 9.4)",
        p.i_lag_cg_kg_m,
        0.2585e-3,
        0.02,
    );
}

#[test]
fn iatr_torsion_is_the_documented_discrepancy() {
    // Eq. 9.2 prints GJ = 21.0032 N·m²; this layup gives ≈ 142 N·m² (an independent prototype
    // 142.5, a Bredt estimate 90-140). The thesis's torsion terms are not reproduced;
    // docs/section.md records both numbers.
    let p = load("iatr_afc.toml");
    let gj = p.stiffness_4x4[1][1];
    near(
        "IATR GJ, recomputed (prototype 142.5 N·m²)",
        gj,
        142.5,
        0.02,
    );
    assert!(
        gj / 21.0032 > 6.0,
        "the printed GJ = 21.0 N·m² (Eq. 9.2) is not what the layup gives"
    );
}

#[test]
fn iatr_actuation_scales_with_the_piezo_coefficients() {
    let afc = load("iatr_afc.toml");
    let mfc = load("iatr_mfc.toml");
    // The twist moment is the dominant actuation; its sign follows the voltage reading (literal
    // "+45° AF at -2000 V" gives positive twist, §2.3, Fig. 2.7).
    assert!(afc.actuation[1] > 0.0);
    // The independent prototype's magnitudes: AFC |M1a| 4.73 N·m, MFC 6.28 N·m (thesis Eq. 9.3:
    // 0.370, 0.4905).
    near("IATR AFC |M1a|", afc.actuation[1].abs(), 4.73, 0.02);
    near(
        "IATR MFC |M1a| (prototype 6.28)",
        mfc.actuation[1].abs(),
        6.278,
        0.02,
    );
    near(
        "per volt",
        afc.actuation_per_volt[1] * 2000.0,
        afc.actuation[1],
        1e-12,
    );
    // Stiffness does not depend on the piezo coefficients.
    near(
        "same EA",
        mfc.stiffness_4x4[0][0],
        afc.stiffness_4x4[0][0],
        1e-12,
    );
}
