//! ERD/ERS time courses (spec §6.2): trial-averaged band power, smoothed with a centred moving
//! average, relative to a baseline window, in %. Negative = event-related desynchronisation.
//!
//! G. Pfurtscheller & F. H. Lopes da Silva, "Event-related EEG/MEG synchronization and
//! desynchronization: basic principles", Clin. Neurophysiol. 110:1842 (1999),
//! doi:10.1016/S1388-2457(99)00141-8.

use crate::epochs::{band_pass, code_name, round_half_up, select_channels, trials, window_samples};
use crate::error::{BciError, BciResult};
use crate::filter::butter_bandpass;
use crate::recording::Recording;

/// Settings of [`erd_time_course`] (the flags of `exoloop bci erd`).
#[derive(Clone, Debug, PartialEq)]
pub struct ErdSettings {
    /// Event codes of the classes, in output order (`--classes`).
    pub classes: Vec<u16>,
    /// Band, Hz (`--band LO,HI`).
    pub band_hz: (f64, f64),
    /// Butterworth order N (`--order`, default 4).
    pub order: usize,
    /// Baseline window relative to the cue, s (`--baseline B0,B1`).
    pub baseline_s: (f64, f64),
    /// Output span relative to the cue, s (`--span`; default B0 to the shortest cue duration).
    pub span_s: Option<(f64, f64)>,
    /// Channel labels (`--channels`; default the EEG channels, §3).
    pub channels: Option<Vec<String>>,
}

/// One ERD curve: a class and a channel.
#[derive(Clone, Debug, PartialEq)]
pub struct ErdColumn {
    /// The class code.
    pub code: u16,
    /// The channel label.
    pub channel: String,
    /// ERD(n), % (one per output row).
    pub erd_pct: Vec<f64>,
}

impl ErdColumn {
    /// The CSV column name `0x%04X_<label>`.
    pub fn name(&self) -> String {
        format!("{}_{}", code_name(self.code), self.channel)
    }
}

/// ERD time courses: a time axis relative to the cue and one column per class and channel.
#[derive(Clone, Debug, PartialEq)]
pub struct ErdCurves {
    /// `n/fs` of each row, s.
    pub time_s: Vec<f64>,
    /// Columns: for each class in `classes` order, each channel in selection order.
    pub columns: Vec<ErdColumn>,
    /// Trials per class (same order as `classes`).
    pub trials_per_class: Vec<usize>,
}

