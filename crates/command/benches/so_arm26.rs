//! Static optimisation of arm26 end to end (muscle geometry + rigid-tendon optimal forces +
//! inverse dynamics + solve) along the T = 1 s minimum-jerk elbow motion with 5 kg in the hand
//! at 0.35 m, shoulder locked: 121 frames. OpenSim 4.6's StaticOptimization takes about 0.4 s.

use criterion::{Criterion, criterion_group, criterion_main};
use exo_command::StaticOptimizer;
use exo_command::so_problem::{
    CentralPathSolver, OPENSIM_CONVERGENCE_CRITERION, SoAssembly, opensim_barrier_parameter,
};
use exo_msk::Workspace;
use exo_msk::model::builtin::arm26;
use exo_msk::motion::{MotionOptions, motion_from_table};
use exo_msk::workspace::{realize_position, realize_velocity};
use nalgebra::Vector3;
use std::hint::black_box;

/// End angle of the references' minimum-jerk motion, rad (the files' 1.5708, not π/2).
#[allow(clippy::approx_constant)]
const Q_END: f64 = 1.5708;

fn bench(c: &mut Criterion) {
    let mut model = arm26();
    let shoulder = model.names.coordinate("r_shoulder_elev").expect("arm26 has r_shoulder_elev");
    model.lock_coordinate(shoulder, Some(0.0));
    let hand = model.names.body("r_ulna_radius_hand").expect("arm26 has r_ulna_radius_hand");
    model.add_point_mass(hand, 5.0, Vector3::new(0.0, -0.35, 0.0));
    // minimum-jerk elbow motion 0 -> 1.5708 rad, analytic derivatives, 120 Hz
    let rows: Vec<Vec<f64>> = (0..121)
        .map(|i| {
            let t = i as f64 / 120.0;
            let s = t;
            vec![
                t,
                Q_END * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)),
                Q_END * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)),
                Q_END * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)),
            ]
        })
        .collect();
    let table = exo_osim_table(rows);
    let motion = motion_from_table(&model, &table, &MotionOptions::default()).expect("motion");

    let mut asm = SoAssembly::new(&model, &[], 2.0).expect("assembly");
    let mut ws = Workspace::new(&model);
    let mut opt = StaticOptimizer::new(asm.n_eq(), asm.n_var());
    let mut x = vec![0.0; asm.n_var()];
    let mut forces = vec![0.0; asm.n_var()];
    c.bench_function("so_arm26_T1_m5_121_frames", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for r in 0..motion.n_rows() {
                realize_position(&model, motion.q_row(r), &mut ws);
                realize_velocity(&model, motion.u_row(r), &mut ws);
                asm.assemble_rigid_tendon(&model, &ws, motion.udot_row(r), None).expect("assemble");
                let problem = asm.problem().expect("problem");
                opt.solve(&problem, &mut x);
                asm.forces(&x, &mut forces);
                sum += forces[5];
            }
            black_box(sum)
        })
    });
    // the command-line default: OpenSim-compatible central-path solution
    let mut central = CentralPathSolver::new(asm.n_eq(), asm.n_var());
    let mu = opensim_barrier_parameter(OPENSIM_CONVERGENCE_CRITERION);
    c.bench_function("so_arm26_T1_m5_121_frames_central_path", |b| {
        b.iter(|| {
            for r in 0..motion.n_rows() {
                realize_position(&model, motion.q_row(r), &mut ws);
                realize_velocity(&model, motion.u_row(r), &mut ws);
                asm.assemble_rigid_tendon(&model, &ws, motion.udot_row(r), None).expect("assemble");
                central.solve(&asm.problem().expect("problem"), mu, &mut x);
            }
            black_box(x[5])
        })
    });
    // the parts: geometry alone, geometry + assembly
    c.bench_function("so_arm26_121_frames_geometry_only", |b| {
        b.iter(|| {
            for r in 0..motion.n_rows() {
                realize_position(&model, motion.q_row(r), &mut ws);
                realize_velocity(&model, motion.u_row(r), &mut ws);
            }
            black_box(ws.paths[0].length_m)
        })
    });
    c.bench_function("so_arm26_121_frames_geometry_and_assembly", |b| {
        b.iter(|| {
            for r in 0..motion.n_rows() {
                realize_position(&model, motion.q_row(r), &mut ws);
                realize_velocity(&model, motion.u_row(r), &mut ws);
                asm.assemble_rigid_tendon(&model, &ws, motion.udot_row(r), None).expect("assemble");
            }
            black_box(asm.b()[0])
        })
    });
    // including reading the motion (spline differentiation when no derivative columns are given)
    let q_only = exo_osim_table_q(&table);
    c.bench_function("so_arm26_T1_m5_121_frames_with_spline_motion", |b| {
        b.iter(|| {
            let motion = motion_from_table(&model, black_box(&q_only), &MotionOptions::default()).expect("motion");
            for r in 0..motion.n_rows() {
                realize_position(&model, motion.q_row(r), &mut ws);
                realize_velocity(&model, motion.u_row(r), &mut ws);
                asm.assemble_rigid_tendon(&model, &ws, motion.udot_row(r), None).expect("assemble");
                opt.solve(&asm.problem().expect("problem"), &mut x);
            }
            black_box(x[5])
        })
    });
}

fn exo_osim_table(rows: Vec<Vec<f64>>) -> exo_osim::Table {
    exo_osim::Table {
        name: "min_jerk".into(),
        labels: ["time", "r_elbow_flex", "r_elbow_flex_speed", "r_elbow_flex_acceleration"].map(String::from).to_vec(),
        rows,
        in_degrees: false,
        source: "min_jerk".into(),
    }
}

fn exo_osim_table_q(t: &exo_osim::Table) -> exo_osim::Table {
    exo_osim::Table {
        labels: t.labels[..2].to_vec(),
        rows: t.rows.iter().map(|r| r[..2].to_vec()).collect(),
        ..t.clone()
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
