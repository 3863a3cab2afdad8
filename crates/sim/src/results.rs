//! Plain result types of the paper's study (Sambhav et al. 2022, Front. Robot. AI 9:768841,
//! doi:10.3389/frobt.2022.768841): what the closed loop fills in, and the two reductions the paper
//! reports (RMS reductions per measure, peak strap forces). No physics here.
//!
//! Units: SI throughout (s, rad, rad/s, N, N·m, W); activations and excitations are dimensionless
//! in [0, 1].

use std::fmt;

/// Movement speed of the study's minimum-jerk elbow flexion (0 -> 1.57 rad).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Speed {
    /// Movement duration T = 1 s.
    Fast,
    /// Movement duration T = 2 s.
    Slow,
}

impl Speed {
    /// Both speeds, in the order of the paper's tables (fast first).
    pub const ALL: [Speed; 2] = [Speed::Fast, Speed::Slow];

    /// Movement duration T in seconds (1 s fast, 2 s slow).
    pub fn duration_s(self) -> f64 {
        match self {
            Speed::Fast => 1.0,
            Speed::Slow => 2.0,
        }
    }

    /// Lowercase name used in file names and CSV cells: `fast` or `slow`.
    pub fn as_str(self) -> &'static str {
        match self {
            Speed::Fast => "fast",
            Speed::Slow => "slow",
        }
    }

    /// Parse `fast` / `slow` (case-insensitive).
    pub fn parse(s: &str) -> Option<Speed> {
        match s.trim().to_ascii_lowercase().as_str() {
            "fast" => Some(Speed::Fast),
            "slow" => Some(Speed::Slow),
            _ => None,
        }
    }
}

impl fmt::Display for Speed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The hand loads of the study in kg (paper-platform §1).
pub const STUDY_LOADS_KG: [f64; 3] = [0.0, 2.0, 5.0];

/// `so_status` column code: the static optimisation step was optimal (KKT conditions hold).
pub const SO_STATUS_OPTIMAL: f64 = 0.0;
/// `so_status` column code: the moment target was out of reach; activations saturated.
pub const SO_STATUS_INFEASIBLE: f64 = 1.0;
/// `so_status` column code: the solver hit its iteration limit (best point kept).
pub const SO_STATUS_MAX_ITERATIONS: f64 = 2.0;
/// `so_status` column code: the step was not solved (invalid problem or other failure).
pub const SO_STATUS_FAILED: f64 = 3.0;

/// Human-readable meaning of an `so_status` code.
pub fn so_status_name(code: f64) -> &'static str {
    if code == SO_STATUS_OPTIMAL {
        "optimal"
    } else if code == SO_STATUS_INFEASIBLE {
        "infeasible"
    } else if code == SO_STATUS_MAX_ITERATIONS {
        "max_iterations"
    } else {
        "failed"
    }
}

/// One of the study's simulations: speed x hand load x assistance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConditionKey {
    /// Movement speed.
    pub speed: Speed,
    /// Point mass held in the hand, kg.
    pub load_kg: f64,
    /// True when the exosuit's controller drives the cables; false = both tensions 0.
    pub assisted: bool,
}

impl ConditionKey {
    /// File stem `<fast|slow>_<load>kg_<assisted|unassisted>`, e.g. `fast_2kg_assisted`
    /// (a non-integer load keeps its decimals: `slow_2.5kg_unassisted`).
    pub fn file_stem(&self) -> String {
        format!("{}_{}kg_{}", self.speed.as_str(), format_load_kg(self.load_kg), self.assistance_str())
    }

    /// `assisted` or `unassisted`.
    pub fn assistance_str(&self) -> &'static str {
        if self.assisted { "assisted" } else { "unassisted" }
    }

    /// Short label for tables and legends, e.g. `fast, 2 kg, assisted`.
    pub fn label(&self) -> String {
        format!("{}, {} kg, {}", self.speed.as_str(), format_load_kg(self.load_kg), self.assistance_str())
    }

    /// The paper's 12 conditions in table order: speed (fast, slow), then load (0, 2, 5 kg), then
    /// unassisted before assisted.
    pub fn study() -> Vec<ConditionKey> {
        let mut v = Vec::with_capacity(12);
        for speed in Speed::ALL {
            for load_kg in STUDY_LOADS_KG {
                for assisted in [false, true] {
                    v.push(ConditionKey { speed, load_kg, assisted });
                }
            }
        }
        v
    }
}

