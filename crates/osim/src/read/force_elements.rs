//! ForceSet entries beyond Thelen muscles and path/coordinate actuators:
//! Millard2012EquilibriumMuscle (with its curve objects), CoordinateLimitForce, PathSpring,
//! TorqueActuator and PointActuator; and the ProbeSet's Umberger2010MuscleMetabolicsProbe.

use super::Reader;
use super::legacy::remove_default_controls;
use super::xml::{Bound, N, Res, child, set_items, text};
use crate::force_docs::*;

impl<'a, 'i> Reader<'a, 'i> {
    /// An optional scalar that also counts as absent when the element is empty
    /// (`<curviness></curviness>`), checked against `bound` when present.
    fn opt_nonempty(&self, p: N<'a, 'i>, tag: &str, bound: Bound) -> Res<Option<f64>> {
        match child(p, tag) {
            Some(c) if !text(c).is_empty() => {
                let v = self.ctx.numbers_k(c, 1)?[0];
                Ok(Some(self.ctx.check(c, v, bound, "")?))
            }
            _ => Ok(None),
        }
    }

    pub(crate) fn read_millard(&mut self, f: N<'a, 'i>) -> Res<MillardMuscleDoc> {
        let name = self.ctx.required_name(f)?;
        let applies_force = self.applies_force(f)?;
        let path = self.read_path(f, &format!("/forceset/{name}"))?;
        let ctx = &self.ctx;
        let (min_control, max_control) = remove_default_controls(
            ctx.version,
            ctx.opt_f64(f, &["min_control"])?.map(|v| v.0),
            ctx.opt_f64(f, &["max_control"])?.map(|v| v.0),
        );
        let fin = Bound::Finite;
        let pos = Bound::Positive;
        let default_fiber_length = match ctx.opt_f64(f, &["default_fiber_length"])? {
            None => None,
            Some((v, c)) => Some(ctx.check(c, v, pos, "m")?),
        };

        let al = match child(f, "ActiveForceLengthCurve") {
            None => ActiveForceLengthCurveDoc::default(),
            Some(c) => {
                let d = ActiveForceLengthCurveDoc::default();
                ActiveForceLengthCurveDoc {
                    min_norm_active_fiber_length: ctx.f64_or(
                        c,
                        &["min_norm_active_fiber_length"],
                        d.min_norm_active_fiber_length,
                        fin,
                        "",
                    )?,
                    transition_norm_fiber_length: ctx.f64_or(
                        c,
                        &["transition_norm_fiber_length"],
                        d.transition_norm_fiber_length,
                        fin,
                        "",
                    )?,
                    max_norm_active_fiber_length: ctx.f64_or(
                        c,
                        &["max_norm_active_fiber_length"],
                        d.max_norm_active_fiber_length,
                        fin,
                        "",
                    )?,
                    shallow_ascending_slope: ctx.f64_or(
                        c,
                        &["shallow_ascending_slope"],
                        d.shallow_ascending_slope,
                        fin,
                        "",
                    )?,
                    minimum_value: ctx.f64_or(c, &["minimum_value"], d.minimum_value, fin, "")?,
                }
            }
        };
        let fv = match child(f, "ForceVelocityCurve") {
            None => ForceVelocityCurveDoc::default(),
            Some(c) => {
                let d = ForceVelocityCurveDoc::default();
                let g = |tag: &str, v: f64| ctx.f64_or(c, &[tag], v, fin, "");
                ForceVelocityCurveDoc {
                    concentric_slope_at_vmax: g("concentric_slope_at_vmax", d.concentric_slope_at_vmax)?,
                    concentric_slope_near_vmax: g("concentric_slope_near_vmax", d.concentric_slope_near_vmax)?,
                    isometric_slope: g("isometric_slope", d.isometric_slope)?,
                    eccentric_slope_at_vmax: g("eccentric_slope_at_vmax", d.eccentric_slope_at_vmax)?,
                    eccentric_slope_near_vmax: g("eccentric_slope_near_vmax", d.eccentric_slope_near_vmax)?,
                    max_eccentric_velocity_force_multiplier: g(
                        "max_eccentric_velocity_force_multiplier",
                        d.max_eccentric_velocity_force_multiplier,
                    )?,
                    concentric_curviness: g("concentric_curviness", d.concentric_curviness)?,
                    eccentric_curviness: g("eccentric_curviness", d.eccentric_curviness)?,
                }
            }
        };
        let pe = match child(f, "FiberForceLengthCurve") {
            None => FiberForceLengthCurveDoc::default(),
            Some(c) => {
                let d = FiberForceLengthCurveDoc::default();
                FiberForceLengthCurveDoc {
                    strain_at_zero_force: ctx.f64_or(c, &["strain_at_zero_force"], d.strain_at_zero_force, fin, "")?,
                    strain_at_one_norm_force: ctx.f64_or(
                        c,
                        &["strain_at_one_norm_force"],
                        d.strain_at_one_norm_force,
                        fin,
                        "",
                    )?,
                    stiffness_at_low_force: self.opt_nonempty(c, "stiffness_at_low_force", fin)?,
                    stiffness_at_one_norm_force: self.opt_nonempty(c, "stiffness_at_one_norm_force", fin)?,
                    curviness: self.opt_nonempty(c, "curviness", fin)?,
                }
            }
        };
        let t = match child(f, "TendonForceLengthCurve") {
            None => TendonForceLengthCurveDoc::default(),
            Some(c) => TendonForceLengthCurveDoc {
                strain_at_one_norm_force: ctx.f64_or(c, &["strain_at_one_norm_force"], 0.049, fin, "")?,
                stiffness_at_one_norm_force: self.opt_nonempty(c, "stiffness_at_one_norm_force", fin)?,
                norm_force_at_toe_end: self.opt_nonempty(c, "norm_force_at_toe_end", fin)?,
                curviness: self.opt_nonempty(c, "curviness", fin)?,
            },
        };
        Ok(MillardMuscleDoc {
            min_control,
            max_control,
            max_isometric_force: ctx.f64_or(f, &["max_isometric_force"], 1000.0, Bound::NonNegative, "N")?,
            optimal_fiber_length: ctx.f64_or(f, &["optimal_fiber_length"], 0.1, pos, "m")?,
            tendon_slack_length: ctx.f64_or(f, &["tendon_slack_length"], 0.2, pos, "m")?,
            pennation_angle_at_optimal: ctx.f64_or(
                f,
                &["pennation_angle_at_optimal", "pennation_angle"],
                0.0,
                Bound::NonNegative,
                "rad",
            )?,
            max_contraction_velocity: ctx.f64_or(
                f,
                &["max_contraction_velocity"],
                10.0,
                pos,
                "optimal fibre lengths/s",
            )?,
            ignore_tendon_compliance: ctx.bool_or(f, &["ignore_tendon_compliance"], false)?,
            ignore_activation_dynamics: ctx.bool_or(f, &["ignore_activation_dynamics"], false)?,
            fiber_damping: ctx.f64_or(f, &["fiber_damping"], 0.1, Bound::NonNegative, "")?,
            default_activation: ctx.f64_or(f, &["default_activation"], 0.05, fin, "")?,
            default_fiber_length,
            activation_time_constant: ctx.f64_or(f, &["activation_time_constant"], 0.010, pos, "s")?,
            deactivation_time_constant: ctx.f64_or(f, &["deactivation_time_constant"], 0.040, pos, "s")?,
            minimum_activation: ctx.f64_or(f, &["minimum_activation"], 0.01, fin, "")?,
            maximum_pennation_angle: ctx.f64_or(
                f,
                &["maximum_pennation_angle"],
                0.1f64.acos(),
                Bound::NonNegative,
                "rad",
            )?,
            optimal_force: ctx.f64_or(f, &["optimal_force"], 1.0, fin, "N")?,
            active_force_length: al,
            force_velocity: fv,
            fiber_force_length: pe,
            tendon_force_length: t,
            element_path: ctx.path(f),
            line: ctx.line(f),
            name,
            applies_force,
            path,
        })
    }

