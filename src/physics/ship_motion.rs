//! Prescribed 6-DOF ship motion (Ch. 8, Eqs. 8.1–8.4; Ch. 9 §9.3.2): at time t the ship's
//! position (surge, sway, heave), attitude (roll, pitch, yaw), their rates and accelerations, as a
//! [`ShipState`].
//!
//! Sources:
//! * `none` / `constant`: a fixed pose (e.g. the fixed deck roll of the Ch. 9 turbulence study).
//! * `harmonic`: per-DOF sums of sines D(t) = Σ Aᵢ sin(2πfᵢt + φᵢ) with analytic rates
//!   (Eqs. 8.1–8.3) — Ch. 8 sub-phase I's 5° roll at 0.25–0.95 Hz, or a measured spectrum.
//! * `record`: a CSV time history `t, surge, sway, heave, roll, pitch, yaw` (SI: s, m, rad), with
//!   or without the six rates. It is interpolated by cubic Hermite pieces; when the rates are
//!   absent they are the slopes of the natural cubic spline through the samples, so position,
//!   rate and acceleration come from one C² interpolant.
//! * `synthetic`: the substitute for the thesis's measured frigate records: a
//!   Bretschneider or JONSWAP sea of significant height Hs met at a heading and ship speed,
//!   passed through simple second-order response operators, giving the same (A, f, φ) triplets as
//!   Eq. 8.1. Names follow the thesis's files: `4_030_10` = Hs 4 m, 30° heading, 10 kn
//!   (Table 9.10).
//!
//! Records and synthetic seas are full-scale; `scaling = "froude" | "mach"` with `scale` = n
//! (model/full length) maps them to the model (Froude: Table 6.1): time ×√n (Froude) or ×n
//! (Mach), lengths ×n, angles unchanged, and rates and accelerations follow.
//!
//! Frames: the DOFs are perturbations of the ship reference origin about the steadily moving
//! ocean frame I (the mean course and speed are not in surge; ship speed enters the airwake).
//! Orientation is Eq. 8.4, C^{SI} = C(φ3, e3)·C(φ2, e2)·C(φ1, e1) with φ1 roll, φ2 pitch, φ3 yaw.

use super::linalg::{Mat3, Vec3};
use super::turbulence::SplitMix64;
use serde::Deserialize;
use std::f64::consts::PI;

/// Standard gravity, m/s².
pub const G_M_S2: f64 = 9.80665;
/// One knot, m/s.
pub const KNOT_M_S: f64 = 1852.0 / 3600.0;

/// The ship's prescribed motion at one instant (DOF order surge, sway, heave / roll, pitch, yaw).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShipState {
    /// Surge, sway, heave of the ship origin in I, m.
    pub position_m: Vec3,
    pub velocity_m_s: Vec3,
    pub acceleration_m_s2: Vec3,
    /// Roll φ1, pitch φ2, yaw φ3, rad (the Eq. 8.4 sequence).
    pub attitude_rad: Vec3,
    pub attitude_rate_rad_s: Vec3,
    pub attitude_acc_rad_s2: Vec3,
}

/// Passive (frame-to-frame) elementary rotation C(φ, e_axis).
fn elementary(axis: usize, phi: f64) -> Mat3 {
    let (s, c) = phi.sin_cos();
    match axis {
        0 => Mat3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c),
        1 => Mat3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c),
        _ => Mat3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

impl ShipState {
    /// C^{SI}: components in I → components in the ship frame S (Eq. 8.4).
    pub fn rotation_si(&self) -> Mat3 {
        let a = self.attitude_rad;
        elementary(2, a[2]) * elementary(1, a[1]) * elementary(0, a[0])
    }

    /// The ship's angular velocity in S:
    /// ω_S = C3C2·e1 φ̇1 + C3·e2 φ̇2 + e3 φ̇3.
    pub fn angular_velocity_s(&self) -> Vec3 {
        let (a, r) = (self.attitude_rad, self.attitude_rate_rad_s);
        let c3 = elementary(2, a[2]);
        let c32 = c3 * elementary(1, a[1]);
        c32 * Vec3::x() * r[0] + c3 * Vec3::y() * r[1] + Vec3::z() * r[2]
    }

