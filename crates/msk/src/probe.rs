//! Probes a model carries, compiled: the Umberger2010MuscleMetabolicsProbe's settings and
//! per-muscle parameters (Umberger 2010, J R Soc Interface 7:1329, doi:10.1098/rsif.2010.0084;
//! spec `metabolics-umberger.md`). The rates themselves are computed by `exo-analysis`; this is
//! data only, with muscle names resolved to ids.

use crate::ids::MuscleId;

/// One muscle's parameters in an Umberger probe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UmbergerProbeMuscle {
    /// The muscle.
    pub muscle: MuscleId,
    /// Specific tension σ (Pa).
    pub specific_tension_pa: f64,
    /// Density ρ (kg/m³).
    pub density_kg_per_m3: f64,
    /// Fraction of slow-twitch fibres r0 in [0, 1].
    pub ratio_slow_twitch_fibers: f64,
    /// The provided muscle mass (kg) if `use_provided_muscle_mass` is true.
    pub provided_muscle_mass_kg: Option<f64>,
}

/// An Umberger2010MuscleMetabolicsProbe: property names as OpenSim's.
#[derive(Clone, Debug, PartialEq)]
pub struct UmbergerProbe {
    /// Probe name.
    pub name: String,
    /// `enabled`.
    pub enabled: bool,
    /// `probe_operation` (`value`, `integrate`, ...).
    pub probe_operation: String,
    /// `gain`.
    pub gain: f64,
    /// `activation_maintenance_rate_on`.
    pub activation_maintenance_rate_on: bool,
    /// `shortening_rate_on`.
    pub shortening_rate_on: bool,
    /// `basal_rate_on`.
    pub basal_rate_on: bool,
    /// `mechanical_work_rate_on`.
    pub mechanical_work_rate_on: bool,
    /// `enforce_minimum_heat_rate_per_muscle`.
    pub enforce_minimum_heat_rate_per_muscle: bool,
    /// `aerobic_factor`.
    pub aerobic_factor: f64,
    /// `basal_coefficient` (W/kg).
    pub basal_coefficient: f64,
    /// `basal_exponent`.
    pub basal_exponent: f64,
    /// `muscle_effort_scaling_factor`.
    pub muscle_effort_scaling_factor: f64,
    /// `use_Bhargava_recruitment_model`.
    pub use_bhargava_recruitment_model: bool,
    /// `include_negative_mechanical_work`.
    pub include_negative_mechanical_work: bool,
    /// `forbid_negative_total_power`.
    pub forbid_negative_total_power: bool,
    /// `report_total_metabolics_only`.
    pub report_total_metabolics_only: bool,
    /// The muscles it sums over (only listed muscles count), in set order.
    pub muscles: Vec<UmbergerProbeMuscle>,
}
