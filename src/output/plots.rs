//! Plots on plain slices: stacked time histories (thesis Fig. 9.14) and other stacked line
//! panels (Figs. 5.4, 5.6), SHOL curves as the thesis draws them (Keller's convention, Figs.
//! 9.16–9.21), SHOL colour-band polars, and the strategy comparison as percent change (Figs.
//! 9.53–9.54).
//!
//! Both polar views put the wind-over-deck angle (WOD) on the azimuth with 0° at the top (bow,
//! head wind) increasing clockwise, so starboard winds (WOD 90°) sit on the right. In the SHOL
//! curves the radius is the deflection's magnitude (%R), one closed curve per wind speed, with
//! the tunnel-strike threshold a marked ring: a curve outside the ring strikes. In the
//! colour-band polars the radius is the wind speed (rings labelled in kn) and each grid point
//! an annular cell that spans half the spacing to its neighbours in wind and in WOD.
//!
//! Text is drawn with DejaVu Sans embedded in the binary (`assets/fonts/`), so rendering needs
//! no system font, fontconfig or freetype. Every file is written to a temporary sibling and
//! renamed into place, so a failed write leaves nothing partial behind.

use crate::error::{Error, Result};
use crate::output::atomic::write_atomic;
use plotters::coord::{cartesian::Cartesian2d, types::RangedCoordf64, Shift};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

static FONT_DATA: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FONT: &str = "sans-serif";

/// Grid values closer than this are the same grid line (kn or deg).
const GRID_TOLERANCE: f64 = 1e-9;
/// Arc resolution of the polar cells.
const ARC_STEP_DEG: f64 = 2.0;
/// Half-width of a cell that has no neighbour in that direction.
const LONE_HALF_WIDTH_KN: f64 = 2.5;
const LONE_HALF_WIDTH_DEG: f64 = 7.5;
/// The comparison's colour scale saturates here, so near-zero baselines do not wash it out.
const COMPARISON_SCALE_CAP_PCT: f64 = 100.0;
const COLOUR_BAR_STEPS: usize = 64;

/// Fill of cells whose value is not finite (failed cases), and their cross.
pub const FAILED_FILL: RGBColor = RGBColor(190, 190, 190);
const FAILED_CROSS: RGBColor = RGBColor(80, 80, 80);
/// Stroke of the outline around cells past the threshold.
pub const OUTLINE_COLOUR: RGBColor = RGBColor(0, 0, 0);
pub const OUTLINE_WIDTH: u32 = 3;
const GRID_COLOUR: RGBColor = RGBColor(110, 110, 110);

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// One line of a panel: its abscissae (the time, in a history) and its values.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    pub label: &'a str,
    pub x: &'a [f64],
    pub values: &'a [f64],
}

/// One panel of a history plot: its y-axis label (with units) and its lines.
#[derive(Clone, Debug)]
pub struct Panel<'a> {
    pub y_label: &'a str,
    pub series: Vec<Series<'a>>,
}

/// One grid point of a SHOL polar plot. A non-finite `value` marks a failed case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarPoint {
    pub wind_kn: f64,
    pub wod_deg: f64,
    pub value: f64,
}

/// The limit outlined on a polar plot. With `unsafe_below` the cells with `value < level` are
/// unsafe (tunnel strike: downward deflections are negative, so the level is `-|limit|`);
/// otherwise those with `value > level`. Values equal to the level, and non-finite ones, are not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Threshold {
    pub level: f64,
    pub unsafe_below: bool,
}

impl Threshold {
    pub fn is_unsafe(&self, value: f64) -> bool {
        if !value.is_finite() {
            false
        } else if self.unsafe_below {
            value < self.level
        } else {
            value > self.level
        }
    }
}

/// Percent change of `value` relative to `baseline`: `100 (value − baseline) / baseline`. For
/// values of the same sign this is the change of magnitude, so a strategy that halves a
/// (negative) downward deflection gives −50 %. A zero or non-finite baseline gives NaN.
pub fn percent_change(baseline: f64, value: f64) -> f64 {
    if baseline == 0.0 || !baseline.is_finite() || !value.is_finite() {
        return f64::NAN;
    }
    100.0 * (value - baseline) / baseline
}

/// The percent change of each strategy point against the baseline point at the same wind speed
/// and WOD (WOD compared modulo 360°). Strategy points without a baseline partner are skipped.
pub fn matched_percent_change(baseline: &[PolarPoint], strategy: &[PolarPoint]) -> Vec<PolarPoint> {
    strategy
        .iter()
        .filter_map(|s| {
            baseline
                .iter()
                .find(|b| same_grid_point(b, s))
                .map(|b| PolarPoint {
                    value: percent_change(b.value, s.value),
                    ..*s
                })
        })
        .collect()
}

