//! `bladesail validate chapter7`: the wind-tunnel statements of the thesis's Ch. 7 (Phase I of
//! the 1/12 Froude rotor) on bladesail's own runs of the built-in sweeps
//! `sweeps/froude-tunnel-*.toml`.
//!
//! The thesis gives these results in figures only, against its experiment: each check is a
//! trend it states (E1–E6 of the experiment, S2, S3, S6 of its simulations), judged by
//! comparing bladesail's runs with each other. Statements about the agreement with the
//! experiment are listed as not checkable. The airwake is the `crossflow` substitute for
//! Wall's measured one, which is not available (`sweeps/cases/froude12-tunnel.toml`).

use super::froude::{distinct, find, increasing, run_sweep, slashed, Cut, Run};
use super::{check, not_checkable, verdict, with_finding, ChapterChecks, ValidateOptions, Verdict};
use crate::batch::case::Case;
use crate::commands::builtin_input;
use crate::error::Result;
use crate::physics::speed_schedule::{HubState, SpeedSchedule};
use std::f64::consts::PI;

const TUNNEL_CASE: &str = "cases/froude12-tunnel.toml";
const DROP_CASE: &str = "cases/froude12-drop.toml";

/// What the drop test's response is compared by.
struct DropResponse {
    /// The first touch of the droop stop, s after the release.
    contact_s: f64,
    /// The highest flap angle after it, above the droop stop, deg.
    rebound_deg: f64,
    /// The RMS of the elastic tip's motion about its mean over the last second, %R.
    residual_pct_r: f64,
}

/// Blade 0 of `case` let go at t = 0, as the drop test is read.
fn drop_response(case: &Case) -> Result<DropResponse> {
    let samples = case.run_blade(0, &|| {})?.samples;
    let droop_deg = case
        .rotor
        .hub
        .stops
        .as_ref()
        .map_or(f64::NAN, |s| s.flap.lower_rad.to_degrees());
    let contact = samples
        .iter()
        .position(|s| s.stop_penetration_m > 0.0 && s.flap_angle_deg < 0.0);
    let (contact_s, rebound_deg) = contact.map_or((f64::NAN, f64::NAN), |i| {
        let highest = samples[i..]
            .iter()
            .map(|s| s.flap_angle_deg)
            .fold(f64::NEG_INFINITY, f64::max);
        (samples[i].time_s, highest - droop_deg)
    });
    let last: Vec<f64> = samples
        .iter()
        .filter(|s| s.time_s >= case.t_end_s - 1.0)
        .map(|s| s.tip_elastic_pct_r)
        .collect();
    let mean = last.iter().sum::<f64>() / last.len().max(1) as f64;
    let residual_pct_r =
        (last.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / last.len().max(1) as f64).sqrt();
    Ok(DropResponse {
        contact_s,
        rebound_deg,
        residual_pct_r,
    })
}

/// V0: the drop test of §7.2 with and without the still air's aerodynamic loads.
fn v0(options: &ValidateOptions) -> Result<super::Check> {
    let mut case = Case::load(&builtin_input(&options.sweeps_dir, DROP_CASE)?)?;
    let air = drop_response(&case)?;
    case.inputs.aero = None;
    let vacuum = drop_response(&case)?;
    let differs = |a: f64, b: f64| (a - b).abs() > 0.1 * b.abs();
    Ok(check(
        "V0",
        "drop test: the blade let go from the flap stop onto the droop stop, rotor stopped, \
         still air; the simulation matches the measured histories only with the aerodynamic \
         loads, not in vacuum (§7.2, Fig. 7.5)",
        format!(
            "with air / in vacuum: first contact {:.3}/{:.3} s, rebound {:.2}°/{:.2}° above the \
             droop stop, residual elastic tip motion over the last second {:.3}/{:.3} %R RMS \
             (sweeps/cases/froude12-drop.toml)",
            air.contact_s,
            vacuum.contact_s,
            air.rebound_deg,
            vacuum.rebound_deg,
            air.residual_pct_r,
            vacuum.residual_pct_r
        ),
        verdict(
            differs(air.rebound_deg, vacuum.rebound_deg)
                || differs(air.residual_pct_r, vacuum.residual_pct_r),
        ),
        "the aerodynamic loads change the rebound or the residual motion by more than 10 %; \
         the measured histories themselves are in the figure only",
    ))
}

