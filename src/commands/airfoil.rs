//! `bladesail airfoil FILE.toml`: a 2-D section pitching about its quarter chord in a steady
//! stream, as an oscillating-airfoil test checks an aerodynamic model.

use crate::error::Result;
use crate::input::airfoil::{AirfoilCase, Motion};
use crate::physics::aero::{section_loads, AeroConfig, AeroState, Airfoil, SectionGeometry};
use crate::physics::linalg::Vec3;
use serde::Serialize;
use std::f64::consts::PI;
use std::fmt;
use std::path::Path;

/// The last cycle of the motion and its summary. Coefficients are in the free-stream frame
/// (lift normal to the free stream, drag along it, C_n normal to the chord, C_m about c/4).
#[derive(Clone, Debug, Serialize)]
pub struct AirfoilReport {
    pub airfoil: String,
    pub model: String,
    pub mach: f64,
    pub reduced_frequency: f64,
    pub alpha_mean_deg: f64,
    pub alpha_amp_deg: f64,
    pub speed_m_s: f64,
    pub cycles: u32,
    pub steps_per_cycle: u32,
    pub cl_max: f64,
    pub cl_min: f64,
    pub cd_max: f64,
    pub cm_min: f64,
    pub cn_max: f64,
    /// The largest static (quasi-steady) C_n at the angles the cycle passes through.
    pub cn_static_max: f64,
    /// First harmonic of C_l over that of the quasi-steady C_l at the instantaneous angle:
    /// amplitude ratio and phase lead; only when the whole cycle is in the attached range.
    pub cl1_amp_ratio: Option<f64>,
    pub cl1_phase_deg: Option<f64>,
    pub alpha_deg: Vec<f64>,
    pub cl: Vec<f64>,
    pub cd: Vec<f64>,
    pub cm: Vec<f64>,
    pub cn: Vec<f64>,
}

impl AirfoilReport {
    /// C_n on the up- and on the downstroke of the cycle, each at the sample nearest `deg`.
    pub fn cn_on_strokes(&self, deg: f64) -> (f64, f64) {
        let n = self.alpha_deg.len();
        let at = |up: bool| {
            (0..n)
                .filter(|&i| (self.alpha_deg[(i + 1) % n] > self.alpha_deg[i]) == up)
                .min_by(|&a, &b| {
                    (self.alpha_deg[a] - deg)
                        .abs()
                        .total_cmp(&(self.alpha_deg[b] - deg).abs())
                })
                .map_or(f64::NAN, |i| self.cn[i])
        };
        (at(true), at(false))
    }

    /// ∮ C_n dα (α in rad) over the cycle: positive for the clockwise loop of a stalling
    /// section, whose downstroke carries less normal force.
    pub fn loop_area(&self) -> f64 {
        let n = self.alpha_deg.len();
        (0..n)
            .map(|i| {
                let j = (i + 1) % n;
                0.5 * (self.cn[i] + self.cn[j])
                    * (self.alpha_deg[j] - self.alpha_deg[i]).to_radians()
            })
            .sum()
    }
}

/// Reads `file` and runs its motion.
pub fn run(file: &Path) -> Result<AirfoilReport> {
    let (case, airfoil) = AirfoilCase::load(file)?;
    Ok(oscillate(
        &airfoil,
        &case.model,
        case.airfoil.chord_m,
        &case.motion,
    ))
}