fn same_grid_point(a: &PolarPoint, b: &PolarPoint) -> bool {
    let dwod = (a.wod_deg - b.wod_deg).rem_euclid(360.0);
    (a.wind_kn - b.wind_kn).abs() <= GRID_TOLERANCE
        && (dwod <= GRID_TOLERANCE || 360.0 - dwod <= GRID_TOLERANCE)
}

/// Stacked panels sharing the time axis (x label "time [s]"), as the thesis's Fig. 9.14; a
/// legend in each panel. PNG or SVG by the extension of `path`. Non-finite samples break lines.
pub fn history_plot(path: &Path, title: &str, panels: &[Panel]) -> Result<()> {
    line_plot(path, title, "time [s]", panels)
}

/// Stacked panels sharing the abscissa `x_label` (e.g. a coefficient against the angle of
/// attack, as the thesis's Figs. 5.4 and 5.6); a legend in each panel. PNG or SVG by the
/// extension of `path`. Non-finite samples break lines.
pub fn line_plot(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<()> {
    if panels.is_empty() {
        return Err(Error::output(
            path,
            "a history plot needs at least one panel",
        ));
    }
    for panel in panels {
        for series in &panel.series {
            if series.x.len() != series.values.len() {
                return Err(Error::output(
                    path,
                    format!(
                        "series `{}` of panel `{}` has {} abscissae but {} values",
                        series.label,
                        panel.y_label,
                        series.x.len(),
                        series.values.len()
                    ),
                ));
            }
        }
    }
    write_figure(
        path,
        &LineFigure {
            title,
            x_label,
            panels,
        },
    )
}

/// A SHOL polar plot of `points` written as `<path_stem>.png` and `<path_stem>.svg`; returns
/// both paths. Colour = value (sequential scale with a colour bar), cells past `threshold`
/// outlined, failed (non-finite) cells grey with a cross.
pub fn shol_polar(
    path_stem: &Path,
    title: &str,
    points: &[PolarPoint],
    value_label: &str,
    threshold: Option<Threshold>,
) -> Result<Vec<PathBuf>> {
    let cells = polar_cells(points, threshold).map_err(|m| Error::output(path_stem, m))?;
    let (mut lo, mut hi) = finite_range(points.iter().map(|p| p.value)).unwrap_or((0.0, 1.0));
    if let Some(t) = threshold {
        lo = lo.min(t.level);
        hi = hi.max(t.level);
    }
    let figure = PolarFigure {
        title,
        panels: vec![(String::new(), cells)],
        scale: ColourScale::sequential(lo, hi),
        value_label,
        threshold,
    };
    write_both(path_stem, &figure)
}

/// SHOL curves in Keller's convention (thesis Figs. 9.16–9.21), written as `<path_stem>.png` and
/// `.svg`: one polar panel per `(subtitle, points)`, side by side on one radial scale; in each,
/// one curve per wind speed through `|value|` (%R) at each WOD, closed when its WODs go round
/// the circle evenly, broken at failed (non-finite) points; `strike_ring_pct_r` drawn as a red
/// ring.
pub fn shol_curves(
    path_stem: &Path,
    title: &str,
    panels: &[(String, Vec<PolarPoint>)],
    value_label: &str,
    strike_ring_pct_r: Option<f64>,
) -> Result<Vec<PathBuf>> {
    if panels.is_empty() {
        return Err(Error::output(path_stem, "no SHOL curves to plot"));
    }
    let winds = distinct(panels.iter().flat_map(|(_, p)| p.iter().map(|p| p.wind_kn)));
    let panels: Vec<(String, Vec<Curve>)> = panels
        .iter()
        .map(|(subtitle, points)| (subtitle.clone(), curves(points, &winds)))
        .collect();
    let largest = panels
        .iter()
        .flat_map(|(_, c)| c.iter().flat_map(|c| c.runs.iter().flatten().map(|p| p.1)))
        .chain(strike_ring_pct_r.map(f64::abs))
        .fold(0.0, f64::max);
    let step = nice_step(largest / 4.0);
    let figure = CurveFigure {
        title,
        panels,
        r_max: (largest / step).ceil().max(1.0) * step,
        step,
        value_label,
        strike_ring_pct_r: strike_ring_pct_r.map(f64::abs),
    };
    write_both(path_stem, &figure)
}

/// One wind speed's SHOL curve: runs of consecutive finite (WOD, |value|), and failed WODs.
#[derive(Clone, Debug)]
struct Curve {
    wind_kn: f64,
    /// Index of the wind speed among all panels', for its colour.
    colour: usize,
    runs: Vec<Vec<(f64, f64)>>,
    failed_wod_deg: Vec<f64>,
}

/// The curves of `points`, one per wind speed (of `winds`, all panels' speeds) that it has.
fn curves(points: &[PolarPoint], winds: &[f64]) -> Vec<Curve> {
    winds
        .iter()
        .enumerate()
        .filter_map(|(colour, &wind_kn)| {
            let mut ring: Vec<&PolarPoint> = points
                .iter()
                .filter(|p| (p.wind_kn - wind_kn).abs() <= GRID_TOLERANCE)
                .collect();
            if ring.is_empty() {
                return None;
            }
            ring.sort_by(|a, b| a.wod_deg.total_cmp(&b.wod_deg));
            let wods: Vec<f64> = ring.iter().map(|p| p.wod_deg).collect();
            let mut runs = vec![Vec::new()];
            for p in &ring {
                if p.value.is_finite() {
                    runs.last_mut()
                        .expect("runs starts non-empty")
                        .push((p.wod_deg, p.value.abs()));
                } else if runs.last().is_some_and(|r| !r.is_empty()) {
                    runs.push(Vec::new());
                }
            }
            runs.retain(|r| !r.is_empty());
            if goes_round(&wods)
                && ring[0].value.is_finite()
                && ring[ring.len() - 1].value.is_finite()
            {
                // The last WOD joins the first across 360°.
                let first = runs.remove(0);
                match runs.last_mut() {
                    Some(last) => last.extend(first.iter().map(|&(w, v)| (w + 360.0, v))),
                    None => {
                        let mut closed = first.clone();
                        closed.push((first[0].0 + 360.0, first[0].1));
                        runs.push(closed);
                    }
                }
            }
            Some(Curve {
                wind_kn,
                colour,
                runs,
                failed_wod_deg: ring
                    .iter()
                    .filter(|p| !p.value.is_finite())
                    .map(|p| p.wod_deg)
                    .collect(),
            })
        })
        .collect()
}

/// Whether sorted WODs step evenly round the whole circle (so the last meets the first).
fn goes_round(wods: &[f64]) -> bool {
    if wods.len() < 3 {
        return false;
    }
    let step = wods[1] - wods[0];
    let wrap = wods[0] + 360.0 - wods[wods.len() - 1];
    step > 0.0
        && (wrap - step).abs() <= 1e-6 * 360.0
        && wods
            .windows(2)
            .all(|w| (w[1] - w[0] - step).abs() <= 1e-6 * 360.0)
}

/// Stroke of the tunnel-strike ring.
const STRIKE_RING_COLOUR: RGBColor = RGBColor(200, 0, 0);

struct CurveFigure<'a> {
    title: &'a str,
    panels: Vec<(String, Vec<Curve>)>,
    /// Outer ring and grid-ring spacing, %R.
    r_max: f64,
    step: f64,
    value_label: &'a str,
    strike_ring_pct_r: Option<f64>,
}

