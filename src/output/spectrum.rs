//! Frequency content of a sampled history (the FFT of Table 4.1's gravity-release transients).

use rustfft::{num_complex::Complex, FftPlanner};

/// The frequency of the largest spectral peak above DC of `samples` taken every `dt_s`, with
/// parabolic interpolation of the log magnitude between bins (the mean is removed and a Hann
/// window applied first).
pub fn dominant_frequency_hz(samples: &[f64], dt_s: f64) -> Option<f64> {
    let n = samples.len();
    if n < 8 {
        return None;
    }
    let mean = samples.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = samples
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let hann = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            Complex::new((s - mean) * hann, 0.0)
        })
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let mag: Vec<f64> = buf[..n / 2].iter().map(|c| c.norm()).collect();
    let (peak, _) =
        mag.iter().enumerate().skip(1).fold(
            (0, 0.0),
            |best, (i, &m)| if m > best.1 { (i, m) } else { best },
        );
    if peak == 0 {
        return None;
    }
    let offset = if peak + 1 < mag.len() {
        let (a, b, c) = (
            mag[peak - 1].max(1e-300).ln(),
            mag[peak].ln(),
            mag[peak + 1].max(1e-300).ln(),
        );
        let denom = a - 2.0 * b + c;
        if denom.abs() > 0.0 {
            0.5 * (a - c) / denom
        } else {
            0.0
        }
    } else {
        0.0
    };
    Some((peak as f64 + offset) / (n as f64 * dt_s))
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_a_sine_between_bins() {
        let dt = 0.01;
        let s: Vec<f64> = (0..1000)
            .map(|i| (2.0 * std::f64::consts::PI * 1.537 * i as f64 * dt).sin() + 0.3)
            .collect();
        let f = super::dominant_frequency_hz(&s, dt).unwrap();
        assert!((f - 1.537).abs() < 0.01, "{f}");
    }
}
