//! Studies as data: a study file names a base scenario, a list of conditions (each a set of
//! scenario overrides by dotted key, tagged with factor levels), the comparison and peak tables to
//! tabulate (with published values as a labelled comparison column) and the figures to draw.
//! [`run_study`] runs the conditions in parallel; [`StudyResults`] computes the tables from the
//! results and the probes' columns. The paper's study ([`PAPER_STUDY`]) is one such file.

use crate::keys::set_key;
use crate::results::{RunResult, max_abs, reduction_percent};
use crate::scenario::{Scenario, ScenarioError};
use exo_msk::Model;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The paper's study (Sambhav et al. 2022): {fast, slow} × {0, 2, 5 kg} × {unassisted, assisted}.
pub const PAPER_STUDY: &str = include_str!("../studies/paper.toml");

/// A study file.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Short name.
    pub name: String,
    /// The report's title.
    #[serde(default)]
    pub title: String,
    /// One line under the title (what the study reproduces or asks).
    #[serde(default)]
    pub subtitle: String,
    /// What every figure shows, e.g. `arm26, elbow flexion 0 → 1.57 rad (minimum jerk)`.
    #[serde(default)]
    pub description: String,
    /// The scenario every condition starts from: a file (relative to the study file) or a table.
    #[serde(default)]
    pub base: Base,
    /// The factors the conditions vary, in table order.
    #[serde(default, rename = "factor")]
    pub factors: Vec<Factor>,
    /// The conditions, in run and table order.
    #[serde(rename = "condition")]
    pub conditions: Vec<ConditionSpec>,
    /// The reduction table: a baseline and a treatment level of one factor, compared per measure.
    #[serde(default)]
    pub comparison: Option<Comparison>,
    /// The peak table.
    #[serde(default)]
    pub peaks: Option<Peaks>,
    /// The figures to draw.
    #[serde(default, rename = "figure")]
    pub figures: Vec<FigureSpec>,
    /// Notes for the report (e.g. known causes of difference from a paper).
    #[serde(default)]
    pub notes: Option<Notes>,
    /// References listed at the end of the report.
    #[serde(default)]
    pub references: Vec<String>,
}

/// The base scenario of a study.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Base {
    /// A scenario file, relative to the study file.
    File(PathBuf),
    /// An inline scenario table.
    Inline(toml::Table),
}

impl Default for Base {
    fn default() -> Self {
        Base::Inline(toml::Table::new())
    }
}

/// A factor of the study design.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Factor {
    /// Its key in the conditions' `factors` tables and the table column name, e.g. `load_kg`.
    pub name: String,
    /// Display name (default: the name).
    #[serde(default)]
    pub title: Option<String>,
    /// Unit of numeric levels, e.g. `kg` (shown after the value).
    #[serde(default)]
    pub unit: Option<String>,
}

/// One condition: a name, its factor levels and its overrides of the base scenario.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConditionSpec {
    /// File stem of its outputs, e.g. `fast_0kg_unassisted`.
    pub name: String,
    /// Display label (default: the factor levels joined by ", ").
    #[serde(default)]
    pub label: Option<String>,
    /// Its level of each factor.
    #[serde(default)]
    pub factors: toml::Table,
    /// Scenario overrides by dotted key, e.g. `"model.load_kg" = 2.0`.
    #[serde(default)]
    pub set: toml::Table,
}

/// Published or otherwise given values to show beside ours.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReferenceValues {
    /// Column label, e.g. `paper`.
    pub label: String,
    /// Where the values come from.
    #[serde(default)]
    pub source: Option<String>,
    /// Rows: factor keys select the conditions a row applies to (a factor left out matches all
    /// levels), the other keys are measure values.
    #[serde(default)]
    pub rows: Vec<toml::Table>,
}

