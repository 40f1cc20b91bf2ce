//! `bladesail validate chapter5`: the 2-D aerodynamics of the thesis's Ch. 5 and App. D on the
//! built-in airfoil cases `sweeps/airfoils/*.toml`: the quasi-steady NACA 0012 and 64A010 fits
//! (Eqs. 5.2–5.6, D.1), the indicial model's step and harmonic responses (Eqs. 5.16–5.24), and
//! the Leishman–Beddoes cycles of Figs. 5.4 and 5.6 (§5.4, Table D.1).
//!
//! The thesis gives figures, not tables, for this chapter, and compares them with Leishman and
//! Beddoes's measurements, which it does not print. A row checks what its equations fix (a
//! coefficient, φ(s), the transfer function of its indicial function) against bladesail's
//! output, and the figures' qualitative features (overshoot, hysteresis, moment break) on
//! bladesail's own cycles; the agreement with the experiment is not checkable. The two cycles'
//! C_n and C_m loops are drawn beside the table.

use super::{check, number_check, verdict, with_finding, ChapterChecks, ValidateOptions};
use crate::commands::airfoil::{indicial_step, oscillate, AirfoilReport};
use crate::commands::builtin_input;
use crate::error::Result;
use crate::input::airfoil::AirfoilCase;
use crate::output::plots::{line_plot, Panel, Series};
use crate::physics::aero::unsteady::{wagner, WAGNER_A1, WAGNER_A2, WAGNER_B1, WAGNER_B2};
use crate::physics::aero::{AeroConfig, AeroModel, Airfoil, FitOptions};
use std::path::Path;

/// Leishman and Beddoes's (1989) critical normal force of the NACA 0012 at M = 0.3. Table D.1
/// gives none (the thesis's "quasi-stall" value, read as the static C_l at α1, is the default).
const LB_1989_CN1: f64 = 1.45;

/// Jones's transfer function of the indicial function of Eqs. 5.16–5.17,
/// C(k) = 1 − Σ A_i ik/(ik + b_i), as (re, im).
fn jones(k: f64) -> (f64, f64) {
    [(WAGNER_A1, WAGNER_B1), (WAGNER_A2, WAGNER_B2)]
        .iter()
        .fold((1.0, 0.0), |(re, im), &(a, b)| {
            // ik/(b + ik) = (k² + ibk)/(b² + k²)
            let d = b * b + k * k;
            (re - a * k * k / d, im - a * b * k / d)
        })
}

/// The case `sweeps/airfoils/<file>` run, with `edit` applied to its model.
fn cycle(
    options: &ValidateOptions,
    file: &str,
    edit: impl Fn(&mut AeroConfig),
) -> Result<(AirfoilCase, Airfoil, AirfoilReport)> {
    let path = builtin_input(&options.sweeps_dir, &format!("airfoils/{file}"))?;
    let (mut case, airfoil) = AirfoilCase::load(&path)?;
    edit(&mut case.model);
    let report = oscillate(&airfoil, &case.model, case.airfoil.chord_m, &case.motion);
    Ok((case, airfoil, report))
}

/// The static C_n and C_m (Model A) along the cycle's angles.
fn static_curves(airfoil: &Airfoil, r: &AirfoilReport) -> (Vec<f64>, Vec<f64>) {
    r.alpha_deg
        .iter()
        .map(|&deg| {
            let c = airfoil.coefficients(deg.to_radians(), r.mach);
            let (s, co) = deg.to_radians().sin_cos();
            (c.cl * co + c.cd * s, c.cm)
        })
        .unzip()
}

