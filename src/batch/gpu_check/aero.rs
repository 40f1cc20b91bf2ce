//! The WGSL twins of the blade-element aerodynamics (`shaders/aero.wgsl`), the airwake and its
//! turbulence (`shaders/airwake.wgsl`) and the f64 elementary functions (`shaders/math.wgsl`)
//! against their Rust functions on random lanes: the loads, coefficients and updated
//! `AeroState` of `section_loads` and every `Airwake::velocity` within 1e-12 relative
//! (`|gpu − cpu| ≤ 1e-12·max(1, |cpu|)`, |cpu| of a vector its largest component), the math
//! functions within a few ulp of Rust's `f64` methods.

use super::{Agreement, Lcg};
use crate::batch::gpu::aero::{
    pack_aero_config, pack_airfoil, pack_airwake, AeroTwinKernel, TwinInput, TwinOutput,
};
use crate::batch::gpu::GpuContext;
use crate::error::{Error, Result};
use crate::input::airfoil::parse_airfoil_table;
use crate::input::environment::AirwakeSpec;
use crate::input::SourceMap;
use crate::physics::aero::{
    section_loads, AeroConfig, AeroModel, AeroState, Airfoil, CmReverseFit, DynamicPressure,
    FitOptions, LbConstants, SectionGeometry, V_MIN_M_S,
};
use crate::physics::airwake::Airwake;
use crate::physics::linalg::Vec3;
use crate::physics::ship_motion::ShipState;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

/// IATR radius, m (Table 9.4): the scale of the airwake sample points.
const R: f64 = 1.53972;
/// Lanes per aero twin dispatch.
pub const AERO_TWIN_LANES: usize = 4096;
/// Loads, coefficients, states and airwake velocities.
const TOLERANCE: f64 = 1e-12;
/// The math functions against Rust's, relative (a few ulp).
const MATH_TOLERANCE: f64 = 1e-15;

/// A table over `alpha_start..alpha_start + 360` degrees every `step`, at the given Mach numbers.
pub fn synthetic_airfoil_table(
    name: &str,
    alpha_start: f64,
    step: f64,
    machs: &[f64],
) -> Result<Airfoil> {
    let mut text = String::from("# synthetic\nalpha_deg,mach,cl,cd,cm\n");
    let n = (360.0 / step).round() as usize;
    for &m in machs {
        for k in 0..=n {
            let a = alpha_start + k as f64 * step;
            let r = a.to_radians();
            let stall = if a.abs() < 14.0 {
                5.7 * r
            } else {
                1.1 * (2.0 * r).sin()
            };
            let cl = stall * (1.0 - 0.3 * m);
            let cd = 1.03 - 1.02 * (2.0 * r).cos() + 0.01 * m;
            let cm = -0.12 * r.sin() + 0.01 * m;
            text.push_str(&format!("{a},{m},{cl},{cd},{cm}\n"));
        }
    }
    Ok(Airfoil::Table(Arc::new(parse_airfoil_table(
        Path::new(name),
        &text,
    )?)))
}

fn airfoils() -> Result<Vec<Airfoil>> {
    let options = FitOptions {
        cd0: 0.0,
        reverse_lift_end_deg: 199.0,
        cm_reverse_fit: CmReverseFit::Literal,
    };
    Ok(vec![
        Airfoil::Naca0012(FitOptions::default()),
        Airfoil::Naca0012(options),
        Airfoil::Naca64a010(FitOptions::default()),
        Airfoil::Naca64a010(options),
        synthetic_airfoil_table("symmetric.csv", -180.0, 5.0, &[0.2, 0.5, 0.75])?,
        synthetic_airfoil_table("circle.csv", 0.0, 2.0, &[0.3])?,
    ])
}

