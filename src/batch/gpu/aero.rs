//! The host side of the GPU twins of the blade-element aerodynamics (`physics::aero`) and the
//! airwake (`physics::airwake`, with its turbulence): `shaders/math.wgsl` (f64 elementary
//! functions from + − × ÷), `shaders/aero.wgsl`, `shaders/airwake.wgsl`, and the packing of their
//! constants into the kernel's `aero_data` buffer. See `docs/gpu-aero.md`.
//!
//! Every packed block is relocatable: offsets inside it are relative to its start, and a kernel
//! passes the block's start (`base: u32`) to the WGSL functions. Blocks of several cases are
//! simply concatenated.

use super::layout::{flag, row_major, Layout, RowMajor3};
use super::{GpuContext, Precision};
use crate::error::{Error, Result};
use crate::physics::aero::{
    AeroConfig, AeroModel, AeroState, Airfoil, AirfoilTable, CmReverseFit, Coefficients,
    DynamicPressure, FitOptions, SectionGeometry, SectionLoads,
};
use crate::physics::airwake::{Airwake, Crossflow, CrossflowSpec, Grid, GustWeight, Vertical};
use crate::physics::linalg::{Mat3, Vec3};

// Layouts: the shaders read them by these names, declared from [`AERO_LAYOUTS`].

/// Airfoil block: `[kind, …]`, the kind one of [`AIRFOIL_KINDS`].
pub const AIRFOIL_KIND: usize = 0;
/// Fits: C_d0, the end of the reverse-lift plateau (deg), the C_m reverse fit (0 bridge, 1 literal).
pub const AIRFOIL_CD0: usize = 1;
pub const AIRFOIL_REVERSE_LIFT_END_DEG: usize = 2;
pub const AIRFOIL_CM_REVERSE_FIT: usize = 3;
/// Tables: the α and Mach node counts n_α, n_M; from [`AIRFOIL_HEADER`] on: the α nodes (rad),
/// the Mach nodes, `[cl, cd, cm]` per (Mach, α) with α fastest, then per Mach node
/// `[forward slope, reverse slope, stall angle]`.
pub const AIRFOIL_TABLE_ALPHAS: usize = 1;
pub const AIRFOIL_TABLE_MACHS: usize = 2;
pub const AIRFOIL_HEADER: usize = 4;

/// Load-model block (`AeroConfig`): kind (one of [`AERO_MODEL_KINDS`]), density factor,
/// in-plane dynamic pressure (0/1), non-circulatory (0/1), spanwise drag moment (0/1), then the
/// [`LbConstants`](crate::physics::aero::LbConstants) in field order with `cn1` as
/// `(given 0/1, value)`.
pub const CONFIG_KIND: usize = 0;
pub const CONFIG_DENSITY_FACTOR: usize = 1;
pub const CONFIG_IN_PLANE: usize = 2;
pub const CONFIG_NONCIRCULATORY: usize = 3;
pub const CONFIG_SPANWISE_DRAG_MOMENT: usize = 4;
pub const CONFIG_LB: usize = 5;
pub const CONFIG_LEN: usize = CONFIG_LB + 16;
/// `SectionGeometry` in field order.
pub const GEOMETRY_LEN: usize = 5;
/// `AeroState` in field order (in the rotor kernel's state and the twin check's blocks).
pub const AERO_STATE_COMPONENTS: usize = std::mem::size_of::<AeroState>() / 8;