/// The C_n and C_m loops of `cycles` (label, report) against α, with the static curves.
fn loops_plot(
    path: &Path,
    title: &str,
    airfoil: &Airfoil,
    cycles: &[(&str, &AirfoilReport)],
) -> Result<()> {
    let (cn_static, cm_static) = static_curves(airfoil, cycles[0].1);
    let alpha = &cycles[0].1.alpha_deg;
    let mut cn = vec![Series {
        label: "static (Model A)",
        x: alpha,
        values: &cn_static,
    }];
    let mut cm = vec![Series {
        label: "static (Model A)",
        x: alpha,
        values: &cm_static,
    }];
    for (label, r) in cycles {
        cn.push(Series {
            label,
            x: &r.alpha_deg,
            values: &r.cn,
        });
        cm.push(Series {
            label,
            x: &r.alpha_deg,
            values: &r.cm,
        });
    }
    line_plot(
        path,
        title,
        "angle of attack [deg]",
        &[
            Panel {
                y_label: "C_n",
                series: cn,
            },
            Panel {
                y_label: "C_m (c/4)",
                series: cm,
            },
        ],
    )
}

/// The quasi-steady fits at the angles their equations fix.
fn model_a(checks: &mut Vec<super::Check>) {
    let naca0012 = Airfoil::Naca0012(FitOptions::default());
    let at =
        |airfoil: &Airfoil, deg: f64, mach: f64| airfoil.coefficients(f64::to_radians(deg), mach);
    let slope_per_deg = 0.1 / (1.0f64 - 0.09).sqrt() - 0.01 * 0.3;
    checks.push(number_check(
        "A-lift-5",
        "NACA 0012, M = 0.3: attached C_l = aα with a = 0.1/√(1 − M²) − 0.01M per degree \
         (Eqs. 5.2–5.3), 0.5092 at 5°",
        5.0 * slope_per_deg,
        at(&naca0012, 5.0, 0.3).cl,
        1e-3,
    ));
    checks.push(number_check(
        "A-lift-45",
        "NACA 0012 past stall: C_l = 1.15 sin 2α (Eq. 5.3), 1.15 at 45°",
        1.15,
        at(&naca0012, 45.0, 0.3).cl,
        1e-3,
    ));
    checks.push(number_check(
        "A-drag-90",
        "NACA 0012: C_d = 1.03 − 1.02 cos 2α (Eq. 5.5), 2.05 at 90°",
        2.05,
        at(&naca0012, 90.0, 0.3).cd,
        1e-3,
    ));
    checks.push(number_check(
        "A-reverse-lift",
        "NACA 0012 in reverse flow: C_l = 0.1 (α − 180°) between 173° and 187° (Eq. 5.3), \
         0.5 at 185°",
        0.5,
        at(&naca0012, 185.0, 0.3).cl,
        1e-3,
    ));
    checks.push(number_check(
        "A-reverse-moment",
        "the same: C_m = 0.05 (α − 180°) about c/4 (Eq. 5.6), 0.25 at 185°",
        0.25,
        at(&naca0012, 185.0, 0.3).cm,
        1e-3,
    ));
    let naca64a010 = Airfoil::Naca64a010(FitOptions::default());
    checks.push(number_check(
        "D1-lift-5",
        "NACA 64A010 of the Froude rotor: C_l = aα with a = 4.8701 /rad, not Mach-corrected \
         (App. D.1), 0.4250 at 5°",
        4.8701 * 5f64.to_radians(),
        at(&naca64a010, 5.0, 0.05).cl,
        1e-3,
    ));
    let (below, above) = (
        at(&naca64a010, 9.99, 0.05).cl,
        at(&naca64a010, 10.01, 0.05).cl,
    );
    checks.push(check(
        "D1-stall",
        "the same: abrupt stall at α_L = 10° from aα (0.850) to 1.15 sin 2α (0.393) (App. D.1); \
         at 9.99° and 10.01° the branches give 0.849 and 0.394",
        format!("C_l {below:.3} at 9.99°, {above:.3} at 10.01°"),
        verdict((below - 0.849).abs() < 2e-3 && (above - 0.394).abs() < 2e-3),
        "both within 0.002 of the two branches at 10°",
    ));
}

