//! Butterworth band-pass design and IIR filtering in second-order sections (spec §4-§5), the
//! same numbers as scipy.signal: [`butter_bandpass`] = `butter(N, [lo, hi], 'bandpass', fs=fs,
//! output='sos')`, [`sosfilt`] = `sosfilt` (transposed direct form II), [`sosfilt_zi`] =
//! `sosfilt_zi`, [`sosfiltfilt`] = `sosfiltfilt(sos, x)` (odd padding, default pad length).
//!
//! The design follows scipy's steps and orders of operations (prototype poles, low-pass to
//! band-pass, bilinear transform, zpk2sos 'nearest' pairing) with complex arithmetic written as
//! numpy does it (Smith's division, glibc's csqrt), so the sections agree to round-off.
//! Butterworth: S. Butterworth, "On the theory of filter amplifiers", Wireless Engineer 7:536 (1930).

use crate::error::{BciError, BciResult};

/// Second-order sections: row `s` = `[b0, b1, b2, 1, a1, a2]`, cascade `Π (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sos {
    /// The sections, first applied first.
    pub sections: Vec<[f64; 6]>,
}

/// A complex number with numpy's arithmetic (for the filter design only).
#[derive(Clone, Copy, Debug, PartialEq)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    const fn new(re: f64, im: f64) -> C {
        C { re, im }
    }
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: C) -> C {
        C::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    /// numpy's complex division (Smith's method with a reciprocal).
    fn div(self, o: C) -> C {
        let (a, b, c, d) = (self.re, self.im, o.re, o.im);
        if c.abs() >= d.abs() {
            if c == 0.0 && d == 0.0 {
                return C::new(a / c.abs(), b / c.abs());
            }
            let rat = d / c;
            let scl = 1.0 / (c + d * rat);
            C::new((a + b * rat) * scl, (b - a * rat) * scl)
        } else {
            let rat = c / d;
            let scl = 1.0 / (d + c * rat);
            C::new((a * rat + b) * scl, (b * rat - a) * scl)
        }
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn conj(self) -> C {
        C::new(self.re, -self.im)
    }
    /// Principal square root, glibc's `csqrt` algorithm (what numpy calls).
    fn sqrt(self) -> C {
        let (x, y) = (self.re, self.im);
        if y == 0.0 {
            return if x < 0.0 {
                C::new(0.0, (-x).sqrt().copysign(y))
            } else {
                C::new(x.sqrt().abs(), 0.0f64.copysign(y))
            };
        }
        if x == 0.0 {
            let r = if y.abs() >= 2.0 * f64::MIN_POSITIVE {
                (std::f64::consts::FRAC_1_SQRT_2 * y.abs()).sqrt()
            } else {
                0.5 * (2.0 * y.abs()).sqrt()
            };
            return C::new(r, r.copysign(y));
        }
        let d = x.hypot(y);
        let (r, s) = if x > 0.0 {
            let r = (0.5 * (d + x)).sqrt();
            (r, 0.5 * (y / r))
        } else {
            let s = (0.5 * (d - x)).sqrt();
            ((0.5 * (y / s)).abs(), s)
        };
        C::new(r, s.copysign(y))
    }
}

/// Designs the digital Butterworth band-pass of order `2·order` (`order` sections) for the band
/// `lo_hz`-`hi_hz` at `fs_hz` (spec §4; scipy's `butter(order, [lo, hi], 'bandpass', fs=fs, output='sos')`).
///
/// Errors: `order` < 1, or not `0 < lo < hi < fs/2` (named as `--order` and `--band`).
pub fn butter_bandpass(order: usize, lo_hz: f64, hi_hz: f64, fs_hz: f64) -> BciResult<Sos> {
    if order < 1 {
        return Err(BciError::setting("--order", format!("expected an order ≥ 1, found {order}")));
    }
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(BciError::setting("sampling rate", format!("expected a positive rate, found {fs_hz}")));
    }
    if !(lo_hz > 0.0 && lo_hz < hi_hz && hi_hz < fs_hz / 2.0) {
        return Err(BciError::setting(
            "--band",
            format!("expected 0 < LO < HI < fs/2 = {} Hz, found {lo_hz},{hi_hz}", fs_hz / 2.0),
        ));
    }
    let n = order;
    // normalise and pre-warp (scipy: Wn / (fs/2), then 2·2·tan(π·Wn/2))
    let w = [lo_hz / (fs_hz / 2.0), hi_hz / (fs_hz / 2.0)];
    let warped = w.map(|x| 4.0 * (std::f64::consts::PI * x / 2.0).tan());
    let bw = warped[1] - warped[0];
    let wo = (warped[0] * warped[1]).sqrt();
    // analog prototype: -exp(iπm/(2N)), m = -N+1, -N+3, ..., N-1 (as numpy evaluates it)
    let two_n = C::new(2.0 * n as f64, 0.0);
    let proto: Vec<C> = (0..n)
        .map(|i| {
            let m = (-(n as f64) + 1.0) + 2.0 * i as f64;
            let theta = C::new(0.0 * m - std::f64::consts::PI * 0.0, 0.0 * 0.0 + std::f64::consts::PI * m).div(two_n);
            let e = theta.re.exp();
            C::new(-(e * theta.im.cos()), -(e * theta.im.sin()))
        })
        .collect();
    // low-pass -> band-pass
    let wo2 = C::new(wo * wo, 0.0);
    let p_lp: Vec<C> =
        proto.iter().map(|p| C::new(p.re * bw - p.im * 0.0, p.re * 0.0 + p.im * bw).div(C::new(2.0, 0.0))).collect();
    let roots: Vec<C> = p_lp.iter().map(|q| q.mul(*q).sub(wo2).sqrt()).collect();
    let mut analog: Vec<C> = p_lp.iter().zip(&roots).map(|(q, r)| q.add(*r)).collect();
    analog.extend(p_lp.iter().zip(&roots).map(|(q, r)| q.sub(*r)));
    let k_analog = bw.powf(n as f64);
    // bilinear transform (fs = 2, so 2·fs = 4)
    let four = C::new(4.0, 0.0);
    let poles: Vec<C> = analog.iter().map(|a| four.add(*a).div(four.sub(*a))).collect();
    let mut num = C::new(1.0, 0.0);
    for i in 0..n {
        num = if i == 0 { four } else { num.mul(four) };
    }
    let mut den = four.sub(analog[0]);
    for a in &analog[1..] {
        den = den.mul(four.sub(*a));
    }
    let k = k_analog * num.div(den).re;
    // zpk2sos, pairing 'nearest'
    let mut plist = cplxreal(&poles);
    let mut zlist: Vec<f64> = std::iter::repeat_n(-1.0, n).chain(std::iter::repeat_n(1.0, n)).collect();
    let worst = |v: &[C]| -> usize {
        let mut best = 0;
        for (i, p) in v.iter().enumerate() {
            if (1.0 - p.abs()).abs() < (1.0 - v[best].abs()).abs() {
                best = i;
            }
        }
        best
    };
    let nearest_zero = |zs: &[f64], p: C| -> usize {
        let mut best = 0;
        for (i, &z) in zs.iter().enumerate() {
            if C::new(z - p.re, -p.im).abs() < C::new(zs[best] - p.re, -p.im).abs() {
                best = i;
            }
        }
        best
    };
    let mut sections = vec![[0.0; 6]; n];
    for si in (0..n).rev() {
        let p1 = plist.remove(worst(&plist));
        let p2 = if p1.im == 0.0 {
            let reals: Vec<usize> = (0..plist.len()).filter(|&i| plist[i].im == 0.0).collect();
            let Some(j) = reals.iter().copied().min_by(|&a, &b| {
                (1.0 - plist[a].abs())
                    .abs()
                    .partial_cmp(&(1.0 - plist[b].abs()).abs())
                    .unwrap_or(std::cmp::Ordering::Equal)
            }) else {
                return Err(BciError::data(
                    "filter design",
                    "an unpaired real pole (internal inconsistency)".to_string(),
                ));
            };
            plist.remove(j)
        } else {
            p1.conj()
        };
        let z1 = zlist.remove(nearest_zero(&zlist, p1));
        let z2 = zlist.remove(nearest_zero(&zlist, p1));
        let (a1, a2) = if p1.im == 0.0 {
            (-p2.re - p1.re, p1.re * p2.re)
        } else {
            (-p1.re - p1.re, p1.re * p1.re + p1.im * p1.im)
        };
        sections[si] = [1.0, -z2 - z1, z1 * z2, 1.0, a1, a2];
    }
    for v in &mut sections[0][..3] {
        *v *= k;
    }
    Ok(Sos { sections })
}

