//! Signal processing for motions: quintic interpolating splines, Butterworth low-pass, padding.
