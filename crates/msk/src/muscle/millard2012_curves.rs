//! The five normalised curves of OpenSim's Millard2012EquilibriumMuscle, built from their
//! parameters as quintic Bézier corners (Millard, Uchida, Seth & Delp 2013, J Biomech Eng
//! 135:021005, doi:10.1115/1.4023390; spec `millard2012-muscle.md` §3): active force-length,
//! force-velocity, its inverse, passive fibre force-length and tendon force-length.

use super::bezier::{ControlPoints, CurveError, SegmentedCurve, corner};
use super::{SIGNIFICANT_REAL, SQRT_EPS};

/// `ActiveForceLengthCurve` properties (normalised fibre lengths l̃ = l_M/l_opt).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveForceLengthParams {
    /// `min_norm_active_fiber_length` l̃0: where the ascending limb reaches the minimum (default 0.4441).
    pub min_norm_active_fiber_length: f64,
    /// `transition_norm_fiber_length` l̃1: start of the shallow ascending limb (default 0.73).
    pub transition_norm_fiber_length: f64,
    /// `max_norm_active_fiber_length` l̃3: end of the descending limb (default 1.8123).
    pub max_norm_active_fiber_length: f64,
    /// `shallow_ascending_slope` s_asc (default 0.8616).
    pub shallow_ascending_slope: f64,
    /// `minimum_value` f_min (default 0.1; the damped and rigid models force it to 0, the
    /// undamped elastic one to at least 0.1).
    pub minimum_value: f64,
}

impl Default for ActiveForceLengthParams {
    fn default() -> Self {
        Self {
            min_norm_active_fiber_length: 0.47 - 0.0259,
            transition_norm_fiber_length: 0.73,
            max_norm_active_fiber_length: 1.8123,
            shallow_ascending_slope: 0.8616,
            minimum_value: 0.1,
        }
    }
}

/// `ForceVelocityCurve` properties (normalised fibre velocity ṽ in units of v_max).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceVelocityParams {
    /// `concentric_slope_at_vmax` k_C (default 0; damped/rigid models force 0, undamped >= 0.5 k_NC).
    pub concentric_slope_at_vmax: f64,
    /// `concentric_slope_near_vmax` k_NC (default 0.25).
    pub concentric_slope_near_vmax: f64,
    /// `isometric_slope` k_iso (default 5).
    pub isometric_slope: f64,
    /// `eccentric_slope_at_vmax` k_E (default 0; damped/rigid models force 0, undamped >= 0.5 k_NE).
    pub eccentric_slope_at_vmax: f64,
    /// `eccentric_slope_near_vmax` k_NE (default 0.15).
    pub eccentric_slope_near_vmax: f64,
    /// `max_eccentric_velocity_force_multiplier` f_Emax (default 1.4).
    pub max_eccentric_velocity_force_multiplier: f64,
    /// `concentric_curviness` c_C in [0, 1] (default 0.6).
    pub concentric_curviness: f64,
    /// `eccentric_curviness` c_E in [0, 1] (default 0.9).
    pub eccentric_curviness: f64,
}

