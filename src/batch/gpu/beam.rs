//! The beam element on the GPU: the WGSL twins of [`crate::physics::beam`] and the kernel that
//! evaluates them for many independent elements, which the CPU↔GPU twin test drives.

use super::layout::Layout;
use super::{GpuContext, Precision};
use crate::physics::beam::{
    ElementConstants, ElementHistory, ElementLoad, ElementMatrix, NodeValues, StepWeights,
    ANGULAR_VELOCITY, FORCE, GRAVITY, MOMENT, NODE_DOF, ROW_CURVATURE, ROW_FORCE, ROW_GRAVITY,
    ROW_MOMENT, ROW_STRAIN, VELOCITY,
};
use crate::Result;

/// The nodal unknowns' and the element rows' layout of `physics::beam`, as beam.wgsl reads them.
pub const NODE_LAYOUT: Layout = layout![
    NODE_DOF,
    FORCE,
    MOMENT,
    VELOCITY,
    ANGULAR_VELOCITY,
    GRAVITY,
    ROW_FORCE,
    ROW_MOMENT,
    ROW_CURVATURE,
    ROW_STRAIN,
    ROW_GRAVITY,
];

/// One independent element evaluation: everything `element_residual` and `element_jacobian` take
/// (the rate matrix is computed from the constants by `element_rate_matrix` on both sides).
#[derive(Clone, Debug, PartialEq)]
pub struct ElementInput {
    pub constants: ElementConstants,
    pub left: NodeValues,
    pub right: NodeValues,
    pub load: ElementLoad,
    pub load_eval: ElementLoad,
    pub weights: StepWeights,
    pub history: ElementHistory,
}

/// What the kernel returns per element.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementOutput {
    pub residual: NodeValues,
    pub d_left: ElementMatrix,
    pub d_right: ElementMatrix,
}

/// f64 components per lane of the input, in the order `beam_twin.wgsl` reads them.
pub const INPUT_COMPONENTS: usize = 1 + 3 * 36 + 3 + 9 + 2 * NODE_DOF + 2 * 18 + 4 + 4 * NODE_DOF;
/// f64 components per lane of the output: residual, then ∂r/∂left and ∂r/∂right row-major.
pub const OUTPUT_COMPONENTS: usize = NODE_DOF + 2 * NODE_DOF * NODE_DOF;

/// Appends a matrix row-major (nalgebra stores column-major).
fn push_row_major<const R: usize, const C: usize>(
    out: &mut Vec<f64>,
    m: &nalgebra::SMatrix<f64, R, C>,
) {
    for r in 0..R {
        for c in 0..C {
            out.push(m[(r, c)]);
        }
    }
}

fn push_load(out: &mut Vec<f64>, load: &ElementLoad) {
    out.extend(load.force_per_length.iter());
    out.extend(load.moment_per_length.iter());
    out.extend(load.actuation.iter());
    out.extend(load.actuation_rate.iter());
}

/// The components of one lane, in the order of `beam_twin` in `beam_twin.wgsl`.
fn lane_components(x: &ElementInput) -> Vec<f64> {
    let mut out = Vec::with_capacity(INPUT_COMPONENTS);
    let e = &x.constants;
    out.push(e.length_m);
    push_row_major(&mut out, &e.compliance);
    push_row_major(&mut out, &e.inertia);
    push_row_major(&mut out, &e.damping);
    out.extend(e.curvature.iter());
    push_row_major(&mut out, &e.frame_break);
    out.extend(x.left.iter());
    out.extend(x.right.iter());
    push_load(&mut out, &x.load);
    push_load(&mut out, &x.load_eval);
    let w = &x.weights;
    out.extend([w.rate, w.rate_gain, w.spatial, w.state_average]);
    for node in [
        &x.history.rate_offset,
        &x.history.residual_offset,
        &x.history.midpoint_prev,
        &x.history.difference_prev,
    ] {
        out.extend(node.iter());
    }
    debug_assert_eq!(out.len(), INPUT_COMPONENTS);
    out
}

/// Structure of arrays: component `k` of lane `l` at `k * lanes + l`.
fn pack(inputs: &[ElementInput]) -> Vec<f64> {
    let lanes = inputs.len();
    let mut soa = vec![0.0; INPUT_COMPONENTS * lanes];
    for (l, input) in inputs.iter().enumerate() {
        for (k, value) in lane_components(input).into_iter().enumerate() {
            soa[k * lanes + l] = value;
        }
    }
    soa
}

fn unpack(soa: &[f64], lanes: usize) -> Vec<ElementOutput> {
    let at = |k: usize, l: usize| soa[k * lanes + l];
    let matrix =
        |first: usize, l: usize| ElementMatrix::from_fn(|r, c| at(first + NODE_DOF * r + c, l));
    (0..lanes)
        .map(|l| ElementOutput {
            residual: NodeValues::from_fn(|i, _| at(i, l)),
            d_left: matrix(NODE_DOF, l),
            d_right: matrix(NODE_DOF + NODE_DOF * NODE_DOF, l),
        })
        .collect()
}

/// The compiled `beam_twin` pipeline. Build it once: lavapipe compiles it for tens of seconds.
pub struct BeamTwinKernel {
    pipeline: wgpu::ComputePipeline,
}

/// The `beam_twin` module.
pub fn beam_twin_source() -> String {
    super::shader::compose("beam_twin", Precision::F64, &[NODE_LAYOUT])
}

impl BeamTwinKernel {
    pub fn new(ctx: &GpuContext) -> Result<BeamTwinKernel> {
        Ok(BeamTwinKernel {
            pipeline: ctx.compute_pipeline("beam_twin", &beam_twin_source(), "beam_twin")?,
        })
    }

    /// `element_residual` and `element_jacobian` of every input, on the GPU, in dispatches no
    /// larger than the adapter's storage-binding limit.
    pub fn evaluate(
        &self,
        ctx: &GpuContext,
        inputs: &[ElementInput],
    ) -> Result<Vec<ElementOutput>> {
        let chunk = ctx.max_lanes(INPUT_COMPONENTS.max(OUTPUT_COMPONENTS));
        let mut outputs = Vec::with_capacity(inputs.len());
        for part in inputs.chunks(chunk) {
            let lanes = part.len();
            let params = ctx.upload_params("beam_twin params", [lanes as u32, 0, 0, 0]);
            let input = ctx.upload_f64("beam_twin inputs", &pack(part));
            let output = ctx.output_f64("beam_twin outputs", OUTPUT_COMPONENTS * lanes);
            ctx.dispatch(&self.pipeline, &[&params, &input, &output], lanes)?;
            outputs.extend(unpack(&ctx.read_f64(&output)?, lanes));
        }
        Ok(outputs)
    }
}
