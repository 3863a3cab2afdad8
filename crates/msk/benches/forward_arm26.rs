//! Forward run b of the OpenSim references (arm26, shoulder locked, flexors at 0.5, triceps at
//! 0.05, 1 s from equilibrium) at accuracy 1e-5 and 1e-8, timed the way OpenSim's baseline
//! is (../shared/bench/opensim_baseline.py): muscle equilibration and integration, no model
//! loading. Two report modes: straight to t = 1 s, and stopping every 10 ms.

use criterion::{Criterion, criterion_group, criterion_main};
use exo_msk::State;
use exo_msk::forward::{ControlSchedule, ForwardSettings, simulate};
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::workspace::{Workspace, equilibrate_muscles};

fn arm26_locked() -> Model {
    let mut model = Model::from_document(&exo_msk::model::builtin::arm26_document()).expect("arm26 compiles");
    let c = model.names.coordinate("r_shoulder_elev").expect("arm26 has the shoulder");
    model.lock_coordinate(c, None);
    model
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
}

criterion_group!(benches, bench);
criterion_main!(benches);
