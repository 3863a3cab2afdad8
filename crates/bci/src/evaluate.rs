//! Cross-validated offline evaluation (spec §9): zero-phase band-pass, epochs, then per fold
//! CSP + LDA fitted on the other folds; accuracy, per-fold accuracy, Cohen's kappa, confusion
//! matrix and the chance-level bound.
//!
//! Folds are deterministic: trial i is in fold i mod F. Chance level: E. Combrisson & K. Jerbi,
//! "Exceeding chance level by chance", J. Neurosci. Methods 250:126 (2015),
//! doi:10.1016/j.jneumeth.2015.01.010. Kappa: J. Cohen, Educ. Psychol. Meas. 20:37 (1960),
//! doi:10.1177/001316446002000104.

use crate::csp::{Csp, two_classes};
use crate::epochs::{Epochs, band_pass, code_name, extract_epochs, select_channels, trials, window_samples};
use crate::error::{BciError, BciResult};
use crate::filter::butter_bandpass;
use crate::lda::{Lda, Shrinkage};
use crate::recording::Recording;

/// The decoder's settings (shared by `bci evaluate`, `bci online` and the scenario).
#[derive(Clone, Debug, PartialEq)]
pub struct DecoderSettings {
    /// The two class codes (`--classes`; any order).
    pub classes: Vec<u16>,
    /// Band, Hz (`--band LO,HI`).
    pub band_hz: (f64, f64),
    /// Butterworth order N (`--order`).
    pub order: usize,
    /// Epoch window after the cue, s (`--window W0,W1`).
    pub window_s: (f64, f64),
    /// CSP components K (`--csp`).
    pub csp_components: usize,
    /// LDA shrinkage (`--shrinkage`).
    pub shrinkage: Shrinkage,
    /// Channel labels (`--channels`; default the EEG channels).
    pub channels: Option<Vec<String>>,
}

/// One trial's cross-validated outcome (a row of `trials.csv` and of `features.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct TrialOutcome {
    /// Trial index (cue order).
    pub trial: usize,
    /// Cue time `s_i/fs`, s.
    pub cue_s: f64,
    /// True class code.
    pub code: u16,
    /// Fold (i mod F).
    pub fold: usize,
    /// Predicted class code.
    pub predicted: u16,
    /// LDA decision value d.
    pub decision: f64,
    /// CSP features under the fold's CSP (K values, MI order).
    pub features: Vec<f64>,
}

/// The result of [`evaluate`] (`summary.json` plus the per-trial rows).
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Per-trial outcomes, cue order.
    pub trials: Vec<TrialOutcome>,
    /// Fraction of correct predictions.
    pub accuracy: f64,
    /// Cohen's κ (`None` when 1 − p_e = 0).
    pub kappa: Option<f64>,
    /// Accuracy per fold.
    pub folds: Vec<f64>,
    /// The 95 % chance-level bound q/n.
    pub chance_upper_95: f64,
    /// The two codes, ascending.
    pub classes: [u16; 2],
    /// `[[n(c0→c0), n(c0→c1)], [n(c1→c0), n(c1→c1)]]`.
    pub confusion: [[usize; 2]; 2],
    /// The fitted CSP of each fold.
    pub fold_csp: Vec<Csp>,
    /// The fitted LDA of each fold.
    pub fold_lda: Vec<Lda>,
}

/// Zero-phase band-passed epochs of the chosen classes (spec §9.1), with the sampling rate.
pub fn offline_epochs(rec: &Recording, s: &DecoderSettings) -> BciResult<(Epochs, Vec<f64>, f64)> {
    let classes = two_classes(&s.classes)?;
    let chans = select_channels(rec, s.channels.as_deref())?;
    let fs = rec.common_rate_hz(&chans)?;
    let sos = butter_bandpass(s.order, s.band_hz.0, s.band_hz.1, fs)?;
    let tr = trials(rec, &classes, fs);
    for c in classes {
        if !tr.iter().any(|t| t.code == c) {
            return Err(BciError::setting(
                "--classes",
                format!("{}: no event with code {} ({c})", rec.source.display(), code_name(c)),
            ));
        }
    }
    let y = band_pass(rec, &chans, &sos, true, None)?;
    let w = window_samples(s.window_s, fs);
    let epochs = extract_epochs(&y, &tr, w, fs)?;
    let cues = tr.iter().map(|t| t.cue_s(fs)).collect();
    Ok((epochs, cues, fs))
}

