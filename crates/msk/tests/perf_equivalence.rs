//! The reuse layers of the engine (position and velocity stages skipping unchanged joints, path
//! points and wrap-frame locations kept while their poses are unchanged, the per-path segment
//! memo and the shared wrap memo, published path entries and lengthening-speed terms kept while
//! their inputs are unchanged) must not change a single bit: a workspace reused along a
//! sequence of states (as in a forward integration, with repeated and revisited states) gives
//! exactly what a fresh workspace with the wrap memo disabled gives at each state.
//!
//! (That the optimised engine equals the engine before these optimisations was checked on the
//! command line: `exoloop forward` run b at accuracy 1e-5 and 1e-8 and `exoloop geometry` over
//! 40 × 36 and 41 × 36 shoulder × elbow grids give byte-identical files.)

use exo_msk::State;
use exo_msk::model::{Model, PathWrap};
use exo_msk::path::wrap::WrapMethod;
use exo_msk::workspace::{Workspace, derivatives, realize_position, realize_velocity};
use nalgebra::Vector3;

/// arm26, plus a path actuator that goes distal -> proximal -> distal (so unchanged entries
/// follow changed ones) over the TRI cylinder and the TRIlonghh ellipsoid.
fn arm26(lock_shoulder: bool) -> Model {
    let mut model = Model::from_document(&exo_msk::model::builtin::arm26_document()).expect("arm26");
    if lock_shoulder {
        let c = model.names.coordinate("r_shoulder_elev").expect("shoulder");
        model.lock_coordinate(c, None);
    }
    let body = |n: &str| model.names.body(n).expect("body");
    let (ground, humerus, ulna) = (body("ground"), body("r_humerus"), body("r_ulna_radius_hand"));
    let points = [
        (ulna, Vector3::new(-0.0219, 0.01046, -0.00078)),
        (humerus, Vector3::new(-0.01743, -0.26757, -0.01208)),
        (humerus, Vector3::new(-0.02714, -0.11441, -0.00664)),
        (ground, Vector3::new(-0.05365, -0.01373, 0.14723)),
        (humerus, Vector3::new(-0.03184, -0.22637, -0.01217)),
        (ulna, Vector3::new(0.00751, -0.04839, 0.02179)),
    ];
    model.add_path_actuator("probe", &points, 100.0);
    let p = model.paths.len() - 1;
    for name in ["TRI", "TRIlonghh"] {
        let w = model.wrap_objects.iter().position(|w| w.name == name).expect("wrap object");
        let wrap = exo_msk::ids::WrapId::from_index(w);
        model.paths[p].wraps.push(PathWrap { wrap, method: WrapMethod::Hybrid, range: [-1, -1] });
    }
    model
}

/// A small deterministic pseudo-random sequence in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Everything the position and velocity stages publish, as bits.
fn snapshot(ws: &Workspace) -> Vec<u64> {
    let mut out = bits(&ws.moment_arms);
    for pw in &ws.paths {
        out.push(pw.length_m.to_bits());
        out.push(pw.speed_m_per_s.to_bits());
        out.push(pw.points.len() as u64);
        for e in &pw.points {
            for v in [e.location_in_body_m, e.location_in_ground_m, e.frozen_in_ground_m, e.dlocation_dq] {
                out.extend(v.iter().map(|x| x.to_bits()));
            }
            out.push(e.body.0 as u64);
        }
        out.extend(pw.wrap_in_path.iter().map(|w| *w as u64));
    }
    for x in &ws.kin.X_GB {
        out.extend(x.R.iter().chain(x.p.iter()).map(|v| v.to_bits()));
    }
    for v in ws.kin.w_GB.iter().chain(&ws.kin.v_GBo).chain(&ws.kin.alpha_bias).chain(&ws.kin.a_Bo_bias) {
        out.extend(v.iter().map(|x| x.to_bits()));
    }
    out
}

