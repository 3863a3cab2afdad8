//! Millard2012EquilibriumMuscle (Millard et al. 2013, doi:10.1115/1.4023390) against OpenSim
//! 4.6 on arm26_millard: the curves (`millard_curves.csv`), the static equilibrium
//! (`millard_static.csv`) and every output and state derivative at 1200 random states in six
//! model variants (`millard_random_states.csv`). Tolerances: the reference README's Millard
//! section, written next to each assertion.

use exo_msk::Model;
use exo_msk::ids::MuscleId;
use exo_msk::muscle::{MuscleState, SegmentedCurve};
use exo_msk::state::State;
use exo_msk::workspace::{Workspace, equilibrate_muscles, realize_dynamics, realize_position, realize_velocity};
use exo_osim::{ForceDoc, ModelDocument, Table};
use std::path::{Path, PathBuf};

const MUSCLES: [&str; 6] = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"];

fn shared() -> Option<PathBuf> {
    exo_osim::shared_or_skip(module_path!())
}

fn doc(shared: &Path) -> ModelDocument {
    exo_osim::read_model(&shared.join("models/arm26_millard.osim"), &exo_osim::ReadOptions { strict: true })
        .expect("arm26_millard reads with no warning")
}

/// The document with every Millard muscle edited by `f`.
fn variant(mut d: ModelDocument, f: impl Fn(&mut exo_osim::MillardMuscleDoc)) -> Model {
    for force in &mut d.forces {
        if let ForceDoc::Millard2012EquilibriumMuscle(m) = force {
            f(m);
        }
    }
    Model::from_document(&d).expect("variant compiles")
}

fn table(shared: &Path, name: &str) -> Table {
    exo_osim::read_table(&shared.join("reference/opensim").join(name)).expect("reference table reads")
}

fn col(t: &Table, name: &str) -> usize {
    t.column(name).unwrap_or_else(|| panic!("column {name} missing"))
}

#[test]
fn arm26_millard_reads_as_six_damped_millard_muscles() {
    let Some(shared) = shared() else { return };
    let model = Model::from_document(&doc(&shared)).unwrap();
    assert_eq!(model.names.muscles, MUSCLES);
    for m in &model.muscles {
        let k = m.model.millard().expect("Millard2012");
        assert!(k.is_damped());
        assert_eq!(k.params().fiber_damping, 0.1);
        assert_eq!(k.params().active_force_length.minimum_value, 0.0);
        assert_eq!(m.model.class_name(), "Millard2012EquilibriumMuscle");
        assert_eq!((m.min_control, m.max_control, m.default_activation), (0.01, 1.0, 0.05));
    }
    // l_M,min = 0.4441 l_opt (spec §5.3)
    let lmin: Vec<f64> = model.muscles.iter().map(|m| m.model.minimum_fiber_length_m()).collect();
    for (got, want) in lmin.iter().zip([0.0595094, 0.05053858, 0.05053858, 0.05138237, 0.05866561, 0.03810378]) {
        assert!((got - want).abs() < 5e-9, "{got} vs {want}");
    }
}

