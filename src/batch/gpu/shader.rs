//! Shader composition. WGSL has no imports, so a kernel's module is assembled here from the
//! files of `shaders/`: a file names what it uses with `// #import NAME` lines, and
//! [`compose`] puts every file a kernel reaches once, each after the files it imports (WGSL
//! allows module-scope declarations in any order; the order only keeps the source readable).
//!
//! Precision is one alias: every shader computes in `real`, and the module starts with
//! `alias real = f64;` or `f32`, with the constants whose value depends on it ([`Precision`]'s
//! `REAL_MAX` and `BIG`). Literals are WGSL's abstract floats, which take the type they meet.
//! The one file that differs by precision is `math`: f64 kernels get `math.wgsl` (elementary
//! functions from + − × ÷, since lavapipe's f64 built-ins are wrong), f32 kernels
//! `math_f32.wgsl` (the built-ins).

use super::layout::{wgsl_constants, Layout};
use super::Precision;

/// Every shader file by the name imports use.
pub const FILES: [(&str, &str); 17] = [
    ("linalg", include_str!("../../../shaders/linalg.wgsl")),
    ("math", include_str!("../../../shaders/math.wgsl")),
    ("math_f32", include_str!("../../../shaders/math_f32.wgsl")),
    ("aero", include_str!("../../../shaders/aero.wgsl")),
    ("airwake", include_str!("../../../shaders/airwake.wgsl")),
    ("beam", include_str!("../../../shaders/beam.wgsl")),
    (
        "articulation",
        include_str!("../../../shaders/articulation.wgsl"),
    ),
    ("stops", include_str!("../../../shaders/stops.wgsl")),
    (
        "block_tridiagonal",
        include_str!("../../../shaders/block_tridiagonal.wgsl"),
    ),
    (
        "rotor_system",
        include_str!("../../../shaders/rotor_system.wgsl"),
    ),
    ("newton", include_str!("../../../shaders/newton.wgsl")),
    ("recovery", include_str!("../../../shaders/recovery.wgsl")),
    ("rotor", include_str!("../../../shaders/rotor.wgsl")),
    (
        "rotor_twin",
        include_str!("../../../shaders/rotor_twin.wgsl"),
    ),
    ("aero_twin", include_str!("../../../shaders/aero_twin.wgsl")),
    ("beam_twin", include_str!("../../../shaders/beam_twin.wgsl")),
    (
        "loop_probe",
        include_str!("../../../shaders/loop_probe.wgsl"),
    ),
];

