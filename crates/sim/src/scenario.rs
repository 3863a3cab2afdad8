//! One closed-loop simulation described as data (`exoloop run SCENARIO.toml`). A scenario
//! deserialises into typed sections (tagged enums for every kind), every key optional with the
//! paper's value as default (paper-platform.md). [`Scenario::validate`] is the one place values are
//! checked; [`Scenario::resolve`] fills every default that depends on the model (muscle groups,
//! the reaction joint, the controller's load estimate, the run's duration) so that the resolved
//! scenario can be printed, hashed, sent to another process and run again with identical outputs.
//! An unknown key, a wrong type or a bad value is an error naming the key. See `examples/*.toml`.

use crate::closed_loop::{ActivationInversion, ClosedLoop, LoopError, LoopSettings, Tracked};
use crate::probe::MuscleGroup;
use crate::reference::{Constant, MinimumJerk, SplineTrajectory, TrajectorySource};
use exo_device::sensors::SensorSpec;
use exo_device::transmission::TransmissionSpec;
use exo_device::{
    CableDesign, CableSuit, Device, DeviceController, Exosuit, ExosuitDesign, ExternalController, GravityCompensation,
    Impedance, MyoelectricFraction, NoAssistance, PdAssist, ScaledGravityCompensation,
};
use exo_msk::Model;
use nalgebra::Vector3;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A whole scenario.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// A name for the outputs (file stem).
    pub name: String,
    /// The human model.
    pub model: ModelSection,
    /// The reference motion of each tracked coordinate: `[reference]` for one, `[[reference]]`
    /// for several (every free coordinate needs one).
    #[serde(serialize_with = "serialize_tracks", deserialize_with = "deserialize_tracks")]
    pub reference: Vec<TrackSection>,
    /// The muscle command generator and integrator.
    #[serde(rename = "loop")]
    pub loop_: LoopSection,
    /// Muscle groups whose mean activation is recorded (`<name>_activation`); absent = arm26's
    /// (`flexor` = BIClong, BICshort, BRA; `biceps` = BIClong, BICshort) when the model has
    /// those muscles, else none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub group: Option<Vec<GroupSection>>,
    /// Per-step analyses.
    pub analysis: AnalysisSection,
    /// The exosuit.
    pub suit: SuitSection,
    /// The device controller (`kind` defaults to `gravity_compensation`).
    #[serde(deserialize_with = "deserialize_controller")]
    pub controller: ControllerSection,
    /// What to write.
    pub output: OutputSection,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "scenario".into(),
            model: ModelSection::default(),
            reference: vec![TrackSection::default()],
            loop_: LoopSection::default(),
            group: None,
            analysis: AnalysisSection::default(),
            suit: SuitSection::default(),
            controller: ControllerSection::default(),
            output: OutputSection::default(),
        }
    }
}

/// `[model]`: which model, locks and loads.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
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

/// How a tracked coordinate's reference moves (`kind`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// Minimum jerk from `start_rad` to `end_rad` over `duration_s` (Flash & Hogan 1985).
    MinimumJerk {
        /// Start value, rad (m for a translational coordinate; default 0).
        #[serde(default)]
        start_rad: f64,
        /// End value, rad (or m; default 1.57, the paper's).
        #[serde(default = "default_end_rad")]
        end_rad: f64,
        /// Duration, s (paper: 1 fast, 2 slow).
        #[serde(default = "default_duration_s")]
        duration_s: f64,
    },
    /// A column of a CSV/.mot/.sto file with `time`, interpolated by a quintic spline.
    File {
        /// The file (relative to the scenario).
        file: Option<PathBuf>,
        /// Its column (default: the coordinate's name); degrees when the file says `inDegrees=yes`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        column: Option<String>,
    },
    /// Held at `value_rad` (rad or m) for `duration_s`.
    Constant {
        /// The value.
        #[serde(default)]
        value_rad: f64,
        /// Duration, s.
        #[serde(default = "default_duration_s")]
        duration_s: f64,
    },
    /// Driven by a brain-computer interface: a recorded EEG streamed through the online
    /// intention detector, each detection starting a minimum-jerk movement to its class's target
    /// (exo-bci's `BciSpec`: `file`, `channels`, decoder settings, `train_file` /
    /// `train_until_s` / `train_trials`, detector settings, `targets`, `latency_s`, ...). The run
    /// lasts the recording unless `loop.duration_s` is set.
    Bci(Box<exo_bci::config::BciSpec>),
}

fn default_end_rad() -> f64 {
    1.57
}
fn default_duration_s() -> f64 {
    1.0
}

impl Default for Motion {
    fn default() -> Self {
        Motion::MinimumJerk { start_rad: 0.0, end_rad: default_end_rad(), duration_s: default_duration_s() }
    }
}

/// `[reference]`: one tracked coordinate, its motion and (optionally) its own gains.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TrackSection {
    /// The tracked coordinate (default `r_elbow_flex`).
    pub coordinate: String,
    /// Its position gain kp, s⁻² (default `loop.kp`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp: Option<f64>,
    /// Its velocity gain kv, s⁻¹ (default `loop.kv`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kv: Option<f64>,
    /// The motion (`kind` and its keys; default minimum jerk 0 -> 1.57 rad over 1 s).
    #[serde(flatten)]
    pub motion: Motion,
}

