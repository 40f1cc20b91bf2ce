//! The host side of the GPU twins of the blade-element aerodynamics (`physics::aero`) and the
//! airwake (`physics::airwake`, with its turbulence): `shaders/math.wgsl` (f64 elementary
//! functions from + − × ÷), `shaders/aero.wgsl`, `shaders/airwake.wgsl`, and the packing of their
//! constants into the kernel's `aero_data` buffer. See `docs/gpu-aero.md`.
//!
//! Every packed block is relocatable: offsets inside it are relative to its start, and a kernel
//! passes the block's start (`base: u32`) to the WGSL functions. Blocks of several cases are
//! simply concatenated.
//!
//! The airfoil tables and airwakes keep their data in private fields; until `physics` offers
//! accessors, [`pack_airfoil`] and [`pack_airwake`] read them from the types' `Debug` text (which
//! prints every `f64` exactly), and fail with [`Error::Gpu`] if that text has a shape they do not
//! know.

use super::{shader_source, GpuContext, LINALG_WGSL};
use crate::error::{Error, Result};
use crate::physics::aero::{
    AeroConfig, AeroModel, AeroState, Airfoil, AirfoilTable, CmReverseFit, Coefficients,
    DynamicPressure, SectionGeometry, SectionLoads,
};
use crate::physics::airwake::Airwake;
use crate::physics::linalg::{Mat3, Vec3};

/// `shaders/math.wgsl`: `sin_cos`, `exp_f64`, `log_f64`, `pow_f64`, `atan_f64`, `atan2_f64`.
/// Kernels include it right after `linalg.wgsl`.
pub const MATH_WGSL: &str = include_str!("../../../shaders/math.wgsl");
/// `shaders/aero.wgsl`: airfoil curves, unsteady models and `section_loads`.
pub const AERO_WGSL: &str = include_str!("../../../shaders/aero.wgsl");
/// `shaders/airwake.wgsl`: `airwake_velocity` and the turbulence sampling.
pub const AIRWAKE_WGSL: &str = include_str!("../../../shaders/airwake.wgsl");
/// The twin-check entry point `aero_twin`.
pub const AERO_TWIN_WGSL: &str = include_str!("../../../shaders/aero_twin.wgsl");

/// The aerodynamic shaders in dependency order; a kernel appends its own source that declares
/// `var<storage, read> aero_data: array<f64>`.
pub fn aero_source() -> String {
    shader_source(&[LINALG_WGSL, MATH_WGSL, AERO_WGSL, AIRWAKE_WGSL])
}

// Layouts, shared with the shaders' constants of the same names.

/// Airfoil block: `[kind, …]`, kind 0 NACA 0012, 1 NACA 64A010, 2 table.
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

/// Load-model block (`AeroConfig`): kind (0 quasi-steady, 1 unsteady, 2 L-B), density factor,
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

/// Airwake block: model kind (0 the deck patterns horizontal/constant/step/linear, 1 ship_linear,
/// 2 crossflow, 3 grid), wind (m/s), WOD (rad), the unit vector the wind blows toward (x, y),
/// ship speed (m/s), 1/R, the turbulence block's offset (0: none), then the model's parameters
/// from [`AIRWAKE_MODEL`]: pattern `a, b, c` (V_z = a + b·s + c·[s < 0]); ship_linear `κ, weight`
/// (0 |sin ψ_L|, 1 literal Eq. 9.16); crossflow `1/h, deck roll (rad)` and the
/// [`CrossflowSpec`](crate::physics::airwake::CrossflowSpec) fields in order; grid from
/// [`GRID_ORIGIN`] on.
pub const AIRWAKE_KIND: usize = 0;
pub const AIRWAKE_WIND: usize = 1;
pub const AIRWAKE_WOD: usize = 2;
pub const AIRWAKE_TOWARD: usize = 3;
pub const AIRWAKE_SHIP_SPEED: usize = 5;
pub const AIRWAKE_INV_RADIUS: usize = 6;
pub const AIRWAKE_TURBULENCE: usize = 7;
pub const AIRWAKE_MODEL: usize = 8;
/// Grid: origin, 1/spacing, point counts, hub position (3 each), then `[u, v, w]` per point,
/// x slowest, z fastest.
pub const GRID_ORIGIN: usize = 8;
pub const GRID_INV_SPACING: usize = 11;
pub const GRID_COUNT: usize = 14;
pub const GRID_HUB: usize = 17;
pub const GRID_VALUES: usize = 20;
/// Turbulence block: time step (s), sample count n, 1/Ū (s/m), then n × `[u, v, w]`.
pub const TURBULENCE_TIME_STEP: usize = 0;
pub const TURBULENCE_SAMPLES: usize = 1;
pub const TURBULENCE_INV_MEAN_SPEED: usize = 2;
pub const TURBULENCE_DATA: usize = 3;

