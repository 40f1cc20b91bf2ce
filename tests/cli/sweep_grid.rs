//! Sweep files and their expansion into cases: order, counts, ranges, zip groups, table values,
//! ids, and every bad input naming the sweep file, the line and the key.

use bladesail::batch::grid::CaseSpec;
use bladesail::input::sweep::Sweep;
use bladesail::Error;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use toml::Value;

const SECTIONS: &[&str] = &[
    "name",
    "rotor",
    "manoeuvre",
    "environment",
    "ship_motion",
    "actuation",
    "numerics",
    "output",
];

const BASE: &str = r#"name = "iatr-engage"
rotor = "../rotors/iatr.toml"

[manoeuvre]
phase = "engage"

[environment]
model = "uniform"
wind_kn = 40.0
wod_deg = 0.0
gust_factor = 1.0

[actuation]
strategy = "none"

[numerics]
dt_s = 0.005
t_end_s = 20.0

[output]
strike_threshold_pct_r = 20.0
"#;

const EXAMPLE: &str = r#"base = "cases/iatr-engage.toml"
[axes]
"environment.wind_kn" = [35, 45, 55, 60]
"environment.wod_deg" = { from = 0, to = 345, step = 15 }
"manoeuvre.phase" = ["engage", "disengage"]
"#;

const ZIP: &str = r#"
[[zip]]
"actuation.strategy" = ["none", "dc", "dc"]
"actuation.dc_voltage_v" = [0, 2000, -2000]
[output]
histories = ["c0003"]
strike_threshold_pct_r = 25.0
"#;

/// A fresh folder holding `cases/iatr-engage.toml`.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("cases")).unwrap();
    std::fs::write(dir.join("cases/iatr-engage.toml"), BASE).unwrap();
    dir
}

fn write(dir: &Path, file: &str, text: &str) -> PathBuf {
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

fn load(name: &str, text: &str) -> (PathBuf, bladesail::Result<Sweep>) {
    let dir = folder(name);
    let path = write(&dir, &format!("{name}.toml"), text);
    let sweep = Sweep::load(&path, SECTIONS);
    (path, sweep)
}

/// The 1-based line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("`{needle}` not in the text"))
        + 1
}

fn value_at<'a>(case: &'a CaseSpec, key: &str) -> &'a Value {
    let mut segments = key.split('.');
    let mut value = case.table.get(segments.next().unwrap()).unwrap();
    for s in segments {
        value = value
            .get(s)
            .unwrap_or_else(|| panic!("{} lacks {key}", case.id));
    }
    value
}

fn float(v: &Value) -> f64 {
    v.as_float()
        .or(v.as_integer().map(|i| i as f64))
        .expect("a number")
}

#[test]
fn example_expands_in_order_last_axis_fastest() {
    let (path, sweep) = load("example", EXAMPLE);
    let sweep = sweep.unwrap();
    assert_eq!(sweep.name, "example", "default name is the file stem");
    assert_eq!(sweep.axes.len(), 3);
    let cases = sweep.cases();
    assert_eq!(cases.len(), 4 * 24 * 2);
    assert_eq!(sweep.case_count(), 192);

    let point = |c: &CaseSpec| {
        (
            float(value_at(c, "environment.wind_kn")),
            float(value_at(c, "environment.wod_deg")),
            value_at(c, "manoeuvre.phase").as_str().unwrap().to_string(),
        )
    };
    assert_eq!(point(&cases[0]), (35.0, 0.0, "engage".into()));
    assert_eq!(point(&cases[1]), (35.0, 0.0, "disengage".into()));
    assert_eq!(point(&cases[2]), (35.0, 15.0, "engage".into()));
    assert_eq!(point(&cases[48]), (45.0, 0.0, "engage".into()));
    assert_eq!(point(&cases[191]), (60.0, 345.0, "disengage".into()));

    for (i, c) in cases.iter().enumerate() {
        assert_eq!(c.index, i);
        assert_eq!(c.id, format!("c{i:04}"));
        let keys: Vec<&str> = c.axis_values.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "environment.wind_kn",
                "environment.wod_deg",
                "manoeuvre.phase"
            ]
        );
    }
    // The rest of the base is kept, paths untouched; they resolve against the base's folder.
    let c = &cases[7];
    assert_eq!(value_at(c, "environment.gust_factor").as_float(), Some(1.0));
    assert_eq!(value_at(c, "rotor").as_str(), Some("../rotors/iatr.toml"));
    assert_eq!(sweep.base_dir, path.parent().unwrap().join("cases"));
    // The range of integers gives integers, the list keeps its integers.
    assert_eq!(
        cases[2].axis_values[1],
        ("environment.wod_deg".into(), Value::Integer(15))
    );
    assert_eq!(
        cases[0].axis_values[0],
        ("environment.wind_kn".into(), Value::Integer(35))
    );
}