impl Default for TrackSection {
    fn default() -> Self {
        Self { coordinate: "r_elbow_flex".into(), kp: None, kv: None, motion: Motion::default() }
    }
}

/// Takes an optional key out of a table, deserialised as `T`.
fn take<'de, T: Deserialize<'de>, E: serde::de::Error>(
    t: &mut toml::Table,
    key: &str,
    section: &str,
) -> Result<Option<T>, E> {
    match t.remove(key) {
        None => Ok(None),
        Some(v) => T::deserialize(v).map(Some).map_err(|e| E::custom(format!("{section}.{key}: {e}"))),
    }
}

/// Deserialises an internally tagged enum whose `kind` may be left out (`default_kind`).
fn tagged<'de, T: Deserialize<'de>, E: serde::de::Error>(
    mut t: toml::Table,
    default_kind: &str,
    section: &str,
) -> Result<T, E> {
    if !t.contains_key("kind") {
        t.insert("kind".into(), toml::Value::String(default_kind.into()));
    }
    T::deserialize(toml::Value::Table(t)).map_err(|e| E::custom(format!("{section}: {e}")))
}

impl<'de> Deserialize<'de> for TrackSection {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut t = toml::Table::deserialize(d)?;
        let coordinate = take::<String, _>(&mut t, "coordinate", "reference")?.unwrap_or_else(|| "r_elbow_flex".into());
        let kp = take(&mut t, "kp", "reference")?;
        let kv = take(&mut t, "kv", "reference")?;
        let motion = tagged(t, "minimum_jerk", "reference")?;
        Ok(Self { coordinate, kp, kv, motion })
    }
}

fn serialize_tracks<S: Serializer>(v: &[TrackSection], s: S) -> Result<S::Ok, S::Error> {
    if v.len() == 1 { v[0].serialize(s) } else { v.serialize(s) }
}

fn deserialize_tracks<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<TrackSection>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        Many(Vec<toml::Table>),
        One(toml::Table),
    }
    let tables = match OneOrMany::deserialize(d)? {
        OneOrMany::One(t) => vec![t],
        OneOrMany::Many(v) => v,
    };
    tables.into_iter().map(|t| TrackSection::deserialize(toml::Value::Table(t)).map_err(D::Error::custom)).collect()
}

/// `[loop]`: gains, control step, activation bounds, integrator.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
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
    pub activation_inversion: ActivationInversion,
    /// Runge-Kutta-Merson accuracy (1e-8).
    pub integrator_accuracy: f64,
    /// Duration of the run, s (default: the longest reference's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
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
            activation_inversion: d.activation_inversion,
            integrator_accuracy: d.integrator_accuracy,
            duration_s: None,
        }
    }
}

/// `[[group]]`: a named set of muscles.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GroupSection {
    /// Group name (the column is `<name>_activation`).
    pub name: String,
    /// Its muscles, by name.
    pub muscles: Vec<String>,
}

/// `[analysis]`: what is analysed at every sample.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct AnalysisSection {
    /// The joint whose reaction force is recorded (`joint_reaction_force`); default: the joint of
    /// the first tracked coordinate (arm26: `r_elbow`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reaction_joint: Option<String>,
}

/// `[suit]`: the cable-driven exosuit (Table 1 of the paper by default).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SuitSection {
    /// Whether the suit is worn (false = unassisted: no cables, zero device outputs).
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
    /// The cables' transmission: `"ideal"` (the tension asked for appears at the anchors at once,
    /// the default), `"realistic"` (the published figures of [`TransmissionSpec::realistic`]), or
    /// a table `[suit.transmission]` of its parameters (kind "realistic" unless given).
    #[serde(serialize_with = "serialize_transmission", deserialize_with = "deserialize_transmission")]
    pub transmission: Transmission,
    /// What the controller measures: `"ideal"` (the default), `"realistic"`
    /// ([`SensorSpec::realistic`]), or a table `[suit.sensors]` of its channels.
    #[serde(serialize_with = "serialize_sensors", deserialize_with = "deserialize_sensors")]
    pub sensors: SensorSpec,
}

/// The cables' transmission of a suit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transmission {
    /// The tension asked for appears at the anchors at once.
    Ideal,
    /// Motor, sheath, stretch, slack, tension loop, delay.
    Realistic(TransmissionSpec),
}

fn serialize_transmission<S: Serializer>(t: &Transmission, s: S) -> Result<S::Ok, S::Error> {
    match t {
        Transmission::Ideal => s.serialize_str("ideal"),
        Transmission::Realistic(spec) => {
            #[derive(Serialize)]
            struct Tagged<'a> {
                kind: &'static str,
                #[serde(flatten)]
                spec: &'a TransmissionSpec,
            }
            Tagged { kind: "realistic", spec }.serialize(s)
        }
    }
}

