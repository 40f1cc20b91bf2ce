//! Perfectly correlated von Kármán turbulence (§9.3.2, Eq. 9.17).

use bladesail::physics::turbulence::{von_karman, Component, Turbulence, TurbulenceParams};
use rustfft::{num_complex::Complex64, FftPlanner};

fn params(seed: u64, normalize: bool) -> TurbulenceParams {
    TurbulenceParams {
        sigma_m_s: [2.0, 1.5, 1.0],
        length_scale_m: 1.0,
        mean_speed_m_s: 20.0,
        time_step_s: 0.002,
        samples: 300_000, // 600 s
        seed,
        normalize_variance: normalize,
    }
}

/// Welch estimate of the one-sided PSD of `x` (Hann window, 50 % overlap): (frequencies, PSD).
fn welch(x: &[f64], dt: f64, seg: usize) -> (Vec<f64>, Vec<f64>) {
    let fft = FftPlanner::<f64>::new().plan_fft_forward(seg);
    let win: Vec<f64> = (0..seg)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / seg as f64).cos())
        .collect();
    let wnorm: f64 = win.iter().map(|w| w * w).sum();
    let mut psd = vec![0.0; seg / 2];
    let mut count = 0;
    let mut start = 0;
    while start + seg <= x.len() {
        let mut buf: Vec<Complex64> = (0..seg)
            .map(|i| Complex64::new(x[start + i] * win[i], 0.0))
            .collect();
        fft.process(&mut buf);
        for k in 1..seg / 2 {
            psd[k] += 2.0 * dt * buf[k].norm_sqr() / wnorm;
        }
        count += 1;
        start += seg / 2;
    }
    let freqs = (0..seg / 2).map(|k| k as f64 / (seg as f64 * dt)).collect();
    (freqs, psd.into_iter().map(|p| p / count as f64).collect())
}

#[test]
fn generated_turbulence_has_the_von_karman_spectrum_and_variance() {
    let p = params(42, false);
    let turb = Turbulence::generate(&p);
    let kinds = [
        Component::Longitudinal,
        Component::Transverse,
        Component::Transverse,
    ];
    for c in 0..3 {
        let x: Vec<f64> = turb.samples().iter().map(|s| s[c]).collect();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
        let s2 = p.sigma_m_s[c].powi(2);
        assert!(
            (var / s2 - 1.0).abs() < 0.10,
            "component {c}: variance {var} vs σ² = {s2}"
        );
        let (f, psd) = welch(&x, p.time_step_s, 8192);
        // Band averages over octaves from 0.5 Hz to 64 Hz against the analytic spectrum.
        let mut lo = 0.5;
        while lo < 64.0 {
            let hi = 2.0 * lo;
            let (mut est, mut model, mut n) = (0.0, 0.0, 0);
            for (fk, pk) in f.iter().zip(&psd) {
                if *fk >= lo && *fk < hi {
                    est += pk;
                    model += von_karman(
                        kinds[c],
                        *fk,
                        p.sigma_m_s[c],
                        p.length_scale_m,
                        p.mean_speed_m_s,
                    );
                    n += 1;
                }
            }
            assert!(n > 0);
            let ratio = est / model;
            assert!(
                (ratio - 1.0).abs() < 0.10,
                "component {c}, {lo}–{hi} Hz: PSD ratio {ratio}"
            );
            lo = hi;
        }
    }
}

#[test]
fn normalized_turbulence_has_exactly_the_requested_rms() {
    let p = params(42, true);
    let turb = Turbulence::generate(&p);
    for c in 0..3 {
        let var =
            turb.samples().iter().map(|s| s[c] * s[c]).sum::<f64>() / turb.samples().len() as f64;
        assert!((var.sqrt() / p.sigma_m_s[c] - 1.0).abs() < 1e-9);
    }
}

#[test]
fn same_seed_same_series_and_sampling_is_periodic() {
    let small = |seed| TurbulenceParams {
        samples: 4096,
        ..params(seed, true)
    };
    let (a, b, c) = (
        Turbulence::generate(&small(9)),
        Turbulence::generate(&small(9)),
        Turbulence::generate(&small(10)),
    );
    assert_eq!(a, b);
    assert_ne!(a.samples(), c.samples());
    // Samples are finite and of the order of σ.
    let s = a.samples()[100];
    assert!(s.iter().all(|v| v.is_finite() && v.abs() < 10.0));
    let dt = a.time_step_s();
    assert_eq!(a.at(100.0 * dt), s);
    let period = 4096.0 * dt;
    for t in [0.0123, 1.5, 7.9] {
        let (x, y) = (a.at(t), a.at(t + period));
        for k in 0..3 {
            assert!((x[k] - y[k]).abs() < 1e-9);
        }
    }
    // Linear between samples.
    let mid = a.at(100.5 * dt);
    let next = a.samples()[101];
    assert!((mid[0] - 0.5 * (s[0] + next[0])).abs() < 1e-12);
    // No wind, no turbulence.
    let calm = Turbulence::generate(&TurbulenceParams {
        mean_speed_m_s: 0.0,
        ..small(9)
    });
    assert!(calm.samples().iter().all(|s| *s == [0.0; 3]));
}
