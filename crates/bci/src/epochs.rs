//! Channel selection (spec §3), trials around event codes and epochs (§6.1), and the sample
//! conventions (§0): round half up, half-open windows `[A, B)` relative to an anchor sample.

use crate::error::{BciError, BciResult};
use crate::filter::{Sos, sosfilt_many, sosfiltfilt_many};
use crate::recording::Recording;

/// `⌊x + 0.5⌋` (round half up, spec §0).
pub fn round_half_up(x: f64) -> i64 {
    (x + 0.5).floor() as i64
}

/// The sample offsets `round(A·fs) .. round(B·fs)` of a window `[A, B)` in seconds.
pub fn window_samples(window_s: (f64, f64), fs_hz: f64) -> (i64, i64) {
    (round_half_up(window_s.0 * fs_hz), round_half_up(window_s.1 * fs_hz))
}

/// Parses an event code written as `0x0306` (hex) or `774` (decimal).
pub fn parse_code(s: &str) -> Option<u16> {
    let t = s.trim();
    match t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        Some(h) if !h.is_empty() => u16::from_str_radix(h, 16).ok(),
        Some(_) => None,
        None if !t.is_empty() && t.bytes().all(|c| c.is_ascii_digit()) => t.parse().ok(),
        None => None,
    }
}

/// The column-name form of a code: `0x` and 4 upper-case hex digits (`0x030C`).
pub fn code_name(code: u16) -> String {
    format!("0x{code:04X}")
}

/// The channels the `bci` commands use (spec §3): the labels given (exact matches, in the order
/// given), else those whose lower-cased label starts with `eeg` (file order), else all channels.
pub fn select_channels(rec: &Recording, labels: Option<&[String]>) -> BciResult<Vec<usize>> {
    if let Some(labels) = labels {
        if labels.is_empty() {
            return Err(BciError::setting("--channels", "expected at least one channel label, found none"));
        }
        let mut out = Vec::with_capacity(labels.len());
        for l in labels {
            let i = rec.channels.iter().position(|c| &c.label == l).ok_or_else(|| {
                BciError::setting(
                    "--channels",
                    format!(
                        "{}: no channel labelled `{l}` (it has: {})",
                        rec.source.display(),
                        rec.channels.iter().map(|c| format!("`{}`", c.label)).collect::<Vec<_>>().join(", ")
                    ),
                )
            })?;
            if out.contains(&i) {
                return Err(BciError::setting("--channels", format!("channel `{l}` is given twice")));
            }
            out.push(i);
        }
        return Ok(out);
    }
    let eeg: Vec<usize> =
        (0..rec.channels.len()).filter(|&i| rec.channels[i].label.to_lowercase().starts_with("eeg")).collect();
    Ok(if eeg.is_empty() { (0..rec.channels.len()).collect() } else { eeg })
}

/// A cue of one of the chosen classes.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// Index of the event in the recording's table.
    pub event_index: usize,
    /// Its code.
    pub code: u16,
    /// Its onset, s.
    pub onset_s: f64,
    /// Its duration, s (§1.5).
    pub duration_s: f64,
    /// The cue sample `s_i = round(onset_s·fs)`.
    pub cue_sample: i64,
}

impl Trial {
    /// `s_i/fs`, s.
    pub fn cue_s(&self, fs_hz: f64) -> f64 {
        self.cue_sample as f64 / fs_hz
    }
}

/// The trials (spec §6.1): events whose code is one of `classes`, sorted by onset (stable).
pub fn trials(rec: &Recording, classes: &[u16], fs_hz: f64) -> Vec<Trial> {
    let mut t: Vec<Trial> = rec
        .events
        .iter()
        .enumerate()
        .filter_map(|(i, e)| {
            let code = e.code?;
            classes.contains(&code).then(|| Trial {
                event_index: i,
                code,
                onset_s: e.onset_s,
                duration_s: e.duration_s,
                cue_sample: round_half_up(e.onset_s * fs_hz),
            })
        })
        .collect();
    t.sort_by(|a, b| a.onset_s.total_cmp(&b.onset_s));
    t
}

/// Band-passes the channels `chans` of `rec`: zero-phase over each whole channel (spec §5.3) or
/// causal from a zero state at sample 0 (§5.1), over the first `n` samples (all if `None`).
pub fn band_pass(
    rec: &Recording,
    chans: &[usize],
    sos: &Sos,
    zero_phase: bool,
    n: Option<usize>,
) -> BciResult<Vec<Vec<f64>>> {
    let xs: Vec<&[f64]> =
        chans.iter().map(|&c| &rec.data[c][..n.unwrap_or(rec.data[c].len()).min(rec.data[c].len())]).collect();
    if zero_phase { sosfiltfilt_many(sos, &xs) } else { Ok(sosfilt_many(sos, &xs)) }
}

/// Epochs of several trials: `data[(trial·C + channel)·T + t]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Epochs {
    /// Channels per epoch, C.
    pub n_channels: usize,
    /// Samples per epoch, T.
    pub n_samples: usize,
    /// The codes of the trials, in trial order.
    pub codes: Vec<u16>,
    /// The samples, trial-major, then channel, then time.
    pub data: Vec<f64>,
}

impl Epochs {
    /// Number of trials.
    pub fn n_trials(&self) -> usize {
        self.codes.len()
    }
    /// Epoch `i` as C rows of T samples.
    pub fn epoch(&self, i: usize) -> &[f64] {
        let len = self.n_channels * self.n_samples;
        &self.data[i * len..(i + 1) * len]
    }
}

/// Cuts the epochs `s_i + n, n ∈ [w.0, w.1)` of each trial out of `signals` (one per channel).
/// An epoch that does not lie wholly inside the signals is an error naming the trial.
pub fn extract_epochs(signals: &[Vec<f64>], trials: &[Trial], w: (i64, i64), fs_hz: f64) -> BciResult<Epochs> {
    if w.1 <= w.0 {
        return Err(BciError::setting(
            "--window",
            format!("expected W0 < W1 by at least one sample, found offsets {}..{} samples", w.0, w.1),
        ));
    }
    let len = signals.iter().map(Vec::len).min().unwrap_or(0) as i64;
    let t = (w.1 - w.0) as usize;
    let c = signals.len();
    let mut data = Vec::with_capacity(trials.len() * c * t);
    for (i, tr) in trials.iter().enumerate() {
        let a = tr.cue_sample + w.0;
        let b = tr.cue_sample + w.1;
        if a < 0 || b > len {
            return Err(BciError::data(
                "epochs",
                format!(
                    "trial {i} (code {}, cue at {} s): its window covers samples {a}..{b}, outside the recording's 0..{len}",
                    code_name(tr.code),
                    tr.cue_s(fs_hz)
                ),
            ));
        }
        for s in signals {
            data.extend_from_slice(&s[a as usize..b as usize]);
        }
    }
    Ok(Epochs { n_channels: c, n_samples: t, codes: trials.iter().map(|t| t.code).collect(), data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_and_rounding() {
        assert_eq!(parse_code("0x0306"), Some(774));
        assert_eq!(parse_code("774"), Some(774));
        assert_eq!(parse_code("0x030c"), Some(780));
        assert_eq!(parse_code("x"), None);
        assert_eq!(parse_code("70000"), None);
        assert_eq!(code_name(780), "0x030C");
        assert_eq!(window_samples((0.5, 2.5), 128.0), (64, 320));
        assert_eq!(window_samples((-1.5, -0.5), 128.0), (-192, -64));
        assert_eq!(round_half_up(-0.5), 0);
        assert_eq!(round_half_up(2.5), 3);
    }
}
