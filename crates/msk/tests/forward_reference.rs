//! Forward runs a and b (arm26, shoulder locked, 1 s) against OpenSim 4.6 at accuracy 1e-8, for
//! the 4.x file, the 3.x file and the embedded model; and at 1e-5, no worse than OpenSim's own
//! 1e-5 run (both measured against OpenSim's 1e-8 run). Tolerances: reference README.

use exo_msk::State;
use exo_msk::forward::{ControlSchedule, ForwardSettings, simulate};
use exo_msk::ids::MuscleId;
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::workspace::{Workspace, equilibrate_muscles, realize_dynamics, realize_position, realize_velocity};
use std::path::PathBuf;

fn shared() -> Option<PathBuf> {
    exo_osim::shared_or_skip(module_path!())
}

fn load(source: &str, shared: &std::path::Path) -> Model {
    let doc = match source {
        "builtin" => exo_msk::model::builtin::arm26_document(),
        f => exo_osim::read_model(&shared.join("models").join(f), &Default::default()).expect("model reads"),
    };
    let mut model = Model::from_document(&doc).expect("model compiles");
    let c = model.names.coordinate("r_shoulder_elev").unwrap();
    model.lock_coordinate(c, None);
    model
}

/// Runs the case and returns rows of (label, value) in the reference's column naming.
fn run(model: &Model, run: char, accuracy: f64) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut u = vec![0.0; model.n_actuators()];
    if run == 'b' {
        for (i, name) in model.names.actuators.iter().enumerate() {
            u[i] = if name.starts_with("TRI") { 0.05 } else { 0.5 };
        }
    }
    let schedule = ControlSchedule::constant(u);
    let mut state = State::default_for(model);
    let mut ws = Workspace::new(model);
    equilibrate_muscles(model, &mut state, &mut ws).unwrap();
    let settings = ForwardSettings {
        duration_s: 1.0,
        report_interval_s: 0.01,
        integrator: MersonSettings { accuracy, ..Default::default() },
    };
    let mut labels = vec!["time".to_string()];
    labels.extend(model.coordinates.iter().map(|c| c.name.clone()));
    labels.extend(model.coordinates.iter().map(|c| format!("{}_speed", c.name)));
    for m in &model.muscles {
        for q in ["activation", "fiber_length", "tendon_force"] {
            labels.push(format!("{}_{q}", m.name));
        }
    }
    let nq = model.nq();
    let mut rows = Vec::new();
    simulate(model, &mut state, &schedule, &settings, &mut ws, |_, s, controls, ws| {
        let mut row = vec![s.t];
        row.extend_from_slice(&s.y[..2 * nq]);
        realize_position(model, &s.y[..nq], ws);
        realize_velocity(model, &s.y[nq..2 * nq], ws);
        realize_dynamics(model, &s.y, controls, ws);
        for m in 0..model.n_muscles() {
            row.push(ws.muscles[m].activation);
            row.push(s.fiber_length(model, MuscleId::from_index(m)));
            row.push(ws.muscles[m].tendon_force_n);
        }
        rows.push(row);
    })
    .unwrap();
    (labels, rows)
}

struct Dev {
    coord: f64,
    activation: f64,
    fiber: f64,
    tendon_rel: f64,
}

fn compare(labels: &[String], rows: &[Vec<f64>], reference: &exo_osim::Table) -> Dev {
    assert_eq!(rows.len(), reference.rows.len(), "row count");
    let mut d = Dev { coord: 0.0, activation: 0.0, fiber: 0.0, tendon_rel: 0.0 };
    for (j, label) in labels.iter().enumerate() {
        let Some(rc) = reference.column(label) else { continue };
        let peak = reference.rows.iter().map(|r| r[rc].abs()).fold(0.0, f64::max).max(1e-300);
        for (ours, theirs) in rows.iter().zip(&reference.rows) {
            let e = (ours[j] - theirs[rc]).abs();
            if label == "time" {
                assert!(e < 1e-9, "time {} vs {}", ours[j], theirs[rc]);
            } else if label == "r_elbow_flex" || label == "r_shoulder_elev" {
                d.coord = d.coord.max(e);
            } else if label.ends_with("_activation") {
                d.activation = d.activation.max(e);
            } else if label.ends_with("_fiber_length") {
                d.fiber = d.fiber.max(e);
            } else if label.ends_with("_tendon_force") {
                d.tendon_rel = d.tendon_rel.max(e / peak);
            }
        }
    }
    d
}

#[test]
fn forward_runs_match_opensim_at_1e8() {
    let Some(shared) = shared() else { return };
    for source in ["arm26.osim", "arm26_v20303.osim", "builtin"] {
        let model = load(source, &shared);
        for case in ['a', 'b'] {
            let reference =
                exo_osim::read_table(&shared.join(format!("reference/opensim/forward_{case}.csv"))).unwrap();
            let (labels, rows) = run(&model, case, 1e-8);
            let d = compare(&labels, &rows, &reference);
            eprintln!(
                "{source} run {case} @1e-8: q {:.2e} rad, activation {:.2e}, fibre {:.2e} m, tendon {:.2e} of peak",
                d.coord, d.activation, d.fiber, d.tendon_rel
            );
            // reference README: coordinates and activations 1e-5, fibre lengths 1e-7 m, tendon forces 1e-4 of peak
            assert!(d.coord < 1e-5 && d.activation < 1e-5, "{source} {case}");
            assert!(d.fiber < 1e-7, "{source} {case}");
            assert!(d.tendon_rel < 1e-4, "{source} {case}");
        }
    }
}

#[test]
fn accuracy_1e5_no_worse_than_opensim() {
    let Some(shared) = shared() else { return };
    let model = load("arm26.osim", &shared);
    for case in ['a', 'b'] {
        let r8 = exo_osim::read_table(&shared.join(format!("reference/opensim/forward_{case}.csv"))).unwrap();
        let r5 = exo_osim::read_table(&shared.join(format!("reference/opensim/forward_{case}_acc1e-5.csv"))).unwrap();
        let c8 = r8.column("r_elbow_flex").unwrap();
        let c5 = r5.column("r_elbow_flex").unwrap();
        let opensim_err = r8.rows.iter().zip(&r5.rows).map(|(a, b)| (a[c8] - b[c5]).abs()).fold(0.0, f64::max);
        let (labels, rows) = run(&model, case, 1e-5);
        let j = labels.iter().position(|l| l == "r_elbow_flex").unwrap();
        let ours = rows.iter().zip(&r8.rows).map(|(a, b)| (a[j] - b[c8]).abs()).fold(0.0, f64::max);
        eprintln!(
            "run {case} @1e-5: ours {ours:.2e} rad vs OpenSim's own {opensim_err:.2e} rad (both against OpenSim @1e-8)"
        );
        assert!(ours <= opensim_err, "run {case}: {ours} > {opensim_err}");
    }
}
