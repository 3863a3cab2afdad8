//! Brain-computer interface: real EEG in, movement intention out (spec `bci.md`).
//!
//! Stages, each a plain function or a small type, composable in any order the user needs:
//! - reading: [`read_recording`] (GDF 1.x/2.x in [`gdf`], EDF/EDF+/BDF in [`edf`]) to a
//!   [`Recording`] of physical samples and its event table;
//! - [`filter`]: Butterworth band-pass design and causal / zero-phase filtering in second-order
//!   sections (the numbers of scipy.signal);
//! - [`epochs`]: channel selection, trials around event codes, epochs;
//! - [`erd`]: the ERD/ERS time course (Pfurtscheller & Lopes da Silva 1999);
//! - [`csp`] and [`lda`]: common spatial patterns and linear discriminant analysis (with
//!   Ledoit-Wolf shrinkage), as MNE-Python's `CSP` and scikit-learn's
//!   `LinearDiscriminantAnalysis(solver='lsqr')`;
//! - [`evaluate`]: deterministic k-fold cross-validation, accuracy, Cohen's kappa, confusion,
//!   the chance-level bound;
//! - [`online`]: the causal detector fed sample by sample; [`intention`]: detections turned into a
//!   reference motion (minimum jerk to each class's target after a latency) that sees only EEG up
//!   to the time it is asked about.
//!
//! What this crate does not do: simulate the arm (the loop in `exo-sim` wraps
//! [`intention::IntentionReference`] as its reference source), or convert units (values are the
//! file's physical values).

pub mod config;
pub mod csp;
pub mod edf;
pub mod epochs;
pub mod erd;
pub mod error;
pub mod evaluate;
pub mod filter;
pub mod gdf;
pub mod intention;
pub mod lda;
pub mod online;
pub mod recording;

pub use error::{BciError, BciResult};
pub use recording::{ChannelInfo, Event, Recording, parse_recording, read_recording};
