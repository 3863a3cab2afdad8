//! Exosuit hardware: cables between straps, device controllers, actuator allocation.
//!
//! The device of Sambhav et al. 2022 ("An Integrated Dynamic Closed Loop Simulation Platform for
//! Elbow Flexion Augmentation Using an Upper Limb Exosuit Model", Front. Robot. AI 9:768841,
//! doi:10.3389/frobt.2022.768841), §2.1.3 and §2.3, made exact by `paper-platform.md` §3-§4:
//!
//! - [`suit`]: the physical layout. An [`ExosuitDesign`] names an arm strap body, a forearm strap
//!   body, the assisted coordinate and the cable anchors; [`Exosuit::install`] resolves the names
//!   once and adds two straight two-point path actuators (flexor and extensor cables, optimal force
//!   1 N, so control = tension in N) to an [`exo_msk::model::Model`]. The installed [`Exosuit`]
//!   computes cable lengths and moment arms directly from body kinematics.
//! - [`controller`]: the [`DeviceController`] trait (what moment the device should apply at each
//!   control step, from the measured state) with [`GravityCompensation`] (the paper's eq. 9),
//!   [`NoAssistance`], [`ScaledGravityCompensation`] and [`PdAssist`].
//! - [`allocation`]: the actuator module (eqs. 10-13): moment to cable tensions, with the status
//!   as data ([`allocate`], [`device_moment`]).
//! - [`device`]: the [`Device`] seam of the closed loop (a device writes its actuators' controls
//!   and the generalised force it applies each control step) and [`CableSuit`], the paper's suit
//!   with any controller.
//! - [`interaction`]: the cable forces on the straps, split into normal and shear components
//!   ([`strap_forces`], [`arm_strap_forces`]).
//!
//! Conventions: SI units and radians throughout. A positive moment about the assisted coordinate
//! is a flexion moment; a cable's moment arm `r = -dL/dq` is positive when the cable shortens as
//! the coordinate increases, so the flexor's is positive and the extensor's negative about
//! `r_elbow_flex`.

pub mod allocation;
pub mod controller;
pub mod device;
pub mod external;
pub mod interaction;
pub mod rng;
pub mod sensors;
pub mod suit;
pub mod transmission;

pub use allocation::{AllocationStatus, CableRole, CableTensions, allocate, device_moment};
pub use controller::{
    ControllerError, ControllerInput, DeviceCommand, DeviceController, GravityCompensation, Impedance,
    MyoelectricFraction, NoAssistance, PdAssist, ScaledGravityCompensation,
};
pub use device::{CableSuit, Device, DeviceContext, DeviceOutput, DeviceStatus};
pub use external::ExternalController;
pub use interaction::{ArmStrapForces, StrapForces, arm_strap_forces, strap_forces};
pub use suit::{Cable, CableDesign, CableGeometry, CableMomentArms, DeviceError, Exosuit, ExosuitDesign};
