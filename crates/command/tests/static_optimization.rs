//! Fast static-optimisation solver against Clarabel, an independent dual reference and the KKT conditions.

mod common;

use common::{Data, Rng, clarabel_oracle, max_abs_diff, random_feasible, random_infeasible, reference_dual};
use exo_command::{SoProblem, SoStatus, StaticOptimizer, kkt_report};

fn solve(opt: &mut StaticOptimizer, d: &Data, p: f64) -> (Vec<f64>, exo_command::SoOutcome, Vec<f64>) {
    let prob = d.problem(p);
    let mut x = vec![0.0; d.n_var];
    let out = opt.solve(&prob, &mut x);
    (x, out, opt.lambda().to_vec())
}

fn assert_kkt(d: &Data, p: f64, x: &[f64], lam: &[f64], tag: &str) -> (f64, f64) {
    let k = kkt_report(&d.problem(p), x, lam);
    assert!(k.max_stationarity_relative <= 1e-9, "{tag}: stationarity {k:?}");
    assert!(k.max_primal_residual_relative <= 1e-9, "{tag}: primal {k:?}");
    assert!(k.max_bound_violation == 0.0, "{tag}: bounds {k:?}");
    assert!(k.max_complementarity <= 1e-9, "{tag}: complementarity {k:?}");
    (k.max_stationarity_relative, k.max_primal_residual_relative)
}

#[test]
fn feasible_p2_matches_clarabel_and_kkt() {
    let mut rng = Rng(0x5eed_0001);
    let mut fast = StaticOptimizer::new(3, 43);
    let (mut worst_x, mut worst_obj, mut worst_kkt, mut max_iter) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    let mut count = 0;
    for n_eq in 1..=3 {
        for case in 0..60 {
            let n_mus = rng.int(6, 40);
            let reserves = case % 3 == 0;
            let d = random_feasible(&mut rng, n_eq, n_mus, reserves, case % 2 == 0);
            let (x, out, lam) = solve(&mut fast, &d, 2.0);
            let tag = format!("n_eq {n_eq} case {case} n_mus {n_mus} reserves {reserves}");
            assert_eq!(out.status, SoStatus::Optimal, "{tag}: {out:?}");
            let (st, pr) = assert_kkt(&d, 2.0, &x, &lam, &tag);
            worst_kkt = worst_kkt.max(st).max(pr);
            max_iter = max_iter.max(out.iterations);
            let outc = clarabel_oracle::solve(&d.problem(2.0));
            let xc = &outc.x;
            assert_eq!(outc.status, SoStatus::Optimal, "{tag}: clarabel {outc:?}");
            // scale the comparison for reserves (large, weakly weighted)
            let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let dx = max_abs_diff(&x, xc) / scale;
            let dobj = (out.objective - outc.objective).abs() / outc.objective.abs().max(1e-300);
            assert!(dx <= 1e-7, "{tag}: x differs by {dx:e}");
            assert!(dobj <= 1e-9, "{tag}: objective differs by {dobj:e}");
            // the fast solution is never worse than the interior-point one (it is exactly feasible)
            worst_x = worst_x.max(dx);
            worst_obj = worst_obj.max(dobj);
            count += 1;
        }
    }
    eprintln!(
        "p=2 feasible, {count} problems: max |x - x_clarabel|/scale = {worst_x:.2e}, max rel objective diff = {worst_obj:.2e}, worst KKT (relative) = {worst_kkt:.2e}, max iterations = {max_iter}"
    );
}

#[test]
fn feasible_p3_matches_dual_reference() {
    let mut rng = Rng(0x5eed_0003);
    let mut fast = StaticOptimizer::new(1, 1); // grows on first use
    let (mut worst_x, mut worst_obj, mut max_iter) = (0.0f64, 0.0f64, 0usize);
    for &p in &[3.0, 1.5, 2.0] {
        for n_eq in 1..=3 {
            let cases = if n_eq == 3 { 12 } else { 25 };
            for case in 0..cases {
                let n_mus = rng.int(6, if n_eq == 3 { 16 } else { 40 });
                let reserves = case % 4 == 1;
                let d = random_feasible(&mut rng, n_eq, n_mus, reserves, case % 2 == 1);
                let (x, out, lam) = solve(&mut fast, &d, p);
                let tag = format!("p {p} n_eq {n_eq} case {case} n_mus {n_mus} reserves {reserves}");
                assert_eq!(out.status, SoStatus::Optimal, "{tag}: {out:?}");
                assert_kkt(&d, p, &x, &lam, &tag);
                max_iter = max_iter.max(out.iterations);
                let (xr, _) = reference_dual(&d, p);
                let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                let dx = max_abs_diff(&x, &xr) / scale;
                let prob = d.problem(p);
                let (f, fr) = (prob.objective(&x), prob.objective(&xr));
                let dobj = (f - fr).abs() / fr.abs();
                assert!(dx <= 1e-7, "{tag}: x differs from the reference by {dx:e}");
                assert!(dobj <= 1e-9, "{tag}: objective differs by {dobj:e}");
                worst_x = worst_x.max(dx);
                worst_obj = worst_obj.max(dobj);
            }
        }
    }
    eprintln!(
        "p in {{3, 1.5, 2}} vs nested-bisection dual reference: max |dx|/scale = {worst_x:.2e}, max rel objective diff = {worst_obj:.2e}, max iterations = {max_iter}"
    );
}

