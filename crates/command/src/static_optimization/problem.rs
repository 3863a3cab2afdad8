//! The problem data: [`SoProblem`] (borrowed, validated once) and its errors [`SoError`].

use super::scalar::{dot, pow_abs};

/// Errors in the data of a static-optimisation problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SoError {
    /// A slice has the wrong length.
    #[error("{what}: expected length {expected}, found {found}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// A matrix or target entry is not finite.
    #[error("{what}[{index}]: expected a finite number, found {value}")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// Flat index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// A bound pair is not an interval.
    #[error(
        "bounds of variable {index}: expected lower <= upper, lower < +inf, upper > -inf, found [{lower}, {upper}]"
    )]
    Bounds {
        /// Variable index.
        index: usize,
        /// Lower bound found.
        lower: f64,
        /// Upper bound found.
        upper: f64,
    },
    /// A weight is not positive and finite.
    #[error("weight {index}: expected a finite value > 0, found {value}")]
    Weight {
        /// Variable index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// The exponent is not a finite number > 1.
    #[error("activation exponent: expected a finite p > 1, found {0}")]
    Exponent(f64),
}

/// One static-optimisation problem, borrowed from the caller (no copies).
///
/// `a_row_major` holds A (n_eq rows, n_var columns) row by row: A[k][i] = `a_row_major[k * n_var + i]`.
/// Units are the caller's: typically x is activation (dimensionless) and A is N·m per unit activation.
#[derive(Debug, Clone, Copy)]
pub struct SoProblem<'a> {
    pub(super) n_eq: usize,
    pub(super) n_var: usize,
    pub(super) a: &'a [f64],
    pub(super) b: &'a [f64],
    pub(super) lower: &'a [f64],
    pub(super) upper: &'a [f64],
    pub(super) weights: Option<&'a [f64]>,
    pub(super) exponent: f64,
}

impl<'a> SoProblem<'a> {
    /// Validate and wrap a problem with unit weights and exponent p = 2.
    pub fn new(
        n_eq: usize,
        n_var: usize,
        a_row_major: &'a [f64],
        b: &'a [f64],
        lower: &'a [f64],
        upper: &'a [f64],
    ) -> Result<Self, SoError> {
        let check_len = |what, expected: usize, found: usize| {
            if expected == found { Ok(()) } else { Err(SoError::Length { what, expected, found }) }
        };
        check_len("A (row-major n_eq x n_var)", n_eq * n_var, a_row_major.len())?;
        check_len("b", n_eq, b.len())?;
        check_len("lower", n_var, lower.len())?;
        check_len("upper", n_var, upper.len())?;
        for (index, &value) in a_row_major.iter().enumerate() {
            if !value.is_finite() {
                return Err(SoError::NotFinite { what: "A", index, value });
            }
        }
        for (index, &value) in b.iter().enumerate() {
            if !value.is_finite() {
                return Err(SoError::NotFinite { what: "b", index, value });
            }
        }
        for index in 0..n_var {
            let (l, u) = (lower[index], upper[index]);
            // nan fails every comparison, so `!(l <= u)` also rejects nan
            if l.is_nan() || u.is_nan() || l > u || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(SoError::Bounds { index, lower: l, upper: u });
            }
        }
        Ok(Self { n_eq, n_var, a: a_row_major, b, lower, upper, weights: None, exponent: 2.0 })
    }

    /// Use per-variable weights w_i > 0 (objective Σ w_i |x_i|^p).
    pub fn with_weights(mut self, weights: &'a [f64]) -> Result<Self, SoError> {
        if weights.len() != self.n_var {
            return Err(SoError::Length { what: "weights", expected: self.n_var, found: weights.len() });
        }
        for (index, &value) in weights.iter().enumerate() {
            if !(value > 0.0 && value.is_finite()) {
                return Err(SoError::Weight { index, value });
            }
        }
        self.weights = Some(weights);
        Ok(self)
    }

    /// Use the exponent p > 1 (OpenSim's `activation_exponent`, default 2).
    pub fn with_exponent(mut self, p: f64) -> Result<Self, SoError> {
        if !(p > 1.0 && p.is_finite()) {
            return Err(SoError::Exponent(p));
        }
        self.exponent = p;
        Ok(self)
    }

    /// Number of equality constraints.
    pub fn n_eq(&self) -> usize {
        self.n_eq
    }
    /// Number of variables.
    pub fn n_var(&self) -> usize {
        self.n_var
    }
    /// Entry A[k][i].
    #[inline]
    pub fn a(&self, k: usize, i: usize) -> f64 {
        self.a[k * self.n_var + i]
    }
    /// Row k of A.
    #[inline]
    pub fn a_row(&self, k: usize) -> &[f64] {
        &self.a[k * self.n_var..(k + 1) * self.n_var]
    }
    /// Target b.
    pub fn b(&self) -> &[f64] {
        self.b
    }
    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        self.lower
    }
    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        self.upper
    }
    /// Weight w_i (1 if no weights were given).
    #[inline]
    pub fn weight(&self, i: usize) -> f64 {
        match self.weights {
            Some(w) => w[i],
            None => 1.0,
        }
    }
    /// Exponent p.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
    /// Objective Σ w_i |x_i|^p.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let p = self.exponent;
        (0..self.n_var.min(x.len())).map(|i| self.weight(i) * pow_abs(x[i], p)).sum()
    }
    /// Residual b_k - (A x)_k written into `out` (length n_eq).
    pub fn residual_into(&self, x: &[f64], out: &mut [f64]) {
        for k in 0..self.n_eq.min(out.len()) {
            let row = self.a_row(k);
            out[k] = self.b[k] - dot(row, x);
        }
    }
}