impl CurveFigure<'_> {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        subtitle: &str,
        curves: &[Curve],
    ) -> DrawResult<DB> {
        let square = square_panel(area, subtitle)?;
        let extent = 1.2 * self.r_max;
        let mut chart = ChartBuilder::on(&square)
            .margin(4)
            .build_cartesian_2d(-extent..extent, -extent..extent)?;
        let rings = rings(self.step, self.r_max);
        draw_polar_grid(&mut chart, &rings, self.r_max)?;
        if let Some(r) = self.strike_ring_pct_r {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    arc(r, 0.0, 360.0).collect::<Vec<_>>(),
                    STRIKE_RING_COLOUR.stroke_width(3),
                )))?
                .label(format!("tunnel strike {} %R", trim_number(r)))
                .legend(|(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        STRIKE_RING_COLOUR.stroke_width(3),
                    )
                });
        }
        for curve in curves {
            let style = PALETTE[curve.colour % PALETTE.len()].stroke_width(2);
            for (j, run) in curve.runs.iter().enumerate() {
                let line: Vec<(f64, f64)> = run.iter().map(|&(w, v)| polar_xy(v, w)).collect();
                let drawn = chart.draw_series(std::iter::once(PathElement::new(line, style)))?;
                if j == 0 {
                    drawn
                        .label(format!("{} kn", trim_number(curve.wind_kn)))
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
                chart.draw_series(
                    run.iter()
                        .map(|&(w, v)| Circle::new(polar_xy(v, w), 3, style.filled())),
                )?;
            }
            chart.draw_series(
                curve
                    .failed_wod_deg
                    .iter()
                    .map(|&w| Cross::new(polar_xy(self.r_max, w), 6, FAILED_CROSS.stroke_width(2))),
            )?;
        }
        draw_wod_labels(&mut chart, self.r_max)?;
        let ring_label = text_style(12).pos(Pos::new(HPos::Left, VPos::Bottom));
        chart.draw_series(rings.iter().map(|&r| {
            Text::new(
                format!("{} %R", trim_number(r)),
                polar_xy(r, 0.0),
                ring_label.clone(),
            )
        }))?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(text_style(12))
            .draw()
    }
}

