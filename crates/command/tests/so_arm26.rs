//! Static optimisation of arm26 motions assembled from the engine: against OpenSim 4.6's
//! StaticOptimization (interior samples), KKT conditions at every row, the Clarabel oracle,
//! out-of-reach targets with and without reserves, and the muscle-state (paper loop) variant.

use exo_command::so_problem::{
    CentralPathSolver, CentralPathStatus, OPENSIM_CONVERGENCE_CRITERION, Reserve, SoAssembly, SoVariableKind,
    opensim_barrier_parameter,
};
mod common;

use common::clarabel_oracle;
use exo_command::{SoStatus, StaticOptimizer, kkt_report};
use exo_msk::ids::{BodyId, CoordinateId, MuscleId};
use exo_msk::model::{Model, compile};
use exo_msk::motion::{Motion, MotionOptions, motion_from_table};
use exo_msk::workspace::{equilibrate_muscles, realize_dynamics, realize_position, realize_velocity};
use exo_msk::{State, Workspace};
use nalgebra::Vector3;
use std::path::PathBuf;

/// End angle of the references' minimum-jerk motion, rad (the files' 1.5708, not π/2).
#[allow(clippy::approx_constant)]
const Q_END: f64 = 1.5708;

const MUSCLES: [&str; 6] = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"];

fn shared() -> Option<PathBuf> {
    exo_osim::shared_or_skip(module_path!())
}

/// arm26 (the embedded model, proven equal to ../shared/models/arm26.osim) with the shoulder
/// locked at 0 and `kg` in the hand at 0.35 m.
fn model(kg: f64, lock_shoulder: bool) -> Model {
    let mut m = compile(&exo_msk::model::arm26_document()).unwrap();
    if lock_shoulder {
        let c = m.names.coordinate("r_shoulder_elev").unwrap();
        m.lock_coordinate(c, Some(0.0));
    }
    if kg > 0.0 {
        let b = m.names.body("r_ulna_radius_hand").unwrap();
        m.add_point_mass(b, kg, Vector3::new(0.0, -0.35, 0.0));
    }
    m
}

/// Minimum-jerk elbow motion 0 -> 1.5708 rad over `t_end`, every 1/120 s, analytic derivatives.
fn min_jerk(model: &Model, t_end: f64, scale: f64) -> Motion {
    let n = (t_end * 120.0).round() as usize + 1;
    let mut rows = Vec::new();
    for i in 0..n {
        let t = i as f64 / 120.0;
        let s = t / t_end;
        let q = Q_END * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
        let u = Q_END * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / t_end;
        let a = Q_END * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (t_end * t_end);
        rows.push(vec![t, q, u * scale, a * scale * scale]);
    }
    let table = exo_osim::Table {
        name: "min_jerk".into(),
        labels: ["time", "r_elbow_flex", "r_elbow_flex_speed", "r_elbow_flex_acceleration"].map(String::from).to_vec(),
        rows,
        in_degrees: false,
        source: "min_jerk".into(),
    };
    motion_from_table(model, &table, &MotionOptions::default()).unwrap()
}

/// The reference's own motion columns (time, q, u, u̇ of the elbow).
fn reference_motion(model: &Model, reference: &exo_osim::Table) -> Motion {
    let cols: Vec<usize> = ["time", "r_elbow_flex", "r_elbow_flex_speed", "r_elbow_flex_acceleration"]
        .iter()
        .map(|l| reference.column(l).unwrap())
        .collect();
    let table = exo_osim::Table {
        name: "ref".into(),
        labels: ["time", "r_elbow_flex", "r_elbow_flex_speed", "r_elbow_flex_acceleration"].map(String::from).to_vec(),
        rows: reference.rows.iter().map(|r| cols.iter().map(|&k| r[k]).collect()).collect(),
        in_degrees: false,
        source: reference.source.clone(),
    };
    motion_from_table(model, &table, &MotionOptions::default()).unwrap()
}

struct Solved {
    x: Vec<Vec<f64>>,
    status: Vec<SoStatus>,
    /// OpenSim-compatible (central-path) activations.
    central: Vec<Vec<f64>>,
}

