//! Static airfoil curves (Model A, Eqs 5.2–5.6; NACA 64A010, App. D.1) and user tables.

use bladesail::input::airfoil::read_airfoil_table;
use bladesail::physics::aero::{Airfoil, CmReverseFit, FitOptions};
use std::path::Path;

fn naca0012() -> Airfoil {
    Airfoil::Naca0012(FitOptions::default())
}
fn naca64a010() -> Airfoil {
    Airfoil::Naca64a010(FitOptions::default())
}
fn coeffs(a: &Airfoil, deg: f64, mach: f64) -> [f64; 3] {
    let c = a.coefficients(deg.to_radians(), mach);
    [c.cl, c.cd, c.cm]
}

/// Sanity values at M = 0.3 from the reconstructed Eqs 5.3–5.6 (not experimental data).
#[test]
fn naca0012_matches_the_section_1_4_table_at_mach_0_3() {
    // (α°, C_l, C_d, C_m); C_m at 135° is left open in the table ("?").
    let table: [(f64, f64, f64, Option<f64>); 13] = [
        (0.0, 0.0, 0.0081, Some(0.0)),
        (5.0, 0.509, 0.0097, Some(0.0)),
        (10.2, 1.039, 0.0177, Some(0.0)),
        (15.0, 1.155, 0.1036, Some(-0.032)),
        (19.999, 0.724, 0.523, Some(-0.082)),
        (45.0, 1.150, 1.030, Some(-0.299)),
        (90.0, 0.0, 2.050, Some(-0.540)),
        (135.0, -1.150, 1.030, None),
        (180.0, 0.0, 0.010, Some(0.0)),
        (185.0, 0.500, 0.0255, Some(0.25)),
        (270.0, 0.0, 2.050, Some(0.541)),
        (315.0, -1.150, 1.030, Some(0.296)),
        (355.0, -0.509, 0.0097, Some(0.0)),
    ];
    let a = naca0012();
    for (deg, cl, cd, cm) in table {
        let [l, d, m] = coeffs(&a, deg, 0.3);
        assert!((l - cl).abs() < 2e-3, "C_l({deg}°) = {l}, table {cl}");
        assert!(
            (d - cd).abs() < 1.5e-3 + 1e-3 * cd,
            "C_d({deg}°) = {d}, table {cd}"
        );
        if let Some(cm) = cm {
            assert!((m - cm).abs() < 2e-3, "C_m({deg}°) = {m}, table {cm}");
        }
    }
}

/// Eq. 5.3 (Fig. 5.2): C_l,max = 1.183 at 13.46° for M = 0.3; 1.52 at 16.3° for M = 0.05.
#[test]
fn naca0012_lift_peak_moves_with_mach() {
    let a = naca0012();
    for (mach, cl_max, at_deg) in [(0.3, 1.183, 13.46), (0.05, 1.52, 16.3)] {
        let (best_deg, best) = (0..2000)
            .map(|i| i as f64 * 0.01)
            .map(|d| (d, coeffs(&a, d, mach)[0]))
            .fold((0.0, f64::MIN), |b, x| if x.1 > b.1 { x } else { b });
        assert!(
            (best - cl_max).abs() < 5e-3,
            "C_l,max at M={mach}: {best} vs {cl_max} (Eq. 5.3)"
        );
        assert!(
            (best_deg - at_deg).abs() < 0.15,
            "α of C_l,max at M={mach}: {best_deg} vs {at_deg}"
        );
    }
}

/// Odd symmetry of the fits: C_l and C_m at 360° − α are the negatives (Eqs 5.3, 5.6); C_d even.
#[test]
fn naca0012_is_antisymmetric_in_lift_and_moment() {
    let a = Airfoil::Naca0012(FitOptions {
        reverse_lift_end_deg: 199.0,
        ..FitOptions::default()
    });
    for deg in [3.0, 11.0, 15.0, 19.0, 30.0, 90.0, 150.0, 165.0, 178.0] {
        let [l, d, m] = coeffs(&a, deg, 0.2);
        let [l2, d2, m2] = coeffs(&a, 360.0 - deg, 0.2);
        assert!(
            (l + l2).abs() < 1e-9,
            "C_l({deg}) = {l}, C_l(−{deg}) = {l2}"
        );
        assert!(
            (d - d2).abs() < 1e-9,
            "C_d({deg}) = {d}, C_d(−{deg}) = {d2}"
        );
        // The 12–120° and 240–348° C_m rows are mirror images to 3 printed digits only.
        assert!(
            (m + m2).abs() < 5e-3,
            "C_m({deg}) = {m}, C_m(−{deg}) = {m2}"
        );
    }
}

