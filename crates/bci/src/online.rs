//! The causal online intention detector (spec §10): a decoder fitted once on training data
//! ([`DecoderModel::fit`]), then fed the EEG one sample at a time ([`OnlineDetector::push`]).
//!
//! Every `H` samples it compares the band power of the last `L` samples (the decoder's window
//! length) with a baseline of earlier, non-overlapping windows; when the strongest drop over the
//! channels (the ERD, %) reaches the threshold and the refractory time has passed, it classifies
//! the window with the decoder's CSP + LDA and emits a [`Detection`]. Nothing it outputs at sample
//! `n` depends on any sample after `n` (no look-ahead), which the crate's tests check bit for bit.

use crate::csp::{Csp, two_classes};
use crate::epochs::{band_pass, code_name, extract_epochs, round_half_up, select_channels, trials, window_samples};
use crate::error::{BciError, BciResult};
use crate::evaluate::DecoderSettings;
use crate::filter::{Sos, StreamingSos, butter_bandpass};
use crate::lda::Lda;
use crate::recording::Recording;

/// Which part of the training recording the decoder is fitted on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Training {
    /// Every cue of the two classes (the model sees the whole file).
    All,
    /// Samples before this time, s (`--train-until`).
    UntilS(f64),
    /// The first n trials of the two classes (the span up to the end of the n-th trial's window).
    FirstTrials(usize),
}

/// A decoder fitted on training data: causal band-pass, CSP and LDA (spec §10 "Model").
#[derive(Clone, Debug, PartialEq)]
pub struct DecoderModel {
    /// The settings it was fitted with.
    pub settings: DecoderSettings,
    /// Labels of the channels it uses, in order (a stream must provide the same labels).
    pub channel_labels: Vec<String>,
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// The band-pass.
    pub sos: Sos,
    /// Window offsets after the cue, samples `[w0, w1)`.
    pub window: (i64, i64),
    /// The spatial filters.
    pub csp: Csp,
    /// The classifier.
    pub lda: Lda,
    /// Trials it was fitted on.
    pub n_train_trials: usize,
    /// Samples of the training file it used (`round(T_tr·fs)` or all).
    pub n_train_samples: usize,
}

impl DecoderModel {
    /// Fits on `train` restricted to samples `n < round(T_tr·fs)` (`train_until_s`; all if
    /// `None`): causal band-pass from sample 0, epochs of every cue of the two classes whose
    /// window ends by then, CSP and LDA on all of them (no folds).
    pub fn fit(train: &Recording, s: &DecoderSettings, train_until_s: Option<f64>) -> BciResult<DecoderModel> {
        Self::fit_on(train, s, train_until_s.map_or(Training::All, Training::UntilS))
    }

    /// Fits on the part of `train` that `training` selects (spec §10 "Model"; for
    /// [`Training::FirstTrials`] the span ends with the last sample of the n-th trial's window).
    pub fn fit_on(train: &Recording, s: &DecoderSettings, training: Training) -> BciResult<DecoderModel> {
        let classes = two_classes(&s.classes)?;
        let chans = select_channels(train, s.channels.as_deref())?;
        let fs = train.common_rate_hz(&chans)?;
        let sos = butter_bandpass(s.order, s.band_hz.0, s.band_hz.1, fs)?;
        let len = train.n_samples(chans[0]);
        let w = window_samples(s.window_s, fs);
        let n_tr = match training {
            Training::UntilS(t) if !(t.is_finite() && t > 0.0) => {
                return Err(BciError::setting("--train-until", format!("expected a positive time, found {t}")));
            }
            Training::UntilS(t) => (round_half_up(t * fs).max(0) as usize).min(len),
            Training::All => len,
            Training::FirstTrials(n) => {
                let all = trials(train, &classes, fs);
                if n < 4 || n > all.len() {
                    return Err(BciError::setting(
                        "train_trials",
                        format!("expected 4 to {} (the trials of the two classes), found {n}", all.len()),
                    ));
                }
                ((all[n - 1].cue_sample + w.1).max(0) as usize).min(len)
            }
        };
        let tr: Vec<_> =
            trials(train, &classes, fs).into_iter().filter(|t| t.cue_sample + w.1 <= n_tr as i64).collect();
        for c in classes {
            let m = tr.iter().filter(|t| t.code == c).count();
            if m < 2 {
                return Err(BciError::data(
                    "decoder training",
                    format!(
                        "{}: {m} trial(s) of class {} ({c}) end before the training limit ({} s); at least 2 are needed",
                        train.source.display(),
                        code_name(c),
                        n_tr as f64 / fs
                    ),
                ));
            }
        }
        let y = band_pass(train, &chans, &sos, false, Some(n_tr))?;
        let epochs = extract_epochs(&y, &tr, w, fs)?;
        let idx: Vec<usize> = (0..epochs.n_trials()).collect();
        let csp = Csp::fit(&epochs, &idx, classes, s.csp_components)?;
        let rows: Vec<Vec<f64>> = idx.iter().map(|&i| csp.features(epochs.epoch(i), epochs.n_samples)).collect();
        let rr: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
        let labels: Vec<bool> = epochs.codes.iter().map(|&c| c == classes[1]).collect();
        let lda = Lda::fit(&rr, &labels, classes, s.shrinkage)?;
        Ok(DecoderModel {
            settings: s.clone(),
            channel_labels: chans.iter().map(|&c| train.channels[c].label.clone()).collect(),
            fs_hz: fs,
            sos,
            window: w,
            csp,
            lda,
            n_train_trials: epochs.n_trials(),
            n_train_samples: n_tr,
        })
    }