/// The reduction table.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// The factor compared (e.g. `assistance`).
    pub factor: String,
    /// Its baseline level (e.g. `unassisted`).
    pub baseline: String,
    /// Its treatment level (e.g. `assisted`).
    pub treatment: String,
    /// The measures (probe names) of the main table.
    pub measures: Vec<String>,
    /// Further measures tabulated beside it.
    #[serde(default)]
    pub extra_measures: Vec<String>,
    /// Published reductions (%) by measure.
    #[serde(default)]
    pub reference: Option<ReferenceValues>,
}

/// One measure of the peak table.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PeakMeasure {
    /// The probe.
    pub probe: String,
    /// Its column in `peaks.csv` (default `<probe>_peak`).
    #[serde(default)]
    pub column: Option<String>,
    /// Display name (default: the probe's title).
    #[serde(default)]
    pub title: Option<String>,
}

/// The peak table: max |.| of each measure over the selected conditions.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Peaks {
    /// Which conditions (factor = level; e.g. `assistance = "assisted"`).
    #[serde(default, rename = "where")]
    pub filter: toml::Table,
    /// The measures.
    #[serde(rename = "measure")]
    pub measures: Vec<PeakMeasure>,
    /// Published peaks.
    #[serde(default)]
    pub reference: Option<ReferenceValues>,
}

/// Notes for the report.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Notes {
    /// Heading.
    pub title: String,
    /// One sentence each.
    pub items: Vec<String>,
    /// A closing sentence.
    #[serde(default)]
    pub footer: Option<String>,
}

/// A figure of the report.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    /// File stem (`.png` and `.svg` are written).
    pub file: String,
    /// Title drawn on the figure.
    pub title: String,
    /// Extra text for the subtitle (after the study's description and the control step).
    #[serde(default)]
    pub subtitle: String,
    /// Caption in the HTML page.
    #[serde(default)]
    pub caption: String,
    /// What is drawn.
    pub plot: Plot,
}

/// Muscles of a figure row or panel.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MuscleSet {
    /// Display name.
    pub title: String,
    /// A muscle group of the scenario.
    #[serde(default)]
    pub group: Option<String>,
    /// Muscles by name.
    #[serde(default)]
    pub muscles: Option<Vec<String>>,
    /// Every muscle not in the other sets.
    #[serde(default)]
    pub others: bool,
    /// A column drawn as one more category (bar figures), e.g. `flexor_activation`.
    #[serde(default)]
    pub mean_column: Option<String>,
    /// Its category label, e.g. `flexor mean`.
    #[serde(default)]
    pub mean_label: Option<String>,
}

/// One row of panels of a time-series figure.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SeriesRow {
    /// The columns drawn (each condition one line per column).
    pub columns: Vec<String>,
    /// Legend labels of the columns when there are several (they get their own colours).
    #[serde(default)]
    pub labels: Vec<String>,
    /// Panel title; `{panel}` is replaced by the panel's level title.
    pub title: String,
    /// y-axis label.
    pub y_label: String,
    /// Draw y = 0.
    #[serde(default)]
    pub zero_line: bool,
    /// Only these conditions.
    #[serde(default, rename = "where")]
    pub filter: toml::Table,
}