/// Continuity where the fits are meant to join (Eqs 5.3–5.6), and the documented jumps.
#[test]
fn naca0012_joins_continuously_except_at_the_documented_jumps() {
    let a = naca0012();
    let jump = |deg: f64, mach: f64, k: usize| {
        coeffs(&a, deg + 1e-7, mach)[k] - coeffs(&a, deg - 1e-7, mach)[k]
    };
    let mach = 0.3;
    let alpha_l = 15.0 - 16.0 * mach;
    let alpha_d = 17.0 - 23.4 * mach;
    for deg in [alpha_l, 161.0, 173.0, 187.0, 360.0 - alpha_l] {
        assert!(
            jump(deg, mach, 0).abs() < 0.01,
            "C_l jumps by {} at {deg}°",
            jump(deg, mach, 0)
        );
    }
    for deg in [alpha_d, 360.0 - alpha_d, 0.0] {
        assert!(jump(deg, mach, 1).abs() < 1e-6, "C_d jumps at {deg}°");
    }
    for deg in [12.0, 120.0, 172.0, 188.0, 240.0, 348.0] {
        assert!(
            jump(deg, mach, 2).abs() < 5e-3,
            "C_m jumps by {} at {deg}°",
            jump(deg, mach, 2)
        );
    }
    // The jumps the fits do have: 20° lift 0.724 → 0.739 at M = 0.3, 1.205 → 0.739 at
    // M = 0.05; drag 0.523 → 0.249 at M = 0.3; the 201° lift step 0.70 → 0.77.
    assert!((jump(20.0, 0.3, 0) - (0.739 - 0.724)).abs() < 3e-3);
    assert!((jump(20.0, 0.05, 0) - (0.739 - 1.205)).abs() < 5e-3);
    assert!((jump(20.0, 0.3, 1) - (0.249 - 0.523)).abs() < 3e-3);
    assert!((jump(201.0, 0.3, 0) - (0.7695 - 0.7)).abs() < 1e-3);
    let prouty = Airfoil::Naca0012(FitOptions {
        reverse_lift_end_deg: 199.0,
        ..FitOptions::default()
    });
    let j199 = coeffs(&prouty, 199.0 + 1e-7, 0.3)[0] - coeffs(&prouty, 199.0 - 1e-7, 0.3)[0];
    assert!(
        j199.abs() < 0.01,
        "Prouty's 199° boundary is continuous (1.15 sin 398° = 0.708)"
    );
}

/// C_d0 = 0 reproduces the OCR reading; the literal C_m quartics reproduce the printed (garbled)
/// values −10.1 at 120° and −20.6 at 172° (Eq. 5.6).
#[test]
fn fit_options_switch_the_uncertain_readings() {
    let zero = Airfoil::Naca0012(FitOptions {
        cd0: 0.0,
        ..FitOptions::default()
    });
    assert!(coeffs(&zero, 0.0, 0.3)[1].abs() < 1e-12);
    let literal = Airfoil::Naca0012(FitOptions {
        cm_reverse_fit: CmReverseFit::Literal,
        ..FitOptions::default()
    });
    assert!((coeffs(&literal, 120.001, 0.3)[2] + 10.1).abs() < 0.1);
    assert!((coeffs(&literal, 171.999, 0.3)[2] + 20.6).abs() < 0.1);
    // The default bridge is monotone from −0.596 (120°) to −0.40 (172°).
    let bridge = naca0012();
    let mut prev = coeffs(&bridge, 120.0, 0.3)[2];
    for i in 1..=52 {
        let m = coeffs(&bridge, 120.0 + i as f64, 0.3)[2];
        assert!(m >= prev - 1e-12, "bridge not monotone at {}°", 120 + i);
        prev = m;
    }
    assert!((prev + 0.40).abs() < 1e-9);
}

