//! Plots and the sweep report: the files are valid PNG/SVG, text renders with the embedded font,
//! one cell per grid point, threshold crossings outlined, failed cases grey, the strategy
//! comparison's numbers, atomic writes, and the summary naming the worst case.

use bladesail::output::plots::{
    history_plot, matched_percent_change, percent_change, shol_polar, strategy_comparison, Panel,
    PolarPoint, Series, Threshold,
};
use bladesail::output::report::{write_report, ReportOptions, ReportRow};
use bladesail::records::CaseMetrics;
use bladesail::Error;
use std::path::{Path, PathBuf};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A 5 × 12 SHOL grid: 10..50 kn, WOD 0..330°, value = a made-up downward deflection that is
/// largest (−7.5 %R) at 50 kn head wind.
fn grid(scale: f64) -> Vec<PolarPoint> {
    let mut points = Vec::new();
    for i in 1..=5 {
        for j in 0..12 {
            let wind_kn = 10.0 * i as f64;
            let wod_deg = 30.0 * j as f64;
            let value = -scale * wind_kn / 10.0 * (1.0 + 0.5 * wod_deg.to_radians().cos());
            points.push(PolarPoint {
                wind_kn,
                wod_deg,
                value,
            });
        }
    }
    points
}

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// Decodes an RGB PNG: (width, height, pixels).
fn decode_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(bytes[..8], PNG_SIGNATURE, "{} is not a PNG", path.display());
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Pixels darker than light grey in rows `rows` (text is black on white).
fn dark_pixels(width: u32, pixels: &[u8], rows: std::ops::Range<u32>) -> usize {
    rows.flat_map(|y| (0..width).map(move |x| ((y * width + x) * 3) as usize))
        .filter(|&i| pixels[i..i + 3].iter().all(|&c| c < 128))
        .count()
}

fn count(haystack: &str, needle: &str) -> usize {
    haystack.matches(needle).count()
}

/// Filled polygons in an SVG: the polar cells (the colour bar is made of rects).
fn cells(svg: &str) -> usize {
    count(svg, "<polygon")
}

fn outlines(svg: &str) -> usize {
    count(svg, "stroke=\"#000000\" stroke-width=\"3\"")
}

/// The trimmed contents of an SVG's `<text>` elements.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

fn grey_cells(svg: &str) -> usize {
    count(svg, "fill=\"#BEBEBE\"")
}

fn history(path: &Path, title: &str) -> bladesail::Result<()> {
    let t: Vec<f64> = (0..400).map(|k| k as f64 * 0.025).collect();
    let tip: Vec<f64> = t.iter().map(|t| -3.0 * (2.0 * t).sin()).collect();
    let elastic: Vec<f64> = t.iter().map(|t| -(3.0 * t).sin()).collect();
    let flap: Vec<f64> = t.iter().map(|t| 2.0 * (t - 5.0).tanh()).collect();
    history_plot(
        path,
        title,
        &[
            Panel {
                y_label: "tip displacement [%R]",
                series: vec![
                    Series {
                        label: "total",
                        x: &t,
                        values: &tip,
                    },
                    Series {
                        label: "elastic",
                        x: &t,
                        values: &elastic,
                    },
                ],
            },
            Panel {
                y_label: "flap hinge angle [deg]",
                series: vec![Series {
                    label: "blade 1",
                    x: &t,
                    values: &flap,
                }],
            },
        ],
    )
}

#[test]
fn history_png_is_valid_and_its_title_renders() {
    let dir = out_dir("history");
    let titled = dir.join("titled.png");
    let untitled = dir.join("untitled.png");
    history(&titled, "Engagement 40 kn WOD 270").unwrap();
    history(&untitled, "").unwrap();
    let (w, h, pixels) = decode_png(&titled);
    assert_eq!((w, h), (1000, 70 + 2 * 230));
    // The title band (above the first panel) holds the title's glyphs only: the same plot
    // without a title leaves it white, so the embedded font really draws text.
    let with_text = dark_pixels(w, &pixels, 0..30);
    let (_, _, blank) = decode_png(&untitled);
    let without_text = dark_pixels(w, &blank, 0..30);
    assert!(with_text > 100, "title band has {with_text} dark pixels");
    assert_eq!(
        without_text, 0,
        "untitled band has {without_text} dark pixels"
    );
    // Axis labels too: the left label column of the first panel is not blank.
    let label_column: usize = (60..270u32)
        .flat_map(|y| (0..80u32).map(move |x| ((y * w + x) * 3) as usize))
        .filter(|&i| pixels[i..i + 3].iter().all(|&c| c < 128))
        .count();
    assert!(
        label_column > 50,
        "y label/ticks have {label_column} dark pixels"
    );

    let svg = dir.join("history.svg");
    history(&svg, "Engagement 40 kn WOD 270").unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    for expected in [
        "Engagement 40 kn WOD 270",
        "time [s]",
        "flap hinge angle [deg]",
        "elastic",
    ] {
        assert!(text.contains(expected), "SVG lacks `{expected}`");
    }
}

