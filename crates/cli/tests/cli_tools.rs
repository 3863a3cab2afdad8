//! The inverse-dynamics, static-optimization and analyze commands through the built binary:
//! against OpenSim 4.6 (4.x model), properties, and bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

const EXO: &str = env!("CARGO_BIN_EXE_exoloop");
const MUSCLES: [&str; 6] = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"];

fn shared() -> Option<PathBuf> {
    exo_osim::shared_or_skip(module_path!())
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("exoloop-cli-tools-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> (bool, String) {
    let out = Command::new(EXO).args(args).output().expect("exoloop runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "exoloop panicked: {stderr}");
    (out.status.success(), stderr)
}

fn table(p: &Path) -> exo_osim::Table {
    exo_osim::read_table(p).unwrap()
}

fn col<'a>(t: &'a exo_osim::Table, label: &str) -> impl Iterator<Item = f64> + 'a {
    let k = t.column(label).unwrap_or_else(|| panic!("{}: no column {label}", t.source));
    t.rows.iter().map(move |r| r[k])
}

/// The conformance script's motion: shoulder columns at 0 and the reference's elbow columns.
fn motion_from_reference(reference: &Path, out: &Path) {
    let t = table(reference);
    let mut s = String::from(
        "time,r_shoulder_elev,r_shoulder_elev_speed,r_shoulder_elev_acceleration,r_elbow_flex,r_elbow_flex_speed,r_elbow_flex_acceleration\n",
    );
    let (tm, q, u, a) = (
        t.column("time").unwrap(),
        t.column("r_elbow_flex").unwrap(),
        t.column("r_elbow_flex_speed").unwrap(),
        t.column("r_elbow_flex_acceleration").unwrap(),
    );
    for r in &t.rows {
        s += &format!("{},0,0,0,{},{},{}\n", r[tm], r[q], r[u], r[a]);
    }
    std::fs::write(out, s).unwrap();
}

