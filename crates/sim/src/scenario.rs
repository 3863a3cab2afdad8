//! One closed-loop simulation described by a TOML file (`exoloop run SCENARIO.toml`). Every key is
//! optional, with the paper's value as default (paper-platform.md); an unknown key, a wrong type or
//! an out-of-range value is an error that names the key and what is allowed. See
//! `examples/*.toml` for annotated scenarios.

use crate::closed_loop::{ActivationInversion, ClosedLoop, LoopError, LoopSettings, Tracked};
use crate::reference::{MinimumJerk, SplineTrajectory, TrajectorySource};
use exo_device::{
    CableDesign, DeviceController, Exosuit, ExosuitDesign, GravityCompensation, NoAssistance, PdAssist,
    ScaledGravityCompensation,
};
use exo_msk::Model;
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A whole scenario.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// A name for the outputs (file stem).
    pub name: String,
    /// The human model.
    pub model: ModelSection,
    /// The reference motion.
    pub reference: ReferenceSection,
    /// The muscle command generator and integrator.
    #[serde(rename = "loop")]
    pub loop_: LoopSection,
    /// The exosuit.
    pub suit: SuitSection,
    /// The device controller.
    pub controller: ControllerSection,
    /// What to write.
    pub output: OutputSection,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "scenario".into(),
            model: ModelSection::default(),
            reference: ReferenceSection::default(),
            loop_: LoopSection::default(),
            suit: SuitSection::default(),
            controller: ControllerSection::default(),
            output: OutputSection::default(),
        }
    }
}

/// `[model]`: which model, locks and loads.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ModelSection {
    /// `builtin:arm26` or an .osim path (relative to the scenario file).
    pub source: String,
    /// Locked coordinates and their values (rad or m): `lock = { r_shoulder_elev = 0.0 }`.
    pub lock: BTreeMap<String, f64>,
    /// Hand load, kg (a point mass on `load_body` at `load_location_m`).
    pub load_kg: f64,
    /// Body carrying the load.
    pub load_body: String,
    /// Load location in that body's frame, m (paper: 0.35 m along the forearm).
    pub load_location_m: [f64; 3],
}

impl Default for ModelSection {
    fn default() -> Self {
        Self {
            source: "builtin:arm26".into(),
            lock: BTreeMap::from([("r_shoulder_elev".to_string(), 0.0)]),
            load_kg: 0.0,
            load_body: "r_ulna_radius_hand".into(),
            load_location_m: [0.0, -0.35, 0.0],
        }
    }
}

/// `[reference]`: the intended motion of one coordinate.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceSection {
    /// The tracked coordinate.
    pub coordinate: String,
    /// `minimum_jerk` or `file`.
    pub kind: String,
    /// Minimum jerk: start, rad.
    pub start_rad: f64,
    /// Minimum jerk: end, rad (paper: 1.57).
    pub end_rad: f64,
    /// Minimum jerk: duration, s (paper: 1 fast, 2 slow).
    pub duration_s: f64,
    /// File: a CSV/.mot/.sto with `time` and the coordinate's column (relative to the scenario).
    pub file: Option<PathBuf>,
}

impl Default for ReferenceSection {
    fn default() -> Self {
        Self {
            coordinate: "r_elbow_flex".into(),
            kind: "minimum_jerk".into(),
            start_rad: 0.0,
            end_rad: 1.57,
            duration_s: 1.0,
            file: None,
        }
    }
}

/// `[loop]`: gains, control step, activation bounds, integrator.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct LoopSection {
    /// kp, s⁻² (900).
    pub kp: f64,
    /// kv, s⁻¹ (60).
    pub kv: f64,
    /// Control step, s (1/120).
    pub control_step_s: f64,
    /// Lower activation bound (0.01).
    pub min_activation: f64,
    /// Upper activation bound (1).
    pub max_activation: f64,
    /// `exact` or `euler`.
    pub activation_inversion: String,
    /// Runge-Kutta-Merson accuracy (1e-8).
    pub integrator_accuracy: f64,
}

