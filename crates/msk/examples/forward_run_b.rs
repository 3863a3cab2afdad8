//! Runs forward run b (shoulder locked, triceps 0.05, other muscles 0.5, 1 s from equilibrium)
//! of arm26 (`builtin`) or an .osim model REPS times, for instruction counting
//! (`valgrind --tool=callgrind`) where wall-clock benchmarks are too noisy.
//! Usage: forward_run_b [builtin|MODEL.osim] [ACCURACY] [REPS]

use exo_msk::State;
use exo_msk::forward::{ControlSchedule, ForwardSettings, simulate};
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::workspace::{Workspace, equilibrate_muscles};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let source = args.get(1).map(String::as_str).unwrap_or("builtin");
    let accuracy: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1e-5);
    let reps: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(1);
    let mut model = if source == "builtin" {
        exo_msk::model::arm26()
    } else {
        Model::from_file(std::path::Path::new(source), &Default::default()).expect("model compiles")
    };
    let c = model.names.coordinate("r_shoulder_elev").expect("an arm26 model");
    model.lock_coordinate(c, None);
    let controls: Vec<f64> =
        model.names.actuators.iter().map(|n| if n.starts_with("TRI") { 0.05 } else { 0.5 }).collect();
    let schedule = ControlSchedule::constant(controls);
    let mut ws = Workspace::new(&model);
    let settings = ForwardSettings {
        duration_s: 1.0,
        report_interval_s: 1.0,
        integrator: MersonSettings { accuracy, ..Default::default() },
    };
    for _ in 0..reps {
        let mut state = State::default_for(&model);
        equilibrate_muscles(&model, &mut state, &mut ws).expect("equilibrium");
        let stats = simulate(&model, &mut state, &schedule, &settings, &mut ws, |_, _, _, _| {}).expect("integrates");
        println!(
            "{source} @{accuracy}: {} rhs evaluations, elbow {:.12} rad",
            stats.integrator.rhs_evaluations, state.y[1]
        );
    }
}
