//! BeamDyn blade files read unchanged: station tables turned into bladesail's section axes
//! (b1 = z, b2 = −y, b3 = x of BeamDyn's section frame).

use bladesail::input::beam::BeamFile;
use bladesail::input::beam_input;
use bladesail::input::SourceMap;
use std::path::{Path, PathBuf};

#[test]
fn a_segment_section_table_takes_the_nrel_5mw_root_station() {
    let dir = std::env::temp_dir().join(format!("bladesail-beamdyn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let blade = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/beams/nrel5mw/nrel_5mw_blade.inp"
    );
    let text = format!("[[segment]]\nlength_m = 61.5\nelements = 1000\nsection_table = \"{blade}\"\n[analysis]\nkind = \"static\"\n");
    let path = dir.join("nrel.toml");
    let (file, src): (BeamFile, SourceMap) = SourceMap::parse(&path, &text).unwrap();
    let elements = beam_input::elements(&file.segment, file.beamdyn.as_ref(), &src).unwrap();
    assert_eq!(elements.len(), 1000);
    // The first midpoint (η = 0.0005) lies before the second station (η = 0.00325), which
    // repeats the root's values.
    let root = &elements[0].section;
    // nrel_5mw_blade.inp, η = 0: K33 (axial) = 9.729480e9 N, K66 (torsion) = 5.564400e9 N·m²,
    // K44 = 1.811360e10 (about x, our b3: lead-lag), K55 = 1.811000e10 (about y, our b2: flap).
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(rel(1.0 / root.compliance[(0, 0)], 9.729480e9) < 1e-3);
    assert!(rel(1.0 / root.compliance[(3, 3)], 5.564400e9) < 1e-3);
    assert!(rel(1.0 / root.compliance[(4, 4)], 1.811000e10) < 1e-3);
    assert!(rel(1.0 / root.compliance[(5, 5)], 1.811360e10) < 1e-3);
    // Mass 678.935 kg/m; flap inertia M55 = 972.86, lag M44 = 973.04 kg·m.
    assert!(rel(root.inertia[(0, 0)], 678.935) < 1e-3);
    assert!(rel(root.inertia[(4, 4)], 972.86) < 1e-3);
    assert!(rel(root.inertia[(5, 5)], 973.04) < 1e-3);
    // Further out the edgewise (lag) stiffness exceeds the flapwise one.
    let mid = &elements[400].section;
    assert!(
        mid.compliance[(4, 4)] > mid.compliance[(5, 5)],
        "flap softer than lag"
    );
}

#[test]
fn the_nrel_5mw_case_file_reads_key_points_twist_and_tables() {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/beams/nrel5mw-spin.toml"
    ));
    let (file, src): (BeamFile, SourceMap) = SourceMap::load(path).unwrap();
    let elements = beam_input::elements(&file.segment, file.beamdyn.as_ref(), &src).unwrap();
    let length: f64 = elements.iter().map(|e| e.length_m).sum();
    assert!(
        (length - 61.5).abs() < 1e-9,
        "61.5 m blade (bd_primary_nrel_5mw.inp), got {length}"
    );
    // The file's twist falls from 13.308° at the root to 0 at the tip; BeamDyn turns the
    // section by its negative, so the frame turns back by +13.308° about b1 along the span.
    let twist: f64 = elements
        .iter()
        .map(|e| e.curvature_per_m[0] * e.length_m)
        .sum();
    assert!(
        (twist.to_degrees() - 13.308).abs() < 1e-6,
        "total twist {} deg",
        twist.to_degrees()
    );
}

/// A BeamDyn primary file (straight along z, constant `twist_deg`) and its blade file of two
/// equal stations with the 6×6 `stiffness`, written to `dir`.
fn write_beamdyn(dir: &Path, length: f64, twist_deg: f64, stiffness: [[f64; 6]; 6]) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let primary = format!(
        "--- test primary ---\n3 kp_total - key points\n1 3 - member\nkp_xr kp_yr kp_zr initial_twist\n(m) (m) (m) (deg)\n\
         0 0 0 {twist_deg}\n0 0 {} {twist_deg}\n0 0 {length} {twist_deg}\n\"blade.inp\" BldFile - blade\n",
        0.5 * length
    );
    let matrix = |m: [[f64; 6]; 6]| -> String {
        m.iter()
            .map(|r| r.map(|x| format!("{x:e}")).join(" ") + "\n")
            .collect()
    };
    let mut mass = [[0.0; 6]; 6];
    for (i, row) in mass.iter_mut().enumerate() {
        row[i] = if i < 3 { 1.0 } else { 0.01 };
    }
    let station = |eta: f64| format!("{eta}\n{}\n{}\n", matrix(stiffness), matrix(mass));
    let blade = format!(
        "--- test blade ---\n2 station_total - stations\n------ Distributed Properties ------\n{}{}",
        station(0.0),
        station(1.0)
    );
    std::fs::write(dir.join("primary.inp"), primary).unwrap();
    std::fs::write(dir.join("blade.inp"), blade).unwrap();
    dir.join("primary.inp")
}

