//! From detected intentions to a reference motion (the BCI module of Sambhav et al. 2022,
//! Front. Robot. AI 9:768841, doi:10.3389/frobt.2022.768841, made real): each detection of class
//! c starts, after a latency, a minimum-jerk movement from the current reference to c's target.
//!
//! [`IntentionReference::sample`] answers "what is the reference at time t?" using only the EEG
//! samples `n ≤ t·fs`: it streams the recording into an [`OnlineDetector`] up to t and no further,
//! so a loop that wraps it as its reference source never sees the future.
//!
//! A movement starting at `t0` from the reference's current position, speed and acceleration
//! `(q0, v0, a0)` reaches the target `q1` at rest after `T` s along the quintic that minimises the
//! integrated squared jerk for those boundary conditions (Flash & Hogan 1985, J. Neurosci. 5:1688,
//! doi:10.1523/JNEUROSCI.05-07-01688.1985); from rest it is `q0 + (q1 − q0)(10s³ − 15s⁴ + 6s⁵)`.
//! A new detection interrupts a movement in progress smoothly (continuous q, q̇, q̈).

use crate::error::{BciError, BciResult};
use crate::online::{DecoderModel, Detection, DetectorSettings, OnlineDetector};
use crate::recording::Recording;

/// The target of one class (the class-to-motion mapping).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassTarget {
    /// The class code.
    pub code: u16,
    /// The coordinate value the class moves to (rad or m).
    pub target: f64,
}

/// Settings of the intention-to-reference generator.
#[derive(Clone, Debug, PartialEq)]
pub struct IntentionSettings {
    /// The reference before the first movement (rad or m).
    pub initial_q: f64,
    /// One target per decoder class.
    pub targets: Vec<ClassTarget>,
    /// Delay from a detection to the start of its movement, s (≥ 0).
    pub latency_s: f64,
    /// Duration of each movement, s (> 0).
    pub movement_duration_s: f64,
}

/// A reference sample: value, speed and acceleration (rad, rad/s, rad/s² or m, m/s, m/s²).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceSample {
    /// Value.
    pub q: f64,
    /// Speed.
    pub qd: f64,
    /// Acceleration.
    pub qdd: f64,
}

/// One movement started by a detection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Movement {
    /// The detection that started it.
    pub detection: Detection,
    /// Start time t0 = detection time + latency, s.
    pub start_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Start state (q0, v0, a0).
    pub from: ReferenceSample,
    /// Target q1 (reached at rest).
    pub target: f64,
    /// Polynomial coefficients c0..c5 in τ = t − t0.
    coef: [f64; 6],
}

impl Movement {
    fn new(detection: Detection, start_s: f64, duration_s: f64, from: ReferenceSample, target: f64) -> Movement {
        let (q0, v0, a0, q1, t) = (from.q, from.qd, from.qdd, target, duration_s);
        let (t2, t3) = (t * t, t * t * t);
        let coef = [
            q0,
            v0,
            a0 / 2.0,
            (20.0 * (q1 - q0) - 12.0 * v0 * t - 3.0 * a0 * t2) / (2.0 * t3),
            (30.0 * (q0 - q1) + 16.0 * v0 * t + 3.0 * a0 * t2) / (2.0 * t3 * t),
            (12.0 * (q1 - q0) - 6.0 * v0 * t - a0 * t2) / (2.0 * t3 * t2),
        ];
        Movement { detection, start_s, duration_s, from, target, coef }
    }

    /// The movement's reference at `t_s` (≥ start; held at the target after the end).
    pub fn at(&self, t_s: f64) -> ReferenceSample {
        let tau = t_s - self.start_s;
        if tau >= self.duration_s {
            return ReferenceSample { q: self.target, qd: 0.0, qdd: 0.0 };
        }
        let c = &self.coef;
        ReferenceSample {
            q: c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5])))),
            qd: c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5]))),
            qdd: 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5])),
        }
    }
}

