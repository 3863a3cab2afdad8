//! The BCI reference source as data: what a scenario's `[reference] kind = "bci"` holds (the
//! EEG file, channels, decoder settings, the training part, the detector and the class-to-motion
//! mapping), validated in one place and built into an [`IntentionReference`].
//!
//! Paths are relative to the scenario's folder. Codes may be written `"0x0306"` or `774`.

use crate::epochs::{code_name, parse_code};
use crate::error::{BciError, BciResult};
use crate::evaluate::DecoderSettings;
use crate::intention::{ClassTarget, IntentionReference, IntentionSettings};
use crate::lda::Shrinkage;
use crate::online::{DecoderModel, DetectorSettings, Training};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// An event code written as a decimal integer or a `0xHHHH` string.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CodeSpec {
    /// `774`.
    Number(u16),
    /// `"0x0306"` or `"774"`.
    Text(String),
}

impl CodeSpec {
    /// The code, or an error naming `key`.
    pub fn code(&self, key: &str) -> BciResult<u16> {
        match self {
            CodeSpec::Number(c) => Ok(*c),
            CodeSpec::Text(t) => parse_code(t).ok_or_else(|| {
                BciError::setting(key, format!("expected an event code like 0x0306 or 774, found `{t}`"))
            }),
        }
    }
}

fn default_classes() -> Vec<CodeSpec> {
    vec![CodeSpec::Text("0x0306".into()), CodeSpec::Text("0x030C".into())]
}
fn default_band() -> [f64; 2] {
    [8.0, 30.0]
}
fn default_order() -> usize {
    4
}
fn default_window() -> [f64; 2] {
    [0.5, 2.5]
}
fn default_k() -> usize {
    3
}
fn default_hop() -> f64 {
    0.125
}
fn default_baseline_len() -> f64 {
    3.0
}
fn default_threshold() -> f64 {
    -30.0
}
fn default_refractory() -> f64 {
    6.0
}
fn default_movement() -> f64 {
    1.0
}

/// The BCI reference source's settings (every key but `file` and `targets` has a default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BciSpec {
    /// The EEG streamed to the detector (GDF, EDF/EDF+, BDF).
    pub file: PathBuf,
    /// Channel labels (default: those starting with `eeg`, else all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channels: Option<Vec<String>>,
    /// The two class codes (default MI128's 0x0306 "down", 0x030C "up").
    #[serde(default = "default_classes")]
    pub classes: Vec<CodeSpec>,
    /// Band-pass, Hz (default [8, 30]).
    #[serde(default = "default_band")]
    pub band_hz: [f64; 2],
    /// Butterworth order N (default 4).
    #[serde(default = "default_order")]
    pub order: usize,
    /// Decoder window after a cue, s (default [0.5, 2.5]; also the detector's window length).
    #[serde(default = "default_window")]
    pub window_s: [f64; 2],
    /// CSP components (default 3).
    #[serde(default = "default_k")]
    pub csp_components: usize,
    /// LDA shrinkage, `none` or `auto` (default none).
    #[serde(default)]
    pub shrinkage: Shrinkage,
    /// The recording the decoder is fitted on (default: `file`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train_file: Option<PathBuf>,
    /// Fit on the training file's samples before this time, s (default: all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train_until_s: Option<f64>,
    /// Fit on the first n trials instead (exclusive with `train_until_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train_trials: Option<usize>,
    /// Detector update interval, s (default 0.125).
    #[serde(default = "default_hop")]
    pub hop_s: f64,
    /// Detector baseline length, s (default 3).
    #[serde(default = "default_baseline_len")]
    pub baseline_len_s: f64,
    /// Detector ERD threshold, % (default −30).
    #[serde(default = "default_threshold")]
    pub threshold_pct: f64,
    /// Minimum time between detections, s (default 6).
    #[serde(default = "default_refractory")]
    pub refractory_s: f64,
    /// Class-to-motion mapping: the target of each class code (rad or m), e.g.
    /// `{ "0x0306" = 0.3, "0x030C" = 1.4 }`.
    pub targets: BTreeMap<String, f64>,
    /// The reference before the first movement (rad or m; default 0).
    #[serde(default)]
    pub initial_rad: f64,
    /// Delay from a detection to the start of its movement, s (default 0).
    #[serde(default)]
    pub latency_s: f64,
    /// Duration of each movement, s (default 1).
    #[serde(default = "default_movement")]
    pub movement_duration_s: f64,
}

impl BciSpec {
    /// The decoder settings (validated codes).
    pub fn decoder_settings(&self) -> BciResult<DecoderSettings> {
        let classes = self.classes.iter().map(|c| c.code("classes")).collect::<BciResult<Vec<u16>>>()?;
        Ok(DecoderSettings {
            classes,
            band_hz: (self.band_hz[0], self.band_hz[1]),
            order: self.order,
            window_s: (self.window_s[0], self.window_s[1]),
            csp_components: self.csp_components,
            shrinkage: self.shrinkage,
            channels: self.channels.clone(),
        })
    }

