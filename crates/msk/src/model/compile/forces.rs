//! Compile steps of the Millard2012EquilibriumMuscle, the passive force elements, the body
//! actuators and the Umberger metabolics probe (documents to engine structs, with OpenSim's
//! load-time validation and unit conversions).

use exo_osim::{
    CoordinateLimitForceDoc, MillardMuscleDoc, ModelDocument, PathSpringDoc, PointActuatorDoc, ProbeDoc,
    TorqueActuatorDoc,
};
use nalgebra::Vector3;

use super::{BodyLookup, Compiler, ModelError};
use crate::force::{BodyActuator, BodyActuatorKind, CoordinateLimitForce, PathSpring};
use crate::ids::{ActuatorId, CoordinateId, MuscleId, PathId};
use crate::model::{MotionType, Muscle, Names};
use crate::muscle::{
    ActiveForceLengthParams, CurveCache, FiberForceLengthParams, ForceVelocityParams, Millard2012, Millard2012Params,
    MuscleModel, TendonForceLengthParams,
};
use crate::probe::{UmbergerProbe, UmbergerProbeMuscle};

/// A Millard muscle (its path already compiled as `path`).
pub(super) fn millard_muscle(
    c: &Compiler,
    m: &MillardMuscleDoc,
    element: &str,
    path: PathId,
    actuator: ActuatorId,
    cache: &mut CurveCache,
) -> Result<Muscle, ModelError> {
    let al = &m.active_force_length;
    let fv = &m.force_velocity;
    let pe = &m.fiber_force_length;
    let t = &m.tendon_force_length;
    let params = Millard2012Params {
        max_isometric_force_n: m.max_isometric_force,
        optimal_fiber_length_m: m.optimal_fiber_length,
        tendon_slack_length_m: m.tendon_slack_length,
        pennation_angle_at_optimal_rad: m.pennation_angle_at_optimal,
        max_contraction_velocity: m.max_contraction_velocity,
        ignore_tendon_compliance: m.ignore_tendon_compliance,
        ignore_activation_dynamics: m.ignore_activation_dynamics,
        fiber_damping: m.fiber_damping,
        activation_time_constant_s: m.activation_time_constant,
        deactivation_time_constant_s: m.deactivation_time_constant,
        minimum_activation: m.minimum_activation,
        maximum_pennation_angle_rad: m.maximum_pennation_angle,
        active_force_length: ActiveForceLengthParams {
            min_norm_active_fiber_length: al.min_norm_active_fiber_length,
            transition_norm_fiber_length: al.transition_norm_fiber_length,
            max_norm_active_fiber_length: al.max_norm_active_fiber_length,
            shallow_ascending_slope: al.shallow_ascending_slope,
            minimum_value: al.minimum_value,
        },
        force_velocity: ForceVelocityParams {
            concentric_slope_at_vmax: fv.concentric_slope_at_vmax,
            concentric_slope_near_vmax: fv.concentric_slope_near_vmax,
            isometric_slope: fv.isometric_slope,
            eccentric_slope_at_vmax: fv.eccentric_slope_at_vmax,
            eccentric_slope_near_vmax: fv.eccentric_slope_near_vmax,
            max_eccentric_velocity_force_multiplier: fv.max_eccentric_velocity_force_multiplier,
            concentric_curviness: fv.concentric_curviness,
            eccentric_curviness: fv.eccentric_curviness,
        },
        fiber_force_length: FiberForceLengthParams {
            strain_at_zero_force: pe.strain_at_zero_force,
            strain_at_one_norm_force: pe.strain_at_one_norm_force,
            stiffness_at_low_force: pe.stiffness_at_low_force,
            stiffness_at_one_norm_force: pe.stiffness_at_one_norm_force,
            curviness: pe.curviness,
        },
        tendon_force_length: TendonForceLengthParams {
            strain_at_one_norm_force: t.strain_at_one_norm_force,
            stiffness_at_one_norm_force: t.stiffness_at_one_norm_force,
            norm_force_at_toe_end: t.norm_force_at_toe_end,
            curviness: t.curviness,
        },
    };
    let model = Millard2012::new_cached(params, cache)
        .map_err(|e| c.invalid(element, "valid Millard2012EquilibriumMuscle parameters", e.to_string()))?;
    // min_control defaults to the construction-time a_min 0.01, not to the file's a_min
    let min_control = m.min_control.unwrap_or(0.01);
    model
        .check_min_control(min_control)
        .map_err(|e| c.invalid(element, "min_control >= minimum_activation", e.to_string()))?;
    Ok(Muscle {
        name: m.name.clone(),
        path,
        default_activation: model.clamp_activation(m.default_activation),
        default_fiber_length_m: model.clamp_fiber_length(m.default_fiber_length.unwrap_or(0.1)),
        model: MuscleModel::Millard2012(model),
        min_control,
        max_control: m.max_control.unwrap_or(1.0),
        applies_force: m.applies_force,
        actuator,
    })
}