fn deserialize_transmission<'de, D: Deserializer<'de>>(d: D) -> Result<Transmission, D::Error> {
    match toml::Value::deserialize(d)? {
        toml::Value::String(k) => match k.as_str() {
            "ideal" => Ok(Transmission::Ideal),
            "realistic" => Ok(Transmission::Realistic(TransmissionSpec::realistic())),
            other => Err(D::Error::custom(format!(
                "suit.transmission: expected \"ideal\", \"realistic\" or a table of parameters, found \"{other}\""
            ))),
        },
        toml::Value::Table(mut t) => {
            let kind = match t.remove("kind") {
                None => "realistic".to_string(),
                Some(toml::Value::String(k)) => k,
                Some(v) => {
                    return Err(D::Error::custom(format!("suit.transmission.kind: expected a string, found {v}")));
                }
            };
            match kind.as_str() {
                "ideal" if t.is_empty() => Ok(Transmission::Ideal),
                "ideal" => Err(D::Error::custom("suit.transmission: an ideal transmission has no parameters")),
                "realistic" => TransmissionSpec::deserialize(toml::Value::Table(t))
                    .map(Transmission::Realistic)
                    .map_err(|e| D::Error::custom(format!("suit.transmission: {e}"))),
                other => Err(D::Error::custom(format!(
                    "suit.transmission.kind: expected \"ideal\" or \"realistic\", found \"{other}\""
                ))),
            }
        }
        v => Err(D::Error::custom(format!("suit.transmission: expected a string or a table, found {v}"))),
    }
}

fn serialize_sensors<S: Serializer>(t: &SensorSpec, s: S) -> Result<S::Ok, S::Error> {
    if *t == SensorSpec::default() { s.serialize_str("ideal") } else { t.serialize(s) }
}

fn deserialize_sensors<'de, D: Deserializer<'de>>(d: D) -> Result<SensorSpec, D::Error> {
    match toml::Value::deserialize(d)? {
        toml::Value::String(k) => match k.as_str() {
            "ideal" => Ok(SensorSpec::default()),
            "realistic" => Ok(SensorSpec::realistic()),
            other => Err(D::Error::custom(format!(
                "suit.sensors: expected \"ideal\", \"realistic\" or a table of channels, found \"{other}\""
            ))),
        },
        v @ toml::Value::Table(_) => {
            SensorSpec::deserialize(v).map_err(|e| D::Error::custom(format!("suit.sensors: {e}")))
        }
        v => Err(D::Error::custom(format!("suit.sensors: expected a string or a table, found {v}"))),
    }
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
            transmission: Transmission::Ideal,
            sensors: SensorSpec::default(),
        }
    }
}

/// The gravity-compensation controller's own estimates of the arm (Table 1 of the paper).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GravityEstimates {
    /// Forearm mass estimate m, kg (1.53).
    pub forearm_mass_kg: f64,
    /// Forearm COM distance l_c, m (0.18).
    pub forearm_com_m: f64,
    /// Load estimate M, kg (default: the model's load).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_mass_kg: Option<f64>,
    /// Load distance l_l, m (0.35).
    pub load_distance_m: f64,
    /// g, m/s² (9.80665).
    pub g_m_per_s2: f64,
}

impl Default for GravityEstimates {
    fn default() -> Self {
        let g = GravityCompensation::paper(0.0);
        Self {
            forearm_mass_kg: g.forearm_mass_kg,
            forearm_com_m: g.forearm_com_m,
            load_mass_kg: None,
            load_distance_m: g.load_distance_m,
            g_m_per_s2: g.g_m_per_s2,
        }
    }
}

impl GravityEstimates {
    fn controller(&self, model_load_kg: f64) -> GravityCompensation {
        GravityCompensation {
            forearm_mass_kg: self.forearm_mass_kg,
            forearm_com_m: self.forearm_com_m,
            load_mass_kg: self.load_mass_kg.unwrap_or(model_load_kg),
            load_distance_m: self.load_distance_m,
            g_m_per_s2: self.g_m_per_s2,
        }
    }
}

/// `scaled_gravity_compensation`: the estimates and a gain.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ScaledGravity {
    /// Forearm mass estimate m, kg (1.53).
    pub forearm_mass_kg: f64,
    /// Forearm COM distance l_c, m (0.18).
    pub forearm_com_m: f64,
    /// Load estimate M, kg (default: the model's load).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_mass_kg: Option<f64>,
    /// Load distance l_l, m (0.35).
    pub load_distance_m: f64,
    /// g, m/s² (9.80665).
    pub g_m_per_s2: f64,
    /// The gain (1 = full gravity compensation).
    pub gain: f64,
}

impl Default for ScaledGravity {
    fn default() -> Self {
        let g = GravityEstimates::default();
        Self {
            forearm_mass_kg: g.forearm_mass_kg,
            forearm_com_m: g.forearm_com_m,
            load_mass_kg: None,
            load_distance_m: g.load_distance_m,
            g_m_per_s2: g.g_m_per_s2,
            gain: 1.0,
        }
    }
}

impl ScaledGravity {
    fn estimates(&self) -> GravityEstimates {
        GravityEstimates {
            forearm_mass_kg: self.forearm_mass_kg,
            forearm_com_m: self.forearm_com_m,
            load_mass_kg: self.load_mass_kg,
            load_distance_m: self.load_distance_m,
            g_m_per_s2: self.g_m_per_s2,
        }
    }
}

/// `pd`: proportional-derivative assistance about the reference.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PdGains {
    /// Stiffness, N m/rad (20).
    pub kp_n_m_per_rad: f64,
    /// Damping, N m s/rad (1).
    pub kd_n_m_s_per_rad: f64,
}

impl Default for PdGains {
    fn default() -> Self {
        Self { kp_n_m_per_rad: 20.0, kd_n_m_s_per_rad: 1.0 }
    }
}