fn configs() -> Vec<AeroConfig> {
    let mut out = Vec::new();
    for kind in [
        AeroModel::QuasiSteady,
        AeroModel::Unsteady,
        AeroModel::LeishmanBeddoes,
    ] {
        for dynamic_pressure in [DynamicPressure::Full, DynamicPressure::InPlane] {
            for noncirculatory in [false, true] {
                for spanwise_drag_moment in [false, true] {
                    out.push(AeroConfig {
                        kind,
                        density_factor: if noncirculatory { 1.28 } else { 1.0 },
                        dynamic_pressure,
                        noncirculatory,
                        spanwise_drag_moment,
                        lb: LbConstants::default(),
                    });
                }
            }
        }
    }
    // L-B with a given C_N1, the 0.45 vortex clock, another moment exponent and passage time.
    for noncirculatory in [false, true] {
        out.push(AeroConfig {
            kind: AeroModel::LeishmanBeddoes,
            noncirculatory,
            lb: LbConstants {
                cn1: Some(0.9),
                tau_v_rate: 0.45,
                m: 1.5,
                t_vl: 5.0,
                ..LbConstants::default()
            },
            ..AeroConfig::default()
        });
    }
    out
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentOnly {
    environment: AirwakeSpec,
}

fn build_airwake(dir: &Path, text: &str) -> Result<Airwake> {
    let path = dir.join("case.toml");
    let (case, src) = SourceMap::parse::<EnvironmentOnly>(&path, text)?;
    case.environment.build(&src, "environment", R)
}

const TURBULENCE: &str = "\n[environment.turbulence]\nseed = 11\nduration_s = 3\n";

/// Every model, with and without turbulence; grids from sampled airwakes written to `dir`.
fn airwakes(dir: &Path) -> Result<Vec<(String, Airwake)>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    let sampled = build_airwake(
        dir,
        "[environment]\nmodel = \"crossflow\"\nwind_kn = 30\nwod_deg = 90\n",
    )?;
    let ship = ShipState {
        attitude_rad: Vec3::new(0.05, 0.0, 0.1),
        ..ShipState::default()
    };
    let axes = [(-2.0, 0.25, 17), (-1.8, 0.3, 13), (-0.5, 0.2, 6)];
    let write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| Error::output(&path, e))
    };
    write("wake.csv", sampled.grid_csv(axes, &ship, "test grid"))?;
    let flat = [(-2.0, 0.5, 9), (-2.0, 0.4, 11), (0.0, 1.0, 1)];
    write("flat.csv", sampled.grid_csv(flat, &ship, "one z level"))?;
    let models = [
        "model = \"horizontal\"\nwind_kn = 30\nwod_deg = 30\nship_speed_kn = 5",
        "model = \"constant\"\nwind_kn = 25\nwod_deg = 300\ngust_factor = 0.3",
        "model = \"step\"\nwind_kn = 40\nwod_deg = 120",
        "model = \"step\"\nwind_kn = 40\nwod_deg = 200\nstep_shape = \"antisymmetric\"",
        "model = \"linear\"\nwind_kn = 45\nwod_deg = 270",
        // The onset spans much of the twin's 0–100 s sample times.
        "model = \"linear\"\nwind_kn = 45\nwod_deg = 270\nwind_onset_s = 60",
        "model = \"ship_linear\"\nwind_kn = 35\nwod_deg = 80\nship_speed_kn = 3",
        "model = \"ship_linear\"\nwind_kn = 35\nwod_deg = 250\ngust_weight = \"literal_eq_9_16\"",
        "model = \"crossflow\"\nwind_kn = 30\nwod_deg = 90",
        "model = \"crossflow\"\nwind_kn = 50\nwod_deg = 265\nship_speed_kn = 4\n[environment.crossflow]\ndeck_roll_deg = 5\nhub_offset_m = 0.2\nbubble_growth = 0.3",
        "model = \"grid\"\nwind_kn = 30\nwod_deg = 90\n[environment.grid]\nfile = \"wake.csv\"",
        "model = \"grid\"\nwind_kn = 30\nwod_deg = 90\nwind_onset_s = 30\n[environment.grid]\nfile = \"wake.csv\"",
        "model = \"grid\"\nwind_kn = 20\nwod_deg = 45\n[environment.grid]\nfile = \"flat.csv\"\nvelocity = \"absolute\"\nhub_position_m = [0.1, -0.2, 0.3]",
    ];
    let mut out = Vec::new();
    for m in models {
        let name = m.replace('\n', ", ");
        let text = format!("[environment]\n{m}\n");
        out.push((name.clone(), build_airwake(dir, &text)?));
        // Tables come last in TOML: insert the turbulence table before a sub-table.
        let turbulent = match text.find("\n[environment.") {
            Some(at) => format!("{}{TURBULENCE}{}", &text[..at], &text[at..]),
            None => format!("{text}{TURBULENCE}"),
        };
        out.push((
            format!("{name} + turbulence"),
            build_airwake(dir, &turbulent)?,
        ));
    }
    out.push((
        "still air + turbulence".into(),
        build_airwake(
            dir,
            &format!("[environment]\nmodel = \"horizontal\"\nwind_kn = 0\n{TURBULENCE}"),
        )?,
    ));
    Ok(out)
}