/// scipy's `_cplxreal`: one member (positive imaginary part, pairs averaged) per conjugate pair,
/// sorted by real part then |Im| (runs of nearly equal real parts re-sorted by |Im|), followed by
/// the real values sorted ascending (imaginary part set to exactly 0).
fn cplxreal(z: &[C]) -> Vec<C> {
    let tol = 100.0 * f64::EPSILON;
    let mut s: Vec<C> = z.to_vec();
    // lexsort((|im|, re)): primary re, secondary |im|, stable
    s.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.abs().total_cmp(&b.im.abs())));
    let is_real = |c: &C| c.im.abs() <= tol * c.abs();
    let zr: Vec<C> = s.iter().filter(|c| is_real(c)).map(|c| C::new(c.re, 0.0)).collect();
    let cplx: Vec<C> = s.iter().filter(|c| !is_real(c)).copied().collect();
    let mut zp: Vec<C> = cplx.iter().filter(|c| c.im > 0.0).copied().collect();
    let mut zn: Vec<C> = cplx.iter().filter(|c| c.im < 0.0).copied().collect();
    // runs of (approximately) the same real part, each sorted by |im|
    let mut start = 0;
    while start < zp.len() {
        let mut stop = start;
        while stop + 1 < zp.len() && zp[stop + 1].re - zp[stop].re <= tol * zp[stop].abs() {
            stop += 1;
        }
        if stop > start {
            zp[start..=stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
            if stop < zn.len() {
                zn[start..=stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
            }
        }
        start = stop + 1;
    }
    let mut out: Vec<C> = zp.iter().zip(&zn).map(|(p, q)| p.add(q.conj()).div(C::new(2.0, 0.0))).collect();
    out.extend(zr);
    out
}

/// Causal filtering (spec §5.1; scipy's `sosfilt`): transposed direct form II per section, state
/// `zi` (one `[u0, u1]` per section) updated in place; `x` is overwritten by the output.
pub fn sosfilt_in_place(sos: &Sos, x: &mut [f64], zi: &mut [[f64; 2]]) {
    debug_assert_eq!(zi.len(), sos.sections.len());
    for v in x.iter_mut() {
        let mut xc = *v;
        for (s, u) in sos.sections.iter().zip(zi.iter_mut()) {
            let y = s[0] * xc + u[0];
            u[0] = (s[1] * xc - s[4] * y) + u[1];
            u[1] = s[2] * xc - s[5] * y;
            xc = y;
        }
        *v = xc;
    }
}

/// Causal filtering from a zero state (scipy's `sosfilt(sos, x)`).
pub fn sosfilt(sos: &Sos, x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    let mut zi = vec![[0.0; 2]; sos.sections.len()];
    sosfilt_in_place(sos, &mut y, &mut zi);
    y
}

/// Steady-state initial state for a unit step (spec §5.2; scipy's `sosfilt_zi`).
pub fn sosfilt_zi(sos: &Sos) -> Vec<[f64; 2]> {
    let mut scale = 1.0;
    sos.sections
        .iter()
        .map(|s| {
            let (b0, b1, b2, a1, a2) = (s[0], s[1], s[2], s[4], s[5]);
            let bb0 = b1 - a1 * b0;
            let bb1 = b2 - a2 * b0;
            let u0 = (bb0 + bb1) / (1.0 + a1 + a2);
            let u1 = bb1 - a2 * u0;
            let z = [scale * u0, scale * u1];
            scale *= ((b0 + b1) + b2) / ((1.0 + a1) + a2);
            z
        })
        .collect()
}

/// The pad length of [`sosfiltfilt`]: `3·(2N + 1 − min(#{b2 = 0}, #{a2 = 0}))` (27 for 4 sections).
pub fn sosfiltfilt_edge(sos: &Sos) -> usize {
    let nb = sos.sections.iter().filter(|s| s[2] == 0.0).count();
    let na = sos.sections.iter().filter(|s| s[5] == 0.0).count();
    3 * (2 * sos.sections.len() + 1 - nb.min(na))
}

/// Zero-phase filtering (spec §5.3; scipy's `sosfiltfilt(sos, x)` with odd padding): forward and
/// backward passes over the odd extension, each from the steady state scaled by its first sample.
///
/// Error: `x` not longer than the pad length.
pub fn sosfiltfilt(sos: &Sos, x: &[f64]) -> BciResult<Vec<f64>> {
    let e = sosfiltfilt_edge(sos);
    let l = x.len();
    if l <= e {
        return Err(BciError::data(
            "zero-phase filter",
            format!("the signal has {l} samples; sosfiltfilt's odd padding needs more than {e}"),
        ));
    }
    let zi = sosfilt_zi(sos);
    let mut ext = Vec::with_capacity(l + 2 * e);
    let (x0, xl) = (x[0], x[l - 1]);
    ext.extend((1..=e).rev().map(|k| 2.0 * x0 - x[k]));
    ext.extend_from_slice(x);
    ext.extend((1..=e).map(|k| 2.0 * xl - x[l - 1 - k]));
    let mut state: Vec<[f64; 2]> = zi.iter().map(|z| [z[0] * ext[0], z[1] * ext[0]]).collect();
    sosfilt_in_place(sos, &mut ext, &mut state);
    ext.reverse();
    let y0 = ext[0];
    let mut state: Vec<[f64; 2]> = zi.iter().map(|z| [z[0] * y0, z[1] * y0]).collect();
    sosfilt_in_place(sos, &mut ext, &mut state);
    ext.reverse();
    Ok(ext[e..e + l].to_vec())
}

/// Lanes filtered in lockstep by the multi-channel filters (the four recursions overlap in the
/// processor; each lane's arithmetic is exactly the single-channel one).
const LANES: usize = 4;

/// [`sosfilt_in_place`] on up to four interleaved channels at once (`x[n][lane]`).
fn sosfilt_lanes(sos: &Sos, x: &mut [[f64; LANES]], zi: &mut [[[f64; LANES]; 2]]) {
    for v in x.iter_mut() {
        let mut xc = *v;
        for (s, u) in sos.sections.iter().zip(zi.iter_mut()) {
            let mut y = [0.0; LANES];
            for g in 0..LANES {
                y[g] = s[0] * xc[g] + u[0][g];
                u[0][g] = (s[1] * xc[g] - s[4] * y[g]) + u[1][g];
                u[1][g] = s[2] * xc[g] - s[5] * y[g];
            }
            xc = y;
        }
        *v = xc;
    }
}

/// Causal filtering of several channels from a zero state: the same numbers as [`sosfilt`] on
/// each, computed four channels at a time.
pub fn sosfilt_many(sos: &Sos, xs: &[&[f64]]) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(xs.len());
    for group in xs.chunks(LANES) {
        let len = group.iter().map(|x| x.len()).max().unwrap_or(0);
        let mut buf = vec![[0.0; LANES]; len];
        for (g, x) in group.iter().enumerate() {
            for (b, v) in buf.iter_mut().zip(x.iter()) {
                b[g] = *v;
            }
        }
        let mut zi = vec![[[0.0; LANES]; 2]; sos.sections.len()];
        sosfilt_lanes(sos, &mut buf, &mut zi);
        for (g, x) in group.iter().enumerate() {
            out.push(buf[..x.len()].iter().map(|b| b[g]).collect());
        }
    }
    out
}

