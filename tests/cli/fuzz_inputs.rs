//! Every example input under `sweeps/`, mutated the way careless input is (a key dropped, a list
//! item doubled, a value of the wrong type, NaN, ±inf, 0, negative or huge numbers, the file cut
//! short), through each command's library entry point up to the start of the work: every outcome
//! is `Ok` or an input error that names the file and a line or key — never a panic.
//!
//! The mutated files are checked, not run: a valid mutation of a 10 s case would take seconds per
//! try. The run length and sizes that bound a run are checked where a case is read (tested in
//! `input_limits`).

use bladesail::batch::case::Case;
use bladesail::commands::beam::build_problem;
use bladesail::input::airfoil::AirfoilCase;
use bladesail::input::beam::BeamFile;
use bladesail::input::SourceMap;
use bladesail::Error;
use proptest::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use toml::Value;

fn sweeps() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps")
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Case,
    Rotor,
    Beam,
    Section,
    Airfoil,
}

/// The example inputs: (kind, path).
fn examples() -> Vec<(Kind, PathBuf)> {
    let mut out = Vec::new();
    for (folder, kind) in [
        ("cases", Kind::Case),
        ("rotors", Kind::Rotor),
        ("beams", Kind::Beam),
        ("sections", Kind::Section),
        ("airfoils", Kind::Airfoil),
    ] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(sweeps().join(folder))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        out.extend(files.into_iter().map(|p| (kind, p)));
    }
    out
}

