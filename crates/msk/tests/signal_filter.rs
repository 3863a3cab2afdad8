//! Padding, Butterworth IIR and FIR low-pass filters, resampling.

use exo_msk::signal::{
    CMC_FIR_ORDER, fir_coefficients, is_uniformly_sampled, lowpass_fir, lowpass_iir_butterworth3, min_time_step,
    pad_odd_reflect, resample_min_dt, uniform_times,
};
use std::f64::consts::PI;

#[test]
fn pad_is_odd_reflection_about_the_ends() {
    let x = [1.0, 3.0, 2.0, 5.0];
    assert_eq!(pad_odd_reflect(&x, 0), x.to_vec());
    assert_eq!(pad_odd_reflect(&x, 2), vec![0.0, -1.0, 1.0, 3.0, 2.0, 5.0, 8.0, 7.0]);
    assert_eq!(pad_odd_reflect(&x, 3), vec![-3.0, 0.0, -1.0, 1.0, 3.0, 2.0, 5.0, 8.0, 7.0, 9.0]);
    // longer than the signal: reflection repeated on the padded signal
    let long = pad_odd_reflect(&x, 5);
    assert_eq!(long.len(), 14);
    let once = pad_odd_reflect(&x, 3);
    assert_eq!(&long[2..12], &once[..]);
    assert_eq!(long[1], 2.0 * once[0] - once[1]);
    assert_eq!(pad_odd_reflect(&[4.0], 2), vec![4.0; 5]);
    assert!(pad_odd_reflect(&[], 3).is_empty());
    // linear signals continue linearly
    let lin: Vec<f64> = (0..10).map(|i| 0.5 + 0.25 * i as f64).collect();
    let p = pad_odd_reflect(&lin, 9);
    for (i, v) in p.iter().enumerate() {
        assert!((v - (0.5 + 0.25 * (i as f64 - 9.0))).abs() < 1e-14);
    }
}

/// Two-pass digital Butterworth amplitude at frequency f: (1 + (tan(π f T)/tan(π fc T))^6)^-1.
fn two_pass_gain(f: f64, fc: f64, t: f64) -> f64 {
    1.0 / (1.0 + ((PI * f * t).tan() / (PI * fc * t).tan()).powi(6))
}

fn steady_amplitude(f: f64, fc: f64, t: f64) -> f64 {
    let n = 4000;
    let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * f * i as f64 * t).sin()).collect();
    let y = lowpass_iir_butterworth3(&x, t, fc);
    // zero phase: project the middle part on the input sinusoid
    let (mut num, mut den) = (0.0, 0.0);
    for i in n / 4..3 * n / 4 {
        num += y[i] * x[i];
        den += x[i] * x[i];
    }
    num / den
}

#[test]
fn butterworth_dc_gain_and_attenuation() {
    let t = 0.01;
    let fc = 6.0;
    let c = vec![2.5; 50];
    for v in lowpass_iir_butterworth3(&c, t, fc) {
        assert!((v - 2.5).abs() < 1e-12);
    }
    // at the cutoff each pass gives -3 dB, so the zero-phase pair gives 1/2 (-6 dB)
    let a = steady_amplitude(fc, fc, t);
    assert!((a - 0.5).abs() < 2e-3, "gain at cutoff {a}");
    // the pair is -3 dB where each pass is -1.5 dB: (√2 - 1)^(1/6) of the prewarped cutoff
    let f3 = ((2f64.sqrt() - 1.0).powf(1.0 / 6.0) * (PI * fc * t).tan()).atan() / (PI * t);
    assert!(f3 > 0.85 * fc && f3 < 0.87 * fc);
    let a3 = steady_amplitude(f3, fc, t);
    assert!((a3 - 0.5f64.sqrt()).abs() < 2e-3, "{a3}");
    for f in [1.0, 3.0, 9.0, 15.0, 30.0] {
        let a = steady_amplitude(f, fc, t);
        let g = two_pass_gain(f, fc, t);
        assert!((a - g).abs() < 2e-3, "f {f}: {a} vs {g}");
    }
    assert!(steady_amplitude(20.0, fc, t) < 0.01);
}

