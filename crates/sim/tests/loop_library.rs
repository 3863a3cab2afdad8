//! The loop as a library: stepping by hand equals `run()`, the resolved scenario reproduces the
//! run, any model and any tracked coordinates, the static optimisation is the tool's, and
//! numerical trouble is recorded or stops the run with its time and stage.

use exo_command::so_problem::{SoAssembly, SoVariableKind};
use exo_device::{CableSuit, ControllerInput, Device, DeviceCommand, DeviceContext, DeviceController, DeviceOutput};
use exo_msk::ids::{ActuatorId, CoordinateId};
use exo_msk::workspace::{Workspace, realize_dynamics, realize_position, realize_velocity};
use exo_sim::closed_loop::{ClosedLoop, LoopError, LoopSettings, Tracked};
use exo_sim::probe::Probe;
use exo_sim::reference::MinimumJerk;
use exo_sim::results::RunResult;
use exo_sim::scenario::Scenario;
use std::path::Path;

fn arm26() -> exo_msk::Model {
    exo_msk::Model::from_document(&exo_msk::model::arm26_document()).unwrap()
}

fn assert_bitwise(a: &RunResult, b: &RunResult) {
    assert_eq!(a.column_names(), b.column_names());
    assert_eq!(a.n_samples(), b.n_samples());
    for (i, name) in a.column_names().iter().enumerate() {
        let (x, y) = (a.column_at(i), b.column_at(i));
        for (k, (p, q)) in x.iter().zip(y).enumerate() {
            assert_eq!(p.to_bits(), q.to_bits(), "{name}[{k}]: {p} vs {q}");
        }
    }
}

#[test]
fn stepping_by_hand_equals_run() {
    let s = Scenario::paper(1.0, 2.0, true);
    let run = s.build(Path::new("."), Some(arm26()), "t").unwrap().run().unwrap();
    let mut lp = s.build(Path::new("."), Some(arm26()), "t").unwrap();
    assert!(matches!(lp.step(), Err(LoopError::Sequence(_))), "step before reset");
    lp.reset().unwrap();
    let mut k = 0;
    let mut tensions = Vec::new();
    while !lp.is_done() {
        let rec = lp.step().unwrap();
        assert_eq!(rec.k, k);
        tensions.push(rec.device_outputs[0]);
        k += 1;
    }
    assert_eq!(k, 121);
    assert!(matches!(lp.step(), Err(LoopError::Sequence(_))), "step after the last sample");
    let by_hand = lp.take_result().unwrap();
    assert_bitwise(&run, &by_hand);
    assert_eq!(tensions.as_slice(), run.column("flexor_tension").unwrap());
    // a second run of the same loop (reset) gives the same again
    let again = lp.run().unwrap();
    assert_bitwise(&run, &again);
}

#[test]
fn the_resolved_scenario_reproduces_the_run() {
    let s = Scenario::from_toml(
        "name = \"half\"\n[model]\nload_kg = 2.0\n[reference]\nduration_s = 2.0\n[controller]\nkind = \"scaled_gravity_compensation\"\ngain = 0.5\n",
        "t.toml",
    )
    .unwrap();
    let r = s.resolve(Path::new("."), None, "t.toml").unwrap();
    let text = r.to_toml();
    eprintln!("{text}");
    for key in ["[[group]]", "reaction_joint = \"r_elbow\"", "load_mass_kg = 2.0", "duration_s = 2.0", "kp = 900.0"] {
        assert!(text.contains(key), "resolved scenario lacks {key}");
    }
    let again = Scenario::from_toml(&text, "resolved.toml").unwrap();
    assert_eq!(again, r, "the printed scenario reads back to itself");
    assert_eq!(again.resolve(Path::new("."), None, "r").unwrap(), r, "resolving is idempotent");
    let a = s.build(Path::new("."), None, "t").unwrap().run().unwrap();
    let b = again.build(Path::new("."), None, "t").unwrap().run().unwrap();
    assert_bitwise(&a, &b);
}

#[test]
fn tracks_shoulder_and_elbow_together() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let s = Scenario::read(&dir.join("shoulder_and_elbow.toml")).unwrap();
    let r = s.build(&dir, Some(arm26()), "shoulder_and_elbow.toml").unwrap().run().unwrap();
    let names = r.column_names();
    for c in [
        "q_ref",
        "r_shoulder_elev",
        "r_shoulder_elev_speed",
        "r_elbow_flex_ref",
        "r_elbow_flex",
        "muscle_moment",
        "r_elbow_flex_muscle_moment",
    ] {
        assert!(names.contains(&c), "missing column {c}: {names:?}");
    }
    let t = &r.summary.tracking;
    assert_eq!(t.len(), 2);
    eprintln!(
        "shoulder RMS {:.3} mrad, elbow RMS {:.3} mrad, {} infeasible",
        t[0].rms * 1e3,
        t[1].rms * 1e3,
        r.summary.infeasible_steps
    );
    assert!(t[0].rms < 2.5e-3 && t[1].rms < 5e-3, "{t:?}");
    assert_eq!(r.summary.infeasible_steps, 0);
    let q = r.column("r_shoulder_elev").unwrap();
    assert!((q.last().unwrap() - 0.2).abs() < 0.005);
    let q = r.column("r_elbow_flex").unwrap();
    assert!((q.last().unwrap() - 0.6).abs() < 0.005);
    assert!(r.summary.worst_kkt < 1e-8);
}

