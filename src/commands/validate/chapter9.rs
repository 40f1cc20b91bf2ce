//! `bladesail validate chapter9`: the checkable statements of the thesis's Ch. 9 (§9.3, App. H)
//! run on the built-in IATR and judged from bladesail's own output.
//!
//! The command runs reduced SHOL grids of the Ch. 9 baseline (linear deterministic airwake,
//! K = 0.25, no ship motion) through the sweep engine, each into its own folder under `--out`
//! with its cases table, plots and summary, and two vacuum runs for the sign of the actuation.
//! Each statement becomes a row: the thesis's words with its figure, table or section, what
//! bladesail gives, and a verdict. A verdict compares bladesail's runs with each other where the
//! thesis gives a trend, and with the thesis's number where it gives one; the tolerance is
//! stated in the row. Statements whose inputs this tool does not have (the measured frigate
//! records and the experimental airwake of §9.3.2) are listed as not checkable, with why.

use super::{check, run_sweep_file, verdict, ChapterChecks, ValidateOptions, Verdict};
use crate::batch::case::Case;
use crate::commands::builtin_input;
use crate::error::{Error, Result};
use crate::input::manoeuvre::{DYNAMIC_AMPLITUDE_V, DYNAMIC_DC_OFFSET_V};
use crate::output::cases::read_cases;
use crate::output::plots::percent_change;
use crate::output::report::{report_rows, ReportRow};
use crate::physics::actuation::{
    critical_time, thesis_omega_critical, Actuation, Dynamic, CRITICAL_SPEED_TABLES,
    TABLE_9_6_WIND_KN,
};
use crate::physics::speed_schedule::{
    HubState, Manoeuvre, Phase, IATR_DURATION_S, IATR_OMEGA_MAX_RAD_S, IATR_START_S,
};
use std::path::Path;

/// The initial blade azimuth (deg, counter-clockwise from the bow) of R2's second ring: the one
/// that would put the 60 kn worst band of the ψ₀ = 0 ring (centred near 210°) at the thesis's
/// 240°–320°, the result depending on ψ₀ + WOD only. Not a default: the thesis gives no ψ₀.
const R2_INITIAL_AZIMUTH_DEG: f64 = -70.0;

fn wod_axis(wod_step: u32) -> String {
    format!("\"environment.wod_deg\" = {{ from = 0, to = 359, step = {wod_step} }}")
}