/// Airwake block: model kind (one of [`AIRWAKE_KINDS`]), wind (m/s), WOD (rad), the unit vector the wind blows toward (x, y),
/// ship speed (m/s), 1/R, the turbulence block's offset (0: none), the wind's onset time (s; 0:
/// none, [`Airwake::onset_factor`](crate::physics::airwake::Airwake::onset_factor)), then the model's parameters
/// from [`AIRWAKE_MODEL`]: pattern `a, b, c` (V_z = a + b·s + c·\[s < 0\]); ship_linear `κ, weight`
/// (one of [`GUST_WEIGHTS`]); crossflow `1/h, deck roll (rad)` and the
/// [`CrossflowSpec`] fields in order; grid from
/// [`GRID_ORIGIN`] on.
pub const AIRWAKE_KIND: usize = 0;
pub const AIRWAKE_WIND: usize = 1;
pub const AIRWAKE_WOD: usize = 2;
pub const AIRWAKE_TOWARD: usize = 3;
pub const AIRWAKE_SHIP_SPEED: usize = 5;
pub const AIRWAKE_INV_RADIUS: usize = 6;
pub const AIRWAKE_TURBULENCE: usize = 7;
pub const AIRWAKE_ONSET: usize = 8;
pub const AIRWAKE_MODEL: usize = 9;
/// Grid: origin, 1/spacing, point counts, hub position (3 each), then `[u, v, w]` per point,
/// x slowest, z fastest.
pub const GRID_ORIGIN: usize = AIRWAKE_MODEL;
pub const GRID_INV_SPACING: usize = GRID_ORIGIN + 3;
pub const GRID_COUNT: usize = GRID_ORIGIN + 6;
pub const GRID_HUB: usize = GRID_ORIGIN + 9;
pub const GRID_VALUES: usize = GRID_ORIGIN + 12;
/// Turbulence block: time step (s), sample count n, 1/Ū (s/m), then n × `[u, v, w]`.
pub const TURBULENCE_TIME_STEP: usize = 0;
pub const TURBULENCE_SAMPLES: usize = 1;
pub const TURBULENCE_INV_MEAN_SPEED: usize = 2;
pub const TURBULENCE_DATA: usize = 3;

/// The kinds of airfoil block: the built-in fits and a table.
pub const AIRFOIL_NACA0012: usize = 0;
pub const AIRFOIL_NACA64A010: usize = 1;
pub const AIRFOIL_TABLE: usize = 2;
pub const AIRFOIL_KINDS: Layout = layout![AIRFOIL_NACA0012, AIRFOIL_NACA64A010, AIRFOIL_TABLE];
/// The load models ([`AeroModel`]).
pub const AERO_QUASI_STEADY: usize = 0;
pub const AERO_UNSTEADY: usize = 1;
pub const AERO_LEISHMAN_BEDDOES: usize = 2;
pub const AERO_MODEL_KINDS: Layout =
    layout![AERO_QUASI_STEADY, AERO_UNSTEADY, AERO_LEISHMAN_BEDDOES];
/// The airwake models ([`Vertical`]): the deck patterns (horizontal, constant, step, linear),
/// Eq. 9.13's ship-linear gust, the crossflow, a grid.
pub const AIRWAKE_PATTERN: usize = 0;
pub const AIRWAKE_SHIP_LINEAR: usize = 1;
pub const AIRWAKE_CROSSFLOW: usize = 2;
pub const AIRWAKE_GRID: usize = 3;
pub const AIRWAKE_KINDS: Layout = layout![
    AIRWAKE_PATTERN,
    AIRWAKE_SHIP_LINEAR,
    AIRWAKE_CROSSFLOW,
    AIRWAKE_GRID
];
/// The ship-linear gust's azimuth weight ([`GustWeight`]).
pub const GUST_WEIGHT_ABS_SIN: usize = 0;
pub const GUST_WEIGHT_LITERAL_EQ_9_16: usize = 1;
pub const GUST_WEIGHTS: Layout = layout![GUST_WEIGHT_ABS_SIN, GUST_WEIGHT_LITERAL_EQ_9_16];

/// A kind as the blocks carry it (exact in f32 too).
fn kind(k: usize) -> f64 {
    k as f64
}

/// The airfoil, load-model and airwake blocks' offsets and kinds, as aero.wgsl and airwake.wgsl
/// read them.
pub const AERO_LAYOUTS: [Layout; 8] = [
    layout![AERO_STATE_COMPONENTS],
    AIRFOIL_KINDS,
    AERO_MODEL_KINDS,
    AIRWAKE_KINDS,
    GUST_WEIGHTS,
    layout![
        AIRFOIL_KIND,
        AIRFOIL_CD0,
        AIRFOIL_REVERSE_LIFT_END_DEG,
        AIRFOIL_CM_REVERSE_FIT,
        AIRFOIL_TABLE_ALPHAS,
        AIRFOIL_TABLE_MACHS,
        AIRFOIL_HEADER,
    ],
    layout![
        CONFIG_KIND,
        CONFIG_DENSITY_FACTOR,
        CONFIG_IN_PLANE,
        CONFIG_NONCIRCULATORY,
        CONFIG_SPANWISE_DRAG_MOMENT,
        CONFIG_LB,
    ],
    layout![
        AIRWAKE_KIND,
        AIRWAKE_WIND,
        AIRWAKE_WOD,
        AIRWAKE_TOWARD,
        AIRWAKE_SHIP_SPEED,
        AIRWAKE_INV_RADIUS,
        AIRWAKE_TURBULENCE,
        AIRWAKE_ONSET,
        AIRWAKE_MODEL,
        GRID_ORIGIN,
        GRID_INV_SPACING,
        GRID_COUNT,
        GRID_HUB,
        GRID_VALUES,
        TURBULENCE_TIME_STEP,
        TURBULENCE_SAMPLES,
        TURBULENCE_INV_MEAN_SPEED,
        TURBULENCE_DATA,
    ],
];