    /// dω_S/dt, the time derivative of [`ShipState::angular_velocity_s`] (dC(φ)/dt = −φ̇ ẽ C(φ)).
    pub fn angular_acceleration_s(&self) -> Vec3 {
        let (a, r, q) = (
            self.attitude_rad,
            self.attitude_rate_rad_s,
            self.attitude_acc_rad_s2,
        );
        let c3 = elementary(2, a[2]);
        let c2 = elementary(1, a[1]);
        let roll_axis = c3 * c2 * Vec3::x();
        let pitch_axis = c3 * Vec3::y();
        roll_axis * q[0] + pitch_axis * q[1] + Vec3::z() * q[2]
            - Vec3::z().cross(&(roll_axis * r[0] + pitch_axis * r[1])) * r[2]
            - c3 * Vec3::y().cross(&(c2 * Vec3::x())) * (r[0] * r[1])
    }

    /// Gravity per unit mass in S, g_S = C^{SI}(0, 0, −g).
    pub fn gravity_s(&self, g_m_s2: f64) -> Vec3 {
        self.rotation_si() * Vec3::new(0.0, 0.0, -g_m_s2)
    }

    fn from_channels(ch: &[[f64; 3]; 6]) -> Self {
        let v = |j: usize, k: usize| Vec3::new(ch[k][j], ch[k + 1][j], ch[k + 2][j]);
        ShipState {
            position_m: v(0, 0),
            velocity_m_s: v(1, 0),
            acceleration_m_s2: v(2, 0),
            attitude_rad: v(0, 3),
            attitude_rate_rad_s: v(1, 3),
            attitude_acc_rad_s2: v(2, 3),
        }
    }
}

/// DOF names in channel order, as in record headers.
pub const DOF_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

/// One term Aᵢ sin(ωᵢt + φᵢ) of Eq. 8.1 (A in m or rad, ω in rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    pub amplitude: f64,
    pub omega_rad_s: f64,
    pub phase_rad: f64,
}

/// Eqs. 8.1–8.3 for one DOF: (D, Ḋ, D̈).
fn harmonic_sum(terms: &[Harmonic], t_s: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for h in terms {
        let (s, c) = (h.omega_rad_s * t_s + h.phase_rad).sin_cos();
        out[0] += h.amplitude * s;
        out[1] += h.omega_rad_s * h.amplitude * c;
        out[2] -= h.omega_rad_s * h.omega_rad_s * h.amplitude * s;
    }
    out
}

/// Model-scale mapping of full-scale motion: time ×`time`, lengths ×`length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaling {
    pub time: f64,
    pub length: f64,
}

impl Scaling {
    pub const NONE: Scaling = Scaling {
        time: 1.0,
        length: 1.0,
    };
    /// Froude: time √n, length n (velocity √n, linear acceleration 1, angular rate 1/√n).
    pub fn froude(n: f64) -> Self {
        Scaling {
            time: n.sqrt(),
            length: n,
        }
    }
    /// Mach: time n, length n (velocity 1, linear acceleration 1/n, angular rate 1/n). Gravity
    /// is not scaled in a Mach-scaled simulation — a known inconsistency of the thesis's Ch. 9.
    pub fn mach(n: f64) -> Self {
        Scaling { time: n, length: n }
    }
    /// Scale factor for a channel's k-th time derivative (k = 0, 1, 2).
    fn factor(&self, dof: usize, k: i32) -> f64 {
        let l = if dof < 3 { self.length } else { 1.0 };
        l / self.time.powi(k)
    }
}

/// A sampled record, interpolated by cubic Hermite pieces through (tᵢ, xᵢ, ẋᵢ).
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    time_s: Vec<f64>,
    /// Per channel: values and slopes at the samples.
    value: [Vec<f64>; 6],
    slope: [Vec<f64>; 6],
}