/// Table 7.2's six runs as (collective, nominal wind m/s); the aero-model sweep adds (0°, 8).
const TABLE_7_2_RUNS: [(f64, f64); 6] = [
    (0.0, 4.0),
    (0.0, 6.0),
    (4.0, 4.0),
    (6.0, 8.0),
    (8.0, 6.0),
    (-4.0, 4.0),
];

/// Table 7.3's engagement time, s: the only one the thesis simulated (§7.3).
const TABLE_7_3_ENGAGE_S: f64 = 8.0;

/// E3's durations that the experiment's motor followed (its 2 s runs are outliers, §6.4).
const FOLLOWED_DURATIONS_S: [f64; 4] = [4.0, 8.0, 12.0, 15.0];

fn any(_: &Run) -> bool {
    true
}

/// The tunnel runs' engagement (Eq. E.3 from `start_s` to `hold_rad_s`), to place a peak.
struct Engagement {
    start_s: f64,
    hold_rad_s: f64,
}

impl Engagement {
    /// The hub when run `r`'s downward peak came, for an engagement of `engage_s`.
    fn at_peak(&self, r: &Run, engage_s: f64) -> HubState {
        SpeedSchedule::froude_rig(self.hold_rad_s, self.start_s, engage_s, 30.0, 8.0, 0.0)
            .at(r.down_time_s)
    }
}

/// Where the 0° deck's downward peaks lie: bladesail's own finding for E1, E2 and S6.
fn first_pass(deck0: &[Run], engagement: &Engagement) -> String {
    let on_first: Vec<(f64, f64)> = deck0
        .iter()
        .filter_map(|r| {
            let hub = engagement.at_peak(r, TABLE_7_3_ENGAGE_S);
            (hub.psi_rad > 0.0 && hub.psi_rad < 2.0 * PI)
                .then_some((r.down_time_s - engagement.start_s, hub.omega_rad_s))
        })
        .collect();
    let range = |f: fn(&(f64, f64)) -> f64| {
        on_first
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
    };
    let (t0, t1) = range(|p| p.0);
    let (w0, w1) = range(|p| p.1);
    let winds = distinct(deck0, |r| r.wind_m_s);
    format!(
        "{} of the {} downward peaks come in the first revolution of the hub, {t0:.1}–{t1:.1} s \
         into the engagement at Ω {w0:.1}–{w1:.1} rad/s, where the slow blade bends almost \
         statically under the airwake; at 0° collective that peak deepens with wind ({} %R at \
         {} m/s). The airwake is the crossflow substitute, not Wall's measured one, whose \
         downwash over the disc this depends on",
        on_first.len(),
        deck0.len(),
        slashed(&peaks(deck0, 0.0, &winds, |r| r.down)),
        slashed(&winds)
    )
}

/// Every (collective, wind) of the grid ran to its end (a failed case leaves a hole in a trend).
fn complete(runs: &[Run]) -> bool {
    let (c, w) = (
        distinct(runs, |r| r.collective_deg),
        distinct(runs, |r| r.wind_m_s),
    );
    !runs.is_empty()
        && c.iter()
            .all(|&c| w.iter().all(|&w| find(runs, c, w, any).is_some()))
}

/// A trend whose grid lacks runs it needs.
fn incomplete(id: &str) -> super::Check {
    check(
        id,
        "see the table's other rows",
        "—".into(),
        Verdict::NotReproduced,
        "the grid lacks runs this trend needs (a case failed, or --sweeps names another grid)",
    )
}