#[test]
fn axes_follow_file_order_not_key_order() {
    let text = r#"base = "cases/iatr-engage.toml"
[[zip]]
"numerics.dt_s" = [0.01, 0.005]
"actuation.strategy" = ["none", "dc"]
[axes]
"manoeuvre.phase" = ["engage", "disengage"]
"environment.wind_kn" = [35, 45, 55]
"#;
    let (_, sweep) = load("order", text);
    let sweep = sweep.unwrap();
    let keys: Vec<Vec<&str>> = sweep
        .axes
        .iter()
        .map(|a| a.keys.iter().map(|k| k.as_str()).collect())
        .collect();
    assert_eq!(
        keys,
        vec![
            vec!["numerics.dt_s", "actuation.strategy"],
            vec!["manoeuvre.phase"],
            vec!["environment.wind_kn"],
        ]
    );
    let cases = sweep.cases();
    assert_eq!(cases.len(), 12);
    assert_eq!(float(value_at(&cases[1], "environment.wind_kn")), 45.0);
    assert_eq!(
        value_at(&cases[3], "manoeuvre.phase").as_str(),
        Some("disengage")
    );
    assert_eq!(float(value_at(&cases[6], "numerics.dt_s")), 0.005);
    assert_eq!(
        value_at(&cases[6], "actuation.strategy").as_str(),
        Some("dc")
    );
}

#[test]
fn zip_keys_vary_together_as_the_last_axis() {
    let (_, sweep) = load("zip", &format!("{EXAMPLE}{ZIP}"));
    let sweep = sweep.unwrap();
    let cases = sweep.cases();
    assert_eq!(cases.len(), 4 * 24 * 2 * 3);
    let actuation = |c: &CaseSpec| {
        (
            value_at(c, "actuation.strategy")
                .as_str()
                .unwrap()
                .to_string(),
            value_at(c, "actuation.dc_voltage_v").as_integer().unwrap(),
        )
    };
    assert_eq!(actuation(&cases[0]), ("none".into(), 0));
    assert_eq!(actuation(&cases[1]), ("dc".into(), 2000));
    assert_eq!(actuation(&cases[2]), ("dc".into(), -2000));
    assert_eq!(actuation(&cases[3]), ("none".into(), 0));
    assert_eq!(
        value_at(&cases[3], "manoeuvre.phase").as_str(),
        Some("disengage")
    );
    let keys: Vec<&str> = cases[0]
        .axis_values
        .iter()
        .map(|(k, _)| k.as_str())
        .collect();
    assert_eq!(
        keys,
        [
            "environment.wind_kn",
            "environment.wod_deg",
            "manoeuvre.phase",
            "actuation.strategy",
            "actuation.dc_voltage_v"
        ]
    );
    assert_eq!(cases.last().unwrap().id, "c0575");
    assert_eq!(sweep.output.histories, ["c0003"]);
    assert_eq!(sweep.output.strike_threshold_pct_r, Some(25.0));
    assert_eq!(
        value_at(&cases[9], "output.strike_threshold_pct_r").as_float(),
        Some(25.0),
        "the sweep's threshold replaces the base's 20"
    );
}