    pub(crate) fn read_coordinate_limit_force(&mut self, f: N<'a, 'i>) -> Res<CoordinateLimitForceDoc> {
        let name = self.ctx.required_name(f)?;
        let applies_force = self.applies_force(f)?;
        let (cref, cn) = self
            .socket(f, "coordinate")
            .or_else(|| self.ctx.opt_text(f, &["coordinate"]))
            .ok_or_else(|| self.ctx.missing(f, "coordinate", "the name of the limited coordinate"))?;
        let coordinate = self.coordinate_ref(&cref, cn)?;
        let ctx = &self.ctx;
        let nn = Bound::NonNegative;
        Ok(CoordinateLimitForceDoc {
            name,
            applies_force,
            coordinate,
            upper_stiffness: ctx.f64_or(f, &["upper_stiffness"], 1.0, nn, "N m/degree or N/m")?,
            upper_limit: ctx.f64_or(f, &["upper_limit"], 0.0, Bound::Finite, "degrees or m")?,
            lower_stiffness: ctx.f64_or(f, &["lower_stiffness"], 1.0, nn, "N m/degree or N/m")?,
            lower_limit: ctx.f64_or(f, &["lower_limit"], 0.0, Bound::Finite, "degrees or m")?,
            damping: ctx.f64_or(f, &["damping"], 0.001, nn, "N m/(degree/s) or N/(m/s)")?,
            transition: ctx.f64_or(f, &["transition"], 0.1, Bound::Positive, "degrees or m")?,
            compute_dissipation_energy: ctx.bool_or(f, &["compute_dissipation_energy"], false)?,
        })
    }

