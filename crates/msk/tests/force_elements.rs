//! CoordinateLimitForce, PathSpring, TorqueActuator and PointActuator in forward and inverse
//! dynamics, on a hand-made double pendulum (`tests/data/force_elements.osim`): accelerations
//! against OpenSim 4.6 at random states and controls (oracle run in the test: needs a Python
//! with `opensim`, $OPENSIM_PYTHON or ~/.cache/opensim-4.6-venv), inverse dynamics of forward
//! dynamics, and the virtual-power identity of the body actuators' generalised forces.

use exo_msk::Model;
use exo_msk::multibody::{BodyForce, inverse_dynamics};
use exo_msk::state::State;
use exo_msk::workspace::{Workspace, derivatives, realize_dynamics, realize_position, realize_velocity};
use std::path::PathBuf;
use std::process::Command;

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/force_elements.osim")
}

fn model() -> Model {
    Model::from_file(&fixture(), &exo_osim::ReadOptions { strict: true }).expect("fixture compiles with no warning")
}

fn opensim_python() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("OPENSIM_PYTHON").map(PathBuf::from),
        std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/opensim-4.6-venv/bin/python")),
    ];
    candidates.into_iter().flatten().find(|p| {
        p.exists() && Command::new(p).args(["-c", "import opensim"]).output().is_ok_and(|o| o.status.success())
    })
}

/// A small deterministic generator (the states need not be random, only varied).
struct Lcg(u64);
impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// States (q1, q2, u1, u2) and controls (4) that exercise both limits and both spring regimes.
fn samples(n: usize) -> Vec<[f64; 8]> {
    let mut g = Lcg(2024);
    (0..n)
        .map(|_| {
            [
                g.uniform(-1.5, 1.5),
                g.uniform(-1.0, 1.2),
                g.uniform(-3.0, 3.0),
                g.uniform(-3.0, 3.0),
                g.uniform(-1.0, 1.0),
                g.uniform(-1.0, 1.0),
                g.uniform(-1.0, 1.0),
                g.uniform(-1.0, 1.0),
            ]
        })
        .collect()
}

#[test]
fn fixture_compiles_every_element() {
    let m = model();
    assert_eq!(m.names.actuators, ["motor", "tilt", "pusher", "global_pusher"]);
    let fe = &m.force_elements;
    assert_eq!(fe.coordinate_limit_forces.len(), 1);
    assert_eq!(fe.path_springs.len(), 1);
    assert_eq!(fe.body_actuators.len(), 4);
    // rotational coordinate: N m/degree and degrees converted to N m/rad and rad
    let l = &fe.coordinate_limit_forces[0];
    assert!((l.upper_stiffness - 0.2 * 180.0 / std::f64::consts::PI).abs() < 1e-12);
    assert!((l.lower_limit - (-20.0f64).to_radians()).abs() < 1e-15);
    // the spring has a path (and no control)
    assert_eq!(m.paths.len(), 1);
    assert_eq!(m.n_states(), 4);
}

#[test]
fn accelerations_match_opensim() {
    let Some(py) = opensim_python() else {
        exo_osim::skip_or_fail(module_path!(), "no Python with `opensim` (set OPENSIM_PYTHON; .ci/run installs one)");
        return;
    };
    let states = samples(40);
    let rows: Vec<String> =
        states.iter().map(|s| s.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(" ")).collect();
    let script = format!(
        "import opensim as osim\nosim.Logger.setLevelString('error')\nm = osim.Model(r'{}')\ns = m.initSystem()\n\
         cs = m.getCoordinateSet()\n\
         for line in '''{}'''.split('\\n'):\n    v = [float(x) for x in line.split()]\n    \
         for i in range(2):\n        cs.get(i).setValue(s, v[i], False)\n        cs.get(i).setSpeedValue(s, v[2 + i])\n    \
         m.realizeVelocity(s)\n    c = m.updControls(s)\n    for i in range(4):\n        c.set(i, v[4 + i])\n    \
         m.setControls(s, c)\n    m.realizeAcceleration(s)\n    ud = s.getUDot()\n    print(repr(ud.get(0)), repr(ud.get(1)))\n",
        fixture().display(),
        rows.join("\n")
    );
    let out = Command::new(&py).args(["-c", &script]).output().unwrap();
    assert!(out.status.success(), "OpenSim: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let reference: Vec<[f64; 2]> = text
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1]]
        })
        .collect();
    assert_eq!(reference.len(), states.len());

    let m = model();
    let mut ws = Workspace::new(&m);
    let mut ydot = vec![0.0; m.n_states()];
    let mut worst = 0.0f64;
    for (s, r) in states.iter().zip(&reference) {
        derivatives(&m, &s[..4], &s[4..], &mut ws, &mut ydot).unwrap();
        for k in 0..2 {
            let e = (ydot[2 + k] - r[k]).abs() / r[k].abs().max(1.0);
            worst = worst.max(e);
            assert!(e < 1e-10, "state {s:?}: udot[{k}] {} vs OpenSim {}", ydot[2 + k], r[k]);
        }
    }
    eprintln!("udot vs OpenSim: worst {worst:.1e} relative to max(1, |udot|)");
}