#[test]
fn ranges_include_their_end_within_a_billionth_of_a_step() {
    let text = r#"base = "cases/iatr-engage.toml"
[axes]
"environment.wind_kn" = { from = 0.0, to = 0.3, step = 0.1 }
"environment.wod_deg" = { from = 0, to = 10, step = 3 }
"environment.gust_factor" = { from = 1.5, to = 1.5, step = 1 }
"#;
    let (_, sweep) = load("ranges", text);
    let sweep = sweep.unwrap();
    let values =
        |a: usize| -> Vec<Value> { sweep.axes[a].points.iter().map(|p| p[0].clone()).collect() };
    // 3 × 0.1 = 0.30000000000000004 > 0.3, yet within 1e-9·step of `to`: included.
    assert_eq!(
        values(0),
        [0.0, 0.1, 0.2, 0.30000000000000004].map(Value::Float)
    );
    // 10 is not on the grid 0, 3, 6, 9.
    assert_eq!(values(1), [0, 3, 6, 9].map(Value::Integer));
    assert_eq!(values(2), [Value::Float(1.5)]);
    assert_eq!(sweep.case_count(), 16);
}

#[test]
fn table_values_replace_sub_tables_and_add_optional_sections() {
    let text = r#"name = "sea-states"
[base]
rotor = "rotors/iatr.toml"
[base.environment]
model = "uniform"
wind_kn = 40.0
[axes]
"ship_motion" = [{ roll_deg = 2.0, period_s = 8.0 }, { roll_deg = 4.0, period_s = 9.5 }]
"environment.turbulence" = [{ seed = 1 }, { seed = 2, length_m = 12.5 }]
"numerics.dt_s" = [0.01]
"#;
    let (path, sweep) = load("tables", text);
    let sweep = sweep.unwrap();
    assert_eq!(sweep.name, "sea-states");
    assert_eq!(
        sweep.base_dir,
        path.parent().unwrap(),
        "inline base: the sweep's folder"
    );
    let cases = sweep.cases();
    assert_eq!(cases.len(), 4);
    assert_eq!(
        float(value_at(&cases[2], "ship_motion.period_s")),
        9.5,
        "ship_motion is absent from the base: the axis adds it"
    );
    assert_eq!(
        value_at(&cases[1], "environment.turbulence.length_m").as_float(),
        Some(12.5)
    );
    assert_eq!(
        value_at(&cases[1], "environment.wind_kn").as_float(),
        Some(40.0)
    );
    assert_eq!(
        value_at(&cases[0], "numerics.dt_s").as_float(),
        Some(0.01),
        "a key of a section the base omits creates the section"
    );
    assert!(cases[0].axis_values[0].1.is_table());
}

#[test]
fn ids_are_stable_and_widen_with_the_count() {
    let (_, first) = load("ids", &format!("{EXAMPLE}{ZIP}"));
    let (_, again) = load("ids", &format!("{EXAMPLE}{ZIP}"));
    let (first, again) = (first.unwrap(), again.unwrap());
    assert_eq!(first.cases(), again.cases());
    assert_eq!(first.hash, again.hash);
    assert_eq!(first.hash.len(), 64);

    let text = r#"base = "cases/iatr-engage.toml"
[axes]
"environment.wind_kn" = { from = 0, to = 10000, step = 1 }
"#;
    let (_, wide) = load("wide", text);
    let wide = wide.unwrap();
    assert_eq!(wide.case(0).id, "c00000");
    assert_eq!(wide.case(10_000).id, "c10000");
    assert_eq!(
        value_at(&wide.case(10_000), "environment.wind_kn").as_integer(),
        Some(10_000)
    );
}

#[test]
fn the_hash_covers_the_external_base_case() {
    let dir = folder("hash");
    let path = write(&dir, "s.toml", EXAMPLE);
    let before = Sweep::load(&path, SECTIONS).unwrap().hash;
    std::fs::write(
        dir.join("cases/iatr-engage.toml"),
        BASE.replace("40.0", "41.0"),
    )
    .unwrap();
    let after = Sweep::load(&path, SECTIONS).unwrap().hash;
    assert_ne!(before, after);
}