/// The Rust↔WGSL name map of the twins: `(shader file, WGSL function, Rust file under src/, Rust
/// function)`, a method as `Type::name`. Helpers a shader needs for want of Rust's types (buffer
/// access, array parts, packing) are not twins and are not listed.
#[cfg(test)]
pub const TWINS: [(&str, &str, &str, &str); 73] = [
    ("linalg", "skew", "physics/linalg.rs", "skew"),
    ("linalg", "blocks", "physics/linalg.rs", "blocks"),
    ("beam", "part", "physics/beam.rs", "part"),
    ("beam", "rotate_node", "physics/beam.rs", "rotate_node"),
    (
        "beam",
        "section_strains",
        "physics/beam.rs",
        "section_strains",
    ),
    (
        "beam",
        "element_rate_matrix",
        "physics/beam.rs",
        "element_rate_matrix",
    ),
    ("beam", "element_z", "physics/beam.rs", "element_z"),
    (
        "beam",
        "element_z_jacobian",
        "physics/beam.rs",
        "element_z_jacobian",
    ),
    (
        "beam",
        "spatial_difference",
        "physics/beam.rs",
        "spatial_difference",
    ),
    (
        "beam",
        "element_spatial_residual",
        "physics/beam.rs",
        "element_spatial_residual",
    ),
    (
        "beam",
        "element_midpoint",
        "physics/beam.rs",
        "element_midpoint",
    ),
    (
        "beam",
        "element_residual",
        "physics/beam.rs",
        "element_residual",
    ),
    (
        "beam",
        "element_jacobian",
        "physics/beam.rs",
        "element_jacobian",
    ),
    (
        "articulation",
        "link_kinematics",
        "physics/articulation.rs",
        "LinkKinematics::new",
    ),
    (
        "articulation",
        "about_e3",
        "physics/articulation.rs",
        "about_e3",
    ),
    (
        "articulation",
        "flap_rotation",
        "physics/articulation.rs",
        "flap_rotation",
    ),
    (
        "articulation",
        "root_in_ship",
        "physics/articulation.rs",
        "root_in_ship",
    ),
    (
        "articulation",
        "root_gravity",
        "physics/articulation.rs",
        "root_gravity",
    ),
    (
        "articulation",
        "root_position_in_ship",
        "physics/articulation.rs",
        "root_position_in_ship",
    ),
    (
        "articulation",
        "link_state",
        "physics/articulation.rs",
        "link_state",
    ),
    (
        "articulation",
        "hinge_generalized_forces",
        "physics/articulation.rs",
        "hinge_generalized_forces",
    ),
    (
        "articulation",
        "flap_hinge_reaction",
        "physics/articulation.rs",
        "flap_hinge_reaction",
    ),
    ("stops", "stop_contact", "physics/stops.rs", "stop_contact"),
    (
        "aero",
        "mach_constants",
        "physics/aero/airfoil.rs",
        "mach_constants",
    ),
    (
        "aero",
        "wrapped_deg",
        "physics/aero/airfoil.rs",
        "wrapped_deg",
    ),
    (
        "aero",
        "excess_pow",
        "physics/aero/airfoil.rs",
        "excess_pow",
    ),
    (
        "aero",
        "flat_plate_lift",
        "physics/aero/airfoil.rs",
        "flat_plate_lift",
    ),
    (
        "aero",
        "reverse_lift",
        "physics/aero/airfoil.rs",
        "reverse_lift",
    ),
    ("aero", "lift_0012", "physics/aero/airfoil.rs", "lift_0012"),
    (
        "aero",
        "lift_64a010",
        "physics/aero/airfoil.rs",
        "lift_64a010",
    ),
    (
        "aero",
        "drag_prouty",
        "physics/aero/airfoil.rs",
        "drag_prouty",
    ),
    (
        "aero",
        "moment_forward_stall",
        "physics/aero/airfoil.rs",
        "moment_forward_stall",
    ),
    (
        "aero",
        "moment_aft_stall",
        "physics/aero/airfoil.rs",
        "moment_aft_stall",
    ),
    (
        "aero",
        "moment_reverse",
        "physics/aero/airfoil.rs",
        "moment_reverse",
    ),
    (
        "aero",
        "moment_prouty",
        "physics/aero/airfoil.rs",
        "moment_prouty",
    ),
    (
        "aero",
        "attached_slope_per_rad",
        "physics/aero/airfoil.rs",
        "attached_slope_per_rad",
    ),
    (
        "aero",
        "reverse_slope_per_rad",
        "physics/aero/airfoil.rs",
        "reverse_slope_per_rad",
    ),
    (
        "aero",
        "stall_angle_rad",
        "physics/aero/airfoil.rs",
        "stall_angle_rad",
    ),
    (
        "aero",
        "airfoil_coefficients_at",
        "physics/aero/airfoil.rs",
        "Airfoil::coefficients_at",
    ),
    (
        "aero",
        "airfoil_coefficients",
        "physics/aero/airfoil.rs",
        "Airfoil::coefficients",
    ),
    ("aero", "bracket", "physics/aero/table.rs", "bracket"),
    (
        "aero",
        "table_coefficients",
        "physics/aero/table.rs",
        "AirfoilTable::coefficients",
    ),
    (
        "aero",
        "deficiency",
        "physics/aero/unsteady.rs",
        "deficiency",
    ),
    (
        "aero",
        "effective_angle",
        "physics/aero/unsteady.rs",
        "effective_angle",
    ),
    (
        "aero",
        "apparent_mass",
        "physics/aero/unsteady.rs",
        "apparent_mass",
    ),
    (
        "aero",
        "separation_point",
        "physics/aero/dynamic_stall.rs",
        "separation_point",
    ),
    ("aero", "lag", "physics/aero/dynamic_stall.rs", "lag"),
    (
        "aero",
        "wrap_pi",
        "physics/aero/dynamic_stall.rs",
        "wrap_pi",
    ),
    ("aero", "lb_step", "physics/aero/dynamic_stall.rs", "step"),
    (
        "aero",
        "effective_flow_coefficients",
        "physics/aero/mod.rs",
        "effective_flow_coefficients",
    ),
    (
        "aero",
        "section_loads",
        "physics/aero/mod.rs",
        "section_loads",
    ),
    (
        "airwake",
        "airwake_velocity",
        "physics/airwake.rs",
        "Airwake::velocity",
    ),
    (
        "airwake",
        "airwake_onset_factor",
        "physics/airwake.rs",
        "Airwake::onset_factor",
    ),
    (
        "airwake",
        "turbulence_at",
        "physics/turbulence.rs",
        "Turbulence::at",
    ),
    (
        "airwake",
        "turbulence_frozen",
        "physics/turbulence.rs",
        "Turbulence::frozen",
    ),
    (
        "block_tridiagonal",
        "lu_factor",
        "solver/block_tridiagonal.rs",
        "lu_factor",
    ),
    (
        "block_tridiagonal",
        "lu_solve",
        "solver/block_tridiagonal.rs",
        "lu_solve",
    ),
    (
        "block_tridiagonal",
        "block_factor",
        "solver/block_tridiagonal.rs",
        "BlockTridiagonal::factor",
    ),
    (
        "block_tridiagonal",
        "block_solve_factored",
        "solver/block_tridiagonal.rs",
        "BlockTridiagonal::solve_factored",
    ),
    (
        "rotor_system",
        "hinge_state",
        "solver/rotor_system.rs",
        "hinge_state",
    ),
    (
        "rotor_system",
        "evaluate_hub",
        "solver/rotor_system.rs",
        "evaluate_hub",
    ),
    (
        "rotor_system",
        "hub_residual",
        "solver/rotor_system.rs",
        "hub_residual",
    ),
    (
        "rotor_system",
        "hub_rows",
        "solver/rotor_system.rs",
        "hub_rows",
    ),
    (
        "rotor",
        "element_loads",
        "solver/rotor_solver.rs",
        "BladeLane::element_loads",
    ),
    (
        "recovery",
        "recover_shape",
        "solver/recovery.rs",
        "recover_shape",
    ),
    ("recovery", "cayley", "physics/linalg.rs", "cayley"),
    (
        "rotor_system",
        "assemble",
        "solver/rotor_system.rs",
        "RotorSystem::assemble",
    ),
    ("newton", "newton_start", "solver/newton.rs", "solve_in"),
    ("newton", "newton_pass", "solver/newton.rs", "iterate"),
    ("newton", "newton_end", "solver/newton.rs", "solve_in"),
    (
        "rotor",
        "load_level",
        "solver/rotor_solver.rs",
        "BladeLane::hub_history",
    ),
    (
        "rotor",
        "start_step",
        "solver/rotor_solver.rs",
        "RotorTransient::try_step",
    ),
    ("rotor", "end_step", "solver/rotor_solver.rs", "converged"),
];

