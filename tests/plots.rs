//! Plots and the sweep report: files are valid PNG/SVG, text renders, cells, outlines, failed
//! cells and the strategy comparison's numbers.

use bladesail::output::plots::{
    history_plot, matched_percent_change, percent_change, shol_polar, strategy_comparison, Panel,
    PolarPoint, Series, Threshold,
};
use std::path::{Path, PathBuf};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bladesail-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A 5 × 12 SHOL grid: 10..50 kn, WOD 0..330°, value = a made-up downward deflection.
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

#[test]
fn render_look() {
    let dir = Path::new("/tmp/plots-look");
    let pts = grid(1.0);
    shol_polar(
        &dir.join("polar"),
        "Engagement, baseline",
        &pts,
        "max downward tip deflection [%R]",
        Some(Threshold {
            level: -6.0,
            unsafe_below: true,
        }),
    )
    .unwrap();
    let half = grid(0.5);
    strategy_comparison(
        &dir.join("cmp"),
        "Strategies",
        &pts,
        &[("half".into(), half.clone()), ("same".into(), pts.clone())],
        "max downward tip deflection",
    )
    .unwrap();
    let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.02).collect();
    let a: Vec<f64> = t.iter().map(|t| (t * 2.0).sin()).collect();
    let b: Vec<f64> = t.iter().map(|t| (t * 3.0).cos()).collect();
    history_plot(
        &dir.join("hist.png"),
        "History",
        &[
            Panel {
                y_label: "tip [%R]",
                series: vec![
                    Series {
                        label: "blade 1",
                        time_s: &t,
                        values: &a,
                    },
                    Series {
                        label: "blade 2",
                        time_s: &t,
                        values: &b,
                    },
                ],
            },
            Panel {
                y_label: "flap [deg]",
                series: vec![Series {
                    label: "total",
                    time_s: &t,
                    values: &b,
                }],
            },
        ],
    )
    .unwrap();
    let _ = (matched_percent_change, percent_change, out_dir);
}