#[test]
fn curves_match_opensim() {
    let Some(shared) = shared() else { return };
    let t = table(&shared, "millard_curves.csv");
    let damped = Model::from_document(&doc(&shared)).unwrap();
    let undamped = variant(doc(&shared), |m| m.fiber_damping = 0.0);
    let cd = damped.muscles[0].model.millard().unwrap().curves().clone();
    let cu = undamped.muscles[0].model.millard().unwrap().curves().clone();
    let curves: [(&str, &SegmentedCurve); 7] = [
        ("active_force_length", &cd.active_force_length),
        ("active_force_length_undamped", &cu.active_force_length),
        ("force_velocity", &cd.force_velocity),
        ("force_velocity_undamped", &cu.force_velocity),
        ("force_velocity_inverse", &cd.force_velocity_inverse),
        ("fiber_force_length", &cd.fiber_force_length),
        ("tendon_force_length", &cd.tendon_force_length),
    ];
    assert_eq!(cu.force_velocity_inverse, cd.force_velocity_inverse, "f_V⁻¹ does not depend on the damping");
    for (name, curve) in curves {
        let (cx, cv, cdv) =
            (col(&t, &format!("{name}_x")), col(&t, &format!("{name}_value")), col(&t, &format!("{name}_derivative")));
        let (mut worst_v, mut worst_d) = (0.0f64, 0.0f64);
        for r in &t.rows {
            let (v, d) = curve.eval(r[cx]);
            assert_eq!(v, curve.value(r[cx]), "{name}: value and eval agree bitwise");
            worst_v = worst_v.max((v - r[cv]).abs() / r[cv].abs().max(1.0));
            worst_d = worst_d.max((d - r[cdv]).abs() / r[cdv].abs().max(1.0));
        }
        eprintln!("{name}: value {worst_v:.1e}, derivative {worst_d:.1e} (of max(1, |f|))");
        // README: curves 1e-10 of max(1, |value|) for values and derivatives
        assert!(worst_v < 1e-10 && worst_d < 1e-10, "{name}: {worst_v:e} {worst_d:e}");
    }
}

fn value(q: &str, s: &MuscleState) -> f64 {
    match q {
        "fiber_length" => s.fiber_length_m,
        "normalized_fiber_length" => s.normalized_fiber_length,
        "pennation_angle" => s.pennation_angle_rad,
        "tendon_length" => s.tendon_length_m,
        "tendon_force" => s.tendon_force_n,
        "active_fiber_force_along_tendon" => s.active_fiber_force_along_tendon_n,
        "passive_fiber_force" => s.passive_fiber_force_n,
        "passive_fiber_force_along_tendon" => s.passive_fiber_force_along_tendon_n,
        "active_force_length_multiplier" => s.active_force_length_multiplier,
        "fiber_velocity" => s.fiber_velocity_m_per_s,
        "activation" => s.activation,
        "normalized_fiber_velocity" => s.normalized_fiber_velocity,
        "force_velocity_multiplier" => s.force_velocity_multiplier,
        "tendon_velocity" => s.tendon_velocity_m_per_s,
        "pennation_angular_velocity" => s.pennation_angular_velocity_rad_per_s,
        "fiber_force" => s.fiber_force_n,
        "active_fiber_force" => s.active_fiber_force_n,
        "passive_fiber_damping_force" => s.passive_fiber_damping_force_n,
        "fiber_stiffness" => s.fiber_stiffness_n_per_m,
        "fiber_stiffness_along_tendon" => s.fiber_stiffness_along_tendon_n_per_m,
        "tendon_stiffness" => s.tendon_stiffness_n_per_m,
        "activation_derivative" => s.activation_derivative_per_s,
        "fiber_length_derivative" => s.fiber_length_derivative_m_per_s,
        _ => unreachable!("{q}"),
    }
}

