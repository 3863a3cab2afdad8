//! A multichannel recording in physical units with its event table, whatever file it came from
//! ([`read_recording`] dispatches on the file's first bytes to [`crate::gdf`] or [`crate::edf`]).
//!
//! Values are the header's physical values exactly (`x = d·cal + off`, spec §1.3); no unit
//! conversion is ever applied, so MI128's samples are microvolts as the file stores them.

use crate::error::{BciError, BciResult};
use std::path::{Path, PathBuf};

/// One channel's header (what `exoloop eeg info` lists).
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelInfo {
    /// Label, trailing spaces and NULs removed (MI128: `eeg:C3`).
    pub label: String,
    /// Unit from the physical-dimension code or string; "" when the file gives none.
    pub unit: String,
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Physical minimum (header value).
    pub physical_min: f64,
    /// Physical maximum (header value).
    pub physical_max: f64,
    /// Digital minimum (header value).
    pub digital_min: f64,
    /// Digital maximum (header value).
    pub digital_max: f64,
}

impl ChannelInfo {
    /// The scaling `(cal, off)` with `x = d·cal + off` (MNE's order of operations, spec §1.3).
    pub fn scaling(&self) -> (f64, f64) {
        let cal = (self.physical_max - self.physical_min) / (self.digital_max - self.digital_min);
        (cal, self.physical_min - self.digital_min * cal)
    }
}

/// One entry of the event table (or one EDF+ annotation).
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Onset, s from the start of the recording (GDF: `(pos − 1)/fs_ev` exactly).
    pub onset_s: f64,
    /// Duration, s (GDF: spec §1.5 pairing rule; EDF+: the TAL duration or 0).
    pub duration_s: f64,
    /// The 16-bit event code (GDF; EDF+ texts of the form `0xHHHH` or a decimal integer), if any.
    pub code: Option<u16>,
    /// The annotation text (EDF+ only).
    pub text: Option<String>,
}

/// A recording: channel headers, physical samples per channel and the events, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Where it was read from (for error messages).
    pub source: PathBuf,
    /// The format: the GDF version string (`GDF 2.10`), `EDF`, `EDF+C`, `EDF+D` or `BDF`.
    pub format: String,
    /// Duration, s: number of records × record duration (not the time of the last sample).
    pub duration_s: f64,
    /// Channel headers in file order.
    pub channels: Vec<ChannelInfo>,
    /// Physical samples, one vector per channel (same order as `channels`).
    pub data: Vec<Vec<f64>>,
    /// Events in table order (not re-sorted).
    pub events: Vec<Event>,
}

impl Recording {
    /// The common sampling rate of `channels` (indices), or an error naming the channel whose rate
    /// differs (the `bci` commands and `eeg export` need one rate).
    pub fn common_rate_hz(&self, channels: &[usize]) -> BciResult<f64> {
        let Some(&first) = channels.first() else {
            return Err(BciError::Format { path: self.source.clone(), message: "the file has no channels".into() });
        };
        let fs = self.channels[first].rate_hz;
        for &c in channels {
            let r = self.channels[c].rate_hz;
            if r != fs {
                return Err(BciError::Format {
                    path: self.source.clone(),
                    message: format!(
                        "channel {} (`{}`) is sampled at {r} Hz and channel {} (`{}`) at {fs} Hz: one common rate is needed",
                        c + 1,
                        self.channels[c].label,
                        first + 1,
                        self.channels[first].label
                    ),
                });
            }
        }
        if !(fs.is_finite() && fs > 0.0) {
            return Err(BciError::Format {
                path: self.source.clone(),
                message: format!(
                    "sampling rate of `{}`: expected a positive rate, found {fs}",
                    self.channels[first].label
                ),
            });
        }
        Ok(fs)
    }

    /// Number of samples of channel `c`.
    pub fn n_samples(&self, c: usize) -> usize {
        self.data[c].len()
    }

    /// The same recording with every channel cut after its first `n` samples (events kept):
    /// what a stream has delivered by sample `n` (for causality checks).
    pub fn truncated(&self, n: usize) -> Recording {
        let mut r = self.clone();
        for d in &mut r.data {
            d.truncate(n);
        }
        r
    }
}

/// Reads a GDF (1.x, 2.x), EDF, EDF+ or BDF file, chosen by its first bytes.
pub fn read_recording(path: &Path) -> BciResult<Recording> {
    let bytes = std::fs::read(path).map_err(|e| BciError::Io { path: path.to_path_buf(), source: e })?;
    parse_recording(&bytes, path)
}

/// Parses the bytes of a GDF, EDF, EDF+ or BDF file (`path` is used in messages only).
pub fn parse_recording(bytes: &[u8], path: &Path) -> BciResult<Recording> {
    if bytes.starts_with(b"GDF") {
        crate::gdf::parse_gdf(bytes, path)
    } else if bytes.starts_with(b"0       ") || bytes.starts_with(b"\xffBIOSEMI") {
        crate::edf::parse_edf(bytes, path)
    } else {
        let head: String =
            bytes.iter().take(8).map(|&b| if b.is_ascii_graphic() || b == b' ' { b as char } else { '.' }).collect();
        Err(BciError::Format {
            path: path.to_path_buf(),
            message: format!(
                "version field (bytes 0-7): expected `GDF x.xx`, `0` (EDF/EDF+) or `\\xffBIOSEMI` (BDF), found `{head}`"
            ),
        })
    }
}

/// A fixed-width text field with trailing spaces and NULs removed (UTF-8, or Latin-1 if invalid).
pub(crate) fn trim_field(b: &[u8]) -> String {
    let s = match std::str::from_utf8(b) {
        Ok(s) => s.to_string(),
        Err(_) => b.iter().map(|&c| c as char).collect(),
    };
    s.trim_end_matches([' ', '\0']).to_string()
}