impl Record {
    /// From samples; `rates` absent → natural-spline slopes. Times must increase (checked by
    /// the reader).
    pub fn new(time_s: Vec<f64>, value: [Vec<f64>; 6], rates: Option<[Vec<f64>; 6]>) -> Self {
        let slope = rates
            .unwrap_or_else(|| std::array::from_fn(|k| natural_spline_slopes(&time_s, &value[k])));
        Record {
            time_s,
            value,
            slope,
        }
    }

    /// First and last sample time, s.
    pub fn span_s(&self) -> (f64, f64) {
        (self.time_s[0], self.time_s[self.time_s.len() - 1])
    }

    fn scaled(mut self, sc: Scaling) -> Self {
        for t in &mut self.time_s {
            *t *= sc.time;
        }
        for k in 0..6 {
            let (f0, f1) = (sc.factor(k, 0), sc.factor(k, 1));
            self.value[k].iter_mut().for_each(|x| *x *= f0);
            self.slope[k].iter_mut().for_each(|x| *x *= f1);
        }
        self
    }

    /// Channels at `t_s`; outside the record the end pose is held (zero rates). Its first and
    /// last samples belong to it, rates included, so that a run starting at the record's start
    /// starts with the ship's recorded velocity (its equilibrium moves with the ship).
    fn at(&self, t_s: f64) -> [[f64; 3]; 6] {
        let n = self.time_s.len();
        let (t0, t1) = self.span_s();
        if n == 1 || t_s < t0 || t_s > t1 {
            let i = if n == 1 || t_s < t0 { 0 } else { n - 1 };
            return std::array::from_fn(|k| [self.value[k][i], 0.0, 0.0]);
        }
        let i = (self.time_s.partition_point(|&ti| ti <= t_s) - 1).min(n - 2);
        let h = self.time_s[i + 1] - self.time_s[i];
        let u = (t_s - self.time_s[i]) / h;
        let (u2, u3) = (u * u, u * u * u);
        std::array::from_fn(|k| {
            let (y0, y1) = (self.value[k][i], self.value[k][i + 1]);
            let (m0, m1) = (self.slope[k][i] * h, self.slope[k][i + 1] * h);
            [
                (2.0 * u3 - 3.0 * u2 + 1.0) * y0
                    + (u3 - 2.0 * u2 + u) * m0
                    + (-2.0 * u3 + 3.0 * u2) * y1
                    + (u3 - u2) * m1,
                ((6.0 * u2 - 6.0 * u) * (y0 - y1)
                    + (3.0 * u2 - 4.0 * u + 1.0) * m0
                    + (3.0 * u2 - 2.0 * u) * m1)
                    / h,
                ((12.0 * u - 6.0) * (y0 - y1) + (6.0 * u - 4.0) * m0 + (6.0 * u - 2.0) * m1)
                    / (h * h),
            ]
        })
    }
}

/// Slopes at the knots of the natural cubic spline through (t, y) (Thomas algorithm on the
/// second-derivative system; M₀ = Mₙ = 0).
fn natural_spline_slopes(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut m = vec![0.0; n];
    if n > 2 {
        // Rows i = 1..n−2: h_{i−1} M_{i−1} + 2(h_{i−1}+h_i) M_i + h_i M_{i+1} = 6(d_i − d_{i−1}).
        let mut diag = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        for i in 1..n - 1 {
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            rhs[i] = 6.0 * (d[i] - d[i - 1]);
            if i > 1 {
                let w = h[i - 1] / diag[i - 1];
                diag[i] -= w * h[i - 1];
                rhs[i] -= w * rhs[i - 1];
            }
        }
        for i in (1..n - 1).rev() {
            let upper = if i + 1 < n - 1 { h[i] * m[i + 1] } else { 0.0 };
            m[i] = (rhs[i] - upper) / diag[i];
        }
    }
    let mut s: Vec<f64> = (0..n - 1)
        .map(|i| d[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0)
        .collect();
    s.push(d[n - 2] + h[n - 2] * (m[n - 2] + 2.0 * m[n - 1]) / 6.0);
    s
}

// ------------------------------------------------------------------------------------------
// Synthetic seas (docs/environment.md)

/// Wave spectrum shape.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaveSpectrum {
    /// Bretschneider / ITTC two-parameter: S(ω) = (5/16) Hs² ωp⁴ ω⁻⁵ exp[−1.25 (ωp/ω)⁴].
    #[default]
    Bretschneider,
    /// JONSWAP: Bretschneider × γ^exp[−(ω−ωp)²/(2σ²ωp²)], σ = 0.07/0.09, renormalized to Hs.
    Jonswap,
}