#[test]
fn butterworth_follows_the_recursion_and_handles_short_signals() {
    // hand check of the first recursion step of the forward pass on an impulse-free ramp
    let t = 0.01;
    let fc = 10.0;
    let wa = (PI * fc * t).tan();
    let den = (wa + 1.0) * (wa * wa + wa + 1.0);
    let b3 = (wa - 1.0) * (wa * wa - wa + 1.0) / den;
    let b1 = (3.0 * wa.powi(3) + 2.0 * wa * wa - 2.0 * wa - 3.0) / den;
    let b2 = (3.0 * wa.powi(3) - 2.0 * wa * wa - 2.0 * wa + 3.0) / den;
    let a: f64 = wa.powi(3) / den;
    // the forward pass alone on [x0..x3] with the backward pass a no-op for n = 4 only at
    // index 0..2: check y_3 of the forward pass through the reversed second pass's first samples
    let x = [1.0, 2.0, 4.0, 3.0];
    let y3 = a * (x[3] + 3.0 * x[2] + 3.0 * x[1] + x[0]) - (b1 * x[2] + b2 * x[1] + b3 * x[0]);
    let fwd = [x[0], x[1], x[2], y3];
    let rev = [fwd[3], fwd[2], fwd[1], fwd[0]];
    let r3 = a * (rev[3] + 3.0 * rev[2] + 3.0 * rev[1] + rev[0]) - (b1 * rev[2] + b2 * rev[1] + b3 * rev[0]);
    let expected = [r3, fwd[1], fwd[2], fwd[3]];
    let got = lowpass_iir_butterworth3(&x, t, fc);
    for i in 0..4 {
        assert!((got[i] - expected[i]).abs() < 1e-14, "{i}: {} {}", got[i], expected[i]);
    }
    // fewer than 4 samples: unchanged
    assert_eq!(lowpass_iir_butterworth3(&[1.0, 5.0, 2.0], t, fc), vec![1.0, 5.0, 2.0]);
    assert!(lowpass_iir_butterworth3(&[], t, fc).is_empty());
    // a cutoff above Nyquist is set to 0.49/T
    let x: Vec<f64> = (0..30).map(|i| ((i * 7) % 5) as f64).collect();
    assert_eq!(lowpass_iir_butterworth3(&x, t, 80.0), lowpass_iir_butterworth3(&x, t, 49.0));
}

#[test]
fn fir_keeps_constants_and_lines_and_attenuates() {
    let t = 0.01;
    let c = fir_coefficients(t, 6.0, CMC_FIR_ORDER);
    assert_eq!(c.len(), 101);
    assert!((c[50] - t * 2.0 * PI * 6.0 / PI).abs() < 1e-15);
    for k in 0..50 {
        assert_eq!(c[50 - k], c[50 + k]);
    }
    let k = 7.0;
    let w = 2.0 * PI * 6.0;
    let ck = (k * w * t).sin() / (k * w * t) * (t * w / PI) * (0.54 + 0.46 * (k * PI / 50.0).cos());
    assert!((c[57] - ck).abs() < 1e-16);
    // odd-reflection padding + symmetric weights: lines pass unchanged (also short signals)
    for n in [3usize, 20, 300] {
        let x: Vec<f64> = (0..n).map(|i| 1.0 - 0.3 * i as f64 * t).collect();
        let y = lowpass_fir(&x, t, 6.0, CMC_FIR_ORDER);
        for i in 0..n {
            assert!((y[i] - x[i]).abs() < 1e-12, "n {n} i {i}");
        }
    }
    // 25 Hz is far in the stop band of a 6 Hz cutoff
    let x: Vec<f64> = (0..400).map(|i| (2.0 * PI * 25.0 * i as f64 * t).sin()).collect();
    let y = lowpass_fir(&x, t, 6.0, CMC_FIR_ORDER);
    let peak = y[100..300].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak < 0.01, "{peak}");
    let x: Vec<f64> = (0..400).map(|i| (2.0 * PI * 1.0 * i as f64 * t).sin()).collect();
    let y = lowpass_fir(&x, t, 6.0, CMC_FIR_ORDER);
    for i in 100..300 {
        assert!((y[i] - x[i]).abs() < 0.01);
    }
}

#[test]
fn resamples_at_the_minimum_step() {
    let t = [0.0, 0.01, 0.025, 0.03, 0.05, 0.06];
    assert!(!is_uniformly_sampled(&t));
    assert!(is_uniformly_sampled(&[0.0, 0.01, 0.02, 0.03]));
    assert!((min_time_step(&t).unwrap() - 0.005).abs() < 1e-15);
    let p = |x: f64| 2.0 + 3.0 * x - 40.0 * x * x;
    let y = t.map(p);
    let (ts, ys) = resample_min_dt(&t, &y).unwrap();
    assert_eq!(ts.len(), 13);
    assert!((ts[12] - 0.06).abs() < 1e-12);
    for (a, b) in ts.iter().zip(&ys) {
        assert!((p(*a) - b).abs() < 1e-12);
    }
    assert!(uniform_times(0.0, 1.0, 0.0).is_err());
    assert_eq!(uniform_times(0.0, 1.0, 0.1).unwrap().len(), 11);
}