    pub(crate) fn read_path_spring(&mut self, f: N<'a, 'i>) -> Res<PathSpringDoc> {
        let name = self.ctx.required_name(f)?;
        let applies_force = self.applies_force(f)?;
        let path = self.read_path(f, &format!("/forceset/{name}"))?;
        let ctx = &self.ctx;
        let required = |tag: &str, bound: Bound, unit: &str| -> Res<f64> {
            match ctx.opt_f64(f, &[tag])? {
                Some((v, c)) => ctx.check(c, v, bound, unit),
                None => Err(ctx.missing(f, tag, format!("the PathSpring's {tag} ({unit})"))),
            }
        };
        Ok(PathSpringDoc {
            resting_length: required("resting_length", Bound::NonNegative, "m")?,
            stiffness: required("stiffness", Bound::NonNegative, "N/m")?,
            dissipation: required("dissipation", Bound::NonNegative, "s/m")?,
            name,
            applies_force,
            path,
        })
    }

    /// A body named by a plain property (`bodyA`, `body`), or by a socket of that name.
    fn body_property(&self, f: N<'a, 'i>, tag: &str, what: &str) -> Res<String> {
        let (r, rn) = self
            .socket(f, tag)
            .or_else(|| self.ctx.opt_text(f, &[tag]))
            .filter(|(r, _)| !r.trim().is_empty())
            .ok_or_else(|| self.ctx.missing(f, tag, what.to_string()))?;
        let own = format!("/forceset/{}", super::xml::name_attr(f));
        Ok(if r.contains('/') { self.resolve_frame(&r, &own, rn)?.body } else { self.body_by_name(&r, rn)?.body })
    }

    fn control_bounds(&self, f: N<'a, 'i>) -> Res<(f64, f64)> {
        Ok((
            self.ctx.opt_f64(f, &["min_control"])?.map(|v| v.0).unwrap_or(f64::NEG_INFINITY),
            self.ctx.opt_f64(f, &["max_control"])?.map(|v| v.0).unwrap_or(f64::INFINITY),
        ))
    }

    pub(crate) fn read_torque_actuator(&mut self, f: N<'a, 'i>) -> Res<TorqueActuatorDoc> {
        let name = self.ctx.required_name(f)?;
        let applies_force = self.applies_force(f)?;
        let body_a = self.body_property(f, "bodyA", "the body the torque acts on")?;
        let body_b = self.body_property(f, "bodyB", "the body the reaction torque acts on")?;
        let (min_control, max_control) = self.control_bounds(f)?;
        let ctx = &self.ctx;
        Ok(TorqueActuatorDoc {
            name,
            applies_force,
            body_a,
            body_b,
            axis: ctx.vec_or::<3>(f, &["axis"], [0.0, 0.0, 1.0], Bound::Finite)?,
            torque_is_global: ctx.bool_or(f, &["torque_is_global"], true)?,
            optimal_force: ctx.f64_or(f, &["optimal_force"], 1.0, Bound::Finite, "N m")?,
            min_control,
            max_control,
        })
    }