/// Shortest text for a load in kg (`2` for 2.0, `2.5` for 2.5).
pub fn format_load_kg(load_kg: f64) -> String {
    format!("{load_kg}")
}

/// Optional column (after the required ones): mean activation of BIClong and BICshort only.
pub const BICEPS_ACTIVATION: &str = "biceps_activation";
/// Optional column (after the required ones): metabolic rate without the basal term, W.
pub const METABOLIC_RATE_NO_BASAL: &str = "metabolic_rate_no_basal";

/// Column names that come before the per-muscle columns, in order.
pub const LEADING_COLUMNS: [&str; 4] = ["time", "q_ref", "r_elbow_flex", "r_elbow_flex_speed"];

/// Column names that come after the per-muscle columns, in order.
pub const TRAILING_COLUMNS: [&str; 10] = [
    "flexor_activation",
    "muscle_moment",
    "device_moment",
    "joint_reaction_force",
    "flexor_tension",
    "extensor_tension",
    "strap_normal_force",
    "strap_shear_force",
    "metabolic_rate",
    "so_status",
];

/// The required per-sample columns for these muscles, in the order of issue 4:
/// `time` (s), `q_ref` (rad, reference elbow angle), `r_elbow_flex` (rad, measured angle),
/// `r_elbow_flex_speed` (rad/s), every `<muscle>_activation`, then every `<muscle>_excitation`
/// (dimensionless), `flexor_activation` (mean of BIClong, BICshort, BRA), `muscle_moment` (N·m,
/// tau_ID - A), `device_moment` (N·m, A = T1 r1 - T2 r2), `joint_reaction_force` (N, magnitude on
/// the forearm), `flexor_tension`, `extensor_tension` (N, cable tensions T1, T2),
/// `strap_normal_force`, `strap_shear_force` (N, forearm-strap force in the forearm frame, x and y),
/// `metabolic_rate` (W, Umberger 2010 total including basal), `so_status` (code, see
/// [`SO_STATUS_OPTIMAL`] and the other `SO_STATUS_*` constants).
pub fn required_columns<S: AsRef<str>>(muscle_names: &[S]) -> Vec<String> {
    let mut v: Vec<String> = LEADING_COLUMNS.iter().map(|s| s.to_string()).collect();
    v.extend(muscle_names.iter().map(|m| format!("{}_activation", m.as_ref())));
    v.extend(muscle_names.iter().map(|m| format!("{}_excitation", m.as_ref())));
    v.extend(TRAILING_COLUMNS.iter().map(|s| s.to_string()));
    v
}

/// Why a [`ConditionResult`] is not well formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResultsError {
    /// A required column is missing or out of place.
    #[error("{condition}: column {index}: expected '{expected}', found '{found}'")]
    ColumnOrder {
        /// The condition's file stem.
        condition: String,
        /// 0-based column index.
        index: usize,
        /// The required name.
        expected: String,
        /// The name present (or `nothing`).
        found: String,
    },
    /// Columns of different lengths.
    #[error("{condition}: column '{column}': expected {expected} samples (as 'time'), found {found}")]
    Length {
        /// The condition's file stem.
        condition: String,
        /// The offending column.
        column: String,
        /// Length of `time`.
        expected: usize,
        /// Length of this column.
        found: usize,
    },
    /// A pushed sample has the wrong number of values.
    #[error("{condition}: sample {sample}: expected {expected} values (one per column), found {found}")]
    SampleWidth {
        /// The condition's file stem.
        condition: String,
        /// 0-based sample index.
        sample: usize,
        /// Number of columns.
        expected: usize,
        /// Number of values given.
        found: usize,
    },
}

/// Everything recorded for one condition: per-sample columns at t_k = k h plus run summaries.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionResult {
    /// Which simulation this is.
    pub key: ConditionKey,
    /// Named per-sample columns, all the same length, in the order of [`required_columns`]
    /// (further columns, e.g. `biceps_activation`, `metabolic_rate_no_basal`, may follow).
    pub columns: Vec<(String, Vec<f64>)>,
    /// RMS of q_ref - q over the samples, rad.
    pub tracking_rms_rad: f64,
    /// Max |q_ref - q| over the samples, rad.
    pub tracking_max_rad: f64,
    /// Number of control steps whose static optimisation was infeasible (saturated).
    pub infeasible_steps: usize,
    /// Wall-clock time of this simulation alone, s.
    pub wall_s: f64,
    /// Muscle names in model order (the `<muscle>_activation` columns follow this order).
    pub muscle_names: Vec<String>,
}