/// The packed blocks of every airfoil, model option set and airwake the aero twins draw from,
/// and their offsets.
pub struct AeroTwinData {
    values: Vec<f64>,
    airfoils: Vec<(usize, Airfoil)>,
    configs: Vec<(usize, AeroConfig)>,
    airwakes: Vec<(usize, String, Airwake)>,
}

/// A random history that the section's state could hold after some steps.
fn random_history(rng: &mut Lcg, v: f64, alpha: f64) -> AeroState {
    let flag = |rng: &mut Lcg| if rng.next() > 0.0 { 1.0 } else { 0.0 };
    AeroState {
        started: 1.0,
        v_flow_prev: v * (1.0 + 0.1 * rng.next()),
        w_prev: v * alpha.sin() + 2.0 * rng.next(),
        x_lag: 0.5 * rng.next(),
        y_lag: 0.5 * rng.next(),
        w0_prev: v * rng.next(),
        pitch_rate_prev: 10.0 * rng.next(),
        alpha_prev: alpha + 0.05 * rng.next(),
        cn_prev: 1.5 * rng.next(),
        d_p: 0.2 * rng.next(),
        f_prev: rng.uniform(0.0, 1.0),
        d_f: 0.2 * rng.next(),
        cv_prev: 0.5 * rng.next(),
        cn_vortex: 0.5 * rng.next(),
        tau_v: rng.uniform(0.0, 10.0),
        le_separated: flag(rng),
        fully_separated: flag(rng),
    }
}

/// Lane `l`'s inputs: one section_loads call (cycling through the configs and airfoils), one
/// airwake call, math and curve arguments.
fn lane(rng: &mut Lcg, l: usize, d: &AeroTwinData) -> TwinInput {
    let (config, _) = d.configs[l % d.configs.len()];
    let (airfoil, _) = d.airfoils[(l / d.configs.len()) % d.airfoils.len()];
    let (airwake, _, _) = d.airwakes[l % d.airwakes.len()];
    let chord = rng.uniform(0.05, 0.6);
    let quarter = 0.3 * chord * rng.next();
    let geometry = SectionGeometry {
        chord_m: chord,
        quarter_chord_m: quarter,
        three_quarter_chord_m: quarter - 0.5 * chord * rng.uniform(0.8, 1.2),
        air_density_kg_m3: rng.uniform(1.0, 1.3),
        speed_of_sound_m_s: rng.uniform(330.0, 345.0),
    };
    // In-plane speed: mostly 5…270 m/s (Mach ≲ 0.8); every 16th lane below or near V_MIN.
    let v23 = if l % 16 == 3 {
        rng.uniform(0.0, 2.0 * V_MIN_M_S)
    } else {
        rng.uniform(5.0, 270.0)
    };
    // α over the full circle, or near 0 or 180° (attached forward and reverse flow).
    let alpha = match l % 3 {
        0 => PI * rng.next(),
        1 => 0.3 * rng.next(),
        _ => PI + 0.3 * rng.next(),
    };
    let v_app = Vec3::new(
        0.4 * v23 * rng.next(),
        -v23 * alpha.cos(),
        v23 * alpha.sin(),
    );
    let omega_b = Vec3::new(20.0 * rng.next(), 5.0 * rng.next(), 5.0 * rng.next());
    let y34 = Vec3::new(0.0, geometry.three_quarter_chord_m, 0.0);
    let v_rel_b = -v_app - omega_b.cross(&y34);
    let first = l.is_multiple_of(5);
    let state = if first {
        AeroState::default()
    } else {
        random_history(rng, v_app.norm(), alpha)
    };
    let dt_s = if first && l.is_multiple_of(2) {
        0.0
    } else {
        rng.uniform(1e-4, 2e-3)
    };
    let attitude = Vec3::new(0.3 * rng.next(), 0.2 * rng.next(), PI * rng.next());
    let ship = ShipState {
        attitude_rad: attitude,
        ..ShipState::default()
    };
    let span = |rng: &mut Lcg, s: f64| s * rng.next();
    TwinInput {
        airfoil,
        config,
        airwake,
        geometry,
        v_rel_b,
        omega_b,
        state,
        dt_s,
        t_s: rng.uniform(0.0, 100.0),
        point_m: Vec3::new(span(rng, 1.3 * R), span(rng, 1.3 * R), span(rng, 0.4)),
        rotation_si: ship.rotation_si(),
        attitude_rad: attitude,
        exp: if l.is_multiple_of(2) {
            rng.uniform(-745.0, 709.7)
        } else {
            40.0 * rng.next()
        },
        log: if l.is_multiple_of(2) {
            10f64.powf(300.0 * rng.next())
        } else {
            1.0 + 1e-3 * rng.next()
        },
        pow: match l % 7 {
            0 => (0.0, rng.uniform(0.5, 8.0)),
            1 => (rng.uniform(0.0, 30.0), 0.0),
            _ => (rng.uniform(0.0, 30.0), rng.uniform(0.0, 10.0)),
        },
        atan2: match l % 11 {
            0 => (0.0, rng.next()),
            1 => (rng.next(), 0.0),
            _ => (
                rng.next() * 10f64.powf(20.0 * rng.next()),
                rng.next() * 10f64.powf(20.0 * rng.next()),
            ),
        },
        sin_cos: if l.is_multiple_of(2) {
            1e5 * rng.next()
        } else {
            4.0 * rng.next()
        },
        sqrt: 10f64.powf(300.0 * rng.next()),
        alpha_rad: 2.0 * PI * rng.next(),
        mach: rng.uniform(0.0, 0.9),
    }
}