/// The airfoil block of `airfoil` (layout at [`AIRFOIL_KIND`]). Fails if a table would outgrow
/// the shaders' `u32` offsets.
pub fn pack_airfoil(airfoil: &Airfoil) -> Result<Vec<f64>> {
    let fit = |kind: f64, o: &FitOptions| {
        vec![
            kind,
            o.cd0,
            o.reverse_lift_end_deg,
            flag(o.cm_reverse_fit == CmReverseFit::Literal),
        ]
    };
    match airfoil {
        Airfoil::Naca0012(o) => Ok(fit(kind(AIRFOIL_NACA0012), o)),
        Airfoil::Naca64a010(o) => Ok(fit(kind(AIRFOIL_NACA64A010), o)),
        Airfoil::Table(t) => addressable(
            &format!("airfoil table {}", t.file.display()),
            "use fewer angles or Mach numbers",
            pack_table(t),
        ),
    }
}

fn pack_table(table: &AirfoilTable) -> Vec<f64> {
    let (alpha, mach) = (table.alpha_nodes_rad(), table.mach_nodes());
    let mut out = vec![
        kind(AIRFOIL_TABLE),
        alpha.len() as f64,
        mach.len() as f64,
        0.0,
    ];
    out.extend(alpha);
    out.extend(mach);
    out.extend(table.values().iter().flatten());
    out.extend(table.node_properties().iter().flat_map(|p| {
        [
            p.forward_slope_per_rad,
            p.reverse_slope_per_rad,
            p.stall_angle_rad,
        ]
    }));
    out
}

/// The load-model block of `config` (layout at [`CONFIG_KIND`]).
pub fn pack_aero_config(config: &AeroConfig) -> Vec<f64> {
    let model = match config.kind {
        AeroModel::QuasiSteady => AERO_QUASI_STEADY,
        AeroModel::Unsteady => AERO_UNSTEADY,
        AeroModel::LeishmanBeddoes => AERO_LEISHMAN_BEDDOES,
    };
    let lb = &config.lb;
    let out = vec![
        kind(model),
        config.density_factor,
        flag(config.dynamic_pressure == DynamicPressure::InPlane),
        flag(config.noncirculatory),
        flag(config.spanwise_drag_moment),
        lb.t_p,
        lb.s1,
        lb.s2,
        lb.alpha2,
        lb.d_alpha1,
        lb.t_f,
        lb.k0,
        lb.k1,
        lb.k2,
        lb.m,
        lb.t_v,
        lb.eta,
        lb.t_vl,
        lb.tau_v_rate,
        flag(lb.cn1.is_some()),
        lb.cn1.unwrap_or(0.0),
    ];
    debug_assert_eq!(out.len(), CONFIG_LEN);
    out
}

/// `SectionGeometry` as WGSL's `load_section_geometry` reads it.
pub fn pack_section_geometry(g: &SectionGeometry) -> [f64; GEOMETRY_LEN] {
    [
        g.chord_m,
        g.quarter_chord_m,
        g.three_quarter_chord_m,
        g.air_density_kg_m3,
        g.speed_of_sound_m_s,
    ]
}

/// `block` if the shaders' `u32` offsets reach all of it; otherwise an error naming `what` and
/// the `remedy`.
fn addressable(what: &str, remedy: &str, block: Vec<f64>) -> Result<Vec<f64>> {
    if block.len() > u32::MAX as usize {
        return Err(Error::Gpu(format!(
            "the {what} packs to {} values, beyond the GPU's 32-bit offsets; {remedy}",
            block.len()
        )));
    }
    Ok(block)
}

