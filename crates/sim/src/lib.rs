//! Closed-loop orchestration: the loop as a library, scenarios and studies as data.
//!
//! - [`closed_loop`]: the virtual augmented human of Sambhav et al. 2022, for any model, any
//!   tracked coordinates and any devices, steppable ([`ClosedLoop::step`]) or run whole;
//! - [`reference`]: reference trajectory sources (minimum jerk, constant, splined files, your own);
//! - [`bci`]: the EEG-driven reference source (`kind = "bci"`) and its output columns;
//! - [`probe`]: every recorded output, declared once;
//! - [`results`]: the one result type the writers and reports read;
//! - [`scenario`]: one closed-loop simulation described by typed TOML, validated in one place;
//! - [`keys`]: scenario keys by dotted path (how studies and sweeps override a scenario);
//! - [`study`]: a study file (conditions as scenario overrides, the tables and figures to make),
//!   run in parallel; the paper's is embedded.

pub mod bci;
pub mod closed_loop;
pub mod keys;
pub mod probe;
pub mod reference;
pub mod results;
pub mod scenario;
pub mod study;

pub use closed_loop::{ClosedLoop, LoopError, LoopSettings, SoStepStatus, StepRecord, Tracked};
pub use probe::{MuscleGroup, Probe, ProbeContext};
pub use results::{Column, RunResult, RunSummary};
pub use scenario::Scenario;
