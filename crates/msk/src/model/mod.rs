//! The compiled, immutable model: flat arrays per element kind, indexed by typed ids.
//!
//! A [`Model`] is built once from a version-normalised [`exo_osim::ModelDocument`] by
//! [`compile`] (every name resolved to an id, joint axes normalised, muscle constants
//! precomputed) and is then shared read-only (e.g. behind an `Arc`). Names live only in the
//! element structs and the [`Names`] table, for input and output; kernels never look them up.
//!
pub mod builtin;
mod compile;
mod types;
pub use builtin::{arm26, arm26_document};
pub use compile::*;
pub use types::*;
