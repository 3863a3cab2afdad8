//! Forward dynamics with Millard2012EquilibriumMuscles (Millard et al. 2013,
//! doi:10.1115/1.4023390) against OpenSim 4.6: arm26_millard run b and the published
//! Tug_of_War_Millard, at accuracy 1e-8 (README tolerances: coordinates and activations 1e-5,
//! fibre lengths 1e-7 m, tendon forces 1e-4 of their peak) and at 1e-5 against the 1e-8 files.

use exo_msk::State;
use exo_msk::forward::{ControlSchedule, ForwardSettings, ForwardStats, simulate};
use exo_msk::ids::MuscleId;
use exo_msk::integrate::MersonSettings;
use exo_msk::model::Model;
use exo_msk::workspace::{Workspace, equilibrate_muscles, realize_dynamics, realize_position, realize_velocity};
use std::path::{Path, PathBuf};

fn shared() -> Option<PathBuf> {
    exo_osim::shared_or_skip(module_path!())
}

fn arm26_millard(shared: &Path) -> Model {
    let doc = exo_osim::read_model(&shared.join("models/arm26_millard.osim"), &Default::default()).unwrap();
    let mut model = Model::from_document(&doc).unwrap();
    let c = model.names.coordinate("r_shoulder_elev").unwrap();
    model.lock_coordinate(c, None);
    model
}

/// Tug_of_War_Millard.osim. Its SliderJoint (translation along the joint frames' x axis) is
/// given to the reader as the equivalent CustomJoint, so this check of the muscles does not
/// depend on the joint types of issue 9's other half.
pub fn tug_of_war(shared: &Path) -> Model {
    let path = shared.join("models/opensim-models/Tug_of_War/Tug_of_War_Millard.osim");
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.find("<SliderJoint name=\"ground_block\">").expect("the slider joint");
    let end = text.find("</SliderJoint>").expect("its end") + "</SliderJoint>".len();
    let body = &text[start + "<SliderJoint name=\"ground_block\">".len()..end - "</SliderJoint>".len()];
    let axis = |name: &str, axis: &str, coordinate: &str, function: &str| {
        format!(
            "<TransformAxis name=\"{name}\"><coordinates>{coordinate}</coordinates><axis>{axis}</axis>{function}</TransformAxis>"
        )
    };
    let constant = "<Constant><value>0</value></Constant>";
    let linear = "<LinearFunction><coefficients>1 0</coefficients></LinearFunction>";
    let spatial = [
        axis("rotation1", "1 0 0", "", constant),
        axis("rotation2", "0 1 0", "", constant),
        axis("rotation3", "0 0 1", "", constant),
        axis("translation1", "1 0 0", "block_tz", linear),
        axis("translation2", "0 1 0", "", constant),
        axis("translation3", "0 0 1", "", constant),
    ]
    .join("");
    let custom = format!(
        "<CustomJoint name=\"ground_block\">{body}<SpatialTransform>{spatial}</SpatialTransform></CustomJoint>"
    );
    let edited = format!("{}{}{}", &text[..start], custom, &text[end..]);
    let doc = exo_osim::parse_model(&edited, &path.display().to_string(), &Default::default()).unwrap();
    Model::from_document(&doc).unwrap()
}