/// Each run's peak, by collective and wind, where the grid has it.
fn peaks(runs: &[Run], collective: f64, winds: &[f64], f: fn(&Run) -> f64) -> Vec<f64> {
    winds
        .iter()
        .filter_map(|&w| find(runs, collective, w, any).map(f))
        .collect()
}

/// |down| over the collectives `sequence` at `wind`.
fn downward_by_collective(runs: &[Run], sequence: &[f64], wind: f64) -> Vec<f64> {
    sequence
        .iter()
        .filter_map(|&c| find(runs, c, wind, any).map(|r| r.down.abs()))
        .collect()
}

/// E2 (and the downward half of S6) at one wind: |down| grows with |C| on each side of 0°.
fn grows_with_collective(runs: &[Run], collectives: &[f64], wind: f64) -> bool {
    let positive: Vec<f64> = collectives.iter().copied().filter(|&c| c >= 0.0).collect();
    let mut negative: Vec<f64> = collectives.iter().copied().filter(|&c| c <= 0.0).collect();
    negative.reverse();
    increasing(&downward_by_collective(runs, &positive, wind))
        && increasing(&downward_by_collective(runs, &negative, wind))
}

fn e1(deck0: &[Run], engagement: &Engagement) -> super::Check {
    let collectives = distinct(deck0, |r| r.collective_deg);
    let winds = distinct(deck0, |r| r.wind_m_s);
    if winds.len() < 2 || !collectives.contains(&0.0) || !complete(deck0) {
        return incomplete("E1");
    }
    let (lowest, highest) = (winds[0], winds[winds.len() - 1]);
    let change = |c: f64, f: fn(&Run) -> f64| {
        let p = peaks(deck0, c, &[lowest, highest], f);
        p[1] - p[0]
    };
    let nonzero_ok = collectives.iter().filter(|&&c| c != 0.0).all(|&c| {
        let down: Vec<f64> = peaks(deck0, c, &winds, |r| -r.down);
        increasing(&down) && increasing(&peaks(deck0, c, &winds, |r| r.up))
    });
    let zero_down = change(0.0, |r| r.down).abs();
    let zero_up = change(0.0, |r| r.up);
    let smallest_nonzero = collectives
        .iter()
        .filter(|&&c| c != 0.0)
        .map(|&c| change(c, |r| r.down).abs())
        .fold(f64::INFINITY, f64::min);
    let zero_ok = increasing(&peaks(deck0, 0.0, &winds, |r| r.up))
        && zero_down < 0.5 * zero_up
        && zero_down < smallest_nonzero;
    let detail: Vec<String> = collectives
        .iter()
        .map(|&c| {
            format!(
                "{c:+}°: down {}, up {}",
                slashed(&peaks(deck0, c, &winds, |r| r.down)),
                slashed(&peaks(deck0, c, &winds, |r| r.up))
            )
        })
        .collect();
    let row = check(
        "E1",
        "0° deck: higher wind (4 → 6 → 8 m/s) raises the downward and the upward peak; at 0° \
         collective the downward peak depends only weakly on wind while the upward one grows \
         (§7.4, Figs. 7.9/7.10)",
        format!(
            "{} %R at {} m/s; at 0°: |Δdown| {zero_down:.2} against Δup {zero_up:.2}, smallest \
             |Δdown| elsewhere {smallest_nonzero:.2}",
            detail.join("; "),
            slashed(&winds)
        ),
        verdict(nonzero_ok && zero_ok),
        "at every collective but 0°, down more negative and up larger at each higher wind; at \
         0°, up grows with wind and |Δdown| (lowest to highest wind) is below half of Δup and \
         below every other collective's",
    );
    with_finding(row, &first_pass(deck0, engagement))
}