impl ConditionResult {
    /// An empty result with the required columns for these muscles, each with room for
    /// `capacity` samples; fill it with [`ConditionResult::push_sample`] or [`ConditionResult::column_mut`].
    pub fn new(key: ConditionKey, muscle_names: Vec<String>, capacity: usize) -> Self {
        let columns = required_columns(&muscle_names).into_iter().map(|n| (n, Vec::with_capacity(capacity))).collect();
        ConditionResult {
            key,
            columns,
            tracking_rms_rad: 0.0,
            tracking_max_rad: 0.0,
            infeasible_steps: 0,
            wall_s: 0.0,
            muscle_names,
        }
    }

    /// Append one sample: one value per column, in column order.
    pub fn push_sample(&mut self, values: &[f64]) -> Result<(), ResultsError> {
        if values.len() != self.columns.len() {
            return Err(ResultsError::SampleWidth {
                condition: self.key.file_stem(),
                sample: self.n_samples(),
                expected: self.columns.len(),
                found: values.len(),
            });
        }
        for ((_, col), v) in self.columns.iter_mut().zip(values) {
            col.push(*v);
        }
        Ok(())
    }

    /// The samples of a column, by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }

    /// Mutable access to a column, by name.
    pub fn column_mut(&mut self, name: &str) -> Option<&mut Vec<f64>> {
        self.columns.iter_mut().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// Column names in order.
    pub fn column_names(&self) -> Vec<&str> {
        self.columns.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// Sample times, s (empty if there is no `time` column).
    pub fn time_s(&self) -> &[f64] {
        self.column("time").unwrap_or(&[])
    }

    /// Achieved activation of one muscle.
    pub fn activation(&self, muscle: &str) -> Option<&[f64]> {
        self.column(&format!("{muscle}_activation"))
    }

    /// Excitation of one muscle (held over each control step).
    pub fn excitation(&self, muscle: &str) -> Option<&[f64]> {
        self.column(&format!("{muscle}_excitation"))
    }

    /// Number of samples (length of `time`, else of the first column).
    pub fn n_samples(&self) -> usize {
        self.column("time").or_else(|| self.columns.first().map(|(_, v)| v.as_slice())).map_or(0, |v| v.len())
    }

    /// Row-major copy of all columns (for table writers).
    pub fn rows(&self) -> Vec<Vec<f64>> {
        let n = self.n_samples();
        (0..n).map(|k| self.columns.iter().map(|(_, c)| c.get(k).copied().unwrap_or(f64::NAN)).collect()).collect()
    }

    /// RMS of a column over all samples (`None` if absent or empty).
    pub fn rms(&self, name: &str) -> Option<f64> {
        self.column(name).and_then(rms)
    }

    /// Max |x| of a column over all samples (`None` if absent or empty).
    pub fn max_abs(&self, name: &str) -> Option<f64> {
        self.column(name).and_then(max_abs)
    }

    /// Time integral of a column over the run by the trapezoidal rule on the `time` column
    /// (unit of the column times s; e.g. J for `metabolic_rate`). `None` if either column is absent
    /// or has fewer than 2 samples.
    pub fn integral(&self, name: &str) -> Option<f64> {
        let (t, x) = (self.column("time")?, self.column(name)?);
        if t.len() < 2 || x.len() != t.len() {
            return None;
        }
        Some(t.windows(2).zip(x.windows(2)).map(|(t, x)| 0.5 * (x[0] + x[1]) * (t[1] - t[0])).sum())
    }

    /// Metabolic energy over the run, J (integral of `metabolic_rate`, basal included).
    pub fn metabolic_energy_j(&self) -> Option<f64> {
        self.integral("metabolic_rate")
    }

    /// Check the required columns are present in order and all columns have the same length.
    pub fn validate(&self) -> Result<(), ResultsError> {
        let stem = self.key.file_stem();
        for (i, req) in required_columns(&self.muscle_names).iter().enumerate() {
            let found = self.columns.get(i).map(|(n, _)| n.as_str());
            if found != Some(req.as_str()) {
                return Err(ResultsError::ColumnOrder {
                    condition: stem,
                    index: i,
                    expected: req.clone(),
                    found: found.unwrap_or("nothing").to_string(),
                });
            }
        }
        let n = self.n_samples();
        for (name, col) in &self.columns {
            if col.len() != n {
                return Err(ResultsError::Length {
                    condition: stem,
                    column: name.clone(),
                    expected: n,
                    found: col.len(),
                });
            }
        }
        Ok(())
    }
}

/// Root mean square sqrt(mean(x²)); `None` for an empty slice.
pub fn rms(x: &[f64]) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    Some((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// Largest |x|; `None` for an empty slice.
pub fn max_abs(x: &[f64]) -> Option<f64> {
    x.iter().map(|v| v.abs()).fold(None, |m, v| Some(m.map_or(v, |m: f64| m.max(v))))
}

/// Percentage reduction 100 (u - a) / u; NaN when u is 0 or not finite.
pub fn reduction_percent(unassisted: f64, assisted: f64) -> f64 {
    if unassisted == 0.0 || !unassisted.is_finite() { f64::NAN } else { 100.0 * (unassisted - assisted) / unassisted }
}

/// The measures of the paper's RMS-reduction table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    /// Mean activation of BIClong, BICshort and BRA (dimensionless).
    FlexorActivation,
    /// Muscle joint moment tau_ID - A, N·m.
    MuscleMoment,
    /// Elbow joint reaction force magnitude, N.
    JointReactionForce,
    /// Whole-model metabolic rate (Umberger 2010, basal included), W.
    MetabolicRate,
    /// Mean activation of BIClong and BICshort (optional column [`BICEPS_ACTIVATION`]).
    BicepsActivation,
    /// Metabolic rate without the basal term, W (optional column [`METABOLIC_RATE_NO_BASAL`]).
    MetabolicRateNoBasal,
}

impl Measure {
    /// All four, in the paper's order.
    pub const ALL: [Measure; 4] =
        [Measure::FlexorActivation, Measure::MuscleMoment, Measure::JointReactionForce, Measure::MetabolicRate];

    /// Further measures the spec asks to report beside the table (computed where their optional
    /// columns exist; not part of `summary.csv`).
    pub const EXTRA: [Measure; 2] = [Measure::BicepsActivation, Measure::MetabolicRateNoBasal];

    /// The column it is computed from (also its name in `summary.csv`).
    pub fn column(self) -> &'static str {
        match self {
            Measure::FlexorActivation => "flexor_activation",
            Measure::MuscleMoment => "muscle_moment",
            Measure::JointReactionForce => "joint_reaction_force",
            Measure::MetabolicRate => "metabolic_rate",
            Measure::BicepsActivation => BICEPS_ACTIVATION,
            Measure::MetabolicRateNoBasal => METABOLIC_RATE_NO_BASAL,
        }
    }

    /// Parse a column name back to a measure.
    pub fn parse(s: &str) -> Option<Measure> {
        Measure::ALL.into_iter().chain(Measure::EXTRA).find(|m| m.column() == s)
    }

    /// Display name with the paper's wording.
    pub fn title(self) -> &'static str {
        match self {
            Measure::FlexorActivation => "Flexor activation",
            Measure::MuscleMoment => "Joint (muscle) moment",
            Measure::JointReactionForce => "Joint reaction force",
            Measure::MetabolicRate => "Metabolic rate",
            Measure::BicepsActivation => "Biceps activation",
            Measure::MetabolicRateNoBasal => "Metabolic rate without basal",
        }
    }

    /// Unit of the RMS values (`""` for dimensionless).
    pub fn unit(self) -> &'static str {
        match self {
            Measure::FlexorActivation | Measure::BicepsActivation => "",
            Measure::MuscleMoment => "N·m",
            Measure::JointReactionForce => "N",
            Measure::MetabolicRate | Measure::MetabolicRateNoBasal => "W",
        }
    }