impl Default for LoopSection {
    fn default() -> Self {
        let d = LoopSettings::default();
        Self {
            kp: d.kp,
            kv: d.kv,
            control_step_s: d.control_step_s,
            min_activation: d.min_activation,
            max_activation: d.max_activation,
            activation_inversion: "exact".into(),
            integrator_accuracy: d.integrator_accuracy,
        }
    }
}

/// `[suit]`: the cable-driven exosuit (Table 1 of the paper by default).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SuitSection {
    /// Whether the suit is worn (false = unassisted, no cables).
    pub enabled: bool,
    /// Upper-arm strap body.
    pub arm_body: String,
    /// Forearm strap body.
    pub forearm_body: String,
    /// Assisted coordinate.
    pub coordinate: String,
    /// Joint centre in the arm body frame, m.
    pub joint_centre_in_arm_m: [f64; 3],
    /// Joint centre in the forearm body frame, m.
    pub joint_centre_in_forearm_m: [f64; 3],
    /// Flexor anchor on the arm strap, from the joint centre, arm frame, m.
    pub flexor_arm_offset_m: [f64; 3],
    /// Flexor anchor on the forearm strap, from the joint centre, forearm frame, m.
    pub flexor_forearm_offset_m: [f64; 3],
    /// Extensor anchor on the arm strap, m.
    pub extensor_arm_offset_m: [f64; 3],
    /// Extensor anchor on the forearm strap, m.
    pub extensor_forearm_offset_m: [f64; 3],
    /// No tension when a cable's moment arm is below this, m (1e-4).
    pub min_moment_arm_m: f64,
}

impl Default for SuitSection {
    fn default() -> Self {
        let d = ExosuitDesign::arm26();
        let v = |x: Vector3<f64>| [x.x, x.y, x.z];
        Self {
            enabled: true,
            arm_body: d.arm_body.clone(),
            forearm_body: d.forearm_body.clone(),
            coordinate: d.assisted_coordinate.clone(),
            joint_centre_in_arm_m: v(d.joint_centre_in_arm_body_m),
            joint_centre_in_forearm_m: v(d.joint_centre_in_forearm_body_m),
            flexor_arm_offset_m: v(d.flexor.arm_offset_from_joint_centre_m),
            flexor_forearm_offset_m: v(d.flexor.forearm_offset_from_joint_centre_m),
            extensor_arm_offset_m: v(d.extensor.arm_offset_from_joint_centre_m),
            extensor_forearm_offset_m: v(d.extensor.forearm_offset_from_joint_centre_m),
            min_moment_arm_m: d.min_moment_arm_m,
        }
    }
}

/// `[controller]`: the device controller and its own parameter estimates.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSection {
    /// `gravity_compensation` (paper eq. 9), `scaled_gravity_compensation`, `pd` or `none`.
    pub kind: String,
    /// Forearm mass estimate m, kg (1.53).
    pub forearm_mass_kg: f64,
    /// Forearm COM distance l_c, m (0.18).
    pub forearm_com_m: f64,
    /// Load estimate M, kg (default: the model's load).
    pub load_mass_kg: Option<f64>,
    /// Load distance l_l, m (0.35).
    pub load_distance_m: f64,
    /// g, m/s² (9.80665).
    pub g_m_per_s2: f64,
    /// Gain of `scaled_gravity_compensation` (1).
    pub gain: f64,
    /// `pd`: stiffness, N m/rad.
    pub kp_n_m_per_rad: f64,
    /// `pd`: damping, N m s/rad.
    pub kd_n_m_s_per_rad: f64,
}

impl Default for ControllerSection {
    fn default() -> Self {
        let g = GravityCompensation::paper(0.0);
        Self {
            kind: "gravity_compensation".into(),
            forearm_mass_kg: g.forearm_mass_kg,
            forearm_com_m: g.forearm_com_m,
            load_mass_kg: None,
            load_distance_m: g.load_distance_m,
            g_m_per_s2: g.g_m_per_s2,
            gain: 1.0,
            kp_n_m_per_rad: 20.0,
            kd_n_m_s_per_rad: 1.0,
        }
    }
}