/// Cross-validates CSP (K components) + LDA over `folds` folds of `epochs` (spec §9.2-§9.7).
pub fn cross_validate(
    epochs: &Epochs,
    cue_s: &[f64],
    k: usize,
    folds: usize,
    shrinkage: Shrinkage,
) -> BciResult<Evaluation> {
    let classes = two_classes(&epochs.codes)?;
    let n = epochs.n_trials();
    if folds < 2 || folds > n {
        return Err(BciError::setting("--folds", format!("expected 2 ≤ F ≤ {n} (the trials), found {folds}")));
    }
    if k < 1 || k > epochs.n_channels {
        return Err(BciError::setting(
            "--csp",
            format!("expected 1 ≤ K ≤ {} (the channels), found {k}", epochs.n_channels),
        ));
    }
    let t = epochs.n_samples;
    let mut out: Vec<Option<TrialOutcome>> = vec![None; n];
    let mut fold_csp = Vec::with_capacity(folds);
    let mut fold_lda = Vec::with_capacity(folds);
    for f in 0..folds {
        let train: Vec<usize> = (0..n).filter(|i| i % folds != f).collect();
        let test: Vec<usize> = (0..n).filter(|i| i % folds == f).collect();
        for c in classes {
            let m = train.iter().filter(|&&i| epochs.codes[i] == c).count();
            if m < 2 {
                return Err(BciError::data(
                    "cross-validation",
                    format!(
                        "fold {f}: the training set has {m} trial(s) of class {} ({c}); at least 2 are needed",
                        code_name(c)
                    ),
                ));
            }
        }
        let csp = Csp::fit(epochs, &train, classes, k)?;
        let train_f: Vec<Vec<f64>> = train.iter().map(|&i| csp.features(epochs.epoch(i), t)).collect();
        let rows: Vec<&[f64]> = train_f.iter().map(Vec::as_slice).collect();
        let labels: Vec<bool> = train.iter().map(|&i| epochs.codes[i] == classes[1]).collect();
        let lda = Lda::fit(&rows, &labels, classes, shrinkage)?;
        for &i in &test {
            let features = csp.features(epochs.epoch(i), t);
            let decision = lda.decision(&features);
            out[i] = Some(TrialOutcome {
                trial: i,
                cue_s: cue_s[i],
                code: epochs.codes[i],
                fold: f,
                predicted: lda.class_of(decision),
                decision,
                features,
            });
        }
        fold_csp.push(csp);
        fold_lda.push(lda);
    }
    let trials: Vec<TrialOutcome> = out.into_iter().flatten().collect();
    let correct = trials.iter().filter(|t| t.predicted == t.code).count();
    let accuracy = correct as f64 / n as f64;
    let folds_acc = (0..folds)
        .map(|f| {
            let ft: Vec<&TrialOutcome> = trials.iter().filter(|t| t.fold == f).collect();
            ft.iter().filter(|t| t.predicted == t.code).count() as f64 / ft.len() as f64
        })
        .collect();
    let mut confusion = [[0usize; 2]; 2];
    for t in &trials {
        confusion[usize::from(t.code == classes[1])][usize::from(t.predicted == classes[1])] += 1;
    }
    Ok(Evaluation {
        kappa: cohen_kappa(&confusion),
        accuracy,
        folds: folds_acc,
        chance_upper_95: chance_upper_95(n, 2),
        classes,
        confusion,
        trials,
        fold_csp,
        fold_lda,
    })
}

/// The whole offline evaluation of `rec` (`exoloop bci evaluate`, spec §9).
pub fn evaluate(rec: &Recording, s: &DecoderSettings, folds: usize) -> BciResult<Evaluation> {
    let (epochs, cues, _) = offline_epochs(rec, s)?;
    cross_validate(&epochs, &cues, s.csp_components, folds, s.shrinkage)
}

/// Cohen's κ = (p_o − p_e)/(1 − p_e) of a confusion matrix (rows true, columns predicted);
/// `None` when 1 − p_e = 0.
pub fn cohen_kappa<const C: usize>(confusion: &[[usize; C]; C]) -> Option<f64> {
    let n: usize = confusion.iter().flatten().sum();
    if n == 0 {
        return None;
    }
    let nf = n as f64;
    let po = (0..C).map(|c| confusion[c][c]).sum::<usize>() as f64 / nf;
    let pe: f64 = (0..C)
        .map(|c| {
            let t: usize = confusion[c].iter().sum();
            let p: usize = (0..C).map(|r| confusion[r][c]).sum();
            (t as f64 / nf) * (p as f64 / nf)
        })
        .sum();
    if 1.0 - pe == 0.0 { None } else { Some((po - pe) / (1.0 - pe)) }
}

/// The 95 % chance-level bound q/n: q = the smallest integer with P(X ≤ q) ≥ 0.95 for
/// X ~ Binomial(n, 1/n_classes) (= `scipy.stats.binom.ppf(0.95, n, p)/n`). The binomial terms
/// are summed in log space from the mode outwards so no term underflows for large n.
pub fn chance_upper_95(n: usize, n_classes: usize) -> f64 {
    if n == 0 || n_classes == 0 {
        return f64::NAN;
    }
    let p = 1.0 / n_classes as f64;
    if n_classes == 1 {
        return 1.0;
    }
    // log pmf by the recurrence lp(i+1) = lp(i) + ln((n−i)/(i+1)) + ln(p/(1−p))
    let r = (p / (1.0 - p)).ln();
    let mut lp = vec![0.0; n + 1];
    lp[0] = n as f64 * (1.0 - p).ln();
    for i in 0..n {
        lp[i + 1] = lp[i] + ((n - i) as f64 / (i + 1) as f64).ln() + r;
    }
    let mx = lp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = lp.iter().map(|v| (v - mx).exp()).collect();
    let total: f64 = w.iter().sum();
    let mut acc = 0.0;
    for (q, wi) in w.iter().enumerate() {
        acc += wi;
        if acc / total >= 0.95 * (1.0 - 4.0 * f64::EPSILON) {
            return q as f64 / n as f64;
        }
    }
    1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chance_bound_for_40_trials_is_0_625() {
        assert_eq!(chance_upper_95(40, 2), 0.625);
    }

    #[test]
    fn kappa_of_the_reference_confusions() {
        assert!((cohen_kappa(&[[19, 1], [4, 16]]).unwrap() - 0.75).abs() < 1e-15);
        assert!((cohen_kappa(&[[20, 0], [2, 18]]).unwrap() - 0.9).abs() < 1e-15);
        assert_eq!(cohen_kappa(&[[20, 0], [0, 0]]), None);
    }
}
