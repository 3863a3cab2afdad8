//! Analyses: Umberger 2010 muscle metabolics ([`metabolics`], as OpenSim's
//! `Umberger2010MuscleMetabolicsProbe`) and joint reaction loads ([`joint_reaction`], as OpenSim's
//! `JointReaction`). The device's strap interaction forces are in `exo_device::interaction`.

pub mod joint_reaction;
pub mod metabolics;