/// The EEG-driven reference source: an online detector over a recording, and the movements its
/// detections start. Streaming: [`IntentionReference::sample`] consumes EEG up to the asked time.
#[derive(Clone, Debug)]
pub struct IntentionReference {
    detector: OnlineDetector,
    /// The detector as built (for [`IntentionReference::reset`]).
    initial: OnlineDetector,
    /// The model's channels of the stream, sample-major would copy; kept per channel.
    eeg: Vec<Vec<f64>>,
    fs_hz: f64,
    next_sample: usize,
    settings: IntentionSettings,
    detections: Vec<Detection>,
    movements: Vec<Movement>,
    pending: std::collections::VecDeque<Detection>,
    frame: Vec<f64>,
    duration_s: f64,
    cues: Vec<Cue>,
}

/// A true cue of the recording (an event of one of the decoder's classes): a label the outputs
/// set the detections against; the detector never reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cue {
    /// Onset, s.
    pub onset_s: f64,
    /// Duration, s (0 if the file gives none).
    pub duration_s: f64,
    /// The class code.
    pub code: u16,
}

impl IntentionReference {
    /// A generator streaming `eeg` (the model's channels, by label) through a detector.
    pub fn new(
        model: DecoderModel,
        detector: DetectorSettings,
        eeg: &Recording,
        settings: IntentionSettings,
    ) -> BciResult<Self> {
        let idx = model.channels_in(eeg)?;
        for c in model.lda.classes {
            if !settings.targets.iter().any(|t| t.code == c) {
                return Err(BciError::setting(
                    "targets",
                    format!(
                        "the decoder's class {} ({c}) has no target in the class-to-motion mapping",
                        crate::epochs::code_name(c)
                    ),
                ));
            }
        }
        if !(settings.latency_s.is_finite() && settings.latency_s >= 0.0) {
            return Err(BciError::setting(
                "latency_s",
                format!("expected a delay ≥ 0 s, found {}", settings.latency_s),
            ));
        }
        if !(settings.movement_duration_s.is_finite() && settings.movement_duration_s > 0.0) {
            return Err(BciError::setting(
                "movement_duration_s",
                format!("expected a duration > 0 s, found {}", settings.movement_duration_s),
            ));
        }
        let fs_hz = model.fs_hz;
        let classes = model.lda.classes;
        let cues = crate::epochs::trials(eeg, &classes, fs_hz)
            .iter()
            .map(|t| Cue { onset_s: t.onset_s, duration_s: t.duration_s, code: t.code })
            .collect();
        let data: Vec<Vec<f64>> = idx.iter().map(|&c| eeg.data[c].clone()).collect();
        let len = data.iter().map(Vec::len).min().unwrap_or(0);
        let c = data.len();
        let detector = OnlineDetector::new(model, detector)?;
        // at most one detection per update: reserve so that sampling never allocates
        let cap = len / detector.hop_samples() + 1;
        Ok(IntentionReference {
            initial: detector.clone(),
            detector,
            eeg: data,
            fs_hz,
            next_sample: 0,
            settings,
            detections: Vec::with_capacity(cap),
            movements: Vec::with_capacity(cap),
            pending: std::collections::VecDeque::with_capacity(cap),
            frame: vec![0.0; c],
            duration_s: len as f64 / fs_hz,
            cues,
        })
    }

    /// The recording's length, s (samples/fs): how long the reference is driven by EEG.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The recording's cues of the decoder's classes, in time order (labels for the outputs).
    pub fn cues(&self) -> &[Cue] {
        &self.cues
    }

    /// The code of the cue shown at `t_s` (onset ≤ t < onset + duration), if any.
    pub fn cue_at(&self, t_s: f64) -> Option<u16> {
        let k = self.cues.partition_point(|c| c.onset_s <= t_s);
        k.checked_sub(1).map(|i| self.cues[i]).filter(|c| t_s < c.onset_s + c.duration_s).map(|c| c.code)
    }

    /// The latest detection at or before the latest time asked about.
    pub fn last_detection(&self) -> Option<&Detection> {
        self.detections.last()
    }

