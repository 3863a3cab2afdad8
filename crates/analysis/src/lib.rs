//! Analyses: Umberger 2010 metabolics, joint reaction loads, strap interaction forces.

pub mod joint_reaction;
pub mod metabolics;
