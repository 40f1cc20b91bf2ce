//! The rotor kernel's buffer layouts, each written once: a `#[repr(C)]` [`Pod`] struct of `f64`
//! per block, which the host fills field by field and casts to the buffer's values, and whose
//! field offsets reach `shaders/rotor.wgsl` as named constants ([`gpu_block!`]'s `LAYOUT`, put
//! in front of the kernel by [`wgsl_constants`]). A shader file never declares one of these
//! names (the test in `gpu/mod.rs` checks it), so a field that moves moves on both sides.
//!
//! Per-lane blocks are structure of arrays in the buffers (component c of lane l at
//! `c·lanes + l`); blocks repeated per element or node are laid out one after the other inside
//! a lane's components, at the stride their struct's size gives.
//!
//! [`Pod`]: bytemuck::Pod

use crate::physics::aero::AeroState;
use crate::physics::beam::NODE_DOF;

/// Layout constants that the packing code writes by and the shaders read by, as
/// `(name, value)` pairs.
pub type Layout = &'static [(&'static str, usize)];

/// The [`Layout`] of the named `usize` constants in scope.
macro_rules! layout {
    ($($name:ident),* $(,)?) => {
        &[$((stringify!($name), $name)),*]
    };
}

/// A block of `f64` fields shared by the host and a kernel: the struct, its component count
/// (`COMPONENTS`) and its `LAYOUT` for WGSL: the count under the block's name, and per field
/// its offset under the field's name and its length under that name with `_LEN`.
macro_rules! gpu_block {
    (
        $(#[$meta:meta])*
        pub struct $name:ident => $components:ident {
            $($(#[$field_meta:meta])* $field:ident: $ty:ty => $constant:ident,)*
        }
    ) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
        }

        // Every block gets the same accessors; each uses those its host side needs.
        #[cfg_attr(not(feature = "internals"), allow(dead_code))]
        impl $name {
            /// `f64` components of the block.
            pub const COMPONENTS: usize = ::core::mem::size_of::<$name>() / 8;
            /// The block's size and field offsets (in `f64`s) as WGSL reads them.
            pub const LAYOUT: Layout = &[
                (stringify!($components), ::core::mem::size_of::<$name>() / 8),
                $(
                    (stringify!($constant), ::core::mem::offset_of!($name, $field) / 8),
                    (concat!(stringify!($constant), "_LEN"), ::core::mem::size_of::<$ty>() / 8),
                )*
            ];

            /// The block's values in field order.
            pub fn values(&self) -> &[f64] {
                bytemuck::cast_slice(::core::slice::from_ref(self))
            }

            /// The block whose component `c` (in field order) is `component(c)`: how a lane's
            /// block is read out of a structure-of-arrays buffer, with nothing allocated.
            pub fn from_components(component: impl FnMut(usize) -> f64) -> $name {
                let values: [f64; ::core::mem::size_of::<$name>() / 8] =
                    ::core::array::from_fn(component);
                bytemuck::cast(values)
            }

            /// The block from its values in field order (`None` unless there are exactly
            /// [`Self::COMPONENTS`]).
            pub fn from_values(values: &[f64]) -> Option<$name> {
                bytemuck::try_pod_read_unaligned(bytemuck::cast_slice(values)).ok()
            }
        }
    };
}

/// A row-major 3×3 matrix.
pub type RowMajor3 = [f64; 9];

/// `m` row-major (`N` = its entry count; nalgebra stores column-major).
pub fn row_major<const R: usize, const C: usize, const N: usize>(
    m: &nalgebra::SMatrix<f64, R, C>,
) -> [f64; N] {
    debug_assert_eq!(N, R * C);
    std::array::from_fn(|i| m[(i / C, i % C)])
}

/// A 0/1 flag as the kernels read it.
pub fn flag(b: bool) -> f64 {
    f64::from(u8::from(b))
}

// The model buffer, shared by all lanes of a batch: the hub, then the elements root to tip.

gpu_block! {
    /// The articulated hub and the blade's end frames (`RotorModel::hub`, `ActiveBlade`).
    pub struct ModelHub => MODEL_ELEMENTS {
        /// `HubGeometry` in field order: flap hinge offset, flap and lag link lengths (m),
        /// pitch (rad).
        geometry: [f64; 4] => MODEL_HUB_GEOMETRY,
        /// `RigidLink` in field order: mass (kg), length, radius (m).
        flap_link: [f64; 3] => MODEL_FLAP_LINK,
        lag_link: [f64; 3] => MODEL_LAG_LINK,
        /// Flap and lag hinge dampers (N·m·s).
        dampers_nms: [f64; 2] => MODEL_DAMPERS,
        /// Flap and lag hinges free (0/1), stops present (0/1).
        hinges_free: [f64; 2] => MODEL_HINGES_FREE,
        has_stops: f64 => MODEL_HAS_STOPS,
        /// `StopLaw` in field order: stiffness (N/m), damping (N·s/m), contact arm (m), no pull
        /// (0/1).
        stop_law: [f64; 4] => MODEL_STOP_LAW,
        /// Lower and upper stop angles (rad).
        flap_stops_rad: [f64; 2] => MODEL_FLAP_STOPS,
        lag_stops_rad: [f64; 2] => MODEL_LAG_STOPS,
        root_section_frame: RowMajor3 => MODEL_ROOT_SECTION,
        /// The undeformed tip frame and position.
        tip_frame: RowMajor3 => MODEL_TIP_FRAME,
        tip_position_m: [f64; 3] => MODEL_TIP_POSITION,
    }
}

gpu_block! {
    /// One element's constants (`ElementConstants`, the rate matrix, `RotorModel::actuation_per_volt`).
    pub struct ModelElement => ELEMENT_STRIDE {
        length_m: f64 => ELEMENT_LENGTH,
        /// Row-major 6×6 matrices.
        compliance: [f64; 36] => ELEMENT_COMPLIANCE,
        inertia: [f64; 36] => ELEMENT_INERTIA,
        damping: [f64; 36] => ELEMENT_DAMPING,
        curvature: [f64; 3] => ELEMENT_CURVATURE,
        frame_break: RowMajor3 => ELEMENT_FRAME_BREAK,
        /// Row-major.
        rate_matrix: [f64; NODE_DOF * NODE_DOF] => ELEMENT_RATE_MATRIX,
        actuation_per_volt: [f64; 6] => ELEMENT_ACTUATION,
        /// The reference line's step from the element's left node to its right.
        step_m: [f64; 3] => ELEMENT_STEP,
    }
}

gpu_block! {
    /// One lane's constants: Newton's scales (hub block, then beam blocks) and options, the
    /// scheme, the recovery rule, where its aerodynamic blocks lie in `aero_data`.
    pub struct LaneConstants => LANE_COMPONENTS {
        unknown_scale: [f64; 2 * NODE_DOF] => LANE_UNKNOWN,
        /// 1/equation scale: the Jacobian's row scaling and the residual norm's weights.
        row_scale: [f64; 2 * NODE_DOF] => LANE_ROWS,
        /// Root force and moment scales.
        root_load_scale: [f64; 2] => LANE_ROOT_LOAD_SCALE,
        tolerance: f64 => LANE_TOLERANCE,
        residual_tolerance: f64 => LANE_RESIDUAL_TOLERANCE,
        max_iterations: f64 => LANE_MAX_ITERATIONS,
        reuse_jacobian: f64 => LANE_REUSE_JACOBIAN,
        alpha_m: f64 => LANE_ALPHA_M,
        alpha_f: f64 => LANE_ALPHA_F,
        gamma: f64 => LANE_GAMMA,
        state_averaged: f64 => LANE_STATE_AVERAGED,
        end_node_rule: f64 => LANE_END_NODE_RULE,
        /// 1 with aerodynamics; then the offsets of the lane's blocks in `aero_data`.
        aero: f64 => LANE_AERO,
        aero_config: f64 => LANE_AERO_CONFIG,
        aero_airfoil: f64 => LANE_AERO_AIRFOIL,
        aero_geometry: f64 => LANE_AERO_GEOMETRY,
        aero_airwake: f64 => LANE_AERO_AIRWAKE,
        /// N loaded flags.
        aero_loaded: f64 => LANE_AERO_LOADED,
        /// The N + 1 undeformed node positions.
        aero_nodes: f64 => LANE_AERO_NODES,
    }
}

gpu_block! {
    /// One step request: its Δt and time, the prescribed inputs there (`HubInputs`, the
    /// voltage), the scheme's weights, and the ship at the previous level's time (the
    /// aerodynamics are explicit from it).
    pub struct StepRequest => REQUEST_COMPONENTS {
        /// 1 for a request, 0 past the lane's last.
        active: f64 => REQUEST_ACTIVE,
        dt_s: f64 => REQUEST_DT,
        /// 1 for the retry of a failed modified-Newton solve by full Newton (newton.rs
        /// `solve_in`), else 0.
        full_newton: f64 => REQUEST_FULL_NEWTON,
        time_s: f64 => REQUEST_TIME,
        orientation: RowMajor3 => REQUEST_ORIENTATION,
        ship_rate_rad_s: [f64; 3] => REQUEST_SHIP_RATE,
        hub_velocity_m_s: [f64; 3] => REQUEST_HUB_VELOCITY,
        gravity_m_s2: [f64; 3] => REQUEST_GRAVITY,
        omega_rad_s: f64 => REQUEST_OMEGA,
        omega_dot_rad_s2: f64 => REQUEST_OMEGA_DOT,
        psi_rad: f64 => REQUEST_PSI,
        stops_engaged: f64 => REQUEST_STOPS_ENGAGED,
        /// V and dV/dt.
        voltage: [f64; 2] => REQUEST_VOLTAGE,
        /// `StepWeights` in field order.
        weights: [f64; 4] => REQUEST_WEIGHTS,
        prev_time_s: f64 => REQUEST_PREV_TIME,
        prev_rotation_si: RowMajor3 => REQUEST_PREV_ROTATION_SI,
        prev_attitude_rad: [f64; 3] => REQUEST_PREV_ATTITUDE,
        /// The air's share of the ship's translation (`Airwake::carried_velocity`), in S.
        prev_carried_m_s: [f64; 3] => REQUEST_PREV_CARRIED,
    }
}

gpu_block! {
    /// What a request gives back: Newton's outcome, the sample quantities of a converged step
    /// (`BladeSample` less what the host adds), and the loop-budget sentinel.
    pub struct StepOutput => OUTPUT_COMPONENTS {
        iterations: f64 => OUTPUT_ITERATIONS,
        /// ≥ the kernel's `BIG` for +∞.
        residual: f64 => OUTPUT_RESIDUAL,
        increment: f64 => OUTPUT_INCREMENT,
        converged: f64 => OUTPUT_CONVERGED,
        /// Tip z in ship axes (m): total and the elastic part.
        tip_total_m: f64 => OUTPUT_TIP_TOTAL,
        tip_elastic_m: f64 => OUTPUT_TIP_ELASTIC,
        flap_angle_rad: f64 => OUTPUT_FLAP_ANGLE,
        lag_angle_rad: f64 => OUTPUT_LAG_ANGLE,
        flap_link_force_n: f64 => OUTPUT_FLAP_LINK_FORCE,
        root_force_n: [f64; 3] => OUTPUT_ROOT_FORCE,
        root_moment_nm: [f64; 3] => OUTPUT_ROOT_MOMENT,
        /// The tip twist as (sin, cos): the host takes the `atan2`.
        tip_twist_sin_cos: [f64; 2] => OUTPUT_TIP_TWIST,
        stop_penetration_m: f64 => OUTPUT_STOP_PENETRATION,
        /// The passes of the loop-budget sentinel that ran.
        sentinel: f64 => OUTPUT_SENTINEL,
        /// 1 when the step's Newton solve started from the factors the step before left: a
        /// failure is then retried at the same Δt from a fresh Jacobian (newton.rs `solve_in`).
        from_kept_factors: f64 => OUTPUT_FROM_KEPT_FACTORS,
    }
}

gpu_block! {
    /// Where a lane stands in its batch, after the requests' outputs: all zero is the start of
    /// the batch's first request.
    pub struct LaneControl => CONTROL_COMPONENTS {
        /// One of [`STAGES`].
        stage: f64 => CONTROL_STAGE,
        request: f64 => CONTROL_REQUEST,
        /// newton.wgsl's `NewtonProgress`, its fields in order.
        progress: [f64; 10] => CONTROL_PROGRESS,
    }
}

/// A request's stages: its start, one Newton pass per assembly, its end; idle: nothing left in
/// this batch (the requests are done, or one failed).
pub const STAGE_START: usize = 0;
pub const STAGE_NEWTON: usize = 1;
pub const STAGE_END: usize = 2;
pub const STAGE_IDLE: usize = 3;
pub const STAGES: Layout = layout![STAGE_START, STAGE_NEWTON, STAGE_END, STAGE_IDLE];

// The state buffer, per lane: the regions of `StateRegions`, with these blocks in them.

gpu_block! {
    /// One element at the converged level (`ElementState`).
    pub struct StateElement => STATE_ELEMENT_STRIDE {
        midpoint: [f64; NODE_DOF] => STATE_MIDPOINT,
        difference: [f64; NODE_DOF] => STATE_DIFFERENCE,
        rate: [f64; NODE_DOF] => STATE_RATE,
        spatial: [f64; NODE_DOF] => STATE_SPATIAL,
    }
}

gpu_block! {
    /// The hub's step values at the converged level (`HubStep`) and its voltage.
    pub struct StateHub => STATE_HUB_COMPONENTS {
        angle_rate: [f64; 2] => STATE_HUB_ANGLE_RATE,
        link_state: [f64; 12] => STATE_HUB_LINK_STATE,
        link_rate: [f64; 12] => STATE_HUB_LINK_RATE,
        inertia_part: [f64; 2] => STATE_HUB_INERTIA_PART,
        rest: [f64; 2] => STATE_HUB_REST,
        /// V and dV/dt.
        voltage: [f64; 2] => STATE_VOLTAGE,
    }
}

gpu_block! {
    /// One element's aerodynamic state and load per length at the converged level.
    pub struct StateAero => STATE_AERO_STRIDE {
        aero: AeroState => STATE_AERO_STATE,
        force_per_length: [f64; 3] => STATE_AERO_FORCE,
        moment_per_length: [f64; 3] => STATE_AERO_MOMENT,
    }
}

gpu_block! {
    /// The blade root in ship axes at the converged level, for the next step's aerodynamics.
    pub struct StateRoot => STATE_ROOT_COMPONENTS {
        frame: RowMajor3 => STATE_ROOT_FRAME,
        position_m: [f64; 3] => STATE_ROOT_POSITION,
    }
}

// The work buffer, per lane: the regions of `WorkRegions`, with these blocks in them.

gpu_block! {
    /// One element's `ElementHistory` offsets of the step.
    pub struct WorkHistory => WORK_HISTORY_STRIDE {
        rate_offset: [f64; NODE_DOF] => WORK_RATE_OFFSET,
        residual_offset: [f64; NODE_DOF] => WORK_RESIDUAL_OFFSET,
    }
}

gpu_block! {
    /// One node's recovered shape.
    pub struct WorkShape => WORK_SHAPE_STRIDE {
        /// Column-major.
        frame: [f64; 9] => WORK_SHAPE_FRAME,
        displacement_m: [f64; 3] => WORK_SHAPE_DISPLACEMENT,
    }
}

gpu_block! {
    /// One element's aerodynamics of the step.
    pub struct WorkAero => WORK_AERO_STRIDE {
        /// Force and moment per length.
        load: [f64; 6] => WORK_AERO_LOAD,
        /// ∂load/∂(V, Ω), row-major.
        slope: [f64; 36] => WORK_AERO_SLOPE,
        /// The [V; Ω] the slope was taken at.
        reference: [f64; 6] => WORK_AERO_REFERENCE,
        /// The aerodynamic state advanced by the step.
        advanced: AeroState => WORK_AERO_ADVANCED,
    }
}

/// The regions of a per-lane buffer, in order, each `per_block·(N + 1) + per_element·N + fixed`
/// `f64`s long for a beam of N elements (N + 1 nodal blocks). The host reads each region's start
/// from the struct's `of(n)`; the kernel from the WGSL functions `wgsl()` writes
/// (`fn work_lower() -> u32`, …), in terms of its `blocks_count()` and `elements()`.
macro_rules! lane_regions {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $($(#[$field_meta:meta])* $field:ident => $wgsl:ident: ($per_block:expr, $per_element:expr, $fixed:expr),)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $name {
            $($(#[$field_meta])* pub $field: usize,)*
            /// `f64` components per lane.
            pub components: usize,
        }

        impl $name {
            /// Where each region starts for a beam of `n` elements.
            pub fn of(n: usize) -> $name {
                let mut at = 0;
                $(
                    let $field = at;
                    at += $per_block * (n + 1) + $per_element * n + $fixed;
                )*
                $name { $($field,)* components: at }
            }

            /// The kernel's functions giving each region's start.
            pub fn wgsl() -> String {
                let (mut per_block, mut per_element, mut fixed) = (0usize, 0usize, 0usize);
                let mut out = String::new();
                $(
                    out.push_str(&format!(
                        "fn {}() -> u32 {{\n    return {per_block}u * blocks_count() + {per_element}u * elements() + {fixed}u;\n}}\n",
                        stringify!($wgsl)
                    ));
                    per_block += $per_block;
                    per_element += $per_element;
                    fixed += $fixed;
                )*
                let _ = (per_block, per_element, fixed);
                out
            }
        }
    };
}

lane_regions! {
    /// A lane's state buffer: the converged level the next step starts from.
    pub struct StateRegions {
        unknowns => state_unknowns: (NODE_DOF, 0, 0),
        /// N [`StateElement`].
        elements => state_elements: (0, StateElement::COMPONENTS, 0),
        hub => state_hub: (0, 0, StateHub::COMPONENTS),
        /// N [`StateAero`].
        aero => state_aero: (0, StateAero::COMPONENTS, 0),
        root => state_root: (0, 0, StateRoot::COMPONENTS),
    }
}

lane_regions! {
    /// A lane's work buffer: the step's Newton iterate and what it is solved with.
    pub struct WorkRegions {
        unknowns => work_unknowns: (NODE_DOF, 0, 0),
        residual => work_residual: (NODE_DOF, 0, 0),
        increment => work_delta: (NODE_DOF, 0, 0),
        /// N [`WorkHistory`].
        history => work_history: (0, WorkHistory::COMPONENTS, 0),
        /// The Jacobian's bands, column-major nodal blocks.
        lower => work_lower: (NODE_DOF * NODE_DOF, 0, 0),
        diagonal => work_diagonal: (NODE_DOF * NODE_DOF, 0, 0),
        upper => work_upper: (NODE_DOF * NODE_DOF, 0, 0),
        pivots => work_pivots: (NODE_DOF, 0, 0),
        /// The Δt of the step whose converged solve left its factors in the bands for the next
        /// step of the same Δt (newton.rs `NewtonWorkspace`), 0 when they hold none.
        factors => work_factors: (0, 0, 1),
        /// N + 1 [`WorkShape`].
        shape => work_shape: (WorkShape::COMPONENTS, 0, 0),
        /// N [`WorkAero`].
        aero => work_aero: (0, WorkAero::COMPONENTS, 0),
    }
}

/// The region functions of both lane buffers, for the rotor kernels.
pub fn region_functions() -> String {
    StateRegions::wgsl() + &WorkRegions::wgsl()
}

/// Every block layout of the rotor kernel.
pub const ROTOR_BLOCKS: [Layout; 13] = [
    ModelHub::LAYOUT,
    ModelElement::LAYOUT,
    LaneConstants::LAYOUT,
    StepRequest::LAYOUT,
    StepOutput::LAYOUT,
    LaneControl::LAYOUT,
    StateElement::LAYOUT,
    StateHub::LAYOUT,
    StateAero::LAYOUT,
    StateRoot::LAYOUT,
    WorkHistory::LAYOUT,
    WorkShape::LAYOUT,
    WorkAero::LAYOUT,
];

/// The WGSL declarations (`const NAME: u32 = Nu;`) of every constant of `layouts`; a kernel's
/// source starts with them (module-scope WGSL constants may be used before they are declared).
pub fn wgsl_constants(layouts: &[Layout]) -> String {
    layouts
        .iter()
        .flat_map(|l| l.iter())
        .map(|(name, value)| format!("const {name}: u32 = {value}u;\n"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    /// The start the kernel's region function gives for `n` elements.
    fn kernel_start(wgsl: &str, function: &str, n: usize) -> usize {
        let body = wgsl
            .split(&format!("fn {function}() -> u32 {{"))
            .nth(1)
            .unwrap_or_else(|| panic!("no fn {function}"));
        let expression = body.split(';').next().unwrap().trim();
        let expression = expression.strip_prefix("return ").unwrap();
        expression
            .split(" + ")
            .map(|term| {
                let (coefficient, factor) = term.split_once("u").unwrap();
                let count = match factor.trim_start_matches(" * ") {
                    "blocks_count()" => n + 1,
                    "elements()" => n,
                    "" => 1,
                    other => panic!("{other}"),
                };
                coefficient.parse::<usize>().unwrap() * count
            })
            .sum()
    }

    /// The host's and the kernel's region starts agree, and the regions tile the buffer.
    #[test]
    fn the_kernel_finds_each_region_where_the_host_puts_it() {
        for n in [1, 7, 24] {
            let w = WorkRegions::of(n);
            let wgsl = WorkRegions::wgsl();
            for (function, start) in [
                ("work_unknowns", w.unknowns),
                ("work_residual", w.residual),
                ("work_delta", w.increment),
                ("work_history", w.history),
                ("work_lower", w.lower),
                ("work_diagonal", w.diagonal),
                ("work_upper", w.upper),
                ("work_pivots", w.pivots),
                ("work_shape", w.shape),
                ("work_aero", w.aero),
            ] {
                assert_eq!(kernel_start(&wgsl, function, n), start, "{function}, n = {n}");
            }
            assert_eq!(w.unknowns, 0);
            assert_eq!(w.lower - w.history, n * WorkHistory::COMPONENTS);
            assert_eq!(w.components - w.aero, n * WorkAero::COMPONENTS);
            let s = StateRegions::of(n);
            let wgsl = StateRegions::wgsl();
            for (function, start) in [
                ("state_elements", s.elements),
                ("state_hub", s.hub),
                ("state_aero", s.aero),
                ("state_root", s.root),
            ] {
                assert_eq!(kernel_start(&wgsl, function, n), start, "{function}, n = {n}");
            }
            assert_eq!(s.aero - s.hub, StateHub::COMPONENTS);
            assert_eq!(s.components - s.root, StateRoot::COMPONENTS);
        }
    }

    /// A block survives the trip through its values.
    #[test]
    fn a_block_comes_back_from_its_values() {
        let mut output = StepOutput::zeroed();
        output.root_moment_nm = [1.0, 2.0, 3.0];
        output.sentinel = 2.0;
        let back = StepOutput::from_values(output.values()).expect("19 values");
        assert_eq!(back.root_moment_nm, [1.0, 2.0, 3.0]);
        assert_eq!(back.sentinel, 2.0);
        assert!(StepOutput::from_values(&output.values()[1..]).is_none());
    }
}
