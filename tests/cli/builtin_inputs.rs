//! Every built-in input runs (Ch. 9 issue): each file under `sweeps/` is loaded and validated
//! through the library's own entry points (the ones the CLI's commands use) and, where it
//! describes a run, run for a few steps. The folder walk fails on any file of a kind this test
//! does not know, so a new kind of input cannot ship unchecked.
//!
//! The Ch. 9 sweeps are also held to their tables: `iatr-sea.toml` to Table 9.10 and
//! `iatr-turbulence.toml` to Table 9.11, with the fixed deck roll of Table 9.11 a rolled ship
//! (gravity and the hub frame tilt), seen once by the cross-flow airwake.

use bladesail::batch::case::Case;
use bladesail::batch::engine::build_case;
use bladesail::commands::{airfoil, beam};
use bladesail::input::airfoil::read_airfoil_table;
use bladesail::input::beam::{AnalysisKind, BeamFile};
use bladesail::input::beamdyn::{read_blade, read_primary};
use bladesail::input::case::CASE_SECTIONS;
use bladesail::input::section::analyze_file;
use bladesail::input::ship_motion::read_record;
use bladesail::input::sweep::Sweep;
use bladesail::input::SourceMap;
use bladesail::physics::airwake::{AirwakeModel, Vertical};
use bladesail::physics::linalg::Vec3;
use bladesail::physics::ship_motion::ShipState;
use bladesail::solver::rotor_solver::BladeLane;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// Steps each run takes: enough to leave the initial equilibrium and converge Newton steps.
const STEPS: usize = 3;

fn sweeps_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps")
}

/// The kinds of file that may be under `sweeps/`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    /// `sweeps/*.toml`
    Sweep,
    /// `cases/*.toml`
    Case,
    /// `rotors/*.toml`
    Rotor,
    /// `beams/*.toml`
    Beam,
    /// `beams/<folder>/*.inp`: BeamDyn inputs that beam files name
    BeamDyn,
    /// `sections/*.toml`
    Section,
    /// `airfoils/*.toml`
    Airfoil,
    /// `airfoils/*.csv`: airfoil tables
    AirfoilTable,
    /// `airwakes/*.csv`: gridded airwakes
    AirwakeGrid,
    /// `sea/*.csv`: ship-motion records
    SeaRecord,
    /// `README.md` of a data folder (origin, licence)
    Readme,
}

const KINDS: [Kind; 11] = [
    Kind::Sweep,
    Kind::Case,
    Kind::Rotor,
    Kind::Beam,
    Kind::BeamDyn,
    Kind::Section,
    Kind::Airfoil,
    Kind::AirfoilTable,
    Kind::AirwakeGrid,
    Kind::SeaRecord,
    Kind::Readme,
];