/// Steps the pitching section through `motion.cycles` cycles from a steady start at α_mean and
/// reports the last one.
pub fn oscillate(
    airfoil: &Airfoil,
    config: &AeroConfig,
    chord_m: f64,
    motion: &Motion,
) -> AirfoilReport {
    let speed = motion.mach * motion.speed_of_sound_m_s;
    let omega = 2.0 * motion.reduced_frequency * speed / chord_m;
    let n = motion.steps_per_cycle as usize;
    let dt = 2.0 * PI / omega / n as f64;
    let geom = SectionGeometry::quarter_chord_reference(
        chord_m,
        motion.air_density_kg_m3,
        motion.speed_of_sound_m_s,
    );
    let q_c = 0.5 * motion.air_density_kg_m3 * config.density_factor * speed * speed * chord_m;
    let (mean, amp) = (
        motion.alpha_mean_deg.to_radians(),
        motion.alpha_amp_deg.to_radians(),
    );

    let mut state = AeroState::default();
    let total = motion.cycles as usize * n;
    let mut rows = Rows::default();
    let mut harmonic = [(0.0, 0.0); 2];
    for j in 0..=total {
        let phase = omega * j as f64 * dt;
        let (s, c) = phase.sin_cos();
        let theta = mean + amp * s;
        let (sin_t, cos_t) = theta.sin_cos();
        let v_rel = Vec3::new(0.0, speed * cos_t, -speed * sin_t);
        let rate = Vec3::new(amp * omega * c, 0.0, 0.0);
        let loads = section_loads(
            config,
            airfoil,
            &geom,
            v_rel,
            rate,
            &mut state,
            if j == 0 { 0.0 } else { dt },
        );
        if j + n <= total {
            continue;
        }
        let f = loads.force_per_length_n_m;
        let lift_dir = Vec3::new(0.0, sin_t, cos_t);
        let wind_dir = Vec3::new(0.0, -cos_t, sin_t);
        let cl = f.dot(&lift_dir) / q_c;
        let st = airfoil.coefficients(theta, motion.mach);
        for (h, value) in harmonic.iter_mut().zip([cl, st.cl]) {
            h.0 += value * c;
            h.1 -= value * s;
        }
        rows.alpha_deg.push(theta.to_degrees());
        rows.cl.push(cl);
        rows.cd.push(f.dot(&wind_dir) / q_c);
        rows.cm
            .push(loads.moment_per_length_nm_m.x / (q_c * chord_m));
        rows.cn.push(f.z / q_c);
        rows.cn_static.push(st.cl * cos_t + st.cd * sin_t);
    }

    let attached = mean.abs() + amp < airfoil.linear_limit_rad(motion.mach) && amp > 0.0;
    let (cl1_amp_ratio, cl1_phase_deg) = if attached {
        let [(re, im), (re_qs, im_qs)] = harmonic;
        let phase = (im.atan2(re) - im_qs.atan2(re_qs)).to_degrees();
        (
            Some(re.hypot(im) / re_qs.hypot(im_qs)),
            Some(phase - 360.0 * ((phase + 180.0) / 360.0).floor()),
        )
    } else {
        (None, None)
    };
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    AirfoilReport {
        airfoil: airfoil.name(),
        model: config.kind.name().into(),
        mach: motion.mach,
        reduced_frequency: motion.reduced_frequency,
        alpha_mean_deg: motion.alpha_mean_deg,
        alpha_amp_deg: motion.alpha_amp_deg,
        speed_m_s: speed,
        cycles: motion.cycles,
        steps_per_cycle: motion.steps_per_cycle,
        cl_max: max(&rows.cl),
        cl_min: min(&rows.cl),
        cd_max: max(&rows.cd),
        cm_min: min(&rows.cm),
        cn_max: max(&rows.cn),
        cn_static_max: max(&rows.cn_static),
        cl1_amp_ratio,
        cl1_phase_deg,
        alpha_deg: rows.alpha_deg,
        cl: rows.cl,
        cd: rows.cd,
        cm: rows.cm,
        cn: rows.cn,
    }
}

/// The lift after a step in α to `alpha_rad` at constant `speed_m_s`, over the attached slope
/// times α, every `ds` semichords up to `s_end`: pairs (s, C_l/(aα)). Without the
/// non-circulatory loads in `config` this is Wagner's φ(s) of the indicial model (Eq. 5.17).
pub fn indicial_step(
    airfoil: &Airfoil,
    config: &AeroConfig,
    chord_m: f64,
    speed_m_s: f64,
    alpha_rad: f64,
    ds: f64,
    s_end: f64,
) -> Vec<(f64, f64)> {
    let speed_of_sound = 340.0;
    let geom = SectionGeometry::quarter_chord_reference(chord_m, 1.225, speed_of_sound);
    let dt = ds * chord_m / (2.0 * speed_m_s);
    let mut state = AeroState::default();
    section_loads(
        config,
        airfoil,
        &geom,
        Vec3::new(0.0, speed_m_s, 0.0),
        Vec3::zeros(),
        &mut state,
        0.0,
    );
    let (sin_a, cos_a) = alpha_rad.sin_cos();
    let v_rel = Vec3::new(0.0, speed_m_s * cos_a, -speed_m_s * sin_a);
    let quasi_steady = airfoil.attached_slope_per_rad(speed_m_s / speed_of_sound) * alpha_rad;
    let steps = (s_end / ds).round() as usize;
    (1..=steps)
        .map(|j| {
            let loads = section_loads(config, airfoil, &geom, v_rel, Vec3::zeros(), &mut state, dt);
            (j as f64 * ds, loads.cl / quasi_steady)
        })
        .collect()
}

#[derive(Default)]
struct Rows {
    alpha_deg: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
    cm: Vec<f64>,
    cn: Vec<f64>,
    cn_static: Vec<f64>,
}

impl fmt::Display for AirfoilReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} with the {} model: M = {}, k = {}, α = {}° ± {}° (last of {} cycles, {} steps each)",
            self.airfoil,
            self.model,
            self.mach,
            self.reduced_frequency,
            self.alpha_mean_deg,
            self.alpha_amp_deg,
            self.cycles,
            self.steps_per_cycle
        )?;
        writeln!(
            f,
            "  C_l {:.3} .. {:.3}   C_d max {:.4}   C_m min {:.4}   C_n max {:.3} (static {:.3})",
            self.cl_min, self.cl_max, self.cd_max, self.cm_min, self.cn_max, self.cn_static_max
        )?;
        match (self.cl1_amp_ratio, self.cl1_phase_deg) {
            (Some(ratio), Some(phase)) => write!(
                f,
                "  first harmonic of C_l / quasi-steady: amplitude ratio {ratio:.4}, phase {phase:+.2}°"
            ),
            _ => write!(f, "  cycle leaves the attached range: no harmonic comparison"),
        }
    }
}