#[test]
fn a_twisted_beamdyn_blade_bends_as_beamdyn_turns_its_sections() {
    // BeamDyn turns a section by −initial_twist about the reference line z (it negates the
    // file's value on reading). For a section flap-soft about its own y (K55) and stiff about x
    // (K44), turned by α = −φ, a small tip force along x gives the tip a lateral y deflection:
    // u = (L³/3)·B·F with B = R_z(α) diag(1/K55, 1/K44) R_z(α)ᵀ (force along x is resisted by
    // bending about y), so u_y/u_x = (a − b) sin α cos α / (a cos²α + b sin²α), a = 1/K55,
    // b = 1/K44. In our axes (b2 = −y, b3 = x): u_b2/u_b3 = −u_y/u_x.
    let dir = std::env::temp_dir().join(format!("bladesail-beamdyn-twist-{}", std::process::id()));
    let (length, phi_deg) = (2.0, 30.0);
    let (k44, k55) = (1.0e6, 1.0e5);
    let mut k = [[0.0; 6]; 6];
    for (i, v) in [1e10, 1e10, 1e10, k44, k55, 1e6].into_iter().enumerate() {
        k[i][i] = v;
    }
    let primary = write_beamdyn(&dir, length, phi_deg, k);
    let text = format!(
        "[beamdyn]\nprimary = \"{}\"\nelements = 20\n[load]\ntip_force_n = [0.0, 0.0, 1.0]\ntip_load_frame = \"fixed\"\n[analysis]\nkind = \"static\"\n",
        primary.display()
    );
    let path = dir.join("twisted.toml");
    std::fs::write(&path, &text).unwrap();
    let report = bladesail::commands::beam::run(&path, Some(&dir.join("out"))).unwrap();
    let bladesail::commands::beam::BeamReport::Static(report) = report else {
        panic!("a static analysis gives a static report")
    };
    let u = report.tip_displacement_m;
    let alpha = (-phi_deg).to_radians();
    let (a, b) = (1.0 / k55, 1.0 / k44);
    let (s, c) = alpha.sin_cos();
    let uy_over_ux = (a - b) * s * c / (a * c * c + b * s * s);
    let expected = -uy_over_ux;
    let got = u[1] / u[2];
    assert!(
        (got - expected).abs() < 0.02 * expected.abs(),
        "u_b2/u_b3 = {got} (BeamDyn's frame gives {expected}; the mirrored twist {})",
        -expected
    );
    // And the flap deflection itself: u_x = (L³/3)(a cos²α + b sin²α) for F = 1.
    let ux = length.powi(3) / 3.0 * (a * c * c + b * s * s);
    assert!((u[2] - ux).abs() < 0.02 * ux, "u_b3 = {} vs {ux}", u[2]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_nrel_5mw_static_sag_converges_monotonically_at_second_order() {
    // Element properties averaged over the element (not sampled at its midpoint): the flapwise
    // gravity sag of the NREL 5 MW blade converges monotonically as the mesh is halved, the
    // error falling about fourfold per halving (midpoint sampling went 48 → 96 → 192 elements
    // as −1.1017, −1.0964, −1.0980 m against −1.0974 converged).
    let dir = std::env::temp_dir().join(format!("bladesail-beamdyn-conv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let primary = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/beams/nrel5mw/bd_primary_nrel_5mw.inp"
    );
    let sag = |elements: usize| -> f64 {
        let path = dir.join(format!("n{elements}.toml"));
        std::fs::write(
            &path,
            format!("[beamdyn]\nprimary = \"{primary}\"\nelements = {elements}\n[load]\ngravity = [0.0, 0.0, -9.8]\n[analysis]\nkind = \"static\"\n"),
        )
        .unwrap();
        match bladesail::commands::beam::run(&path, Some(&dir.join("out"))).unwrap() {
            bladesail::commands::beam::BeamReport::Static(r) => r.tip_displacement_m[2],
            _ => unreachable!("a static analysis"),
        }
    };
    let converged = sag(768);
    let errors: Vec<f64> = [12, 24, 48, 96, 192]
        .iter()
        .map(|&n| sag(n) - converged)
        .collect();
    for pair in errors.windows(2) {
        assert!(
            pair[0].signum() == pair[1].signum() && pair[1].abs() * 3.0 < pair[0].abs(),
            "errors against 768 elements {errors:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A beam file of the NREL 5 MW BeamDyn blade with `extra` in its `[beamdyn]` table and
/// `damping` as its `[damping]` table.
fn nrel_beam_file(tag: &str, extra: &str, damping: &str) -> (BeamFile, SourceMap) {
    let primary = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/beams/nrel5mw/bd_primary_nrel_5mw.inp"
    );
    let text = format!(
        "[beamdyn]\nprimary = \"{primary}\"\nelements = 4\n{extra}\n[damping]\n{damping}\n\
         [analysis]\nkind = \"static\"\n"
    );
    let path = std::env::temp_dir().join(format!("bladesail-beamdyn-damping-{tag}.toml"));
    SourceMap::parse(&path, &text).unwrap()
}

#[test]
fn the_blade_files_stiffness_proportional_damping_comes_in_our_section_order() {
    // nrel_5mw_blade.inp: damp_type = 1, mu1 … mu6 = 1e-3, 1e-3, 1e-3, 0.0014, 0.0022, 0.0022
    // along BeamDyn's x (flapwise normal), y (chordwise), z (axial). Ours: [b1, b2, b3] =
    // [z, −y, x] for forces and moments: extension μ3, shears μ2, μ1, torsion μ6, flap (about
    // our b2, BeamDyn's y) μ5, lag (about b3 = x) μ4.
    let (file, src) = nrel_beam_file("default", "", "");
    let mu = beam_input::stress_damping(&file.damping, file.beamdyn.as_ref(), &src).unwrap();
    assert_eq!(
        mu.as_slice(),
        &[1.0e-3, 1.0e-3, 1.0e-3, 0.0022, 0.0022, 0.0014]
    );
    let (file, src) = nrel_beam_file("none", "damping = \"none\"", "");
    let mu = beam_input::stress_damping(&file.damping, file.beamdyn.as_ref(), &src).unwrap();
    assert_eq!(mu, bladesail::physics::linalg::Vec6::zeros());
    // Given twice, the input is refused at the beam file's key.
    let (file, src) = nrel_beam_file("both", "", "mu = [0.0, 0.0, 0.0, 0.0, 0.001, 0.0]");
    let err = beam_input::stress_damping(&file.damping, file.beamdyn.as_ref(), &src)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("damping.mu") && err.contains("beamdyn.damping"),
        "{err}"
    );
    // A negative coefficient names its entry.
    let (file, src) = nrel_beam_file(
        "negative",
        "damping = \"none\"",
        "mu = [0.0, 0.0, 0.0, 0.0, -0.001, 0.0]",
    );
    let err = beam_input::stress_damping(&file.damping, file.beamdyn.as_ref(), &src)
        .unwrap_err()
        .to_string();
    assert!(err.contains("damping.mu[4]"), "{err}");
}

#[test]
fn the_nrel_5mw_blade_files_damping_gives_the_definitions_damping_ratio() {
    // The NREL 5 MW definition (Jonkman et al., NREL/TP-500-38060, 2009, §2) damps every mode
    // of the isolated blade at 0.477465 % of critical; BeamDyn's blade file carries it as μ
    // (flap 2.2e-3 s, lag 1.4e-3 s). Read in our section order, the first flap (0.68 Hz) and lag
    // (1.08 Hz) modes of the blade at rest come within 3 % of it; with flap and lag μ swapped
    // the flap mode would have 0.30 %.
    let dir = std::env::temp_dir().join(format!("bladesail-beamdyn-zeta-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let primary = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/beams/nrel5mw/bd_primary_nrel_5mw.inp"
    );
    let modal = |damping: &str| {
        let path = dir.join(format!("modal-{damping}.toml"));
        std::fs::write(
            &path,
            format!("[beamdyn]\nprimary = \"{primary}\"\nelements = 24\ndamping = \"{damping}\"\n[analysis]\nkind = \"modal\"\nmodes = 2\n"),
        )
        .unwrap();
        match bladesail::commands::beam::run(&path, Some(&dir.join("out"))).unwrap() {
            bladesail::commands::beam::BeamReport::Modal(r) => r,
            _ => unreachable!("a modal analysis"),
        }
    };
    let damped = modal("blade-file");
    for (f, zeta) in damped.frequencies_hz.iter().zip(&damped.damping_ratios) {
        assert!(
            (zeta - 0.00477465).abs() < 0.03 * 0.00477465,
            "{f} Hz: ζ = {zeta} against 0.477465 %"
        );
    }
    let undamped = modal("none");
    assert!(
        undamped.damping_ratios.iter().all(|z| z.abs() < 1e-4),
        "{:?}",
        undamped.damping_ratios
    );
    let _ = std::fs::remove_dir_all(&dir);
}
