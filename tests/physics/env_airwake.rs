//! Airwake models: the linear deterministic model (Eqs. 1.1–1.3), its
//! ship-motion form (Eqs. 9.13–9.16), the constant/step/horizontal models, the cross-flow
//! substitute for Wall's model, gridded airwakes, and input errors.

use bladesail::input::environment::{grid_file_for, read_grid, AirwakeSpec};
use bladesail::input::SourceMap;
use bladesail::physics::airwake::{Airwake, AirwakeModel, GustSign, StepShape};
use bladesail::physics::linalg::Vec3;
use bladesail::physics::ship_motion::{ShipState, KNOT_M_S};
use bladesail::physics::speed_schedule::RotationSense;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const R: f64 = 1.53972; // IATR radius, Table 9.4

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    environment: AirwakeSpec,
}

fn build_in(dir: &Path, text: &str) -> bladesail::Result<Airwake> {
    let path = dir.join("case.toml");
    let (case, src) = SourceMap::parse::<Case>(&path, text)?;
    case.environment.build(&src, "environment", R)
}

fn build(text: &str) -> bladesail::Result<Airwake> {
    build_in(Path::new("."), text)
}

fn toward(wod_deg: f64) -> Vec3 {
    let w = wod_deg.to_radians();
    Vec3::new(-w.cos(), w.sin(), 0.0)
}

#[test]
fn a_bow_wind_blows_aft_and_a_starboard_wind_blows_to_port() {
    // Eq. 9.13: the WOD is where the wind comes from, clockwise from the bow (x bow, y port).
    let v = 30.0 * KNOT_M_S;
    let horizontal = |wod| {
        Airwake::deck(
            AirwakeModel::Horizontal,
            v,
            wod,
            0.0,
            R,
            StepShape::default(),
            GustSign::default(),
        )
        .velocity(0.0, &Vec3::zeros(), &ShipState::default())
    };
    let bow = horizontal(0.0);
    assert!((bow.x + v).abs() < 1e-12 && bow.y.abs() < 1e-12, "{bow:?}");
    let starboard = horizontal(90.0);
    assert!(
        (starboard.y - v).abs() < 1e-12 && starboard.x.abs() < 1e-12,
        "{starboard:?}"
    );
}

#[test]
fn linear_airwake_is_minus_plus_kv_at_the_disc_edges_and_linear_between_for_any_wod() {
    let (v, k) = (45.0 * KNOT_M_S, 0.25);
    for wod in (0..24).map(|i| i as f64 * 15.0 + 7.0) {
        let linear = |sign| {
            Airwake::deck(
                AirwakeModel::Linear,
                v,
                wod,
                k,
                R,
                StepShape::default(),
                sign,
            )
        };
        let wake = linear(GustSign::default());
        let w = toward(wod);
        // Eq. 1.3 as printed: downwash −κV at the windward edge, upwash +κV at the leeward edge.
        let windward = wake.velocity(0.0, &(-w * R), &ShipState::default());
        let leeward = wake.velocity(0.0, &(w * R), &ShipState::default());
        assert!(
            (windward.z + k * v).abs() < 1e-12,
            "WOD {wod}: windward {}",
            windward.z
        );
        assert!(
            (leeward.z - k * v).abs() < 1e-12,
            "WOD {wod}: leeward {}",
            leeward.z
        );
        // The cliff-edge option is the mirror: upwash windward.
        let cliff = linear(GustSign::CliffEdge).velocity(0.0, &(-w * R), &ShipState::default());
        assert!(
            (cliff.z - k * v).abs() < 1e-12,
            "WOD {wod}: cliff-edge windward {}",
            cliff.z
        );
        // In-plane: the free stream V(−cos ψ_WOD, sin ψ_WOD) (Eqs. 1.1–1.2, 9.13).
        assert!((windward.xy() - w.xy() * v).norm() < 1e-12);
        // Linear along the wind, zero on the cross-wind diameter (Fig. 9.24 (b), (d)).
        let cross = Vec3::new(-w.y, w.x, 0.0);
        for i in 0..=20 {
            let s = -1.0 + 0.1 * i as f64;
            for c in [-0.9, 0.0, 0.6] {
                let p = w * (s * R) + cross * (c * R);
                let vz = wake.velocity(0.0, &p, &ShipState::default()).z;
                assert!(
                    (vz - k * v * s).abs() < 1e-12,
                    "WOD {wod}: V_z({s}, {c}) = {vz}"
                );
            }
        }
    }
}