#[test]
fn history_rejects_mismatched_series() {
    let dir = out_dir("mismatch");
    let err = history_plot(
        &dir.join("h.png"),
        "x",
        &[Panel {
            y_label: "y",
            series: vec![Series {
                label: "a",
                x: &[0.0, 1.0],
                values: &[0.0],
            }],
        }],
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("2 abscissae but 1 values"),
        "{err}"
    );
    let err = history(&dir.join("h.jpg"), "x").unwrap_err();
    assert!(err.to_string().contains(".png or .svg"), "{err}");
}

#[test]
fn polar_draws_one_cell_per_point_outlines_strikes_and_greys_failures() {
    let dir = out_dir("polar");
    let mut points = grid(1.0);
    points[3].value = f64::NAN; // 10 kn, WOD 90: failed
    points[40].value = f64::INFINITY; // 40 kn, WOD 120: failed
    let threshold = Threshold {
        level: -6.0,
        unsafe_below: true,
    };
    let strikes = points
        .iter()
        .filter(|p| threshold.is_unsafe(p.value))
        .count();
    // −5 (1 + cos(WOD)/2) < −6 at 50 kn for WOD 300..60: five cells.
    assert_eq!(strikes, 5);
    let files = shol_polar(
        &dir.join("sub/engage"),
        "SHOL engage baseline",
        &points,
        "max downward tip deflection [%R]",
        Some(threshold),
    )
    .unwrap();
    assert_eq!(
        files,
        vec![dir.join("sub/engage.png"), dir.join("sub/engage.svg")]
    );
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert!(svg.contains("SHOL engage baseline"));
    assert!(svg.contains("max downward tip deflection [%R]"));
    assert!(svg.contains("50 kn") && svg.contains("270°"));
    assert_eq!(cells(&svg), 60);
    assert_eq!(outlines(&svg), strikes);
    assert_eq!(grey_cells(&svg), 2);
    let (w, h, _) = decode_png(&files[0]);
    assert!(w > 500 && h > 500);

    // Unsafe above: the same grid with the limit on the other side outlines the rest.
    let above = Threshold {
        level: -6.0,
        unsafe_below: false,
    };
    let files = shol_polar(&dir.join("above"), "t", &points, "v", Some(above)).unwrap();
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert_eq!(
        outlines(&svg),
        60 - 5 - 1 - 2,
        "−6 itself is safe, failed ones are not outlined"
    );
}

#[test]
fn polar_rejects_duplicate_points() {
    let mut points = grid(1.0);
    points.push(points[7]);
    let err = shol_polar(&out_dir("dup").join("p"), "t", &points, "v", None).unwrap_err();
    assert!(err.to_string().contains("two grid points"), "{err}");
}