/// What a figure draws. Factors are named by their `name`; `panel_title` templates take
/// `{level}` (the level with its unit) and `{duration_s}` (the run's duration).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Plot {
    /// References of the first tracked coordinate (left) and tracking error per panel level (right).
    Tracking {
        /// One reference and one error panel per level of this factor.
        panels: String,
        /// Line colour by this factor's level.
        color: String,
        /// Line style by this factor's level.
        style: String,
        /// Panel title template.
        #[serde(default = "level_template")]
        panel_title: String,
        /// Legend labels of the colour levels.
        #[serde(default)]
        color_labels: Vec<String>,
        /// Legend template of the style levels.
        #[serde(default = "level_template")]
        style_label: String,
        /// Legend template of the references.
        #[serde(default = "reference_template")]
        reference_label: String,
        /// Title of the reference panel.
        #[serde(default = "reference_title")]
        reference_title: String,
        /// y label of the reference panel.
        #[serde(default = "reference_y_label")]
        reference_y_label: String,
        /// The reference panel's y axis reaches at least this value.
        #[serde(default)]
        reference_y_max: Option<f64>,
        /// Title of the error panels (`{panel}`).
        #[serde(default = "error_title")]
        error_title: String,
        /// y label of the error panels.
        #[serde(default = "error_y_label")]
        error_y_label: String,
    },
    /// Muscle activations: rows of muscle sets, one panel per level of `panels`.
    Activations {
        /// Only these conditions.
        #[serde(default, rename = "where")]
        filter: toml::Table,
        /// One panel per level of this factor.
        panels: String,
        /// Line colour by this factor's level.
        color: String,
        /// The rows.
        rows: Vec<MuscleSet>,
        /// Legend labels of the colour levels.
        #[serde(default)]
        color_labels: Vec<String>,
        /// Panel title template (`{level}`, `{row}`).
        #[serde(default = "activation_template")]
        panel_title: String,
    },
    /// Time series: rows of columns, one panel per level of `panels`.
    TimeSeries {
        /// One panel per level of this factor.
        panels: String,
        /// Line colour by this factor's level.
        color: String,
        /// Line style by this factor's level.
        style: String,
        /// The rows.
        rows: Vec<SeriesRow>,
        /// Panel title template for `{panel}`.
        #[serde(default = "level_template")]
        panel_title: String,
        /// Legend labels of the colour levels.
        #[serde(default)]
        color_labels: Vec<String>,
        /// Legend template of the style levels.
        #[serde(default = "level_template")]
        style_label: String,
    },
    /// RMS activations as bars: one row of panels per level of `rows`, bars per muscle.
    RmsBars {
        /// One row per level of this factor.
        rows: String,
        /// Bar colour by this factor (baseline grey, treatment blue).
        color: String,
        /// Bar shade by this factor (darker = later level).
        shade: String,
        /// The panels (muscle sets).
        panels: Vec<MuscleSet>,
        /// Panel title template (`{row}`, `{level}`).
        #[serde(default = "bars_template")]
        panel_title: String,
        /// Row level title template.
        #[serde(default = "level_template")]
        row_title: String,
        /// y-axis label.
        #[serde(default = "rms_label")]
        y_label: String,
    },
}

fn level_template() -> String {
    "{level}".into()
}
fn reference_template() -> String {
    "{level} reference".into()
}
fn reference_title() -> String {
    "Reference q_ref(t)".into()
}
fn reference_y_label() -> String {
    "reference (rad)".into()
}
fn error_title() -> String {
    "Tracking error, {panel}".into()
}
fn error_y_label() -> String {
    "q − q_ref (mrad)".into()
}
fn activation_template() -> String {
    "{level} — {row}".into()
}
fn bars_template() -> String {
    "{row}, {level}".into()
}
fn rms_label() -> String {
    "RMS activation (0–1)".into()
}

/// Why a study could not be read or run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The study file could not be read or parsed.
    #[error("{file}: {message}")]
    Parse {
        /// File.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A condition's scenario is invalid or its run failed.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A condition's run failed.
    #[error("{file}: condition `{condition}`: {message}")]
    Run {
        /// File.
        file: String,
        /// The condition.
        condition: String,
        /// What happened.
        message: String,
    },
}

/// A study ready to run: the spec, and each condition's scenario.
#[derive(Clone, Debug)]
pub struct Study {
    /// The spec.
    pub spec: StudySpec,
    /// Each condition's scenario (base + overrides), in order.
    pub scenarios: Vec<Scenario>,
    /// Where relative paths of the scenarios are resolved.
    pub base_dir: PathBuf,
    /// The study file's name for messages.
    pub file: String,
}

/// The text of a factor level (strings as they are, numbers in shortest form).
pub fn level_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    }
}

