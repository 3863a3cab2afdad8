//! arm26 Thelen2003 muscles equilibrated at every pose and activation of OpenSim 4.6's
//! `muscle_static.csv` (Thelen 2003, doi:10.1115/1.1531112; Millard et al. 2013,
//! doi:10.1115/1.4023390).

use exo_msk::muscle::{MuscleState, Thelen2003, Thelen2003Params};

/// arm26 muscles (osim-format.md table): name, F_iso, l_opt, l_s, φ_opt.
const ARM26: [(&str, f64, f64, f64, f64); 6] = [
    ("TRIlong", 798.52, 0.134, 0.143, 0.20943951),
    ("TRIlat", 624.3, 0.1138, 0.098, 0.15707963),
    ("TRImed", 624.3, 0.1138, 0.0908, 0.15707963),
    ("BIClong", 624.3, 0.1157, 0.2723, 0.0),
    ("BICshort", 435.56, 0.1321, 0.1923, 0.0),
    ("BRA", 987.26, 0.0858, 0.0535, 0.0),
];

fn arm26_params(i: usize) -> Thelen2003Params {
    let (_, f_iso, l_opt, l_s, phi) = ARM26[i];
    Thelen2003Params {
        max_isometric_force_n: f_iso,
        optimal_fiber_length_m: l_opt,
        tendon_slack_length_m: l_s,
        pennation_angle_at_optimal_rad: phi,
        max_contraction_velocity: 10.0,
        activation_time_constant_s: 0.01,
        deactivation_time_constant_s: 0.04,
        fmax_tendon_strain: 0.033,
        fmax_muscle_strain: 0.6,
        kshape_active: 0.5,
        kshape_passive: 4.0,
        af: 0.3,
        flen: 1.8,
        fv_linear_extrap_threshold: 0.95,
        maximum_pennation_angle_rad: 0.1f64.acos(),
        minimum_activation: 0.01,
    }
}

struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn col(&self, name: &str) -> usize {
        self.header.iter().position(|h| h == name).unwrap_or_else(|| panic!("column {name} missing"))
    }
}

fn read_csv(path: &std::path::Path) -> Table {
    let text = std::fs::read_to_string(path).expect("read csv");
    let mut lines = text.lines();
    let header = lines.next().expect("header").split(',').map(|s| s.trim().to_string()).collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|s| s.trim().parse::<f64>().expect("number")).collect())
        .collect();
    Table { header, rows }
}

const QUANTITIES: [&str; 10] = [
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
        _ => unreachable!(),
    }
}

#[test]
fn arm26_equilibrium_matches_opensim() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else {
        return;
    };
    let path = shared.join("reference/opensim/muscle_static.csv");
    if !path.is_file() {
        exo_osim::skip_or_fail(module_path!(), &format!("{} not found", path.display()));
        return;
    }
    let t = read_csv(&path);
    assert_eq!(t.rows.len(), 324);
    let act_col = t.col("activation");

    // worst deviation per quantity over all muscles: (absolute, relative to column max, tolerance ratio)
    let mut worst = [(0.0f64, 0.0f64, 0.0f64); QUANTITIES.len()];
    let mut warnings = 0;
    let mut max_iter = 0;
    // the muscles as the table of facts gives them, and as each model source compiles them
    let mut sources: Vec<(String, Vec<Thelen2003>)> = vec![(
        "parameter table".into(),
        (0..ARM26.len()).map(|i| Thelen2003::new(arm26_params(i)).expect("arm26 parameters are valid")).collect(),
    )];
    let mut models = vec![("builtin:arm26".to_string(), exo_msk::model::arm26())];
    for f in ["arm26.osim", "arm26_v20303.osim"] {
        let doc = exo_osim::read_model(&shared.join("models").join(f), &Default::default()).expect("model reads");
        models.push((f.to_string(), exo_msk::Model::from_document(&doc).expect("model compiles")));
    }
    for (label, model) in models {
        let ms =
            ARM26.iter().map(|(n, ..)| model.muscles[model.names.muscle(n).expect("muscle").index()].model).collect();
        sources.push((label, ms));
    }
    for (label, muscles) in &sources {
        eprintln!("muscle parameters from {label}");
        for (mi, (name, ..)) in ARM26.iter().enumerate() {
            let m = muscles[mi];
            let len_col = t.col(&format!("{name}_muscle_length"));
            let cols: Vec<usize> = QUANTITIES.iter().map(|q| t.col(&format!("{name}_{q}"))).collect();
            let col_max: Vec<f64> =
                cols.iter().map(|&c| t.rows.iter().map(|r| r[c].abs()).fold(0.0, f64::max)).collect();
            for row in &t.rows {
                let a = row[act_col];
                let l_mt = row[len_col];
                let eq = m.equilibrate(l_mt, 0.0, a).expect("equilibrium");
                if eq.at_minimum_fiber_length {
                    warnings += 1;
                }
                max_iter = max_iter.max(eq.iterations);
                let mut s = MuscleState::default();
                m.evaluate(l_mt, 0.0, a, eq.fiber_length_m, a, &mut s);
                assert_eq!(s.tendon_force_n, eq.tendon_force_n);
                for (qi, q) in QUANTITIES.iter().enumerate() {
                    let reference = row[cols[qi]];
                    let dev = (value(q, &s) - reference).abs();
                    let tol = match *q {
                        "fiber_velocity" => 1e-12,
                        "passive_fiber_force" | "passive_fiber_force_along_tendon" => (1e-9 * col_max[qi]).max(1e-8),
                        _ => 1e-9 * col_max[qi],
                    };
                    let rel = if col_max[qi] > 0.0 { dev / col_max[qi] } else { dev };
                    assert!(
                        dev <= tol,
                        "{name} {q} at L={l_mt} a={a}: engine {} vs OpenSim {reference} (dev {dev:e} > tol {tol:e})",
                        value(q, &s)
                    );
                    let w = &mut worst[qi];
                    w.0 = w.0.max(dev);
                    w.1 = w.1.max(rel);
                    w.2 = w.2.max(dev / tol.max(f64::MIN_POSITIVE));
                }
            }
        }
    }
    eprintln!(
        "muscle_static.csv: {} rows x 6 muscles x 4 parameter sources, max equilibrium iterations {max_iter}, l_M,min fallbacks {warnings}",
        t.rows.len()
    );
    eprintln!("{:<34} {:>12} {:>14} {:>10}", "quantity", "worst abs", "worst rel(max)", "dev/tol");
    for (qi, q) in QUANTITIES.iter().enumerate() {
        eprintln!("{:<34} {:>12.3e} {:>14.3e} {:>10.3e}", q, worst[qi].0, worst[qi].1, worst[qi].2);
    }
}