impl Figure for CurveFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = panel_grid(self.panels.len());
        let subtitle_px = if self.panels.iter().any(|p| !p.0.is_empty()) {
            30
        } else {
            0
        };
        (
            cols as u32 * PANEL_PX,
            TITLE_PX + 30 + rows as u32 * (PANEL_PX + subtitle_px),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let area = root.titled(self.title, text_style(24))?;
        let (_, h) = area.dim_in_pixel();
        let (panels, caption) = area.split_vertically(h - 30);
        caption.draw(&Text::new(
            format!(
                "radius: {} (magnitude); WOD clockwise from the bow",
                self.value_label
            ),
            (10, 5),
            text_style(14),
        ))?;
        let (rows, cols) = panel_grid(self.panels.len());
        for ((subtitle, curves), cell_area) in
            self.panels.iter().zip(panels.split_evenly((rows, cols)))
        {
            self.draw_panel(&cell_area, subtitle, curves)?;
        }
        Ok(())
    }
}

/// Percent change of the value per grid point of each strategy against `baseline` (matched by
/// wind speed and WOD, unmatched points skipped): one polar panel per strategy on a diverging
/// colour scale centred on 0 % (saturating at ±100 %), written as `<path_stem>.png` and `.svg`.
pub fn strategy_comparison(
    path_stem: &Path,
    title: &str,
    baseline: &[PolarPoint],
    strategies: &[(String, Vec<PolarPoint>)],
    value_label: &str,
) -> Result<Vec<PathBuf>> {
    if strategies.is_empty() {
        return Err(Error::output(path_stem, "no strategy to compare"));
    }
    let mut panels = Vec::with_capacity(strategies.len());
    let mut largest = 0.0f64;
    for (name, points) in strategies {
        let changes = matched_percent_change(baseline, points);
        if let Some((lo, hi)) = finite_range(changes.iter().map(|p| p.value)) {
            largest = largest.max(lo.abs()).max(hi.abs());
        }
        let cells = polar_cells(&changes, None)
            .map_err(|m| Error::output(path_stem, format!("strategy `{name}`: {m}")))?;
        panels.push((name.clone(), cells));
    }
    let label = format!("change of {value_label} [%]");
    let figure = PolarFigure {
        title,
        panels,
        scale: ColourScale::Diverging {
            half_range: largest.clamp(1.0, COMPARISON_SCALE_CAP_PCT),
        },
        value_label: &label,
        threshold: None,
    };
    write_both(path_stem, &figure)
}

fn write_both(path_stem: &Path, figure: &impl Figure) -> Result<Vec<PathBuf>> {
    ["png", "svg"]
        .iter()
        .map(|ext| {
            let mut name = path_stem.file_name().unwrap_or_default().to_os_string();
            name.push(".");
            name.push(ext);
            let path = path_stem.with_file_name(name);
            write_figure(&path, figure).map(|()| path)
        })
        .collect()
}

type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A figure that draws on any backend, so PNG and SVG come from one drawing.
trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let registered = plotters::style::register_font(FONT, FontStyle::Normal, FONT_DATA);
        assert!(registered.is_ok(), "the embedded DejaVu Sans must parse");
    });
}

/// Renders in memory (PNG or SVG by the extension) and writes the file atomically.
fn write_figure(path: &Path, figure: &impl Figure) -> Result<()> {
    register_font();
    let (w, h) = figure.size();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or_default();
    let bytes = match ext.to_ascii_lowercase().as_str() {
        "png" => {
            let mut rgb = vec![0u8; w as usize * h as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                figure
                    .draw(&root)
                    .and_then(|()| root.present())
                    .map_err(|e| Error::output(path, e))?;
            }
            encode_png(&rgb, w, h).map_err(|e| Error::output(path, e))?
        }
        "svg" => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                figure
                    .draw(&root)
                    .and_then(|()| root.present())
                    .map_err(|e| Error::output(path, e))?;
            }
            svg.into_bytes()
        }
        _ => {
            return Err(Error::output(
                path,
                "unsupported plot format; the extension must be .png or .svg",
            ))
        }
    };
    write_atomic(path, &bytes)
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> std::result::Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A range with room around the data, never empty.
fn padded(range: Option<(f64, f64)>) -> (f64, f64) {
    match range {
        None => (0.0, 1.0),
        Some((lo, hi)) if hi - lo <= f64::EPSILON * lo.abs().max(1.0) => (lo - 1.0, hi + 1.0),
        Some((lo, hi)) => {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    }
}

fn text_style(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().color(&BLACK)
}

struct LineFigure<'a> {
    title: &'a str,
    x_label: &'a str,
    panels: &'a [Panel<'a>],
}