#[test]
fn linear_airwake_matches_eq_1_3_at_a_blade() {
    // Eq. 1.3: V_z = κVx·sin(β − (π/2 − ψ_wind)) with β from the bow counter-clockwise;
    // clockwise mirrors it.
    let v = 60.0 * KNOT_M_S;
    let wake = Airwake::deck(
        AirwakeModel::Linear,
        v,
        240.0,
        0.25,
        R,
        StepShape::default(),
        GustSign::LiteralEq13,
    );
    let eq_1_3 = |beta: f64, x: f64| 0.25 * v * x * (beta - (PI / 2.0 - 240f64.to_radians())).sin();
    for i in 0..36 {
        let psi = i as f64 * PI / 18.0;
        let x = 0.7;
        let ccw = wake
            .velocity_at_blade(0.0, psi, x * R, RotationSense::Ccw, &ShipState::default())
            .z;
        assert!((ccw - eq_1_3(psi, x)).abs() < 1e-12);
        let cw = wake
            .velocity_at_blade(0.0, psi, x * R, RotationSense::Cw, &ShipState::default())
            .z;
        assert!((cw - eq_1_3(-psi, x)).abs() < 1e-12);
    }
    // Head wind: the blade over the bow, the windward edge, sees the full downwash −κV.
    let head = Airwake::deck(
        AirwakeModel::Linear,
        v,
        0.0,
        0.25,
        R,
        StepShape::default(),
        GustSign::LiteralEq13,
    );
    let bow = head.velocity(0.0, &Vec3::new(R, 0.0, 0.0), &ShipState::default());
    assert!((bow.z + 0.25 * v).abs() < 1e-12, "bow {}", bow.z);
    // ... and the wind itself blows aft.
    assert!((bow.x + v).abs() < 1e-12 && bow.y.abs() < 1e-12);
}

#[test]
fn horizontal_constant_and_step_models() {
    let v = 35.0 * KNOT_M_S;
    let w = toward(300.0);
    let up = -w * (0.5 * R);
    let down = w * (0.5 * R);
    let z = |m, shape, p: &Vec3| {
        Airwake::deck(m, v, 300.0, 0.25, R, shape, GustSign::default())
            .velocity(0.0, p, &ShipState::default())
            .z
    };
    assert_eq!(z(AirwakeModel::Horizontal, StepShape::default(), &up), 0.0);
    assert!((z(AirwakeModel::Constant, StepShape::default(), &down) - 0.25 * v).abs() < 1e-12);
    assert!((z(AirwakeModel::Step, StepShape::WindwardHalf, &up) - 0.25 * v).abs() < 1e-12);
    assert_eq!(z(AirwakeModel::Step, StepShape::WindwardHalf, &down), 0.0);
    assert!((z(AirwakeModel::Step, StepShape::Antisymmetric, &down) + 0.25 * v).abs() < 1e-12);
}