/// Loads `text`, expects an input error of that file, and returns (line, key, message).
fn bad(name: &str, text: &str) -> (Option<usize>, String, String) {
    let (path, result) = load(name, text);
    match result {
        Err(e @ Error::Input { .. }) => {
            let shown = e.to_string();
            let Error::Input {
                file,
                line,
                key,
                message,
            } = e
            else {
                unreachable!()
            };
            assert_eq!(file, path, "the error names the sweep file: {shown}");
            assert!(shown.contains(&path.display().to_string()), "{shown}");
            (line, key, message)
        }
        Err(e) => panic!("expected an input error, got {e}"),
        Ok(_) => panic!("bad sweep was accepted:\n{text}"),
    }
}

#[test]
fn missing_base_names_the_base_key() {
    let text = "base = \"cases/nope.toml\"\n[axes]\n\"environment.wind_kn\" = [35]\n";
    let (line, key, message) = bad("missing", text);
    assert_eq!((line, key.as_str()), (Some(1), "base"));
    assert!(message.contains("nope.toml"), "{message}");

    let text = "base = 3\n";
    let (line, key, message) = bad("base-number", text);
    assert_eq!((line, key.as_str()), (Some(1), "base"));
    assert!(
        message.contains("path") && message.contains("table"),
        "{message}"
    );
}

#[test]
fn unknown_section_lists_the_allowed_ones() {
    let text = "base = \"cases/iatr-engage.toml\"\n[axes]\n\"enviroment.wind_kn\" = [35]\n";
    let (line, key, message) = bad("section", text);
    assert_eq!((line, key.as_str()), (Some(3), "axes.enviroment.wind_kn"));
    assert!(
        message.contains("enviroment") && message.contains("environment, ship_motion"),
        "{message}"
    );
}

#[test]
fn empty_list_is_refused() {
    let text = "base = \"cases/iatr-engage.toml\"\n[axes]\n\"environment.wind_kn\" = [35]\n\"manoeuvre.phase\" = []\n";
    let (line, key, message) = bad("empty", text);
    assert_eq!((line, key.as_str()), (Some(4), "axes.manoeuvre.phase"));
    assert!(message.contains("at least one value"), "{message}");
}

#[test]
fn bad_ranges_say_what_a_range_is() {
    let head = "base = \"cases/iatr-engage.toml\"\n[axes]\n";
    let cases = [
        (
            "{ from = 0, to = 345, step = 0 }",
            "axes.environment.wod_deg.step",
            "> 0",
        ),
        (
            "{ from = 0, to = 345, step = -15 }",
            "axes.environment.wod_deg.step",
            "> 0",
        ),
        (
            "{ from = 90, to = 0, step = 15 }",
            "axes.environment.wod_deg.to",
            "≥ from",
        ),
        ("{ from = 0, to = 345 }", "axes.environment.wod_deg", "step"),
        (
            "{ from = 0, to = 345, step = 15, by = 1 }",
            "axes.environment.wod_deg.by",
            "from, to and step",
        ),
        (
            "{ from = \"0\", to = 345, step = 15 }",
            "axes.environment.wod_deg.from",
            "number",
        ),
        (
            "{ from = 0, to = 1, step = 1e-9 }",
            "axes.environment.wod_deg.step",
            "1000000",
        ),
        ("30", "axes.environment.wod_deg", "range"),
        (
            "{ from = 0, to = 9007199254740993, step = 1 }",
            "axes.environment.wod_deg.to",
            "2^53",
        ),
    ];
    for (i, (range, want_key, hint)) in cases.iter().enumerate() {
        let text = format!("{head}\"environment.wod_deg\" = {range}\n");
        let (line, key, message) = bad(&format!("range{i}"), &text);
        assert_eq!(line, Some(3), "{range}");
        assert_eq!(&key, want_key, "{range}");
        assert!(message.contains(hint), "{range}: {message}");
    }
}