impl Default for ForceVelocityParams {
    fn default() -> Self {
        Self {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

/// `FiberForceLengthCurve` properties. The three optional ones are given all together or not
/// at all (then k_low = 0.2, k_1 = 2/(e_1 - e_0), curviness 0.75).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiberForceLengthParams {
    /// `strain_at_zero_force` e_0 (default 0).
    pub strain_at_zero_force: f64,
    /// `strain_at_one_norm_force` e_1 (default 0.7).
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_low_force` k_low.
    pub stiffness_at_low_force: Option<f64>,
    /// `stiffness_at_one_norm_force` k_1.
    pub stiffness_at_one_norm_force: Option<f64>,
    /// `curviness` c_PE in [0, 1].
    pub curviness: Option<f64>,
}

impl Default for FiberForceLengthParams {
    fn default() -> Self {
        Self {
            strain_at_zero_force: 0.0,
            strain_at_one_norm_force: 0.7,
            stiffness_at_low_force: None,
            stiffness_at_one_norm_force: None,
            curviness: None,
        }
    }
}

/// `TendonForceLengthCurve` properties. The three optional ones are given all together or not
/// at all (then k_T = 1.375/e_T, f_toe = 2/3, curviness 0.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TendonForceLengthParams {
    /// `strain_at_one_norm_force` e_T (default 0.049).
    pub strain_at_one_norm_force: f64,
    /// `stiffness_at_one_norm_force` k_T.
    pub stiffness_at_one_norm_force: Option<f64>,
    /// `norm_force_at_toe_end` f_toe in (0, 1).
    pub norm_force_at_toe_end: Option<f64>,
    /// `curviness` c_T in [0, 1].
    pub curviness: Option<f64>,
}

impl Default for TendonForceLengthParams {
    fn default() -> Self {
        Self {
            strain_at_one_norm_force: 0.049,
            stiffness_at_one_norm_force: None,
            norm_force_at_toe_end: None,
            curviness: None,
        }
    }
}

fn rule(
    ok: bool,
    curve: &'static str,
    expected: impl Into<String>,
    found: impl std::fmt::Display,
) -> Result<(), CurveError> {
    if ok { Ok(()) } else { Err(CurveError { curve, expected: expected.into(), found: found.to_string() }) }
}

/// The curviness mapping of every curve object: c = 0.1 + 0.8·curviness.
fn mapped(curviness: f64) -> f64 {
    0.1 + 0.8 * curviness
}

/// Active force-length curve f_AL(l̃) (spec §3.1), 5 sections, constant `minimum_value` outside.
pub fn active_force_length(p: &ActiveForceLengthParams) -> Result<SegmentedCurve, CurveError> {
    const C: &str = "ActiveForceLengthCurve";
    let (x0, x1, x2, x3) =
        (p.min_norm_active_fiber_length, p.transition_norm_fiber_length, 1.0, p.max_norm_active_fiber_length);
    let (ylow, s) = (p.minimum_value, p.shallow_ascending_slope);
    for (v, name) in [(x0, "min_norm_active_fiber_length"), (x1, "transition_norm_fiber_length")] {
        rule(v.is_finite(), C, format!("a finite {name}"), v)?;
    }
    rule(x3.is_finite() && ylow.is_finite() && s.is_finite(), C, "finite parameters", format!("{x3}, {ylow}, {s}"))?;
    rule(x0 >= 0.0, C, "min_norm_active_fiber_length >= 0", x0)?;
    rule(x1 > x0 + SQRT_EPS, C, "transition_norm_fiber_length > min_norm_active_fiber_length", x1)?;
    rule(x2 > x1 + SQRT_EPS, C, "transition_norm_fiber_length < 1", x1)?;
    rule(x3 > x2 + SQRT_EPS, C, "max_norm_active_fiber_length > 1", x3)?;
    rule(ylow >= 0.0, C, "minimum_value >= 0", ylow)?;
    rule(
        (0.0..(1.0 - ylow) / (x2 - x1)).contains(&s),
        C,
        "0 <= shallow_ascending_slope < (1 - minimum_value)/(1 - transition_norm_fiber_length)",
        s,
    )?;
    let c = mapped(1.0);
    let xd = 0.05 * x2;
    let xs = x2 - xd;
    let y1 = 1.0 - s * (xs - x1);
    let s01 = 1.25 * (y1 - 0.0) / (x1 - x0);
    let x01 = x0 + 0.5 * (x1 - x0);
    let y01 = 0.5 * y1;
    let x1s = x1 + 0.5 * (xs - x1);
    let y1s = y1 + 0.5 * (1.0 - y1);
    let x23 = (x2 + xd) + 0.5 * (x3 - (x2 + xd));
    let y23 = 0.5;
    let s23 = -1.0 / ((x3 - xd) - (x2 + xd));
    let sections = [
        corner(C, (x0, ylow, 0.0), (x01, y01, s01), c)?,
        corner(C, (x01, y01, s01), (x1s, y1s, s), c)?,
        corner(C, (x1s, y1s, s), (x2, 1.0, 0.0), c)?,
        corner(C, (x2, 1.0, 0.0), (x23, y23, s23), c)?,
        corner(C, (x23, y23, s23), (x3, ylow, 0.0), c)?,
    ];
    Ok(SegmentedCurve::new(&sections, 0.0, 0.0))
}

/// The four corners of the force-velocity curve with end slopes `k_c`, `k_e`.
fn force_velocity_sections(
    curve: &'static str,
    p: &ForceVelocityParams,
    k_c: f64,
    k_e: f64,
) -> Result<[ControlPoints; 4], CurveError> {
    let (k_nc, k_iso, k_ne, f_emax) = (
        p.concentric_slope_near_vmax,
        p.isometric_slope,
        p.eccentric_slope_near_vmax,
        p.max_eccentric_velocity_force_multiplier,
    );
    let cc = mapped(p.concentric_curviness);
    let ce = mapped(p.eccentric_curviness);
    let (xc, yc) = (-1.0, 0.0);
    let x_nc = -0.9;
    let y_nc = 0.5 * k_nc * (x_nc - xc) + 0.5 * k_c * (x_nc - xc);
    let x_ne = 0.9;
    let y_ne = f_emax + 0.5 * k_ne * (x_ne - 1.0) + 0.5 * k_e * (x_ne - 1.0);
    Ok([
        corner(curve, (xc, yc, k_c), (x_nc, y_nc, k_nc), cc)?,
        corner(curve, (x_nc, y_nc, k_nc), (0.0, 1.0, k_iso), cc)?,
        corner(curve, (0.0, 1.0, k_iso), (x_ne, y_ne, k_ne), ce)?,
        corner(curve, (x_ne, y_ne, k_ne), (1.0, f_emax, k_e), ce)?,
    ])
}

fn check_force_velocity_common(c: &'static str, p: &ForceVelocityParams) -> Result<(), CurveError> {
    let all = [
        p.concentric_slope_at_vmax,
        p.concentric_slope_near_vmax,
        p.isometric_slope,
        p.eccentric_slope_at_vmax,
        p.eccentric_slope_near_vmax,
        p.max_eccentric_velocity_force_multiplier,
        p.concentric_curviness,
        p.eccentric_curviness,
    ];
    rule(all.iter().all(|v| v.is_finite()), c, "finite parameters", format!("{all:?}"))?;
    rule(
        p.max_eccentric_velocity_force_multiplier > 1.0,
        c,
        "max_eccentric_velocity_force_multiplier > 1",
        p.max_eccentric_velocity_force_multiplier,
    )?;
    rule(p.isometric_slope > 1.0, c, "isometric_slope > 1", p.isometric_slope)?;
    for (v, name) in [(p.concentric_curviness, "concentric_curviness"), (p.eccentric_curviness, "eccentric_curviness")]
    {
        rule((0.0..=1.0).contains(&v), c, format!("{name} in [0, 1]"), v)?;
    }
    Ok(())
}

/// Force-velocity curve f_V(ṽ) (spec §3.2), with the end slopes already adjusted by the mode
/// rules; domain [-1, 1], linear beyond with slopes k_C and k_E.
pub fn force_velocity(p: &ForceVelocityParams) -> Result<SegmentedCurve, CurveError> {
    const C: &str = "ForceVelocityCurve";
    check_force_velocity_common(C, p)?;
    let (k_c, k_nc, k_e, k_ne) = (
        p.concentric_slope_at_vmax,
        p.concentric_slope_near_vmax,
        p.eccentric_slope_at_vmax,
        p.eccentric_slope_near_vmax,
    );
    let f_emax = p.max_eccentric_velocity_force_multiplier;
    rule((0.0..1.0).contains(&k_c), C, "0 <= concentric_slope_at_vmax < 1", k_c)?;
    rule(k_c < k_nc && k_nc <= 1.0, C, "concentric_slope_at_vmax < concentric_slope_near_vmax <= 1", k_nc)?;
    rule(
        (0.0..f_emax - 1.0).contains(&k_e),
        C,
        "0 <= eccentric_slope_at_vmax < max_eccentric_velocity_force_multiplier - 1",
        k_e,
    )?;
    rule(
        k_e <= k_ne && k_ne < f_emax - 1.0,
        C,
        "eccentric_slope_at_vmax <= eccentric_slope_near_vmax < max_eccentric_velocity_force_multiplier - 1",
        k_ne,
    )?;
    let sections = force_velocity_sections(C, p, k_c, k_e)?;
    Ok(SegmentedCurve::new(&sections, k_c, k_e))
}

/// The inverse force-velocity curve f_V⁻¹(f) (spec §3.3): the f_V corners built with end slopes
/// 0.5 k_NC and 0.5 k_NE (whatever `p`'s end slopes are), x and y swapped; domain [0, f_Emax].
pub fn force_velocity_inverse(p: &ForceVelocityParams) -> Result<SegmentedCurve, CurveError> {
    const C: &str = "ForceVelocityInverseCurve";
    check_force_velocity_common(C, p)?;
    let k_nc = p.concentric_slope_near_vmax;
    let k_ne = p.eccentric_slope_near_vmax;
    let f_emax = p.max_eccentric_velocity_force_multiplier;
    let k_c = 0.5 * k_nc;
    let k_e = 0.5 * k_ne;
    rule(k_c > SIGNIFICANT_REAL && k_c < 1.0, C, "SignificantReal < 0.5 concentric_slope_near_vmax < 1", k_c)?;
    rule(k_c < k_nc && k_nc < 1.0, C, "concentric_slope_near_vmax < 1", k_nc)?;
    rule(
        k_e > SIGNIFICANT_REAL && k_e < f_emax - 1.0,
        C,
        "SignificantReal < 0.5 eccentric_slope_near_vmax < max_eccentric_velocity_force_multiplier - 1",
        k_e,
    )?;
    rule(
        k_e <= k_ne && k_ne < f_emax - 1.0,
        C,
        "eccentric_slope_near_vmax < max_eccentric_velocity_force_multiplier - 1",
        k_ne,
    )?;
    let sections = force_velocity_sections(C, p, k_c, k_e)?;
    Ok(SegmentedCurve::swapped(&sections, -1.0, 1.0, 1.0 / k_c, 1.0 / k_e))
}

/// Passive fibre force-length curve f_PE(l̃) (spec §3.4): 0 below 1 + e_0, slope k_1 beyond 1 + e_1.
pub fn fiber_force_length(p: &FiberForceLengthParams) -> Result<SegmentedCurve, CurveError> {
    const C: &str = "FiberForceLengthCurve";
    let (e0, e1) = (p.strain_at_zero_force, p.strain_at_one_norm_force);
    rule(e0.is_finite() && e1.is_finite(), C, "finite strains", format!("{e0}, {e1}"))?;
    rule(e1 > e0, C, "strain_at_one_norm_force > strain_at_zero_force", e1)?;
    let (k_low, k_1, c_pe) = match (p.stiffness_at_low_force, p.stiffness_at_one_norm_force, p.curviness) {
        (None, None, None) => (0.2, 2.0 / (e1 - e0), 0.75),
        (Some(a), Some(b), Some(c)) => (a, b, c),
        _ => {
            return Err(CurveError {
                curve: C,
                expected: "stiffness_at_low_force, stiffness_at_one_norm_force and curviness all given or all absent"
                    .into(),
                found: format!(
                    "{:?}, {:?}, {:?}",
                    p.stiffness_at_low_force, p.stiffness_at_one_norm_force, p.curviness
                ),
            });
        }
    };
    rule(
        k_1 > 1.0 / (e1 - e0),
        C,
        "stiffness_at_one_norm_force > 1/(strain_at_one_norm_force - strain_at_zero_force)",
        k_1,
    )?;
    rule(
        k_low > 0.0 && k_low < 1.0 / (e1 - e0),
        C,
        "0 < stiffness_at_low_force < 1/(strain_at_one_norm_force - strain_at_zero_force)",
        k_low,
    )?;
    rule((0.0..=1.0).contains(&c_pe), C, "curviness in [0, 1]", c_pe)?;
    let c = mapped(c_pe);
    let x0 = 1.0 + e0;
    let x_iso = 1.0 + e1;
    let delta = (0.1 / k_1).min(0.1 * (x_iso - x0));
    let x_low = x0 + delta;
    let x_foot = x0 + 0.5 * (x_low - x0);
    let y_low = k_low * (x_low - x_foot);
    let sections =
        [corner(C, (x0, 0.0, 0.0), (x_low, y_low, k_low), c)?, corner(C, (x_low, y_low, k_low), (x_iso, 1.0, k_1), c)?];
    Ok(SegmentedCurve::new(&sections, 0.0, k_1))
}

/// Tendon force-length curve f_T(l̃_T) (spec §3.5): 0 when slack, Bézier toe up to f_toe, then
/// exactly linear with slope k_T (so f_T(1 + e_T) = 1).
pub fn tendon_force_length(p: &TendonForceLengthParams) -> Result<SegmentedCurve, CurveError> {
    const C: &str = "TendonForceLengthCurve";
    let e_t = p.strain_at_one_norm_force;
    rule(e_t.is_finite() && e_t > 0.0, C, "strain_at_one_norm_force > 0", e_t)?;
    let (k_t, f_toe, c_t) = match (p.stiffness_at_one_norm_force, p.norm_force_at_toe_end, p.curviness) {
        (None, None, None) => (1.375 / e_t, 2.0 / 3.0, 0.5),
        (Some(a), Some(b), Some(c)) => (a, b, c),
        _ => {
            return Err(CurveError {
                curve: C,
                expected: "stiffness_at_one_norm_force, norm_force_at_toe_end and curviness all given or all absent"
                    .into(),
                found: format!("{:?}, {:?}, {:?}", p.stiffness_at_one_norm_force, p.norm_force_at_toe_end, p.curviness),
            });
        }
    };
    rule(f_toe > 0.0 && f_toe < 1.0, C, "0 < norm_force_at_toe_end < 1", f_toe)?;
    rule(k_t > 1.0 / e_t, C, "stiffness_at_one_norm_force > 1/strain_at_one_norm_force", k_t)?;
    rule((0.0..=1.0).contains(&c_t), C, "curviness in [0, 1]", c_t)?;
    let c = mapped(c_t);
    let x_iso = 1.0 + e_t;
    let x_toe = (f_toe - 1.0) / k_t + x_iso;
    let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
    let y_mid = 0.5 * f_toe;
    let x_mid = (y_mid - 1.0) / k_t + x_iso;
    let s_mid = y_mid / (x_mid - x_foot);
    let x_ctl = x_foot + 0.5 * (x_mid - x_foot);
    let y_ctl = s_mid * (x_ctl - x_foot);
    let sections = [
        corner(C, (1.0, 0.0, 0.0), (x_ctl, y_ctl, s_mid), c)?,
        corner(C, (x_ctl, y_ctl, s_mid), (x_toe, f_toe, k_t), c)?,
    ];
    Ok(SegmentedCurve::new(&sections, 0.0, k_t))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64; 6], b: &[f64; 6]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * y.abs().max(1.0))
    }

    /// Spec §3.6: the default curves' control points (10 significant digits).
    #[test]
    fn default_control_points_match_the_spec() {
        let al = active_force_length(&ActiveForceLengthParams { minimum_value: 0.0, ..Default::default() }).unwrap();
        let cp = al.control_points();
        assert!(close(&cp[0].0, &[0.4441, 0.469831, 0.469831, 0.484126, 0.484126, 0.58705]));
        assert!(close(&cp[1].0, &[0.58705, 0.6817072487, 0.6817072487, 0.7070022487, 0.7070022487, 0.84]));
        assert!(close(&cp[1].1, &[0.405224, 0.7406331375, 0.7406331375, 0.7906331375, 0.7906331375, 0.905224]));
        assert!(close(&cp[4].0, &[1.43115, 1.751685, 1.751685, 1.7898, 1.7898, 1.8123]));
        let al1 = active_force_length(&ActiveForceLengthParams::default()).unwrap();
        let cp = al1.control_points();
        assert!(close(&cp[0].0, &[0.4441, 0.4952302853, 0.4952302853, 0.5095252853, 0.5095252853, 0.58705]));
        assert!(close(&cp[4].1, &[0.5, 0.14, 0.14, 0.1, 0.1, 0.1]));

        let fv = force_velocity(&ForceVelocityParams::default()).unwrap();
        let cp = fv.control_points();
        assert!(close(&cp[1].0, &[-0.9, -0.4711052632, -0.4711052632, -0.09310526316, -0.09310526316, 0.0]));
        assert!(close(&cp[2].1, &[1.0, 1.217680412, 1.217680412, 1.288330412, 1.288330412, 1.3925]));

        let inv = force_velocity_inverse(&ForceVelocityParams::default()).unwrap();
        let cp = inv.control_points();
        assert!(close(&cp[0].0, &[0.0, 0.003625, 0.003625, 0.0115, 0.0115, 0.01875]));
        assert!(close(&cp[3].0, &[1.38875, 1.3949, 1.3949, 1.396925, 1.396925, 1.4]));
        assert!(close(&cp[2].1, &[0.0, 0.04290206186, 0.04290206186, 0.2049020619, 0.2049020619, 0.9]));
        // beyond the domain: slopes 1/0.125 and 1/0.075
        assert!((inv.eval(-0.1).0 - (-1.0 - 0.8)).abs() < 1e-15);
        assert!((inv.eval(1.5).0 - (1.0 + 0.1 / 0.075)).abs() < 1e-13);

        let pe = fiber_force_length(&FiberForceLengthParams::default()).unwrap();
        let cp = pe.control_points();
        assert!(close(&cp[0].1, &[0.0, 0.0, 0.0, 0.00105, 0.00105, 0.0035]));
        assert!(close(&cp[1].0, &[1.035, 1.273018817, 1.273018817, 1.472518817, 1.472518817, 1.7]));

        let t = tendon_force_length(&TendonForceLengthParams::default()).unwrap();
        let cp = t.control_points();
        assert!(close(&cp[0].0, &[1.0, 1.001856061, 1.001856061, 1.009094697, 1.009094697, 1.014477273]));
        assert!(close(&cp[1].0, &[1.014477273, 1.019859848, 1.019859848, 1.031181818, 1.031181818, 1.037121212]));
        // exactly linear beyond the toe: f_T(1 + e_T) = 1
        assert!((t.value(1.049) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn partial_optional_parameters_are_rejected() {
        let p = FiberForceLengthParams { curviness: Some(0.5), ..Default::default() };
        let e = fiber_force_length(&p).unwrap_err();
        assert!(e.to_string().contains("all given or all absent"), "{e}");
        let p = TendonForceLengthParams { stiffness_at_one_norm_force: Some(40.0), ..Default::default() };
        assert!(tendon_force_length(&p).is_err());
        let p = ForceVelocityParams { isometric_slope: 0.5, ..Default::default() };
        assert!(force_velocity(&p).unwrap_err().to_string().contains("isometric_slope > 1"));
    }
}