/// A CoordinateLimitForce in SI units: OpenSim's degree-based properties of a rotational
/// coordinate (N m/degree, degrees, N m/(degree/s)) converted with w = π/180.
pub(super) fn coordinate_limit_force(
    c: &Compiler,
    l: &CoordinateLimitForceDoc,
    element: &str,
    coordinate: CoordinateId,
    motion: MotionType,
) -> Result<CoordinateLimitForce, ModelError> {
    // compute_dissipation_energy adds a state that only feeds OpenSim's energy reports
    if l.transition.is_nan() || l.transition <= 0.0 {
        return Err(c.invalid(element, "transition > 0", l.transition.to_string()));
    }
    let w = if motion == MotionType::Rotational { std::f64::consts::PI / 180.0 } else { 1.0 };
    Ok(CoordinateLimitForce {
        name: l.name.clone(),
        coordinate,
        upper_stiffness: l.upper_stiffness / w,
        upper_limit: l.upper_limit * w,
        lower_stiffness: l.lower_stiffness / w,
        lower_limit: l.lower_limit * w,
        damping: l.damping / w,
        transition: l.transition * w,
        applies_force: l.applies_force,
    })
}

/// A PathSpring (its path already compiled as `path`).
pub(super) fn path_spring(s: &PathSpringDoc, path: PathId) -> PathSpring {
    PathSpring {
        name: s.name.clone(),
        path,
        resting_length_m: s.resting_length,
        stiffness_n_per_m: s.stiffness,
        dissipation_s_per_m: s.dissipation,
        applies_force: s.applies_force,
    }
}

fn unit(c: &Compiler, v: [f64; 3], element: &str, what: &str) -> Result<Vector3<f64>, ModelError> {
    let v = Vector3::from(v);
    let n = v.norm();
    if n.is_finite() && n > 0.0 {
        Ok(v / n)
    } else {
        Err(c.invalid(element, format!("a nonzero {what}"), format!("{v:?}")))
    }
}

/// A TorqueActuator.
pub(super) fn torque_actuator(
    c: &Compiler,
    t: &TorqueActuatorDoc,
    element: &str,
    body_id: &BodyLookup,
    actuator: ActuatorId,
) -> Result<BodyActuator, ModelError> {
    Ok(BodyActuator {
        name: t.name.clone(),
        kind: BodyActuatorKind::Torque {
            body_a: body_id(&t.body_a, element)?,
            body_b: body_id(&t.body_b, element)?,
            axis: unit(c, t.axis, element, "axis")?,
            axis_in_ground: t.torque_is_global,
        },
        optimal_force: t.optimal_force,
        min_control: t.min_control,
        max_control: t.max_control,
        applies_force: t.applies_force,
        actuator,
    })
}

/// A PointActuator.
pub(super) fn point_actuator(
    c: &Compiler,
    p: &PointActuatorDoc,
    element: &str,
    body_id: &BodyLookup,
    actuator: ActuatorId,
) -> Result<BodyActuator, ModelError> {
    Ok(BodyActuator {
        name: p.name.clone(),
        kind: BodyActuatorKind::Point {
            body: body_id(&p.body, element)?,
            point_m: Vector3::from(p.point),
            point_in_ground: p.point_is_global,
            direction: unit(c, p.direction, element, "direction")?,
            direction_in_ground: p.force_is_global,
        },
        optimal_force: p.optimal_force,
        min_control: p.min_control,
        max_control: p.max_control,
        applies_force: p.applies_force,
        actuator,
    })
}

/// The document's Umberger probes with muscle names resolved.
pub(super) fn metabolics_probes(
    c: &Compiler,
    doc: &ModelDocument,
    names: &Names,
) -> Result<Vec<UmbergerProbe>, ModelError> {
    let mut out = Vec::new();
    for ProbeDoc::Umberger2010(p) in &doc.probes {
        let element = format!("/probeset/{}", p.name);
        let mut muscles = Vec::with_capacity(p.muscles.len());
        for m in &p.muscles {
            let id: MuscleId = names
                .muscle(&m.muscle)
                .ok_or_else(|| c.unknown(&format!("{element}/{}", m.muscle), "muscle", &m.muscle))?;
            muscles.push(UmbergerProbeMuscle {
                muscle: id,
                specific_tension_pa: m.specific_tension,
                density_kg_per_m3: m.density,
                ratio_slow_twitch_fibers: m.ratio_slow_twitch_fibers,
                provided_muscle_mass_kg: m.provided_muscle_mass,
            });
        }
        out.push(UmbergerProbe {
            name: p.name.clone(),
            enabled: p.enabled,
            probe_operation: p.probe_operation.clone(),
            gain: p.gain,
            activation_maintenance_rate_on: p.activation_maintenance_rate_on,
            shortening_rate_on: p.shortening_rate_on,
            basal_rate_on: p.basal_rate_on,
            mechanical_work_rate_on: p.mechanical_work_rate_on,
            enforce_minimum_heat_rate_per_muscle: p.enforce_minimum_heat_rate_per_muscle,
            aerobic_factor: p.aerobic_factor,
            basal_coefficient: p.basal_coefficient,
            basal_exponent: p.basal_exponent,
            muscle_effort_scaling_factor: p.muscle_effort_scaling_factor,
            use_bhargava_recruitment_model: p.use_bhargava_recruitment_model,
            include_negative_mechanical_work: p.include_negative_mechanical_work,
            forbid_negative_total_power: p.forbid_negative_total_power,
            report_total_metabolics_only: p.report_total_metabolics_only,
            muscles,
        });
    }
    Ok(out)
}
