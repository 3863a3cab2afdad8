//! Muscle models: Thelen 2003 (OpenSim Thelen2003Muscle) with first-order activation dynamics.