    /// The RMS reduction (%) the paper reports for this speed and load (paper-platform §5);
    /// `None` for loads the paper did not simulate.
    pub fn paper_reduction_percent(self, speed: Speed, load_kg: f64) -> Option<f64> {
        let i = STUDY_LOADS_KG.iter().position(|l| (l - load_kg).abs() < 1e-9)?;
        let t: [[f64; 3]; 2] = match self {
            Measure::FlexorActivation => [[73.72, 67.59, 55.12], [74.2, 80.9, 76.7]],
            Measure::MuscleMoment => [[89.13, 74.05, 70.78], [80.20, 91.73, 87.56]],
            Measure::JointReactionForce => [[28.4, 25.6, 30.83], [17.2, 49.1, 51.7]],
            Measure::MetabolicRate => [[60.0, 61.83, 64.83], [44.76, 71.93, 75.89]],
            Measure::BicepsActivation | Measure::MetabolicRateNoBasal => return None,
        };
        let s = match speed {
            Speed::Fast => 0,
            Speed::Slow => 1,
        };
        Some(t[s][i])
    }
}

/// The paper's peak strap forces (normal, shear) in N for a load, same at both speeds
/// (paper-platform §5); `None` for loads the paper did not simulate.
pub fn paper_strap_peaks_n(load_kg: f64) -> Option<(f64, f64)> {
    let i = STUDY_LOADS_KG.iter().position(|l| (l - load_kg).abs() < 1e-9)?;
    Some([(12.0, 25.0), (40.0, 80.0), (80.0, 160.0)][i])
}