/// The airwake block of `wake` (layout at [`AIRWAKE_KIND`]), its turbulence series appended.
/// Fails if the block would outgrow the shaders' `u32` offsets.
pub fn pack_airwake(wake: &Airwake) -> Result<Vec<f64>> {
    let (model_kind, model) = match wake.vertical() {
        Vertical::Pattern { a, b, c } => (AIRWAKE_PATTERN, vec![*a, *b, *c]),
        Vertical::ShipLinear {
            kappa,
            sign,
            weight,
        } => {
            let weight = match weight {
                GustWeight::AbsSin => GUST_WEIGHT_ABS_SIN,
                GustWeight::LiteralEq916 => GUST_WEIGHT_LITERAL_EQ_9_16,
            };
            // The shader's pattern is −κ·(r·h)/R; the sign enters as a signed κ (±1 exact).
            (
                AIRWAKE_SHIP_LINEAR,
                vec![*kappa * sign.windward_edge(), kind(weight)],
            )
        }
        Vertical::Crossflow(cf) => (AIRWAKE_CROSSFLOW, pack_crossflow(cf)),
        Vertical::Grid(g) => (AIRWAKE_GRID, pack_grid(g)),
    };
    let [wx, wy] = wake.toward();
    let mut out = vec![
        kind(model_kind),
        wake.wind_m_s(),
        wake.wod_rad(),
        wx,
        wy,
        wake.ship_speed_m_s(),
        wake.inv_radius_per_m(),
        0.0,
        wake.onset_s(),
    ];
    debug_assert_eq!(out.len(), AIRWAKE_MODEL);
    out.extend(model);
    if let Some(t) = wake.turbulence() {
        out[AIRWAKE_TURBULENCE] = out.len() as f64;
        out.extend([
            t.time_step_s(),
            t.samples().len() as f64,
            t.inv_mean_speed_s_m(),
        ]);
        out.extend(t.samples().iter().flatten());
    }
    addressable(
        &format!("{} airwake", wake.model().name()),
        "shorten its turbulence record (duration_s / time_step_s) or coarsen its grid",
        out,
    )
}

/// 1/h, the deck roll, then the `CrossflowSpec` fields in order (destructured, so a new field
/// cannot be left out).
fn pack_crossflow(cf: &Crossflow) -> Vec<f64> {
    let CrossflowSpec {
        length_scale_m,
        deck_half_width_m,
        hub_height_m,
        hub_offset_m,
        deck_roll_deg,
        upwash_level,
        upwash_gain_per_deg,
        downwash_gain_per_deg,
        deficit_level,
        deficit_gain_per_deg,
        bubble_thickness,
        bubble_growth,
        upwash_decay,
        upwash_peak_height,
    } = *cf.spec();
    vec![
        cf.inv_length_scale_per_m(),
        cf.deck_roll_rad(),
        length_scale_m,
        deck_half_width_m,
        hub_height_m,
        hub_offset_m,
        deck_roll_deg,
        upwash_level,
        upwash_gain_per_deg,
        downwash_gain_per_deg,
        deficit_level,
        deficit_gain_per_deg,
        bubble_thickness,
        bubble_growth,
        upwash_decay,
        upwash_peak_height,
    ]
}

/// From [`GRID_ORIGIN`] on: origin, 1/spacing, counts, hub, then the values.
fn pack_grid(g: &Grid) -> Vec<f64> {
    let mut out = Vec::with_capacity(GRID_VALUES - GRID_ORIGIN + 3 * g.values().len());
    out.extend(g.origin_m());
    out.extend(g.inv_spacing_per_m());
    out.extend(g.count().map(|n| n as f64));
    out.extend(g.hub_m());
    debug_assert_eq!(out.len(), GRID_VALUES - GRID_ORIGIN);
    out.extend(g.values().iter().flatten());
    out
}

// ------------------------------------------------------------------------------------------
// The twin check