/// `impedance`: a virtual spring-damper about the reference.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ImpedanceParams {
    /// Stiffness, N m/rad (0).
    pub stiffness_n_m_per_rad: f64,
    /// Damping, N m s/rad (0).
    pub damping_n_m_s_per_rad: f64,
    /// Constant offset, N m (0).
    pub offset_n_m: f64,
}

/// `myoelectric_fraction`: a fraction of the biological moment estimated from activations.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MyoelectricParams {
    /// The fraction supplied (0.5).
    pub gain: f64,
    /// Estimation delay, s (0.05).
    pub delay_s: f64,
    /// Relative noise of the estimate (0.1).
    pub noise_relative: f64,
    /// Noise seed (1).
    pub seed: u64,
}

impl Default for MyoelectricParams {
    fn default() -> Self {
        Self { gain: 0.5, delay_s: 0.05, noise_relative: 0.1, seed: 1 }
    }
}

/// `external`: a controller process (see `exo_device::external`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ExternalParams {
    /// Program and arguments, run in the scenario's folder, e.g. `["python3", "ctl.py"]`.
    pub command: Vec<String>,
    /// Longest wait for one answer, s (10).
    pub timeout_s: f64,
}

impl Default for ExternalParams {
    fn default() -> Self {
        Self { command: Vec::new(), timeout_s: 10.0 }
    }
}

/// `[controller]`: the device controller (`kind`) and its parameters.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerSection {
    /// The paper's eq. 9 (default).
    GravityCompensation(GravityEstimates),
    /// A fraction of eq. 9.
    ScaledGravityCompensation(ScaledGravity),
    /// PD tracking assistance.
    Pd(PdGains),
    /// A virtual spring-damper about the reference.
    Impedance(ImpedanceParams),
    /// A fraction of the biological moment, estimated from the activations with delay and noise.
    MyoelectricFraction(MyoelectricParams),
    /// A process speaking JSON lines.
    External(ExternalParams),
    /// No assistance (the cables stay slack).
    None,
}

impl Default for ControllerSection {
    fn default() -> Self {
        ControllerSection::GravityCompensation(GravityEstimates::default())
    }
}

/// Deserialises `[controller]` with `kind` defaulting to `gravity_compensation`.
fn deserialize_controller<'de, D: Deserializer<'de>>(d: D) -> Result<ControllerSection, D::Error> {
    let t = toml::Table::deserialize(d)?;
    tagged(t, "gravity_compensation", "controller")
}

/// One output file kind of `exoloop run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutputFormat {
    /// The per-sample table as CSV.
    Csv,
    /// The same as OpenSim Storage.
    Sto,
    /// The run summary (tracking error, statuses, timing) as JSON.
    Json,
}

/// `[output]`: which files `exoloop run` writes into its `--out` folder.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSection {
    /// Any of `csv`, `sto`, `json`; default all three.
    pub formats: Vec<OutputFormat>,
}

impl Default for OutputSection {
    fn default() -> Self {
        Self { formats: vec![OutputFormat::Csv, OutputFormat::Sto, OutputFormat::Json] }
    }
}

impl OutputSection {
    /// Whether `format` is requested.
    pub fn wants(&self, format: OutputFormat) -> bool {
        self.formats.contains(&format)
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
    #[error("{file}: {source}")]
    Loop {
        /// File.
        file: String,
        /// What happened.
        source: LoopError,
    },
}

impl Scenario {
    /// Parses TOML text (`file` names it in errors) and validates it.
    pub fn from_toml(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let s: Scenario =
            toml::from_str(text).map_err(|e| ScenarioError::Parse { file: file.into(), message: e.to_string() })?;
        s.validate(file)?;
        Ok(s)
    }

    /// Deserialises and validates a scenario from a TOML table (e.g. a study condition: the base
    /// with its overrides applied).
    pub fn from_table(table: toml::Table, file: &str) -> Result<Scenario, ScenarioError> {
        let s = Scenario::deserialize(toml::Value::Table(table))
            .map_err(|e| ScenarioError::Parse { file: file.into(), message: e.to_string() })?;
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

    /// The scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# the scenario could not be written as TOML: {e}\n"))
    }

    /// The scenario as a TOML table (e.g. to apply overrides to).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).unwrap_or_default()
    }