/// Whether two factor levels are the same (integers and floats compared as numbers).
pub fn level_eq(a: &toml::Value, b: &toml::Value) -> bool {
    let num = |v: &toml::Value| match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    };
    match (num(a), num(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

impl Study {
    /// Parses a study from text; `file` names it in messages and `dir` resolves relative paths.
    pub fn from_toml(text: &str, file: &str, dir: &Path) -> Result<Study, StudyError> {
        let perr = |message: String| StudyError::Parse { file: file.into(), message };
        let spec: StudySpec = toml::from_str(text).map_err(|e| perr(e.to_string()))?;
        let (base_table, base_dir) = match &spec.base {
            Base::Inline(t) => (t.clone(), dir.to_path_buf()),
            Base::File(p) => {
                let path = if p.is_absolute() { p.clone() } else { dir.join(p) };
                let text =
                    std::fs::read_to_string(&path).map_err(|e| perr(format!("key `base`: {}: {e}", path.display())))?;
                let t: toml::Table =
                    toml::from_str(&text).map_err(|e| perr(format!("key `base`: {}: {e}", path.display())))?;
                (t, path.parent().map(Path::to_path_buf).unwrap_or_default())
            }
        };
        if spec.conditions.is_empty() {
            return Err(perr("expected at least one [[condition]]".into()));
        }
        for (i, c) in spec.conditions.iter().enumerate() {
            if spec.conditions[..i].iter().any(|o| o.name == c.name) {
                return Err(perr(format!("condition `{}` is given twice", c.name)));
            }
            for k in c.factors.keys() {
                if !spec.factors.iter().any(|f| &f.name == k) {
                    return Err(perr(format!(
                        "condition `{}`: factor `{k}` is not declared (declared: {})",
                        c.name,
                        spec.factors.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")
                    )));
                }
            }
        }
        let check_factor = |what: &str, f: &str| -> Result<(), StudyError> {
            if spec.factors.iter().any(|x| x.name == f) {
                Ok(())
            } else {
                Err(perr(format!("{what}: factor `{f}` is not declared")))
            }
        };
        if let Some(c) = &spec.comparison {
            check_factor("comparison.factor", &c.factor)?;
        }
        for fig in &spec.figures {
            let what = format!("figure `{}`", fig.file);
            match &fig.plot {
                Plot::Tracking { panels, color, style, .. } | Plot::TimeSeries { panels, color, style, .. } => {
                    for f in [panels, color, style] {
                        check_factor(&what, f)?;
                    }
                }
                Plot::Activations { panels, color, .. } => {
                    for f in [panels, color] {
                        check_factor(&what, f)?;
                    }
                }
                Plot::RmsBars { rows, color, shade, .. } => {
                    for f in [rows, color, shade] {
                        check_factor(&what, f)?;
                    }
                }
            }
        }
        let mut scenarios = Vec::with_capacity(spec.conditions.len());
        for c in &spec.conditions {
            let mut t = base_table.clone();
            let where_ = format!("{file}: condition `{}`", c.name);
            for (k, v) in &c.set {
                set_key(&mut t, k, v.clone())
                    .map_err(|e| StudyError::Parse { file: where_.clone(), message: e.to_string() })?;
            }
            t.insert("name".into(), toml::Value::String(c.name.clone()));
            scenarios.push(Scenario::from_table(t, &where_)?);
        }
        Ok(Study { spec, scenarios, base_dir, file: file.into() })
    }

    /// Reads a study file.
    pub fn read(path: &Path) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| StudyError::Parse { file: file.clone(), message: e.to_string() })?;
        Self::from_toml(&text, &file, path.parent().unwrap_or(Path::new(".")))
    }

    /// The embedded paper study.
    pub fn paper() -> Result<Study, StudyError> {
        Self::from_toml(PAPER_STUDY, "builtin:paper", Path::new("."))
    }

    /// Sets one key of every condition's scenario (e.g. `loop.control_step_s` from a flag).
    pub fn set_everywhere(&mut self, key: &str, value: toml::Value) -> Result<(), StudyError> {
        for (s, c) in self.scenarios.iter_mut().zip(&self.spec.conditions) {
            let mut t = s.to_table();
            let where_ = format!("{}: condition `{}`", self.file, c.name);
            set_key(&mut t, key, value.clone())
                .map_err(|e| StudyError::Parse { file: where_.clone(), message: e.to_string() })?;
            *s = Scenario::from_table(t, &where_)?;
        }
        Ok(())
    }
}