#[test]
fn percent_change_is_zero_for_the_baseline_and_minus_fifty_when_halved() {
    assert_eq!(percent_change(-8.0, -8.0), 0.0);
    assert_eq!(percent_change(-8.0, -4.0), -50.0);
    assert_eq!(percent_change(2.0, 3.0), 50.0);
    assert!(percent_change(0.0, 1.0).is_nan());
    assert!(percent_change(-1.0, f64::NAN).is_nan());

    let baseline = grid(1.0);
    let mut halved = grid(0.5);
    // WOD −30° is the grid's 330°; 60 kn has no baseline partner and is skipped.
    for p in halved.iter_mut().filter(|p| p.wod_deg == 330.0) {
        p.wod_deg = -30.0;
    }
    halved.push(PolarPoint {
        wind_kn: 60.0,
        wod_deg: 0.0,
        value: -1.0,
    });
    let same = matched_percent_change(&baseline, &baseline);
    assert_eq!(same.len(), 60);
    assert!(same.iter().all(|p| p.value == 0.0));
    let half = matched_percent_change(&baseline, &halved);
    assert_eq!(half.len(), 60);
    assert!(
        half.iter().all(|p| (p.value + 50.0).abs() < 1e-12),
        "{half:?}"
    );

    let dir = out_dir("compare");
    let files = strategy_comparison(
        &dir.join("compare"),
        "Strategies vs baseline",
        &baseline,
        &[("same".into(), baseline.clone()), ("halved".into(), halved)],
        "max downward tip deflection",
    )
    .unwrap();
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert!(svg.contains("Strategies vs baseline") && svg.contains("halved"));
    assert!(svg.contains("change of max downward tip deflection [%]"));
    assert_eq!(cells(&svg), 120, "60 matched cells per panel");
    decode_png(&files[0]);
}

#[test]
fn a_failed_write_leaves_no_partial_file() {
    let dir = out_dir("atomic");
    // The target is a directory, so the rename onto it fails after the temporary was written.
    let target = dir.join("taken.png");
    std::fs::create_dir_all(&target).unwrap();
    let err = history(&target, "t").unwrap_err();
    match &err {
        Error::Output { path, .. } => assert_eq!(path, &target),
        other => panic!("expected an output error, got {other}"),
    }
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("taken.png")],
        "{names:?}"
    );
    // A parent that is a file cannot be created.
    std::fs::write(dir.join("file"), b"x").unwrap();
    assert!(matches!(
        history(&dir.join("file/h.svg"), "t"),
        Err(Error::Output { .. })
    ));
}

fn rows() -> Vec<ReportRow> {
    let mut rows = Vec::new();
    for (strategy, scale) in [("baseline", 1.0), ("mfc-dc", 0.5)] {
        for p in grid(scale) {
            let metrics = CaseMetrics {
                tip_down_pct_r: p.value,
                tip_up_pct_r: -0.4 * p.value,
                ..CaseMetrics::default()
            };
            rows.push(ReportRow {
                case_id: format!("engage-{strategy}-{}-{}", p.wind_kn, p.wod_deg),
                wind_kn: p.wind_kn,
                wod_deg: p.wod_deg,
                manoeuvre: "engage".into(),
                strategy: strategy.into(),
                metrics,
                failed: None,
            });
        }
    }
    rows[13].failed = Some("Newton iteration failed at t = 3.2 s".into());
    rows
}