fn max_dev(ours: &exo_osim::Table, reference: &exo_osim::Table, label: &str, skip: usize) -> f64 {
    let a: Vec<f64> = col(ours, label).collect();
    let b: Vec<f64> = col(reference, label).collect();
    assert_eq!(a.len(), b.len(), "{label}: row count");
    (skip..a.len() - skip).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

fn point_mass(kg: &str) -> Vec<String> {
    if kg == "0" { vec![] } else { vec!["--point-mass".into(), format!("r_ulna_radius_hand:{kg}:0,-0.35,0")] }
}

#[test]
fn inverse_dynamics_matches_opensim() {
    let Some(shared) = shared() else { return };
    let d = dir();
    let model = shared.join("models/arm26.osim");
    for t in ["1", "2"] {
        for (kg, suffix) in [("0", ""), ("2", "_r035"), ("5", "_r035")] {
            let reference = shared.join(format!("reference/opensim/inverse_dynamics_T{t}_m{kg}{suffix}.csv"));
            let mot = d.join(format!("id_T{t}_m{kg}.csv"));
            let out = d.join(format!("id_T{t}_m{kg}_out.csv"));
            motion_from_reference(&reference, &mot);
            let mut args = vec!["inverse-dynamics".to_string(), "--model".into(), model.display().to_string()];
            args.extend(point_mass(kg));
            args.extend(["--motion".into(), mot.display().to_string(), "--out".into(), out.display().to_string()]);
            let (ok, err) = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
            assert!(ok, "{err}");
            let (ours, refer) = (table(&out), table(&reference));
            assert_eq!(ours.labels, ["time", "r_shoulder_elev_force", "r_elbow_flex_force"]);
            let worst = ["r_elbow_flex_force", "r_shoulder_elev_force"]
                .iter()
                .map(|c| max_dev(&ours, &refer, c, 0))
                .fold(0.0, f64::max);
            eprintln!("inverse dynamics T={t} s, {kg} kg: worst {worst:.3e} N m");
            assert!(worst <= 1e-6, "T={t} {kg} kg: {worst:e}");
        }
    }
}

#[test]
fn static_optimization_matches_opensim_interior() {
    let Some(shared) = shared() else { return };
    let d = dir();
    let model = shared.join("models/arm26.osim");
    for (kg, suffix) in [("0", ""), ("2", "_r035"), ("5", "_r035")] {
        let reference = shared.join(format!("reference/opensim/static_optimization_T1_m{kg}{suffix}.csv"));
        let mot = d.join(format!("so_m{kg}.csv"));
        let out = d.join(format!("so_m{kg}_out.csv"));
        motion_from_reference(&reference, &mot);
        let mut args: Vec<String> =
            ["static-optimization", "--model", &model.display().to_string(), "--lock", "r_shoulder_elev"]
                .map(String::from)
                .to_vec();
        args.extend(point_mass(kg));
        args.extend(["--motion".into(), mot.display().to_string(), "--out".into(), out.display().to_string()]);
        let (ok, err) = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(ok, "{err}");
        let (ours, refer) = (table(&out), table(&reference));
        let worst = MUSCLES.iter().map(|m| max_dev(&ours, &refer, &format!("{m}_activation"), 5)).fold(0.0, f64::max);
        eprintln!("static optimisation {kg} kg: worst interior activation deviation {worst:.3e}");
        assert!(worst <= 2e-3, "{kg} kg: {worst:e}");
        assert!(col(&ours, "status").all(|s| s == 0.0));
        assert!(col(&ours, "r_elbow_flex_residual").all(|r| r.abs() < 1e-9));
        // forces are activation x optimal force
        for m in MUSCLES {
            assert!(col(&ours, &format!("{m}_force")).all(|f| f > 0.0));
        }
    }
}

#[test]
fn analyze_matches_opensim_metabolics_and_joint_reaction() {
    let Some(shared) = shared() else { return };
    let d = dir();
    let out = d.join("analyze_b.csv");
    let states = shared.join("reference/opensim/forward_b.csv");
    let (ok, err) = run(&[
        "analyze",
        "--model",
        &shared.join("models/arm26.osim").display().to_string(),
        "--lock",
        "r_shoulder_elev",
        "--states",
        &states.display().to_string(),
        "--metabolics",
        "--joint-reaction",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let ours = table(&out);
    let met = table(&shared.join("reference/opensim/metabolics_b.csv"));
    // 1e-4 of each sample's value (total and per muscle); every component column too
    let mut worst = (0.0f64, String::new());
    for label in met.labels.iter().filter(|l| *l != "time" && *l != "r_elbow_flex") {
        let a: Vec<f64> = col(&ours, label).collect();
        let b: Vec<f64> = col(&met, label).collect();
        for (x, y) in a.iter().zip(&b) {
            // per sample for the totals (with 1e-9 W for round-off around exact zeros: OpenSim prints
            // -1.6e-15 where the forbid-negative clamp gives 0), per column peak for the raw components
            let scale = if label.ends_with("_metabolic_rate") || label.starts_with("metabolic_rate") {
                y.abs()
            } else {
                b.iter().fold(0.0f64, |m, v| m.max(v.abs()))
            };
            let dev = ((x - y).abs() - 1e-9).max(0.0) / scale.max(1e-12);
            if dev > worst.0 {
                worst = (dev, label.clone());
            }
        }
    }
    eprintln!("metabolics: worst relative deviation {:.3e} ({})", worst.0, worst.1);
    assert!(worst.0 <= 1e-4, "{worst:?}");
    let jr = table(&shared.join("reference/opensim/joint_reaction_b.csv"));
    let worst = jr
        .labels
        .iter()
        .filter(|l| *l != "time")
        .map(|l| (max_dev(&ours, &jr, l, 0), l.clone()))
        .fold((0.0, String::new()), |a, b| if b.0 > a.0 { b } else { a });
    eprintln!("joint reaction: worst {:.3e} ({})", worst.0, worst.1);
    assert!(worst.0 <= 1e-3, "{worst:?}");
    // the shoulder's reaction columns exist too
    assert!(ours.column("r_shoulder_reaction_force_x_in_ground").is_some());
}

#[test]
fn analyze_accepts_opensim_states_sto_and_3x_labels() {
    let Some(shared) = shared() else { return };
    let d = dir();
    let reference = table(&shared.join("reference/opensim/forward_b.csv"));
    // the same states as a 4.x .sto and a 3.x .sto (no excitations: they are 0 with a warning)
    let mut rows4 = String::new();
    let mut labels4 = vec!["time".to_string(), "/jointset/r_shoulder/r_shoulder_elev/value".into()];
    labels4.push("/jointset/r_elbow/r_elbow_flex/value".into());
    labels4.push("/jointset/r_shoulder/r_shoulder_elev/speed".into());
    labels4.push("/jointset/r_elbow/r_elbow_flex/speed".into());
    let mut labels3: Vec<String> =
        ["time", "r_shoulder_elev", "r_elbow_flex", "r_shoulder_elev_u", "r_elbow_flex_u"].map(String::from).to_vec();
    for m in MUSCLES {
        labels4.push(format!("/forceset/{m}/activation"));
        labels4.push(format!("/forceset/{m}/fiber_length"));
        labels3.push(format!("{m}.activation"));
        labels3.push(format!("{m}.fiber_length"));
    }
    let mut src = vec!["time", "r_shoulder_elev", "r_elbow_flex", "r_shoulder_elev_speed", "r_elbow_flex_speed"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for m in MUSCLES {
        src.push(format!("{m}_activation"));
        src.push(format!("{m}_fiber_length"));
    }
    let idx: Vec<usize> = src.iter().map(|l| reference.column(l).unwrap()).collect();
    for r in &reference.rows {
        rows4 += &idx.iter().map(|&k| format!("{}", r[k])).collect::<Vec<_>>().join("\t");
        rows4 += "\n";
    }
    let header = |labels: &[String]| format!("states\nversion=1\ninDegrees=no\nendheader\n{}\n", labels.join("\t"));
    let p4 = d.join("states4.sto");
    let p3 = d.join("states3.sto");
    std::fs::write(&p4, header(&labels4) + &rows4).unwrap();
    std::fs::write(&p3, header(&labels3) + &rows4).unwrap();
    let model = shared.join("models/arm26.osim").display().to_string();
    let mut results = Vec::new();
    for p in [&p4, &p3] {
        let out = d.join(format!("{}.csv", p.file_stem().unwrap().to_str().unwrap()));
        let (ok, err) = run(&[
            "analyze",
            "--model",
            &model,
            "--lock",
            "r_shoulder_elev",
            "--states",
            &p.display().to_string(),
            "--joint-reaction",
            "--out",
            &out.display().to_string(),
        ]);
        assert!(ok, "{err}");
        assert!(err.contains("no excitation column"), "{err}");
        results.push(table(&out));
    }
    // joint reactions do not depend on the excitations
    let jr = table(&shared.join("reference/opensim/joint_reaction_b.csv"));
    for t in &results {
        assert_eq!(t.rows, results[0].rows);
        assert!(max_dev(t, &jr, "r_elbow_reaction_force_y_in_ground", 0) <= 1e-3);
    }
}

#[test]
fn inverse_dynamics_of_a_forward_run_through_files() {
    // forward-simulate with a coordinate actuator-free model under muscle excitations, then the
    // inverse dynamics (muscles off) of that motion must equal the muscles' generalised force
    let Some(shared) = shared() else { return };
    let d = dir();
    let model = shared.join("models/arm26.osim").display().to_string();
    let exc = d.join("exc.csv");
    std::fs::write(&exc, "time,TRIlong,TRIlat,TRImed,BIClong,BICshort,BRA\n0,0.05,0.05,0.05,0.3,0.3,0.3\n").unwrap();
    let fwd = d.join("fwd.csv");
    let (ok, err) = run(&[
        "forward",
        "--model",
        &model,
        "--lock",
        "r_shoulder_elev",
        "--excitations",
        &exc.display().to_string(),
        "--duration",
        "0.5",
        "--accuracy",
        "1e-9",
        "--report-interval",
        "0.005",
        "--out",
        &fwd.display().to_string(),
    ]);
    assert!(ok, "{err}");
    // motion with the forward speeds; the analyze command gives the accelerations via forward dynamics,
    // so compare the ID elbow force with Σ r_i F_T,i from the geometry at each row
    let f = table(&fwd);
    let mot = d.join("fwd_motion.csv");
    let mut s = String::from("time,r_elbow_flex,r_elbow_flex_speed\n");
    for r in &f.rows {
        s += &format!(
            "{},{},{}\n",
            r[f.column("time").unwrap()],
            r[f.column("r_elbow_flex").unwrap()],
            r[f.column("r_elbow_flex_speed").unwrap()]
        );
    }
    std::fs::write(&mot, s).unwrap();
    let id = d.join("fwd_id.csv");
    let (ok, err) = run(&[
        "inverse-dynamics",
        "--model",
        &model,
        "--lock",
        "r_shoulder_elev",
        "--motion",
        &mot.display().to_string(),
        "--out",
        &id.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let poses = d.join("fwd_poses.csv");
    let mut s = String::from("r_shoulder_elev,r_elbow_flex\n");
    for r in &f.rows {
        s += &format!("0,{}\n", r[f.column("r_elbow_flex").unwrap()]);
    }
    std::fs::write(&poses, s).unwrap();
    let g = d.join("fwd_geometry.csv");
    let (ok, err) = run(&[
        "geometry",
        "--model",
        &model,
        "--poses",
        &poses.display().to_string(),
        "--out",
        &g.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let (id, g) = (table(&id), table(&g));
    let tau: Vec<f64> = col(&id, "r_elbow_flex_force").collect();
    let n = tau.len();
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    // the spline accelerations are least accurate at the ends
    for r in 5..n - 5 {
        let applied: f64 = MUSCLES
            .iter()
            .map(|m| {
                g.rows[r][g.column(&format!("{m}_moment_arm_r_elbow_flex")).unwrap()]
                    * f.rows[r][f.column(&format!("{m}_tendon_force")).unwrap()]
            })
            .sum();
        worst = worst.max((tau[r] - applied).abs());
        peak = peak.max(applied.abs());
    }
    // through files: 200 Hz reports, accelerations from the quintic spline of the speeds
    eprintln!("ID of a forward run vs applied muscle moment: worst {worst:.3e} N m (peak {peak:.3} N m)");
    assert!(worst <= 2e-3 * peak.max(1.0), "{worst:e} vs peak {peak}");
}

/// arm26 from the 4.x file.
fn library_model(shared: &Path, lock_shoulder: bool) -> exo_msk::Model {
    let doc = exo_osim::read_model(&shared.join("models/arm26.osim"), &Default::default()).unwrap();
    let mut m = exo_msk::model::compile(&doc).unwrap();
    if lock_shoulder {
        let c = m.names.coordinate("r_shoulder_elev").unwrap();
        m.lock_coordinate(c, Some(0.0));
    }
    m
}

#[test]
fn metabolic_work_term_equals_mechanical_power() {
    use exo_analysis::metabolics::{MetabolicInputs, UmbergerMuscleParams, UmbergerSettings, raw_components};
    use exo_msk::workspace::{derivatives, realize_dynamics, realize_position, realize_velocity};
    let Some(shared) = shared() else { return };
    let model = library_model(&shared, true);
    let f = table(&shared.join("reference/opensim/forward_b.csv"));
    let (settings, params) = (UmbergerSettings::default(), UmbergerMuscleParams::default());
    let mut ws = exo_msk::Workspace::new(&model);
    let mut state = exo_msk::State::default_for(&model);
    let mut ydot = vec![0.0; model.n_states()];
    let nq = model.nq();
    let mut checked = 0;
    for row in &f.rows {
        let get = |l: &str| row[f.column(l).unwrap()];
        state.y[1] = get("r_elbow_flex");
        state.y[nq + 1] = get("r_elbow_flex_speed");
        let mut controls = vec![0.0; model.n_actuators()];
        for (i, m) in MUSCLES.iter().enumerate() {
            let id = exo_msk::ids::MuscleId::from_index(i);
            state.set_activation(&model, id, get(&format!("{m}_activation")));
            state.set_fiber_length(&model, id, get(&format!("{m}_fiber_length")));
            controls[i] = get(&format!("{m}_excitation"));
        }
        derivatives(&model, &state.y, &controls, &mut ws, &mut ydot).unwrap();
        realize_position(&model, &state.y[..nq], &mut ws);
        realize_velocity(&model, &state.y[nq..2 * nq], &mut ws);
        realize_dynamics(&model, &state.y, &controls, &mut ws);
        for (i, mu) in model.muscles.iter().enumerate() {
            let s = &ws.muscles[i];
            let p = mu.model.params();
            let mass = params.muscle_mass_kg(p.max_isometric_force_n, p.optimal_fiber_length_m);
            let inputs = MetabolicInputs {
                excitation: controls[i],
                activation: s.activation,
                active_fiber_force_n: s.active_fiber_force_n,
                normalized_fiber_length: s.normalized_fiber_length,
                fiber_velocity_m_per_s: s.fiber_velocity_m_per_s,
                optimal_fiber_length_m: p.optimal_fiber_length_m,
                active_force_length_multiplier: s.active_force_length_multiplier,
                max_contraction_velocity: p.max_contraction_velocity,
            };
            let w = raw_components(&settings, &params, mass, &inputs).mechanical_work_w;
            // the muscle's mechanical (active fibre) power: force times shortening speed of the fibre state
            let lm_dot = ydot[model.fiber_length_index(exo_msk::ids::MuscleId::from_index(i))];
            let power = -s.active_fiber_force_n * lm_dot;
            assert!((w - power).abs() <= 1e-12 * power.abs().max(1e-9), "{}: work term {w} vs power {power}", mu.name);
            assert!((w - s.fiber_active_power_w).abs() <= 1e-12 * power.abs().max(1e-9));
            checked += 1;
        }
    }
    assert_eq!(checked, 6 * f.rows.len());
}

#[test]
fn inverse_dynamics_of_forward_dynamics_returns_the_applied_forces() {
    use exo_command::so_problem::InverseDynamics;
    use exo_msk::workspace::{
        equilibrate_muscles, realize_acceleration, realize_dynamics, realize_position, realize_velocity,
    };
    let Some(shared) = shared() else { return };
    // both coordinates free, a hand load, states spread over the range
    let mut model = library_model(&shared, false);
    let hand = model.names.body("r_ulna_radius_hand").unwrap();
    model.add_point_mass(hand, 2.0, nalgebra::Vector3::new(0.0, -0.35, 0.0));
    let mut ws = exo_msk::Workspace::new(&model);
    let mut id = InverseDynamics::new(&model);
    let zero = vec![0.0; model.nq()];
    let nq = model.nq();
    let mut worst = 0.0f64;
    for k in 0..40 {
        let x = k as f64 / 39.0;
        let mut state = exo_msk::State::default_for(&model);
        state.y[0] = -0.5 + 1.5 * x;
        state.y[1] = 0.1 + 2.0 * (1.0 - x);
        state.y[nq] = 0.7 * (6.0 * x).sin();
        state.y[nq + 1] = -1.5 * (4.0 * x).cos();
        let controls: Vec<f64> = (0..6).map(|i| 0.05 + 0.9 * ((i as f64 + 3.0 * x) % 1.0)).collect();
        for (i, c) in controls.iter().enumerate() {
            state.set_activation(&model, exo_msk::ids::MuscleId::from_index(i), *c);
        }
        equilibrate_muscles(&model, &mut state, &mut ws).unwrap();
        realize_position(&model, &state.y[..nq], &mut ws);
        realize_velocity(&model, &state.y[nq..2 * nq], &mut ws);
        realize_dynamics(&model, &state.y, &controls, &mut ws);
        realize_acceleration(&model, &mut ws).unwrap();
        let tau = id.compute(&model, &ws.kin, &ws.udot, &zero);
        for c in 0..nq {
            let applied = ws.mobility[c];
            worst = worst.max((tau[c] - applied).abs() / applied.abs().max(1.0));
        }
    }
    eprintln!("inverse dynamics of forward dynamics: worst relative deviation {worst:.3e}");
    assert!(worst < 1e-10, "{worst:e}");
}

#[test]
fn bad_input_gives_clear_errors_or_statuses() {
    let Some(shared) = shared() else { return };
    let d = dir();
    let model = shared.join("models/arm26.osim").display().to_string();
    let bad = d.join("bad_column.csv");
    std::fs::write(&bad, "time,r_elbow_flex,r_wrist_flex\n0,0,0\n0.1,0.1,0\n0.2,0.2,0\n").unwrap();
    let out = d.join("bad_out.csv");
    let outs = out.display().to_string();
    for cmd in ["inverse-dynamics", "static-optimization"] {
        let (ok, err) = run(&[cmd, "--model", &model, "--motion", &bad.display().to_string(), "--out", &outs]);
        assert!(!ok && err.contains("bad_column.csv") && err.contains("r_wrist_flex"), "{cmd}: {err}");
    }
    let bad = d.join("bad_time.csv");
    std::fs::write(&bad, "time,r_elbow_flex\n0,0\n0.1,0.1\n0.1,0.2\n").unwrap();
    let (ok, err) =
        run(&["inverse-dynamics", "--model", &model, "--motion", &bad.display().to_string(), "--out", &outs]);
    assert!(!ok && err.contains("data row 3"), "{err}");
    assert!(!out.exists(), "no output on error");

    // out of reach with no reserves: a status and a residual per row; with a reserve: optimal
    let mot = d.join("heavy.csv");
    let mut s = String::from("time,r_elbow_flex\n");
    for i in 0..=20 {
        let t = i as f64 * 0.05;
        s += &format!("{t},{}\n", 0.5 + 0.3 * t);
    }
    std::fs::write(&mot, s).unwrap();
    let so = d.join("heavy_so.csv");
    let (ok, err) = run(&[
        "static-optimization",
        "--model",
        &model,
        "--lock",
        "r_shoulder_elev",
        "--point-mass",
        "r_ulna_radius_hand:60:0,-0.35,0",
        "--motion",
        &mot.display().to_string(),
        "--out",
        &so.display().to_string(),
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("out of reach"), "{err}");
    let t = table(&so);
    assert!(col(&t, "status").all(|s| s == 1.0));
    assert!(col(&t, "r_elbow_flex_residual").all(|r| r > 10.0));
    assert!(col(&t, "BRA_activation").all(|a| a == 1.0));
    let (ok, err) = run(&[
        "static-optimization",
        "--model",
        &model,
        "--lock",
        "r_shoulder_elev",
        "--point-mass",
        "r_ulna_radius_hand:60:0,-0.35,0",
        "--reserve",
        "r_elbow_flex=100",
        "--motion",
        &mot.display().to_string(),
        "--out",
        &so.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let t = table(&so);
    assert!(col(&t, "status").all(|s| s == 0.0));
    assert!(col(&t, "r_elbow_flex_residual").all(|r| r.abs() < 1e-9));
    assert!(col(&t, "r_elbow_flex_reserve_activation").all(|a| a > 0.0));
    let (ok, err) = run(&[
        "static-optimization",
        "--model",
        &model,
        "--lock",
        "r_shoulder_elev",
        "--reserve",
        "r_shoulder_elev=1",
        "--motion",
        &mot.display().to_string(),
        "--out",
        &so.display().to_string(),
    ]);
    assert!(!ok && err.contains("locked"), "{err}");

    // a states file missing a muscle's state
    let reference = table(&shared.join("reference/opensim/forward_b.csv"));
    let keep: Vec<usize> = (0..reference.labels.len()).filter(|&k| reference.labels[k] != "BRA_fiber_length").collect();
    let mut s = keep.iter().map(|&k| reference.labels[k].clone()).collect::<Vec<_>>().join(",") + "\n";
    for r in &reference.rows {
        s += &keep.iter().map(|&k| format!("{}", r[k])).collect::<Vec<_>>().join(",");
        s += "\n";
    }
    let st = d.join("missing_muscle.csv");
    std::fs::write(&st, s).unwrap();
    let (ok, err) = run(&[
        "analyze",
        "--model",
        &model,
        "--lock",
        "r_shoulder_elev",
        "--states",
        &st.display().to_string(),
        "--metabolics",
        "--out",
        &outs,
    ]);
    assert!(!ok && err.contains("BRA") && err.contains("fiber_length") && err.contains("missing_muscle.csv"), "{err}");
    let (ok, err) = run(&["analyze", "--model", &model, "--states", &st.display().to_string(), "--out", &outs]);
    assert!(!ok && err.contains("nothing to analyze"), "{err}");
}
