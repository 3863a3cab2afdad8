//! Element structs of the compiled model.
#![allow(non_snake_case)]

use crate::force::ForceElements;
use crate::function::Function;
use crate::ids::*;
use crate::muscle::MuscleModel;
use crate::path::wrap::{Quadrant, WrapMethod};
use crate::probe::UmbergerProbe;
use crate::spatial::Transform;
use nalgebra::{Matrix3, Vector3};

/// A compiled musculoskeletal model (immutable once built; see the module docs).
#[derive(Clone, Debug)]
pub struct Model {
    /// Model name from the file.
    pub name: String,
    /// Where it came from: a file path or `builtin:arm26`.
    pub source: String,
    /// Gravity in ground, m/s² (arm26: (0, -9.8066, 0)).
    pub gravity: Vector3<f64>,
    /// Bodies; `BodyId(0)` is ground.
    pub bodies: Vec<Body>,
    /// Joints in tree order.
    pub joints: Vec<Joint>,
    /// Generalised coordinates; the index of each is its slot in `q` and `u`.
    pub coordinates: Vec<Coordinate>,
    /// Wrap objects.
    pub wrap_objects: Vec<WrapObject>,
    /// Geometry paths of muscles and path actuators.
    pub paths: Vec<GeometryPath>,
    /// Muscles, in ForceSet order.
    pub muscles: Vec<Muscle>,
    /// Path actuators (e.g. exosuit cables), in ForceSet order.
    pub path_actuators: Vec<PathActuator>,
    /// Coordinate actuators (e.g. reserves), in ForceSet order.
    pub coordinate_actuators: Vec<CoordinateActuator>,
    /// Every actuator in control order (the ForceSet order).
    pub actuators: Vec<Actuator>,
    /// Point masses added to bodies after loading (hand loads); already included in the bodies' mass properties.
    pub point_masses: Vec<PointMass>,
    /// Coordinate limit forces, path springs, torque and point actuators.
    pub force_elements: ForceElements,
    /// The model's Umberger2010MuscleMetabolicsProbes (settings and per-muscle parameters).
    pub metabolics_probes: Vec<UmbergerProbe>,
    /// Name tables for input and output.
    pub names: Names,
}

/// A rigid body with its effective mass properties (point masses included).
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the body frame, m.
    pub com_in_body_m: Vector3<f64>,
    /// Inertia about the centre of mass, in body axes, kg m².
    pub inertia_about_com_kg_m2: Matrix3<f64>,
    /// The joint whose child this body is (`None` for ground).
    pub parent_joint: Option<JointId>,
}

/// What kind of OpenSim joint a mobilizer came from (for display; all are function-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// CustomJoint with a SpatialTransform.
    Custom,
    /// PinJoint: rotation about the parent frame's z axis.
    Pin,
    /// WeldJoint: no motion.
    Weld,
}

/// A function-based mobilizer (OpenSim CustomJoint / Simbody MobilizedBody::FunctionBased).
#[derive(Clone, Debug)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// The OpenSim joint type it was read from.
    pub joint_type: JointType,
    /// Parent body.
    pub parent_body: BodyId,
    /// Child body.
    pub child_body: BodyId,
    /// Pose of the joint's parent frame F in the parent body.
    pub X_PF: Transform,
    /// Pose of the joint's child frame M in the child body.
    pub X_BM: Transform,
    /// rotation1..3, translation1..3; rotation axes and translation axes expressed as multibody.md §1 says.
    pub axes: [TransformAxis; 6],
    /// The joint's coordinates, in order of first appearance in the axes.
    pub coordinates: Vec<CoordinateId>,
}

/// One of the six axes of a SpatialTransform: `s = function(q[coordinate])` (or `function(0)`).
#[derive(Clone, Debug)]
pub struct TransformAxis {
    /// Unit axis.
    pub axis: Vector3<f64>,
    /// The function of the coordinate.
    pub function: Function,
    /// The coordinate it depends on, if any.
    pub coordinate: Option<CoordinateId>,
}

