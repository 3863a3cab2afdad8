//! Analyses: Umberger 2010 metabolics, joint reaction loads, strap interaction forces.

pub mod metabolics;
