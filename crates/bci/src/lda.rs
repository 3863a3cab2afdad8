//! Two-class linear discriminant analysis (spec §8), as scikit-learn 1.9's
//! `LinearDiscriminantAnalysis(solver='lsqr', shrinkage=None | 'auto')` with priors from the data.
//!
//! Shrinkage 'auto' is Ledoit-Wolf on standardised features: O. Ledoit & M. Wolf, "A well-conditioned
//! estimator for large-dimensional covariance matrices", J. Multivar. Anal. 88:365 (2004),
//! doi:10.1016/S0047-259X(03)00096-4.

use crate::error::{BciError, BciResult};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Covariance shrinkage of the LDA.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shrinkage {
    /// The biased class covariances (default).
    #[default]
    None,
    /// Ledoit-Wolf shrinkage per class on standardised features.
    Auto,
}

impl std::str::FromStr for Shrinkage {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Shrinkage::None),
            "auto" => Ok(Shrinkage::Auto),
            _ => Err(format!("expected `auto` or `none`, found `{s}`")),
        }
    }
}

/// A fitted two-class LDA: decision `d(f) = fᵀw + b`, class 1 (the larger code) when `d > 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Lda {
    /// The two class codes, ascending.
    pub classes: [u16; 2],
    /// Weights w (one per feature).
    pub w: Vec<f64>,
    /// Offset b.
    pub b: f64,
    /// The Ledoit-Wolf shrinkage γ of each class (0 without shrinkage).
    pub shrinkage_gamma: [f64; 2],
}

impl Lda {
    /// Fits on feature rows `rows` (each of K values) with labels `is_class1` (the larger code).
    pub fn fit(rows: &[&[f64]], is_class1: &[bool], classes: [u16; 2], shrinkage: Shrinkage) -> BciResult<Lda> {
        let n = rows.len();
        let k = rows.first().map_or(0, |r| r.len());
        let mut means = [DVector::<f64>::zeros(k), DVector::<f64>::zeros(k)];
        let mut sigma = DMatrix::<f64>::zeros(k, k);
        let mut counts = [0usize; 2];
        let mut gamma = [0.0; 2];
        for cls in 0..2 {
            let group: Vec<&[f64]> =
                rows.iter().zip(is_class1).filter(|(_, c)| **c == (cls == 1)).map(|(r, _)| *r).collect();
            let nk = group.len();
            counts[cls] = nk;
            if nk < 2 {
                return Err(BciError::data(
                    "LDA",
                    format!("class {} has {nk} training trials; at least two of each class are needed", classes[cls]),
                ));
            }
            let f = DMatrix::<f64>::from_fn(nk, k, |i, j| group[i][j]);
            let mean = DVector::<f64>::from_fn(k, |j, _| f.column(j).sum() / nk as f64);
            let (cov, g) = match shrinkage {
                Shrinkage::None => (biased_cov(&f, &mean), 0.0),
                Shrinkage::Auto => ledoit_wolf_standardised(&f, &mean),
            };
            gamma[cls] = g;
            means[cls] = mean;
            // pooled later with the priors
            sigma += cov * (nk as f64 / n as f64);
        }
        let priors = [counts[0] as f64 / n as f64, counts[1] as f64 / n as f64];
        let chol = sigma.clone().cholesky().ok_or_else(|| {
            BciError::data("LDA", "the pooled covariance of the features is not positive definite".to_string())
        })?;
        let c0 = chol.solve(&means[0]);
        let c1 = chol.solve(&means[1]);
        let b0 = -0.5 * means[0].dot(&c0) + priors[0].ln();
        let b1 = -0.5 * means[1].dot(&c1) + priors[1].ln();
        let w: Vec<f64> = (&c1 - &c0).iter().copied().collect();
        Ok(Lda { classes, w, b: b1 - b0, shrinkage_gamma: gamma })
    }

    /// The decision value `d = fᵀw + b`.
    pub fn decision(&self, f: &[f64]) -> f64 {
        let mut d = 0.0;
        for (a, b) in f.iter().zip(&self.w) {
            d += a * b;
        }
        d + self.b
    }

    /// The class of a decision value: the larger code if `d > 0`, else the smaller.
    pub fn class_of(&self, d: f64) -> u16 {
        if d > 0.0 { self.classes[1] } else { self.classes[0] }
    }
}

/// `(1/n)·Σ(f − μ)(f − μ)ᵀ`.
fn biased_cov(f: &DMatrix<f64>, mean: &DVector<f64>) -> DMatrix<f64> {
    let n = f.nrows();
    let mut z = f.clone();
    for j in 0..f.ncols() {
        for i in 0..n {
            z[(i, j)] -= mean[j];
        }
    }
    (z.transpose() * &z) / n as f64
}

/// scikit-learn's `_cov(X, 'auto')`: StandardScaler, Ledoit-Wolf, rescale. Returns (Σ, γ).
fn ledoit_wolf_standardised(f: &DMatrix<f64>, mean: &DVector<f64>) -> (DMatrix<f64>, f64) {
    let (n, k) = (f.nrows(), f.ncols());
    let eps = f64::EPSILON;
    let sd: Vec<f64> = (0..k)
        .map(|j| {
            let var = f.column(j).iter().map(|v| (v - mean[j]) * (v - mean[j])).sum::<f64>() / n as f64;
            let bound = n as f64 * eps * var + (n as f64 * mean[j] * eps).powi(2);
            if var <= bound { 1.0 } else { var.sqrt() }
        })
        .collect();
    let mut z = DMatrix::<f64>::from_fn(n, k, |i, j| (f[(i, j)] - mean[j]) / sd[j]);
    // centred again (ledoit_wolf with assume_centered=False)
    for j in 0..k {
        let m = z.column(j).sum() / n as f64;
        for i in 0..n {
            z[(i, j)] -= m;
        }
    }
    let e = (z.transpose() * &z) / n as f64;
    let gamma = if k == 1 {
        0.0
    } else {
        let mu = e.trace() / k as f64;
        let z2 = z.map(|v| v * v);
        let beta_p = (z2.transpose() * &z2).sum();
        let ztz = z.transpose() * &z;
        let delta_p = ztz.iter().map(|v| v * v).sum::<f64>() / (n * n) as f64;
        let beta = (beta_p / n as f64 - delta_p) / (k * n) as f64;
        let delta = (delta_p - 2.0 * mu * e.trace() + k as f64 * mu * mu) / k as f64;
        let beta = beta.min(delta);
        if beta == 0.0 { 0.0 } else { beta / delta }
    };
    let mu = e.trace() / k as f64;
    let mut es = e * (1.0 - gamma);
    for j in 0..k {
        es[(j, j)] += gamma * mu;
    }
    let cov = DMatrix::<f64>::from_fn(k, k, |i, j| sd[i] * es[(i, j)] * sd[j]);
    (cov, gamma)
}