/// How a coordinate moves its joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionType {
    /// Used by a rotation axis through ±x.
    Rotational,
    /// Used by a translation axis through ±x.
    Translational,
    /// Anything else.
    Coupled,
}

/// A generalised coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// Name (e.g. `r_elbow_flex`).
    pub name: String,
    /// The joint it belongs to.
    pub joint: JointId,
    /// Default value (rad or m).
    pub default_value: f64,
    /// Default speed (rad/s or m/s).
    pub default_speed: f64,
    /// Range [min, max] (rad or m).
    pub range: [f64; 2],
    /// Clamped to its range when set explicitly (not in forward dynamics).
    pub clamped: bool,
    /// Locked: held at its value, speed and acceleration 0, removed from the dynamics.
    pub locked: bool,
    /// Rotational, translational or coupled.
    pub motion_type: MotionType,
}

/// The shape of a wrap object, in its own frame W.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WrapShape {
    /// Cylinder along W's z axis, centred at W's origin.
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Length, m.
        length_m: f64,
    },
    /// Ellipsoid with these semi-axes, m.
    Ellipsoid {
        /// Semi-axes along W's x, y, z, m.
        dimensions_m: Vector3<f64>,
    },
    /// Sphere.
    Sphere {
        /// Radius, m.
        radius_m: f64,
    },
}

/// A wrap object fixed to a body.
#[derive(Clone, Debug)]
pub struct WrapObject {
    /// Name.
    pub name: String,
    /// The body it is fixed to.
    pub body: BodyId,
    /// Pose of the wrap frame W in the body.
    pub X_BW: Transform,
    /// Inactive objects are skipped.
    pub active: bool,
    /// Sidedness constraint.
    pub quadrant: Quadrant,
    /// Shape.
    pub shape: WrapShape,
}

/// How a path point's location is determined.
#[derive(Clone, Debug)]
pub enum PathPointKind {
    /// Fixed in its body.
    Fixed,
    /// Fixed, but in the path only while `range[0] - 1e-5 <= q <= range[1] + 1e-5`.
    Conditional {
        /// The coordinate it depends on.
        coordinate: CoordinateId,
        /// Active range.
        range: [f64; 2],
    },
    /// Location component k = `functions[k](clamp(q_k, range))` (or `functions[k](0)` without a coordinate).
    Moving {
        /// x, y, z functions.
        functions: Box<[Function; 3]>,
        /// The coordinate of each component.
        coordinates: [Option<CoordinateId>; 3],
    },
}

/// A point of a geometry path.
#[derive(Clone, Debug)]
pub struct PathPoint {
    /// Name.
    pub name: String,
    /// The body it is on.
    pub body: BodyId,
    /// Location in the body frame, m (fixed and conditional points).
    pub location_in_body_m: Vector3<f64>,
    /// Fixed, conditional or moving.
    pub kind: PathPointKind,
}

/// One PathWrap of a path.
#[derive(Clone, Debug)]
pub struct PathWrap {
    /// The wrap object.
    pub wrap: WrapId,
    /// Ellipsoid method.
    pub method: WrapMethod,
    /// 1-based inclusive point range; values < 1 mean first/last.
    pub range: [i32; 2],
}

/// Who owns a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathOwner {
    /// A muscle.
    Muscle(MuscleId),
    /// A path actuator.
    PathActuator(usize),
    /// A path spring (index into `force_elements.path_springs`).
    PathSpring(usize),
}

/// A geometry path: points and wraps, in order.
#[derive(Clone, Debug)]
pub struct GeometryPath {
    /// Name of the owner (muscle or actuator).
    pub name: String,
    /// The owner.
    pub owner: PathOwner,
    /// Path points in PathPointSet order.
    pub points: Vec<PathPoint>,
    /// Path wraps in PathWrapSet order.
    pub wraps: Vec<PathWrap>,
}