/// One condition's run.
#[derive(Clone, Debug)]
pub struct ConditionRun {
    /// The condition.
    pub spec: ConditionSpec,
    /// Its scenario, resolved (every default filled in).
    pub scenario: Scenario,
    /// Its result.
    pub result: RunResult,
}

impl ConditionRun {
    /// The condition's level of `factor`.
    pub fn level(&self, factor: &str) -> Option<&toml::Value> {
        self.spec.factors.get(factor)
    }

    /// Whether the condition matches every `factor = level` of `filter`.
    pub fn matches(&self, filter: &toml::Table) -> bool {
        filter.iter().all(|(k, v)| self.level(k).is_some_and(|l| level_eq(l, v)))
    }
}

/// The whole study: every condition's run plus timing.
#[derive(Clone, Debug)]
pub struct StudyResults {
    /// The spec.
    pub spec: StudySpec,
    /// The runs, in condition order.
    pub runs: Vec<ConditionRun>,
    /// Wall time of the simulations only (no output, no plotting), s.
    pub simulation_wall_s: f64,
    /// Worker threads used.
    pub jobs: usize,
}

/// A group of conditions: the levels of every factor but the compared one.
pub type GroupKey = Vec<(String, toml::Value)>;

/// One line of the reduction table.
#[derive(Clone, Debug, PartialEq)]
pub struct ReductionRow {
    /// The group (factor, level) pairs.
    pub group: GroupKey,
    /// The measure (probe name).
    pub measure: String,
    /// RMS over the samples of the baseline run.
    pub baseline_rms: f64,
    /// RMS over the samples of the treatment run.
    pub treatment_rms: f64,
    /// 100 (baseline - treatment) / baseline, % (NaN if the baseline is 0).
    pub reduction_percent: f64,
    /// The reference value, %, if given.
    pub reference_percent: Option<f64>,
}

/// One line of the peak table.
#[derive(Clone, Debug, PartialEq)]
pub struct PeakRow {
    /// The group (levels of the factors not fixed by the filter).
    pub group: GroupKey,
    /// The condition.
    pub condition: String,
    /// max |.| of each measure, in the table's order.
    pub values: Vec<f64>,
    /// Reference values, per measure.
    pub reference: Vec<Option<f64>>,
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// The reference value of `measure` for `group`: the first row whose factor keys all match.
fn reference_value(r: &ReferenceValues, factors: &[Factor], group: &GroupKey, measure: &str) -> Option<f64> {
    r.rows.iter().find_map(|row| {
        let ok = row.iter().all(|(k, v)| {
            if !factors.iter().any(|f| &f.name == k) {
                return true;
            }
            group.iter().find(|(g, _)| g == k).is_none_or(|(_, l)| level_eq(l, v))
        });
        if ok { row.get(measure).and_then(number) } else { None }
    })
}

impl StudyResults {
    /// The factor `name`'s display title with its unit, e.g. `load (kg)`.
    pub fn factor(&self, name: &str) -> Option<&Factor> {
        self.spec.factors.iter().find(|f| f.name == name)
    }

    /// A level's text with the factor's unit, e.g. `2 kg`.
    pub fn level_title(&self, factor: &str, level: &toml::Value) -> String {
        match self.factor(factor).and_then(|f| f.unit.as_ref()) {
            Some(u) if number(level).is_some() => format!("{} {u}", level_text(level)),
            _ => level_text(level),
        }
    }

