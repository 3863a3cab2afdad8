//! Geometry paths: length, speed, moment arms and force transmission with wrapping.

pub mod wrap;