/// Runs 1 s from equilibrium under constant `controls` (by actuator name), reporting at 100 Hz
/// in the reference's column naming.
fn run(model: &Model, controls: &dyn Fn(&str) -> f64, accuracy: f64) -> (Vec<String>, Vec<Vec<f64>>, ForwardStats) {
    let u: Vec<f64> = model.names.actuators.iter().map(|n| controls(n)).collect();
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
    let stats = simulate(model, &mut state, &schedule, &settings, &mut ws, |_, s, controls, ws| {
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
    (labels, rows, stats)
}

#[derive(Debug, Default)]
struct Dev {
    coord: f64,
    activation: f64,
    fiber: f64,
    tendon_rel: f64,
}

fn compare(labels: &[String], rows: &[Vec<f64>], reference: &exo_osim::Table, coords: &[&str]) -> Dev {
    assert_eq!(rows.len(), reference.rows.len(), "row count");
    let mut d = Dev::default();
    let mut matched = 0;
    for (j, label) in labels.iter().enumerate() {
        let Some(rc) = reference.column(label) else { continue };
        matched += 1;
        let peak = reference.rows.iter().map(|r| r[rc].abs()).fold(0.0, f64::max).max(1e-300);
        for (ours, theirs) in rows.iter().zip(&reference.rows) {
            let e = (ours[j] - theirs[rc]).abs();
            if label == "time" {
                assert!(e < 1e-9, "time {} vs {}", ours[j], theirs[rc]);
            } else if coords.contains(&label.as_str()) {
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
    assert!(matched >= 1 + coords.len() + 3, "too few columns matched: {matched}");
    d
}

fn run_b(name: &str) -> f64 {
    if name.starts_with("TRI") { 0.05 } else { 0.5 }
}

fn tug(name: &str) -> f64 {
    if name == "RightMuscle" { 0.6 } else { 0.1 }
}

fn assert_within_readme(what: &str, d: &Dev) {
    eprintln!(
        "{what}: q {:.2e}, activation {:.2e}, fibre {:.2e} m, tendon {:.2e} of peak",
        d.coord, d.activation, d.fiber, d.tendon_rel
    );
    // README: coordinates and activations 1e-5, fibre lengths 1e-7 m, tendon forces 1e-4 of peak
    assert!(d.coord < 1e-5 && d.activation < 1e-5, "{what}: {d:?}");
    assert!(d.fiber < 1e-7, "{what}: {d:?}");
    assert!(d.tendon_rel < 1e-4, "{what}: {d:?}");
}

#[test]
fn arm26_millard_run_b_matches_opensim_at_1e8() {
    let Some(shared) = shared() else { return };
    let model = arm26_millard(&shared);
    let reference = exo_osim::read_table(&shared.join("reference/opensim/millard_forward_b.csv")).unwrap();
    let (labels, rows, stats) = run(&model, &run_b, 1e-8);
    eprintln!("{:?}", stats.integrator);
    assert_within_readme("arm26_millard run b @1e-8", &compare(&labels, &rows, &reference, &["r_elbow_flex"]));
}

/// At accuracy 1e-5 the deviation from the 1e-8 solution is integration error of the order of
/// the accuracy, and it depends on round-off: perturbing the controls by 1e-15 (relative) moves
/// ours between 0.3 and 2 times OpenSim's own 1e-5 deviation, because the step-size sequence
/// changes. So the check is statistical: over 8 such runs the median deviation is within 1.5
/// times OpenSim's own and the largest within 3 times, for the elbow angle, the fibre lengths
/// and the tendon forces.
#[test]
fn arm26_millard_run_b_at_1e5_against_the_1e8_reference() {
    let Some(shared) = shared() else { return };
    let model = arm26_millard(&shared);
    let r8 = exo_osim::read_table(&shared.join("reference/opensim/millard_forward_b.csv")).unwrap();
    let r5 = exo_osim::read_table(&shared.join("reference/opensim/millard_forward_b_acc1e-5.csv")).unwrap();
    let opensim = compare(&r5.labels, &r5.rows, &r8, &["r_elbow_flex"]);
    eprintln!("OpenSim @1e-5 vs OpenSim @1e-8: {opensim:?}");
    let mut runs: Vec<Dev> = Vec::new();
    for k in 0..8 {
        let perturbed = |n: &str| run_b(n) * (1.0 + k as f64 * 1e-15);
        let (labels, rows, stats) = run(&model, &perturbed, 1e-5);
        let d = compare(&labels, &rows, &r8, &["r_elbow_flex"]);
        eprintln!(
            "ours @1e-5 (perturbation {k}e-15, {} rhs evaluations) vs OpenSim @1e-8: {d:?}",
            stats.integrator.rhs_evaluations
        );
        runs.push(d);
    }
    let stat = |f: &dyn Fn(&Dev) -> f64| {
        let mut v: Vec<f64> = runs.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        (0.5 * (v[3] + v[4]), v[7])
    };
    for (what, (median, max), theirs) in [
        ("elbow", stat(&|d| d.coord), opensim.coord),
        ("fibre", stat(&|d| d.fiber), opensim.fiber),
        ("tendon", stat(&|d| d.tendon_rel), opensim.tendon_rel),
    ] {
        eprintln!("{what}: median {median:.2e}, max {max:.2e}, OpenSim's own {theirs:.2e}");
        assert!(median <= 1.5 * theirs && max <= 3.0 * theirs, "{what}: median {median:e}, max {max:e} vs {theirs:e}");
    }
    // activations do not depend on the mechanics: integration error only
    assert!(runs.iter().all(|d| d.activation <= 1.01 * opensim.activation.max(1e-7)));
}

#[test]
fn tug_of_war_millard_matches_opensim() {
    let Some(shared) = shared() else { return };
    let model = tug_of_war(&shared);
    assert_eq!(model.names.muscles, ["RightMuscle", "LeftMuscle"]);
    for m in &model.muscles {
        let k = m.model.millard().unwrap();
        assert_eq!(k.params().active_force_length.transition_norm_fiber_length, 0.6259);
        assert_eq!(m.default_activation, 1.0);
    }
    let r8 = exo_osim::read_table(&shared.join("reference/opensim/millard_tug_of_war.csv")).unwrap();
    let (labels, rows, _) = run(&model, &tug, 1e-8);
    assert_within_readme("Tug_of_War_Millard @1e-8", &compare(&labels, &rows, &r8, &["block_tz"]));
    let (labels, rows, _) = run(&model, &tug, 1e-5);
    let d = compare(&labels, &rows, &r8, &["block_tz"]);
    eprintln!("Tug_of_War_Millard @1e-5 vs OpenSim @1e-8: {d:?}");
    let r5 = exo_osim::read_table(&shared.join("reference/opensim/millard_tug_of_war_acc1e-5.csv")).unwrap();
    let opensim = compare(&r5.labels, &r5.rows, &r8, &["block_tz"]);
    eprintln!("OpenSim @1e-5 vs OpenSim @1e-8: {opensim:?}");
    assert!(d.coord <= opensim.coord.max(1e-5), "block {} > {}", d.coord, opensim.coord);
    // the settled block: -0.0385 m (README)
    let last = rows.last().unwrap();
    assert!((last[1] + 0.0385).abs() < 5e-4, "block at {}", last[1]);
}
