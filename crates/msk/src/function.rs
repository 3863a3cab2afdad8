//! 1-D functions of OpenSim models (Constant, LinearFunction, SimmSpline, ...).