/// One lane of the twin check: a `section_loads` call, an `Airwake::velocity` call, and
/// arguments for the math functions and the static curves.
#[derive(Clone, Debug)]
pub struct TwinInput {
    /// Offsets into `aero_data` of the lane's airfoil, load-model and airwake blocks.
    pub airfoil: usize,
    pub config: usize,
    pub airwake: usize,
    pub geometry: SectionGeometry,
    pub v_rel_b: Vec3,
    pub omega_b: Vec3,
    pub state: AeroState,
    pub dt_s: f64,
    pub t_s: f64,
    pub point_m: Vec3,
    /// `ShipState::rotation_si` and `attitude_rad`.
    pub rotation_si: Mat3,
    pub attitude_rad: Vec3,
    /// Arguments of `exp_f64`, `log_f64`, `pow_f64` (x, y), `atan2_f64` (y, x), `sin_cos`, `sqrt`.
    pub exp: f64,
    pub log: f64,
    pub pow: (f64, f64),
    pub atan2: (f64, f64),
    pub sin_cos: f64,
    pub sqrt: f64,
    /// `airfoil_coefficients` at (α in rad, Mach).
    pub alpha_rad: f64,
    pub mach: f64,
}

/// What the GPU returns for a [`TwinInput`].
#[derive(Clone, Debug)]
pub struct TwinOutput {
    pub loads: SectionLoads,
    pub state: AeroState,
    pub airwake_velocity: Vec3,
    pub exp: f64,
    pub log: f64,
    pub pow: f64,
    pub atan2: f64,
    pub sin_cos: (f64, f64),
    pub sqrt: f64,
    pub coefficients: Coefficients,
}

gpu_block! {
    /// A [`TwinInput`] as the twin kernel reads it.
    pub struct AeroTwinIn => AERO_TWIN_IN_COMPONENTS {
        airfoil: f64 => AERO_TWIN_IN_AIRFOIL,
        config: f64 => AERO_TWIN_IN_CONFIG,
        geometry: [f64; GEOMETRY_LEN] => AERO_TWIN_IN_GEOMETRY,
        v_rel_b: [f64; 3] => AERO_TWIN_IN_V_REL,
        omega_b: [f64; 3] => AERO_TWIN_IN_OMEGA,
        state: AeroState => AERO_TWIN_IN_STATE,
        dt_s: f64 => AERO_TWIN_IN_DT,
        airwake: f64 => AERO_TWIN_IN_AIRWAKE,
        t_s: f64 => AERO_TWIN_IN_TIME,
        point_m: [f64; 3] => AERO_TWIN_IN_POINT,
        rotation_si: RowMajor3 => AERO_TWIN_IN_ROTATION_SI,
        attitude_rad: [f64; 3] => AERO_TWIN_IN_ATTITUDE,
        exp: f64 => AERO_TWIN_IN_EXP,
        log: f64 => AERO_TWIN_IN_LOG,
        pow: [f64; 2] => AERO_TWIN_IN_POW,
        atan2: [f64; 2] => AERO_TWIN_IN_ATAN2,
        sin_cos: f64 => AERO_TWIN_IN_SIN_COS,
        sqrt: f64 => AERO_TWIN_IN_SQRT,
        alpha_rad: f64 => AERO_TWIN_IN_ALPHA,
        mach: f64 => AERO_TWIN_IN_MACH,
    }
}

gpu_block! {
    /// A [`TwinOutput`] as the twin kernel writes it.
    pub struct AeroTwinOut => AERO_TWIN_OUT_COMPONENTS {
        force_per_length_n_m: [f64; 3] => AERO_TWIN_OUT_FORCE,
        moment_per_length_nm_m: [f64; 3] => AERO_TWIN_OUT_MOMENT,
        alpha_rad: f64 => AERO_TWIN_OUT_ALPHA,
        mach: f64 => AERO_TWIN_OUT_MACH,
        cl: f64 => AERO_TWIN_OUT_CL,
        cd: f64 => AERO_TWIN_OUT_CD,
        cm: f64 => AERO_TWIN_OUT_CM,
        state: AeroState => AERO_TWIN_OUT_STATE,
        airwake_velocity: [f64; 3] => AERO_TWIN_OUT_AIRWAKE,
        exp: f64 => AERO_TWIN_OUT_EXP,
        log: f64 => AERO_TWIN_OUT_LOG,
        pow: f64 => AERO_TWIN_OUT_POW,
        atan2: f64 => AERO_TWIN_OUT_ATAN2,
        sin_cos: [f64; 2] => AERO_TWIN_OUT_SIN_COS,
        sqrt: f64 => AERO_TWIN_OUT_SQRT,
        /// C_l, C_d, C_m.
        coefficients: [f64; 3] => AERO_TWIN_OUT_COEFFICIENTS,
    }
}

