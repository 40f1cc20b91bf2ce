//! Perfectly correlated von Kármán turbulence with a frozen-turbulence delay
//! (§9.3.2, Eq. 9.17: V(x, y, z, t) = V̄(x, y, z) + v(t)).
//!
//! One time history per component (u along the mean wind, v across it horizontally, w up) is
//! synthesized once per case as a Fourier series with the von Kármán spectra
//!
//! * S_u(f) = 4σ_u² (L/Ū) / [1 + 70.8 (fL/Ū)²]^{5/6}
//! * S_{v,w}(f) = 4σ² (L/Ū) [1 + 755.2 (fL/Ū)²] / [1 + 283.2 (fL/Ū)²]^{11/6}
//!
//! with amplitudes √(2 S(f_k) Δf) on the bins f_k = k/(NΔt) and uniform random phases, by one
//! inverse FFT, then sampled by linear interpolation (periodic beyond the record). "Perfectly
//! correlated" means every point sees the same history, delayed by its along-wind distance over
//! the mean convection speed (Taylor's frozen turbulence): v(P, t) = v(t − ξ_P/Ū). The thesis
//! scales the history to the local RMS; the substitute uses one RMS, σ = intensity × V∞, and by
//! default rescales the band-limited series to exactly that σ (`normalize_variance`).
//!
//! The random phases come from [`SplitMix64`], a 64-bit integer generator, so the same seed
//! gives the same series on every machine.

use rustfft::{num_complex::Complex64, FftPlanner};
use std::f64::consts::PI;

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, fast, portable 64-bit generator.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Which von Kármán spectrum a component follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// Along the mean wind.
    Longitudinal,
    /// Across it (lateral or vertical).
    Transverse,
}

/// One-sided von Kármán spectrum S(f), (m/s)²/Hz, for RMS `sigma`, length scale `l_m` and mean
/// speed `u_m_s`.
pub fn von_karman(component: Component, f_hz: f64, sigma: f64, l_m: f64, u_m_s: f64) -> f64 {
    let tl = l_m / u_m_s;
    let x2 = (f_hz * tl).powi(2);
    match component {
        Component::Longitudinal => 4.0 * sigma * sigma * tl / (1.0 + 70.8 * x2).powf(5.0 / 6.0),
        Component::Transverse => {
            4.0 * sigma * sigma * tl * (1.0 + 755.2 * x2) / (1.0 + 283.2 * x2).powf(11.0 / 6.0)
        }
    }
}

/// A generated turbulence history (u, v, w in m/s), sampled uniformly and periodic.
#[derive(Debug, Clone, PartialEq)]
pub struct Turbulence {
    time_step_s: f64,
    samples: Vec<[f64; 3]>,
    /// 1/Ū for the frozen-turbulence delay, s/m (0 when there is no mean wind).
    inv_mean_speed: f64,
}

/// Parameters of one generated history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbulenceParams {
    /// RMS of u, v, w, m/s.
    pub sigma_m_s: [f64; 3],
    pub length_scale_m: f64,
    /// Mean convection speed Ū, m/s.
    pub mean_speed_m_s: f64,
    pub time_step_s: f64,
    pub samples: usize,
    pub seed: u64,
    /// Rescale each band-limited component to exactly its σ.
    pub normalize_variance: bool,
}

impl Turbulence {
    /// Synthesizes u, v, w (in this order, phases drawn in bin order from one generator).
    pub fn generate(p: &TurbulenceParams) -> Self {
        let n = p.samples.max(4);
        let mut samples = vec![[0.0; 3]; n];
        let inv_mean_speed = if p.mean_speed_m_s > 0.0 {
            1.0 / p.mean_speed_m_s
        } else {
            0.0
        };
        if p.mean_speed_m_s > 0.0 {
            let mut rng = SplitMix64::new(p.seed);
            let df = 1.0 / (n as f64 * p.time_step_s);
            let ifft = FftPlanner::<f64>::new().plan_fft_inverse(n);
            let kinds = [
                Component::Longitudinal,
                Component::Transverse,
                Component::Transverse,
            ];
            for (c, kind) in kinds.iter().enumerate() {
                let sigma = p.sigma_m_s[c];
                let mut spec = vec![Complex64::new(0.0, 0.0); n];
                // Bins 1 … ⌈n/2⌉−1: a cosine of amplitude a is (a/2)e^{iθ} at k and its
                // conjugate at n − k (the unnormalized inverse FFT then sums a cos(2πkj/n + θ)).
                for k in 1..n.div_ceil(2) {
                    let a =
                        (2.0 * von_karman(
                            *kind,
                            k as f64 * df,
                            sigma,
                            p.length_scale_m,
                            p.mean_speed_m_s,
                        ) * df)
                            .sqrt();
                    let theta = 2.0 * PI * rng.next_f64();
                    let z = Complex64::from_polar(0.5 * a, theta);
                    spec[k] = z;
                    spec[n - k] = z.conj();
                }
                ifft.process(&mut spec);
                let var = spec.iter().map(|z| z.re * z.re).sum::<f64>() / n as f64;
                let scale = if p.normalize_variance && var > 0.0 {
                    sigma / var.sqrt()
                } else {
                    1.0
                };
                for (s, z) in samples.iter_mut().zip(&spec) {
                    s[c] = z.re * scale;
                }
            }
        }
        Turbulence {
            time_step_s: p.time_step_s,
            samples,
            inv_mean_speed,
        }
    }

    /// (u, v, w) at time `t_s`, m/s: linear interpolation between samples, periodic in the
    /// record length.
    pub fn at(&self, t_s: f64) -> [f64; 3] {
        let n = self.samples.len();
        let x = t_s / self.time_step_s;
        let i0 = x.floor();
        let frac = x - i0;
        let i = (i0 as i64).rem_euclid(n as i64) as usize;
        let j = if i + 1 == n { 0 } else { i + 1 };
        let (a, b) = (self.samples[i], self.samples[j]);
        std::array::from_fn(|c| a[c] + frac * (b[c] - a[c]))
    }

    /// The history at a point `along_wind_m` downstream of the hub: v(t − ξ/Ū).
    pub fn frozen(&self, t_s: f64, along_wind_m: f64) -> [f64; 3] {
        self.at(t_s - along_wind_m * self.inv_mean_speed)
    }

    /// The raw samples (for statistics and GPU upload).
    pub fn samples(&self) -> &[[f64; 3]] {
        &self.samples
    }

    pub fn time_step_s(&self) -> f64 {
        self.time_step_s
    }

    /// 1/Ū, s/m: the frozen-turbulence delay per metre along the wind (0 without a mean wind).
    pub fn inv_mean_speed_s_m(&self) -> f64 {
        self.inv_mean_speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // First outputs of the reference C implementation for seed 1234567.
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
    }
}
