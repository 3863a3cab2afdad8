//! The closed loop and the paper's study: tracking, stability over control steps and speeds,
//! the effect of assistance, and the optimality of every static-optimisation step.

use exo_sim::results::{ConditionKey, Speed};
use exo_sim::scenario::Scenario;
use exo_sim::study::run_condition;
use std::path::Path;

fn arm26() -> exo_msk::Model {
    exo_msk::Model::from_document(&exo_msk::model::arm26_document()).unwrap()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn every_condition_tracks_and_assistance_helps() {
    let model = arm26();
    for speed in Speed::ALL {
        for load in [0.0, 2.0, 5.0] {
            let mut recs = Vec::new();
            for assisted in [false, true] {
                let key = ConditionKey { speed, load_kg: load, assisted };
                let rec = run_condition(&key, &model, 1.0 / 120.0).unwrap();
                eprintln!(
                    "{}: tracking RMS {:.3} mrad (max {:.3}), {} infeasible, worst KKT {:.1e}",
                    key.file_stem(),
                    rec.tracking_rms_rad * 1e3,
                    rec.tracking_max_rad * 1e3,
                    rec.infeasible_steps,
                    rec.worst_kkt
                );
                // issue 4: below 2.5 mrad at h = 1/120 s (an OpenSim implementation gets 0.1-1.8)
                assert!(rec.tracking_rms_rad < 2.5e-3, "{}", key.file_stem());
                // every optimisation step optimal (KKT) or marked
                assert!(rec.worst_kkt < 1e-8, "{}: KKT {}", key.file_stem(), rec.worst_kkt);
                let status = rec.column("so_status").unwrap();
                assert_eq!(status.iter().filter(|&&s| s != 0.0).count(), rec.infeasible_steps);
                recs.push(rec);
            }
            if load > 0.0 {
                for measure in ["flexor_activation", "muscle_moment", "metabolic_rate"] {
                    let u = rms(recs[0].column(measure).unwrap());
                    let a = rms(recs[1].column(measure).unwrap());
                    eprintln!("{} {load} kg {measure}: RMS {u:.4} -> {a:.4}", speed.as_str());
                    assert!(a < u, "{} {load} kg: assistance did not lower {measure}", speed.as_str());
                }
            }
        }
    }
}

#[test]
fn stable_over_control_steps_and_speeds() {
    let model = arm26();
    for h in [0.004, 1.0 / 120.0, 0.02] {
        for duration in [2.0, 1.0, 0.5] {
            let s = Scenario::paper(duration, 2.0, true);
            let mut s = s;
            s.loop_.control_step_s = h;
            let mut lp = s.build(Path::new("."), Some(model.clone()), "test").unwrap();
            let rec = lp.run().unwrap();
            let q = rec.column("r_elbow_flex").unwrap();
            eprintln!(
                "h {h:.4} s, T {duration} s: tracking RMS {:.3} mrad, max {:.3} mrad, {} infeasible",
                rec.tracking_rms_rad * 1e3,
                rec.tracking_max_rad * 1e3,
                rec.infeasible_steps
            );
            assert!(q.iter().all(|x| x.is_finite()));
            assert!((q.last().unwrap() - 1.57).abs() < 0.02, "ends near 1.57 rad");
            assert!(rec.tracking_max_rad < 0.02, "h {h}, T {duration}: max error {}", rec.tracking_max_rad);
        }
    }
}

#[test]
fn scenario_errors_name_their_key() {
    let cases = [
        ("[loop]\nkpp = 3\n", "kpp"),
        ("[loop]\ncontrol_step_s = -1\n", "loop.control_step_s"),
        ("[loop]\nkp = \"fast\"\n", "kp"),
        ("[controller]\nkind = \"magic\"\n", "controller.kind"),
        ("[reference]\nkind = \"file\"\n", "reference.file"),
        ("[loop]\nactivation_inversion = \"implicit\"\n", "loop.activation_inversion"),
        ("[model]\nload_kg = -2\n", "model.load_kg"),
        ("unknown_section = 1\n", "unknown_section"),
        ("[output]\nformats = [\"xlsx\"]\n", "output.formats"),
    ];
    for (text, key) in cases {
        let e = Scenario::from_toml(text, "bad.toml").unwrap_err().to_string();
        eprintln!("{e}");
        assert!(e.contains(key), "error for {text:?} does not name `{key}`: {e}");
        assert!(e.contains("bad.toml"));
    }
    // names that resolve only against the model
    let s = Scenario::from_toml("[model.lock]\nr_shoulder = 0.0\n", "bad.toml").unwrap();
    let e = s.build(Path::new("."), Some(arm26()), "bad.toml").err().unwrap().to_string();
    assert!(e.contains("model.lock.r_shoulder"), "{e}");
}

#[test]
fn examples_parse_and_build() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().and_then(|e| e.to_str()) == Some("toml") {
            let s = Scenario::read(&p).unwrap_or_else(|e| panic!("{e}"));
            s.build(&dir, None, &p.display().to_string()).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            n += 1;
        }
    }
    assert!(n >= 2);
}