/// The coverage entry of a Leishman–Beddoes lane whose leading-edge separation flag switched.
const LB_SWITCH: &str = "L-B LE separation flag switched";

/// Random lanes through the kernel: the inputs, the GPU's outputs and its wall time.
type TwinRun = (Vec<TwinInput>, Vec<TwinOutput>, f64);

fn vmax(v: &Vec3) -> f64 {
    v.amax().max(1.0)
}

fn state_fields(s: &AeroState) -> &[f64] {
    bytemuck::cast_slice(std::slice::from_ref(s))
}

const STATE_FIELDS: [&str; 17] = [
    "started",
    "v_flow_prev",
    "w_prev",
    "x_lag",
    "y_lag",
    "w0_prev",
    "pitch_rate_prev",
    "alpha_prev",
    "cn_prev",
    "d_p",
    "f_prev",
    "d_f",
    "cv_prev",
    "cn_vortex",
    "tau_v",
    "le_separated",
    "fully_separated",
];

impl AeroTwinData {
    /// Every airfoil, model option set and airwake model (with and without turbulence) the
    /// twins draw from; the grid airwakes' files are written to `scratch_dir`, which is left
    /// for the caller to remove.
    pub fn new(scratch_dir: &Path) -> Result<AeroTwinData> {
        let mut values = Vec::new();
        let mut place = |block: Vec<f64>| {
            let at = values.len();
            values.extend(block);
            at
        };
        let airfoils = airfoils()?
            .into_iter()
            .map(|a| Ok((place(pack_airfoil(&a)?), a)))
            .collect::<Result<_>>()?;
        let configs = configs()
            .into_iter()
            .map(|c| (place(pack_aero_config(&c)), c))
            .collect();
        let airwakes = airwakes(scratch_dir)?
            .into_iter()
            .map(|(n, w)| Ok((place(pack_airwake(&w)?), n, w)))
            .collect::<Result<_>>()?;
        Ok(AeroTwinData {
            values,
            airfoils,
            configs,
            airwakes,
        })
    }

    /// The airwakes by name.
    pub fn airwakes(&self) -> impl Iterator<Item = (&str, &Airwake)> {
        self.airwakes.iter().map(|(_, n, w)| (n.as_str(), w))
    }

    fn airfoil_at(&self, offset: usize) -> Option<&Airfoil> {
        self.airfoils.iter().find(|a| a.0 == offset).map(|a| &a.1)
    }

    fn config_at(&self, offset: usize) -> Option<&AeroConfig> {
        self.configs.iter().find(|c| c.0 == offset).map(|c| &c.1)
    }

    fn run(&self, ctx: &GpuContext, kernel: &AeroTwinKernel, seed: u64) -> Result<TwinRun> {
        let mut rng = Lcg(seed);
        let inputs: Vec<TwinInput> = (0..AERO_TWIN_LANES)
            .map(|l| lane(&mut rng, l, self))
            .collect();
        let start = std::time::Instant::now();
        let outputs = kernel.evaluate(ctx, &self.values, &inputs)?;
        Ok((inputs, outputs, start.elapsed().as_secs_f64()))
    }

