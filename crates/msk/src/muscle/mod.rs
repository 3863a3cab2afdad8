//! Muscle models: the closed set [`MuscleModel`] of OpenSim's Thelen2003Muscle and
//! Millard2012EquilibriumMuscle, with first-order activation dynamics.
//!
//! - Thelen (2003), "Adjustment of muscle mechanics model parameters to simulate dynamic
//!   contractions in older adults", J Biomech Eng 125:70-77, doi:10.1115/1.1531112, as
//!   re-implemented in OpenSim 3/4 (spec `thelen2003-muscle.md`);
//! - Millard, Uchida, Seth & Delp (2013), "Flexing computational muscle: modeling and
//!   simulation of musculotendon dynamics", J Biomech Eng 135:021005, doi:10.1115/1.4023390
//!   (spec `millard2012-muscle.md`).
//!
//! Every kernel is a pure, allocation-free scalar function that reproduces what OpenSim 4.6
//! computes:
//! - [`MuscleModel`]: the one interface the engine, static optimisation, metabolics and the
//!   closed loop use ([`MuscleModel::evaluate`] fills a [`MuscleState`] with every derived
//!   quantity and both state derivatives; [`MuscleModel::equilibrate`] is OpenSim's initial
//!   fibre equilibrium; [`MuscleModel::params`] the common properties);
//! - [`Thelen2003`] / [`Thelen2003Params`] and [`Millard2012`] / [`Millard2012Params`]: each
//!   model's validated parameters, curves and kernels;
//! - [`SegmentedCurve`]: OpenSim's quintic-Bézier curves (SmoothSegmentedFunction).

mod activation;
mod bezier;
mod curves;
mod equilibrium;
mod millard2012;
mod millard2012_curves;
mod model;
mod pennation;
mod thelen2003;

pub use bezier::{ControlPoints, CurveError, SegmentedCurve};
pub use curves::{FvInverse, FvInverseError};
pub use equilibrium::{Equilibrium, EquilibriumError};
pub use millard2012::{CurveCache, Millard2012, Millard2012Curves, Millard2012ParamError, Millard2012Params};
pub use millard2012_curves::{
    ActiveForceLengthParams, FiberForceLengthParams, ForceVelocityParams, TendonForceLengthParams, active_force_length,
    fiber_force_length, force_velocity, force_velocity_inverse, tendon_force_length,
};
pub use model::{MuscleEvalError, MuscleModel, MuscleParams};
pub use pennation::Pennation;
pub use thelen2003::{MuscleParamError, MuscleState, Thelen2003, Thelen2003Params};

/// Machine epsilon (SimTK::Eps).
pub const EPS: f64 = f64::EPSILON;
/// SimTK::SignificantReal = Eps^0.875.
pub const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;
/// SimTK::SqrtEps = sqrt(Eps).
pub const SQRT_EPS: f64 = 1.4901161193847656e-8;
