//! The WGSL twins of the blade-element aerodynamics (`shaders/aero.wgsl`), the airwake and its
//! turbulence (`shaders/airwake.wgsl`) and the f64 elementary functions (`shaders/math.wgsl`)
//! equal their Rust functions on random inputs: the loads, coefficients and updated
//! `AeroState` of `section_loads` and every `Airwake::velocity` within 1e-12 relative
//! (`|gpu − cpu| ≤ 1e-12·max(1, |cpu|)`, |cpu| of a vector its largest component), the math
//! functions within a few ulp of Rust's `f64` methods. Skips without an f64 adapter unless
//! `BLADESAIL_REQUIRE_GPU=1`.

mod common;

use bladesail::batch::gpu::aero::{
    pack_aero_config, pack_airfoil, pack_airwake, AeroTwinKernel, TwinInput, TwinOutput,
    AIRWAKE_ONSET, AIRWAKE_TURBULENCE, GRID_COUNT, GRID_VALUES, TURBULENCE_DATA,
};
use bladesail::batch::gpu::GpuContext;
use bladesail::physics::aero::{
    section_loads, AeroConfig, AeroModel, AeroState, Airfoil, CmReverseFit, DynamicPressure,
    FitOptions, LbConstants, SectionGeometry, V_MIN_M_S,
};
use bladesail::physics::airwake::Airwake;
use bladesail::physics::linalg::Vec3;
use bladesail::physics::ship_motion::ShipState;
use bladesail::spec::environment::AirwakeSpec;
use bladesail::spec::SourceMap;
use common::Lcg;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::{Arc, OnceLock};

const R: f64 = 1.53972; // IATR radius, Table 9.4
const LANES: usize = 4096;

struct Fixture {
    ctx: GpuContext,
    kernel: AeroTwinKernel,
}

fn fixture() -> Option<&'static Fixture> {
    static FIXTURE: OnceLock<Option<Fixture>> = OnceLock::new();
    FIXTURE
        .get_or_init(|| {
            let ctx = GpuContext::for_tests()?;
            let start = std::time::Instant::now();
            let kernel = AeroTwinKernel::new(&ctx).expect("aero_twin compiles");
            eprintln!(
                "aero_twin pipeline built in {:.1} s",
                start.elapsed().as_secs_f64()
            );
            Some(Fixture { ctx, kernel })
        })
        .as_ref()
}

/// Worst `|gpu − cpu| / max(scale, |cpu|)` per quantity, with its values, and the failures.
#[derive(Default)]
struct Worst {
    worst: Vec<(String, f64, f64, f64)>,
    failures: Vec<String>,
}

impl Worst {
    /// Checks `gpu` against `cpu` within `tol · max(scale, |cpu|)`.
    fn check(&mut self, what: &str, lane: usize, gpu: f64, cpu: f64, scale: f64, tol: f64) {
        let s = cpu.abs().max(scale).max(f64::MIN_POSITIVE);
        let e = if gpu == cpu {
            0.0
        } else {
            (gpu - cpu).abs() / s
        };
        if e.is_nan() || e > tol {
            self.failures.push(format!(
                "{what}, lane {lane}: GPU {gpu:e} vs CPU {cpu:e} (relative {e:e} > {tol:e})"
            ));
        }
        match self.worst.iter_mut().find(|w| w.0 == what) {
            Some(w) if e > w.1 => *w = (what.into(), e, gpu, cpu),
            Some(_) => {}
            None => self.worst.push((what.into(), e, gpu, cpu)),
        }
    }
    /// Prints the worst errors and fails on any disagreement.
    fn finish(&self, title: &str) {
        eprintln!("{title}: worst relative errors");
        for (what, e, g, c) in &self.worst {
            eprintln!("  {what:<36} {e:.2e}  (GPU {g:e}, CPU {c:e})");
        }
        assert!(
            self.failures.is_empty(),
            "{} disagreements:\n{}",
            self.failures.len(),
            self.failures[..self.failures.len().min(40)].join("\n")
        );
    }
}

