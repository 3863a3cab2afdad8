//! The typed, version-normalised model document.
//!
//! A [`ModelDocument`] is what an `.osim` file (4.x, or 2.x/3.x after the legacy conversions of
//! `osim-format.md` §1) says, with every default filled in, in SI units and radians. Names are
//! kept as strings: resolving them to typed ids, normalising joint axes and computing derived
//! constants is the job of the compile step in `exo-msk`. There is no physics here.
//!
//! Frames: a [`FrameDoc`] is an offset frame already resolved to the body (or ground) it is
//! fixed to; chained `PhysicalOffsetFrame`s are composed. Orientation triples are body-fixed
//! X-Y-Z angles (R = Rx(a)·Ry(b)·Rz(c)).

use crate::diagnostics::Diagnostic;

/// A whole model, version-normalised.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDocument {
    /// File path the document was read from, or e.g. `"builtin:arm26"`.
    pub source: String,
    /// `Version` attribute of `<OpenSimDocument>` (e.g. 20303, 40600).
    pub version: i32,
    /// Model name.
    pub name: String,
    /// Gravity in ground (m/s²); default (0, -9.80665, 0).
    pub gravity: [f64; 3],
    /// Name of the ground frame (`"ground"` in every known file).
    pub ground_name: String,
    /// Wrap objects fixed to ground.
    pub ground_wrap_objects: Vec<WrapObjectDoc>,
    /// Bodies in document order (ground excluded).
    pub bodies: Vec<BodyDoc>,
    /// Joints in document order (for legacy files: in the order of their enclosing bodies).
    pub joints: Vec<JointDoc>,
    /// Forces in ForceSet order (this order defines the actuator/control order).
    pub forces: Vec<ForceDoc>,
    /// Markers (no numeric effect on dynamics; kept for kinematics outputs).
    pub markers: Vec<MarkerDoc>,
    /// Probes of the ProbeSet that the engine reads (Umberger2010MuscleMetabolicsProbe).
    pub probes: Vec<crate::force_docs::ProbeDoc>,
    /// Warnings about ignored or replaced content.
    pub diagnostics: Vec<Diagnostic>,
}

impl ModelDocument {
    /// The body with this name, if any (ground is not a body).
    pub fn body(&self, name: &str) -> Option<&BodyDoc> {
        self.bodies.iter().find(|b| b.name == name)
    }

    /// The joint with this name, if any.
    pub fn joint(&self, name: &str) -> Option<&JointDoc> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// The coordinate with this name and the joint that owns it, if any.
    pub fn coordinate(&self, name: &str) -> Option<(&JointDoc, &CoordinateDoc)> {
        self.joints.iter().find_map(|j| j.coordinates.iter().find(|c| c.name == name).map(|c| (j, c)))
    }

    /// The force with this name, if any.
    pub fn force(&self, name: &str) -> Option<&ForceDoc> {
        self.forces.iter().find(|f| f.name() == name)
    }

    /// The wrap object with this name on ground or on any body, with the name of its frame.
    pub fn wrap_object(&self, name: &str) -> Option<(&str, &WrapObjectDoc)> {
        if let Some(w) = self.ground_wrap_objects.iter().find(|w| w.name == name) {
            return Some((self.ground_name.as_str(), w));
        }
        self.bodies.iter().find_map(|b| b.wrap_objects.iter().find(|w| w.name == name).map(|w| (b.name.as_str(), w)))
    }

    /// All Millard2012EquilibriumMuscles in ForceSet order.
    pub fn millard_muscles(&self) -> impl Iterator<Item = &crate::force_docs::MillardMuscleDoc> {
        self.forces.iter().filter_map(|f| match f {
            ForceDoc::Millard2012EquilibriumMuscle(m) => Some(m),
            _ => None,
        })
    }