#[test]
fn report_writes_polars_comparisons_and_a_summary_naming_the_worst_case() {
    let dir = out_dir("report");
    let rows = rows();
    let options = ReportOptions {
        strike_threshold_pct_r: 6.0,
        baseline_strategy: "baseline".into(),
    };
    let summary = write_report(&dir, "Sweep IATR", &rows, &options).unwrap();
    // 2 strategies × (down, up) polars + (down, up) SHOL curves + (down, up) comparisons, each
    // PNG + SVG.
    assert_eq!(summary.plots.len(), 16);
    for plot in &summary.plots {
        assert!(plot.starts_with(dir.join("plots")), "{}", plot.display());
        let size = std::fs::metadata(plot).unwrap().len();
        assert!(size > 10_000, "{} has {size} bytes", plot.display());
    }
    assert!(dir
        .join("plots/shol_engage_baseline_tip_down_pct_r.svg")
        .exists());
    assert!(dir.join("plots/compare_engage_tip_up_pct_r.png").exists());
    let down =
        std::fs::read_to_string(dir.join("plots/shol_engage_baseline_tip_down_pct_r.svg")).unwrap();
    assert_eq!(outlines(&down), 5, "strike cells of the baseline");
    assert_eq!(grey_cells(&down), 1, "the failed case");
    let up =
        std::fs::read_to_string(dir.join("plots/shol_engage_baseline_tip_up_pct_r.svg")).unwrap();
    assert_eq!(outlines(&up), 0, "no threshold on the upward plot");
    // Keller's convention: both strategies side by side, one curve per wind speed, the strike
    // ring (red) on the downward plot only.
    let curves =
        std::fs::read_to_string(dir.join("plots/shol-curves_engage_tip_down_pct_r.svg")).unwrap();
    let texts = svg_texts(&curves);
    let n = |t: &str| texts.iter().filter(|s| *s == t).count();
    assert_eq!((n("baseline"), n("mfc-dc")), (1, 1), "{texts:?}");
    assert_eq!(n("tunnel strike 6 %R"), 2, "one ring per panel");
    assert_eq!(n("50 kn"), 2, "a 50 kn curve per panel");
    let curves_up =
        std::fs::read_to_string(dir.join("plots/shol-curves_engage_tip_up_pct_r.svg")).unwrap();
    assert!(!svg_texts(&curves_up)
        .iter()
        .any(|t| t.starts_with("tunnel strike")));

    assert_eq!((summary.cases_ok, summary.cases_failed), (119, 1));
    let base = &summary.groups[0];
    assert_eq!((base.strategy.as_str(), base.strike_cases), ("baseline", 5));
    let worst = base.worst_down.as_ref().unwrap();
    assert_eq!(worst.case_id, "engage-baseline-50-0");
    assert_eq!(worst.value_pct_r, -7.5);
    assert!(base.vs_baseline.is_none());
    let mfc = &summary.groups[1];
    assert_eq!(mfc.strike_cases, 0);
    let change = mfc.vs_baseline.as_ref().unwrap().tip_down.as_ref().unwrap();
    assert_eq!(
        change.matched_points, 59,
        "the failed baseline case is left out"
    );
    assert!((change.mean_pct + 50.0).abs() < 1e-9);
    assert!((change.max_pct + 50.0).abs() < 1e-9);
    assert!((change.envelope_pct + 50.0).abs() < 1e-9);

    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(md.starts_with("# Sweep IATR"));
    assert!(md.contains("120 cases: 119 ok, 1 failed"));
    assert!(md.contains("| engage | baseline | 59 | 1 | -7.50 | 50 | 0 | `engage-baseline-50-0`"));
    assert!(
        md.contains("| engage | mfc-dc | tip_down_pct_r | 59 | -50.0 | -50.0 | -50.0 | -50.0 |")
    );
    assert!(md.contains("`engage-baseline-20-30` (engage, baseline, 20 kn, WOD 30°): Newton"));
    assert!(md.contains(
        "[plots/compare_engage_tip_down_pct_r.svg](plots/compare_engage_tip_down_pct_r.svg)"
    ));

    let text = summary.to_string();
    assert!(
        text.contains("worst down -7.50 %R at 50 kn, WOD 0°"),
        "{text}"
    );
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["groups"][0]["strike_cases"], 5);
}

#[test]
fn report_notes_a_missing_baseline() {
    let dir = out_dir("nobase");
    let options = ReportOptions {
        strike_threshold_pct_r: 6.0,
        baseline_strategy: "none-such".into(),
    };
    let summary = write_report(&dir, "t", &rows(), &options).unwrap();
    assert_eq!(summary.plots.len(), 12, "polars and SHOL curves only");
    assert!(
        summary.notes[0].contains("`none-such`"),
        "{:?}",
        summary.notes
    );
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(md.contains("Note: manoeuvre `engage` has no case"));
}

/// A sweep over other axes at one wind and WOD (the Froude rotor's collectives, hub speeds,
/// rolls) gets its table and no one-cell polars.
#[test]
fn report_of_single_grid_points_draws_no_polars() {
    let dir = out_dir("single-point");
    let rows: Vec<ReportRow> = rows()
        .into_iter()
        .filter(|r| r.wind_kn == rows()[0].wind_kn && r.wod_deg == rows()[0].wod_deg)
        .collect();
    assert_eq!(rows.len(), 2, "one point of each strategy");
    let options = ReportOptions {
        strike_threshold_pct_r: 6.0,
        baseline_strategy: "baseline".into(),
    };
    let summary = write_report(&dir, "t", &rows, &options).unwrap();
    assert!(summary.plots.is_empty(), "{:?}", summary.plots);
    assert!(!dir.join("plots").exists());
    assert!(
        summary.notes[0].contains("single (wind, WOD) point"),
        "{:?}",
        summary.notes
    );
    assert_eq!(summary.groups.len(), 2, "both groups in the table");
}
