//! Muscle models: Thelen 2003 (OpenSim Thelen2003Muscle) with first-order activation dynamics.
//!
//! Thelen (2003), "Adjustment of muscle mechanics model parameters to simulate dynamic
//! contractions in older adults", J Biomech Eng 125:70-77, doi:10.1115/1.1531112, as
//! re-implemented in OpenSim 3/4 by Millard et al. (2013), J Biomech Eng 135:021005,
//! doi:10.1115/1.4023390. Every kernel here is a pure, allocation-free scalar function that
//! reproduces what OpenSim 4.6 computes (see `spec/thelen2003-muscle.md`).
//!
//! - [`Thelen2003Params`]: the XML properties with OpenSim 4.x defaults;
//! - [`Thelen2003`]: validated parameters plus precomputed constants; curves, pennation model,
//!   force-velocity function and its Newton inverse, activation dynamics;
//! - [`Thelen2003::evaluate`] fills a [`MuscleState`] with every derived quantity and both state
//!   derivatives;
//! - [`Thelen2003::equilibrate`]: OpenSim's initial fibre equilibrium.

mod activation;
mod curves;
mod equilibrium;
mod pennation;
mod thelen2003;

pub use curves::{FvInverse, FvInverseError};
pub use equilibrium::{Equilibrium, EquilibriumError};
pub use pennation::Pennation;
pub use thelen2003::{MuscleParamError, MuscleState, Thelen2003, Thelen2003Params};

/// Machine epsilon (SimTK::Eps).
pub const EPS: f64 = f64::EPSILON;
/// SimTK::SignificantReal = Eps^0.875.
pub const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;
/// SimTK::SqrtEps = sqrt(Eps).
pub const SQRT_EPS: f64 = 1.4901161193847656e-8;
