//! `bladesail validate chapter8`: the ship-motion-platform statements of the thesis's Ch. 8
//! (Phase II of the 1/12 Froude rotor) on bladesail's own runs of the built-in sweeps
//! `sweeps/froude-platform-*.toml`.
//!
//! Sub-phase (I) (Table 8.2, constant hub speed under a harmonic roll) was measured, not
//! simulated, in the thesis; its trends M1, M2 and M5 are judged on bladesail's runs compared
//! with each other. Sub-phase (II) (Table 8.5) compares histories and spectra with the
//! experiment, in figures only, with frigate records this tool does not have: those rows are
//! not checkable, and the runs are made with synthetic stand-ins.

use super::froude::{distinct, increasing, run_sweep, slashed, window_start_s, Cut, Run};
use super::{check, not_checkable, verdict, with_finding, ChapterChecks, ValidateOptions};
use crate::error::Result;
use toml::Value;

const PLATFORM_CASE: &str = "cases/froude12-platform.toml";
const SEAS_CASE: &str = "cases/froude12-platform-seas.toml";

/// The hub speed's axis: the hub frequencies #1 … #6 of Table 8.2, as rpm.
const HUB_AXIS: &str = "manoeuvre.hold_speed_rpm";

/// The roll frequency of a run's harmonic roll, Hz.
fn roll_hz(r: &Run) -> f64 {
    r.axes
        .iter()
        .find(|(k, _)| k == "ship_motion")
        .and_then(|(_, v)| {
            v.get("roll")?
                .get(0)?
                .get("frequency_hz")
                .and_then(Value::as_float)
        })
        .unwrap_or(f64::NAN)
}

/// The runs at collective `c`, hub speed `hub` and roll `f` (NaN: any).
fn select(runs: &[Run], c: f64, hub: f64, f: f64) -> Vec<&Run> {
    let near = |a: f64, b: f64| b.is_nan() || (a - b).abs() < 1e-9;
    let mut selected: Vec<&Run> = runs
        .iter()
        .filter(|r| {
            near(r.collective_deg, c) && near(r.number(HUB_AXIS), hub) && near(roll_hz(r), f)
        })
        .collect();
    selected.sort_by(|a, b| {
        a.number(HUB_AXIS)
            .total_cmp(&b.number(HUB_AXIS))
            .then(roll_hz(a).total_cmp(&roll_hz(b)))
    });
    selected
}

fn m1(runs: &[Run]) -> super::Check {
    let (mut shallower, mut larger_up, mut monotone, mut groups) = (0, 0, 0, 0);
    for c in distinct(runs, |r| r.collective_deg) {
        for f in distinct(runs, roll_hz) {
            let by_hub = select(runs, c, f64::NAN, f);
            let (Some(slowest), Some(fastest)) = (by_hub.first(), by_hub.last()) else {
                continue;
            };
            groups += 1;
            shallower += usize::from(fastest.down > slowest.down);
            larger_up += usize::from(fastest.up > slowest.up);
            let down: Vec<f64> = by_hub.iter().map(|r| r.down).collect();
            let up: Vec<f64> = by_hub.iter().map(|r| r.up).collect();
            monotone += usize::from(increasing(&down) && increasing(&up));
        }
    }
    check(
        "M1",
        "at a given roll frequency a higher hub speed lowers the downward peak and raises the \
         upward one: centrifugal stiffening ∝ Ω² (§8.3, Figs. 8.4–8.8)",
        format!(
            "fastest against slowest hub: downward peak shallower at {shallower}, upward larger \
             at {larger_up} of {groups} (collective, roll frequency); monotone in hub speed at \
             {monotone}"
        ),
        verdict(groups > 0 && shallower == groups && larger_up == groups),
        "at every (collective, roll frequency) hub #6 gives a shallower downward and a larger \
         upward peak than hub #1",
    )
}

fn m2(runs: &[Run]) -> super::Check {
    let (mut deeper, mut larger_up, mut groups) = (0, 0, 0);
    for c in distinct(runs, |r| r.collective_deg) {
        for hub in distinct(runs, |r| r.number(HUB_AXIS)) {
            let by_roll = select(runs, c, hub, f64::NAN);
            let (Some(slowest), Some(fastest)) = (by_roll.first(), by_roll.last()) else {
                continue;
            };
            groups += 1;
            deeper += usize::from(fastest.down < slowest.down);
            larger_up += usize::from(fastest.up > slowest.up);
        }
    }
    check(
        "M2",
        "in general a higher roll frequency raises both the upward and the downward peaks: \
         larger inertial loads at the tip (§8.3)",
        format!(
            "fastest against slowest roll: downward deeper at {deeper}, upward larger at \
             {larger_up} of {groups} (collective, hub speed)"
        ),
        verdict(groups > 0 && 5 * deeper >= 4 * groups && 5 * larger_up >= 4 * groups),
        "\"in general\": at 80 % of (collective, hub speed) or more",
    )
}

