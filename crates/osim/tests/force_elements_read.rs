//! Reading Millard2012EquilibriumMuscle (with its curve objects), CoordinateLimitForce,
//! PathSpring, TorqueActuator, PointActuator and the Umberger2010MuscleMetabolicsProbe; other
//! muscle types and contact forces become warnings (errors under strict reading).

use exo_osim::{ForceDoc, OsimError, ProbeDoc, ReadOptions, Severity, parse_model};

/// A one-body model with `forces` in its ForceSet and `probes` in its ProbeSet.
fn model(forces: &str, probes: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="m">
    <Ground name="ground" />
    <BodySet><objects>
      <Body name="b"><mass>1</mass><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>
    </objects></BodySet>
    <JointSet><objects>
      <PinJoint name="j">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/b</socket_child_frame>
        <coordinates><Coordinate name="q" /></coordinates>
      </PinJoint>
    </objects></JointSet>
    <ForceSet><objects>{forces}</objects></ForceSet>
    <ProbeSet><objects>{probes}</objects></ProbeSet>
  </Model>
</OpenSimDocument>"#
    )
}

const PATH: &str = r#"<GeometryPath><PathPointSet><objects>
  <PathPoint name="p1"><socket_parent_frame>/ground</socket_parent_frame><location>0 0.1 0</location></PathPoint>
  <PathPoint name="p2"><socket_parent_frame>/bodyset/b</socket_parent_frame><location>0 -0.2 0</location></PathPoint>
</objects></PathPointSet></GeometryPath>"#;

#[test]
fn millard_muscle_with_defaults_and_curves() {
    let forces = format!(
        r#"<Millard2012EquilibriumMuscle name="m1">{PATH}
            <max_isometric_force>500</max_isometric_force>
            <fiber_damping>0</fiber_damping>
            <ActiveForceLengthCurve><minimum_value>0.2</minimum_value></ActiveForceLengthCurve>
            <FiberForceLengthCurve>
              <strain_at_one_norm_force>0.6</strain_at_one_norm_force>
              <stiffness_at_one_norm_force></stiffness_at_one_norm_force>
              <curviness></curviness>
            </FiberForceLengthCurve>
            <TendonForceLengthCurve>
              <stiffness_at_one_norm_force>40</stiffness_at_one_norm_force>
              <norm_force_at_toe_end>0.5</norm_force_at_toe_end>
              <curviness>0.4</curviness>
            </TendonForceLengthCurve>
          </Millard2012EquilibriumMuscle>"#
    );
    let d = parse_model(&model(&forces, ""), "m.osim", &ReadOptions { strict: true }).unwrap();
    let Some(ForceDoc::Millard2012EquilibriumMuscle(m)) = d.force("m1") else { panic!("a Millard muscle") };
    assert_eq!(m.max_isometric_force, 500.0);
    assert_eq!((m.optimal_fiber_length, m.tendon_slack_length, m.fiber_damping), (0.1, 0.2, 0.0));
    assert_eq!((m.activation_time_constant, m.deactivation_time_constant), (0.01, 0.04));
    assert_eq!((m.default_activation, m.default_fiber_length, m.min_control), (0.05, None, None));
    assert_eq!(m.active_force_length.minimum_value, 0.2);
    assert_eq!(m.active_force_length.transition_norm_fiber_length, 0.73);
    assert_eq!(m.force_velocity.isometric_slope, 5.0);
    // empty elements count as absent
    assert_eq!(m.fiber_force_length.strain_at_one_norm_force, 0.6);
    assert_eq!((m.fiber_force_length.stiffness_at_one_norm_force, m.fiber_force_length.curviness), (None, None));
    assert_eq!(m.tendon_force_length.stiffness_at_one_norm_force, Some(40.0));
    assert_eq!(m.tendon_force_length.curviness, Some(0.4));
    assert_eq!(d.millard_muscles().count(), 1);
    assert_eq!(d.muscles().count(), 0, "muscles() lists Thelen muscles only");
}

#[test]
fn passive_elements_and_body_actuators() {
    let forces = format!(
        r#"<CoordinateLimitForce name="lim"><coordinate>q</coordinate><upper_limit>45</upper_limit></CoordinateLimitForce>
           <PathSpring name="spring">{PATH}<resting_length>0.2</resting_length><stiffness>100</stiffness><dissipation>0.1</dissipation></PathSpring>
           <TorqueActuator name="t"><bodyA>b</bodyA><bodyB>ground</bodyB><axis>0 0 1</axis></TorqueActuator>
           <PointActuator name="p"><body>b</body><point>0 -0.1 0</point><force_is_global>true</force_is_global></PointActuator>"#
    );
    let d = parse_model(&model(&forces, ""), "m.osim", &ReadOptions { strict: true }).unwrap();
    let Some(ForceDoc::CoordinateLimitForce(l)) = d.force("lim") else { panic!() };
    assert_eq!(
        (l.coordinate.as_str(), l.upper_limit, l.upper_stiffness, l.damping, l.transition),
        ("q", 45.0, 1.0, 0.001, 0.1)
    );
    let Some(ForceDoc::PathSpring(s)) = d.force("spring") else { panic!() };
    assert_eq!((s.resting_length, s.stiffness, s.dissipation, s.path.points.len()), (0.2, 100.0, 0.1, 2));
    let Some(ForceDoc::TorqueActuator(t)) = d.force("t") else { panic!() };
    assert_eq!((t.body_a.as_str(), t.body_b.as_str(), t.torque_is_global, t.optimal_force), ("b", "ground", true, 1.0));
    assert_eq!((t.min_control, t.max_control), (f64::NEG_INFINITY, f64::INFINITY));
    let Some(ForceDoc::PointActuator(p)) = d.force("p") else { panic!() };
    assert_eq!(
        (p.body.as_str(), p.direction, p.force_is_global, p.point_is_global),
        ("b", [1.0, 0.0, 0.0], true, false)
    );
}

