//! The default suit on the real arm26 (compiled from ../shared/models/arm26.osim and the 3.x copy):
//! moment arms against paper-platform §3, -dL/dq, the engine's own path machinery and the
//! hand-built skeleton; strap forces for gravity compensation of 5 kg at 90 degrees.

mod common;

use common::*;
use exo_device::*;
use exo_msk::model::Model;
use exo_msk::multibody::{BodyForce, generalized_forces};
use exo_msk::path::{PathWorkspace, WrapCache, apply_path_tension, update_path_geometry};

fn arm26_models() -> Option<Vec<(String, Model)>> {
    let shared = exo_osim::shared_or_skip(module_path!())?;
    let mut out = Vec::new();
    for file in ["arm26.osim", "arm26_v20303.osim"] {
        let path = shared.join("models").join(file);
        let model = Model::from_file(&path, &exo_osim::ReadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        out.push((file.to_string(), model));
    }
    Some(out)
}

#[test]
fn default_suit_on_arm26() {
    let Some(models) = arm26_models() else { return };
    let mut skeleton = arm26_skeleton();
    let skeleton_suit = Exosuit::install(&mut skeleton, &ExosuitDesign::arm26()).unwrap();
    for (file, mut model) in models {
        let n0 = model.n_actuators();
        assert_eq!(n0, 6, "{file}: arm26 has six muscles");
        let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).expect("install on arm26");
        assert_eq!((suit.flexor.actuator.index(), suit.extensor.actuator.index()), (6, 7));
        let q_s = model.names.coordinate("r_shoulder_elev").unwrap().index();
        assert_eq!((q_s, suit.coordinate.index()), (0, 1));

        let r0 = suit.moment_arms(&model, &kin_at(&model, 0.0, 0.0));
        let r90 = suit.moment_arms(&model, &kin_at(&model, 0.0, 1.57));
        eprintln!(
            "{file}: flexor {:.6} m at q = 0, {:.6} m at q = 1.57; extensor {:.6} m at q = 0, {:.6} m at q = 1.57",
            r0.flexor_m, r90.flexor_m, r0.extensor_m, r90.extensor_m
        );
        assert!((r0.flexor_m - 0.030).abs() < 1e-3, "{}", r0.flexor_m);
        assert!((r90.flexor_m - 0.124).abs() < 1e-3, "{}", r90.flexor_m);
        assert!(r0.extensor_m < 0.0);

        // the engine's path machinery on the installed paths gives the same length and moment arm
        let mut cache = WrapCache::new(&model);
        let mut worst = [0.0f64; 3];
        for i in 0..=22 {
            let q_e = 0.1 * i as f64;
            let q = [0.0, q_e];
            let kin = kin_at(&model, q[0], q[1]);
            let kin_sk = kin_at(&skeleton, q[0], q[1]);
            let r = suit.moment_arms(&model, &kin);
            let r_sk = skeleton_suit.moment_arms(&skeleton, &kin_sk);
            worst[2] = worst[2].max((r.flexor_m - r_sk.flexor_m).abs()).max((r.extensor_m - r_sk.extensor_m).abs());
            for (cable, analytic) in [(&suit.flexor, r.flexor_m), (&suit.extensor, r.extensor_m)] {
                let mut pw = PathWorkspace::new(&model, cable.path);
                update_path_geometry(&model, cable.path, &q, &kin, &mut pw, &mut cache);
                worst[0] = worst[0].max((pw.length_m - suit.length_m(&kin, cable)).abs());
                let mut forces = vec![BodyForce::default(); model.bodies.len()];
                let mut mobility = vec![0.0; model.nq()];
                apply_path_tension(&model, cable.path, &pw, &kin, 1.0, &mut forces, &mut mobility);
                let mut tau = vec![0.0; model.nq()];
                generalized_forces(&model, &kin, &forces, &mut tau);
                let engine = tau[1] + mobility[1];
                worst[1] = worst[1].max((engine - analytic).abs());
                let fd = moment_arm_by_differences(&model, &suit, cable, 0.0, q_e, 1, 1e-5);
                assert!((fd - analytic).abs() < 1e-8, "{file} {} q = {q_e}: {analytic} vs -dL/dq {fd}", cable.name);
            }
        }
        eprintln!(
            "{file}: max |L - L_engine| = {:.1e} m, |r - r_engine| = {:.1e} m, |r - r_skeleton| = {:.1e} m",
            worst[0], worst[1], worst[2]
        );
        assert!(worst[0] < 1e-14 && worst[1] < 1e-13 && worst[2] < 1e-12, "{worst:?}");
    }
}

#[test]
fn gravity_compensation_strap_forces_on_arm26() {
    let Some(models) = arm26_models() else { return };
    let (_, mut model) = models.into_iter().next().unwrap();
    let suit = Exosuit::install(&mut model, &ExosuitDesign::arm26()).unwrap();
    let mut gc = GravityCompensation::paper(5.0);
    for &q in &[0.5, 1.0, 1.57] {
        let kin = kin_at(&model, 0.0, q);
        let tau = gc.command(&ControllerInput { q_rad: q, ..Default::default() }).moment_n_m;
        let (t, r) = suit.allocate(&model, &kin, tau);
        assert_eq!(t.status, AllocationStatus::Allocated);
        assert!((device_moment(&t, r.flexor_m, r.extensor_m) - tau).abs() < 1e-12);
        let f = strap_forces(&kin, &suit, &t);
        // |force| = T1 (one cable); the normal/shear split is the cable's direction in the forearm frame
        assert!((f.force_in_forearm_n.norm() - t.flexor_n).abs() < 1e-10);
        eprintln!(
            "5 kg GC at q = {q}: tau {tau:.3} N m, r1 {:.5} m, T1 {:.2} N, forearm strap normal {:.2} N shear {:.2} N",
            r.flexor_m, t.flexor_n, f.normal_n, f.shear_n
        );
    }
}