fn uniform(rng: &mut Lcg, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * 0.5 * (rng.next() + 1.0)
}

/// A table over `alpha_start..alpha_start + 360` degrees every `step`, at the given Mach numbers.
fn table(name: &str, alpha_start: f64, step: f64, machs: &[f64]) -> Airfoil {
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
    Airfoil::Table(Arc::new(
        bladesail::spec::airfoil::parse_airfoil_table(Path::new(name), &text)
            .expect("synthetic table parses"),
    ))
}

fn airfoils() -> Vec<Airfoil> {
    let options = FitOptions {
        cd0: 0.0,
        reverse_lift_end_deg: 199.0,
        cm_reverse_fit: CmReverseFit::Literal,
    };
    vec![
        Airfoil::Naca0012(FitOptions::default()),
        Airfoil::Naca0012(options),
        Airfoil::Naca64a010(FitOptions::default()),
        Airfoil::Naca64a010(options),
        table("symmetric.csv", -180.0, 5.0, &[0.2, 0.5, 0.75]),
        table("circle.csv", 0.0, 2.0, &[0.3]),
    ]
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
struct Case {
    environment: AirwakeSpec,
}

fn build_airwake(dir: &Path, text: &str) -> Airwake {
    let path = dir.join("case.toml");
    let (case, src) = SourceMap::parse::<Case>(&path, text).expect("airwake case parses");
    case.environment
        .build(&src, "environment", R)
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
}

const TURBULENCE: &str = "\n[environment.turbulence]\nseed = 11\nduration_s = 3\n";

/// Every model, with and without turbulence; grids from sampled airwakes written to `dir`.
fn airwakes(dir: &Path) -> Vec<(String, Airwake)> {
    std::fs::create_dir_all(dir).unwrap();
    let sampled = build_airwake(
        dir,
        "[environment]\nmodel = \"crossflow\"\nwind_kn = 30\nwod_deg = 90\n",
    );
    let ship = ShipState {
        attitude_rad: Vec3::new(0.05, 0.0, 0.1),
        ..ShipState::default()
    };
    let axes = [(-2.0, 0.25, 17), (-1.8, 0.3, 13), (-0.5, 0.2, 6)];
    std::fs::write(
        dir.join("wake.csv"),
        sampled.grid_csv(axes, &ship, "test grid"),
    )
    .unwrap();
    let flat = [(-2.0, 0.5, 9), (-2.0, 0.4, 11), (0.0, 1.0, 1)];
    std::fs::write(
        dir.join("flat.csv"),
        sampled.grid_csv(flat, &ship, "one z level"),
    )
    .unwrap();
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
        out.push((name.clone(), build_airwake(dir, &text)));
        // Tables come last in TOML: insert the turbulence table before a sub-table.
        let turbulent = match text.find("\n[environment.") {
            Some(at) => format!("{}{TURBULENCE}{}", &text[..at], &text[at..]),
            None => format!("{text}{TURBULENCE}"),
        };
        out.push((
            format!("{name} + turbulence"),
            build_airwake(dir, &turbulent),
        ));
    }
    out.push((
        "still air + turbulence".into(),
        build_airwake(
            dir,
            &format!("[environment]\nmodel = \"horizontal\"\nwind_kn = 0\n{TURBULENCE}"),
        ),
    ));
    out
}

/// The packed blocks of every airfoil, config and airwake, and their offsets.
struct Data {
    values: Vec<f64>,
    airfoils: Vec<(usize, Airfoil)>,
    configs: Vec<(usize, AeroConfig)>,
    airwakes: Vec<(usize, String, Airwake)>,
}

