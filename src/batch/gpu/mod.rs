//! The wgpu/WGSL backend: a headless device with `SHADER_F64`, and kernels
//! built from the WGSL twins in `shaders/`, one file per physics module, function for function
//! with `src/physics`. See `docs/gpu.md`.
//!
//! WGSL has no includes: a kernel's module is composed from its shader files by
//! [`shader::compose`].

#[macro_use]
pub mod layout;
pub mod aero;
pub mod beam;
mod context;
pub mod rotor;
pub mod shader;

pub use context::{
    list_adapters, AdapterChoice, AdapterPreference, AdapterSummary, GpuContext, Precision,
    WORKGROUP_SIZE,
};
#[cfg(feature = "internals")]
pub use context::{LOOP_PROBE_ITERATIONS, REQUIRE_GPU_ENV};

/// Every WGSL module the program compiles, with its label and precision: the sources the
/// pipelines are made from, so that they can be checked without a GPU.
#[cfg(test)]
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
        let layouts = aero::AERO_LAYOUTS
            .iter()
            .chain([
                &beam::NODE_LAYOUT,
                &rotor::ROTOR_LAYOUT,
                &layout::STAGES,
                &rotor::HubTwinIn::LAYOUT,
                &rotor::HubTwinOut::LAYOUT,
                &aero::AeroTwinIn::LAYOUT,
                &aero::AeroTwinOut::LAYOUT,
            ])
            .chain(layout::ROTOR_BLOCKS.iter());
        for layout in layouts {
            for (name, _) in layout.iter() {
                for (file, source) in shader::FILES {
                    assert!(
                        !source.contains(&format!("const {name}:")),
                        "shaders/{file}.wgsl declares {name}, which comes from Rust"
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
            // An abstract literal that met no `real` becomes f32: in an f64 kernel that would
            // be silent precision loss, so no f32 type may appear there.
            if precision == Precision::F64 {
                for (_, ty) in module.types.iter() {
                    let width = match ty.inner {
                        naga::TypeInner::Scalar(s) | naga::TypeInner::Vector { scalar: s, .. } => {
                            (s.kind == naga::ScalarKind::Float).then_some(s.width)
                        }
                        naga::TypeInner::Matrix { scalar, .. } => Some(scalar.width),
                        _ => None,
                    };
                    assert_ne!(width, Some(4), "{label} (f64) has an f32 type: {ty:?}");
                }
            }
        }
    }
}