    /// Detections so far (those at samples ≤ the latest time asked about).
    pub fn detections(&self) -> &[Detection] {
        &self.detections
    }

    /// Movements started so far.
    pub fn movements(&self) -> &[Movement] {
        &self.movements
    }

    /// The settings.
    pub fn settings(&self) -> &IntentionSettings {
        &self.settings
    }

    /// The detector's latest ERD statistic, % (`None` before its first baseline).
    pub fn last_erd_pct(&self) -> Option<f64> {
        self.detector.last_erd_pct()
    }

    /// Back to time 0: the detector at zero state, no detections or movements (capacity kept).
    pub fn reset(&mut self) {
        self.detector.clone_from(&self.initial);
        self.next_sample = 0;
        self.detections.clear();
        self.movements.clear();
        self.pending.clear();
    }

    /// The reference at `t_s`, from EEG samples `n ≤ t_s·fs` only. Times may be asked in any
    /// order: asking about an earlier time returns what was (and would have been) output then.
    pub fn sample(&mut self, t_s: f64) -> ReferenceSample {
        // stream the EEG up to t
        let len = self.eeg.first().map_or(0, Vec::len);
        while self.next_sample < len && (self.next_sample as f64) / self.fs_hz <= t_s {
            let n = self.next_sample;
            for (v, ch) in self.frame.iter_mut().zip(&self.eeg) {
                *v = ch[n];
            }
            if let Some(d) = self.detector.push(&self.frame) {
                self.detections.push(d);
                self.pending.push_back(d);
            }
            self.next_sample += 1;
        }
        // start the movements whose start time has come
        while let Some(d) = self.pending.front().copied() {
            let start = d.detected_s + self.settings.latency_s;
            if start > t_s {
                break;
            }
            self.pending.pop_front();
            let from = self.value_at(start);
            let target = self.settings.targets.iter().find(|t| t.code == d.class).map_or(from.q, |t| t.target);
            self.movements.push(Movement::new(d, start, self.settings.movement_duration_s, from, target));
        }
        self.value_at(t_s)
    }

    fn value_at(&self, t_s: f64) -> ReferenceSample {
        let k = self.movements.partition_point(|m| m.start_s <= t_s);
        if k == 0 {
            ReferenceSample { q: self.settings.initial_q, qd: 0.0, qdd: 0.0 }
        } else {
            self.movements[k - 1].at(t_s)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_rest_it_is_the_classic_minimum_jerk() {
        let d = Detection { sample: 0, detected_s: 0.0, class: 1, decision: 0.0, erd_pct: 0.0 };
        let m = Movement::new(d, 1.0, 2.0, ReferenceSample { q: 0.5, qd: 0.0, qdd: 0.0 }, 1.5);
        for i in 0..=20 {
            let s = i as f64 / 20.0;
            let r = m.at(1.0 + 2.0 * s);
            let q = 0.5 + (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
            assert!((r.q - q).abs() < 1e-14, "{s}: {} vs {q}", r.q);
        }
        let end = m.at(3.0 - 1e-12);
        assert!((end.q - 1.5).abs() < 1e-10 && end.qd.abs() < 1e-9 && end.qdd.abs() < 1e-8);
    }

    #[test]
    fn interrupting_keeps_position_speed_and_acceleration() {
        let d = Detection { sample: 0, detected_s: 0.0, class: 1, decision: 0.0, erd_pct: 0.0 };
        let m1 = Movement::new(d, 0.0, 1.0, ReferenceSample { q: 0.0, qd: 0.0, qdd: 0.0 }, 1.0);
        let mid = m1.at(0.3);
        let m2 = Movement::new(d, 0.3, 1.0, mid, -1.0);
        let s = m2.at(0.3);
        assert!((s.q - mid.q).abs() < 1e-15 && (s.qd - mid.qd).abs() < 1e-15 && (s.qdd - mid.qdd).abs() < 1e-15);
        let e = m2.at(1.3 - 1e-9);
        assert!((e.q + 1.0).abs() < 1e-8 && e.qd.abs() < 1e-6);
    }
}