fn twin_block(x: &TwinInput) -> AeroTwinIn {
    AeroTwinIn {
        airfoil: x.airfoil as f64,
        config: x.config as f64,
        geometry: pack_section_geometry(&x.geometry),
        v_rel_b: x.v_rel_b.into(),
        omega_b: x.omega_b.into(),
        state: x.state,
        dt_s: x.dt_s,
        airwake: x.airwake as f64,
        t_s: x.t_s,
        point_m: x.point_m.into(),
        rotation_si: row_major(&x.rotation_si),
        attitude_rad: x.attitude_rad.into(),
        exp: x.exp,
        log: x.log,
        pow: [x.pow.0, x.pow.1],
        atan2: [x.atan2.0, x.atan2.1],
        sin_cos: x.sin_cos,
        sqrt: x.sqrt,
        alpha_rad: x.alpha_rad,
        mach: x.mach,
    }
}

fn twin_output(o: &AeroTwinOut) -> TwinOutput {
    let [cl, cd, cm] = o.coefficients;
    TwinOutput {
        loads: SectionLoads {
            force_per_length_n_m: o.force_per_length_n_m.into(),
            moment_per_length_nm_m: o.moment_per_length_nm_m.into(),
            alpha_rad: o.alpha_rad,
            mach: o.mach,
            cl: o.cl,
            cd: o.cd,
            cm: o.cm,
        },
        state: o.state,
        airwake_velocity: o.airwake_velocity.into(),
        exp: o.exp,
        log: o.log,
        pow: o.pow,
        atan2: o.atan2,
        sin_cos: (o.sin_cos[0], o.sin_cos[1]),
        sqrt: o.sqrt,
        coefficients: Coefficients { cl, cd, cm },
    }
}

/// The compiled `aero_twin` pipeline (`shaders/aero_twin.wgsl`).
pub struct AeroTwinKernel {
    pipeline: wgpu::ComputePipeline,
}

/// The `aero_twin` module.
pub fn aero_twin_source() -> String {
    let layouts = [
        &AERO_LAYOUTS[..],
        &[AeroTwinIn::LAYOUT, AeroTwinOut::LAYOUT],
    ]
    .concat();
    super::shader::compose("aero_twin", Precision::F64, &layouts)
}

impl AeroTwinKernel {
    pub fn new(ctx: &GpuContext) -> Result<AeroTwinKernel> {
        Ok(AeroTwinKernel {
            pipeline: ctx.compute_pipeline("aero_twin", &aero_twin_source(), "aero_twin")?,
        })
    }

    /// Runs every lane on the GPU against the packed blocks in `aero_data`.
    pub fn evaluate(
        &self,
        ctx: &GpuContext,
        aero_data: &[f64],
        inputs: &[TwinInput],
    ) -> Result<Vec<TwinOutput>> {
        let chunk = ctx.max_lanes(AeroTwinIn::COMPONENTS.max(AeroTwinOut::COMPONENTS));
        let data = ctx.upload_f64("aero_twin data", aero_data);
        let mut outputs = Vec::with_capacity(inputs.len());
        for part in inputs.chunks(chunk) {
            let lanes = part.len();
            let mut soa = vec![0.0; AeroTwinIn::COMPONENTS * lanes];
            for (l, x) in part.iter().enumerate() {
                for (k, v) in twin_block(x).values().iter().enumerate() {
                    soa[k * lanes + l] = *v;
                }
            }
            let params = ctx.upload_params("aero_twin params", [lanes as u32, 0, 0, 0]);
            let input = ctx.upload_f64("aero_twin inputs", &soa);
            let output = ctx.output_f64("aero_twin outputs", AeroTwinOut::COMPONENTS * lanes);
            ctx.dispatch(&self.pipeline, &[&params, &data, &input, &output], lanes)?;
            let out = ctx.read_f64(&output)?;
            outputs.extend(
                (0..lanes)
                    .map(|l| twin_output(&AeroTwinOut::from_components(|k| out[k * lanes + l]))),
            );
        }
        Ok(outputs)
    }
}
