//! Signal processing for motions: quintic interpolating splines, Butterworth and FIR low-pass
//! filters, odd-reflection padding and uniform resampling, as OpenSim 4.6's `Signal`,
//! `GCVSpline` (degree 5, zero error variance) and `Storage` use them
//! (multibody.md §6, cmc.md §2).
//!
//! Everything here is a pure function of slices; nothing depends on the engine's types.

mod banded;
mod filter;
mod spline;

pub use filter::{
    CMC_FIR_ORDER, fir_coefficients, is_uniformly_sampled, lowpass_fir, lowpass_iir_butterworth3, min_time_step,
    pad_odd_reflect, resample_min_dt, uniform_times,
};
pub use spline::QuinticSpline;

/// Why a signal operation could not be done.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// Fewer samples than the operation needs.
    #[error("expected at least {needed} samples, found {found}")]
    TooFewPoints {
        /// Minimum number of samples.
        needed: usize,
        /// Number of samples given.
        found: usize,
    },
    /// Times and values differ in length.
    #[error("expected as many values as times ({times} times), found {values} values")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of values.
        values: usize,
    },
    /// Times must be finite and strictly increasing.
    #[error("times must be finite and strictly increasing: t[{index}] = {value} after t[{prev_index}] = {prev}")]
    NotIncreasing {
        /// Index of the offending time.
        index: usize,
        /// Its value.
        value: f64,
        /// Index of the time before it.
        prev_index: usize,
        /// The time before it.
        prev: f64,
    },
    /// A time at index 0 (or a value) is not finite.
    #[error("expected finite {what}, found {value} at index {index}")]
    NotFinite {
        /// `"time"` or `"value"`.
        what: &'static str,
        /// Index of the sample.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A sample period must be positive and finite.
    #[error("expected a positive finite time step, found {0}")]
    BadTimeStep(f64),
    /// The spline system could not be factorised (a zero pivot; cannot happen for distinct knots
    /// except through overflow).
    #[error("the spline system is singular at unknown {0}")]
    Singular(usize),
}