/// Least-squares residual within the box by Clarabel: min ½||r||², A x + r = b (reference for r).
fn clarabel_min_residual(d: &Data) -> Vec<f64> {
    let out = clarabel_oracle::solve(&d.problem(2.0));
    assert!(matches!(out.status, SoStatus::Infeasible { .. }), "clarabel: {out:?}");
    out.residual
}

#[test]
fn infeasible_gives_least_residual_saturated_point() {
    let mut rng = Rng(0x5eed_0002);
    let mut fast = StaticOptimizer::new(3, 40);
    let (mut worst_r, mut worst_x) = (0.0f64, 0.0f64);
    for &p in &[2.0, 3.0] {
        for n_eq in 1..=3 {
            for case in 0..30 {
                let n_mus = rng.int(6, 40);
                let d = random_infeasible(&mut rng, n_eq, n_mus, case % 2 == 0);
                let prob = d.problem(p);
                let mut x = vec![0.0; d.n_var];
                let out = fast.solve(&prob, &mut x);
                let tag = format!("p {p} n_eq {n_eq} case {case} n_mus {n_mus}");
                let max_res = match out.status {
                    SoStatus::Infeasible { max_residual } => max_residual,
                    s => panic!("{tag}: expected Infeasible, got {s:?} ({out:?})"),
                };
                let r = fast.residual().to_vec();
                assert!((max_res - r.iter().fold(0.0f64, |m, v| m.max(v.abs()))).abs() <= 1e-12 * max_res);
                // within bounds
                for i in 0..d.n_var {
                    assert!(x[i] >= d.lower[i] && x[i] <= d.upper[i], "{tag}: bounds");
                }
                // least-squares optimality: x_i at the bound selected by sign((Aᵀr)_i)
                let rn = r.iter().map(|v| v * v).sum::<f64>().sqrt();
                for i in 0..d.n_var {
                    let t: f64 = (0..n_eq).map(|k| d.a[k * d.n_var + i] * r[k]).sum();
                    let cn: f64 = (0..n_eq).map(|k| d.a[k * d.n_var + i].powi(2)).sum::<f64>().sqrt();
                    let tol = 1e-8 * cn * rn;
                    if t > tol {
                        assert_eq!(x[i], d.upper[i], "{tag}: var {i} should be at upper");
                    }
                    if t < -tol {
                        assert_eq!(x[i], d.lower[i], "{tag}: var {i} should be at lower");
                    }
                }
                // the residual is Clarabel's least-squares residual (unique)
                let rc = clarabel_min_residual(&d);
                let scale = d.b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let dr = max_abs_diff(&r, &rc) / scale;
                assert!(dr <= 1e-7, "{tag}: residual differs from clarabel by {dr:e}: {r:?} vs {rc:?}");
                worst_r = worst_r.max(dr);
                if p == 2.0 {
                    // the lexicographic point: compare x with clarabel's regularised least-squares solution
                    let xc = clarabel_oracle::solve(&prob).x;
                    let dx = max_abs_diff(&x, &xc);
                    assert!(dx <= 1e-6, "{tag}: x differs from clarabel by {dx:e}");
                    worst_x = worst_x.max(dx);
                }
            }
        }
    }
    eprintln!("infeasible: max |r - r_clarabel|/|b| = {worst_r:.2e}, max |x - x_clarabel| (p=2) = {worst_x:.2e}");
}