#[test]
fn static_equilibrium_matches_opensim() {
    let Some(shared) = shared() else { return };
    let t = table(&shared, "millard_static.csv");
    assert_eq!(t.rows.len(), 324);
    let model = Model::from_document(&doc(&shared)).unwrap();
    let mut ws = Workspace::new(&model);
    let quantities = [
        "fiber_length",
        "normalized_fiber_length",
        "pennation_angle",
        "tendon_length",
        "tendon_force",
        "active_fiber_force_along_tendon",
        "passive_fiber_force",
        "passive_fiber_force_along_tendon",
        "active_force_length_multiplier",
        "fiber_velocity",
    ];
    let (c_sh, c_el, c_a) = (col(&t, "r_shoulder_elev"), col(&t, "r_elbow_flex"), col(&t, "activation"));
    let mut worst = vec![0.0f64; quantities.len()];
    let nq = model.nq();
    for r in &t.rows {
        let mut state = State::default_for(&model);
        state.y[0] = r[c_sh];
        state.y[1] = r[c_el];
        for m in 0..6 {
            state.set_activation(&model, MuscleId::from_index(m), r[c_a]);
        }
        equilibrate_muscles(&model, &mut state, &mut ws).expect("equilibrium");
        realize_position(&model, &state.y[..nq], &mut ws);
        realize_velocity(&model, &state.y[nq..2 * nq], &mut ws);
        realize_dynamics(&model, &state.y, &[r[c_a]; 6], &mut ws);
        for (mi, name) in MUSCLES.iter().enumerate() {
            let s = &ws.muscles[mi];
            assert!(s.error.is_none());
            let len = ws.path_length(model.muscles[mi].path);
            let rl = r[col(&t, &format!("{name}_muscle_length"))];
            assert!((len - rl).abs() < 1e-9, "{name} path length {len} vs {rl}");
            for (k, q) in quantities.iter().enumerate() {
                let want = r[col(&t, &format!("{name}_{q}"))];
                let got = value(q, s);
                // README: 1e-9 relative; values below 1e-3 N or 1e-6 m/s: 1e-9 absolute
                let scale = match *q {
                    "fiber_velocity" if want.abs() < 1e-6 => 1.0,
                    "tendon_force"
                    | "active_fiber_force_along_tendon"
                    | "passive_fiber_force"
                    | "passive_fiber_force_along_tendon"
                        if want.abs() < 1e-3 =>
                    {
                        1.0
                    }
                    _ => want.abs().max(1e-300),
                };
                let e = (got - want).abs() / scale;
                worst[k] = worst[k].max(e);
                assert!(e < 1e-9, "{name} {q} at q = {}, a = {}: {got} vs {want}", r[c_el], r[c_a]);
            }
        }
    }
    for (q, w) in quantities.iter().zip(&worst) {
        eprintln!("static {q}: {w:.1e}");
    }
}