    /// The detector settings.
    pub fn detector_settings(&self) -> DetectorSettings {
        DetectorSettings {
            hop_s: self.hop_s,
            baseline_len_s: self.baseline_len_s,
            threshold_pct: self.threshold_pct,
            refractory_s: self.refractory_s,
        }
    }

    /// The training part.
    pub fn training(&self) -> BciResult<Training> {
        match (self.train_until_s, self.train_trials) {
            (Some(_), Some(_)) => {
                Err(BciError::setting("train_trials", "give train_until_s or train_trials, not both"))
            }
            (Some(t), None) => Ok(Training::UntilS(t)),
            (None, Some(n)) => Ok(Training::FirstTrials(n)),
            (None, None) => Ok(Training::All),
        }
    }

    /// The class-to-motion mapping (validated codes).
    pub fn targets(&self) -> BciResult<Vec<ClassTarget>> {
        self.targets
            .iter()
            .map(|(k, &v)| {
                let code = parse_code(k).ok_or_else(|| {
                    BciError::setting("targets", format!("expected event codes as keys (0x0306 or 774), found `{k}`"))
                })?;
                if !v.is_finite() {
                    return Err(BciError::setting(
                        "targets",
                        format!("{}: expected a finite target, found {v}", code_name(code)),
                    ));
                }
                Ok(ClassTarget { code, target: v })
            })
            .collect()
    }

    /// Checks every value that needs no file (the rest is checked by [`BciSpec::build`]).
    pub fn validate(&self) -> BciResult<()> {
        let d = self.decoder_settings()?;
        crate::csp::two_classes(&d.classes)?;
        self.training()?;
        let t = self.targets()?;
        for c in &d.classes {
            if !t.iter().any(|x| x.code == *c) {
                return Err(BciError::setting("targets", format!("class {} ({c}) has no target", code_name(*c))));
            }
        }
        Ok(())
    }

    /// Reads the files (relative to `base`), fits the decoder and builds the reference source.
    pub fn build(&self, base: &Path) -> BciResult<IntentionReference> {
        self.validate()?;
        let eeg_path = base.join(&self.file);
        let eeg = crate::read_recording(&eeg_path)?;
        let train = match &self.train_file {
            Some(p) => Some(crate::read_recording(&base.join(p))?),
            None => None,
        };
        let model = DecoderModel::fit_on(train.as_ref().unwrap_or(&eeg), &self.decoder_settings()?, self.training()?)?;
        let settings = IntentionSettings {
            initial_q: self.initial_rad,
            targets: self.targets()?,
            latency_s: self.latency_s,
            movement_duration_s: self.movement_duration_s,
        };
        IntentionReference::new(model, self.detector_settings(), &eeg, settings)
    }
}

/// The scenario key of a setting named by its command-line flag (`--band` → `band_hz`); other
/// names are already keys.
pub fn scenario_key(setting: &str) -> &str {
    match setting {
        "--eeg" => "file",
        "--train" => "train_file",
        "--train-until" => "train_until_s",
        "--classes" => "classes",
        "--band" => "band_hz",
        "--order" => "order",
        "--window" => "window_s",
        "--csp" => "csp_components",
        "--shrinkage" => "shrinkage",
        "--channels" => "channels",
        "--hop" => "hop_s",
        "--baseline-len" => "baseline_len_s",
        "--threshold" => "threshold_pct",
        "--refractory" => "refractory_s",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scenario_table_deserialises_with_defaults_and_is_validated() {
        let s: BciSpec = toml::from_str(
            r#"
            file = "MI128.gdf"
            targets = { "0x0306" = 0.3, "0x030C" = 1.4 }
            train_until_s = 150.0
            "#,
        )
        .unwrap();
        assert_eq!(s.band_hz, [8.0, 30.0]);
        assert_eq!(s.decoder_settings().unwrap().classes, [774, 780]);
        assert_eq!(s.training().unwrap(), Training::UntilS(150.0));
        s.validate().unwrap();
        let bad: Result<BciSpec, _> = toml::from_str("file = \"x.gdf\"\ntargets = {}\nband = [1, 2]\n");
        assert!(bad.unwrap_err().to_string().contains("unknown field `band`"));
        let mut s2 = s.clone();
        s2.targets.remove("0x030C");
        assert!(s2.validate().unwrap_err().to_string().starts_with("targets: class 0x030C"));
        let mut s3 = s.clone();
        s3.train_trials = Some(10);
        assert!(s3.validate().unwrap_err().to_string().starts_with("train_trials:"));
        let mut s4 = s;
        s4.classes = vec![CodeSpec::Number(774), CodeSpec::Text("0xZZ".into())];
        assert!(s4.validate().unwrap_err().to_string().starts_with("classes:"));
    }
}