/// What a heading of 0° means. [U] The thesis does not say; its 0° files are dominated by heave
/// and pitch with "high forward heave velocity and acceleration", which head seas give.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeadingZero {
    #[default]
    HeadSeas,
    FollowingSeas,
}

/// A sea state met by the ship, the thesis's `<Hs>_<heading>_<speed>` triplet plus the choices
/// the thesis does not give.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaState {
    pub significant_height_m: f64,
    /// Ship heading relative to the principal wave direction, deg.
    pub heading_deg: f64,
    pub ship_speed_kn: f64,
    /// Spectral peak period, s. Default: fully developed Pierson–Moskowitz,
    /// ωp = 0.4 √(g/Hs) (≈ 10 s for Hs = 4 m).
    pub peak_period_s: f64,
    pub spectrum: WaveSpectrum,
    pub jonswap_gamma: f64,
    pub heading_zero: HeadingZero,
    pub components: usize,
    pub seed: u64,
}

/// Default seed of the synthetic seas (the committed `sweeps/sea/` records use it).
pub const DEFAULT_SEA_SEED: u64 = 2011;
/// Default number of wave components.
pub const DEFAULT_SEA_COMPONENTS: usize = 200;

/// Pierson–Moskowitz peak period for a fully developed sea of height `hs_m`, s.
pub fn pierson_moskowitz_peak_period(hs_m: f64) -> f64 {
    2.0 * PI / (0.4 * (G_M_S2 / hs_m).sqrt())
}

/// Placeholder second-order response of one DOF to a wave component of amplitude a at wave
/// frequency ω and encounter frequency ω_e (all magnitudes are stand-ins).
struct Response {
    /// Excitation per unit wave amplitude: `gain`·(k if `slope`)·|trig(μ)|.
    gain: f64,
    slope: bool,
    heading_weight: fn(f64) -> f64,
    /// Phase of the excitation relative to the wave elevation, rad.
    phase_rad: f64,
    natural_period_s: f64,
    damping_ratio: f64,
}

const RESPONSES: [Response; 6] = [
    // surge: horizontal orbital motion, quasi-static, weighted by |cos μ|
    Response {
        gain: 0.2,
        slope: false,
        heading_weight: weight_cos,
        phase_rad: PI / 2.0,
        natural_period_s: 8.0,
        damping_ratio: 1.0,
    },
    // sway: |sin μ|
    Response {
        gain: 0.3,
        slope: false,
        heading_weight: weight_sin,
        phase_rad: PI / 2.0,
        natural_period_s: 8.0,
        damping_ratio: 1.0,
    },
    // heave: follows the surface below its natural frequency (T ≈ 5.5 s, ζ ≈ 0.4)
    Response {
        gain: 1.0,
        slope: false,
        heading_weight: weight_one,
        phase_rad: 0.0,
        natural_period_s: 5.5,
        damping_ratio: 0.4,
    },
    // roll: lightly damped (T ≈ 10 s, ζ ≈ 0.1), wave slope × |sin μ|
    Response {
        gain: 1.0,
        slope: true,
        heading_weight: weight_sin,
        phase_rad: PI / 2.0,
        natural_period_s: 10.0,
        damping_ratio: 0.1,
    },
    // pitch: T ≈ 5.5 s, ζ ≈ 0.3, wave slope × |cos μ|
    Response {
        gain: 0.7,
        slope: true,
        heading_weight: weight_cos,
        phase_rad: PI / 2.0,
        natural_period_s: 5.5,
        damping_ratio: 0.3,
    },
    // yaw: small, wave slope × |sin 2μ|
    Response {
        gain: 0.1,
        slope: true,
        heading_weight: weight_sin2,
        phase_rad: PI / 2.0,
        natural_period_s: 8.0,
        damping_ratio: 1.0,
    },
];