/// Model B: Wagner's step and the harmonic response of the indicial function.
fn model_b(options: &ValidateOptions, checks: &mut Vec<super::Check>) -> Result<()> {
    let unsteady = AeroConfig {
        kind: AeroModel::Unsteady,
        noncirculatory: false,
        ..AeroConfig::default()
    };
    let naca0012 = Airfoil::Naca0012(FitOptions::default());
    let step = indicial_step(
        &naca0012,
        &unsteady,
        1.0,
        50.0,
        2f64.to_radians(),
        0.02,
        10.0,
    );
    let first = step.first().map_or(f64::NAN, |p| p.1);
    let at_10 = step.last().map_or(f64::NAN, |p| p.1);
    checks.push(number_check(
        "B-step-0",
        "a step in α: circulatory lift starts at half its steady value, φ(0⁺) = 1 − A1 − A2 = \
         0.5 (Eqs. 5.16–5.17; bladesail at s = 0.02)",
        wagner(0.02),
        first,
        0.01,
    ));
    checks.push(number_check(
        "B-step-10",
        "the same at s = 10 semichords: φ(10) = 0.8787 (Eq. 5.17)",
        wagner(10.0),
        at_10,
        3e-3,
    ));

    let (case, _, r) = cycle(options, "naca0012_attached_k0.1.toml", |_| {})?;
    let k = case.motion.reduced_frequency;
    let a = naca0012.attached_slope_per_rad(case.motion.mach);
    // Pitch about c/4: C(k)(1 + ik) with the apparent mass π(ik − k²/2)/a (Theodorsen's form
    // for a_h = −1/2), C(k) the indicial function's own transfer function.
    let c = jones(k);
    let circulatory = (c.0 - c.1 * k, c.1 + c.0 * k);
    let h = if case.model.noncirculatory {
        (
            circulatory.0 - std::f64::consts::PI * k * k / 2.0 / a,
            circulatory.1 + std::f64::consts::PI * k / a,
        )
    } else {
        circulatory
    };
    let (ratio, phase) = (
        r.cl1_amp_ratio.unwrap_or(f64::NAN),
        r.cl1_phase_deg.unwrap_or(f64::NAN),
    );
    let (ratio_ref, phase_ref) = (h.0.hypot(h.1), h.1.atan2(h.0).to_degrees());
    checks.push(check(
        "B-harmonic",
        "attached pitching at k = 0.1 (sweeps/airfoils/naca0012_attached_k0.1.toml): the \
         indicial recursion (Eqs. 5.19–5.24) gives the transfer function of its indicial \
         function, Jones's C(k), with the apparent mass of Eq. 5.27",
        format!(
            "|C_l1|/|C_l,qs| {ratio:.4} against {ratio_ref:.4}, phase {phase:+.2}° against \
             {phase_ref:+.2}°"
        ),
        verdict((ratio / ratio_ref - 1.0).abs() < 0.005 && (phase - phase_ref).abs() < 0.3),
        "within 0.5 % in amplitude and 0.3° in phase",
    ));
    Ok(())
}

