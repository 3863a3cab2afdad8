//! `ModelDocument -> Model`: resolve every name to a typed id once, normalise joint axes,
//! precompute muscle constants and validate what OpenSim validates at load time.
//!
//! Order conventions (see the module docs of [`crate::model`]): ground is `BodyId(0)`, then the
//! document's bodies in order; joints in tree order (a joint's parent body is ground or the child
//! of an earlier joint); coordinates in joint order (their index is the slot in `q` and `u`); wrap
//! objects of ground first, then of each body in body order; one path per muscle / path actuator
//! and actuators in ForceSet order.

use std::collections::HashMap;

use exo_osim::{
    CoordinateDoc, ForceDoc, FrameDoc, FunctionDoc, GeometryPathDoc, JointDoc, JointKindDoc, ModelDocument,
    PathPointKindDoc, QuadrantDoc, WrapMethodDoc, WrapShapeDoc,
};
use nalgebra::{Matrix3, Vector3};

use super::types::*;
use crate::function::{CubicSpline, Function};
use crate::ids::*;
use crate::muscle::{Thelen2003, Thelen2003Params};
use crate::path::wrap::{Quadrant, WrapMethod};
use crate::spatial::Transform;

/// Why a document could not be compiled into a [`Model`]. Every variant names the source and
/// the element (document element path where known, else a component path like `/bodyset/x`).
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read or parsed.
    #[error(transparent)]
    Load(#[from] exo_osim::OsimError),
    /// A value violates a rule of the model (axis sanity, range, muscle parameter bounds, ...).
    #[error("{source_name}: {element}: expected {expected}, found {found}")]
    Invalid {
        /// Document source (file path or `builtin:arm26`).
        source_name: String,
        /// Element path.
        element: String,
        /// The rule.
        expected: String,
        /// What was found.
        found: String,
    },
    /// A name does not resolve.
    #[error("{source_name}: {element}: unknown {kind} '{name}'")]
    UnknownName {
        /// Document source.
        source_name: String,
        /// Element path of the reference.
        element: String,
        /// `"body"`, `"coordinate"`, `"wrap object"`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// The document is valid but uses something the engine cannot represent.
    #[error("{source_name}: {element}: unsupported: {what}")]
    Unsupported {
        /// Document source.
        source_name: String,
        /// Element path.
        element: String,
        /// What.
        what: String,
    },
}

/// Axis sanity threshold of osim-format.md §3: two rotation (or translation) axes with
/// |a_i × a_j| below this are parallel and the load fails.
const AXIS_PARALLEL_TOL: f64 = 1e-5;
/// SimTK SqrtEps: tolerance of the default-within-range check of clamped coordinates.
const SQRT_EPS: f64 = 1.490_116_119_384_765_6e-8;

struct Compiler<'d> {
    doc: &'d ModelDocument,
}

impl Compiler<'_> {
    fn invalid(&self, element: &str, expected: impl Into<String>, found: impl Into<String>) -> ModelError {
        ModelError::Invalid {
            source_name: self.doc.source.clone(),
            element: element.to_string(),
            expected: expected.into(),
            found: found.into(),
        }
    }
    fn unknown(&self, element: &str, kind: &'static str, name: &str) -> ModelError {
        ModelError::UnknownName {
            source_name: self.doc.source.clone(),
            element: element.to_string(),
            kind,
            name: name.to_string(),
        }
    }
    fn unsupported(&self, element: &str, what: impl Into<String>) -> ModelError {
        ModelError::Unsupported {
            source_name: self.doc.source.clone(),
            element: element.to_string(),
            what: what.into(),
        }
    }

    fn function(&self, f: &FunctionDoc, element: &str) -> Result<Function, ModelError> {
        Ok(match f {
            FunctionDoc::Constant(v) => Function::Constant(*v),
            FunctionDoc::Linear { slope, intercept } => Function::Linear { slope: *slope, intercept: *intercept },
            FunctionDoc::SimmSpline { x, y } => Function::SimmSpline(
                CubicSpline::simm(x, y).map_err(|e| self.invalid(element, "a valid SimmSpline", e.to_string()))?,
            ),
            FunctionDoc::PiecewiseLinear { x, y } => Function::PiecewiseLinear(
                CubicSpline::piecewise_linear(x, y)
                    .map_err(|e| self.invalid(element, "a valid PiecewiseLinearFunction", e.to_string()))?,
            ),
            FunctionDoc::Polynomial { coefficients } => Function::Polynomial(coefficients.clone()),
            FunctionDoc::Multiplier { function, scale } => {
                Function::Multiplier(Box::new(self.function(function, element)?), *scale)
            }
        })
    }
}

