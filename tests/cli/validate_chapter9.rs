//! `bladesail validate chapter9 --quick` end to end (WOD every 45°): the report is written, and
//! each row the full run reproduces (docs/validation/chapter-9-table.md) is reproduced here too,
//! with the thesis's number checked beside the verdict.

use bladesail::commands::validate::{
    run, select, Check, ValidateOptions, ValidationReport, Verdict,
};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn report() -> &'static ValidationReport {
    static REPORT: OnceLock<ValidationReport> = OnceLock::new();
    REPORT.get_or_init(|| {
        let out = std::env::temp_dir().join(format!("bladesail-validate-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let options = ValidateOptions {
            sweeps_dir: Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps"),
            out_dir: PathBuf::from(&out),
            quick: true,
            threads: None,
            show_progress: false,
            publish: None,
        };
        let chapters = select(&["chapter9".to_string()]).unwrap();
        let mut run = run(&chapters, &options).expect("validate chapter9 --quick runs");
        assert_eq!(run.chapters.len(), 1);
        run.chapters.remove(0)
    })
}

fn row(id: &str) -> &'static Check {
    report()
        .checks
        .iter()
        .find(|c| c.id == id)
        .unwrap_or_else(|| panic!("no row {id}"))
}

fn reproduced(id: &str) -> &'static Check {
    let c = row(id);
    assert_eq!(
        c.verdict,
        Verdict::Reproduced,
        "{id}: {} ({})",
        c.bladesail,
        c.note
    );
    c
}

/// The numbers in a row's `bladesail` text, in order.
fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+'))
        .filter_map(|t| t.trim_end_matches('.').parse().ok())
        .collect()
}

#[test]
fn the_report_is_written_with_every_statement() {
    let r = report();
    let md = std::fs::read_to_string(&r.markdown_path).unwrap();
    for id in [
        "C1", "C2", "R1", "R1b", "R2", "R2b", "R3", "R4", "S1", "S2", "S3", "S3b", "S4", "D1",
        "D2a", "D2b", "D2c", "G", "D3", "D3b", "D4", "D4b", "M", "T",
    ] {
        assert!(md.contains(&format!("| {id} |")), "row {id} missing");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&r.json_path).unwrap()).unwrap();
    assert_eq!(json["checks"].as_array().unwrap().len(), r.checks.len());
    assert_eq!(
        r.reproduced + r.not_reproduced + r.not_checkable,
        r.checks.len()
    );
    // The grids keep their sweep folders, SHOL curves included.
    let curves = r
        .markdown_path
        .parent()
        .unwrap()
        .join("engage-winds/results/plots/shol-curves_engage_tip_down_pct_r.svg");
    assert!(curves.is_file(), "{}", curves.display());
}

#[test]
fn positive_voltage_twists_nose_up_as_section_9_3_1_says() {
    // §9.3.1: "twist the blade in a positive sense"; Eq. 9.3 in the law of Eq. 2.70 gives a
    // free tip twist of +1.50° (MFC) and +1.13° (AFC) at 2000 V.
    for (id, free_deg) in [("C1", 1.50), ("C2", 1.13)] {
        let at_rest = numbers(&reproduced(id).bladesail)[0];
        assert!(
            at_rest > 0.0 && (at_rest - free_deg).abs() < 0.15 * free_deg,
            "{id}: {at_rest}"
        );
    }
}

#[test]
fn dc_mfc_cuts_the_downward_deflection_by_about_28_percent() {
    // §9.3.1: DC MFC at 2000 V reduces the maximum downward tip deflection "by as much as 28%".
    let largest = numbers(&reproduced("S2").bladesail)[0];
    assert!(
        (largest - 28.0).abs() <= 3.0,
        "largest reduction {largest} %"
    );
}

#[test]
fn upward_deflections_are_much_smaller_than_downward_ones() {
    // §9.3 (Fig. 9.16): the upward deflections are much smaller than the downward ones.
    let n = numbers(&reproduced("R3").bladesail);
    let (up, down) = (n[1], n[3]);
    assert!(
        up > 0.0 && down < 0.0 && up < 0.75 * down.abs(),
        "up {up}, down {down}"
    );
}

#[test]
fn the_downward_deflection_grows_with_the_wind_speed() {
    // Fig. 9.16: 35 → 60 kn, each speed's worst downward deflection deeper than the last.
    reproduced("R1b");
}

#[test]
fn the_switch_times_match_tables_9_6_to_9_9_and_h1_to_h3() {
    // 28 cells of t_critical; Table 9.6 at 60 kn: 3.838 s. The azimuthal part ≈ 20 % of t_e.
    reproduced("D3b");
    reproduced("D3");
}