impl Figure for LineFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 70 + 230 * self.panels.len() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let area = root.titled(self.title, text_style(24))?;
        let all_series = || self.panels.iter().flat_map(|p| p.series.iter());
        let (x0, x1) = match finite_range(all_series().flat_map(|s| s.x.iter().copied())) {
            Some((lo, hi)) if hi > lo => (lo, hi),
            other => padded(other),
        };
        let rows = area.split_evenly((self.panels.len(), 1));
        for (i, (panel, row)) in self.panels.iter().zip(&rows).enumerate() {
            let last = i + 1 == self.panels.len();
            let y_range = finite_range(panel.series.iter().flat_map(|s| s.values.iter().copied()));
            let (y0, y1) = padded(y_range);
            let mut chart = ChartBuilder::on(row)
                .margin(10)
                .x_label_area_size(if last { 45 } else { 25 })
                .y_label_area_size(80)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(panel.y_label)
                .x_label_formatter(&|v| trim_number(*v))
                .y_label_formatter(&|v| trim_number(*v))
                .label_style(text_style(14))
                .axis_desc_style(text_style(15));
            if last {
                mesh.x_desc(self.x_label);
            }
            mesh.draw()?;
            for (k, series) in panel.series.iter().enumerate() {
                let colour = PALETTE[k % PALETTE.len()];
                let style = colour.stroke_width(2);
                for (j, run) in finite_runs(series.x, series.values)
                    .into_iter()
                    .enumerate()
                {
                    let drawn = chart.draw_series(std::iter::once(PathElement::new(run, style)))?;
                    if j == 0 && !series.label.is_empty() {
                        drawn.label(series.label).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], style)
                        });
                    }
                }
            }
            if panel.series.iter().any(|s| !s.label.is_empty()) {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(text_style(13))
                    .draw()?;
            }
        }
        Ok(())
    }
}

/// The runs of consecutive finite samples, so gaps (failed steps) break the line.
fn finite_runs(x: &[f64], values: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (&t, &v) in x.iter().zip(values) {
        if t.is_finite() && v.is_finite() {
            runs.last_mut().expect("runs starts non-empty").push((t, v));
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// One annular cell: radial (wind, kn) and azimuthal (WOD, deg) extent.
#[derive(Clone, Debug)]
struct Cell {
    wind_kn: (f64, f64),
    wod_deg: (f64, f64),
    value: f64,
    outlined: bool,
}

/// Cells around the points: each spans half the spacing to its neighbours in wind and WOD.
fn polar_cells(
    points: &[PolarPoint],
    threshold: Option<Threshold>,
) -> std::result::Result<Vec<Cell>, String> {
    if points.is_empty() {
        return Err("no grid points to plot".into());
    }
    if let Some(p) = points
        .iter()
        .find(|p| !(p.wind_kn >= 0.0 && p.wind_kn.is_finite() && p.wod_deg.is_finite()))
    {
        return Err(format!(
            "grid point at wind {} kn, WOD {}°: the wind speed must be finite and ≥ 0 and the \
             WOD finite",
            p.wind_kn, p.wod_deg
        ));
    }
    let winds = distinct(points.iter().map(|p| p.wind_kn));
    let wods = distinct(points.iter().map(|p| p.wod_deg));
    let mut wind_edges = cell_edges(&winds, LONE_HALF_WIDTH_KN);
    if let Some(first) = wind_edges.first_mut() {
        first.0 = first.0.max(0.0);
    }
    let mut wod_edges = cell_edges(&wods, LONE_HALF_WIDTH_DEG);
    close_the_circle(&wods, &mut wod_edges);
    let mut seen = vec![false; winds.len() * wods.len()];
    points
        .iter()
        .map(|p| {
            let i = position(&winds, p.wind_kn);
            let j = position(&wods, p.wod_deg);
            if std::mem::replace(&mut seen[i * wods.len() + j], true) {
                return Err(format!(
                    "two grid points at wind {} kn, WOD {}°",
                    p.wind_kn, p.wod_deg
                ));
            }
            Ok(Cell {
                wind_kn: wind_edges[i],
                wod_deg: wod_edges[j],
                value: p.value,
                outlined: threshold.is_some_and(|t| t.is_unsafe(p.value)),
            })
        })
        .collect()
}

fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() <= GRID_TOLERANCE);
    v
}

fn position(sorted: &[f64], value: f64) -> usize {
    sorted
        .iter()
        .position(|&s| (s - value).abs() <= GRID_TOLERANCE)
        .expect("value comes from the same points")
}

/// Edges halfway to each neighbour; an outer cell is as wide on its open side as on its inner.
fn cell_edges(centres: &[f64], lone_half_width: f64) -> Vec<(f64, f64)> {
    let n = centres.len();
    (0..n)
        .map(|i| {
            let below = (i > 0).then(|| 0.5 * (centres[i] - centres[i - 1]));
            let above = (i + 1 < n).then(|| 0.5 * (centres[i + 1] - centres[i]));
            let below = below.or(above).unwrap_or(lone_half_width);
            let above = above.unwrap_or(below);
            (centres[i] - below, centres[i] + above)
        })
        .collect()
}

/// When the WOD cells would wrap past a full turn, the first and last meet halfway across the gap.
fn close_the_circle(wods: &[f64], edges: &mut [(f64, f64)]) {
    let n = edges.len();
    if n < 2 || edges[n - 1].1 - edges[0].0 <= 360.0 {
        return;
    }
    let gap = wods[0] + 360.0 - wods[n - 1];
    edges[0].0 = wods[0] - 0.5 * gap;
    edges[n - 1].1 = wods[n - 1] + 0.5 * gap;
}

/// Plot coordinates of (wind, WOD): WOD 0° up, clockwise (starboard right).
fn polar_xy(wind_kn: f64, wod_deg: f64) -> (f64, f64) {
    let (s, c) = wod_deg.to_radians().sin_cos();
    (wind_kn * s, wind_kn * c)
}

fn arc(wind_kn: f64, from_deg: f64, to_deg: f64) -> impl Iterator<Item = (f64, f64)> {
    // At most one full turn's worth of points: a table with an absurd WOD still draws in
    // bounded memory.
    let steps = ((to_deg - from_deg).abs() / ARC_STEP_DEG)
        .ceil()
        .clamp(1.0, 360.0 / ARC_STEP_DEG) as usize;
    (0..=steps).map(move |k| {
        polar_xy(
            wind_kn,
            from_deg + (to_deg - from_deg) * k as f64 / steps as f64,
        )
    })
}

impl Cell {
    fn outline(&self) -> Vec<(f64, f64)> {
        let (r0, r1) = self.wind_kn;
        let (a0, a1) = self.wod_deg;
        let mut pts: Vec<(f64, f64)> = if r0 > 0.0 {
            arc(r0, a0, a1).collect()
        } else {
            vec![(0.0, 0.0)]
        };
        pts.extend(arc(r1, a1, a0));
        pts
    }

    fn cross(&self) -> [Vec<(f64, f64)>; 2] {
        let (r0, r1) = self.wind_kn;
        let (a0, a1) = self.wod_deg;
        [
            vec![polar_xy(r0, a0), polar_xy(r1, a1)],
            vec![polar_xy(r0, a1), polar_xy(r1, a0)],
        ]
    }
}

#[derive(Clone, Copy, Debug)]
enum ColourScale {
    Sequential { min: f64, max: f64 },
    Diverging { half_range: f64 },
}

/// Viridis at five stops: dark (low) to yellow (high).
const SEQUENTIAL_STOPS: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];
/// Blue (reduction) through white (no change) to red (increase).
const DIVERGING_STOPS: [(u8, u8, u8); 5] = [
    (33, 102, 172),
    (103, 169, 207),
    (247, 247, 247),
    (239, 138, 98),
    (178, 24, 43),
];

