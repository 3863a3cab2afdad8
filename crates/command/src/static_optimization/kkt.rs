//! First-order optimality (KKT) measures of a candidate solution: [`kkt_report`] (per variable, for tests
//! and checks) and [`kkt_maxima`] (the maxima only, allocation-free, for use at every step of a loop).

use super::problem::SoProblem;
use super::scalar::grad_of;

/// First-order optimality measures of a candidate (x, λ) for a [`SoProblem`]
/// (convention ∇f(x) = Aᵀλ + μ_lower - μ_upper, μ >= 0).
#[derive(Debug, Clone, PartialEq)]
pub struct KktReport {
    /// Per variable: |g_i| if strictly inside the bounds, max(0, -g_i) at a lower bound, max(0, g_i) at an
    /// upper bound, with g = ∇f(x) - Aᵀλ.
    pub stationarity: Vec<f64>,
    /// max of `stationarity`.
    pub max_stationarity: f64,
    /// max_i stationarity_i / (|∇f_i| + |(Aᵀλ)_i|) (0 where both vanish).
    pub max_stationarity_relative: f64,
    /// b - A x per equality.
    pub primal_residual: Vec<f64>,
    /// max_k |b_k - (A x)_k|.
    pub max_primal_residual: f64,
    /// max_k |b_k - (A x)_k| / (|b_k| + Σ_i |A_ki x_i|).
    pub max_primal_residual_relative: f64,
    /// max_i of the bound violations max(0, l_i - x_i, x_i - u_i).
    pub max_bound_violation: f64,
    /// max_i of max(μ_lower,i (x_i - l_i), μ_upper,i (u_i - x_i)) with μ_lower = max(g, 0),
    /// μ_upper = max(-g, 0) (finite bounds only).
    pub max_complementarity: f64,
}

/// The maxima of a [`KktReport`] without its per-variable vectors (allocates nothing: for use at
/// every step of a loop).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct KktMaxima {
    /// max of the per-variable stationarity residuals.
    pub max_stationarity: f64,
    /// max_i stationarity_i / (|∇f_i| + |(Aᵀλ)_i|).
    pub max_stationarity_relative: f64,
    /// max_k |b_k - (A x)_k|.
    pub max_primal_residual: f64,
    /// max_k |b_k - (A x)_k| / (|b_k| + Σ_i |A_ki x_i|).
    pub max_primal_residual_relative: f64,
    /// max_i of the bound violations.
    pub max_bound_violation: f64,
    /// max_i of the complementarity products.
    pub max_complementarity: f64,
}

/// KKT maxima of (x, λ) for `problem` (see [`KktReport`]; allocates nothing).
pub fn kkt_maxima(problem: &SoProblem, x: &[f64], lambda: &[f64]) -> KktMaxima {
    kkt_core(problem, x, lambda, |_, _| {}, |_, _| {})
}

/// KKT measures of (x, λ) for `problem` (allocates the per-variable vectors; for tests and checks).
pub fn kkt_report(problem: &SoProblem, x: &[f64], lambda: &[f64]) -> KktReport {
    let mut stationarity = vec![0.0; problem.n_var];
    let mut primal_residual = vec![0.0; problem.n_eq];
    let m = kkt_core(problem, x, lambda, |i, v| stationarity[i] = v, |k, v| primal_residual[k] = v);
    KktReport {
        stationarity,
        max_stationarity: m.max_stationarity,
        max_stationarity_relative: m.max_stationarity_relative,
        primal_residual,
        max_primal_residual: m.max_primal_residual,
        max_primal_residual_relative: m.max_primal_residual_relative,
        max_bound_violation: m.max_bound_violation,
        max_complementarity: m.max_complementarity,
    }
}

/// The KKT measures, handing each variable's stationarity and each equality's residual to the
/// callbacks.
fn kkt_core(
    problem: &SoProblem,
    x: &[f64],
    lambda: &[f64],
    mut stationarity: impl FnMut(usize, f64),
    mut primal: impl FnMut(usize, f64),
) -> KktMaxima {
    let (n_eq, n_var) = (problem.n_eq, problem.n_var);
    let n = n_var.min(x.len());
    let (mut max_st, mut max_st_rel, mut max_bv, mut max_comp) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let grad_f = grad_of(x[i], problem, i);
        let atl: f64 = (0..n_eq.min(lambda.len())).map(|k| problem.a(k, i) * lambda[k]).sum();
        let g = grad_f - atl;
        let (l, u) = (problem.lower[i], problem.upper[i]);
        let st = if x[i] <= l {
            (-g).max(0.0)
        } else if x[i] >= u {
            g.max(0.0)
        } else {
            g.abs()
        };
        stationarity(i, st);
        max_st = max_st.max(st);
        let denom = grad_f.abs() + atl.abs();
        if denom > 0.0 {
            max_st_rel = max_st_rel.max(st / denom);
        }
        max_bv = max_bv.max((l - x[i]).max(x[i] - u).max(0.0));
        let mut comp = 0.0f64;
        if l.is_finite() {
            comp = comp.max(g.max(0.0) * (x[i] - l).abs());
        }
        if u.is_finite() {
            comp = comp.max((-g).max(0.0) * (u - x[i]).abs());
        }
        max_comp = max_comp.max(comp);
    }
    let (mut max_pr, mut max_pr_rel) = (0.0f64, 0.0f64);
    for k in 0..n_eq {
        let row = problem.a_row(k);
        let ax: f64 = (0..n).map(|i| row[i] * x[i]).sum();
        let scale: f64 = problem.b[k].abs() + (0..n).map(|i| (row[i] * x[i]).abs()).sum::<f64>();
        let r = problem.b[k] - ax;
        primal(k, r);
        max_pr = max_pr.max(r.abs());
        if scale > 0.0 {
            max_pr_rel = max_pr_rel.max(r.abs() / scale);
        }
    }
    KktMaxima {
        max_stationarity: max_st,
        max_stationarity_relative: max_st_rel,
        max_primal_residual: max_pr,
        max_primal_residual_relative: max_pr_rel,
        max_bound_violation: max_bv,
        max_complementarity: max_comp,
    }
}