/// The Ch. 9 grids: (folder name, sweep axes and zips). WOD every 15° as in §9.3, or 45°.
fn chapter9_grids(wod_step: u32, section_rotor: &Path) -> [(&'static str, String); 5] {
    let wod = wod_axis(wod_step);
    [
        (
            "engage-winds",
            format!(
                "[axes]\n\"environment.wind_kn\" = [35, 45, 55, 60]\n{wod}\n\"manoeuvre.profile\" = [\"engage\"]\n"
            ),
        ),
        (
            "engage-60kn-actuation",
            format!(
                "[axes]\n\"environment.wind_kn\" = [60]\n{wod}\n\"manoeuvre.profile\" = [\"engage\"]\n\
                 [[zip]]\n\"actuator\" = [\"mfc\", \"afc\", \"mfc\", \"mfc\", \"mfc\", \"mfc\", \"mfc\", \"mfc\"]\n\
                 \"actuation\" = [\n  {{ strategy = \"none\" }},\n  {{ strategy = \"dc\" }},\n  {{ strategy = \"dc\" }},\n  \
                 {{ strategy = \"dynamic\", switch_multiplier = 0.5 }},\n  {{ strategy = \"dynamic\", switch_multiplier = 0.75 }},\n  \
                 {{ strategy = \"dynamic\", switch_multiplier = 1.0 }},\n  {{ strategy = \"dynamic\", switch_multiplier = 1.25 }},\n  \
                 {{ strategy = \"dynamic\", switch_multiplier = 2.0 }},\n]\n"
            ),
        ),
        (
            "disengage-60kn",
            format!(
                "[axes]\n\"environment.wind_kn\" = [60]\n{wod}\n\"manoeuvre.profile\" = [\"disengage\"]\n\
                 [[zip]]\n\"actuator\" = [\"mfc\", \"mfc\", \"mfc\"]\n\
                 \"actuation\" = [\n  {{ strategy = \"none\" }},\n  {{ strategy = \"dc\" }},\n  \
                 {{ strategy = \"dynamic\", switch_multiplier = 1.0 }},\n]\n"
            ),
        ),
        (
            // R2's ψ₀ question: the 60 kn ring with the blade started 70° to starboard.
            "engage-60kn-azimuth",
            format!(
                "[axes]\n\"environment.wind_kn\" = [60]\n{wod}\n\"manoeuvre.profile\" = [\"engage\"]\n\
                 \"manoeuvre.initial_azimuth_deg\" = [{R2_INITIAL_AZIMUTH_DEG:.1}]\n"
            ),
        ),
        (
            // Row G: the blade with the section analysis's stiffness and actuation.
            "engage-60kn-section-analysis",
            format!(
                "[axes]\n\"environment.wind_kn\" = [60]\n{wod}\n\"manoeuvre.profile\" = [\"engage\"]\n\
                 \"rotor\" = [{:?}]\n\
                 [[zip]]\n\"actuator\" = [\"mfc\", \"mfc\", \"mfc\"]\n\
                 \"actuation\" = [\n  {{ strategy = \"none\" }},\n  {{ strategy = \"dc\" }},\n  \
                 {{ strategy = \"dynamic\", switch_multiplier = 1.0 }},\n]\n",
                section_rotor.display().to_string()
            ),
        ),
    ]
}

/// Writes the sweep `name` with `axes` on the base case `base` into `out_dir` and runs it
/// (resuming what an earlier run of the same grid finished); its rows.
fn run_grid(
    name: &str,
    axes: &str,
    base: &Path,
    options: &ValidateOptions,
) -> Result<Vec<ReportRow>> {
    let dir = options.out_dir.join(name);
    std::fs::create_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
    let sweep_path = dir.join("sweep.toml");
    let text = format!(
        "# Written by `bladesail validate chapter9`: a reduced Ch. 9 grid.\nname = \"{name}\"\nbase = {:?}\n{axes}",
        base.display().to_string()
    );
    crate::output::atomic::write_atomic(&sweep_path, text.as_bytes())?;
    let outcome = run_sweep_file(&sweep_path, &dir.join("results"), options)?;
    Ok(report_rows(&read_cases(&outcome.cases_path)?))
}

/// The rows of one manoeuvre, strategy and wind speed that ran to the end, by WOD.
fn ring<'a>(
    rows: &'a [ReportRow],
    manoeuvre: &str,
    strategy: &str,
    wind_kn: f64,
) -> Vec<&'a ReportRow> {
    let mut ring: Vec<&ReportRow> = rows
        .iter()
        .filter(|r| {
            r.failed.is_none()
                && r.manoeuvre == manoeuvre
                && r.strategy == strategy
                && (r.wind_kn - wind_kn).abs() < 1e-9
        })
        .collect();
    ring.sort_by(|a, b| a.wod_deg.total_cmp(&b.wod_deg));
    ring
}

/// The value of `metric` at each WOD where both rings have one: (WOD, baseline, other).
fn pairs(
    base: &[&ReportRow],
    other: &[&ReportRow],
    metric: fn(&ReportRow) -> f64,
) -> Vec<(f64, f64, f64)> {
    base.iter()
        .filter_map(|b| {
            other
                .iter()
                .find(|o| (o.wod_deg - b.wod_deg).abs() < 1e-9)
                .map(|o| (b.wod_deg, metric(b), metric(o)))
        })
        .collect()
}

fn down(r: &ReportRow) -> f64 {
    r.metrics.tip_down_pct_r
}
fn up(r: &ReportRow) -> f64 {
    r.metrics.tip_up_pct_r
}
fn link_force(r: &ReportRow) -> f64 {
    r.metrics.flap_link_force_max_n
}

/// When the case of `ring` at `wod_deg` reached its most downward deflection, s.
fn peak_time(ring: &[&ReportRow], wod_deg: f64) -> f64 {
    ring.iter()
        .find(|r| (r.wod_deg - wod_deg).abs() < 1e-9)
        .map_or(f64::NAN, |r| r.metrics.tip_down_time_s)
}

/// When the case of `ring` at `wod_deg` reached its most upward deflection, s.
fn up_time(ring: &[&ReportRow], wod_deg: f64) -> f64 {
    ring.iter()
        .find(|r| (r.wod_deg - wod_deg).abs() < 1e-9)
        .map_or(f64::NAN, |r| r.metrics.tip_up_time_s)
}

/// The voltage the default dynamic strategy (Eq. 9.11, 60 kn) commands at `t_s` of the IATR
/// engagement, written for a row: a number in its slow part, which depends on time only, and
/// its range in the azimuthal part, which follows the blade.
fn dynamic_command(engage: &Manoeuvre, multiplier: f64, t_s: f64) -> String {
    let switch_s = critical_time(engage, thesis_omega_critical(60.0), multiplier);
    if t_s < switch_s {
        return format!(
            "in the azimuthal part ({:+.0}…{:+.0} V)",
            DYNAMIC_DC_OFFSET_V - DYNAMIC_AMPLITUDE_V,
            DYNAMIC_DC_OFFSET_V + DYNAMIC_AMPLITUDE_V
        );
    }
    let dynamic = Actuation::Dynamic(Dynamic {
        phase: Phase::Engage,
        dc_offset_v: DYNAMIC_DC_OFFSET_V,
        amplitude_v: DYNAMIC_AMPLITUDE_V,
        start_s: engage.start_s,
        end_s: engage.end_s(),
        switch_s,
        peak_azimuth_rad: 0.0,
    });
    format!(
        "where its slow part commands {:.0} V",
        dynamic.at(t_s, &HubState::default()).v
    )
}