fn e2(deck0: &[Run], engagement: &Engagement) -> super::Check {
    let collectives = distinct(deck0, |r| r.collective_deg);
    let winds = distinct(deck0, |r| r.wind_m_s);
    if !complete(deck0) {
        return incomplete("E2");
    }
    let negative_stronger = |w: f64| {
        collectives.iter().filter(|&&c| c > 0.0).all(|&c| {
            match (find(deck0, -c, w, any), find(deck0, c, w, any)) {
                (Some(n), Some(p)) => n.down.abs() > p.down.abs(),
                _ => true,
            }
        })
    };
    let ok = winds
        .iter()
        .all(|&w| grows_with_collective(deck0, &collectives, w) && negative_stronger(w));
    let detail: Vec<String> = winds
        .iter()
        .map(|&w| {
            format!(
                "{w} m/s: |down| {}",
                slashed(&downward_by_collective(deck0, &collectives, w))
            )
        })
        .collect();
    let row = check(
        "E2",
        "a larger |collective| raises the deflections, and negative collective has the stronger \
         effect (§7.4, Figs. 7.9/7.10)",
        format!(
            "{} %R over collectives {}°",
            detail.join("; "),
            slashed(&collectives)
        ),
        verdict(ok),
        "at each wind |down| grows with |C| on both sides of 0°, and |down(−C)| > |down(+C)|",
    );
    with_finding(row, &first_pass(deck0, engagement))
}

/// The engagement duration of a durations run, s.
fn engage(r: &Run) -> f64 {
    r.number("manoeuvre.engage_s")
}

/// The downward peaks over [`FOLLOWED_DURATIONS_S`] of each (collective, wind) that has two or
/// more of them.
fn downs_by_duration(durations: &[Run]) -> Vec<Vec<f64>> {
    let mut groups = Vec::new();
    for c in distinct(durations, |r| r.collective_deg) {
        for w in distinct(durations, |r| r.wind_m_s) {
            let down: Vec<f64> = FOLLOWED_DURATIONS_S
                .iter()
                .filter_map(|&t| find(durations, c, w, |r| engage(r) == t).map(|r| r.down))
                .collect();
            if down.len() >= 2 {
                groups.push(down);
            }
        }
    }
    groups
}

/// The largest (max − min)/|mean| of the downward peak over the durations (NaN: none).
fn duration_spread(durations: &[Run]) -> f64 {
    downs_by_duration(durations)
        .iter()
        .map(|down| {
            let lo = down.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = down.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (hi - lo) / (down.iter().sum::<f64>() / down.len() as f64).abs()
        })
        .fold(f64::NAN, f64::max)
}

fn e3(durations: &[Run], engagement: &Engagement) -> super::Check {
    let groups = downs_by_duration(durations);
    let points = groups.len();
    let shallower_at_longest = groups
        .iter()
        .filter(|down| down[down.len() - 1] >= down[0])
        .count();
    let worst_spread = duration_spread(durations);
    let row = check(
        "E3",
        "the engagement duration (4–15 s) has little effect on the peaks, which fall slightly \
         as it grows: reshaping the profile alone does not mitigate (§7.4, Figs. 7.9/7.10)",
        format!(
            "largest spread of the downward peak over t_e = 4, 8, 12, 15 s: {:.1} % of its \
             mean; the 15 s peak no deeper than the 4 s one at {shallower_at_longest} of \
             {points} (collective, wind)",
            100.0 * worst_spread
        ),
        verdict(points > 0 && worst_spread < 0.10 && 2 * shallower_at_longest >= points),
        "at every (collective, wind) the spread (max − min)/|mean| is below 10 %, and the 15 s \
         peak is no deeper than the 4 s one at half of them or more",
    );
    let by_duration: Vec<String> = distinct(durations, engage)
        .iter()
        .map(|&t| {
            let mut omega: Vec<f64> = durations
                .iter()
                .filter(|r| engage(r) == t)
                .map(|r| engagement.at_peak(r, t).omega_rad_s)
                .collect();
            omega.sort_by(f64::total_cmp);
            format!(
                "{:.1} at {t} s",
                omega.get(omega.len() / 2).copied().unwrap_or(f64::NAN)
            )
        })
        .collect();
    with_finding(
        row,
        &format!(
            "in the longer engagements the downward peak comes at a slower hub (median Ω \
             there, rad/s: {}), with less centrifugal stiffening, and is deeper. The experiment's motor lagged its profile (§6.3.4) and its initial \
             azimuth is in Fig. 7.4 only; bladesail's hub follows Eq. E.3 exactly from ψ = 0",
            by_duration.join(", ")
        ),
    )
}