/// Solve every row; check KKT at each and return the activations.
fn solve_all(model: &Model, motion: &Motion, reserves: &[Reserve], check_kkt: bool) -> Solved {
    let mut asm = SoAssembly::new(model, reserves, 2.0).unwrap();
    let mut ws = Workspace::new(model);
    let mut opt = StaticOptimizer::new(asm.n_eq(), asm.n_var());
    let mut x = vec![0.0; asm.n_var()];
    let mut xc = vec![0.0; asm.n_var()];
    let mut central = CentralPathSolver::new(asm.n_eq(), asm.n_var());
    let mu = opensim_barrier_parameter(OPENSIM_CONVERGENCE_CRITERION);
    let mut out = Solved { x: Vec::new(), status: Vec::new(), central: Vec::new() };
    for r in 0..motion.n_rows() {
        realize_position(model, motion.q_row(r), &mut ws);
        realize_velocity(model, motion.u_row(r), &mut ws);
        asm.assemble_rigid_tendon(model, &ws, motion.udot_row(r), None).unwrap();
        let problem = asm.problem().unwrap();
        let o = opt.solve(&problem, &mut x);
        if check_kkt && o.status == SoStatus::Optimal {
            let k = kkt_report(&problem, &x, opt.lambda());
            assert!(k.max_bound_violation == 0.0, "row {r}: bounds violated by {:e}", k.max_bound_violation);
            assert!(
                k.max_primal_residual_relative < 1e-10,
                "row {r}: primal residual {:e}",
                k.max_primal_residual_relative
            );
            assert!(k.max_stationarity_relative < 1e-9, "row {r}: stationarity {:e}", k.max_stationarity_relative);
            assert!(k.max_complementarity < 1e-12, "row {r}: complementarity {:e}", k.max_complementarity);
        }
        out.x.push(x.clone());
        out.status.push(o.status);
        if o.status == SoStatus::Optimal {
            let st = central.solve(&problem, mu, &mut xc);
            let CentralPathStatus::Converged { iterations } = st else { panic!("row {r}: central path {st:?}") };
            if r % 30 == 0 {
                eprintln!("row {r}: central path in {iterations} dual Newton iterations");
            }
            check_central_path(&problem, mu, &xc, central.lambda(), r);
        } else {
            xc.iter_mut().for_each(|v| *v = f64::NAN);
        }
        out.central.push(xc.clone());
    }
    out
}

/// Stationarity of the barrier problem, feasibility and strict interiority.
fn check_central_path(problem: &exo_command::SoProblem, mu: f64, x: &[f64], lambda: &[f64], r: usize) {
    let p = problem.exponent();
    for i in 0..problem.n_var() {
        let (l, u) = (problem.lower()[i], problem.upper()[i]);
        assert!(x[i] > l && x[i] < u, "row {r}: x[{i}] = {} not inside ({l}, {u})", x[i]);
        let mut g = problem.weight(i) * p * x[i].abs().powf(p - 1.0) * x[i].signum();
        if l.is_finite() {
            g -= mu / (x[i] - l);
        }
        if u.is_finite() {
            g += mu / (u - x[i]);
        }
        let at: f64 = (0..problem.n_eq()).map(|k| problem.a(k, i) * lambda[k]).sum();
        assert!((g - at).abs() <= 1e-9 * (g.abs() + at.abs() + mu), "row {r}: barrier stationarity {g} vs {at}");
    }
    let mut res = vec![0.0; problem.n_eq()];
    problem.residual_into(x, &mut res);
    for (k, rk) in res.iter().enumerate() {
        let scale = problem.b()[k].abs() + problem.a_row(k).iter().zip(x).map(|(a, v)| (a * v).abs()).sum::<f64>();
        assert!(rk.abs() <= 1e-11 * scale, "row {r}: central path residual {rk:e}");
    }
}