    /// All Thelen2003Muscles in ForceSet order.
    pub fn muscles(&self) -> impl Iterator<Item = &MuscleDoc> {
        self.forces.iter().filter_map(|f| match f {
            ForceDoc::Thelen2003Muscle(m) => Some(m),
            _ => None,
        })
    }
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyDoc {
    /// Body name.
    pub name: String,
    /// Mass (kg), >= 0; default 0.
    pub mass: f64,
    /// Mass centre in the body frame (m); default 0.
    pub mass_center: [f64; 3],
    /// Inertia about the mass centre in body axes, `[Ixx Iyy Izz Ixy Ixz Iyz]` (kg·m²),
    /// products as written (no negation). Zero if the mass is zero; replaced by a spherical
    /// inertia (with a warning) if the given one is not physically valid.
    pub inertia: [f64; 6],
    /// Wrap objects fixed to this body.
    pub wrap_objects: Vec<WrapObjectDoc>,
}

/// An offset frame resolved to the body it is fixed to.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameDoc {
    /// Body name, or the ground name.
    pub body: String,
    /// Origin of the frame in the body frame (m).
    pub translation: [f64; 3],
    /// Orientation of the frame in the body: body-fixed X-Y-Z angles (rad).
    pub orientation: [f64; 3],
}

impl FrameDoc {
    /// The body frame itself (identity offset).
    pub fn body_frame(body: &str) -> Self {
        FrameDoc { body: body.to_string(), translation: [0.0; 3], orientation: [0.0; 3] }
    }

    /// True if the offset is exactly the identity.
    pub fn is_identity(&self) -> bool {
        self.translation == [0.0; 3] && self.orientation == [0.0; 3]
    }
}

/// A joint between a parent frame P (offset on the parent body) and a child frame B-offset M.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDoc {
    /// Joint name.
    pub name: String,
    /// Joint type and its transform.
    pub kind: JointKindDoc,
    /// The parent offset frame F (X_PF), resolved to the parent body.
    pub parent: FrameDoc,
    /// The child offset frame M (X_BM), resolved to the child body.
    pub child: FrameDoc,
    /// Coordinates in joint order (CustomJoint: order of first appearance in rotation1..translation3).
    pub coordinates: Vec<CoordinateDoc>,
    /// Element path of the joint in the source document.
    pub path: String,
}

/// Supported joint types.
// documents are built once per load: the inline axes keep pattern matching simple
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum JointKindDoc {
    /// CustomJoint: six transform axes `rotation1, rotation2, rotation3, translation1, translation2, translation3`.
    Custom {
        /// The six axes in that order.
        axes: [TransformAxisDoc; 6],
    },
    /// WeldJoint: no coordinates, F and M coincide.
    Weld,
    /// PinJoint: rotation about F's z axis by the joint's single coordinate.
    Pin,
}

/// One axis of a CustomJoint's SpatialTransform.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxisDoc {
    /// `rotation1` ... `translation3`.
    pub name: String,
    /// Coordinate names that are the function arguments (may be empty).
    pub coordinates: Vec<String>,
    /// Axis as written (not normalised; the compile step normalises it).
    pub axis: [f64; 3],
    /// Value function of the axis (rad or m).
    pub function: FunctionDoc,
}

/// A scalar function of one (or more) arguments, as in the document.
#[derive(Debug, Clone, PartialEq)]
pub enum FunctionDoc {
    /// `Constant`: f = value.
    Constant(f64),
    /// `LinearFunction`: f = slope·x + intercept.
    Linear {
        /// Slope m.
        slope: f64,
        /// Intercept b.
        intercept: f64,
    },
    /// `SimmSpline` (also `NaturalCubicSpline`, `natCubicSpline`): knots x, values y.
    SimmSpline {
        /// Knots (strictly the document's order).
        x: Vec<f64>,
        /// Values at the knots.
        y: Vec<f64>,
    },
    /// `PiecewiseLinearFunction`: knots x, values y.
    PiecewiseLinear {
        /// Knots.
        x: Vec<f64>,
        /// Values.
        y: Vec<f64>,
    },
    /// `PolynomialFunction`: coefficients, highest order first.
    Polynomial {
        /// Coefficients, highest order first.
        coefficients: Vec<f64>,
    },
    /// `MultiplierFunction`: f = scale·inner(x).
    Multiplier {
        /// Inner function.
        function: Box<FunctionDoc>,
        /// Scale factor.
        scale: f64,
    },
}