    /// A condition's label: its own, or its levels joined by ", ".
    pub fn label(&self, run: &ConditionRun) -> String {
        run.spec.label.clone().unwrap_or_else(|| {
            self.spec
                .factors
                .iter()
                .filter_map(|f| run.level(&f.name).map(|l| self.level_title(&f.name, l)))
                .collect::<Vec<_>>()
                .join(", ")
        })
    }

    /// The distinct levels of a factor, in order of first appearance.
    pub fn levels(&self, factor: &str) -> Vec<toml::Value> {
        let mut out: Vec<toml::Value> = Vec::new();
        for r in &self.runs {
            if let Some(l) = r.level(factor) {
                if !out.iter().any(|o| level_eq(o, l)) {
                    out.push(l.clone());
                }
            }
        }
        out
    }

    /// The runs matching `filter`.
    pub fn select<'a>(&'a self, filter: &'a toml::Table) -> impl Iterator<Item = &'a ConditionRun> + 'a {
        self.runs.iter().filter(move |r| r.matches(filter))
    }

    fn group_of(&self, run: &ConditionRun, skip: &[&str]) -> GroupKey {
        self.spec
            .factors
            .iter()
            .filter(|f| !skip.contains(&f.name.as_str()))
            .filter_map(|f| run.level(&f.name).map(|l| (f.name.clone(), l.clone())))
            .collect()
    }

    fn same_group(a: &GroupKey, b: &GroupKey) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|((ka, va), (kb, vb))| ka == kb && level_eq(va, vb))
    }

    /// The (baseline, treatment) pairs of the comparison, by group in order of first appearance.
    pub fn pairs(&self) -> Vec<(GroupKey, &ConditionRun, &ConditionRun)> {
        let Some(c) = &self.spec.comparison else { return Vec::new() };
        let is = |r: &ConditionRun, level: &str| r.level(&c.factor).is_some_and(|l| level_text(l) == level);
        let mut out: Vec<(GroupKey, &ConditionRun, &ConditionRun)> = Vec::new();
        for r in self.runs.iter().filter(|r| is(r, &c.baseline)) {
            let g = self.group_of(r, &[&c.factor]);
            if out.iter().any(|(o, _, _)| Self::same_group(o, &g)) {
                continue;
            }
            if let Some(t) =
                self.runs.iter().find(|t| is(t, &c.treatment) && Self::same_group(&self.group_of(t, &[&c.factor]), &g))
            {
                out.push((g, r, t));
            }
        }
        // the table's order: groups in order of first appearance of either run
        let first = |g: &GroupKey| {
            self.runs.iter().position(|r| Self::same_group(&self.group_of(r, &[&c.factor]), g)).unwrap_or(usize::MAX)
        };
        out.sort_by_key(|(g, _, _)| first(g));
        out
    }

    /// The reduction table for `measures`: per group (in order), per measure, the RMS of the
    /// baseline and the treatment run and the reduction. A measure either run lacks is skipped.
    pub fn reductions(&self, measures: &[String]) -> Vec<ReductionRow> {
        let Some(c) = &self.spec.comparison else { return Vec::new() };
        let mut out = Vec::new();
        for (group, b, t) in self.pairs() {
            for m in measures {
                let (Some(rb), Some(rt)) = (b.result.rms(m), t.result.rms(m)) else { continue };
                out.push(ReductionRow {
                    reference_percent: c
                        .reference
                        .as_ref()
                        .and_then(|r| reference_value(r, &self.spec.factors, &group, m)),
                    group: group.clone(),
                    measure: m.clone(),
                    baseline_rms: rb,
                    treatment_rms: rt,
                    reduction_percent: reduction_percent(rb, rt),
                });
            }
        }
        out
    }

    /// The main reduction table (the comparison's `measures`).
    pub fn summary(&self) -> Vec<ReductionRow> {
        self.spec.comparison.as_ref().map_or_else(Vec::new, |c| self.reductions(&c.measures))
    }

    /// The extra reduction table (the comparison's `extra_measures`).
    pub fn extra_summary(&self) -> Vec<ReductionRow> {
        self.spec.comparison.as_ref().map_or_else(Vec::new, |c| self.reductions(&c.extra_measures))
    }

    /// The peak table: one row per selected condition, max |.| of each measure (NaN if absent).
    pub fn peaks(&self) -> Vec<PeakRow> {
        let Some(p) = &self.spec.peaks else { return Vec::new() };
        let fixed: Vec<&str> = p.filter.keys().map(|k| k.as_str()).collect();
        self.select(&p.filter)
            .map(|r| {
                let group = self.group_of(r, &fixed);
                PeakRow {
                    values: p
                        .measures
                        .iter()
                        .map(|m| r.result.column(&m.probe).and_then(max_abs).unwrap_or(f64::NAN))
                        .collect(),
                    reference: p
                        .measures
                        .iter()
                        .map(|m| {
                            p.reference
                                .as_ref()
                                .and_then(|rv| reference_value(rv, &self.spec.factors, &group, &m.probe))
                        })
                        .collect(),
                    group,
                    condition: r.spec.name.clone(),
                }
            })
            .collect()
    }

    /// Total samples over all runs.
    pub fn total_samples(&self) -> usize {
        self.runs.iter().map(|r| r.result.n_samples()).sum()
    }

    /// Total infeasible static-optimisation steps over all runs.
    pub fn total_infeasible_steps(&self) -> usize {
        self.runs.iter().map(|r| r.result.summary.infeasible_steps).sum()
    }

    /// The control step of the runs, s (of the first; NaN without runs).
    pub fn control_step_s(&self) -> f64 {
        self.runs.first().map_or(f64::NAN, |r| r.scenario.loop_.control_step_s)
    }
}