    /// The window length L, samples.
    pub fn window_len(&self) -> usize {
        (self.window.1 - self.window.0) as usize
    }

    /// The indices in `rec` of the model's channels (by label), checking the rate.
    pub fn channels_in(&self, rec: &Recording) -> BciResult<Vec<usize>> {
        let idx: Vec<usize> = self
            .channel_labels
            .iter()
            .map(|l| {
                rec.channels.iter().position(|c| &c.label == l).ok_or_else(|| {
                    BciError::setting(
                        "--eeg",
                        format!("{}: no channel labelled `{l}`, which the decoder uses", rec.source.display()),
                    )
                })
            })
            .collect::<BciResult<_>>()?;
        let fs = rec.common_rate_hz(&idx)?;
        if fs != self.fs_hz {
            return Err(BciError::setting(
                "--eeg",
                format!(
                    "{}: sampled at {fs} Hz, but the decoder was trained at {} Hz",
                    rec.source.display(),
                    self.fs_hz
                ),
            ));
        }
        Ok(idx)
    }
}

/// Settings of the detector (spec §10 "Sizes"; defaults as the command line's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetectorSettings {
    /// Update interval S, s (`--hop`, default 0.125).
    pub hop_s: f64,
    /// Baseline length BL, s (`--baseline-len`, default 3).
    pub baseline_len_s: f64,
    /// ERD threshold θ, % (`--threshold`, default −30).
    pub threshold_pct: f64,
    /// Refractory time RF, s (`--refractory`, default 6).
    pub refractory_s: f64,
}

impl Default for DetectorSettings {
    fn default() -> Self {
        DetectorSettings { hop_s: 0.125, baseline_len_s: 3.0, threshold_pct: -30.0, refractory_s: 6.0 }
    }
}

/// One detected intention.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// The sample n_m at which it was detected.
    pub sample: usize,
    /// `n_m/fs`, s.
    pub detected_s: f64,
    /// The decoded class code.
    pub class: u16,
    /// The LDA decision value d.
    pub decision: f64,
    /// The ERD statistic e(m), %.
    pub erd_pct: f64,
}

/// The streaming detector. Preallocated: [`OnlineDetector::push`] allocates nothing.
#[derive(Clone, Debug)]
pub struct OnlineDetector {
    model: DecoderModel,
    settings: DetectorSettings,
    filters: Vec<StreamingSos>,
    /// Last L filtered samples per channel, circular (`ring[c·L + (n mod L)]`).
    ring: Vec<f64>,
    /// Window powers of the last G + B updates per channel, circular by update index.
    powers: Vec<f64>,
    l: usize,
    h: usize,
    b: usize,
    g: usize,
    refractory: usize,
    n: usize,
    m: usize,
    last_detection: Option<usize>,
    last_erd_pct: Option<f64>,
    features: Vec<f64>,
}