#[test]
fn an_unquoted_dotted_key_gets_a_hint() {
    let text = "base = \"cases/iatr-engage.toml\"\n[axes]\nenvironment.wind_kn = [35]\n";
    let (line, key, message) = bad("unquoted", text);
    assert_eq!((line, key.as_str()), (Some(3), "axes.environment.wind_kn"));
    assert!(message.contains("must be quoted"), "{message}");
}

#[test]
fn unequal_zip_group_names_the_short_key() {
    let text = r#"base = "cases/iatr-engage.toml"
[[zip]]
"actuation.strategy" = ["none", "dc", "dc"]
"actuation.dc_voltage_v" = [0, 2000]
"#;
    let (line, key, message) = bad("unequal", text);
    assert_eq!(line, Some(line_of(text, "dc_voltage_v")));
    assert_eq!(key, "zip[0].actuation.dc_voltage_v");
    assert!(
        message.contains("has 2 values") && message.contains("has 3"),
        "{message}"
    );
}

#[test]
fn a_key_on_two_axes_is_refused() {
    let text = r#"base = "cases/iatr-engage.toml"
[axes]
"environment.wind_kn" = [35, 45]
[[zip]]
"environment.wind_kn" = [50, 60]
"actuation.strategy" = ["none", "dc"]
"#;
    let (line, key, message) = bad("duplicate", text);
    assert_eq!(line, Some(5));
    assert_eq!(key, "zip[0].environment.wind_kn");
    assert!(message.contains("already swept at line 3"), "{message}");

    let text = r#"base = "cases/iatr-engage.toml"
[axes]
"environment" = [{ model = "uniform", wind_kn = 30.0 }]
"environment.wind_kn" = [35, 45]
"#;
    let (line, key, message) = bad("nested", text);
    assert_eq!((line, key.as_str()), (Some(4), "axes.environment.wind_kn"));
    assert!(
        message.contains("`environment` is already swept"),
        "{message}"
    );
}

#[test]
fn more_than_a_million_cases_is_refused() {
    let text = r#"base = "cases/iatr-engage.toml"
[axes]
"environment.wind_kn" = { from = 0, to = 100, step = 1 }
"environment.wod_deg" = { from = 0, to = 100, step = 1 }
"environment.gust_factor" = { from = 0, to = 100, step = 1 }
"#;
    let (line, key, message) = bad("huge", text);
    assert_eq!((line, key.as_str()), (Some(2), "axes"));
    assert!(
        message.contains("101 × 101 × 101") && message.contains("at most 1000000"),
        "{message}"
    );
    let (_, at_limit) = load("limit", &text.replace("to = 100", "to = 99"));
    assert_eq!(
        at_limit.unwrap().case_count(),
        1_000_000,
        "the limit itself is allowed"
    );
}

#[test]
fn values_and_paths_that_cannot_be_set_are_refused() {
    let head = "base = \"cases/iatr-engage.toml\"\n[axes]\n";
    let cases = [
        (
            "\"environment.wind_kn\" = [35, \"45\"]",
            "axes.environment.wind_kn",
            "one kind",
        ),
        (
            "\"environment.wind_kn\" = [[35, 45]]",
            "axes.environment.wind_kn[0]",
            "not a list",
        ),
        (
            "\"environment.wind_kn\" = [nan]",
            "axes.environment.wind_kn[0]",
            "finite",
        ),
        (
            "\"rotor.blades\" = [3, 4]",
            "axes.rotor.blades",
            "`rotor` is a string",
        ),
        (
            "\"environment.turbulence.seed\" = [1, 2]",
            "axes.environment.turbulence.seed",
            "`environment.turbulence` is not in the base case",
        ),
        (
            "\"environment..wind_kn\" = [35]",
            "axes.environment..wind_kn",
            "dotted path",
        ),
    ];
    for (i, (axis, want_key, hint)) in cases.iter().enumerate() {
        let text = format!("{head}{axis}\n");
        let (line, key, message) = bad(&format!("value{i}"), &text);
        assert_eq!(line, Some(3), "{axis}");
        assert_eq!(&key, want_key, "{axis}");
        assert!(message.contains(hint), "{axis}: {message}");
    }
}