fn unit_axis(a: [f64; 3]) -> Option<Vector3<f64>> {
    let v = Vector3::from(a);
    let n = v.norm();
    if n.is_finite() && n >= 1e-12 { Some(v / n) } else { None }
}

fn frame_transform(f: &FrameDoc) -> Transform {
    Transform::from_xyz_angles(f.orientation, f.translation)
}

/// Compile a document into an immutable [`Model`].
pub fn compile(doc: &ModelDocument) -> Result<Model, ModelError> {
    let c = Compiler { doc };

    // bodies: ground first
    let mut bodies = vec![Body {
        name: doc.ground_name.clone(),
        mass_kg: 0.0,
        com_in_body_m: Vector3::zeros(),
        inertia_about_com_kg_m2: Matrix3::zeros(),
        parent_joint: None,
    }];
    for b in &doc.bodies {
        let i = b.inertia;
        bodies.push(Body {
            name: b.name.clone(),
            mass_kg: b.mass,
            com_in_body_m: Vector3::from(b.mass_center),
            inertia_about_com_kg_m2: Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]),
            parent_joint: None,
        });
    }
    let mut body_ids: HashMap<String, BodyId> = HashMap::new();
    for (k, b) in bodies.iter().enumerate() {
        if body_ids.insert(b.name.clone(), BodyId::from_index(k)).is_some() {
            return Err(c.invalid(
                &format!("/bodyset/{}", b.name),
                "a unique body name",
                format!("'{}' twice", b.name),
            ));
        }
    }
    let body_id =
        |name: &str, element: &str| body_ids.get(name).copied().ok_or_else(|| c.unknown(element, "body", name));

    // joints in tree order: repeatedly take joints whose parent body is already placed
    let mut placed = vec![false; bodies.len()];
    placed[0] = true;
    let mut order: Vec<&JointDoc> = Vec::with_capacity(doc.joints.len());
    let mut remaining: Vec<&JointDoc> = doc.joints.iter().collect();
    let mut child_of: Vec<Option<&str>> = vec![None; bodies.len()];
    for j in &doc.joints {
        let cb = body_id(&j.child.body, &j.path)?;
        body_id(&j.parent.body, &j.path)?;
        if cb == BodyId::GROUND {
            return Err(c.unsupported(&j.path, format!("joint '{}' has ground as its child", j.name)));
        }
        if let Some(other) = child_of[cb.index()] {
            return Err(c.unsupported(
                &j.path,
                format!(
                    "body '{}' is the child of two joints ('{other}' and '{}'): closed loops",
                    j.child.body, j.name
                ),
            ));
        }
        child_of[cb.index()] = Some(&j.name);
    }
    while !remaining.is_empty() {
        let before = remaining.len();
        let mut k = 0;
        while k < remaining.len() {
            let j = remaining[k];
            let p = body_id(&j.parent.body, &j.path)?;
            if placed[p.index()] {
                placed[body_id(&j.child.body, &j.path)?.index()] = true;
                order.push(j);
                remaining.remove(k);
            } else {
                k += 1;
            }
        }
        if remaining.len() == before {
            let j = remaining[0];
            return Err(c.invalid(
                &j.path,
                "a joint tree rooted at ground",
                format!("joint '{}' is not connected to ground", j.name),
            ));
        }
    }
    if let Some(k) = placed.iter().position(|p| !p) {
        let name = &bodies[k].name;
        return Err(c.invalid(
            &format!("/bodyset/{name}"),
            "every body to be the child of a joint",
            format!("body '{name}' has none"),
        ));
    }

    // coordinates in joint order
    let mut coordinates: Vec<Coordinate> = Vec::new();
    let mut coord_ids: HashMap<&str, CoordinateId> = HashMap::new();
    for (jk, j) in order.iter().enumerate() {
        for cd in &j.coordinates {
            let element = format!("{}/coordinates/Coordinate[@name='{}']", j.path, cd.name);
            check_coordinate(&c, cd, &element)?;
            let id = CoordinateId::from_index(coordinates.len());
            if coord_ids.insert(cd.name.as_str(), id).is_some() {
                return Err(c.invalid(&element, "a unique coordinate name", format!("'{}' twice", cd.name)));
            }
            coordinates.push(Coordinate {
                name: cd.name.clone(),
                joint: JointId::from_index(jk),
                default_value: cd.default_value,
                default_speed: cd.default_speed_value,
                range: cd.range,
                clamped: cd.clamped,
                locked: cd.locked,
                motion_type: MotionType::Coupled,
            });
        }
    }
    let coord_id =
        |name: &str, element: &str| coord_ids.get(name).copied().ok_or_else(|| c.unknown(element, "coordinate", name));

    // joints: frames, normalised axes, motion types
    let mut joints = Vec::with_capacity(order.len());
    for (jk, j) in order.iter().enumerate() {
        let parent_body = body_id(&j.parent.body, &j.path)?;
        let child_body = body_id(&j.child.body, &j.path)?;
        bodies[child_body.index()].parent_joint = Some(JointId::from_index(jk));
        let (axes, joint_type) = joint_axes(&c, j, &coord_id)?;
        // motion type: rotational/translational if some axis uses the coordinate through ±x
        for cd in &j.coordinates {
            let id = coord_id(&cd.name, &j.path)?;
            let mut mt = MotionType::Coupled;
            for (k, a) in axes.iter().enumerate() {
                if a.coordinate == Some(id) && a.function.is_unit_linear() {
                    mt = if k < 3 { MotionType::Rotational } else { MotionType::Translational };
                    break;
                }
            }
            coordinates[id.index()].motion_type = mt;
        }
        let coords = j.coordinates.iter().map(|cd| coord_id(&cd.name, &j.path)).collect::<Result<Vec<_>, _>>()?;
        joints.push(Joint {
            name: j.name.clone(),
            joint_type,
            parent_body,
            child_body,
            X_PF: frame_transform(&j.parent),
            X_BM: frame_transform(&j.child),
            axes,
            coordinates: coords,
        });
    }

    // wrap objects: ground's, then each body's
    let mut wrap_objects = Vec::new();
    let owners = std::iter::once((doc.ground_name.as_str(), &doc.ground_wrap_objects))
        .chain(doc.bodies.iter().map(|b| (b.name.as_str(), &b.wrap_objects)));
    for (owner, list) in owners {
        let body = body_id(owner, &format!("/bodyset/{owner}"))?;
        for w in list {
            let element = format!("/bodyset/{owner}/wrapobjectset/{}", w.name);
            let positive = |x: f64, what: &str| -> Result<f64, ModelError> {
                if x.is_finite() && x > 0.0 {
                    Ok(x)
                } else {
                    Err(c.invalid(&element, format!("{what} > 0 (m)"), x.to_string()))
                }
            };
            let shape = match &w.shape {
                WrapShapeDoc::Cylinder { radius, length } => WrapShape::Cylinder {
                    radius_m: positive(*radius, "radius")?,
                    length_m: positive(*length, "length")?,
                },
                WrapShapeDoc::Ellipsoid { dimensions } => {
                    for d in dimensions {
                        positive(*d, "dimensions")?;
                    }
                    WrapShape::Ellipsoid { dimensions_m: Vector3::from(*dimensions) }
                }
                WrapShapeDoc::Sphere { radius } => WrapShape::Sphere { radius_m: positive(*radius, "radius")? },
            };
            if wrap_objects.iter().any(|x: &WrapObject| x.name == w.name) {
                return Err(c.invalid(&element, "a unique wrap object name", format!("'{}' twice", w.name)));
            }
            wrap_objects.push(WrapObject {
                name: w.name.clone(),
                body,
                X_BW: Transform::from_xyz_angles(w.xyz_body_rotation, w.translation),
                active: w.active,
                quadrant: quadrant(w.quadrant),
                shape,
            });
        }
    }

    // forces in ForceSet order
    let mut paths = Vec::new();
    let mut muscles = Vec::new();
    let mut path_actuators = Vec::new();
    let mut coordinate_actuators = Vec::new();
    let mut actuators = Vec::new();
    let mut names = Names {
        bodies: bodies.iter().map(|b| b.name.clone()).collect(),
        coordinates: coordinates.iter().map(|q| q.name.clone()).collect(),
        joints: joints.iter().map(|j: &Joint| j.name.clone()).collect(),
        ..Names::default()
    };
    for f in &doc.forces {
        let actuator = ActuatorId::from_index(actuators.len());
        match f {
            ForceDoc::Thelen2003Muscle(m) => {
                let element =
                    if m.element_path.is_empty() { format!("/forceset/{}", m.name) } else { m.element_path.clone() };
                let id = MuscleId::from_index(muscles.len());
                let path_id = PathId::from_index(paths.len());
                paths.push(geometry_path(
                    &c,
                    &m.name,
                    PathOwner::Muscle(id),
                    &m.path,
                    &element,
                    &body_id,
                    &coord_id,
                    &wrap_objects,
                )?);
                let params = Thelen2003Params {
                    max_isometric_force_n: m.max_isometric_force,
                    optimal_fiber_length_m: m.optimal_fiber_length,
                    tendon_slack_length_m: m.tendon_slack_length,
                    pennation_angle_at_optimal_rad: m.pennation_angle_at_optimal,
                    max_contraction_velocity: m.max_contraction_velocity,
                    activation_time_constant_s: m.activation_time_constant,
                    deactivation_time_constant_s: m.deactivation_time_constant,
                    fmax_tendon_strain: m.fmax_tendon_strain,
                    fmax_muscle_strain: m.fmax_muscle_strain,
                    kshape_active: m.kshape_active,
                    kshape_passive: m.kshape_passive,
                    af: m.af,
                    flen: m.flen,
                    fv_linear_extrap_threshold: m.fv_linear_extrap_threshold,
                    maximum_pennation_angle_rad: m.maximum_pennation_angle,
                    minimum_activation: m.minimum_activation,
                };
                let model = Thelen2003::new(params)
                    .map_err(|e| c.invalid(&element, "valid Thelen2003Muscle parameters", e.to_string()))?;
                if let Some(mc) = m.min_control {
                    model
                        .check_min_control(mc)
                        .map_err(|e| c.invalid(&element, "min_control >= minimum_activation", e.to_string()))?;
                }
                let default_fiber_length_m = m.default_fiber_length.unwrap_or(m.optimal_fiber_length);
                muscles.push(Muscle {
                    name: m.name.clone(),
                    path: path_id,
                    model,
                    default_activation: m.default_activation,
                    default_fiber_length_m,
                    min_control: m.min_control.unwrap_or(m.minimum_activation),
                    max_control: m.max_control.unwrap_or(1.0),
                    applies_force: m.applies_force,
                    actuator,
                });
                names.muscles.push(m.name.clone());
                actuators.push(Actuator::Muscle(id));
            }
            ForceDoc::PathActuator(p) => {
                let element = format!("/forceset/{}", p.name);
                let index = path_actuators.len();
                let path_id = PathId::from_index(paths.len());
                paths.push(geometry_path(
                    &c,
                    &p.name,
                    PathOwner::PathActuator(index),
                    &p.path,
                    &element,
                    &body_id,
                    &coord_id,
                    &wrap_objects,
                )?);
                path_actuators.push(PathActuator {
                    name: p.name.clone(),
                    path: path_id,
                    optimal_force_n: p.optimal_force,
                    min_control: p.min_control,
                    max_control: p.max_control,
                    applies_force: p.applies_force,
                    actuator,
                });
                actuators.push(Actuator::PathActuator(index));
            }
            ForceDoc::CoordinateActuator(a) => {
                let element = format!("/forceset/{}", a.name);
                let index = coordinate_actuators.len();
                coordinate_actuators.push(CoordinateActuator {
                    name: a.name.clone(),
                    coordinate: coord_id(&a.coordinate, &element)?,
                    optimal_force: a.optimal_force,
                    min_control: a.min_control,
                    max_control: a.max_control,
                    applies_force: a.applies_force,
                    actuator,
                });
                actuators.push(Actuator::CoordinateActuator(index));
            }
        }
        if names.actuators.contains(&f.name().to_string()) {
            return Err(c.invalid(
                &format!("/forceset/{}", f.name()),
                "a unique actuator name",
                format!("'{}' twice", f.name()),
            ));
        }
        names.actuators.push(f.name().to_string());
    }

    Ok(Model {
        name: doc.name.clone(),
        source: doc.source.clone(),
        gravity: Vector3::from(doc.gravity),
        bodies,
        joints,
        coordinates,
        wrap_objects,
        paths,
        muscles,
        path_actuators,
        coordinate_actuators,
        actuators,
        point_masses: Vec::new(),
        names,
    })
}

