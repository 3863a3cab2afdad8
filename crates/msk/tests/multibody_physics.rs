//! Physics checks of the multibody engine on arm26 with both joints free: energy is conserved in
//! a passive swing with the muscles switched off, and inverse dynamics of the forward-dynamics
//! accelerations returns the applied generalised forces.

use exo_msk::State;
use exo_msk::forward::{ControlSchedule, ForwardSettings, simulate};
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::multibody::{BodyForce, inverse_dynamics, kinetic_energy, potential_energy};
use exo_msk::workspace::{Workspace, derivatives, equilibrate_muscles, realize_position, realize_velocity};

fn arm26() -> Model {
    Model::from_document(&exo_msk::model::builtin::arm26_document()).expect("arm26 compiles")
}

#[test]
fn passive_swing_conserves_energy() {
    let mut model = arm26();
    for m in &mut model.muscles {
        m.applies_force = false;
    }
    let mut state = State::default_for(&model);
    state.y[0] = 0.5; // shoulder
    state.y[1] = 1.2; // elbow
    let mut ws = Workspace::new(&model);
    let nq = model.nq();
    let energy = |s: &State, ws: &mut Workspace| {
        realize_position(&model, &s.y[..nq], ws);
        realize_velocity(&model, &s.y[nq..2 * nq], ws);
        kinetic_energy(&model, &ws.kin) + potential_energy(&model, &ws.kin)
    };
    let e0 = energy(&state, &mut ws);
    let schedule = ControlSchedule::constant(vec![0.0; model.n_actuators()]);
    let settings = ForwardSettings {
        duration_s: 2.0,
        report_interval_s: 0.05,
        integrator: MersonSettings { accuracy: 1e-9, ..Default::default() },
    };
    let mut worst: f64 = 0.0;
    let mut max_ke: f64 = 0.0;
    simulate(&model, &mut state, &schedule, &settings, &mut ws, |_, s, _, ws| {
        realize_position(&model, &s.y[..nq], ws);
        realize_velocity(&model, &s.y[nq..2 * nq], ws);
        let ke = kinetic_energy(&model, &ws.kin);
        let e = ke + potential_energy(&model, &ws.kin);
        max_ke = max_ke.max(ke);
        worst = worst.max((e - e0).abs());
    })
    .unwrap();
    eprintln!("passive swing: peak kinetic energy {max_ke:.4} J, worst energy drift {worst:.2e} J");
    assert!(max_ke > 1.0, "the arm should swing");
    assert!(worst < 1e-6 * max_ke, "energy drift {worst} J");
}

#[test]
fn inverse_dynamics_undoes_forward_dynamics() {
    let model = arm26();
    let mut state = State::default_for(&model);
    let nq = model.nq();
    let controls: Vec<f64> = (0..model.n_actuators()).map(|i| 0.1 + 0.15 * i as f64).collect();
    let mut ws = Workspace::new(&model);
    for (k, (q0, q1, u0, u1)) in
        [(0.3, 0.8, 0.5, -1.0), (-0.4, 1.9, -2.0, 3.0), (1.2, 0.1, 0.0, 0.7)].into_iter().enumerate()
    {
        state.y[0] = q0;
        state.y[1] = q1;
        state.y[nq] = u0;
        state.y[nq + 1] = u1;
        equilibrate_muscles(&model, &mut state, &mut ws).unwrap();
        let mut ydot = vec![0.0; model.n_states()];
        derivatives(&model, &state.y, &controls, &mut ws, &mut ydot).unwrap();
        let udot = ws.udot.clone();
        let applied = ws.mobility.clone();
        let gravity = ws.body_forces.clone();
        let mut inertial = vec![BodyForce::default(); model.bodies.len()];
        let mut tau = vec![0.0; nq];
        inverse_dynamics(&model, &ws.kin, &udot, &gravity, &vec![0.0; nq], &mut inertial, &mut tau);
        for c in 0..nq {
            let e = (tau[c] - applied[c]).abs();
            eprintln!("state {k} coordinate {c}: ID {:.9} N m vs applied {:.9} N m", tau[c], applied[c]);
            assert!(e < 1e-9 * (1.0 + applied[c].abs()), "coordinate {c}: {e}");
        }
    }
}