impl ColourScale {
    fn sequential(lo: f64, hi: f64) -> Self {
        let (min, max) = if hi > lo {
            (lo, hi)
        } else {
            padded(Some((lo, hi)))
        };
        ColourScale::Sequential { min, max }
    }

    fn range(&self) -> (f64, f64) {
        match *self {
            ColourScale::Sequential { min, max } => (min, max),
            ColourScale::Diverging { half_range } => (-half_range, half_range),
        }
    }

    fn colour(&self, value: f64) -> RGBColor {
        let (lo, hi) = self.range();
        let stops = match self {
            ColourScale::Sequential { .. } => &SEQUENTIAL_STOPS,
            ColourScale::Diverging { .. } => &DIVERGING_STOPS,
        };
        let t = ((value - lo) / (hi - lo)).clamp(0.0, 1.0) * (stops.len() - 1) as f64;
        let k = (t.floor() as usize).min(stops.len() - 2);
        let f = t - k as f64;
        let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
        let (a, b) = (stops[k], stops[k + 1]);
        RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }
}

struct PolarFigure<'a> {
    title: &'a str,
    /// Subtitle and cells of each panel.
    panels: Vec<(String, Vec<Cell>)>,
    scale: ColourScale,
    value_label: &'a str,
    threshold: Option<Threshold>,
}

const PANEL_PX: u32 = 560;
const COLOUR_BAR_PX: u32 = 150;
const TITLE_PX: u32 = 50;