/// States along a path through pose space: small steps (as between integrator stages), exact
/// repeats, and returns to earlier states.
fn states(model: &Model, shoulder: (f64, f64), n: usize, seed: u64) -> Vec<State> {
    let mut rng = Lcg(seed);
    let mut s = State::default_for(model);
    let nq = model.nq();
    let (sh, el) = (0usize, 1usize);
    s.y[sh] = shoulder.0;
    s.y[el] = 0.3;
    let mut out: Vec<State> = Vec::new();
    for k in 0..n {
        match k % 7 {
            // repeat the previous state exactly
            3 if !out.is_empty() => s = out[out.len() - 1].clone(),
            // go back a few states
            5 if out.len() > 4 => s = out[out.len() - 4].clone(),
            _ => {
                if !model.coordinates[sh].locked {
                    s.y[sh] = (s.y[sh] + 0.02 * (rng.next() - 0.5)).clamp(shoulder.0, shoulder.1);
                }
                s.y[el] = (s.y[el] + 0.08 * rng.next()).min(3.6);
                for i in 0..nq {
                    s.y[nq + i] = if model.coordinates[i].locked { 0.0 } else { 4.0 * (rng.next() - 0.5) };
                }
                for i in 2 * nq..s.y.len() {
                    s.y[i] = (s.y[i] * (0.95 + 0.1 * rng.next())).clamp(0.01, 0.3);
                }
            }
        }
        out.push(s.clone());
    }
    out
}

fn check(model: &Model, seq: &[State]) {
    let nq = model.nq();
    let controls: Vec<f64> = (0..model.n_actuators()).map(|i| 0.1 + 0.05 * i as f64).collect();
    let mut reused = Workspace::new(model);
    let mut ydot_reused = vec![0.0; seq[0].y.len()];
    let mut ydot_fresh = vec![0.0; seq[0].y.len()];
    for (k, s) in seq.iter().enumerate() {
        // the reference: nothing remembered from earlier states, wrap memo off
        let mut fresh = Workspace::new(model);
        fresh.wrap_cache.enabled = false;
        realize_position(model, &s.y[..nq], &mut fresh);
        realize_velocity(model, &s.y[nq..2 * nq], &mut fresh);
        realize_position(model, &s.y[..nq], &mut reused);
        realize_velocity(model, &s.y[nq..2 * nq], &mut reused);
        assert_eq!(snapshot(&reused), snapshot(&fresh), "state {k}: q = {:?}", &s.y[..nq]);
        // the whole right-hand side
        let a = derivatives(model, &s.y, &controls, &mut reused, &mut ydot_reused);
        let b = derivatives(model, &s.y, &controls, &mut fresh, &mut ydot_fresh);
        assert_eq!(a.is_ok(), b.is_ok());
        assert_eq!(bits(&ydot_reused), bits(&ydot_fresh), "state {k}: derivatives");
    }
    assert!(reused.wrap_cache.hits > 0, "the memo was used");
}

#[test]
fn locked_shoulder_forward_like_sequence_is_bitwise_identical() {
    let model = arm26(true);
    check(&model, &states(&model, (0.0, 0.0), 300, 1));
}

#[test]
fn multi_wrap_region_is_bitwise_identical() {
    // TRIlong with TRIlonghh and TRIlongglen wrapping (several passes, frozen locations)
    let model = arm26(false);
    check(&model, &states(&model, (1.1, 2.5), 300, 2));
    check(&model, &states(&model, (-1.5, 3.1), 200, 3));
}

#[test]
fn workspace_reused_across_a_geometry_grid_is_bitwise_identical() {
    let model = arm26(false);
    let mut seq = Vec::new();
    let mut s = State::default_for(&model);
    for i in 0..24 {
        for j in 0..20 {
            s.y[0] = -1.5 + 4.6 * i as f64 / 23.0;
            s.y[1] = -0.5 + 7.0 * j as f64 / 19.0;
            seq.push(s.clone());
        }
    }
    check(&model, &seq);
}
