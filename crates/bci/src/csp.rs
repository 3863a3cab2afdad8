//! Common spatial patterns for two classes (spec §7), as MNE-Python 1.13's
//! `CSP(n_components=K, reg=None, log=True, norm_trace=False)` with its defaults
//! (`cov_est='concat'`, `component_order='mutual_info'`).
//!
//! H. Ramoser, J. Müller-Gerking & G. Pfurtscheller, "Optimal spatial filtering of single trial EEG
//! during imagined hand movement", IEEE Trans. Rehabil. Eng. 8:441 (2000), doi:10.1109/86.895946.
//! Class covariances are uncentred over the concatenated epochs and scaled by 1/(N−1); the filters
//! solve `S0·w = λ(S0 + S1)·w` with `wᵀ(S0 + S1)w = 1` (Cholesky, then a symmetric eigenproblem).

use crate::epochs::Epochs;
use crate::error::{BciError, BciResult};
use nalgebra::{DMatrix, SymmetricEigen};

/// A fitted CSP: `K` spatial filters in mutual-information order and their eigenvalues.
#[derive(Clone, Debug, PartialEq)]
pub struct Csp {
    /// The two class codes, ascending (class 0 = the smaller code).
    pub classes: [u16; 2],
    /// Channels C.
    pub n_channels: usize,
    /// Filters `w_1 … w_K`, each of C weights (sign arbitrary).
    pub filters: Vec<Vec<f64>>,
    /// Their eigenvalues λ (the share of class 0's variance), in the same order.
    pub eigenvalues: Vec<f64>,
    /// All C eigenvalues, ascending.
    pub all_eigenvalues: Vec<f64>,
}

/// The two class codes of `codes`, ascending, or an error if there are not exactly two.
pub fn two_classes(codes: &[u16]) -> BciResult<[u16; 2]> {
    let mut u: Vec<u16> = codes.to_vec();
    u.sort_unstable();
    u.dedup();
    if u.len() != 2 {
        return Err(BciError::setting(
            "--classes",
            format!("CSP and LDA need exactly two classes, found {} ({:?})", u.len(), u),
        ));
    }
    Ok([u[0], u[1]])
}

impl Csp {
    /// Fits CSP with `k` components on the epochs `train` (indices into `epochs`), whose codes
    /// must be the two `classes`.
    pub fn fit(epochs: &Epochs, train: &[usize], classes: [u16; 2], k: usize) -> BciResult<Csp> {
        let c = epochs.n_channels;
        if k < 1 || k > c {
            return Err(BciError::setting("--csp", format!("expected 1 ≤ K ≤ {c} (the channels), found {k}")));
        }
        let t = epochs.n_samples;
        let mut s = [DMatrix::<f64>::zeros(c, c), DMatrix::<f64>::zeros(c, c)];
        let mut n = [0usize; 2];
        for &i in train {
            let cls = usize::from(epochs.codes[i] == classes[1]);
            let e = epochs.epoch(i);
            let m = &mut s[cls];
            for a in 0..c {
                let xa = &e[a * t..(a + 1) * t];
                for b in 0..=a {
                    let xb = &e[b * t..(b + 1) * t];
                    let mut acc = 0.0;
                    for j in 0..t {
                        acc += xa[j] * xb[j];
                    }
                    m[(a, b)] += acc;
                }
            }
            n[cls] += t;
        }
        for cls in 0..2 {
            if n[cls] < 2 {
                return Err(BciError::data(
                    "CSP",
                    format!("class {} has {} training samples; at least two are needed", classes[cls], n[cls]),
                ));
            }
            let scale = 1.0 / (n[cls] - 1) as f64;
            for a in 0..c {
                for b in 0..=a {
                    let v = s[cls][(a, b)] * scale;
                    s[cls][(a, b)] = v;
                    s[cls][(b, a)] = v;
                }
            }
        }
        let sum = &s[0] + &s[1];
        let chol = sum.clone().cholesky().ok_or_else(|| {
            BciError::data(
                "CSP",
                "the sum of the class covariances is not positive definite (rank < channels)".to_string(),
            )
        })?;
        let l = chol.l();
        // M = L⁻¹ S0 L⁻ᵀ
        let linv =
            l.clone().try_inverse().ok_or_else(|| BciError::data("CSP", "singular Cholesky factor".to_string()))?;
        let mut mm = &linv * &s[0] * linv.transpose();
        mm = (&mm + mm.transpose()) * 0.5;
        let eig = SymmetricEigen::new(mm);
        let w_all = linv.transpose() * &eig.eigenvectors;
        // ascending eigenvalues
        let mut order: Vec<usize> = (0..c).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let lam: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
        // mutual-info order for two classes: reverse of a stable ascending sort of |λ − ½|
        let mut mi: Vec<usize> = (0..c).collect();
        mi.sort_by(|&a, &b| (lam[a] - 0.5).abs().total_cmp(&(lam[b] - 0.5).abs()));
        mi.reverse();
        let filters = mi[..k].iter().map(|&j| w_all.column(order[j]).iter().copied().collect()).collect();
        let eigenvalues = mi[..k].iter().map(|&j| lam[j]).collect();
        Ok(Csp { classes, n_channels: c, filters, eigenvalues, all_eigenvalues: lam })
    }

    /// The features of one epoch (C rows of `n_samples`): `f_j = ln((1/T)·Σ_t (w_jᵀx(t))²)`.
    pub fn features_into(&self, epoch: &[f64], n_samples: usize, out: &mut [f64]) {
        for (f, w) in out.iter_mut().zip(&self.filters) {
            let mut acc = 0.0;
            for t in 0..n_samples {
                let mut y = 0.0;
                for (ch, wc) in w.iter().enumerate() {
                    y += wc * epoch[ch * n_samples + t];
                }
                acc += y * y;
            }
            *f = (acc / n_samples as f64).ln();
        }
    }

    /// The features of one epoch, allocated.
    pub fn features(&self, epoch: &[f64], n_samples: usize) -> Vec<f64> {
        let mut f = vec![0.0; self.filters.len()];
        self.features_into(epoch, n_samples, &mut f);
        f
    }
}