fn e4(deck0: &[Run]) -> super::Check {
    let larger = deck0.iter().filter(|r| r.down.abs() > r.up.abs()).count();
    check(
        "E4",
        "on the 0° deck the downward peak is larger than the upward one, despite the upward \
         gust (§7.4)",
        format!("|down| > |up| in {larger} of {} runs", deck0.len()),
        verdict(!deck0.is_empty() && larger == deck0.len()),
        "in every 0° deck run; the datum is the blade without gravity, so the rest on the \
         droop stop (about −26 %R) alone nearly decides it",
    )
}

/// (collective, wind) pairs both decks ran.
fn common<'a>(deck0: &'a [Run], deck20: &'a [Run]) -> Vec<(&'a Run, &'a Run)> {
    deck0
        .iter()
        .filter_map(|a| find(deck20, a.collective_deg, a.wind_m_s, any).map(|b| (a, b)))
        .collect()
}

fn e5(deck0: &[Run], deck20: &[Run]) -> super::Check {
    let set = [0.0, 4.0, 6.0];
    let winds = distinct(deck20, |r| r.wind_m_s);
    let in_set: Vec<&Run> = deck20
        .iter()
        .filter(|r| set.contains(&r.collective_deg))
        .collect();
    let upward_wins = in_set.iter().filter(|r| r.up > r.down.abs()).count();
    let spread = |runs: &[Run], w: f64| {
        let d: Vec<f64> = set
            .iter()
            .filter_map(|&c| find(runs, c, w, any).map(|r| r.down))
            .collect();
        d.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - d.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let spread_smaller = winds.iter().all(|&w| spread(deck20, w) < spread(deck0, w));
    let pairs = common(deck0, deck20);
    let up_rises = pairs.iter().filter(|(a, b)| b.up > a.up).count();
    let row = check(
        "E5",
        "−20° deck (collectives 0, 4, 6°): collective matters less for the downward peaks, and \
         the upward peaks rise sharply and exceed the downward ones (§7.4, Figs. 7.11/7.12)",
        format!(
            "up > |down| in {upward_wins} of {} runs at 0/4/6°; spread of down over 0/4/6° \
             {} (−20°) against {} (0°) %R at {} m/s; up higher than on the 0° deck in \
             {up_rises} of {} common runs",
            in_set.len(),
            slashed(&winds.iter().map(|&w| spread(deck20, w)).collect::<Vec<_>>()),
            slashed(&winds.iter().map(|&w| spread(deck0, w)).collect::<Vec<_>>()),
            slashed(&winds),
            pairs.len()
        ),
        verdict(
            !in_set.is_empty()
                && upward_wins == in_set.len()
                && spread_smaller
                && up_rises == pairs.len(),
        ),
        "every run at 0/4/6° has up > |down|; the spread of down over those collectives is \
         smaller on the −20° deck at every wind; up is higher on the −20° deck in every \
         common run",
    );
    let winning_winds = distinct(
        &in_set
            .iter()
            .filter(|r| r.up > r.down.abs())
            .map(|&r| r.clone())
            .collect::<Vec<_>>(),
        |r| r.wind_m_s,
    );
    let floor = in_set
        .iter()
        .map(|r| r.down)
        .fold(f64::NEG_INFINITY, f64::max);
    with_finding(
        row,
        &format!(
            "the upward peaks exceed |down| only at {} m/s; no downward peak at 0/4/6° is \
             shallower than {floor:.1} %R, the rest on the droop stop being a floor under \
             every one. The upwash over the rolled deck is the crossflow substitute's",
            if winning_winds.is_empty() {
                "no wind".into()
            } else {
                slashed(&winning_winds)
            }
        ),
    )
}

fn e6(deck0: &[Run], deck20: &[Run], durations: &[Run]) -> super::Check {
    let largest = |r: &Run| r.down.abs().max(r.up.abs());
    let collectives = distinct(deck0, |r| r.collective_deg);
    let winds = distinct(deck0, |r| r.wind_m_s);
    let (Some(&lowest), Some(&highest)) = (winds.first(), winds.last()) else {
        return incomplete("E6");
    };
    let at = |c: f64, w: f64| find(deck0, c, w, any).map_or(f64::NAN, largest);
    let by_wind = collectives
        .iter()
        .filter(|&&c| at(c, highest) > at(c, lowest))
        .count();
    let (Some(&most_negative), Some(&most_positive)) = (collectives.first(), collectives.last())
    else {
        return incomplete("E6");
    };
    let by_collective = winds
        .iter()
        .filter(|&&w| at(most_negative, w) > at(0.0, w) && at(most_positive, w) > at(0.0, w))
        .count();
    let pairs = common(deck0, deck20);
    let by_roll = pairs
        .iter()
        .filter(|(a, b)| largest(b) > largest(a))
        .count();
    let spread = duration_spread(durations);
    check(
        "E6",
        "raising or lowering the collective, raising the wind and rolling the deck all amplify \
         blade sailing; the profile plays a minimal role (Ch. 10 conclusions)",
        format!(
            "max(|down|, |up|) larger at {highest} than at {lowest} m/s at {by_wind} of {} \
             collectives; larger at {most_negative}° and at {most_positive}° than at 0° at \
             {by_collective} of {} winds; larger on the −20° deck in {by_roll} of {} common \
             runs; the downward peak's spread over the durations {:.1} %",
            collectives.len(),
            winds.len(),
            pairs.len(),
            100.0 * spread
        ),
        verdict(
            by_wind == collectives.len()
                && by_collective == winds.len()
                && !pairs.is_empty()
                && by_roll == pairs.len()
                && spread < 0.10,
        ),
        "the largest deflection grows from the lowest to the highest wind at every collective, \
         is larger at both extreme collectives than at 0° at every wind and larger on the −20° \
         deck in every common run, and the durations move the downward peak by less than 10 %",
    )
}

/// The aerodynamic model of an aero-model sweep's run, from its `aero` table.
fn model(r: &Run) -> &'static str {
    let aero = r.axes.iter().find(|(k, _)| k == "aero").map(|(_, v)| v);
    let field = |key: &str| aero.and_then(|a| a.get(key));
    match (
        field("kind").and_then(toml::Value::as_str),
        field("noncirculatory").and_then(toml::Value::as_bool),
    ) {
        (Some("quasi-steady"), _) => "qs",
        (_, Some(true)) => "lb-nc",
        _ => "lb",
    }
}