/// Length and beam of the placeholder frigate, m: waves shorter than the hull they cross excite
/// it less, by 1/(1 + (k L_μ/2π)²) with L_μ = L|cos μ| + B|sin μ| (halved at λ = L_μ). [U]
const SHIP_LENGTH_M: f64 = 130.0;
const SHIP_BEAM_M: f64 = 15.0;

fn hull_filter(k: f64, mu: f64) -> f64 {
    let l = SHIP_LENGTH_M * mu.cos().abs() + SHIP_BEAM_M * mu.sin().abs();
    1.0 / (1.0 + (k * l / (2.0 * PI)).powi(2))
}

fn weight_one(_: f64) -> f64 {
    1.0
}
fn weight_cos(mu: f64) -> f64 {
    mu.cos().abs()
}
fn weight_sin(mu: f64) -> f64 {
    mu.sin().abs()
}
fn weight_sin2(mu: f64) -> f64 {
    (2.0 * mu).sin().abs()
}

/// A generated sea: the wave components at the ship (encounter frequencies) and the six DOFs'
/// Eq. 8.1 harmonics, full scale.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticSea {
    pub state: SeaState,
    /// Wave elevation at the ship origin as Σ aᵢ sin(ω_e,i t + θᵢ).
    pub elevation: Vec<Harmonic>,
    pub dofs: [Vec<Harmonic>; 6],
}

impl SeaState {
    /// The thesis's defaults for a `<Hs>_<heading>_<speed>` triplet.
    pub fn new(significant_height_m: f64, heading_deg: f64, ship_speed_kn: f64) -> Self {
        SeaState {
            significant_height_m,
            heading_deg,
            ship_speed_kn,
            peak_period_s: pierson_moskowitz_peak_period(significant_height_m),
            spectrum: WaveSpectrum::default(),
            jonswap_gamma: 3.3,
            heading_zero: HeadingZero::default(),
            components: DEFAULT_SEA_COMPONENTS,
            seed: DEFAULT_SEA_SEED,
        }
    }

    /// Parses a thesis record name `<Hs m>_<heading deg, 3 digits>_<speed kn>` (`4_030_10`).
    pub fn from_name(name: &str) -> Option<Self> {
        let parts: Vec<&str> = name.split('_').collect();
        let [hs, heading, speed] = parts.as_slice() else {
            return None;
        };
        let (hs, heading, speed) = (
            hs.parse::<f64>().ok()?,
            heading.parse::<f64>().ok()?,
            speed.parse::<f64>().ok()?,
        );
        (hs > 0.0 && speed >= 0.0).then(|| Self::new(hs, heading, speed))
    }

    /// The thesis's record name of this sea, e.g. `4_030_10`.
    pub fn name(&self) -> String {
        let heading = if self.heading_deg.fract() == 0.0 {
            format!("{:03}", self.heading_deg as i64)
        } else {
            format!("{}", self.heading_deg)
        };
        format!(
            "{}_{heading}_{}",
            fmt_short(self.significant_height_m),
            fmt_short(self.ship_speed_kn)
        )
    }

    /// One-sided wave spectrum S(ω), m²·s/rad (before renormalization).
    pub fn spectral_density(&self, omega: f64) -> f64 {
        let hs = self.significant_height_m;
        let wp = 2.0 * PI / self.peak_period_s;
        let r4 = (wp / omega).powi(4);
        let base = 5.0 / 16.0 * hs * hs * wp.powi(4) / omega.powi(5) * (-1.25 * r4).exp();
        match self.spectrum {
            WaveSpectrum::Bretschneider => base,
            WaveSpectrum::Jonswap => {
                let sigma = if omega <= wp { 0.07 } else { 0.09 };
                let e = -((omega - wp).powi(2)) / (2.0 * sigma * sigma * wp * wp);
                base * self.jonswap_gamma.powf(e.exp())
            }
        }
    }