/// Zero-phase filtering of several channels: the same numbers as [`sosfiltfilt`] on each,
/// computed four equally long channels at a time.
pub fn sosfiltfilt_many(sos: &Sos, xs: &[&[f64]]) -> BciResult<Vec<Vec<f64>>> {
    let e = sosfiltfilt_edge(sos);
    let mut out = Vec::with_capacity(xs.len());
    for group in xs.chunks(LANES) {
        let l = group[0].len();
        if group.iter().any(|x| x.len() != l) {
            for x in group {
                out.push(sosfiltfilt(sos, x)?);
            }
            continue;
        }
        if l <= e {
            return Err(BciError::data(
                "zero-phase filter",
                format!("the signal has {l} samples; sosfiltfilt's odd padding needs more than {e}"),
            ));
        }
        let zi = sosfilt_zi(sos);
        let mut ext = vec![[0.0; LANES]; l + 2 * e];
        for (g, x) in group.iter().enumerate() {
            let (x0, xl) = (x[0], x[l - 1]);
            for k in 0..e {
                ext[k][g] = 2.0 * x0 - x[e - k];
            }
            for (i, v) in x.iter().enumerate() {
                ext[e + i][g] = *v;
            }
            for k in 1..=e {
                ext[e + l + k - 1][g] = 2.0 * xl - x[l - 1 - k];
            }
        }
        let scaled = |first: [f64; LANES]| -> Vec<[[f64; LANES]; 2]> {
            zi.iter().map(|z| [first.map(|f| z[0] * f), first.map(|f| z[1] * f)]).collect()
        };
        let mut state = scaled(ext[0]);
        sosfilt_lanes(sos, &mut ext, &mut state);
        ext.reverse();
        let mut state = scaled(ext[0]);
        sosfilt_lanes(sos, &mut ext, &mut state);
        ext.reverse();
        for g in 0..group.len() {
            out.push(ext[e..e + l].iter().map(|b| b[g]).collect());
        }
    }
    Ok(out)
}