/// The file an import of `name` resolves to in `precision`.
fn file(name: &str, precision: Precision) -> Option<&'static str> {
    let name = match (name, precision) {
        ("math", Precision::F32) => "math_f32",
        _ => name,
    };
    FILES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// The names `source` imports, in order.
pub fn imports(source: &str) -> impl Iterator<Item = &str> {
    source
        .lines()
        .filter_map(|l| l.trim().strip_prefix("// #import "))
        .map(str::trim)
}

/// The first lines of every module: the precision's alias and constants.
fn precision_header(precision: Precision) -> String {
    format!(
        "alias real = {};\n\
         // The largest finite value.\n\
         const REAL_MAX: real = {:e};\n\
         // Stands for +∞ (WGSL has no infinity literal); the host reads values ≥ BIG back as ∞.\n\
         const BIG: real = {:e};\n",
        precision.name(),
        precision.max_value(),
        precision.big()
    )
}

/// The module of the kernel file `root` in `precision`, with the constants of `layouts` in
/// front. Panics on an import that names no file or a cycle: the files are part of the program,
/// and a unit test composes every kernel.
pub fn compose(root: &str, precision: Precision, layouts: &[Layout]) -> String {
    let mut order = Vec::new();
    visit(root, precision, &mut order, &mut Vec::new());
    let mut out = precision_header(precision);
    out.push_str(&wgsl_constants(layouts));
    for name in order {
        out.push('\n');
        out.push_str(file(name, precision).expect("visited files exist"));
    }
    out
}