/// A muscle: a path and a muscle model.
#[derive(Clone, Debug)]
pub struct Muscle {
    /// Name.
    pub name: String,
    /// Its path.
    pub path: PathId,
    /// The muscle model and its constants.
    pub model: MuscleModel,
    /// Default activation (state).
    pub default_activation: f64,
    /// Default fibre length (state), m.
    pub default_fiber_length_m: f64,
    /// Lower control bound (used by optimisers only).
    pub min_control: f64,
    /// Upper control bound (used by optimisers only).
    pub max_control: f64,
    /// false: no force and no state derivatives.
    pub applies_force: bool,
    /// Its actuator slot.
    pub actuator: ActuatorId,
}

/// A path actuator: tension = control × optimal force along its path.
#[derive(Clone, Debug)]
pub struct PathActuator {
    /// Name.
    pub name: String,
    /// Its path.
    pub path: PathId,
    /// Optimal force, N per unit control.
    pub optimal_force_n: f64,
    /// Lower control bound.
    pub min_control: f64,
    /// Upper control bound.
    pub max_control: f64,
    /// false: no force.
    pub applies_force: bool,
    /// Its actuator slot.
    pub actuator: ActuatorId,
}

/// A coordinate actuator: generalised force = control × optimal force on one coordinate.
#[derive(Clone, Debug)]
pub struct CoordinateActuator {
    /// Name.
    pub name: String,
    /// The coordinate.
    pub coordinate: CoordinateId,
    /// Optimal force (N m or N per unit control).
    pub optimal_force: f64,
    /// Lower control bound.
    pub min_control: f64,
    /// Upper control bound.
    pub max_control: f64,
    /// false: no force.
    pub applies_force: bool,
    /// Its actuator slot.
    pub actuator: ActuatorId,
}

/// An actuator slot in control order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuator {
    /// A muscle.
    Muscle(MuscleId),
    /// A path actuator (index into `path_actuators`).
    PathActuator(usize),
    /// A coordinate actuator (index into `coordinate_actuators`).
    CoordinateActuator(usize),
    /// A torque or point actuator (index into `force_elements.body_actuators`).
    BodyActuator(usize),
}

/// A point mass rigidly fixed to a body (e.g. a load held in the hand).
#[derive(Clone, Debug, PartialEq)]
pub struct PointMass {
    /// The body it is fixed to.
    pub body: BodyId,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Location in the body frame, m.
    pub location_in_body_m: Vector3<f64>,
}

/// Name -> id tables (used at the edges only).
#[derive(Clone, Debug, Default)]
pub struct Names {
    /// Body names by id.
    pub bodies: Vec<String>,
    /// Coordinate names by id.
    pub coordinates: Vec<String>,
    /// Muscle names by id.
    pub muscles: Vec<String>,
    /// Actuator names in control order.
    pub actuators: Vec<String>,
    /// Joint names by id.
    pub joints: Vec<String>,
}

fn find(names: &[String], name: &str) -> Option<usize> {
    names.iter().position(|n| n == name)
}

impl Names {
    /// The body called `name`.
    pub fn body(&self, name: &str) -> Option<BodyId> {
        find(&self.bodies, name).map(BodyId::from_index)
    }
    /// The coordinate called `name`.
    pub fn coordinate(&self, name: &str) -> Option<CoordinateId> {
        find(&self.coordinates, name).map(CoordinateId::from_index)
    }
    /// The muscle called `name`.
    pub fn muscle(&self, name: &str) -> Option<MuscleId> {
        find(&self.muscles, name).map(MuscleId::from_index)
    }
    /// The actuator called `name`.
    pub fn actuator(&self, name: &str) -> Option<ActuatorId> {
        find(&self.actuators, name).map(ActuatorId::from_index)
    }
    /// The joint called `name`.
    pub fn joint(&self, name: &str) -> Option<JointId> {
        find(&self.joints, name).map(JointId::from_index)
    }
}