fn check_coordinate(c: &Compiler, cd: &CoordinateDoc, element: &str) -> Result<(), ModelError> {
    if cd.prescribed {
        return Err(c.unsupported(element, format!("prescribed coordinate '{}'", cd.name)));
    }
    if cd.range[0] > cd.range[1] || cd.range.iter().any(|r| r.is_nan()) {
        return Err(c.invalid(element, "range min <= max", format!("{:?}", cd.range)));
    }
    if cd.clamped && (cd.default_value < cd.range[0] - SQRT_EPS || cd.default_value > cd.range[1] + SQRT_EPS) {
        return Err(c.invalid(
            element,
            format!("default_value within range [{}, {}] (coordinate is clamped)", cd.range[0], cd.range[1]),
            cd.default_value.to_string(),
        ));
    }
    Ok(())
}

fn quadrant(q: QuadrantDoc) -> Quadrant {
    match q.axis {
        Some(a) if q.sign != 0 => Quadrant::constrained(a, q.sign > 0),
        _ => Quadrant::ALL,
    }
}

type CoordLookup<'a> = dyn Fn(&str, &str) -> Result<CoordinateId, ModelError> + 'a;
type BodyLookup<'a> = dyn Fn(&str, &str) -> Result<BodyId, ModelError> + 'a;