/// Computes the ERD/ERS time courses of `rec` (spec §6.2).
pub fn erd_time_course(rec: &Recording, s: &ErdSettings) -> BciResult<ErdCurves> {
    if s.classes.is_empty() {
        return Err(BciError::setting("--classes", "expected at least one event code, found none"));
    }
    let chans = select_channels(rec, s.channels.as_deref())?;
    let fs = rec.common_rate_hz(&chans)?;
    let sos = butter_bandpass(s.order, s.band_hz.0, s.band_hz.1, fs)?;
    let all = trials(rec, &s.classes, fs);
    for &c in &s.classes {
        if !all.iter().any(|t| t.code == c) {
            return Err(BciError::setting(
                "--classes",
                format!("{}: no event with code {} ({c})", rec.source.display(), code_name(c)),
            ));
        }
    }
    let (b0, b1) = window_samples(s.baseline_s, fs);
    if b1 <= b0 {
        return Err(BciError::setting(
            "--baseline",
            format!("expected B0 < B1 by at least one sample, found {:?}", s.baseline_s),
        ));
    }
    let (t0, t1) = match s.span_s {
        Some(sp) => window_samples(sp, fs),
        None => {
            let d = all.iter().map(|t| t.duration_s).fold(f64::INFINITY, f64::min);
            if d <= 0.0 {
                return Err(BciError::setting(
                    "--span",
                    "the selected cues have no duration (0 s), so the span must be given as --span T0,T1",
                ));
            }
            (b0, round_half_up(d * fs))
        }
    };
    if t1 <= t0 {
        return Err(BciError::setting(
            "--span",
            format!("expected T0 < T1 by at least one sample, found offsets {t0}..{t1}"),
        ));
    }
    let h = round_half_up(fs / 8.0);
    let m = (2 * h + 1) as f64;
    // Q is needed on [lo - h, hi + h) of the union of the baseline and the span
    let lo = t0.min(b0) - h;
    let hi = t1.max(b1) + h;
    let y = band_pass(rec, &chans, &sos, true, None)?;
    let len = y[0].len() as i64;
    let mut columns = Vec::new();
    let mut per_class = Vec::new();
    for &code in &s.classes {
        let tc: Vec<_> = all.iter().filter(|t| t.code == code).collect();
        per_class.push(tc.len());
        for t in &tc {
            if t.cue_sample + lo < 0 || t.cue_sample + hi > len {
                return Err(BciError::data(
                    "ERD",
                    format!(
                        "cue {} at {} s: samples {}..{} (span, baseline and smoothing) fall outside the recording's 0..{len}",
                        code_name(code),
                        t.cue_s(fs),
                        t.cue_sample + lo,
                        t.cue_sample + hi
                    ),
                ));
            }
        }
        for (ci, &ch) in chans.iter().enumerate() {
            let yc = &y[ci];
            let q: Vec<f64> = (lo..hi)
                .map(|n| {
                    let mut acc = 0.0;
                    for t in &tc {
                        let v = yc[(t.cue_sample + n) as usize];
                        acc += v * v;
                    }
                    acc / tc.len() as f64
                })
                .collect();
            let p = |n: i64| -> f64 {
                let i = (n - lo) as usize;
                q[i - h as usize..=i + h as usize].iter().sum::<f64>() / m
            };
            let r = (b0..b1).map(p).sum::<f64>() / (b1 - b0) as f64;
            let erd_pct = (t0..t1).map(|n| 100.0 * (p(n) - r) / r).collect();
            columns.push(ErdColumn { code, channel: rec.channels[ch].label.clone(), erd_pct });
        }
    }
    Ok(ErdCurves { time_s: (t0..t1).map(|n| n as f64 / fs).collect(), columns, trials_per_class: per_class })
}

/// ERD/ERS time-frequency maps: [`erd_time_course`] in each of several bands.
#[derive(Clone, Debug, PartialEq)]
pub struct ErdMap {
    /// Row times relative to the cue, s.
    pub time_s: Vec<f64>,
    /// The bands, Hz (map rows).
    pub bands_hz: Vec<(f64, f64)>,
    /// One panel per class and channel (the columns of [`ErdCurves`], in that order): ERD %,
    /// `erd_pct[band][time]`.
    pub panels: Vec<ErdPanel>,
}

/// One class and channel of an [`ErdMap`].
#[derive(Clone, Debug, PartialEq)]
pub struct ErdPanel {
    /// The class code.
    pub code: u16,
    /// The channel label.
    pub channel: String,
    /// ERD %, one row per band.
    pub erd_pct: Vec<Vec<f64>>,
}

/// Time-frequency ERD/ERS maps (baseline-normalised per band) over `bands_hz`, with the other
/// settings of `s` (its `band_hz` is ignored).
pub fn erd_map(rec: &Recording, s: &ErdSettings, bands_hz: &[(f64, f64)]) -> BciResult<ErdMap> {
    if bands_hz.is_empty() {
        return Err(BciError::setting("bands", "expected at least one band, found none"));
    }
    let mut panels: Vec<ErdPanel> = Vec::new();
    let mut time_s = Vec::new();
    for (b, &band) in bands_hz.iter().enumerate() {
        let c = erd_time_course(rec, &ErdSettings { band_hz: band, ..s.clone() })?;
        if b == 0 {
            time_s = c.time_s;
            panels = c
                .columns
                .iter()
                .map(|col| ErdPanel { code: col.code, channel: col.channel.clone(), erd_pct: Vec::new() })
                .collect();
        }
        for (p, col) in panels.iter_mut().zip(c.columns) {
            p.erd_pct.push(col.erd_pct);
        }
    }
    Ok(ErdMap { time_s, bands_hz: bands_hz.to_vec(), panels })
}
