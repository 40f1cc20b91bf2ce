//! `bladesail validate chapter7`: the wind-tunnel statements of the thesis's Ch. 7 (Phase I of
//! the 1/12 Froude rotor) on bladesail's own runs of the built-in sweeps
//! `sweeps/froude-tunnel-*.toml`.
//!
//! The thesis gives these results in figures only, against its experiment: each check is a
//! trend it states (E1–E6 of the experiment, S2, S3, S6 of its simulations), judged by
//! comparing bladesail's runs with each other. Statements about the agreement with the
//! experiment are listed as not checkable. The airwake is the `crossflow` substitute for
//! Wall's measured one, which is not available (`sweeps/cases/froude12-tunnel.toml`).

use super::froude::{distinct, find, increasing, run_sweep, slashed, window_start_s, Cut, Run};
use super::{check, verdict, ChapterChecks, ValidateOptions, Verdict};
use crate::error::Result;

const TUNNEL_CASE: &str = "cases/froude12-tunnel.toml";

/// Table 7.2's six runs as (collective, nominal wind m/s); the aero-model sweep adds (0°, 8).
const TABLE_7_2_RUNS: [(f64, f64); 6] = [
    (0.0, 4.0),
    (0.0, 6.0),
    (4.0, 4.0),
    (6.0, 8.0),
    (8.0, 6.0),
    (-4.0, 4.0),
];

/// E3's durations that the experiment's motor followed (its 2 s runs are outliers, §6.4).
const FOLLOWED_DURATIONS_S: [f64; 4] = [4.0, 8.0, 12.0, 15.0];

fn any(_: &Run) -> bool {
    true
}

/// `check` with what was found about why, where its statement is not reproduced.
fn with_finding(mut check: super::Check, found: &str) -> super::Check {
    if check.verdict == Verdict::NotReproduced {
        check.note = format!("{} Found: {found}", check.note);
    }
    check
}

/// Where the 0° deck's downward peaks lie: bladesail's own finding for E1, E2 and S6.
const FIRST_PASS: &str = "15 of the 18 downward peaks lie on blade 0's first pass over the \
     port (windward) half of the disc, ψ 50–140°, 1.5–2 s into the engagement at Ω 1.8–3.4 \
     rad/s: a nearly static bending of the slow blade under the airwake there, which deepens \
     with wind at every collective. The airwake is the crossflow substitute, not Wall's \
     measured one, whose downwash over the disc this trend depends on.";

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

fn e1(deck0: &[Run]) -> super::Check {
    let collectives = distinct(deck0, |r| r.collective_deg);
    let winds = distinct(deck0, |r| r.wind_m_s);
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
    with_finding(row, FIRST_PASS)
}

fn e2(deck0: &[Run]) -> super::Check {
    let collectives = distinct(deck0, |r| r.collective_deg);
    let winds = distinct(deck0, |r| r.wind_m_s);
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
    with_finding(row, FIRST_PASS)
}

fn e3(durations: &[Run]) -> super::Check {
    let collectives = distinct(durations, |r| r.collective_deg);
    let winds = distinct(durations, |r| r.wind_m_s);
    let engage = |r: &Run| r.number("manoeuvre.engage_s");
    let (mut worst_spread, mut shallower_at_longest, mut points) = (0.0f64, 0, 0);
    for &c in &collectives {
        for &w in &winds {
            let down: Vec<f64> = FOLLOWED_DURATIONS_S
                .iter()
                .filter_map(|&t| find(durations, c, w, |r| engage(r) == t).map(|r| r.down))
                .collect();
            if down.len() < 2 {
                continue;
            }
            points += 1;
            let (lo, hi) = down
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &d| {
                    (a.min(d), b.max(d))
                });
            let mean = down.iter().sum::<f64>() / down.len() as f64;
            worst_spread = worst_spread.max((hi - lo) / mean.abs());
            if down[down.len() - 1] >= down[0] {
                shallower_at_longest += 1;
            }
        }
    }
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
    with_finding(
        row,
        "the deepest peak comes on the first pass, 90–100° of hub rotation into the \
         engagement; the longer the engagement, the slower the hub there (1.7 rad/s at 15 s, \
         2.8 rad/s at 8 s), the less the centrifugal stiffening and the deeper the peak. The \
         experiment's motor lagged its profile (§6.3.4) and its initial azimuth is in Fig. 7.4 \
         only; bladesail's hub follows Eq. E.3 exactly from ψ = 0.",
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
    with_finding(
        row,
        "the upward peaks do rise on the −20° deck, but exceed |down| only at 8 m/s: the \
         rest on the droop stop (about −26 %R) is a floor under every downward peak, and the \
         substitute airwake's upwash over the rolled deck is the one the thesis's Wall \
         airwake would set.",
    )
}