const X: [f64; 3] = [1.0, 0.0, 0.0];
const Y: [f64; 3] = [0.0, 1.0, 0.0];
const Z: [f64; 3] = [0.0, 0.0, 1.0];

/// The six normalised axes of a joint (Pin and Weld written as function-based axes).
fn joint_axes(
    c: &Compiler,
    j: &JointDoc,
    coord_id: &CoordLookup,
) -> Result<([TransformAxis; 6], JointType), ModelError> {
    let constant = |axis: [f64; 3]| TransformAxis {
        axis: Vector3::from(axis),
        function: Function::Constant(0.0),
        coordinate: None,
    };
    let axes_and_type = match &j.kind {
        JointKindDoc::Weld => {
            ([constant(X), constant(Y), constant(Z), constant(X), constant(Y), constant(Z)], JointType::Weld)
        }
        JointKindDoc::Pin => {
            let cd =
                j.coordinates.first().ok_or_else(|| c.invalid(&j.path, "one coordinate for a PinJoint", "none"))?;
            let q = coord_id(&cd.name, &j.path)?;
            let r1 = TransformAxis {
                axis: Vector3::from(Z),
                function: Function::Linear { slope: 1.0, intercept: 0.0 },
                coordinate: Some(q),
            };
            ([r1, constant(X), constant(Y), constant(X), constant(Y), constant(Z)], JointType::Pin)
        }
        JointKindDoc::Custom { axes } => {
            let mut out: Vec<TransformAxis> = Vec::with_capacity(6);
            for a in axes.iter() {
                let element = format!("{}/SpatialTransform/TransformAxis[@name='{}']", j.path, a.name);
                let axis = unit_axis(a.axis)
                    .ok_or_else(|| c.invalid(&element, "an axis of nonzero length", format!("{:?}", a.axis)))?;
                let coordinate = match a.coordinates.as_slice() {
                    [] => None,
                    [one] => Some(coord_id(one, &element)?),
                    more => {
                        return Err(c.unsupported(&element, format!("a transform axis of {} coordinates", more.len())));
                    }
                };
                out.push(TransformAxis { axis, function: c.function(&a.function, &element)?, coordinate });
            }
            let arr: [TransformAxis; 6] = match out.try_into() {
                Ok(a) => a,
                Err(_) => return Err(c.invalid(&j.path, "six transform axes", "a different number")),
            };
            (arr, JointType::Custom)
        }
    };
    // axis sanity: rotations pairwise independent, translations pairwise independent
    let (axes, _) = &axes_and_type;
    for group in [0usize, 3] {
        for i in group..group + 3 {
            for k in i + 1..group + 3 {
                let cross = axes[i].axis.cross(&axes[k].axis).norm();
                if cross < AXIS_PARALLEL_TOL {
                    return Err(c.invalid(
                        &format!("{}/SpatialTransform", j.path),
                        format!(
                            "independent {} axes (|a_i x a_j| >= 1e-5)",
                            if group == 0 { "rotation" } else { "translation" }
                        ),
                        format!("axes {} and {} with |a_i x a_j| = {cross:e}", i + 1, k + 1),
                    ));
                }
            }
        }
    }
    Ok(axes_and_type)
}