/// Inverse dynamics with every applied force (gravity, limit force, spring, actuators) at the
/// forward accelerations gives zero generalised force; with only the passive ones it gives
/// what the actuators supply.
#[test]
fn inverse_dynamics_of_forward_dynamics() {
    let m = model();
    let nq = m.nq();
    let mut ws = Workspace::new(&m);
    let mut ydot = vec![0.0; m.n_states()];
    let mut inertial = vec![BodyForce::default(); m.bodies.len()];
    let mut tau = vec![0.0; nq];
    for s in samples(40) {
        let (y, controls) = (&s[..4], &s[4..]);
        derivatives(&m, y, controls, &mut ws, &mut ydot).unwrap();
        let udot = ydot[nq..].to_vec();
        // full state (speeds included) for the passive forces
        realize_position(&m, &y[..nq], &mut ws);
        realize_velocity(&m, &y[nq..], &mut ws);
        realize_dynamics(&m, y, controls, &mut ws);
        inverse_dynamics(&m, &ws.kin, &udot, &ws.body_forces, &ws.mobility, &mut inertial, &mut tau);
        for t in &tau {
            assert!(t.abs() < 1e-9 * udot.iter().fold(1.0f64, |a, u| a.max(u.abs())), "tau {tau:?}");
        }
        // passive only: the residual is the actuators' generalised force
        let mut passive = vec![0.0; nq];
        exo_msk::force::passive_generalized_forces(&m, &y[..nq], &y[nq..], &ws, &mut passive);
        let mut gravity = vec![BodyForce::default(); m.bodies.len()];
        exo_msk::multibody::gravity_forces(&m, &ws.kin, &mut gravity);
        inverse_dynamics(&m, &ws.kin, &udot, &gravity, &passive, &mut inertial, &mut tau);
        let mut actuators = vec![0.0; nq];
        let mut scratch = vec![BodyForce::default(); m.bodies.len()];
        let mut unit = vec![0.0; nq];
        for a in &m.force_elements.body_actuators {
            a.unit_generalized_force(&m, &ws.kin, &mut scratch, &mut unit);
            for c in 0..nq {
                actuators[c] += unit[c] * controls[a.actuator.index()] * a.optimal_force;
            }
        }
        for c in 0..nq {
            assert!(
                (tau[c] - actuators[c]).abs() < 1e-9 * tau[c].abs().max(1.0),
                "{c}: {} vs {}",
                tau[c],
                actuators[c]
            );
        }
    }
}

/// Virtual power: the generalised force of a unit actuation dotted with u equals the power of
/// the applied force (force · point velocity, torque · relative angular velocity).
#[test]
fn body_actuator_generalized_forces_obey_virtual_power() {
    let m = model();
    let nq = m.nq();
    let mut ws = Workspace::new(&m);
    let mut scratch = vec![BodyForce::default(); m.bodies.len()];
    let mut unit = vec![0.0; nq];
    let state = State::default_for(&m);
    for s in samples(20) {
        let mut y = state.y.clone();
        y.copy_from_slice(&s[..4]);
        realize_position(&m, &y[..nq], &mut ws);
        realize_velocity(&m, &y[nq..], &mut ws);
        for a in &m.force_elements.body_actuators {
            a.unit_generalized_force(&m, &ws.kin, &mut scratch, &mut unit);
            let power_q: f64 = (0..nq).map(|c| unit[c] * y[nq + c]).sum();
            scratch.iter_mut().for_each(|f| *f = BodyForce::default());
            a.apply(&ws.kin, 1.0, &mut scratch);
            // power of body forces: F·v_origin + M·w (moments about the origins)
            let power_f: f64 = (1..m.bodies.len())
                .map(|b| scratch[b].force.dot(&ws.kin.v_GBo[b]) + scratch[b].moment.dot(&ws.kin.w_GB[b]))
                .sum();
            assert!((power_q - power_f).abs() < 1e-12 * power_f.abs().max(1.0), "{}: {power_q} vs {power_f}", a.name);
        }
    }
}
