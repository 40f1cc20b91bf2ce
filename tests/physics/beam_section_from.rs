//! A beam whose section comes from the cross-section analysis (`section = { from = ... }`):
//! the computed constants are used without copying numbers by hand.

use std::process::Command;

#[test]
fn an_actuated_iatr_section_twists_the_beam_as_its_constants_predict() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = std::env::temp_dir().join(format!("bladesail-section-from-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("iatr-twist.toml");
    std::fs::write(
        &file,
        format!("[[segment]]\nlength_m = 1.12301\nelements = 11\n[segment.section]\nfrom = \"{root}/sweeps/sections/iatr_afc.toml\"\n[analysis]\nkind = \"static\"\n"),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_bladesail"))
        .args(["beam", file.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let twist = v["tip_twist_rad"].as_f64().unwrap();

    // The linear prediction from the same constants: κ = S⁻¹·F_a (F = S·ε − F_a, free beam).
    let p = bladesail::analyze_section_file(std::path::Path::new(&format!(
        "{root}/sweeps/sections/iatr_afc.toml"
    )))
    .unwrap();
    let k = nalgebra::Matrix4::from_fn(|r, c| p.stiffness_4x4[r][c]);
    let kappa = k.try_inverse().unwrap() * nalgebra::Vector4::from(p.actuation);
    let expected = kappa[1] * 1.12301;
    assert!(
        expected.abs() > 1e-4,
        "the actuation twists the section ({expected} rad)"
    );
    assert!(
        (twist - expected).abs() <= 0.01 * expected.abs(),
        "tip twist {twist} rad vs {expected} rad"
    );
}