/// A generalized coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateDoc {
    /// Coordinate name.
    pub name: String,
    /// Default value (rad or m); default 0.
    pub default_value: f64,
    /// Default speed (rad/s or m/s); default 0.
    pub default_speed_value: f64,
    /// Range [min, max] (rad or m); default [-10, 10].
    pub range: [f64; 2],
    /// Clamped to the range by setValue/assembly (not by forward dynamics); default false.
    pub clamped: bool,
    /// Locked (q̇ = 0 constraint); default false.
    pub locked: bool,
    /// Prescribed by `prescribed_function`; default false.
    pub prescribed: bool,
    /// Function of time (s) prescribing the value, if given.
    pub prescribed_function: Option<FunctionDoc>,
}

/// A force element of the ForceSet.
#[derive(Debug, Clone, PartialEq)]
pub enum ForceDoc {
    /// Thelen (2003) muscle.
    Thelen2003Muscle(MuscleDoc),
    /// Path actuator (tension = control·optimal_force along a GeometryPath).
    PathActuator(PathActuatorDoc),
    /// Coordinate actuator (generalized force = control·optimal_force).
    CoordinateActuator(CoordinateActuatorDoc),
    /// Millard (2012) equilibrium muscle.
    Millard2012EquilibriumMuscle(crate::force_docs::MillardMuscleDoc),
    /// Coordinate limit force (passive spring-damper beyond a coordinate's range).
    CoordinateLimitForce(crate::force_docs::CoordinateLimitForceDoc),
    /// Path spring (passive tension along a path).
    PathSpring(crate::force_docs::PathSpringDoc),
    /// Torque actuator (torque between two bodies).
    TorqueActuator(crate::force_docs::TorqueActuatorDoc),
    /// Point actuator (force at a point of a body).
    PointActuator(crate::force_docs::PointActuatorDoc),
}

impl ForceDoc {
    /// The force's name.
    pub fn name(&self) -> &str {
        match self {
            ForceDoc::Thelen2003Muscle(m) => &m.name,
            ForceDoc::PathActuator(p) => &p.name,
            ForceDoc::CoordinateActuator(c) => &c.name,
            ForceDoc::Millard2012EquilibriumMuscle(m) => &m.name,
            ForceDoc::CoordinateLimitForce(c) => &c.name,
            ForceDoc::PathSpring(p) => &p.name,
            ForceDoc::TorqueActuator(t) => &t.name,
            ForceDoc::PointActuator(p) => &p.name,
        }
    }

    /// Whether the force is applied (`appliesForce`, or `!isDisabled` in old files).
    pub fn applies_force(&self) -> bool {
        match self {
            ForceDoc::Thelen2003Muscle(m) => m.applies_force,
            ForceDoc::PathActuator(p) => p.applies_force,
            ForceDoc::CoordinateActuator(c) => c.applies_force,
            ForceDoc::Millard2012EquilibriumMuscle(m) => m.applies_force,
            ForceDoc::CoordinateLimitForce(c) => c.applies_force,
            ForceDoc::PathSpring(p) => p.applies_force,
            ForceDoc::TorqueActuator(t) => t.applies_force,
            ForceDoc::PointActuator(p) => p.applies_force,
        }
    }
}