fn data() -> Data {
    let mut values = Vec::new();
    let mut place = |block: Vec<f64>| {
        let at = values.len();
        values.extend(block);
        at
    };
    let airfoils = airfoils()
        .into_iter()
        .map(|a| (place(pack_airfoil(&a).unwrap()), a))
        .collect();
    let configs = configs()
        .into_iter()
        .map(|c| (place(pack_aero_config(&c)), c))
        .collect();
    let dir = std::env::temp_dir().join(format!("bladesail-gpu-aero-{}", std::process::id()));
    let airwakes = airwakes(&dir)
        .into_iter()
        .map(|(n, w)| (place(pack_airwake(&w).unwrap()), n, w))
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    Data {
        values,
        airfoils,
        configs,
        airwakes,
    }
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
        f_prev: uniform(rng, 0.0, 1.0),
        d_f: 0.2 * rng.next(),
        cv_prev: 0.5 * rng.next(),
        cn_vortex: 0.5 * rng.next(),
        tau_v: uniform(rng, 0.0, 10.0),
        le_separated: flag(rng),
        fully_separated: flag(rng),
    }
}

/// Lane `l`'s inputs: one section_loads call (cycling through the configs and airfoils), one
/// airwake call, math and curve arguments.
fn lane(rng: &mut Lcg, l: usize, d: &Data) -> TwinInput {
    let (config, _) = d.configs[l % d.configs.len()];
    let (airfoil, _) = d.airfoils[(l / d.configs.len()) % d.airfoils.len()];
    let (airwake, _, _) = d.airwakes[l % d.airwakes.len()];
    let chord = uniform(rng, 0.05, 0.6);
    let quarter = 0.3 * chord * rng.next();
    let geometry = SectionGeometry {
        chord_m: chord,
        quarter_chord_m: quarter,
        three_quarter_chord_m: quarter - 0.5 * chord * uniform(rng, 0.8, 1.2),
        air_density_kg_m3: uniform(rng, 1.0, 1.3),
        speed_of_sound_m_s: uniform(rng, 330.0, 345.0),
    };
    // In-plane speed: mostly 5…270 m/s (Mach ≲ 0.8); every 16th lane below or near V_MIN.
    let v23 = if l % 16 == 3 {
        uniform(rng, 0.0, 2.0 * V_MIN_M_S)
    } else {
        uniform(rng, 5.0, 270.0)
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
        uniform(rng, 1e-4, 2e-3)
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
        t_s: uniform(rng, 0.0, 100.0),
        point_m: Vec3::new(span(rng, 1.3 * R), span(rng, 1.3 * R), span(rng, 0.4)),
        rotation_si: ship.rotation_si(),
        attitude_rad: attitude,
        exp: if l.is_multiple_of(2) {
            uniform(rng, -745.0, 709.7)
        } else {
            40.0 * rng.next()
        },
        log: if l.is_multiple_of(2) {
            10f64.powf(300.0 * rng.next())
        } else {
            1.0 + 1e-3 * rng.next()
        },
        pow: match l % 7 {
            0 => (0.0, uniform(rng, 0.5, 8.0)),
            1 => (uniform(rng, 0.0, 30.0), 0.0),
            _ => (uniform(rng, 0.0, 30.0), uniform(rng, 0.0, 10.0)),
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
        mach: uniform(rng, 0.0, 0.9),
    }
}

fn run(seed: u64) -> Option<(&'static Data, Vec<TwinInput>, Vec<TwinOutput>)> {
    let f = fixture()?;
    static DATA: OnceLock<Data> = OnceLock::new();
    let d = DATA.get_or_init(data);
    let mut rng = Lcg(seed);
    let inputs: Vec<TwinInput> = (0..LANES).map(|l| lane(&mut rng, l, d)).collect();
    let outputs = f
        .kernel
        .evaluate(&f.ctx, &d.values, &inputs)
        .expect("aero_twin runs");
    Some((d, inputs, outputs))
}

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

#[test]
fn section_loads_twin_agrees_for_every_model_option_and_airfoil() {
    let Some((d, inputs, outputs)) = run(0x5eed_a3e0) else {
        return;
    };
    let mut worst = Worst::default();
    let mut seen = std::collections::BTreeMap::new();
    for (l, (x, g)) in inputs.iter().zip(&outputs).enumerate() {
        let config = &d.configs.iter().find(|c| c.0 == x.config).unwrap().1;
        let airfoil = &d.airfoils.iter().find(|a| a.0 == x.airfoil).unwrap().1;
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
        // The loads' unit is the load of a unit coefficient, q·c and q·c² (their coefficients are
        // compared with max(1, |C|)): near α = ±180° C_l = 0.1(α° − 180) takes the last-bit
        // difference of atan2 relative to 1, not to the small C_l.
        let rho = x.geometry.air_density_kg_m3 * config.density_factor;
        let q_c =
            0.5 * rho * (cpu.mach * x.geometry.speed_of_sound_m_s).powi(2) * x.geometry.chord_m;
        let f = vmax(&cpu.force_per_length_n_m).max(q_c);
        // m1 = m_c/4 + y_c/4·f3 may cancel: its scale is also the larger term.
        let y4_f3 = (x.geometry.quarter_chord_m * cpu.force_per_length_n_m.z).abs();
        let m = vmax(&cpu.moment_per_length_nm_m)
            .max(q_c * x.geometry.chord_m)
            .max(y4_f3);
        for i in 0..3 {
            let gf = g.loads.force_per_length_n_m[i];
            worst.check(
                &format!("{model} force"),
                l,
                gf,
                cpu.force_per_length_n_m[i],
                f,
                1e-12,
            );
            let gm = g.loads.moment_per_length_nm_m[i];
            worst.check(
                &format!("{model} moment"),
                l,
                gm,
                cpu.moment_per_length_nm_m[i],
                m,
                1e-12,
            );
        }
        for (what, gv, cv) in [
            ("alpha", g.loads.alpha_rad, cpu.alpha_rad),
            ("mach", g.loads.mach, cpu.mach),
            ("cl", g.loads.cl, cpu.cl),
            ("cd", g.loads.cd, cpu.cd),
            ("cm", g.loads.cm, cpu.cm),
        ] {
            worst.check(&format!("{model} {what}"), l, gv, cv, 1.0, 1e-12);
        }
        for ((name, gv), cv) in STATE_FIELDS
            .iter()
            .zip(state_fields(&g.state))
            .zip(state_fields(&state))
        {
            worst.check(&format!("{model} state.{name}"), l, *gv, *cv, 1.0, 1e-12);
        }
        // What the lanes covered.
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
        if config.kind == AeroModel::LeishmanBeddoes && state.le_separated != x.state.le_separated {
            *seen
                .entry("L-B LE separation flag switched".into())
                .or_insert(0) += 1;
        }
    }
    eprintln!("lanes per case: {seen:#?}");
    worst.finish("section_loads");
    assert!(
        seen.len() >= 3 * 4 * 2,
        "every model × regime × history: {seen:?}"
    );
    assert!(seen.contains_key("L-B LE separation flag switched"));
}

#[test]
fn airwake_twin_agrees_for_every_model_with_and_without_turbulence() {
    let Some((d, inputs, outputs)) = run(0xa1_7a4e) else {
        return;
    };
    let mut worst = Worst::default();
    for (l, (x, g)) in inputs.iter().zip(&outputs).enumerate() {
        let (_, name, wake) = d.airwakes.iter().find(|w| w.0 == x.airwake).unwrap();
        let ship = ShipState {
            attitude_rad: x.attitude_rad,
            ..ShipState::default()
        };
        let cpu = wake.velocity(x.t_s, &x.point_m, &ship);
        for i in 0..3 {
            worst.check(name, l, g.airwake_velocity[i], cpu[i], vmax(&cpu), 1e-12);
        }
    }
    worst.finish("Airwake::velocity");
    assert_eq!(
        worst.worst.len(),
        d.airwakes.len(),
        "every airwake evaluated"
    );
}

#[test]
fn static_curves_twin_agrees_over_the_circle_and_mach_range() {
    let Some((d, inputs, outputs)) = run(0xc0ef) else {
        return;
    };
    let mut worst = Worst::default();
    for (l, (x, g)) in inputs.iter().zip(&outputs).enumerate() {
        let airfoil = &d.airfoils.iter().find(|a| a.0 == x.airfoil).unwrap().1;
        let c = airfoil.coefficients(x.alpha_rad, x.mach);
        let name = airfoil.name();
        worst.check(
            &format!("{name} cl"),
            l,
            g.coefficients.cl,
            c.cl,
            1.0,
            1e-12,
        );
        worst.check(
            &format!("{name} cd"),
            l,
            g.coefficients.cd,
            c.cd,
            1.0,
            1e-12,
        );
        worst.check(
            &format!("{name} cm"),
            l,
            g.coefficients.cm,
            c.cm,
            1.0,
            1e-12,
        );
    }
    worst.finish("Airfoil::coefficients");
}

#[test]
fn math_twins_agree_with_rust_std_to_a_few_ulp() {
    let Some((_, inputs, outputs)) = run(0x3a7) else {
        return;
    };
    let mut worst = Worst::default();
    let tiny = f64::MIN_POSITIVE;
    for (l, (x, g)) in inputs.iter().zip(&outputs).enumerate() {
        worst.check("exp", l, g.exp, x.exp.exp(), tiny, 1e-15);
        worst.check("ln", l, g.log, x.log.ln(), tiny, 1e-15);
        let (px, py) = x.pow;
        // e^(y ln x): the error of y·ln x is amplified by |y ln x|.
        let amplification = 1.0 + (py * px.ln()).abs().min(1e3);
        worst.check("powf", l, g.pow, px.powf(py), tiny, 1e-15 * amplification);
        let (ay, ax) = x.atan2;
        worst.check("atan2", l, g.atan2, ay.atan2(ax), tiny, 1e-15);
        let (s, c) = x.sin_cos.sin_cos();
        worst.check("sin", l, g.sin_cos.0, s, 1.0, 1e-15);
        worst.check("cos", l, g.sin_cos.1, c, 1.0, 1e-15);
        worst.check("sqrt", l, g.sqrt, x.sqrt.sqrt(), tiny, 2.3e-16);
    }
    worst.finish("math.wgsl");
}

#[test]
fn pack_airwake_packs_every_model_with_its_grid_and_turbulence() {
    let dir = std::env::temp_dir().join(format!("bladesail-gpu-aero-pack-{}", std::process::id()));
    for (name, wake) in airwakes(&dir) {
        let block = pack_airwake(&wake).unwrap_or_else(|e| panic!("{name}: {e}"));
        let turbulence = block[AIRWAKE_TURBULENCE] as usize;
        assert_eq!(block[AIRWAKE_ONSET], wake.onset_s(), "{name}");
        if name.contains("turbulence") {
            // 3 s of 2 ms samples (the default time step).
            assert_eq!(block[turbulence + 1], 1500.0, "{name}");
            assert_eq!(
                block.len(),
                turbulence + TURBULENCE_DATA + 3 * 1500,
                "{name}"
            );
        } else {
            assert_eq!(turbulence, 0, "{name}");
        }
        if name.contains("grid") {
            let points =
                (block[GRID_COUNT] * block[GRID_COUNT + 1] * block[GRID_COUNT + 2]) as usize;
            let end = if turbulence > 0 {
                turbulence
            } else {
                block.len()
            };
            assert_eq!(end, GRID_VALUES + 3 * points, "{name}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pack_airfoil_lays_a_table_out_as_documented() {
    let t = table("t.csv", -180.0, 10.0, &[0.2, 0.6]);
    let block = pack_airfoil(&t).unwrap();
    assert_eq!(block[..3], [2.0, 37.0, 2.0]);
    assert_eq!(block[4], (-180f64).to_radians(), "first α node in rad");
    assert_eq!(block.len(), 4 + 37 + 2 + 3 * 37 * 2 + 3 * 2);
    let Airfoil::Table(table) = &t else {
        unreachable!()
    };
    let last = table.properties(0.6);
    assert_eq!(
        block[block.len() - 3..],
        [
            last.forward_slope_per_rad,
            last.reverse_slope_per_rad,
            last.stall_angle_rad
        ]
    );
}
