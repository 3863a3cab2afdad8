//! The closed loop and the paper's study: tracking, stability over control steps and speeds,
//! the effect of assistance, and the optimality of every static-optimisation step.

use exo_sim::scenario::Scenario;
use exo_sim::study::{Study, run_study};
use std::path::Path;

fn arm26() -> exo_msk::Model {
    exo_msk::Model::from_document(&exo_msk::model::arm26_document()).unwrap()
}

#[test]
fn every_condition_tracks_and_assistance_helps() {
    let study = Study::paper().unwrap();
    let results = run_study(&study, 0, |_| {}).unwrap();
    assert_eq!(results.runs.len(), 12);
    for r in &results.runs {
        let s = &r.result.summary;
        eprintln!(
            "{}: tracking RMS {:.3} mrad (max {:.3}), {} infeasible, {} saturated, worst KKT {:.1e}",
            r.spec.name,
            s.tracking_rms_rad() * 1e3,
            s.tracking_max_rad() * 1e3,
            s.infeasible_steps,
            s.saturated_excitations,
            s.worst_kkt
        );
        // issue 4: below 2.5 mrad at h = 1/120 s (an OpenSim implementation gets 0.1-1.8)
        assert!(s.tracking_rms_rad() < 2.5e-3, "{}", r.spec.name);
        // every optimisation step optimal (KKT) or marked
        assert!(s.worst_kkt < 1e-8, "{}: KKT {}", r.spec.name, s.worst_kkt);
        let status = r.result.column("so_status").unwrap();
        assert_eq!(status.iter().filter(|&&x| x != 0.0).count(), s.infeasible_steps + s.max_iteration_steps);
        let sat = r.result.column("saturated_excitations").unwrap();
        assert_eq!(sat.iter().sum::<f64>() as usize, s.saturated_excitations);
    }
    for (group, u, a) in results.pairs() {
        let load = group.iter().find(|(f, _)| f == "load_kg").map(|(_, v)| v.as_integer().unwrap_or(0)).unwrap();
        if load > 0 {
            for measure in ["flexor_activation", "muscle_moment", "metabolic_rate"] {
                let (ru, ra) = (u.result.rms(measure).unwrap(), a.result.rms(measure).unwrap());
                eprintln!("{group:?} {measure}: RMS {ru:.4} -> {ra:.4}");
                assert!(ra < ru, "{group:?}: assistance did not lower {measure}");
            }
        }
    }
}

#[test]
fn stable_over_control_steps_and_speeds() {
    let model = arm26();
    for h in [0.004, 1.0 / 120.0, 0.02] {
        for duration in [2.0, 1.0, 0.5] {
            let mut s = Scenario::paper(duration, 2.0, true);
            s.loop_.control_step_s = h;
            let mut lp = s.build(Path::new("."), Some(model.clone()), "test").unwrap();
            let rec = lp.run().unwrap();
            let q = rec.column("r_elbow_flex").unwrap();
            let sm = &rec.summary;
            eprintln!(
                "h {h:.4} s, T {duration} s: tracking RMS {:.3} mrad, max {:.3} mrad, {} infeasible",
                sm.tracking_rms_rad() * 1e3,
                sm.tracking_max_rad() * 1e3,
                sm.infeasible_steps
            );
            assert!(q.iter().all(|x| x.is_finite()));
            assert!((q.last().unwrap() - 1.57).abs() < 0.02, "ends near 1.57 rad");
            assert!(sm.tracking_max_rad() < 0.02, "h {h}, T {duration}: max error {}", sm.tracking_max_rad());
        }
    }
}

#[test]
fn scenario_errors_name_their_key() {
    let cases = [
        ("[loop]\nkpp = 3\n", "kpp"),
        ("[loop]\ncontrol_step_s = -1\n", "loop.control_step_s"),
        ("[loop]\nkp = \"fast\"\n", "kp"),
        ("[controller]\nkind = \"magic\"\n", "magic"),
        ("[controller]\nkind = \"gravity_compensation\"\ngain = 0.5\n", "gain"),
        ("[controller]\nkind = \"pd\"\nkp_n_m_per_rad = -1\n", "controller.kp_n_m_per_rad"),
        ("[reference]\nkind = \"file\"\n", "reference.file"),
        ("[reference]\nkind = \"spiral\"\n", "spiral"),
        ("[reference]\nduration = 2\n", "duration"),
        (
            "[[reference]]\ncoordinate = \"a\"\n[[reference]]\ncoordinate = \"b\"\nduration_s = 0\n",
            "reference[1].duration_s",
        ),
        ("[loop]\nactivation_inversion = \"implicit\"\n", "implicit"),
        ("[model]\nload_kg = -2\n", "model.load_kg"),
        ("unknown_section = 1\n", "unknown_section"),
        ("[output]\nformats = [\"xlsx\"]\n", "xlsx"),
        ("[suit]\nflexor_arm_offset_m = [0.04, nan, 0.0]\n", "suit.flexor_arm_offset_m[1]"),
        ("[[group]]\nname = \"a b\"\nmuscles = []\n", "group[0].name"),
        ("name = \"a/b\"\n", "name"),
    ];
    for (text, key) in cases {
        let e = Scenario::from_toml(text, "bad.toml").unwrap_err().to_string();
        eprintln!("{e}");
        assert!(e.contains(key), "error for {text:?} does not name `{key}`: {e}");
        assert!(e.contains("bad.toml"));
    }
    // names that resolve only against the model
    for (text, key) in [
        ("[model.lock]\nr_shoulder = 0.0\n", "model.lock.r_shoulder"),
        ("[reference]\ncoordinate = \"knee\"\n", "reference.coordinate"),
        ("[[group]]\nname = \"g\"\nmuscles = [\"BIC\"]\n", "group[0].muscles"),
        ("[analysis]\nreaction_joint = \"r_knee\"\n", "analysis.reaction_joint"),
        ("[suit]\narm_body = \"torso\"\n", "suit"),
    ] {
        let s = Scenario::from_toml(text, "bad.toml").unwrap();
        let e = s.build(Path::new("."), Some(arm26()), "bad.toml").err().unwrap().to_string();
        eprintln!("{e}");
        assert!(e.contains(key), "{e}");
    }
    // the shoulder free but untracked: the loop would be open
    let s = Scenario::from_toml("[model]\nlock = {}\n", "bad.toml").unwrap();
    let e = s.build(Path::new("."), Some(arm26()), "bad.toml").err().unwrap().to_string();
    assert!(e.contains("r_shoulder_elev") && e.contains("no reference"), "{e}");
}

#[test]
fn examples_parse_and_build() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().and_then(|e| e.to_str()).unwrap_or("").to_string();
        if !name.ends_with(".toml") {
            continue;
        }
        if name.contains("study") {
            let study = Study::read(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(!study.scenarios.is_empty());
        } else {
            let s = Scenario::read(&p).unwrap_or_else(|e| panic!("{e}"));
            if s.model.source.contains("shared") && exo_osim::shared_or_skip(&name).is_none() {
                continue;
            }
            s.build(&dir, None, &p.display().to_string()).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        }
        n += 1;
    }
    assert!(n >= 3);
}