/// Thelen2003Muscle parameters (Thelen 2003, J Biomech Eng 125:70, doi:10.1115/1.1531112),
/// with the 4.x defaults of `osim-format.md` §5 filled in when absent.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleDoc {
    /// Muscle name.
    pub name: String,
    /// Whether the muscle applies force; default true.
    pub applies_force: bool,
    /// Lower control bound as written (after the <30513 removal of 0); `None` = the muscle's
    /// default, `minimum_activation`.
    pub min_control: Option<f64>,
    /// Upper control bound as written (after the <30513 removal of 1); `None` = 1.
    pub max_control: Option<f64>,
    /// The muscle's path.
    pub path: GeometryPathDoc,
    /// Maximum isometric force (N); default 1000.
    pub max_isometric_force: f64,
    /// Optimal fibre length (m); default 0.1.
    pub optimal_fiber_length: f64,
    /// Tendon slack length (m); default 0.2.
    pub tendon_slack_length: f64,
    /// Pennation angle at optimal fibre length (rad); default 0.
    pub pennation_angle_at_optimal: f64,
    /// Maximum contraction velocity (optimal fibre lengths/s); default 10.
    pub max_contraction_velocity: f64,
    /// Activation time constant (s); default 0.015.
    pub activation_time_constant: f64,
    /// Deactivation time constant (s); default 0.050.
    pub deactivation_time_constant: f64,
    /// Tendon strain at maximum isometric force (`FmaxTendonStrain`); default 0.04.
    pub fmax_tendon_strain: f64,
    /// Passive fibre strain at maximum isometric force (`FmaxMuscleStrain`); default 0.6.
    pub fmax_muscle_strain: f64,
    /// Active force-length shape factor (`KshapeActive`); default 0.45.
    pub kshape_active: f64,
    /// Passive force-length exponential shape factor (`KshapePassive`); default 5.
    pub kshape_passive: f64,
    /// Force-velocity shape factor (`Af`); default 0.25.
    pub af: f64,
    /// Maximum normalised lengthening force (`Flen`); default 1.4.
    pub flen: f64,
    /// Force-velocity linear extrapolation threshold; default 0.95.
    pub fv_linear_extrap_threshold: f64,
    /// Maximum pennation angle (rad); default acos(0.1).
    pub maximum_pennation_angle: f64,
    /// Minimum activation (>= 0.01); default 0.01.
    pub minimum_activation: f64,
    /// Default activation; default 0.05.
    pub default_activation: f64,
    /// Default fibre length (m); `None` = optimal_fiber_length.
    pub default_fiber_length: Option<f64>,
    /// Optimal force (N per unit control; unused by the muscle); default 1.
    pub optimal_force: f64,
    /// Element path of the muscle in the source.
    pub element_path: String,
    /// 1-based line of the muscle element (0 for built-in documents).
    pub line: u32,
}

/// A PathActuator.
#[derive(Debug, Clone, PartialEq)]
pub struct PathActuatorDoc {
    /// Name.
    pub name: String,
    /// Whether it applies force; default true.
    pub applies_force: bool,
    /// The path along which tension acts.
    pub path: GeometryPathDoc,
    /// Tension per unit control (N); default 1.
    pub optimal_force: f64,
    /// Lower control bound; default -inf.
    pub min_control: f64,
    /// Upper control bound; default +inf.
    pub max_control: f64,
}

/// A CoordinateActuator.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateActuatorDoc {
    /// Name.
    pub name: String,
    /// Whether it applies force; default true.
    pub applies_force: bool,
    /// Name of the coordinate it drives.
    pub coordinate: String,
    /// Generalized force per unit control (N·m or N); default 1.
    pub optimal_force: f64,
    /// Lower control bound; default -inf.
    pub min_control: f64,
    /// Upper control bound; default +inf.
    pub max_control: f64,
}

/// A GeometryPath: ordered points and ordered wraps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GeometryPathDoc {
    /// Path points in order.
    pub points: Vec<PathPointDoc>,
    /// Path wraps in order (order matters).
    pub wraps: Vec<PathWrapDoc>,
}

