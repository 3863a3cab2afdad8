//! Clarabel (Goulart & Chen 2024, arXiv:2405.12762), an independent interior-point QP solver, as the
//! oracle of the fast static-optimisation solver. Test and bench code only: the library does not depend on
//! clarabel. Used by the tests through `mod common;` and by `benches/static_optimization.rs` through
//! `#[path]`.
//!
//! Same two phases as the library's contract: the feasible QP min Σ w_i x_i², A x = b, l <= x <= u; if that
//! fails (b out of reach), the least-squares variant over (x, r): min ½||r||² + 1e-10·Σ w_i x_i²,
//! A x + r = b, l <= x <= u (always feasible), whose x minimises the residual and then the objective.
#![allow(dead_code)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT,
};
use exo_command::{SoProblem, SoStatus};

/// Objective weight of Σ w x² in the least-squares phase (lexicographic: the residual first).
const LEAST_SQUARES_REGULARISATION: f64 = 1e-10;

/// What the oracle returns: the information `StaticOptimizer` gives (its `SoOutcome`, `lambda()` and
/// `residual()`), owned.
#[derive(Debug, Clone)]
pub struct ClarabelSolution {
    /// The solution (clipped to the bounds in the least-squares phase).
    pub x: Vec<f64>,
    /// Equality multipliers λ, convention ∇f(x) = Aᵀλ + (bound multipliers); in the least-squares phase the
    /// residual multipliers scaled by 1 / regularisation.
    pub lambda: Vec<f64>,
    /// b - A x per equality.
    pub residual: Vec<f64>,
    /// `Optimal`, `Infeasible` (least-squares phase ran and converged) or `MaxIterations` (clarabel failed).
    pub status: SoStatus,
    /// Objective Σ w_i x_i² at `x`.
    pub objective: f64,
    /// Interior-point iterations over both phases.
    pub iterations: usize,
    /// True when the least-squares (out-of-reach) phase ran.
    pub saturation_phase: bool,
}

/// Solve a p = 2 problem through clarabel (panics on another exponent: the oracle covers only the QP).
pub fn solve(problem: &SoProblem) -> ClarabelSolution {
    assert_eq!(problem.exponent(), 2.0, "the clarabel oracle solves p = 2 only");
    let (n_eq, n_var) = (problem.n_eq(), problem.n_var());
    let first = clarabel_qp(problem, None);
    let mut iterations = first.iterations;
    let mut saturation_phase = false;
    let mut converged = first.solved;
    let mut x = vec![0.0; n_var];
    let mut lambda = vec![0.0; n_eq];
    if first.solved {
        x.copy_from_slice(&first.x[..n_var]);
        for k in 0..n_eq {
            // clarabel: P x + Aᵀ z = 0, so λ = -z for the equality rows
            lambda[k] = -first.z[k];
        }
    } else {
        saturation_phase = true;
        let second = clarabel_qp(problem, Some(LEAST_SQUARES_REGULARISATION));
        iterations += second.iterations;
        converged = second.solved;
        for i in 0..n_var {
            x[i] = second.x[i].clamp(problem.lower()[i], problem.upper()[i]);
        }
        for k in 0..n_eq {
            lambda[k] = -second.z[k] / LEAST_SQUARES_REGULARISATION;
        }
    }
    let mut residual = vec![0.0; n_eq];
    problem.residual_into(&x, &mut residual);
    let max_abs_residual = residual.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let status = if !converged {
        SoStatus::MaxIterations
    } else if saturation_phase {
        SoStatus::Infeasible { max_residual: max_abs_residual }
    } else {
        SoStatus::Optimal
    };
    let objective = problem.objective(&x);
    ClarabelSolution { x, lambda, residual, status, objective, iterations, saturation_phase }
}

struct ClarabelRun {
    x: Vec<f64>,
    z: Vec<f64>,
    solved: bool,
    iterations: usize,
}

/// p = 2 QP through clarabel. `least_squares = Some(reg)`: variables (x, r), objective
/// ½||r||² + reg·Σ w x², constraint A x + r = b (always feasible).
fn clarabel_qp(problem: &SoProblem, least_squares: Option<f64>) -> ClarabelRun {
    let (n_eq, n_var) = (problem.n_eq(), problem.n_var());
    let (lower, upper) = (problem.lower(), problem.upper());
    let n_tot = n_var + if least_squares.is_some() { n_eq } else { 0 };
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n_var {
        // objective w x² = ½ (2w) x²
        let scale = least_squares.unwrap_or(1.0);
        pi.push(i);
        pj.push(i);
        pv.push(2.0 * problem.weight(i) * scale);
    }
    if least_squares.is_some() {
        for k in 0..n_eq {
            pi.push(n_var + k);
            pj.push(n_var + k);
            pv.push(1.0);
        }
    }
    let p_mat = CscMatrix::new_from_triplets(n_tot, n_tot, pi, pj, pv);
    let q = vec![0.0; n_tot];
    let (mut ai, mut aj, mut av, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..n_eq {
        for i in 0..n_var {
            let v = problem.a(k, i);
            if v != 0.0 {
                ai.push(k);
                aj.push(i);
                av.push(v);
            }
        }
        if least_squares.is_some() {
            ai.push(k);
            aj.push(n_var + k);
            av.push(1.0);
        }
        rhs.push(problem.b()[k]);
    }
    let mut row = n_eq;
    for i in 0..n_var {
        if upper[i].is_finite() {
            ai.push(row);
            aj.push(i);
            av.push(1.0);
            rhs.push(upper[i]);
            row += 1;
        }
        if lower[i].is_finite() {
            ai.push(row);
            aj.push(i);
            av.push(-1.0);
            rhs.push(-lower[i]);
            row += 1;
        }
    }
    let a_mat = CscMatrix::new_from_triplets(row, n_tot, ai, aj, av);
    let cones: Vec<SupportedConeT<f64>> =
        if row > n_eq { vec![ZeroConeT(n_eq), NonnegativeConeT(row - n_eq)] } else { vec![ZeroConeT(n_eq)] };
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        max_iter: 200,
        ..DefaultSettings::default()
    };
    let fail = |iterations| ClarabelRun { x: vec![0.0; n_tot], z: vec![0.0; row], solved: false, iterations };
    let mut solver = match DefaultSolver::new(&p_mat, &q, &a_mat, &rhs, &cones, settings) {
        Ok(s) => s,
        Err(_) => return fail(0),
    };
    solver.solve();
    let sol = &solver.solution;
    let solved = matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    if !solved {
        return fail(sol.iterations as usize);
    }
    ClarabelRun { x: sol.x.clone(), z: sol.z.clone(), solved, iterations: sol.iterations as usize }
}
