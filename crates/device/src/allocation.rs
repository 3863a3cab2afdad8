//! The actuator module: a desired device moment to flexor and extensor cable tensions.
//!
//! Sambhav et al. 2022 (doi:10.3389/frobt.2022.768841) eqs. 10-13, with `paper-platform.md` §3:
//! for a flexion moment τ > 0 the flexor pulls, `T1 = τ / r1`, `T2 = 0`; for τ < 0 the extensor
//! pulls, `T1 = 0`, `T2 = τ / r2`.
//!
//! Sign convention: both moment arms are *signed*, `r = -dL/dq` about the assisted coordinate
//! (what [`crate::Exosuit::moment_arms`] returns). A working flexor has `r1 > 0`; a working
//! extensor has `r2 < 0` about `r_elbow_flex`. With the signed `r2`, eq. 13 as printed
//! (`T2 = τ / r2`) gives a positive tension for τ < 0; `paper-platform.md` writes the same thing
//! with the magnitude, `T2 = -τ / |r2|`. The moment the cables apply is then
//! `T1 r1 + T2 r2` ([`device_moment`]), equal to `T1 |r1| - T2 |r2|`.
//!
//! Cables can only pull: tensions are never negative. When the cable that would have to pull has
//! a moment arm below the minimum (including a moment arm of the wrong sign), it gets no tension
//! and the status says so; nothing here panics.

/// Which of the two cables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CableRole {
    /// The anterior cable (tension T1, positive moment arm): flexes.
    Flexor,
    /// The posterior cable (tension T2, negative moment arm): extends.
    Extensor,
}

/// How an allocation went (data, not an error).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AllocationStatus {
    /// The moment was assigned to the cable that pulls in its direction.
    Allocated,
    /// The requested moment is exactly 0: no tension.
    ZeroMoment,
    /// The cable that would have to pull has a moment arm (in the needed direction) below the
    /// minimum: no tension.
    ArmTooSmall {
        /// The cable that would have pulled.
        cable: CableRole,
        /// Its signed moment arm, m.
        moment_arm_m: f64,
    },
    /// The moment or the needed moment arm is NaN or infinite: no tension.
    NonFinite,
}

/// Cable tensions for one control step, N (never negative).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableTensions {
    /// Flexor tension T1, N.
    pub flexor_n: f64,
    /// Extensor tension T2, N.
    pub extensor_n: f64,
    /// How they were obtained.
    pub status: AllocationStatus,
}

impl CableTensions {
    /// Both cables slack (the unassisted condition).
    pub const SLACK: CableTensions =
        CableTensions { flexor_n: 0.0, extensor_n: 0.0, status: AllocationStatus::ZeroMoment };

    /// The tension of one cable, N.
    pub fn tension_n(&self, role: CableRole) -> f64 {
        match role {
            CableRole::Flexor => self.flexor_n,
            CableRole::Extensor => self.extensor_n,
        }
    }
}

impl Default for CableTensions {
    fn default() -> Self {
        Self::SLACK
    }
}

/// Eqs. 10-13: the tensions that make the cables apply `moment_n_m` (N m, positive = flexion)
/// about the assisted coordinate, given the *signed* moment arms `r_flexor_m` (r1, > 0 when
/// working) and `r_extensor_m` (r2, < 0 when working), m, and the minimum usable moment arm
/// `min_arm_m`, m (`paper-platform.md`: 1e-4 m).
///
/// τ > 0: `T1 = τ / r1`, `T2 = 0`, if `r1 >= min_arm_m` and `r1 > 0`;
/// τ < 0: `T1 = 0`, `T2 = τ / r2 = -τ / |r2|`, if `-r2 >= min_arm_m` and `r2 < 0`;
/// otherwise both 0 with the status saying why. The other cable's moment arm is not looked at.
pub fn allocate(moment_n_m: f64, r_flexor_m: f64, r_extensor_m: f64, min_arm_m: f64) -> CableTensions {
    let slack = |status| CableTensions { flexor_n: 0.0, extensor_n: 0.0, status };
    if !moment_n_m.is_finite() {
        return slack(AllocationStatus::NonFinite);
    }
    if moment_n_m == 0.0 {
        return slack(AllocationStatus::ZeroMoment);
    }
    // the cable that pulls in the needed direction, and its moment arm in that direction
    let (cable, signed_arm_m, arm_in_direction_m) = if moment_n_m > 0.0 {
        (CableRole::Flexor, r_flexor_m, r_flexor_m)
    } else {
        (CableRole::Extensor, r_extensor_m, -r_extensor_m)
    };
    if !arm_in_direction_m.is_finite() {
        return slack(AllocationStatus::NonFinite);
    }
    // a NaN minimum compares false: treat it as 0
    if arm_in_direction_m <= 0.0 || arm_in_direction_m < min_arm_m {
        return slack(AllocationStatus::ArmTooSmall { cable, moment_arm_m: signed_arm_m });
    }
    let tension_n = moment_n_m.abs() / arm_in_direction_m;
    match cable {
        CableRole::Flexor => {
            CableTensions { flexor_n: tension_n, extensor_n: 0.0, status: AllocationStatus::Allocated }
        }
        CableRole::Extensor => {
            CableTensions { flexor_n: 0.0, extensor_n: tension_n, status: AllocationStatus::Allocated }
        }
    }
}

/// The moment the cables actually apply about the assisted coordinate, N m (positive =
/// flexion): `T1 r1 + T2 r2` with the *signed* moment arms (so `T1 |r1| - T2 |r2|` for a working
/// pair), m. Use the moment arms at the pose the tensions act at.
pub fn device_moment(tensions: &CableTensions, r_flexor_m: f64, r_extensor_m: f64) -> f64 {
    tensions.flexor_n * r_flexor_m + tensions.extensor_n * r_extensor_m
}