#[test]
fn against_opensim_interior_samples() {
    let Some(shared) = shared() else { return };
    let mut report = Vec::new();
    for (kg, file) in [
        (0.0, "static_optimization_T1_m0.csv"),
        (2.0, "static_optimization_T1_m2_r035.csv"),
        (5.0, "static_optimization_T1_m5_r035.csv"),
    ] {
        let reference = exo_osim::read_table(&shared.join("reference/opensim").join(file)).unwrap();
        let m = model(kg, true);
        let motion = reference_motion(&m, &reference);
        assert_eq!(motion.n_rows(), reference.rows.len());
        let solved = solve_all(&m, &motion, &[], true);
        let n = motion.n_rows();
        let mut worst = (0.0f64, 0usize, "");
        let mut worst_exact = 0.0f64;
        for r in 5..n - 5 {
            assert_eq!(solved.status[r], SoStatus::Optimal, "{file} row {r}");
            for (i, name) in MUSCLES.iter().enumerate() {
                let want = reference.rows[r][reference.column(&format!("{name}_activation")).unwrap()];
                let d = (solved.central[r][i] - want).abs();
                if d > worst.0 {
                    worst = (d, r, name);
                }
                worst_exact = worst_exact.max((solved.x[r][i] - want).abs());
            }
        }
        eprintln!(
            "{file}: worst interior activation deviation {:.3e} ({} at row {}); exact optimum {:.3e}",
            worst.0, worst.2, worst.1, worst_exact
        );
        report.push((file, worst.0));
    }
    for (file, d) in report {
        assert!(d <= 2e-3, "{file}: activation deviation {d:e} > 2e-3");
    }
}

#[test]
fn kkt_and_clarabel_agree_along_the_motion() {
    for kg in [0.0, 5.0] {
        let m = model(kg, true);
        let motion = min_jerk(&m, 1.0, 1.0);
        let fast = solve_all(&m, &motion, &[], true);
        // clarabel oracle
        let mut asm = SoAssembly::new(&m, &[], 2.0).unwrap();
        let mut ws = Workspace::new(&m);
        let mut worst = 0.0f64;
        for r in 0..motion.n_rows() {
            realize_position(&m, motion.q_row(r), &mut ws);
            realize_velocity(&m, motion.u_row(r), &mut ws);
            asm.assemble_rigid_tendon(&m, &ws, motion.udot_row(r), None).unwrap();
            let x = clarabel_oracle::solve(&asm.problem().unwrap()).x;
            for i in 0..x.len() {
                worst = worst.max((x[i] - fast.x[r][i]).abs());
            }
        }
        assert!(worst < 1e-6, "{kg} kg: fast vs clarabel {worst:e}");
    }
}

#[test]
fn two_free_coordinates_kkt() {
    // shoulder free and held still: two equations (six muscles, three of them biarticular)
    let m = model(2.0, false);
    let motion = min_jerk(&m, 1.0, 0.3);
    let solved = solve_all(&m, &motion, &[], true);
    let optimal = solved.status.iter().filter(|s| **s == SoStatus::Optimal).count();
    eprintln!("two equations: {optimal} of {} rows optimal, the others out of reach", solved.status.len());
    // with reserves every row is reachable and optimal
    let reserves: Vec<Reserve> =
        (0..2).map(|c| Reserve { coordinate: CoordinateId::from_index(c), optimal_force: 10.0 }).collect();
    let solved = solve_all(&m, &motion, &reserves, true);
    assert!(solved.status.iter().all(|s| *s == SoStatus::Optimal));
}