    /// Generates the sea: `components` jittered frequencies over [0.5 ωp, 4 ωp] (beyond it
    /// < 1 % of the energy), amplitudes aᵢ = √(2 S(ωᵢ) Δω) renormalized so that the elevation
    /// variance is exactly Hs²/16, uniform random phases from the seed, encounter frequencies
    /// ω_e = ω + (ω²U/g) cos μ (μ = 0 head seas), and placeholder DOF responses with a hull length
    /// filter.
    pub fn generate(&self) -> SyntheticSea {
        let mut rng = SplitMix64::new(self.seed);
        let wp = 2.0 * PI / self.peak_period_s;
        let (lo, hi) = (0.5 * wp, 4.0 * wp);
        let n = self.components.max(1);
        let dw = (hi - lo) / n as f64;
        let mut waves: Vec<(f64, f64, f64)> = (0..n)
            .map(|i| {
                let w = lo + (i as f64 + rng.next_f64()) * dw;
                let a = (2.0 * self.spectral_density(w) * dw).sqrt();
                (w, a, 2.0 * PI * rng.next_f64())
            })
            .collect();
        let variance: f64 = waves.iter().map(|(_, a, _)| 0.5 * a * a).sum();
        let target = self.significant_height_m.powi(2) / 16.0;
        let norm = (target / variance).sqrt();
        waves.iter_mut().for_each(|(_, a, _)| *a *= norm);

        let mu = match self.heading_zero {
            HeadingZero::HeadSeas => self.heading_deg.to_radians(),
            HeadingZero::FollowingSeas => PI - self.heading_deg.to_radians(),
        };
        let u = self.ship_speed_kn * KNOT_M_S;
        let mut elevation = Vec::with_capacity(n);
        let mut dofs: [Vec<Harmonic>; 6] = Default::default();
        for &(w, a, theta) in &waves {
            let we = w + w * w * u / G_M_S2 * mu.cos();
            // A negative encounter frequency is the same wave run backwards in time.
            let (we, sign) = (we.abs(), we.signum());
            let phase = sign * (theta + PI / 2.0);
            elevation.push(Harmonic {
                amplitude: a,
                omega_rad_s: we,
                phase_rad: phase,
            });
            let k = w * w / G_M_S2;
            let hull = hull_filter(k, mu);
            for (dof, resp) in RESPONSES.iter().enumerate() {
                let exc = resp.gain
                    * if resp.slope { k } else { 1.0 }
                    * (resp.heading_weight)(mu)
                    * hull
                    * a;
                let r = we * resp.natural_period_s / (2.0 * PI);
                let (re, im) = (1.0 - r * r, 2.0 * resp.damping_ratio * r);
                let gain = 1.0 / (re * re + im * im).sqrt();
                let lag = im.atan2(re);
                if exc > 0.0 {
                    dofs[dof].push(Harmonic {
                        amplitude: exc * gain,
                        omega_rad_s: we,
                        phase_rad: phase + sign * (resp.phase_rad - lag),
                    });
                }
            }
        }
        SyntheticSea {
            state: self.clone(),
            elevation,
            dofs,
        }
    }
}

fn fmt_short(x: f64) -> String {
    if x.fract() == 0.0 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}

impl SyntheticSea {
    /// Wave elevation at the ship origin, m (full scale).
    pub fn wave_elevation_m(&self, t_s: f64) -> f64 {
        harmonic_sum(&self.elevation, t_s)[0]
    }