/// A causal filter that runs sample by sample (the online detector's band-pass): the same
/// arithmetic as [`sosfilt`], state kept between calls.
#[derive(Clone, Debug)]
pub struct StreamingSos {
    sos: Sos,
    state: Vec<[f64; 2]>,
}

impl StreamingSos {
    /// A filter at zero state.
    pub fn new(sos: Sos) -> Self {
        let state = vec![[0.0; 2]; sos.sections.len()];
        StreamingSos { sos, state }
    }
    /// Filters one sample.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        let mut xc = x;
        for (s, u) in self.sos.sections.iter().zip(self.state.iter_mut()) {
            let y = s[0] * xc + u[0];
            u[0] = (s[1] * xc - s[4] * y) + u[1];
            u[1] = s[2] * xc - s[5] * y;
            xc = y;
        }
        xc
    }
}

/// Frequency response `H(e^{iω})` of the cascade at `f_hz` (magnitude and phase as a complex
/// pair `(re, im)`), for comparing designs whose section order is free.
pub fn frequency_response(sos: &Sos, f_hz: f64, fs_hz: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * f_hz / fs_hz;
    let z1 = C::new(w.cos(), -w.sin());
    let z2 = z1.mul(z1);
    let mut h = C::new(1.0, 0.0);
    for s in &sos.sections {
        let num = C::new(s[0], 0.0).add(C::new(s[1], 0.0).mul(z1)).add(C::new(s[2], 0.0).mul(z2));
        let den = C::new(1.0, 0.0).add(C::new(s[4], 0.0).mul(z1)).add(C::new(s[5], 0.0).mul(z2));
        h = h.mul(num.div(den));
    }
    (h.re, h.im)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1e-300) || (a - b).abs() <= 1e-15
    }

    #[test]
    fn mi128_8_30_matches_the_spec_numbers() {
        let sos = butter_bandpass(4, 8.0, 30.0, 128.0).unwrap();
        let s = &sos.sections;
        let k = 0.02877934090909824;
        let want_b = [[k, 2.0 * k, k], [1.0, 2.0, 1.0], [1.0, -2.0, 1.0], [1.0, -2.0, 1.0]];
        let want_a = [
            [-0.4854022733631819, 0.21649150880052825],
            [-1.26441445744979, 0.4714110488360367],
            [-0.20410347642160195, 0.6031530688054403],
            [-1.6744668577222879, 0.8212357135375417],
        ];
        for i in 0..4 {
            for j in 0..3 {
                assert!(close(s[i][j], want_b[i][j], 1e-14), "b[{i}][{j}] = {} vs {}", s[i][j], want_b[i][j]);
            }
            assert_eq!(s[i][3], 1.0);
            assert!(close(s[i][4], want_a[i][0], 1e-14), "a1[{i}] = {}", s[i][4]);
            assert!(close(s[i][5], want_a[i][1], 1e-14), "a2[{i}] = {}", s[i][5]);
        }
        let zi = sosfilt_zi(&sos);
        let want = [[0.12868073, -0.00530943], [2.88529674, -1.27692911], [-3.04275681, 3.04275681], [0.0, 0.0]];
        for i in 0..4 {
            for j in 0..2 {
                assert!((zi[i][j] - want[i][j]).abs() < 5e-9, "zi[{i}][{j}] = {}", zi[i][j]);
            }
        }
        assert_eq!(sosfiltfilt_edge(&sos), 27);
    }

    #[test]
    fn mi128_8_13_and_odd_order_match_the_spec_numbers() {
        let sos = butter_bandpass(4, 8.0, 13.0, 128.0).unwrap();
        let k = 1.6776830356445761e-04;
        assert!(close(sos.sections[0][0], k, 1e-13));
        let want_a = [
            [-1.5149859775527088, 0.7798468667664201],
            [-1.6273783428968949, 0.8121344559778427],
            [-1.5330152528317891, 0.8938607935261558],
            [-1.7764639335380863, 0.928390796360671],
        ];
        for i in 0..4 {
            assert!(close(sos.sections[i][4], want_a[i][0], 1e-14));
            assert!(close(sos.sections[i][5], want_a[i][1], 1e-14));
        }
        let sos3 = butter_bandpass(3, 8.0, 30.0, 128.0).unwrap();
        let s1 = sos3.sections[1];
        assert_eq!(&s1[..4], &[1.0, 0.0, -1.0, 1.0]);
        assert!(close(s1[4], -0.2271504547851685, 1e-14));
        assert!(close(s1[5], 0.5070183811908715, 1e-14));
    }

    #[test]
    fn passband_gain_is_one_and_dc_is_blocked() {
        for n in 1..=8 {
            let sos = butter_bandpass(n, 8.0, 30.0, 128.0).unwrap();
            // geometric centre of the pre-warped band has unit gain
            let (re, im) = frequency_response(&sos, 0.0, 128.0);
            assert!(re.hypot(im) < 1e-12, "order {n}: DC gain {re} {im}");
            let wc = ((std::f64::consts::PI * 8.0 / 128.0).tan() * (std::f64::consts::PI * 30.0 / 128.0).tan()).sqrt();
            let fc = wc.atan() * 128.0 / std::f64::consts::PI;
            let (re, im) = frequency_response(&sos, fc, 128.0);
            assert!((re.hypot(im) - 1.0).abs() < 1e-10, "order {n}: centre gain {}", re.hypot(im));
            // -3 dB at the edges
            for f in [8.0, 30.0] {
                let (re, im) = frequency_response(&sos, f, 128.0);
                assert!((re.hypot(im) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn bad_bands_are_errors_naming_the_flag() {
        for (lo, hi) in [(0.0, 30.0), (30.0, 8.0), (8.0, 64.0), (-1.0, 3.0)] {
            let e = butter_bandpass(4, lo, hi, 128.0).unwrap_err();
            assert!(e.to_string().starts_with("--band:"), "{e}");
        }
        assert!(butter_bandpass(0, 8.0, 30.0, 128.0).unwrap_err().to_string().starts_with("--order:"));
    }

    #[test]
    fn many_channels_at_once_are_bitwise_the_single_channel_filters() {
        let sos = butter_bandpass(4, 8.0, 13.0, 128.0).unwrap();
        let xs: Vec<Vec<f64>> = (0..6)
            .map(|c| (0..700).map(|i| (((i * 7919 + c * 104_729) % 211) as f64 - 105.0) * 0.37).collect())
            .collect();
        let refs: Vec<&[f64]> = xs.iter().map(Vec::as_slice).collect();
        let zp = sosfiltfilt_many(&sos, &refs).unwrap();
        let ca = sosfilt_many(&sos, &refs);
        for c in 0..6 {
            let a = sosfiltfilt(&sos, &xs[c]).unwrap();
            assert!(a.iter().zip(&zp[c]).all(|(p, q)| p.to_bits() == q.to_bits()), "zero-phase channel {c}");
            let b = sosfilt(&sos, &xs[c]);
            assert!(b.iter().zip(&ca[c]).all(|(p, q)| p.to_bits() == q.to_bits()), "causal channel {c}");
        }
    }

    #[test]
    fn streaming_equals_block_filtering() {
        let sos = butter_bandpass(4, 8.0, 30.0, 128.0).unwrap();
        let x: Vec<f64> = (0..500).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect();
        let y = sosfilt(&sos, &x);
        let mut f = StreamingSos::new(sos);
        for (xi, yi) in x.iter().zip(&y) {
            assert_eq!(f.step(*xi), *yi);
        }
    }
}
