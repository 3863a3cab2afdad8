//! Muscle command generation: tracking inverse dynamics, static optimisation, activation-dynamics inversion.
//!
//! - [`static_optimization`]: minimise Σ w_i |x_i|^p subject to A x = b, l <= x <= u
//!   ([`StaticOptimizer`], [`SoProblem`], [`kkt_report`]); a structured dual solver
//!   (Clarabel is its test oracle, in `tests/common/clarabel_oracle.rs`).
//! - [`activation_inversion`]: the constant excitation that carries an activation to a target over one step
//!   under Thelen 2003 first-order activation dynamics ([`ActivationDynamics`]).

pub mod activation_inversion;
pub mod so_problem;
pub mod static_optimization;

pub use activation_inversion::{ActivationDynamics, ActivationError, ExcitationCommand, ExcitationSaturation};
pub use static_optimization::{
    DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE, KktMaxima, KktReport, SoError, SoOutcome, SoProblem, SoStatus,
    StaticOptimizer, kkt_maxima, kkt_report,
};