/// A path point.
///
/// Representation: `frame` is the point's parent frame resolved to its body; `location` is in
/// that frame. For fixed and conditional points the reader composes any offset into the body,
/// so `frame` is the body frame itself and `location` is in body coordinates. Only moving
/// points on an offset frame keep a non-identity `frame` (their functions give coordinates in it).
#[derive(Debug, Clone, PartialEq)]
pub struct PathPointDoc {
    /// Point name.
    pub name: String,
    /// The frame the location is expressed in, resolved to a body.
    pub frame: FrameDoc,
    /// Location in `frame` (m). For moving points: the value used for components without a function.
    pub location: [f64; 3],
    /// Fixed, conditional or moving.
    pub kind: PathPointKindDoc,
}

/// What kind of path point.
#[derive(Debug, Clone, PartialEq)]
pub enum PathPointKindDoc {
    /// A fixed point.
    Fixed,
    /// Active iff `range[0] - 1e-5 <= q <= range[1] + 1e-5`.
    Conditional {
        /// Coordinate name.
        coordinate: String,
        /// Active range of the coordinate.
        range: [f64; 2],
    },
    /// Each location component is a function of (optionally) one coordinate.
    Moving {
        /// x component: function and coordinate name (`None` = evaluated at 0).
        x: (FunctionDoc, Option<String>),
        /// y component.
        y: (FunctionDoc, Option<String>),
        /// z component.
        z: (FunctionDoc, Option<String>),
    },
}

/// Wrapping method of a PathWrap (only ellipsoids use it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WrapMethodDoc {
    /// `hybrid` (default).
    Hybrid,
    /// `midpoint`.
    Midpoint,
    /// `axial`.
    Axial,
}

/// One wrap of a path over a wrap object.
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrapDoc {
    /// Name of the wrap object (on any body or ground).
    pub wrap_object: String,
    /// Wrapping method.
    pub method: WrapMethodDoc,
    /// 1-based point index range; a value < 1 means first / last point. Default [-1, -1].
    pub range: [i32; 2],
}

/// A wrap object fixed to a body or to ground.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObjectDoc {
    /// Name.
    pub name: String,
    /// Orientation of the wrap frame W in the body: body-fixed X-Y-Z angles (rad).
    pub xyz_body_rotation: [f64; 3],
    /// Origin of W in the body (m).
    pub translation: [f64; 3],
    /// Whether it is considered when computing paths; default true.
    pub active: bool,
    /// Quadrant constraint.
    pub quadrant: QuadrantDoc,
    /// Shape and size.
    pub shape: WrapShapeDoc,
}

/// Quadrant constraint of a wrap object: `axis` 0/1/2 for x/y/z with `sign` ±1, or no
/// constraint (`axis: None, sign: 0`, from `all` or absence).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct QuadrantDoc {
    /// Constrained axis of W (0 = x, 1 = y, 2 = z), or `None` for all.
    pub axis: Option<usize>,
    /// +1 or -1 if constrained, 0 otherwise.
    pub sign: i8,
}

/// Shape of a wrap object (dimensions in m).
#[derive(Debug, Clone, PartialEq)]
pub enum WrapShapeDoc {
    /// Cylinder along W's z axis, centred at W's origin.
    Cylinder {
        /// Radius (m); default 1.
        radius: f64,
        /// Length (m); default 1.
        length: f64,
    },
    /// Ellipsoid with semi-axes along W's axes.
    Ellipsoid {
        /// Semi-axes (m); default 0.05 each.
        dimensions: [f64; 3],
    },
    /// Sphere centred at W's origin.
    Sphere {
        /// Radius (m); default 0.05.
        radius: f64,
    },
}

/// A marker (a named point fixed in a body).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerDoc {
    /// Marker name.
    pub name: String,
    /// Body (or ground) name.
    pub body: String,
    /// Location in the body frame (m), offsets composed.
    pub location: [f64; 3],
}