/// One line of the RMS-reduction table (`summary.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// Movement speed.
    pub speed: Speed,
    /// Hand load, kg.
    pub load_kg: f64,
    /// Which measure.
    pub measure: Measure,
    /// RMS over the samples of the unassisted run (unit of the measure).
    pub unassisted_rms: f64,
    /// RMS over the samples of the assisted run (unit of the measure).
    pub assisted_rms: f64,
    /// 100 (RMS_u - RMS_a) / RMS_u, % (NaN if RMS_u is 0).
    pub reduction_percent: f64,
    /// The paper's value, % (`None` where the paper has none).
    pub paper_reduction_percent: Option<f64>,
}

/// Peak forces of one assisted run (`peaks.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct PeakRow {
    /// Movement speed.
    pub speed: Speed,
    /// Hand load, kg.
    pub load_kg: f64,
    /// max |strap normal force| over the assisted motion, N.
    pub strap_normal_peak_n: f64,
    /// max |strap shear force| over the assisted motion, N.
    pub strap_shear_peak_n: f64,
    /// max flexor cable tension over the assisted motion, N.
    pub flexor_tension_peak_n: f64,
}

/// The whole study: every condition plus timing and the settings used.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StudyResults {
    /// The simulations, normally the 12 of [`ConditionKey::study`] in that order.
    pub conditions: Vec<ConditionResult>,
    /// Wall-clock time of the simulations only (no output, no plotting), s.
    pub simulation_wall_s: f64,
    /// Control step h, s.
    pub control_step_s: f64,
    /// Worker threads used for the simulations.
    pub jobs: usize,
    /// Free-form settings to show in the report, as (name, value) pairs, e.g.
    /// `("model", "arm26 (builtin)")`, `("kp, kv", "900 s^-2, 60 s^-1")`.
    pub settings: Vec<(String, String)>,
}

impl StudyResults {
    /// The condition with this speed, load and assistance, if present.
    pub fn find(&self, speed: Speed, load_kg: f64, assisted: bool) -> Option<&ConditionResult> {
        self.conditions
            .iter()
            .find(|c| c.key.speed == speed && (c.key.load_kg - load_kg).abs() < 1e-9 && c.key.assisted == assisted)
    }

    /// Distinct loads present, ascending, kg.
    pub fn loads_kg(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        for c in &self.conditions {
            if !v.iter().any(|l| (l - c.key.load_kg).abs() < 1e-9) {
                v.push(c.key.load_kg);
            }
        }
        v.sort_by(|a, b| a.total_cmp(b));
        v
    }

    /// Speeds present, fast first.
    pub fn speeds(&self) -> Vec<Speed> {
        Speed::ALL.into_iter().filter(|s| self.conditions.iter().any(|c| c.key.speed == *s)).collect()
    }

    /// Total number of recorded samples over all conditions.
    pub fn total_samples(&self) -> usize {
        self.conditions.iter().map(|c| c.n_samples()).sum()
    }

    /// Total infeasible static-optimisation steps over all conditions.
    pub fn total_infeasible_steps(&self) -> usize {
        self.conditions.iter().map(|c| c.infeasible_steps).sum()
    }

