//! GeometryPath on a hand-made one-pin model: length, moment arm by the force method against
//! finite differences of the length, lengthening speed, and the wrap memo.

use exo_msk::function::Function;
use exo_msk::ids::{BodyId, CoordinateId, JointId, PathId, WrapId};
use exo_msk::model::{
    Body, Coordinate, GeometryPath, Joint, JointType, Model, MotionType, Names, PathOwner, PathPoint, PathPointKind,
    PathWrap, TransformAxis, WrapObject, WrapShape,
};
use exo_msk::multibody::{BodyForce, Kinematics, generalized_forces, update_positions, update_velocities};
use exo_msk::path::wrap::{Quadrant, WrapMethod};
use exo_msk::path::{
    PathEntrySource, PathWorkspace, WrapCache, apply_path_tension, update_path_geometry, update_path_speed,
};
use exo_msk::spatial::Transform;
use nalgebra::{Matrix3, Vector3};

type V3 = Vector3<f64>;

fn axis(a: V3, f: Function, c: Option<CoordinateId>) -> TransformAxis {
    TransformAxis { axis: a, function: f, coordinate: c }
}

/// Ground + one body on a pin about ground's z axis through the origin; one path from a ground
/// point to a body point, with the given wrap objects (all on the body) as PathWraps.
fn pin_model(p_ground: V3, p_body: V3, wraps: Vec<(WrapShape, Quadrant, Transform)>) -> Model {
    let c0 = CoordinateId::from_index(0);
    let zero = || Function::Constant(0.0);
    let joint = Joint {
        name: "pin".into(),
        joint_type: JointType::Pin,
        parent_body: BodyId::GROUND,
        child_body: BodyId::from_index(1),
        X_PF: Transform::IDENTITY,
        X_BM: Transform::IDENTITY,
        axes: [
            axis(V3::z(), Function::Linear { slope: 1.0, intercept: 0.0 }, Some(c0)),
            axis(V3::x(), zero(), None),
            axis(V3::y(), zero(), None),
            axis(V3::x(), zero(), None),
            axis(V3::y(), zero(), None),
            axis(V3::z(), zero(), None),
        ],
        coordinates: vec![c0],
    };
    let bodies = vec![
        Body {
            name: "ground".into(),
            mass_kg: 0.0,
            com_in_body_m: V3::zeros(),
            inertia_about_com_kg_m2: Matrix3::zeros(),
            parent_joint: None,
        },
        Body {
            name: "arm".into(),
            mass_kg: 1.0,
            com_in_body_m: V3::new(0.0, -0.1, 0.0),
            inertia_about_com_kg_m2: Matrix3::identity() * 0.01,
            parent_joint: Some(JointId::from_index(0)),
        },
    ];
    let coordinates = vec![Coordinate {
        name: "q".into(),
        joint: JointId::from_index(0),
        default_value: 0.0,
        default_speed: 0.0,
        range: [-10.0, 10.0],
        clamped: false,
        locked: false,
        motion_type: MotionType::Rotational,
    }];
    let wrap_objects: Vec<WrapObject> = wraps
        .iter()
        .enumerate()
        .map(|(i, (shape, quadrant, x))| WrapObject {
            name: format!("w{i}"),
            body: BodyId::from_index(1),
            X_BW: *x,
            active: true,
            quadrant: *quadrant,
            shape: *shape,
        })
        .collect();
    let path = GeometryPath {
        name: "path".into(),
        owner: PathOwner::PathActuator(0),
        points: vec![
            PathPoint {
                name: "P1".into(),
                body: BodyId::GROUND,
                location_in_body_m: p_ground,
                kind: PathPointKind::Fixed,
            },
            PathPoint {
                name: "P2".into(),
                body: BodyId::from_index(1),
                location_in_body_m: p_body,
                kind: PathPointKind::Fixed,
            },
        ],
        wraps: (0..wrap_objects.len())
            .map(|i| PathWrap { wrap: WrapId::from_index(i), method: WrapMethod::Hybrid, range: [-1, -1] })
            .collect(),
    };
    Model {
        name: "pin".into(),
        source: "test".into(),
        gravity: V3::new(0.0, -9.8066, 0.0),
        bodies,
        joints: vec![joint],
        coordinates,
        wrap_objects,
        paths: vec![path],
        muscles: vec![],
        path_actuators: vec![],
        coordinate_actuators: vec![],
        actuators: vec![],
        point_masses: vec![],
        force_elements: Default::default(),
        metabolics_probes: Vec::new(),
        names: Names::default(),
    }
}

struct Eval {
    kin: Kinematics,
    pw: PathWorkspace,
    cache: WrapCache,
}

impl Eval {
    fn new(model: &Model) -> Self {
        Eval {
            kin: Kinematics::new(model),
            pw: PathWorkspace::new(model, PathId::from_index(0)),
            cache: WrapCache::new(model),
        }
    }
    fn length(&mut self, model: &Model, q: f64) -> f64 {
        update_positions(model, &[q], &mut self.kin);
        update_path_geometry(model, PathId::from_index(0), &[q], &self.kin, &mut self.pw, &mut self.cache);
        self.pw.length_m
    }
    /// Moment arm by the force method (unit tension), after `length` at the same q.
    fn moment_arm(&self, model: &Model) -> f64 {
        let mut forces = vec![BodyForce::default(); model.bodies.len()];
        let mut mobility = vec![0.0; model.nq()];
        apply_path_tension(model, PathId::from_index(0), &self.pw, &self.kin, 1.0, &mut forces, &mut mobility);
        let mut f = vec![0.0; model.nq()];
        generalized_forces(model, &self.kin, &forces, &mut f);
        f[0] + mobility[0]
    }
    fn speed(&mut self, model: &Model, u: f64) -> f64 {
        update_velocities(model, &[u], &mut self.kin);
        update_path_speed(model, PathId::from_index(0), &[u], &self.kin, &mut self.pw)
    }
}

