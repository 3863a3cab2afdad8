//! The musculoskeletal engine of exoloop: OpenSim models compiled into flat arrays, a small
//! integrated [`State`](state::State), a preallocated [`Workspace`](workspace::Workspace) of derived
//! quantities, and kernels that are plain functions of `(&Model, &State, &mut Workspace)`.
//!
//! Physics follows OpenSim 4.6 exactly (Seth et al. 2018, PLoS Comput Biol 14:e1006223,
//! doi:10.1371/journal.pcbi.1006223; Delp et al. 2007, IEEE TBME 54:1940,
//! doi:10.1109/TBME.2007.901024): Thelen 2003 and Millard 2012 muscles, passive force elements, SIMM/OpenSim path wrapping,
//! function-based mobilizers and Simbody's Runge-Kutta-Merson integrator.

pub mod force;
pub mod forward;
pub mod function;
pub mod ids;
pub mod integrate;
pub mod linalg;
pub mod model;
pub mod motion;
pub mod multibody;
pub mod muscle;
pub mod path;
pub mod probe;
pub mod signal;
pub mod spatial;
pub mod state;
pub mod workspace;

pub use model::Model;
pub use state::State;
pub use workspace::Workspace;