#[test]
fn unknown_keys_and_history_ids_are_refused() {
    let text = format!("{EXAMPLE}[outputs]\nhistories = []\n");
    let (line, _, message) = bad("unknown-key", &text);
    assert_eq!(line, Some(line_of(&text, "[outputs]")));
    assert!(message.contains("outputs"), "{message}");

    let text = format!("{EXAMPLE}[output]\nhistories = [\"c0003\", \"c0192\"]\n");
    let (line, key, message) = bad("history", &text);
    assert_eq!(line, Some(line_of(&text, "histories")));
    assert_eq!(key, "output.histories[1]");
    assert!(message.contains("c0000 to c0191"), "{message}");
}

#[test]
fn validate_runs_on_every_case_and_wraps_the_first_error() {
    let (path, sweep) = load("validate", &format!("{EXAMPLE}{ZIP}"));
    let sweep = sweep.unwrap();
    let seen = AtomicUsize::new(0);
    sweep
        .validate(|_| {
            seen.fetch_add(1, Ordering::Relaxed);
            Ok(())
        })
        .unwrap();
    assert_eq!(seen.load(Ordering::Relaxed), 576);

    let too_windy = |case: &CaseSpec| {
        if float(value_at(case, "environment.wind_kn")) >= 55.0 {
            Err(Error::Input {
                file: PathBuf::from("case"),
                line: None,
                key: "environment.wind_kn".into(),
                message: "must lie in [0, 50] (got 55)".into(),
            })
        } else {
            Ok(())
        }
    };
    let Err(Error::Input {
        file,
        line,
        key,
        message,
    }) = sweep.validate(too_windy)
    else {
        panic!("the failing case was accepted")
    };
    assert_eq!(file, path);
    assert_eq!(key, "environment.wind_kn");
    assert_eq!(
        line,
        Some(line_of(EXAMPLE, "wind_kn")),
        "points at the swept key's axis"
    );
    // The first failing case: wind 55 is the 3rd wind value, 24 × 2 × 3 = 144 cases each.
    assert!(message.starts_with("case c0288 ("), "{message}");
    assert!(
        message.contains("environment.wind_kn = 55")
            && message.contains("manoeuvre.phase = \"engage\""),
        "{message}"
    );
    assert!(
        message.contains("must lie in [0, 50] (got 55)"),
        "{message}"
    );

    let Err(Error::Input {
        line, key, message, ..
    }) = sweep.validate(|_| Err(Error::Gpu("no adapter".into())))
    else {
        panic!("the failing case was accepted")
    };
    assert_eq!((line, key.as_str()), (None, ""));
    assert!(
        message.starts_with("case c0000 (") && message.ends_with("no adapter"),
        "{message}"
    );
}

#[test]
fn a_case_table_with_an_unknown_key_names_the_key() {
    // A sweep's case is typed from its table; an unknown key comes back under its full path,
    // so that the sweep can point at the axis that set it.
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/cases");
    let text = std::fs::read_to_string(cases.join("iatr-engage.toml")).unwrap();
    let mut table: toml::Table = toml::from_str(&text).unwrap();
    table["environment"]
        .as_table_mut()
        .unwrap()
        .insert("wind_knots".into(), Value::Float(20.0));
    let path = cases.join("c0000.toml");
    match bladesail::batch::case::Case::from_table(&path, table) {
        Err(Error::Input { key, message, .. }) => {
            assert_eq!(key, "environment.wind_knots", "{message}");
            assert!(message.contains("unknown field `wind_knots`"), "{message}");
        }
        Err(other) => panic!("{other}"),
        Ok(_) => panic!("an unknown key was accepted"),
    }
}