fn s2(aero: &[Run]) -> super::Check {
    let with = |c: f64, w: f64, m: &str| find(aero, c, w, |r| model(r) == m);
    let (mut deeper, mut deeper_elastic, mut slight, mut runs) = (0, 0, true, 0);
    let mut detail = Vec::new();
    for (c, w) in TABLE_7_2_RUNS {
        let (Some(qs), Some(lb)) = (with(c, w, "qs"), with(c, w, "lb")) else {
            continue;
        };
        runs += 1;
        deeper += usize::from(qs.down < lb.down);
        deeper_elastic += usize::from(qs.elastic_down < lb.elastic_down);
        slight &= (qs.down - lb.down).abs() < 0.10 * lb.down.abs();
        detail.push(format!(
            "{c:+}°/{w} m/s {:.2}/{:.2} (elastic {:.2}/{:.2})",
            qs.down, lb.down, qs.elastic_down, lb.elastic_down
        ));
    }
    let winds = distinct(aero, |r| r.wind_m_s);
    let gaps: Vec<f64> = winds
        .iter()
        .filter_map(|&w| Some(with(0.0, w, "lb")?.down - with(0.0, w, "qs")?.down))
        .collect();
    let row = check(
        "S2",
        "quasi-steady slightly over-predicts the downward peak against the unsteady model, \
         most clearly in the elastic part, and more so at higher wind: a conservative choice \
         (§7.3, Figs. 7.13–7.18)",
        format!(
            "quasi-steady deeper in {deeper} (total) and {deeper_elastic} (elastic) of {runs} \
             Table 7.2 runs, QS/L-B %R: {}; at 0° the L-B − QS gap is {} %R at {} m/s",
            detail.join("; "),
            gaps.iter()
                .map(|g| format!("{g:+.2}"))
                .collect::<Vec<_>>()
                .join("/"),
            slashed(&winds)
        ),
        verdict(
            runs > 0
                && 6 * deeper >= 5 * runs
                && 6 * deeper_elastic >= 5 * runs
                && slight
                && increasing(&gaps),
        ),
        "QS deeper than L-B, total and elastic, in at least 5 of 6 runs, by less than 10 %, \
         and the gap at 0° growing with wind",
    );
    let largest_gap = TABLE_7_2_RUNS
        .iter()
        .chain([&(0.0, 8.0)])
        .filter_map(|&(c, w)| Some((c, w, with(c, w, "qs")?, with(c, w, "lb")?)))
        .max_by(|a, b| (a.2.down - a.3.down).total_cmp(&(b.2.down - b.3.down)));
    let finding = largest_gap.map_or_else(String::new, |(c, w, qs, lb)| {
        format!(
            "the largest gap, at {c:+}°, {w} m/s: L-B {:.1} %R at {:.2} s against \
             quasi-steady {:.1} %R. The 64A010's quasi-steady lift drops abruptly at 10° (App. \
             D.1) where L-B's lagged stall onset keeps it, the likely cause, not traced here; \
             the L-B switching logic of Fig. 5.7 is lost from the thesis's text \
             (docs/aerodynamics.md)",
            lb.down, lb.down_time_s, qs.down
        )
    });
    with_finding(row, &finding)
}

