//! OpenSim's `Signal::Pad`, `Signal::LowpassIIR`, `Signal::LowpassFIR` and `Storage` resampling
//! at the minimum time step (multibody.md §6, cmc.md §2).

use super::SignalError;
use super::spline::QuinticSpline;

/// FIR order CMC uses for its desired kinematics (cmc.md §2 step 4).
pub const CMC_FIR_ORDER: usize = 50;

/// Pads `x` with `n_pad` samples at each end by odd reflection about the end values
/// (`Signal::Pad`): `s[-k] = 2 x_0 - x_k`, `s[n-1+k] = 2 x_(n-1) - x_(n-1-k)`, `k = 1..=n_pad`.
///
/// `Storage::pad` pads the time column the same way, which mirrors the spacing. OpenSim refuses
/// `n_pad` larger than the signal; here, when `n_pad > n - 1`, the reflection is repeated on the
/// already padded signal until `n_pad` samples have been added. An empty signal stays empty and a
/// single sample is repeated.
pub fn pad_odd_reflect(x: &[f64], n_pad: usize) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    if n == 1 {
        return vec![x[0]; 1 + 2 * n_pad];
    }
    let mut cur = x.to_vec();
    let mut remaining = n_pad;
    while remaining > 0 {
        let len = cur.len();
        let p = remaining.min(len - 1);
        let mut s = Vec::with_capacity(len + 2 * p);
        let (first, last) = (cur[0], cur[len - 1]);
        s.extend((1..=p).rev().map(|k| 2.0 * first - cur[k]));
        s.extend_from_slice(&cur);
        s.extend((1..=p).map(|k| 2.0 * last - cur[len - 1 - k]));
        cur = s;
        remaining -= p;
    }
    cur
}