/// The `CrossflowSpec` fields in the order the crossflow parameters are packed.
const CROSSFLOW_FIELDS: [&str; 14] = [
    "length_scale_m",
    "deck_half_width_m",
    "hub_height_m",
    "hub_offset_m",
    "deck_roll_deg",
    "upwash_level",
    "upwash_gain_per_deg",
    "downwash_gain_per_deg",
    "deficit_level",
    "deficit_gain_per_deg",
    "bubble_thickness",
    "bubble_growth",
    "upwash_decay",
    "upwash_peak_height",
];

fn flag(b: bool) -> f64 {
    f64::from(u8::from(b))
}

/// The airfoil block of `airfoil` (layout at [`AIRFOIL_KIND`]).
pub fn pack_airfoil(airfoil: &Airfoil) -> Result<Vec<f64>> {
    let fit = |kind: f64, o: &crate::physics::aero::FitOptions| {
        vec![
            kind,
            o.cd0,
            o.reverse_lift_end_deg,
            flag(o.cm_reverse_fit == CmReverseFit::Literal),
        ]
    };
    match airfoil {
        Airfoil::Naca0012(o) => Ok(fit(0.0, o)),
        Airfoil::Naca64a010(o) => Ok(fit(1.0, o)),
        Airfoil::Table(t) => pack_table(t),
    }
}

fn pack_table(table: &AirfoilTable) -> Result<Vec<f64>> {
    let what = format!("airfoil table {}", table.file.display());
    let text = format!("{table:?}");
    let d = debug::parse(&text).map_err(|m| unknown_layout(&what, &m))?;
    let layout = |m: String| unknown_layout(&what, &m);
    let alpha = d.field("alpha").and_then(|v| v.numbers()).map_err(layout)?;
    let mach = d.field("mach").and_then(|v| v.numbers()).map_err(layout)?;
    let values = d.field("values").and_then(|v| v.rows(3)).map_err(layout)?;
    let derived = d
        .field("derived")
        .and_then(|v| {
            v.items()?
                .iter()
                .map(|p| {
                    [
                        "forward_slope_per_rad",
                        "reverse_slope_per_rad",
                        "stall_angle_rad",
                    ]
                    .iter()
                    .map(|f| p.field(f)?.number())
                    .collect::<std::result::Result<Vec<f64>, String>>()
                })
                .collect::<std::result::Result<Vec<Vec<f64>>, String>>()
        })
        .map_err(layout)?;
    if values.len() != alpha.len() * mach.len() * 3 || derived.len() != mach.len() {
        return Err(layout(format!(
            "{} values and {} derived rows for {} angles × {} Mach numbers",
            values.len() / 3,
            derived.len(),
            alpha.len(),
            mach.len()
        )));
    }
    let mut out = vec![2.0, alpha.len() as f64, mach.len() as f64, 0.0];
    out.extend(alpha);
    out.extend(mach);
    out.extend(values);
    out.extend(derived.into_iter().flatten());
    Ok(out)
}