fn e6(earlier: &[super::Check], deck0: &[Run], deck20: &[Run]) -> super::Check {
    let held = |id: &str| {
        earlier
            .iter()
            .any(|c| c.id == id && c.verdict == Verdict::Reproduced)
    };
    let pairs = common(deck0, deck20);
    let largest = |r: &Run| r.down.abs().max(r.up.abs());
    let amplified = pairs
        .iter()
        .filter(|(a, b)| largest(b) > largest(a))
        .count();
    let trends = ["E1", "E2", "E3"]
        .iter()
        .map(|id| format!("{id} {}", if held(id) { "holds" } else { "does not" }))
        .collect::<Vec<_>>()
        .join(", ");
    check(
        "E6",
        "raising or lowering the collective, raising the wind and rolling the deck all amplify \
         blade sailing; the profile plays a minimal role (Ch. 10 conclusions)",
        format!(
            "{trends}; the largest |deflection| is larger on the −20° deck in {amplified} of {} \
             common runs",
            pairs.len()
        ),
        verdict(held("E1") && held("E2") && held("E3") && amplified == pairs.len()),
        "E1, E2 and E3 reproduced, and max(|down|, |up|) larger on the −20° deck in every \
         common (collective, wind)",
    )
}

/// The aerodynamic model of an aero-model sweep's run.
fn model(r: &Run) -> &'static str {
    let aero = r.text("aero");
    if aero.contains("quasi-steady") {
        "qs"
    } else if aero.contains("noncirculatory = true") {
        "lb-nc"
    } else {
        "lb"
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
    with_finding(
        row,
        "L-B is the deeper by 0.2–1.3 %R in 5 of the 6 runs; at 0°, 8 m/s its peak (−44.6 \
         %R) lies on the first pass (ψ 135°, Ω 3.4 rad/s) where the quasi-steady run stays \
         above −28.6 %R: there the 64A010's abrupt quasi-steady stall at 10° (App. D.1) drops \
         the lift that L-B's lagged stall onset keeps. The L-B switching logic of Fig. 5.7 is \
         lost in the thesis's text (docs/aerodynamics.md).",
    )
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

fn s6(deck0: &[Run]) -> super::Check {
    let collectives = distinct(deck0, |r| r.collective_deg);
    let winds = distinct(deck0, |r| r.wind_m_s);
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
    with_finding(row, FIRST_PASS)
}

fn not_checkable(id: &str, thesis: &str, why: &str) -> super::Check {
    check(id, thesis, "—".into(), Verdict::NotCheckable, why)
}

/// The grid in words and the checks of Ch. 7.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let window = window_start_s(options, TUNNEL_CASE)?;
    let deck0 = run_sweep(options, "froude-tunnel-deck0.toml", &[], window)?;
    let deck20 = run_sweep(options, "froude-tunnel-deck20.toml", &[], window)?;
    let aero = run_sweep(options, "froude-tunnel-aero-models.toml", &[], window)?;
    let durations = run_sweep(
        options,
        "froude-tunnel-durations.toml",
        &[
            Cut {
                key: "hub.collective_deg",
                keep: &[0, 2, 5],
            },
            Cut {
                key: "environment.wind_kn",
                keep: &[0, 2],
            },
        ],
        window,
    )?;

    let mut checks = vec![
        not_checkable(
            "V0",
            "drop test: the blade released from the flap stop onto the droop stop, still air, \
             matches the experiment only with aerodynamic loads (§7.2, Fig. 7.5)",
            "bladesail starts a case from rest on the droop stop or from the steady spin; a \
             blade held at the flap stop and released is not an initial state it has",
        ),
        e1(&deck0),
        e2(&deck0),
        e3(&durations),
        e4(&deck0),
        e5(&deck0, &deck20),
    ];
    checks.push(e6(&checks, &deck0, &deck20));
    checks.extend([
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
        s6(&deck0),
        not_checkable(
            "S7",
            "upward deflections are predicted better than downward ones: the neoprene droop \
             stop (1.5 s recovery) is modelled as a linear spring (§7.4)",
            "a comparison with the experiment, in figures only; bladesail too models the stop \
             as a linear spring (Eq. E.2)",
        ),
    ]);
    let runs = deck0.len() + deck20.len() + aero.len() + durations.len();
    Ok(ChapterChecks {
        grid: format!(
            "{runs} runs of the built-in Froude rotor (sweeps/froude-tunnel-*.toml{}): the \
             crossflow substitute for Wall's airwake, 8 s engagements, peaks from {window} s",
            if options.quick {
                ", durations cut to collectives −8, 0, 8° and 4, 8 m/s"
            } else {
                ""
            }
        ),
        checks,
    })
}