    /// The RMS-reduction table: for each speed (fast, slow), load (ascending) with both an
    /// unassisted and an assisted run, and measure ([`Measure::ALL`]): RMS over the samples of each
    /// run and reduction = 100 (RMS_u - RMS_a) / RMS_u. A measure whose column is missing is skipped.
    pub fn summary(&self) -> Vec<SummaryRow> {
        self.summary_of(&Measure::ALL)
    }

    /// The same reductions for [`Measure::EXTRA`] (only where the optional columns exist).
    pub fn extra_summary(&self) -> Vec<SummaryRow> {
        self.summary_of(&Measure::EXTRA)
    }

    /// RMS reductions for these measures, in the order of [`StudyResults::summary`].
    pub fn summary_of(&self, measures: &[Measure]) -> Vec<SummaryRow> {
        let mut out = Vec::new();
        for speed in Speed::ALL {
            for load_kg in self.loads_kg() {
                let (Some(u), Some(a)) = (self.find(speed, load_kg, false), self.find(speed, load_kg, true)) else {
                    continue;
                };
                for &measure in measures {
                    let (Some(ru), Some(ra)) = (u.rms(measure.column()), a.rms(measure.column())) else {
                        continue;
                    };
                    out.push(SummaryRow {
                        speed,
                        load_kg,
                        measure,
                        unassisted_rms: ru,
                        assisted_rms: ra,
                        reduction_percent: reduction_percent(ru, ra),
                        paper_reduction_percent: measure.paper_reduction_percent(speed, load_kg),
                    });
                }
            }
        }
        out
    }

    /// Peak strap and cable forces, max |.| over each assisted run, in speed then load order
    /// (a missing column gives NaN).
    pub fn peaks(&self) -> Vec<PeakRow> {
        let mut out = Vec::new();
        for speed in Speed::ALL {
            for load_kg in self.loads_kg() {
                let Some(a) = self.find(speed, load_kg, true) else { continue };
                let peak = |name: &str| a.max_abs(name).unwrap_or(f64::NAN);
                out.push(PeakRow {
                    speed,
                    load_kg,
                    strap_normal_peak_n: peak("strap_normal_force"),
                    strap_shear_peak_n: peak("strap_shear_force"),
                    flexor_tension_peak_n: peak("flexor_tension"),
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_and_columns() {
        let k = ConditionKey { speed: Speed::Fast, load_kg: 2.0, assisted: true };
        assert_eq!(k.file_stem(), "fast_2kg_assisted");
        let k = ConditionKey { speed: Speed::Slow, load_kg: 0.0, assisted: false };
        assert_eq!(k.file_stem(), "slow_0kg_unassisted");
        assert_eq!(ConditionKey::study().len(), 12);
        let c = required_columns(&["A", "B"]);
        assert_eq!(c[4..8], ["A_activation", "B_activation", "A_excitation", "B_excitation"]);
        assert_eq!(c.last().map(|s| s.as_str()), Some("so_status"));
        assert_eq!(c.len(), 4 + 4 + 10);
    }

    #[test]
    fn rms_and_reduction() {
        assert_eq!(rms(&[3.0, -3.0, 3.0, -3.0]), Some(3.0));
        assert_eq!(rms(&[]), None);
        assert_eq!(max_abs(&[1.0, -4.0, 2.0]), Some(4.0));
        assert!((reduction_percent(4.0, 1.0) - 75.0).abs() < 1e-12);
        assert!(reduction_percent(0.0, 1.0).is_nan());
    }

    #[test]
    fn integral_trapezoid() {
        let key = ConditionKey { speed: Speed::Fast, load_kg: 0.0, assisted: false };
        let mut r = ConditionResult::new(key, vec![], 3);
        *r.column_mut("time").unwrap() = vec![0.0, 0.5, 1.0];
        *r.column_mut("metabolic_rate").unwrap() = vec![2.0, 4.0, 2.0];
        assert!((r.metabolic_energy_j().unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(r.integral("nope"), None);
    }

    #[test]
    fn push_and_validate() {
        let key = ConditionKey { speed: Speed::Fast, load_kg: 0.0, assisted: false };
        let mut r = ConditionResult::new(key, vec!["M".into()], 2);
        let w = r.columns.len();
        r.push_sample(&vec![0.0; w]).unwrap();
        assert!(r.push_sample(&[1.0]).is_err());
        assert!(r.validate().is_ok());
        r.column_mut("q_ref").unwrap().push(1.0);
        assert!(matches!(r.validate(), Err(ResultsError::Length { .. })));
    }
}
