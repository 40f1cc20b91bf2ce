//! The wgpu/WGSL backend: a headless device with `SHADER_F64`, and kernels
//! built from the WGSL twins in `shaders/`, one file per physics module, function for function
//! with `src/physics`. See `docs/gpu.md`.
//!
//! WGSL has no includes: a kernel's source is its shader files concatenated in dependency order
//! ([`shader_source`]), `linalg.wgsl` first.

/// Layout constants that the packing code writes by and the shaders read by, as
/// `(name, value)` pairs: each is a Rust `const` and reaches WGSL only through
/// [`wgsl_constants`], so no offset is typed twice.
pub type Layout = &'static [(&'static str, usize)];

/// The [`Layout`] of the named `usize` constants in scope.
macro_rules! layout {
    ($($name:ident),* $(,)?) => {
        &[$((stringify!($name), $name)),*]
    };
}

pub mod aero;
pub mod beam;
mod context;
pub mod rotor;

pub use context::{
    list_adapters, to_f32, AdapterPreference, AdapterSummary, GpuContext, Precision,
    LOOP_PROBE_ITERATIONS, REQUIRE_GPU_ENV, WORKGROUP_SIZE,
};

/// `shaders/linalg.wgsl`: twins of `physics::linalg`, needed by every physics shader.
pub const LINALG_WGSL: &str = include_str!("../../../shaders/linalg.wgsl");

/// One WGSL module from shader files given in dependency order.
pub fn shader_source(parts: &[&str]) -> String {
    parts.join("\n")
}

/// The WGSL declarations (`const NAME: u32 = Nu;`) of every constant of `layouts`; a kernel's
/// source starts with them (module-scope WGSL constants may be used before they are declared).
pub fn wgsl_constants(layouts: &[Layout]) -> String {
    layouts
        .iter()
        .flat_map(|l| l.iter())
        .map(|(name, value)| format!("const {name}: u32 = {value}u;\n"))
        .collect()
}

/// Every WGSL module the program compiles, with its label and precision: the sources the
/// pipelines are made from, so that they can be checked without a GPU.
pub fn compiled_modules() -> Vec<(&'static str, Precision, String)> {
    vec![
        (
            "rotor",
            Precision::F64,
            rotor::rotor_source_in(Precision::F64),
        ),
        (
            "rotor",
            Precision::F32,
            rotor::rotor_source_in(Precision::F32),
        ),
        ("rotor_twin", Precision::F64, rotor::rotor_twin_source()),
        ("aero_twin", Precision::F64, aero::aero_twin_source()),
        ("beam_twin", Precision::F64, beam::beam_twin_source()),
        (
            "loop_probe",
            Precision::F64,
            context::loop_probe_source(Precision::F64),
        ),
        (
            "loop_probe",
            Precision::F32,
            context::loop_probe_source(Precision::F32),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shader files use the shared layout constants but never declare them.
    #[test]
    fn no_shader_file_declares_a_shared_layout_constant() {
        let files = [
            LINALG_WGSL,
            aero::MATH_WGSL,
            aero::AERO_WGSL,
            aero::AIRWAKE_WGSL,
            aero::AERO_TWIN_WGSL,
            beam::BEAM_WGSL,
            beam::BEAM_TWIN_WGSL,
            rotor::ARTICULATION_WGSL,
            rotor::STOPS_WGSL,
            rotor::BLOCK_TRIDIAGONAL_WGSL,
            rotor::ROTOR_WGSL,
            rotor::ROTOR_TWIN_WGSL,
        ];
        for layout in aero::AERO_LAYOUTS
            .iter()
            .chain([&beam::NODE_LAYOUT, &rotor::ROTOR_LAYOUT])
        {
            for (name, _) in layout.iter() {
                for file in files {
                    assert!(
                        !file.contains(&format!("const {name}:")),
                        "a shader declares {name}, which comes from Rust"
                    );
                }
            }
        }
    }

    /// naga (wgpu's own shader compiler) parses and validates every module on the CPU, so a
    /// broken shader fails here and not only on an adapter.
    #[test]
    fn every_compiled_module_parses_and_validates() {
        for (label, precision, source) in compiled_modules() {
            let module = naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| {
                panic!(
                    "{label} ({}): {}",
                    precision.name(),
                    e.emit_to_string(&source)
                )
            });
            let capabilities = match precision {
                Precision::F64 => naga::valid::Capabilities::FLOAT64,
                Precision::F32 => naga::valid::Capabilities::empty(),
            };
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
                .validate(&module)
                .unwrap_or_else(|e| {
                    panic!(
                        "{label} ({}): {}",
                        precision.name(),
                        e.emit_to_string(&source)
                    )
                });
        }
    }
}