    pub(crate) fn read_point_actuator(&mut self, f: N<'a, 'i>) -> Res<PointActuatorDoc> {
        let name = self.ctx.required_name(f)?;
        let applies_force = self.applies_force(f)?;
        let body = self.body_property(f, "body", "the body the force acts on")?;
        let (min_control, max_control) = self.control_bounds(f)?;
        let ctx = &self.ctx;
        Ok(PointActuatorDoc {
            name,
            applies_force,
            body,
            point: ctx.vec_or::<3>(f, &["point"], [0.0; 3], Bound::Finite)?,
            point_is_global: ctx.bool_or(f, &["point_is_global"], false)?,
            direction: ctx.vec_or::<3>(f, &["direction"], [1.0, 0.0, 0.0], Bound::Finite)?,
            force_is_global: ctx.bool_or(f, &["force_is_global"], false)?,
            optimal_force: ctx.f64_or(f, &["optimal_force"], 1.0, Bound::Finite, "N")?,
            min_control,
            max_control,
        })
    }

    /// An Umberger2010MuscleMetabolicsProbe of the ProbeSet. Muscle names are checked by the
    /// compile step (which knows the muscles).
    pub(crate) fn read_umberger_probe(&mut self, pr: N<'a, 'i>) -> Res<UmbergerProbeDoc> {
        let ctx = &self.ctx;
        let name = ctx.required_name(pr)?;
        let b = |tag: &str, d: bool| ctx.bool_or(pr, &[tag], d);
        let nn = Bound::NonNegative;
        let mut muscles = Vec::new();
        if let Some(set) = child(pr, "Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet") {
            for m in set_items(set) {
                if m.tag_name().name() != "Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter" {
                    return Err(ctx.bad(
                        m,
                        "<Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>",
                        format!("<{}>", m.tag_name().name()),
                    ));
                }
                let muscle = ctx.required_name(m)?;
                let ratio = ctx.f64_or(m, &["ratio_slow_twitch_fibers"], 0.5, nn, "")?;
                if ratio > 1.0 {
                    let at = child(m, "ratio_slow_twitch_fibers").unwrap_or(m);
                    return Err(ctx.bad(at, "a ratio of slow-twitch fibres in [0, 1]", format!("{ratio}")));
                }
                let provided_muscle_mass = if ctx.bool_or(m, &["use_provided_muscle_mass"], false)? {
                    match ctx.opt_f64(m, &["provided_muscle_mass"])? {
                        Some((v, c)) => Some(ctx.check(c, v, Bound::Positive, "kg")?),
                        None => {
                            return Err(ctx.missing(
                                m,
                                "provided_muscle_mass",
                                "a muscle mass (kg), since use_provided_muscle_mass is true",
                            ));
                        }
                    }
                } else {
                    None
                };
                muscles.push(UmbergerMuscleDoc {
                    muscle,
                    specific_tension: ctx.f64_or(m, &["specific_tension"], 0.25e6, Bound::Positive, "Pa")?,
                    density: ctx.f64_or(m, &["density"], 1059.7, Bound::Positive, "kg/m^3")?,
                    ratio_slow_twitch_fibers: ratio,
                    provided_muscle_mass,
                });
            }
        }
        Ok(UmbergerProbeDoc {
            enabled: b("enabled", true)?,
            probe_operation: ctx.opt_text(pr, &["probe_operation"]).map(|t| t.0).unwrap_or_else(|| "value".into()),
            gain: ctx.f64_or(pr, &["gain"], 1.0, Bound::Finite, "")?,
            activation_maintenance_rate_on: b("activation_maintenance_rate_on", true)?,
            shortening_rate_on: b("shortening_rate_on", true)?,
            basal_rate_on: b("basal_rate_on", true)?,
            mechanical_work_rate_on: b("mechanical_work_rate_on", true)?,
            enforce_minimum_heat_rate_per_muscle: b("enforce_minimum_heat_rate_per_muscle", true)?,
            aerobic_factor: ctx.f64_or(pr, &["aerobic_factor"], 1.5, nn, "")?,
            basal_coefficient: ctx.f64_or(pr, &["basal_coefficient"], 1.2, nn, "W/kg")?,
            basal_exponent: ctx.f64_or(pr, &["basal_exponent"], 1.0, nn, "")?,
            muscle_effort_scaling_factor: ctx.f64_or(pr, &["muscle_effort_scaling_factor"], 1.0, nn, "")?,
            use_bhargava_recruitment_model: b("use_Bhargava_recruitment_model", true)?,
            include_negative_mechanical_work: b("include_negative_mechanical_work", true)?,
            forbid_negative_total_power: b("forbid_negative_total_power", true)?,
            report_total_metabolics_only: b("report_total_metabolics_only", true)?,
            name,
            muscles,
        })
    }
}