impl PolarFigure<'_> {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        subtitle: &str,
        cells: &[Cell],
    ) -> DrawResult<DB> {
        let square = square_panel(area, subtitle)?;
        let r_max = cells.iter().map(|c| c.wind_kn.1).fold(0.0, f64::max);
        let extent = 1.2 * r_max;
        let mut chart = ChartBuilder::on(&square)
            .margin(4)
            .build_cartesian_2d(-extent..extent, -extent..extent)?;
        chart.draw_series(cells.iter().map(|c| {
            let fill = if c.value.is_finite() {
                self.scale.colour(c.value)
            } else {
                FAILED_FILL
            };
            Polygon::new(c.outline(), fill.filled())
        }))?;
        chart.draw_series(
            cells
                .iter()
                .filter(|c| !c.value.is_finite())
                .flat_map(|c| c.cross())
                .map(|line| PathElement::new(line, FAILED_CROSS.stroke_width(2))),
        )?;
        let rings = rings(nice_step(r_max / 6.0), r_max);
        draw_polar_grid(&mut chart, &rings, r_max)?;
        chart.draw_series(cells.iter().filter(|c| c.outlined).map(|c| {
            let mut line = c.outline();
            line.push(line[0]);
            PathElement::new(line, OUTLINE_COLOUR.stroke_width(OUTLINE_WIDTH))
        }))?;
        draw_wod_labels(&mut chart, r_max)?;
        // Ring labels along the bow line, on a light box so they read over dark cells.
        let ring_label = text_style(12).pos(Pos::new(HPos::Left, VPos::Bottom));
        let base = square.get_base_pixel();
        for &r in &rings {
            let text = format!("{} kn", trim_number(r));
            let (tw, th) = square.estimate_text_size(&text, &ring_label)?;
            let (px, py) = chart.backend_coord(&polar_xy(r, 0.0));
            let (x, y) = (px - base.0 + 3, py - base.1 - 2);
            square.draw(&Rectangle::new(
                [(x - 2, y - th as i32 - 1), (x + tw as i32 + 2, y + 1)],
                WHITE.mix(0.8).filled(),
            ))?;
            square.draw(&Text::new(text, (x, y), ring_label.clone()))?;
        }
        Ok(())
    }

    fn draw_colour_bar<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (lo, hi) = self.scale.range();
        let mut chart = ChartBuilder::on(area)
            .margin_top(40)
            .margin_bottom(40)
            .margin_right(20)
            .y_label_area_size(95)
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_label_formatter(&|v| trim_number(*v))
            .y_desc(self.value_label)
            .label_style(text_style(13))
            .axis_desc_style(text_style(14))
            .draw()?;
        let dv = (hi - lo) / COLOUR_BAR_STEPS as f64;
        chart.draw_series((0..COLOUR_BAR_STEPS).map(|k| {
            let v0 = lo + k as f64 * dv;
            Rectangle::new(
                [(0.0, v0), (1.0, v0 + dv)],
                self.scale.colour(v0 + 0.5 * dv).filled(),
            )
        }))?;
        if let Some(t) = self.threshold {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, t.level), (1.0, t.level)],
                BLACK.stroke_width(2),
            )))?;
        }
        Ok(())
    }
}

impl Figure for PolarFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = panel_grid(self.panels.len());
        let subtitle_px = if self.panels.iter().any(|p| !p.0.is_empty()) {
            30
        } else {
            0
        };
        (
            cols as u32 * PANEL_PX + COLOUR_BAR_PX,
            TITLE_PX + rows as u32 * (PANEL_PX + subtitle_px),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let area = root.titled(self.title, text_style(24))?;
        let (w, _) = area.dim_in_pixel();
        let (panels, bar) = area.split_horizontally(w - COLOUR_BAR_PX);
        let (rows, cols) = panel_grid(self.panels.len());
        for ((subtitle, cells), cell_area) in
            self.panels.iter().zip(panels.split_evenly((rows, cols)))
        {
            self.draw_panel(&cell_area, subtitle, cells)?;
        }
        self.draw_colour_bar(&bar)
    }
}

type PolarChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Panels in rows of at most three: (rows, columns).
fn panel_grid(panels: usize) -> (usize, usize) {
    let cols = panels.clamp(1, 3);
    (panels.div_ceil(cols), cols)
}

/// The square, centred part of a polar panel's area, under its subtitle.
fn square_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    subtitle: &str,
) -> std::result::Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let area = if subtitle.is_empty() {
        area.clone()
    } else {
        area.titled(subtitle, text_style(18))?
    };
    let (w, h) = area.dim_in_pixel();
    let side = w.min(h);
    Ok(area.margin(
        (h - side) / 2,
        (h - side).div_ceil(2),
        (w - side) / 2,
        (w - side).div_ceil(2),
    ))
}

/// Grid rings every `step` out to `r_max`.
fn rings(step: f64, r_max: f64) -> Vec<f64> {
    (1..)
        .map(|k| k as f64 * step)
        .take_while(|&r| r <= r_max * (1.0 + 1e-9))
        .collect()
}