/// Every leaf of a TOML value: its path as indices into tables (by key) and arrays.
#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn leaves(value: &Value, path: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match value {
        Value::Table(t) => {
            for (k, v) in t {
                path.push(Step::Key(k.clone()));
                out.push(path.clone());
                leaves(v, path, out);
                path.pop();
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                path.push(Step::Index(i));
                out.push(path.clone());
                leaves(v, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(value: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(value, |v, step| match (v, step) {
        (Value::Table(t), Step::Key(k)) => t.get_mut(k),
        (Value::Array(a), Step::Index(i)) => a.get_mut(*i),
        _ => None,
    })
}

const NUMBERS: [f64; 9] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -1.0,
    1e300,
    -1e300,
    1e-300,
    4.0e9,
];

/// `text` mutated by `(what, pick, number)`.
fn mutate(text: &str, what: u8, pick: usize, number: usize) -> String {
    if what == 0 {
        // Cut short at a character boundary.
        let cut = pick % text.len().max(1);
        let cut = (0..=cut)
            .rev()
            .find(|&c| text.is_char_boundary(c))
            .unwrap_or(0);
        return text[..cut].to_string();
    }
    let Ok(mut doc) = text.parse::<toml::Table>().map(Value::Table) else {
        return text.to_string();
    };
    let mut paths = Vec::new();
    leaves(&doc, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        return text.to_string();
    }
    let path = &paths[pick % paths.len()];
    match what {
        // Drop the key or list item.
        1 => {
            let (last, parent) = path.split_last().expect("a leaf has a path");
            match (at(&mut doc, parent), last) {
                (Some(Value::Table(t)), Step::Key(k)) => {
                    t.remove(k);
                }
                (Some(Value::Array(a)), Step::Index(i)) => {
                    a.remove(*i);
                }
                _ => {}
            }
        }
        // Double a list item (a list one longer than it should be).
        2 => {
            let (last, parent) = path.split_last().expect("a leaf has a path");
            if let (Some(Value::Array(a)), Step::Index(i)) = (at(&mut doc, parent), last) {
                let copy = a[*i].clone();
                a.insert(*i, copy);
            }
        }
        // The wrong type.
        3 => {
            if let Some(v) = at(&mut doc, path) {
                *v = match v {
                    Value::String(_) => Value::Float(1.5),
                    Value::Array(_) | Value::Table(_) => Value::Integer(3),
                    _ => Value::String("yes".into()),
                };
            }
        }
        // A number out of any range.
        _ => {
            if let Some(v) = at(&mut doc, path) {
                let x = NUMBERS[number % NUMBERS.len()];
                *v = match v {
                    Value::Integer(_) if x.is_finite() && x.abs() < 9e18 => {
                        Value::Integer(x as i64)
                    }
                    _ => Value::Float(x),
                };
            }
        }
    }
    toml::to_string(&doc).unwrap_or_else(|_| text.to_string())
}

/// Checks a mutated input of `kind` (originally at `original`) as its command would.
fn check(kind: Kind, original: &Path, text: &str, scratch: &Path) -> bladesail::Result<()> {
    match kind {
        Kind::Case => Case::parse(original, text).map(|_| ()),
        Kind::Rotor => {
            let rotor = scratch.join("rotor.toml");
            std::fs::write(&rotor, text).unwrap();
            let case = "rotor = \"rotor.toml\"\n[manoeuvre]\nprofile = \"engage\"\n\
                        [numerics]\ndt_s = 1e-3\nt_end_s = 0.01\n";
            Case::parse(&scratch.join("case.toml"), case).map(|_| ())
        }
        Kind::Beam => {
            let (file, src): (BeamFile, SourceMap) = SourceMap::parse(original, text)?;
            build_problem(&file, &src).map(|_| ())
        }
        Kind::Section => bladesail::input::section::analyze_str(original, text).map(|_| ()),
        Kind::Airfoil => {
            // Beside copies of the original's neighbours, so its relative paths resolve.
            for entry in std::fs::read_dir(original.parent().unwrap()).unwrap() {
                let p = entry.unwrap().path();
                if p.extension().is_some_and(|e| e == "csv") {
                    std::fs::copy(&p, scratch.join(p.file_name().unwrap())).unwrap();
                }
            }
            let path = scratch.join(original.file_name().unwrap());
            std::fs::write(&path, text).unwrap();
            AirfoilCase::load(&path).map(|_| ())
        }
    }
}

fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_inputs_give_ok_or_an_input_error(
        file in any::<usize>(),
        what in 0u8..5,
        pick in any::<usize>(),
        number in any::<usize>(),
    ) {
        let examples = examples();
        let (kind, path) = &examples[file % examples.len()];
        let text = std::fs::read_to_string(path).unwrap();
        let mutated = mutate(&text, what, pick, number);
        let scratch = scratch_dir();
        let outcome = catch_unwind(AssertUnwindSafe(|| check(*kind, path, &mutated, &scratch)));
        let shown = || format!("{} ({kind:?}), mutation {what}/{pick}/{number}:\n{mutated}", path.display());
        match outcome {
            Err(_) => prop_assert!(false, "panicked on {}", shown()),
            Ok(Ok(())) => {}
            Ok(Err(Error::Input { file, line, key, message })) => {
                prop_assert!(!file.as_os_str().is_empty(), "no file: {message}; {}", shown());
                prop_assert!(line.is_some() || !key.is_empty(), "no line or key: {message}; {}", shown());
                prop_assert!(!message.is_empty(), "empty message; {}", shown());
            }
            Ok(Err(other)) => prop_assert!(false, "not an input error: {other}; {}", shown()),
        }
    }
}

#[test]
fn the_mutations_reach_the_checks() {
    // The same mutations over a fixed sequence: most must be refused (the checks are reached)
    // and some accepted (the mutation leaves valid files too), or the property above is empty.
    let examples = examples();
    let scratch = scratch_dir();
    let (mut ok, mut refused) = (0usize, 0usize);
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed as usize
    };
    for _ in 0..2000 {
        let (kind, path) = &examples[next() % examples.len()];
        let text = std::fs::read_to_string(path).unwrap();
        let mutated = mutate(&text, (next() % 5) as u8, next(), next());
        match check(*kind, path, &mutated, &scratch) {
            Ok(()) => ok += 1,
            Err(_) => refused += 1,
        }
    }
    eprintln!(
        "2000 mutations of {} inputs: {ok} accepted, {refused} refused",
        examples.len()
    );
    assert!(
        refused > 1000 && ok > 100,
        "{ok} accepted, {refused} refused"
    );
}
