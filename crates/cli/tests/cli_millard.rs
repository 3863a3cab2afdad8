//! The commands on Millard2012EquilibriumMuscle models (arm26_millard.osim): `forward` against
//! OpenSim 4.6's run b, `geometry` (muscle-model independent), `static-optimization` and
//! `analyze`, and a closed-loop scenario on a Millard model.

use std::path::{Path, PathBuf};
use std::process::Command;

const EXO: &str = env!("CARGO_BIN_EXE_exoloop");
const MUSCLES: [&str; 6] = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"];

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("exoloop-cli-millard-{}", std::process::id()));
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

fn col(t: &exo_osim::Table, label: &str) -> Vec<f64> {
    let k = t.column(label).unwrap_or_else(|| panic!("{}: no column {label}", t.source));
    t.rows.iter().map(|r| r[k]).collect()
}

fn model(shared: &Path) -> String {
    shared.join("models/arm26_millard.osim").display().to_string()
}

/// Run b's excitations: triceps 0.05, the flexors 0.5.
fn excitations(d: &Path) -> PathBuf {
    let p = d.join("run_b_excitations.csv");
    let values: Vec<&str> = MUSCLES.iter().map(|m| if m.starts_with("TRI") { "0.05" } else { "0.5" }).collect();
    std::fs::write(&p, format!("time,{}\n0,{}\n", MUSCLES.join(","), values.join(","))).unwrap();
    p
}

#[test]
fn forward_run_b_matches_opensim() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let d = dir();
    let out = d.join("forward_b.csv");
    let stats = d.join("forward_b.json");
    let (ok, err) = run(&[
        "forward",
        "--model",
        &model(&shared),
        "--lock",
        "r_shoulder_elev",
        "--excitations",
        &excitations(&d).display().to_string(),
        "--duration",
        "1",
        "--accuracy",
        "1e-8",
        "--report-interval",
        "0.01",
        "--out",
        &out.display().to_string(),
        "--stats",
        &stats.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let ours = table(&out);
    let reference = table(&shared.join("reference/opensim/millard_forward_b.csv"));
    assert_eq!(ours.rows.len(), reference.rows.len());
    let dev = |label: &str| {
        let (a, b) = (col(&ours, label), col(&reference, label));
        a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    };
    // README (Millard): coordinates and activations 1e-5, fibre lengths 1e-7 m, tendon forces 1e-4 of peak
    let q = dev("r_elbow_flex");
    assert!(q < 1e-5, "elbow {q}");
    for m in MUSCLES {
        let a = dev(&format!("{m}_activation"));
        let l = dev(&format!("{m}_fiber_length"));
        let peak = col(&reference, &format!("{m}_tendon_force")).iter().fold(0.0f64, |p, v| p.max(v.abs()));
        let t = dev(&format!("{m}_tendon_force")) / peak;
        eprintln!("{m}: activation {a:.1e}, fibre {l:.1e} m, tendon {t:.1e} of peak");
        assert!(a < 1e-5 && l < 1e-7 && t < 1e-4, "{m}");
    }
    eprintln!("elbow {q:.1e} rad; stats {}", std::fs::read_to_string(&stats).unwrap().trim());
}

#[test]
fn geometry_does_not_depend_on_the_muscle_model() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let d = dir();
    let reference = table(&shared.join("reference/opensim/geometry_shoulder0.csv"));
    let poses = d.join("poses.csv");
    let mut s = String::from("r_shoulder_elev,r_elbow_flex\n");
    for q in col(&reference, "r_elbow_flex") {
        s += &format!("0,{q}\n");
    }
    std::fs::write(&poses, s).unwrap();
    let out = d.join("geometry.csv");
    let (ok, err) = run(&[
        "geometry",
        "--model",
        &model(&shared),
        "--poses",
        &poses.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let ours = table(&out);
    for label in reference.labels.iter().filter(|l| l.contains("_length") || l.contains("_moment_arm_")) {
        let (a, b) = (col(&ours, label), col(&reference, label));
        let dev = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(dev < 1e-9, "{label}: {dev}");
    }
}

#[test]
fn static_optimization_and_analyze_run_on_millard_muscles() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let d = dir();
    // the minimum-jerk motion of the SO references, shoulder locked
    let id = table(&shared.join("reference/opensim/inverse_dynamics_T1_m0.csv"));
    let motion = d.join("motion.csv");
    let mut s = String::from(
        "time,r_shoulder_elev,r_shoulder_elev_speed,r_shoulder_elev_acceleration,r_elbow_flex,r_elbow_flex_speed,r_elbow_flex_acceleration\n",
    );
    let (t, q, u, a) = (
        col(&id, "time"),
        col(&id, "r_elbow_flex"),
        col(&id, "r_elbow_flex_speed"),
        col(&id, "r_elbow_flex_acceleration"),
    );
    for k in 0..t.len() {
        s += &format!("{},0,0,0,{},{},{}\n", t[k], q[k], u[k], a[k]);
    }
    std::fs::write(&motion, s).unwrap();
    let so = d.join("so.csv");
    let (ok, err) = run(&[
        "static-optimization",
        "--model",
        &model(&shared),
        "--lock",
        "r_shoulder_elev",
        "--motion",
        &motion.display().to_string(),
        "--exact",
        "--out",
        &so.display().to_string(),
    ]);
    assert!(ok, "{err}");
    let so = table(&so);
    // the elbow moment is met (residual ~0) with activations inside [min_control, max_control]
    for r in col(&so, "r_elbow_flex_residual") {
        assert!(r.abs() < 1e-6, "residual {r}");
    }
    for m in MUSCLES {
        assert!(col(&so, &format!("{m}_activation")).iter().all(|a| (0.01 - 1e-9..=1.0 + 1e-9).contains(a)), "{m}");
    }

    // metabolics and reactions along the Millard forward run's states
    let states = shared.join("reference/opensim/millard_forward_b.csv");
    let out = d.join("analyze.csv");
    let (ok, err) = run(&[
        "analyze",
        "--model",
        &model(&shared),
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
    let an = table(&out);
    let total = col(&an, "metabolic_rate_total");
    let basal = col(&an, "metabolic_rate_basal");
    assert!(total.iter().zip(&basal).all(|(t, b)| t.is_finite() && t > b), "muscles add heat");
    assert!(col(&an, "r_elbow_reaction_force_x_in_ground").iter().all(|f| f.is_finite()));
}

#[test]
fn closed_loop_scenario_on_a_millard_model() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else { return };
    let d = dir();
    let scenario = d.join("millard.toml");
    std::fs::write(
        &scenario,
        format!(
            "name = \"millard_fast\"\n[model]\nsource = {:?}\nload_kg = 2.0\n[output]\nformats = [\"csv\"]\n",
            model(&shared)
        ),
    )
    .unwrap();
    let out = d.join("loop");
    let (ok, err) = run(&["run", &scenario.display().to_string(), "--out", &out.display().to_string()]);
    assert!(ok, "{err}");
    let csv = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "csv"))
        .expect("a CSV result");
    let t = table(&csv);
    // the arm follows the minimum-jerk reference to 1.57 rad
    let q = t.labels.iter().find(|l| l.contains("elbow") && !l.contains("ref") && !l.contains("speed")).cloned();
    let q = col(&t, &q.expect("an elbow column"));
    let last = *q.last().unwrap();
    assert!((last - 1.57).abs() < 0.05, "elbow ends at {last}");
}