#[allow(clippy::too_many_arguments)]
fn geometry_path(
    c: &Compiler,
    name: &str,
    owner: PathOwner,
    p: &GeometryPathDoc,
    element: &str,
    body_id: &BodyLookup,
    coord_id: &CoordLookup,
    wraps: &[WrapObject],
) -> Result<GeometryPath, ModelError> {
    let mut points = Vec::with_capacity(p.points.len());
    for pt in &p.points {
        let pel = format!("{element}/path/{}", pt.name);
        let body = body_id(&pt.frame.body, &pel)?;
        let kind = match &pt.kind {
            PathPointKindDoc::Fixed => PathPointKind::Fixed,
            PathPointKindDoc::Conditional { coordinate, range } => {
                PathPointKind::Conditional { coordinate: coord_id(coordinate, &pel)?, range: *range }
            }
            PathPointKindDoc::Moving { x, y, z } => {
                if !pt.frame.is_identity() {
                    return Err(c.unsupported(&pel, "a MovingPathPoint on an offset frame"));
                }
                let coord = |o: &Option<String>| o.as_deref().map(|n| coord_id(n, &pel)).transpose();
                PathPointKind::Moving {
                    functions: Box::new([c.function(&x.0, &pel)?, c.function(&y.0, &pel)?, c.function(&z.0, &pel)?]),
                    coordinates: [coord(&x.1)?, coord(&y.1)?, coord(&z.1)?],
                }
            }
        };
        // fixed/conditional locations are in the body (the reader composes offsets)
        let location = if pt.frame.is_identity() {
            Vector3::from(pt.location)
        } else {
            frame_transform(&pt.frame).apply(&Vector3::from(pt.location))
        };
        points.push(PathPoint { name: pt.name.clone(), body, location_in_body_m: location, kind });
    }
    let mut path_wraps = Vec::with_capacity(p.wraps.len());
    for w in &p.wraps {
        let k = wraps
            .iter()
            .position(|o| o.name == w.wrap_object)
            .ok_or_else(|| c.unknown(element, "wrap object", &w.wrap_object))?;
        path_wraps.push(PathWrap {
            wrap: WrapId::from_index(k),
            method: match w.method {
                WrapMethodDoc::Hybrid => WrapMethod::Hybrid,
                WrapMethodDoc::Midpoint => WrapMethod::Midpoint,
                WrapMethodDoc::Axial => WrapMethod::Axial,
            },
            range: w.range,
        });
    }
    Ok(GeometryPath { name: name.to_string(), owner, points, wraps: path_wraps })
}