    fn agreement(name: &str, run: &TwinRun) -> Agreement {
        let mut a = Agreement::new(name, run.0.len());
        a.gpu_seconds = run.2;
        if run.1.len() != run.0.len() {
            a.fail(format!(
                "{} of {} lanes came back",
                run.1.len(),
                run.0.len()
            ));
        }
        a
    }

    /// `section_loads` for every model, option set and airfoil, attached, stalled, reverse
    /// and below V_MIN, on a first and a later call; the coverage lists what the lanes hit.
    pub fn check_section_loads(
        &self,
        ctx: &GpuContext,
        kernel: &AeroTwinKernel,
        seed: u64,
    ) -> Result<Agreement> {
        let run = self.run(ctx, kernel, seed)?;
        let mut agreement = Self::agreement("section loads (aero.wgsl)", &run);
        let mut seen = BTreeMap::new();
        for (l, (x, g)) in run.0.iter().zip(&run.1).enumerate() {
            let (Some(config), Some(airfoil)) =
                (self.config_at(x.config), self.airfoil_at(x.airfoil))
            else {
                agreement.fail(format!("lane {l}: no airfoil or config at its offsets"));
                continue;
            };
            let mut state = x.state;
            let cpu = section_loads(
                config,
                airfoil,
                &x.geometry,
                x.v_rel_b,
                x.omega_b,
                &mut state,
                x.dt_s,
            );
            let model = config.kind.name();
            // The loads' unit is the load of a unit coefficient, q·c and q·c² (their
            // coefficients are compared with max(1, |C|)): near α = ±180° C_l = 0.1(α° − 180)
            // takes the last-bit difference of atan2 relative to 1, not to the small C_l.
            let rho = x.geometry.air_density_kg_m3 * config.density_factor;
            let q_c =
                0.5 * rho * (cpu.mach * x.geometry.speed_of_sound_m_s).powi(2) * x.geometry.chord_m;
            let f = vmax(&cpu.force_per_length_n_m).max(q_c);
            // m1 = m_c/4 + y_c/4·f3 may cancel: its scale is also the larger term.
            let y4_f3 = (x.geometry.quarter_chord_m * cpu.force_per_length_n_m.z).abs();
            let m = vmax(&cpu.moment_per_length_nm_m)
                .max(q_c * x.geometry.chord_m)
                .max(y4_f3);
            agreement.check_all(
                &format!("{model} force"),
                l,
                g.loads.force_per_length_n_m.as_slice(),
                cpu.force_per_length_n_m.as_slice(),
                f,
                TOLERANCE,
            );
            agreement.check_all(
                &format!("{model} moment"),
                l,
                g.loads.moment_per_length_nm_m.as_slice(),
                cpu.moment_per_length_nm_m.as_slice(),
                m,
                TOLERANCE,
            );
            for (what, gv, cv) in [
                ("alpha", g.loads.alpha_rad, cpu.alpha_rad),
                ("mach", g.loads.mach, cpu.mach),
                ("cl", g.loads.cl, cpu.cl),
                ("cd", g.loads.cd, cpu.cd),
                ("cm", g.loads.cm, cpu.cm),
            ] {
                agreement.check(&format!("{model} {what}"), l, gv, cv, 1.0, TOLERANCE);
            }
            for ((name, gv), cv) in STATE_FIELDS
                .iter()
                .zip(state_fields(&g.state))
                .zip(state_fields(&state))
            {
                agreement.check(
                    &format!("{model} state.{name}"),
                    l,
                    *gv,
                    *cv,
                    1.0,
                    TOLERANCE,
                );
            }
            let regime = if cpu.mach == 0.0 && cpu.cl == 0.0 {
                "below V_MIN"
            } else if cpu.alpha_rad.abs() > 0.5 * PI {
                "reverse"
            } else if cpu.alpha_rad.abs() > 0.3 {
                "stalled"
            } else {
                "attached"
            };
            let history = if x.state.started > 0.5 {
                "later"
            } else {
                "first"
            };
            *seen
                .entry(format!("{model}, {regime}, {history} call"))
                .or_insert(0) += 1;
            if config.kind == AeroModel::LeishmanBeddoes
                && state.le_separated != x.state.le_separated
            {
                *seen.entry(LB_SWITCH.into()).or_insert(0) += 1;
            }
        }
        // Every model in attached, stalled and reverse flow and below V_MIN, on a first and on a
        // later call, and the L-B leading-edge separation switching.
        let wanted = 3 * 4 * 2;
        let combinations = seen.keys().filter(|k| k.ends_with(" call")).count();
        if combinations < wanted {
            agreement.fail(format!(
                "the lanes covered {combinations} of the {wanted} model × regime × call cases"
            ));
        }
        if !seen.contains_key(LB_SWITCH) {
            agreement.fail(format!("no lane had the {LB_SWITCH}"));
        }
        agreement.coverage = seen.into_iter().collect();
        Ok(agreement)
    }