/// `[output]`: which files `exoloop run` writes into its `--out` folder.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSection {
    /// Any of `csv` (the per-sample table), `sto` (the same as OpenSim Storage), `json` (tracking
    /// error, infeasible steps, timing). Default all three.
    pub formats: Vec<String>,
}

impl Default for OutputSection {
    fn default() -> Self {
        Self { formats: vec!["csv".into(), "sto".into(), "json".into()] }
    }
}

impl OutputSection {
    /// Whether `format` is requested.
    pub fn wants(&self, format: &str) -> bool {
        self.formats.iter().any(|f| f == format)
    }
}

/// Why a scenario could not be read or built.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: {message}")]
    Io {
        /// File.
        file: String,
        /// What happened.
        message: String,
    },
    /// The TOML is malformed or has an unknown key or a wrong type.
    #[error("{file}: {message}")]
    Parse {
        /// File.
        file: String,
        /// toml's message (names the key, line and what is allowed).
        message: String,
    },
    /// A key has a value that is not allowed.
    #[error("{file}: key `{key}`: {message}")]
    Value {
        /// File.
        file: String,
        /// Dotted key.
        key: String,
        /// What is allowed.
        message: String,
    },
    /// The model could not be loaded.
    #[error("{file}: key `model.source`: {message}")]
    Model {
        /// File.
        file: String,
        /// What happened.
        message: String,
    },
    /// The loop could not be built.
    #[error("{0}")]
    Loop(#[from] LoopError),
}

impl Scenario {
    /// Parses TOML text (`file` names it in errors).
    pub fn from_toml(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let s: Scenario =
            toml::from_str(text).map_err(|e| ScenarioError::Parse { file: file.into(), message: e.to_string() })?;
        s.validate(file)?;
        Ok(s)
    }