#[test]
fn infeasible_with_partial_reserves_uses_objective_among_minimisers() {
    // two equalities, a reserve on the first only; the second is out of reach: the first must still be
    // met exactly and the reserve/muscles shared by the objective
    let mut rng = Rng(0x5eed_0004);
    let mut fast = StaticOptimizer::new(2, 41);
    for case in 0..20 {
        let n_mus = rng.int(6, 30);
        let mut d = random_infeasible(&mut rng, 2, n_mus, case % 2 == 0);
        let n_var = n_mus + 1;
        let mut a = vec![0.0; 2 * n_var];
        for k in 0..2 {
            for i in 0..n_mus {
                a[k * n_var + i] = d.a[k * d.n_var + i];
            }
        }
        a[n_var - 1] = 1.0;
        d.a = a;
        d.n_var = n_var;
        d.lower.push(f64::NEG_INFINITY);
        d.upper.push(f64::INFINITY);
        d.weights.push(0.01);
        let (x, out, _) = solve(&mut fast, &d, 2.0);
        assert!(matches!(out.status, SoStatus::Infeasible { .. }), "case {case}: {out:?}");
        let r = fast.residual();
        assert!(r[0].abs() <= 1e-9 * d.b[0].abs().max(1.0), "case {case}: row 0 residual {}", r[0]);
        let xc = clarabel_oracle::solve(&d.problem(2.0)).x;
        let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let dx = max_abs_diff(&x, &xc) / scale;
        assert!(dx <= 1e-5, "case {case}: x differs from clarabel by {dx:e}\n{x:?}\n{xc:?}");
    }
}

#[test]
fn one_equality_closed_form_and_edges() {
    // a_i = clip(λ c_i / 2, a_min, 1) with λ from the constraint
    let c = [30.0, 20.0, 10.0, -5.0, 0.0, 15.0];
    let lower = [0.01; 6];
    let upper = [1.0; 6];
    let mut opt = StaticOptimizer::new(1, 6);
    for &b in &[0.0, 1.0, 10.0, 40.0, 70.0, 74.9] {
        let bb = [b];
        let prob = SoProblem::new(1, 6, &c, &bb, &lower, &upper).unwrap();
        let mut x = [0.0; 6];
        let out = opt.solve(&prob, &mut x);
        assert_eq!(out.status, SoStatus::Optimal, "b = {b}: {out:?}");
        let lam = opt.lambda()[0];
        for i in 0..6 {
            let expect = (lam * c[i] / 2.0).clamp(0.01, 1.0);
            assert!((x[i] - expect).abs() <= 1e-15, "b {b} i {i}: {} vs {expect}", x[i]);
        }
        let ax: f64 = c.iter().zip(&x).map(|(a, v)| a * v).sum();
        assert!((ax - b).abs() <= 1e-12 * (b.abs() + 1.0), "b {b}: {ax}");
    }
    // out of reach above: everything that helps at its upper bound, c = 0 at the minimum
    let bb = [100.0];
    let prob = SoProblem::new(1, 6, &c, &bb, &lower, &upper).unwrap();
    let mut x = [0.0; 6];
    let out = opt.solve(&prob, &mut x);
    assert_eq!(x, [1.0, 1.0, 1.0, 0.01, 0.01, 1.0]);
    let reach = 30.0 + 20.0 + 10.0 - 0.05 + 15.0;
    match out.status {
        SoStatus::Infeasible { max_residual } => assert!((max_residual - (100.0 - reach)).abs() < 1e-12),
        s => panic!("{s:?}"),
    }
    assert!((opt.residual()[0] - (100.0 - reach)).abs() < 1e-12);
    // exactly at the reachable maximum: optimal, saturated
    let bb = [reach];
    let prob = SoProblem::new(1, 6, &c, &bb, &lower, &upper).unwrap();
    let out = opt.solve(&prob, &mut x);
    assert_eq!(out.status, SoStatus::Optimal);
    // below reach: lower side
    let bb = [-10.0];
    let prob = SoProblem::new(1, 6, &c, &bb, &lower, &upper).unwrap();
    let out = opt.solve(&prob, &mut x);
    assert!(matches!(out.status, SoStatus::Infeasible { .. }));
    assert_eq!(x, [0.01, 0.01, 0.01, 1.0, 0.01, 0.01]);
    // wrong output length: a status, not a panic
    let mut short = [0.0; 3];
    let out = opt.solve(&prob, &mut short);
    assert_eq!(out.status, SoStatus::InvalidOutputLength { expected: 6, found: 3 });
}

#[test]
fn input_validation() {
    use exo_command::SoError;
    let a = [1.0, 2.0];
    let b = [1.0];
    assert!(matches!(SoProblem::new(1, 2, &a, &b, &[0.0], &[1.0, 1.0]), Err(SoError::Length { what: "lower", .. })));
    assert!(matches!(SoProblem::new(1, 2, &a, &b, &[0.0, 2.0], &[1.0, 1.0]), Err(SoError::Bounds { index: 1, .. })));
    assert!(matches!(
        SoProblem::new(1, 2, &[1.0, f64::NAN], &b, &[0.0, 0.0], &[1.0, 1.0]),
        Err(SoError::NotFinite { what: "A", index: 1, .. })
    ));
    let prob = SoProblem::new(1, 2, &a, &b, &[0.0, 0.0], &[1.0, 1.0]).unwrap();
    assert!(matches!(prob.with_exponent(1.0), Err(SoError::Exponent(_))));
    assert!(matches!(prob.with_weights(&[1.0, 0.0]), Err(SoError::Weight { index: 1, .. })));
}