/// Third-order Butterworth low-pass applied forward then backward (zero phase), exactly as
/// OpenSim's `Signal::LowpassIIR` (multibody.md §6).
///
/// `wa = tan(π f_c T)`, `den = (wa + 1)(wa² + wa + 1)`, `a = [wa³, 3wa³, 3wa³, wa³]/den`,
/// `b1 = (3wa³ + 2wa² - 2wa - 3)/den`, `b2 = (3wa³ - 2wa² - 2wa + 3)/den`,
/// `b3 = (wa - 1)(wa² - wa + 1)/den`; each pass copies the first samples, `y_i = x_i` for
/// `i < 3`, then `y_i = Σ_k a_k x_(i-k) - Σ_k b_k y_(i-k)` for `i >= 3`. A cutoff at or above
/// Nyquist (`f_c >= 0.5/T`) is set to `0.49/T`. Signals shorter than 4 samples come back
/// unchanged (the recursion never starts), as in OpenSim. No padding is done here: callers pad
/// first with [`pad_odd_reflect`] as the tools do.
pub fn lowpass_iir_butterworth3(x: &[f64], sample_period_s: f64, cutoff_hz: f64) -> Vec<f64> {
    let t = sample_period_s;
    let fc = if cutoff_hz >= 0.5 / t { 0.49 / t } else { cutoff_hz };
    let wa = (std::f64::consts::PI * fc * t).tan();
    let wa2 = wa * wa;
    let wa3 = wa2 * wa;
    let den = (wa + 1.0) * (wa2 + wa + 1.0);
    let a = [wa3 / den, 3.0 * wa3 / den, 3.0 * wa3 / den, wa3 / den];
    let b1 = (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / den;
    let b2 = (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / den;
    let b3 = (wa - 1.0) * (wa2 - wa + 1.0) / den;
    let pass = |s: &[f64]| -> Vec<f64> {
        let mut y = s.to_vec();
        for i in 3..s.len() {
            y[i] = a[0] * s[i] + a[1] * s[i - 1] + a[2] * s[i - 2] + a[3] * s[i - 3]
                - (b1 * y[i - 1] + b2 * y[i - 2] + b3 * y[i - 3]);
        }
        y
    };
    let mut forward = pass(x);
    forward.reverse();
    let mut out = pass(&forward);
    out.reverse();
    out
}

/// The FIR weights `c_k`, `k = -order..=order` (index `k + order`), of [`lowpass_fir`]:
/// `c_k = sinc(k ω T)·(T ω/π)·(0.54 + 0.46 cos(k π/order))`, `ω = 2π f_c`,
/// `sinc(x) = sin x / x` (1 for `|x| < 1e-8`). Order 0 gives the single weight `T ω/π`.
pub fn fir_coefficients(sample_period_s: f64, cutoff_hz: f64, order: usize) -> Vec<f64> {
    let w = 2.0 * std::f64::consts::PI * cutoff_hz;
    let t = sample_period_s;
    let m = order as f64;
    let sinc = |x: f64| if x.abs() < 1e-8 { 1.0 } else { x.sin() / x };
    (0..=2 * order)
        .map(|i| {
            let k = i as f64 - m;
            let hamming = if order == 0 { 1.0 } else { 0.54 + 0.46 * (k * std::f64::consts::PI / m).cos() };
            sinc(k * w * t) * (t * w / std::f64::consts::PI) * hamming
        })
        .collect()
}

/// Windowed-sinc FIR low-pass of the given order (OpenSim's `Signal::LowpassFIR`, cmc.md §2):
/// `y_n = Σ_(k=-M..M) c_k s_(n-k) / Σ_k c_k` on the signal padded by `M` samples with
/// [`pad_odd_reflect`]; weights from [`fir_coefficients`]. CMC uses order [`CMC_FIR_ORDER`].
/// The output has the input's length.
pub fn lowpass_fir(x: &[f64], sample_period_s: f64, cutoff_hz: f64, order: usize) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let c = fir_coefficients(sample_period_s, cutoff_hz, order);
    let sum_c: f64 = c.iter().sum();
    let s = pad_odd_reflect(x, order);
    (0..n)
        .map(|i| {
            // s index of sample n - k is order + n - k; c index of k is k + order
            let mut acc = 0.0;
            for (ci, &ck) in c.iter().enumerate() {
                acc += ck * s[i + 2 * order - ci];
            }
            acc / sum_c
        })
        .collect()
}

/// Smallest spacing of consecutive times, `None` for fewer than 2 times.
pub fn min_time_step(t: &[f64]) -> Option<f64> {
    t.windows(2).map(|w| w[1] - w[0]).fold(None, |acc: Option<f64>, d| Some(acc.map_or(d, |a| a.min(d))))
}

/// Whether the times are uniformly spaced: the mean step exceeds the minimum step by no more
/// than `1e-10` of the mean (our tolerance; fewer than 3 times are uniform).
pub fn is_uniformly_sampled(t: &[f64]) -> bool {
    let n = t.len();
    match min_time_step(t) {
        None => true,
        Some(dmin) => {
            let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
            mean - dmin <= 1e-10 * mean.abs()
        }
    }
}

/// Uniform times `t0 + i·dt`, `i = 0..count`, with `count = floor((tf - t0)/dt + 1e-6) + 1`
/// (the last time never exceeds `tf` by more than round-off; like `IO::ComputeNumberOfSteps`).
pub fn uniform_times(t0: f64, tf: f64, dt: f64) -> Result<Vec<f64>, SignalError> {
    if dt <= 0.0 || !dt.is_finite() {
        return Err(SignalError::BadTimeStep(dt));
    }
    // an empty or non-finite span gives just the start time
    if !(tf - t0).is_finite() || tf < t0 {
        return Ok(vec![t0]);
    }
    let count = ((tf - t0) / dt + 1e-6).floor() as usize + 1;
    Ok((0..count).map(|i| t0 + i as f64 * dt).collect())
}

/// Resamples `x(t)` at the minimum time step with the quintic interpolating spline (the
/// degree-5 `GCVSplineSet` `Storage::resample` uses), returning `(times, values)`.
/// Errors as [`QuinticSpline::fit`].
pub fn resample_min_dt(t: &[f64], x: &[f64]) -> Result<(Vec<f64>, Vec<f64>), SignalError> {
    let spline = QuinticSpline::fit(t, x)?;
    let dt = min_time_step(t).ok_or(SignalError::TooFewPoints { needed: 2, found: t.len() })?;
    let times = uniform_times(t[0], t[t.len() - 1], dt)?;
    let values = times.iter().map(|&ti| spline.value(ti)).collect();
    Ok((times, values))
}