/// The load-model block of `config` (layout at [`CONFIG_KIND`]).
pub fn pack_aero_config(config: &AeroConfig) -> Vec<f64> {
    let kind = match config.kind {
        AeroModel::QuasiSteady => 0.0,
        AeroModel::Unsteady => 1.0,
        AeroModel::LeishmanBeddoes => 2.0,
    };
    let lb = &config.lb;
    let out = vec![
        kind,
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

fn unknown_layout(what: &str, message: &str) -> Error {
    Error::Gpu(format!(
        "cannot pack the {what} for the GPU: its Debug text has an unknown shape ({message}); \
         src/batch/gpu/aero.rs must follow the change in src/physics"
    ))
}

/// The airwake block of `wake` (layout at [`AIRWAKE_KIND`]), its turbulence series appended.
/// Fails if the block would outgrow the shaders' `u32` offsets.
pub fn pack_airwake(wake: &Airwake) -> Result<Vec<f64>> {
    let what = format!("{} airwake", wake.model().name());
    let text = format!("{wake:?}");
    let d = debug::parse(&text).map_err(|m| unknown_layout(&what, &m))?;
    let layout = |m: String| unknown_layout(&what, &m);
    let num = |name: &str| d.field(name).and_then(|v| v.number()).map_err(layout);
    let toward = d
        .field("toward")
        .and_then(|v| v.numbers())
        .map_err(layout)?;
    if toward.len() != 2 {
        return Err(layout(format!("`toward` has {} components", toward.len())));
    }
    let vertical = d.field("vertical").map_err(layout)?;
    let (kind, model) = match vertical.name() {
        "Pattern" => (
            0.0,
            ["a", "b", "c"]
                .iter()
                .map(|f| vertical.field(f)?.number())
                .collect::<std::result::Result<Vec<f64>, String>>()
                .map_err(layout)?,
        ),
        "ShipLinear" => {
            let weight = match vertical.field("weight").map_err(layout)?.name() {
                "AbsSin" => 0.0,
                "LiteralEq916" => 1.0,
                other => return Err(layout(format!("gust weight `{other}`"))),
            };
            let kappa = vertical
                .field("kappa")
                .and_then(|v| v.number())
                .map_err(layout)?;
            (1.0, vec![kappa, weight])
        }
        "Crossflow" => {
            let cf = vertical.only().map_err(layout)?;
            let p = cf.field("p").map_err(layout)?;
            let mut m = vec![
                cf.field("inv_h").and_then(|v| v.number()).map_err(layout)?,
                cf.field("deck_roll_rad")
                    .and_then(|v| v.number())
                    .map_err(layout)?,
            ];
            for f in CROSSFLOW_FIELDS {
                m.push(p.field(f).and_then(|v| v.number()).map_err(layout)?);
            }
            (2.0, m)
        }
        "Grid" => {
            let g = vertical.only().map_err(layout)?;
            let mut m = Vec::new();
            for f in ["origin", "inv_spacing", "count", "hub"] {
                let v = g.field(f).and_then(|v| v.numbers()).map_err(layout)?;
                if v.len() != 3 {
                    return Err(layout(format!("grid `{f}` has {} components", v.len())));
                }
                m.extend(v);
            }
            let values = g.field("values").and_then(|v| v.rows(3)).map_err(layout)?;
            let points = (m[6] * m[7] * m[8]) as usize;
            if values.len() != 3 * points {
                return Err(layout(format!(
                    "{} grid values for {points} points",
                    values.len() / 3
                )));
            }
            m.extend(values);
            (3.0, m)
        }
        other => return Err(layout(format!("airwake model `{other}`"))),
    };
    let mut out = vec![
        kind,
        num("wind_m_s")?,
        num("wod_rad")?,
        toward[0],
        toward[1],
        num("ship_speed_m_s")?,
        num("inv_radius")?,
        0.0,
    ];
    out.extend(model);
    let turbulence = d.field("turbulence").map_err(layout)?;
    if turbulence.name() == "Some" {
        let t = turbulence.only().map_err(layout)?;
        let samples = t.field("samples").and_then(|v| v.rows(3)).map_err(layout)?;
        out[AIRWAKE_TURBULENCE] = out.len() as f64;
        out.extend([
            t.field("time_step_s")
                .and_then(|v| v.number())
                .map_err(layout)?,
            (samples.len() / 3) as f64,
            t.field("inv_mean_speed")
                .and_then(|v| v.number())
                .map_err(layout)?,
        ]);
        out.extend(samples);
    } else if turbulence.name() != "None" {
        return Err(layout(format!("turbulence `{}`", turbulence.name())));
    }
    if out.len() > u32::MAX as usize {
        return Err(Error::Gpu(format!(
            "the {what} packs to {} values, beyond the GPU's 32-bit offsets; shorten its \
             turbulence record (duration_s / time_step_s) or coarsen its grid",
            out.len()
        )));
    }
    Ok(out)
}

/// A reader of the text `#[derive(Debug)]` prints: structs `Name { field: value, … }`, tuple
/// structs and variants `Name(value, …)`, lists `[…]`, strings, and atoms (numbers, unit
/// variants). Enough for the packing above; not a general Rust parser.
mod debug {
    #[derive(Debug)]
    pub enum Value {
        Atom(String),
        Str,
        Struct(String, Vec<(String, Value)>),
        Tuple(String, Vec<Value>),
        List(Vec<Value>),
    }

    type R<T> = std::result::Result<T, String>;

    pub fn parse(text: &str) -> R<Value> {
        let mut p = Parser {
            s: text.as_bytes(),
            at: 0,
        };
        let v = p.value()?;
        p.skip();
        if p.at != p.s.len() {
            return Err(format!("text after the value at byte {}", p.at));
        }
        Ok(v)
    }

    impl Value {
        /// The struct, tuple or atom name ("" for others).
        pub fn name(&self) -> &str {
            match self {
                Value::Atom(a) => a,
                Value::Struct(n, _) | Value::Tuple(n, _) => n,
                _ => "",
            }
        }
        pub fn field(&self, name: &str) -> R<&Value> {
            match self {
                Value::Struct(n, fields) => fields
                    .iter()
                    .find(|(f, _)| f == name)
                    .map(|(_, v)| v)
                    .ok_or_else(|| format!("`{n}` has no field `{name}`")),
                _ => Err(format!(
                    "`{}` is not a struct (looking for `{name}`)",
                    self.name()
                )),
            }
        }
        /// The single value of a one-field tuple (`Some(x)`, `Grid(…)`).
        pub fn only(&self) -> R<&Value> {
            match self {
                Value::Tuple(_, v) if v.len() == 1 => Ok(&v[0]),
                _ => Err(format!("`{}` is not a one-value tuple", self.name())),
            }
        }
        pub fn items(&self) -> R<&[Value]> {
            match self {
                Value::List(v) => Ok(v),
                _ => Err(format!("`{}` is not a list", self.name())),
            }
        }
        pub fn number(&self) -> R<f64> {
            match self {
                Value::Atom(a) => a.parse().map_err(|_| format!("`{a}` is not a number")),
                _ => Err(format!("`{}` is not a number", self.name())),
            }
        }
        pub fn numbers(&self) -> R<Vec<f64>> {
            self.items()?.iter().map(Value::number).collect()
        }
        /// A list of lists of `width` numbers, flattened.
        pub fn rows(&self, width: usize) -> R<Vec<f64>> {
            let mut out = Vec::new();
            for row in self.items()? {
                let r = row.numbers()?;
                if r.len() != width {
                    return Err(format!("a row of {} values, expected {width}", r.len()));
                }
                out.extend(r);
            }
            Ok(out)
        }
    }

    struct Parser<'a> {
        s: &'a [u8],
        at: usize,
    }

    impl Parser<'_> {
        fn skip(&mut self) {
            while self.at < self.s.len() && self.s[self.at].is_ascii_whitespace() {
                self.at += 1;
            }
        }
        fn peek(&mut self) -> Option<u8> {
            self.skip();
            self.s.get(self.at).copied()
        }
        fn expect(&mut self, c: u8) -> R<()> {
            if self.peek() == Some(c) {
                self.at += 1;
                Ok(())
            } else {
                Err(format!("expected `{}` at byte {}", c as char, self.at))
            }
        }
        /// Values separated by commas up to `close` (a trailing comma allowed).
        fn sequence<T>(&mut self, close: u8, mut item: impl FnMut(&mut Self) -> R<T>) -> R<Vec<T>> {
            let mut out = Vec::new();
            loop {
                if self.peek() == Some(close) {
                    self.at += 1;
                    return Ok(out);
                }
                out.push(item(self)?);
                if self.peek() == Some(b',') {
                    self.at += 1;
                } else {
                    self.expect(close)?;
                    return Ok(out);
                }
            }
        }
        fn atom(&mut self) -> String {
            let start = self.at;
            while self.at < self.s.len() && !b" \t\n,:{}()[]\"".contains(&self.s[self.at]) {
                self.at += 1;
            }
            String::from_utf8_lossy(&self.s[start..self.at]).into_owned()
        }
        fn value(&mut self) -> R<Value> {
            match self.peek() {
                None => Err("unexpected end".into()),
                Some(b'[') => {
                    self.at += 1;
                    Ok(Value::List(self.sequence(b']', Self::value)?))
                }
                Some(b'(') => {
                    self.at += 1;
                    Ok(Value::Tuple(
                        String::new(),
                        self.sequence(b')', Self::value)?,
                    ))
                }
                Some(b'"') => {
                    self.at += 1;
                    while self.at < self.s.len() && self.s[self.at] != b'"' {
                        self.at += if self.s[self.at] == b'\\' { 2 } else { 1 };
                    }
                    self.expect(b'"')?;
                    Ok(Value::Str)
                }
                Some(_) => {
                    let name = self.atom();
                    if name.is_empty() {
                        return Err(format!(
                            "unexpected `{}` at byte {}",
                            self.s[self.at] as char, self.at
                        ));
                    }
                    match self.peek() {
                        Some(b'{') => {
                            self.at += 1;
                            let fields = self.sequence(b'}', |p| {
                                p.skip();
                                let f = p.atom();
                                p.expect(b':')?;
                                Ok((f, p.value()?))
                            })?;
                            Ok(Value::Struct(name, fields))
                        }
                        Some(b'(') => {
                            self.at += 1;
                            Ok(Value::Tuple(name, self.sequence(b')', Self::value)?))
                        }
                        _ => Ok(Value::Atom(name)),
                    }
                }
            }
        }
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn reads_nested_debug_text_exactly() {
            let v = parse(
                r#"A { x: -1.5e-7, s: "a \"b\"", t: Some(B(0.1)), l: [[1.0, 2.0]], e: Unit }"#,
            )
            .unwrap();
            assert_eq!(v.field("x").unwrap().number().unwrap(), -1.5e-7);
            assert_eq!(
                v.field("t")
                    .unwrap()
                    .only()
                    .unwrap()
                    .only()
                    .unwrap()
                    .number()
                    .unwrap(),
                0.1
            );
            assert_eq!(v.field("l").unwrap().rows(2).unwrap(), vec![1.0, 2.0]);
            assert_eq!(v.field("e").unwrap().name(), "Unit");
        }

        #[test]
        fn rejects_what_it_does_not_know_with_the_reason() {
            assert!(parse("A { x: 1.0").unwrap_err().contains("expected"));
            let v = parse("A { x: [1.0] }").unwrap();
            assert!(v.field("y").err().unwrap().contains("no field `y`"));
            assert!(v.field("x").unwrap().rows(3).is_err());
        }
    }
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

/// f64 components per lane of the twin kernel's inputs and outputs.
pub const TWIN_INPUTS: usize = 58;
pub const TWIN_OUTPUTS: usize = 41;

fn twin_components(x: &TwinInput) -> Vec<f64> {
    let mut out = Vec::with_capacity(TWIN_INPUTS);
    out.extend([x.airfoil as f64, x.config as f64]);
    out.extend(pack_section_geometry(&x.geometry));
    out.extend(x.v_rel_b.iter());
    out.extend(x.omega_b.iter());
    out.extend(bytemuck::cast_slice::<AeroState, f64>(
        std::slice::from_ref(&x.state),
    ));
    out.push(x.dt_s);
    out.extend([x.airwake as f64, x.t_s]);
    out.extend(x.point_m.iter());
    for r in 0..3 {
        for c in 0..3 {
            out.push(x.rotation_si[(r, c)]);
        }
    }
    out.extend(x.attitude_rad.iter());
    out.extend([
        x.exp,
        x.log,
        x.pow.0,
        x.pow.1,
        x.atan2.0,
        x.atan2.1,
        x.sin_cos,
        x.sqrt,
        x.alpha_rad,
        x.mach,
    ]);
    debug_assert_eq!(out.len(), TWIN_INPUTS);
    out
}

fn twin_output(o: &[f64]) -> TwinOutput {
    let v3 = |i: usize| Vec3::new(o[i], o[i + 1], o[i + 2]);
    TwinOutput {
        loads: SectionLoads {
            force_per_length_n_m: v3(0),
            moment_per_length_nm_m: v3(3),
            alpha_rad: o[6],
            mach: o[7],
            cl: o[8],
            cd: o[9],
            cm: o[10],
        },
        state: *bytemuck::from_bytes(bytemuck::cast_slice(&o[11..28])),
        airwake_velocity: v3(28),
        exp: o[31],
        log: o[32],
        pow: o[33],
        atan2: o[34],
        sin_cos: (o[35], o[36]),
        sqrt: o[37],
        coefficients: Coefficients {
            cl: o[38],
            cd: o[39],
            cm: o[40],
        },
    }
}

/// The compiled `aero_twin` pipeline (`shaders/aero_twin.wgsl`).
pub struct AeroTwinKernel {
    pipeline: wgpu::ComputePipeline,
}

impl AeroTwinKernel {
    pub fn new(ctx: &GpuContext) -> Result<AeroTwinKernel> {
        let source = shader_source(&[&aero_source(), AERO_TWIN_WGSL]);
        Ok(AeroTwinKernel {
            pipeline: ctx.compute_pipeline("aero_twin", &source, "aero_twin")?,
        })
    }

    /// Runs every lane on the GPU against the packed blocks in `aero_data`.
    pub fn evaluate(
        &self,
        ctx: &GpuContext,
        aero_data: &[f64],
        inputs: &[TwinInput],
    ) -> Result<Vec<TwinOutput>> {
        let chunk = ctx.max_lanes(TWIN_INPUTS);
        let data = ctx.upload_f64("aero_twin data", aero_data);
        let mut outputs = Vec::with_capacity(inputs.len());
        for part in inputs.chunks(chunk) {
            let lanes = part.len();
            let mut soa = vec![0.0; TWIN_INPUTS * lanes];
            for (l, x) in part.iter().enumerate() {
                for (k, v) in twin_components(x).into_iter().enumerate() {
                    soa[k * lanes + l] = v;
                }
            }
            let params = ctx.upload_params("aero_twin params", [lanes as u32, 0, 0, 0]);
            let input = ctx.upload_f64("aero_twin inputs", &soa);
            let output = ctx.output_f64("aero_twin outputs", TWIN_OUTPUTS * lanes);
            ctx.dispatch(&self.pipeline, &[&params, &data, &input, &output], lanes)?;
            let out = ctx.read_f64(&output)?;
            outputs.extend((0..lanes).map(|l| {
                let lane: Vec<f64> = (0..TWIN_OUTPUTS).map(|k| out[k * lanes + l]).collect();
                twin_output(&lane)
            }));
        }
        Ok(outputs)
    }
}