#[test]
fn warm_start_along_a_trajectory() {
    // slowly varying targets: warm-started solves agree with cold ones and need few iterations
    let mut rng = Rng(0x5eed_0005);
    let d0 = random_feasible(&mut rng, 2, 6, true, false);
    let mut warm = StaticOptimizer::new(2, d0.n_var);
    let mut cold = StaticOptimizer::new(2, d0.n_var).with_warm_start(false);
    let mut total_warm = 0;
    for step in 0..100 {
        let mut d = d0.clone();
        let t = step as f64 * 0.01;
        d.b[0] = d0.b[0] * (1.0 + 0.5 * t.sin());
        d.b[1] = d0.b[1] * (1.0 - 0.3 * t);
        let (xw, ow, _) = solve(&mut warm, &d, 2.0);
        let (xc, oc, _) = solve(&mut cold, &d, 2.0);
        assert_eq!(ow.status, SoStatus::Optimal);
        assert_eq!(oc.status, SoStatus::Optimal);
        let dx = max_abs_diff(&xw, &xc) / xw.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert!(dx <= 1e-10, "step {step}: warm and cold differ by {dx:e}");
        total_warm += ow.iterations;
    }
    eprintln!("warm-started 2-equality trajectory: {:.2} iterations per solve", total_warm as f64 / 100.0);
}

#[test]
fn degenerate_structures() {
    let mut opt = StaticOptimizer::new(3, 8);
    // duplicated (consistent) equality rows: rank-deficient A
    let row = [10.0, -5.0, 3.0, 8.0, 0.0, 2.0];
    let mut a = row.to_vec();
    a.extend_from_slice(&row);
    let b = [7.0, 7.0];
    let (l, u) = ([0.01; 6], [1.0; 6]);
    let prob = SoProblem::new(2, 6, &a, &b, &l, &u).unwrap();
    let mut x = [0.0; 6];
    let out = opt.solve(&prob, &mut x);
    assert_eq!(out.status, SoStatus::Optimal, "{out:?}");
    let prob1 = SoProblem::new(1, 6, &row, &b[..1], &l, &u).unwrap();
    let mut x1 = [0.0; 6];
    opt.solve(&prob1, &mut x1);
    assert!(max_abs_diff(&x, &x1) <= 1e-10, "{x:?} vs {x1:?}");
    // duplicated but inconsistent rows: infeasible, residual split evenly (least squares)
    let b = [7.0, 9.0];
    let prob = SoProblem::new(2, 6, &a, &b, &l, &u).unwrap();
    let out = opt.solve(&prob, &mut x);
    assert!(matches!(out.status, SoStatus::Infeasible { .. }), "{out:?}");
    let r = opt.residual();
    assert!((r[0] + 1.0).abs() <= 1e-9 && (r[1] - 1.0).abs() <= 1e-9, "{r:?}");
    // no equalities: the objective alone
    let prob = SoProblem::new(0, 6, &[], &[], &l, &u).unwrap();
    let out = opt.solve(&prob, &mut x);
    assert_eq!(out.status, SoStatus::Optimal);
    assert_eq!(x, [0.01; 6]);
    // all-zero A with b = 0 (feasible) and b != 0 (infeasible)
    let z = [0.0; 12];
    let prob = SoProblem::new(2, 6, &z, &[0.0, 0.0], &l, &u).unwrap();
    assert_eq!(opt.solve(&prob, &mut x).status, SoStatus::Optimal);
    let prob = SoProblem::new(2, 6, &z, &[1.0, 0.0], &l, &u).unwrap();
    assert!(matches!(opt.solve(&prob, &mut x).status, SoStatus::Infeasible { .. }));
}

#[test]
fn iteration_counts_by_exponent() {
    let mut rng = Rng(0x5eed_0006);
    for &p in &[1.5, 2.0, 3.0] {
        let mut fast = StaticOptimizer::new(3, 43).with_warm_start(false);
        let (mut worst, mut total, mut n) = (0, 0, 0);
        for case in 0..90 {
            let n_eq = 1 + case % 3;
            let n_mus = rng.int(6, 40);
            let d = random_feasible(&mut rng, n_eq, n_mus, case % 4 == 0, false);
            let (_, out, _) = solve(&mut fast, &d, p);
            assert_eq!(out.status, SoStatus::Optimal, "p {p} case {case}: {out:?}");
            worst = worst.max(out.iterations);
            total += out.iterations;
            n += 1;
        }
        eprintln!("p = {p}: cold-start iterations mean {:.1}, max {worst}", total as f64 / n as f64);
    }
}