    /// The sea as a record CSV (full scale, SI, with rates) sampled every `dt_s` over
    /// [0, `duration_s`], numbers written to 8 significant digits.
    pub fn record_csv(&self, duration_s: f64, dt_s: f64) -> String {
        use std::fmt::Write;
        let s = &self.state;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# bladesail synthetic ship motion {}: Hs = {} m, heading = {} deg ({:?} at 0 deg), \
             ship speed = {} kn\n# {:?} spectrum, Tp = {:.4} s, {} components, seed {}; full \
             scale, SI (m, rad), Eq. 8.4 angle sequence",
            s.name(),
            s.significant_height_m,
            s.heading_deg,
            s.heading_zero,
            s.ship_speed_kn,
            s.spectrum,
            s.peak_period_s,
            s.components,
            s.seed
        );
        out.push_str("t_s,surge_m,sway_m,heave_m,roll_rad,pitch_rad,yaw_rad,");
        out.push_str("surge_rate_m_s,sway_rate_m_s,heave_rate_m_s,roll_rate_rad_s,pitch_rate_rad_s,yaw_rate_rad_s\n");
        let steps = (duration_s / dt_s).round() as usize;
        for i in 0..=steps {
            let t = i as f64 * dt_s;
            let ch: [[f64; 3]; 6] = std::array::from_fn(|k| harmonic_sum(&self.dofs[k], t));
            let _ = write!(out, "{t:.3}");
            for c in &ch {
                let _ = write!(out, ",{:.7e}", c[0]);
            }
            for c in &ch {
                let _ = write!(out, ",{:.7e}", c[1]);
            }
            out.push('\n');
        }
        out
    }
}

/// The thesis's ship-motion files (Table 9.10 and App. G's 4_045_25): name and full-scale
/// record text, 240 s sampled at 0.2 s, default sea choices. `sweeps/sea/<name>.csv` holds them.
#[cfg(feature = "internals")]
pub fn thesis_sea_records() -> Vec<(String, String)> {
    ["4_000_10", "4_030_10", "4_060_10", "4_090_10", "4_045_25"]
        .iter()
        .map(|name| {
            let sea = SeaState::from_name(name)
                .expect("valid thesis name")
                .generate();
            (name.to_string(), sea.record_csv(240.0, 0.2))
        })
        .collect()
}

// ------------------------------------------------------------------------------------------
// Runtime motion

#[derive(Debug, Clone, PartialEq)]
enum Source {
    Still([[f64; 3]; 6]),
    Harmonic([Vec<Harmonic>; 6]),
    Record(Record),
}

/// A validated prescribed ship motion.
#[derive(Debug, Clone, PartialEq)]
pub struct ShipMotion {
    source: Source,
    /// Simulation time 0 maps to this time of the source (the start of the selected window).
    time_offset_s: f64,
}

impl ShipMotion {
    /// The ship at rest, level.
    pub fn still() -> Self {
        Self::fixed(ShipState::default())
    }

    /// A fixed pose (rates and accelerations are ignored).
    pub fn fixed(pose: ShipState) -> Self {
        let mut ch = [[0.0; 3]; 6];
        for k in 0..3 {
            ch[k][0] = pose.position_m[k];
            ch[3 + k][0] = pose.attitude_rad[k];
        }
        ShipMotion {
            source: Source::Still(ch),
            time_offset_s: 0.0,
        }
    }

    /// Per-DOF sums of sines (Eq. 8.1), already at model scale.
    pub fn harmonic(dofs: [Vec<Harmonic>; 6]) -> Self {
        ShipMotion {
            source: Source::Harmonic(dofs),
            time_offset_s: 0.0,
        }
    }

    /// A synthetic sea mapped to the model by `scaling`.
    pub fn synthetic(sea: &SyntheticSea, scaling: Scaling) -> Self {
        let dofs = std::array::from_fn(|k| {
            sea.dofs[k]
                .iter()
                .map(|h| Harmonic {
                    amplitude: h.amplitude * scaling.factor(k, 0),
                    omega_rad_s: h.omega_rad_s / scaling.time,
                    phase_rad: h.phase_rad,
                })
                .collect()
        });
        Self::harmonic(dofs)
    }

    /// A full-scale record mapped to the model by `scaling`.
    pub fn record(record: Record, scaling: Scaling) -> Self {
        ShipMotion {
            source: Source::Record(record.scaled(scaling)),
            time_offset_s: 0.0,
        }
    }