#[test]
fn path_spring_without_stiffness_names_the_element() {
    let forces = format!(r#"<PathSpring name="spring">{PATH}<resting_length>0.2</resting_length></PathSpring>"#);
    let e = parse_model(&model(&forces, ""), "m.osim", &ReadOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("m.osim") && msg.contains("PathSpring[@name='spring']/stiffness"), "{msg}");
}

#[test]
fn torque_actuator_with_unknown_body_is_an_error() {
    let forces = r#"<TorqueActuator name="t"><bodyA>nobody</bodyA><bodyB>ground</bodyB></TorqueActuator>"#;
    let e = parse_model(&model(forces, ""), "m.osim", &ReadOptions::default()).unwrap_err();
    assert!(matches!(e, OsimError::UnknownReference { .. }), "{e}");
    assert!(e.to_string().contains("nobody"), "{e}");
}

#[test]
fn umberger_probe_settings_and_muscles() {
    let forces = format!(r#"<Millard2012EquilibriumMuscle name="m1">{PATH}</Millard2012EquilibriumMuscle>"#);
    let probes = r#"<Umberger2010MuscleMetabolicsProbe name="metabolics">
          <basal_rate_on>false</basal_rate_on><aerobic_factor>1.2</aerobic_factor>
          <report_total_metabolics_only>false</report_total_metabolics_only>
          <Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet><objects>
            <Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter name="m1">
              <ratio_slow_twitch_fibers>0.3</ratio_slow_twitch_fibers>
              <use_provided_muscle_mass>true</use_provided_muscle_mass>
              <provided_muscle_mass>0.4</provided_muscle_mass>
            </Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter>
          </objects></Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameterSet>
        </Umberger2010MuscleMetabolicsProbe>"#;
    let d = parse_model(&model(&forces, probes), "m.osim", &ReadOptions { strict: true }).unwrap();
    let [ProbeDoc::Umberger2010(p)] = d.probes.as_slice() else { panic!("one probe") };
    assert!(!p.basal_rate_on && p.shortening_rate_on && !p.report_total_metabolics_only);
    assert_eq!((p.aerobic_factor, p.basal_coefficient, p.gain), (1.2, 1.2, 1.0));
    assert_eq!(p.muscles.len(), 1);
    assert_eq!((p.muscles[0].muscle.as_str(), p.muscles[0].ratio_slow_twitch_fibers), ("m1", 0.3));
    assert_eq!((p.muscles[0].specific_tension, p.muscles[0].provided_muscle_mass), (0.25e6, Some(0.4)));
    // use_provided_muscle_mass without a mass is an error naming the element
    let bad = probes.replace("<provided_muscle_mass>0.4</provided_muscle_mass>", "");
    let e = parse_model(&model(&forces, &bad), "m.osim", &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("provided_muscle_mass"), "{e}");
}

#[test]
fn other_muscles_and_contact_forces_are_warnings_not_silent() {
    let forces = format!(
        r#"<Schutte1993Muscle_Deprecated name="old">{PATH}</Schutte1993Muscle_Deprecated>
           <RigidTendonMuscle name="rigid">{PATH}</RigidTendonMuscle>
           <HuntCrossleyForce name="foot_contact" />
           <McKibbenActuator name="pneumatic" />"#
    );
    let text = model(&forces, r#"<JointInternalPowerProbe name="power" />"#);
    let d = parse_model(&text, "m.osim", &ReadOptions::default()).unwrap();
    assert!(d.forces.is_empty());
    let msgs: Vec<&str> = d.diagnostics.iter().map(|x| x.message.as_str()).collect();
    let has = |s: &str| msgs.iter().any(|m| m.contains(s));
    assert!(has("unsupported muscle model Schutte1993Muscle_Deprecated 'old'"), "{msgs:?}");
    assert!(has("unsupported muscle model RigidTendonMuscle 'rigid'"), "{msgs:?}");
    assert!(has("unsupported contact force HuntCrossleyForce 'foot_contact'"), "{msgs:?}");
    assert!(has("unsupported force type McKibbenActuator 'pneumatic'"), "{msgs:?}");
    assert!(has("unsupported probe JointInternalPowerProbe 'power'"), "{msgs:?}");
    assert!(d.diagnostics.iter().all(|x| x.severity == Severity::Warning && x.line > 0));
    // strict reading refuses
    let e = parse_model(&text, "m.osim", &ReadOptions { strict: true }).unwrap_err();
    assert!(matches!(e, OsimError::Strict { .. }), "{e}");
}