#[test]
fn the_wind_is_there_in_full_at_t_0_unless_an_onset_is_given() {
    // The thesis's start (§9.3): the wind in full from t = 0, the blade settling in it during
    // the three seconds before the run-up. `wind_onset_s` brings it up by a half-cosine.
    let base = "[environment]\nmodel = \"linear\"\nwind_kn = 60\nwod_deg = 90\n";
    let p = Vec3::new(0.0, 0.8 * R, 0.0);
    let full = build(base)
        .unwrap()
        .velocity(0.0, &p, &ShipState::default());
    assert!(full.norm() > 30.0, "{full:?}");
    let ramped = build(&format!("{base}wind_onset_s = 2.0\n")).unwrap();
    assert_eq!(ramped.onset_s(), 2.0);
    let at = |t: f64| ramped.velocity(t, &p, &ShipState::default());
    assert_eq!(at(0.0), Vec3::zeros());
    assert!((at(1.0) - 0.5 * full).norm() < 1e-12 * full.norm());
    assert_eq!(at(2.0), full);
    assert!(at(0.5).norm() < at(1.5).norm());
    let e = build(&format!("{base}wind_onset_s = -1.0\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("environment.wind_onset_s"), "{e}");
}

fn ship(roll_deg: f64, pitch_deg: f64, yaw_deg: f64) -> ShipState {
    ShipState {
        attitude_rad: Vec3::new(
            roll_deg.to_radians(),
            pitch_deg.to_radians(),
            yaw_deg.to_radians(),
        ),
        ..ShipState::default()
    }
}

#[test]
fn ship_linear_airwake_weights_the_gust_by_the_beam_component() {
    let base = "[environment]\nmodel = \"ship_linear\"\nwind_kn = 50\n";
    let v = 50.0 * KNOT_M_S;
    // Level ship: the linear pattern × |sin ψ_WOD| (Eq. 9.16, recommended reading), downwash
    // windward as in Eq. 1.3; `gust_sign = "cliff_edge"` mirrors it.
    for wod in [0.0, 45.0, 90.0, 180.0, 270.0, 315.0] {
        let wake = build(&format!("{base}wod_deg = {wod}\n")).unwrap();
        let w = toward(wod);
        let windward = wake.velocity(0.0, &(-w * R), &ShipState::default());
        let expect = -0.25 * v * wod.to_radians().sin().abs();
        let cliff = build(&format!(
            "{base}wod_deg = {wod}\ngust_sign = \"cliff_edge\"\n"
        ))
        .unwrap();
        let cliff_windward = cliff.velocity(0.0, &(-w * R), &ShipState::default());
        assert!(
            (cliff_windward.z + expect).abs() < 1e-9,
            "WOD {wod}: cliff-edge {}",
            cliff_windward.z
        );
        assert!(
            (windward.z - expect).abs() < 1e-9,
            "WOD {wod}: {} vs {expect}",
            windward.z
        );
        assert!((windward.xy() - w.xy() * v).norm() < 1e-9);
    }
    // Literal Eq. 9.16 weight: the gust sign flips for starboard winds.
    let lit = build(&format!(
        "{base}wod_deg = 90\ngust_weight = \"literal_eq_9_16\"\n"
    ))
    .unwrap();
    let w = toward(90.0);
    assert!((lit.velocity(0.0, &(-w * R), &ShipState::default()).z - 0.25 * v).abs() < 1e-9);
    // Rolled ship, beam wind: Eq. 9.13 puts part of the horizontal wind normal to the deck,
    // V^S = C^{SI}(…): for wind from starboard (toward +y) and roll φ, V_z = −V sin φ.
    let wake = build(&format!("{base}wod_deg = 90\n")).unwrap();
    let rolled = wake.velocity(0.0, &Vec3::zeros(), &ship(5.0, 0.0, 0.0));
    assert!(
        (rolled.z + v * 5f64.to_radians().sin()).abs() < 1e-9,
        "{rolled}"
    );
    assert!((rolled.y - v * 5f64.to_radians().cos()).abs() < 1e-9);
    // Yaw turns the local WOD: a head wind seen by a ship yawed 90° becomes a beam wind.
    let head = build(&format!("{base}wod_deg = 0\n")).unwrap();
    let yawed = head.velocity(0.0, &Vec3::new(0.0, -R, 0.0), &ship(0.0, 0.0, 90.0));
    assert!((yawed.z.abs() - 0.25 * v).abs() < 1e-9, "{yawed}");
}

#[test]
fn crossflow_substitute_has_the_reported_roll_trends() {
    let at = |roll: f64, wod: f64| {
        build(&format!(
            "[environment]\nmodel = \"crossflow\"\nwind_kn = 45\nwod_deg = {wod}\n[environment.crossflow]\ndeck_roll_deg = {roll}\n"
        ))
        .unwrap()
    };
    let v = 45.0 * KNOT_M_S;
    let disc: Vec<Vec3> = (0..16)
        .flat_map(|i| {
            let psi = i as f64 * PI / 8.0;
            [0.3, 0.7, 1.0].map(move |x| Vec3::new(x * R * psi.cos(), x * R * psi.sin(), 0.0))
        })
        .collect();
    // Beam wind from starboard (WOD 90°): positive roll (starboard down) lowers the windward
    // edge → stronger upwash; negative roll raises it → downwash over the whole disc (T4).
    let mean_z = |wake: &Airwake| {
        disc.iter()
            .map(|p| wake.velocity(0.0, p, &ShipState::default()).z)
            .sum::<f64>()
            / disc.len() as f64
    };
    let (low, level, high) = (at(10.0, 90.0), at(0.0, 90.0), at(-10.0, 90.0));
    assert!(mean_z(&low) > mean_z(&level) && mean_z(&level) > mean_z(&high));
    // No downward ("compressive") portion on the level deck (§9.3.2)…
    assert!(disc
        .iter()
        .all(|p| level.velocity(0.0, p, &ShipState::default()).z >= 0.0));
    // …and a persistent compressive gust over the whole disc with the windward edge raised.
    assert!(disc
        .iter()
        .all(|p| high.velocity(0.0, p, &ShipState::default()).z < 0.0));
    // Upwash grows as the windward edge is lowered (cliff edge): at 20° it is ≈ 0.27 V at the hub
    // (0.45 V at the edge, a placeholder).
    let steep = at(20.0, 90.0)
        .velocity(0.0, &Vec3::zeros(), &ShipState::default())
        .z
        / v;
    assert!(steep > 0.2 && steep < 0.6, "{steep}");
    // Mirror rule: wind from port with the mirrored roll gives the mirrored field.
    let port = at(-10.0, 270.0);
    for p in &disc {
        let a = low.velocity(0.0, p, &ShipState::default());
        let b = port.velocity(0.0, &Vec3::new(p.x, -p.y, p.z), &ShipState::default());
        assert!((a.x - b.x).abs() < 1e-9 && (a.y + b.y).abs() < 1e-9 && (a.z - b.z).abs() < 1e-9);
    }
    // Ship roll enters like deck roll (quasi-steady, §9.3.2); no axial flow for a pure beam wind.
    let moving = level.velocity(0.0, &Vec3::zeros(), &ship(10.0, 0.0, 0.0));
    let fixed = low.velocity(0.0, &Vec3::zeros(), &ShipState::default());
    assert!((moving.y - fixed.y).abs() < 1e-9 && (moving.z - fixed.z).abs() < 1e-9);
    assert!(fixed.x.abs() < 1e-9);
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bladesail-env-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn linear_field(p: [f64; 3]) -> [f64; 3] {
    [
        1.0 + 2.0 * p[0] - p[1] + 0.5 * p[2],
        -0.3 * p[0] + p[2],
        0.1 + 0.2 * p[1],
    ]
}

fn grid_rows() -> Vec<[f64; 6]> {
    let mut rows = Vec::new();
    // Deliberately not in row-major order.
    for k in 0..3 {
        for i in 0..5 {
            for j in 0..4 {
                let p = [-2.0 + i as f64, -1.5 + j as f64, 0.5 * k as f64];
                let u = linear_field(p);
                rows.push([p[0], p[1], p[2], u[0], u[1], u[2]]);
            }
        }
    }
    rows
}

fn write_csv(path: &Path, rows: &[[f64; 6]]) {
    let mut s = String::from("# test grid\nx_m,y_m,z_m,u,v,w\n");
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            r[0], r[1], r[2], r[3], r[4], r[5]
        ));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn gridded_airwake_interpolates_trilinearly_from_csv_and_parquet() {
    let dir = temp_dir("grid");
    let csv = dir.join("wake_270.csv");
    write_csv(&csv, &grid_rows());
    // Parquet with the same points.
    let parquet = dir.join("wake.parquet");
    {
        use arrow_array::{ArrayRef, Float64Array, RecordBatch};
        use std::sync::Arc;
        let rows = grid_rows();
        let cols: Vec<(&str, ArrayRef)> = ["x", "y", "z", "u", "v", "w"]
            .iter()
            .enumerate()
            .map(|(c, n)| {
                (
                    *n,
                    Arc::new(Float64Array::from(
                        rows.iter().map(|r| r[c]).collect::<Vec<_>>(),
                    )) as ArrayRef,
                )
            })
            .collect();
        let batch = RecordBatch::try_from_iter(cols).unwrap();
        let file = std::fs::File::create(&parquet).unwrap();
        let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
    }
    let hub = [0.5, 0.25, 0.4];
    for path in [&csv, &parquet] {
        let wake_text = format!(
            "[environment]\nmodel = \"grid\"\nwind_kn = 20\nwod_deg = 270\n[environment.grid]\nfile = \"{}\"\nvelocity = \"absolute\"\nhub_position_m = [{}, {}, {}]\n",
            if path == &csv { "wake_{wod}.csv" } else { "wake.parquet" },
            hub[0],
            hub[1],
            hub[2]
        );
        let wake = build_in(&dir, &wake_text).unwrap();
        for p in [[0.1, 0.2, 0.3], [-1.3, 0.9, 0.1], [1.2, -1.1, 0.55]] {
            let g = [p[0] + hub[0], p[1] + hub[1], p[2] + hub[2]];
            let got = wake.velocity(0.0, &Vec3::new(p[0], p[1], p[2]), &ShipState::default());
            let expect = linear_field(g);
            for c in 0..3 {
                assert!(
                    (got[c] - expect[c]).abs() < 1e-12,
                    "{path:?} at {p:?}: {got} vs {expect:?}"
                );
            }
        }
        // Outside the box the boundary value is held.
        let far = wake.velocity(0.0, &Vec3::new(10.0, 0.0, 0.0), &ShipState::default());
        assert!((far.x - linear_field([2.0, hub[1], hub[2]])[0]).abs() < 1e-12);
    }
    // Normalized velocities (the default) are multiplied by the free stream.
    let norm = build_in(&dir, "[environment]\nmodel = \"grid\"\nwind_kn = 20\n[environment.grid]\nfile = \"wake.parquet\"\n").unwrap();
    let got = norm.velocity(0.0, &Vec3::new(0.5, 0.5, 0.5), &ShipState::default());
    assert!((got.x - 20.0 * KNOT_M_S * linear_field([0.5, 0.5, 0.5])[0]).abs() < 1e-12);
    assert!(read_grid(&dir.join("absent.csv"), 1.0, [0.0; 3])
        .unwrap_err()
        .to_string()
        .contains("absent.csv"));
    assert_eq!(grid_file_for("wake_{wod}.csv", 15.0), "wake_015.csv");
    // A grid is the air relative to the deck with the ship's speed in it: a ship speed on top
    // would be ignored, so the input refuses it, naming the key and the models that take it.
    let steaming = "[environment]\nmodel = \"grid\"\nwind_kn = 20\nship_speed_kn = 10\n[environment.grid]\nfile = \"wake.parquet\"\n";
    let message = build_in(&dir, steaming).unwrap_err().to_string();
    assert!(message.contains("environment.ship_speed_kn"), "{message}");
    assert!(message.contains("ship_linear"), "{message}");
}

#[test]
fn example_airwake_grid_is_the_crossflow_model_and_loads() {
    // sweeps/airwakes/crossflow_roll0_wod090.csv is generated from the crossflow substitute
    // (level deck, beam wind from starboard, V∞ = 1); BLADESAIL_REGENERATE=1 rewrites it.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("sweeps/airwakes/crossflow_roll0_wod090.csv");
    let cf = build("[environment]\nmodel = \"crossflow\"\nwind_kn = 1\nwod_deg = 90\n").unwrap();
    let text = cf.grid_csv(
        [(-2.0, 0.25, 17), (-2.0, 0.25, 17), (-0.5, 0.25, 7)],
        &ShipState::default(),
        "Example gridded airwake for bladesail: the `crossflow` substitute model (docs/environment.md),\n\
         level deck, beam wind from starboard (WOD 90°), velocities normalized by the free stream.\n\
         Points relative to the rotor hub in the deck frame S (x bow, y port, z up), m.",
    );
    if std::env::var_os("BLADESAIL_REGENERATE").is_some() {
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(&file, &text).unwrap();
    }
    let committed = std::fs::read_to_string(&file).expect("committed example grid");
    assert_eq!(
        committed,
        text,
        "{} differs from the generator (BLADESAIL_REGENERATE=1)",
        file.display()
    );
    let wake = build_in(
        &root.join("sweeps"),
        "[environment]\nmodel = \"grid\"\nwind_kn = 45\nwod_deg = 90\n[environment.grid]\nfile = \"airwakes/crossflow_roll0_wod090.csv\"\n",
    )
    .unwrap();
    let cf45 = build("[environment]\nmodel = \"crossflow\"\nwind_kn = 45\nwod_deg = 90\n").unwrap();
    let p = Vec3::new(0.5, -0.75, 0.0);
    let (a, b) = (
        wake.velocity(0.0, &p, &ShipState::default()),
        cf45.velocity(0.0, &p, &ShipState::default()),
    );
    assert!((a - b).norm() < 1e-5 * 45.0 * KNOT_M_S, "{a} vs {b}");
}

#[test]
fn turbulence_is_added_along_the_wind_and_delayed_downstream() {
    let text = "[environment]\nmodel = \"linear\"\nwind_kn = 45\nwod_deg = 0\n[environment.turbulence]\nseed = 7\n";
    let (a, b) = (build(text).unwrap(), build(text).unwrap());
    let calm = build("[environment]\nmodel = \"linear\"\nwind_kn = 45\nwod_deg = 0\n").unwrap();
    let v = 45.0 * KNOT_M_S;
    let hub = Vec3::zeros();
    let mut differs = false;
    for i in 0..200 {
        let t = 0.013 * i as f64;
        assert_eq!(
            a.velocity(t, &hub, &ShipState::default()),
            b.velocity(t, &hub, &ShipState::default())
        );
        differs |= (a.velocity(t, &hub, &ShipState::default())
            - calm.velocity(t, &hub, &ShipState::default()))
        .norm()
            > 0.01 * v;
        // Head wind blows toward −x: a point 1 m aft is 1 m downstream and sees the hub's
        // gusts 1/V later (Taylor's frozen turbulence).
        let down = Vec3::new(-1.0, 0.0, 0.0);
        let late = a.velocity(t + 1.0 / v, &down, &ShipState::default())
            - calm.velocity(t + 1.0 / v, &down, &ShipState::default());
        let now = a.velocity(t, &hub, &ShipState::default())
            - calm.velocity(t, &hub, &ShipState::default());
        assert!((late - now).norm() < 1e-9 * v, "{late} vs {now}");
    }
    assert!(differs);
}

#[test]
fn bad_airwake_input_names_the_key_file_and_line() {
    let e = build("[environment]\nmodel = \"linearr\"\nwind_kn = 45\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("case.toml:2")
            && e.contains("`model`")
            && e.contains("linearr")
            && e.contains("ship_linear"),
        "{e}"
    );
    let e = build("[environment]\nmodel = \"linear\"\nwind_kn = 45\ngust_factor = 1.5\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("case.toml:4") && e.contains("environment.gust_factor") && e.contains("[0, 1]"),
        "{e}"
    );
    let e = build("[environment]\nmodel = \"horizontal\"\nwind_kn = 45\ngust_factor = 0.2\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("environment.gust_factor") && e.contains("not used"),
        "{e}"
    );
    let e = build("[environment]\nmodel = \"linear\"\nwind_kn = 45\nwod_deg = 400\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("environment.wod_deg") && e.contains("360"),
        "{e}"
    );
    let e = build("[environment]\nmodel = \"linear\"\nwind_knots = 45\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("wind_knots"), "{e}");
    let e = build("[environment]\nmodel = \"grid\"\nwind_kn = 45\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("environment.grid"), "{e}");

    let dir = temp_dir("badgrid");
    let grid =
        "[environment]\nmodel = \"grid\"\nwind_kn = 45\n[environment.grid]\nfile = \"g.csv\"\n";
    let mut rows = grid_rows();
    write_csv(&dir.join("g.csv"), &rows);
    assert!(build_in(&dir, grid).is_ok());
    let good = std::fs::read_to_string(dir.join("g.csv")).unwrap();
    // NaN on the 5th line of the file.
    let nan = good
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let mut c: Vec<&str> = l.split(',').collect();
            if i == 4 {
                c[4] = "NaN";
            }
            c.join(",")
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("g.csv"), nan).unwrap();
    let e = build_in(&dir, grid).unwrap_err().to_string();
    assert!(
        e.contains("g.csv:5") && e.contains("`v` must be a finite number"),
        "{e}"
    );
    // Ragged row on line 3.
    let ragged = good
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 2 { "1,2,3" } else { l })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("g.csv"), ragged).unwrap();
    let e = build_in(&dir, grid).unwrap_err().to_string();
    assert!(e.contains("g.csv:3") && e.contains("found 3"), "{e}");
    // A missing point.
    rows.remove(7);
    write_csv(&dir.join("g.csv"), &rows);
    let e = build_in(&dir, grid).unwrap_err().to_string();
    assert!(e.contains("g.csv") && e.contains("missing"), "{e}");
}