impl OnlineDetector {
    /// A detector at sample 0 (zero filter state).
    pub fn new(model: DecoderModel, settings: DetectorSettings) -> BciResult<OnlineDetector> {
        let fs = model.fs_hz;
        let h = round_half_up(settings.hop_s * fs);
        if !(settings.hop_s.is_finite() && h >= 1) {
            return Err(BciError::setting(
                "--hop",
                format!("expected at least one sample (1/{fs} s), found {} s", settings.hop_s),
            ));
        }
        let b = round_half_up(settings.baseline_len_s / settings.hop_s);
        if !(settings.baseline_len_s.is_finite() && b >= 1) {
            return Err(BciError::setting(
                "--baseline-len",
                format!("expected at least one hop ({} s), found {} s", settings.hop_s, settings.baseline_len_s),
            ));
        }
        if !settings.threshold_pct.is_finite() {
            return Err(BciError::setting(
                "--threshold",
                format!("expected a number (%), found {}", settings.threshold_pct),
            ));
        }
        if !(settings.refractory_s.is_finite() && settings.refractory_s >= 0.0) {
            return Err(BciError::setting(
                "--refractory",
                format!("expected a time ≥ 0, found {}", settings.refractory_s),
            ));
        }
        let (h, b) = (h as usize, b as usize);
        let l = model.window_len();
        let g = l.div_ceil(h);
        let c = model.channel_labels.len();
        let k = model.csp.filters.len();
        Ok(OnlineDetector {
            filters: (0..c).map(|_| StreamingSos::new(model.sos.clone())).collect(),
            ring: vec![0.0; c * l],
            powers: vec![0.0; c * (g + b)],
            refractory: round_half_up(settings.refractory_s * fs).max(0) as usize,
            l,
            h,
            b,
            g,
            n: 0,
            m: 0,
            last_detection: None,
            last_erd_pct: None,
            features: vec![0.0; k],
            model,
            settings,
        })
    }

    /// The model.
    pub fn model(&self) -> &DecoderModel {
        &self.model
    }

    /// The settings.
    pub fn settings(&self) -> &DetectorSettings {
        &self.settings
    }

    /// The hop H, samples.
    pub fn hop_samples(&self) -> usize {
        self.h
    }

    /// Samples pushed so far.
    pub fn samples_seen(&self) -> usize {
        self.n
    }

    /// The ERD statistic e(m) of the latest update, % (`None` before the first baseline).
    pub fn last_erd_pct(&self) -> Option<f64> {
        self.last_erd_pct
    }

    /// Feeds sample n (one value per model channel, in model order); returns the detection made
    /// at this sample, if any.
    pub fn push(&mut self, x: &[f64]) -> Option<Detection> {
        debug_assert_eq!(x.len(), self.filters.len());
        let n = self.n;
        let l = self.l;
        let slot = n % l;
        for (c, (f, &v)) in self.filters.iter_mut().zip(x).enumerate() {
            self.ring[c * l + slot] = f.step(v);
        }
        self.n += 1;
        if n + 1 < l || (n + 1 - l) % self.h != 0 {
            return None;
        }
        // update m at n_m = L − 1 + m·H
        let m = self.m;
        self.m += 1;
        let nc = self.filters.len();
        let span = self.g + self.b;
        let mut e = f64::INFINITY;
        let has_baseline = m + 1 >= self.g + self.b;
        for c in 0..nc {
            // oldest to newest: samples n − L + 1 … n
            let ring = &self.ring[c * l..(c + 1) * l];
            let mut acc = 0.0;
            for v in ring[slot + 1..].iter().chain(&ring[..=slot]) {
                acc += v * v;
            }
            let p = acc / l as f64;
            self.powers[c * span + m % span] = p;
            if has_baseline {
                let mut s = 0.0;
                for mm in (m + 1 - self.g - self.b)..=(m - self.g) {
                    s += self.powers[c * span + mm % span];
                }
                let base = s / self.b as f64;
                e = e.min(100.0 * (p - base) / base);
            }
        }
        if !has_baseline {
            return None;
        }
        self.last_erd_pct = Some(e);
        let refractory_ok = self.last_detection.is_none_or(|last| n - last >= self.refractory);
        if !(e <= self.settings.threshold_pct && refractory_ok) {
            return None;
        }
        self.last_detection = Some(n);
        // classify the window ending at n
        let csp = &self.model.csp;
        for (k, w) in csp.filters.iter().enumerate() {
            let mut acc = 0.0;
            for idx in (slot + 1..l).chain(0..=slot) {
                let mut y = 0.0;
                for (c, wc) in w.iter().enumerate() {
                    y += wc * self.ring[c * l + idx];
                }
                acc += y * y;
            }
            self.features[k] = (acc / l as f64).ln();
        }
        let d = self.model.lda.decision(&self.features);
        Some(Detection {
            sample: n,
            detected_s: n as f64 / self.model.fs_hz,
            class: self.model.lda.class_of(d),
            decision: d,
            erd_pct: e,
        })
    }
}

