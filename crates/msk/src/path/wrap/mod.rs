//! Wrap surfaces (cylinder, ellipsoid, sphere) as OpenSim computes them.