/// Runs every condition of `study` on `jobs` threads (0 = all cores), calling `progress` with
/// each condition's name when it is done. Models are loaded once per distinct source.
pub fn run_study<F>(study: &Study, jobs: usize, progress: F) -> Result<StudyResults, StudyError>
where
    F: Fn(&str) + Sync,
{
    let mut models: HashMap<String, Model> = HashMap::new();
    for s in &study.scenarios {
        if !models.contains_key(&s.model.source) {
            let m = s.load_model(&study.base_dir, &study.file)?;
            models.insert(s.model.source.clone(), m);
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build().map_err(|e| StudyError::Run {
        file: study.file.clone(),
        condition: String::new(),
        message: format!("--jobs: {e}"),
    })?;
    let start = std::time::Instant::now();
    let results: Vec<Result<(Scenario, RunResult), StudyError>> = pool.install(|| {
        study
            .scenarios
            .par_iter()
            .zip(&study.spec.conditions)
            .map(|(s, c)| {
                let where_ = format!("{}: condition `{}`", study.file, c.name);
                let model = models.get(&s.model.source);
                let r = s
                    .resolve(&study.base_dir, model, &where_)
                    .and_then(|resolved| {
                        let lp = resolved.build(&study.base_dir, model.cloned(), &where_)?;
                        Ok((resolved, lp))
                    })
                    .map_err(StudyError::from)
                    .and_then(|(resolved, mut lp)| {
                        let result = lp.run().map_err(|e| StudyError::Run {
                            file: study.file.clone(),
                            condition: c.name.clone(),
                            message: e.to_string(),
                        })?;
                        Ok((resolved, result))
                    });
                progress(&c.name);
                r
            })
            .collect()
    });
    let simulation_wall_s = start.elapsed().as_secs_f64();
    let mut runs = Vec::with_capacity(results.len());
    for (r, c) in results.into_iter().zip(&study.spec.conditions) {
        let (scenario, result) = r?;
        runs.push(ConditionRun { spec: c.clone(), scenario, result });
    }
    Ok(StudyResults { spec: study.spec.clone(), runs, simulation_wall_s, jobs: pool.current_num_threads() })
}