    /// `Airwake::velocity` of every airwake model, with and without turbulence.
    pub fn check_airwake(
        &self,
        ctx: &GpuContext,
        kernel: &AeroTwinKernel,
        seed: u64,
    ) -> Result<Agreement> {
        let run = self.run(ctx, kernel, seed)?;
        let mut agreement = Self::agreement("airwake velocity (airwake.wgsl)", &run);
        for (l, (x, g)) in run.0.iter().zip(&run.1).enumerate() {
            let Some((_, name, wake)) = self.airwakes.iter().find(|w| w.0 == x.airwake) else {
                agreement.fail(format!("lane {l}: no airwake at its offset"));
                continue;
            };
            let ship = ShipState {
                attitude_rad: x.attitude_rad,
                ..ShipState::default()
            };
            let cpu = wake.velocity(x.t_s, &x.point_m, &ship);
            agreement.check_all(
                name,
                l,
                g.airwake_velocity.as_slice(),
                cpu.as_slice(),
                vmax(&cpu),
                TOLERANCE,
            );
        }
        let names: Vec<&str> = self.airwakes().map(|(n, _)| n).collect();
        agreement.require_quantities(&names);
        Ok(agreement)
    }

    /// `Airfoil::coefficients` of every airfoil over the circle of α and the Mach range.
    pub fn check_static_curves(
        &self,
        ctx: &GpuContext,
        kernel: &AeroTwinKernel,
        seed: u64,
    ) -> Result<Agreement> {
        let run = self.run(ctx, kernel, seed)?;
        let mut agreement = Self::agreement("static airfoil curves (aero.wgsl)", &run);
        for (l, (x, g)) in run.0.iter().zip(&run.1).enumerate() {
            let Some(airfoil) = self.airfoil_at(x.airfoil) else {
                agreement.fail(format!("lane {l}: no airfoil at its offset"));
                continue;
            };
            let c = airfoil.coefficients(x.alpha_rad, x.mach);
            let name = airfoil.name();
            for (what, gv, cv) in [
                ("cl", g.coefficients.cl, c.cl),
                ("cd", g.coefficients.cd, c.cd),
                ("cm", g.coefficients.cm, c.cm),
            ] {
                agreement.check(&format!("{name} {what}"), l, gv, cv, 1.0, TOLERANCE);
            }
        }
        Ok(agreement)
    }

    /// The f64 elementary functions of `math.wgsl` (lavapipe's own return garbage) against
    /// Rust's, to a few ulp.
    pub fn check_math(
        &self,
        ctx: &GpuContext,
        kernel: &AeroTwinKernel,
        seed: u64,
    ) -> Result<Agreement> {
        let run = self.run(ctx, kernel, seed)?;
        let mut agreement = Self::agreement("f64 math (math.wgsl)", &run);
        let tiny = f64::MIN_POSITIVE;
        let tol = MATH_TOLERANCE;
        for (l, (x, g)) in run.0.iter().zip(&run.1).enumerate() {
            agreement.check("exp", l, g.exp, x.exp.exp(), tiny, tol);
            agreement.check("ln", l, g.log, x.log.ln(), tiny, tol);
            let (px, py) = x.pow;
            // e^(y ln x): the error of y·ln x is amplified by |y ln x|.
            let amplification = 1.0 + (py * px.ln()).abs().min(1e3);
            agreement.check("powf", l, g.pow, px.powf(py), tiny, tol * amplification);
            let (ay, ax) = x.atan2;
            agreement.check("atan2", l, g.atan2, ay.atan2(ax), tiny, tol);
            let (s, c) = x.sin_cos.sin_cos();
            agreement.check("sin", l, g.sin_cos.0, s, 1.0, tol);
            agreement.check("cos", l, g.sin_cos.1, c, 1.0, tol);
            // sqrt is correctly rounded: one ulp.
            agreement.check("sqrt", l, g.sqrt, x.sqrt.sqrt(), tiny, 2.3e-16);
        }
        agreement.require_quantities(&["exp", "ln", "powf", "atan2", "sin", "cos", "sqrt"]);
        Ok(agreement)
    }
}