/// Runs the detector over `rec` (the model's channels, by label) up to `stop_s` (samples
/// `n < round(T·fs)`; all if `None`) and returns the detections (`exoloop bci online`).
pub fn detect(
    model: &DecoderModel,
    settings: DetectorSettings,
    rec: &Recording,
    stop_s: Option<f64>,
) -> BciResult<Vec<Detection>> {
    let idx = model.channels_in(rec)?;
    let len = idx.iter().map(|&c| rec.n_samples(c)).min().unwrap_or(0);
    let l_eff = match stop_s {
        Some(t) if !t.is_finite() || t < 0.0 => {
            return Err(BciError::setting("--stop-s", format!("expected a time ≥ 0, found {t}")));
        }
        Some(t) => (round_half_up(t * model.fs_hz).max(0) as usize).min(len),
        None => len,
    };
    let mut det = OnlineDetector::new(model.clone(), settings)?;
    let mut x = vec![0.0; idx.len()];
    let mut out = Vec::new();
    for n in 0..l_eff {
        for (v, &c) in x.iter_mut().zip(&idx) {
            *v = rec.data[c][n];
        }
        if let Some(d) = det.push(&x) {
            out.push(d);
        }
    }
    Ok(out)
}

/// A detection set against the cues: which cue (if any) it followed, how late, and whether it
/// decoded that cue's class.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetectionOutcome {
    /// The detection.
    pub detection: Detection,
    /// The latest cue at or before it within the window: (index into the cues, latency s).
    pub after_cue: Option<(usize, f64)>,
    /// Whether its class is that cue's class (`None` when it follows no cue).
    pub correct: Option<bool>,
}

/// Detections against cues (spec §13.3's counts): how many, how many within `window_s` after a
/// cue, their latencies and how many of those decoded the cue's class.
#[derive(Clone, Debug, PartialEq)]
pub struct CueSummary {
    /// Every detection with its cue.
    pub outcomes: Vec<DetectionOutcome>,
    /// Detections within the window after a cue.
    pub n_after_cue: usize,
    /// Of those, how many decoded the cue's class.
    pub n_correct: usize,
    /// Detections elsewhere (false alarms).
    pub n_elsewhere: usize,
    /// Cues followed by at least one detection within the window.
    pub n_cues_detected: usize,
    /// Median latency of the detections after cues, s (`None` if there are none).
    pub median_latency_s: Option<f64>,
}

/// Sets `detections` against `cues` (onset s, code; in time order): each detection is
/// attributed to the latest cue at or before it if it lies within `window_s` of it.
pub fn match_cues(detections: &[Detection], cues: &[(f64, u16)], window_s: f64) -> CueSummary {
    let mut outcomes = Vec::with_capacity(detections.len());
    let mut lat = Vec::new();
    let mut detected = vec![false; cues.len()];
    let mut n_correct = 0;
    for d in detections {
        let k = cues.partition_point(|(c, _)| *c <= d.detected_s);
        let after = k.checked_sub(1).map(|i| (i, d.detected_s - cues[i].0)).filter(|(_, l)| *l <= window_s);
        let correct = after.map(|(i, _)| d.class == cues[i].1);
        if let Some((i, l)) = after {
            lat.push(l);
            detected[i] = true;
            if correct == Some(true) {
                n_correct += 1;
            }
        }
        outcomes.push(DetectionOutcome { detection: *d, after_cue: after, correct });
    }
    lat.sort_by(f64::total_cmp);
    let median_latency_s = match lat.len() {
        0 => None,
        n if n % 2 == 1 => Some(lat[n / 2]),
        n => Some((lat[n / 2 - 1] + lat[n / 2]) / 2.0),
    };
    CueSummary {
        n_after_cue: lat.len(),
        n_correct,
        n_elsewhere: detections.len() - lat.len(),
        n_cues_detected: detected.iter().filter(|&&b| b).count(),
        median_latency_s,
        outcomes,
    }
}