/// The rings and a spoke every 30° of WOD.
fn draw_polar_grid<DB: DrawingBackend>(
    chart: &mut PolarChart<'_, DB>,
    rings: &[f64],
    r_max: f64,
) -> DrawResult<DB> {
    let grid = GRID_COLOUR.stroke_width(1);
    chart.draw_series(
        rings
            .iter()
            .map(|&r| PathElement::new(arc(r, 0.0, 360.0).collect::<Vec<_>>(), grid)),
    )?;
    chart.draw_series(
        (0..12).map(|k| PathElement::new(vec![(0.0, 0.0), polar_xy(r_max, 30.0 * k as f64)], grid)),
    )?;
    Ok(())
}

/// The WOD every 30° just outside `r_max`.
fn draw_wod_labels<DB: DrawingBackend>(
    chart: &mut PolarChart<'_, DB>,
    r_max: f64,
) -> DrawResult<DB> {
    let centred = text_style(13).pos(Pos::new(HPos::Center, VPos::Center));
    chart.draw_series((0..12).map(|k| {
        let wod = 30.0 * k as f64;
        Text::new(
            format!("{wod:.0}°"),
            polar_xy(1.1 * r_max, wod),
            centred.clone(),
        )
    }))?;
    Ok(())
}

/// 1, 2 or 5 times a power of ten, at least `raw`.
fn nice_step(raw: f64) -> f64 {
    if raw.is_nan() || raw <= 0.0 {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|&s| s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * magnitude)
}

/// A tick label without trailing zeros and without "-0".
fn trim_number(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(values: &[f64]) -> Vec<PolarPoint> {
        let step = 360.0 / values.len() as f64;
        values
            .iter()
            .enumerate()
            .map(|(k, &value)| PolarPoint {
                wind_kn: 60.0,
                wod_deg: step * k as f64,
                value,
            })
            .collect()
    }

    #[test]
    fn a_full_ring_closes_and_a_failed_point_breaks_it() {
        let closed = curves(&ring(&[-10.0, -12.0, -14.0, -11.0]), &[60.0]);
        assert_eq!(closed.len(), 1);
        assert_eq!(
            closed[0].runs,
            vec![vec![
                (0.0, 10.0),
                (90.0, 12.0),
                (180.0, 14.0),
                (270.0, 11.0),
                (360.0, 10.0)
            ]],
            "magnitudes, back to the first WOD"
        );
        let broken = curves(&ring(&[-10.0, -12.0, f64::NAN, -11.0]), &[60.0]);
        assert_eq!(
            broken[0].runs,
            vec![vec![(270.0, 11.0), (360.0, 10.0), (450.0, 12.0)]],
            "one arc from 270° over the bow to 90°"
        );
        assert_eq!(broken[0].failed_wod_deg, vec![180.0]);
        let part = &ring(&[-10.0, -12.0, -14.0, -11.0])[..3];
        assert_eq!(
            curves(part, &[60.0])[0].runs[0].len(),
            3,
            "an arc stays open"
        );
    }

    #[test]
    fn cells_span_half_the_spacing_to_neighbours() {
        let edges = cell_edges(&[10.0, 20.0, 40.0], 2.5);
        assert_eq!(edges, vec![(5.0, 15.0), (15.0, 30.0), (30.0, 50.0)]);
        assert_eq!(cell_edges(&[30.0], 2.5), vec![(27.5, 32.5)]);
    }

    #[test]
    fn full_circle_of_wod_closes_without_overlap() {
        let wods: Vec<f64> = (0..12).map(|k| 30.0 * k as f64).collect();
        let mut edges = cell_edges(&wods, 7.5);
        close_the_circle(&wods, &mut edges);
        assert_eq!(edges[0], (-15.0, 15.0));
        assert_eq!(edges[11], (315.0, 345.0));
        // A non-uniform full turn: 0, 90, 300 would overlap (−45 .. 405) and is closed halfway.
        let wods = [0.0, 90.0, 300.0];
        let mut edges = cell_edges(&wods, 7.5);
        close_the_circle(&wods, &mut edges);
        assert_eq!(edges[0].0, -30.0);
        assert_eq!(edges[2].1, 330.0);
    }

    #[test]
    fn wod_zero_is_up_and_ninety_is_starboard_right() {
        let (x, y) = polar_xy(10.0, 0.0);
        assert!(x.abs() < 1e-12 && (y - 10.0).abs() < 1e-12);
        let (x, y) = polar_xy(10.0, 90.0);
        assert!((x - 10.0).abs() < 1e-12 && y.abs() < 1e-12);
    }

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(9.0), 10.0);
        assert_eq!(nice_step(10.0), 10.0);
        assert_eq!(nice_step(11.0), 20.0);
        assert_eq!(nice_step(0.3), 0.5);
    }

    #[test]
    fn finite_runs_break_at_gaps() {
        let runs = finite_runs(
            &[0.0, 1.0, 2.0, 3.0, 4.0],
            &[1.0, f64::NAN, 2.0, 3.0, f64::NAN],
        );
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