fn m5(runs: &[Run]) -> super::Check {
    let hubs = distinct(runs, |r| r.number(HUB_AXIS));
    let rolls = distinct(runs, roll_hz);
    let (mut beats, mut fastest_growth, mut shallowest, mut collectives) = (0, 0, 0, 0);
    let mut detail = Vec::new();
    for c in distinct(runs, |r| r.collective_deg) {
        let down = |hub: f64, f: f64| select(runs, c, hub, f).first().map_or(f64::NAN, |r| r.down);
        if hubs.len() < 3 || rolls.len() < 2 {
            continue;
        }
        collectives += 1;
        let high = &rolls[rolls.len().saturating_sub(2)..];
        let third = hubs[2];
        let deeper = high
            .iter()
            .all(|&f| down(third, f) < down(hubs[0], f).min(down(hubs[1], f)));
        let growth = |hub: f64| down(hub, rolls[0]) - down(hub, rolls[rolls.len() - 1]);
        let most = hubs
            .iter()
            .copied()
            .max_by(|&a, &b| growth(a).total_cmp(&growth(b)))
            .unwrap_or(f64::NAN);
        beats += usize::from(deeper);
        let highest_roll = rolls[rolls.len() - 1];
        shallowest += usize::from(
            down(third, highest_roll)
                > down(hubs[0], highest_roll).max(down(hubs[1], highest_roll)),
        );
        fastest_growth += usize::from(most == third);
        let highest = rolls[rolls.len() - 1];
        detail.push(format!(
            "{c:+}°: down at {highest} Hz, hubs #1/#2/#3 {} %R, largest growth at hub #{}",
            slashed(&[
                down(hubs[0], highest),
                down(hubs[1], highest),
                down(third, highest)
            ]),
            hubs.iter().position(|&h| h == most).map_or(0, |i| i + 1)
        ));
    }
    let row = check(
        "M5",
        "at hub speed #3 the peak grows fastest with roll frequency, and at high roll \
         frequencies its downward peak exceeds those at lower hub speeds, at every collective \
         including 0°: the gyroscopic term beats centrifugal stiffening (§8.3)",
        detail.join("; "),
        verdict(collectives > 0 && beats == collectives && fastest_growth == collectives),
        "at every collective: at the two highest roll frequencies hub #3 gives a deeper \
         downward peak than hubs #1 and #2, and the growth of |down| from the lowest to the \
         highest roll frequency is largest at hub #3",
    );
    let finding = format!(
        "at the highest roll frequency hub #3 gives the shallowest of the three slowest hubs' \
         downward peaks at {shallowest} of {collectives} collectives: in bladesail's rotor the \
         faster hub's centrifugal stiffening (M1) outweighs the gyroscopic term. The roll \
         axis's place (0.44 m below the hub, assumed) sets the tip's inertial load; the \
         platform's other moving parts, which the thesis blames for M3, are not modelled"
    );
    with_finding(row, &finding)
}

/// The grid in words and the checks of Ch. 8.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let window = window_start_s(options, PLATFORM_CASE)?;
    let roll = run_sweep(
        options,
        "froude-platform-roll.toml",
        &[Cut {
            key: "hub.collective_deg",
            keep: &[2],
        }],
        window,
    )?;
    let seas = run_sweep(
        options,
        "froude-platform-seas.toml",
        &[],
        window_start_s(options, SEAS_CASE)?,
    )?;
    let checks = vec![
        m1(&roll),
        m2(&roll),
        not_checkable(
            "M3",
            "a downward inflection at mid-range roll frequencies, moving up with hub speed; \
             resonance-like, from the rotor's and platform's other parts (§8.3)",
            "the thesis itself does not expect it from the rotor model alone",
        ),
        m5(&roll),
        not_checkable(
            "M6",
            "sub-phase (II), Table 8.5 runs 1–6: the tip histories show every \
             ship-motion-induced feature of the experiment (§8.4, Figs. 8.9–8.20)",
            &format!(
                "a comparison with measured histories (figures only) under measured frigate \
                 motions this tool does not have; bladesail ran the six with its synthetic \
                 stand-ins ({} finished)",
                seas.len()
            ),
        ),
        not_checkable(
            "M7",
            "the spectra of the hold show most experimental peaks between 0 and 5 Hz (§8.4)",
            "a comparison with the measured spectra, in figures only",
        ),
    ];
    Ok(ChapterChecks {
        grid: format!(
            "{} runs of the built-in Froude rotor on the platform, still air, quasi-steady \
             aerodynamics: sweeps/froude-platform-roll.toml{}, 5° roll, peaks from {window} s, \
             collectives {}°, roll frequencies {} Hz; sweeps/froude-platform-seas.toml, {} runs",
            roll.len() + seas.len(),
            if options.quick {
                ", roll grid cut to 0° collective"
            } else {
                ""
            },
            slashed(&distinct(&roll, |r| r.collective_deg)),
            distinct(&roll, roll_hz)
                .iter()
                .map(|f| format!("{f}"))
                .collect::<Vec<_>>()
                .join("/"),
            seas.len()
        ),
        checks,
    })
}