    /// Checks every value that does not need the model; errors name the key.
    pub fn validate(&self, file: &str) -> Result<(), ScenarioError> {
        let bad =
            |key: &str, message: String| Err(ScenarioError::Value { file: file.into(), key: key.into(), message });
        let positive = |x: f64| x > 0.0 && x.is_finite();
        let finite = |x: f64| x.is_finite();
        if self.name.is_empty() || self.name.contains(['/', '\\']) || self.name == "." || self.name == ".." {
            return bad("name", format!("expected a file stem without folders, found \"{}\"", self.name));
        }
        if !(self.model.load_kg >= 0.0 && self.model.load_kg.is_finite()) {
            return bad("model.load_kg", format!("expected a mass >= 0 kg, found {}", self.model.load_kg));
        }
        if let Some(i) = self.model.load_location_m.iter().position(|x| !x.is_finite()) {
            return bad(&format!("model.load_location_m[{i}]"), "expected a finite length in m".into());
        }
        for (c, v) in &self.model.lock {
            if !v.is_finite() {
                return bad(&format!("model.lock.{c}"), format!("expected a finite value, found {v}"));
            }
        }
        if self.reference.is_empty() {
            return bad("reference", "expected at least one tracked coordinate".into());
        }
        let many = self.reference.len() > 1;
        for (i, r) in self.reference.iter().enumerate() {
            let key = |k: &str| if many { format!("reference[{i}].{k}") } else { format!("reference.{k}") };
            for (k, g) in [("kp", r.kp), ("kv", r.kv)] {
                if let Some(g) = g {
                    if !(g >= 0.0 && g.is_finite()) {
                        return bad(&key(k), format!("expected a gain >= 0, found {g}"));
                    }
                }
            }
            match &r.motion {
                Motion::MinimumJerk { start_rad, end_rad, duration_s } => {
                    if !positive(*duration_s) {
                        return bad(&key("duration_s"), format!("expected a time > 0 s, found {duration_s}"));
                    }
                    if !finite(*start_rad) {
                        return bad(&key("start_rad"), format!("expected a finite value, found {start_rad}"));
                    }
                    if !finite(*end_rad) {
                        return bad(&key("end_rad"), format!("expected a finite value, found {end_rad}"));
                    }
                }
                Motion::File { file: f, .. } => {
                    if f.is_none() {
                        return bad(&key("file"), "required when kind = \"file\"".into());
                    }
                }
                Motion::Constant { value_rad, duration_s } => {
                    if !positive(*duration_s) {
                        return bad(&key("duration_s"), format!("expected a time > 0 s, found {duration_s}"));
                    }
                    if !finite(*value_rad) {
                        return bad(&key("value_rad"), format!("expected a finite value, found {value_rad}"));
                    }
                }
                Motion::Bci(b) => {
                    if let Err(e) = b.validate() {
                        return Err(bci_error(file, &key(""), e));
                    }
                }
            }
        }
        if let Err((key, message)) = self.loop_settings().validate() {
            return bad(&format!("loop.{key}"), message);
        }
        if let Some(groups) = &self.group {
            for (i, g) in groups.iter().enumerate() {
                if g.name.is_empty() || !g.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                    return bad(
                        &format!("group[{i}].name"),
                        format!("expected a name of letters, digits and _, found \"{}\"", g.name),
                    );
                }
                if groups[..i].iter().any(|o| o.name == g.name) {
                    return bad(&format!("group[{i}].name"), format!("group \"{}\" is given twice", g.name));
                }
            }
        }
        let estimates = match &self.controller {
            ControllerSection::GravityCompensation(g) => Some(g.clone()),
            ControllerSection::ScaledGravityCompensation(s) => {
                if !s.gain.is_finite() {
                    return bad("controller.gain", format!("expected a finite gain, found {}", s.gain));
                }
                Some(s.estimates())
            }
            ControllerSection::Pd(p) => {
                for (k, v) in [
                    ("controller.kp_n_m_per_rad", p.kp_n_m_per_rad),
                    ("controller.kd_n_m_s_per_rad", p.kd_n_m_s_per_rad),
                ] {
                    if !(v >= 0.0 && v.is_finite()) {
                        return bad(k, format!("expected a gain >= 0, found {v}"));
                    }
                }
                None
            }
            ControllerSection::Impedance(p) => {
                for (k, v) in [
                    ("controller.stiffness_n_m_per_rad", p.stiffness_n_m_per_rad),
                    ("controller.damping_n_m_s_per_rad", p.damping_n_m_s_per_rad),
                ] {
                    if !(v >= 0.0 && v.is_finite()) {
                        return bad(k, format!("expected a value >= 0, found {v}"));
                    }
                }
                if !p.offset_n_m.is_finite() {
                    return bad("controller.offset_n_m", format!("expected a finite moment, found {}", p.offset_n_m));
                }
                None
            }
            ControllerSection::MyoelectricFraction(p) => {
                for (k, v) in [
                    ("controller.gain", p.gain),
                    ("controller.delay_s", p.delay_s),
                    ("controller.noise_relative", p.noise_relative),
                ] {
                    if !(v >= 0.0 && v.is_finite()) {
                        return bad(k, format!("expected a value >= 0, found {v}"));
                    }
                }
                None
            }
            ControllerSection::External(p) => {
                if p.command.is_empty() {
                    return bad(
                        "controller.command",
                        "expected a program and its arguments, e.g. [\"python3\", \"ctl.py\"]".into(),
                    );
                }
                if !(p.timeout_s > 0.0 && p.timeout_s.is_finite()) {
                    return bad("controller.timeout_s", format!("expected a time > 0 s, found {}", p.timeout_s));
                }
                None
            }
            ControllerSection::None => None,
        };
        if let Some(g) = estimates {
            for (k, v) in [
                ("controller.forearm_mass_kg", g.forearm_mass_kg),
                ("controller.forearm_com_m", g.forearm_com_m),
                ("controller.load_distance_m", g.load_distance_m),
                ("controller.g_m_per_s2", g.g_m_per_s2),
                ("controller.load_mass_kg", g.load_mass_kg.unwrap_or(0.0)),
            ] {
                if !(v >= 0.0 && v.is_finite()) {
                    return bad(k, format!("expected a value >= 0, found {v}"));
                }
            }
        }
        let s = &self.suit;
        for (k, v) in [
            ("suit.joint_centre_in_arm_m", s.joint_centre_in_arm_m),
            ("suit.joint_centre_in_forearm_m", s.joint_centre_in_forearm_m),
            ("suit.flexor_arm_offset_m", s.flexor_arm_offset_m),
            ("suit.flexor_forearm_offset_m", s.flexor_forearm_offset_m),
            ("suit.extensor_arm_offset_m", s.extensor_arm_offset_m),
            ("suit.extensor_forearm_offset_m", s.extensor_forearm_offset_m),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return bad(&format!("{k}[{i}]"), format!("expected a finite length in m, found {}", v[i]));
            }
        }
        if !(s.min_moment_arm_m >= 0.0 && s.min_moment_arm_m.is_finite()) {
            return bad("suit.min_moment_arm_m", format!("expected >= 0 m, found {}", s.min_moment_arm_m));
        }
        if let Transmission::Realistic(t) = &s.transmission {
            if let Err(m) = t.validate("suit.transmission") {
                let (key, message) = m.split_once(": ").unwrap_or(("suit.transmission", m.as_str()));
                return bad(key, message.to_string());
            }
        }
        if let Err(m) = s.sensors.validate("suit.sensors") {
            let (key, message) = m.split_once(": ").unwrap_or(("suit.sensors", m.as_str()));
            return bad(key, message.to_string());
        }
        Ok(())
    }

    /// The paper's condition: speed by duration (1 s fast, 2 s slow), hand load, assisted or not.
    pub fn paper(duration_s: f64, load_kg: f64, assisted: bool) -> Scenario {
        let mut s = Scenario::default();
        s.reference[0].motion = Motion::MinimumJerk { start_rad: 0.0, end_rad: 1.57, duration_s };
        s.model.load_kg = load_kg;
        s.suit.enabled = assisted;
        s
    }

    /// Loads the scenario's model (`model.source`, relative to `base`).
    pub fn load_model(&self, base: &Path, file: &str) -> Result<Model, ScenarioError> {
        load_model(&self.model.source, base).map_err(|message| ScenarioError::Model { file: file.into(), message })
    }

    /// Every default that depends on the model filled in: paths made absolute, the muscle groups,
    /// the reaction joint, the gravity controller's load estimate and the run's duration. Running
    /// the resolved scenario gives exactly the outputs of running this one.
    pub fn resolve(&self, base: &Path, model: Option<&Model>, file: &str) -> Result<Scenario, ScenarioError> {
        let loaded;
        let model = match model {
            Some(m) => m,
            None => {
                loaded = self.load_model(base, file)?;
                &loaded
            }
        };
        let mut r = self.clone();
        let absolute = |p: &Path| -> PathBuf {
            let p = if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
            std::fs::canonicalize(&p).unwrap_or(p)
        };
        if r.model.source != BUILTIN_ARM26 {
            r.model.source = absolute(Path::new(&r.model.source)).display().to_string();
        }
        for t in &mut r.reference {
            if let Motion::File { file: Some(f), column } = &mut t.motion {
                *f = absolute(f);
                if column.is_none() {
                    *column = Some(t.coordinate.clone());
                }
            }
            if let Motion::Bci(b) = &mut t.motion {
                b.file = absolute(&b.file);
                if let Some(f) = &mut b.train_file {
                    *f = absolute(f);
                }
            }
            t.kp.get_or_insert(self.loop_.kp);
            t.kv.get_or_insert(self.loop_.kv);
        }
        if r.group.is_none() {
            r.group = Some(default_groups(model));
        }
        if r.analysis.reaction_joint.is_none() {
            if let Some(c) = model.names.coordinate(&self.reference[0].coordinate) {
                let j = model.coordinates[c.index()].joint;
                r.analysis.reaction_joint = Some(model.joints[j.index()].name.clone());
            }
        }
        match &mut r.controller {
            ControllerSection::GravityCompensation(g) => {
                g.load_mass_kg.get_or_insert(self.model.load_kg);
            }
            ControllerSection::ScaledGravityCompensation(s) => {
                s.load_mass_kg.get_or_insert(self.model.load_kg);
            }
            _ => {}
        }
        if r.loop_.duration_s.is_none() {
            let mut longest: f64 = 0.0;
            for (i, t) in self.reference.iter().enumerate() {
                let d = match &t.motion {
                    Motion::MinimumJerk { duration_s, .. } | Motion::Constant { duration_s, .. } => *duration_s,
                    Motion::File { file: f, .. } => {
                        let key = if self.reference.len() > 1 {
                            format!("reference[{i}].file")
                        } else {
                            "reference.file".into()
                        };
                        let f = f.clone().ok_or_else(|| ScenarioError::Value {
                            file: file.into(),
                            key: key.clone(),
                            message: "required when kind = \"file\"".into(),
                        })?;
                        let path = if f.is_absolute() { f } else { base.join(f) };
                        let table = exo_osim::read_table(&path).map_err(|e| ScenarioError::Value {
                            file: file.into(),
                            key: key.clone(),
                            message: e.to_string(),
                        })?;
                        let t = table.column_values("time").unwrap_or_default();
                        t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0)
                    }
                    Motion::Bci(b) => {
                        let key =
                            if self.reference.len() > 1 { format!("reference[{i}].") } else { "reference.".into() };
                        let path = if b.file.is_absolute() { b.file.clone() } else { base.join(&b.file) };
                        let rec = exo_bci::read_recording(&path).map_err(|e| bci_error(file, &key, e))?;
                        let n = rec.data.first().map_or(0, Vec::len);
                        let fs = rec.channels.first().map_or(1.0, |c| c.rate_hz);
                        n as f64 / fs
                    }
                };
                longest = longest.max(d);
            }
            r.loop_.duration_s = Some(longest);
        }
        Ok(r)
    }

    /// Builds the loop (model loaded and adjusted, suit installed, controller made). `base` is
    /// the folder relative paths are resolved against; `model` a pre-loaded model to use instead
    /// of `model.source` (the study loads arm26 once).
    pub fn build(&self, base: &Path, model: Option<Model>, file: &str) -> Result<ClosedLoop, ScenarioError> {
        let value = |key: &str, message: String| ScenarioError::Value { file: file.into(), key: key.into(), message };
        let mut model = match model {
            Some(m) => m,
            None => self.load_model(base, file)?,
        };
        for (name, v) in &self.model.lock {
            let c = model.names.coordinate(name).ok_or_else(|| {
                value(
                    &format!("model.lock.{name}"),
                    format!("no coordinate `{name}` (the model has: {})", model.names.coordinates.join(", ")),
                )
            })?;
            model.lock_coordinate(c, Some(*v));
        }
        if self.model.load_kg > 0.0 {
            let b = model.names.body(&self.model.load_body).ok_or_else(|| {
                value(
                    "model.load_body",
                    format!("no body `{}` (the model has: {})", self.model.load_body, model.names.bodies.join(", ")),
                )
            })?;
            model.add_point_mass(b, self.model.load_kg, Vector3::from(self.model.load_location_m));
        }
        let s = &self.suit;
        let suit_coordinate = || {
            model.names.coordinate(&s.coordinate).ok_or_else(|| {
                value(
                    "suit.coordinate",
                    format!("no coordinate `{}` (the model has: {})", s.coordinate, model.names.coordinates.join(", ")),
                )
            })
        };
        let device: CableSuit = if s.enabled {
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
            let suit = Exosuit::install(&mut model, &design).map_err(|e| value("suit", e.to_string()))?;
            CableSuit::new(suit, self.controller(self.model.load_kg, base)).with_sensors(s.sensors)
        } else {
            CableSuit::not_worn(suit_coordinate()?)
        };
        let settings = self.loop_settings();
        let many = self.reference.len() > 1;
        let mut tracked = Vec::with_capacity(self.reference.len());
        let mut extra_probes = Vec::new();
        for (i, r) in self.reference.iter().enumerate() {
            let key = |k: &str| if many { format!("reference[{i}].{k}") } else { format!("reference.{k}") };
            let coord = model.names.coordinate(&r.coordinate).ok_or_else(|| {
                value(
                    &key("coordinate"),
                    format!("no coordinate `{}` (the model has: {})", r.coordinate, model.names.coordinates.join(", ")),
                )
            })?;
            let source: Box<dyn TrajectorySource> = match &r.motion {
                Motion::MinimumJerk { start_rad, end_rad, duration_s } => {
                    Box::new(MinimumJerk { q0: *start_rad, q1: *end_rad, duration_s: *duration_s })
                }
                Motion::Constant { value_rad, duration_s } => {
                    Box::new(Constant { value: *value_rad, duration_s: *duration_s })
                }
                Motion::File { file: f, column } => {
                    let f = f.clone().ok_or_else(|| value(&key("file"), "required when kind = \"file\"".into()))?;
                    let path = if f.is_absolute() { f } else { base.join(f) };
                    let column = column.clone().unwrap_or_else(|| r.coordinate.clone());
                    let table = exo_osim::read_table(&path).map_err(|e| value(&key("file"), e.to_string()))?;
                    let tc = table
                        .column("time")
                        .ok_or_else(|| value(&key("file"), format!("{}: no `time` column", path.display())))?;
                    let qc = table
                        .column(&column)
                        .ok_or_else(|| value(&key("file"), format!("{}: no `{column}` column", path.display())))?;
                    let deg = table.in_degrees;
                    let t: Vec<f64> = table.rows.iter().map(|row| row[tc]).collect();
                    let q: Vec<f64> =
                        table.rows.iter().map(|row| if deg { row[qc].to_radians() } else { row[qc] }).collect();
                    Box::new(SplineTrajectory::new(&t, &q).map_err(|e| value(&key("file"), e.to_string()))?)
                }
                Motion::Bci(b) => {
                    let src = crate::bci::BciSource::new(b.build(base).map_err(|e| bci_error(file, &key(""), e))?);
                    let prefix = if i == 0 { String::new() } else { format!("{}_", r.coordinate) };
                    extra_probes.extend(crate::bci::bci_probes(&src.tap(), &prefix));
                    Box::new(src)
                }
            };
            tracked.push(Tracked {
                coordinate: coord,
                reference: source,
                kp: r.kp.unwrap_or(self.loop_.kp),
                kv: r.kv.unwrap_or(self.loop_.kv),
            });
        }
        let groups = match &self.group {
            Some(g) => g
                .iter()
                .enumerate()
                .map(|(i, g)| {
                    let muscles = g
                        .muscles
                        .iter()
                        .map(|m| {
                            model.names.muscle(m).ok_or_else(|| {
                                value(
                                    &format!("group[{i}].muscles"),
                                    format!("no muscle `{m}` (the model has: {})", model.names.muscles.join(", ")),
                                )
                            })
                        })
                        .collect::<Result<Vec<_>, _>>()?;
                    Ok(MuscleGroup { name: g.name.clone(), muscles })
                })
                .collect::<Result<Vec<_>, ScenarioError>>()?,
            None => default_groups(&model)
                .iter()
                .map(|g| MuscleGroup {
                    name: g.name.clone(),
                    muscles: g.muscles.iter().filter_map(|m| model.names.muscle(m)).collect(),
                })
                .collect(),
        };
        let reaction_joint = match &self.analysis.reaction_joint {
            Some(j) => Some(model.names.joint(j).ok_or_else(|| {
                value(
                    "analysis.reaction_joint",
                    format!("no joint `{j}` (the model has: {})", model.names.joints.join(", ")),
                )
            })?),
            None => tracked.first().map(|t| model.coordinates[t.coordinate.index()].joint),
        };
        let devices: Vec<Box<dyn Device>> = vec![Box::new(device)];
        let lp = ClosedLoop::new(model, settings, tracked, devices)
            .map_err(|source| ScenarioError::Loop { file: file.into(), source })?;
        let mut lp = lp.with_name(&self.name).with_groups(groups).with_reaction_joint(reaction_joint);
        for p in extra_probes {
            lp = lp.with_probe(p);
        }
        Ok(lp)
    }

    /// The loop's settings from `[loop]`.
    pub fn loop_settings(&self) -> LoopSettings {
        LoopSettings {
            kp: self.loop_.kp,
            kv: self.loop_.kv,
            control_step_s: self.loop_.control_step_s,
            min_activation: self.loop_.min_activation,
            max_activation: self.loop_.max_activation,
            activation_inversion: self.loop_.activation_inversion,
            integrator_accuracy: self.loop_.integrator_accuracy,
            duration_s: self.loop_.duration_s,
            ..LoopSettings::default()
        }
    }

    fn controller(&self, model_load_kg: f64, base: &Path) -> Box<dyn DeviceController> {
        match &self.controller {
            ControllerSection::GravityCompensation(g) => Box::new(g.controller(model_load_kg)),
            ControllerSection::ScaledGravityCompensation(s) => {
                Box::new(ScaledGravityCompensation { gravity: s.estimates().controller(model_load_kg), gain: s.gain })
            }
            ControllerSection::Pd(p) => {
                Box::new(PdAssist { kp_n_m_per_rad: p.kp_n_m_per_rad, kd_n_m_s_per_rad: p.kd_n_m_s_per_rad })
            }
            ControllerSection::Impedance(p) => Box::new(Impedance {
                stiffness_n_m_per_rad: p.stiffness_n_m_per_rad,
                damping_n_m_s_per_rad: p.damping_n_m_s_per_rad,
                offset_n_m: p.offset_n_m,
            }),
            ControllerSection::MyoelectricFraction(p) => {
                Box::new(MyoelectricFraction::new(p.gain, p.delay_s, p.noise_relative, p.seed))
            }
            ControllerSection::External(p) => match ExternalController::new(&p.command, Some(base), p.timeout_s) {
                Ok(c) => Box::new(c),
                Err(_) => Box::new(NoAssistance), // validate() has refused these settings already
            },
            ControllerSection::None => Box::new(NoAssistance),
        }
    }
}