#[test]
fn runs_an_osim_model_with_its_own_muscle_names() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let text = std::fs::read_to_string(shared.join("models/arm26_v20303.osim")).unwrap();
    let renames = [
        ("BIClong", "biceps_caput_longum"),
        ("BICshort", "biceps_caput_breve"),
        ("BRA", "brachialis"),
        ("TRIlong", "triceps_longum"),
        ("TRIlat", "triceps_laterale"),
        ("TRImed", "triceps_mediale"),
    ];
    let mut renamed = text.clone();
    for (a, b) in renames {
        renamed = renamed.replace(a, b);
    }
    let dir = std::env::temp_dir().join(format!("exoloop-renamed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("renamed_arm.osim"), renamed).unwrap();
    let scenario = "name = \"renamed\"\n[model]\nsource = \"renamed_arm.osim\"\nload_kg = 2.0\n\
        [[group]]\nname = \"elbow_flexor\"\nmuscles = [\"biceps_caput_longum\", \"biceps_caput_breve\", \"brachialis\"]\n\
        [[group]]\nname = \"triceps\"\nmuscles = [\"triceps_longum\", \"triceps_laterale\", \"triceps_mediale\"]\n\
        [reference]\ncoordinate = \"r_elbow_flex\"\nduration_s = 1.0\n";
    std::fs::write(dir.join("renamed.toml"), scenario).unwrap();
    let s = Scenario::read(&dir.join("renamed.toml")).unwrap();
    // without groups the default (arm26's names) finds nothing: no group columns, no error
    let r = s.build(&dir, None, "renamed.toml").unwrap().run().unwrap();
    for c in [
        "elbow_flexor_activation",
        "triceps_activation",
        "brachialis_activation",
        "device_moment",
        "joint_reaction_force",
    ] {
        assert!(r.column(c).is_some(), "missing {c}");
    }
    // the same arm as the embedded arm26: the same loop to integration accuracy
    let mut p = Scenario::paper(1.0, 2.0, true);
    p.name = "builtin".into();
    let b = p.build(Path::new("."), None, "b").unwrap().run().unwrap();
    let (x, y) = (r.column("elbow_flexor_activation").unwrap(), b.column("flexor_activation").unwrap());
    let worst = x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("renamed 3.x file vs builtin arm26: flexor activation within {worst:.2e}");
    assert!(worst < 1e-6, "{worst}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_loop_builds_the_tools_static_optimisation_problem() {
    let s = Scenario::paper(1.0, 5.0, true);
    let mut lp = s.build(Path::new("."), Some(arm26()), "t").unwrap();
    lp.reset().unwrap();
    for _ in 0..40 {
        let state = lp.state().clone();
        let rec = lp.step().unwrap().clone();
        let model = lp.model();
        // the tool's assembly at the same state: every actuator but the suit's cables, the
        // loop's activation bounds, the cables' generalised force as the external one
        let cables: Vec<ActuatorId> = ["exo_flexor", "exo_extensor"]
            .iter()
            .map(|n| ActuatorId::from_index(model.names.actuators.iter().position(|a| a == n).unwrap()))
            .collect();
        let mut tool = SoAssembly::with_actuators(model, &[], 2.0, &|a| !cables.contains(&a)).unwrap();
        for j in 0..tool.n_var() {
            if matches!(tool.variables()[j].kind, SoVariableKind::Muscle(_)) {
                tool.set_bounds(j, 0.01, 1.0).unwrap();
            }
        }
        let nq = model.nq();
        let mut ws = Workspace::new(model);
        realize_position(model, &state.y[..nq], &mut ws);
        realize_velocity(model, &state.y[nq..], &mut ws);
        realize_dynamics(model, &state.y, &vec![0.0; model.n_actuators()], &mut ws);
        tool.assemble_muscle_state(model, &ws, &rec.desired_udot, Some(&rec.device_force)).unwrap();
        let lo = lp.static_optimization();
        assert_eq!(tool.variables(), lo.variables());
        assert_eq!(tool.a(), lo.a(), "A at t = {}", rec.t_s);
        assert_eq!(tool.b(), lo.b(), "b at t = {}", rec.t_s);
        assert_eq!((tool.lower(), tool.upper()), (lo.lower(), lo.upper()));
        // and the problem is the physics: b + Σ r F_passive = τ_ID - A (device), per free coordinate
        let c = model.names.coordinate("r_elbow_flex").unwrap().index();
        let passive: f64 = (0..model.n_muscles())
            .map(|i| ws.moment_arm(model, model.muscles[i].path, c) * ws.muscles[i].passive_fiber_force_along_tendon_n)
            .sum();
        let tau = tool.inverse_dynamics_forces()[c];
        assert!((tool.b()[0] + passive - (tau - rec.device_force[c])).abs() < 1e-9 * tau.abs().max(1.0));
        assert!((rec.muscle_moment[c] - (tau - rec.device_force[c])).abs() == 0.0);
    }
}

#[test]
fn infeasible_steps_and_saturation_are_recorded() {
    // 25 kg in the hand, unassisted, fast: the flexors cannot hold it
    let s = Scenario::paper(1.0, 25.0, false);
    let r = s.build(Path::new("."), Some(arm26()), "t").unwrap().run().unwrap();
    let sm = &r.summary;
    eprintln!(
        "25 kg: {} infeasible steps, {} saturated excitations of {} samples",
        sm.infeasible_steps, sm.saturated_excitations, sm.samples
    );
    assert!(sm.infeasible_steps > 0);
    assert!(sm.saturated_excitations > 0);
    let status = r.column("so_status").unwrap();
    assert_eq!(status.iter().filter(|&&x| x == 1.0).count(), sm.infeasible_steps);
}

struct NanController;
impl DeviceController for NanController {
    fn name(&self) -> &str {
        "nan"
    }
    fn command(&mut self, input: &ControllerInput) -> DeviceCommand {
        DeviceCommand { moment_n_m: if input.t_s > 0.2 { f64::NAN } else { 1.0 } }
    }
}

/// A device with no actuators that reports the measured elbow angle in degrees.
struct Goniometer(CoordinateId);
impl Device for Goniometer {
    fn name(&self) -> &str {
        "goniometer"
    }
    fn coordinate(&self) -> Option<CoordinateId> {
        Some(self.0)
    }
    fn actuators(&self) -> Vec<ActuatorId> {
        Vec::new()
    }
    fn outputs(&self) -> Vec<DeviceOutput> {
        vec![DeviceOutput::new("goniometer_deg", "deg", "Goniometer")]
    }
    fn command(
        &mut self,
        ctx: &DeviceContext,
        _c: &mut [f64],
        _g: &mut [f64],
        out: &mut [f64],
    ) -> Result<exo_device::DeviceStatus, exo_device::DeviceError> {
        out[0] = ctx.q[self.0.index()].to_degrees();
        Ok(exo_device::DeviceStatus::Nominal)
    }
}

fn suit_loop(controller: Box<dyn DeviceController>, extra: Vec<Box<dyn Device>>) -> ClosedLoop {
    let mut model = arm26();
    let sh = model.names.coordinate("r_shoulder_elev").unwrap();
    model.lock_coordinate(sh, Some(0.0));
    let suit = exo_device::Exosuit::install(&mut model, &exo_device::ExosuitDesign::arm26()).unwrap();
    let elbow = model.names.coordinate("r_elbow_flex").unwrap();
    let settings = LoopSettings::default();
    let tracked = vec![Tracked::new(elbow, Box::new(MinimumJerk { q0: 0.0, q1: 1.57, duration_s: 0.5 }), &settings)];
    let mut devices: Vec<Box<dyn Device>> = vec![Box::new(CableSuit::new(suit, controller))];
    devices.extend(extra);
    ClosedLoop::new(model, settings, tracked, devices).unwrap()
}

#[test]
fn a_non_finite_device_command_stops_the_run_with_time_and_stage() {
    let mut lp = suit_loop(Box::new(NanController), vec![]);
    let e = lp.run().unwrap_err().to_string();
    eprintln!("{e}");
    assert!(e.contains("cable-suit") && e.contains("t = 0.20") && e.contains("NaN"), "{e}");
}

#[test]
fn devices_and_probes_plug_in() {
    let elbow = arm26().names.coordinate("r_elbow_flex").unwrap();
    let lp = suit_loop(Box::new(exo_device::GravityCompensation::paper(0.0)), vec![Box::new(Goniometer(elbow))])
        .with_probe(Probe::new("elbow_deg", "deg", "Elbow angle", move |c| c.state.y[elbow.index()].to_degrees()));
    let mut lp = lp;
    let r = lp.run().unwrap();
    let names = r.column_names();
    assert!(
        names.contains(&"device2_moment") && names.contains(&"goniometer_deg") && names.contains(&"elbow_deg"),
        "{names:?}"
    );
    assert_eq!(r.column("goniometer_deg"), r.column("elbow_deg"));
    assert!(r.column("device2_moment").unwrap().iter().all(|&m| m == 0.0));
    assert_eq!(r.unit("goniometer_deg"), Some("deg"));
}
