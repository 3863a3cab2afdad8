//! Hand-built test models: the arm26 skeleton (bodies, joints, coordinates; no muscles) and a
//! planar variant whose elbow axis is exactly z, for hand-computed expectations.
#![allow(dead_code)]

use exo_msk::function::Function;
use exo_msk::ids::{BodyId, CoordinateId, JointId};
use exo_msk::model::*;
use exo_msk::spatial::Transform;
use nalgebra::{Matrix3, Vector3};

fn constant_axis(axis: [f64; 3]) -> TransformAxis {
    TransformAxis { axis: Vector3::from(axis).normalize(), function: Function::Constant(0.0), coordinate: None }
}

/// A CustomJoint whose only motion is rotation1 = q about `r1` (rotation2 = y, rotation3 = `r3`,
/// translations x, y, z all constant 0), like both arm26 joints.
fn hinge(
    name: &str,
    parent: BodyId,
    child: BodyId,
    at_in_parent_m: [f64; 3],
    r1: [f64; 3],
    r3: [f64; 3],
    c: CoordinateId,
) -> Joint {
    Joint {
        name: name.to_string(),
        joint_type: JointType::Custom,
        parent_body: parent,
        child_body: child,
        X_PF: Transform::from_xyz_angles([0.0; 3], at_in_parent_m),
        X_BM: Transform::IDENTITY,
        axes: [
            TransformAxis {
                axis: Vector3::from(r1).normalize(),
                function: Function::Linear { slope: 1.0, intercept: 0.0 },
                coordinate: Some(c),
            },
            constant_axis([0.0, 1.0, 0.0]),
            constant_axis(r3),
            constant_axis([1.0, 0.0, 0.0]),
            constant_axis([0.0, 1.0, 0.0]),
            constant_axis([0.0, 0.0, 1.0]),
        ],
        coordinates: vec![c],
    }
}

fn body(name: &str, mass_kg: f64, com: [f64; 3], parent_joint: Option<JointId>) -> Body {
    Body {
        name: name.to_string(),
        mass_kg,
        com_in_body_m: Vector3::from(com),
        inertia_about_com_kg_m2: Matrix3::identity() * 0.01,
        parent_joint,
    }
}

fn coordinate(name: &str, joint: JointId, range: [f64; 2]) -> Coordinate {
    Coordinate {
        name: name.to_string(),
        joint,
        default_value: 0.0,
        default_speed: 0.0,
        range,
        clamped: false,
        locked: false,
        motion_type: MotionType::Rotational,
    }
}

/// ground -> r_humerus (r_shoulder, r_shoulder_elev) -> r_ulna_radius_hand (r_elbow, r_elbow_flex)
/// with the given shoulder and elbow rotation axes (rotation1, rotation3).
fn two_link(shoulder: ([f64; 3], [f64; 3]), elbow: ([f64; 3], [f64; 3])) -> Model {
    let (g, hum, arm) = (BodyId(0), BodyId(1), BodyId(2));
    let (cs, ce) = (CoordinateId(0), CoordinateId(1));
    let joints = vec![
        hinge("r_shoulder", g, hum, [-0.017545, -0.007, 0.17], shoulder.0, shoulder.1, cs),
        hinge("r_elbow", hum, arm, [0.0061, -0.2904, -0.0123], elbow.0, elbow.1, ce),
    ];
    let bodies = vec![
        body("ground", 0.0, [0.0; 3], None),
        body("r_humerus", 1.864572, [0.0, -0.180496, 0.0], Some(JointId(0))),
        body("r_ulna_radius_hand", 1.534315, [0.0, -0.181479, 0.0], Some(JointId(1))),
    ];
    let coordinates = vec![
        coordinate("r_shoulder_elev", JointId(0), [-std::f64::consts::FRAC_PI_2, std::f64::consts::PI]),
        coordinate("r_elbow_flex", JointId(1), [0.0, 2.26893]),
    ];
    let names = Names {
        bodies: bodies.iter().map(|b| b.name.clone()).collect(),
        coordinates: coordinates.iter().map(|c| c.name.clone()).collect(),
        muscles: Vec::new(),
        actuators: Vec::new(),
        joints: joints.iter().map(|j| j.name.clone()).collect(),
    };
    Model {
        name: "two_link".to_string(),
        source: "test".to_string(),
        gravity: Vector3::new(0.0, -9.8066, 0.0),
        bodies,
        joints,
        coordinates,
        wrap_objects: Vec::new(),
        paths: Vec::new(),
        muscles: Vec::new(),
        path_actuators: Vec::new(),
        coordinate_actuators: Vec::new(),
        actuators: Vec::new(),
        point_masses: Vec::new(),
        force_elements: Default::default(),
        metabolics_probes: Vec::new(),
        names,
    }
}

/// The arm26 skeleton with the file's joint axes (slightly tilted from z).
pub fn arm26_skeleton() -> Model {
    two_link(
        ([-0.05889802, 0.0023, 0.99826136], [0.99826136, -0.0, 0.05889802]),
        ([0.04940001, 0.03660001, 0.99810825], [0.99810825, 0.0, -0.04940001]),
    )
}

/// The same bodies with both joint axes exactly z: every pose is planar in x-y.
pub fn planar_arm() -> Model {
    two_link(([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]), ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]))
}

/// Kinematics of `model` at shoulder `q_s` and elbow `q_e` (rad; the two-link models and arm26
/// both have q = [r_shoulder_elev, r_elbow_flex]).
pub fn kin_at(model: &Model, q_s: f64, q_e: f64) -> exo_msk::multibody::Kinematics {
    let mut kin = exo_msk::multibody::Kinematics::new(model);
    exo_msk::multibody::update_positions(model, &[q_s, q_e], &mut kin);
    kin
}

/// Moment arm `r = -dL/dq` by central differences of the cable length (step `h` rad).
pub fn moment_arm_by_differences(
    model: &Model,
    suit: &exo_device::Exosuit,
    cable: &exo_device::Cable,
    q_s: f64,
    q_e: f64,
    coordinate: usize,
    h: f64,
) -> f64 {
    let q = |d: f64| if coordinate == 0 { (q_s + d, q_e) } else { (q_s, q_e + d) };
    let (a, b) = q(h);
    let (c, d) = q(-h);
    let lp = suit.length_m(&kin_at(model, a, b), cable);
    let lm = suit.length_m(&kin_at(model, c, d), cable);
    -(lp - lm) / (2.0 * h)
}