#[test]
fn random_states_match_opensim_in_six_variants() {
    let Some(shared) = shared() else { return };
    let t = table(&shared, "millard_random_states.csv");
    let base = doc(&shared);
    // variants of the reference (README): as is, undamped, rigid tendons, slack x1.3 (clamp),
    // slack x1.3 undamped, no activation dynamics
    let models = [
        variant(base.clone(), |_| {}),
        variant(base.clone(), |m| m.fiber_damping = 0.0),
        variant(base.clone(), |m| m.ignore_tendon_compliance = true),
        variant(base.clone(), |m| m.tendon_slack_length *= 1.3),
        variant(base.clone(), |m| {
            m.tendon_slack_length *= 1.3;
            m.fiber_damping = 0.0
        }),
        variant(base.clone(), |m| m.ignore_activation_dynamics = true),
    ];
    // README: 1e-9 relative to max(1, |value|) for forces, velocities and derivatives; 1e-8 for stiffnesses
    let outputs = [
        ("activation", 1e-9),
        ("fiber_length", 1e-9),
        ("fiber_velocity", 1e-9),
        ("normalized_fiber_velocity", 1e-9),
        ("force_velocity_multiplier", 1e-9),
        ("tendon_length", 1e-9),
        ("tendon_velocity", 1e-9),
        ("pennation_angular_velocity", 1e-9),
        ("tendon_force", 1e-9),
        ("fiber_force", 1e-9),
        ("active_fiber_force", 1e-9),
        ("passive_fiber_force", 1e-9),
        ("passive_fiber_damping_force", 1e-9),
        ("fiber_stiffness", 1e-8),
        ("fiber_stiffness_along_tendon", 1e-8),
        ("tendon_stiffness", 1e-8),
        ("activation_derivative", 1e-9),
        ("fiber_length_derivative", 1e-9),
    ];
    let c_var = col(&t, "variant");
    let coords = ["r_shoulder_elev", "r_elbow_flex"].map(|c| (col(&t, c), col(&t, &format!("{c}_speed"))));
    let mut worst = vec![[0.0f64; 6]; outputs.len()];
    let mut clamped = 0;
    for r in &t.rows {
        let v = r[c_var] as usize;
        let model = &models[v];
        let mut ws = Workspace::new(model);
        let mut y = State::default_for(model).y;
        let nq = model.nq();
        for (k, (cq, cu)) in coords.iter().enumerate() {
            y[k] = r[*cq];
            y[nq + k] = r[*cu];
        }
        let mut controls = vec![0.0; 6];
        for (mi, name) in MUSCLES.iter().enumerate() {
            let id = MuscleId::from_index(mi);
            controls[mi] = r[col(&t, &format!("{name}_excitation"))];
            let a = r[col(&t, &format!("{name}_activation_state"))];
            let l = r[col(&t, &format!("{name}_fiber_length_state"))];
            if !a.is_nan() {
                y[model.activation_index(id)] = a;
            }
            if !l.is_nan() {
                y[model.fiber_length_index(id)] = l;
            }
        }
        realize_position(model, &y[..nq], &mut ws);
        realize_velocity(model, &y[nq..2 * nq], &mut ws);
        realize_dynamics(model, &y, &controls, &mut ws);
        for (mi, name) in MUSCLES.iter().enumerate() {
            let s = &ws.muscles[mi];
            assert!(s.error.is_none(), "variant {v} {name}: {:?}", s.error);
            let p = &ws.paths[model.muscles[mi].path.index()];
            let (rl, rv) =
                (r[col(&t, &format!("{name}_muscle_length"))], r[col(&t, &format!("{name}_lengthening_speed"))]);
            assert!((p.length_m - rl).abs() < 1e-9 && (p.speed_m_per_s - rv).abs() < 1e-9, "{name} path");
            clamped += s.fiber_state_clamped as usize;
            for (k, (q, tol)) in outputs.iter().enumerate() {
                let want = r[col(&t, &format!("{name}_{q}"))];
                if want.is_nan() {
                    // a state the variant does not have (rigid tendon: no fibre-length derivative)
                    continue;
                }
                let got = value(q, s);
                let e = if want.is_infinite() && got == want { 0.0 } else { (got - want).abs() / want.abs().max(1.0) };
                worst[k][v] = worst[k][v].max(e);
                assert!(
                    e < *tol,
                    "variant {v}, {name} {q}: {got} vs {want} (q = {:?}, u = {:?})",
                    &y[..nq],
                    &y[nq..2 * nq]
                );
            }
        }
    }
    for ((q, _), w) in outputs.iter().zip(&worst) {
        eprintln!("{q:>30}: {}", w.iter().map(|x| format!("{x:.1e}")).collect::<Vec<_>>().join(" "));
    }
    eprintln!("{clamped} clamped muscle-states");
    assert!(clamped > 20, "the slack-tendon variants exercise the clamp");
}

/// Static optimisation's optimal force (spec §11, calcInextensibleTendonActiveFiberForce):
/// OpenSim 4.6 gives 481.879 N for TRIlong at elbow 1 rad, 0.5 rad/s, activation 0.7 (its
/// pennation taken at the normalised fibre length; 474.666 N with the true one).
#[test]
fn static_optimization_force_matches_opensims_figure() {
    let Some(shared) = shared() else { return };
    let model = Model::from_document(&doc(&shared)).unwrap();
    let mut ws = Workspace::new(&model);
    realize_position(&model, &[0.0, 1.0], &mut ws);
    realize_velocity(&model, &[0.0, 0.5], &mut ws);
    let tri = &model.muscles[0];
    let pw = &ws.paths[tri.path.index()];
    let f = tri.model.inextensible_tendon_active_fiber_force(pw.length_m, pw.speed_m_per_s, 0.7);
    assert!((f - 481.879).abs() < 5e-4, "{f}");
}
