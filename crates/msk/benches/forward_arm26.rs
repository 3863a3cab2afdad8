//! Forward run b of the OpenSim references (arm26, shoulder locked, flexors at 0.5, triceps at
//! 0.05, 1 s from equilibrium) at accuracy 1e-5 and 1e-8, timed the way OpenSim's baseline
//! is (../shared/bench/opensim_baseline.py, bench/opensim_baseline_model.sh): muscle
//! equilibration and integration, no model loading. Two report modes: straight to t = 1 s, and
//! stopping every 10 ms. The same for arm26_millard (Millard2012EquilibriumMuscle, read from
//! ../shared/models when present), and the cost of one right-hand-side evaluation of each.

use criterion::{Criterion, criterion_group, criterion_main};
use exo_msk::State;
use exo_msk::forward::{ControlSchedule, ForwardSettings, simulate};
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::workspace::{Workspace, derivatives, equilibrate_muscles};

fn locked(mut model: Model) -> Model {
    let c = model.names.coordinate("r_shoulder_elev").expect("arm26 has the shoulder");
    model.lock_coordinate(c, None);
    model
}

fn arm26_locked() -> Model {
    locked(Model::from_document(&exo_msk::model::builtin::arm26_document()).expect("arm26 compiles"))
}

/// arm26_millard.osim from ../shared, if present.
fn arm26_millard_locked() -> Option<Model> {
    let path = exo_osim::shared_dir()?.join("models").join("arm26_millard.osim");
    let doc = exo_osim::read_model(&path, &Default::default()).ok()?;
    Some(locked(Model::from_document(&doc).expect("arm26_millard compiles")))
}

/// The run-b state at t = 0.5 s (a mid-run state for the right-hand-side benchmark).
fn mid_run_state(model: &Model, ws: &mut Workspace) -> (State, Vec<f64>) {
    let controls: Vec<f64> =
        model.names.actuators.iter().map(|n| if n.starts_with("TRI") { 0.05 } else { 0.5 }).collect();
    let mut state = State::default_for(model);
    equilibrate_muscles(model, &mut state, ws).expect("equilibrium");
    let settings = ForwardSettings {
        duration_s: 0.5,
        report_interval_s: 0.5,
        integrator: MersonSettings { accuracy: 1e-8, ..Default::default() },
    };
    simulate(model, &mut state, &ControlSchedule::constant(controls.clone()), &settings, ws, |_, _, _, _| {})
        .expect("run b integrates");
    (state, controls)
}

fn run_b(model: &Model, ws: &mut Workspace, accuracy: f64, report_interval_s: f64) -> u64 {
    let controls: Vec<f64> =
        model.names.actuators.iter().map(|n| if n.starts_with("TRI") { 0.05 } else { 0.5 }).collect();
    let schedule = ControlSchedule::constant(controls);
    let mut state = State::default_for(model);
    equilibrate_muscles(model, &mut state, ws).expect("equilibrium");
    let settings = ForwardSettings {
        duration_s: 1.0,
        report_interval_s,
        integrator: MersonSettings { accuracy, ..Default::default() },
    };
    let stats = simulate(model, &mut state, &schedule, &settings, ws, |_, _, _, _| {}).expect("run b integrates");
    stats.integrator.rhs_evaluations
}

fn bench(c: &mut Criterion) {
    let model = arm26_locked();
    let mut ws = Workspace::new(&model);
    let mut group = c.benchmark_group("forward_b_arm26");
    group.sample_size(20);
    for (acc, name) in [(1e-5, "1e-5"), (1e-8, "1e-8")] {
        let evals = run_b(&model, &mut ws, acc, 1.0);
        eprintln!("forward b @{name}: {evals} right-hand-side evaluations (straight to 1 s)");
        group.bench_function(format!("accuracy_{name}_single"), |b| b.iter(|| run_b(&model, &mut ws, acc, 1.0)));
        group.bench_function(format!("accuracy_{name}_stops_10ms"), |b| b.iter(|| run_b(&model, &mut ws, acc, 0.01)));
    }
    group.finish();

    let millard = arm26_millard_locked();
    if let Some(model) = &millard {
        let mut ws = Workspace::new(model);
        let mut group = c.benchmark_group("forward_b_arm26_millard");
        group.sample_size(20);
        for (acc, name) in [(1e-5, "1e-5"), (1e-8, "1e-8")] {
            let evals = run_b(model, &mut ws, acc, 1.0);
            eprintln!("arm26_millard forward b @{name}: {evals} right-hand-side evaluations (straight to 1 s)");
            group.bench_function(format!("accuracy_{name}_single"), |b| b.iter(|| run_b(model, &mut ws, acc, 1.0)));
            group
                .bench_function(format!("accuracy_{name}_stops_10ms"), |b| b.iter(|| run_b(model, &mut ws, acc, 0.01)));
        }
        group.finish();
    } else {
        eprintln!("SKIPPED: forward_b_arm26_millard: ../shared/models/arm26_millard.osim not found");
    }

    // one right-hand-side evaluation (all stages and the state derivative) at t = 0.5 s of run b
    let mut group = c.benchmark_group("rhs_run_b");
    let thelen = arm26_locked();
    for (name, model) in [("arm26", Some(&thelen)), ("arm26_millard", millard.as_ref())] {
        let Some(model) = model else { continue };
        let mut ws = Workspace::new(model);
        let (state, controls) = mid_run_state(model, &mut ws);
        let mut ydot = vec![0.0; model.n_states()];
        let mut y = state.y.clone();
        let mut flip = 0.0;
        group.bench_function(name, |b| {
            b.iter(|| {
                // a different elbow angle each time (the position memo would otherwise skip the kinematics)
                flip = 1.0 - flip;
                y[1] = state.y[1] + flip * 1e-12;
                derivatives(model, &y, &controls, &mut ws, &mut ydot).expect("derivatives");
                ydot[1]
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