fn s3(aero: &[Run]) -> super::Check {
    let (mut down, mut up, mut runs) = (0.0f64, 0.0f64, 0);
    for nc in aero.iter().filter(|r| model(r) == "lb-nc") {
        if let Some(lb) = find(aero, nc.collective_deg, nc.wind_m_s, |r| model(r) == "lb") {
            runs += 1;
            down = down.max((nc.down - lb.down).abs() / lb.down.abs());
            up = up.max((nc.up - lb.up).abs());
        }
    }
    check(
        "S3",
        "non-circulatory loads make almost no difference: the air is far lighter than the \
         blade and plunge dominates (§7.3)",
        format!(
            "largest change of the downward peak {:.2} %, of the upward {up:.3} %R, over \
             {runs} runs",
            100.0 * down
        ),
        verdict(runs > 0 && down < 0.01 && up < 1.0),
        "below 1 % on the downward and 1 %R on the upward peak in every run (half the rig's \
         hinge-angle uncertainty of 1.2°, 2 %R at the tip, §6.3.5)",
    )
}

fn s6(deck0: &[Run], engagement: &Engagement) -> super::Check {
    let collectives = distinct(deck0, |r| r.collective_deg);
    let winds = distinct(deck0, |r| r.wind_m_s);
    if !complete(deck0) {
        return incomplete("S6");
    }
    let up_rises = |w: f64| {
        let up: Vec<f64> = collectives
            .iter()
            .filter_map(|&c| find(deck0, c, w, any).map(|r| r.up))
            .collect();
        increasing(&up)
    };
    let ok = winds
        .iter()
        .all(|&w| grows_with_collective(deck0, &collectives, w) && up_rises(w));
    let detail: Vec<String> = winds
        .iter()
        .map(|&w| {
            let up: Vec<f64> = collectives
                .iter()
                .filter_map(|&c| find(deck0, c, w, any).map(|r| r.up))
                .collect();
            format!("{w} m/s: up {}", slashed(&up))
        })
        .collect();
    let row = check(
        "S6",
        "0° deck simulations (Table 7.3): a larger |collective| raises the downward peak; the \
         upward one rises with positive and falls with negative collective (§7.4, Figs. \
         7.20/7.21)",
        format!(
            "{} %R over collectives {}°",
            detail.join("; "),
            slashed(&collectives)
        ),
        verdict(ok),
        "at each wind |down| grows with |C| on both sides of 0° and up rises from the lowest \
         collective to the highest",
    );
    with_finding(row, &first_pass(deck0, engagement))
}