    /// Reads a scenario file.
    pub fn read(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::Io { file: file.clone(), message: e.to_string() })?;
        Self::from_toml(&text, &file)
    }

    fn validate(&self, file: &str) -> Result<(), ScenarioError> {
        let bad =
            |key: &str, message: String| Err(ScenarioError::Value { file: file.into(), key: key.into(), message });
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !(self.model.load_kg >= 0.0 && self.model.load_kg.is_finite()) {
            return bad("model.load_kg", format!("expected a mass >= 0 kg, found {}", self.model.load_kg));
        }
        match self.reference.kind.as_str() {
            "minimum_jerk" => {
                if !positive(self.reference.duration_s) {
                    return bad(
                        "reference.duration_s",
                        format!("expected a time > 0 s, found {}", self.reference.duration_s),
                    );
                }
            }
            "file" => {
                if self.reference.file.is_none() {
                    return bad("reference.file", "required when reference.kind = \"file\"".into());
                }
            }
            other => return bad("reference.kind", format!("expected \"minimum_jerk\" or \"file\", found \"{other}\"")),
        }
        let l = &self.loop_;
        if !(positive(l.control_step_s) && l.control_step_s <= 0.1) {
            return bad("loop.control_step_s", format!("expected 0 < h <= 0.1 s, found {}", l.control_step_s));
        }
        if !(l.kp >= 0.0 && l.kp.is_finite()) {
            return bad("loop.kp", format!("expected a gain >= 0, found {}", l.kp));
        }
        if !(l.kv >= 0.0 && l.kv.is_finite()) {
            return bad("loop.kv", format!("expected a gain >= 0, found {}", l.kv));
        }
        if !(l.min_activation >= 0.0 && l.min_activation < l.max_activation && l.max_activation <= 1.0) {
            return bad(
                "loop.min_activation",
                format!("expected 0 <= min < max <= 1, found [{}, {}]", l.min_activation, l.max_activation),
            );
        }
        if !matches!(l.activation_inversion.as_str(), "exact" | "euler") {
            return bad(
                "loop.activation_inversion",
                format!("expected \"exact\" or \"euler\", found \"{}\"", l.activation_inversion),
            );
        }
        if !(l.integrator_accuracy > 0.0 && l.integrator_accuracy < 1.0) {
            return bad(
                "loop.integrator_accuracy",
                format!("expected a value in (0, 1), found {}", l.integrator_accuracy),
            );
        }
        if !matches!(
            self.controller.kind.as_str(),
            "gravity_compensation" | "scaled_gravity_compensation" | "pd" | "none"
        ) {
            return bad(
                "controller.kind",
                format!(
                    "expected \"gravity_compensation\", \"scaled_gravity_compensation\", \"pd\" or \"none\", found \"{}\"",
                    self.controller.kind
                ),
            );
        }
        for (k, v) in [
            ("controller.forearm_mass_kg", self.controller.forearm_mass_kg),
            ("controller.forearm_com_m", self.controller.forearm_com_m),
            ("controller.load_distance_m", self.controller.load_distance_m),
            ("controller.g_m_per_s2", self.controller.g_m_per_s2),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return bad(k, format!("expected a value >= 0, found {v}"));
            }
        }
        if let Some(f) = self.output.formats.iter().find(|f| !matches!(f.as_str(), "csv" | "sto" | "json")) {
            return bad("output.formats", format!("expected any of \"csv\", \"sto\", \"json\", found \"{f}\""));
        }
        if self.name.is_empty() || self.name.contains(['/', '\\']) {
            return bad("name", format!("expected a file stem without folders, found \"{}\"", self.name));
        }
        if self.suit.min_moment_arm_m.is_nan() || self.suit.min_moment_arm_m < 0.0 {
            return bad("suit.min_moment_arm_m", format!("expected >= 0 m, found {}", self.suit.min_moment_arm_m));
        }
        Ok(())
    }

    /// The paper's condition: speed by duration (1 s fast, 2 s slow), hand load, assisted or not.
    pub fn paper(duration_s: f64, load_kg: f64, assisted: bool) -> Scenario {
        let mut s = Scenario::default();
        s.reference.duration_s = duration_s;
        s.model.load_kg = load_kg;
        s.suit.enabled = assisted;
        s
    }

    /// Builds the loop (model loaded and adjusted, suit installed, controller made). `base` is
    /// the folder relative paths are resolved against; `model` a pre-loaded model to use instead
    /// of `model.source` (the study loads arm26 once).
    pub fn build(&self, base: &Path, model: Option<Model>, file: &str) -> Result<ClosedLoop, ScenarioError> {
        let value = |key: &str, message: String| ScenarioError::Value { file: file.into(), key: key.into(), message };
        let mut model = match model {
            Some(m) => m,
            None => load_model(&self.model.source, base)
                .map_err(|message| ScenarioError::Model { file: file.into(), message })?,
        };
        for (name, v) in &self.model.lock {
            let c = model.names.coordinate(name).ok_or_else(|| {
                value(
                    &format!("model.lock.{name}"),
                    format!("no such coordinate (the model has: {})", model.names.coordinates.join(", ")),
                )
            })?;
            model.lock_coordinate(c, Some(*v));
        }
        if self.model.load_kg > 0.0 {
            let b = model.names.body(&self.model.load_body).ok_or_else(|| {
                value("model.load_body", format!("no such body (the model has: {})", model.names.bodies.join(", ")))
            })?;
            model.add_point_mass(b, self.model.load_kg, Vector3::from(self.model.load_location_m));
        }
        let suit = if self.suit.enabled {
            let s = &self.suit;
            let design = ExosuitDesign {
                arm_body: s.arm_body.clone(),
                forearm_body: s.forearm_body.clone(),
                assisted_coordinate: s.coordinate.clone(),
                joint_centre_in_arm_body_m: Vector3::from(s.joint_centre_in_arm_m),
                joint_centre_in_forearm_body_m: Vector3::from(s.joint_centre_in_forearm_m),
                flexor: CableDesign {
                    name: "exo_flexor".into(),
                    arm_offset_from_joint_centre_m: Vector3::from(s.flexor_arm_offset_m),
                    forearm_offset_from_joint_centre_m: Vector3::from(s.flexor_forearm_offset_m),
                },
                extensor: CableDesign {
                    name: "exo_extensor".into(),
                    arm_offset_from_joint_centre_m: Vector3::from(s.extensor_arm_offset_m),
                    forearm_offset_from_joint_centre_m: Vector3::from(s.extensor_forearm_offset_m),
                },
                optimal_force_n: 1.0,
                min_moment_arm_m: s.min_moment_arm_m,
            };
            Some(Exosuit::install(&mut model, &design).map_err(|e| value("suit", e.to_string()))?)
        } else {
            None
        };
        let c = &self.controller;
        let gc = GravityCompensation {
            forearm_mass_kg: c.forearm_mass_kg,
            forearm_com_m: c.forearm_com_m,
            load_mass_kg: c.load_mass_kg.unwrap_or(self.model.load_kg),
            load_distance_m: c.load_distance_m,
            g_m_per_s2: c.g_m_per_s2,
        };
        let controller: Box<dyn DeviceController> = match c.kind.as_str() {
            "gravity_compensation" => Box::new(gc),
            "scaled_gravity_compensation" => Box::new(ScaledGravityCompensation { gravity: gc, gain: c.gain }),
            "pd" => Box::new(PdAssist { kp_n_m_per_rad: c.kp_n_m_per_rad, kd_n_m_s_per_rad: c.kd_n_m_s_per_rad }),
            _ => Box::new(NoAssistance),
        };
        let coord = model.names.coordinate(&self.reference.coordinate).ok_or_else(|| {
            value(
                "reference.coordinate",
                format!("no such coordinate (the model has: {})", model.names.coordinates.join(", ")),
            )
        })?;
        let reference: Box<dyn TrajectorySource> = match self.reference.kind.as_str() {
            "file" => {
                let f = self.reference.file.clone().unwrap_or_default();
                let path = if f.is_absolute() { f } else { base.join(f) };
                let table = exo_osim::read_table(&path).map_err(|e| value("reference.file", e.to_string()))?;
                let tc = table
                    .column("time")
                    .ok_or_else(|| value("reference.file", format!("{}: no `time` column", path.display())))?;
                let qc = table.column(&self.reference.coordinate).ok_or_else(|| {
                    value("reference.file", format!("{}: no `{}` column", path.display(), self.reference.coordinate))
                })?;
                let deg = table.in_degrees;
                let t: Vec<f64> = table.rows.iter().map(|r| r[tc]).collect();
                let q: Vec<f64> = table.rows.iter().map(|r| if deg { r[qc].to_radians() } else { r[qc] }).collect();
                Box::new(SplineTrajectory::new(&t, &q).map_err(|e| value("reference.file", e.to_string()))?)
            }
            _ => Box::new(MinimumJerk {
                q0: self.reference.start_rad,
                q1: self.reference.end_rad,
                duration_s: self.reference.duration_s,
            }),
        };
        let settings = LoopSettings {
            kp: self.loop_.kp,
            kv: self.loop_.kv,
            control_step_s: self.loop_.control_step_s,
            min_activation: self.loop_.min_activation,
            max_activation: self.loop_.max_activation,
            activation_inversion: if self.loop_.activation_inversion == "euler" {
                ActivationInversion::Euler
            } else {
                ActivationInversion::Exact
            },
            integrator_accuracy: self.loop_.integrator_accuracy,
            ..LoopSettings::default()
        };
        Ok(ClosedLoop::new(model, settings, vec![Tracked { coordinate: coord, reference }], suit, controller)?)
    }
}

/// Loads `builtin:arm26` or an .osim file (relative to `base`).
pub fn load_model(source: &str, base: &Path) -> Result<Model, String> {
    if source == "builtin:arm26" {
        return Model::from_document(&exo_msk::model::arm26_document()).map_err(|e| e.to_string());
    }
    let p = Path::new(source);
    let path = if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
    let doc = exo_osim::read_model(&path, &Default::default()).map_err(|e| e.to_string())?;
    Model::from_document(&doc).map_err(|e| e.to_string())
}
