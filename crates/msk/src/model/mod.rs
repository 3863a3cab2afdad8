//! The compiled, immutable model: flat arrays per element kind, indexed by typed ids.
//!
//! A [`Model`] is built once from a version-normalised [`exo_osim::ModelDocument`] by
//! [`compile`] (every name resolved to an id, joint axes normalised, muscle constants
//! precomputed) and is then shared read-only (e.g. behind an `Arc`). Names live only in the
//! element structs and the [`Names`] table, for input and output; kernels never look them up.
//!
// COMPILE: helper osim writes compile.rs and builtin.rs.
//   compile.rs: `pub fn compile(doc: &exo_osim::ModelDocument) -> Result<Model, ModelError>` filling every
//   field below (bodies: ground first as BodyId(0) named doc.ground_name, then doc.bodies in order; joints in
//   tree order (sort topologically if the document lists a child before its parent), coordinates in joint
//   order, q index = CoordinateId; wrap objects: ground's first, then each body's in body order; one
//   GeometryPath per muscle / path actuator in ForceSet order; actuators in ForceSet order; `names` filled).
//   Joint axes: normalise each axis (error if |axis| < 1e-12); apply the spec's axis sanity test; a
//   PinJoint becomes rotation1 = z axis with Linear(1,0) of its coordinate, rotations 2,3 = x, y constants,
//   translations x, y, z constants; a WeldJoint has all six constant 0 (axes x,y,z,x,y,z).
//   Muscles: Thelen2003Params from the MuscleDoc; min_control None -> minimum_activation, max_control None -> 1;
//   default_fiber_length None -> optimal_fiber_length. Validation errors name the element path.
//   `impl Model { pub fn from_document(doc) -> Result<Model, ModelError> }` calls compile.
//   builtin.rs: `pub fn arm26_document() -> exo_osim::ModelDocument` and `pub fn arm26() -> Model`.
// PATH: helper wrap writes crates/msk/src/path/ (geometry_path.rs and friends; it owns path/mod.rs from now on).
//   Model types it reads: model/types.rs (GeometryPath, PathPoint, PathPointKind, PathWrap, WrapObject, WrapShape;
//   Quadrant and WrapMethod are path::wrap's own types, used by the model). Kinematics: crate::multibody::Kinematics
//   (X_GB per BodyId; w_GB, v_GBo; `point_velocity(body, p_G)`), BodyForce and generalized_forces in multibody.
//   Exact API the engine (the lead's workspace.rs) calls — keep these signatures:
//     pub struct PathWorkspace { pub length_m: f64, pub speed_m_per_s: f64, /* final points etc., preallocated */ }
//     impl PathWorkspace { pub fn new(model: &Model, path: PathId) -> Self }
//     pub struct WrapCache { .. }  impl WrapCache { pub fn new(model: &Model) -> Self }  // bitwise-keyed memo, shared by all paths
//     pub fn update_path_geometry(model: &Model, path: PathId, q: &[f64], kin: &Kinematics, pw: &mut PathWorkspace, cache: &mut WrapCache)
//     pub fn update_path_speed(model: &Model, path: PathId, u: &[f64], kin: &Kinematics, pw: &mut PathWorkspace) -> f64
//     pub fn apply_path_tension(model: &Model, path: PathId, pw: &PathWorkspace, kin: &Kinematics, tension_n: f64,
//                               body_forces: &mut [BodyForce], mobility: &mut [f64])   // ADDS into both
//   Moment arms (the lead computes them): zero BodyForces, apply_path_tension(.., 1.0, ..), then
//   multibody::generalized_forces(model, kin, &forces, out) and add the mobility terms. Test against
//   geometry_shoulder0.csv through crate::model::compile (from helper osim) once it exists, or build arm26 via
//   exo_osim::read_model + compile in the test.
pub mod builtin;
mod compile;
mod types;
pub use builtin::{arm26, arm26_document};
pub use compile::*;
pub use types::*;
