//! Closed-loop orchestration, scenarios and the paper's study.
//!
//! - [`closed_loop`]: the virtual augmented human of Sambhav et al. 2022 as composable stages;
//! - [`reference`]: reference trajectory sources (minimum jerk, splined files, your own);
//! - [`study`]: the paper's 12 simulations, run in parallel;
//! - [`scenario`]: one closed-loop simulation described by a TOML file;
//! - [`results`]: plain result types the reports are written from.

pub mod closed_loop;
pub mod reference;
pub mod results;
pub mod scenario;
pub mod study;
