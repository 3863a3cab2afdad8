//! The brain-computer interface as a reference source: `[reference] kind = "bci"`.
//!
//! [`BciSource`] wraps [`exo_bci::intention::IntentionReference`] (an online detector streaming a
//! recorded EEG up to the time it is asked about, its detections turned into minimum-jerk
//! movements to each class's target) as a [`TrajectorySource`]. Its [`bci_probes`] add the
//! EEG-derived columns to the outputs: the detector's ERD statistic, the intention events (class
//! and decision of the latest detection, a count) and the true cue shown at each time. The cues
//! are the recording's labels; the detector never reads them.

use crate::probe::Probe;
use crate::reference::{RefSample, TrajectorySource};
use exo_bci::intention::{Cue, IntentionReference, Movement};
use exo_bci::online::Detection;
use std::sync::{Arc, Mutex};

/// What the probes read from the source at the latest sample time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BciTap {
    /// The detector's latest ERD statistic e(m), % (0 before its first baseline).
    pub erd_pct: f64,
    /// Class code of the latest detection (0 before the first).
    pub class: f64,
    /// Its LDA decision value (0 before the first).
    pub decision: f64,
    /// Detections so far.
    pub detections: f64,
    /// Code of the true cue shown at the sample time (0 when none).
    pub cue: f64,
}

/// The EEG-driven reference of one coordinate, with a tap its probes read.
pub struct BciSource {
    inner: IntentionReference,
    tap: Arc<Mutex<BciTap>>,
}

impl BciSource {
    /// Wraps a built intention reference.
    pub fn new(inner: IntentionReference) -> Self {
        Self { inner, tap: Arc::new(Mutex::new(BciTap::default())) }
    }

    /// The shared tap (for [`bci_probes`]).
    pub fn tap(&self) -> Arc<Mutex<BciTap>> {
        Arc::clone(&self.tap)
    }

    /// The wrapped reference (detections, movements, cues).
    pub fn inner(&self) -> &IntentionReference {
        &self.inner
    }
}

impl TrajectorySource for BciSource {
    fn sample(&mut self, t_s: f64) -> RefSample {
        let r = self.inner.sample(t_s);
        let last = self.inner.last_detection();
        let tap = BciTap {
            erd_pct: self.inner.last_erd_pct().unwrap_or(0.0),
            class: last.map_or(0.0, |d| d.class as f64),
            decision: last.map_or(0.0, |d| d.decision),
            detections: self.inner.detections().len() as f64,
            cue: self.inner.cue_at(t_s).map_or(0.0, f64::from),
        };
        if let Ok(mut t) = self.tap.lock() {
            *t = tap;
        }
        RefSample { q: r.q, qd: r.qd, qdd: r.qdd }
    }
    fn duration_s(&self) -> f64 {
        self.inner.duration_s()
    }
    fn reset(&mut self) {
        self.inner.reset();
        if let Ok(mut t) = self.tap.lock() {
            *t = BciTap::default();
        }
    }
}

/// The EEG-derived output columns of a BCI-driven coordinate `coord` (its reference is the
/// standard `q_ref` / `<coord>_ref` column): `bci_erd_pct`, `bci_class`, `bci_decision`,
/// `bci_detections`, `bci_cue` (prefixed `<coord>_` for a coordinate other than the first).
pub fn bci_probes(tap: &Arc<Mutex<BciTap>>, prefix: &str) -> Vec<Probe> {
    let read = |tap: &Arc<Mutex<BciTap>>, f: fn(&BciTap) -> f64| {
        let tap = Arc::clone(tap);
        move |_: &crate::probe::ProbeContext| tap.lock().map_or(0.0, |t| f(&t))
    };
    vec![
        Probe::new(format!("{prefix}bci_erd_pct"), "%", "EEG band-power change (ERD)", read(tap, |t| t.erd_pct)),
        Probe::new(
            format!("{prefix}bci_class"),
            "code",
            "Decoded intention (latest detection)",
            read(tap, |t| t.class),
        ),
        Probe::new(format!("{prefix}bci_decision"), "", "Decoder decision value", read(tap, |t| t.decision)),
        Probe::new(format!("{prefix}bci_detections"), "count", "Intention events so far", read(tap, |t| t.detections)),
        Probe::new(format!("{prefix}bci_cue"), "code", "True cue shown", read(tap, |t| t.cue)),
    ]
}

/// One intention event against its true cue (a row of the events table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntentionEvent {
    /// The detection.
    pub detection: Detection,
    /// The movement it started (none if it came after the run's end plus the latency).
    pub movement: Option<Movement>,
    /// The latest cue at or before the detection, if the detection lies within its window.
    pub cue: Option<Cue>,
}

/// The source's intention events with their cues (a detection belongs to the latest cue at or
/// before it when within `window_s` of its onset).
pub fn intention_events(src: &IntentionReference, window_s: f64) -> Vec<IntentionEvent> {
    let cues = src.cues();
    src.detections()
        .iter()
        .map(|d| {
            let k = cues.partition_point(|c| c.onset_s <= d.detected_s);
            let cue = k.checked_sub(1).map(|i| cues[i]).filter(|c| d.detected_s - c.onset_s <= window_s);
            let movement = src.movements().iter().find(|m| m.detection.sample == d.sample).copied();
            IntentionEvent { detection: *d, movement, cue }
        })
        .collect()
}