/// The kind of `rel` (a path relative to `sweeps/`), or `None` for one this test does not know.
fn kind_of(rel: &Path) -> Option<Kind> {
    let parts: Vec<&str> = rel.iter().filter_map(|s| s.to_str()).collect();
    let ext = rel.extension().and_then(|e| e.to_str()).unwrap_or("");
    if parts.last() == Some(&"README.md") && parts.len() > 1 {
        return Some(Kind::Readme);
    }
    match (parts.as_slice(), ext) {
        ([_], "toml") => Some(Kind::Sweep),
        (["cases", _], "toml") => Some(Kind::Case),
        (["rotors", _], "toml") => Some(Kind::Rotor),
        (["beams", _], "toml") => Some(Kind::Beam),
        (["beams", _, _], "inp") => Some(Kind::BeamDyn),
        (["sections", _], "toml") => Some(Kind::Section),
        (["airfoils", _], "toml") => Some(Kind::Airfoil),
        (["airfoils", _], "csv") => Some(Kind::AirfoilTable),
        (["airwakes", _], "csv") => Some(Kind::AirwakeGrid),
        (["sea", _], "csv") => Some(Kind::SeaRecord),
        _ => None,
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            walk(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// Every file under `sweeps/` by kind; panics on a file of an unknown kind.
fn inventory() -> BTreeMap<Kind, Vec<PathBuf>> {
    let root = sweeps_dir();
    let mut files = Vec::new();
    walk(&root, &mut files);
    let mut by_kind: BTreeMap<Kind, Vec<PathBuf>> = BTreeMap::new();
    let mut unknown = Vec::new();
    for path in files {
        let rel = path.strip_prefix(&root).unwrap().to_path_buf();
        match kind_of(&rel) {
            Some(kind) => by_kind.entry(kind).or_default().push(path),
            None => unknown.push(rel.display().to_string()),
        }
    }
    assert!(
        unknown.is_empty(),
        "files under sweeps/ of a kind tests/cli/builtin_inputs.rs does not know (teach it to load \
         and check them): {unknown:?}"
    );
    by_kind
}

fn files(kind: Kind) -> Vec<PathBuf> {
    let list = inventory().remove(&kind).unwrap_or_default();
    assert!(!list.is_empty(), "no {kind:?} files under sweeps/");
    list
}

fn name(path: &Path) -> String {
    path.strip_prefix(sweeps_dir())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// A TOML string literal (paths with any characters).
fn quoted(path: &Path) -> String {
    Value::String(path.display().to_string()).to_string()
}

/// Runs every blade of `case` for [`STEPS`] steps (the library's own shortening: `t_end_s`)
/// and checks that each step was taken and gave finite metrics; the metrics count every step,
/// since a full run's window may open after the shortened end.
fn run_briefly(label: &str, mut case: Case) {
    case.t_end_s = STEPS as f64 * case.dt_s;
    case.metrics_from_s = 0.0;
    assert_eq!(case.steps(), STEPS, "{label}");
    let run = case
        .run(&|| {})
        .unwrap_or_else(|e| panic!("{label}: does not run: {e}"));
    assert_eq!(run.blades.len(), case.rotor.blades, "{label}");
    for (b, blade) in run.blades.iter().enumerate() {
        assert_eq!(
            blade.statistics.steps,
            STEPS + blade.statistics.halvings,
            "{label}: blade {b} took {} steps",
            blade.statistics.steps
        );
    }
    for (metric, value) in run.metrics.values() {
        assert!(value.is_finite(), "{label}: {metric} = {value}");
    }
}

/// A case from a table, anchored in `sweeps/cases/` (so the built-in relative paths resolve).
fn case_from_table(label: &str, table: &Table) -> Case {
    let text = toml::to_string(table).unwrap();
    Case::parse(
        &sweeps_dir().join("cases").join(format!("{label}.toml")),
        &text,
    )
    .unwrap_or_else(|e| panic!("{label}: {e}"))
}

fn table_of(path: &Path) -> Table {
    std::fs::read_to_string(path)
        .unwrap()
        .parse::<Table>()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The base of the Ch. 9 ship-motion and turbulence sweeps, as a table.
fn crossflow_base() -> Table {
    table_of(&sweeps_dir().join("cases/iatr-engage-crossflow.toml"))
}

fn load_sweep(file: &str) -> Sweep {
    let path = sweeps_dir().join(file);
    Sweep::load(&path, &CASE_SECTIONS).unwrap_or_else(|e| panic!("{e}"))
}

fn get<'a>(table: &'a Table, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let mut value = table.get(parts.next()?)?;
    for p in parts {
        value = value.as_table()?.get(p)?;
    }
    Some(value)
}

fn num(table: &Table, key: &str) -> f64 {
    match get(table, key) {
        Some(Value::Float(f)) => *f,
        Some(Value::Integer(i)) => *i as f64,
        other => panic!("{key}: not a number: {other:?}"),
    }
}

fn text<'a>(table: &'a Table, key: &str) -> &'a str {
    get(table, key)
        .and_then(Value::as_str)
        .unwrap_or_else(|| panic!("{key}: not a string"))
}

#[test]
fn every_file_under_sweeps_is_of_a_known_kind() {
    let by_kind = inventory();
    for kind in KINDS {
        assert!(
            by_kind.get(&kind).is_some_and(|l| !l.is_empty()),
            "no {kind:?} file under sweeps/ (drop the kind from this test if it is gone)"
        );
    }
    // The classifier itself refuses what it does not know.
    for odd in [
        "cases/x.csv",
        "sea/x.toml",
        "rotors/sub/x.toml",
        "x.csv",
        "new/x.toml",
    ] {
        assert_eq!(kind_of(Path::new(odd)), None, "{odd}");
    }
}

#[test]
fn every_case_file_loads_and_runs() {
    for path in files(Kind::Case) {
        let case = Case::load(&path).unwrap_or_else(|e| panic!("{e}"));
        run_briefly(&name(&path), case);
    }
}

#[test]
fn every_rotor_file_flies_in_a_case() {
    for path in files(Kind::Rotor) {
        let label = name(&path);
        let has_aero = table_of(&path).contains_key("aero");
        let vacuum = format!(
            "rotor = {}\n[manoeuvre]\nprofile = \"engage\"\n[numerics]\ndt_s = 1e-3\nt_end_s = 1.0\n",
            quoted(&path)
        );
        let probe = sweeps_dir().join("cases/probe.toml");
        let case = Case::parse(&probe, &vacuum).unwrap_or_else(|e| panic!("{label}: {e}"));
        run_briefly(&format!("{label} in vacuum"), case);
        if has_aero {
            let wake =
                format!("{vacuum}[environment]\nmodel = \"linear\"\nwind_kn = 45\nwod_deg = 90\n");
            let case = Case::parse(&probe, &wake).unwrap_or_else(|e| panic!("{label}: {e}"));
            assert!(case.inputs.aero.is_some(), "{label}");
            run_briefly(&format!("{label} in an airwake"), case);
        }
    }
}

#[test]
fn every_beam_file_validates_and_runs() {
    let out = std::env::temp_dir().join(format!("bladesail-builtin-beams-{}", std::process::id()));
    for path in files(Kind::Beam) {
        let label = name(&path);
        let (mut file, src): (BeamFile, SourceMap) =
            SourceMap::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let kind = file.analysis.kind;
        if kind == AnalysisKind::Transient {
            let dt = file
                .analysis
                .dt_s
                .unwrap_or_else(|| panic!("{label}: no dt_s"));
            file.analysis.t_end_s = Some(STEPS as f64 * dt);
        }
        let report = beam::run_file(
            &path,
            &file,
            &src,
            Some(&out.join(path.file_stem().unwrap())),
        )
        .unwrap_or_else(|e| panic!("{label}: {e}"));
        match report {
            beam::BeamReport::Static(r) => {
                assert!(
                    r.tip_displacement_m.iter().all(|v| v.is_finite()),
                    "{label}"
                )
            }
            beam::BeamReport::Modal(r) => {
                assert_eq!(r.frequencies_hz.len(), file.analysis.modes, "{label}");
                assert!(
                    r.frequencies_hz.iter().all(|f| f.is_finite() && *f > 0.0),
                    "{label}: {:?}",
                    r.frequencies_hz
                );
            }
            beam::BeamReport::Transient(r) => {
                assert_eq!(r.statistics.steps, STEPS + r.statistics.halvings, "{label}");
                assert!(r.history_path.is_file(), "{label}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn every_beamdyn_input_is_read_by_a_beam_file_or_documented() {
    // The primary files the beam files name, and the blade files those name.
    let mut read = BTreeSet::new();
    for path in files(Kind::Beam) {
        let (file, src): (BeamFile, SourceMap) = SourceMap::load(&path).unwrap();
        if let Some(bd) = &file.beamdyn {
            let primary = src.resolve(&bd.primary);
            let p = read_primary(&primary).unwrap_or_else(|e| panic!("{e}"));
            let stations = read_blade(&p.blade_file).unwrap_or_else(|e| panic!("{e}"));
            assert!(stations.len() >= 2, "{}", p.blade_file.display());
            read.insert(primary.canonicalize().unwrap());
            read.insert(p.blade_file.canonicalize().unwrap());
        }
    }
    for path in files(Kind::BeamDyn) {
        if read.contains(&path.canonicalize().unwrap()) {
            continue;
        }
        // Not read by bladesail (e.g. a BeamDyn driver whose case a beam file mirrors): the
        // folder's README must say what it is.
        let readme = path.parent().unwrap().join("README.md");
        let file_name = path.file_name().unwrap().to_str().unwrap();
        let notes = std::fs::read_to_string(&readme).unwrap_or_default();
        assert!(
            notes.contains(file_name),
            "{}: no beam file reads it and {} does not describe it",
            name(&path),
            name(&readme)
        );
    }
}

#[test]
fn every_section_file_is_analysed() {
    for path in files(Kind::Section) {
        let p = analyze_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let label = name(&path);
        // Zero where the thesis gives no density (BB1/BB2, Table 2.2).
        assert!(
            p.mass_per_length_kg_m >= 0.0 && p.mass_per_length_kg_m.is_finite(),
            "{label}"
        );
        for i in 0..4 {
            assert!(p.stiffness_4x4[i][i] > 0.0, "{label}: S[{i}][{i}]");
        }
    }
}

#[test]
fn every_airfoil_file_runs_and_every_table_loads() {
    let mut tables_used = BTreeSet::new();
    for path in files(Kind::Airfoil) {
        let label = name(&path);
        let report = airfoil::run(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!report.cl.is_empty(), "{label}");
        assert!(
            report
                .cl
                .iter()
                .chain(&report.cd)
                .chain(&report.cm)
                .all(|v| v.is_finite()),
            "{label}"
        );
        let (case, _) = bladesail::input::airfoil::AirfoilCase::load(&path).unwrap();
        if let Some(t) = &case.airfoil.table {
            tables_used.insert(path.parent().unwrap().join(t).canonicalize().unwrap());
        }
    }
    for path in files(Kind::AirfoilTable) {
        let table = read_airfoil_table(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(table.alpha_nodes_rad().len() >= 2, "{}", name(&path));
        assert!(
            tables_used.contains(&path.canonicalize().unwrap()),
            "{}: no airfoil file uses it",
            name(&path)
        );
    }
}

#[test]
fn every_airwake_grid_flies_a_case() {
    for path in files(Kind::AirwakeGrid) {
        let label = name(&path);
        let mut table = crossflow_base();
        let mut env = Table::new();
        env.insert("model".into(), Value::String("grid".into()));
        env.insert("wind_kn".into(), Value::Float(45.0));
        env.insert("wod_deg".into(), Value::Float(90.0));
        let mut grid = Table::new();
        grid.insert("file".into(), Value::String(path.display().to_string()));
        env.insert("grid".into(), Value::Table(grid));
        table.insert("environment".into(), Value::Table(env));
        let case = case_from_table("probe-grid", &table);
        let wake = &case.inputs.aero.as_ref().unwrap().airwake;
        assert_eq!(wake.model(), AirwakeModel::Grid, "{label}");
        let v = wake.velocity(0.0, &Vec3::zeros(), &ShipState::default());
        assert!(
            v.iter().all(|c| c.is_finite()) && v.norm() > 1.0,
            "{label}: {v}"
        );
        run_briefly(&label, case);
    }
}

#[test]
fn every_sea_record_drives_a_mach_scaled_case() {
    for path in files(Kind::SeaRecord) {
        let label = name(&path);
        let record = read_record(&path).unwrap_or_else(|e| panic!("{e}"));
        let (t0, t1) = record.span_s();
        assert!(t1 > t0, "{label}");
        let mut table = crossflow_base();
        let motion: Table = format!(
            "source = \"record\"\nfile = {}\nscaling = \"mach\"\nscale = 0.16666666666666666\n",
            quoted(&path)
        )
        .parse()
        .unwrap();
        table.insert("ship_motion".into(), Value::Table(motion));
        let case = case_from_table("probe-sea", &table);
        // Mach scaling at 1/6: model time is full-scale time / 6.
        let (m0, m1) = case.inputs.ship.record_span_s().unwrap();
        assert!(
            (m0 - t0 / 6.0).abs() < 1e-9 && (m1 - t1 / 6.0).abs() < 1e-9,
            "{label}: ({m0}, {m1}) from ({t0}, {t1})"
        );
        run_briefly(&label, case);
    }
}

/// Indices of cases that between them take every value of every axis: the i-th has each axis at
/// point i modulo its length.
fn covering_cases(sweep: &Sweep) -> Vec<usize> {
    let longest = sweep.axes.iter().map(|a| a.len()).max().unwrap_or(1);
    (0..longest)
        .map(|i| {
            sweep
                .axes
                .iter()
                .fold(0, |index, axis| index * axis.len() + i % axis.len())
        })
        .collect()
}

#[test]
fn every_sweep_validates_and_its_cases_run() {
    for path in files(Kind::Sweep) {
        let label = name(&path);
        let sweep = Sweep::load(&path, &CASE_SECTIONS).unwrap_or_else(|e| panic!("{e}"));
        // The engine's own check: every case built before any work.
        sweep
            .validate(|spec| build_case(&sweep, spec).map(|_| ()))
            .unwrap_or_else(|e| panic!("{e}"));
        let picked = covering_cases(&sweep);
        // The picked cases do take every point of every axis.
        for (a, axis) in sweep.axes.iter().enumerate() {
            let seen: BTreeSet<usize> = picked.iter().map(|&i| axis_point(&sweep, i, a)).collect();
            assert_eq!(seen.len(), axis.len(), "{label}: axis {:?}", axis.keys);
        }
        for i in picked {
            let spec = sweep.case(i);
            let case = build_case(&sweep, &spec).unwrap_or_else(|e| panic!("{e}"));
            run_briefly(&format!("{label} {}", spec.id), case);
        }
    }
}

/// The point of axis `a` at case `index` (the last axis varies fastest).
fn axis_point(sweep: &Sweep, index: usize, a: usize) -> usize {
    let inner: usize = sweep.axes[a + 1..].iter().map(|x| x.len()).product();
    (index / inner) % sweep.axes[a].len()
}

#[test]
fn the_sea_sweep_is_table_9_10() {
    let sweep = load_sweep("iatr-sea.toml");
    let cases = sweep.cases();
    // Table 9.10 × engage/disengage: 2 winds × 24 WOD × 2 manoeuvres × 4 headings × 2 airwakes.
    assert_eq!(cases.len(), 2 * 24 * 2 * 4 * 2);
    let mut combos = BTreeSet::new();
    let (mut winds, mut wods, mut profiles, mut records, mut models) = (
        BTreeSet::new(),
        BTreeSet::new(),
        BTreeSet::new(),
        BTreeSet::new(),
        BTreeSet::new(),
    );
    for c in &cases {
        let t = &c.table;
        let wind = num(t, "environment.wind_kn") as i64;
        let wod = num(t, "environment.wod_deg") as i64;
        let profile = text(t, "manoeuvre.profile").to_string();
        let model = text(t, "environment.model").to_string();
        assert_eq!(text(t, "ship_motion.source"), "record", "{}", c.id);
        assert_eq!(
            text(t, "ship_motion.scaling"),
            "mach",
            "{}: §9.3.2 Mach-scales",
            c.id
        );
        assert_eq!(
            num(t, "ship_motion.scale"),
            1.0 / 6.0,
            "{}: 1/6 scale",
            c.id
        );
        let record = Path::new(text(t, "ship_motion.file"))
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        // Ship speed 10 kn in the experimental airwake's axial flow only (§9.3.2).
        let ship_speed = get(t, "environment.ship_speed_kn")
            .map_or(0.0, |_| num(t, "environment.ship_speed_kn"));
        let expected = if model == "crossflow" { 10.0 } else { 0.0 };
        assert_eq!(ship_speed, expected, "{}: {model}", c.id);
        assert!(get(t, "environment.turbulence").is_none(), "{}", c.id);
        combos.insert((wind, wod, profile.clone(), record.clone(), model.clone()));
        winds.insert(wind);
        wods.insert(wod);
        profiles.insert(profile);
        records.insert(record);
        models.insert(model);
    }
    assert_eq!(
        combos.len(),
        cases.len(),
        "every case is a different condition"
    );
    assert_eq!(winds, BTreeSet::from([25, 50]));
    assert_eq!(wods, (0..24).map(|i| 15 * i).collect::<BTreeSet<i64>>());
    assert_eq!(
        profiles,
        BTreeSet::from(["disengage".to_string(), "engage".to_string()])
    );
    // Hs 4 m, headings 0/30/60/90° to the waves, 10 kn: the files' names and their own headers.
    let headings = ["000", "030", "060", "090"];
    assert_eq!(
        records,
        headings
            .iter()
            .map(|h| format!("4_{h}_10"))
            .collect::<BTreeSet<_>>()
    );
    for h in headings {
        let file = sweeps_dir().join(format!("sea/4_{h}_10.csv"));
        let head = std::fs::read_to_string(&file).unwrap();
        let first = head.lines().next().unwrap();
        let deg: u32 = h.parse().unwrap();
        assert!(
            first.contains(&format!("Hs = 4 m, heading = {deg} deg"))
                && first.contains("ship speed = 10 kn"),
            "{}: {first}",
            file.display()
        );
    }
    assert_eq!(
        models,
        BTreeSet::from(["crossflow".to_string(), "ship_linear".to_string()])
    );
    // Built: the record spans 240 s full scale, 40 s at 1/6 Mach scale (Froude would give
    // 240/√6 ≈ 98 s); the ship-motion linear airwake has the thesis's κ = 0.25.
    let first_of = |model: &str| {
        let spec = cases
            .iter()
            .find(|c| text(&c.table, "environment.model") == model)
            .unwrap();
        build_case(&sweep, spec).unwrap()
    };
    let linear = first_of("ship_linear");
    let (t0, t1) = linear.inputs.ship.record_span_s().unwrap();
    assert!(
        t0.abs() < 1e-12 && (t1 - 240.0 / 6.0).abs() < 1e-9,
        "({t0}, {t1})"
    );
    match linear.inputs.aero.as_ref().unwrap().airwake.vertical() {
        Vertical::ShipLinear { kappa, .. } => assert_eq!(*kappa, 0.25),
        other => panic!("not ship_linear: {other:?}"),
    }
    let cross = first_of("crossflow");
    let wake = &cross.inputs.aero.as_ref().unwrap().airwake;
    assert_eq!(wake.model(), AirwakeModel::Crossflow);
    assert!((wake.ship_speed_m_s() - 10.0 * 1852.0 / 3600.0).abs() < 1e-12);
}

#[test]
fn the_turbulence_sweep_is_table_9_11_on_a_rolled_ship() {
    let sweep = load_sweep("iatr-turbulence.toml");
    let cases = sweep.cases();
    let (mut winds, mut wods, mut rolls, mut turbulences) = (
        BTreeSet::new(),
        BTreeSet::new(),
        BTreeSet::new(),
        BTreeSet::new(),
    );
    for c in &cases {
        let t = &c.table;
        // Engagement only, the experimental airwake, beam winds.
        assert_eq!(text(t, "manoeuvre.profile"), "engage", "{}", c.id);
        assert_eq!(text(t, "environment.model"), "crossflow", "{}", c.id);
        let wod = num(t, "environment.wod_deg") as i64;
        assert!(
            wod == 90 || wod == 270,
            "{}: WOD {wod} is not a beam wind",
            c.id
        );
        assert_eq!(text(t, "ship_motion.source"), "constant", "{}", c.id);
        winds.insert(num(t, "environment.wind_kn") as i64);
        wods.insert(wod);
        rolls.insert(num(t, "ship_motion.roll_deg") as i64);
        turbulences.insert(
            get(t, "environment.turbulence")
                .unwrap_or_else(|| panic!("{}: no turbulence", c.id))
                .to_string(),
        );
    }
    assert_eq!(winds, BTreeSet::from([45, 60]));
    assert_eq!(wods, BTreeSet::from([90, 270]));
    assert_eq!(rolls, BTreeSet::from([-10, -5, 0, 5, 10]));
    assert_eq!(cases.len(), 2 * 2 * 5 * turbulences.len());

    let disc: Vec<Vec3> = (0..12)
        .flat_map(|i| {
            let psi = i as f64 * std::f64::consts::PI / 6.0;
            [0.3, 1.0].map(move |x| Vec3::new(x * psi.cos(), x * psi.sin(), 0.0))
        })
        .collect();
    for spec in &cases {
        let case = build_case(&sweep, spec).unwrap();
        let roll = num(&spec.table, "ship_motion.roll_deg").to_radians();
        let ship = case.inputs.ship.at(1.0);
        assert_eq!(ship.attitude_rad, Vec3::new(roll, 0.0, 0.0), "{}", spec.id);
        // Positive roll puts the starboard side (−y) down: gravity in the deck frame leans to
        // starboard, g_S = (0, −g sin φ, −g cos φ).
        let g = case.inputs.gravity_m_s2;
        let g_s = ship.gravity_s(g);
        assert!(
            (g_s - Vec3::new(0.0, -g * roll.sin(), -g * roll.cos())).norm() < 1e-12,
            "{}: {g_s}",
            spec.id
        );
        // The hub frame tilts with the deck: the deck normal, in the ocean frame, leans to
        // starboard by the roll.
        let lane = BladeLane::new(&case.rotor, &case.inputs, 0);
        let normal = lane.inputs(1.0).ship.orientation * Vec3::z();
        assert!(
            (normal - Vec3::new(0.0, -roll.sin(), roll.cos())).norm() < 1e-12,
            "{}: {normal}",
            spec.id
        );
        // The airwake sees the roll once: the ship's, not an extra fixed roll of its own, and
        // it equals a level ship in an airwake rolled by `deck_roll_deg`.
        let wake = &case.inputs.aero.as_ref().unwrap().airwake;
        let Vertical::Crossflow(cf) = wake.vertical() else {
            panic!("{}: not crossflow", spec.id)
        };
        assert_eq!(cf.deck_roll_rad(), 0.0, "{}", spec.id);
        let mut level = spec.table.clone();
        level.remove("ship_motion");
        let env = level
            .get_mut("environment")
            .and_then(Value::as_table_mut)
            .unwrap();
        let mut crossflow = Table::new();
        crossflow.insert(
            "deck_roll_deg".into(),
            Value::Float(num(&spec.table, "ship_motion.roll_deg")),
        );
        env.insert("crossflow".into(), Value::Table(crossflow));
        let level = case_from_table("probe-level", &level);
        let level_wake = &level.inputs.aero.as_ref().unwrap().airwake;
        let radius = case.rotor.radius_m;
        for p in &disc {
            let p = p * radius;
            let rolled = wake.velocity(1.0, &p, &ship);
            let fixed = level_wake.velocity(1.0, &p, &ShipState::default());
            assert!(
                (rolled - fixed).norm() < 1e-9 * (1.0 + fixed.norm()),
                "{}: at {p}: rolled ship {rolled} vs rolled airwake {fixed}",
                spec.id
            );
        }
    }
}