#[test]
fn out_of_reach_target_reports_a_residual_and_reserves_cover_it() {
    // 60 kg in the hand cannot be lifted by arm26's elbow flexors
    let m = model(60.0, true);
    let motion = min_jerk(&m, 1.0, 1.0);
    let elbow = m.names.coordinate("r_elbow_flex").unwrap();
    let mut asm = SoAssembly::new(&m, &[], 2.0).unwrap();
    let mut ws = Workspace::new(&m);
    let mut opt = StaticOptimizer::new(1, asm.n_var());
    let mut x = vec![0.0; asm.n_var()];
    let mut res = vec![0.0; 1];
    let r = 60;
    realize_position(&m, motion.q_row(r), &mut ws);
    realize_velocity(&m, motion.u_row(r), &mut ws);
    asm.assemble_rigid_tendon(&m, &ws, motion.udot_row(r), None).unwrap();
    let o = opt.solve(&asm.problem().unwrap(), &mut x);
    asm.residual(&x, &mut res);
    let SoStatus::Infeasible { max_residual } = o.status else { panic!("expected out of reach, got {:?}", o.status) };
    let mut xc = vec![0.0; asm.n_var()];
    let st = CentralPathSolver::new(1, asm.n_var()).solve(&asm.problem().unwrap(), 1e-5, &mut xc);
    assert_eq!(st, CentralPathStatus::NotInterior);
    assert!(max_residual > 10.0 && (res[0].abs() - max_residual).abs() < 1e-9 * max_residual);
    // flexors saturate at 1, extensors at their minimum
    for (i, v) in asm.variables().iter().enumerate() {
        let SoVariableKind::Muscle(mu) = v.kind else { unreachable!() };
        let flexor = ws.moment_arm(&m, m.muscles[mu.index()].path, elbow.index()) > 0.0;
        assert_eq!(x[i], if flexor { 1.0 } else { 0.01 }, "{}", v.name);
    }
    // a reserve covers exactly the residual
    let reserve = [Reserve { coordinate: elbow, optimal_force: 100.0 }];
    let mut asm = SoAssembly::new(&m, &reserve, 2.0).unwrap();
    asm.assemble_rigid_tendon(&m, &ws, motion.udot_row(r), None).unwrap();
    let mut opt = StaticOptimizer::new(1, asm.n_var());
    let mut x = vec![0.0; asm.n_var()];
    let o = opt.solve(&asm.problem().unwrap(), &mut x);
    assert_eq!(o.status, SoStatus::Optimal);
    asm.residual(&x, &mut res);
    assert!(res[0].abs() < 1e-9, "residual with reserve {}", res[0]);
    assert_eq!(asm.variables().last().unwrap().name, "r_elbow_flex_reserve");
    // bad reserves are errors
    let shoulder = m.names.coordinate("r_shoulder_elev").unwrap();
    assert!(SoAssembly::new(&m, &[Reserve { coordinate: shoulder, optimal_force: 1.0 }], 2.0).is_err());
    assert!(SoAssembly::new(&m, &[Reserve { coordinate: elbow, optimal_force: -1.0 }], 2.0).is_err());
    assert!(SoAssembly::new(&m, &[], 1.0).is_err());
}

#[test]
fn muscle_state_variant_reproduces_the_muscle_forces() {
    let m = model(2.0, true);
    let mut ws = Workspace::new(&m);
    let mut state = State::default_for(&m);
    state.q_mut(&m)[1] = 0.8;
    state.u_mut(&m)[1] = 0.5;
    let acts = [0.05, 0.1, 0.2, 0.4, 0.3, 0.6];
    for (i, a) in acts.iter().enumerate() {
        state.set_activation(&m, MuscleId::from_index(i), *a);
    }
    equilibrate_muscles(&m, &mut state, &mut ws).unwrap();
    let nq = m.nq();
    realize_position(&m, &state.y[..nq], &mut ws);
    realize_velocity(&m, &state.y[nq..2 * nq], &mut ws);
    realize_dynamics(&m, &state.y, &acts, &mut ws);
    let mut asm = SoAssembly::new(&m, &[], 2.0).unwrap();
    let udot = vec![0.0, 1.0];
    asm.assemble_muscle_state(&m, &ws, &udot, None).unwrap();
    // activation x optimal force + passive = the muscle's tendon force at its state
    for (i, a) in acts.iter().enumerate() {
        let f = a * asm.optimal_forces()[i] + asm.passive_forces()[i];
        let t = ws.muscles[i].tendon_force_n;
        assert!((f - t).abs() < 1e-6 * t.max(1.0), "{}: {f} vs tendon {t}", MUSCLES[i]);
    }
    // b + Σ r passive = inverse dynamics
    let tau = asm.inverse_dynamics_forces()[1];
    let passive_moment: f64 = (0..6).map(|i| ws.moment_arm(&m, m.muscles[i].path, 1) * asm.passive_forces()[i]).sum();
    assert!((asm.b()[0] + passive_moment - tau).abs() < 1e-12);
    // the rigid-tendon variant needs only the velocity stage, the muscle-state one the dynamics stage
    let mut ws2 = Workspace::new(&m);
    realize_position(&m, &state.y[..nq], &mut ws2);
    realize_velocity(&m, &state.y[nq..2 * nq], &mut ws2);
    assert!(asm.assemble_muscle_state(&m, &ws2, &udot, None).is_err());
    assert!(asm.assemble_rigid_tendon(&m, &ws2, &udot, None).is_ok());
    assert!(asm.assemble_rigid_tendon(&m, &ws2, &[0.0], None).is_err());
    let _ = BodyId::GROUND;
}