impl Model {
    /// Number of generalised coordinates (locked ones included).
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }
    /// Number of muscles.
    pub fn n_muscles(&self) -> usize {
        self.muscles.len()
    }
    /// Number of actuators (controls).
    pub fn n_actuators(&self) -> usize {
        self.actuators.len()
    }
    /// Length of the state vector y = [q, u, (activation, fibre length) per muscle].
    pub fn n_states(&self) -> usize {
        2 * self.nq() + 2 * self.n_muscles()
    }
    /// Index in y of muscle `m`'s activation.
    #[inline]
    pub fn activation_index(&self, m: MuscleId) -> usize {
        2 * self.nq() + 2 * m.index()
    }
    /// Index in y of muscle `m`'s fibre length.
    #[inline]
    pub fn fiber_length_index(&self, m: MuscleId) -> usize {
        2 * self.nq() + 2 * m.index() + 1
    }
    /// Total mass of all bodies (point masses included), kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass_kg).sum()
    }

    /// Lock coordinate `c` at `value` (rad or m): it keeps that value, its speed and
    /// acceleration are 0, and it leaves the dynamics (OpenSim's `locked`).
    pub fn lock_coordinate(&mut self, c: CoordinateId, value: Option<f64>) {
        let coord = &mut self.coordinates[c.index()];
        coord.locked = true;
        if let Some(v) = value {
            coord.default_value = v;
        }
        coord.default_speed = 0.0;
    }

    /// Fix a point mass to `body` at `location_in_body_m`, folding it into the body's mass,
    /// centre of mass and central inertia (parallel-axis theorem): dynamically identical to
    /// OpenSim's point-mass body welded to it.
    pub fn add_point_mass(&mut self, body: BodyId, mass_kg: f64, location_in_body_m: Vector3<f64>) {
        let b = &mut self.bodies[body.index()];
        let m0 = b.mass_kg;
        let m = m0 + mass_kg;
        if m > 0.0 {
            let com = (b.com_in_body_m * m0 + location_in_body_m * mass_kg) / m;
            // inertia about the new COM: shift both parts
            let shift = |mass: f64, r: Vector3<f64>| -> Matrix3<f64> {
                (Matrix3::identity() * r.dot(&r) - r * r.transpose()) * mass
            };
            let i =
                b.inertia_about_com_kg_m2 + shift(m0, b.com_in_body_m - com) + shift(mass_kg, location_in_body_m - com);
            b.com_in_body_m = com;
            b.inertia_about_com_kg_m2 = i;
            b.mass_kg = m;
        }
        self.point_masses.push(PointMass { body, mass_kg, location_in_body_m });
    }
}

impl Model {
    /// Adds a path actuator (e.g. an exosuit cable) whose path is the straight polyline through
    /// `points` (body, location in the body frame, m), with no wrapping; tension = control ×
    /// `optimal_force_n`. It takes the next actuator slot (after the model's own). Returns its
    /// index into `path_actuators`.
    pub fn add_path_actuator(&mut self, name: &str, points: &[(BodyId, Vector3<f64>)], optimal_force_n: f64) -> usize {
        let index = self.path_actuators.len();
        let path = PathId::from_index(self.paths.len());
        let actuator = ActuatorId::from_index(self.actuators.len());
        self.paths.push(GeometryPath {
            name: name.to_string(),
            owner: PathOwner::PathActuator(index),
            points: points
                .iter()
                .enumerate()
                .map(|(i, (body, p))| PathPoint {
                    name: format!("{name}-P{}", i + 1),
                    body: *body,
                    location_in_body_m: *p,
                    kind: PathPointKind::Fixed,
                })
                .collect(),
            wraps: Vec::new(),
        });
        self.path_actuators.push(PathActuator {
            name: name.to_string(),
            path,
            optimal_force_n,
            min_control: f64::NEG_INFINITY,
            max_control: f64::INFINITY,
            applies_force: true,
            actuator,
        });
        self.actuators.push(Actuator::PathActuator(index));
        self.names.actuators.push(name.to_string());
        index
    }
}