    /// The same motion started `offset_s` later in the source.
    pub fn starting_at(mut self, offset_s: f64) -> Self {
        self.time_offset_s = offset_s;
        self
    }

    /// The ship's state at simulation time `t_s`.
    pub fn at(&self, t_s: f64) -> ShipState {
        let t = t_s + self.time_offset_s;
        let ch = match &self.source {
            Source::Still(ch) => *ch,
            Source::Harmonic(dofs) => std::array::from_fn(|k| harmonic_sum(&dofs[k], t)),
            Source::Record(r) => r.at(t),
        };
        ShipState::from_channels(&ch)
    }

    /// The source time span covered by a record (None for analytic sources).
    pub fn record_span_s(&self) -> Option<(f64, f64)> {
        match &self.source {
            Source::Record(r) => Some(r.span_s()),
            _ => None,
        }
    }
}

/// The first window start in [`from_s`, `until_s`] (source time, stepping `step_s`) for which
/// |roll| ≤ `max_roll_rad` and |heave acceleration| ≤ `max_heave_acc_m_s2` at every sample
/// (spaced `step_s`) over `window_s` — the HSDI-style quiescent period of §9.3.2. The thesis
/// gives no threshold values. [U]
pub fn quiescent_start(
    motion: &ShipMotion,
    from_s: f64,
    until_s: f64,
    window_s: f64,
    step_s: f64,
    max_roll_rad: f64,
    max_heave_acc_m_s2: f64,
) -> Option<f64> {
    let base = motion.clone().starting_at(0.0);
    let n = ((until_s + window_s - from_s) / step_s).floor() as usize + 1;
    let ok: Vec<bool> = (0..n)
        .map(|i| {
            let s = base.at(from_s + i as f64 * step_s);
            s.attitude_rad[0].abs() <= max_roll_rad
                && s.acceleration_m_s2[2].abs() <= max_heave_acc_m_s2
        })
        .collect();
    let w = (window_s / step_s).ceil() as usize;
    let mut run = 0usize;
    for (i, &good) in ok.iter().enumerate() {
        run = if good { run + 1 } else { 0 };
        if run > w {
            let start = from_s + (i - w) as f64 * step_s;
            return (start <= until_s).then_some(start);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angular_acceleration_is_the_derivative_of_angular_velocity() {
        let motion = ShipMotion::harmonic([
            vec![],
            vec![],
            vec![],
            vec![Harmonic {
                amplitude: 0.3,
                omega_rad_s: 1.1,
                phase_rad: 0.2,
            }],
            vec![Harmonic {
                amplitude: 0.2,
                omega_rad_s: 0.7,
                phase_rad: 1.0,
            }],
            vec![Harmonic {
                amplitude: 0.4,
                omega_rad_s: 0.5,
                phase_rad: -0.3,
            }],
        ]);
        let (t, h) = (1.3, 1e-5);
        let fd = (motion.at(t + h).angular_velocity_s() - motion.at(t - h).angular_velocity_s())
            / (2.0 * h);
        let an = motion.at(t).angular_acceleration_s();
        assert!((fd - an).norm() < 1e-8, "{fd} vs {an}");
        // ω_S equals the axial vector of −Ċ^{SI} C^{SIᵀ}.
        let c = motion.at(t).rotation_si();
        let cdot = (motion.at(t + h).rotation_si() - motion.at(t - h).rotation_si()) / (2.0 * h);
        let w = -cdot * c.transpose();
        let axial = Vec3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        let om = motion.at(t).angular_velocity_s();
        assert!((axial - om).norm() < 1e-8, "{axial} vs {om}");
    }

    #[test]
    fn natural_spline_reproduces_a_cubic_interior_slope_closely() {
        let t: Vec<f64> = (0..41).map(|i| i as f64 * 0.25).collect();
        let y: Vec<f64> = t.iter().map(|x| (0.7 * x).sin()).collect();
        let s = natural_spline_slopes(&t, &y);
        for i in 5..36 {
            assert!((s[i] - 0.7 * (0.7 * t[i]).cos()).abs() < 1e-3);
        }
    }
}