/// Most downward `tip_down_pct_r` of a ring and its WOD.
fn worst_down(ring: &[&ReportRow]) -> Option<(f64, f64)> {
    ring.iter()
        .map(|r| (r.wod_deg, down(r)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

fn worst_up(ring: &[&ReportRow]) -> Option<(f64, f64)> {
    ring.iter()
        .map(|r| (r.wod_deg, up(r)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// WODs written as compact ranges of a ring with spacing `step`: "240°–315°, 345°".
fn wod_ranges(wods: &[f64], step: f64) -> String {
    if wods.is_empty() {
        return "none".into();
    }
    let mut out: Vec<String> = Vec::new();
    let mut start = wods[0];
    let mut last = wods[0];
    let flush = |s: f64, l: f64, out: &mut Vec<String>| {
        out.push(if (s - l).abs() < 1e-9 {
            format!("{s:.0}°")
        } else {
            format!("{s:.0}°–{l:.0}°")
        })
    };
    for &w in &wods[1..] {
        if (w - last - step).abs() > 1e-6 {
            flush(start, last, &mut out);
            start = w;
        }
        last = w;
    }
    flush(start, last, &mut out);
    out.join(", ")
}

/// Tip twist (deg) of the IATR in vacuum with `actuator` at 2000 V DC switched on at 1 s: at
/// rest (t = 2.9 s, before the run-up) and at Ω_max (t = 9.9 s).
fn vacuum_twist(rotor: &Path, actuator: &str) -> Result<(f64, f64)> {
    let text = format!(
        "name = \"vacuum-dc-{actuator}\"\nrotor = {:?}\nactuator = \"{actuator}\"\n\
         [manoeuvre]\nprofile = \"engage\"\n\
         [actuation]\nstrategy = \"dc\"\nvoltage_v = 2000.0\non_s = 1.0\n\
         [numerics]\ndt_s = 1.0e-3\nt_end_s = 10.0\n",
        rotor.display().to_string()
    );
    let case = Case::parse(Path::new("validate-chapter9.toml"), &text)?;
    let run = case.run(&|| {})?;
    let samples = &run.blades[0].samples;
    let at = |t: f64| {
        samples
            .iter()
            .min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs()))
            .map_or(f64::NAN, |s| s.tip_twist_deg)
    };
    Ok((at(2.9), at(9.9)))
}

/// The grid in words and the checks of Ch. 9.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let base = builtin_input(&options.sweeps_dir, "cases/iatr-engage.toml")?;
    let rotor = builtin_input(&options.sweeps_dir, "rotors/iatr.toml")?;
    let (base, rotor) = (
        std::fs::canonicalize(&base).map_err(|e| Error::output(&base, e))?,
        std::fs::canonicalize(&rotor).map_err(|e| Error::output(&rotor, e))?,
    );
    let wod_step = if options.quick { 45 } else { 15 };
    let section_rotor = options.sweeps_dir.join("rotors/iatr-section-analysis.toml");
    let section_rotor =
        std::fs::canonicalize(&section_rotor).map_err(|e| Error::output(&section_rotor, e))?;
    let grids = chapter9_grids(wod_step, &section_rotor);
    let run = |i: usize| -> Result<Vec<ReportRow>> {
        let (name, axes) = &grids[i];
        let started = std::time::Instant::now();
        let rows = run_grid(name, axes, &base, options)?;
        eprintln!(
            "validate chapter9: grid {}/{} `{name}`: {} cases in {:.0} s",
            i + 1,
            grids.len(),
            rows.len(),
            started.elapsed().as_secs_f64()
        );
        Ok(rows)
    };
    // Each grid's rows apart: the actuation and disengagement grids repeat the unactuated cases
    // as their own baselines.
    let (winds, actuation, disengage, azimuth_rows, section_rows) =
        (run(0)?, run(1)?, run(2)?, run(3)?, run(4)?);
    let step = wod_step as f64;
    let mut checks = Vec::new();
    let grid = format!(
        "one-blade IATR (Table 9.4), linear airwake of Eq. 1.3 (K = 0.25), WOD every {wod_step}°; \
         initial blade azimuth 0° (the blade over the bow)"
    );

    // The sign of the actuation, in vacuum.
    for (id, actuator, free_deg) in [("C1", "mfc", 1.50), ("C2", "afc", 1.13)] {
        let (rest, full) = vacuum_twist(&rotor, actuator)?;
        checks.push(check(
            id,
            &format!(
                "§9.3.1: 2000 V on the {} plies twists the blade \"in a positive sense\" (nose-up); \
                 Eq. 9.3 with the section law of Eq. 2.70 gives a free tip twist of +{free_deg:.2}°",
                actuator.to_uppercase()
            ),
            format!(
                "tip twist {rest:+.3}° at rest, {full:+.3}° at Ω_max (vacuum, on the stops at rest)"
            ),
            verdict(rest > 0.0 && (rest - free_deg).abs() < 0.15 * free_deg),
            "positive, and within 15 % of the free twist at rest (the stops and the root restrain \
             it a little); the centrifugal restoring moment halves it at Ω_max",
        ));
    }

    // R1: the 60 kn / 270° history.
    let none60 = ring(&winds, "engage", "none", 60.0);
    if let Some(r) = none60.iter().find(|r| (r.wod_deg - 270.0).abs() < 1e-9) {
        let m = &r.metrics;
        let retraction_s = 3.0 + 0.5 * 10.0 / 3.0;
        checks.push(check(
            "R1",
            "Fig. 9.14 (60 kn, WOD 270°, engagement): large downward deflections early in the \
             run-up, droop-stop strikes until the stops retract at 0.5 Ω_max (t ≈ 4.67 s)",
            format!(
                "tip down {:.2} %R at t = {:.2} s, {} stop contacts",
                m.tip_down_pct_r, m.tip_down_time_s, m.stop_impacts
            ),
            verdict(
                m.tip_down_time_s > 3.0 && m.tip_down_time_s < retraction_s && m.stop_impacts > 0,
            ),
            "the downward peak between the run-up start (3 s) and the retraction (4.67 s), with \
             stop contacts",
        ));
    }

    // R1b: downward grows with wind.
    let worst_by_wind: Vec<(f64, f64)> = TABLE_9_6_WIND_KN
        .iter()
        .filter_map(|&v| worst_down(&ring(&winds, "engage", "none", v)).map(|(_, d)| (v, d)))
        .collect();
    checks.push(check(
        "R1b",
        "§9.3, Fig. 9.16: the downward tip deflection grows with the wind speed (35 → 60 kn)",
        worst_by_wind
            .iter()
            .map(|(v, d)| format!("{v:.0} kn {d:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
            + " %R (worst over WOD)",
        verdict(worst_by_wind.len() == 4 && worst_by_wind.windows(2).all(|w| w[1].1 < w[0].1)),
        "strictly more downward at each higher wind speed",
    ));

    // R2: the strike band.
    let threshold = crate::input::case::DEFAULT_STRIKE_THRESHOLD_PCT_R;
    let strikes = |ring: &[&ReportRow]| -> Vec<f64> {
        ring.iter()
            .filter(|r| r.metrics.tunnel_strike)
            .map(|r| r.wod_deg)
            .collect()
    };
    let band60 = strikes(&none60);
    let none55 = ring(&winds, "engage", "none", 55.0);
    let worst55 = worst_down(&none55);
    let worst60 = worst_down(&none60);
    let in_thesis_band = |w: f64| (240.0..=320.0).contains(&w);
    let band_matches = !band60.is_empty()
        && band60.iter().all(|&w| (225.0..=335.0).contains(&w))
        && none60
            .iter()
            .filter(|r| in_thesis_band(r.wod_deg))
            .all(|r| r.metrics.tunnel_strike);
    checks.push(check(
        "R2",
        "Fig. 9.16: H-46 tunnel strikes occur at 60 kn for WOD ≈ 240°–320° and are \
         \"precariously approached\" at 55 kn",
        format!(
            "strike threshold −{threshold:.0} %R (an estimate: the thesis draws the H-46 marker \
             without a value): 60 kn strikes at {}; worst 60 kn {:.2} %R at {:.0}°, worst 55 kn \
             {:.2} %R at {:.0}°",
            wod_ranges(&band60, step),
            worst60.map_or(f64::NAN, |w| w.1),
            worst60.map_or(f64::NAN, |w| w.0),
            worst55.map_or(f64::NAN, |w| w.1),
            worst55.map_or(f64::NAN, |w| w.0),
        ),
        verdict(band_matches),
        "with one uncoupled blade the SHOL depends on the initial blade azimuth plus the WOD \
         only; the thesis gives no initial azimuth (Fig. 9.13 is lost), so the band's position \
         follows the chosen 0°, and the threshold is not in the thesis either",
    ));

    // The sweep names the manoeuvre with the key it varies ("engage initial_azimuth_deg=…").
    let shifted_manoeuvre = azimuth_rows
        .first()
        .map_or_else(String::new, |r| r.manoeuvre.clone());
    let shifted = ring(&azimuth_rows, &shifted_manoeuvre, "none", 60.0);
    let worst_shifted = worst_down(&shifted);
    let shifted_band = strikes(&shifted);
    checks.push(check(
        "R2b",
        "Fig. 9.16 with the initial blade azimuth the thesis does not give: which ψ₀ puts the \
         60 kn worst band at WOD 240°–320°",
        format!(
            "ψ₀ = {R2_INITIAL_AZIMUTH_DEG:.0}° (blade toward starboard): worst 60 kn {:.2} %R at \
             {:.0}°, strikes at {}; ψ₀ = 0: worst at {:.0}°",
            worst_shifted.map_or(f64::NAN, |w| w.1),
            worst_shifted.map_or(f64::NAN, |w| w.0),
            wod_ranges(&shifted_band, step),
            worst60.map_or(f64::NAN, |w| w.0),
        ),
        Verdict::NotCheckable,
        "the thesis gives no ψ₀ (Fig. 9.13 is lost), so the band's position cannot be checked; \
         this ring shows that the band moves with ψ₀ + WOD and that its shape does not",
    ));

    // R3: upward much smaller than downward.
    let (wu, wd) = (worst_up(&none60), worst_down(&none60));
    if let (Some(u), Some(d)) = (wu, wd) {
        checks.push(check(
            "R3",
            "§9.3: upward deflections are much smaller than downward ones",
            format!(
                "60 kn: worst up {:+.2} %R at {:.0}°, worst down {:.2} %R at {:.0}°",
                u.1, u.0, d.1, d.0
            ),
            verdict(u.1 < 0.75 * d.1.abs()),
            "worst upward below 3/4 of the worst downward magnitude",
        ));
    }

    // R4: disengagement milder.
    let dis_none = ring(&disengage, "disengage", "none", 60.0);
    if let (Some(e), Some(d)) = (worst_down(&none60), worst_down(&dis_none)) {
        checks.push(check(
            "R4",
            "Fig. 9.17: disengagement shows the BSP with milder downward deflections than \
             engagement",
            format!(
                "60 kn worst down: engagement {:.2} %R at {:.0}°, disengagement {:.2} %R at {:.0}°",
                e.1, e.0, d.1, d.0
            ),
            verdict(d.1 > e.1),
            "the disengagement's worst downward deflection smaller in magnitude",
        ));
    }

    // Static DC.
    let dc_afc = ring(&actuation, "engage", "dc-afc", 60.0);
    let dc_mfc = ring(&actuation, "engage", "dc-mfc", 60.0);
    let afc_strikes = strikes(&dc_afc);
    checks.push(check(
        "S1",
        "Figs 9.18–9.19: with DC actuation tunnel strikes during engagement are completely \
         avoided, even with AFCs",
        format!(
            "60 kn strikes: none at {}, DC AFC at {}, DC MFC at {}",
            wod_ranges(&band60, step),
            wod_ranges(&afc_strikes, step),
            wod_ranges(&strikes(&dc_mfc), step)
        ),
        verdict(!band60.is_empty() && afc_strikes.is_empty()),
        "no strike with DC AFC where the unactuated rotor strikes",
    ));
    let down_changes = pairs(&none60, &dc_mfc, down);
    let best = down_changes
        .iter()
        .map(|&(w, b, o)| (w, percent_change(b, o)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((w, c)) = best {
        checks.push(check(
            "S2",
            "§9.3.1: DC MFC at 2000 V reduces the downward tip deflection \"by as much as 28 %\"",
            format!(
                "largest reduction {:.1} % at WOD {w:.0}° (60 kn engagement); mean {:.1} %",
                -c,
                -down_changes
                    .iter()
                    .map(|&(_, b, o)| percent_change(b, o))
                    .sum::<f64>()
                    / down_changes.len() as f64
            ),
            verdict((-c - 28.0).abs() <= 3.0),
            "the largest reduction over the ring within 3 points of 28 %",
        ));
    }
    let up_changes = pairs(&none60, &dc_mfc, up);
    let band_up: Vec<&(f64, f64, f64)> = up_changes
        .iter()
        .filter(|(w, _, _)| (120.0..=300.0).contains(w))
        .collect();
    let rises = band_up.iter().filter(|(_, b, o)| o > b).count();
    checks.push(check(
        "S3",
        "Figs 9.22: with DC MFC the upward deflection rises appreciably for WOD 120°–300° \
         (engagement)",
        format!(
            "60 kn: up rises at {rises} of {} WODs in 120°–300° (by {:+.2} to {:+.2} %R); \
             elsewhere at {} of {}",
            band_up.len(),
            band_up
                .iter()
                .map(|(_, b, o)| o - b)
                .fold(f64::INFINITY, f64::min),
            band_up
                .iter()
                .map(|(_, b, o)| o - b)
                .fold(f64::NEG_INFINITY, f64::max),
            up_changes
                .iter()
                .filter(|(w, b, o)| !(120.0..=300.0).contains(w) && o > b)
                .count(),
            up_changes.len() - band_up.len()
        ),
        verdict(!band_up.is_empty() && rises == band_up.len()),
        "a rise at every WOD of the band",
    ));
    let dis_mfc = ring(&disengage, "disengage", "dc-mfc", 60.0);
    let dis_up: Vec<(f64, f64, f64)> = pairs(&dis_none, &dis_mfc, up)
        .into_iter()
        .filter(|(w, _, _)| (30.0..=120.0).contains(w))
        .collect();
    let dis_rises = dis_up.iter().filter(|(_, b, o)| o > b).count();
    checks.push(check(
        "S3b",
        "Fig. 9.23: with DC MFC the upward deflection rises for WOD 30°–120° (disengagement)",
        format!(
            "60 kn: up rises at {dis_rises} of {} WODs in 30°–120°",
            dis_up.len()
        ),
        verdict(!dis_up.is_empty() && dis_rises == dis_up.len()),
        "a rise at every WOD of the band",
    ));
    let force = pairs(&none60, &dc_mfc, link_force);
    let max_of = |i: usize| {
        force
            .iter()
            .map(|p| if i == 0 { p.1 } else { p.2 })
            .fold(0.0, f64::max)
    };
    let lower = force.iter().filter(|(_, b, o)| o < b).count();
    checks.push(check(
        "S4",
        "§9.3.1: DC actuation lowers the amplitude of the flap-link transverse force",
        format!(
            "60 kn engagement: worst force {:.0} N unactuated, {:.0} N with DC MFC; lower at \
             {lower} of {} WODs",
            max_of(0),
            max_of(1),
            force.len()
        ),
        verdict(max_of(1) < max_of(0) && 2 * lower > force.len()),
        "a lower worst force and a lower force at most WODs",
    ));

    // The IATR engagement of Table 9.4, for the switch times.
    let engage = Manoeuvre {
        phase: Phase::Engage,
        start_s: IATR_START_S,
        duration_s: IATR_DURATION_S,
        omega_max_rad_s: IATR_OMEGA_MAX_RAD_S,
    };
    // Dynamic strategy.
    let dyn_ring = |m: &str| ring(&actuation, "engage", &format!("dynamic-mfc-x{m}"), 60.0);
    let dyn1 = dyn_ring("1");
    if let (Some(n), Some(d1), Some(u_dc), Some(u1)) = (
        worst_down(&none60),
        worst_down(&dyn1),
        worst_up(&dc_mfc),
        worst_up(&dyn1),
    ) {
        checks.push(check(
            "D1",
            "Figs 9.29–9.30: the dynamic strategy (A = 1, MFC) clearly lowers the downward \
             deflections, and the upward ones below those of static MFC",
            format!(
                "60 kn worst down {:.2} → {:.2} %R; worst up static MFC (2000 V) {:+.2} %R at \
                 {:.0}°, dynamic {:+.2} %R at {:.0}°, t = {:.2} s, {}",
                n.1,
                d1.1,
                u_dc.1,
                u_dc.0,
                u1.1,
                u1.0,
                up_time(&dyn1, u1.0),
                dynamic_command(&engage, 1.0, up_time(&dyn1, u1.0)),
            ),
            verdict(d1.1 > n.1 && u1.1 < u_dc.1),
            "a smaller worst downward deflection than unactuated and a smaller worst upward \
             than static MFC",
        ));
    }
    let worst = |m: &str| (worst_down(&dyn_ring(m)), worst_up(&dyn_ring(m)));
    if let ((Some(d05), Some(u05)), (Some(d075), _), (Some(d1), Some(u1)), (Some(d2), _), Some(n)) = (
        worst("0.5"),
        worst("0.75"),
        worst("1"),
        worst("2"),
        worst_down(&none60),
    ) {
        checks.push(check(
            "D2a",
            "§9.3.1: switching at 0.5 Ω_critical gives a worse upward deflection than at 1.0",
            format!(
                "60 kn worst up: x0.5 {:+.2} %R at t = {:.2} s, {}; x1.0 {:+.2} %R at t = {:.2} s, \
                 {}",
                u05.1,
                up_time(&dyn_ring("0.5"), u05.0),
                dynamic_command(&engage, 0.5, up_time(&dyn_ring("0.5"), u05.0)),
                u1.1,
                up_time(&dyn1, u1.0),
                dynamic_command(&engage, 1.0, up_time(&dyn1, u1.0)),
            ),
            verdict(u05.1 > u1.1),
            "a larger worst upward deflection at 0.5",
        ));
        checks.push(check(
            "D2b",
            "§9.3.1: 0.75 Ω_critical performs very close to 1.0, slightly better",
            format!("60 kn worst down: x0.75 {:.2}, x1.0 {:.2} %R", d075.1, d1.1),
            verdict(d075.1 >= d1.1 && (d075.1 - d1.1).abs() < 0.1 * d1.1.abs()),
            "worst downward at 0.75 no worse than at 1.0 and within 10 %",
        ));
        checks.push(check(
            "D2c",
            "§9.3.1: performance degrades towards 2.0 Ω_critical, which looks like the \
             unactuated case",
            format!(
                "60 kn worst down: x2.0 {:.2}, unactuated {:.2}, x0.5 {:.2} %R; the x2.0 peak \
                 at t = {:.2} s, before its switch at {:.3} s",
                d2.1,
                n.1,
                d05.1,
                peak_time(&dyn_ring("2"), d2.0),
                critical_time(&engage, thesis_omega_critical(60.0), 2.0),
            ),
            verdict(percent_change(n.1, d2.1).abs() < 5.0 && d2.1 < d1.1),
            "x2.0 within 5 % of unactuated and worse than x1.0",
        ));
    }

    // G: Eq. 9.2 against the section analysis of the thesis's own layup.
    let section_manoeuvre = section_rows
        .first()
        .map_or_else(String::new, |r| r.manoeuvre.clone());
    let section_ring = |strategy: &str| ring(&section_rows, &section_manoeuvre, strategy, 60.0);
    let (g_none, g_dc, g_dyn) = (
        section_ring("none"),
        section_ring("dc-mfc"),
        section_ring("dynamic-mfc-x1"),
    );
    let g_best = pairs(&g_none, &g_dc, down)
        .iter()
        .map(|&(w, b, o)| (w, percent_change(b, o)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let worst_text = |r: &[&ReportRow]| {
        worst_down(r).map_or("none ran".into(), |(w, d)| format!("{d:.2} %R at {w:.0}°"))
    };
    checks.push(check(
        "G",
        "Eq. 9.2 prints GJ = 21.0 N·m² for the IATR blade; the section analysis of its layup \
         (Tables 9.1–9.2) gives 142.5 N·m² and a 13× larger twist moment than Eq. 9.3: the 60 kn \
         results with the latter (`sweeps/rotors/iatr-section-analysis.toml`)",
        format!(
            "worst down: none {}, DC MFC {}, dynamic {}; largest DC reduction {:.1} % at {:.0}°; \
             strikes: none at {}, DC MFC at {}; worst up: none {:+.2}, DC MFC {:+.2} %R",
            worst_text(&g_none),
            worst_text(&g_dc),
            worst_text(&g_dyn),
            g_best.map_or(f64::NAN, |b| -b.1),
            g_best.map_or(f64::NAN, |b| b.0),
            wod_ranges(&strikes(&g_none), step),
            wod_ranges(&strikes(&g_dc), step),
            worst_up(&g_none).map_or(f64::NAN, |u| u.1),
            worst_up(&g_dc).map_or(f64::NAN, |u| u.1),
        ),
        Verdict::NotCheckable,
        "the thesis contradicts itself; bladesail's default is Eq. 9.2 and Eq. 9.3, the constants \
         its simulations state, and this ring shows what the section analysis's reading gives",
    ));

    // D3: the azimuthal part's share of the run-up, from the schedule.
    let shares: Vec<f64> = TABLE_9_6_WIND_KN
        .iter()
        .map(|&v| {
            (critical_time(&engage, thesis_omega_critical(v), 1.0) - engage.start_s)
                / engage.duration_s
        })
        .collect();
    checks.push(check(
        "D3",
        "§9.3.1: the first (azimuthal) part lasts about 20 % of the engagement",
        format!(
            "(t_critical − 3 s)/t_e = {} at 35/45/55/60 kn",
            shares
                .iter()
                .map(|s| format!("{:.1} %", 100.0 * s))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        verdict(shares.iter().all(|s| (0.18..=0.26).contains(s))),
        "18–26 % at every wind speed",
    ));
    let mut worst_cell = (0.0f64, 0.0, 0.0, 0.0);
    for (a, _, cells) in CRITICAL_SPEED_TABLES {
        for (i, &(_, _, t)) in cells.iter().enumerate() {
            let v = TABLE_9_6_WIND_KN[i];
            let ours = critical_time(&engage, thesis_omega_critical(v), a);
            if (ours - t).abs() > worst_cell.0.abs() {
                worst_cell = (ours - t, a, v, t);
            }
        }
    }
    checks.push(check(
        "D3b",
        "Tables 9.6–9.9, H.1–H.3: t_critical for A = 0.5 … 2.0 at 35/45/55/60 kn (28 cells)",
        format!(
            "largest difference {:+.4} s (A = {}, {} kn: table {:.3} s)",
            worst_cell.0, worst_cell.1, worst_cell.2, worst_cell.3
        ),
        verdict(worst_cell.0.abs() <= 0.0015),
        "every cell within the table's rounding (±0.001 s) plus 0.0005 s; Ω_critical is the \
         table's (Eq. 9.9's compression load cannot be rebuilt from the text)",
    ));

    // D4: dynamic disengagement at 60 kn / 270°.
    let dis_dyn = ring(&disengage, "disengage", "dynamic-mfc-x1", 60.0);
    if let Some(r) = dis_dyn.iter().find(|r| (r.wod_deg - 270.0).abs() < 1e-9) {
        checks.push(check(
            "D4",
            "§9.3.1 (Fig. 9.35): in the dynamic disengagement at 60 kn / 270° the largest \
             downward deflection occurs in the steady phase before the run-down",
            format!(
                "tip down {:.2} %R at t = {:.2} s (run-down 3.00–6.33 s); the lead-lag hinge \
                 reaches {:.1}° (stops at ±12°, Table 9.4)",
                r.metrics.tip_down_pct_r, r.metrics.tip_down_time_s, r.metrics.lag_angle_max_deg
            ),
            verdict(r.metrics.tip_down_time_s < 3.0),
            "the downward peak before t = 3 s",
        ));
    }
    // D4b: a peak in the steady phase, where the one blade sweeps every azimuth, is the same at
    // every WOD: "the uniform patterns seen in Fig. 9.30".
    if let (Some(worst), Some(mildest)) = (
        worst_down(&dis_dyn),
        dis_dyn
            .iter()
            .map(|r| (r.wod_deg, down(r)))
            .max_by(|a, b| a.1.total_cmp(&b.1)),
    ) {
        let before_run_down = dis_dyn
            .iter()
            .filter(|r| r.metrics.tip_down_time_s < IATR_START_S)
            .count();
        checks.push(check(
            "D4b",
            "§9.3.1 (Figs 9.30, 9.35): the dynamic disengagement's downward deflections are \
             uniform over the WOD, their peaks coming in the steady phase",
            format!(
                "60 kn: {:.2} %R at {:.0}° to {:.2} %R at {:.0}°; {before_run_down} of {} peaks \
                 before the run-down",
                worst.1,
                worst.0,
                mildest.1,
                mildest.0,
                dis_dyn.len()
            ),
            verdict((mildest.1 - worst.1) < 0.1 * worst.1.abs()),
            "the ring's spread within 10 % of its worst downward deflection",
        ));
    }

    for (id, thesis) in [
        (
            "M",
            "§9.3.2, Figs 9.39–9.50, H.15–H.26 (Table 9.10): ship motion worsens the BSP; the \
             actuation's effect per sea state and airwake",
        ),
        (
            "T",
            "§9.3.2, Figs 9.51–9.54, H.27–H.30 (Table 9.11): perfectly correlated turbulence \
             with deck roll",
        ),
    ] {
        checks.push(check(
            id,
            thesis,
            "not run: see `sweeps/iatr-sea.toml` and `sweeps/iatr-turbulence.toml`".into(),
            Verdict::NotCheckable,
            "the thesis's measured frigate records and A. S. Wall's experimental airwake are not \
             available; bladesail's synthetic records and cross-flow model are substitutes, so \
             their SHOLs cannot confirm or refute these statements",
        ));
    }

    Ok(ChapterChecks { grid, checks })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wod_ranges_join_neighbours() {
        assert_eq!(wod_ranges(&[], 15.0), "none");
        assert_eq!(wod_ranges(&[240.0], 15.0), "240°");
        assert_eq!(
            wod_ranges(&[240.0, 255.0, 270.0, 300.0], 15.0),
            "240°–270°, 300°"
        );
    }

    #[test]
    fn change_is_of_the_magnitude() {
        assert!((percent_change(-20.0, -15.0) + 25.0).abs() < 1e-12);
        assert!((percent_change(10.0, 12.0) - 20.0).abs() < 1e-12);
    }
}