/// Model C: the attached and the deep-stall cycles of Figs. 5.4 and 5.6, with their plots.
fn model_c(options: &ValidateOptions, checks: &mut Vec<super::Check>) -> Result<()> {
    let (_, airfoil, attached) = cycle(options, "naca0012_fig5_4_attached.toml", |_| {})?;
    let cn_min = attached.cn.iter().copied().fold(f64::INFINITY, f64::min);
    let below_static = attached.cn_max / attached.cn_static_max - 1.0;
    checks.push(check(
        "5.4",
        "Fig. 5.4, NACA 0012 α = 2.1° + 8.2° sin ωt, k = 0.074, M = 0.383: the flow stays \
         attached, C_n following the static line with the lag of the shed wake",
        format!(
            "C_n {cn_min:.3} … {:.3}, the peak {:+.1} % from the static {:.3}",
            attached.cn_max,
            100.0 * below_static,
            attached.cn_static_max
        ),
        verdict((-0.1..0.0).contains(&below_static)),
        "the peak below the static C_n (no vortex lift) by less than 10 %; the agreement with \
         the measurement the figure shows is not checkable (not printed)",
    ));
    loops_plot(
        &options.out_dir.join("fig5_4_attached.png"),
        "Fig. 5.4: NACA 0012, α = 2.1° + 8.2° sin ωt, k = 0.074, M = 0.383",
        &airfoil,
        &[("Leishman–Beddoes", &attached)],
    )?;

    let (_, airfoil, stall) = cycle(options, "naca0012_fig5_6_dynamic_stall.toml", |_| {})?;
    let (_, _, strong) = cycle(options, "naca0012_fig5_6_dynamic_stall.toml", |m| {
        m.lb.cn1 = Some(LB_1989_CN1);
    })?;
    checks.push(check(
        "5.6-overshoot",
        "Fig. 5.6, NACA 0012 α = 10.3° + 8.1° sin ωt, k = 0.075, M = 0.379: C_n overshoots the \
         static maximum before stall (§5.4)",
        format!(
            "C_n,max {:.3} against the static {:.3}",
            stall.cn_max, stall.cn_static_max
        ),
        verdict(stall.cn_max > 1.1 * stall.cn_static_max),
        "at least 10 % above the static maximum",
    ));
    let pairs: Vec<(f64, (f64, f64))> = [12.0, 14.0, 15.0]
        .iter()
        .map(|&d| (d, stall.cn_on_strokes(d)))
        .collect();
    checks.push(check(
        "5.6-hysteresis",
        "the same: the downstroke carries less normal force than the upstroke, and the flow \
         reattaches at a lower angle (§5.4)",
        pairs
            .iter()
            .map(|(d, (up, down))| format!("{d}°: up {up:.2}, down {down:.2}"))
            .collect::<Vec<_>>()
            .join("; "),
        verdict(stall.loop_area() > 0.01 && pairs.iter().all(|(_, (u, d))| u > &(d + 0.05))),
        "a clockwise loop, and C_n on the upstroke above the downstroke's by 0.05 at 12°, 14° \
         and 15°",
    ));
    let static_min = airfoil
        .coefficients(
            (stall.alpha_mean_deg + stall.alpha_amp_deg).to_radians(),
            stall.mach,
        )
        .cm;
    let break_below = |r: &AirfoilReport| r.cm_min < static_min - 0.05;
    let moment = check(
        "5.6-moment-break",
        "the same: a sharp nose-down moment break near the maximum angle, as the vortex \
         passes over the chord (§5.4, Fig. 5.6)",
        format!(
            "C_m,min {:.3} with the default C_N1 (the static C_l at α1), {:.3} with Leishman \
             and Beddoes's C_N1 = {LB_1989_CN1}; static C_m at the maximum angle {static_min:.3}",
            stall.cm_min, strong.cm_min
        ),
        verdict(break_below(&stall)),
        "C_m,min at least 0.05 below the static C_m at the maximum angle",
    );
    checks.push(with_finding(
        moment,
        &format!(
            "Table D.1 gives no C_N1; with the thesis's \"quasi-stall\" reading (the static C_l \
             at α1) the separation starts earlier, the vortex runs its course and the model \
             hands over to Model A on the upstroke, before the maximum angle; with L-B 1989's \
             {LB_1989_CN1} the break {} (docs/aerodynamics.md)",
            if break_below(&strong) {
                "comes"
            } else {
                "does not come either"
            }
        ),
    ));
    loops_plot(
        &options.out_dir.join("fig5_6_dynamic_stall.png"),
        "Fig. 5.6: NACA 0012, α = 10.3° + 8.1° sin ωt, k = 0.075, M = 0.379",
        &airfoil,
        &[
            ("L-B, C_N1 = static C_l at α1", &stall),
            ("L-B, C_N1 = 1.45 (L-B 1989)", &strong),
        ],
    )?;
    Ok(())
}

/// The grid in words and the checks of Ch. 5.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let mut checks = Vec::new();
    model_a(&mut checks);
    model_b(options, &mut checks)?;
    model_c(options, &mut checks)?;
    Ok(ChapterChecks {
        grid: "the quasi-steady fits at their equations' angles, a Wagner step, and the \
               built-in cycles sweeps/airfoils/naca0012_{attached_k0.1,fig5_4_attached,\
               fig5_6_dynamic_stall}.toml; their loops are drawn in the run's folder \
               (fig5_4_attached.png, fig5_6_dynamic_stall.png)"
            .into(),
        checks,
    })
}