/// App. D.1: a = 4.8701/rad without Mach correction, abrupt stall at 10° (0.850 → 0.393),
/// reverse flow as the 0012; drag and moment are the 0012 expressions.
#[test]
fn naca64a010_lift_table_of_appendix_d1() {
    let a = naca64a010();
    let slope_deg = 4.8701_f64.to_radians();
    for mach in [0.05, 0.3] {
        assert!((coeffs(&a, 5.0, mach)[0] - 5.0 * slope_deg).abs() < 1e-12);
    }
    assert!(
        (coeffs(&a, 10.0, 0.1)[0] - 0.850).abs() < 1e-3,
        "C_l(10°) = a·α_L = 0.850"
    );
    assert!(
        (coeffs(&a, 10.001, 0.1)[0] - 0.393).abs() < 1e-3,
        "abrupt stall to 1.15 sin 20° = 0.393"
    );
    assert!((coeffs(&a, 45.0, 0.1)[0] - 1.15).abs() < 1e-9);
    assert!((coeffs(&a, 185.0, 0.1)[0] - 0.5).abs() < 1e-9);
    assert!((coeffs(&a, 165.0, 0.1)[0] + 0.7).abs() < 1e-9);
    assert!((coeffs(&a, 355.0, 0.1)[0] + 5.0 * slope_deg).abs() < 1e-9);
    let n = naca0012();
    for deg in [0.0, 14.0, 90.0, 185.0, 300.0] {
        let (p, q) = (coeffs(&a, deg, 0.1), coeffs(&n, deg, 0.1));
        assert_eq!(
            (p[1], p[2]),
            (q[1], q[2]),
            "C_d, C_m at {deg}° are the 0012 ones"
        );
    }
}

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A table from −180 to 180 at two Mach numbers: exact at nodes, bilinear between, wrapped α.
#[test]
fn user_table_is_bilinear_in_alpha_and_mach_and_wraps() {
    let mut text = String::from("# test table\nalpha_deg,mach,cl,cd,cm\n");
    for (mach, scale) in [(0.1, 1.0), (0.5, 2.0)] {
        for a in (-180..=180).step_by(10) {
            let a = a as f64;
            text += &format!(
                "{a},{mach},{},{},{}\n",
                scale * a / 100.0,
                0.01 + (a / 1000.0).abs(),
                -a / 1000.0
            );
        }
    }
    let path = write("aero_table_ok.csv", &text);
    let t = read_airfoil_table(&path).unwrap();
    let at = |deg: f64, mach: f64| t.coefficients(deg.to_radians(), mach);
    assert!((at(10.0, 0.1).cl - 0.1).abs() < 1e-12);
    assert!(
        (at(15.0, 0.1).cl - 0.15).abs() < 1e-12,
        "linear in α between nodes"
    );
    assert!(
        (at(15.0, 0.3).cl - 0.225).abs() < 1e-12,
        "linear in Mach between nodes"
    );
    assert!(
        (at(15.0, 0.9).cl - 0.30).abs() < 1e-12,
        "clamped above the Mach range"
    );
    assert!((at(15.0 + 360.0, 0.1).cl - 0.15).abs() < 1e-12, "α wraps");
    assert!((at(-175.0, 0.1).cd - 0.185).abs() < 1e-12);
    let airfoil = Airfoil::Table(std::sync::Arc::new(t));
    assert!((airfoil.attached_slope_per_rad(0.1) - 0.01_f64.to_degrees()).abs() < 1e-9);
}

#[test]
fn user_table_0_to_360_is_accepted() {
    let mut text = String::from("alpha_deg,mach,cl,cd,cm\n");
    for a in (0..=360).step_by(30) {
        text += &format!("{a},0.2,0.0,0.1,0.0\n");
    }
    let t = read_airfoil_table(&write("aero_table_0_360.csv", &text)).unwrap();
    assert!((t.coefficients(-0.5, 0.2).cd - 0.1).abs() < 1e-12);
}

fn table_error(name: &str, text: &str) -> String {
    let path = write(name, text);
    let e = read_airfoil_table(&path)
        .expect_err("bad table must be rejected")
        .to_string();
    assert!(e.contains(name), "error names the file: {e}");
    e
}

#[test]
fn bad_tables_name_file_and_line() {
    let header = "alpha_deg,mach,cl,cd,cm\n";
    let e = table_error(
        "aero_bad_order.csv",
        &format!("{header}-180,0.1,0,0,0\n10,0.1,0,0,0\n5,0.1,0,0,0\n180,0.1,0,0,0\n"),
    );
    assert!(
        e.contains(":4:") && e.contains("increase"),
        "non-monotonic α at line 4: {e}"
    );
    let e = table_error(
        "aero_bad_nan.csv",
        &format!("{header}-180,0.1,0,0,0\n0,0.1,NaN,0,0\n180,0.1,0,0,0\n"),
    );
    assert!(e.contains(":3:") && e.contains("cl"), "NaN at line 3: {e}");
    let e = table_error(
        "aero_bad_ragged.csv",
        &format!("# c\n{header}-180,0.1,0,0,0\n0,0.1,0,0\n180,0.1,0,0,0\n"),
    );
    assert!(
        e.contains(":4:") && e.contains("5 comma-separated"),
        "ragged row at line 4: {e}"
    );
    let e = table_error(
        "aero_bad_cover.csv",
        &format!("{header}-90,0.1,0,0,0\n90,0.1,0,0,0\n"),
    );
    assert!(e.contains("full circle"), "{e}");
    let e = table_error(
        "aero_bad_blocks.csv",
        &format!("{header}-180,0.1,0,0,0\n180,0.1,0,0,0\n-180,0.2,0,0,0\n170,0.2,0,0,0\n"),
    );
    assert!(e.contains(":5:") && e.contains("repeat"), "{e}");
    let e = table_error("aero_bad_header.csv", "alpha,mach,cl,cd,cm\n");
    assert!(e.contains(":1:") && e.contains("header"), "{e}");
}