/// A BCI error as a scenario error: a setting is named by its key under `prefix`
/// (`reference.band_hz`), anything else (a file, the data) under `prefix` + `file`.
fn bci_error(file: &str, prefix: &str, e: exo_bci::BciError) -> ScenarioError {
    let key = match &e {
        exo_bci::BciError::Setting { setting, .. } => format!("{prefix}{}", exo_bci::config::scenario_key(setting)),
        _ => format!("{prefix}file"),
    };
    let message = match e {
        exo_bci::BciError::Setting { message, .. } => message,
        other => other.to_string(),
    };
    ScenarioError::Value { file: file.into(), key, message }
}

/// The name of the embedded arm26.
pub const BUILTIN_ARM26: &str = "builtin:arm26";

/// arm26's muscle groups (`flexor`: BIClong, BICshort, BRA; `biceps`: BIClong, BICshort) when
/// the model has those muscles, else none.
pub fn default_groups(model: &Model) -> Vec<GroupSection> {
    let all = ["BIClong", "BICshort", "BRA"].iter().all(|m| model.names.muscle(m).is_some());
    if !all {
        return Vec::new();
    }
    vec![
        GroupSection { name: "flexor".into(), muscles: vec!["BIClong".into(), "BICshort".into(), "BRA".into()] },
        GroupSection { name: "biceps".into(), muscles: vec!["BIClong".into(), "BICshort".into()] },
    ]
}

/// Reads `builtin:arm26` or an .osim file (relative to `base`) as a document (with its
/// diagnostics: what the reader skipped).
pub fn load_document(source: &str, base: &Path) -> Result<exo_osim::ModelDocument, String> {
    if source == BUILTIN_ARM26 {
        return Ok(exo_msk::model::arm26_document());
    }
    if let Some(rest) = source.strip_prefix("builtin:") {
        return Err(format!("unknown built-in model `{rest}` (available: {BUILTIN_ARM26})"));
    }
    let p = Path::new(source);
    let path = if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
    exo_osim::read_model(&path, &Default::default()).map_err(|e| e.to_string())
}

/// Loads `builtin:arm26` or an .osim file (relative to `base`).
pub fn load_model(source: &str, base: &Path) -> Result<Model, String> {
    let doc = load_document(source, base)?;
    Model::from_document(&doc).map_err(|e| e.to_string())
}