fn reference(name: &str) -> Option<Table> {
    let shared = exo_osim::shared_or_skip(module_path!())?;
    let path = shared.join("reference/opensim").join(name);
    if !path.is_file() {
        exo_osim::skip_or_fail(module_path!(), &format!("{} not found", path.display()));
        return None;
    }
    Some(read_csv(&path))
}

#[test]
fn initial_state_of_forward_runs_is_the_equilibrium() {
    // forward runs start from equilibrium at q = 0, u = 0, a = 0.05 (path lengths from the
    // geometry table's first row)
    let (Some(geo), Some(fa), Some(fb)) =
        (reference("geometry_shoulder0.csv"), reference("forward_a.csv"), reference("forward_b.csv"))
    else {
        return;
    };
    assert_eq!(geo.rows[0][geo.col("r_elbow_flex")], 0.0);
    let (mut worst_l, mut worst_f) = (0.0f64, 0.0f64);
    for (mi, (name, ..)) in ARM26.iter().enumerate() {
        let m = Thelen2003::new(arm26_params(mi)).expect("valid");
        let l_mt = geo.rows[0][geo.col(&format!("{name}_length"))];
        let eq = m.equilibrate(l_mt, 0.0, 0.05).expect("equilibrium");
        for t in [&fa, &fb] {
            let l_ref = t.rows[0][t.col(&format!("{name}_fiber_length"))];
            let f_ref = t.rows[0][t.col(&format!("{name}_tendon_force"))];
            let (dl, df) = ((eq.fiber_length_m - l_ref).abs(), (eq.tendon_force_n - f_ref).abs());
            assert!(dl < 1e-9 * l_ref, "{name}: fibre length {} vs {l_ref}", eq.fiber_length_m);
            assert!(
                df < 1e-9 * m.params().max_isometric_force_n,
                "{name}: tendon force {} vs {f_ref}",
                eq.tendon_force_n
            );
            worst_l = worst_l.max(dl);
            worst_f = worst_f.max(df);
        }
    }
    eprintln!("forward initial equilibrium: worst fibre length {worst_l:.3e} m, tendon force {worst_f:.3e} N");
}

#[test]
fn activation_dynamics_match_forward_runs() {
    // activation dynamics do not depend on the mechanics: integrate them alone (classical RK4,
    // fine fixed step) from the default 0.05 and compare OpenSim's clamped activation output
    for file in ["forward_a.csv", "forward_b.csv"] {
        let Some(t) = reference(file) else {
            return;
        };
        let time = t.col("time");
        let mut worst = 0.0f64;
        for (mi, (name, ..)) in ARM26.iter().enumerate() {
            let m = Thelen2003::new(arm26_params(mi)).expect("valid");
            let u = t.rows[0][t.col(&format!("{name}_excitation"))];
            let ac = t.col(&format!("{name}_activation"));
            let dt = 1e-5;
            let (mut a, mut now) = (0.05f64, 0.0f64);
            for row in &t.rows {
                assert_eq!(row[t.col(&format!("{name}_excitation"))], u, "constant excitation");
                let n = ((row[time] - now) / dt).round() as usize;
                for _ in 0..n {
                    let k1 = m.activation_derivative(a, u);
                    let k2 = m.activation_derivative(a + 0.5 * dt * k1, u);
                    let k3 = m.activation_derivative(a + 0.5 * dt * k2, u);
                    let k4 = m.activation_derivative(a + dt * k3, u);
                    a += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                }
                now = row[time];
                let dev = (m.clamp_activation(a) - row[ac]).abs();
                assert!(dev < 1e-7, "{file} {name} t={now}: {} vs {}", m.clamp_activation(a), row[ac]);
                worst = worst.max(dev);
            }
            if u == 0.0 {
                // the raw state keeps falling below a_min (spec §6): about -0.10 at t = 1 s
                assert!((a + 0.10).abs() < 0.01, "{name}: raw activation {a} at t = 1 s");
            }
        }
        eprintln!("{file}: worst activation deviation {worst:.3e}");
    }
}