fn visit<'a>(
    name: &'a str,
    precision: Precision,
    order: &mut Vec<&'a str>,
    path: &mut Vec<&'a str>,
) {
    if order.contains(&name) {
        return;
    }
    assert!(
        !path.contains(&name),
        "shaders/{name}.wgsl imports itself through {path:?}"
    );
    let source = file(name, precision)
        .unwrap_or_else(|| panic!("no shader file for the import {name} (in {path:?})"));
    path.push(name);
    for import in imports(source) {
        visit(import, precision, order, path);
    }
    path.pop();
    order.push(name);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_comes_once_and_after_what_it_imports() {
        let module = compose("rotor_twin", Precision::F64, &[]);
        let at = |needle: &str| {
            let found: Vec<_> = module.match_indices(needle).collect();
            assert_eq!(found.len(), 1, "{needle} appears {} times", found.len());
            found[0].0
        };
        let linalg = at("fn vec6_head(");
        let beam = at("fn element_residual(");
        let rotor = at("fn rotor_step(");
        assert!(linalg < beam && beam < rotor && rotor < at("fn rotor_twin("));
    }

    #[test]
    fn each_precision_gets_its_alias_and_math() {
        let f64_module = compose("aero_twin", Precision::F64, &[]);
        let f32_module = compose("aero_twin", Precision::F32, &[]);
        assert!(f64_module.starts_with("alias real = f64;"));
        assert!(f32_module.starts_with("alias real = f32;"));
        // math.wgsl's Cody–Waite reduction in f64, the built-in in f32.
        assert!(f64_module.contains("0.63661977236758134308"));
        assert!(f32_module.contains("vec2<real>(sin(x), cos(x))"));
        assert!(!f32_module.contains("0.63661977236758134308"));
    }

    #[test]
    fn no_shader_spells_a_precision() {
        for (name, source) in FILES {
            for (i, line) in source.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for word in ["f64", "f32", "lf"] {
                    let spelled = code
                        .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
                        .any(|token| {
                            token == word
                                || token.ends_with(word)
                                    && token.starts_with(|c: char| c.is_ascii_digit())
                        });
                    assert!(
                        !spelled,
                        "shaders/{name}.wgsl:{}: `{word}` in {line:?}",
                        i + 1
                    );
                }
            }
        }
    }

    /// Every entry of the name map names a WGSL function that exists and a Rust function (or
    /// method of that type) that exists in the named file.
    #[test]
    fn the_twin_map_names_functions_that_exist() {
        let rust_files: [(&str, &str); 12] = [
            ("physics/linalg.rs", include_str!("../../physics/linalg.rs")),
            ("physics/beam.rs", include_str!("../../physics/beam.rs")),
            (
                "physics/articulation.rs",
                include_str!("../../physics/articulation.rs"),
            ),
            ("physics/stops.rs", include_str!("../../physics/stops.rs")),
            (
                "physics/aero/airfoil.rs",
                include_str!("../../physics/aero/airfoil.rs"),
            ),
            (
                "physics/aero/table.rs",
                include_str!("../../physics/aero/table.rs"),
            ),
            (
                "physics/aero/unsteady.rs",
                include_str!("../../physics/aero/unsteady.rs"),
            ),
            (
                "physics/aero/dynamic_stall.rs",
                include_str!("../../physics/aero/dynamic_stall.rs"),
            ),
            (
                "physics/aero/mod.rs",
                include_str!("../../physics/aero/mod.rs"),
            ),
            (
                "physics/airwake.rs",
                include_str!("../../physics/airwake.rs"),
            ),
            (
                "physics/turbulence.rs",
                include_str!("../../physics/turbulence.rs"),
            ),
            (
                "solver/block_tridiagonal.rs",
                include_str!("../../solver/block_tridiagonal.rs"),
            ),
        ];
        let solver_files: [(&str, &str); 4] = [
            ("solver/newton.rs", include_str!("../../solver/newton.rs")),
            (
                "solver/rotor_system.rs",
                include_str!("../../solver/rotor_system.rs"),
            ),
            (
                "solver/rotor_solver.rs",
                include_str!("../../solver/rotor_solver.rs"),
            ),
            (
                "solver/recovery.rs",
                include_str!("../../solver/recovery.rs"),
            ),
        ];
        let defines = |source: &str, name: &str| {
            source.lines().any(|l| {
                let l = l.trim_start();
                let l = l
                    .strip_prefix("pub ")
                    .or_else(|| l.strip_prefix("pub(crate) "))
                    .unwrap_or(l);
                l.strip_prefix("fn ").is_some_and(|rest| {
                    rest.strip_prefix(name)
                        .is_some_and(|after| after.starts_with(['(', '<']))
                })
            })
        };
        for (shader, wgsl, rust_file, rust) in TWINS {
            let wgsl_source = FILES.iter().find(|(n, _)| *n == shader).map(|(_, s)| *s);
            let wgsl_source = wgsl_source.unwrap_or_else(|| panic!("no shader file {shader}"));
            assert!(
                defines(wgsl_source, wgsl),
                "shaders/{shader}.wgsl has no fn {wgsl}"
            );
            let rust_source = rust_files
                .iter()
                .chain(&solver_files)
                .find(|(n, _)| *n == rust_file)
                .map(|(_, s)| *s)
                .unwrap_or_else(|| panic!("{rust_file} is not read by this test"));
            let (owner, name) = rust
                .split_once("::")
                .map_or((None, rust), |(t, n)| (Some(t), n));
            assert!(
                defines(rust_source, name),
                "src/{rust_file} has no fn {name} ({wgsl})"
            );
            if let Some(owner) = owner {
                let implemented = rust_source.lines().any(|l| {
                    l.starts_with("impl")
                        && l.split(|c: char| !c.is_alphanumeric() && c != '_')
                            .any(|w| w == owner)
                });
                assert!(implemented, "src/{rust_file} has no impl {owner} ({wgsl})");
            }
        }
    }
}