fn fd_length(model: &Model, q: f64) -> f64 {
    let h = 1e-6;
    let mut e = Eval::new(model);
    (e.length(model, q + h) - e.length(model, q - h)) / (2.0 * h)
}

#[test]
fn straight_path_moment_arm_and_speed() {
    let model = pin_model(V3::new(-0.03, 0.25, 0.01), V3::new(0.02, -0.2, -0.01), vec![]);
    let mut e = Eval::new(&model);
    let mut worst = 0.0f64;
    for k in 0..50 {
        let q = -1.5 + 0.06 * k as f64;
        let l = e.length(&model, q);
        // the length is the straight distance
        let c = q.cos();
        let s = q.sin();
        let p2 = V3::new(c * 0.02 + s * 0.2, s * 0.02 - c * 0.2, -0.01);
        assert!((l - (p2 - V3::new(-0.03, 0.25, 0.01)).norm()).abs() < 1e-15);
        let r = e.moment_arm(&model);
        let dl = fd_length(&model, q);
        worst = worst.max((r + dl).abs());
        let v = e.speed(&model, 1.0);
        assert!((v + r).abs() < 1e-15, "speed {v} vs -moment arm {}", -r);
    }
    eprintln!("straight path: max |r + dL/dq| = {worst:.2e} m");
    assert!(worst < 1e-9);
}

#[test]
fn planar_cylinder_at_the_joint_gives_radius_as_moment_arm() {
    // cylinder centred on the pin axis: the wrapped path is an exact geodesic, so the moment arm
    // is the radius and equals -dL/dq
    let radius = 0.02;
    let model = pin_model(
        V3::new(-0.03, 0.25, 0.0),
        V3::new(-0.04, -0.2, 0.0),
        vec![(WrapShape::Cylinder { radius_m: radius, length_m: 0.1 }, Quadrant::ALL, Transform::IDENTITY)],
    );
    let mut e = Eval::new(&model);
    let mut n_wrapped = 0;
    for k in 0..60 {
        let q = -0.5 + 0.02 * k as f64;
        let l = e.length(&model, q);
        let r = e.moment_arm(&model);
        let dl = fd_length(&model, q);
        assert!((r + dl).abs() < 1e-8, "q {q}: r {r} vs -dL/dq {}", -dl);
        let wrapped = e.pw.wrap_in_path[0];
        if wrapped {
            n_wrapped += 1;
            assert_eq!(e.pw.points.len(), 4);
            assert!((r.abs() - radius).abs() < 1e-12, "q {q}: r {r}");
            assert!(matches!(e.pw.points[1].source, PathEntrySource::Wrap { wrap: 0, end: 0 }));
            // the length is tangent + arc + tangent
            let pts = &e.pw.points;
            let straight = (pts[1].frozen_in_ground_m - pts[0].frozen_in_ground_m).norm()
                + (pts[3].frozen_in_ground_m - pts[2].frozen_in_ground_m).norm();
            assert!(l > straight);
        } else {
            assert_eq!(e.pw.points.len(), 2);
        }
        let v = e.speed(&model, 1.0);
        assert!((v + r).abs() < 1e-12, "speed {v} vs {}", -r);
    }
    assert!(n_wrapped > 10 && n_wrapped < 60, "{n_wrapped}");
}

#[test]
fn memo_reuses_and_matches_direct_computation() {
    let model = pin_model(
        V3::new(-0.03, 0.25, 0.004),
        V3::new(-0.04, -0.2, -0.003),
        vec![
            (
                WrapShape::Cylinder { radius_m: 0.02, length_m: 0.1 },
                Quadrant::constrained(0, false),
                Transform::from_xyz_angles([0.1, -0.05, 0.0], [0.0, 0.0, 0.0]),
            ),
            (
                WrapShape::Ellipsoid { dimensions_m: V3::new(0.015, 0.03, 0.02) },
                Quadrant::constrained(1, true),
                Transform::from_xyz_angles([0.0, 0.0, 0.3], [0.0, -0.12, 0.0]),
            ),
        ],
    );
    let mut cached = Eval::new(&model);
    let mut direct = Eval::new(&model);
    direct.cache.enabled = false;
    for k in 0..80 {
        let q = -2.0 + 0.05 * k as f64;
        let a = cached.length(&model, q);
        let misses = cached.cache.misses;
        let a2 = cached.length(&model, q);
        // the second evaluation at the same pose is answered from the memo
        assert_eq!(cached.cache.misses, misses);
        let b = direct.length(&model, q);
        assert_eq!(a.to_bits(), b.to_bits());
        assert_eq!(a2.to_bits(), b.to_bits());
        assert_eq!(cached.moment_arm(&model).to_bits(), direct.moment_arm(&model).to_bits());
    }
    assert!(cached.cache.hits > 0);
    assert_eq!(direct.cache.hits, 0);
}