/// The grid in words and the checks of Ch. 7.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let base = Case::load(&builtin_input(&options.sweeps_dir, TUNNEL_CASE)?)?;
    let window = base.metrics_from_s;
    // The tunnel runs rest until the window opens, then engage to the rig's 22 rad/s (Table
    // 7.1, the rotor's Ω_max).
    let engagement = Engagement {
        start_s: window,
        hold_rad_s: base.rotor.hub.omega_max_rad_s,
    };
    let deck0 = run_sweep(options, "froude-tunnel-deck0.toml", &[], window)?;
    let deck20 = run_sweep(options, "froude-tunnel-deck20.toml", &[], window)?;
    let aero = run_sweep(options, "froude-tunnel-aero-models.toml", &[], window)?;
    let durations_cut = [
        Cut {
            key: "hub.collective_deg",
            keep: &[0, 2, 5],
        },
        Cut {
            key: "environment.wind_kn",
            keep: &[0, 2],
        },
    ];
    let durations = run_sweep(
        options,
        "froude-tunnel-durations.toml",
        &durations_cut,
        window,
    )?;

    let checks = vec![
        v0(options)?,
        e1(&deck0, &engagement),
        e2(&deck0, &engagement),
        e3(&durations, &engagement),
        e4(&deck0),
        e5(&deck0, &deck20),
        e6(&deck0, &deck20, &durations),
        not_checkable(
            "S1",
            "all three aerodynamic models capture the main features of blade sailing (§7.3)",
            "a comparison with the measured histories, which the thesis gives in figures only",
        ),
        s2(&aero),
        s3(&aero),
        not_checkable(
            "S4",
            "Run16 P16 (6°, 8 m/s) is poorly predicted by every model (§7.3)",
            "a comparison with the experiment, in figures only",
        ),
        s6(&deck0, &engagement),
        not_checkable(
            "S7",
            "upward deflections are predicted better than downward ones: the neoprene droop \
             stop (1.5 s recovery) is modelled as a linear spring (§7.4)",
            "a comparison with the experiment, in figures only; bladesail too models the stop \
             as a linear spring (Eq. E.2)",
        ),
    ];
    let runs = deck0.len() + deck20.len() + aero.len() + durations.len();
    Ok(ChapterChecks {
        grid: format!(
            "{runs} runs of the built-in Froude rotor (sweeps/froude-tunnel-*.toml{}): the \
             crossflow substitute for Wall's airwake, 8 s engagements (2–15 s in the durations \
             grid), peaks from {window} s; the drop test sweeps/cases/froude12-drop.toml",
            if options.quick {
                ", the durations grid cut to collectives −8, 0, 8° at 4 and 8 m/s"
            } else {
                ""
            }
        ),
        checks,
    })
}