impl Model {
    /// Compile a version-normalised document (see [`compile`]).
    pub fn from_document(doc: &ModelDocument) -> Result<Model, ModelError> {
        compile(doc)
    }

    /// Read an `.osim` file and compile it.
    pub fn from_file(path: &std::path::Path, opts: &exo_osim::ReadOptions) -> Result<Model, ModelError> {
        compile(&exo_osim::read_model(path, opts)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// arm26 read from ../shared (the builtin copy lives in builtin.rs and has its own tests).
    fn arm26_doc() -> Option<ModelDocument> {
        let shared = exo_osim::shared_or_skip(module_path!())?;
        let path = shared.join("models").join("arm26.osim");
        Some(exo_osim::read_model(&path, &exo_osim::ReadOptions { strict: true }).expect("arm26.osim reads"))
    }

    #[test]
    fn arm26_compiles_in_tree_order_with_unit_axes() {
        let Some(d) = arm26_doc() else { return };
        let m = compile(&d).unwrap();
        assert_eq!(m.names.bodies, ["ground", "r_humerus", "r_ulna_radius_hand"]);
        assert_eq!(m.names.coordinates, ["r_shoulder_elev", "r_elbow_flex"]);
        assert_eq!(m.names.actuators, ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]);
        assert_eq!(m.joints[1].parent_body, BodyId(1));
        assert_eq!(m.bodies[2].parent_joint, Some(JointId(1)));
        for j in &m.joints {
            for a in &j.axes {
                assert!((a.axis.norm() - 1.0).abs() < 1e-15);
            }
        }
        assert_eq!(m.coordinates[0].motion_type, MotionType::Rotational);
        let a1: Vector3<f64> = Vector3::new(-0.05889802, 0.0023, 0.99826136);
        assert!((m.joints[0].axes[0].axis - a1 / a1.norm()).norm() < 1e-16);
        assert_eq!(
            m.wrap_objects.iter().map(|w| w.name.as_str()).collect::<Vec<_>>(),
            ["TRIlongglen", "TRIlonghh", "BIClonghh", "TRI"]
        );
        assert_eq!(m.wrap_objects[0].body, BodyId::GROUND);
        assert_eq!(m.paths[0].wraps.iter().map(|w| w.wrap.index()).collect::<Vec<_>>(), [3, 1, 0]);
        let mu = &m.muscles[0];
        assert_eq!((mu.min_control, mu.max_control, mu.default_fiber_length_m), (0.01, 1.0, 0.134));
        assert_eq!(m.n_states(), 16);
        assert_eq!(m.bodies[1].inertia_about_com_kg_m2[(1, 1)], 0.004551);
    }

    #[test]
    fn document_order_child_before_parent_is_sorted() {
        let Some(mut d) = arm26_doc() else { return };
        d.joints.reverse();
        let m = compile(&d).unwrap();
        assert_eq!(m.names.joints, ["r_shoulder", "r_elbow"]);
        assert_eq!(m.names.coordinates, ["r_shoulder_elev", "r_elbow_flex"]);
    }

    #[test]
    fn validation_errors_name_the_element() {
        let Some(base) = arm26_doc() else { return };
        // parallel rotation axes
        let mut d = base.clone();
        if let JointKindDoc::Custom { axes } = &mut d.joints[0].kind {
            axes[1].axis = [-0.05889802, 0.0023, 0.99826136];
        }
        let e = compile(&d).unwrap_err();
        assert!(matches!(e, ModelError::Invalid { .. }));
        assert!(e.to_string().contains("r_shoulder") && e.to_string().contains("independent rotation axes"), "{e}");
        // clamped default outside range
        let mut d = base.clone();
        d.joints[1].coordinates[0].clamped = true;
        d.joints[1].coordinates[0].default_value = -0.5;
        let e = compile(&d).unwrap_err();
        assert!(e.to_string().contains("r_elbow_flex") && e.to_string().contains("default_value within range"), "{e}");
        // zero axis
        let mut d = base.clone();
        if let JointKindDoc::Custom { axes } = &mut d.joints[1].kind {
            axes[2].axis = [0.0; 3];
        }
        assert!(compile(&d).unwrap_err().to_string().contains("rotation3"));
        // unconnected body
        let mut d = base.clone();
        d.joints.pop();
        let e = compile(&d).unwrap_err();
        assert!(e.to_string().contains("r_ulna_radius_hand"), "{e}");
        // muscle parameter rule
        let mut d = base.clone();
        if let ForceDoc::Thelen2003Muscle(m) = &mut d.forces[2] {
            m.min_control = Some(0.0);
        }
        let e = compile(&d).unwrap_err();
        assert!(e.to_string().contains("TRImed") && e.to_string().contains("min_control"), "{e}");
    }
}
